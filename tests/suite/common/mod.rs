//! Helpers shared by the integration tests.
#![allow(dead_code)]

use glam::DVec2;
use vrsph::scene::Scene;
use vrsph::scene::SceneSource;
use vrsph::sim::domain::Domain;
use vrsph::sim::kernel::SUPPORT;
use vrsph::sim::neighbors::{CellGrid, LevelGrids, NeighborList};
use vrsph::sim::particles::{Kind, NewParticle, Particles};

/// `text` with every `from` replaced by `to`; fails the test when `text` holds no `from`, so
/// that an edit of a case or scene text cannot silently stop applying.
pub fn replaced(text: &str, from: &str, to: &str) -> String {
    text.edit_n(from, to, usize::MAX)
}

/// Checked edits of a case or scene text: like `str::replace` and `str::replacen`, but the
/// test fails when the text holds no `from`, so that an edit cannot silently stop applying.
pub trait Edit {
    /// Every `from` replaced by `to` ([`replaced`]).
    fn edit(&self, from: &str, to: &str) -> String;
    /// The first `n` of `from` replaced by `to`.
    fn edit_n(&self, from: &str, to: &str, n: usize) -> String;
}

impl Edit for str {
    fn edit(&self, from: &str, to: &str) -> String {
        replaced(self, from, to)
    }
    fn edit_n(&self, from: &str, to: &str, n: usize) -> String {
        assert!(self.contains(from), "the edit `{from}` -> `{to}` does not apply: no `{from}` in the text");
        self.replacen(from, to, n)
    }
}

/// A small deterministic generator (xorshift64*), so tests need no extra crate.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// A periodic unit box.
pub fn periodic_box(l: f64) -> Domain {
    Domain { min: DVec2::ZERO, max: DVec2::splat(l), periodic: [true, true] }
}

/// Random fluid particles in `[0, l]^2` with masses and smoothing lengths spread over
/// `h0 * [1, h_ratio]`.
pub fn random_particles(n: usize, l: f64, h0: f64, h_ratio: f64, rng: &mut Rng) -> Particles {
    let mut p = Particles::new();
    for _ in 0..n {
        let h = h0 * rng.range(1.0, h_ratio);
        let rho = 1000.0 * rng.range(0.98, 1.02);
        p.push(NewParticle {
            x: DVec2::new(rng.range(0.0, l), rng.range(0.0, l)),
            v: DVec2::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)),
            rho,
            m: rho * (h / 1.3) * (h / 1.3),
            h,
            kind: Kind::Fluid,
            level: 0,
            group: 0,
            open: 0,
        });
    }
    p
}

