//! The hint stage (issue 19, item 5): when the library has nothing more, whether the residual
//! left stands above the noise on held-out wingbeats, where it is, and which simple kinematic
//! regressors it follows, ranked. A regressor is not a mechanism of the library and is never
//! reported as a finding: it names the kind of mechanism to add.
//!
//! - Repeatability: a wingbeat's residual is predicted by the phase average (in [`BINS`] bins)
//!   of the other wingbeats' residuals; the share of the held-out power that prediction
//!   removes, and the consistency of the gains over wingbeats (the t-test of the joint stage),
//!   say whether the residual is a systematic part of the wingbeat or noise.
//! - Regressors, each a strip force written out here and run through the model and the
//!   instrument like a signature (`Effect` hooks used as probes, never registered):
//!   `pitch rate x speed`, `rho c^2 |u| (omega . s) n dy` (`omega . s` in each wing's own
//!   sense, the mirror wing's triple being left-handed; the form of a rotational force,
//!   Sane & Dickinson 2002, J. Exp. Biol. 205:1087, without its coefficient); `|v| v at the
//!   quarter chord`, the simple method's normal force with the normal velocity taken at the
//!   quarter chord instead of mid-chord, minus the mid-chord one (a centre of pressure that
//!   moves, or the flow seen at another chord point); `normal force delayed by f wingbeats`,
//!   `rho/2 v_n |v_n| dS n` read `f` wingbeats late minus read on time (a lag of the
//!   circulation or of the induced inflow); `normal acceleration`, the added mass's signature
//!   (where the scene leaves added mass off).

use super::joint::{self, System};
use crate::aero::effects::{Effect, EffectContext, EffectSetting, StripForce};
use crate::compare::{BINS, Baseline, Reading, instrumented_with, read_through};
use crate::measure::spec::Measurement;
use crate::scene::Scene;
use serde::Serialize;

/// Probe: `rho c^2 |u| (omega . s) n dy`.
struct PitchRateSpeed;

impl Effect for PitchRateSpeed {
    fn name(&self) -> &'static str {
        "hint: pitch rate x speed"
    }
    fn description(&self) -> &'static str {
        "probe of the diagnosis's hints: the form of a rotational force"
    }
    fn default_on(&self) -> bool {
        false
    }
    fn loads(&self, ctx: &EffectContext, _params: &[f64]) -> Vec<StripForce> {
        ctx.strips
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let w = s.relative_air_velocity(ctx.flow);
                let u = w - w.dot(s.span_dir_world) * s.span_dir_world;
                // the pitch rate about the span in the wing's own sense: the span, the chord and
                // the normal of the mirror wing form a left-handed triple
                let handed = s
                    .span_dir_world
                    .cross(-s.chord_dir_world)
                    .dot(s.normal_world)
                    .signum();
                let rate = s.omega_world.dot(s.span_dir_world) * handed;
                StripForce {
                    strip: i,
                    force_world: ctx.flow.density
                        * s.chord
                        * s.chord
                        * s.width
                        * u.length()
                        * rate
                        * s.normal_world,
                }
            })
            .collect()
    }
}

/// `rho/2 v_n |v_n| dS n`, `v_n` the normal velocity of the air at `chord_offset` chords ahead
/// of mid-chord.
fn normal_force(ctx: &EffectContext, i: usize, chord_offset: f64) -> glam::DVec3 {
    let s = &ctx.strips[i];
    let r = chord_offset * s.chord * s.chord_dir_world;
    let v = ctx.flow.air_velocity_world - (s.velocity_world + s.omega_world.cross(r));
    let v_n = v.dot(s.normal_world);
    0.5 * ctx.flow.density * v_n * v_n.abs() * s.area * s.normal_world
}

/// Probe: the normal force with `C_n = 1` seen `chord_offset` chords ahead of mid-chord, less
/// the mid-chord one when `relative`.
struct NormalForceAt {
    name: &'static str,
    chord_offset: f64,
    relative: bool,
}

impl Effect for NormalForceAt {
    fn name(&self) -> &'static str {
        self.name
    }
    fn description(&self) -> &'static str {
        "probe of the diagnosis's hints: the simple method's normal force, C_n = 1"
    }
    fn default_on(&self) -> bool {
        false
    }
    fn loads(&self, ctx: &EffectContext, _params: &[f64]) -> Vec<StripForce> {
        (0..ctx.strips.len())
            .map(|i| {
                let mut force_world = normal_force(ctx, i, self.chord_offset);
                if self.relative {
                    force_world -= normal_force(ctx, i, 0.0);
                }
                StripForce {
                    strip: i,
                    force_world,
                }
            })
            .collect()
    }
}

