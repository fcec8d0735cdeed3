//! Vortex-method runs of the shipped scenes, their wall time split by stage.

use super::*;

/// One vortex-method run of a shipped scene, its wall time split by stage.
#[derive(Debug, Clone, Serialize)]
pub struct VortexRun {
    /// Scene name.
    pub case: String,
    /// Backend description.
    pub backend: String,
    /// Steps.
    pub steps: usize,
    /// Whole run, s.
    pub wall_s: f64,
    /// Per stage, summed over the steps, s.
    pub stages: crate::aero::vortex::StageTimings,
    /// Whether a mirror pair's wakes were convected from one wing's velocities.
    pub mirror_shortcut: bool,
    /// The treecode's opening angle, when the free wake went through it.
    pub far_field_theta: Option<f64>,
    /// The treecode's far-field expansion.
    pub far_field: FarField,
    /// The old wake's remeshing grid spacing, m, when rows past an age were remeshed
    /// particles (`[aero.vortex] particle_remesh_m`).
    pub particle_remesh_m: Option<f64>,
    /// The most sticks the remeshed old wake held at once.
    pub wake_sticks_peak: usize,
    /// The mean lift over the run, N.
    pub lift_mean_n: Option<f64>,
    /// What the treecode did over the run (a CPU backend with the treecode on).
    pub tree: Option<crate::induced::tree::TreeStats>,
    /// Why it did not run, if it did not.
    pub note: Option<String>,
}

/// The treecode's opening angle in the benchmark's treecode rows.
pub const TREECODE_THETA: f64 = 0.5;

/// What sets a vortex row apart from the scene as shipped, for tables and logs.
pub(super) fn run_label(run: &VortexRun) -> String {
    let mut label = String::new();
    if !run.mirror_shortcut {
        label.push_str(" (mirror shortcut off)");
    }
    if let Some(theta) = run.far_field_theta {
        label.push_str(&format!(" (treecode {theta})"));
    }
    if run.far_field == FarField::Cored {
        label.push_str(" (cored far field)");
    }
    if let Some(h) = run.particle_remesh_m {
        label.push_str(&format!(" (old wake remeshed at {} mm)", 1e3 * h));
    }
    label
}

/// Runs a shipped vortex scene on one backend (skipped with a note when the scene or the
/// backend is not available), with the mirror shortcut as given and the free wake through the
/// treecode at `far_field_theta` (direct sums for `None`).
pub(super) fn vortex_run(
    path: &str,
    backend: Backend,
    mirror_shortcut: bool,
    far_field_theta: Option<f64>,
) -> VortexRun {
    let mut row = VortexRun {
        case: path.into(),
        backend: backend.name().into(),
        steps: 0,
        wall_s: 0.0,
        stages: Default::default(),
        mirror_shortcut,
        far_field_theta,
        far_field: FarField::Singular,
        particle_remesh_m: None,
        wake_sticks_peak: 0,
        lift_mean_n: None,
        tree: None,
        note: None,
    };
    match crate::scene::Scene::load(std::path::Path::new(path)) {
        Ok(scene) => run_scene(scene, row),
        Err(e) => {
            row.note = Some(format!("skipped: {e}"));
            row
        }
    }
}

/// Runs `scene` as `row` describes it (its backend, mirror shortcut and opening angle), filling
/// in its timings.
fn run_scene(mut scene: crate::scene::Scene, mut row: VortexRun) -> VortexRun {
    let backend = match Backend::parse(&row.backend) {
        Some(b) => b,
        None => {
            row.note = Some(format!("skipped: unknown backend {}", row.backend));
            return row;
        }
    };
    let (mirror_shortcut, far_field_theta) = (row.mirror_shortcut, row.far_field_theta);
    if let Err(e) = Engine::new(backend) {
        row.note = Some(format!("skipped: {e}"));
        return row;
    }
    scene.backend = backend;
    scene.vortex_mirror_shortcut = mirror_shortcut;
    scene.vortex_far_field_theta = far_field_theta;
    scene.vortex_far_field = row.far_field;
    if row.case.ends_with(".toml") {
        row.case = scene.name.clone();
    }
    let model = crate::sim::Model::from_scene(&scene);
    let start = Instant::now();
    let out = crate::sim::run::run(&model, &scene, &mut |_| {});
    row.wall_s = start.elapsed().as_secs_f64();
    row.steps = out.steps;
    row.lift_mean_n = (!out.rows.is_empty())
        .then(|| out.rows.iter().map(|r| r.lift).sum::<f64>() / out.rows.len() as f64);
    if let Some(e) = &out.engine {
        row.backend = e.description.clone();
        row.stages = e.stages;
        row.tree = e.tree;
        row.wake_sticks_peak = e.wake_sticks_peak;
    }
    if let Some(e) = out.error {
        row.note = Some(format!("failed: {e}"));
    }
    row
}

