//! The command line: `vrsph run` writes a summary whose documented keys parse, metrics with a
//! header and rows, refuses bad input with exit code 2, and stops an unstable run with exit
//! code 3 and `stable: false`.

use crate::common;
use common::vrsph;

/// `vrsph run ARGS --summary S --metrics M` in a temporary directory: the summary and the metrics
/// text (the run must succeed).
fn run_with_summary_and_metrics(args: &[&str]) -> (serde_json::Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let (sum, met) = (dir.path().join("s.json"), dir.path().join("m.csv"));
    let out = vrsph().arg("run").args(args).arg("--summary").arg(&sum).arg("--metrics").arg(&met).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    (s, std::fs::read_to_string(&met).unwrap())
}

#[test]
fn run_writes_summary_and_metrics() {
    let (s, m) = run_with_summary_and_metrics(&[
        "cases/taylor_green.toml",
        "--until",
        "0.02",
        "--set",
        "resolution.dx=0.05",
        "--threads",
        "2",
        "--quiet",
    ]);
    // Every key the reference documents is there, and nothing undocumented (the refinement
    // block and the ideal evaluations only in scenes that refine, the bodies and probes blocks have bodies or probes that follow
    // them, checked below; the frame counts only with --rerun or --vtk).
    let doc = documented_summary();
    let top: Vec<&str> = doc.iter().flat_map(|(names, _)| names.iter().map(String::as_str)).collect();
    let obj = s.as_object().unwrap();
    for k in &top {
        assert!(
            [
                "refinement",
                "bodies",
                "probes",
                "front",
                "multi_step",
                "rerun_frames",
                "vtk_frames",
                "evaluations_ideal",
                "per_level_ceiling"
            ]
            .contains(k)
                || obj.contains_key(*k),
            "summary lacks the documented `{k}`: {s}"
        );
    }
    for k in obj.keys() {
        assert!(top.contains(&k.as_str()), "summary key `{k}` is not documented in reference::SUMMARY_KEYS");
    }
    let row = |key: &str| doc.iter().find(|(n, _)| n[0] == key).map(|(_, names)| names.clone()).unwrap();
    let errors: Vec<String> = s["errors"].as_object().unwrap().keys().cloned().collect();
    for k in ["velocity_l2_rel", "velocity_linf_rel", "decay_rel", "decay_max_rel", "amplitude", "amplitude_exact"] {
        assert!(s["errors"][k].as_f64().unwrap().is_finite(), "errors.{k}");
        assert!(row("errors").iter().any(|d| d == k), "errors.{k} undocumented");
    }
    assert_eq!(errors.len(), 6, "{errors:?}");
    let mut stages: Vec<String> = s["stage_secs"].as_object().unwrap().keys().cloned().collect();
    let mut doc_stages = row("stage_secs");
    stages.sort();
    doc_stages.sort();
    assert_eq!(stages, doc_stages, "stage_secs against reference::SUMMARY_KEYS");
    assert_eq!(s["case"], "taylor_green");
    assert_eq!(s["particles"], 400);
    assert_eq!(s["threads"], 2);
    assert_eq!(s["stable"], true);
    assert!(s["error"].is_null());
    assert!(s["sim_time"].as_f64().unwrap() >= 0.02);
    for k in ["velocity_l2_rel", "velocity_linf_rel", "decay_rel"] {
        assert!(s["errors"][k].as_f64().unwrap().is_finite(), "errors.{k}");
    }
    let mut lines = m.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("time,step,dt,particles,kinetic_energy,mass,momentum_x,momentum_y,v_max"), "{header}");
    assert!(header.ends_with("decay_rel,decay_max_rel,amplitude,amplitude_exact"));
    let cols = header.split(',').count();
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() >= 3);
    assert!(rows.iter().all(|r| r.split(',').count() == cols));
}

/// The rows of the summary table ([`vrsph::reference::SUMMARY_KEYS`], docs/reference.md): the
/// key names of the first column (backticked) and the backticked names in the row's text
/// (sub-keys).
fn documented_summary() -> Vec<(Vec<String>, Vec<String>)> {
    let ticked = |t: &str| -> Vec<String> { t.split('`').skip(1).step_by(2).map(str::to_string).collect() };
    vrsph::reference::SUMMARY_KEYS.iter().map(|(keys, what)| (ticked(keys), ticked(what))).collect()
}

