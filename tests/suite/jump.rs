//! The pair terms at a resolution jump (`refinement.jump`, src/sim/jump.rs): the corrected
//! forms are exact for linear fields across a jump, leave every particle away from it
//! untouched, and keep a tank at rest still across a zone written with the default split.

use crate::common;
use common::*;
use glam::DVec2;
use vrsph::run::{RunOptions, run};
use vrsph::sim::jump::JumpTreatment;
use vrsph::sim::kernel::{Kernel, KernelKind};
use vrsph::sim::particles::{Kind, NewParticle, Particles};
use vrsph::sim::rates::{RateParams, evaluate};

/// A periodic unit box, the left half on a lattice of spacing `dx`, the right half at `dx/2`
/// (h = 1.3 of each spacing, masses from the spacing), every point moved by up to `jitter`
/// of its spacing.
fn two_lattices(n: usize, jitter: f64, rng: &mut Rng) -> Particles {
    let mut p = Particles::new();
    let dx = 1.0 / n as f64;
    for (x0, cols, rows, s) in [(0.0, n / 2, n, dx), (0.5, n, 2 * n, dx / 2.0)] {
        for j in 0..rows {
            for i in 0..cols {
                let jit = DVec2::new(rng.range(-jitter, jitter), rng.range(-jitter, jitter)) * s;
                p.push(NewParticle {
                    x: DVec2::new(x0 + (i as f64 + 0.5) * s, (j as f64 + 0.5) * s) + jit,
                    v: DVec2::ZERO,
                    rho: 1000.0,
                    m: 1000.0 * s * s,
                    h: 1.3 * s,
                    kind: Kind::Fluid,
                    level: 0,
                    group: 0,
                    open: 0,
                });
            }
        }
    }
    p
}

fn rates(p: &mut Particles, jump: JumpTreatment) -> (Vec<DVec2>, Vec<f64>) {
    let d = periodic_box(1.0);
    let mut nl = neighbour_lists(p, &d);
    // The gather for both treatments (the corrected terms live there alone), so that the
    // particles away from the jump compare bit for bit; the pass that evaluates each pair once
    // agrees with the gather to round-off (tests/suite/pair_once.rs).
    nl.set_pair_once(false);
    let rp = RateParams {
        kernel: Kernel::new(KernelKind::CubicSpline),
        nu: None,
        xi: None,
        c0: 10.0,
        g: DVec2::ZERO,
        shift: None,
        jump,
    };
    evaluate(p, &nl, &d, &rp);
    (p.a.clone(), p.drho.clone())
}

#[test]
fn corrected_terms_are_exact_for_linear_fields_across_a_jump() {
    // Consistency: a linear pressure p = 2000 + 500 x + 300 y and velocity v = (0.5 x + 0.1 y,
    // 0.2 x + 0.2 y) over two lattices (spacing 1/32 left, 1/64 right), jittered by 20% of
    // the local spacing. The gradient and divergence are exact for such fields only with the
    // correction: a = -(500, 300)/rho and drho/dt = -rho 0.7. Checked on every particle within
    // 0.025 of the jump at x = 0.5 and 0.15 of the periodic seams at y = 0, 1 (where the
    // fields jump), all of which have a neighbour across the jump: the
    // corrected terms to 1e-9 relative, while the symmetric terms are off by more than 5%
    // (measured: by about 140 times the gradient, on this jittered arrangement under the
    // 2000 Pa mean pressure), so the check fails if the correction stops acting.
    // Particles more than 2 coarse supports (0.17) from any jump have no neighbour of another
    // h and must get the symmetric terms bit for bit.
    let mut rng = Rng(11);
    let mut p = two_lattices(32, 0.2, &mut rng);
    for i in 0..p.len() {
        let x = p.x[i];
        p.p[i] = 2000.0 + 500.0 * x.x + 300.0 * x.y;
        p.v_eval[i] = DVec2::new(0.5 * x.x + 0.1 * x.y, 0.2 * x.x + 0.2 * x.y);
        p.v[i] = p.v_eval[i];
        p.rho_eval[i] = p.rho[i];
    }
    let (a_c, d_c) = rates(&mut p, JumpTreatment::Corrected);
    let (a_s, d_s) = rates(&mut p, JumpTreatment::Symmetric);
    let (mut worst_c, mut worst_s, mut band, mut away) = (0.0f64, 0.0f64, 0, 0);
    for i in 0..p.len() {
        let x = p.x[i].x;
        let exact_a = -DVec2::new(500.0, 300.0) / p.rho[i];
        let exact_d = -p.rho[i] * 0.7;
        if (x - 0.5).abs() < 0.025 && (p.x[i].y - 0.5).abs() < 0.35 {
            band += 1;
            let e_c = (a_c[i] - exact_a).length() / exact_a.length() + ((d_c[i] - exact_d) / exact_d).abs();
            let e_s = (a_s[i] - exact_a).length() / exact_a.length();
            worst_c = worst_c.max(e_c);
            worst_s = worst_s.max(e_s);
        }
        let to_jump = (x - 0.5).abs().min(x.min(1.0 - x));
        if to_jump > 0.17 {
            away += 1;
            assert!(a_c[i] == a_s[i] && d_c[i] == d_s[i], "particle {i} at x = {x} away from the jump changed");
        }
    }
    eprintln!("{band} particles near the jump: corrected error {worst_c:.2e}, symmetric {worst_s:.3}; {away} away");
    assert!(band > 80 && away > 100, "{band} near, {away} away");
    assert!(worst_c < 1e-9, "corrected terms off by {worst_c} for a linear field");
    assert!(worst_s > 0.05, "the symmetric terms should not be exact here: {worst_s}");
}

