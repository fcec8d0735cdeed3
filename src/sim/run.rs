//! The time loop: tethered runs (inverse dynamics at each output time) and free flight
//! (the thorax integrated, the joints prescribed), recorded row by row. A failure keeps every row
//! recorded before it.

use super::model::{AeroSummary, Model};
use crate::aero::vortex::VortexSolver;
use crate::dynamics::Integrator;
use crate::dynamics::integrate::{IntegrationError, dopri5_advance, rk4_step};
use crate::dynamics::solve::{self, SolveError};
use crate::induced::Engine;
use crate::scene::{RunMode, Scene};
use glam::DVec3;
use nalgebra::DVector;

/// Indices of the thorax coordinates (free in free flight).
pub const BASE: [usize; 3] = [0, 1, 2];
/// Indices of the joint coordinates (always prescribed here).
pub const JOINTS: [usize; 4] = [3, 4, 5, 6];

/// One recorded instant.
#[derive(Debug, Clone)]
pub struct Row {
    /// Time, s.
    pub t: f64,
    /// Generalized coordinates (SI).
    pub q: Vec<f64>,
    /// Rates.
    pub qd: Vec<f64>,
    /// Lift: tethered, the balance's reading along the lift direction; free, the aerodynamic
    /// force's lift component. N.
    pub lift: f64,
    /// Drag (along the air's motion), N.
    pub drag: f64,
    /// Pitching moment about the thorax reference point, positive nose up, N m.
    pub moment: f64,
    /// Per-wing loads and aerodynamic power.
    pub aero: AeroSummary,
    /// Generalized forces the muscles supply at `theta_a, beta, eta, theta` (both wings summed
    /// for the shared wing angles), N m.
    pub joint_torque: [f64; 4],
    /// Vortex method: pressure difference of every element (left wing first), Pa; empty for
    /// strip models.
    pub element_pressure: Vec<f64>,
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A coordinate or rate became NaN or infinite.
    #[error("the state became non-finite at t = {time:.6} s in coordinate `{coordinate}`")]
    NonFinite {
        /// Time, s.
        time: f64,
        /// Coordinate name (with `_dot` for a rate).
        coordinate: String,
    },
    /// The mass matrix could not be factored.
    #[error("at t = {time:.6} s: {source}")]
    Solve {
        /// Time, s.
        time: f64,
        /// The solver's error.
        source: SolveError,
    },
    /// The adaptive integrator failed.
    #[error("integrator failed: {0}")]
    Integrator(String),
    /// The vortex method's ring strengths or wing forces blew up.
    #[error(
        "at t = {time:.6} s the vortex solution diverged: {quantity} = {largest:.3e} above {bound:.3e}"
    )]
    Diverged {
        /// Time, s.
        time: f64,
        /// What passed its bound, with its unit (`|Gamma| [m^2/s]`, `|wing force| [N]`).
        quantity: &'static str,
        /// Its largest value.
        largest: f64,
        /// The bound it passed.
        bound: f64,
    },
    /// The induced-velocity engine failed (and could not fall back).
    #[error("at t = {time:.6} s the induced-velocity engine failed: {source}")]
    Engine {
        /// Time, s.
        time: f64,
        /// The engine's error.
        source: crate::induced::EngineError,
    },
}

