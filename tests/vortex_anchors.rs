//! The vortex method against the classical unsteady aerofoil results (issue 4, PHYSICS.md
//! section 5), in 2-D mode: one strip of span 1000 chords with the tip-vortex downwash off
//! (`tip_vortex_downwash = false`: 2-D strips, each strip's vortices infinite lines).

mod common;

use flapsim::aero::vortex::{
    Lattice, StepMotion, TrailingEdgeClosure, VortexSettings, VortexSolver, WingFrame,
};
use flapsim::geometry::{Planform, StripSpacing};
use flapsim::induced::{CoreModel, Engine};
use glam::{DMat3, DQuat, DVec3};

const SPAN: f64 = 1000.0;

/// The 2-D strip with its frame origin (the pitch axis) `axis` chords behind the leading edge,
/// its trailing-edge ring closed `closure` chords behind the trailing edge (`None`: a quarter
/// element, as built).
fn solver_2d_about(nc: usize, axis: f64, closure: Option<f64>) -> VortexSolver {
    // chord 1; the strip's centre is at mid-span
    let planform = Planform::rectangle(SPAN, 1.0, axis);
    let settings = VortexSettings {
        free_wake: false,
        wake_core_radius: 0.0,
        core: CoreModel::Rankine,
        interaction: true,
        trailing_legs: false,
        max_wake_rows: None,
        particle_after_rows: None,
        density: 1.0,
    };
    let mut lattice = Lattice::new(&planform, 1, nc, 1.0);
    if let Some(length) = closure {
        lattice.close_trailing_edge(length);
    }
    VortexSolver::new(vec![lattice], settings, Engine::reference())
}

/// The 2-D strip (pitch axis at the leading edge) with its trailing-edge rings closed as
/// `closure` says; `step_travel` is the free stream's travel in one step, of which the
/// free-stream quarter step takes `STEP_FRACTION` (the scene's rule, `sim::Model`).
fn solver_closed(nc: usize, closure: TrailingEdgeClosure, step_travel: f64) -> VortexSolver {
    let mut solver = solver_2d_about(
        nc,
        0.0,
        (closure == TrailingEdgeClosure::QuarterStep)
            .then_some(TrailingEdgeClosure::STEP_FRACTION * step_travel),
    );
    solver.set_relative_closure(closure == TrailingEdgeClosure::QuarterRelativeStep);
    solver
}

/// Impulsive start at angle of attack `alpha`: C_L at each step with s = 2 U t / c.
fn wagner(
    nc: usize,
    steps_per_chord: usize,
    s_max: f64,
    alpha: f64,
    closure: TrailingEdgeClosure,
) -> Vec<(f64, f64)> {
    let u = 1.0;
    let dt = 1.0 / (steps_per_chord as f64 * u);
    let mut solver = solver_closed(nc, closure, u * dt);
    // the plate pitched nose up by alpha about its leading edge (rotation about -Y)
    let frame = WingFrame {
        rotation: DMat3::from_quat(DQuat::from_axis_angle(DVec3::NEG_Y, alpha)),
        origin: DVec3::new(0.0, -0.5 * SPAN, 0.0),
        omega: DVec3::ZERO,
        velocity: DVec3::ZERO,
    };
    let air = DVec3::new(-u, 0.0, 0.0);
    let mut out = Vec::new();
    let mut k = 0;
    loop {
        let t = k as f64 * dt;
        let s = 2.0 * u * t;
        if s > s_max {
            break;
        }
        let loads = solver.solve(&StepMotion::rigid(&[frame], air, dt)).unwrap();
        out.push((s, loads.wing_force[0].z / (0.5 * u * u * SPAN)));
        solver.shed(&StepMotion::rigid(&[frame], air, dt)).unwrap();
        k += 1;
    }
    out
}

/// Wagner's function, exact values (PHYSICS.md section 5; Jones's fit between them is not used).
const WAGNER: [(f64, f64); 3] = [(4.0, 0.7580), (10.0, 0.8750), (20.0, 0.9366)];

fn at(series: &[(f64, f64)], s: f64) -> f64 {
    // linear interpolation between steps
    let i = series.iter().position(|p| p.0 >= s).unwrap();
    let (a, b) = (series[i - 1], series[i]);
    a.1 + (b.1 - a.1) * (s - a.0) / (b.0 - a.0)
}

#[test]
#[ignore]
fn wagner_study() {
    let alpha = 1f64.to_radians();
    let cases = [
        (1, 1),
        (1, 4),
        (1, 16),
        (4, 4),
        (4, 8),
        (8, 8),
        (8, 16),
        (16, 16),
    ];
    for ((nc, spc), closure) in cases.into_iter().flat_map(|c| {
        [
            (c, TrailingEdgeClosure::QuarterElement),
            (c, TrailingEdgeClosure::QuarterStep),
        ]
    }) {
        let w = wagner(nc, spc, 21.0, alpha, closure);
        let r: Vec<String> = WAGNER
            .iter()
            .map(|(s, phi)| {
                format!(
                    "s={s}: {:.4} ({:+.2} %)",
                    at(&w, *s) / (2.0 * std::f64::consts::PI * alpha),
                    100.0 * (at(&w, *s) / (2.0 * std::f64::consts::PI * alpha) / phi - 1.0)
                )
            })
            .collect();
        eprintln!("nc {nc} steps/chord {spc} {closure:?}: {}", r.join(", "));
    }
}

/// Harmonic plunge `h = H sin(w t)` (h positive down, as in Theodorsen's theory) at reduced
/// frequency `k = w b / U`: the complex amplitude of C_L per unit `h` over the last cycle, and the
/// mean thrust coefficient `T / (q c)` over the last cycle.
fn plunge(k: f64, h_amp: f64, nc: usize, cycles: usize) -> (num_complex_lite::C, f64) {
    plunge_stepped(k, h_amp, nc, 1, cycles, TrailingEdgeClosure::QuarterElement)
}

/// [`plunge`] with `steps_per_element` steps while the air passes one element, the
/// trailing-edge ring closed as `closure` says.
fn plunge_stepped(
    k: f64,
    h_amp: f64,
    nc: usize,
    steps_per_element: usize,
    cycles: usize,
    closure: TrailingEdgeClosure,
) -> (num_complex_lite::C, f64) {
    let (u, c) = (1.0, 1.0);
    let b = 0.5 * c;
    let w = k * u / b;
    let period = 2.0 * std::f64::consts::PI / w;
    let dt = c / (nc as f64 * u) / steps_per_element as f64;
    let steps_per_cycle = (period / dt).round() as usize;
    let dt = period / steps_per_cycle as f64;
    let mut solver = solver_closed(nc, closure, u * dt);
    let air = DVec3::new(-u, 0.0, 0.0);
    let q = 0.5 * u * u * c * SPAN;
    let (mut cl_hat, mut h_hat, mut thrust) = (
        num_complex_lite::C::default(),
        num_complex_lite::C::default(),
        0.0,
    );
    let total = cycles * steps_per_cycle;
    for step in 0..total {
        let t = step as f64 * dt;
        let h = h_amp * (w * t).sin();
        let hdot = h_amp * w * (w * t).cos();
        let frame = WingFrame {
            rotation: DMat3::IDENTITY,
            origin: DVec3::new(0.0, -0.5 * SPAN, -h),
            omega: DVec3::ZERO,
            velocity: DVec3::new(0.0, 0.0, -hdot),
        };
        let loads = solver.solve(&StepMotion::rigid(&[frame], air, dt)).unwrap();
        let f = loads.wing_force[0];
        if step >= total - steps_per_cycle {
            let e = num_complex_lite::C::expi(-w * t);
            cl_hat = cl_hat + e.scale(f.z / q);
            h_hat = h_hat + e.scale(h);
            thrust += f.x / q; // thrust is along +X (the plate's forward direction)
        }
        solver.shed(&StepMotion::rigid(&[frame], air, dt)).unwrap();
    }
    (cl_hat.div(h_hat), thrust / steps_per_cycle as f64)
}

