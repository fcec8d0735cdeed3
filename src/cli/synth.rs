//! `flapsim synth`: a synthetic measurement through a rig.

use super::*;

/// The arguments of `flapsim synth`.
#[derive(Debug, clap::Args)]
pub(crate) struct SynthArgs {
    /// Scene file.
    scene: PathBuf,
    /// Output directory (kinematics.csv, forces.csv, measurement.toml).
    #[arg(long)]
    out: PathBuf,
    /// Wingbeats recorded.
    #[arg(long, default_value_t = 4.0)]
    wingbeats: f64,
    /// Marker noise on the angles, deg (uniform half-width).
    #[arg(long, default_value_t = 0.2)]
    angle_noise_deg: f64,
    /// Force noise, N (uniform half-width).
    #[arg(long, default_value_t = 2e-6)]
    force_noise_n: f64,
    /// Cycle-to-cycle variation of the flapping amplitude (fraction, uniform per wingbeat).
    #[arg(long, default_value_t = 0.0)]
    amplitude_variation: f64,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

impl SynthArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        let SynthArgs {
            scene,
            out,
            wingbeats,
            angle_noise_deg,
            force_noise_n,
            amplitude_variation,
            seed,
        } = self;
        let sc = Scene::load(&scene)?;
        let rig = flapsim::compare::synth::Rig::with_settings(
            wingbeats,
            angle_noise_deg,
            force_noise_n,
            amplitude_variation,
            seed,
        );
        let path = flapsim::compare::synth::synthesize(&sc, &rig, &out)
            .with_context(|| format!("cannot write the measurement in {}", out.display()))
            .map_err(io_failure)?;
        let _ = writeln!(std::io::stdout(), "wrote {}", path.display());
        Ok(())
    }
}
