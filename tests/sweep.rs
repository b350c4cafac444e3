//! `vrsph sweep`: the sweep file's expansion and its errors, a small sweep run through the
//! library (rows, statuses, resume, plots) and the command's exit codes. Each check is a fact
//! of the format (docs/sweeps.md) or a count that the sweep must reproduce exactly.

use std::path::{Path, PathBuf};
use std::process::Command;
use vrsph::sweep::plot::{Against, PlotData, Point};
use vrsph::sweep::table::{Row, STATUS_OK, STATUS_REFUSED, STATUS_UNSTABLE};
use vrsph::sweep::{Sweep, SweepOptions, run_sweep};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A sweep file in `dir` whose case is the shipped Taylor-Green vortex.
fn sweep_file(dir: &Path, body: &str) -> PathBuf {
    let case = root().join("cases/taylor_green.toml");
    let text = format!("case = {:?}\n{body}", case.display().to_string());
    let p = dir.join("sweep.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn grids_expand_as_a_product_with_names_and_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let p = sweep_file(
        dir.path(),
        r#"
steps = 3
[grid]
"time.cfl" = [0.1, 0.2]
[[config]]
name = "a"
set = { "resolution.dx" = 0.04, "time.cfl" = 0.3 }
[config.grid]
"physics.density_diffusion.xi" = [0, 0.1, 0.2]
[[config]]
name = "b"
refinement = false
"#,
    );
    let s = Sweep::load(&p, false).unwrap();
    let names: Vec<&str> = s.configs.iter().map(|c| c.name.as_str()).collect();
    // 2 x 3 points for `a` (key order: physics... before time...), 2 for `b`.
    assert_eq!(
        names,
        [
            "a[xi=0,cfl=0.1]",
            "a[xi=0,cfl=0.2]",
            "a[xi=0.1,cfl=0.1]",
            "a[xi=0.1,cfl=0.2]",
            "a[xi=0.2,cfl=0.1]",
            "a[xi=0.2,cfl=0.2]",
            "b[cfl=0.1]",
            "b[cfl=0.2]"
        ]
    );
    // A grid value replaces the entry's own `set` of the same key.
    let a = &s.configs[1];
    assert_eq!(
        a.sets,
        [
            ("resolution.dx".to_string(), "0.04".to_string()),
            ("physics.density_diffusion.xi".to_string(), "0".to_string()),
            ("time.cfl".to_string(), "0.2".to_string())
        ]
    );
    assert_eq!(a.steps, Some(3));
    assert_eq!(s.configs[6].refinement, Some(false));
    // Different settings, different keys; the same configuration, the same key.
    assert_ne!(s.configs[0].settings(), s.configs[1].settings());
    assert_eq!(s.configs[0].settings(), Sweep::load(&p, false).unwrap().configs[0].settings());
}

#[test]
fn bad_sweep_files_are_refused_with_their_location() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str, &str)] = &[
        ("[[config]]\nname = \"a\"\nsteps = 3\nbogus = 1\n", "sweep.toml:5:", "unknown field `bogus`"),
        (
            "[[config]]\nname = \"a\"\nset = { \"no.such.key\" = 1 }\n",
            "sweep.toml:2:",
            "`no.such.key` is not a declared",
        ),
        ("[[config]]\nname = \"a\"\n[[config]]\nname = \"a\"\n", "sweep.toml:4:", "appears twice"),
        ("[[config]]\nname = \"a\"\nrefinement = true\n", "sweep.toml:2:", "refinement = true"),
        ("reference = \"zz\"\n[[config]]\nname = \"a\"\n", "sweep.toml", "reference `zz`"),
        ("reference = \"a\"\nreference_value = 1.0\n[[config]]\nname = \"a\"\n", "sweep.toml", "give one"),
        ("reference_value = 0.0\n[[config]]\nname = \"a\"\n", "sweep.toml", "nonzero"),
        ("[grid]\n\"time.cfl\" = []\n", "sweep.toml", "at least one value"),
        ("[grid]\n\"time.cfl\" = [[1]]\n", "sweep.toml", "expected numbers or names"),
        ("until = \"soon\"\n[[config]]\nname = \"a\"\n", "sweep.toml:2:", "invalid type"),
        ("", "sweep.toml", "at least one [[config]]"),
        (
            "[quick]\nskip = [\"a[dx=0.1]\"]\n[[config]]\nname = \"a\"\n",
            "sweep.toml",
            "`a[dx=0.1]` names no configuration",
        ),
    ];
    for (body, place, what) in cases {
        let p = sweep_file(dir.path(), body);
        let e = Sweep::load(&p, false).expect_err(body).to_string();
        assert!(e.contains(place) && e.contains(what), "{body:?}: {e}");
    }
    // --quick needs a [quick] table.
    let p = sweep_file(dir.path(), "[[config]]\nname = \"a\"\n");
    assert!(Sweep::load(&p, true).unwrap_err().to_string().contains("[quick]"));
}

