//! `flapsim frames`: PNG and VTK frames of a run.

use super::*;

/// The arguments of `flapsim frames`.
#[derive(Debug, clap::Args)]
pub(crate) struct FramesArgs {
    /// Scene file.
    scene: PathBuf,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Keep every N-th step (default: about 20 frames a wingbeat).
    #[arg(long)]
    every: Option<usize>,
    /// Camera (orthographic).
    #[arg(long, value_enum, default_value_t = options::ViewArg::Oblique)]
    view: options::ViewArg,
    /// Half the image width, m (default: 2.2 wing lengths).
    #[arg(long)]
    extent: Option<f64>,
    /// Wing colouring.
    #[arg(long, value_enum, default_value_t = options::ColourArg::Circulation)]
    colour: options::ColourArg,
    /// Image size WIDTHxHEIGHT, px.
    #[arg(long, default_value = "800x600", value_parser = options::parse_size)]
    size: (u32, u32),
    /// PNG renderer (auto: a hardware GPU, else the CPU rasteriser).
    #[arg(long, value_enum, default_value_t = options::RendererArg::Auto)]
    renderer: options::RendererArg,
    /// No PNG images (VTK only).
    #[arg(long)]
    no_png: bool,
    /// No VTK files (PNG only).
    #[arg(long)]
    no_vtk: bool,
}

impl FramesArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        let FramesArgs {
            scene,
            out,
            every,
            view,
            extent,
            colour,
            size,
            renderer,
            no_png,
            no_vtk,
        } = self;
        let sc = Scene::load(&scene)?;
        let bad = |m: String| Failure {
            code: EXIT_BAD_INPUT,
            error: anyhow::anyhow!(m),
        };
        let (w, h) = size;
        if every == Some(0) {
            return Err(bad("--every 0: expected at least 1 step".into()));
        }
        let opts = flapsim::render::frames::FrameOptions {
            out: out.clone(),
            every,
            view: view.name().to_string(),
            extent,
            colouring: colour.into(),
            width: w,
            height: h,
            renderer: if no_png { None } else { Some(renderer.into()) },
            vtk: !no_vtk,
        };
        use flapsim::render::frames::FrameError;
        let summary = flapsim::render::frames::dump(&sc, &opts).map_err(|e| Failure {
            code: match e {
                FrameError::Io { .. } => EXIT_IO,
                _ => EXIT_BAD_INPUT,
            },
            error: e.into(),
        })?;
        if let Some(n) = &summary.note {
            eprintln!("frames: {n}");
        }
        eprintln!(
            "{}: {} frames ({}) in {}",
            sc.name,
            summary.frames,
            summary.renderer.as_deref().unwrap_or("VTK only"),
            out.display()
        );
        if let Some(e) = summary.run_error {
            return Err(Failure {
                code: EXIT_RUN_FAILED,
                error: anyhow::anyhow!(
                    "the run stopped early: {e} (the frames up to then are written)"
                ),
            });
        }
        Ok(())
    }
}