/// Harmonic pitch `alpha = A sin(w t)` about the quarter chord: the complex amplitude of C_L per
/// unit alpha over the last cycle.
fn pitch(k: f64, amp: f64, nc: usize, cycles: usize) -> num_complex_lite::C {
    let (u, c) = (1.0, 1.0);
    let w = k * u / (0.5 * c);
    let period = 2.0 * std::f64::consts::PI / w;
    let steps_per_cycle = (period / (c / (nc as f64 * u))).round() as usize;
    let dt = period / steps_per_cycle as f64;
    // the pivot at the quarter chord: the leading edge a quarter chord ahead of the frame origin
    let mut solver = solver_2d_about(nc, 0.25, None);
    let air = DVec3::new(-u, 0.0, 0.0);
    let q = 0.5 * u * u * c * SPAN;
    let (mut cl_hat, mut a_hat) = (
        num_complex_lite::C::default(),
        num_complex_lite::C::default(),
    );
    let total = cycles * steps_per_cycle;
    for step in 0..total {
        let t = step as f64 * dt;
        let (alpha, rate) = (amp * (w * t).sin(), amp * w * (w * t).cos());
        let frame = WingFrame {
            rotation: DMat3::from_quat(DQuat::from_axis_angle(DVec3::NEG_Y, alpha)),
            origin: DVec3::new(0.0, -0.5 * SPAN, 0.0),
            omega: DVec3::NEG_Y * rate,
            velocity: DVec3::ZERO,
        };
        let loads = solver.solve(&StepMotion::rigid(&[frame], air, dt)).unwrap();
        if step >= total - steps_per_cycle {
            let e = num_complex_lite::C::expi(-w * t);
            cl_hat = cl_hat + e.scale(loads.wing_force[0].z / q);
            a_hat = a_hat + e.scale(alpha);
        }
        solver.shed(&StepMotion::rigid(&[frame], air, dt)).unwrap();
    }
    cl_hat.div(a_hat)
}

/// Theodorsen for pitch about the quarter chord (a = -1/2):
/// `C_L / alpha = pi (i k + a k^2) + 2 pi C(k) (1 + i k (1/2 - a))`.
fn theodorsen_cl_per_alpha(k: f64) -> num_complex_lite::C {
    use num_complex_lite::C;
    let ck = theodorsen_c(k);
    let (pi, a) = (std::f64::consts::PI, -0.5);
    C::new(pi * a * k * k, pi * k) + ck.mul(C::new(1.0, k * (0.5 - a))).scale(2.0 * pi)
}

/// A minimal complex number for the phasors of these tests.
mod num_complex_lite {
    #[derive(Debug, Clone, Copy, Default, PartialEq)]
    pub(crate) struct C {
        pub re: f64,
        pub im: f64,
    }
    impl C {
        pub(crate) fn new(re: f64, im: f64) -> Self {
            Self { re, im }
        }
        pub(crate) fn expi(x: f64) -> Self {
            Self::new(x.cos(), x.sin())
        }
        pub(crate) fn scale(self, s: f64) -> Self {
            Self::new(self.re * s, self.im * s)
        }
        pub(crate) fn mul(self, o: Self) -> Self {
            Self::new(
                self.re * o.re - self.im * o.im,
                self.re * o.im + self.im * o.re,
            )
        }
        pub(crate) fn div(self, o: Self) -> Self {
            let d = o.re * o.re + o.im * o.im;
            Self::new(
                (self.re * o.re + self.im * o.im) / d,
                (self.im * o.re - self.re * o.im) / d,
            )
        }
        pub(crate) fn abs(self) -> f64 {
            self.re.hypot(self.im)
        }
        pub(crate) fn arg(self) -> f64 {
            self.im.atan2(self.re)
        }
    }
    impl std::ops::Add for C {
        type Output = C;
        fn add(self, o: C) -> C {
            C::new(self.re + o.re, self.im + o.im)
        }
    }
}

/// Theodorsen's function `C(k)` at the reduced frequencies the anchors use (PHYSICS.md
/// section 5: C(0.1) = 0.83192 - 0.17230 i, C(0.5) = 0.59794 - 0.15071 i, C(1) = 0.53943 -
/// 0.10027 i).
fn theodorsen_c(k: f64) -> num_complex_lite::C {
    const TABLE: [(f64, f64, f64); 3] = [
        (0.1, 0.83192, -0.17230),
        (0.5, 0.59794, -0.15071),
        (1.0, 0.53943, -0.10027),
    ];
    let &(_, re, im) = TABLE
        .iter()
        .find(|e| e.0 == k)
        .expect("C(k) is tabulated at this k");
    num_complex_lite::C::new(re, im)
}

/// Theodorsen for pure plunge (h down, L up): `L = pi rho b^2 h'' + 2 pi rho U b C(k) h'`, so per
/// unit h, `C_L / h = (-pi k^2 + 2 pi i k C(k)) / b` with `C_L = L / (rho U^2 b)`.
fn theodorsen_cl_per_h(k: f64) -> num_complex_lite::C {
    use num_complex_lite::C;
    let ck = theodorsen_c(k);
    let b = 0.5;
    (C::new(-std::f64::consts::PI * k * k, 0.0)
        + C::new(0.0, 2.0 * std::f64::consts::PI * k).mul(ck))
    .scale(1.0 / b)
}

/// Chordwise elements at a fixed step, c / (16 U), in plunge (k = 0.5 and 1, h = 0.05 c, 8
/// cycles): how the lift amplitude and Garrick's thrust converge from one lumped vortex to 16
/// elements with the quarter-element and quarter-step closures (docs/VORTEX.md, the butterfly's
/// chordwise gap). Run with `cargo test --release --test vortex_anchors -- --ignored --nocapture`.
#[test]
#[ignore]
fn chordwise_thrust_study() {
    for (k, garrick) in [(0.5, 0.29864), (1.0, 0.94576)] {
        let theory = theodorsen_cl_per_h(k);
        for nc in [1, 2, 4, 8, 16] {
            for closure in [
                TrailingEdgeClosure::QuarterElement,
                TrailingEdgeClosure::QuarterStep,
            ] {
                let (got, ct) = plunge_stepped(k, 0.05, nc, 16 / nc, 8, closure);
                eprintln!(
                    "k {k} nc {nc:2} {closure:?}: |C_L/h| {:+.2} %, phase {:+.2} deg, thrust vs Garrick {:+.2} %",
                    100.0 * (got.abs() / theory.abs() - 1.0),
                    (got.arg() - theory.arg()).to_degrees(),
                    100.0 * (ct / (0.05f64 / 0.5).powi(2) / garrick - 1.0)
                );
            }
        }
    }
}

