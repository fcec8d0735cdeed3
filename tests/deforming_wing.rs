//! The measured deforming wing (seed 001, issue 21): markers and a wing description in, the
//! inertial force part by part out.
//!
//! - Markers moving rigidly: the map carries every particle rigidly, to round-off, and the
//!   particles' `-sum m a` equals the rigid-body tree's inverse dynamics of the same plate.
//! - The glue correction makes the model weigh what the wing weighed.
//! - On `tools/dove_markers.py` (numpy, its own deformation, mass model and quadrature, sharing
//!   no code with flapsim): the inertial force is recovered noise-free to a fraction of a per
//!   cent, and with the seed's 0.23 mm marker noise within 2 % in lift at 3 cycles (within
//!   2 % as a vector at 10 cycles), the error as large as the noise floor flapsim reports.
//! - The cycle mean of the inertial force is zero to 1e-6 of its peak.
//!
//! And an ignored study of the vortex lattice on the flapping plate (`vortex_lattice_study`).

mod common;

use flapsim::deform::wing::LatticeSettings;
use flapsim::deform::{DeformingWing, aero, inertia, map::apply, shape};
use flapsim::dynamics::tree::{Body, Joint, JointKind, RigidBodyTree};
use glam::{DMat3, DQuat, DVec3};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const WING: &str = r#"
hinge_m = [0.0, 0.0, 0.0]
weighed_mass_kg = 3.0e-3
[markers]
leading_edge = ["L1", "L2", "L3", "L4"]
trailing_edge = ["T1", "T2", "T3"]
crossings = ["C1"]
[film]
outline = ["L1", "L2", "L3", "L4", "T3", "T2", "T1"]
surface_density_kg_m2 = 0.03
[[rod]]
name = "leading"
markers = ["L1", "L2", "L3", "L4"]
linear_density_kg_m = 0.004
[[rod]]
name = "rib"
markers = ["L3", "C1", "T2"]
linear_density_kg_m = 0.001
[fit]
fourier_order = 14
samples_per_cycle = 64
"#;

/// A plate's markers in its rest shape (slightly cambered, so the map is not planar), m.
fn plate() -> Vec<(&'static str, DVec3)> {
    let z = |x: f64, y: f64| 0.02 * x * (0.1 + x) + 0.01 * y * y;
    [
        ("L1", 0.0, 0.0),
        ("L2", 0.0, 0.1),
        ("L3", 0.0, 0.2),
        ("L4", 0.0, 0.3),
        ("T1", -0.1, 0.05),
        ("T2", -0.09, 0.2),
        ("T3", -0.05, 0.28),
        ("C1", -0.05, 0.2),
    ]
    .into_iter()
    .map(|(n, x, y)| (n, DVec3::new(x, y, z(x, y))))
    .collect()
}

const FREQ: f64 = 6.0;
const AMPLITUDE: f64 = 0.5;

/// The rigid flap angle, rad, and its two derivatives.
fn flap(t: f64) -> [f64; 3] {
    let w = 2.0 * std::f64::consts::PI * FREQ;
    [
        AMPLITUDE * (w * t).cos() + 0.1,
        -AMPLITUDE * w * (w * t).sin(),
        -AMPLITUDE * w * w * (w * t).cos(),
    ]
}

/// Noise-free markers of the plate flapping rigidly about x, 2 cycles at 200 samples a cycle.
fn rigid_files(dir: &Path) -> (PathBuf, PathBuf) {
    rigid_files_of(dir, WING, &plate())
}

/// Noise-free markers of `markers` flapping rigidly about x, 2 cycles at 200 samples a cycle,
/// beside the description `wing`.
fn rigid_files_of(dir: &Path, wing: &str, markers: &[(&str, DVec3)]) -> (PathBuf, PathBuf) {
    std::fs::create_dir_all(dir).unwrap();
    let mut csv = String::from("t [s],flap [rad]");
    for (n, _) in markers {
        write!(csv, ",{n}_x [m],{n}_y [m],{n}_z [m]").unwrap();
    }
    csv.push('\n');
    for k in 0..400 {
        let t = 0.004 + k as f64 / (200.0 * FREQ);
        let rotation = DQuat::from_rotation_x(flap(t)[0]);
        write!(csv, "{t:.17e},{:.17e}", flap(t)[0]).unwrap();
        for (_, p) in markers {
            let q = rotation * *p;
            write!(csv, ",{:.17e},{:.17e},{:.17e}", q.x, q.y, q.z).unwrap();
        }
        csv.push('\n');
    }
    let (w, m) = (dir.join("wing.toml"), dir.join("markers.csv"));
    std::fs::write(&w, wing).unwrap();
    std::fs::write(&m, csv).unwrap();
    (w, m)
}

