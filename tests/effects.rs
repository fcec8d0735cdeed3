//! The effect library (issue 4): one trait, one registry; scenes switch effects and set their
//! parameters by name; the switches reach the vortex method; damming's load hook behaves as its
//! physics says.

mod common;

use flapsim::aero::effects::{Effect, EffectContext, damming::Damming, find, registry};
use flapsim::aero::{Flow, StripKinematics};
use flapsim::scene::Scene;
use glam::DVec3;
use std::path::Path;

#[test]
fn registry_names_are_unique_and_parameters_sane() {
    let names: Vec<_> = registry().iter().map(|e| e.name()).collect();
    for (i, n) in names.iter().enumerate() {
        assert!(!names[..i].contains(n), "duplicate effect {n}");
        assert!(find(n).is_some());
    }
    for e in registry() {
        assert!(!e.description().is_empty());
        for p in e.parameters() {
            assert!(
                p.min <= p.default && p.default <= p.max,
                "{}.{}",
                e.name(),
                p.name
            );
        }
    }
    assert!(
        names.contains(&"wing_interaction")
            && names.contains(&"tip_vortex_downwash")
            && names.contains(&"damming")
            && names.contains(&"added_mass")
    );
}

fn vortex_scene(effects: &str) -> Result<Scene, flapsim::scene::SceneError> {
    let text =
        std::fs::read_to_string(common::repo().join("scenes/butterfly_vortex.toml")).unwrap();
    let start = text.find("[aero.effects]").unwrap();
    let end = start + text[start..].find("\n[run]").unwrap();
    let text = format!(
        "{}[aero.effects]\n{effects}\n{}",
        &text[..start],
        &text[end..]
    );
    Scene::parse(Path::new("effects.toml"), &text)
}

#[test]
fn scenes_switch_effects_and_set_parameters_by_name() {
    let s = vortex_scene("wing_interaction = false\ntip_vortex_downwash = false\ndamming = { coefficient = 2.5, rear_fraction = 0.9 }").unwrap();
    let v = s.vortex.unwrap();
    assert!(!v.interaction && !v.trailing_legs);
    let d = s
        .effects
        .iter()
        .find(|e| e.effect.name() == "damming")
        .unwrap();
    assert!(d.on && d.values() == [2.5, 0.9, 1.0e-3]);
    let s = vortex_scene("added_mass = false").unwrap();
    assert!(
        !s.added_mass && s.vortex.unwrap().interaction,
        "defaults for the rest"
    );

    let err = vortex_scene("peel_off = true").unwrap_err().to_string();
    assert!(
        err.contains("unknown effect `peel_off`") && err.contains("damming"),
        "{err}"
    );
    let err = vortex_scene("damming = { strength = 1.0 }")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("no parameter `strength`") && err.contains("rear_fraction"),
        "{err}"
    );
    let err = vortex_scene("damming = { rear_fraction = 1.5 }")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("aero.effects.damming.rear_fraction") && err.contains("[0, 1]"),
        "{err}"
    );
    let err = vortex_scene("damming = 3").unwrap_err().to_string();
    assert!(err.contains("expected true, false or a table"), "{err}");
}

fn strip(y: f64, vy: f64) -> StripKinematics {
    StripKinematics {
        wing: if y > 0.0 { 0 } else { 1 },
        body: 0,
        point_world: DVec3::new(0.0, y, 0.05),
        velocity_world: DVec3::new(0.0, vy, 0.0),
        omega_world: DVec3::ZERO,
        normal_world: DVec3::Y,
        chord_dir_world: DVec3::X,
        span_dir_world: DVec3::Z,
        chord: 0.02,
        width: 0.01,
        area: 2e-4,
        pivot_fraction: 0.25,
    }
}

