//! The treecode for the free wake's convection (src/induced/tree/): its multipole expansion
//! has the order it claims, and the whole tree agrees with direct summation on a wake-like sheet
//! within an error that falls with the opening angle, on the f64 and the fast f32 path.

use flapsim::induced::Backend;
use flapsim::induced::kernels::{self, CoreModel};
use flapsim::induced::tree::{self, Moments, Precision};
use flapsim::induced::{Engine, SegmentSources, VortexSegment};
use flapsim::rng::SplitMix64;
use glam::DVec3;

fn random_vec(rng: &mut SplitMix64) -> DVec3 {
    DVec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric())
}

fn direct(segs: &[VortexSegment], x: DVec3, core: CoreModel) -> DVec3 {
    segs.iter()
        .map(|s| kernels::segment_pair(x, s.start, s.end, s.core_radius, s.circulation, core))
        .sum()
}

/// The largest `|approx - exact| / |exact|` over 20 seeded directions at distance `r` from the
/// origin.
fn largest_relative_error(
    r: f64,
    approx: impl Fn(DVec3) -> DVec3,
    exact: impl Fn(DVec3) -> DVec3,
) -> f64 {
    let mut rng = SplitMix64(7);
    (0..20)
        .map(|_| {
            let x = r * random_vec(&mut rng).normalize();
            let e = exact(x);
            (approx(x) - e).length() / e.length()
        })
        .fold(0.0, f64::max)
}

/// Relative error of the expansion of `segs` (about the origin) at distance `r`
/// ([`largest_relative_error`] against the singular direct sum).
fn expansion_error(segs: &[VortexSegment], r: f64) -> f64 {
    let m = Moments::of(segs, DVec3::ZERO);
    largest_relative_error(
        r,
        |x| m.velocity(DVec3::ZERO, x),
        |x| direct(segs, x, CoreModel::Rankine),
    )
}

/// Open segments (a net `Q0`): the first term left out is third order, so the relative error
/// falls about 8 times per doubling of the distance; a closed ring (`Q0 = 0`, dipole-led) loses
/// one order: about 4 times. A wrong first- or second-order term would fall 2 or 4 times slower.
#[test]
fn the_expansion_error_falls_with_the_third_power_of_size_over_distance() {
    let mut rng = SplitMix64(11);
    let open: Vec<VortexSegment> = (0..20)
        .map(|_| {
            let a = 0.7 * random_vec(&mut rng);
            VortexSegment {
                start: a,
                end: a + 0.3 * random_vec(&mut rng),
                circulation: 0.5 + rng.uniform(),
                core_radius: 0.0,
            }
        })
        .collect();
    // moments shifted to another centre equal the moments summed about it
    let shift = DVec3::new(0.3, -0.2, 0.5);
    let (moved, direct_sum) = (
        Moments::of(&open, DVec3::ZERO).shifted(shift),
        Moments::of(&open, shift),
    );
    for (a, b) in std::iter::once((moved.q0, direct_sum.q0))
        .chain(moved.q1.iter().copied().zip(direct_sum.q1))
        .chain(moved.q2.iter().copied().zip(direct_sum.q2))
    {
        assert!((a - b).length() < 1e-14, "{a} vs {b}");
    }
    let (e4, e8, e16) = (
        expansion_error(&open, 4.0),
        expansion_error(&open, 8.0),
        expansion_error(&open, 16.0),
    );
    println!("open cluster: relative error {e4:.3e} (r = 4), {e8:.3e} (8), {e16:.3e} (16)");
    assert!(e8 / e4 < 0.2 && e16 / e8 < 0.2, "not third order");
    assert!(e16 < 1e-3);
    // a tilted square ring of side 1 about the origin, circulation 2
    let corners = [
        DVec3::new(-0.5, -0.5, 0.1),
        DVec3::new(0.5, -0.5, -0.1),
        DVec3::new(0.5, 0.5, 0.1),
        DVec3::new(-0.5, 0.5, -0.1),
    ];
    let ring: Vec<VortexSegment> = (0..4)
        .map(|k| VortexSegment {
            start: corners[k],
            end: corners[(k + 1) % 4],
            circulation: 2.0,
            core_radius: 0.0,
        })
        .collect();
    let m = Moments::of(&ring, DVec3::ZERO);
    assert!(m.q0.length() < 1e-15, "a closed ring has no monopole");
    let (r4, r8, r16) = (
        expansion_error(&ring, 4.0),
        expansion_error(&ring, 8.0),
        expansion_error(&ring, 16.0),
    );
    println!("closed ring: relative error {r4:.3e} (r = 4), {r8:.3e} (8), {r16:.3e} (16)");
    assert!(
        r8 / r4 < 0.35 && r16 / r8 < 0.35,
        "not second order relative to the dipole"
    );
}

