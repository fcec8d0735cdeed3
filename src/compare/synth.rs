//! Synthetic measurements: the model, with whatever effects its scene turns on, written as a
//! measurement a rig would record: kinematics at a video rate with marker noise, balance channels
//! at the run's step through the balance resonance and the rig's filter, with force noise; seeded.
//! Used by the tests of the comparison and the diagnosis (data with a hidden effect), and by users.

use crate::measure::filter::{balance, filtfilt_lowpass};
use crate::scene::{RunMode, Scene};
use crate::sim::{Model, run::run};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// What the synthetic rig adds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rig {
    /// Wingbeats recorded.
    pub wingbeats: f64,
    /// Video frame rate of the kinematics, Hz.
    pub video_hz: f64,
    /// Marker noise on every angle, rad (uniform, this half-width).
    pub angle_noise: f64,
    /// Force noise, N (uniform, this half-width; moments get it times 1 cm).
    pub force_noise: f64,
    /// Balance resonance, Hz, and damping ratio.
    pub balance: Option<(f64, f64)>,
    /// The rig's zero-phase low-pass, Hz.
    pub lowpass_hz: Option<f64>,
    /// Cycle-to-cycle variation: each wingbeat's flapping amplitude scaled by `1 + v u`, `u`
    /// uniform in [-1, 1) per wingbeat (0: identical wingbeats).
    pub amplitude_variation: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for Rig {
    /// Seed 000's rig: 125 frames/s, a 52.3 Hz balance read through a 30 Hz filter.
    fn default() -> Self {
        Self {
            wingbeats: 4.0,
            video_hz: 125.0,
            angle_noise: 0.2f64.to_radians(),
            force_noise: 2e-6,
            balance: Some((52.3, 0.05)),
            lowpass_hz: Some(30.0),
            amplitude_variation: 0.0,
            seed: 1,
        }
    }
}

impl Rig {
    /// The seed's rig ([`Rig::default`]) with the settings `flapsim synth` takes, in the units
    /// it takes them (the marker noise in degrees).
    pub fn with_settings(
        wingbeats: f64,
        angle_noise_deg: f64,
        force_noise_n: f64,
        amplitude_variation: f64,
        seed: u64,
    ) -> Self {
        Rig {
            wingbeats,
            angle_noise: angle_noise_deg.to_radians(),
            force_noise: force_noise_n,
            amplitude_variation,
            seed,
            ..Rig::default()
        }
    }
}

/// Writes `kinematics.csv`, `forces.csv` and `measurement.toml` into `dir` from `scene` (run
/// tethered for `rig.wingbeats`); returns the sidecar's path.
pub fn synthesize(scene: &Scene, rig: &Rig, dir: &Path) -> std::io::Result<PathBuf> {
    let mut s = scene.clone();
    s.mode = RunMode::Tethered;
    s.duration_s = rig.wingbeats / s.frequency_hz;
    let mut noise = crate::rng::SplitMix64(rig.seed);
    if rig.amplitude_variation > 0.0 {
        // the flapping angle about its mean, scaled per wingbeat, as a spline through fine samples
        let period = 1.0 / s.frequency_hz;
        let per_cycle = 200;
        let scales: Vec<f64> = (0..rig.wingbeats.ceil() as usize + 1)
            .map(|_| 1.0 + rig.amplitude_variation * noise.symmetric())
            .collect();
        let beta = s.motions[crate::dynamics::winged::coordinate::BETA].clone();
        let mean = (0..per_cycle)
            .map(|i| beta.sample(period * i as f64 / per_cycle as f64).value)
            .sum::<f64>()
            / per_cycle as f64;
        let n = (s.duration_s / period * per_cycle as f64).ceil() as usize + per_cycle;
        let t: Vec<f64> = (0..=n)
            .map(|i| period * i as f64 / per_cycle as f64)
            .collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&ti| {
                mean + (beta.sample(ti).value - mean)
                    * scales[((ti / period) as usize).min(scales.len() - 1)]
            })
            .collect();
        s.motions[crate::dynamics::winged::coordinate::BETA] =
            crate::kinematics::Motion::Spline(crate::kinematics::CubicSpline::new(t, y, None));
    }
    let model = Model::from_scene(&s);
    let out = run(&model, &s, &mut |_| {});
    if let Some(e) = out.error {
        return Err(std::io::Error::other(format!("the model stopped: {e}")));
    }
    std::fs::create_dir_all(dir)?;
    let mut kin =
        String::from("t [s],theta_t [deg],theta_a [deg],beta [deg],eta [deg],theta [deg]\n");
    let frames = (s.duration_s * rig.video_hz).floor() as usize;
    for i in 0..=frames {
        let t = i as f64 / rig.video_hz;
        let (q, _, _) = model.prescribed(t);
        let _ = write!(kin, "{t}");
        for v in &q[2..] {
            let _ = write!(
                kin,
                ",{}",
                (v + rig.angle_noise * noise.symmetric()).to_degrees()
            );
        }
        kin.push('\n');
    }
    std::fs::write(dir.join("kinematics.csv"), kin)?;
    let rate = 1.0 / s.dt_s;
    let through = |v: Vec<f64>| {
        let v = match rig.balance {
            Some((f, z)) => balance(&v, rate, f, z),
            None => v,
        };
        match rig.lowpass_hz {
            Some(fc) => filtfilt_lowpass(&v, rate, fc, 1),
            None => v,
        }
    };
    let lift = through(out.rows.iter().map(|r| r.lift).collect());
    let drag = through(out.rows.iter().map(|r| r.drag).collect());
    let moment = through(out.rows.iter().map(|r| r.moment).collect());
    let mut f = String::from("t [s],lift [N],drag [N],moment [N m]\n");
    for (k, r) in out.rows.iter().enumerate() {
        let n = rig.force_noise;
        let _ = writeln!(
            f,
            "{},{},{},{}",
            r.t,
            lift[k] + n * noise.symmetric(),
            drag[k] + n * noise.symmetric(),
            moment[k] + 0.01 * n * noise.symmetric()
        );
    }
    std::fs::write(dir.join("forces.csv"), f)?;
    let mut spec = String::from(
        "[files]\nkinematics = \"kinematics.csv\"\nforces = \"forces.csv\"\n\n[instrument]\n",
    );
    if let Some(fc) = rig.lowpass_hz {
        let _ = writeln!(spec, "lowpass_hz = {fc}");
    }
    if let Some((fb, z)) = rig.balance {
        let _ = writeln!(spec, "balance_hz = {fb}\nbalance_damping = {z}");
    }
    let path = dir.join("measurement.toml");
    std::fs::write(&path, spec)?;
    Ok(path)
}