#[test]
fn refined_run_reports_the_documented_refinement_block() {
    let (s, _) = run_with_summary_and_metrics(&["cases/poiseuille_refined.toml", "--steps", "2", "--quiet"]);
    let rf = documented_block(&s, "refinement", &["splits", "merges", "particles_per_level"]);
    assert!(rf["splits"].as_u64().unwrap() > 0);
    // A refined run reports the cost model's ideal, which one global step does not beat.
    let (ideal, evals) = (s["evaluations_ideal"].as_u64().unwrap(), s["evaluations"].as_u64().unwrap());
    assert!(ideal > 0 && ideal <= evals && s["per_level_ceiling"].as_f64().unwrap() >= 1.0, "{s}");
    // `refinement.every = 0` (the parameter's documented "no passes") keeps the zones but splits
    // nothing: the refined case's uniform base, particle for particle.
    let (u, _) = run_with_summary_and_metrics(&[
        "cases/poiseuille_refined.toml",
        "--steps",
        "2",
        "--quiet",
        "--set",
        "refinement.every=0",
    ]);
    let ru = documented_block(&u, "refinement", &["splits", "merges"]);
    assert_eq!((ru["splits"].as_u64(), ru["merges"].as_u64()), (Some(0), Some(0)), "{ru:?}");
    let (b, _) = run_with_summary_and_metrics(&["cases/poiseuille.toml", "--steps", "2", "--quiet"]);
    assert_eq!(u["particles"], b["particles"], "no passes: the base case's particles");
}

#[test]
fn a_run_with_per_level_steps_reports_the_documented_multi_step_block() {
    // The refined Taylor-Green with per-level steps for 8 steps (`--steps` counts the finest
    // level's steps): the first step is a global one (one level until the first refinement
    // pass, after it, splits the zone), then four cycles of two substeps (one level below the
    // finest) reach 9. The `multi_step` block has docs/reference.md's keys and both bins filled; the
    // particle-steps count the substeps, and the rate evaluations are fewer than them (0.96
    // of them: this case's refinement pass runs every cycle, and the particles round its
    // changes are evaluated again).
    let (s, _) = run_with_summary_and_metrics(&[
        "cases/taylor_green_refined.toml",
        "--steps",
        "8",
        "--set",
        "time.multi_step=levels",
        "--quiet",
    ]);
    let ms = documented_block(&s, "multi_step", &["cycles", "bins"]);
    let bins: Vec<u64> = ms["bins"].as_array().expect("bins").iter().map(|b| b.as_u64().unwrap()).collect();
    assert!(bins.len() == 2 && bins.iter().all(|&n| n > 500), "bins {bins:?}");
    assert_eq!(ms["cycles"].as_u64(), Some(5));
    assert_eq!(s["steps"].as_u64(), Some(9));
    let particle_steps = s["particles_mean"].as_f64().unwrap() * 9.0;
    let evaluations = s["evaluations"].as_f64().unwrap();
    assert!(evaluations < particle_steps, "{evaluations} evaluations, {particle_steps} particle-steps");
}

/// Every key of `obj` is named by docs/reference.md's summary row for `block`, and `obj` has each of
/// `required` (`what`: how the failure names it).
fn assert_documented(obj: &serde_json::Map<String, serde_json::Value>, block: &str, what: &str, required: &[&str]) {
    let doc = documented_summary();
    let (_, names) = doc.iter().find(|(n, _)| n[0] == block).unwrap_or_else(|| panic!("{block} row"));
    for k in obj.keys() {
        assert!(names.contains(k), "{what}.{k} undocumented");
    }
    for k in required {
        assert!(obj.contains_key(*k), "{what} lacks {k}");
    }
}

/// The summary's object `block`, checked by [`assert_documented`].
fn documented_block<'a>(
    s: &'a serde_json::Value,
    block: &str,
    required: &[&str],
) -> &'a serde_json::Map<String, serde_json::Value> {
    let obj = s[block].as_object().unwrap_or_else(|| panic!("{block} block"));
    assert_documented(obj, block, block, required);
    obj
}