#[test]
fn a_corrected_jump_keeps_the_tank_at_rest_with_the_default_split() {
    // cases/hydrostatic_tank_refined.toml with vrsph's default split written out (four
    // daughters on a square, h from the spacing, turned to the velocity; merges keeping h/dx)
    // and the corrected jump, against the same tank without the zone, both to 0.5 s, metrics
    // rows over [0.1, 0.5] s (figures: docs/results/2026-12-22-corrected-jump.md). Bounds: the
    // largest pressure L2 and the largest speed each within 1.5x the uniform tank's. The
    // issue's absolute 1% of sqrt(gH) is not the bound: the uniform tank's own start-up
    // oscillation is above it. With the symmetric terms both bounds fail by far.
    let default_split = [
        "refinement.pattern=square",
        "refinement.split_h=spacing",
        "refinement.merge_h=spacing",
        "refinement.orient=velocity",
        "refinement.jump=corrected",
    ];
    let (p_c, v_c) = still_tank(&case("hydrostatic_tank_refined.toml", &default_split));
    let (p_u, v_u) = uniform_tank().1;
    eprintln!(
        "still tank over [0.1, 0.5] s: corrected jump p {p_c:.4}, speed {v_c:.4}; no zone p {p_u:.4}, speed {v_u:.4}"
    );
    assert!(p_c < 1.5 * p_u, "pressure L2 {p_c} against the uniform tank's {p_u}");
    assert!(v_c < 1.5 * v_u, "largest speed {v_c} against the uniform tank's {v_u}");
}

#[test]
fn momentum_is_exact_with_the_symmetric_terms_and_drifts_boundedly_with_the_corrected() {
    // What each treatment conserves, on the refined Taylor-Green case (a periodic box, no wall,
    // no body force: the fluid's momentum must stay at zero) to t = 0.1: mass exactly with both;
    // momentum to round-off with the symmetric terms, whose band pairs are antisymmetric; with
    // the corrected terms it drifts (their band pairs are not). Bound on the drift: 1e-4 of the
    // scale M U (1000 kg/m x 1 m/s), the drift measured to t = 0.5 being 1.3e-4 of it
    // (docs/results/2026-12-22-corrected-jump.md); a drift below 1e-9 would mean the correction
    // did not act.
    let mut drift = Vec::new();
    for jump in ["symmetric", "corrected"] {
        let set = format!("refinement.jump={jump}");
        let src = case("taylor_green_refined.toml", &[set.as_str()]);
        let opts = RunOptions { until: Some(0.1), threads: 2, ..Default::default() };
        let out = run(&src, &opts).expect("run");
        assert!(out.summary.stable, "{:?}", out.summary.error);
        assert!(out.summary.mass_rel_drift.abs() < 1e-12, "{jump}: mass {}", out.summary.mass_rel_drift);
        drift.push(out.summary.momentum_abs_drift);
    }
    eprintln!("momentum drift to t = 0.1: symmetric {:.2e}, corrected {:.2e} kg m/s per m", drift[0], drift[1]);
    assert!(drift[0] < 1e-10, "symmetric terms: momentum drift {}", drift[0]);
    assert!(drift[1] > 1e-9 && drift[1] < 0.1, "corrected terms: momentum drift {}", drift[1]);
}