#[test]
fn damming_pushes_closing_wings_forward_and_leaves_opening_wings_alone() {
    let flow = Flow {
        air_velocity_world: DVec3::ZERO,
        density: 1.2,
    };
    // wings (near vertical) 10 mm apart, closing at 1 m/s each
    let closing = [strip(0.005, -1.0), strip(-0.005, 1.0)];
    let params = [1.0, 0.75, 1e-3];
    let f = Damming.loads(
        &EffectContext {
            strips: &closing,
            flow: &flow,
            wings: 2,
        },
        &params,
    );
    let total: DVec3 = f.iter().map(|s| s.force_world).sum();
    // Q = A * 2 m/s = 4e-4 m^3/s; A_e = dy g = 1e-4 m^2; F = rho Q^2 (f^2 - (1-f)^2) / A_e
    let expected = 1.2 * 4e-4f64.powi(2) * (0.75f64.powi(2) - 0.25f64.powi(2)) / 1e-4;
    assert!(
        (total.x - expected).abs() < 1e-12 && total.y.abs() < 1e-15 && total.z.abs() < 1e-15,
        "{total:?} vs {expected}"
    );
    // opening: nothing; equal split front and back: nothing; one wing: nothing
    let opening = [strip(0.005, 1.0), strip(-0.005, -1.0)];
    assert!(
        Damming
            .loads(
                &EffectContext {
                    strips: &opening,
                    flow: &flow,
                    wings: 2
                },
                &params
            )
            .is_empty()
    );
    let even: DVec3 = Damming
        .loads(
            &EffectContext {
                strips: &closing,
                flow: &flow,
                wings: 2,
            },
            &[1.0, 0.5, 1e-3],
        )
        .iter()
        .map(|s| s.force_world)
        .sum();
    assert!(even.length() < 1e-18);
    assert!(
        Damming
            .loads(
                &EffectContext {
                    strips: &closing[..1],
                    flow: &flow,
                    wings: 1
                },
                &params
            )
            .is_empty()
    );
}

#[test]
fn damming_in_a_butterfly_run_acts_only_while_the_wings_close() {
    use flapsim::sim::{Model, run::run};
    let base = common::edited(&[("run.cycles", Some("1"))]);
    let with = common::edited(&[
        ("run.cycles", Some("1")),
        ("aero.effects.damming", Some("true")),
    ]);
    let (a, b) = (common::scene(&base), common::scene(&with));
    let model = Model::from_scene(&b);
    let (ra, rb) = (
        run(&Model::from_scene(&a), &a, &mut |_| {}),
        run(&model, &b, &mut |_| {}),
    );
    // the volume between the wings, sum A_j |p_L - p_R|, from positions alone, and its rate by
    // central differences in time (independent of the effect's analytic gap rate)
    let volume = |t: f64| {
        let (q, qd, _) = model.prescribed(t);
        let st = model.strip_kinematics(&model.multibody.body_states(&q, &qd));
        let n = st.len() / 2;
        (0..n)
            .map(|j| st[j].area * (st[j].point_world - st[j + n].point_world).length())
            .sum::<f64>()
    };
    let (mut closing, mut opening) = (0, 0);
    for (x, y) in ra.rows.iter().zip(&rb.rows) {
        let h = 1e-6;
        let rate = (volume(x.t + h) - volume(x.t - h)) / (2.0 * h);
        let diff = (y.aero.total_force - x.aero.total_force).length();
        if rate > 1e-9 {
            opening += 1;
            assert!(
                diff < 1e-15,
                "t = {}: damming acted while the wings opened",
                x.t
            );
        } else if rate < -1e-9 {
            closing += 1;
            assert!(diff > 0.0, "t = {}: no damming while the wings closed", x.t);
        }
    }
    assert!(
        closing > 10 && opening > 10,
        "closing {closing}, opening {opening}"
    );
}

#[test]
fn peel_turns_the_leading_part_about_a_moving_nodal_line_with_consistent_velocities() {
    use flapsim::aero::effects::{StrokeContext, peel::Peel};
    let (period, params) = (0.2, [0.25, 30.0]);
    let at = |t: f64, p: DVec3| -> Option<(DVec3, DVec3)> {
        Peel.deformation(
            &StrokeContext {
                since_downstroke: t,
                period,
                span: 0.05,
            },
            &params,
        )
        .and_then(|d| d(p, 0.01, -0.02))
    };
    // outside the window (a quarter of the period): no shape change at all
    assert!(
        Peel.deformation(
            &StrokeContext {
                since_downstroke: 0.06,
                period,
                span: 0.05,
            },
            &params
        )
        .is_none()
    );
    // half-way: the nodal line at mid-chord (x = -0.005), the plates at 30 degrees
    let t = 0.025;
    let (q, _) = at(t, DVec3::new(0.01, 0.03, 0.0)).unwrap();
    let r = 0.015;
    assert!(
        (q - DVec3::new(
            -0.005 + r * 30f64.to_radians().cos(),
            0.03,
            -r * 30f64.to_radians().sin()
        ))
        .length()
            < 1e-15,
        "{q:?}"
    );
    assert!(
        at(t, DVec3::new(-0.006, 0.03, 0.0)).is_none(),
        "behind the nodal line nothing moves"
    );
    // the velocity is the time derivative of the position, at several points and times
    for t in [0.004, 0.02, 0.03, 0.045] {
        for x in [0.009, 0.0, -0.01] {
            let p = DVec3::new(x, 0.02, 0.0);
            if let (Some((_, v)), Some((a, _)), Some((b, _))) =
                (at(t, p), at(t + 1e-7, p), at(t - 1e-7, p))
            {
                let fd = (a - b) / 2e-7;
                assert!(
                    (fd - v).length() < 1e-6 * v.length().max(1e-3),
                    "t = {t}, x = {x}: {v:?} vs {fd:?}"
                );
            }
        }
    }
}