impl SimError {
    /// The vortex solution's divergence found at time `time`.
    fn diverged(time: f64, d: crate::aero::vortex::Divergence) -> Self {
        SimError::Diverged {
            time,
            quantity: d.quantity,
            largest: d.largest,
            bound: d.bound,
        }
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// Recorded rows (all of them up to a failure).
    pub rows: Vec<Row>,
    /// Integration or evaluation steps taken.
    pub steps: usize,
    /// Why it stopped early, if it did.
    pub error: Option<SimError>,
    /// The induced-velocity engine used (`None` for strip models) and its adapter.
    pub engine: Option<EngineInfo>,
}

impl RunOutput {
    /// A run that failed before its first step: no rows, no engine.
    fn failed_at_start(error: SimError) -> Self {
        RunOutput {
            rows: Vec::new(),
            steps: 0,
            error: Some(error),
            engine: None,
        }
    }
}

/// Which engine a run used.
#[derive(Debug, Clone)]
pub struct EngineInfo {
    /// Description (`cpu-fast (avx512, f32)`, `gpu (<adapter>, ...)`).
    pub description: String,
    /// Adapter name and type when a GPU evaluated.
    pub adapter: Option<(String, String)>,
    /// Fallback warnings of the engine, then the lattice's (`VortexSolver::lattice_warnings`).
    pub warnings: Vec<String>,
    /// Wall time per stage of the vortex method.
    pub stages: crate::aero::vortex::StageTimings,
    /// What the free wake's treecode did, when it was on and a CPU backend evaluated.
    pub tree: Option<crate::induced::tree::TreeStats>,
}

/// Directions in which the balance's (or the aerodynamic) force is read: lift is normal to the
/// air's motion in the vertical plane, pointing up; drag is along the air's motion.
pub fn lift_drag_axes(air_velocity: DVec3) -> (DVec3, DVec3) {
    let d = if air_velocity.length() > 0.0 {
        air_velocity.normalize()
    } else {
        DVec3::NEG_X
    };
    let up = DVec3::Z - DVec3::Z.dot(d) * d;
    (up.normalize_or(DVec3::Z), d)
}

/// Runs a scene's model. `progress` is called with the fraction done.
pub fn run(model: &Model, scene: &Scene, progress: &mut dyn FnMut(f64)) -> RunOutput {
    run_observed(model, scene, progress, None)
}

/// What an observer sees of one time step: the state after the loads are solved and before the
/// wake is shed and convected (so the wake shown is the one the loads saw).
pub struct StepView<'a> {
    /// Step index.
    pub step: usize,
    /// Time, s.
    pub t: f64,
    /// Generalized coordinates.
    pub q: &'a [f64],
    /// Body poses.
    pub states: &'a [crate::dynamics::BodyState],
    /// Wing frames (left first).
    pub frames: &'a [crate::aero::vortex::WingFrame],
    /// The vortex solver (lattices, ring strengths, wakes); `None` for strip models.
    pub vortex: Option<&'a VortexSolver>,
    /// Element pressure differences (left wing first), Pa; empty for strip models.
    pub element_pressure: &'a [f64],
}

/// [`run`] with an observer called at every step (frame dumps).
pub fn run_observed(
    model: &Model,
    scene: &Scene,
    progress: &mut dyn FnMut(f64),
    observer: Option<&mut dyn FnMut(&StepView)>,
) -> RunOutput {
    match scene.mode {
        RunMode::Tethered => run_tethered(model, scene, progress, observer),
        RunMode::Free => run_free(model, scene, progress, observer),
    }
}

fn step_count(scene: &Scene) -> usize {
    (scene.duration_s / scene.dt_s - 1e-9).ceil() as usize
}

/// The vortex solver of a model that uses the vortex method, on the scene's backend.
fn start_vortex(model: &Model, scene: &Scene) -> Result<Option<VortexSolver>, SimError> {
    match model.vortex {
        None => Ok(None),
        Some(_) => {
            let engine = Engine::new(scene.backend)
                .map_err(|source| SimError::Engine { time: 0.0, source })?;
            Ok(model.vortex_solver(engine).map(|mut v| {
                v.set_mirror_shortcut(scene.vortex_mirror_shortcut);
                v.set_far_field_theta(scene.vortex_far_field_theta);
                v.set_relative_closure(
                    scene.vortex_trailing_edge_closure
                        == crate::aero::vortex::TrailingEdgeClosure::QuarterRelativeStep,
                );
                v
            }))
        }
    }
}

/// What the run's manifest says about the engine.
fn engine_info(v: &Option<VortexSolver>) -> Option<EngineInfo> {
    v.as_ref().map(|v| EngineInfo {
        description: v.engine().describe(),
        adapter: v.engine().adapter(),
        warnings: v
            .engine()
            .warnings
            .iter()
            .cloned()
            .chain(v.lattice_warnings())
            .collect(),
        stages: v.timings,
        tree: Some(v.tree_stats()).filter(|t| t.direct_pairs > 0),
    })
}