/// Parses and validates a scene from text.
pub fn scene(text: &str) -> SceneSource {
    let s = SceneSource::parse(text, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    s.validate().unwrap_or_else(|e| panic!("{e}"));
    s
}

/// Reads a case file from cases/ with overrides.
pub fn case(name: &str, sets: &[&str]) -> SceneSource {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    SceneSource::open(&path, &sets).unwrap_or_else(|e| panic!("{e}"))
}

/// The `vrsph` binary, run from the package root.
pub fn vrsph() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_vrsph"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Cell-list neighbour lists of `p` (no Verlet skin), with the cell size of the largest support.
pub fn neighbour_lists(p: &Particles, d: &Domain) -> NeighborList {
    let mut g = CellGrid::default();
    g.build(p, d, SUPPORT * p.h_max());
    let mut nl = NeighborList::default();
    nl.build(&g, p, d);
    nl
}

/// Neighbour lists of `p` from the per-class grids the solver uses (no Verlet skin).
pub fn level_neighbour_lists(p: &Particles, d: &Domain) -> NeighborList {
    let mut g = LevelGrids::default();
    g.build(p, d, 0.0);
    let mut nl = NeighborList::default();
    nl.build_levels(&g, p, d, 0.0);
    nl
}

/// Edits a parsed scene and validates it again. Edit through the parsed fields, never the text,
/// and assert the value being replaced: a case file that drifts then fails here instead of
/// silently testing something else.
pub fn edited(mut src: SceneSource, edit: impl FnOnce(&mut Scene)) -> SceneSource {
    edit(&mut src.scene);
    src.validate().unwrap_or_else(|e| panic!("{e}"));
    src
}

/// A Poiseuille case (`poiseuille.toml`, `poiseuille_refined.toml`) narrowed along the periodic
/// x from 1 mm (40 base particles) to 0.25 mm (10): the flow is 1D, so the profile is the same.
pub fn narrow_poiseuille(src: SceneSource) -> SceneSource {
    const WIDE: f64 = 0.001;
    const NARROW: f64 = 0.00025;
    edited(src, |s| {
        assert_eq!(s.domain.max[0], WIDE, "domain width");
        s.domain.max[0] = NARROW;
        for b in &mut s.blocks {
            assert_eq!(b.max[0], WIDE, "block width");
            b.max[0] = NARROW;
        }
        for w in &mut s.walls {
            let vrsph::scene::Shape::Container { max, .. } = &mut w.geom else { panic!("a container wall") };
            assert_eq!(max[0], WIDE, "wall width");
            max[0] = NARROW;
        }
    })
}

/// Taylor-Green started from its lattice jittered by `jitter` of dx (a perfect lattice is an
/// unstable equilibrium: at 50 x 50 without shifting its error jumps from 0.6% to 7% between
/// t = 0.05 and 0.1, which would make any perturbed start, a split one included, look better
/// than it is).
pub fn jittered(src: SceneSource, jitter: f64) -> SceneSource {
    edited(src, |s| {
        assert_eq!(s.blocks.len(), 1);
        assert_eq!(s.blocks[0].jitter, 0.0, "the case already jitters");
        s.blocks[0].jitter = jitter;
    })
}

/// A case file as it is, with `extra` TOML appended (a `[[wall]]`, for example).
pub fn case_with(name: &str, extra: &str) -> SceneSource {
    let base = case(name, &[]);
    let src = SceneSource::parse(&format!("{}\n{extra}", base.text), name).unwrap_or_else(|e| panic!("{e}"));
    src.validate().unwrap_or_else(|e| panic!("{e}"));
    src
}

/// A box wall from `min` to `max` moving along x at 1 m/s.
pub fn moving_box(min: [f64; 2], max: [f64; 2]) -> String {
    format!("[[wall]]\nshape = \"box\"\nmin = {min:?}\nmax = {max:?}\nvelocity = [1.0, 0.0]\nmoves = true\n")
}

/// `taylor_green_refined.toml` (or a variant of it) at half its resolution: base 25 x 25 and the
/// zone at dx/2 = 0.02.
pub fn half_resolution_refined(src: SceneSource) -> SceneSource {
    scaled_refined(src, 2.0)
}

/// The refined Taylor-Green at twice its resolution: base 100 x 100, zone at 200 x 200 (the
/// default uniform case's base spacing).
pub fn double_resolution_refined(src: SceneSource) -> SceneSource {
    scaled_refined(src, 0.5)
}

/// The refined Taylor-Green with both spacings times `k`.
fn scaled_refined(src: SceneSource, k: f64) -> SceneSource {
    edited(src, |s| {
        assert_eq!((s.resolution.dx, s.zones.len(), s.zones[0].dx), (0.02, 1, 0.01));
        s.resolution.dx = 0.02 * k;
        s.zones[0].dx = 0.01 * k;
    })
}

/// A metrics (or probe) CSV file read back: its header's column names and its rows, each value
/// parsed as a number (`NaN` where a cell is not one).
pub struct Csv {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Csv {
    /// Reads `path`; panics with the path when it cannot be read or has no header.
    pub fn read(path: &std::path::Path) -> Csv {
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = text.lines();
        let header = lines.next().unwrap_or_else(|| panic!("{}: no header", path.display()));
        let header = header.split(',').map(String::from).collect();
        let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap_or(f64::NAN)).collect()).collect();
        Csv { header, rows }
    }

    /// The index of column `name`; panics when there is none.
    pub fn col(&self, name: &str) -> usize {
        self.header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"))
    }
}

/// Holds a run's fluid mass to round-off where `src` has zones, the one place it can move
/// (splits and merges); a uniform case's masses are constants, so there the check could not fail.
pub fn mass_kept(src: &SceneSource, summary: &vrsph::run::Summary) {
    if !src.scene.zones.is_empty() {
        assert!(summary.mass_rel_drift.abs() < 1e-12, "mass drift {}", summary.mass_rel_drift);
    }
}

/// The largest pressure L2 and speed (m/s) of the metrics rows at t >= 0.1 s of `src` run to
/// 0.5 s.
pub fn still_tank(src: &SceneSource) -> (f64, f64) {
    still_tank_run(src).1
}

/// The shipped uniform tank (cases/hydrostatic_tank.toml) run once for the tests that read it
/// (the first to ask runs it, the others wait): its summary's errors at t = 0.5 s and
/// [`still_tank`]'s largest pressure L2 and speed.
pub fn uniform_tank() -> &'static (std::collections::BTreeMap<String, f64>, (f64, f64)) {
    static RUN: std::sync::OnceLock<(std::collections::BTreeMap<String, f64>, (f64, f64))> = std::sync::OnceLock::new();
    RUN.get_or_init(|| still_tank_run(&case("hydrostatic_tank.toml", &[])))
}

/// [`still_tank`] with the summary's errors at the end.
fn still_tank_run(src: &SceneSource) -> (std::collections::BTreeMap<String, f64>, (f64, f64)) {
    let dir = tempfile::tempdir().unwrap();
    let metrics = dir.path().join("m.csv");
    let opts =
        vrsph::run::RunOptions { until: Some(0.5), threads: 2, metrics: Some(metrics.clone()), ..Default::default() };
    let out = vrsph::run::run(src, &opts).expect("run");
    assert!(out.summary.stable, "{:?}", out.summary.error);
    mass_kept(src, &out.summary);
    let csv = Csv::read(&metrics);
    let (ct, cp, cv) = (csv.col("time"), csv.col("pressure_l2_rel"), csv.col("velocity_max"));
    let rows: Vec<&Vec<f64>> = csv.rows.iter().filter(|r| r[ct] >= 0.1).collect();
    assert!(rows.len() > 30, "{} rows", rows.len());
    let worst = rows.iter().fold((0.0f64, 0.0f64), |(p, v), r| (p.max(r[cp]), v.max(r[cv])));
    (out.summary.errors.expect("errors"), worst)
}