static PITCH_RATE_SPEED: PitchRateSpeed = PitchRateSpeed;
static NORMAL_FORCE: NormalForceAt = NormalForceAt {
    name: "hint: normal force",
    chord_offset: 0.0,
    relative: false,
};
static QUARTER_CHORD: NormalForceAt = NormalForceAt {
    name: "hint: |v| v at the quarter chord",
    chord_offset: 0.25,
    relative: true,
};

/// The delays of the delayed normal force, in wingbeats.
pub const DELAYS: [f64; 2] = [0.05, 0.15];

/// One regressor's rank.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Regressor {
    /// What it is.
    pub name: String,
    /// The kind of mechanism it suggests.
    pub suggests: String,
    /// The share of the held-out residual left that it removes (fitted beside the selected
    /// terms; in-sample where the wingbeats are too few).
    pub share: f64,
}

/// Where the residual left stands and what it follows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hint {
    /// Whether the residual left repeats from wingbeat to wingbeat beyond the noise.
    pub above_noise: bool,
    /// The share of a held-out wingbeat's residual that the other wingbeats' phase average
    /// predicts.
    pub repeatable_share: f64,
    /// The consistency of that prediction over wingbeats (t, and its threshold).
    pub t_statistic: f64,
    /// The threshold of `t_statistic`.
    pub t_threshold: f64,
    /// The channel with the largest repeatable residual.
    pub channel: String,
    /// The stroke window holding the largest share of it.
    pub window: String,
    /// The harmonic of the wingbeat that dominates it in that channel.
    pub harmonic: usize,
    /// The regressors, best first (empty when the residual is noise).
    pub regressors: Vec<Regressor>,
    /// With one wingbeat compared (nothing to hold out, nothing to repeat), the largest
    /// channel's RMS left over its floor (fitted kinematics and force noise), which decides
    /// `above_noise` instead: above twice the floor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub single_wingbeat_floor_ratio: Option<f64>,
}

/// With one wingbeat, what is left stands above the noise beyond this many times its floor.
pub(super) const FLOOR_MARGIN: f64 = 2.0;

/// The weighted channels of `scene` with one probe on, minus the baseline's.
fn probe_signature(
    b: &Baseline,
    m: &Measurement,
    probe: &'static dyn Effect,
    delay: Option<f64>,
) -> Option<Vec<f64>> {
    let mut s: Scene = b.prepared.scene.clone();
    s.effects.push(EffectSetting {
        effect: probe,
        on: true,
        params: [0.0; 8],
    });
    let (with, run) = instrumented_with(&b.prepared, &s, m, &b.reading);
    if run.error.is_some() {
        return None;
    }
    let mut d: Vec<Vec<f64>> = with
        .iter()
        .zip(&b.model)
        .map(|(a, m)| a.iter().zip(m).map(|(x, y)| x - y).collect())
        .collect();
    if let Some(f) = delay {
        let late = Reading {
            time_offset: b.reading.time_offset + f * b.prepared.cycles.period,
            ..b.reading
        };
        let with_late = read_through(&b.prepared, &s, m, &run.rows, &late);
        let base_late = read_through(&b.prepared, &b.prepared.scene, m, &b.run.rows, &late);
        for (c, dc) in d.iter_mut().enumerate() {
            for (k, x) in dc.iter_mut().enumerate() {
                *x = with_late[c][k] - base_late[c][k] - *x;
            }
        }
    }
    Some(
        d.iter()
            .zip(&b.weights)
            .flat_map(|(v, w)| v.iter().map(move |x| w * x))
            .collect(),
    )
}

/// The residual's phase sums: per channel, wingbeat and phase bin the sum and count of `left`
/// (weighted, channels end to end), with each row's wingbeat and bin.
struct PhaseSums {
    beat_of_row: Vec<Option<usize>>,
    beats: usize,
    bin_of: Vec<Option<usize>>,
    sum: Vec<Vec<Vec<f64>>>,
    count: Vec<Vec<Vec<usize>>>,
}

