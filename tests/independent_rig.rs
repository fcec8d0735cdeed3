//! The comparison on data nobody fitted flapsim to (issue 19): `tools/tethered_rig.py`, a
//! generator written in Python with numpy that shares no code with flapsim (its own strips,
//! point-mass inertia by finite differences, balance integrated by Runge-Kutta on the continuous
//! force, Gaussian noise), writes a tethered butterfly's measurement and the matching scene.
//!
//! - Its conventions are flapsim's: with no noise the true model matches it closely.
//! - The floor `compare` predicts (the fitted kinematics' and the force noise's together) is the
//!   error the true model actually leaves, within a factor 1.3 either way, on a grid of 12 rigs:
//!   marker noise 0.1 to 1 deg, force noise 1 to 5 %, wingbeat variation 0 to 5 %.
//!
//! The generator needs numpy: `tools/setup.sh` makes `.venv` with it (or set `FLAPSIM_PYTHON`).
//! Without it the tests say so and pass, except under CI (`CI=true`), where they fail.

mod common;

use std::path::{Path, PathBuf};

use common::{generate_rig as generate, rig_python as python, temp_dir};

fn temp(name: &str) -> PathBuf {
    temp_dir(&format!("rig-{name}"))
}

/// Each channel's (normalised error, kinematics floor, noise floor, floor) on a generated rig.
fn compare(sidecar: &Path, scene: &Path, fit: Option<&str>) -> Vec<(String, [f64; 4])> {
    if let Some(f) = fit {
        let text = std::fs::read_to_string(sidecar).unwrap();
        std::fs::write(sidecar, format!("{text}\n[fit]\nkinematics = \"{f}\"\n")).unwrap();
    }
    let m = flapsim::measure::spec::load(sidecar).unwrap();
    let s = flapsim::scene::Scene::load(scene).unwrap();
    let b = flapsim::compare::baseline(&s, &m).unwrap();
    eprintln!("{}", flapsim::compare::table(&b.comparison()));
    b.comparison()
        .channels
        .iter()
        .map(|c| {
            (
                c.channel.clone(),
                [
                    c.normalized_rms_error,
                    c.kinematics_floor,
                    c.force_noise_floor,
                    c.floor,
                ],
            )
        })
        .collect()
}

/// The generator's conventions (frames, signs, the balance's reading, the tare) are flapsim's:
/// on noise-free data of identical wingbeats, the true model driven by the periodic fit leaves
/// under 0.3 % in every channel (measured 0.1 %), and driven by the smoothing spline of 125
/// frames/s under 1 % (measured 0.2 to 0.5 %: the spline between frames).
#[test]
fn the_independent_generator_and_flapsim_agree_without_noise() {
    let Some(py) = python() else { return };
    for (fit, limit) in [("fourier", 0.003), ("spline", 0.01)] {
        let dir = temp(&format!("quiet-{fit}"));
        let (sidecar, scene) = generate(
            &py,
            &dir,
            &[
                "--marker-noise-deg",
                "0",
                "--force-noise",
                "0",
                "--variation",
                "0",
            ],
        );
        for (ch, [e, ..]) in compare(&sidecar, &scene, Some(fit)) {
            assert!(e < limit, "{fit}: {ch} error {e}");
        }
    }
}

/// Issue 19, item 2: the floor is right. On 12 rigs (marker noise 0.1, 0.5, 1 deg; force noise
/// 1 %, 5 %; wingbeat variation 0, 5 %), each channel's predicted floor lies within a factor
/// 1.3 of the error the true model leaves, in both directions.
#[test]
fn the_predicted_floor_is_the_error_the_true_model_leaves() {
    let Some(py) = python() else { return };
    let mut worst: f64 = 1.0;
    let mut seed = 100;
    for marker in ["0.1", "0.5", "1.0"] {
        for force in ["0.01", "0.05"] {
            for variation in ["0", "0.05"] {
                seed += 1;
                let label = format!("m{marker}-f{force}-v{variation}");
                let dir = temp(&label);
                let (sidecar, scene) = generate(
                    &py,
                    &dir,
                    &[
                        "--seed",
                        &seed.to_string(),
                        "--marker-noise-deg",
                        marker,
                        "--force-noise",
                        force,
                        "--variation",
                        variation,
                    ],
                );
                for (ch, [e, k, n, floor]) in compare(&sidecar, &scene, None) {
                    let ratio = floor / e;
                    eprintln!(
                        "{label} {ch}: error {e:.4}, floor {floor:.4} (kinematics {k:.4}, noise {n:.4}), ratio {ratio:.3}"
                    );
                    worst = worst.max(ratio).max(1.0 / ratio);
                    assert!(
                        (1.0 / 1.3..=1.3).contains(&ratio),
                        "{label} {ch}: floor {floor:.4} against the error {e:.4}"
                    );
                }
                let _ = std::fs::remove_dir_all(&dir);
            }
        }
    }
    eprintln!("the largest factor between floor and error: {worst:.3}");
}
