//! Validation of a deserialised scene file into a [`Scene`] in SI units: every number checked
//! against its range, every error located in the source.

use super::*;
use crate::aero::{QuasiSteady, SimpleMethod, StripModel, TranslationalFit};
use crate::geometry::StripSpacing;
use crate::kinematics::CubicSpline;
use error::ErrorContext;
use schema::{FourierFile, MotionFile, OscillatorFile, SceneFile, SplineFile};

/// Names of the generalized coordinates in scene order; the first two are lengths.
use crate::dynamics::winged::COORDINATES as COORDS;

/// Checks a number is finite and within `[lo, hi]` (`lo_open`: strictly above `lo`).
fn check(
    ctx: &ErrorContext,
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    lo_open: bool,
) -> Result<f64, SceneError> {
    let lo_ok = if lo_open { v > lo } else { v >= lo };
    if !v.is_finite() || !lo_ok || v > hi {
        let range = match (lo_open, hi.is_finite()) {
            (true, true) => format!("in ({lo}, {hi}]"),
            (false, true) => format!("in [{lo}, {hi}]"),
            (true, false) => format!("greater than {lo}"),
            (false, false) => format!("at least {lo}"),
        };
        return Err(ctx.field(field, format!("got {v}, expected a finite number {range}")));
    }
    Ok(v)
}

fn positive(ctx: &ErrorContext, field: &str, v: f64) -> Result<f64, SceneError> {
    check(ctx, field, v, 0.0, f64::INFINITY, true)
}

/// Bounds past which a value cannot describe a flapping animal or vehicle in air or water (the
/// scene is rejected instead of running into a non-finite state): generous by orders of
/// magnitude, so that no real insect, bird, bat or MAV, nor any scaled test case, is near them.
mod limits {
    /// A mass, kg (the heaviest flying bird is about 20 kg).
    pub(super) const MASS_KG: f64 = 1e3;
    /// A length, m (the 2-D validation cases are strips 1000 chords long, in chords).
    pub(super) const LENGTH_M: f64 = 1e5;
    /// The fluid's density, kg/m^3 (water is 1000).
    pub(super) const DENSITY_KG_M3: f64 = 2e3;
    /// A wingbeat frequency, Hz (the fastest insects beat about 1 kHz).
    pub(super) const FREQUENCY_HZ: f64 = 1e5;
    /// A flow speed, m/s.
    pub(super) const SPEED_M_S: f64 = 1e3;
    /// Each component of gravity, m/s^2.
    pub(super) const GRAVITY_M_S2: f64 = 1e3;
    /// A run's duration, s.
    pub(super) const DURATION_S: f64 = 1e6;
    /// A run's number of time steps.
    pub(super) const STEPS: f64 = 1e9;
}

/// A value that must be positive and at most `hi` ([`limits`]).
fn physical(ctx: &ErrorContext, field: &str, v: f64, hi: f64) -> Result<f64, SceneError> {
    check(ctx, field, v, 0.0, hi, true)
}

fn finite3(ctx: &ErrorContext, field: &str, v: [f64; 3]) -> Result<DVec3, SceneError> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err(ctx.field(field, format!("got {v:?}, expected three finite numbers")));
    }
    Ok(DVec3::from_array(v))
}

fn finite_all(ctx: &ErrorContext, field: &str, v: &[f64]) -> Result<(), SceneError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(ctx.field(
            field,
            format!("entry {i} is {}, expected a finite number", v[i]),
        )),
        None => Ok(()),
    }
}

pub(super) fn build(ctx: &ErrorContext, f: SceneFile, hash: String) -> Result<Scene, SceneError> {
    let (thorax, thorax_com, abdomen, abdomen_hinge) = build_bodies(ctx, &f)?;
    let wing = build_wing(ctx, &f, &thorax)?;
    let frequency_hz = physical(
        ctx,
        "kinematics.frequency_hz",
        f.kinematics.frequency_hz,
        limits::FREQUENCY_HZ,
    )?;
    let (motions, passive) = build_kinematics(ctx, &f, wing.mirror, frequency_hz)?;
    let (speed, dir, density, gravity) = build_flow(ctx, &f)?;
    let aero = build_aero(ctx, &f)?;
    let effects = build_effects(ctx, &f, &aero)?;
    let mut config = crate::aero::effects::ModelConfig {
        added_mass: false,
        vortex: build_vortex(ctx, &f, density)?,
        inflow: None,
        leading_edge_vortex: None,
    };
    for e in &effects {
        e.effect.configure(&mut config, e.on, e.values());
    }
    if let Some(v) = &config.vortex
        && !v.trailing_legs
        && v.particle_after_rows.is_some()
    {
        return Err(ctx.field(
            "aero.vortex.particle_after_rows",
            "vortex particles are 3-D, and with aero.effects.tip_vortex_downwash = false the wings \
             are 2-D strips: leave particle_after_rows out (max_wake_rows bounds the wake)",
        ));
    }

    let RunSettings {
        mode,
        duration_s,
        dt_s,
        integrator,
        backend,
        initial,
    } = build_run(ctx, &f, frequency_hz)?;
    let trim = f.trim.as_ref().map(|t| build_trim(ctx, t)).transpose()?;
    let control = match &f.control {
        Some(c) if c.on => Some(build_control(ctx, c, frequency_hz, mode, dt_s)?),
        _ => None,
    };
    if let Some(c) = &control
        && passive.iter().any(|(i, _)| *i == c.joint)
    {
        return Err(ctx.field(
            "control.joint",
            format!(
                "`{}` is passive: the controller moves the mean of a prescribed joint",
                COORDS[c.joint]
            ),
        ));
    }

    let vortex_far_field_theta = match f.aero.vortex.as_ref().and_then(|v| v.far_field_theta) {
        Some(t) if !(t > 0.0 && t < 1.0) => {
            return Err(ctx.field(
                "aero.vortex.far_field_theta",
                format!("got {t}, expected an opening angle between 0 and 1 (exclusive), e.g. 0.4"),
            ));
        }
        other => other,
    };
    let vortex_trailing_edge_closure = build_trailing_edge_closure(ctx, &f, speed)?;
    let vortex_far_field = build_far_field(ctx, &f, vortex_far_field_theta)?;
    Ok(Scene {
        path: ctx.file.to_path_buf(),
        hash,
        name: f.name.clone().unwrap_or_else(|| {
            ctx.file
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned())
        }),
        thorax,
        thorax_com,
        abdomen,
        abdomen_hinge,
        wing,
        frequency_hz,
        motions,
        air_velocity: dir.normalize() * speed,
        density,
        gravity,
        aero,
        added_mass: config.added_mass,
        vortex: config.vortex,
        inflow: config.inflow,
        leading_edge_vortex: config.leading_edge_vortex,
        vortex_mirror_shortcut: f
            .aero
            .vortex
            .as_ref()
            .and_then(|v| v.mirror_shortcut)
            .unwrap_or(true),
        vortex_far_field_theta,
        vortex_far_field,
        vortex_trailing_edge_closure,
        effects,
        mode,
        duration_s,
        dt_s,
        integrator,
        backend,
        output_every: f.run.output_every as usize,
        tare: f.run.tare,
        initial,
        trim,
        passive,
        control,
    })
}

