//! The refinement study (issue: variable resolution): for each split configuration (pattern,
//! eps, daughters' h, merged h), the density error E of one split, then h/dx, neighbour counts
//! and the summation-density error after one split of a whole lattice and after a split-merge
//! cycle, then the accuracy and cost of two refined cases against their uniform references:
//!
//! - Taylor-Green, 25 x 25 base, a zone at 0.47 dx over the central quarter, Fickian shifting
//!   A = 10, 5%-jittered start, to t = 0.5 (uniform 25^2 and 50^2 as references);
//! - Poiseuille, cubic spline (whose uniform error, 0.2%, is small enough to show what the
//!   splitting adds), 40 across, a zone at 0.47 dx over the lowest fifth, to t = 0.225.
//!
//! `cargo bench --bench refinement_study`

use std::path::Path;
use std::time::Instant;
use vrsph::run::{RunOptions, run};
use vrsph::scene::{RefinementCfg, SceneSource, ZoneCfg};
use vrsph::sim::Simulation;
use vrsph::sim::particles::Kind;
use vrsph::sim::refinement::merge::MergeH;
use vrsph::sim::refinement::split::{Pattern, SplitH, SplitRule};

/// Mean h/dx (dx = sqrt(m/rho)), mean neighbour count, RMS of (summation density / rho - 1).
fn lattice_metrics(sim: &Simulation) -> (f64, f64, f64) {
    let p = &sim.parts;
    let k = sim.params.kernel;
    let (mut hdx, mut nn, mut e2, mut n) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        hdx += p.h[i] / (p.m[i] / p.rho[i]).sqrt();
        nn += sim.neighbours_in_support(i).count() as f64;
        let mut rho = p.m[i] * k.w0(p.h[i]);
        for j in sim.neighbours_in_support(i) {
            let r = sim.params.domain.delta(p.x[i], p.x[j]).length();
            rho += p.m[j] * k.w(r, p.h[j]);
        }
        e2 += (rho / p.rho[i] - 1.0).powi(2);
        n += 1.0;
    }
    (hdx / n, nn / n, (e2 / n).sqrt())
}

fn zone(min: [f64; 2], max: [f64; 2], dx: f64) -> ZoneCfg {
    ZoneCfg {
        shape: vrsph::sim::refinement::zones::ZoneShape::Box { min, max },
        dx,
        enabled: true,
        wall: None,
        body: None,
    }
}

/// Runs `src` to `t`; returns (velocity L2 error, particles at the end, wall seconds).
fn run_case(src: &SceneSource, t: f64) -> (f64, usize, f64) {
    let t0 = Instant::now();
    let out = run(src, &RunOptions { until: Some(t), threads: 2, ..Default::default() }).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    assert!(out.summary.stable, "{:?}", out.summary.error);
    (out.summary.errors.as_ref().map_or(f64::NAN, |e| e["velocity_l2_rel"]), out.summary.particles, wall)
}

fn text(root: &Path, file: &str) -> String {
    std::fs::read_to_string(root.join("cases").join(file)).unwrap()
}

/// `t` with `from` replaced by `to`, asserting that `from` occurs exactly `count` times (so a
/// case file that drifts stops the study instead of silently changing it).
fn replaced(t: String, from: &str, to: &str, count: usize) -> String {
    assert_eq!(t.matches(from).count(), count, "`{from}` in the case file");
    t.replace(from, to)
}