/// The summary's list `block` has one entry, checked by [`assert_documented`]; returns it.
fn documented_single_entry<'a>(s: &'a serde_json::Value, block: &str, required: &[&str]) -> &'a serde_json::Value {
    let list = s[block].as_array().unwrap_or_else(|| panic!("{block} list"));
    assert_eq!(list.len(), 1);
    assert_documented(list[0].as_object().unwrap(), block, &format!("{block}[]"), required);
    &list[0]
}

/// A scene with `[front]` reports the documented `front` block; its reference rows are compared
/// once the run covers them (none in two steps).
#[test]
fn a_front_reports_the_documented_front_block() {
    let (s, _) = run_with_summary_and_metrics(&["cases/dam_break.toml", "--steps", "2", "--quiet"]);
    let f = documented_block(&s, "front", &["position", "history", "reference_points", "reference_source"]);
    assert_eq!(f["history"].as_array().map(Vec::len), Some(2), "samples at the start and the end: {f:?}");
    assert_eq!(f["reference_points"], 0);
    assert!((f["position"].as_f64().unwrap() - 0.395).abs() < 0.01, "the column's front, 0.4 m less dx/2: {f:?}");
}

/// A probe that follows a body gives the summary's `probes` block, documented key by key,
/// without `--probes`; before the body's window it has no samples and no length.
#[test]
fn a_probe_that_follows_a_body_reports_the_documented_probes_block() {
    let (s, _) = run_with_summary_and_metrics(&["cases/cylinder_re20.toml", "--steps", "5", "--quiet"]);
    let keys = ["name", "body", "recirculation_length", "lw_over_d", "reversed_min", "samples", "average_from"];
    let p = documented_single_entry(&s, "probes", &keys);
    assert_eq!(p["name"], "wake_axis");
    assert_eq!(p["samples"], 0);
    assert!(p["recirculation_length"].is_null(), "{p}");
}

#[test]
fn a_body_case_reports_the_documented_bodies_block_and_metrics_columns() {
    let (s, m) = run_with_summary_and_metrics(&["cases/moving_square.toml", "--steps", "20", "--quiet"]);
    let keys = [
        "name",
        "cd_mean",
        "cd_rms",
        "cl_mean",
        "cl_amplitude",
        "strouhal",
        "cd_max_fit",
        "cl_max_fit",
        "cl_amplitude_fit",
        "average_from",
        "average_to",
    ];
    let b = documented_single_entry(&s, "bodies", &keys);
    assert_eq!(b["name"], "square");
    // 20 steps end long before the window (t >= 5 s): no means yet, and null says so.
    assert!(b["cd_mean"].is_null() && b["strouhal"].is_null() && b["cd_max_fit"].is_null(), "{b}");
    let header = m.lines().next().unwrap();
    assert!(
        header.ends_with(
            ",body.square.fx,body.square.fy,body.square.cd,body.square.cl,body.square.cd_p,body.square.cd_v"
        ),
        "{header}"
    );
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

#[test]
fn bad_until_and_threads_are_refused() {
    for until in ["nan", "inf", "-1", "0", "soon"] {
        let out = vrsph().args(["run", "cases/taylor_green.toml", "--until", until]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "--until {until}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--until") && err.contains("time"), "--until {until}: {err}");
    }
    for threads in ["100000", "257", "-2"] {
        let out = vrsph().args(["run", "cases/taylor_green.toml", "--threads", threads]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "--threads {threads}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--threads") && err.contains("256"), "--threads {threads}: {err}");
    }
}

#[test]
fn count_flags_name_themselves_and_their_range() {
    // 0 was taken as 1 without a word; negatives got clap's "use `-- -1`" tip, which fails.
    for (flag, value) in
        [("--vtk-every", "0"), ("--vtk-every", "-1"), ("--steps", "0"), ("--steps", "-5"), ("--rerun-every", "0")]
    {
        let out = vrsph().args(["run", "cases/taylor_green.toml", flag, value]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag) && err.contains("expected a whole number from 1"), "{flag} {value}: {err}");
        assert!(!err.contains("-- -"), "{flag} {value}: {err}");
    }
    for value in ["-1", "0", "many"] {
        let out = vrsph().args(["check", "cases/taylor_green.toml", "--max-particles", value]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "--max-particles {value}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--max-particles") && err.contains("from 1"), "--max-particles {value}: {err}");
    }
}