/// A wake-like sheet: `rows` x `cols` rings on a wavy surface, strengths varying smoothly with a
/// seeded random part, as `grid_segments` in the solver builds them (net circulation per edge).
fn wake_sheet(rows: usize, cols: usize, core: f64) -> (Vec<VortexSegment>, Vec<DVec3>) {
    let mut rng = SplitMix64(3);
    let node = |r: usize, j: usize| {
        let (x, y) = (0.05 * r as f64, 0.1 * j as f64);
        DVec3::new(x, y, 0.2 * (2.0 * x).sin() + 0.05 * (3.0 * y).cos())
    };
    let gamma: Vec<Vec<f64>> = (0..rows)
        .map(|r| {
            (0..cols)
                .map(|j| {
                    (0.3 * r as f64).sin() + 0.2 * (j as f64 / cols as f64) + 0.1 * rng.symmetric()
                })
                .collect()
        })
        .collect();
    let g = |r: isize, j: isize| {
        if r < 0 || j < 0 || r as usize >= rows || j as usize >= cols {
            0.0
        } else {
            gamma[r as usize][j as usize]
        }
    };
    let mut segs = Vec::new();
    let mut push = |a: DVec3, b: DVec3, circulation: f64| {
        segs.push(VortexSegment {
            start: a,
            end: b,
            circulation,
            core_radius: core,
        })
    };
    for r in 0..=rows {
        for j in 0..cols {
            let (ri, ji) = (r as isize, j as isize);
            push(node(r, j), node(r, j + 1), g(ri, ji) - g(ri - 1, ji));
        }
    }
    for r in 0..rows {
        for j in 0..=cols {
            let (ri, ji) = (r as isize, j as isize);
            push(node(r, j), node(r + 1, j), g(ri, ji - 1) - g(ri, ji));
        }
    }
    let nodes = (0..=rows)
        .flat_map(|r| (0..=cols).map(move |j| (r, j)))
        .map(|(r, j)| node(r, j))
        .collect();
    (segs, nodes)
}

/// Largest error over the targets relative to the RMS speed of the direct sum.
fn relative_error(tree: &[DVec3], direct: &[DVec3]) -> f64 {
    let rms = (direct.iter().map(|u| u.length_squared()).sum::<f64>() / direct.len() as f64).sqrt();
    tree.iter()
        .zip(direct)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max)
        / rms
}

#[test]
fn the_treecode_matches_direct_summation_on_a_wake_sheet_and_its_error_falls_with_theta() {
    let core = 0.01;
    let model = CoreModel::LambOseen;
    let (segs, nodes) = wake_sheet(160, 16, core);
    let exact: Vec<DVec3> = nodes.iter().map(|&x| direct(&segs, x, model)).collect();
    let mut errors = Vec::new();
    for theta in [0.6, 0.4, 0.25] {
        let (u, stats) =
            tree::segment_velocities(&segs, &nodes, model, theta, Precision::Reference);
        let e = relative_error(&u, &exact);
        let work = (stats.near_pairs + stats.far_evaluations) as f64 / stats.direct_pairs as f64;
        println!(
            "theta {theta}: max error / rms speed {e:.2e}; near pairs {}, far expansions {}, direct {} ({work:.3} of it)",
            stats.near_pairs, stats.far_evaluations, stats.direct_pairs
        );
        errors.push((e, work));
    }
    // the error falls with the opening angle (about as theta^3: measured 8.5e-3, 2.3e-3, 3.8e-4),
    // and the tree does a small part of direct summation's work
    assert!(errors[0].0 > errors[1].0 && errors[1].0 > errors[2].0);
    assert!(errors[1].0 < 5e-3, "theta 0.4: {:.2e}", errors[1].0);
    assert!(errors[2].0 < 1e-3, "theta 0.25: {:.2e}", errors[2].0);
    assert!(
        errors[0].1 < 0.5,
        "theta 0.6 did {:.2} of the direct work",
        errors[0].1
    );
}