fn run_tethered(
    model: &Model,
    scene: &Scene,
    progress: &mut dyn FnMut(f64),
    mut observer: Option<&mut dyn FnMut(&StepView)>,
) -> RunOutput {
    let mb = &model.multibody;
    let n_steps = step_count(scene);
    let (lift_dir, drag_dir) = lift_drag_axes(model.flow.air_velocity_world);
    let air = model.flow.air_velocity_world;
    let mut vortex = match start_vortex(model, scene) {
        Ok(v) => v,
        Err(error) => return RunOutput::failed_at_start(error),
    };

    // a tared balance reads zero with the animal at rest in its t = 0 posture, in still air
    let tare = if scene.tare {
        let (q0, _, _) = model.prescribed(0.0);
        let zero = vec![0.0; mb.dof()];
        let states = mb.body_states(&q0, &zero);
        -mb.inverse_dynamics(&states, &zero, &zero, &[])
    } else {
        DVector::zeros(mb.dof())
    };
    let mut rows = Vec::new();
    for i in 0..=n_steps {
        let t = (i as f64 * scene.dt_s).min(scene.duration_s);
        let (q, qd, qdd) = model.prescribed(t);
        let states = mb.body_states(&q, &qd);
        let mut eval = model.evaluate_aero(&states, &qd);
        let frames = model.wing_frames(&states);
        let mut element_pressure = Vec::new();
        if let Some(v) = vortex.as_mut() {
            v.set_deformation(model.deformation(t));
            match v.solve(&frames, air, scene.dt_s) {
                Ok(loads) => {
                    if let Some(d) = v.divergence(&frames, air) {
                        let error = Some(SimError::diverged(t, d));
                        return RunOutput {
                            rows,
                            steps: i,
                            error,
                            engine: engine_info(&vortex),
                        };
                    }
                    model.add_vortex_loads(&states, &mut eval, &loads);
                    element_pressure = loads.element_pressure.concat();
                }
                Err(source) => {
                    let error = Some(SimError::Engine { time: t, source });
                    return RunOutput {
                        rows,
                        steps: i,
                        error,
                        engine: engine_info(&vortex),
                    };
                }
            }
        }
        if let Some(obs) = observer.as_mut() {
            obs(&StepView {
                step: i,
                t,
                q: &q,
                states: &states,
                frames: &frames,
                vortex: vortex.as_ref(),
                element_pressure: &element_pressure,
            });
        }
        let tau = solve::inverse_dynamics(mb, &states, &qd, &qdd, &eval.loads);
        if let Some(e) = non_finite(mb, t, &q, &qd).or_else(|| check_vec(t, &tau, "balance")) {
            return RunOutput {
                rows,
                steps: i,
                error: Some(e),
                engine: engine_info(&vortex),
            };
        }
        if i % scene.output_every == 0 || i == n_steps {
            // the balance feels the opposite of what the tether gives the animal
            let reading = -(&tau) - &tare;
            let force = DVec3::new(reading[0], 0.0, reading[1]);
            let summary = model.summarize(&states, &eval, &DVector::from_column_slice(&qdd));
            rows.push(Row {
                t,
                lift: force.dot(lift_dir),
                drag: force.dot(drag_dir),
                moment: reading[2],
                joint_torque: JOINTS.map(|j| tau[j]),
                q,
                qd,
                aero: summary,
                element_pressure,
            });
        }
        // shed the trailing-edge circulation and convect the wake to the next step
        if i < n_steps
            && let Some(v) = vortex.as_mut()
            && let Err(source) = v.shed(&frames, air, scene.dt_s)
        {
            let error = Some(SimError::Engine { time: t, source });
            return RunOutput {
                rows,
                steps: i + 1,
                error,
                engine: engine_info(&vortex),
            };
        }
        progress(i as f64 / n_steps as f64);
    }
    RunOutput {
        rows,
        steps: n_steps + 1,
        error: None,
        engine: engine_info(&vortex),
    }
}

fn check_vec(t: f64, v: &DVector<f64>, what: &str) -> Option<SimError> {
    v.iter()
        .position(|x| !x.is_finite())
        .map(|i| SimError::NonFinite {
            time: t,
            coordinate: format!("{what}[{i}]"),
        })
}