/// Plunge with steps shorter than the elements (4 elements, 1 and 4 steps an element), the
/// trailing-edge ring closed a quarter element or a quarter step behind the trailing edge
/// (docs/VORTEX.md). Run with `cargo test --release --test vortex_anchors -- --ignored --nocapture`.
#[test]
#[ignore]
fn theodorsen_closure_study() {
    for k in [0.5, 1.0] {
        let theory = theodorsen_cl_per_h(k);
        for (nc, spe) in [(4, 1), (4, 4), (16, 1)] {
            for closure in [
                TrailingEdgeClosure::QuarterElement,
                TrailingEdgeClosure::QuarterStep,
                TrailingEdgeClosure::QuarterRelativeStep,
            ] {
                let (got, ct) = plunge_stepped(k, 0.05, nc, spe, 8, closure);
                eprintln!(
                    "k {k} nc {nc} steps/element {spe} {closure:?}: |C_L/h| {:+.2} %, phase {:+.2} deg, C_T/H*^2 {:.4}",
                    100.0 * (got.abs() / theory.abs() - 1.0),
                    (got.arg() - theory.arg()).to_degrees(),
                    ct / (0.05f64 / 0.5).powi(2)
                );
            }
        }
    }
}

#[test]
#[ignore]
fn theodorsen_study() {
    for k in [0.1, 0.5, 1.0] {
        let theory = theodorsen_cl_per_h(k);
        for nc in [4, 8, 16] {
            let cycles = if k < 0.3 { 3 } else { 8 };
            let (got, ct) = plunge(k, 0.05, nc, cycles);
            let hstar2 = (0.05f64 / 0.5).powi(2);
            eprintln!(
                "k {k} nc {nc}: |C_L/h| {:.4} vs {:.4} ({:+.2} %), phase {:.2} vs {:.2} deg, C_T/H*^2 {:.4}",
                got.abs(),
                theory.abs(),
                100.0 * (got.abs() / theory.abs() - 1.0),
                got.arg().to_degrees(),
                theory.arg().to_degrees(),
                ct / hstar2
            );
        }
    }
}

#[test]
fn wagner_impulsive_start_is_matched_at_converged_settings() {
    // converged settings: 16 chordwise elements, dt = c / (16 U) (one element length per step;
    // finer steps than the element make the near wake rings shorter than the elements and worse,
    // see the study). Halving the elements from 16 to 8 moves C_L by under 1 % at s >= 4.
    let alpha = 1f64.to_radians();
    let fine = wagner(16, 16, 21.0, alpha, TrailingEdgeClosure::QuarterElement);
    let coarse = wagner(8, 8, 21.0, alpha, TrailingEdgeClosure::QuarterElement);
    let two_pi_alpha = 2.0 * std::f64::consts::PI * alpha;
    for (s, phi) in WAGNER {
        let got = at(&fine, s) / two_pi_alpha;
        assert!(
            (got / phi - 1.0).abs() < 0.03,
            "s = {s}: {got} vs Wagner {phi}"
        );
        assert!(
            (at(&coarse, s) / at(&fine, s) - 1.0).abs() < 0.01,
            "not converged at s = {s}"
        );
    }
}

#[test]
fn one_lumped_vortex_at_a_quarter_chord_step_overshoots_wagner_early() {
    // One element at dt = c / (4U): +12.7 % at s = 4, +4.1 % at s = 10, +1.3 % at s = 20. The
    // element's ring ends a quarter chord behind the trailing edge and the shed rings are a
    // quarter chord long: the newest wake vorticity, which holds the lift back early, sits on
    // average farther from the three-quarter-chord collocation point than the continuous wake it
    // stands for, so the lift rises too fast; as the wake leaves the difference fades.
    let alpha = 1f64.to_radians();
    let w = wagner(1, 4, 21.0, alpha, TrailingEdgeClosure::QuarterElement);
    let two_pi_alpha = 2.0 * std::f64::consts::PI * alpha;
    let error_at = |w: &[(f64, f64)], s: f64, phi: f64| at(w, s) / two_pi_alpha / phi - 1.0;
    assert!(error_at(&w, 4.0, 0.7580) > 0.05);
    assert!(error_at(&w, 20.0, 0.9366).abs() < 0.02);
    // Closing the ring a quarter of the step's travel behind the trailing edge (Katz & Plotkin
    // 13.12) puts the newest shed vorticity nearer: measured +9.4 % at s = 4, +2.8 % at s = 10.
    let q = wagner(1, 4, 21.0, alpha, TrailingEdgeClosure::QuarterStep);
    for (s, phi) in WAGNER {
        let (element, step) = (error_at(&w, s, phi), error_at(&q, s, phi));
        assert!(
            step > 0.0 && step < element,
            "s = {s}: quarter step {step}, quarter element {element}"
        );
    }
}

/// On a plate that does not move, the trailing edge's travel relative to the air is the free
/// stream's, so the relative closure (`quarter_relative_step`, placed by the solver along the
/// relative velocity) is the free-stream quarter step (placed in the lattice along the chord)
/// but for the direction: pitched 1 degree into the wind, the impulsive starts differ by 3e-6 of
/// the lift (measured), against 3 % between either and the quarter-element closure at s = 4.
#[test]
fn the_relative_closure_of_a_plate_at_rest_is_the_free_stream_quarter_step() {
    let alpha = 1f64.to_radians();
    let step = wagner(1, 4, 21.0, alpha, TrailingEdgeClosure::QuarterStep);
    let relative = wagner(1, 4, 21.0, alpha, TrailingEdgeClosure::QuarterRelativeStep);
    let element = wagner(1, 4, 21.0, alpha, TrailingEdgeClosure::QuarterElement);
    let two_pi_alpha = 2.0 * std::f64::consts::PI * alpha;
    for (s, _) in WAGNER {
        let (a, b, c) = (at(&step, s), at(&relative, s), at(&element, s));
        assert!((a - b).abs() < 1e-5 * two_pi_alpha, "s = {s}: {a} vs {b}");
        // and both are off the quarter element's by far more than that at this step
        assert!((c - a).abs() > 5.0 * (a - b).abs(), "s = {s}: {c} vs {a}");
    }
}

