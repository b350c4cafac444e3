//! The solver-only build (`--no-default-features`: no explorer, no rerun) compiles, runs a case
//! headless, and refuses what it was built without (`explore`, `--rerun`) with exit code 2 and a
//! message naming the missing feature.
//!
//! The test builds that binary itself, with the cargo that runs the tests, into
//! `<target>/solver-only` (a separate target directory: the outer `cargo test` holds the lock on
//! its own), so one `cargo test --all-features` checks every feature combination the project
//! ships. The first run compiles the small dependency tree of the solver (about a minute on two
//! cores); later runs rebuild only this crate, incrementally. The crate is built unoptimised
//! (the test needs it to build and refuse, not to be fast).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds `vrsph` without default features and returns the binary's path.
fn solver_only_binary() -> PathBuf {
    // <target>/debug/deps/solver_only-HASH -> <target>
    let exe = std::env::current_exe().unwrap();
    let target = exe.ancestors().nth(3).expect("test binary inside a target directory").join("solver-only");
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let cargo = option_env!("CARGO").unwrap_or("cargo");
    let out = Command::new(cargo)
        .args(["build", "--locked", "--no-default-features", "--bin", "vrsph", "--manifest-path"])
        .arg(&manifest)
        .arg("--target-dir")
        .arg(&target)
        .env_remove("RUSTC_WORKSPACE_WRAPPER")
        // Unoptimised: the binary runs three steps of 400 particles, and at the dev profile's
        // opt-level 2 this crate's build was the longest test of the suite (BENCHMARKS.md, "CI").
        .env("CARGO_PROFILE_DEV_OPT_LEVEL", "0")
        // Incremental, whatever the outer build says (`.ci/run` turns it off for the suite,
        // whose code it would slow): a rebuild after a change then reuses what did not change
        // (BENCHMARKS.md, "CI").
        .env("CARGO_INCREMENTAL", "1")
        .output()
        .expect("cargo runs");
    assert!(out.status.success(), "the solver-only build failed:\n{}", String::from_utf8_lossy(&out.stderr));
    target.join("debug").join(format!("vrsph{}", std::env::consts::EXE_SUFFIX))
}

#[test]
fn solver_only_build_runs_and_refuses_the_missing_features() {
    let bin = solver_only_binary();
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().unwrap();

    // A headless run works and writes its summary.
    let sum = dir.path().join("s.json");
    let out = Command::new(&bin)
        .current_dir(root)
        .args(["run", "cases/taylor_green.toml", "--steps", "3", "--set", "resolution.dx=0.05", "--quiet"])
        .arg("--summary")
        .arg(&sum)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    assert_eq!(s["stable"], true);
    assert_eq!(s["steps"], 3);

    // --rerun: refused before anything runs, and no file is written.
    let rrd = dir.path().join("x.rrd");
    let out = Command::new(&bin)
        .current_dir(root)
        .args(["run", "cases/taylor_green.toml", "--steps", "1", "--rerun"])
        .arg(&rrd)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("built without rerun support") && err.contains("--features rerun"), "{err}");
    assert!(!rrd.exists());

    // The explorer (also what `vrsph` with no arguments opens): refused with the feature's name.
    for args in [&["explore"][..], &[][..]] {
        let out = Command::new(&bin).current_dir(root).args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "vrsph {args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("without the explorer") && err.contains("`gui`"), "vrsph {args:?}: {err}");
    }
}