/// The thorax, its centre of mass, the abdomen (massless when absent) and its hinge.
fn build_bodies(
    ctx: &ErrorContext,
    f: &SceneFile,
) -> Result<(EllipsoidBody, DVec3, EllipsoidBody, DVec3), SceneError> {
    let thorax = EllipsoidBody {
        mass_kg: physical(
            ctx,
            "body.thorax.mass_kg",
            f.body.thorax.mass_kg,
            limits::MASS_KG,
        )?,
        length_m: physical(
            ctx,
            "body.thorax.length_m",
            f.body.thorax.length_m,
            limits::LENGTH_M,
        )?,
        width_m: physical(
            ctx,
            "body.thorax.width_m",
            f.body.thorax.width_m,
            limits::LENGTH_M,
        )?,
    };
    let thorax_com = finite3(ctx, "body.thorax.com_offset_m", f.body.thorax.com_offset_m)?;
    let (abdomen, abdomen_hinge) = match &f.body.abdomen {
        Some(a) => (
            EllipsoidBody {
                mass_kg: physical(ctx, "body.abdomen.mass_kg", a.mass_kg, limits::MASS_KG)?,
                length_m: physical(ctx, "body.abdomen.length_m", a.length_m, limits::LENGTH_M)?,
                width_m: physical(ctx, "body.abdomen.width_m", a.width_m, limits::LENGTH_M)?,
            },
            match a.hinge_m {
                Some(h) => finite3(ctx, "body.abdomen.hinge_m", h)?,
                None => DVec3::new(-0.5 * thorax.length_m, 0.0, 0.0),
            },
        ),
        None => (
            EllipsoidBody {
                mass_kg: 0.0,
                length_m: 0.0,
                width_m: 0.0,
            },
            DVec3::new(-0.5 * thorax.length_m, 0.0, 0.0),
        ),
    };
    Ok((thorax, thorax_com, abdomen, abdomen_hinge))
}

/// The passive joints of a scene: coordinate index and spring.
type PassiveJoints = Vec<(usize, crate::scene::PassiveJoint)>;

/// The motion of each of the seven coordinates, and the passive joints among them.
fn build_kinematics(
    ctx: &ErrorContext,
    f: &SceneFile,
    mirror: bool,
    frequency_hz: f64,
) -> Result<(Vec<Motion>, PassiveJoints), SceneError> {
    let k = &f.kinematics;
    let motion_files = [
        &k.x, &k.z, &k.theta_t, &k.theta_a, &k.beta, &k.eta, &k.theta,
    ];
    let mut motions = Vec::with_capacity(7);
    let mut passive = Vec::new();
    let hinges = if mirror { 2.0 } else { 1.0 };
    for (i, m) in motion_files.iter().enumerate() {
        let field = format!("kinematics.{}", COORDS[i]);
        let default = MotionFile::default();
        if let Some(p) = m.as_ref().and_then(|m| m.passive.as_ref()) {
            let (joint, start) = build_passive(ctx, f, i, m.as_ref(), p, hinges)?;
            passive.push((i, joint));
            motions.push(Motion::Constant(start));
            continue;
        }
        motions.push(build_motion(
            ctx,
            &field,
            m.as_ref().unwrap_or(&default),
            i < 2,
            frequency_hz,
        )?);
    }
    Ok((motions, passive))
}

