//! Frame dumps (issue 7): the CPU rasteriser's coverage and depth rules, the software GPU and the
//! CPU agreeing on a rendered vortex frame, a rendered frame against a stored reference image,
//! the wake filaments obeying Helmholtz's second theorem, the VTK file's structure, and the
//! command end to end.

mod common;

use flapsim::induced::gpu::AdapterChoice;
use flapsim::render::frames::{self, camera};
use flapsim::render::geometry::FrameGeometry;
use flapsim::render::gpu::GpuRenderer;
use flapsim::render::raster::{self, Camera, Colouring, Image, Scales, Vertex};
use flapsim::render::{png_file, vtk};
use glam::DVec3;
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flapsim-frames-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The software-adapter renderer, or `None` (skipped, with a message) when there is no adapter;
/// `FLAPSIM_REQUIRE_GPU=1` turns the skip into a failure.
fn gpu() -> Option<GpuRenderer> {
    match GpuRenderer::new(AdapterChoice::Software) {
        Ok(r) => Some(r),
        Err(e) => {
            if std::env::var("FLAPSIM_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("FLAPSIM_REQUIRE_GPU=1 but no software adapter: {e}");
            }
            eprintln!("skipped: no GPU adapter ({e}); tools/setup.sh installs lavapipe");
            None
        }
    }
}

fn vertex(x: f32, y: f32, z: f32, c: [f32; 3]) -> Vertex {
    Vertex {
        position: [x, y, z],
        colour: [c[0], c[1], c[2], 1.0],
    }
}

fn pixel(img: &Image, x: u32, y: u32) -> [u8; 3] {
    let i = 4 * (y * img.width + x) as usize;
    [img.rgba[i], img.rgba[i + 1], img.rgba[i + 2]]
}

/// Two triangles sharing a diagonal cover a pixel-aligned square exactly once: no gap, no pixel
/// drawn twice (the top-left rule), and the count equals the area.
#[test]
fn two_triangles_of_a_square_cover_each_pixel_once() {
    let (w, h) = (32, 32);
    // the square [8, 24) x [8, 24) px: NDC x = px / 16 - 1, y = 1 - py / 16
    let (a, b) = (8.0 / 16.0 - 1.0, 24.0 / 16.0 - 1.0);
    let (top, bottom) = (1.0 - 8.0 / 16.0, 1.0 - 24.0 / 16.0);
    let red = [1.0, 0.0, 0.0];
    let blue = [0.0, 0.0, 1.0];
    let tris = [
        vertex(a, top, 0.5, red),
        vertex(b, top, 0.5, red),
        vertex(b, bottom, 0.5, red),
        vertex(a, top, 0.5, blue),
        vertex(b, bottom, 0.5, blue),
        vertex(a, bottom, 0.5, blue),
    ];
    let img = raster::rasterize(&tris, w, h);
    let mut covered = 0;
    for y in 0..h {
        for x in 0..w {
            let p = pixel(&img, x, y);
            let inside = (8..24).contains(&x) && (8..24).contains(&y);
            assert_eq!(p != [255, 255, 255], inside, "pixel ({x}, {y}) {p:?}");
            covered += usize::from(inside);
        }
    }
    assert_eq!(covered, 256);
    // drawn in the other order, the shared diagonal goes to the same triangle
    let mut swapped = tris;
    swapped.rotate_left(3);
    assert_eq!(raster::rasterize(&swapped, w, h), img);
}

#[test]
fn the_nearer_triangle_wins_whatever_the_order() {
    let near = [0.0, 1.0, 0.0];
    let far = [1.0, 0.0, 1.0];
    let tri = |z: f32, c| {
        [
            vertex(-1.0, -1.0, z, c),
            vertex(3.0, -1.0, z, c),
            vertex(-1.0, 3.0, z, c),
        ]
    };
    let a: Vec<Vertex> = tri(0.2, near).into_iter().chain(tri(0.7, far)).collect();
    let b: Vec<Vertex> = tri(0.7, far).into_iter().chain(tri(0.2, near)).collect();
    for list in [a, b] {
        let img = raster::rasterize(&list, 8, 8);
        assert!(img.rgba.chunks(4).all(|p| p == [0, 255, 0, 255]));
    }
}

/// A frame of the cheap vortex butterfly a wingbeat in: bodies, both wings, a free wake.
fn vortex_frame() -> (flapsim::scene::Scene, FrameGeometry) {
    let mut doc = common::cheap_vortex_butterfly();
    doc["aero"]["vortex"]["wake"] = toml_edit::value("free");
    doc["run"]["cycles"] = toml_edit::value(1.0);
    let scene = common::scene(&doc.to_string());
    let (mut frames, err) = frames::collect(&scene, 10);
    assert!(err.is_none(), "{err:?}");
    let last = frames.pop().unwrap();
    assert!(
        !last.filaments.is_empty() && !last.panels.is_empty() && !last.body_triangles.is_empty()
    );
    (scene, last)
}