/// The tip-vortex downwash switched off gives 2-D strips: the flapping vortex butterfly runs
/// every step of its three wingbeats bounded (it diverged within a wingbeat while the strips'
/// vortices were legless finite segments; docs/VORTEX.md), and the strips, free of the downwash,
/// lift more: the last wingbeat's mean lift is between 1.2 and 4 times that of the 3-D wings
/// (1.92 measured on this 8-strip butterfly).
#[test]
fn without_tip_vortex_downwash_the_vortex_butterfly_is_strip_theory_and_lifts_more() {
    use flapsim::sim::{Model, run::run};
    let mean_lift = |downwash: bool| {
        let mut doc = common::cheap_vortex_butterfly();
        doc["aero"]["effects"]["tip_vortex_downwash"] = toml_edit::value(downwash);
        let scene = common::scene(&doc.to_string());
        let out = run(&Model::from_scene(&scene), &scene, &mut |_| {});
        assert!(out.error.is_none(), "downwash {downwash}: {:?}", out.error);
        let per_beat = (1.0 / (scene.frequency_hz * scene.dt_s)).round() as usize;
        assert_eq!(out.rows.len(), 3 * per_beat + 1, "every step ran");
        let last = &out.rows[out.rows.len() - per_beat..];
        last.iter().map(|r| r.lift).sum::<f64>() / last.len() as f64
    };
    let (strips, wings) = (mean_lift(false), mean_lift(true));
    eprintln!("mean lift, last wingbeat: 2-D strips {strips:.4e} N, 3-D {wings:.4e} N");
    assert!(
        wings > 0.0 && strips > 1.2 * wings && strips < 4.0 * wings,
        "2-D {strips} N against 3-D {wings} N"
    );
}

/// 2-D strips keep their wake as rings: a scene asking for 3-D vortex particles with them is
/// refused at the field, with what to do instead.
#[test]
fn particles_are_refused_with_2d_strips() {
    let mut doc = common::cheap_vortex_butterfly();
    doc["aero"]["vortex"]["particle_after_rows"] = toml_edit::value(20);
    assert!(Scene::parse(Path::new("p.toml"), &doc.to_string()).is_ok());
    doc["aero"]["effects"]["tip_vortex_downwash"] = toml_edit::value(false);
    let e = Scene::parse(Path::new("p.toml"), &doc.to_string()).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("p.toml")
            && msg.contains("aero.vortex.particle_after_rows")
            && msg.contains("max_wake_rows"),
        "{msg}"
    );
}

/// The treecode's opening angle is read from the scene and refused outside (0, 1).
#[test]
fn the_far_field_opening_angle_is_read_and_checked() {
    let mut doc = common::cheap_vortex_butterfly();
    let scene = Scene::parse(Path::new("t.toml"), &doc.to_string()).unwrap();
    assert_eq!(scene.vortex_far_field_theta, None, "direct sums by default");
    doc["aero"]["vortex"]["far_field_theta"] = toml_edit::value(0.4);
    let scene = Scene::parse(Path::new("t.toml"), &doc.to_string()).unwrap();
    assert_eq!(scene.vortex_far_field_theta, Some(0.4));
    for bad in [0.0, 1.0, -0.2, f64::NAN] {
        doc["aero"]["vortex"]["far_field_theta"] = toml_edit::value(bad);
        let msg = Scene::parse(Path::new("t.toml"), &doc.to_string())
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("t.toml") && msg.contains("aero.vortex.far_field_theta"),
            "{bad}: {msg}"
        );
    }
}