/// A passive joint `i` (`kinematics.<name>.passive`): its spring for all the hinges on the
/// coordinate (`hinges` of them on a mirrored wing pair), and its angle at t = 0.
fn build_passive(
    ctx: &ErrorContext,
    f: &SceneFile,
    i: usize,
    m: Option<&MotionFile>,
    p: &schema::PassiveFile,
    hinges: f64,
) -> Result<(crate::scene::PassiveJoint, f64), SceneError> {
    let field = format!("kinematics.{}", COORDS[i]);
    let name = format!("{field}.passive");
    if i < 3 {
        return Err(ctx.field(
            &name,
            "the thorax coordinates are free in free flight already; only a joint can be passive",
        ));
    }
    if f.run.mode != "free" {
        return Err(ctx.field(
            &name,
            "a passive joint moves under its loads: set run.mode = \"free\"",
        ));
    }
    let given = m.map_or(0, |m| {
        [
            m.constant_deg.is_some(),
            m.fourier_deg.is_some(),
            m.spline_deg.is_some(),
            m.oscillator_deg.is_some(),
        ]
        .iter()
        .filter(|x| **x)
        .count()
    });
    if given > 0 {
        return Err(ctx.field(&name, "a passive joint has no prescribed motion; remove constant, fourier, spline or oscillator"));
    }
    let k = check(
        ctx,
        &format!("{name}.stiffness_n_m_per_rad"),
        p.stiffness_n_m_per_rad,
        0.0,
        f64::INFINITY,
        false,
    )?;
    let c = check(
        ctx,
        &format!("{name}.damping_n_m_s_per_rad"),
        p.damping_n_m_s_per_rad,
        0.0,
        f64::INFINITY,
        false,
    )?;
    let rest = check(
        ctx,
        &format!("{name}.rest_deg"),
        p.rest_deg,
        -360.0,
        360.0,
        false,
    )?
    .to_radians();
    let per_joint = if i == 3 { 1.0 } else { hinges };
    let joint = crate::scene::PassiveJoint {
        stiffness: k * per_joint,
        rest,
        damping: c * per_joint,
    };
    // the joint starts at its initial angle (default: at rest); its "motion" is that
    // constant, which sets the t = 0 pose
    let start = match p.initial_deg {
        Some(v) => {
            check(ctx, &format!("{name}.initial_deg"), v, -360.0, 360.0, false)?.to_radians()
        }
        None => rest,
    };
    Ok((joint, start))
}

/// The flow: speed, direction, density and gravity.
fn build_flow(ctx: &ErrorContext, f: &SceneFile) -> Result<(f64, DVec3, f64, DVec3), SceneError> {
    let speed = check(
        ctx,
        "flow.speed_m_s",
        f.flow.speed_m_s,
        0.0,
        limits::SPEED_M_S,
        false,
    )?;
    let dir = finite3(ctx, "flow.direction", f.flow.direction)?;
    if dir.length() == 0.0 || dir.y != 0.0 {
        return Err(ctx.field(
            "flow.direction",
            format!("got {:?}, expected a non-zero vector in the XZ plane (y = 0): the body moves in the vertical plane", f.flow.direction),
        ));
    }
    let density = physical(
        ctx,
        "flow.density_kg_m3",
        f.flow.density_kg_m3,
        limits::DENSITY_KG_M3,
    )?;
    let gravity = finite3(ctx, "flow.gravity_m_s2", f.flow.gravity_m_s2)?;
    if gravity.abs().max_element() > limits::GRAVITY_M_S2 {
        return Err(ctx.field(
            "flow.gravity_m_s2",
            format!(
                "got {:?}, expected components of at most {} m/s^2",
                f.flow.gravity_m_s2,
                limits::GRAVITY_M_S2
            ),
        ));
    }
    if gravity.y != 0.0 {
        return Err(ctx.field(
            "flow.gravity_m_s2",
            "expected gravity in the XZ plane (y = 0)",
        ));
    }
    Ok((speed, dir, density, gravity))
}

/// `[run]` as validated.
struct RunSettings {
    mode: RunMode,
    duration_s: f64,
    dt_s: f64,
    integrator: Integrator,
    backend: Backend,
    initial: [Option<f64>; 6],
}

/// `[run]`: mode, duration, step, integrator, backend, output and the initial state.
fn build_run(
    ctx: &ErrorContext,
    f: &SceneFile,
    frequency_hz: f64,
) -> Result<RunSettings, SceneError> {
    let mode = match f.run.mode.as_str() {
        "tethered" => RunMode::Tethered,
        "free" => RunMode::Free,
        other => {
            return Err(ctx.field(
                "run.mode",
                format!("got \"{other}\", expected \"tethered\" or \"free\""),
            ));
        }
    };
    let duration_s = match (f.run.cycles, f.run.duration_s) {
        (Some(c), None) => positive(ctx, "run.cycles", c)? / frequency_hz,
        (None, Some(d)) => physical(ctx, "run.duration_s", d, limits::DURATION_S)?,
        _ => {
            return Err(ctx.field(
                "run",
                "give exactly one of `cycles` (wingbeats) and `duration_s` (s)",
            ));
        }
    };
    let dt_s = positive(ctx, "run.dt_s", f.run.dt_s)?;
    if dt_s > duration_s {
        return Err(ctx.field(
            "run.dt_s",
            format!("got {dt_s} s, expected a time step no larger than the run ({duration_s} s)"),
        ));
    }
    if duration_s / dt_s > limits::STEPS || duration_s > limits::DURATION_S {
        return Err(ctx.field(
            "run.dt_s",
            format!(
                "a run of {duration_s} s at {dt_s} s a step is {:.3e} steps; expected at most {:e} steps and {:e} s",
                duration_s / dt_s,
                limits::STEPS,
                limits::DURATION_S
            ),
        ));
    }
    let integrator = match f.run.integrator.as_str() {
        "rk4" => Integrator::Rk4,
        "adaptive" => Integrator::Adaptive {
            rtol: check(ctx, "run.rtol", f.run.rtol, 0.0, 1.0, true)?,
            atol: check(ctx, "run.atol", f.run.atol, 0.0, f64::INFINITY, true)?,
        },
        other => {
            return Err(ctx.field(
                "run.integrator",
                format!("got \"{other}\", expected \"rk4\" or \"adaptive\""),
            ));
        }
    };
    let backend = Backend::parse(&f.run.backend).ok_or_else(|| {
        ctx.field(
            "run.backend",
            format!(
                "got \"{}\", expected \"auto\", \"cpu\", \"cpu-reference\", \"gpu\" or \"gpu-software\"",
                f.run.backend
            ),
        )
    })?;
    if f.run.output_every < 1 {
        return Err(ctx.field(
            "run.output_every",
            format!("got {}, expected an integer >= 1", f.run.output_every),
        ));
    }
    let init = f.run.initial.clone().unwrap_or_default();
    let deg = |v: Option<f64>| v.map(f64::to_radians);
    let initial = [
        init.x_m,
        init.z_m,
        deg(init.theta_t_deg),
        init.x_dot_m_s,
        init.z_dot_m_s,
        deg(init.theta_t_dot_deg_s),
    ];
    for (v, name) in initial.iter().zip([
        "x_m",
        "z_m",
        "theta_t_deg",
        "x_dot_m_s",
        "z_dot_m_s",
        "theta_t_dot_deg_s",
    ]) {
        if let Some(x) = v {
            check(
                ctx,
                &format!("run.initial.{name}"),
                *x,
                f64::NEG_INFINITY,
                f64::INFINITY,
                false,
            )?;
        }
    }
    Ok(RunSettings {
        mode,
        duration_s,
        dt_s,
        integrator,
        backend,
        initial,
    })
}