fn non_finite(mb: &crate::dynamics::Multibody, t: f64, q: &[f64], qd: &[f64]) -> Option<SimError> {
    let bad = |v: &[f64], suffix: &str| {
        v.iter()
            .position(|x| !x.is_finite())
            .map(|i| SimError::NonFinite {
                time: t,
                coordinate: format!("{}{suffix}", mb.coordinate_names[i]),
            })
    };
    bad(q, "").or_else(|| bad(qd, "_dot"))
}

/// Free-flight state: `[x, z, theta_t, x', z', theta_t']`; assembles the full `(q, q', q'')`
/// with the joints prescribed and solves the thorax accelerations and the joint torques.
pub struct FreeFlight<'a> {
    /// The model.
    pub model: &'a Model,
    /// Coordinates integrated (the others prescribed).
    pub free: Vec<usize>,
    /// Vortex method: the element loads of the step's start, held over the step (the wake is
    /// stepped once per time step, so the integrator's stages reuse them; loose coupling).
    pub held: Option<HeldLoads>,
    /// The delayed, sampled pitch controller moving a joint's stroke centre (`[control]`).
    pub control: Option<crate::flight::control::Controller>,
    /// Passive joints (each also in `free`): their springs' generalized force
    /// `-k (q - rest) - c q'`.
    pub springs: Vec<(usize, crate::scene::PassiveJoint)>,
}

/// Loads computed once per step and held while the integrator advances.
#[derive(Debug, Clone, Default)]
pub struct HeldLoads {
    /// Wrenches on the tree bodies.
    pub wrenches: Vec<crate::dynamics::Wrench>,
    /// The element loads behind them (for the per-wing outputs).
    pub elements: Vec<crate::sim::model::ElementLoad>,
    /// Element pressures, for the outputs.
    pub pressure: Vec<f64>,
}

/// The solved state at one instant.
pub struct Evaluated {
    /// Full q.
    pub q: Vec<f64>,
    /// Full q'.
    pub qd: Vec<f64>,
    /// Accelerations and generalized forces.
    pub acc: solve::Accelerations,
    /// Summary of the aerodynamic loads.
    pub aero: AeroSummary,
    /// Generalized force of the air, `Q_aero - A q'' - b` (its `theta_t` entry is the pitching
    /// moment about the thorax point, nose up).
    pub air_generalized: DVector<f64>,
}

impl FreeFlight<'_> {
    /// Full state at time `t` from the integrated part `y = [q_free, q'_free]`.
    pub fn evaluate(&self, t: f64, y: &[f64]) -> Result<Evaluated, SimError> {
        let m = self.model;
        let (mut q, mut qd, mut qdd_p) = m.prescribed(t);
        if let Some(c) = &self.control {
            let j = c.settings.joint;
            let (v, r, a) = c.offset(t);
            q[j] += v;
            qd[j] += r;
            qdd_p[j] += a;
        }
        let k = self.free.len();
        for (a, &i) in self.free.iter().enumerate() {
            q[i] = y[a];
            qd[i] = y[k + a];
        }
        let states = m.multibody.body_states(&q, &qd);
        let mut eval = m.evaluate_aero(&states, &qd);
        if let Some(h) = &self.held {
            for (w, extra) in eval.loads.wrenches.iter_mut().zip(&h.wrenches) {
                w.force_world += extra.force_world;
                w.moment_origin_world += extra.moment_origin_world;
            }
            eval.element_loads.extend_from_slice(&h.elements);
            eval.loads.aero = m
                .multibody
                .generalized_forces(&states, &eval.loads.wrenches);
        }
        let acc = solve::solve_accelerations(
            &m.multibody,
            &states,
            &qd,
            &qdd_p,
            &self.free,
            &self
                .free
                .iter()
                .map(|i| {
                    self.springs
                        .iter()
                        .find(|(j, _)| j == i)
                        .map_or(0.0, |(j, p)| {
                            -p.stiffness * (q[*j] - p.rest) - p.damping * qd[*j]
                        })
                })
                .collect::<Vec<f64>>(),
            &eval.loads,
        )
        .map_err(|source| SimError::Solve { time: t, source })?;
        let aero = m.summarize(&states, &eval, &acc.qdd);
        let l = &eval.loads;
        let air_generalized = &l.aero - &l.added_mass * &acc.qdd - &l.added_mass_bias;
        Ok(Evaluated {
            q,
            qd,
            acc,
            aero,
            air_generalized,
        })
    }

    /// `dy/dt`.
    pub fn derivative(&self, t: f64, y: &[f64]) -> Result<Vec<f64>, SimError> {
        let e = self.evaluate(t, y)?;
        let k = self.free.len();
        let mut d = vec![0.0; 2 * k];
        for (a, &i) in self.free.iter().enumerate() {
            d[a] = e.qd[i];
            d[k + a] = e.acc.qdd[i];
        }
        if let Some(i) = d.iter().position(|v| !v.is_finite()) {
            let name = &self.model.multibody.coordinate_names[self.free[i % k]];
            return Err(SimError::NonFinite {
                time: t,
                coordinate: format!("{name}{}", if i < k { "_dot" } else { "_ddot" }),
            });
        }
        Ok(d)
    }
}

