//! Splitting and coalescing: the published split weights, conservation, the merge rules, and
//! repeated refine/coarsen cycles (method sections 3 to 5).

use crate::common;
use common::*;
use glam::DVec2;
use vrsph::sim::kernel::{Kernel, KernelKind};
use vrsph::sim::refinement::merge::{MergeDensity, MergeH, MergeInput, merge};
use vrsph::sim::refinement::split::{Orient, Pattern, SplitH, SplitRule, daughters};
use vrsph::sim::refinement::zones::{Zone, ZoneShape};

#[test]
fn published_weights_cubic_hex_centre() {
    // Literature: the split masses of Vacondio et al. 2013 (cubic spline, hexagon + centre,
    // eps 0.4, alpha 0.9): vertices 0.1368823, centre 0.1787058.
    let r = SplitRule::solve(&Kernel::new(KernelKind::CubicSpline), Pattern::HexCentre, 0.4, 0.9);
    eprintln!("lambda = {:?}, E/int Wp^2 = {:.3e}", r.lambda, r.error_rel);
    let (lv, lc) = (r.lambda[0], r.lambda[6]);
    assert!((lv - 0.136882287617319).abs() < 1e-6, "vertex {lv}");
    assert!((lc - 0.178705766141917).abs() < 1e-6, "centre {lc}");
    assert!((r.lambda.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert!(r.lambda[..6].iter().all(|l| (l - lv).abs() < 1e-9), "vertices equal by symmetry");
    assert!(r.error_rel > 0.0 && r.error_rel < 0.05);
}

#[test]
fn split_conserves_mass_and_centroid() {
    // Each daughter set as production builds it (`SplitRule::solve_for`, the rule the scene
    // loader makes): the masses sum to the mother's and their centre of mass is hers, to
    // round-off (the conservation the paper's split is built on, method section 3).
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        for pattern in [Pattern::HexCentre, Pattern::SquareCentre, Pattern::Square] {
            for mode in [SplitH::Spacing, SplitH::Alpha] {
                let eps = pattern.default_eps(mode, 1.3);
                let r = SplitRule::solve_for(&Kernel::new(kind), pattern, eps, 0.9, mode);
                assert!(r.lambda.iter().all(|&l| l >= 0.0));
                let (x, v, m, h) = (DVec2::new(0.3, -1.7), DVec2::new(0.4, -0.9), 2.5e-3, 0.013);
                let ds = daughters(&r, x, v, m, h, 1000.0, 1.3, mode, Orient::Velocity);
                let mt: f64 = ds.iter().map(|d| d.m).sum();
                let c: DVec2 = ds.iter().map(|d| d.m * d.x).sum::<DVec2>() / mt;
                assert!((mt - m).abs() <= 1e-15 * m, "{pattern:?} mass {mt} vs {m}");
                assert!((c - x).length() < 1e-15 * (1.0 + x.length()), "{pattern:?} centroid {c} vs {x}");
                match mode {
                    SplitH::Alpha => assert!(ds.iter().all(|d| (d.h - 0.9 * h).abs() < 1e-18)),
                    // Equal masses, and h/dx kept: h_k = 1.3 sqrt(m_k / rho).
                    SplitH::Spacing => assert!(ds.iter().all(|d| {
                        (d.m - m / ds.len() as f64).abs() < 1e-15 * m
                            && (d.h - 1.3 * (d.m / 1000.0).sqrt()).abs() < 1e-15 * d.h
                    })),
                }
            }
        }
    }
}

#[test]
fn refinement_pass_conserves_mass_and_momentum() {
    // A whole refinement pass in a running simulation (the refined Taylor-Green: the zone splits
    // about a quarter of the particles): the fluid's mass and momentum are unchanged to
    // round-off, with the daughters copying their mother's velocity (the paper) and with
    // `refinement.split_field = "gradient"` (each daughter the mother's velocity extrapolated
    // along its corrected gradient: momentum is kept because the square pattern's equal
    // daughters sit symmetrically about her). Round-off here is that of summing ~4000 terms in
    // another order: bound 1e-12 relative (measured 1.6e-14 for the mass). The gradient's
    // daughters must differ from the copies (the vortex's velocity varies across a mother), by
    // at least a hundredth of the speed scale in the largest difference.
    let mut velocities = Vec::new();
    for field in ["copy", "gradient"] {
        let set = format!("refinement.split_field={field}");
        let mut sim = case("taylor_green_refined.toml", &[&set]).scene.build(2);
        let totals = |sim: &vrsph::sim::Simulation| {
            let p = &sim.parts;
            let (mut m, mut mv, mut scale) = (0.0, DVec2::ZERO, 0.0);
            for i in (0..p.len()).filter(|&i| p.kind[i] == vrsph::sim::particles::Kind::Fluid) {
                m += p.m[i];
                mv += p.m[i] * p.v[i];
                scale += p.m[i] * p.v[i].length();
            }
            (m, mv, scale, p.len())
        };
        let (m0, p0, scale, n0) = totals(&sim);
        let c = sim.refine_now();
        let (m1, p1, _, n1) = totals(&sim);
        assert!(c.splits > 500 && n1 > n0 + 1500, "{field}: {} splits, {n0} -> {n1} particles", c.splits);
        assert!((m1 - m0).abs() < 1e-12 * m0, "{field}: mass {m0} -> {m1}");
        assert!((p1 - p0).length() < 1e-12 * scale, "{field}: momentum {p0} -> {p1} (scale {scale})");
        velocities.push(sim.parts.v.clone());
    }
    let (copy, grad) = (&velocities[0], &velocities[1]);
    assert_eq!(copy.len(), grad.len());
    let largest = copy.iter().zip(grad).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
    let speed = copy.iter().map(|v| v.length()).fold(0.0, f64::max);
    assert!(largest > 0.01 * speed, "gradient daughters differ from copies by at most {largest} (speed {speed})");
}

#[test]
fn merge_rules() {
    let k = Kernel::new(KernelKind::WendlandC2);
    // Coincident equal particles: h_M = h with kernel matching.
    let a = MergeInput { x: DVec2::new(1.0, 2.0), v: DVec2::new(1.0, 0.0), m: 1.0, h: 0.1, rho: 1000.0 };
    let mg = merge(&k, &a, &a, 1.3, MergeH::Kernel, MergeDensity::Volume, None);
    assert!((mg.h - 0.1).abs() < 1e-15, "h_M {}", mg.h);
    // Neighbouring pair at distance dx, h = 1.3 dx, masses 1 and 0.6. Kernel matching (the
    // paper's merged h): m_M W(0, h_M) = m_a W(r_a, h) + m_b W(r_b, h) at the merged position,
    // r_a = 0.375 dx, r_b = 0.625 dx. By hand, with Wendland C2 w(q) = (1 - q/2)^4 (2q + 1):
    // w(0.375/1.3) = 0.84577, w(0.625/1.3) = 0.65310, so h_M^2 = 1.6 h^2 / (0.84577 + 0.6 x 0.65310)
    // and h_M = 1.1370 h.
    let dx = 0.1 / 1.3;
    let b = MergeInput { x: a.x + DVec2::new(dx, 0.0), v: DVec2::new(-0.5, 2.0), m: 0.6, h: 0.1, rho: 990.0 };
    let mg = merge(&k, &a, &b, 1.3, MergeH::Kernel, MergeDensity::Volume, None);
    assert!((mg.h / 0.1 - 1.1370).abs() < 2e-4, "h_M/h = {}", mg.h / 0.1);
    let matched = a.m * k.w((mg.x - a.x).length(), a.h) + b.m * k.w((mg.x - b.x).length(), b.h);
    assert!((mg.m * k.w(0.0, mg.h) / matched - 1.0).abs() < 1e-12, "kernel matching");
    // Exact conservation.
    assert!((mg.m - 1.6).abs() < 1e-15);
    assert!((mg.m * mg.x - (a.m * a.x + b.m * b.x)).length() < 1e-14);
    assert!((mg.m * mg.v - (a.m * a.v + b.m * b.v)).length() < 1e-14);
    // Kinetic energy loss m_a m_b |dv|^2 / (2 m_M).
    let ke = |m: f64, v: DVec2| 0.5 * m * v.length_squared();
    let loss = ke(a.m, a.v) + ke(b.m, b.v) - ke(mg.m, mg.v);
    let expect = a.m * b.m * (a.v - b.v).length_squared() / (2.0 * mg.m);
    assert!((loss - expect).abs() < 1e-14 * expect, "{loss} vs {expect}");
    // Volume conservation of the density.
    assert!((mg.m / mg.rho - (a.m / a.rho + b.m / b.rho)).abs() < 1e-18);
    // From the spacing: h/dx preserved.
    let ms = merge(&k, &a, &b, 1.3, MergeH::Spacing, MergeDensity::Volume, None);
    assert!((ms.h / (ms.m / ms.rho).sqrt() - 1.3).abs() < 1e-12);
}

fn zone_case() -> vrsph::scene::SceneSource {
    zone_case_with("")
}

fn zone_case_with(extra: &str) -> vrsph::scene::SceneSource {
    scene(
        &(r#"
version = 1
name = "cycles"
[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
periodic = [true, true]
[fluid]
rho0 = 1000.0
u_max = 1.0
[resolution]
dx = 0.025
[time]
end = 1.0
[physics.viscosity]
nu = 0.01
[[block]]
min = [0.0, 0.0]
max = [1.0, 1.0]
initial = "taylor_green"
[analytic]
kind = "taylor_green"
u = 1.0
[refinement]
"#
        .to_string()
            + extra),
    )
}

#[test]
fn zone_on_and_off_twenty_times() {
    // The defaults (square, daughters' and merged h from the spacing): h/dx stays 1.3 (measured
    // 1.294 to 1.309 over the twenty cycles, at f60983c) and the neighbour count near 21 (at
    // most 56 with the coarse neighbours of fine ones). Bounds 1.25 to 1.35 and 60.
    cycles(zone_case_with(""), 1.25, 1.35, 60);
    // The paper's h = alpha h_mother and kernel-matched merges: h/dx 0.9 x 1.3 /
    // sqrt(lambda_min) = 3.46 after a split; over twenty cycles it levels off at 3.85 with at
    // most 168 neighbours (measured from cycle 7 on; 3.70 and 134 when a pass ran every step,
    // before passes moved to the neighbour rebuilds). Nothing in the scheme lowers h/dx, so the
    // particles a pass never touched keep the start's 1.3 (measured 1.299 to 1.301). Bounds 1.25
    // to 4.0 and 190.
    let paper = "pattern = \"hex_centre\"\neps = 0.4\nsplit_h = \"alpha\"\nmerge_h = \"kernel\"\nr_merge = 0.4\nr_merge_max = 1.0\n";
    cycles(zone_case_with(paper), 1.25, 4.0, 190);
}

fn cycles(src: vrsph::scene::SceneSource, hdx_lo: f64, hdx_hi: f64, max_neighbours: usize) {
    let mut sim = src.scene.build(2);
    let m0: f64 = sim.diagnostics().mass;
    let n0 = sim.parts.fluid_count();
    let zone =
        Zone { shape: ZoneShape::Box { min: [0.3, 0.3], max: [0.7, 0.7] }, dx: 0.0125, enabled: true, attach: None };
    sim.zones_mut().unwrap().push(zone);
    let mut max_count = 0;
    for cycle in 0..20 {
        sim.zones_mut().unwrap()[0].enabled = true;
        for _ in 0..3 {
            sim.step().unwrap();
        }
        let n_on = sim.parts.fluid_count();
        if cycle == 0 {
            assert!(n_on > n0, "the zone must refine ({n_on} vs {n0})");
        }
        sim.zones_mut().unwrap()[0].enabled = false;
        for _ in 0..3 {
            sim.step().unwrap();
        }
        let n_off = sim.parts.fluid_count();
        if cycle == 0 {
            // Later cycles can settle in the hysteresis band (masses between r_merge and r_split
            // times the target, a factor 1.02 / lambda_min = 8.9 wide for Wendland's hexagon):
            // there nothing splits or merges by design (no flicker).
            assert!(n_off < n_on, "removing the zone must coarsen ({n_off} vs {n_on})");
        }
        max_count = max_count.max(n_on);
        let d = sim.diagnostics();
        assert!(((d.mass - m0) / m0).abs() < 1e-12, "cycle {cycle}: mass {} vs {m0}", d.mass);
        // Bounds: h/dx and neighbour counts as stated by the caller, and the mass ratio
        // between neighbours below 1/lambda_min (8.7, one split of the lightest daughter)
        // times 2 (a merged pair): 18.
        let p = &sim.parts;
        let mut worst_ratio: f64 = 1.0;
        let hdx = |i: usize| p.h[i] / (p.m[i] / p.rho[i]).sqrt();
        let (hmin, hmax) = (0..p.len()).map(hdx).fold((f64::MAX, 0.0f64), |(lo, hi), r| (lo.min(r), hi.max(r)));
        let nmax = (0..p.len()).map(|i| sim.neighbours_in_support(i).count()).max().unwrap_or(0);
        eprintln!("cycle {cycle}: h/dx {hmin:.3} to {hmax:.3}, max neighbours {nmax}, particles {}", p.len());
        for i in 0..p.len() {
            let hdx = hdx(i);
            assert!(hdx > hdx_lo && hdx < hdx_hi, "cycle {cycle}: h/dx = {hdx}");
            let mut count = 0;
            for j in sim.neighbours_in_support(i) {
                worst_ratio = worst_ratio.max(p.m[i] / p.m[j]);
                count += 1;
            }
            assert!(count < max_neighbours, "cycle {cycle}: {count} neighbours");
        }
        assert!(worst_ratio < 18.0, "cycle {cycle}: neighbour mass ratio {worst_ratio}");
    }
    assert!(sim.total_refine.splits > 0 && sim.total_refine.merges > 0);
    assert!(max_count < 4 * n0);
}

/// A zone over everything asking for 4x coarser spacing: every particle a merge candidate.
fn coarsening_zone() -> vrsph::scene::ZoneCfg {
    vrsph::scene::ZoneCfg {
        shape: ZoneShape::Box { min: [0.0, 0.0], max: [1.0, 1.0] },
        dx: 0.1,
        enabled: true,
        wall: None,
        body: None,
    }
}

#[test]
fn each_particle_merges_at_most_once_per_pass() {
    // A zone asking for 4x coarser spacing makes every particle a merge candidate.
    let mut src = zone_case();
    src.scene.zones.push(coarsening_zone());
    let mut sim = src.scene.build(2);
    let (n0, m0) = (sim.parts.fluid_count(), sim.diagnostics().mass);
    let lo = sim.parts.m.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = sim.parts.m.iter().copied().fold(0.0, f64::max);
    let c = sim.refine_now();
    let n1 = sim.parts.fluid_count();
    assert!(c.merges > 0 && c.splits == 0);
    assert_eq!(n0 - n1, c.merges as usize);
    assert!(2 * c.merges as usize <= n0);
    // Nobody merged twice: every particle holds one or two of the original masses.
    for &m in &sim.parts.m {
        let one = m >= lo * (1.0 - 1e-12) && m <= hi * (1.0 + 1e-12);
        let two = m >= 2.0 * lo * (1.0 - 1e-12) && m <= 2.0 * hi * (1.0 + 1e-12);
        assert!(one || two, "mass {m} is neither one nor two originals [{lo}, {hi}]");
    }
    assert!(((sim.diagnostics().mass - m0) / m0).abs() < 1e-14);
}

#[test]
fn merged_density_by_resummation() {
    // Every particle a merge candidate (zone 4x coarser), carried density 1000 (1 + 0.02 x):
    // the Shepard re-summation gives each merged particle the kernel average of the carried
    // densities around it, so it tracks the local value to O(h^2 grad^2 rho) and has no lattice
    // bias, where a raw summation (Wendland C2, h/dx 1.3) would be 1% off.
    let mut src = zone_case_with("merge_density = \"summation\"\n");
    src.scene.zones.push(coarsening_zone());
    let mut sim = src.scene.build(2);
    let rho_of = |x: DVec2| 1000.0 * (1.0 + 0.02 * x.x);
    for i in 0..sim.parts.len() {
        sim.parts.rho[i] = rho_of(sim.parts.x[i]);
    }
    let m0 = sim.diagnostics().mass;
    let c = sim.refine_now();
    assert!(c.merges > 100);
    let p = &sim.parts;
    let m1 = 1000.0 * 0.025 * 0.025;
    let mut worst: f64 = 0.0;
    for i in 0..p.len() {
        // Merged particles away from the periodic seam in x (where the gradient jumps).
        if p.m[i] > 1.5 * m1 && p.x[i].x > 0.1 && p.x[i].x < 0.9 {
            worst = worst.max((p.rho[i] / rho_of(p.x[i]) - 1.0).abs());
        }
    }
    eprintln!("re-summed merged density: worst relative deviation from the local carried density {worst:.2e}");
    assert!(worst < 2e-4, "{worst}");
    assert!(((sim.diagnostics().mass - m0) / m0).abs() < 1e-14);
}

#[test]
fn zones_reach_across_periodic_edges() {
    // A zone touching the periodic edge x = 0 of the unit square: the target spacing at a
    // distance d beyond its right side and at the same distance across the edge (x = 1 - d) is
    // the same (the domain's translation symmetry), and finer than the base there.
    use vrsph::sim::domain::Domain;
    use vrsph::sim::refinement::zones::target_dx;
    let d = Domain { min: DVec2::ZERO, max: DVec2::ONE, periodic: [true, true] };
    let z = Zone { shape: ZoneShape::Box { min: [0.0, 0.4], max: [0.1, 0.6] }, dx: 0.01, enabled: true, attach: None };
    let zs = [z];
    for dist in [0.001, 0.01, 0.05] {
        let right = target_dx(&zs, 0.02, 0.1, DVec2::new(0.1 + dist, 0.5), &d);
        let across = target_dx(&zs, 0.02, 0.1, DVec2::new(1.0 - dist, 0.5), &d);
        assert!((right - across).abs() < 1e-15 && across < 0.02, "d = {dist}: {right} vs {across}");
    }
    // The corner image too (both axes periodic).
    let z =
        Zone { shape: ZoneShape::Circle { center: [0.0, 0.0], radius: 0.05 }, dx: 0.01, enabled: true, attach: None };
    assert_eq!(target_dx(&[z], 0.02, 0.1, DVec2::new(0.99, 0.99), &d), 0.01);
    // Closed axes are not wrapped.
    let closed = Domain { periodic: [false, false], ..d };
    assert_eq!(target_dx(&zs, 0.02, 0.1, DVec2::new(0.99, 0.5), &closed), 0.02);
}

#[test]
fn an_attached_zone_follows_its_wall_across_a_periodic_edge() {
    // The refined Taylor-Green at base 25 x 25 with a small box wall moving at 1 m/s along x and
    // the zone (0.2 x 0.2 around it) attached to it. Between t = 0.05 and t = 0.3 the wall
    // crosses x = 1 and comes back in at x = 0; the zone must come with it and keep refining
    // (before the fix: about 1000 refined particles before the crossing, 2 after).
    let walled = case_with("taylor_green_refined.toml", &moving_box([0.78, 0.47], [0.84, 0.53]));
    let src = edited(half_resolution_refined(walled), |s| {
        assert!(matches!(s.zones[0].shape, ZoneShape::Box { .. }), "the case's zone is a box");
        s.zones[0].shape = ZoneShape::Box { min: [0.71, 0.4], max: [0.91, 0.6] };
        s.walls[0].name = Some("plate".into());
        s.zones[0].wall = Some("plate".into());
    });
    let mut sim = src.scene.build(2);
    let refined = |sim: &vrsph::sim::Simulation| {
        let p = &sim.parts;
        (0..p.len()).filter(|&i| p.kind[i] == vrsph::sim::particles::Kind::Fluid && p.level[i] >= 1).count()
    };
    while sim.time < 0.05 {
        sim.step().expect("stable");
    }
    let before = refined(&sim);
    while sim.time < 0.3 {
        sim.step().expect("stable");
    }
    let after = refined(&sim);
    let z = sim.zones()[0].shape.center();
    eprintln!("refined particles: {before} at t = 0.05, {after} at t = 0.3; zone centre {z}");
    assert!(z.x > 0.0 && z.x < 0.2, "the zone wrapped with its wall: centre {z}");
    assert!(before > 150 && after as f64 > 0.7 * before as f64, "{before} -> {after}");
}

#[test]
fn a_zone_that_follows_a_wall_is_saved_with_the_walls_name() {
    // The moving-wall scene of the test above, the zone following the wall by its name: the
    // solver's zone follows the wall's group, the zone moves with the wall, and a saved scene
    // writes the name back.
    let walled = case_with("taylor_green_refined.toml", &moving_box([0.78, 0.47], [0.84, 0.53]));
    let by_name = edited(half_resolution_refined(walled), |s| {
        s.walls[0].name = Some("plate".into());
        s.zones[0].wall = Some("plate".into());
    });
    by_name.validate().expect("a zone may follow a named wall");
    assert_eq!(by_name.scene.sim_zones()[0].attach, Some(0));
    let mut sim = by_name.scene.build(2);
    let c0 = sim.zones()[0].shape.center();
    for _ in 0..20 {
        sim.step().expect("stable");
    }
    let moved = sim.zones()[0].shape.center() - c0;
    assert!(moved.x > 0.0 && moved.y.abs() < 1e-12, "the zone moved by {moved}");
    let saved = vrsph::scene::ZoneCfg::from_zone(&sim.zones()[0], &by_name.scene);
    assert_eq!((saved.wall.as_deref(), saved.body.as_deref()), (Some("plate"), None));
}

#[test]
fn a_zone_that_follows_a_body_is_saved_with_the_bodys_name() {
    // cylinder_re100.toml: one wall (the tank), one body (the cylinder) and zones that follow
    // it by name. The body's particles are wall group 1 (the walls' groups come first), the
    // solver zones attach to that group, and a saved scene writes the body's name back.
    let src = case("cylinder_re100.toml", &[]);
    let s = &src.scene;
    assert_eq!((s.walls.len(), s.bodies.len()), (1, 1));
    use vrsph::scene::GroupElement;
    assert_eq!(
        (s.group_of(0), s.group_of(1), s.group_of(2)),
        (Some(GroupElement::Wall(0)), Some(GroupElement::Body(0)), None)
    );
    assert_eq!(s.body_group(&s.bodies[0].name), Some(1));
    let zones = s.sim_zones();
    assert!(!zones.is_empty() && zones.iter().all(|z| z.attach == Some(1)), "{zones:?}");
    for z in &zones {
        let saved = vrsph::scene::ZoneCfg::from_zone(z, s);
        assert_eq!((saved.body.as_deref(), saved.wall.as_deref()), (Some("cylinder"), None));
    }
}

#[test]
fn refinement_under_stress() {
    // Conservation and bounds under abuse (issue 13): on the 40 x 40 Taylor-Green, one zone at
    // dx/2 toggled every step, a second one at dx/2 overlapping it and dragged across the box
    // at about 5 times the flow's top speed, and dx/8 (three levels) inside the first, for 2 000
    // steps; then every zone off. Checked every 100 steps: the fluid mass exact to round-off
    // (a split or merge conserves mass exactly), every state value finite, the count bounded,
    // and the mass ratio of any two neighbours below 2 / lambda_min (one split of the lightest
    // daughter, times a merged pair: 8 for the default square), the bound the zone cycles
    // above hold (measured 4.01; at most 12 668 particles, 7.9 times the base, with the dx/8
    // zone's bands). After the zones are gone the count comes back to near the base (below).
    let src = zone_case_with("");
    let mut sim = src.scene.build(2);
    let m0 = sim.diagnostics().mass;
    let n0 = sim.parts.fluid_count();
    let lambda_min = sim.params.refine.as_ref().unwrap().rule.lambda_min();
    let bx = |a: [f64; 2], b: [f64; 2], dx: f64| Zone {
        shape: ZoneShape::Box { min: a, max: b },
        dx,
        enabled: true,
        attach: None,
    };
    sim.zones_mut().unwrap().extend([
        bx([0.3, 0.3], [0.7, 0.7], 0.0125),
        bx([0.5, 0.2], [0.9, 0.6], 0.0125),
        bx([0.45, 0.45], [0.55, 0.55], 0.003125),
    ]);
    let check = |sim: &vrsph::sim::Simulation, when: &str| -> (usize, f64) {
        let d = sim.diagnostics();
        assert!(((d.mass - m0) / m0).abs() < 1e-12, "{when}: mass {} vs {m0}", d.mass);
        let p = &sim.parts;
        for i in 0..p.len() {
            let ok = p.x[i].is_finite() && p.v[i].is_finite() && p.rho[i].is_finite() && p.m[i].is_finite();
            assert!(ok, "{when}: particle {i} not finite");
        }
        let mut worst: f64 = 1.0;
        for i in 0..p.len() {
            for j in sim.neighbours_in_support(i) {
                worst = worst.max(p.m[i] / p.m[j]);
            }
        }
        (p.fluid_count(), worst)
    };
    let (mut max_n, mut max_ratio) = (0, 1.0f64);
    for step in 0..2000 {
        {
            let zs = sim.zones_mut().unwrap();
            zs[0].enabled = step % 2 == 0;
            zs[1].shape.translate(DVec2::new(0.004, 0.0));
        }
        sim.step().unwrap_or_else(|e| panic!("step {step}: {e}"));
        if step % 100 == 99 {
            let (n, r) = check(&sim, &format!("step {step}"));
            max_n = max_n.max(n);
            max_ratio = max_ratio.max(r);
        }
    }
    eprintln!("under stress: at most {max_n} particles (base {n0}), neighbour mass ratio {max_ratio:.2}");
    assert!(max_n > n0 && max_n < 10 * n0, "{max_n} particles against {n0} (measured 7.9 n0)");
    assert!(max_ratio < 2.0 / lambda_min, "neighbour mass ratio {max_ratio} >= {}", 2.0 / lambda_min);
    for z in sim.zones_mut().unwrap().iter_mut() {
        z.enabled = false;
    }
    for step in 0..600 {
        sim.step().unwrap_or_else(|e| panic!("after, step {step}: {e}"));
    }
    let (n, _) = check(&sim, "after the zones");
    let mt = 1000.0 * 0.025 * 0.025;
    let p = &sim.parts;
    let (lo, hi) = (0..p.len()).map(|i| p.m[i] / mt).fold((f64::INFINITY, 0.0f64), |(a, b), r| (a.min(r), b.max(r)));
    eprintln!("after the zones: {n} particles (base {n0}), masses {lo:.3} to {hi:.3} of the target");
    // Coarsening goes by pairs of merge candidates (below r_merge = 0.6 of the target) whose
    // merged mass stays below r_merge_max = 1.2: a quarter or a half whose neighbours are all
    // above 0.6 stays (the hysteresis band, by design). Measured: 1 842 particles (1.15 n0)
    // 600 steps after, still 1 834 after 3 000; masses 0.25 to 1.13 of the target.
    assert!(n >= n0 && (n as f64) < 1.2 * n0 as f64, "{n} particles against the base {n0}");
    assert!(lo >= 0.2 && hi <= 1.2, "masses {lo} to {hi} of the target after the zones");
}

#[test]
fn a_still_box_with_a_zone_under_a_uniform_pressure_stays_nearly_still() {
    // lessons/05_split_lab.toml: a periodic box at rest, a zone at dx/2 over its middle, with a
    // uniform background pressure of 4 000 Pa. A uniform pressure exerts no force, but the
    // pressure term is not exact across a jump in h. Measured kinetic energy at t = 0.3 s:
    // 0.080 J/m with the symmetrised pair kernel gradW(x_ij, (h_i + h_j)/2) of every pair term,
    // 0.233 J/m with the paper's own-h kernels (p_i gradW(h_j) + p_j gradW(h_i)); at t = 0.28 s
    // 0.32 with the geometric mean h, 0.93 with the larger h (docs/results/2026-12-15-symmetrised-pair-kernel.md). Bound 0.15 J/m: between the
    // scheme's figure and the paper's form's, so a change back to the own-h kernels (or to a
    // worse pair width) fails; the run is deterministic, so the margin only has to cover
    // changes elsewhere. Zero pressure: exactly still (kinetic energy 0).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lessons/05_split_lab.toml");
    let kinetic_energy_at = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let src = vrsph::scene::SceneSource::open(&path, &sets).unwrap_or_else(|e| panic!("{e}"));
        let mut sim = src.scene.build(2);
        while sim.time < 0.3 {
            sim.step().unwrap_or_else(|e| panic!("{e}"));
        }
        assert!(sim.total_refine.splits > 100, "the zone was split: {:?}", sim.total_refine);
        sim.diagnostics().kinetic_energy
    };
    let still = kinetic_energy_at(&[]);
    let pressed = kinetic_energy_at(&["fluid.background_pressure=4000"]);
    eprintln!(
        "still box with a zone, t = 0.3 s: kinetic energy {still:.3e} J/m at p = 0, {pressed:.4} J/m at 4 000 Pa"
    );
    assert!(still < 1e-20, "at zero pressure the split box stays still: {still}");
    assert!(pressed < 0.15, "kinetic energy under a uniform 4 000 Pa: {pressed} J/m (paper's own-h pair: 0.23)");
}
