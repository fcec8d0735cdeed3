//! Mirror symmetry of the two wings (issue 2): each wing's force and moment are the mirror
//! images of the other's, so there is no lateral force, roll or yaw, for every aerodynamic model.

mod common;

use flapsim::sim::{Model, run::run};

#[test]
fn the_wings_mirror_each_other_for_every_model() {
    for model_name in ["\"simple\"", "\"wang2004\"", "\"dickinson1999\""] {
        let text = common::edited(&[("aero.model", Some(model_name)), ("run.cycles", Some("1"))]);
        let scene = common::scene(&text);
        let model = Model::from_scene(&scene);
        let out = run(&model, &scene, &mut |_| {});
        assert!(out.error.is_none());
        let scale = out
            .rows
            .iter()
            .map(|r| r.aero.wing_force[0].length())
            .fold(0.0, f64::max);
        let mscale = out
            .rows
            .iter()
            .map(|r| r.aero.wing_moment[0].length())
            .fold(0.0, f64::max);
        assert!(
            scale > 1e-5,
            "{model_name}: forces are not negligible ({scale} N)"
        );
        for r in &out.rows {
            let (fl, fr) = (r.aero.wing_force[0], r.aero.wing_force[1]);
            let (ml, mr) = (r.aero.wing_moment[0], r.aero.wing_moment[1]);
            // polar vectors mirror as (x, -y, z), axial ones as (-x, y, -z)
            assert!(
                (fl.x - fr.x).abs() < 1e-12 * scale
                    && (fl.y + fr.y).abs() < 1e-12 * scale
                    && (fl.z - fr.z).abs() < 1e-12 * scale
            );
            assert!(
                (ml.x + mr.x).abs() < 1e-12 * mscale
                    && (ml.y - mr.y).abs() < 1e-12 * mscale
                    && (ml.z + mr.z).abs() < 1e-12 * mscale
            );
            assert!((fl.y + fr.y).abs() < 1e-12 * scale, "lateral force");
        }
    }
}