#[test]
fn harmonic_plunge_matches_theodorsen_and_garrick() {
    // 16 elements, dt = c / (16 U); the last of 3 (k = 0.1) or 8 cycles. The amplitude error
    // halves with each halving of the element (first order): at k = 1 it is +21.8, +8.7, +3.9 %
    // for 4, 8, 16 elements (the study below).
    let cases = [
        (0.1, 3, None),
        (0.5, 8, Some(0.29864)),
        (1.0, 8, Some(0.94576)),
    ];
    let h = 0.05;
    let hstar2 = (h / 0.5f64).powi(2);
    for (k, cycles, garrick) in cases {
        let theory = theodorsen_cl_per_h(k);
        let (got, ct) = plunge(k, h, 16, cycles);
        assert!(
            (got.abs() / theory.abs() - 1.0).abs() < 0.05,
            "k = {k}: |C_L/h| {} vs {}",
            got.abs(),
            theory.abs()
        );
        let dphase = (got.arg() - theory.arg()).to_degrees();
        assert!(dphase.abs() < 3.0, "k = {k}: phase off by {dphase} deg");
        if let Some(g) = garrick {
            // Garrick: mean thrust coefficient pi k^2 H*^2 (F^2 + G^2)
            assert!(
                (ct / hstar2 / g - 1.0).abs() < 0.03,
                "k = {k}: C_T / H*^2 {} vs Garrick {g}",
                ct / hstar2
            );
        }
    }
}

/// Steady finite wing at small incidence by marching the unsteady solver with a prescribed wake
/// for 40 chords; returns (C_L, C_D near field, TE circulation per strip, strip edges y).
fn steady_wing(
    planform: &Planform,
    ns: usize,
    nc: usize,
    alpha: f64,
) -> (f64, f64, Vec<f64>, Vec<f64>) {
    steady_wing_spaced(planform, ns, nc, alpha, StripSpacing::Uniform)
}

/// [`steady_wing`] with the strips spaced as `spacing` says.
fn steady_wing_spaced(
    planform: &Planform,
    ns: usize,
    nc: usize,
    alpha: f64,
    spacing: StripSpacing,
) -> (f64, f64, Vec<f64>, Vec<f64>) {
    let settings = VortexSettings {
        free_wake: false,
        wake_core_radius: 0.0,
        core: CoreModel::Rankine,
        interaction: true,
        trailing_legs: true,
        max_wake_rows: None,
        particle_after_rows: None,
        density: 1.0,
    };
    let lattice = Lattice::spaced(planform, ns, nc, 1.0, spacing);
    let root_chord = planform
        .outline
        .iter()
        .map(|p| p[0])
        .fold(f64::MIN, f64::max)
        - planform
            .outline
            .iter()
            .map(|p| p[0])
            .fold(f64::MAX, f64::min);
    let mut solver = VortexSolver::new(vec![lattice.clone()], settings, Engine::fast_cpu());
    let u = 1.0;
    let dt = root_chord / (nc as f64 * u);
    let air = DVec3::new(-u * alpha.cos(), 0.0, u * alpha.sin());
    let frame = WingFrame {
        rotation: DMat3::IDENTITY,
        origin: DVec3::ZERO,
        omega: DVec3::ZERO,
        velocity: DVec3::ZERO,
    };
    let steps = (40.0 / (u * dt) * root_chord).round() as usize;
    let mut loads = None;
    for _ in 0..steps {
        loads = Some(solver.solve(&StepMotion::rigid(&[frame], air, dt)).unwrap());
        solver.shed(&StepMotion::rigid(&[frame], air, dt)).unwrap();
    }
    let f = loads.unwrap().wing_force[0];
    let (lift, drag) = flapsim::sim::run::lift_drag_axes(air);
    let q = 0.5 * u * u * planform.moments().area;
    let te: Vec<f64> = (0..lattice.ns)
        .map(|j| solver.gamma()[0][(nc - 1) * lattice.ns + j])
        .collect();
    let edges: Vec<f64> = (0..=lattice.ns)
        .map(|j| lattice.ring_nodes[lattice.node_index(0, j)].y)
        .collect();
    (f.dot(lift) / q, f.dot(drag) / q, te, edges)
}

/// Trefftz-plane induced drag of a planar wake whose trailing vortices leave the strip edges
/// with strengths `Gamma_{j-1} - Gamma_j` (2-D Biot-Savart in the far wake; Katz & Plotkin
/// section 8.3): `D = -rho/2 sum_j Gamma_j w_j dy_j`, `w` the downwash at the strip centres.
fn trefftz_drag_coefficient(gamma: &[f64], edges: &[f64], u: f64, area: f64) -> f64 {
    let n = gamma.len();
    let g = |j: isize| {
        if j < 0 || j as usize >= n {
            0.0
        } else {
            gamma[j as usize]
        }
    };
    let mut drag = 0.0;
    for j in 0..n {
        let yc = 0.5 * (edges[j] + edges[j + 1]);
        let w: f64 = (0..=n)
            .map(|k| {
                (g(k as isize - 1) - g(k as isize)) / (2.0 * std::f64::consts::PI * (yc - edges[k]))
            })
            .sum();
        drag += -0.5 * gamma[j] * w * (edges[j + 1] - edges[j]);
    }
    drag / (0.5 * u * u * area)
}

#[test]
#[ignore]
fn steady_wing_study() {
    let alpha = 2f64.to_radians();
    for ar in [2.0, 4.0, 8.0] {
        // rectangle of chord 1 and span AR (one wing with two free tips)
        for ns in [16, 32, 64] {
            let (cl, cd, g, e) = steady_wing(&Planform::rectangle(ar, 1.0, 0.25), ns, 4, alpha);
            let helm = helmbold_slope(ar);
            let cdi = trefftz_drag_coefficient(&g, &e, 1.0, ar);
            eprintln!(
                "rect AR {ar} ns {ns}: slope {:.4} Helmbold {helm:.4} ({:+.2} %), C_D near {cd:.6} Trefftz {cdi:.6}",
                cl / alpha.sin(),
                100.0 * (cl / alpha.sin() / helm - 1.0)
            );
        }
    }
    for ns in [32, 64] {
        // elliptic planform of full span 4 (as one wing of span 4 with an elliptic chord about mid-span)
        let ar = 4.0;
        let p = elliptic_full_wing(4.0, 4.0 / ar * 4.0 / std::f64::consts::PI);
        let area = p.moments().area;
        let (cl, cd, g, e) = steady_wing(&p, ns, 4, alpha);
        let helm = helmbold_slope(ar);
        let cdi = trefftz_drag_coefficient(&g, &e, 1.0, area);
        eprintln!(
            "ellipse AR {ar} ns {ns}: slope {:.4} Helmbold {helm:.4} ({:+.2} %), C_D near {cd:.6} Trefftz {cdi:.6} C_L^2/(pi AR) {:.6}",
            cl / alpha.sin(),
            100.0 * (cl / alpha.sin() / helm - 1.0),
            cl * cl / (std::f64::consts::PI * ar)
        );
    }
}

/// A complete elliptic wing of span `b` and root chord `c0` as one lattice (y from 0 to b, the
/// chord elliptic about y = b/2), quarter-chord line straight.
fn elliptic_full_wing(b: f64, c0: f64) -> Planform {
    let n = 200;
    let mut le = Vec::new();
    let mut te = Vec::new();
    for i in 0..=n {
        let th = std::f64::consts::PI * i as f64 / n as f64;
        let y = 0.5 * b * (1.0 - th.cos());
        let c = c0 * th.sin();
        le.push([0.25 * c, y]);
        te.push([-0.75 * c, y]);
    }
    let mut outline: Vec<[f64; 2]> = te;
    outline.extend(le.into_iter().rev().skip(1).take(n - 1));
    outline.dedup();
    Planform { outline }
}