impl PhaseSums {
    fn new(b: &Baseline, left: &[f64]) -> Self {
        let (beat_of_row, beats) = joint::beat_of_rows(b);
        let n = b.times.len();
        let channels = b.prepared.channels.len();
        let bin_of: Vec<Option<usize>> = b
            .times
            .iter()
            .map(|&t| {
                b.prepared
                    .cycles
                    .phase(t)
                    .map(|p| ((p * BINS as f64) as usize).min(BINS - 1))
            })
            .collect();
        let mut sum = vec![vec![vec![0.0; BINS]; beats]; channels];
        let mut count = vec![vec![vec![0usize; BINS]; beats]; channels];
        for c in 0..channels {
            for k in 0..n {
                if let (Some(beat), Some(bin)) = (beat_of_row[c * n + k], bin_of[k]) {
                    sum[c][beat][bin] += left[c * n + k];
                    count[c][beat][bin] += 1;
                }
            }
        }
        Self {
            beat_of_row,
            beats,
            bin_of,
            sum,
            count,
        }
    }
}

/// How the residual repeats: per wingbeat the power its prediction by the other wingbeats'
/// phase average removes and its power; per channel the systematic (phase-averaged) power; per
/// stroke window the same.
struct Repeatability {
    gains: Vec<f64>,
    power: Vec<f64>,
    systematic: Vec<f64>,
    window_power: Vec<(String, f64)>,
}

fn repeatability(b: &Baseline, left: &[f64], p: &PhaseSums) -> Repeatability {
    let n = b.times.len();
    let channels = b.prepared.channels.len();
    let mut r = Repeatability {
        gains: vec![0.0; p.beats],
        power: vec![0.0; p.beats],
        systematic: vec![0.0; channels],
        window_power: Vec::new(),
    };
    for c in 0..channels {
        for k in 0..n {
            let (Some(beat), Some(bin)) = (p.beat_of_row[c * n + k], p.bin_of[k]) else {
                continue;
            };
            let (s_all, n_all): (f64, usize) = (0..p.beats)
                .map(|j| (p.sum[c][j][bin], p.count[c][j][bin]))
                .fold((0.0, 0), |a, x| (a.0 + x.0, a.1 + x.1));
            let others = n_all - p.count[c][beat][bin];
            let v = left[c * n + k];
            r.power[beat] += v * v;
            if others > 0 {
                let pred = (s_all - p.sum[c][beat][bin]) / others as f64;
                r.gains[beat] += v * v - (v - pred) * (v - pred);
            }
            let mean = s_all / n_all.max(1) as f64;
            r.systematic[c] += mean * mean;
            let w = b.sample_windows[k];
            match r.window_power.iter_mut().find(|(name, _)| name == w) {
                Some(e) => e.1 += mean * mean,
                None => r.window_power.push((w.to_string(), mean * mean)),
            }
        }
    }
    r
}

/// The weight of the wings at each pose as the balance reads it: the model's channels with the
/// weight removed pose by pose minus those with it tared at the first instant (weighted,
/// channels end to end). A residual that follows it is a convention of the measurement (how
/// the weight was removed), not missing physics.
fn weight_at_pose(b: &Baseline, m: &Measurement) -> Option<Vec<f64>> {
    use crate::measure::spec::WeightRemoval;
    // the baseline already holds the model under its own removal: one more run at most
    let with = |removal: WeightRemoval| {
        if removal == b.prepared.scene.tare {
            return Some(b.model.clone());
        }
        let mut s: Scene = b.prepared.scene.clone();
        s.tare = removal;
        let (channels, run) = instrumented_with(&b.prepared, &s, m, &b.reading);
        run.error.is_none().then_some(channels)
    };
    let (pose, tared) = (
        with(WeightRemoval::PoseByPose)?,
        with(WeightRemoval::Tared)?,
    );
    let d: Vec<f64> = pose
        .iter()
        .zip(&tared)
        .zip(&b.weights)
        .flat_map(|((a, c), w)| a.iter().zip(c).map(move |(x, y)| w * (x - y)))
        .collect();
    d.iter().any(|x| *x != 0.0).then_some(d)
}