/// The treecode's far-field expansion: singular by default, `cored` read, refused without the
/// treecode it chooses for, with cores other than Lamb-Oseen (which it would leave singular
/// without a word) and when misspelt, each time naming the file and the field.
#[test]
fn the_far_field_expansion_is_read_and_checked() {
    use flapsim::induced::tree::FarField;
    let error_of = |doc: &toml_edit::DocumentMut| {
        Scene::parse(Path::new("t.toml"), &doc.to_string())
            .unwrap_err()
            .to_string()
    };
    let mut doc = common::cheap_vortex_butterfly();
    let scene = Scene::parse(Path::new("t.toml"), &doc.to_string()).unwrap();
    assert_eq!(scene.vortex_far_field, FarField::Singular);
    doc["aero"]["vortex"]["far_field"] = toml_edit::value("cored");
    let msg = error_of(&doc);
    assert!(
        msg.contains("t.toml")
            && msg.contains("aero.vortex.far_field")
            && msg.contains("far_field_theta"),
        "{msg}"
    );
    doc["aero"]["vortex"]["far_field_theta"] = toml_edit::value(0.35);
    let scene = Scene::parse(Path::new("t.toml"), &doc.to_string()).unwrap();
    assert_eq!(scene.vortex_far_field, FarField::Cored);
    doc["aero"]["vortex"]["core_model"] = toml_edit::value("rankine");
    let msg = error_of(&doc);
    assert!(
        msg.contains("t.toml")
            && msg.contains("aero.vortex.far_field")
            && msg.contains("lamb_oseen"),
        "{msg}"
    );
    doc["aero"]["vortex"]["core_model"] = toml_edit::value("lamb_oseen");
    doc["aero"]["vortex"]["far_field"] = toml_edit::value("gaussian");
    let msg = error_of(&doc);
    assert!(
        msg.contains("t.toml") && msg.contains("aero.vortex.far_field") && msg.contains("cored"),
        "{msg}"
    );
}

/// `trailing_edge_closure`: the lattice's last ring closes a quarter element behind the trailing
/// edge by default and a quarter of the air's travel per step with `quarter_step` (U6: 16 x 1,
/// U = 10 m/s, dt = 0.025 s: 0.0625 m against a quarter chord, 0.25 m); `quarter_step` without a
/// free stream and unknown values are refused at the field.
#[test]
fn the_trailing_edge_closure_is_read_and_checked() {
    let path = common::repo().join("scenes/peer_flap_u6.toml");
    let mut doc: toml_edit::DocumentMut = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    let closing_distance = |doc: &toml_edit::DocumentMut| {
        let scene = Scene::parse(Path::new("c.toml"), &doc.to_string()).unwrap();
        let model = flapsim::sim::Model::from_scene(&scene);
        let l = &model.lattices[0];
        // every column: the trailing edge's x minus the closing node's
        let d: Vec<f64> = (0..=l.ns)
            .map(|j| l.edges_x[j].1 - l.ring_nodes[l.node_index(l.nc, j)].x)
            .collect();
        assert!(d.iter().all(|x| (x - d[0]).abs() < 1e-12), "{d:?}");
        d[0]
    };
    assert!((closing_distance(&doc) - 0.0625).abs() < 1e-12);
    doc["aero"]["vortex"]
        .as_table_mut()
        .unwrap()
        .remove("trailing_edge_closure");
    assert!((closing_distance(&doc) - 0.25).abs() < 1e-12);
    doc["aero"]["vortex"]["trailing_edge_closure"] = toml_edit::value("quarter_element");
    assert!((closing_distance(&doc) - 0.25).abs() < 1e-12);
    // the relative closure is placed by the solver at every step (the lattice keeps its own),
    // and needs no free stream
    doc["aero"]["vortex"]["trailing_edge_closure"] = toml_edit::value("quarter_relative_step");
    assert!((closing_distance(&doc) - 0.25).abs() < 1e-12);
    doc["flow"]["speed_m_s"] = toml_edit::value(0.0);
    let scene = Scene::parse(Path::new("c.toml"), &doc.to_string()).unwrap();
    assert_eq!(
        scene.vortex_trailing_edge_closure,
        flapsim::aero::vortex::TrailingEdgeClosure::QuarterRelativeStep
    );
    for (value, speed, expect) in [
        ("quarter_step", 0.0, "flow.speed_m_s is 0"),
        (
            "half_step",
            10.0,
            "\"quarter_step\" or \"quarter_relative_step\"",
        ),
    ] {
        doc["aero"]["vortex"]["trailing_edge_closure"] = toml_edit::value(value);
        doc["flow"]["speed_m_s"] = toml_edit::value(speed);
        let msg = Scene::parse(Path::new("c.toml"), &doc.to_string())
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("c.toml")
                && msg.contains("aero.vortex.trailing_edge_closure")
                && msg.contains(expect),
            "{value}: {msg}"
        );
    }
}