/// The old wake's grid spacing in the profile's remeshed rows, m: four times the butterfly's
/// 1 mm wake core (docs/VORTEX.md, the remeshed old wake, for the choice).
pub(super) const PROFILE_REMESH_M: f64 = 4e-3;
/// The profile's remeshed rows keep this fraction of a wingbeat's rows as filaments (about
/// one mean chord of wake at the butterfly's 1 m/s and 6 Hz).
pub(super) const PROFILE_FILAMENT_WINGBEATS: f64 = 0.125;

/// How the profile's free wake is summed: the treecode with the singular or the cored far
/// field, or the singular one with the old wake remeshed (on a grid of 4 mm). The remeshed rows
/// take the singular far field: with the cored one the fine butterfly's lift moved 1.6 %
/// (docs/VORTEX.md, the old wake remeshed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProfileWalk {
    /// The treecode with the singular far field.
    Singular,
    /// The treecode with the cored far field.
    Cored,
    /// The singular far field with the old wake remeshed.
    Remeshed,
}

impl ProfileWalk {
    /// Every walk, in the profile's order.
    pub const ALL: [ProfileWalk; 3] = [
        ProfileWalk::Singular,
        ProfileWalk::Cored,
        ProfileWalk::Remeshed,
    ];
}

/// The profile of issue 23: the vortex butterfly (`scenes/butterfly_vortex.toml`, free wake
/// kept one wingbeat long, the treecode at [`TREECODE_THETA`], core 1 mm) at each `(strips,
/// steps a wingbeat)` for 1.1 wingbeats, so its last steps carry a full wake, with each of
/// `walks` ([`ProfileWalk`]); the stage timings (geometry, the engine and of it the wake's
/// convection, the solve, the loads, the wake's shedding, the remeshing) over the run and its
/// mean lift.
pub(super) fn profile_runs(
    resolutions: &[((usize, usize), Vec<ProfileWalk>)],
    log: &mut dyn FnMut(&str),
) -> Vec<VortexRun> {
    let path = std::path::Path::new("scenes/butterfly_vortex.toml");
    resolutions
        .iter()
        .flat_map(|(r, walks)| walks.iter().map(move |w| (*r, *w)))
        .map(|((strips, steps), walk)| {
            let row = VortexRun {
                case: format!("butterfly_vortex {strips} x {steps}"),
                backend: Backend::Cpu.name().into(),
                steps: 0,
                wall_s: 0.0,
                stages: Default::default(),
                mirror_shortcut: true,
                far_field_theta: Some(TREECODE_THETA),
                far_field: if walk == ProfileWalk::Cored {
                    FarField::Cored
                } else {
                    FarField::Singular
                },
                particle_remesh_m: (walk == ProfileWalk::Remeshed).then_some(PROFILE_REMESH_M),
                wake_sticks_peak: 0,
                lift_mean_n: None,
                tree: None,
                note: None,
            };
            let mut edits = vec![
                ("wing.strips", toml::Value::Integer(strips as i64)),
                ("run.dt_s", toml::Value::Float(1.0 / (6.0 * steps as f64))),
                ("run.cycles", toml::Value::Float(1.1)),
                ("aero.vortex.max_wake_rows", toml::Value::Integer(steps as i64)),
            ];
            if walk == ProfileWalk::Remeshed {
                let rows = (PROFILE_FILAMENT_WINGBEATS * steps as f64).round().max(1.0);
                edits.push(("aero.vortex.particle_after_rows", toml::Value::Integer(rows as i64)));
                edits.push(("aero.vortex.particle_remesh_m", toml::Value::Float(PROFILE_REMESH_M)));
            }
            let assignments: Vec<(&str, &toml::Value)> = edits.iter().map(|(p, v)| (*p, v)).collect();
            let run = match std::fs::read_to_string(path)
                .map_err(|e| e.to_string())
                .and_then(|src| {
                    crate::scene::edit::edited_scene(path, &src, &assignments)
                        .map_err(|e| e.to_string())
                }) {
                Ok((scene, _)) => run_scene(scene, row),
                Err(e) => VortexRun {
                    note: Some(format!("skipped: {e}")),
                    ..row
                },
            };
            let st = &run.stages;
            log(&format!(
                "profile {}{}: {} steps, {:.2} s: engine {:.2} s (convection {:.2} s), solve {:.2} s, loads {:.2} s, wake {:.2} s, remesh {:.2} s ({} sticks at most); treecode {:?}",
                run.case, run_label(&run), run.steps, run.wall_s, st.engine, st.engine_convection, st.solve, st.loads, st.wake, st.remesh, run.wake_sticks_peak, run.tree
            ));
            run
        })
        .collect()
}