/// How the moment channel moves per metre of the balance's moment reference point moved forward
/// and up (weighted, channels end to end, zero outside the moment): `M_q = M_o + q_z F_x -
/// q_x F_z` (the moment about `q` from the one about the tether point `o`, `F` the force the
/// balance carries, as [`crate::compare::read_through`] reads it), `F` the model's lift and
/// drag through the instrument. `None` without a moment, a lift and a drag channel.
fn moment_reference_directions(b: &Baseline) -> Option<Vec<Vec<f64>>> {
    let channels = &b.prepared.channels;
    let at = |name: &str| channels.iter().position(|c| c == name);
    let (lift, drag, moment) = (at("lift")?, at("drag")?, at("moment")?);
    let (lift_dir, drag_dir) = crate::sim::run::lift_drag_axes(b.prepared.scene.air_velocity);
    let n = b.times.len();
    let w = b.weights[moment];
    let force = |k: usize| b.model[lift][k] * lift_dir + b.model[drag][k] * drag_dir;
    let direction = |component: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let mut d = vec![0.0; channels.len() * n];
        for k in 0..n {
            d[moment * n + k] = w * component(k);
        }
        d
    };
    Some(vec![
        direction(&|k| -force(k).z),
        direction(&|k| force(k).x),
    ])
}

/// The kinematic regressors the residual `left` follows, ranked by the share of it each removes
/// (on held-out wingbeats where there are enough): four more runs of the model.
fn ranked_regressors(
    b: &Baseline,
    m: &Measurement,
    left: &[f64],
    added_mass: Option<&[f64]>,
    p: &PhaseSums,
    held_out: bool,
) -> Vec<Regressor> {
    let mut candidates: Vec<(String, String, Vec<Vec<f64>>)> = Vec::new();
    if let Some(d) = probe_signature(b, m, &PITCH_RATE_SPEED, None) {
        candidates.push((
            "pitch rate x speed".into(),
            "a rotational force (circulation of a wing pitching while it translates)".into(),
            vec![d],
        ));
    }
    if let Some(d) = probe_signature(b, m, &QUARTER_CHORD, None) {
        candidates.push((
            "|v| v at the quarter chord".into(),
            "a centre of pressure ahead of mid-chord, or the flow seen at another chord point"
                .into(),
            vec![d],
        ));
    }
    for f in DELAYS {
        if let Some(d) = probe_signature(b, m, &NORMAL_FORCE, Some(f)) {
            candidates.push((
                format!("normal force delayed by {f} wingbeats"),
                "a lag: circulation building up, or an induced inflow that follows the force"
                    .into(),
                vec![d],
            ));
        }
    }
    if let Some(d) = weight_at_pose(b, m) {
        candidates.push((
            "the wings' weight at their pose".into(),
            "a convention of the balance, not missing physics: its weight removed pose by pose \
             rather than tared once (declare it with [rig] weight_removed = \"pose_by_pose\" in \
             the sidecar)"
                .into(),
            vec![d],
        ));
    }
    if let Some(d) = moment_reference_directions(b) {
        candidates.push((
            "the moment's reference point".into(),
            "a convention of the balance, not missing physics: its moment taken about another \
             point than the one declared (declare it with [rig] moment_reference_m = [x, z], or \
             fit it with rig.moment_reference_x_m and rig.moment_reference_z_m in [calibrate])"
                .into(),
            d,
        ));
    }
    if let Some(d) = added_mass {
        candidates.push((
            "normal acceleration".into(),
            "an added mass (the air accelerated with the wing)".into(),
            vec![d.to_vec()],
        ));
    }
    let mut regressors: Vec<Regressor> = candidates
        .into_iter()
        .map(|(name, suggests, d)| {
            let directions: Vec<&[f64]> = d.iter().map(Vec::as_slice).collect();
            let system = System::new(
                left,
                &directions,
                (&p.beat_of_row, p.beats),
                b.prepared.channels.len(),
                vec![f64::NEG_INFINITY; d.len()],
                vec![f64::INFINITY; d.len()],
            );
            let all: Vec<usize> = (0..d.len()).collect();
            let before: f64 = system.errors(&[], held_out).iter().sum();
            let after: f64 = system.errors(&all, held_out).iter().sum();
            Regressor {
                name,
                suggests,
                share: 1.0 - after / before.max(f64::MIN_POSITIVE),
            }
        })
        .collect();
    regressors.sort_by(|a, b| b.share.total_cmp(&a.share));
    regressors
}