#[test]
fn elliptic_wing_lift_slope_and_induced_drag_match_helmbold_and_the_trefftz_plane() {
    // AR 4 elliptic wing, 32 strips x 4 elements, 40 chords of prescribed wake (steady): the lift
    // slope sits 3.2 % below Helmbold (3.4 % at 64 strips) and the Trefftz-plane induced drag
    // 2.2 % below C_L^2 / (pi AR) (1.0 % at 64 strips).
    let alpha = 2f64.to_radians();
    let ar = 4.0;
    let p = elliptic_full_wing(4.0, 16.0 / (ar * std::f64::consts::PI));
    let area = p.moments().area;
    assert!(
        (4.0 * 4.0 / area - ar).abs() < 0.01,
        "aspect ratio {}",
        16.0 / area
    );
    let (cl, _, g, e) = steady_wing(&p, 32, 4, alpha);
    let helmbold = helmbold_slope(ar);
    assert!(
        (cl / alpha.sin() / helmbold - 1.0).abs() < 0.05,
        "slope {} vs Helmbold {helmbold}",
        cl / alpha.sin()
    );
    let cdi = trefftz_drag_coefficient(&g, &e, 1.0, area);
    let ideal = cl * cl / (std::f64::consts::PI * ar);
    assert!(
        (cdi / ideal - 1.0).abs() < 0.05,
        "induced drag {cdi} vs {ideal}"
    );
}

#[test]
fn cosine_spaced_lattice_converges_to_the_same_circular_wing() {
    // The circular wing of the test above with cosine-spaced strips (narrow at both tips):
    // measured 1.8952, 1.8442, 1.8173 at 16, 32, 64 strips, first order like the uniform
    // strips (and no closer at equal count: 1.8478, 1.8187, 1.8037), extrapolating to 1.7904,
    // within 0.1 % of the exact 1.790: the spacing changes the path, not the limit.
    let alpha = 2f64.to_radians();
    let circle = elliptic_full_wing(1.0, 1.0);
    let slope =
        |ns: usize| steady_wing_spaced(&circle, ns, 4, alpha, StripSpacing::Cosine).0 / alpha.sin();
    let (coarse, fine) = (slope(32), slope(64));
    let extrapolated = 2.0 * fine - coarse;
    assert!(
        (extrapolated / 1.790 - 1.0).abs() < 0.01,
        "extrapolated {extrapolated} (32 strips {coarse}, 64 strips {fine})"
    );
}

#[test]
fn rectangular_wing_of_aspect_ratio_2_matches_helmbold() {
    // 2.6 % below Helmbold at 32 strips. At AR 4 and 8 the converged ring lattice sits about 7 %
    // below Helmbold (docs/VORTEX.md: a plain numpy lattice gives the same figures), so those two
    // are asserted against Tuck's rectangular-wing slope instead
    // (`rectangular_wings_of_aspect_ratio_4_and_8_converge_to_tucks_lifting_surface_slope`):
    // Helmbold's is an elliptic-wing formula, 2.2 % high even on the circular wing, whose exact
    // value the lattice matches. Tuck's fit is for large aspect ratios and is not used at AR 2.
    let alpha = 2f64.to_radians();
    let (cl, _, _, _) = steady_wing(&Planform::rectangle(2.0, 1.0, 0.25), 32, 4, alpha);
    let helmbold = helmbold_slope(2.0);
    assert!(
        (cl / alpha.sin() / helmbold - 1.0).abs() < 0.05,
        "slope {} vs {helmbold}",
        cl / alpha.sin()
    );
}

#[test]
#[ignore]
fn theodorsen_pitch_study() {
    for k in [0.1, 0.5, 1.0] {
        let theory = theodorsen_cl_per_alpha(k);
        for nc in [8, 16] {
            let got = pitch(k, 2f64.to_radians(), nc, if k < 0.3 { 3 } else { 8 });
            eprintln!(
                "pitch k {k} nc {nc}: |C_L/a| {:.4} vs {:.4} ({:+.2} %), phase {:.2} vs {:.2} deg",
                got.abs(),
                theory.abs(),
                100.0 * (got.abs() / theory.abs() - 1.0),
                got.arg().to_degrees(),
                theory.arg().to_degrees()
            );
        }
    }
}

#[test]
fn harmonic_pitch_about_the_quarter_chord_matches_theodorsen() {
    // 16 elements, dt = c / (16 U), amplitude 2 deg: +0.10 %, +1.69 %, +3.22 % in amplitude and
    // 0.35, 1.14, 1.07 deg in phase at k = 0.1, 0.5, 1 (8 elements: +0.18, +3.23, +7.14 %)
    for (k, cycles) in [(0.1, 3), (0.5, 8), (1.0, 8)] {
        let theory = theodorsen_cl_per_alpha(k);
        let got = pitch(k, 2f64.to_radians(), 16, cycles);
        assert!(
            (got.abs() / theory.abs() - 1.0).abs() < 0.05,
            "k = {k}: |C_L/alpha| {} vs {}",
            got.abs(),
            theory.abs()
        );
        assert!(
            (got.arg() - theory.arg()).to_degrees().abs() < 3.0,
            "k = {k}: phase {} vs {}",
            got.arg().to_degrees(),
            theory.arg().to_degrees()
        );
    }
}

/// 2-D strips are strip theory: on a wing of AR 2 cut into 8 strips a quarter chord wide (one
/// element each, dt = c / (4U): the setting whose legless finite segments diverged within five
/// steps before the 2-D mode saw each strip's vortices as infinite lines), every strip carries
/// per unit span the lift of the single 1000-chord strip, to round-off, through an impulsive
/// start to s = 40; with the tip vortices on, the same wing lifts between 20 and 60 % of that
/// (measured 0.436; Helmbold's slope for AR 2 over 2 pi is 0.41, and at s = 40 the 2-D section
/// is still about 3 % short of its steady lift, Wagner's function).
#[test]
fn narrow_2d_strips_each_carry_the_lift_of_one_2d_section() {
    let alpha = 5f64.to_radians();
    let (u, steps_per_chord, s_max) = (1.0, 4, 40.0);
    let section = wagner(
        1,
        steps_per_chord,
        s_max,
        alpha,
        TrailingEdgeClosure::QuarterElement,
    );
    let (span, ns) = (2.0, 8);
    let run = |legs: bool| {
        let settings = VortexSettings {
            free_wake: false,
            wake_core_radius: 0.0,
            core: CoreModel::Rankine,
            interaction: true,
            trailing_legs: legs,
            max_wake_rows: None,
            particle_after_rows: None,
            density: 1.0,
        };
        let planform = Planform::rectangle(span, 1.0, 0.0);
        let mut solver = VortexSolver::new(
            vec![Lattice::new(&planform, ns, 1, 1.0)],
            settings,
            Engine::reference(),
        );
        let frame = WingFrame {
            rotation: DMat3::from_quat(DQuat::from_axis_angle(DVec3::NEG_Y, alpha)),
            origin: DVec3::new(0.0, -0.5 * span, 0.0),
            omega: DVec3::ZERO,
            velocity: DVec3::ZERO,
        };
        let air = DVec3::new(-u, 0.0, 0.0);
        let dt = 1.0 / (steps_per_chord as f64 * u);
        let mut per_strip = Vec::new(); // C_L of every strip, per step
        for _ in 0..section.len() {
            let loads = solver.solve(&StepMotion::rigid(&[frame], air, dt)).unwrap();
            let width = span / ns as f64;
            per_strip.push(
                loads.element_forces[0]
                    .iter()
                    .map(|f| f.z / (0.5 * u * u * width))
                    .collect::<Vec<f64>>(),
            );
            solver.shed(&StepMotion::rigid(&[frame], air, dt)).unwrap();
        }
        per_strip
    };
    let strips = run(false);
    for (k, (row, (s, cl))) in strips.iter().zip(&section).enumerate() {
        for (j, c) in row.iter().enumerate() {
            assert!(
                (c - cl).abs() <= 1e-9 * cl.abs(),
                "step {k} (s = {s}) strip {j}: C_L {c} vs the 2-D section's {cl}"
            );
        }
    }
    let three_d = run(true);
    let last = |rows: &[Vec<f64>]| rows.last().unwrap().iter().sum::<f64>() / ns as f64;
    let ratio = last(&three_d) / last(&strips);
    eprintln!("AR 2 at s = 40: 3-D / 2-D lift = {ratio:.3}");
    assert!(
        ratio > 0.2 && ratio < 0.6,
        "3-D over 2-D lift of the AR 2 wing at s = 40: {ratio}"
    );
}