/// The software GPU and the CPU rasteriser draw the same frame: at most 0.5 % of the pixels
/// differ by more than 16 levels, and the mean difference is under one level. (Measured when
/// written: 0.01 % and 0.01 levels on the 800 x 600 butterfly frame.)
#[test]
fn the_software_gpu_and_the_cpu_rasteriser_agree() {
    let Some(gpu) = gpu() else { return };
    let (scene, g) = vortex_frame();
    for (view, colouring) in [
        ("oblique", Colouring::Circulation),
        ("top", Colouring::Pressure),
    ] {
        let cam = camera(&scene, &g, view, None).unwrap();
        let scales = Scales::of(std::slice::from_ref(&g), colouring);
        let tris = raster::triangles(&g, &cam, colouring, &scales, 320, 240);
        let cpu = raster::rasterize(&tris, 320, 240);
        let gpu_img = gpu.render(&tris, 320, 240).unwrap();
        let (over, mean) = raster::difference(&cpu, &gpu_img, 16).unwrap();
        assert!(
            over < 0.005 && mean < 1.0,
            "{view}: {over} of the pixels, mean {mean}"
        );
        let drawn = cpu
            .rgba
            .chunks(4)
            .filter(|p| p[..3] != [255, 255, 255])
            .count();
        assert!(
            drawn > 2000,
            "{view}: the frame is nearly empty ({drawn} pixels)"
        );
    }
}

/// The strip-model butterfly at a quarter wingbeat from the side, against the image stored in
/// `tests/data/frames/`: at most 0.5 % of the pixels may differ by more than 16 levels.
/// `FLAPSIM_BLESS=1` rewrites the reference (look at it before committing).
#[test]
fn a_rendered_frame_matches_its_reference_image() {
    let text = common::edited(&[("run.cycles", Some("0.25"))]);
    let scene = common::scene(&text);
    let (frames, err) = frames::collect(&scene, 1);
    assert!(err.is_none());
    let g = frames.last().unwrap();
    let cam = camera(&scene, g, "oblique", None).unwrap();
    let scales = Scales::of(&frames, Colouring::Circulation);
    let tris = raster::triangles(g, &cam, Colouring::Circulation, &scales, 240, 180);
    let img = raster::rasterize(&tris, 240, 180);
    let reference = common::repo().join("tests/data/frames/butterfly_senda_quarter.png");
    if std::env::var("FLAPSIM_BLESS").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(reference.parent().unwrap()).unwrap();
        png_file::write(&reference, &img).unwrap();
    }
    let want = png_file::read(&reference).unwrap_or_else(|e| panic!("{e}"));
    let (over, mean) = raster::difference(&img, &want, 16).unwrap();
    assert!(
        over < 0.005,
        "{over} of the pixels differ ({mean} levels on average)"
    );
    // and the test can fail: the same frame an eighth of a wingbeat earlier differs visibly
    let later = &frames[frames.len() / 2];
    let tris = raster::triangles(later, &cam, Colouring::Circulation, &scales, 240, 180);
    let (over, _) = raster::difference(&raster::rasterize(&tris, 240, 180), &want, 16).unwrap();
    assert!(
        over > 0.005,
        "a different wing position is not told apart: {over}"
    );
}

/// Helmholtz's second theorem for the drawn wake: at every wake node off the trailing edge, the
/// circulation of the filaments arriving equals that of those leaving (to round-off).
#[test]
fn wake_filaments_conserve_circulation_at_every_node() {
    let (scene, g) = vortex_frame();
    let planform = &scene.wing.planform;
    let mean_chord = planform.moments().area / planform.span();
    let mut net: std::collections::HashMap<[u64; 3], (f64, f64)> = Default::default();
    let key = |p: DVec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let largest = g
        .filaments
        .iter()
        .fold(0.0_f64, |a, f| a.max(f.circulation.abs()));
    for f in &g.filaments {
        let e = net.entry(key(f.end)).or_default();
        e.0 += f.circulation;
        e.1 += f.circulation.abs();
        let s = net.entry(key(f.start)).or_default();
        s.0 -= f.circulation;
        s.1 += f.circulation.abs();
    }
    // trailing-edge nodes also meet the bound rings (a quarter element behind the trailing
    // edge, about 6 mm here): nodes within 0.6 mean chords (14 mm here) of the wing are left out
    let panel_points: Vec<DVec3> = g.panels.iter().flat_map(|p| p.corners).collect();
    let near_wing = |k: &[u64; 3]| {
        let p = DVec3::new(
            f64::from_bits(k[0]),
            f64::from_bits(k[1]),
            f64::from_bits(k[2]),
        );
        panel_points
            .iter()
            .any(|q| (*q - p).length() < 0.6 * mean_chord)
    };
    let mut checked = 0;
    for (k, (sum, magnitude)) in &net {
        if near_wing(k) {
            continue;
        }
        let p = DVec3::new(
            f64::from_bits(k[0]),
            f64::from_bits(k[1]),
            f64::from_bits(k[2]),
        );
        let d = panel_points
            .iter()
            .map(|q| (*q - p).length())
            .fold(f64::INFINITY, f64::min);
        assert!(
            sum.abs() <= 1e-12 * largest.max(*magnitude),
            "node {p} at {d} m from the wing: {sum} of {magnitude}"
        );
        checked += 1;
    }
    assert!(checked > 100, "only {checked} nodes checked");
}