/// The hint for the residual `left` (weighted, channels end to end: what the selected terms
/// leave) of baseline `b`; `added_mass` is the added mass's signature where it is a candidate.
/// The regressors (four more runs of the model) are ranked whenever what is left stands above
/// the noise, after a selection too (issue 37, item 3): what a selected effect leaves can
/// still follow one of them.
pub(super) fn hint(
    b: &Baseline,
    m: &Measurement,
    left: &[f64],
    added_mass: Option<&[f64]>,
    harmonics: &dyn Fn(&[f64]) -> usize,
) -> Hint {
    let n = b.times.len();
    let sums = PhaseSums::new(b, left);
    let r = repeatability(b, left, &sums);
    // each beat predicted by the others' phase average
    let (share, t) = joint::consistency(&r.gains, r.power.iter().sum());
    let threshold = joint::t_quantile(sums.beats.saturating_sub(1));
    let held_out = sums.beats >= joint::MIN_HELD_OUT_WINGBEATS;
    let worst = (0..b.prepared.channels.len())
        .max_by(|&a, &c| r.systematic[a].total_cmp(&r.systematic[c]))
        .unwrap_or(0);
    // one wingbeat: no other wingbeat predicts it, so its repeatability cannot be judged; the
    // floors the measurement sets judge it instead
    let single_wingbeat_floor_ratio = (sums.beats < 2).then(|| {
        (0..b.prepared.channels.len())
            .map(|c| {
                crate::compare::rms(&left[c * n..(c + 1) * n]) / b.floor[c].max(f64::MIN_POSITIVE)
            })
            .fold(0.0, f64::max)
    });
    let above_noise = match single_wingbeat_floor_ratio {
        Some(ratio) => ratio > FLOOR_MARGIN,
        None => share > joint::MIN_SHARE && (!held_out || t > threshold),
    };
    let window = r
        .window_power
        .iter()
        .max_by(|a, c| a.1.total_cmp(&c.1))
        .map_or_else(String::new, |w| w.0.clone());
    let regressors = if above_noise {
        ranked_regressors(b, m, left, added_mass, &sums, held_out)
    } else {
        Vec::new()
    };
    let channel_left: Vec<f64> = left[worst * n..(worst + 1) * n].to_vec();
    Hint {
        above_noise,
        repeatable_share: share,
        t_statistic: if held_out { t } else { f64::NAN },
        t_threshold: threshold,
        channel: b.prepared.channels[worst].clone(),
        window,
        harmonic: harmonics(&channel_left),
        regressors,
        single_wingbeat_floor_ratio,
    }
}

impl std::fmt::Display for Hint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(ratio) = self.single_wingbeat_floor_ratio {
            write!(
                f,
                "one wingbeat compared, so whether what is left repeats cannot be judged; it is {ratio:.1} times the floor the measurement sets (fitted kinematics and force noise)"
            )?;
            if !self.above_noise {
                return Ok(());
            }
            write!(
                f,
                ", largest in `{}`, in the {}, at harmonic {} of the wingbeat",
                self.channel, self.window, self.harmonic
            )?;
            return self.write_regressors(f);
        }
        if !self.above_noise {
            return write!(
                f,
                "what is left does not stand above the noise on held-out wingbeats ({:.0} % of it repeats from wingbeat to wingbeat)",
                100.0 * self.repeatable_share.max(0.0)
            );
        }
        write!(
            f,
            "what is left stands above the noise on held-out wingbeats ({:.0} % of it repeats from wingbeat to wingbeat), largest in `{}`, in the {}, at harmonic {} of the wingbeat",
            100.0 * self.repeatable_share,
            self.channel,
            self.window,
            self.harmonic
        )?;
        self.write_regressors(f)
    }
}

/// The share of the residual the best regressor must take before the hint names it: below it,
/// no regressor follows what is left (a flapping-only plate has no pitch rate, and a ranking of
/// regressors that all take 0 % names none of them).
pub(super) const MIN_REGRESSOR_SHARE: f64 = 0.05;

impl Hint {
    /// The regressors' part of the hint's words.
    fn write_regressors(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(first) = self.regressors.first() {
            let ranked: Vec<String> = self
                .regressors
                .iter()
                .map(|r| format!("{} ({:.0} %)", r.name, 100.0 * r.share))
                .collect();
            if first.share < MIN_REGRESSOR_SHARE {
                return write!(
                    f,
                    "; none of the kinematic regressors follows it (the best takes {:.0} % of it, under the {:.0} % a hint needs; ranked: {}): the mechanism is of a kind they do not span",
                    100.0 * first.share,
                    100.0 * MIN_REGRESSOR_SHARE,
                    ranked.join(", ")
                );
            }
            write!(
                f,
                "; as a hint of the kind of mechanism to add, not a finding, it follows best {}, which suggests {} (ranked: {})",
                first.name,
                first.suggests,
                ranked.join(", ")
            )?;
        }
        Ok(())
    }
}