#[test]
fn markers_moving_rigidly_move_every_particle_rigidly_and_give_the_trees_inertial_force() {
    let dir = common::temp_dir("rigid-wing");
    let (w, m) = rigid_files(&dir);
    let wing = DeformingWing::load(&w, &m).unwrap();
    // the phase origin is the flap maximum, t = 1/f (the record starts at 4 ms)
    assert!((wing.stroke.period_s - 1.0 / FREQ).abs() < 1e-12 * wing.stroke.period_s);
    let t0 = wing.stroke.origin_s;
    assert!(flap(t0)[1].abs() < 1e-9 * AMPLITUDE * 40.0, "origin {t0} s");
    let reference: Vec<DVec3> = wing.markers_at(0.0).iter().map(|s| s[0]).collect();
    // the model weighs what the wing weighed (the glue correction)
    let mass = wing.masses.mass_kg();
    assert!((mass - 3.0e-3).abs() < 1e-15, "{mass}");
    // the plate as one rigid body whose body frame is the world at flap angle 0
    let back = DQuat::from_rotation_x(-flap(t0)[0]);
    let mut moment = DVec3::ZERO;
    for part in &wing.masses.parts {
        for p in &part.particles {
            moment += p.mass_kg * (back * apply(&p.weights, &reference));
        }
    }
    let slider = |axis: DVec3, parent| Body {
        name: "slider".into(),
        mass_kg: 0.0,
        com_body: DVec3::ZERO,
        inertia_com_body: DMat3::ZERO,
        joint: Joint {
            parent,
            offset_parent: DVec3::ZERO,
            axis_parent: axis,
            kind: JointKind::Prismatic,
        },
    };
    let mut tree = RigidBodyTree::default();
    tree.add_body(slider(DVec3::X, None));
    tree.add_body(slider(DVec3::Y, Some(0)));
    tree.add_body(slider(DVec3::Z, Some(1)));
    tree.add_body(Body {
        name: "plate".into(),
        mass_kg: mass,
        com_body: moment / mass,
        inertia_com_body: DMat3::IDENTITY * 1e-6,
        joint: Joint {
            parent: Some(2),
            offset_parent: DVec3::ZERO,
            axis_parent: DVec3::X,
            kind: JointKind::Revolute,
        },
    });
    let series = inertia::inertia(&wing, 64);
    let peak = series.total.iter().map(|f| f.length()).fold(0.0, f64::max);
    let mut worst_force: f64 = 0.0;
    let mut worst_position: f64 = 0.0;
    for (k, &phase) in series.phase.iter().enumerate() {
        let t = wing.stroke.time_at(phase);
        let [q, qd, qdd] = flap(t);
        let states = tree.body_states(&[0.0, 0.0, 0.0, q], &[0.0, 0.0, 0.0, qd]);
        let tau = tree.inverse_dynamics(
            &states,
            &[0.0, 0.0, 0.0, qd],
            &[0.0, 0.0, 0.0, qdd],
            DVec3::ZERO,
            &[],
        );
        let tree_force = -DVec3::new(tau[0], tau[1], tau[2]);
        worst_force = worst_force.max((series.total[k] - tree_force).length() / peak);
        // every particle where the rigid motion puts it
        let now: Vec<DVec3> = wing.markers_at(phase).iter().map(|s| s[0]).collect();
        let turn = DQuat::from_rotation_x(q - flap(t0)[0]);
        for part in &wing.masses.parts {
            for p in &part.particles {
                let expected = turn * apply(&p.weights, &reference);
                worst_position = worst_position.max((apply(&p.weights, &now) - expected).length());
            }
        }
    }
    assert!(
        worst_force < 1e-9,
        "inertial force against the tree: {worst_force:e} of the peak"
    );
    assert!(
        worst_position < 1e-12,
        "particles off the rigid motion by {worst_position:e} m"
    );
    // a rigid wing keeps its twist and does not expand its flapping
    let twist = shape::rib_twist(&wing, &series.phase);
    let spread = |v: &[f64]| {
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    assert!(spread(&twist[0].twist_rad) < 1e-9, "rigid twist moved");
    let e = shape::expansion(&wing, &series.phase);
    assert!(e.expansion_m.abs() < 1e-9, "{e:?}");
}

// the independent generator tools/dove_markers.py

fn generate(python: &Path, dir: &Path, args: &[&str]) {
    common::run_tool(python, "dove_markers.py", dir, args);
}

/// The generator's truth: phase and the columns `<part>_x, _y, _z [N]`.
fn truth(dir: &Path, part: &str) -> Vec<DVec3> {
    let text = std::fs::read_to_string(dir.join("truth.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |c: &str| {
        header
            .iter()
            .position(|h| *h == format!("{part}_{c} [N]"))
            .unwrap()
    };
    let (x, y, z) = (col("x"), col("y"), col("z"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|s| s.parse().unwrap()).collect();
            DVec3::new(v[x], v[y], v[z])
        })
        .collect()
}

/// RMS of `a - b` over RMS of `b`, as vectors and in z alone.
fn errors(a: &[DVec3], b: &[DVec3]) -> (f64, f64) {
    let n = b.len() as f64;
    let ms = |f: &dyn Fn(usize) -> f64| (0..b.len()).map(f).sum::<f64>() / n;
    let vector = (ms(&|k| (a[k] - b[k]).length_squared()) / ms(&|k| b[k].length_squared())).sqrt();
    let z = (ms(&|k| (a[k].z - b[k].z).powi(2)) / ms(&|k| b[k].z.powi(2))).sqrt();
    (vector, z)
}

#[test]
fn the_independent_generators_inertial_force_is_recovered_within_its_noise() {
    let Some(py) = common::rig_python() else {
        return;
    };
    let cases: [(&str, &[&str]); 3] = [
        ("clean", &["--noise-mm", "0", "--flap-noise-deg", "0"]),
        ("seed", &["--cycles", "3"]),
        ("long", &["--cycles", "10", "--seed", "2"]),
    ];
    for (name, args) in cases {
        let dir = common::temp_dir(&format!("dove-{name}"));
        generate(&py, &dir, args);
        let wing = DeformingWing::load(&dir.join("wing.toml"), &dir.join("markers.csv"))
            .unwrap_or_else(|e| panic!("{e}"));
        let series = inertia::inertia(&wing, 500);
        let (vector, lift) = errors(&series.total, &truth(&dir, "wing"));
        let peak = series.total.iter().map(|f| f.length()).fold(0.0, f64::max);
        let mean = series.total.iter().sum::<DVec3>() / 500.0;
        assert!(
            mean.length() < 1e-6 * peak,
            "{name}: mean {mean} against peak {peak}"
        );
        // the floor flapsim reports, as a fraction of the true force's RMS
        let true_rms = (truth(&dir, "wing")
            .iter()
            .map(|f| f.length_squared())
            .sum::<f64>()
            / 500.0)
            .sqrt();
        let floor = (series
            .total_noise_sd
            .iter()
            .map(|s| s.length_squared())
            .sum::<f64>()
            / 500.0)
            .sqrt()
            / true_rms;
        eprintln!(
            "{name}: error {vector:.4} as a vector, {lift:.4} in lift; noise floor {floor:.4}"
        );
        match name {
            "clean" => {
                assert!(vector < 5e-3, "{name}: {vector}");
                assert!(floor < 1e-3, "{name}: floor {floor} without noise");
            }
            "seed" => {
                assert!(lift < 0.02, "{name}: lift error {lift}");
                assert!(
                    vector < 2.0 * floor + 5e-3 && vector > 0.5 * floor,
                    "{name}: {vector} against floor {floor}"
                );
            }
            _ => {
                assert!(vector < 0.02, "{name}: {vector}");
                assert!(
                    vector < 2.0 * floor + 5e-3 && vector > 0.5 * floor,
                    "{name}: {vector} against floor {floor}"
                );
            }
        }
        // parts: the rods outweigh and outpull the film, as on the Dove (seed 001, Fig. 14)
        let rods: Vec<DVec3> = (0..500)
            .map(|k| series.total[k] - series.force[0][k])
            .collect();
        let rms_z = |v: &[DVec3]| (v.iter().map(|f| f.z * f.z).sum::<f64>() / 500.0).sqrt();
        assert!(rms_z(&rods) > rms_z(&series.force[0]), "{name}");
        // the glue factor the generator hid
        assert!(
            (wing.masses.glue_scale - 1.25).abs() < 0.01,
            "{name}: glue {}",
            wing.masses.glue_scale
        );
    }
}

#[test]
fn flapsim_inertia_writes_its_files_and_names_bad_input() {
    let dir = common::temp_dir("inertia-cli");
    let (w, m) = rigid_files(&dir);
    let exe = env!("CARGO_BIN_EXE_flapsim");
    let out = dir.join("out");
    let o = common::flapsim(
        exe,
        &[
            "inertia",
            w.to_str().unwrap(),
            m.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--frames",
            "4",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!((summary["model_mass_kg"].as_f64().unwrap() - 3.0e-3).abs() < 1e-15);
    let csv = std::fs::read_to_string(out.join("inertia.csv")).unwrap();
    assert_eq!(csv.lines().count(), 65, "a header and 64 instants");
    assert!(csv.starts_with("phase [1],t [s],film_x [N]"));
    assert!(out.join("twist.csv").exists());
    let pvd = std::fs::read_to_string(out.join("frames/wing.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4);
    let vtp = std::fs::read_to_string(out.join("frames/wing_0001.vtp")).unwrap();
    assert!(vtp.contains("Name=\"acceleration\" NumberOfComponents=\"3\""));
    assert!(vtp.contains("Name=\"part\""));
    // a marker the description names but the file lacks
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        WING.replace(r#"crossings = ["C1"]"#, r#"crossings = ["C1", "C9"]"#),
    )
    .unwrap();
    let o = common::flapsim(
        exe,
        &["inertia", bad.to_str().unwrap(), m.to_str().unwrap()],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("bad.toml") && e.contains("`C9`") && e.contains("markers.csv"),
        "{e}"
    );
    // a row with a number that is not
    let mut lines: Vec<String> = std::fs::read_to_string(&m)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    lines[4] = lines[4].replacen(',', ",x", 1);
    let broken = dir.join("broken.csv");
    std::fs::write(&broken, lines.join("\n")).unwrap();
    let o = common::flapsim(
        exe,
        &["inertia", w.to_str().unwrap(), broken.to_str().unwrap()],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("broken.csv: row 5, column `flap`"), "{e}");
}

// the aerodynamic force on the deforming wing (quasi-steady blade elements, deform::aero)

/// A flat rectangular plate, 0.3 m by 0.1 m, its leading edge on the flap axis.
fn flat_plate() -> Vec<(&'static str, DVec3)> {
    [
        ("L1", 0.0, 0.0),
        ("L2", 0.0, 0.1),
        ("L3", 0.0, 0.2),
        ("L4", 0.0, 0.3),
        ("T1", -0.1, 0.0),
        ("T2", -0.1, 0.1),
        ("T3", -0.1, 0.2),
        ("T4", -0.1, 0.3),
    ]
    .into_iter()
    .map(|(n, x, y)| (n, DVec3::new(x, y, 0.0)))
    .collect()
}

const FLAT_WING: &str = r#"
hinge_m = [0.0, 0.0, 0.0]
weighed_mass_kg = 3.0e-3
[markers]
leading_edge = ["L1", "L2", "L3", "L4"]
trailing_edge = ["T1", "T2", "T3", "T4"]
[film]
outline = ["L1", "L2", "L3", "L4", "T4", "T3", "T2", "T1"]
surface_density_kg_m2 = 0.03
[[rod]]
name = "leading"
markers = ["L1", "L2", "L3", "L4"]
linear_density_kg_m = 0.004
[[rod]]
name = "rib"
markers = ["L3", "T3"]
linear_density_kg_m = 0.001
[fit]
fourier_order = 14
samples_per_cycle = 64
[aero]
strips = 300
fit = "wang2004"
"#;

/// A flat plate flapping rigidly about x, face on to the air at every instant: each strip at
/// radius r moves along its normal at `phi' r`, so the quasi-steady force is pure drag at 90 deg
/// (Wang, Birch & Dickinson 2004: `C_D = 1.4 - cos 180 deg = 2.4`, `C_L = 0`) plus the added
/// mass of the normal acceleration `phi'' r`, both along the normal; by hand over the span:
/// `F = -(rho C_D c phi'|phi'| R^3 / 6 + rho pi c^2 phi'' R^2 / 8) n`. Nothing pitches, so the
/// rotational force is zero, and nothing points forward: no thrust.
#[test]
fn a_rigid_flat_plate_gets_the_quasi_steady_force_by_hand_and_no_thrust() {
    let dir = common::temp_dir("flat-plate-aero");
    let (w, m) = rigid_files_of(&dir, FLAT_WING, &flat_plate());
    let wing = DeformingWing::load(&w, &m).unwrap();
    let series = aero::aero(&wing, 64).unwrap();
    let (rho, c_d, c, r): (f64, f64, f64, f64) = (1.225, 2.4, 0.1, 0.3);
    let mut peak: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for (k, &p) in series.phase.iter().enumerate() {
        let [phi, rate, accel] = flap(wing.stroke.time_at(p));
        let normal = DQuat::from_rotation_x(phi) * DVec3::Z;
        let by_hand = -(rho * c_d * c * rate * rate.abs() * r.powi(3) / 6.0
            + rho * std::f64::consts::PI * c * c * accel * r * r / 8.0)
            * normal;
        peak = peak.max(by_hand.length());
        worst = worst.max((series.total[k] - by_hand).length());
        assert!(series.force[1][k].length() < 1e-9, "rotational force");
        assert!(
            series.total[k].x.abs() < 1e-9,
            "thrust {}",
            series.total[k].x
        );
    }
    // the midpoint rule on r^2 over 300 strips: (width / 2R)^2 / 3 relative, about 1e-6
    assert!(worst < 1e-5 * peak, "{worst} of {peak}");
}

/// The generator's wing untwisted, with 6 deg of twist at the tip and with its default 12 deg.
const TWIST_CASES: [(&str, &[&str]); 3] = [
    ("rigid", &["--rigid"]),
    ("twist6", &["--twist-deg", "6"]),
    ("twist12", &[]),
];

/// The generator's noise-free wing with the arguments `extra` (a 200 Hz load cell) in the
/// temporary folder `name`, `appended` added to its description; the wing and the folder.
fn generated_wing(
    py: &Path,
    name: &str,
    extra: &[&str],
    appended: &str,
) -> (DeformingWing, PathBuf) {
    let dir = common::temp_dir(name);
    let clean = [
        "--noise-mm",
        "0",
        "--flap-noise-deg",
        "0",
        "--load-cell-hz",
        "200",
    ];
    let args: Vec<&str> = clean.iter().chain(extra).copied().collect();
    generate(py, &dir, &args);
    let path = dir.join("wing.toml");
    let text = std::fs::read_to_string(&path).unwrap() + appended;
    std::fs::write(&path, text).unwrap();
    let wing = DeformingWing::load(&path, &dir.join("markers.csv")).unwrap();
    (wing, dir)
}

/// Both wings' mean thrust and their largest lift's magnitude, N.
fn thrust_and_peak_lift(both: &[DVec3]) -> (f64, f64) {
    let thrust = both.iter().map(|f| f.x).sum::<f64>() / both.len() as f64;
    (thrust, both.iter().map(|f| f.z.abs()).fold(0.0, f64::max))
}

/// The aerodynamic force on `tools/dove_markers.py`'s wing (its own quasi-steady sum on the
/// true surface, from its analytic deformation), noise-free: within 1.5 % in lift and 8 % in
/// thrust (measured: lift 0.3 to 0.7 %, thrust 4.1 % at 12 deg of twist and 7.3 % at 6 deg, where
/// the thrust is half as large; the thrust's error is the map's between the ribs and the
/// Dickinson fit's lift of 0.10 at 90 deg, which points along the chord at the slightest tilt);
/// the acceptance of issue 21: the rigid wing's mean thrust below 1 % of its peak lift, the
/// twisted wing's positive and growing with the twist.
#[test]
fn the_independent_generators_aerodynamic_force_is_recovered_and_thrust_grows_with_twist() {
    let Some(py) = common::rig_python() else {
        return;
    };
    let mut mean_thrust = Vec::new();
    for (name, extra) in TWIST_CASES {
        let (wing, dir) = generated_wing(&py, &format!("dove-aero-{name}"), extra, "");
        let series = aero::aero(&wing, 500).unwrap();
        let truth = truth(&dir, "aero");
        let (thrust, peak_lift) = thrust_and_peak_lift(&series.both_wings());
        let (_, lift_error) = errors(&series.total, &truth);
        let n = truth.len() as f64;
        let rms = |f: &dyn Fn(usize) -> f64| ((0..truth.len()).map(f).sum::<f64>() / n).sqrt();
        let thrust_error = rms(&|k| (series.total[k].x - truth[k].x).powi(2))
            / rms(&|k| truth[k].x.powi(2)).max(1e-12);
        eprintln!(
            "{name}: mean thrust {thrust:.5} N, peak lift {peak_lift:.4} N, errors lift {lift_error:.4} thrust {thrust_error:.4}"
        );
        assert!(lift_error < 0.015, "{name}: lift error {lift_error}");
        if name == "rigid" {
            assert!(thrust.abs() < 0.01 * peak_lift, "{name}: thrust {thrust}");
        } else {
            assert!(thrust_error < 0.08, "{name}: thrust error {thrust_error}");
            assert!(thrust > 0.0, "{name}: thrust {thrust}");
        }
        mean_thrust.push(thrust);
    }
    assert!(
        mean_thrust[2] > 1.5 * mean_thrust[1],
        "thrust with twist {mean_thrust:?}"
    );
}

/// The generator's record for the load cell's tests: six cycles of markers (five complete cycles
/// of the load cell, enough for the diagnosis to judge), the load cell at 500 Hz.
const LOAD_CELL_RECORD: &[&str] = &["--cycles", "6", "--load-cell-hz", "500"];

/// The load cell's diagnosis on the generator's data with one mechanism changed in the
/// generator's own code: a translational force 0.8 of the quasi-steady one (as a downwash the
/// model lacks would make it), an added mass 1.5 times the flat plate's, and a load cell that
/// stamps its samples 3 ms late. Each is the best candidate, significant, at its strength, and
/// adding it takes the lift's error down to near its floor. (With nothing hidden nothing is
/// significant: the test above.)
#[test]
fn the_load_cell_diagnosis_finds_each_hidden_mechanism_at_its_strength() {
    let Some(py) = common::rig_python() else {
        return;
    };
    let cases: [(&str, &str, &str, f64, f64); 3] = [
        (
            "translational",
            "--hidden-translational-scale",
            "0.8",
            -0.2,
            0.03,
        ),
        ("added_mass", "--hidden-added-mass-scale", "1.5", 0.5, 0.06),
        ("time_offset", "--clock-offset-s", "0.003", 0.003, 0.0003),
    ];
    for (name, flag, value, truth, tolerance) in cases {
        let dir = common::temp_dir(&format!("dove-hidden-{name}"));
        let args: Vec<&str> = LOAD_CELL_RECORD
            .iter()
            .copied()
            .chain([flag, value])
            .collect();
        generate(&py, &dir, &args);
        let wing = DeformingWing::load(&dir.join("wing.toml"), &dir.join("markers.csv")).unwrap();
        let b = flapsim::compare::load_cell::load_cell_baseline(&wing, &dir.join("load_cell.csv"))
            .unwrap();
        let d = flapsim::diagnose::load_cell::diagnose_load_cell(&b);
        eprintln!("hidden {name} {value}: {}", d.verdict);
        let best = &d.candidates[0];
        assert_eq!(best.name, name, "{}", d.verdict);
        assert!(best.significant, "{}", d.verdict);
        assert!(
            (best.amplitude - truth).abs() < tolerance,
            "{name}: amplitude {} against {truth}",
            best.amplitude
        );
        let lift = |e: &[(String, f64)]| e.iter().find(|c| c.0 == "lift").unwrap().1;
        let floor = b.comparison().comparison.channels[0].floor;
        assert!(
            lift(&best.errors_after) < 2.0 * floor && lift(&d.errors) > 3.0 * floor,
            "{name}: lift error {} -> {} against the floor {floor}",
            lift(&d.errors),
            lift(&best.errors_after)
        );
    }
}

/// `flapsim wing-loads` against the generator's load cell (both wings' aerodynamic and inertial
/// force through its own causal second-order Butterworth at 30 Hz, 2 gf of noise; markers with
/// the seed's 0.23 mm): the errors sit at the floors flapsim reports and the means agree; read
/// through a zero-phase filter instead, the lift's error grows several times (the seed's point
/// that its filter shifts the phase).
#[test]
fn flapsim_wing_loads_meets_the_generators_load_cell_at_its_floor() {
    let Some(py) = common::rig_python() else {
        return;
    };
    let dir = common::temp_dir("dove-load-cell");
    generate(&py, &dir, LOAD_CELL_RECORD);
    let exe = env!("CARGO_BIN_EXE_flapsim");
    let run = |wing: &Path, out: &str| {
        let o = common::flapsim(
            exe,
            &[
                "wing-loads",
                wing.to_str().unwrap(),
                dir.join("markers.csv").to_str().unwrap(),
                "--load-cell",
                dir.join("load_cell.csv").to_str().unwrap(),
                "--out",
                dir.join(out).to_str().unwrap(),
            ],
            &dir,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let json = |f: &str| -> serde_json::Value {
            serde_json::from_str(&std::fs::read_to_string(dir.join(out).join(f)).unwrap()).unwrap()
        };
        (
            json("load_cell/summary.json"),
            json("load_cell/means.json"),
            json("load_cell/diagnosis.json"),
        )
    };
    let (causal, means, diagnosis) = run(&dir.join("wing.toml"), "out");
    // nothing hidden: nothing significant
    let found: Vec<&serde_json::Value> = diagnosis["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["significant"] == true)
        .collect();
    assert!(found.is_empty(), "{}", diagnosis["verdict"]);
    let channel = |c: &serde_json::Value, name: &str, field: &str| {
        c["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["channel"] == name)
            .unwrap()[field]
            .as_f64()
            .unwrap()
    };
    for name in ["lift", "thrust"] {
        let (e, floor) = (
            channel(&causal, name, "normalized_rms_error"),
            channel(&causal, name, "floor"),
        );
        eprintln!("{name}: error {e:.4}, floor {floor:.4}");
        assert!(
            e < 1.5 * floor && floor > 0.0,
            "{name}: {e} against {floor}"
        );
    }
    assert!(channel(&causal, "lift", "normalized_rms_error") < 0.05);
    let thrust = means.as_array().unwrap()[1].as_array().unwrap();
    assert_eq!(thrust[0], "thrust");
    let (model, measured) = (thrust[1].as_f64().unwrap(), thrust[2].as_f64().unwrap());
    assert!(
        (model - measured).abs() < 0.1 * measured,
        "{model} {measured}"
    );
    let zero = dir.join("zero.toml");
    let text = std::fs::read_to_string(dir.join("wing.toml")).unwrap();
    std::fs::write(
        &zero,
        text.replace(r#"lowpass_phase = "causal""#, r#"lowpass_phase = "zero""#),
    )
    .unwrap();
    let (zero_phase, _, _) = run(&zero, "zero");
    let (a, b) = (
        channel(&causal, "lift", "normalized_rms_error"),
        channel(&zero_phase, "lift", "normalized_rms_error"),
    );
    assert!(b > 4.0 * a, "causal {a} zero-phase {b}");
    // a load cell without forces, and one sampled unevenly, are refused with the file named
    let bad = dir.join("bad_cell.csv");
    std::fs::write(&bad, "t [s],drag [N]\n0,1\n0.001,1\n0.002,1\n0.003,1\n").unwrap();
    let o = common::flapsim(
        exe,
        &[
            "wing-loads",
            dir.join("wing.toml").to_str().unwrap(),
            dir.join("markers.csv").to_str().unwrap(),
            "--load-cell",
            bad.to_str().unwrap(),
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("bad_cell.csv") && e.contains("`lift` or `thrust`"),
        "{e}"
    );
}

/// The Dove scene (`scenes/dove.toml`: rigid flat wings on the rigid-body tree, the strip
/// model's quasi-steady force) and `flapsim wing-loads` on the generator's rigid wing of the
/// same outline and flap (markers, map, blade elements on the mapped surface) give the same
/// aerodynamic lift over the cycle: two paths to one force. (The scene's root edge is the issue's
/// 0.1 m root chord, the generator's runs from its first trailing-edge marker to the root: 1 % of
/// the area, near the hinge where the force is small.)
#[test]
fn the_dove_scene_and_wing_loads_on_a_rigid_wing_agree() {
    let Some(py) = common::rig_python() else {
        return;
    };
    let (wing, _) = generated_wing(
        &py,
        "dove-scene-rigid",
        &["--rigid", "--amplitude-deg", "40", "--mean-deg", "0"],
        "",
    );
    let scene = flapsim::scene::Scene::load(&common::repo().join("scenes/dove.toml")).unwrap();
    let model = flapsim::sim::Model::from_scene(&scene);
    let out = flapsim::sim::run::run(&model, &scene, &mut |_| {});
    // the last of the scene's three cycles, its t = 0 a flap maximum as the generator's phase 0
    let period = 1.0 / 6.0;
    let rows: Vec<_> = out.rows.iter().filter(|r| r.t >= 2.0 * period).collect();
    let phases: Vec<f64> = rows.iter().map(|r| (r.t / period).fract()).collect();
    let series = aero::aero_at(&wing, phases).unwrap();
    let model: Vec<f64> = series.both_wings().iter().map(|f| f.z).collect();
    let scene_lift: Vec<f64> = rows
        .iter()
        .map(|r| r.aero.wing_force[0].z + r.aero.wing_force[1].z)
        .collect();
    let rms = |v: &dyn Fn(usize) -> f64| {
        ((0..model.len()).map(|k| v(k).powi(2)).sum::<f64>() / model.len() as f64).sqrt()
    };
    let error = rms(&|k| model[k] - scene_lift[k]) / rms(&|k| scene_lift[k]);
    eprintln!("scene against wing-loads, aerodynamic lift: {error:.4}");
    assert!(error < 0.03, "{error}");
}

/// Prints the quasi-steady model's lift (mean, RMS) and mean thrust on `wing`, both wings.
fn print_quasi_steady(wing: &DeformingWing) {
    let series = aero::aero(wing, 340).unwrap();
    let both = series.both_wings();
    let n = both.len() as f64;
    let gf = 1.0 / 9.81e-3;
    let mean_lift = both.iter().map(|f| f.z).sum::<f64>() / n;
    let lift_rms = (both.iter().map(|f| (f.z - mean_lift).powi(2)).sum::<f64>() / n).sqrt();
    let thrust = both.iter().map(|f| f.x).sum::<f64>() / n;
    println!(
        "quasi-steady: lift mean {:.2} gf, RMS {:.2} gf, mean thrust {:.2} gf",
        mean_lift * gf,
        lift_rms * gf,
        thrust * gf
    );
}

/// Runs the lattice (`deform::lattice`, 12 x 4 rings a wing) for 3 cycles and prints the
/// third's figures; `growth` `None` keeps the core fixed.
fn run_case(
    wing: &DeformingWing,
    label: &str,
    core: f64,
    steps_per_cycle: usize,
    lev: Option<f64>,
    growth: Option<f64>,
) {
    let settings = LatticeSettings {
        strips: 12,
        elements: 4,
        steps_per_cycle,
        cycles: 3,
        leading_edge_vortex: lev.unwrap_or(0.0),
        wake_core_m: Some(core),
        wake_core_growth_m2_s: Some(growth.unwrap_or(0.0)),
    };
    let run = flapsim::deform::lattice::lattice_cycle(wing, &settings, 1.225).unwrap();
    let lift: Vec<f64> = run.force.iter().map(|f| 2.0 * f.z).collect();
    let thrust: Vec<f64> = run.force.iter().map(|f| 2.0 * f.x).collect();
    // the cycle's smooth part: its Fourier series to order 4 (a least-squares fit on equally
    // spaced samples of one period, so the discrete series truncated)
    let last = &lift;
    let n = last.len();
    let phase: Vec<f64> = (0..n).map(|k| k as f64 / n as f64).collect();
    let fit = flapsim::measure::process::fourier_fit(&phase, last, 1.0, 4);
    let smooth: Vec<f64> = phase.iter().map(|p| fit.sample(*p).value).collect();
    let gf = 1.0 / 9.81e-3;
    let rough = (last
        .iter()
        .zip(&smooth)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let mean = last.iter().sum::<f64>() / n as f64;
    let smooth_rms = (smooth.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
    let step =
        (last.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let mean_thrust = thrust.iter().sum::<f64>() / n as f64;
    if let Ok(dump) = std::env::var("FLAPSIM_STUDY_DUMP") {
        let mut text = String::from("step,lift_gf,smooth_gf,thrust_gf\n");
        for (k, (l, s)) in last.iter().zip(&smooth).enumerate() {
            let t = thrust[k];
            writeln!(text, "{k},{},{},{}", l * gf, s * gf, t * gf).unwrap();
        }
        std::fs::write(
            format!("{dump}/{}.csv", label.replace([' ', ','], "_")),
            text,
        )
        .unwrap();
    }
    println!(
        "{label}: lift mean {:.2} gf, smooth RMS {:.2} gf, rough RMS {:.2} gf, step-to-step RMS {:.2} gf, mean thrust {:.2} gf",
        mean * gf,
        smooth_rms * gf,
        rough * gf,
        step * gf,
        mean_thrust * gf
    );
}

/// A study, not a check (docs/DOVE.md, "The vortex lattice on the deforming wing"): the vortex
/// lattice driven by the markers through the map, both wings (the right one the left's mirror
/// image across `y = 0`) and their free wakes at zero wind, on [`flat_plate`] flapping rigidly
/// ([`flap`]). Prints, over the third cycle, the lift's smooth part (its Fourier series to order
/// 4), what is left, and the mean thrust. `cargo test --release --test deforming_wing --
/// --ignored --nocapture vortex_lattice_study` (1 min).
#[test]
#[ignore = "a study: prints the lattice's lift and thrust on the flapping plate"]
fn vortex_lattice_study() {
    let dir = common::temp_dir("lattice-study");
    let (w, m) = rigid_files_of(&dir, FLAT_WING, &flat_plate());
    let wing = DeformingWing::load(&w, &m).unwrap();
    print_quasi_steady(&wing);
    let cases: Vec<(&str, f64, usize, Option<f64>)> = vec![
        ("wake core 20 mm, 30 steps a cycle", 0.02, 30, None),
        ("wake core 20 mm, 60 steps a cycle", 0.02, 60, None),
        ("wake core 20 mm, 120 steps a cycle", 0.02, 120, None),
        ("wake core 10 mm, 60 steps a cycle", 0.01, 60, None),
        ("wake core 10 mm, 120 steps a cycle", 0.01, 120, None),
        (
            "wake core 20 mm, 60 steps a cycle, leading-edge vortex",
            0.02,
            60,
            Some(1.0),
        ),
    ];
    for (label, core, steps, lev) in cases {
        run_case(&wing, label, core, steps, lev, None);
    }
}

/// A study's case: its label, the initial core (m), steps a cycle, the leading-edge vortex's
/// strength and the core's growth (m^2/s).
type LatticeCase = (String, f64, usize, Option<f64>, Option<f64>);

/// The same study on `tools/dove_markers.py`'s synthetic Dove wing (twisted, +-30 deg, noise-free),
/// beside the quasi-steady model's figures on the same wing (docs/DOVE.md's table). `cargo test
/// --release --test deforming_wing -- --ignored --nocapture vortex_lattice_dove_study`; the
/// cases from `FLAPSIM_LATTICE_CASES="core_m,steps,lev,nu_eff;..."` (0 for no leading-edge
/// vortex or no growth), extra generator arguments from `FLAPSIM_DOVE_ARGS`, each case's last
/// cycle written as CSV into the folder `FLAPSIM_STUDY_DUMP`.
#[test]
#[ignore = "a study: prints the lattice's lift and thrust on the synthetic Dove wing"]
fn vortex_lattice_dove_study() {
    let Some(py) = common::rig_python() else {
        return;
    };
    let dir = common::temp_dir("lattice-dove-study");
    let extra = std::env::var("FLAPSIM_DOVE_ARGS").unwrap_or_default();
    let mut args = vec!["--noise-mm", "0", "--flap-noise-deg", "0"];
    args.extend(extra.split_whitespace());
    generate(&py, &dir, &args);
    let wing = DeformingWing::load(&dir.join("wing.toml"), &dir.join("markers.csv")).unwrap();
    print_quasi_steady(&wing);
    let cases: Vec<LatticeCase> = match std::env::var("FLAPSIM_LATTICE_CASES") {
        // "core_m,steps,lev(0|k),nu_eff(0|m^2/s);..."
        Ok(spec) => spec
            .split(';')
            .map(|c| {
                let v: Vec<f64> = c.split(',').map(|x| x.trim().parse().unwrap()).collect();
                let some = |x: f64| (x > 0.0).then_some(x);
                (c.to_string(), v[0], v[1] as usize, some(v[2]), some(v[3]))
            })
            .collect(),
        Err(_) => vec![
            (
                "wake core 20 mm, 34 steps a cycle".into(),
                0.02,
                34,
                None,
                None,
            ),
            (
                "wake core 20 mm, 68 steps a cycle".into(),
                0.02,
                68,
                None,
                None,
            ),
            (
                "wake core 10 mm, 68 steps a cycle".into(),
                0.01,
                68,
                None,
                None,
            ),
            (
                "wake core 20 mm, 68 steps, leading-edge vortex".into(),
                0.02,
                68,
                Some(1.0),
                None,
            ),
            (
                "wake core 10 mm, 68 steps, leading-edge vortex".into(),
                0.01,
                68,
                Some(1.0),
                None,
            ),
        ],
    };
    for (label, core, steps, lev, growth) in cases {
        run_case(&wing, &label, core, steps, lev, growth);
    }
}

/// `[aero] model = "vortex"`: the lattice with its free wake on the rigid flat plate flapping at
/// zero wind (coarse: 6 x 2 rings, 24 steps a cycle, 2 cycles). With Polhamus's analogy (the
/// default) the mean thrust is below 1 % of the peak lift, as the issue's acceptance asks of a
/// rigid untwisted wing; attached (`leading_edge_vortex = 0`) the lattice's leading-edge
/// suction along the chord is a mean thrust of more than a tenth of the peak lift, which a
/// separated flow does not make. A model the description does not know is refused by name.
#[test]
fn the_vortex_lattice_on_the_flapping_plate_makes_no_thrust_with_the_leading_edge_vortex() {
    let dir = common::temp_dir("lattice-plate");
    let lattice = "[aero.vortex]\nstrips = 6\nelements = 2\nsteps_per_cycle = 24\ncycles = 2\n";
    let mut thrust_over_lift = Vec::new();
    for lev in ["1.0", "0.0"] {
        let text = format!(
            "{}{lattice}leading_edge_vortex = {lev}\n",
            FLAT_WING.replace("[aero]\n", "[aero]\nmodel = \"vortex\"\n")
        );
        let (w, m) = rigid_files_of(&dir, &text, &flat_plate());
        let wing = DeformingWing::load(&w, &m).unwrap();
        let series = aero::aero(&wing, 48).unwrap();
        assert_eq!(series.parts, vec!["lattice"]);
        let (thrust, peak) = thrust_and_peak_lift(&series.both_wings());
        eprintln!("leading-edge vortex {lev}: mean thrust {thrust:.5} N, peak lift {peak:.4} N");
        assert!(peak > 0.1, "{peak}");
        thrust_over_lift.push(thrust / peak);
    }
    assert!(thrust_over_lift[0].abs() < 0.01, "{thrust_over_lift:?}");
    assert!(thrust_over_lift[1] > 0.1, "{thrust_over_lift:?}");
    let text = FLAT_WING.replace("[aero]\n", "[aero]\nmodel = \"panel\"\n");
    let (w, m) = rigid_files_of(&dir, &text, &flat_plate());
    let error = DeformingWing::load(&w, &m).unwrap_err().to_string();
    assert!(
        error.contains("aero.model") && error.contains("\"vortex\""),
        "{error}"
    );
}

/// `flapsim bench --wing-loads DIR`: the measured wing's pipeline timed by stage on a folder of
/// `wing.toml` and `markers.csv` (here the rigid plate with a coarse lattice), a table and its
/// JSON; the lattice is run once for the summary and the load cell (its second request is the
/// cached cycle). A folder without the files exits 2 and names the file.
#[test]
fn flapsim_bench_times_the_measured_wings_pipeline_by_stage() {
    let dir = common::temp_dir("bench-wing-loads");
    let text = format!(
        "{}[aero.vortex]\nstrips = 4\nelements = 2\nsteps_per_cycle = 16\ncycles = 2\n",
        FLAT_WING.replace("[aero]\n", "[aero]\nmodel = \"vortex\"\n")
    );
    let (w, m) = rigid_files_of(&dir, &text, &flat_plate());
    let wing = DeformingWing::load(&w, &m).unwrap();
    let first = aero::aero(&wing, 16).unwrap();
    let again = aero::aero(&wing, 16).unwrap();
    assert_eq!(first, again, "the cached cycle is the same cycle");
    let exe = env!("CARGO_BIN_EXE_flapsim");
    let json = dir.join("bench.json");
    let o = common::flapsim(
        exe,
        &[
            "bench",
            "--wing-loads",
            dir.to_str().unwrap(),
            "--out",
            json.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("the measured wing's pipeline"), "{table}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let row = &report["wing_loads"][0];
    assert!(row["note"].is_null(), "{row}");
    assert!(row["aero_s"].as_f64().unwrap() > 0.0, "{row}");
    assert!(
        row["model"]
            .as_str()
            .unwrap()
            .starts_with("vortex lattice (4 x 2"),
        "{row}"
    );
    let empty = common::temp_dir("bench-wing-loads-empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = common::flapsim(
        exe,
        &[
            "bench",
            "--wing-loads",
            empty.to_str().unwrap(),
            "--out",
            empty.join("b.json").to_str().unwrap(),
        ],
        &empty,
    );
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("wing.toml"), "{err}");
}

/// The issue's acceptance with the vortex lattice (coarse: 8 x 3 rings, 34 steps a cycle, 2
/// cycles) on `tools/dove_markers.py`'s wing, noise-free: the rigid wing's mean thrust below 1 %
/// of its peak lift, the twisted wing's positive and growing with the twist (measured at the
/// default 12 x 4 and 68 steps: -0.02, 3.95 and 8.44 gf at no twist, 6 and 12 deg; docs/DOVE.md).
#[test]
fn the_vortex_lattice_on_the_generators_wing_makes_thrust_that_grows_with_twist() {
    let Some(py) = common::rig_python() else {
        return;
    };
    let lattice = "\n[aero]\nmodel = \"vortex\"\n[aero.vortex]\nstrips = 8\nelements = 3\nsteps_per_cycle = 34\ncycles = 2\n";
    let mut mean_thrust = Vec::new();
    for (name, extra) in TWIST_CASES {
        let (wing, _) = generated_wing(&py, &format!("dove-lattice-{name}"), extra, lattice);
        let (thrust, peak_lift) =
            thrust_and_peak_lift(&aero::aero(&wing, 68).unwrap().both_wings());
        eprintln!("{name}: mean thrust {thrust:.5} N, peak lift {peak_lift:.4} N");
        if name == "rigid" {
            assert!(thrust.abs() < 0.01 * peak_lift, "{name}: thrust {thrust}");
        } else {
            assert!(thrust > 0.0, "{name}: thrust {thrust}");
        }
        mean_thrust.push(thrust);
    }
    assert!(
        mean_thrust[2] > 1.5 * mean_thrust[1],
        "thrust with twist {mean_thrust:?}"
    );
}