/// Validates `[control]`: a free flight, a known joint, positive sampling, non-negative
/// delays with the actuation shorter than the sampling interval (one move ends before the
/// next begins, as in seed 002), finite gains.
fn build_control(
    ctx: &ErrorContext,
    c: &crate::scene::schema::ControlFile,
    frequency_hz: f64,
    mode: RunMode,
    dt_s: f64,
) -> Result<crate::control::ControlSettings, SceneError> {
    if mode != RunMode::Free {
        return Err(ctx.field(
            "control",
            "the pitch controller acts in free flight; set run.mode = \"free\"",
        ));
    }
    let joint = match c.joint.as_str() {
        "theta_a" => 3,
        "beta" => 4,
        "eta" => 5,
        "theta" => 6,
        other => {
            return Err(ctx.field(
                "control.joint",
                format!("unknown joint `{other}`; expected eta (the stroke centre of a fly), beta, theta or theta_a"),
            ));
        }
    };
    let period = 1.0 / frequency_hz;
    let ts = check(
        ctx,
        "control.sample_wingbeats",
        c.sample_wingbeats,
        0.0,
        1e6,
        true,
    )?;
    if ts * period < dt_s * (1.0 - 1e-9) {
        return Err(ctx.field(
            "control.sample_wingbeats",
            format!(
                "got {ts} wingbeats ({} s), expected at least the time step run.dt_s ({dt_s} s): the body is sensed at step boundaries",
                ts * period
            ),
        ));
    }
    let td1 = check(
        ctx,
        "control.sensory_delay_wingbeats",
        c.sensory_delay_wingbeats,
        0.0,
        1e6,
        false,
    )?;
    let td2 = check(
        ctx,
        "control.actuation_wingbeats",
        c.actuation_wingbeats.unwrap_or(0.2),
        0.0,
        1e6,
        false,
    )?;
    if td2 >= ts {
        return Err(ctx.field(
            "control.actuation_wingbeats",
            format!("got {td2}, expected less than sample_wingbeats ({ts}): a move must end before the next sample's move"),
        ));
    }
    let k_theta = check(
        ctx,
        "control.k_theta",
        c.k_theta,
        f64::NEG_INFINITY,
        f64::INFINITY,
        false,
    )?;
    let k_omega = check(
        ctx,
        "control.k_omega",
        c.k_omega,
        f64::NEG_INFINITY,
        f64::INFINITY,
        false,
    )?;
    let theta_ref = c
        .theta_ref_deg
        .map(|v| check(ctx, "control.theta_ref_deg", v, -360.0, 360.0, false).map(f64::to_radians))
        .transpose()?;
    Ok(crate::control::ControlSettings {
        joint,
        sample_s: ts * period,
        sensory_delay_s: td1 * period,
        actuation_s: td2 * period,
        k_theta,
        k_omega,
        theta_ref,
    })
}

