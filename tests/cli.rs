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
    // Every key the README documents is there, and nothing undocumented (the refinement block
    // only in scenes that refine: checked below).
    let doc = documented_summary();
    let top: Vec<&str> = doc.iter().flat_map(|(names, _)| names.iter().map(String::as_str)).collect();
    let obj = s.as_object().unwrap();
    for k in &top {
        assert!(*k == "refinement" || obj.contains_key(*k), "summary lacks the documented `{k}`: {s}");
    }
    for k in obj.keys() {
        assert!(top.contains(&k.as_str()), "summary key `{k}` is not documented in README.md");
    }
    let row = |key: &str| doc.iter().find(|(n, _)| n[0] == key).map(|(_, names)| names.clone()).unwrap();
    let errors: Vec<String> = s["errors"].as_object().unwrap().keys().cloned().collect();
    for k in ["velocity_l2_rel", "velocity_linf_rel", "decay_rel", "amplitude", "amplitude_exact"] {
        assert!(s["errors"][k].as_f64().unwrap().is_finite(), "errors.{k}");
        assert!(row("errors").iter().any(|d| d == k), "errors.{k} undocumented");
    }
    assert_eq!(errors.len(), 5, "{errors:?}");
    let mut stages: Vec<String> = s["stage_secs"].as_object().unwrap().keys().cloned().collect();
    let mut doc_stages = row("stage_secs");
    stages.sort();
    doc_stages.sort();
    assert_eq!(stages, doc_stages, "stage_secs against README");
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

/// The rows of README.md's summary table: the key names of the first column (backticked) and
/// the backticked names in the row's text (sub-keys).
fn documented_summary() -> Vec<(Vec<String>, Vec<String>)> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = readme.find("### The summary").expect("README has the summary section");
    let section = &readme[start..];
    let section = &section[..section[3..].find("\n###").map_or(section.len(), |e| e + 3)];
    let ticked = |t: &str| -> Vec<String> { t.split('`').skip(1).step_by(2).map(str::to_string).collect() };
    section
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let mut cells = l.splitn(3, " | ");
            let first = cells.next().unwrap().trim_start_matches("| ");
            (ticked(first), ticked(cells.next().unwrap_or("")))
        })
        .collect()
}

#[test]
fn refined_run_reports_the_documented_refinement_block() {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("s.json");
    let out = vrsph()
        .args(["run", "cases/poiseuille_refined.toml", "--steps", "2", "--quiet", "--summary"])
        .arg(&sum)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    let doc = documented_summary();
    let (_, names) = doc.iter().find(|(n, _)| n[0] == "refinement").expect("refinement row");
    let rf = s["refinement"].as_object().expect("refinement block");
    for k in rf.keys() {
        assert!(names.contains(k), "refinement.{k} undocumented");
    }
    for k in ["splits", "merges", "particles_per_level"] {
        assert!(rf.contains_key(k), "refinement lacks {k}");
    }
    assert!(rf["splits"].as_u64().unwrap() > 0);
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