/// Integrates `y` from `t0` to `t1` with the scene's integrator.
pub fn advance(
    ff: &FreeFlight,
    integrator: Integrator,
    t0: f64,
    t1: f64,
    y: &mut Vec<f64>,
    h_adaptive: &mut f64,
) -> Result<usize, SimError> {
    let mut f = |t: f64, y: &[f64]| ff.derivative(t, y);
    match integrator {
        Integrator::Rk4 => {
            *y = rk4_step(&mut f, t0, y, t1 - t0)?;
            Ok(1)
        }
        Integrator::Adaptive { rtol, atol } => {
            dopri5_advance(&mut f, t0, t1, y, h_adaptive, rtol, atol).map_err(|e| match e {
                IntegrationError::Rhs(e) => e,
                other => SimError::Integrator(other.to_string()),
            })
        }
    }
}

/// The thorax state a free flight starts from, `[x, z, theta_t, x', z', theta_t']` (SI): the
/// scene's `run.initial` where given, else the kinematics at t = 0.
pub fn initial_thorax_state(model: &Model, scene: &Scene) -> [f64; 6] {
    let (q0, qd0, _) = model.prescribed(0.0);
    let mut s = [q0[0], q0[1], q0[2], qd0[0], qd0[1], qd0[2]];
    for (slot, init) in s.iter_mut().zip(scene.initial) {
        if let Some(v) = init {
            *slot = v;
        }
    }
    s
}