/// Validates `[trim]`: known states with finite non-negative weights (at least one positive),
/// well-formed parameter paths, steps matching the parameters.
fn build_trim(
    ctx: &ErrorContext,
    t: &crate::scene::schema::TrimFile,
) -> Result<crate::scene::TrimSpec, SceneError> {
    use crate::scene::TRIM_STATES;
    let mut weights = Vec::new();
    for (name, k) in &t.weights {
        if !TRIM_STATES.contains(&name.as_str()) {
            let why = if name == "x" {
                " (x grows in forward flight and is left out of a periodic orbit, seed 000 Eq. 5)"
            } else {
                ""
            };
            return Err(ctx.field(
                &format!("trim.weights.{name}"),
                format!(
                    "unknown state `{name}`{why}; expected one of {}",
                    TRIM_STATES.join(", ")
                ),
            ));
        }
        check(
            ctx,
            &format!("trim.weights.{name}"),
            *k,
            0.0,
            f64::INFINITY,
            false,
        )?;
    }
    for s in TRIM_STATES {
        if let Some(k) = t.weights.get(s) {
            weights.push((s.to_string(), *k));
        }
    }
    if !weights.iter().any(|(_, k)| *k > 0.0) {
        return Err(ctx.field(
            "trim.weights",
            "expected at least one state with a positive weight",
        ));
    }
    if t.parameters.is_empty() {
        return Err(ctx.field(
            "trim.parameters",
            "expected at least one dotted scene path to vary",
        ));
    }
    for (i, p) in t.parameters.iter().enumerate() {
        let ok = !p.is_empty()
            && p.split('.').all(|seg| {
                crate::scene::error::split_index(seg).is_some_and(|(k, _)| {
                    !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                })
            });
        if !ok {
            return Err(ctx.field(
                "trim.parameters",
                format!(
                    "entry {i}, `{p}`: expected a dotted scene path like `run.initial.theta_t_deg`"
                ),
            ));
        }
    }
    if let Some(steps) = &t.steps {
        if steps.len() != t.parameters.len() {
            return Err(ctx.field(
                "trim.steps",
                format!(
                    "got {} steps for {} parameters",
                    steps.len(),
                    t.parameters.len()
                ),
            ));
        }
        for s in steps {
            check(ctx, "trim.steps", *s, 0.0, f64::INFINITY, true)?;
        }
    }
    let tolerance = match t.tolerance {
        Some(v) => check(ctx, "trim.tolerance", v, 0.0, f64::INFINITY, true)?,
        None => 1e-8,
    };
    let int = |field: &str, v: Option<i64>, default: i64, hi: i64| -> Result<usize, SceneError> {
        let v = v.unwrap_or(default);
        if !(1..=hi).contains(&v) {
            return Err(ctx.field(field, format!("got {v}, expected an integer in [1, {hi}]")));
        }
        Ok(v as usize)
    };
    Ok(crate::scene::TrimSpec {
        weights,
        parameters: t.parameters.clone(),
        steps: t.steps.clone(),
        tolerance,
        max_iterations: int("trim.max_iterations", t.max_iterations, 30, 10_000)?,
        periods: int("trim.periods", t.periods, 1, 1000)?,
    })
}

fn build_wing(
    ctx: &ErrorContext,
    f: &SceneFile,
    thorax: &EllipsoidBody,
) -> Result<WingSpec, SceneError> {
    let w = &f.wing;
    let mass_kg = physical(ctx, "wing.mass_kg", w.mass_kg, limits::MASS_KG)?;
    let root_thorax = match w.root_m {
        Some(r) => finite3(ctx, "wing.root_m", r)?,
        None => DVec3::new(0.0, 0.5 * thorax.width_m, 0.0),
    };
    if w.strips < 1 || w.strips > 10_000 {
        return Err(ctx.field(
            "wing.strips",
            format!("got {}, expected an integer in [1, 10000]", w.strips),
        ));
    }
    let strip_spacing = match w.strip_spacing.as_deref() {
        None | Some("uniform") => StripSpacing::Uniform,
        Some("cosine") => StripSpacing::Cosine,
        Some(other) => {
            return Err(ctx.field(
                "wing.strip_spacing",
                format!("got \"{other}\", expected \"uniform\" or \"cosine\""),
            ));
        }
    };
    if w.chordwise < 1 || w.chordwise > 1_000 {
        return Err(ctx.field(
            "wing.chordwise",
            format!("got {}, expected an integer in [1, 1000]", w.chordwise),
        ));
    }
    let planform = build_planform(ctx, &w.planform)?;
    planform
        .validate()
        .map_err(|d| ctx.field("wing.planform", format!("{d}")))?;
    let mass_centre_chord_fraction = w
        .mass_centre_chord_fraction
        .map(|f| check(ctx, "wing.mass_centre_chord_fraction", f, 0.0, 0.5, true))
        .transpose()?;
    Ok(WingSpec {
        mass_kg,
        mass_centre_chord_fraction,
        root_thorax,
        planform,
        strips: w.strips as usize,
        strip_spacing,
        chordwise: w.chordwise as usize,
        mirror: w.mirror,
    })
}

/// `[wing.planform]` checked into a planform (a rectangle, an ellipse, or an outline scaled to
/// its span and area), not yet validated as a whole.
fn build_planform(ctx: &ErrorContext, p: &schema::PlanformFile) -> Result<Planform, SceneError> {
    let fraction = check(
        ctx,
        "wing.planform.axis_chord_fraction",
        p.axis_chord_fraction.unwrap_or(0.25),
        0.0,
        1.0,
        false,
    )?;
    let need = |v: Option<f64>, name: &str| -> Result<f64, SceneError> {
        match v {
            Some(x) => physical(ctx, &format!("wing.planform.{name}"), x, limits::LENGTH_M),
            None => Err(ctx.field(
                "wing.planform",
                format!("shape \"{}\" needs `{name}`", p.shape),
            )),
        }
    };
    let planform = match p.shape.as_str() {
        "rectangle" => Planform::rectangle(
            need(p.span_m, "span_m")?,
            need(p.chord_m, "chord_m")?,
            fraction * need(p.chord_m, "chord_m")?,
        ),
        "elliptic" => Planform::elliptic(
            need(p.span_m, "span_m")?,
            need(p.chord_m, "chord_m")?,
            fraction,
            64,
        ),
        "outline" => {
            let pts = p.points_m.clone().unwrap_or_default();
            if let Some(k) = pts.iter().position(|q| {
                q.iter()
                    .any(|c| !c.is_finite() || c.abs() > limits::LENGTH_M)
            }) {
                return Err(ctx.field(
                    "wing.planform.points_m",
                    format!(
                        "point {k} is {:?}; expected finite coordinates within {} m",
                        pts[k],
                        limits::LENGTH_M
                    ),
                ));
            }
            let raw = Planform { outline: pts };
            raw.validate().map_err(|d| ctx.field("wing.planform.points_m", format!("{d}; expected a simple (non-crossing) outline of at least 3 points at y >= 0")))?;
            let sy = match p.span_m {
                Some(s) => physical(ctx, "wing.planform.span_m", s, limits::LENGTH_M)? / raw.span(),
                None => 1.0,
            };
            let spanned = raw.scaled(1.0, sy);
            let sx = match p.area_m2 {
                Some(a) => {
                    physical(
                        ctx,
                        "wing.planform.area_m2",
                        a,
                        limits::LENGTH_M * limits::LENGTH_M,
                    )? / spanned.moments().area
                }
                None => 1.0,
            };
            spanned.scaled(sx, 1.0)
        }
        other => {
            return Err(ctx.field(
                "wing.planform.shape",
                format!("got \"{other}\", expected \"outline\", \"rectangle\" or \"elliptic\""),
            ));
        }
    };
    Ok(planform)
}