#[test]
fn a_sweep_records_each_outcome_resumes_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let body = r#"
description = "test sweep"
steps = 8
error = "velocity_l2_rel"
[[config]]
name = "coarse"
set = { "resolution.dx" = 0.05 }
[[config]]
name = "fine"
set = { "resolution.dx" = 0.04 }
[[config]]
name = "cfl_out_of_range"
set = { "time.cfl" = 5.0 }
[[config]]
name = "too_tight"
set = { "resolution.dx" = 0.05, "time.density_bound" = 0.001 }
"#;
    let p = sweep_file(dir.path(), body);
    let s = Sweep::load(&p, false).unwrap();
    let opts = SweepOptions { out: out.clone(), threads: 1, max_particles: 1_000_000, ..SweepOptions::default() };
    let o = run_sweep(&s, &opts).unwrap();
    assert_eq!((o.ran, o.reused, o.interrupted), (4, 0, false));
    let status: Vec<&str> = o.rows.iter().map(|r| r.get("status").unwrap()).collect();
    assert_eq!(status, [STATUS_OK, STATUS_OK, STATUS_REFUSED, STATUS_UNSTABLE]);
    // Counts the runs must give exactly: a 20 x 20 and a 25 x 25 lattice, 8 steps each.
    assert_eq!(o.rows[0].number("particles_mean"), Some(400.0));
    assert_eq!(o.rows[1].number("particles_max"), Some(625.0));
    assert_eq!(o.rows[1].number("steps"), Some(8.0));
    assert!(o.rows[0].number("velocity_l2_rel").unwrap() > 0.0);
    assert!(o.rows[2].get("diagnostic").unwrap().contains("time.cfl"), "{:?}", o.rows[2]);
    let unstable = o.rows[3].get("diagnostic").unwrap();
    assert!(unstable.contains("step") && unstable.contains("particle"), "{unstable}");
    assert_eq!(o.rows[3].get("stable"), Some("false"));
    assert!(out.join("runs/coarse.json").exists());

    // The CSV reads back to the same rows; a second sweep reruns nothing.
    let back = vrsph::sweep::table::read(&o.csv).unwrap();
    assert_eq!(back.len(), 4);
    assert_eq!(back[1].get("set.resolution.dx"), Some("0.04"));
    let again = run_sweep(&s, &opts).unwrap();
    assert_eq!((again.ran, again.reused), (0, 4));
    assert_eq!(again.rows, o.rows);

    // Changing one configuration's settings reruns that one only.
    let p = sweep_file(dir.path(), &body.replace("\"resolution.dx\" = 0.04", "\"resolution.dx\" = 0.0625"));
    let s2 = Sweep::load(&p, false).unwrap();
    let third = run_sweep(&s2, &opts).unwrap();
    assert_eq!((third.ran, third.reused), (1, 3));
    assert_eq!(third.rows[1].get("status"), Some(STATUS_OK));
    assert_eq!(third.rows[1].number("particles_mean"), Some(256.0));
    assert_eq!(vrsph::sweep::table::read(&o.csv).unwrap().len(), 4);

    // The plots: an SVG with every stable point labelled, and a PNG that decodes.
    let svg = std::fs::read_to_string(out.join("sweep.svg")).unwrap();
    assert!(svg.contains("coarse") && svg.contains("fine") && svg.contains("too_tight (unstable)"), "{svg}");
    assert!(!svg.contains("cfl_out_of_range"));
    let png = image::open(out.join("sweep.png")).unwrap();
    assert_eq!((png.width(), png.height()), (960, 640));
}

#[test]
fn the_pareto_front_keeps_the_points_nothing_beats() {
    let pt = |name: &str, wall: f64, error: f64| Point { name: name.into(), wall, error };
    let d = PlotData {
        points: vec![pt("a", 1.0, 0.1), pt("b", 2.0, 0.2), pt("c", 3.0, 0.05), pt("d", 0.5, 0.3), pt("e", 4.0, 0.05)],
        ..PlotData::default()
    };
    let names: Vec<String> = d.pareto().into_iter().map(|p| p.name).collect();
    assert_eq!(names, ["d", "a", "c"]);
}

