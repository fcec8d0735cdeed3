//! The vortex lattice on the measured deforming wing (`[aero] model = "vortex"`, docs/DOVE.md):
//! both wings and their free wakes at zero wind, each ring node carried to every instant by the
//! markers' map.
//!
//! The lattice is built on the film's outline in the markers' reference plane `(u, v)`
//! ([`super::map`]): `y` along `u` from the root's leading-edge marker, `x` along `v` signed so
//! the leading edge is ahead. At each step every body-frame lattice point `(x, y)` is the
//! material point `(u, v) = (|y| + u_root, x / sign)`, and its position and velocity are the
//! map's weights applied to the markers' fitted positions and velocities
//! ([`crate::aero::vortex::Deformation`]); the right wing (`y < 0`) is the left one's mirror
//! image across the rig's `x`-`z` plane, as the seed assumes. The solver is the scenes' unsteady
//! vortex-lattice method (`crate::aero::vortex`, Katz & Plotkin 13.12), with:
//! - Polhamus's leading-edge suction analogy (on by default, `leading_edge_vortex = 1`): at
//!   zero wind a wing that flaps face on is at 90 deg to its own motion, and the attached
//!   lattice's suction along the chord would be a thrust no separated flow makes (a rigid flat
//!   plate: 33 gf of mean thrust without it, 0.0 with it);
//! - a wake core that starts at `wake_core_m` and grows with the wake's age as a diffusing
//!   Lamb-Oseen core, `r_c^2 = r_0^2 + 4 alpha nu_eff tau`
//!   ([`crate::aero::vortex::VortexSolver::set_wake_core_growth`]): at zero wind the wing sweeps
//!   back through the sheet it shed half a stroke before, and a core small enough to leave the
//!   trailing edge's collocation points alone (`r_0` below half an element) would meet that
//!   sheet nearly singular. By default `r_0` is a tenth of the mean chord and `nu_eff` makes the
//!   core three tenths of it a quarter cycle later (the synthetic Dove: 7.1 mm and 2e-3 m^2/s,
//!   within the band where its lift is smooth and moves by 2 % across cores and steps,
//!   docs/DOVE.md; a physical eddy viscosity would be about ten times smaller: the growth is a
//!   regularisation).
//!
//! The run starts from rest at the phase origin (t/T = 0, the flap maximum), steps `cycles`
//! cycles of `steps_per_cycle` equal steps, and keeps the last cycle, by then periodic; forces at
//! other phases are its trigonometric interpolation (exact at the steps).

use super::DeformingWing;
use super::map::apply;
use super::wing::{LatticeSettings, MarkerRole};
use crate::aero::vortex::{
    Deformation, Lattice, StepMotion, VortexSettings, VortexSolver, WingFrame,
};
use crate::geometry::Planform;
use crate::induced::{CoreModel, Engine, EngineError};
use glam::{DMat3, DVec3};
use std::sync::Arc;

/// The lattice's force on the measured (left) wing over its last cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeCycle {
    /// The force at the steps `k / steps_per_cycle` of the cycle (phase from the flap maximum),
    /// rig frame, N.
    pub force: Vec<DVec3>,
    /// The wake's initial core and its growth as used, m and m^2/s.
    pub wake_core_m: f64,
    /// `nu_eff`, m^2/s.
    pub wake_core_growth_m2_s: f64,
    /// The solver's warnings about the lattice (strips the wake's core reaches).
    pub warnings: Vec<String>,
    /// `force`'s trigonometric series ([`harmonics`]), computed once for [`Self::at`].
    series: Vec<(DVec3, DVec3)>,
}

impl LatticeCycle {
    /// The force at phase `p` (t/T, any real): the trigonometric interpolation of the steps.
    pub fn at(&self, p: f64) -> DVec3 {
        evaluate(&self.series, p)
    }
}

