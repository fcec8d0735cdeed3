//! `flapsim frames`: a run of a scene dumped every N steps as PNG images (bodies, wing elements
//! coloured by circulation or pressure, wake filaments and particles coloured by strength) from a
//! chosen camera, and as VTK PolyData for ParaView, with a `.pvd` time series and a manifest.
//!
//! The run goes first and keeps every N-th step's geometry; colour scales are then taken over
//! all kept frames (so a colour means the same value in every image) and the frames are drawn,
//! on a GPU through wgpu when asked or available, else by the CPU rasteriser. Each image then
//! gets its time in wingbeats and the wing elements' colour bar (quantity, unit, round ticks:
//! `annotate`).

use super::annotate::{Legend, annotate};
use super::geometry::{self, FrameGeometry};
use super::gpu::GpuRenderer;
use super::raster::{self, Camera, Colouring, Image, Scales};
use crate::gpu::AdapterChoice;
use crate::scene::Scene;
use crate::sim::Model;
use std::path::{Path, PathBuf};

/// Which renderer draws the PNG frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RendererChoice {
    /// A hardware GPU when present, else the CPU rasteriser.
    Auto,
    /// A hardware GPU (error if none).
    Gpu,
    /// wgpu's software adapter (lavapipe).
    GpuSoftware,
    /// The CPU rasteriser.
    Cpu,
}

/// A renderer ready to draw.
#[derive(Debug)]
pub enum Renderer {
    /// wgpu.
    Gpu(Box<GpuRenderer>),
    /// The CPU rasteriser.
    Cpu,
}

impl Renderer {
    /// Opens the chosen renderer; `Auto` falls back to the CPU (the reason is returned).
    pub fn open(choice: RendererChoice) -> Result<(Self, Option<String>), FrameError> {
        let gpu = |c| GpuRenderer::new(c).map(|g| Renderer::Gpu(Box::new(g)));
        match choice {
            RendererChoice::Cpu => Ok((Renderer::Cpu, None)),
            RendererChoice::Gpu => gpu(AdapterChoice::Hardware)
                .map(|r| (r, None))
                .map_err(|e| FrameError::Renderer(format!("--renderer gpu: {e}"))),
            RendererChoice::GpuSoftware => gpu(AdapterChoice::Software)
                .map(|r| (r, None))
                .map_err(|e| FrameError::Renderer(format!("--renderer gpu-software: {e}"))),
            RendererChoice::Auto => match gpu(AdapterChoice::Hardware) {
                Ok(r) => Ok((r, None)),
                Err(e) => Ok((Renderer::Cpu, Some(format!("CPU rasteriser ({e})")))),
            },
        }
    }

    /// What draws, in words.
    pub fn describe(&self) -> String {
        match self {
            Renderer::Gpu(g) => {
                let (name, kind) = g.adapter();
                format!("gpu ({name}, {kind})")
            }
            Renderer::Cpu => "cpu rasteriser".into(),
        }
    }

    /// Draws a triangle list.
    pub fn draw(&self, tris: &[raster::Vertex], w: u32, h: u32) -> Result<Image, FrameError> {
        match self {
            Renderer::Gpu(g) => g
                .render(tris, w, h)
                .map_err(|e| FrameError::Renderer(format!("the GPU renderer failed: {e}"))),
            Renderer::Cpu => Ok(raster::rasterize(tris, w, h)),
        }
    }
}

/// Why a dump stopped.
#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    /// The renderer could not be opened or failed.
    #[error("{0}")]
    Renderer(String),
    /// A file could not be written.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        message: String,
    },
    /// An option is out of range.
    #[error("{0}")]
    Option(String),
}

/// Options of a dump.
#[derive(Debug, Clone)]
pub struct FrameOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Keep every N-th step (`None`: about 20 frames a wingbeat).
    pub every: Option<usize>,
    /// Named view ([`raster::VIEWS`]).
    pub view: String,
    /// Half the image width in world units, m (`None`: 2.2 wing lengths).
    pub extent: Option<f64>,
    /// Wing colouring.
    pub colouring: Colouring,
    /// Image size, px.
    pub width: u32,
    /// Image size, px.
    pub height: u32,
    /// PNG renderer (`None`: no PNG).
    pub renderer: Option<RendererChoice>,
    /// Write `.vtp` files.
    pub vtk: bool,
}

/// What a dump wrote.
#[derive(Debug, Clone, Default)]
pub struct FrameSummary {
    /// Frames kept.
    pub frames: usize,
    /// Files written (names in the output folder).
    pub files: Vec<String>,
    /// The renderer used.
    pub renderer: Option<String>,
    /// A fallback that happened.
    pub note: Option<String>,
    /// Why the run stopped early (the frames up to then are written).
    pub run_error: Option<String>,
}

/// The frames of a run: the scene run with an observer that keeps every N-th step's geometry.
/// Returns the frames and the run's error, if it stopped early.
pub fn collect(scene: &Scene, every: usize) -> (Vec<FrameGeometry>, Option<String>) {
    let model = Model::from_scene(scene);
    let lattices = geometry::drawing_lattices(&model, scene);
    let mut frames = Vec::new();
    let mut keep = |v: &crate::sim::run::StepView| {
        if v.step.is_multiple_of(every) {
            frames.push(geometry::frame(&model, scene, &lattices, v));
        }
    };
    let out = crate::sim::run::run_observed(&model, scene, &mut |_| {}, Some(&mut keep));
    (frames, out.error.map(|e| e.to_string()))
}