#[test]
fn errors_are_measured_against_the_reference_row() {
    let row = |name: &str, wall: &str, cd: &str| {
        let mut r = Row::default();
        for (k, v) in [("name", name), ("status", STATUS_OK), ("wall_secs", wall), ("body.c.cd_mean", cd)] {
            r.cells.insert(k.into(), v.into());
        }
        r
    };
    let rows = [row("fine", "100", "2.0"), row("refined", "10", "2.1"), row("coarse", "1", "2.5")];
    let d = PlotData::new(&rows, "body.c.cd_mean", Against::Row("fine"), "t");
    assert_eq!(d.reference, Some(("fine".into(), 100.0)));
    let e: Vec<(String, f64)> = d.points.iter().map(|p| (p.name.clone(), p.error)).collect();
    assert_eq!(e.len(), 2);
    assert!((e[0].1 - 0.05).abs() < 1e-12 && (e[1].1 - 0.25).abs() < 1e-12, "{e:?}");
    // Against a benchmark's value every row is a point, the fine one too.
    let d = PlotData::new(&rows, "body.c.cd_mean", Against::Value(2.2), "t");
    assert_eq!(d.reference, None);
    let e: Vec<f64> = d.points.iter().map(|p| p.error).collect();
    assert_eq!(e.len(), 3);
    for (got, want) in e.iter().zip([0.2 / 2.2, 0.1 / 2.2, 0.3 / 2.2]) {
        assert!((got - want).abs() < 1e-12, "{e:?}");
    }
}

#[test]
fn the_command_exits_2_on_a_bad_file_and_0_on_a_good_one() {
    let dir = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_vrsph");
    let p = sweep_file(dir.path(), "[[config]]\nname = \"a\"\nsteps = \"x\"\n");
    let o = Command::new(bin).args(["sweep", p.to_str().unwrap(), "--out"]).arg(dir.path().join("o")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("sweep.toml:4:"), "{err}");

    let p = sweep_file(
        dir.path(),
        "steps = 2\n[quick]\nsteps = 1\n[[config]]\nname = \"a\"\nset = { \"resolution.dx\" = 0.1 }\n",
    );
    let o = Command::new(bin)
        .args(["sweep", p.to_str().unwrap(), "--quick", "--threads", "1", "--out"])
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // --quick writes beside the full sweep, not over it.
    let rows = vrsph::sweep::table::read(&dir.path().join("o/quick/sweep.csv")).unwrap();
    assert_eq!(rows[0].number("steps"), Some(1.0));

    // Every configuration refused: exit 2.
    let p = sweep_file(dir.path(), "[[config]]\nname = \"a\"\nset = { \"time.cfl\" = 9 }\n");
    let o = Command::new(bin).args(["sweep", p.to_str().unwrap(), "--out"]).arg(dir.path().join("r")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn every_shipped_study_loads_and_each_configuration_validates() {
    let dir = root().join("studies");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        for quick in [false, true] {
            let s = Sweep::load(&p, quick).unwrap_or_else(|e| panic!("{e}"));
            assert!(!s.configs.is_empty(), "{}", p.display());
            for c in &s.configs {
                c.open(u64::MAX).unwrap_or_else(|e| panic!("{} {}: {e}", p.display(), c.name));
            }
        }
        n += 1;
    }
    assert!(n >= 3, "studies found: {n}");
}

#[test]
fn the_stability_map_places_each_row_by_its_grid_values() {
    use vrsph::sweep::plot::{MapCell, MapData};
    let row = |x: &str, y: &str, status: &str, extra: &[(&str, &str)]| {
        let mut r = Row::default();
        for (k, v) in [("set.a", x), ("set.b", y), ("status", status)].iter().chain(extra) {
            r.cells.insert(k.to_string(), v.to_string());
        }
        r
    };
    let rows = [
        row("1", "10", STATUS_OK, &[("err", "0.02")]),
        row("2", "10", STATUS_UNSTABLE, &[("sim_time", "0.25")]),
        row("1", "20", STATUS_REFUSED, &[]),
    ];
    let axes =
        [("a".to_string(), vec!["1".to_string(), "2".to_string()]), ("b".to_string(), vec!["10".into(), "20".into()])];
    let m = MapData::new(&rows, &axes, Some("err"), "t").unwrap();
    assert_eq!(m.cells[0], [MapCell::Stable(Some(0.02)), MapCell::Unstable(Some(0.25))]);
    assert_eq!(m.cells[1], [MapCell::Refused, MapCell::Missing]);
    let svg = m.svg().unwrap();
    assert!(svg.contains("2.00%") && svg.contains("blew up t=0.250") && svg.contains("refused"));
    // A map axis must be a grid key.
    let dir = tempfile::tempdir().unwrap();
    let p = sweep_file(dir.path(), "map = [\"time.cfl\"]\n[grid]\n\"physics.density_diffusion.xi\" = [0, 0.1]\n");
    assert!(Sweep::load(&p, false).unwrap_err().to_string().contains("not a key of [grid]"));
}
