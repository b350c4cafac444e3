//! Discrete conservation and dissipation of the individual terms on random particle sets with
//! mixed masses and smoothing lengths (method section 1).

use crate::common;
use common::*;
use glam::DVec2;
use vrsph::sim::kernel::{Kernel, KernelKind};
use vrsph::sim::particles::Particles;
use vrsph::sim::rates::{RateParams, evaluate};

fn params(kind: KernelKind, nu: Option<f64>, xi: Option<f64>) -> RateParams {
    RateParams { kernel: Kernel::new(kind), nu, xi, c0: 10.0, g: DVec2::ZERO, shift: None, jump: Default::default() }
}

fn momentum_rate(p: &Particles) -> (DVec2, f64) {
    let mut s = DVec2::ZERO;
    let mut scale = 0.0;
    for i in 0..p.len() {
        s += p.m[i] * p.a[i];
        scale += (p.m[i] * p.a[i]).length();
    }
    (s, scale)
}

#[test]
fn pressure_term_conserves_momentum_with_mixed_h() {
    // Conservation law: the pressure term (eq. 6) is pairwise antisymmetric, so sum m_i a_i = 0 to round-off
    // for random positions, pressures and smoothing lengths (h ratio 3), with both kernels.
    let mut rng = Rng(3);
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        let mut p = random_particles(600, 1.0, 0.03, 3.0, &mut rng);
        for i in 0..p.len() {
            p.p[i] = rng.range(-500.0, 2000.0);
            p.v_eval[i] = p.v[i];
            p.rho_eval[i] = p.rho[i];
        }
        let d = periodic_box(1.0);
        let nl = neighbour_lists(&p, &d);
        evaluate(&mut p, &nl, &d, &params(kind, None, None));
        let (s, scale) = momentum_rate(&p);
        // Round-off: each pair force cancels exactly up to the order of summation.
        assert!(s.length() < 1e-13 * scale, "{kind:?}: sum m a = {s}, scale {scale}");
        assert!(scale > 0.0);
    }
}

#[test]
fn viscosity_conserves_momentum_and_dissipates() {
    // Conservation law and the second law: the viscous term (eq. 7) conserves momentum to round-off
    // and never raises the kinetic energy.
    let mut rng = Rng(5);
    let mut p = random_particles(600, 1.0, 0.03, 3.0, &mut rng);
    for i in 0..p.len() {
        p.p[i] = 0.0;
        p.v_eval[i] = p.v[i];
        p.rho_eval[i] = p.rho[i];
    }
    let d = periodic_box(1.0);
    let nl = neighbour_lists(&p, &d);
    evaluate(&mut p, &nl, &d, &params(KernelKind::WendlandC2, Some(0.01), None));
    let (s, scale) = momentum_rate(&p);
    assert!(s.length() < 1e-13 * scale, "sum m a = {s}, scale {scale}");
    // dKE/dt = sum m v . a, a pairwise sum of -c m_i m_j |v_ij|^2 / 2 terms: never positive.
    let dke: f64 = (0..p.len()).map(|i| p.m[i] * p.v[i].dot(p.a[i])).sum();
    let mag: f64 = (0..p.len()).map(|i| (p.m[i] * p.v[i].dot(p.a[i])).abs()).sum();
    assert!(dke < 0.0, "viscosity must dissipate: dKE/dt = {dke}");
    assert!(mag > 0.0);
}

#[test]
fn diffusion_alone_smooths_a_density_bump_and_conserves_mass() {
    // Particles at rest on a periodic lattice with a Gaussian density bump; only the diffusion
    // term acts (zero velocity, no pressure force integrated). sum V_i drho_i = 0 for equal h
    // (the pair terms are antisymmetric), so total mass as measured by the density field,
    // sum V_i rho_i, is unchanged, while the variance falls.
    let n = 40;
    let dx = 1.0 / n as f64;
    let mut p = Particles::new();
    for j in 0..n {
        for i in 0..n {
            let x = DVec2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
            let rho = 1000.0 * (1.0 + 0.01 * (-(x - DVec2::splat(0.5)).length_squared() / 0.01).exp());
            p.push(vrsph::sim::particles::NewParticle {
                x,
                v: DVec2::ZERO,
                rho,
                m: 1000.0 * dx * dx,
                h: 1.3 * dx,
                kind: vrsph::sim::particles::Kind::Fluid,
                level: 0,
                group: 0,
                open: 0,
            });
        }
    }
    let d = periodic_box(1.0);
    let nl = neighbour_lists(&p, &d);
    let var = |p: &Particles| {
        let mean = p.rho.iter().sum::<f64>() / p.len() as f64;
        p.rho.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / p.len() as f64
    };
    let v0 = var(&p);
    let rp = params(KernelKind::WendlandC2, None, Some(0.2));
    let dt = 5e-4;
    let mut last = v0;
    for _ in 0..100 {
        for i in 0..p.len() {
            p.rho_eval[i] = p.rho[i];
            p.p[i] = 0.0;
        }
        evaluate(&mut p, &nl, &d, &rp);
        let total: f64 = (0..p.len()).map(|i| p.m[i] / p.rho[i] * p.drho[i]).sum();
        let scale: f64 = (0..p.len()).map(|i| (p.m[i] / p.rho[i] * p.drho[i]).abs()).sum();
        assert!(total.abs() < 1e-12 * scale, "sum V drho = {total}, scale {scale}");
        for i in 0..p.len() {
            p.rho[i] += dt * p.drho[i];
        }
        let v = var(&p);
        assert!(v < last, "variance must fall at every step: {last} -> {v}");
        last = v;
    }
    let v1 = var(&p);
    assert!(v1 < 0.7 * v0, "variance {v0} -> {v1}");
}

