//! The parameter table's `live` flags are honest: changing a live key and applying it to a
//! running simulation (`Scene::apply_live`, what the explorer does) gives exactly the solver
//! parameters of a simulation built afresh from the changed scene. A live key that the live path
//! forgot, or a key marked live that needs a rebuild, fails here.

use crate::common;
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
    // One table: every live key changed in a running simulation gives the parameters a rebuild
    // from the changed scene would give.
    let live: Vec<&ParamDecl> = PARAMS.iter().filter(|d| d.live).collect();
    assert!(live.len() >= 8, "{} live keys", live.len());
    for file in ["taylor_green.toml", "dam_break.toml", "poiseuille.toml", "taylor_green_refined.toml"] {
        let src = case(file, &[]);
        for d in &live {
            let mut changed = src.scene.clone();
            let v = another_value(d, (d.get)(&src.scene));
            (d.set)(&mut changed, &v);
            // A live refinement key set on a scene without a [refinement] table adds the table,
            // and that switches refinement on: a restart (the explorer offers refinement keys
            // only where the table is; `taylor_green_refined.toml` covers them live).
            if src.scene.refinement.is_none() && changed.refinement.is_some() {
                continue;
            }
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

#[test]
fn every_refinement_key_is_declared_and_every_choice_round_trips() {
    // The [refinement] table's fields (all optional ones set) against the declarations: a field
    // added to the scene format without a declaration fails here.
    let full =
        vrsph::scene::RefinementCfg { eps: Some(0.3), r_split: Some(2.0), band: Some(0.1), ..Default::default() };
    let fields: Vec<String> = serde_json::to_value(&full).unwrap().as_object().unwrap().keys().cloned().collect();
    let declared: Vec<&str> = PARAMS.iter().filter_map(|d| d.key.strip_prefix("refinement.")).collect();
    let mut a = fields.clone();
    a.sort();
    let mut b: Vec<String> = declared.iter().map(|s| s.to_string()).collect();
    b.sort();
    assert_eq!(a, b, "[refinement] fields against the declared refinement.* keys");
    // Every choice name the table lists is one the scene file accepts, and reads back the same.
    let src = case("taylor_green_refined.toml", &[]);
    for d in PARAMS {
        if let ParamKind::Choice(names) = d.kind {
            for n in names {
                let mut s = src.scene.clone();
                (d.set)(&mut s, &ParamValue::Choice(n.to_string()));
                assert_eq!((d.get)(&s), Some(ParamValue::Choice(n.to_string())), "{}", d.key);
            }
        }
    }
}

#[test]
fn refinement_keys_work_from_the_command_line() {
    // --set on a case without refinement turns it on; the paper's split through the table gives
    // the paper's seven daughters.
    let src = case("taylor_green.toml", &["refinement.pattern=hex_centre", "refinement.split_h=alpha"]);
    let rp = src.scene.refine_params().expect("refinement on");
    assert_eq!(rp.rule.lambda.iter().filter(|&&l| l > 0.0).count(), 7);
    let out = vrsph().arg("params").output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    for k in ["refinement.pattern", "refinement.r_merge", "refinement.band", "refinement.every"] {
        assert!(text.contains(k), "`vrsph params` lacks {k}");
    }
    let out =
        vrsph().args(["check", "cases/taylor_green_refined.toml", "--set", "refinement.r_merge=1.5"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("refinement.r_merge"));
}

#[test]
fn every_enable_value_is_accepted_by_its_own_declaration() {
    // The explorer's "enable" button sets `on`: a value its own range refused would be dropped
    // without a word.
    for d in PARAMS {
        if let Some(v) = d.on {
            assert!(matches!(d.kind, ParamKind::Real { .. }), "{}", d.key);
            d.check(&ParamValue::Real(v)).unwrap_or_else(|e| panic!("{}: {e}", d.key));
        }
    }
    assert!(PARAMS.iter().filter(|d| d.on.is_some()).count() >= 6);
}