/// The clearance between a far cluster and its targets, in core radii, follows the core model:
/// a Lamb-Oseen core is within 1.2e-5 of a singular line at 3 radii, a Vatistas core only at 8
/// (`CoreModel::far_field_clearance`). On a sheet whose core is as large as its row spacing
/// (as in the butterfly's wake, 1 mm cores on rows 0.3-2 mm apart) the Lamb-Oseen walk takes
/// more clusters by expansion (measured: 1.33M near pairs against 1.85M), and its error
/// against direct sums stays within the opening angle's bound of the test above (1.9e-3
/// against the Vatistas walk's 9.6e-4, below 5e-3 at theta 0.4).
#[test]
fn the_far_field_clearance_follows_the_core_model() {
    let (segs, nodes) = wake_sheet(160, 16, 0.05);
    let mut rows = Vec::new();
    for model in [CoreModel::LambOseen, CoreModel::Vatistas2] {
        let exact: Vec<DVec3> = nodes.iter().map(|&x| direct(&segs, x, model)).collect();
        let (u, stats) = tree::segment_velocities(&segs, &nodes, model, 0.4, Precision::Reference);
        let e = relative_error(&u, &exact);
        println!(
            "{model:?}: max error / rms speed {e:.2e}; near pairs {}, far expansions {}",
            stats.near_pairs, stats.far_evaluations
        );
        rows.push((e, stats.near_pairs));
    }
    let ((lamb_error, lamb_near), (vatistas_error, vatistas_near)) = (rows[0], rows[1]);
    assert!(
        (lamb_near as f64) < 0.8 * vatistas_near as f64,
        "near pairs: Lamb-Oseen {lamb_near}, Vatistas {vatistas_near}"
    );
    assert!(lamb_error < 5e-3, "Lamb-Oseen error {lamb_error:.2e}");
    assert!(vatistas_error < 5e-3, "Vatistas error {vatistas_error:.2e}");
}

