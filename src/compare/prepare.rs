//! A scene set up on a measurement ([`prepare`]): the measured kinematics fitted and put in
//! place of the scene's, the force samples compared and the model's grid.

use super::*;

/// A scene set up on a measurement: its kinematics replaced by the measured ones, and the
/// samples of the force file that are compared.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The scene on the measured kinematics (tethered, running to the end of the force file).
    pub scene: Scene,
    /// The wingbeats compared (complete ones after the first).
    pub cycles: Cycles,
    /// Force-file sample rate, Hz.
    pub rate: f64,
    /// Indices of the compared force samples.
    pub samples: Vec<usize>,
    /// The uniform grid the instrument filters the model on, where the force file's own times
    /// are not uniform (`None`: they are, and the model is filtered at them).
    pub grid: Option<Vec<f64>>,
    /// The channels compared: balance channels, then pressure ports `p_<name>`.
    pub channels: Vec<String>,
    /// For each channel, the left-wing element holding its port (pressure channels only).
    pub elements: Vec<Option<usize>>,
    /// The fitted motions (index into the scene's motions) and their fits' uncertainty.
    pub fits: Vec<(usize, FitUncertainty)>,
    /// What each fit is, in [`COORDINATES`] order.
    pub fit_summary: Vec<FitSummary>,
}

/// How one measured coordinate was fitted.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct FitSummary {
    /// The coordinate (`beta`, `theta`, ...).
    pub coordinate: &'static str,
    /// `spline` or `fourier`.
    pub method: FitMethod,
    /// The fit's effective number of parameters.
    pub effective_dof: f64,
    /// Its residual standard deviation, SI (rad or m): the marker noise it sees.
    pub residual_sd: f64,
}

/// Sets a scene up on a measurement.
pub fn prepare(scene: &Scene, m: &Measurement) -> Result<Prepared, CompareError> {
    let kin = &m.kinematics;
    let beta = kin.channel("beta").expect("checked when loading");
    let cycles = Cycles::detect(&kin.t, &beta.values).map_err(|source| CompareError::Cycles {
        file: kin.path.display().to_string(),
        source,
    })?;
    let frequency = 1.0 / cycles.period;
    let mut s = scene.clone();
    s.mode = RunMode::Tethered;
    s.frequency_hz = frequency;
    // the rig's conditions: its flow speed (the scene's direction kept, -x if it has none) and
    // the thorax angle it held, unless the kinematics measured it
    if let Some(speed) = m.rig.flow_speed {
        let dir = s.air_velocity.try_normalize().unwrap_or(glam::DVec3::NEG_X);
        s.air_velocity = speed * dir;
    }
    if let (Some(angle), None) = (m.rig.thorax_angle, kin.channel("theta_t")) {
        s.motions[coordinate::THETA_T] = crate::kinematics::Motion::Constant(angle);
    }
    // how the weight was removed is the measurement's convention, not the model's physics: the
    // sidecar's governs over the scene's `[run] tare`
    if let Some(removal) = m.rig.weight_removed {
        s.tare = removal;
    }
    let mut fits = Vec::new();
    let mut fit_summary = Vec::new();
    for (i, name) in COORDINATES.iter().enumerate() {
        if let Some(c) = kin.channel(name) {
            let fit = fit_kinematics(
                &kin.t,
                &c.values,
                frequency,
                m.fourier_order,
                m.kinematics_fit,
            );
            fit_summary.push(FitSummary {
                coordinate: name,
                method: fit.method,
                effective_dof: fit.effective_dof,
                residual_sd: fit.uncertainty.sigma(),
            });
            s.motions[i] = fit.motion;
            fits.push((i, fit.uncertainty));
        }
    }
    let f = &m.forces;
    s.duration_s = f.t[f.t.len() - 1].max(s.dt_s);
    let mut channels: Vec<String> = ["lift", "drag", "thrust", "moment"]
        .into_iter()
        .filter(|c| f.channel(c).is_some())
        .map(str::to_string)
        .collect();
    let mut elements = vec![None; channels.len()];
    // pressure ports, where the model has a lattice (the vortex method) and the port a column
    let lattices = Model::from_scene(&s).lattices;
    if let Some(l) = lattices.first() {
        for port in &m.ports {
            let name = format!("p_{}", port.name);
            if f.channel(&name).is_some()
                && let Some(e) = l.element_at(port.x_from_leading_edge, port.y)
            {
                channels.push(name);
                elements.push(Some(e));
            }
        }
    }
    if channels.is_empty() {
        return Err(CompareError::NoChannel(f.path.display().to_string()));
    }
    let rate = (f.t.len() - 1) as f64 / (f.t[f.t.len() - 1] - f.t[0]);
    // the instrument acts on a uniform grid: where the file's times are not one (rows left out
    // for bad values, a logger's jitter), the model is filtered on one at the median step
    let mut steps: Vec<f64> = f.t.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let step = steps[steps.len() / 2];
    let uniform =
        f.t.iter()
            .enumerate()
            .all(|(k, &t)| (t - (f.t[0] + k as f64 / rate)).abs() <= 1e-6 * step);
    let (rate, grid) = if uniform {
        (rate, None)
    } else {
        let n = ((f.t[f.t.len() - 1] - f.t[0]) / step).round() as usize + 1;
        (
            1.0 / step,
            Some((0..n).map(|k| f.t[0] + k as f64 * step).collect()),
        )
    };
    // the wingbeats compared: complete ones after the first (the model starts from rest)
    let skip = if cycles.count() >= 2 {
        cycles.starts[1]
    } else {
        cycles.starts[0]
    };
    let end = cycles.starts[cycles.starts.len() - 1];
    let compared = Cycles {
        starts: cycles
            .starts
            .iter()
            .copied()
            .filter(|&c| c >= skip - 1e-12)
            .collect(),
        period: cycles.period,
    };
    let samples = (0..f.t.len())
        .filter(|&i| f.t[i] >= skip && f.t[i] < end)
        .collect();
    Ok(Prepared {
        scene: s,
        cycles: compared,
        rate,
        samples,
        grid,
        channels,
        elements,
        fits,
        fit_summary,
    })
}
