//! `flapsim run`: a scene run, its time series, manifest and plots.

use super::*;

/// The arguments of `flapsim run`.
#[derive(Debug, clap::Args)]
pub(crate) struct RunArgs {
    /// Scene file (default: the shipped butterfly, scenes/butterfly_senda.toml).
    scene: Option<PathBuf>,
    /// Output directory (default: out/<scene name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Never draw a progress bar.
    #[arg(long)]
    quiet: bool,
    /// Override the scene's induced-velocity backend (cpu-reference: the f64 twins).
    #[arg(long, value_enum)]
    backend: Option<options::BackendArg>,
}

impl RunArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        let RunArgs {
            scene,
            out,
            quiet,
            backend,
        } = self;
        run_command(scene.as_deref(), out, quiet, backend.map(Into::into))
    }
}

fn run_command(
    scene_path: Option<&Path>,
    out: Option<PathBuf>,
    quiet: bool,
    backend: Option<flapsim::induced::Backend>,
) -> Result<(), Failure> {
    let t0 = Instant::now();
    let mut scene = load_scene(scene_path)?;
    if let Some(b) = backend {
        scene.backend = b;
    }
    let load_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let model = Model::from_scene(&scene);
    let build_s = t1.elapsed().as_secs_f64();
    // the lattice's warnings before the run, so that a long run's user can stop it at once;
    // the manifest keeps them, and the end of the run repeats only the others
    let early_warnings = model.lattice_warnings();
    for warning in &early_warnings {
        eprintln!("warning: {warning}");
    }
    let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(&scene.name));
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("cannot create the output directory {}", out_dir.display()))
        .map_err(io_failure)?;
    let t2 = Instant::now();
    let mut bar = progress::Progress::new(!quiet);
    let result = run(&model, &scene, &mut |f| bar.update(f));
    bar.finish();
    let run_s = t2.elapsed().as_secs_f64();
    let t3 = Instant::now();
    let csv_path = out_dir.join("timeseries.csv");
    write_csv(&csv_path, &result.rows)
        .with_context(|| format!("cannot write {}", csv_path.display()))
        .map_err(io_failure)?;
    let mut files = vec!["timeseries.csv".to_string(), "manifest.json".to_string()];
    files.extend(
        flapsim::render::timeseries::write(&out_dir, &scene, &result.rows)
            .with_context(|| format!("cannot write the plots in {}", out_dir.display()))
            .map_err(io_failure)?,
    );
    if !model.lattices.is_empty() {
        files.extend(
            flapsim::output::write_element_csv(&out_dir, &result.rows, &model.lattices)
                .with_context(|| {
                    format!(
                        "cannot write the element pressures in {}",
                        out_dir.display()
                    )
                })
                .map_err(io_failure)?,
        );
    }
    let times = StageTimes {
        load_s,
        build_s,
        run_s,
        write_s: t3.elapsed().as_secs_f64(),
    };
    let manifest = Manifest::new(&scene, &result, times, files);
    let manifest_path = out_dir.join("manifest.json");
    manifest
        .write(&manifest_path)
        .with_context(|| format!("cannot write {}", manifest_path.display()))
        .map_err(io_failure)?;
    eprintln!(
        "{}: {} rows, {} steps, {:.3} s; wrote {} and {}",
        scene.name,
        result.rows.len(),
        result.steps,
        run_s,
        csv_path.display(),
        manifest_path.display()
    );
    for warning in manifest
        .warnings
        .iter()
        .filter(|w| !early_warnings.contains(w))
    {
        eprintln!("warning: {warning}");
    }
    match result.error {
        Some(e) => Err(Failure {
            code: EXIT_RUN_FAILED,
            error: anyhow::Error::new(e).context(format!(
                "run of {} stopped; the {} rows before the failure are in {}",
                scene.path.display(),
                result.rows.len(),
                csv_path.display()
            )),
        }),
        None => Ok(()),
    }
}
