//! `flapsim check`: a scene validated and printed resolved.

use super::*;

/// The arguments of `flapsim check`.
#[derive(Debug, clap::Args)]
pub(crate) struct CheckArgs {
    /// Scene file.
    scene: PathBuf,
}

impl CheckArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        let CheckArgs { scene } = self;
        let s = Scene::load(&scene)?;
        let model = Model::from_scene(&s);
        // a closed pipe (`flapsim check s.toml | head`) is not an error of the scene
        let _ = writeln!(
            std::io::stdout(),
            "{}: valid\n{}",
            scene.display(),
            flapsim::sim::summary::resolved_toml(&s, &model)
        );
        for warning in model.lattice_warnings() {
            eprintln!("warning: {warning}");
        }
        Ok(())
    }
}