fn run_free(
    model: &Model,
    scene: &Scene,
    progress: &mut dyn FnMut(f64),
    mut observer: Option<&mut dyn FnMut(&StepView)>,
) -> RunOutput {
    let mut ff = FreeFlight {
        model,
        free: BASE
            .iter()
            .copied()
            .chain(scene.passive.iter().map(|(i, _)| *i))
            .collect(),
        held: None,
        control: scene.control.map(crate::flight::control::Controller::new),
        springs: scene.passive.clone(),
    };
    let k_free = ff.free.len();
    let air = model.flow.air_velocity_world;
    let mut vortex = match start_vortex(model, scene) {
        Ok(v) => v,
        Err(error) => return RunOutput::failed_at_start(error),
    };

    let (q0, _, _) = model.prescribed(0.0);
    let thorax = initial_thorax_state(model, scene);
    // y = [q_free, q'_free]: the thorax, then the passive joints (at their start, not moving)
    let mut y: Vec<f64> = ff
        .free
        .iter()
        .map(|&i| if i < 3 { thorax[i] } else { q0[i] })
        .chain(
            ff.free
                .iter()
                .map(|&i| if i < 3 { thorax[3 + i] } else { 0.0 }),
        )
        .collect();
    let (lift_dir, drag_dir) = lift_drag_axes(model.flow.air_velocity_world);
    let n_steps = step_count(scene);
    let mut rows = Vec::new();
    let mut steps = 0;
    let mut h = scene.dt_s;
    let mut t = 0.0;
    for i in 0..=n_steps {
        if i > 0 {
            // the controller senses the body at the step's start (it samples every Ts)
            if let Some(c) = ff.control.as_mut() {
                c.sense(t, y[2], y[k_free + 2]);
            }
            let t1 = (i as f64 * scene.dt_s).min(scene.duration_s);
            match advance(&ff, scene.integrator, t, t1, &mut y, &mut h) {
                Ok(s) => steps += s,
                Err(e) => {
                    return RunOutput {
                        rows,
                        steps,
                        error: Some(e),
                        engine: engine_info(&vortex),
                    };
                }
            }
            t = t1;
        }
        // the vortex method at this step's start state: solve, hold the loads, shed
        if vortex.is_some() || observer.is_some() {
            let (mut q, mut qd, _) = model.prescribed(t);
            if let Some(c) = &ff.control {
                let (v, r, _) = c.offset(t);
                q[c.settings.joint] += v;
                qd[c.settings.joint] += r;
            }
            for (a, &k) in ff.free.iter().enumerate() {
                q[k] = y[a];
                qd[k] = y[k_free + a];
            }
            let states = model.multibody.body_states(&q, &qd);
            let frames = model.wing_frames(&states);
            let mut solved = Ok(());
            if let Some(v) = vortex.as_mut() {
                v.set_deformation(model.deformation(t));
                solved = v.solve(&frames, air, scene.dt_s).map(|loads| {
                    let mut eval = model.evaluate_aero(&states, &qd);
                    let strip_wrenches = eval.loads.wrenches.clone();
                    let before = eval.element_loads.len();
                    model.add_vortex_loads(&states, &mut eval, &loads);
                    let wrenches = eval
                        .loads
                        .wrenches
                        .iter()
                        .zip(&strip_wrenches)
                        .map(|(a, b)| crate::dynamics::Wrench {
                            force_world: a.force_world - b.force_world,
                            moment_origin_world: a.moment_origin_world - b.moment_origin_world,
                        })
                        .collect();
                    ff.held = Some(HeldLoads {
                        wrenches,
                        elements: eval.element_loads[before..].to_vec(),
                        pressure: loads.element_pressure.concat(),
                    });
                });
            }
            if solved.is_ok()
                && let Some(obs) = observer.as_mut()
            {
                obs(&StepView {
                    step: i,
                    t,
                    q: &q,
                    states: &states,
                    frames: &frames,
                    vortex: vortex.as_ref(),
                    element_pressure: ff.held.as_ref().map_or(&[], |h| &h.pressure),
                });
            }
            if let Some(v) = vortex.as_mut() {
                let solved = solved.and_then(|()| {
                    if i < n_steps {
                        v.shed(&frames, air, scene.dt_s)
                    } else {
                        Ok(())
                    }
                });
                if solved.is_ok()
                    && let Some(d) = v.divergence(&frames, air)
                {
                    let error = Some(SimError::diverged(t, d));
                    return RunOutput {
                        rows,
                        steps,
                        error,
                        engine: engine_info(&vortex),
                    };
                }
                if let Err(source) = solved {
                    return RunOutput {
                        rows,
                        steps,
                        error: Some(SimError::Engine { time: t, source }),
                        engine: engine_info(&vortex),
                    };
                }
            }
        }
        if i % scene.output_every != 0 && i != n_steps {
            progress(i as f64 / n_steps as f64);
            continue;
        }
        let e = match ff.evaluate(t, &y) {
            Ok(e) => e,
            Err(err) => {
                return RunOutput {
                    rows,
                    steps,
                    error: Some(err),
                    engine: None,
                };
            }
        };
        if let Some(err) = non_finite(&model.multibody, t, &e.q, &e.qd) {
            return RunOutput {
                rows,
                steps,
                error: Some(err),
                engine: None,
            };
        }
        rows.push(Row {
            t,
            lift: e.aero.total_force.dot(lift_dir),
            drag: e.aero.total_force.dot(drag_dir),
            moment: e.air_generalized[2],
            joint_torque: JOINTS.map(|j| e.acc.tau[j]),
            q: e.q,
            qd: e.qd,
            aero: e.aero,
            element_pressure: ff
                .held
                .as_ref()
                .map_or_else(Vec::new, |h| h.pressure.clone()),
        });
        progress(i as f64 / n_steps as f64);
    }
    RunOutput {
        rows,
        steps,
        error: None,
        engine: engine_info(&vortex),
    }
}