/// The coefficients `(a_h, b_h)`, `h = 0 ..= n / 2`, of the trigonometric series through `n`
/// equally spaced samples of one period, `f(p) = sum_h a_h cos(2 pi h p) + b_h sin(2 pi h p)`
/// (Press et al., *Numerical Recipes*, 3rd ed., 12.1: the discrete Fourier series through the
/// samples; for even `n` the Nyquist term is taken as a cosine, so the series is real).
fn harmonics(samples: &[DVec3]) -> Vec<(DVec3, DVec3)> {
    let n = samples.len();
    let tau = std::f64::consts::TAU;
    (0..=n / 2)
        .map(|h| {
            let (mut a, mut b) = (DVec3::ZERO, DVec3::ZERO);
            for (k, s) in samples.iter().enumerate() {
                let ph = tau * (h * k) as f64 / n as f64;
                a += *s * ph.cos();
                b += *s * ph.sin();
            }
            let weight = if h == 0 || 2 * h == n { 1.0 } else { 2.0 } / n as f64;
            (weight * a, weight * b)
        })
        .collect()
}

/// The series of [`harmonics`] at phase `p`.
fn evaluate(series: &[(DVec3, DVec3)], p: f64) -> DVec3 {
    let tau = std::f64::consts::TAU;
    series
        .iter()
        .enumerate()
        .map(|(h, (a, b))| {
            let ph = tau * h as f64 * p;
            *a * ph.cos() + *b * ph.sin()
        })
        .sum()
}

/// The film's outline in the map's reference plane as a planform, with the sign that puts the
/// leading edge ahead (`+x`) and the root leading edge's `u`.
pub fn film_planform(wing: &DeformingWing) -> (Planform, f64, f64) {
    let reference: Vec<DVec3> = wing.markers_at(0.0).iter().map(|s| s[0]).collect();
    let uv: Vec<[f64; 2]> = reference.iter().map(|p| wing.map.uv(*p)).collect();
    let le = wing.build.with_role(MarkerRole::LeadingEdge);
    let te = wing.build.with_role(MarkerRole::TrailingEdge);
    let sign = if uv[le[0]][1] > uv[te[0]][1] {
        1.0
    } else {
        -1.0
    };
    let u_root = uv[le[0]][0];
    let outline: Vec<[f64; 2]> = wing
        .build
        .film
        .outline
        .iter()
        .map(|&i| [sign * uv[i][1], uv[i][0] - u_root])
        .collect();
    (Planform { outline }, sign, u_root)
}

/// The wake core's defaults for a wing of mean chord `c` and period `t`: `r_0 = 0.1 c`, and the
/// `nu_eff` that makes the core `0.3 c` a quarter cycle later, `((0.3 c)^2 - r_0^2) / (alpha t)`.
pub fn default_wake_core(mean_chord_m: f64, period_s: f64) -> (f64, f64) {
    let r0 = 0.1 * mean_chord_m;
    let later = 0.3 * mean_chord_m;
    let growth = (later * later - r0 * r0)
        / (4.0 * crate::induced::kernels::LAMB_OSEEN_ALPHA * 0.25 * period_s);
    (r0, growth)
}

