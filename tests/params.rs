//! The parameter table's `live` flags are honest: changing a live key and applying it to a
//! running simulation (`Scene::apply_live`, what the explorer does) gives exactly the solver
//! parameters of a simulation built afresh from the changed scene. A live key that the live path
//! forgot, or a key marked live that needs a rebuild, fails here.

mod common;
use common::*;
use vrsph::scene::params::{PARAMS, ParamDecl, ParamKind, ParamValue};

/// A value in the key's range that differs from `current`.
fn another_value(d: &ParamDecl, current: Option<ParamValue>) -> ParamValue {
    match d.kind {
        ParamKind::Real { min, max } => {
            let pick = [0.37, 0.61].map(|f| min + f * (max - min));
            let v = pick.into_iter().find(|&v| current != Some(ParamValue::Real(v))).unwrap();
            ParamValue::Real(v)
        }
        ParamKind::Choice(names) => {
            let v = names.iter().find(|&&n| current != Some(ParamValue::Choice(n.to_string()))).unwrap();
            ParamValue::Choice(v.to_string())
        }
    }
}

#[test]
fn every_live_key_reaches_the_running_simulation() {
    let live: Vec<&ParamDecl> = PARAMS.iter().filter(|d| d.live).collect();
    assert!(live.len() >= 8, "{} live keys", live.len());
    for file in ["taylor_green.toml", "dam_break.toml", "poiseuille.toml", "taylor_green_refined.toml"] {
        let src = case(file, &[]);
        for d in &live {
            let mut changed = src.scene.clone();
            let v = another_value(d, (d.get)(&src.scene));
            (d.set)(&mut changed, &v);
            let mut running = src.scene.sim_params();
            changed.apply_live(&mut running);
            assert_eq!(
                running,
                changed.sim_params(),
                "{file}: live `{}` = {v:?} not applied as a rebuild would",
                d.key
            );
        }
    }
}

#[test]
fn restart_keys_that_feed_the_solver_are_not_applied_live() {
    // The other direction, for the restart keys that change the solver parameters (the
    // equation of state, the kernel): the live path leaves them, so the explorer says "(reset)".
    let src = case("taylor_green.toml", &[]);
    for key in ["fluid.c0", "fluid.gamma", "resolution.kernel", "fluid.rho0"] {
        let d = PARAMS.iter().find(|d| d.key == key).unwrap();
        assert!(!d.live, "{key}");
        let mut changed = src.scene.clone();
        (d.set)(&mut changed, &another_value(d, (d.get)(&src.scene)));
        let mut running = src.scene.sim_params();
        changed.apply_live(&mut running);
        assert_ne!(running, changed.sim_params(), "{key} changes nothing a rebuild would");
    }
}
