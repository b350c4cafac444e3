//! The command line: `vrsph run` writes a summary whose documented keys parse, metrics with a
//! header and rows, refuses bad input with exit code 2, and stops an unstable run with exit
//! code 3 and `stable: false`.

mod common;
use common::vrsph;

#[test]
fn run_writes_summary_and_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let (sum, met) = (dir.path().join("s.json"), dir.path().join("m.csv"));
    let out = vrsph()
        .args([
            "run",
            "cases/taylor_green.toml",
            "--until",
            "0.02",
            "--set",
            "resolution.dx=0.05",
            "--threads",
            "2",
            "--quiet",
        ])
        .arg("--summary")
        .arg(&sum)
        .arg("--metrics")
        .arg(&met)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    for k in [
        "case",
        "particles",
        "steps",
        "sim_time",
        "wall_secs",
        "particle_steps_per_sec",
        "interactions_per_sec",
        "threads",
        "mass_rel_drift",
        "momentum_abs_drift",
        "stable",
        "error",
    ] {
        assert!(s.get(k).is_some(), "summary lacks `{k}`: {s}");
    }
    assert_eq!(s["case"], "taylor_green");
    assert_eq!(s["particles"], 400);
    assert_eq!(s["threads"], 2);
    assert_eq!(s["stable"], true);
    assert!(s["error"].is_null());
    assert!(s["sim_time"].as_f64().unwrap() >= 0.02);
    for k in ["velocity_l2_rel", "velocity_linf_rel", "decay_rel"] {
        assert!(s["errors"][k].as_f64().unwrap().is_finite(), "errors.{k}");
    }
    let m = std::fs::read_to_string(&met).unwrap();
    let mut lines = m.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("time,step,dt,particles,kinetic_energy,mass,momentum_x,momentum_y,v_max"), "{header}");
    assert!(header.ends_with("decay_rel,amplitude,amplitude_exact"));
    let cols = header.split(',').count();
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() >= 3);
    assert!(rows.iter().all(|r| r.split(',').count() == cols));
}

#[test]
fn bad_input_is_refused_with_a_location() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "version = 1\nname = \"x\"\n[domain]\nmin = [0.0, 0.0]\nmax = [1.0]\n").unwrap();
    let out = vrsph().arg("run").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:5:7"), "{err}");
    let out = vrsph().args(["run", "cases/taylor_green.toml", "--set", "resolution.dx=-1"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("resolution.dx"));
    let out = vrsph().args(["run", "cases/no_such_case.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read the scene file"));
}

#[test]
fn an_unstable_run_stops_with_a_diagnostic() {
    // A density bound of 0.1% is already exceeded by the dam break's hydrostatic initial
    // state (0.2% at the bottom of the 0.4 m column), so the first step must stop the run.
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("s.json");
    let out = vrsph()
        .args([
            "run",
            "cases/dam_break.toml",
            "--set",
            "resolution.dx=0.02",
            "--set",
            "time.density_bound=0.001",
            "--quiet",
        ])
        .arg("--summary")
        .arg(&sum)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unstable at step 1") && err.contains("particle") && err.contains("density"), "{err}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    assert_eq!(s["stable"], false);
    assert!(s["error"].as_str().unwrap().contains("density"));
}