fn parse(t: &str, sets: &[&str]) -> SceneSource {
    let mut s = SceneSource::parse(t, "study.toml").unwrap();
    s.apply_sets(&sets.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap();
    s.validate().unwrap();
    s
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shift = "physics.shifting.a=10";
    let tg_text = replaced(
        text(root, "taylor_green.toml"),
        "initial = \"taylor_green\"",
        "initial = \"taylor_green\"\njitter = 0.05",
        1,
    );
    // Narrowed along the periodic x to 10 particles (the flow is 1D): domain, block and wall.
    let pois_text = replaced(text(root, "poiseuille.toml"), "max = [0.001, 0.001]", "max = [0.00025, 0.001]", 3);
    let cubic = "resolution.kernel=cubic_spline";

    // Uniform references.
    let u25 = run_case(&parse(&tg_text, &["resolution.dx=0.04", shift]), 0.5);
    let u50 = run_case(&parse(&tg_text, &["resolution.dx=0.02", shift]), 0.5);
    let pu = run_case(&parse(&pois_text, &[cubic]), 0.225);
    println!("Uniform references:");
    println!("- Taylor-Green 25^2: L2 {:.2}%, {} particles, {:.1} s", 100.0 * u25.0, u25.1, u25.2);
    println!("- Taylor-Green 50^2: L2 {:.2}%, {} particles, {:.1} s", 100.0 * u50.0, u50.1, u50.2);
    println!("- Poiseuille cubic 40 across: L2 {:.2}%, {} particles, {:.1} s\n", 100.0 * pu.0, pu.1, pu.2);

    println!(
        "| pattern, eps | daughters' h / merged h | lambda (vertex / centre) | E / int Wp^2 | after split: h/dx, neighbours, rho error | after split + merge: h/dx, neighbours, rho error | TG refined: L2, particles, s | Poiseuille refined (cubic): L2, particles, s |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let configs: Vec<(Pattern, f64, SplitH, MergeH, f64, f64)> = vec![
        (Pattern::HexCentre, 0.4, SplitH::Alpha, MergeH::Kernel, 0.4, 1.0),
        (Pattern::HexCentre, 0.4, SplitH::Spacing, MergeH::Spacing, 0.6, 1.2),
        (Pattern::SquareCentre, 0.4, SplitH::Alpha, MergeH::Kernel, 0.4, 1.0),
        (Pattern::Square, 0.4, SplitH::Alpha, MergeH::Kernel, 0.6, 1.2),
        (Pattern::Square, 0.272, SplitH::Spacing, MergeH::Spacing, 0.6, 1.2),
    ];
    let tg50 = parse(&tg_text, &["resolution.dx=0.02"]);
    let before = {
        let mut s = tg50.clone();
        s.scene.refinement = Some(RefinementCfg::default());
        lattice_metrics(&s.scene.build(2))
    };
    for (pattern, eps, split_h, merge_h, r_merge, r_merge_max) in configs {
        let cfg = RefinementCfg {
            pattern,
            eps: Some(eps),
            split_h,
            merge_h,
            r_merge,
            r_merge_max,
            ..RefinementCfg::default()
        };
        let kernel = vrsph::sim::kernel::Kernel::new(tg50.scene.resolution.kernel);
        let rule = SplitRule::solve_for(&kernel, pattern, eps, cfg.alpha, split_h);
        // A zone over the whole domain asking for 0.47 of the spacing: every particle splits once.
        let mut s = tg50.clone();
        s.scene.refinement = Some(cfg.clone());
        s.scene.zones = vec![zone([-1.0, -1.0], [2.0, 2.0], 0.02 * 0.47)];
        let mut sim = s.scene.build(2);
        let n0 = sim.parts.fluid_count();
        let c = sim.refine_now();
        let after_split = lattice_metrics(&sim);
        let splits_all = c.splits as usize == n0;
        if let Some(z) = sim.zones_mut() {
            z.clear();
        }
        for _ in 0..4 {
            sim.refine_now();
        }
        let after_merge = lattice_metrics(&sim);
        // Taylor-Green, 25 x 25 base, zone over the central quarter.
        let mut tg = parse(&tg_text, &["resolution.dx=0.04", shift]);
        tg.scene.refinement = Some(cfg.clone());
        tg.scene.zones = vec![zone([0.25, 0.25], [0.75, 0.75], 0.04 * 0.47)];
        let t = run_case(&tg, 0.5);
        // Poiseuille, cubic spline, zone over the lowest fifth of the channel.
        let mut po = parse(&pois_text, &[cubic]);
        po.scene.refinement = Some(cfg.clone());
        po.scene.zones = vec![zone([0.0, 0.0], [0.001, 0.0002], 2.5e-5 * 0.47)];
        let p = run_case(&po, 0.225);
        let lam = match pattern {
            Pattern::Square => format!("{:.4}", rule.lambda[0]),
            _ => format!("{:.4} / {:.4}", rule.lambda[0], rule.lambda[rule.lambda.len() - 1]),
        };
        println!(
            "| {pattern:?}, {eps} | {split_h:?} / {merge_h:?} | {lam} | {:.2e} | {:.2}, {:.0}, {:.2e}{} | {:.2}, {:.0}, {:.2e} | {:.2}%, {}, {:.1} | {:.2}%, {}, {:.1} |",
            rule.error_rel,
            after_split.0,
            after_split.1,
            after_split.2,
            if splits_all { "" } else { " (not all split)" },
            after_merge.0,
            after_merge.1,
            after_merge.2,
            100.0 * t.0,
            t.1,
            t.2,
            100.0 * p.0,
            p.1,
            p.2,
        );
    }
    println!("\nbefore any split: h/dx {:.2}, neighbours {:.0}, rho error {:.2e}", before.0, before.1, before.2);
}