fn build_aero(ctx: &ErrorContext, f: &SceneFile) -> Result<AeroModel, SceneError> {
    let a = &f.aero;
    let qs = |fit| -> Result<AeroModel, SceneError> {
        let c_rot = match a.c_rot {
            Some(c) => Some(check(
                ctx,
                "aero.c_rot",
                c,
                f64::NEG_INFINITY,
                f64::INFINITY,
                false,
            )?),
            None => None,
        };
        Ok(AeroModel::Strips(StripModel::QuasiSteady(QuasiSteady {
            fit,
            rotational: a.rotational,
            c_rot,
        })))
    };
    match a.model.as_str() {
        "none" => Ok(AeroModel::Strips(StripModel::None)),
        "simple" => Ok(AeroModel::Strips(StripModel::Simple(SimpleMethod {
            c_n: check(ctx, "aero.c_n", a.c_n.unwrap_or(2.0), 0.0, 10.0, false)?,
            k: check(ctx, "aero.k", a.k.unwrap_or(0.0), -10.0, 10.0, false)?,
        }))),
        "wang2004" => qs(TranslationalFit::Wang2004),
        "dickinson1999" => qs(TranslationalFit::Dickinson1999),
        "vortex" => Ok(AeroModel::Vortex),
        other => Err(ctx.field(
            "aero.model",
            format!(
                "got \"{other}\", expected \"simple\", \"wang2004\", \"dickinson1999\", \"vortex\" or \"none\""
            ),
        )),
    }
}

fn build_vortex(
    ctx: &ErrorContext,
    f: &SceneFile,
    density: f64,
) -> Result<Option<crate::aero::vortex::VortexSettings>, SceneError> {
    use crate::induced::CoreModel;
    if f.aero.model != "vortex" {
        for (present, name) in [(f.aero.vortex.is_some(), "aero.vortex")] {
            if present {
                return Err(ctx.field(
                    name,
                    format!(
                        "this table belongs to model = \"vortex\"; the scene's model is \"{}\"",
                        f.aero.model
                    ),
                ));
            }
        }
        return Ok(None);
    }
    let v = f.aero.vortex.clone().unwrap_or(schema::VortexFile {
        wake: "free".into(),
        wake_core_radius_m: 1e-3,
        core_model: "rankine".into(),
        max_wake_rows: None,
        particle_after_rows: None,
        mirror_shortcut: None,
        far_field_theta: None,
        far_field: None,
        trailing_edge_closure: None,
    });
    let free_wake = match v.wake.as_str() {
        "free" => true,
        "prescribed" => false,
        other => {
            return Err(ctx.field(
                "aero.vortex.wake",
                format!("got \"{other}\", expected \"free\" or \"prescribed\""),
            ));
        }
    };
    let core = match v.core_model.as_str() {
        "rankine" => CoreModel::Rankine,
        "lamb_oseen" => CoreModel::LambOseen,
        "vatistas" => CoreModel::Vatistas2,
        other => {
            return Err(ctx.field(
                "aero.vortex.core_model",
                format!("got \"{other}\", expected \"rankine\", \"lamb_oseen\" or \"vatistas\""),
            ));
        }
    };
    let particle_after_rows = match v.particle_after_rows {
        Some(m) if m < 1 => {
            return Err(ctx.field(
                "aero.vortex.particle_after_rows",
                format!("got {m}, expected an integer >= 1"),
            ));
        }
        Some(m) => Some(m as usize),
        None => None,
    };
    let max_wake_rows = match v.max_wake_rows {
        Some(m) if m < 1 => {
            return Err(ctx.field(
                "aero.vortex.max_wake_rows",
                format!("got {m}, expected an integer >= 1"),
            ));
        }
        Some(m) => Some(m as usize),
        None => None,
    };
    Ok(Some(crate::aero::vortex::VortexSettings {
        free_wake,
        wake_core_radius: check(
            ctx,
            "aero.vortex.wake_core_radius_m",
            v.wake_core_radius_m,
            0.0,
            f64::INFINITY,
            false,
        )?,
        core,
        // set by the wing_interaction and tip_vortex_downwash effects
        interaction: true,
        trailing_legs: true,
        max_wake_rows,
        particle_after_rows,
        density,
    }))
}