#[test]
fn the_vtk_file_holds_every_cell_and_its_fields() {
    let (_, g) = vortex_frame();
    let doc = vtk::polydata(&g);
    let attr = |name: &str| -> usize {
        let i = doc.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        doc[i..].split('"').next().unwrap().parse().unwrap()
    };
    let points =
        3 * g.body_triangles.len() + 4 * g.panels.len() + 2 * g.filaments.len() + g.particles.len();
    assert_eq!(attr("NumberOfPoints"), points);
    assert_eq!(attr("NumberOfLines"), g.filaments.len());
    assert_eq!(
        attr("NumberOfPolys"),
        g.body_triangles.len() + g.panels.len()
    );
    assert_eq!(attr("NumberOfVerts"), g.particles.len());
    let cells = g.particles.len() + g.filaments.len() + g.body_triangles.len() + g.panels.len();
    let array = |name: &str| -> Vec<String> {
        let i = doc.find(&format!("Name=\"{name}\"")).unwrap();
        let body = &doc[i..];
        let start = body.find('>').unwrap() + 1;
        let end = body.find("</DataArray>").unwrap();
        body[start..end]
            .split_whitespace()
            .map(str::to_string)
            .collect()
    };
    for name in ["kind", "circulation", "pressure", "particle_strength"] {
        assert_eq!(array(name).len(), cells, "{name}");
    }
    // the wing elements' circulation in the file is the frame's, in order after the bodies
    let circ = array("circulation");
    let first_panel = g.particles.len() + g.filaments.len() + g.body_triangles.len();
    for (k, p) in g.panels.iter().enumerate() {
        let v: f64 = circ[first_panel + k].parse().unwrap();
        assert!((v - p.circulation).abs() <= 1e-12 * p.circulation.abs().max(1e-30));
    }
}