pub(super) fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

/// The vortex cases of the settings: each scene on its backends, the mirror shortcut on and off,
/// the treecode off and on.
pub(super) fn vortex_runs(settings: &Settings, log: &mut dyn FnMut(&str)) -> Vec<VortexRun> {
    let mut vortex_runs = Vec::new();
    let cases = settings
        .vortex_cases
        .iter()
        .flat_map(|(path, backends)| backends.iter().map(move |b| (*path, *b, true, None)));
    let mirror = settings.mirror_case.iter().flat_map(|p| {
        [
            (*p, Backend::Cpu, true, None),
            (*p, Backend::Cpu, false, None),
        ]
    });
    let tree = settings.treecode_cases.iter().flat_map(|p| {
        [
            (*p, Backend::Cpu, true, None),
            (*p, Backend::Cpu, true, Some(TREECODE_THETA)),
        ]
    });
    for (path, backend, shortcut, theta) in cases.chain(mirror).chain(tree) {
        let run = vortex_run(path, backend, shortcut, theta);
        match (&run.note, run.wall_s) {
            (Some(n), _) => log(&format!("vortex {path} on {}: {n}", backend.name())),
            (None, w) => log(&format!(
                "vortex {}{} {:40} {} steps: {w:.3} s ({:.2} ms a step)",
                run.case,
                run_label(&run),
                run.backend,
                run.steps,
                1e3 * w / run.steps.max(1) as f64
            )),
        }
        vortex_runs.push(run);
    }
    vortex_runs
}

/// The profile's rows: per resolution and walk (singular or cored far field, or the old wake
/// remeshed) the stages' share of the run, the time a step, the remeshed wake's size and the
/// mean lift, with its difference from the singular far field's at that resolution (what the
/// cored expansion or the remeshing does to the figure).
pub(super) fn profile_table(runs: &[VortexRun]) -> String {
    let mut s = String::new();
    if runs.is_empty() {
        return s;
    }
    let walk = |r: &VortexRun| match (r.particle_remesh_m, r.far_field) {
        (Some(_), _) => "remeshed",
        (None, FarField::Cored) => "cored",
        (None, FarField::Singular) => "singular",
    };
    s.push_str(&format!(
        "profile of the vortex butterfly (free wake one wingbeat long, treecode {TREECODE_THETA}, 1.1 wingbeats; remeshed: singular far field, rows older than {} wingbeat as particles on a {} mm grid; s over the run; lift: the run's mean):\n  {:<28} {:<9} {:>6} {:>9} {:>9} {:>11} {:>8} {:>8} {:>8} {:>8} {:>9} {:>10} {:>12} {:>10} {:>11} {:>10}\n",
        PROFILE_FILAMENT_WINGBEATS,
        1e3 * PROFILE_REMESH_M,
        "case", "walk", "steps", "wall s", "engine", "convection", "solve", "loads", "wake", "remesh", "sticks", "ms/step", "near/direct", "cored/far", "lift mN", "vs singular"
    ));
    for r in runs {
        let label = walk(r);
        match &r.note {
            Some(n) => s.push_str(&format!("  {:<28} {label:<9} {n}\n", r.case)),
            None => {
                let st = &r.stages;
                let singular = runs
                    .iter()
                    .find(|o| o.case == r.case && walk(o) == "singular")
                    .and_then(|o| o.lift_mean_n);
                let versus = match (r.lift_mean_n, singular) {
                    (Some(l), Some(base)) if label != "singular" => {
                        format!("{:+.3} %", 100.0 * (l / base - 1.0))
                    }
                    _ => String::new(),
                };
                s.push_str(&format!(
                    "  {:<28} {label:<9} {:>6} {:>9.2} {:>9.2} {:>11.2} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>9} {:>10.2} {:>12.5} {:>10.3} {:>11.4} {:>10}\n",
                    r.case,
                    r.steps,
                    r.wall_s,
                    st.engine,
                    st.engine_convection,
                    st.solve,
                    st.loads,
                    st.wake,
                    st.remesh,
                    r.wake_sticks_peak,
                    1e3 * r.wall_s / r.steps.max(1) as f64,
                    r.tree.map_or(f64::NAN, |t| t.near_pairs as f64 / t.direct_pairs.max(1) as f64),
                    r.tree.map_or(f64::NAN, |t| t.cored_evaluations as f64 / t.far_evaluations.max(1) as f64),
                    r.lift_mean_n.map_or(f64::NAN, |l| 1e3 * l),
                    versus
                ));
            }
        }
    }
    s
}