/// `[aero.vortex] far_field`: the treecode's far-field expansion, which needs the treecode
/// (`far_field_theta`) to act on.
fn build_far_field(
    ctx: &ErrorContext,
    f: &SceneFile,
    theta: Option<f64>,
) -> Result<crate::induced::tree::FarField, SceneError> {
    use crate::induced::tree::FarField;
    let field = "aero.vortex.far_field";
    let vortex = f.aero.vortex.as_ref();
    match vortex.and_then(|v| v.far_field.as_deref()) {
        None | Some("singular") => Ok(FarField::Singular),
        Some("cored") if theta.is_none() => Err(ctx.field(
            field,
            "\"cored\" chooses the treecode's far-field expansion, and the treecode is off: \
             set aero.vortex.far_field_theta (e.g. 0.35) as well, or leave far_field out",
        )),
        Some("cored") => match vortex.map(|v| v.core_model.as_str()) {
            Some("lamb_oseen") => Ok(FarField::Cored),
            other => Err(ctx.field(
                field,
                format!(
                    "\"cored\" expands the Lamb-Oseen core, and aero.vortex.core_model is \
                     \"{}\" (a Rankine core has a kink at its radius, a Vatistas core a \
                     complex singularity there, so neither expands inside the core): set \
                     core_model = \"lamb_oseen\" or leave far_field out",
                    other.unwrap_or("rankine")
                ),
            )),
        },
        Some(other) => Err(ctx.field(
            field,
            format!("got \"{other}\", expected \"singular\" or \"cored\""),
        )),
    }
}

/// `[aero.vortex] trailing_edge_closure`; `quarter_step` needs a free stream to measure the
/// step's travel by.
fn build_trailing_edge_closure(
    ctx: &ErrorContext,
    f: &SceneFile,
    speed: f64,
) -> Result<crate::aero::vortex::TrailingEdgeClosure, SceneError> {
    use crate::aero::vortex::TrailingEdgeClosure;
    let field = "aero.vortex.trailing_edge_closure";
    match f
        .aero
        .vortex
        .as_ref()
        .and_then(|v| v.trailing_edge_closure.as_deref())
    {
        None | Some("quarter_element") => Ok(TrailingEdgeClosure::QuarterElement),
        Some("quarter_step") if speed > 0.0 => Ok(TrailingEdgeClosure::QuarterStep),
        Some("quarter_relative_step") => Ok(TrailingEdgeClosure::QuarterRelativeStep),
        Some("quarter_step") => Err(ctx.field(
            field,
            "\"quarter_step\" closes the ring a quarter of the free stream's travel per step \
             behind the trailing edge, and flow.speed_m_s is 0: use \"quarter_relative_step\" \
             (the trailing edge's own travel) or \"quarter_element\"",
        )),
        Some(other) => Err(ctx.field(
            field,
            format!(
                "got \"{other}\", expected \"quarter_element\", \"quarter_step\" or \"quarter_relative_step\""
            ),
        )),
    }
}

fn build_effects(
    ctx: &ErrorContext,
    f: &SceneFile,
    aero: &AeroModel,
) -> Result<Vec<crate::aero::effects::EffectSetting>, SceneError> {
    use crate::aero::effects::{EffectSetting, find, registry};
    let mut settings: Vec<EffectSetting> = registry()
        .iter()
        .map(|e| EffectSetting::default_for(*e))
        .collect();
    let Some(table) = &f.aero.effects else {
        return Ok(settings);
    };
    let known = || {
        registry()
            .iter()
            .map(|e| e.name())
            .collect::<Vec<_>>()
            .join(", ")
    };
    for (name, value) in table {
        let field = format!("aero.effects.{name}");
        let effect = find(name).ok_or_else(|| {
            ctx.field(
                &field,
                format!("unknown effect `{name}`; known effects: {}", known()),
            )
        })?;
        let slot = settings
            .iter_mut()
            .find(|s| s.effect.name() == name)
            .expect("registered");
        match value {
            toml::Value::Boolean(on) => slot.on = *on,
            toml::Value::Table(t) => {
                slot.on = true;
                for (key, v) in t {
                    let pfield = format!("{field}.{key}");
                    if key == "on" {
                        slot.on = v
                            .as_bool()
                            .ok_or_else(|| ctx.field(&pfield, "expected true or false"))?;
                        continue;
                    }
                    let specs = effect.parameters();
                    let Some(i) = specs.iter().position(|p| p.name == key) else {
                        let names: Vec<_> = specs.iter().map(|p| p.name).collect();
                        return Err(ctx.field(
                            &pfield,
                            format!(
                                "`{name}` has no parameter `{key}`; its parameters: on{}{}",
                                if names.is_empty() { "" } else { ", " },
                                names.join(", ")
                            ),
                        ));
                    };
                    let x = v
                        .as_float()
                        .or_else(|| v.as_integer().map(|i| i as f64))
                        .ok_or_else(|| {
                            ctx.field(&pfield, format!("expected a number in {}", specs[i].unit))
                        })?;
                    slot.params[i] = check(ctx, &pfield, x, specs[i].min, specs[i].max, false)?;
                }
            }
            _ => {
                return Err(ctx.field(
                    &field,
                    "expected true, false or a table `{ on = true, parameter = value }`",
                ));
            }
        }
        if slot.on && !effect.applies(aero) {
            return Err(ctx.field(
                &field,
                format!(
                    "`{name}` does not apply to aero.model = \"{}\" ({}): switch it off or \
                     choose a model it applies to (docs/EFFECTS.md)",
                    aero.name(),
                    effect.description()
                ),
            ));
        }
    }
    Ok(settings)
}