/// Runs the lattice on `wing` with `settings` and density `rho`, kg/m^3 (module docs).
pub fn lattice_cycle(
    wing: &DeformingWing,
    settings: &LatticeSettings,
    rho: f64,
) -> Result<LatticeCycle, EngineError> {
    let (planform, sign, u_root) = film_planform(wing);
    let moments = planform.moments();
    let mean_chord = moments.area / planform.span().max(f64::MIN_POSITIVE);
    let period = wing.stroke.period_s;
    let (r0_default, growth_default) = default_wake_core(mean_chord, period);
    let r0 = settings.wake_core_m.unwrap_or(r0_default);
    let growth = settings.wake_core_growth_m2_s.unwrap_or(growth_default);
    let lattices = vec![
        Lattice::new(&planform, settings.strips, settings.elements, 1.0),
        Lattice::new(&planform, settings.strips, settings.elements, -1.0),
    ];
    let vortex = VortexSettings {
        free_wake: true,
        wake_core_radius: r0,
        core: CoreModel::LambOseen,
        interaction: true,
        trailing_legs: true,
        max_wake_rows: None,
        particle_after_rows: None,
        density: rho,
    };
    let mut solver = VortexSolver::new(lattices, vortex, Engine::fast_cpu());
    solver.set_leading_edge_vortex(
        (settings.leading_edge_vortex > 0.0).then_some(settings.leading_edge_vortex),
    );
    solver.set_wake_core_growth(Some(growth));
    let warnings = solver.lattice_warnings();
    // the wings move only by their shape change: the frames stay at rest
    let frame = WingFrame {
        rotation: DMat3::IDENTITY,
        origin: DVec3::ZERO,
        omega: DVec3::ZERO,
        velocity: DVec3::ZERO,
    };
    let frames = [frame, frame];
    let n = settings.steps_per_cycle;
    let dt = period / n as f64;
    let mut force = Vec::with_capacity(n);
    // the map's weights are a small dense solve per point, recomputed at each step: caching
    // them across steps was measured and made no difference beside the solver's cost
    let map = Arc::new(wing.map.clone());
    for k in 0..settings.cycles * n {
        let t = wing.stroke.time_at(0.0) + k as f64 * dt;
        let states: Vec<[DVec3; 3]> = wing.motions.iter().map(|m| m.at(t)).collect();
        let pos: Vec<DVec3> = states.iter().map(|s| s[0]).collect();
        let vel: Vec<DVec3> = states.iter().map(|s| s[1]).collect();
        // the hook must own what it reads
        let map = map.clone();
        let deformation: Deformation = Box::new(move |p: DVec3, _le: f64, _te: f64| {
            let w = map.weights([p.y.abs() + u_root, p.x / sign]);
            let (mut x, mut v) = (apply(&w, &pos), apply(&w, &vel));
            if p.y < 0.0 {
                x.y = -x.y;
                v.y = -v.y;
            }
            Some((x, v))
        });
        let motion = StepMotion {
            frames: &frames,
            air_velocity: DVec3::ZERO,
            dt,
            deformation: Some(&deformation),
        };
        let loads = solver.solve(&motion)?;
        if k >= (settings.cycles - 1) * n {
            force.push(loads.wing_force[0]);
        }
        solver.shed(&motion)?;
    }
    Ok(LatticeCycle {
        series: harmonics(&force),
        force,
        wake_core_m: r0,
        wake_core_growth_m2_s: growth,
        warnings,
    })
}

/// [`lattice_cycle`], run once per wing: the first run is kept on the wing and handed out again
/// while the settings and density are the same (a different request runs afresh, uncached).
pub fn cached_cycle(
    wing: &DeformingWing,
    settings: &LatticeSettings,
    rho: f64,
) -> Result<LatticeCycle, EngineError> {
    if let Some((s, r, run)) = wing.lattice_run.get()
        && s == settings
        && *r == rho
    {
        return Ok(run.clone());
    }
    let run = lattice_cycle(wing, settings, rho)?;
    let _ = wing.lattice_run.set((*settings, rho, run.clone()));
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interpolation_passes_through_the_samples_and_reproduces_a_band_limited_signal() {
        let n = 12;
        let f = |p: f64| {
            let w = std::f64::consts::TAU * p;
            DVec3::new(1.0 + w.cos(), (3.0 * w).sin(), (6.0 * w).cos())
        };
        let samples: Vec<DVec3> = (0..n).map(|k| f(k as f64 / n as f64)).collect();
        for k in 0..n {
            let p = k as f64 / n as f64;
            assert!((evaluate(&harmonics(&samples), p) - samples[k]).length() < 1e-12);
        }
        // harmonics below the Nyquist one are reproduced between the samples too
        let g = |p: f64| {
            let w = std::f64::consts::TAU * p;
            DVec3::new(1.0 + w.cos(), (3.0 * w).sin(), (5.0 * w).cos())
        };
        let samples: Vec<DVec3> = (0..n).map(|k| g(k as f64 / n as f64)).collect();
        for p in [0.013, 0.4, 0.77] {
            assert!((evaluate(&harmonics(&samples), p) - g(p)).length() < 1e-12);
        }
    }

    #[test]
    fn the_default_core_reaches_three_tenths_of_the_chord_a_quarter_cycle_later() {
        let (r0, nu) = default_wake_core(0.08, 1.0 / 6.0);
        assert!((r0 - 0.008).abs() < 1e-15);
        let r = (r0 * r0 + 4.0 * crate::induced::kernels::LAMB_OSEEN_ALPHA * nu / 24.0).sqrt();
        assert!((r - 0.024).abs() < 1e-12, "{r}");
    }
}