#[test]
fn vorticity_of_solid_body_rotation_is_twice_the_rate() {
    // Analytic: a solid-body rotation at rate W has vorticity 2 W everywhere in the interior.
    let src = scene(
        r#"
version = 1
name = "rot"
[domain]
min = [-0.5, -0.5]
max = [0.5, 0.5]
[fluid]
rho0 = 1000.0
u_max = 1.0
[resolution]
dx = 0.02
[time]
end = 1.0
[[block]]
min = [-0.5, -0.5]
max = [0.5, 0.5]
"#,
    );
    let mut sim = src.scene.build(1);
    let w = 2.5;
    for i in 0..sim.parts.len() {
        let x = sim.parts.x[i];
        sim.parts.v[i] = w * DVec2::new(-x.y, x.x);
    }
    let om = sim.vorticity();
    let mut checked = 0;
    for (x, omega) in sim.parts.x.iter().zip(&om) {
        if x.length() < 0.4 {
            // Interior of a regular lattice: the gradient's first moment is 0.974 of the
            // identity for Wendland C2 at h/dx = 1.3 on a square lattice, so omega = 2 W
            // within 3%.
            assert!((omega - 2.0 * w).abs() < 0.03 * 2.0 * w, "omega {omega} vs {}", 2.0 * w);
            checked += 1;
        }
    }
    assert!(checked > 1000);
}

/// The rate pass's contract, the one a GPU pass must meet: its results depend on the particles'
/// arrays and on which pairs lie within the support, not on how the neighbours were found. The
/// solver's lists (per-class cell grids, a Verlet skin of 0.3 h_min: pairs beyond the support,
/// in cell order) against brute-force all-pairs lists (within the support, by slot), on a
/// random arrangement with smoothing lengths over a factor 2 and a tenth of the particles walls,
/// every term on (pressure, viscosity, density diffusion, Xu-Fickian shifting).
#[test]
fn the_rate_pass_gives_the_same_rates_from_any_complete_neighbour_lists() {
    use vrsph::sim::neighbors::{LevelGrids, NeighborList, brute_force};
    use vrsph::sim::particles::Kind;
    use vrsph::sim::shifting::{ShiftCorrection, ShiftModel, ShiftParams, ShiftSurface};
    let mut rng = Rng(11);
    let mut p = random_particles(700, 1.0, 0.03, 2.0, &mut rng);
    for i in 0..p.len() {
        p.p[i] = rng.range(-200.0, 1500.0);
        p.v_eval[i] = p.v[i] + DVec2::new(rng.range(-0.1, 0.1), rng.range(-0.1, 0.1));
        p.rho_eval[i] = p.rho[i];
        if i % 10 == 0 {
            p.kind[i] = Kind::Wall;
        }
    }
    let d = periodic_box(1.0);
    let mut rp = params(KernelKind::WendlandC2, Some(0.01), Some(0.1));
    rp.shift = Some(ShiftParams {
        model: ShiftModel::XuFickian,
        a: 2.0,
        beta: 0.3,
        u_ref: 1.0,
        surface_c: 0.9,
        surface: ShiftSurface::Fill,
        correction: ShiftCorrection::None,
    });
    let margin = 0.3 * p.h_min();
    let mut grids = LevelGrids::default();
    grids.build(&p, &d, margin);
    let mut solver_lists = NeighborList::default();
    solver_lists.build_levels(&grids, &p, &d, margin);
    let all_pairs = NeighborList::from_lists(&brute_force(&p, &d));
    let beyond: usize = (0..p.len()).map(|i| solver_lists.of(i).len() - all_pairs.of(i).len()).sum();
    assert!(beyond > 0, "the skin adds pairs beyond the support, which the pass must skip");
    let mut q = p.clone();
    evaluate(&mut p, &solver_lists, &d, &rp);
    evaluate(&mut q, &all_pairs, &d, &rp);
    // Round-off only: the same pair terms summed in another order.
    let close = |a: DVec2, b: DVec2, scale: f64| (a - b).length() <= 1e-11 * scale;
    let a_scale = p.a.iter().map(|a| a.length()).fold(0.0, f64::max);
    let r_scale = p.drho.iter().map(|r| r.abs()).fold(0.0, f64::max);
    let s_scale = p.shift.iter().map(|s| s.length()).fold(0.0, f64::max);
    assert!(a_scale > 0.0 && r_scale > 0.0 && s_scale > 0.0, "every term acts");
    for i in 0..p.len() {
        assert!(close(p.a[i], q.a[i], a_scale), "a[{i}]: {} against {}", p.a[i], q.a[i]);
        assert!((p.drho[i] - q.drho[i]).abs() <= 1e-11 * r_scale, "drho[{i}]: {} against {}", p.drho[i], q.drho[i]);
        assert!(close(p.shift[i], q.shift[i], s_scale), "shift[{i}]: {} against {}", p.shift[i], q.shift[i]);
    }
}
