//! The refinement study (issue: variable resolution): for each split pattern and each choice of
//! the daughters' h, the density error E of the split, h/dx, neighbour counts and the
//! summation-density error after one split of a whole lattice and after a split-merge cycle,
//! and the Taylor-Green error and cost of the refined case.
//!
//! `cargo bench --bench refinement_study`

use std::path::Path;
use std::time::Instant;
use vrsph::run::{RunOptions, run};
use vrsph::scene::{RefinementCfg, SceneSource, ZoneCfg, ZoneKind};
use vrsph::sim::Simulation;
use vrsph::sim::particles::Kind;
use vrsph::sim::refinement::split::{Pattern, SplitH, SplitRule};

/// Mean h/dx (dx = sqrt(m/rho)), mean neighbour count, RMS of (summation density / rho - 1).
fn lattice_metrics(sim: &Simulation) -> (f64, f64, f64) {
    let p = &sim.parts;
    let k = sim.params.kernel;
    let nb = sim.neighbours();
    let (mut hdx, mut nn, mut e2, mut n) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        hdx += p.h[i] / (p.m[i] / p.rho[i]).sqrt();
        nn += nb.of(i).len() as f64;
        let mut rho = p.m[i] * k.w0(p.h[i]);
        for &j in nb.of(i) {
            let j = j as usize;
            let r = sim.params.domain.delta(p.x[i], p.x[j]).length();
            rho += p.m[j] * k.w(r, p.h[j]);
        }
        e2 += (rho / p.rho[i] - 1.0).powi(2);
        n += 1.0;
    }
    (hdx / n, nn / n, (e2 / n).sqrt())
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tg = SceneSource::open(&root.join("cases/taylor_green.toml"), &["resolution.dx=0.02".into()]).unwrap();
    println!(
        "| pattern | h of daughters | lambda (vertex / centre) | E / int Wp^2 | after split: h/dx, neighbours, rho error | after split + merge: h/dx, neighbours, rho error | TG refined t=0.05: L2 error, particles, wall s |"
    );
    println!("|---|---|---|---|---|---|---|");
    let before = {
        let mut s = tg.clone();
        s.scene.refinement = Some(RefinementCfg::default());
        let sim = s.scene.build(2);
        lattice_metrics(&sim)
    };
    for pattern in [Pattern::HexCentre, Pattern::SquareCentre, Pattern::Square] {
        for split_h in [SplitH::Alpha, SplitH::Spacing] {
            let cfg = RefinementCfg { pattern, split_h, ..RefinementCfg::default() };
            let rule = SplitRule::solve_for(
                &vrsph::sim::kernel::Kernel::new(tg.scene.resolution.kernel),
                pattern,
                cfg.eps,
                cfg.alpha,
                split_h,
            );
            // A zone over the whole domain at a quarter of the spacing: every particle splits once.
            let mut s = tg.clone();
            s.scene.refinement = Some(cfg.clone());
            s.scene.zones = vec![ZoneCfg {
                shape: ZoneKind::Box,
                min: Some([-1.0, -1.0]),
                max: Some([2.0, 2.0]),
                center: None,
                radius: None,
                dx: 0.02 * rule.lambda_min().sqrt(),
                enabled: true,
                attach: None,
            }];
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
            // The refined Taylor-Green case with this pattern and h choice.
            let mut r = SceneSource::open(&root.join("cases/taylor_green_refined.toml"), &[]).unwrap();
            r.scene.refinement = Some(cfg.clone());
            let t0 = Instant::now();
            let out = run(&r, &RunOptions { until: Some(0.05), threads: 2, ..Default::default() }).unwrap();
            let wall = t0.elapsed().as_secs_f64();
            let err = out.summary.errors.as_ref().map_or(f64::NAN, |e| e["velocity_l2_rel"]);
            let lam = match pattern {
                Pattern::Square => format!("{:.4}", rule.lambda[0]),
                _ => format!("{:.4} / {:.4}", rule.lambda[0], rule.lambda[rule.lambda.len() - 1]),
            };
            println!(
                "| {pattern:?} | {split_h:?} | {lam} | {:.2e} | {:.2}, {:.0}, {:.2e}{} | {:.2}, {:.0}, {:.2e} | {:.2e}, {}, {:.1} |",
                rule.error_rel,
                after_split.0,
                after_split.1,
                after_split.2,
                if splits_all { "" } else { " (not all split)" },
                after_merge.0,
                after_merge.1,
                after_merge.2,
                err,
                out.summary.particles,
                wall
            );
        }
    }
    println!("\nbefore any split: h/dx {:.2}, neighbours {:.0}, rho error {:.2e}", before.0, before.1, before.2);
}