#[test]
fn circular_wing_lift_slope_converges_to_the_exact_lifting_surface_value() {
    // The flat circular wing (AR = 4 / pi) has an exact lifting-surface solution: C_L_alpha =
    // 1.790 per radian (Jordan, "Exact solutions for lifting surfaces", AIAA J. 11, 1973; the
    // value as quoted in the lifting-surface literature, not re-derived here). Helmbold's formula,
    // derived for elliptic wings, gives 1.830 (+2.2 %). Measured here (4 chordwise elements,
    // uniform strips, nodes on the outline): 1.8478, 1.8187, 1.8037, 1.7961 at 16, 32, 64, 128
    // strips, first order in the strip count (each difference half the one before), so the
    // Richardson extrapolation 2 C(64) - C(32) = 1.7887 estimates the converged lattice.
    let alpha = 2f64.to_radians();
    let circle = elliptic_full_wing(1.0, 1.0);
    let exact = 1.790;
    let slope = |ns: usize| steady_wing(&circle, ns, 4, alpha).0 / alpha.sin();
    let (coarse, fine) = (slope(32), slope(64));
    let extrapolated = 2.0 * fine - coarse;
    assert!(
        (extrapolated / exact - 1.0).abs() < 0.01,
        "extrapolated slope {extrapolated} (32 strips {coarse}, 64 strips {fine}) vs {exact}"
    );
    // and the lattice approaches it: the error against the exact value falls with refinement
    assert!(
        (fine - exact).abs() < 0.6 * (coarse - exact).abs(),
        "{coarse} -> {fine} against {exact}"
    );
}

#[test]
fn rectangular_wings_of_aspect_ratio_4_and_8_converge_to_tucks_lifting_surface_slope() {
    // Tuck's rectangular flat plate (E. O. Tuck, "Some accurate solutions of the lifting surface
    // integral equation", J. Austral. Math. Soc. Ser. B 35, 1993, 127-144; the fit as given in
    // E. Branlard's welib, `welib/airfoils/wings.py`) against the lattice extrapolated from 32
    // and 64 strips (4 elements), as the circular wing above. Helmbold's elliptic-wing formula
    // is 7.2 % above Tuck's at AR 4 and 7.0 % at AR 8 (docs/VORTEX.md); the 5 % against
    // Helmbold cannot hold for a rectangle whose lift is right. Measured 2026-12-17 (per rad, at 2
    // deg): AR 4 3.6881, 3.6488 at 32, 64 strips, extrapolated 3.6094 against Tuck's 3.6237
    // (-0.39 %); AR 8 4.6691, 4.6268, 4.5845 against 4.5861 (-0.03 %).
    let alpha = 2f64.to_radians();
    for ar in [4.0, 8.0] {
        let slope = |ns: usize| {
            steady_wing(&Planform::rectangle(ar, 1.0, 0.25), ns, 4, alpha).0 / alpha.sin()
        };
        let (coarse, fine) = (slope(32), slope(64));
        let extrapolated = 2.0 * fine - coarse;
        let tuck = tuck_rectangle_slope(ar);
        eprintln!(
            "AR {ar}: {coarse:.4}, {fine:.4} at 32, 64 strips, extrapolated {extrapolated:.4}, \
             Tuck {tuck:.4} ({:+.2} %), Helmbold {:.4}",
            100.0 * (extrapolated / tuck - 1.0),
            helmbold_slope(ar)
        );
        assert!(
            (extrapolated / tuck - 1.0).abs() < 0.01,
            "AR {ar}: extrapolated slope {extrapolated} (32 strips {coarse}, 64 strips {fine}) \
             vs Tuck's {tuck}"
        );
        // converging towards it, at first order
        assert!(
            (fine - tuck).abs() < 0.6 * (coarse - tuck).abs(),
            "AR {ar}: {coarse} -> {fine} against {tuck}"
        );
    }
}

/// Tuck's (1993) lift slope per radian of a flat rectangular wing of aspect ratio `ar`, his fit
/// of accurate lifting-surface solutions for large aspect ratios, `2 pi - pi (ln AR + 2.5620) /
/// AR + 1.404 (ln AR + 3.645) / AR^2` (E. O. Tuck, J. Austral. Math. Soc. Ser. B 35, 1993,
/// 127-144, as given in E. Branlard's welib, `welib/airfoils/wings.py`): 3.6237 at AR 4, 4.5861
/// at AR 8, 4.8384 at AR 10.
fn tuck_rectangle_slope(ar: f64) -> f64 {
    use std::f64::consts::PI;
    2.0 * PI - PI * (ar.ln() + 2.5620) / ar + 1.404 * (ar.ln() + 3.645) / (ar * ar)
}

/// Helmbold's lift slope per radian, `2 pi AR / (2 + sqrt(AR^2 + 4))` (PHYSICS.md section 5:
/// 3.8832 per rad at AR 4), a formula for elliptic wings.
fn helmbold_slope(ar: f64) -> f64 {
    2.0 * std::f64::consts::PI * ar / (2.0 + (ar * ar + 4.0).sqrt())
}

/// The angle the scene's air comes up at, from below the plate (its flow direction's z over its
/// length), rad.
fn incidence(scene: &flapsim::scene::Scene) -> f64 {
    (scene.air_velocity.z / scene.air_velocity.length()).asin()
}