/// The fast f32 treecode equals the f64 treecode to f32 rounding (same near and far lists), so
/// its error against direct summation is the tree's, not the precision's.
#[test]
fn the_fast_treecode_equals_the_f64_treecode_to_f32_rounding() {
    let model = CoreModel::Rankine;
    let (segs, nodes) = wake_sheet(120, 12, 0.01);
    let theta = 0.5;
    let (reference, _) =
        tree::segment_velocities(&segs, &nodes, model, theta, Precision::Reference);
    let sources = tree::SourceTree::new(&segs, tree::LEAF_SOURCES);
    let mut engine = Engine::fast_cpu();
    let (fast, stats) = engine
        .segment_velocities_treecode(&sources, &nodes, model, theta)
        .expect("the CPU path cannot fail");
    assert!(stats.is_some(), "the fast path builds a tree");
    let e = relative_error(&fast, &reference);
    println!("fast vs f64 treecode: {e:.2e} of the rms speed");
    assert!(e < 1e-4, "{e:.2e}");
    // and against the fast path's own direct sum
    let direct_fast = engine
        .segment_velocities(&mut SegmentSources::new(&segs), &nodes, model)
        .expect("the CPU path cannot fail");
    let exact: Vec<DVec3> = nodes.iter().map(|&x| direct(&segs, x, model)).collect();
    let (e_tree, e_direct) = (
        relative_error(&fast, &exact),
        relative_error(&direct_fast, &exact),
    );
    println!("against f64 direct: fast tree {e_tree:.2e}, fast direct {e_direct:.2e}");
    assert!(e_tree < 1e-2);
    // every SIMD level this CPU runs (machines without AVX-512 take the narrower ones), near
    // and far kernels alike
    use flapsim::induced::fast::SimdLevel;
    for level in [SimdLevel::Portable, SimdLevel::Avx2Fma, SimdLevel::Avx512] {
        #[cfg(target_arch = "x86_64")]
        if (level == SimdLevel::Avx512 && !std::arch::is_x86_feature_detected!("avx512f"))
            || (level == SimdLevel::Avx2Fma
                && !(std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")))
        {
            continue;
        }
        #[cfg(not(target_arch = "x86_64"))]
        if level != SimdLevel::Portable {
            continue;
        }
        let (u, _) = tree::evaluate(&sources, &nodes, model, theta, Precision::Fast(level));
        let e = relative_error(&u, &reference);
        println!("{} treecode vs f64 treecode: {e:.2e}", level.name());
        assert!(e < 1e-4, "{}: {e:.2e}", level.name());
    }
}

#[test]
fn no_sources_or_no_targets_give_zeros_or_nothing() {
    let (segs, nodes) = wake_sheet(4, 3, 0.0);
    let (u, _) =
        tree::segment_velocities(&[], &nodes, CoreModel::Rankine, 0.5, Precision::Reference);
    assert!(u.iter().all(|v| *v == DVec3::ZERO));
    let (u, _) =
        tree::segment_velocities(&segs, &[], CoreModel::Rankine, 0.5, Precision::Reference);
    assert!(u.is_empty());
    // a problem smaller than one leaf is summed directly, exactly as the direct kernels
    let (u, stats) = tree::segment_velocities(
        &segs[..20],
        &nodes[..5],
        CoreModel::Rankine,
        0.5,
        Precision::Reference,
    );
    assert_eq!(stats.far_evaluations, 0);
    for (x, v) in nodes[..5].iter().zip(u) {
        assert_eq!(v, direct(&segs[..20], *x, CoreModel::Rankine));
    }
}

/// Through the engine: the f64 backend runs the f64 tree; a GPU backend (the software adapter,
/// when present) sums the tree's segments directly and reports no tree.
#[test]
fn the_engine_runs_the_tree_on_the_cpu_and_direct_sums_on_a_gpu() {
    let model = CoreModel::LambOseen;
    let (segs, nodes) = wake_sheet(60, 8, 0.01);
    let sources = tree::SourceTree::new(&segs, tree::LEAF_SOURCES);
    let (u, stats) = Engine::reference()
        .segment_velocities_treecode(&sources, &nodes, model, 0.5)
        .expect("the CPU path cannot fail");
    let (expected, _) = tree::evaluate(&sources, &nodes, model, 0.5, Precision::Reference);
    assert_eq!(u, expected);
    assert!(stats.is_some_and(|s| s.far_evaluations > 0));
    match Engine::new(Backend::GpuSoftware) {
        Ok(mut gpu) => {
            let (u, stats) = gpu
                .segment_velocities_treecode(&sources, &nodes, model, 0.5)
                .expect("the software adapter evaluates");
            assert!(stats.is_none());
            let exact: Vec<DVec3> = nodes.iter().map(|&x| direct(&segs, x, model)).collect();
            let e = relative_error(&u, &exact);
            assert!(e < 1e-4, "GPU direct sum off by {e:.2e} of the rms speed");
        }
        Err(e) => println!("no software adapter ({e}): the GPU half is skipped"),
    }
}

/// Degenerate sources: zero-length segments and segments stacked on one point, with targets on
/// that point and a metre away: finite, equal to direct summation on the point (the expansion is
/// never taken about a point a target sits on) and to 1e-6 of it a metre away.
#[test]
fn degenerate_sources_stay_finite() {
    let p = DVec3::new(0.3, -0.2, 0.1);
    let segs: Vec<VortexSegment> = (0..200)
        .map(|k| VortexSegment {
            start: p,
            end: p + if k % 2 == 0 {
                DVec3::ZERO
            } else {
                1e-3 * DVec3::X
            },
            circulation: 1.0,
            core_radius: 0.0,
        })
        .collect();
    let away = p + DVec3::new(0.0, 1.0, 0.0);
    // whole target leaves at each place (the split puts the first half's leaves on the point):
    // a leaf holding both would sum the far targets directly, and the f32 kernel loses about
    // 1e-5 of a millimetre segment's field a metre away (r1 x r2 cancels), which is the
    // kernel's rounding, not the tree's
    let n = 4 * tree::LEAF_TARGETS;
    let targets: Vec<DVec3> = (0..n).map(|k| if k < n / 2 { p } else { away }).collect();
    let level = flapsim::induced::fast::SimdLevel::detect();
    for precision in [Precision::Reference, Precision::Fast(level)] {
        let (u, stats) =
            tree::segment_velocities(&segs, &targets, CoreModel::Rankine, 0.5, precision);
        assert!(
            stats.far_evaluations > 0,
            "the far targets use the expansion"
        );
        for (x, v) in targets.iter().zip(&u) {
            let exact = direct(&segs, *x, CoreModel::Rankine);
            assert!(v.is_finite(), "{precision:?}: {v}");
            assert!(
                (*v - exact).length() <= 1e-6 * exact.length() + 1e-12,
                "{precision:?} at {x}: {v} vs {exact}"
            );
        }
    }
}

/// Several trees walked together (the free wake's tree and the wings' bound rings, as the
/// convection uses them): the sum of each tree's own treecode to round-off, and direct
/// summation over all their segments within the treecode's error; an empty tree adds nothing.
#[test]
fn several_trees_walked_together_sum_their_fields() {
    let model = CoreModel::Rankine;
    let (wake, nodes) = wake_sheet(60, 12, 0.01);
    // a small "wing" of singular segments just ahead of the sheet
    let (wing, _) = wake_sheet(4, 12, 0.0);
    let wing: Vec<VortexSegment> = wing
        .into_iter()
        .map(|s| VortexSegment {
            start: s.start - DVec3::new(0.5, 0.0, 0.0),
            end: s.end - DVec3::new(0.5, 0.0, 0.0),
            ..s
        })
        .collect();
    let theta = 0.5;
    let (a, b) = (
        tree::SourceTree::new(&wake, tree::LEAF_SOURCES),
        tree::SourceTree::new(&wing, tree::LEAF_SOURCES),
    );
    let empty = tree::SourceTree::new(&[], tree::LEAF_SOURCES);
    let p = Precision::Reference;
    let (together, stats) = tree::evaluate_trees(&[&a, &empty, &b], &nodes, model, theta, p);
    let (ua, sa) = tree::evaluate(&a, &nodes, model, theta, p);
    let (ub, sb) = tree::evaluate(&b, &nodes, model, theta, p);
    let scale = ua.iter().map(|v| v.length()).fold(0.0, f64::max);
    for ((t, x), y) in together.iter().zip(&ua).zip(&ub) {
        assert!(
            (*t - (*x + *y)).length() < 1e-12 * scale,
            "{t} vs {}",
            *x + *y
        );
    }
    assert_eq!(stats.near_pairs, sa.near_pairs + sb.near_pairs);
    assert_eq!(stats.direct_pairs, sa.direct_pairs + sb.direct_pairs);
    let all: Vec<VortexSegment> = wake.iter().chain(&wing).copied().collect();
    let exact: Vec<DVec3> = nodes.iter().map(|&x| direct(&all, x, model)).collect();
    let e = relative_error(&together, &exact);
    assert!(e < 5e-3, "{e:.2e}");
}

/// The Lamb-Oseen-cored point kernel integrated along each segment by 16-point Gauss-Legendre
/// quadrature: `u = 1/(4 pi) sum Gamma int (b - a) x (x - s) K(|x - s|^2 / rc^2) / |x - s|^3 dt`
/// (written here from the definition, independently of the tree's radial factors), the kernel
/// whose multipole expansion the cored far field is.
fn point_cored(segs: &[VortexSegment], x: DVec3) -> DVec3 {
    // nodes and weights on [0, 1] from the 8 positive Legendre roots on [-1, 1]
    const ROOTS: [(f64, f64); 8] = [
        (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
        (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
        (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
        (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
        (0.755_404_408_355_003, 0.124_628_971_255_533_9),
        (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
        (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
        (0.989_400_934_991_649_9, 0.027_152_459_411_754_09),
    ];
    let mut u = DVec3::ZERO;
    for s in segs {
        let l = s.end - s.start;
        for (root, w) in ROOTS {
            for t in [0.5 * (1.0 - root), 0.5 * (1.0 + root)] {
                let r = x - (s.start + t * l);
                let r2 = r.length_squared();
                let k = kernels::core_factor(r2, s.core_radius, CoreModel::LambOseen);
                u += 0.5 * w * s.circulation * kernels::INV_FOUR_PI * k / (r2 * r2.sqrt())
                    * l.cross(r);
            }
        }
    }
    u
}

/// The cored expansion of a cluster against the cored point kernel it expands: its error falls
/// with the third power of size over distance (about 8 times a doubling) far outside the core
/// (rc = 0.01, where it is the singular expansion) and deep inside it (rc = 30), and in between
/// it is nowhere worse than outside, so it needs no clearance from the core. Measured, cluster
/// radius 0.17, r = 0.4, 0.8, 1.6: rc 0.01 1.1e-1, 1.0e-2, 1.2e-3; rc 1 2.2e-2, 4.8e-3,
/// 1.1e-3; rc 30 1.8e-2, 2.7e-3, 3.8e-4. A slip in one of the radial factors would stall the
/// fall inside the core.
#[test]
fn the_cored_expansion_falls_with_the_third_power_inside_the_core_as_outside() {
    let mut rng = SplitMix64(11);
    let cluster: Vec<VortexSegment> = (0..30)
        .map(|_| {
            let a = 0.1 * random_vec(&mut rng);
            let b = a + 0.02 * random_vec(&mut rng);
            VortexSegment {
                start: a,
                end: b,
                circulation: rng.symmetric(),
                core_radius: 1.0,
            }
        })
        .collect();
    let distances = [0.4, 0.8, 1.6];
    let errors_at = |rc: f64| -> Vec<f64> {
        let segs: Vec<VortexSegment> = cluster
            .iter()
            .map(|s| VortexSegment {
                core_radius: rc,
                ..*s
            })
            .collect();
        let m = Moments::of(&segs, DVec3::ZERO);
        distances
            .iter()
            .map(|&r| {
                largest_relative_error(
                    r,
                    |x| m.velocity_cored(DVec3::ZERO, x, 1.0 / (rc * rc)),
                    |x| point_cored(&segs, x),
                )
            })
            .collect()
    };
    let outside = errors_at(0.01);
    for rc in [0.01, 0.3, 1.0, 3.0, 30.0] {
        let e = errors_at(rc);
        println!(
            "rc {rc}: cored expansion error {:.2e}, {:.2e}, {:.2e} at r {distances:?}",
            e[0], e[1], e[2]
        );
        if rc == 0.01 || rc == 30.0 {
            assert!(
                e[1] / e[0] < 0.2 && e[2] / e[1] < 0.2,
                "rc {rc}: not third order"
            );
        }
        for (k, (a, b)) in e.iter().zip(&outside).enumerate() {
            assert!(
                *a <= 1.05 * b,
                "rc {rc}, r {}: {a:.2e} against {b:.2e} outside the core",
                distances[k]
            );
        }
    }
}

/// The cored far field on a sheet whose Lamb-Oseen core is four row spacings wide (as the fine
/// butterfly's 1 mm core over rows 0.25 mm apart): the singular walk must open every cluster
/// within three core radii down to direct sums, the cored walk takes them by the cored
/// expansion, so it sums about half the near pairs (measured 0.092 of a direct sum against
/// 0.179 at theta 0.4), and its error against direct summation still falls with the opening
/// angle (measured 1.2e-2, 2.9e-3, 6.0e-4 at theta 0.5, 0.4, 0.25, against the singular walk's
/// 2.8e-3, 7.8e-4, 3.8e-4: the cored expansion's remainder is larger at the core's edge).
/// With Rankine cores (a kink at the core's edge, no expansion past it) the cored walk is the
/// singular one, value for value.
#[test]
fn the_cored_far_field_halves_the_near_field_under_a_wide_core_within_the_opening_angles_error() {
    use flapsim::induced::tree::{FarField, Opening};
    let (segs, nodes) = wake_sheet(160, 16, 0.2);
    let model = CoreModel::LambOseen;
    let exact: Vec<DVec3> = nodes.iter().map(|&x| direct(&segs, x, model)).collect();
    let walk = |theta: f64, far_field: FarField, model: CoreModel| {
        tree::segment_velocities(
            &segs,
            &nodes,
            model,
            Opening { theta, far_field },
            Precision::Reference,
        )
    };
    let mut errors = Vec::new();
    for theta in [0.5, 0.4, 0.25] {
        let (u, stats) = walk(theta, FarField::Cored, model);
        let (_, singular) = walk(theta, FarField::Singular, model);
        let e = relative_error(&u, &exact);
        println!(
            "theta {theta}: cored error {e:.2e}; near pairs {} (singular walk {}), of {} far expansions {} cored",
            stats.near_pairs, singular.near_pairs, stats.far_evaluations, stats.cored_evaluations
        );
        assert!(
            stats.cored_evaluations > 0,
            "theta {theta}: no cored expansion taken"
        );
        if theta > 0.3 {
            assert!(
                (stats.near_pairs as f64) < 0.6 * singular.near_pairs as f64,
                "theta {theta}: near pairs {} against the singular walk's {}",
                stats.near_pairs,
                singular.near_pairs
            );
        }
        errors.push(e);
    }
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[1] < 5e-3, "theta 0.4: {:.2e}", errors[1]);
    assert!(errors[2] < 1e-3, "theta 0.25: {:.2e}", errors[2]);
    let (rankine_cored, stats) = walk(0.4, FarField::Cored, CoreModel::Rankine);
    let (rankine_singular, _) = walk(0.4, FarField::Singular, CoreModel::Rankine);
    assert_eq!(stats.cored_evaluations, 0);
    assert_eq!(rankine_cored, rankine_singular);
}

/// The fast path's cored kernel (f32, every SIMD level this CPU runs) equals the f64 cored walk
/// to f32 rounding: the same interaction lists, the same radial factors.
#[test]
fn the_fast_cored_far_field_equals_the_f64_one_to_f32_rounding() {
    use flapsim::induced::fast::SimdLevel;
    use flapsim::induced::tree::{FarField, Opening};
    let (segs, nodes) = wake_sheet(120, 12, 0.2);
    let model = CoreModel::LambOseen;
    let opening = Opening {
        theta: 0.4,
        far_field: FarField::Cored,
    };
    let sources = tree::SourceTree::new(&segs, tree::LEAF_SOURCES);
    let (reference, stats) = tree::evaluate(&sources, &nodes, model, opening, Precision::Reference);
    assert!(
        stats.cored_evaluations > stats.far_evaluations / 10,
        "{stats:?}"
    );
    for level in [SimdLevel::Portable, SimdLevel::Avx2Fma, SimdLevel::Avx512] {
        if !level.available() {
            continue;
        }
        let (u, fast_stats) =
            tree::evaluate(&sources, &nodes, model, opening, Precision::Fast(level));
        assert_eq!(fast_stats, stats, "{}: other lists", level.name());
        let e = relative_error(&u, &reference);
        println!(
            "{} cored treecode vs f64 cored treecode: {e:.2e}",
            level.name()
        );
        assert!(e < 1e-4, "{}: {e:.2e}", level.name());
    }
}