#[test]
fn an_output_over_the_scene_or_another_output_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("tg.toml");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/taylor_green.toml")).unwrap();
    std::fs::write(&case, &text).unwrap();
    let metrics = dir.path().join("m.csv");
    std::fs::write(&metrics, "old metrics\n").unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(&case, dir.path().join("link.toml")).unwrap();
    let p = |name: &str| dir.path().join(name).display().to_string();
    let same_dir = format!("{}/./tg.toml", dir.path().display());
    let mut tries: Vec<(Vec<String>, &str)> = vec![
        (vec!["--summary".into(), p("tg.toml")], "--summary"),
        (vec!["--metrics".into(), same_dir], "--metrics"),
        (vec!["--summary".into(), p("m.csv"), "--metrics".into(), p("m.csv")], "--summary and --metrics"),
        (vec!["--probes".into(), p("tg.toml")], "--probes"),
    ];
    if cfg!(unix) {
        tries.push((vec!["--summary".into(), p("link.toml")], "--summary"));
    }
    for (args, what) in &tries {
        let out = vrsph().arg("run").arg(&case).args(["--steps", "2", "--quiet"]).args(args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(what) && err.contains("nothing was written"), "{args:?}: {err}");
        assert_eq!(std::fs::read_to_string(&case).unwrap(), text, "{args:?}: the scene was touched");
        assert_eq!(std::fs::read_to_string(&metrics).unwrap(), "old metrics\n", "{args:?}: the metrics were touched");
    }
    // The library refuses the same (a caller that is not the command line).
    let src = vrsph::scene::SceneSource::open(&case, &[]).unwrap();
    let opts = vrsph::run::RunOptions { summary: Some(case.clone()), steps: Some(1), ..Default::default() };
    let e = vrsph::run::run(&src, &opts).err().unwrap().to_string();
    assert!(e.contains("is the scene file"), "{e}");
    assert_eq!(std::fs::read_to_string(&case).unwrap(), text);
    // ... and a run with nothing to run to.
    for until in [f64::NAN, f64::INFINITY, 0.0, -1.0] {
        let opts = vrsph::run::RunOptions { until: Some(until), ..Default::default() };
        let e = vrsph::run::run(&src, &opts).err().unwrap().to_string();
        assert!(e.contains("not a finite time above 0 s"), "{until}: {e}");
    }
}