/// A validation scene of `scenes/validation/` (what a user runs with `flapsim run`), edited by
/// `edit`, through the scene pipeline (`Scene::parse`, `Model::from_scene`, `run`) on the CPU:
/// per row, time and the wings' force coefficients along the lift and drag axes of the scene's
/// air (force over `0.5 rho U^2 area`), and the scene.
fn run_validation_scene(
    file: &str,
    area: f64,
    edit: impl FnOnce(&mut toml_edit::DocumentMut),
) -> (Vec<(f64, f64, f64)>, flapsim::scene::Scene) {
    use flapsim::sim::{Model, run};
    let path = common::repo().join("scenes/validation").join(file);
    let mut doc: toml_edit::DocumentMut = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    edit(&mut doc);
    doc["run"]["backend"] = toml_edit::value("cpu");
    let scene = flapsim::scene::Scene::parse(&path, &doc.to_string()).unwrap();
    let out = run::run(&Model::from_scene(&scene), &scene, &mut |_| {});
    assert!(out.error.is_none(), "{file}: {:?}", out.error);
    let (lift, drag) = run::lift_drag_axes(scene.air_velocity);
    let q = 0.5 * scene.density * scene.air_velocity.length_squared() * area;
    let rows = out
        .rows
        .iter()
        .map(|r| {
            let f = r.aero.wing_force[0] + r.aero.wing_force[1];
            (r.t, f.dot(lift) / q, f.dot(drag) / q)
        })
        .collect();
    (rows, scene)
}

/// `scenes/validation/wagner_plate.toml` run as shipped follows Wagner's function within 3 % at
/// s = 4, 10 and 20 (measured +0.67, +0.18, +0.05 %), as the solver-level test above does.
#[test]
fn the_wagner_scene_follows_wagners_function() {
    let (rows, scene) = run_validation_scene("wagner_plate.toml", 1000.0, |_| {});
    let (u, c) = (scene.air_velocity.length(), 1.0);
    let alpha = incidence(&scene);
    let series: Vec<(f64, f64)> = rows
        .iter()
        .map(|&(t, cl, _)| (2.0 * u * t / c, cl / (2.0 * std::f64::consts::PI * alpha)))
        .collect();
    for (s, phi) in WAGNER {
        let got = at(&series, s);
        assert!((got / phi - 1.0).abs() < 0.03, "s = {s}: {got} vs {phi}");
    }
}

/// The complex amplitude of `C_L` per unit of `x(t)` over the last cycle of a harmonic scene
/// (the last `per_cycle` rows before the final one), and the cycle's mean drag coefficient.
fn last_cycle_phasor(
    rows: &[(f64, f64, f64)],
    per_cycle: usize,
    w: f64,
    x: impl Fn(f64) -> f64,
) -> (num_complex_lite::C, f64) {
    let last = &rows[rows.len() - 1 - per_cycle..rows.len() - 1];
    let (mut cl_hat, mut x_hat, mut cd) = (
        num_complex_lite::C::default(),
        num_complex_lite::C::default(),
        0.0,
    );
    for &(t, cl, c_d) in last {
        let e = num_complex_lite::C::expi(-w * t);
        cl_hat = cl_hat + e.scale(cl);
        x_hat = x_hat + e.scale(x(t));
        cd += c_d;
    }
    (cl_hat.div(x_hat), cd / per_cycle as f64)
}

/// `scenes/validation/theodorsen_plunge.toml` and `theodorsen_pitch.toml` (k = 0.5 as shipped)
/// and the same files at k = 0.1 and 1 (frequency and step edited, about one element of air a
/// step, 3 or 8 cycles as above): Theodorsen within 5 % and 3 deg, Garrick's thrust within 3 %.
#[test]
fn the_theodorsen_scenes_match_theodorsen_and_garrick() {
    let h = 0.05;
    for (k, cycles, garrick) in [
        (0.1, 3, None),
        (0.5, 8, Some(0.29864)),
        (1.0, 8, Some(0.94576)),
    ] {
        // U = c = 1: w = 2 k, one step while the air passes about one of the 16 elements
        let w = 2.0 * k;
        let period = 2.0 * std::f64::consts::PI / w;
        let per_cycle = (period * 16.0).round() as usize;
        let edit = |doc: &mut toml_edit::DocumentMut| {
            doc["kinematics"]["frequency_hz"] = toml_edit::value(1.0 / period);
            doc["run"]["dt_s"] = toml_edit::value(period / per_cycle as f64);
            doc["run"]["cycles"] = toml_edit::value(cycles as f64);
        };
        let (rows, _) = run_validation_scene("theodorsen_plunge.toml", 1000.0, edit);
        let (got, cd) = last_cycle_phasor(&rows, per_cycle, w, |t| h * (w * t).sin());
        let theory = theodorsen_cl_per_h(k);
        assert!(
            (got.abs() / theory.abs() - 1.0).abs() < 0.05,
            "plunge k = {k}: |C_L/h| {} vs {}",
            got.abs(),
            theory.abs()
        );
        let dphase = (got.arg() - theory.arg()).to_degrees();
        assert!(
            dphase.abs() < 3.0,
            "plunge k = {k}: phase off by {dphase} deg"
        );
        if let Some(g) = garrick {
            // thrust is the drag coefficient's negative (the air comes along -X)
            let ct = -cd / (h / 0.5f64).powi(2);
            assert!(
                (ct / g - 1.0).abs() < 0.03,
                "k = {k}: C_T / H*^2 {ct} vs {g}"
            );
        }
        let (rows, _) = run_validation_scene("theodorsen_pitch.toml", 1000.0, edit);
        let amp = 2f64.to_radians();
        let (got, _) = last_cycle_phasor(&rows, per_cycle, w, |t| amp * (w * t).sin());
        let theory = theodorsen_cl_per_alpha(k);
        assert!(
            (got.abs() / theory.abs() - 1.0).abs() < 0.05,
            "pitch k = {k}: |C_L/alpha| {} vs {}",
            got.abs(),
            theory.abs()
        );
        let dphase = (got.arg() - theory.arg()).to_degrees();
        assert!(
            dphase.abs() < 3.0,
            "pitch k = {k}: phase off by {dphase} deg"
        );
    }
}

/// `scenes/validation/steady_rectangle.toml` at aspect ratio 2, 4 (as shipped) and 8: the last
/// step's C_L equals the independent textbook horseshoe lattice of `tools/peer_steady_wings.py`
/// (numpy, same 32 x 4 discretisation: 0.22090, 0.32150, 0.40713) within 0.3 %, and at AR 2 the
/// lift slope is within 5 % of Helmbold (AR 4 and 8 sit 5 % and more below it: docs/VORTEX.md).
#[test]
fn the_steady_rectangle_scene_matches_the_textbook_lattice() {
    for (span, textbook) in [(2.0, 0.22090), (4.0, 0.32150), (8.0, 0.40713)] {
        let (rows, scene) = run_validation_scene(
            "steady_rectangle.toml",
            span,
            |doc: &mut toml_edit::DocumentMut| {
                doc["wing"]["planform"]["span_m"] = toml_edit::value(span);
            },
        );
        let cl = rows.last().unwrap().1;
        assert!(
            (cl / textbook - 1.0).abs() < 0.003,
            "AR {span}: C_L {cl} vs textbook lattice {textbook}"
        );
        if span == 2.0 {
            let alpha = incidence(&scene);
            let helmbold = helmbold_slope(2.0);
            assert!(
                (cl / alpha.sin() / helmbold - 1.0).abs() < 0.05,
                "AR 2: slope {} vs Helmbold {helmbold}",
                cl / alpha.sin()
            );
        }
    }
}