fn build_motion(
    ctx: &ErrorContext,
    field: &str,
    m: &MotionFile,
    is_length: bool,
    frequency_hz: f64,
) -> Result<Motion, SceneError> {
    let (unit, other) = if is_length {
        ("m", "deg")
    } else {
        ("deg", "m")
    };
    let scale = if is_length {
        1.0
    } else {
        std::f64::consts::PI / 180.0
    };
    let wrong = [
        m.constant_deg.is_some() && is_length,
        m.fourier_deg.is_some() && is_length,
        m.spline_deg.is_some() && is_length,
        m.oscillator_deg.is_some() && is_length,
        m.constant_m.is_some() && !is_length,
        m.fourier_m.is_some() && !is_length,
        m.spline_m.is_some() && !is_length,
        m.oscillator_m.is_some() && !is_length,
    ];
    if wrong.iter().any(|w| *w) {
        return Err(ctx.field(field, format!("this coordinate is measured in {unit}; use `constant_{unit}`, `fourier_{unit}`, `spline_{unit}` or `oscillator_{unit}`, not `_{other}`")));
    }
    let constant = m.constant_deg.or(m.constant_m);
    let fourier = m.fourier_deg.as_ref().or(m.fourier_m.as_ref());
    let spline = m.spline_deg.as_ref().or(m.spline_m.as_ref());
    let oscillator = m.oscillator_deg.as_ref().or(m.oscillator_m.as_ref());
    let given = constant.is_some() as u8
        + fourier.is_some() as u8
        + spline.is_some() as u8
        + oscillator.is_some() as u8;
    if given > 1 {
        return Err(ctx.field(
            field,
            "give exactly one of constant, fourier, spline and oscillator",
        ));
    }
    if let Some(o) = oscillator {
        let name = format!("{field}.oscillator_{unit}");
        return build_oscillator(ctx, &name, o, scale, frequency_hz);
    }
    if let Some(c) = constant {
        let name = format!("{field}.constant_{unit}");
        return Ok(Motion::Constant(
            check(ctx, &name, c, f64::NEG_INFINITY, f64::INFINITY, false)? * scale,
        ));
    }
    if let Some(FourierFile { mean, cos, sin }) = fourier {
        let name = format!("{field}.fourier_{unit}");
        finite_all(ctx, &name, &[*mean])?;
        finite_all(ctx, &name, cos)?;
        finite_all(ctx, &name, sin)?;
        return Ok(Motion::Fourier {
            mean: mean * scale,
            cos: cos.iter().map(|c| c * scale).collect(),
            sin: sin.iter().map(|c| c * scale).collect(),
            omega: 2.0 * std::f64::consts::PI * frequency_hz,
        });
    }
    if let Some(sp) = spline {
        let name = format!("{field}.spline_{unit}");
        return build_spline(ctx, &name, sp, scale, frequency_hz);
    }
    Ok(Motion::Constant(0.0))
}

/// The neural oscillator of `name` (seed 000 section 5), its output scaled by `scale` to SI.
fn build_oscillator(
    ctx: &ErrorContext,
    name: &str,
    o: &OscillatorFile,
    scale: f64,
    frequency_hz: f64,
) -> Result<Motion, SceneError> {
    let n = o.weights_out.len();
    for (key, v) in [
        ("weights_cos", &o.weights_cos),
        ("weights_sin", &o.weights_sin),
        ("biases", &o.biases),
        ("weights_out", &o.weights_out),
    ] {
        let at = format!("{name}.{key}");
        finite_all(ctx, &at, v)?;
        if v.len() != n || n == 0 {
            return Err(ctx.field(
                &at,
                format!(
                    "expected one value per hidden unit ({n} in weights_out, at least 1), got {}",
                    v.len()
                ),
            ));
        }
    }
    finite_all(ctx, name, &[o.bias_out, o.phase_deg])?;
    let r0 = check(ctx, &format!("{name}.r0"), o.r0, 0.0, 1e6, true)?;
    let omega = 2.0 * std::f64::consts::PI * frequency_hz;
    let mu = match o.mu_per_s {
        Some(mu) => check(ctx, &format!("{name}.mu_per_s"), mu, 0.0, 1e9, false)?,
        None => omega,
    };
    Ok(Motion::Oscillator(crate::kinematics::NeuralOscillator {
        omega,
        phase: o.phase_deg.to_radians(),
        mu,
        r0,
        w_cos: o.weights_cos.clone(),
        w_sin: o.weights_sin.clone(),
        bias: o.biases.clone(),
        w_out: o.weights_out.iter().map(|w| w * scale).collect(),
        bias_out: o.bias_out * scale,
    }))
}

/// The cubic spline of `name` through its samples (periodic over one wingbeat or natural), its
/// values scaled by `scale` to SI.
fn build_spline(
    ctx: &ErrorContext,
    name: &str,
    sp: &SplineFile,
    scale: f64,
    frequency_hz: f64,
) -> Result<Motion, SceneError> {
    let SplineFile {
        t_s,
        value,
        periodic,
    } = sp;
    finite_all(ctx, name, t_s)?;
    finite_all(ctx, name, value)?;
    if t_s.len() != value.len() || t_s.len() < 3 {
        return Err(ctx.field(
            name,
            format!(
                "got {} times and {} values, expected equal counts of at least 3",
                t_s.len(),
                value.len()
            ),
        ));
    }
    if let Some(i) = t_s.windows(2).position(|w| w[1] <= w[0]) {
        return Err(ctx.field(
            name,
            format!(
                "t_s must increase strictly; entry {} is not after entry {i}",
                i + 1
            ),
        ));
    }
    let period = periodic.then_some(1.0 / frequency_hz);
    if let Some(p) = period
        && t_s[t_s.len() - 1] - t_s[0] >= p
    {
        return Err(ctx.field(
            name,
            format!(
                "periodic samples must lie within one wingbeat ({p} s) without repeating the first"
            ),
        ));
    }
    Ok(Motion::Spline(CubicSpline::new(
        t_s.clone(),
        value.iter().map(|v| v * scale).collect(),
        period,
    )))
}