/// Waits for a child up to `secs` seconds (a guard against a hang, not a timing check); kills it
/// and fails if it is still running.
fn wait_at_most(child: &mut std::process::Child, secs: u64) -> std::process::ExitStatus {
    for _ in 0..secs * 20 {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let _ = child.kill();
    panic!("still running after {secs} s");
}

#[test]
fn an_unwritable_summary_stops_the_run_before_it_starts() {
    // A run of a million steps (hours): it must stop at once with the path in the message.
    let mut child = vrsph()
        .args(["run", "cases/taylor_green.toml", "--steps", "1000000", "--quiet"])
        .args(["--summary", "/nonexistent-vrsph-dir/s.json"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait_at_most(&mut child, 60);
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(err.contains("cannot create /nonexistent-vrsph-dir/s.json"), "{err}");
}

#[cfg(unix)]
#[test]
fn sigterm_stops_the_run_with_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let (sum, met) = (dir.path().join("s.json"), dir.path().join("m.csv"));
    let mut child = vrsph()
        .args(["run", "cases/taylor_green.toml", "--until", "100", "--quiet", "--set", "resolution.dx=0.05"])
        .args(["--set", "output.metrics_every=0"])
        .arg("--summary")
        .arg(&sum)
        .arg("--metrics")
        .arg(&met)
        .spawn()
        .unwrap();
    // Stepping has begun once the metrics file has a row after t = 0.
    for _ in 0..1200 {
        if std::fs::read_to_string(&met).is_ok_and(|m| m.lines().count() >= 3) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let kill = std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let status = wait_at_most(&mut child, 60);
    assert_eq!(status.code(), Some(130));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    assert_eq!(s["interrupted"], true);
    assert!(s["steps"].as_u64().unwrap() >= 2);
}

#[test]
fn scenes_beyond_the_particle_budget_are_refused_before_allocating() {
    // dx = 1e-6 over the unit square: 1e12 particles (it used to abort on a 16 TB allocation).
    for cmd in ["run", "check"] {
        let out = vrsph().args([cmd, "cases/taylor_green.toml", "--set", "resolution.dx=1e-6"]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{cmd}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("resolution.dx") && err.contains("1.000e12 particles") && err.contains("--max-particles"),
            "{cmd}: {err}"
        );
    }
    // The limit is the user's to set: the default case has 10 000 particles.
    let out = vrsph().args(["check", "cases/taylor_green.toml", "--max-particles", "9000"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the limit is 9000 particles"));
    let out = vrsph().args(["check", "cases/taylor_green.toml", "--max-particles", "11000"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // A polyline wall 1e9 m long (a unit mistake) is counted too.
    let dir = tempfile::tempdir().unwrap();
    let case = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/dam_break.toml")).unwrap();
    let bad = dir.path().join("long_wall.toml");
    std::fs::write(&bad, format!("{case}\n[[wall]]\nshape = \"polyline\"\npoints = [[0.0, 0.0], [1.0e9, 0.0]]\n"))
        .unwrap();
    let out = vrsph().arg("check").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    // Named as the wall it is, not as the spacing (issue 39).
    assert!(err.contains("`wall[") && err.contains("(polyline) alone") && err.contains("--max-particles"), "{err}");
    let at = err.find("long_wall.toml:").map(|i| &err[i + "long_wall.toml:".len()..]);
    assert!(at.is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit())), "no line: {err}");
}

#[test]
fn a_scene_whose_fluid_is_all_inside_a_wall_is_refused() {
    // It used to run and report `"stable": true` with `sim_time` null.
    let dir = tempfile::tempdir().unwrap();
    let case = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/taylor_green.toml")).unwrap();
    let bad = dir.path().join("buried.toml");
    std::fs::write(&bad, format!("{case}\n[[wall]]\nshape = \"box\"\nmin = [-0.1, -0.1]\nmax = [1.1, 1.1]\n")).unwrap();
    for cmd in ["run", "check"] {
        let out = vrsph().arg(cmd).arg(&bad).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{cmd}");
        let err = String::from_utf8_lossy(&out.stderr);
        // Located at the first block of the case.
        let line = case.lines().position(|l| l.starts_with("[[block]]")).unwrap() + 1;
        assert!(
            err.contains("no fluid particle is left") && err.contains(&format!("buried.toml:{line}:1")),
            "{cmd}: {err}"
        );
    }
}

#[test]
fn h_over_dx_can_be_raised_on_a_walled_case() {
    // The walls' layers follow the kernel support unless a case sets them: L = ceil(2 h/dx) =
    // 3, 4, 5. The dam break's closed container (160 x 80 cells at dx = 0.01) then has
    // (160 + 2L)(80 + 2L) - 160 x 80 wall particles: 1476, 1984, 2500.
    for (hdx, walls) in [("1.3", 1476), ("2.0", 1984), ("2.5", 2500)] {
        let out = vrsph()
            .args(["check", "cases/dam_break.toml", "--set", &format!("resolution.h_over_dx={hdx}")])
            .output()
            .unwrap();
        assert!(out.status.success(), "h/dx {hdx}: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        eprintln!("h/dx {hdx}: {text}");
        let total: usize = text.split(['(', ' ']).find_map(|w| w.parse().ok()).unwrap();
        assert_eq!(total - 1600, walls, "h/dx {hdx}: {text}");
    }
}

#[test]
fn refinement_stops_at_the_particle_budget_and_says_so() {
    // The refined Taylor-Green (2500 base particles, its zone would add about 2500 more) with a
    // budget of 3000 particles: the count never passes it, the summary counts the splits not
    // made and the run warns.
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("s.json");
    let out = vrsph()
        .args(["run", "cases/taylor_green_refined.toml", "--steps", "3", "--quiet", "--max-particles", "3000"])
        .arg("--summary")
        .arg(&sum)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("splits were not made") && err.contains("3000"), "{err}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    let total = s["particles"].as_u64().unwrap() + s["wall_particles"].as_u64().unwrap();
    assert!(total <= 3000 && total > 2900, "{total} particles");
    assert!(s["refinement"]["splits_refused"].as_u64().unwrap() > 100, "{}", s["refinement"]);
    // Without the budget the same run refines fully and refuses nothing.
    let out = vrsph()
        .args(["run", "cases/taylor_green_refined.toml", "--steps", "3", "--quiet"])
        .arg("--summary")
        .arg(&sum)
        .output()
        .unwrap();
    assert!(out.status.success());
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    assert_eq!(s["refinement"]["splits_refused"], 0);
    assert!(s["particles"].as_u64().unwrap() > 4000);
}

#[test]
fn vtk_frames_and_their_collection_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = vrsph()
        .args(["run", "cases/taylor_green.toml", "--steps", "10", "--quiet", "--set", "resolution.dx=0.05"])
        .args(["--vtk-every", "5", "--vtk"])
        .arg(dir.path().join("vtk"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let pvd = std::fs::read_to_string(dir.path().join("vtk/run.pvd")).unwrap();
    let files: Vec<&str> = pvd.split("file=\"").skip(1).map(|s| &s[..s.find('"').unwrap()]).collect();
    assert_eq!(files, ["frame_00000000.vtu", "frame_00000005.vtu", "frame_00000010.vtu"], "{pvd}");
    let vtu = std::fs::read_to_string(dir.path().join("vtk").join(files[2])).unwrap();
    assert!(vtu.contains("NumberOfPoints=\"400\""));
    // Every array holds one value (three for vectors) per particle; the registered fields are all there.
    let arrays: Vec<(&str, usize, usize)> = vtu
        .split("<DataArray ")
        .skip(1)
        .map(|a| {
            let name = a.split("Name=\"").nth(1).map_or("points", |s| &s[..s.find('"').unwrap()]);
            let comps =
                a.split("NumberOfComponents=\"").nth(1).map_or(1, |s| s[..s.find('"').unwrap()].parse().unwrap());
            let body = &a[a.find('>').unwrap() + 1..a.find("</DataArray>").unwrap()];
            (name, comps, body.split_whitespace().count())
        })
        .collect();
    for (name, comps, count) in &arrays {
        assert_eq!(*count, 400 * comps, "{name}");
    }
    for f in vrsph::sim::fields::FIELDS {
        assert!(arrays.iter().any(|a| a.0 == f.name), "field {} missing", f.name);
    }
    for f in ["velocity", "points", "connectivity", "offsets", "types", "level", "mass"] {
        assert!(arrays.iter().any(|a| a.0 == f), "{f} missing");
    }
}

#[test]
fn every_lesson_is_a_scene_vrsph_runs() {
    // A lesson is a scene: `vrsph check` accepts it and `vrsph run` takes steps with it,
    // ignoring the [lesson] table (its summary is an ordinary, stable one).
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lessons");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let out = vrsph().arg("check").arg(&p).output().unwrap();
        assert!(out.status.success(), "{}: {}", p.display(), String::from_utf8_lossy(&out.stderr));
        let (s, _) = run_with_summary_and_metrics(&[p.to_str().unwrap(), "--steps", "5", "--quiet"]);
        assert_eq!(s["stable"], true, "{}: {s}", p.display());
        assert_eq!(s["steps"], 5, "{}", p.display());
        n += 1;
    }
    assert!(n >= 5);
}

#[test]
fn the_reference_page_is_what_the_code_says() {
    // docs/reference.md is generated (`vrsph doc > docs/reference.md`): the parameters, fields and
    // exit codes as the code declares them. A change to a declaration must regenerate it.
    let out = vrsph().arg("doc").output().unwrap();
    assert!(out.status.success());
    let made = String::from_utf8(out.stdout).unwrap();
    let file = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reference.md")).unwrap();
    assert!(made == file, "docs/reference.md is stale: run `vrsph doc > docs/reference.md`");
    // Every declared key and field is in it, and every exit code the command returns.
    for p in vrsph::scene::params::PARAMS {
        assert!(file.contains(&format!("| `{}` |", p.key)), "{}", p.key);
    }
    for f in vrsph::sim::fields::FIELDS {
        assert!(file.contains(&format!("| `{}` |", f.name)), "{}", f.name);
    }
    for code in [0, 1, 2, 3, 130] {
        assert!(file.contains(&format!("| {code} |")), "exit code {code}");
    }
}