/// `scenes/validation/steady_ellipse.toml`: the mirrored elliptic pair of aspect ratio 4, lift
/// slope within 5 % of Helmbold (measured -3.0 %) and drag along the air within 5 % of the
/// elliptic induced drag C_L^2 / (pi AR) (measured -3.2 %).
#[test]
fn the_steady_ellipse_scene_matches_helmbold_and_its_induced_drag() {
    let ar = 4.0;
    let (rows, scene) = run_validation_scene("steady_ellipse.toml", 4.0, |_| {});
    let &(_, cl, cd) = rows.last().unwrap();
    let alpha = incidence(&scene);
    let helmbold = helmbold_slope(ar);
    assert!(
        (cl / alpha.sin() / helmbold - 1.0).abs() < 0.05,
        "slope {} vs Helmbold {helmbold}",
        cl / alpha.sin()
    );
    let ideal = cl * cl / (std::f64::consts::PI * ar);
    assert!((cd / ideal - 1.0).abs() < 0.05, "C_D {cd} vs {ideal}");
}

/// A wake core as large as the elements leaves a steady wing's lift as it is
/// (`steady_rectangle.toml` at 16 x 8, a quarter element of air a step, 10 chords, Lamb-Oseen
/// wake cores of 0 and 0.1 chord). The trailing-edge line is two coincident segments, the last
/// bound rings' rear legs and the newest wake row's front legs, which cancel where the wake is
/// steady only if their cores match: the line has the wake's core on both (docs/VORTEX.md, "The
/// trailing-edge line's core"). Before that fix (2026-12-17) the bound leg was singular and
/// this case gave C_L 0.1529 against 0.3272 without a core; with it, 0.3273.
#[test]
fn a_wake_core_as_large_as_the_elements_leaves_the_steady_lift_as_it_is() {
    let lift = |core: f64| {
        let (rows, _) = run_validation_scene(
            "steady_rectangle.toml",
            4.0,
            |doc: &mut toml_edit::DocumentMut| {
                doc["wing"]["strips"] = toml_edit::value(16);
                doc["wing"]["chordwise"] = toml_edit::value(8);
                doc["run"]["dt_s"] = toml_edit::value(0.05);
                doc["run"]["duration_s"] = toml_edit::value(10.0);
                doc["aero"]["vortex"]["core_model"] = toml_edit::value("lamb_oseen");
                doc["aero"]["vortex"]["wake_core_radius_m"] = toml_edit::value(core);
            },
        );
        rows.last().unwrap().1
    };
    let (singular, cored) = (lift(0.0), lift(0.1));
    eprintln!("C_L {singular:.5} without a wake core, {cored:.5} with 0.1 chord");
    assert!(
        (cored / singular - 1.0).abs() < 0.005,
        "C_L {cored} with a 0.1-chord wake core against {singular} without"
    );
}

/// Harmonic plunge (as [`plunge`], `nc` elements, a step per element's travel): the complex
/// amplitude over the last of `cycles` cycles of the pitching moment about the quarter chord
/// (nose up) of the element loads at their points, over Theodorsen's: its modulus and its phase
/// lead, deg.
fn plunge_quarter_chord_moment(k: f64, nc: usize, cycles: usize) -> (f64, f64) {
    let (u, b, h_amp) = (1.0, 0.5, 0.05);
    let w = k * u / b;
    let period = 2.0 * std::f64::consts::PI / w;
    let steps_per_cycle = (period / (1.0 / (nc as f64 * u))).round() as usize;
    let dt = period / steps_per_cycle as f64;
    let mut solver = solver_closed(nc, TrailingEdgeClosure::QuarterElement, u * dt);
    let air = DVec3::new(-u, 0.0, 0.0);
    let (mut got, mut theory) = (
        num_complex_lite::C::default(),
        num_complex_lite::C::default(),
    );
    let total = cycles * steps_per_cycle;
    for step in 0..total {
        let t = step as f64 * dt;
        let h = h_amp * (w * t).sin();
        let frame = WingFrame {
            rotation: DMat3::IDENTITY,
            origin: DVec3::new(0.0, -0.5 * SPAN, -h),
            omega: DVec3::ZERO,
            velocity: DVec3::new(0.0, 0.0, -h_amp * w * (w * t).cos()),
        };
        let loads = solver.solve(&StepMotion::rigid(&[frame], air, dt)).unwrap();
        if step >= total - steps_per_cycle {
            // the quarter chord (the leading edge at the frame's origin, the chord along -x)
            let reference = frame.origin + DVec3::new(-0.25, 0.0, 0.0);
            let moment: DVec3 = loads.element_forces[0]
                .iter()
                .zip(&loads.element_points[0])
                .map(|(f, p)| (*p - reference).cross(*f))
                .sum();
            // nose up is about -Y; Theodorsen (1935, a = -1/2, pure plunge, h positive down):
            // M = -(pi / 2) rho b^3 h'' per unit span, the added mass's lift at mid-chord
            let h_ddot = -w * w * h;
            let e = num_complex_lite::C::expi(-w * t);
            got = got + e.scale(-moment.y);
            theory = theory + e.scale(-0.5 * std::f64::consts::PI * b.powi(3) * h_ddot * SPAN);
        }
        solver.shed(&StepMotion::rigid(&[frame], air, dt)).unwrap();
    }
    (
        got.abs() / theory.abs(),
        (got.arg() - theory.arg()).to_degrees(),
    )
}

/// The moment's anchor: a plate plunging harmonically has, about its quarter chord, only the
/// moment of the added mass's lift at mid-chord (Theodorsen 1935, NACA Report 496; the
/// circulatory lift acts at the quarter chord). With every element's load at its quarter-chord
/// line the lattice's moment converges to it at first order from below (k = 1: -12, -7.4, -4.2,
/// -2.1 % at 4, 8, 16, 32 elements); with one element it is zero (docs/VORTEX.md, "Where the
/// loads act").
#[test]
fn a_plunging_plates_quarter_chord_moment_converges_to_theodorsens() {
    let errors: Vec<(f64, f64)> = [4, 8, 16, 32]
        .iter()
        .map(|&nc| plunge_quarter_chord_moment(1.0, nc, 6))
        .map(|(ratio, phase)| (ratio - 1.0, phase))
        .collect();
    eprintln!("k = 1, 4 to 32 elements: (modulus error, phase lead deg) {errors:?}");
    for pair in errors.windows(2) {
        let ratio = pair[1].0 / pair[0].0;
        assert!(
            (0.4..0.7).contains(&ratio),
            "the error should halve with the element: {errors:?}"
        );
    }
    let (last, phase) = errors[3];
    assert!(last.abs() < 0.03 && phase.abs() < 3.0, "{errors:?}");
    let (one, _) = plunge_quarter_chord_moment(1.0, 1, 6);
    assert!(one.abs() < 1e-9, "one element: {one}");
}