/// The default camera: centred on the thorax of the first frame, half-width `extent` or 2.2
/// wing lengths.
pub fn camera(
    scene: &Scene,
    first: &FrameGeometry,
    view: &str,
    extent: Option<f64>,
) -> Option<Camera> {
    let n = first.body_triangles.len().max(1) as f64;
    let centre = first
        .body_triangles
        .iter()
        .flatten()
        .fold(glam::DVec3::ZERO, |a, p| a + *p)
        / (3.0 * n);
    let span = scene.wing.planform.span();
    Camera::named(view, centre, extent.unwrap_or(2.2 * span))
}

fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), FrameError> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).map_err(|e| FrameError::Io {
        path,
        message: e.to_string(),
    })
}

/// Refuses options no dump can use (`--size`, `--view`, `--extent`), before any run.
fn check_options(opts: &FrameOptions) -> Result<(), FrameError> {
    if !(16..=8192).contains(&opts.width) || !(16..=8192).contains(&opts.height) {
        return Err(FrameError::Option(format!(
            "--size {}x{}: expected 16 to 8192 pixels each way",
            opts.width, opts.height
        )));
    }
    if !raster::VIEWS.contains(&opts.view.as_str()) {
        return Err(FrameError::Option(format!(
            "--view {}: expected one of {}",
            opts.view,
            raster::VIEWS.join(", ")
        )));
    }
    if let Some(e) = opts.extent
        && !(e.is_finite() && e > 0.0)
    {
        return Err(FrameError::Option(format!(
            "--extent {e}: expected a positive length in m"
        )));
    }
    Ok(())
}

/// Runs the scene and writes its frames into `opts.out`.
pub fn dump(scene: &Scene, opts: &FrameOptions) -> Result<FrameSummary, FrameError> {
    check_options(opts)?;
    std::fs::create_dir_all(&opts.out).map_err(|e| FrameError::Io {
        path: opts.out.clone(),
        message: e.to_string(),
    })?;
    // open the renderer first: a missing GPU is known before the run
    let renderer = opts.renderer.map(Renderer::open).transpose()?;
    let period_steps = (1.0 / (scene.frequency_hz * scene.dt_s)).round().max(1.0) as usize;
    let every = opts.every.unwrap_or((period_steps / 20).max(1)).max(1);
    let (frames, run_error) = collect(scene, every);
    let mut summary = FrameSummary {
        frames: frames.len(),
        run_error,
        ..Default::default()
    };
    let Some(first) = frames.first() else {
        return Ok(summary);
    };
    let cam = camera(scene, first, &opts.view, opts.extent).expect("view checked above");
    let scales = Scales::of(&frames, opts.colouring);
    // strip models' elements carry no circulation or pressure (NaN, drawn tan): no colour bar
    let coloured = frames.iter().any(|f| {
        f.panels.iter().any(|p| match opts.colouring {
            Colouring::Circulation => p.circulation.is_finite(),
            Colouring::Pressure => p.pressure.is_finite(),
        })
    });
    let mut series = Vec::new();
    if let Some((r, note)) = &renderer {
        summary.renderer = Some(r.describe());
        summary.note = note.clone();
    }
    for f in &frames {
        let stem = format!("frame_{:06}", f.step);
        if opts.vtk {
            let name = format!("{stem}.vtp");
            write_file(&opts.out, &name, super::vtk::polydata(f).as_bytes())?;
            series.push((f.t, name.clone()));
            summary.files.push(name);
        }
        if let Some((r, _)) = &renderer {
            let tris = raster::triangles(f, &cam, opts.colouring, &scales, opts.width, opts.height);
            let mut image = r.draw(&tris, opts.width, opts.height)?;
            let legend = Legend::new(
                opts.colouring,
                coloured.then_some(scales.panel),
                f.t,
                scene.frequency_hz,
            );
            annotate(&mut image, &legend);
            let name = format!("{stem}.png");
            let path = opts.out.join(&name);
            super::png_file::write(&path, &image).map_err(|e| FrameError::Io {
                path,
                message: e.to_string(),
            })?;
            summary.files.push(name);
        }
    }
    if opts.vtk {
        write_file(
            &opts.out,
            "frames.pvd",
            super::vtk::collection(&series).as_bytes(),
        )?;
        summary.files.push("frames.pvd".into());
    }
    let manifest = serde_json::json!({
        "scene": scene.path.display().to_string(),
        "scene_hash": scene.hash,
        "frames": frames.iter().map(|f| serde_json::json!({"step": f.step, "t_s": f.t})).collect::<Vec<_>>(),
        "every_steps": every,
        "renderer": summary.renderer,
        "renderer_note": summary.note,
        "camera": {
            "view": opts.view,
            "target_m": cam.target.to_array(),
            "toward_eye": cam.toward_eye.to_array(),
            "half_width_m": cam.half_width,
            "projection": "orthographic",
        },
        "size_px": [opts.width, opts.height],
        "colouring": match opts.colouring { Colouring::Circulation => "circulation", Colouring::Pressure => "pressure" },
        "colour_scales": {
            "wing_elements": scales.panel,
            "filament_circulation_m2_s": scales.filament,
            "particle_strength_m3_s": scales.particle,
        },
        "run_error": summary.run_error,
        "files": summary.files,
    });
    write_file(
        &opts.out,
        "frames.json",
        serde_json::to_string_pretty(&manifest)
            .unwrap_or_default()
            .as_bytes(),
    )?;
    summary.files.push("frames.json".into());
    Ok(summary)
}