#[test]
fn frames_end_to_end_writes_images_vtk_and_a_manifest() {
    let dir = temp_dir("cli");
    let out = common::flapsim(
        env!("CARGO_BIN_EXE_flapsim"),
        &[
            "frames",
            common::repo()
                .join("scenes/butterfly_senda.toml")
                .to_str()
                .unwrap(),
            "--out",
            "f",
            "--every",
            "100",
            "--size",
            "160x120",
            "--renderer",
            "cpu",
            "--view",
            "side",
        ],
        &dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let f = dir.join("f");
    for step in [0, 100, 200, 300, 400, 500] {
        let img = png_file::read(&f.join(format!("frame_{step:06}.png"))).unwrap();
        assert_eq!((img.width, img.height), (160, 120));
        assert!(f.join(format!("frame_{step:06}.vtp")).exists());
    }
    let pvd = std::fs::read_to_string(f.join("frames.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 6);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(f.join("frames.json")).unwrap()).unwrap();
    assert_eq!(manifest["renderer"], "cpu rasteriser");
    assert_eq!(manifest["frames"].as_array().unwrap().len(), 6);
    for (args, want) in [
        (vec!["--size", "8x8"], "--size"),
        (vec!["--view", "below"], "'below' for '--view"),
        (vec!["--extent", "0"], "--extent"),
        (vec!["--every", "0"], "--every"),
    ] {
        let scene = common::repo().join("scenes/butterfly_senda.toml");
        let mut all = vec![
            "frames",
            scene.to_str().unwrap(),
            "--out",
            "g",
            "--renderer",
            "cpu",
        ];
        all.extend(args.iter());
        let o = common::flapsim(env!("CARGO_BIN_EXE_flapsim"), &all, &dir);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(want),
            "{args:?}"
        );
    }
}

/// A camera's projection puts its target at the image centre and nearer points at smaller
/// depth, for every named view.
#[test]
fn the_camera_centres_its_target_and_orders_depth() {
    let target = DVec3::new(0.1, -0.2, 0.3);
    for view in raster::VIEWS {
        let cam = Camera::named(view, target, 0.05).unwrap();
        let c = cam.project(target, 0.75);
        assert!(c[0].abs() < 1e-12 && c[1].abs() < 1e-12 && (c[2] - 0.5).abs() < 1e-12);
        let nearer = cam.project(target + 0.01 * cam.toward_eye, 0.75);
        assert!(nearer[2] < 0.5, "{view}");
    }
    assert!(Camera::named("below", target, 1.0).is_none());
}

/// The frame shader validates with naga, and its vertex inputs are the `Vertex` layout: a vec3
/// position at location 0 and a vec4 colour at location 1, 28 bytes a vertex.
#[test]
fn the_frame_shader_validates_and_matches_the_vertex_layout() {
    let src = flapsim::render::gpu::FRAME_SHADER;
    let module =
        naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{e:?}"));
    let vs = module
        .entry_points
        .iter()
        .find(|e| e.name == "vs_main")
        .expect("vs_main");
    let inputs: Vec<(u32, String)> = vs
        .function
        .arguments
        .iter()
        .map(|a| {
            let loc = match a.binding {
                Some(naga::Binding::Location { location, .. }) => location,
                _ => panic!("an input without a location"),
            };
            let ty = match &module.types[a.ty].inner {
                naga::TypeInner::Vector { size, scalar } => format!("{size:?} {:?}", scalar.kind),
                other => format!("{other:?}"),
            };
            (loc, ty)
        })
        .collect();
    assert_eq!(
        inputs,
        vec![(0, "Tri Float".to_string()), (1, "Quad Float".to_string())]
    );
    assert_eq!(std::mem::size_of::<Vertex>(), 28);
    assert_eq!(std::mem::offset_of!(Vertex, colour), 12);
    assert!(module.entry_points.iter().any(|e| e.name == "fs_main"));
}

/// A run that diverges still writes its frames up to the failure, and the command exits 1.
#[test]
fn a_diverging_run_keeps_its_frames() {
    let dir = temp_dir("diverge");
    let doc = common::diverging_vortex_butterfly();
    std::fs::write(dir.join("s.toml"), doc.to_string()).unwrap();
    let out = common::flapsim(
        env!("CARGO_BIN_EXE_flapsim"),
        &["frames", "s.toml", "--out", "f", "--every", "8", "--no-png"],
        &dir,
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("stopped early") && err.contains("diverged"),
        "{err}"
    );
    let vtp = std::fs::read_dir(dir.join("f"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "vtp")
        })
        .count();
    assert!(vtp >= 2, "{vtp} frames kept");
    let manifest = std::fs::read_to_string(dir.join("f/frames.json")).unwrap();
    assert!(manifest.contains("diverged"));
}

/// Each image says what it shows: the time in wingbeats at the top left (ink there) and, for a
/// vortex run, the wing elements' colour bar on the right (a column running red to blue); a
/// strip-model frame, whose wings carry no circulation, has the time and no bar.
#[test]
fn frames_carry_the_time_and_the_colour_bar() {
    // a column of the bar holds both ends of the map: 30 pixels or more each of red and of blue
    let bar_columns = |img: &Image| {
        (img.width / 2..img.width)
            .filter(|&x| {
                let (mut red, mut blue) = (0, 0);
                for y in 0..img.height {
                    let p = pixel(img, x, y).map(i32::from);
                    red += usize::from(p[0] > p[2] + 40);
                    blue += usize::from(p[2] > p[0] + 40);
                }
                red >= 30 && blue >= 30
            })
            .count()
    };
    let inked_corner = |img: &Image| {
        (0..img.width / 4)
            .flat_map(|x| (0..16).map(move |y| (x, y)))
            .filter(|&(x, y)| pixel(img, x, y) == [0, 0, 0])
            .count()
    };
    let mut doc = common::cheap_vortex_butterfly();
    doc["run"]["cycles"] = toml_edit::value(0.5);
    let strip_text = common::edited(&[("run.cycles", Some("0.25"))]);
    for (text, vortex) in [(doc.to_string(), true), (strip_text, false)] {
        let scene = common::scene(&text);
        let dir = temp_dir(if vortex {
            "legend-vortex"
        } else {
            "legend-strips"
        });
        let opts = frames::FrameOptions {
            out: dir.clone(),
            every: Some(1000),
            view: "oblique".into(),
            extent: None,
            colouring: Colouring::Pressure,
            width: 320,
            height: 240,
            renderer: Some(frames::RendererChoice::Cpu),
            vtk: false,
        };
        frames::dump(&scene, &opts).unwrap();
        let img = png_file::read(&dir.join("frame_000000.png")).unwrap();
        assert!(inked_corner(&img) > 40, "vortex {vortex}: no time written");
        let bar = bar_columns(&img);
        if vortex {
            assert!(bar >= 10, "no colour bar: {bar} columns run red to blue");
        } else {
            assert_eq!(bar, 0, "a strip frame got a bar");
        }
    }
}
