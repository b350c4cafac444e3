//! The two variable-mass shifting models, Fickian and Xu (method section 2). On a periodic
//! two-resolution lattice at rest the bulk of each half does not move (by symmetry), and the push
//! at the interface is measured against the push the same model gives a lattice with 10%
//! disorder: neither model makes the interface a fixed point, the tests bound how far from one it
//! is. The Fickian model's push there is the pressure term's own imbalance under a uniform
//! pressure (the same kernel sum), and it settles where that vanishes. A perturbed uniform
//! lattice becomes more regular under both.

use crate::common;
use common::*;
use glam::DVec2;
use vrsph::sim::domain::Domain;
use vrsph::sim::integrate::{Substep, kick_drift_predict};
use vrsph::sim::kernel::{Kernel, KernelKind, SUPPORT};
use vrsph::sim::particles::{Kind, NewParticle, Particles};
use vrsph::sim::rates::{RateParams, evaluate};
use vrsph::sim::shifting::{SURFACE_C, ShiftCorrection, ShiftModel, ShiftParams, ShiftSurface};

fn shift_velocities(p: &mut Particles, d: &Domain, model: ShiftModel) {
    evaluate_at_rest(p, d, 0.0, Some((model, ShiftCorrection::None)));
}

/// One rate evaluation of the particles at rest at their own densities under the uniform
/// pressure `p0` (Pa), with [`rate_params`]`(shift)`.
fn evaluate_at_rest(p: &mut Particles, d: &Domain, p0: f64, shift: Option<(ShiftModel, ShiftCorrection)>) {
    let nl = neighbour_lists(p, d);
    for i in 0..p.len() {
        p.rho_eval[i] = p.rho[i];
        p.v_eval[i] = DVec2::ZERO;
        p.p[i] = p0;
    }
    evaluate(p, &nl, d, &rate_params(shift));
}

/// The tests' rate constants (Wendland C2, nothing but the pressure term and, with `shift`,
/// the model at A = 2, beta = 0.3, u_ref = 1 with the given velocity correction).
fn rate_params(shift: Option<(ShiftModel, ShiftCorrection)>) -> RateParams {
    RateParams {
        kernel: Kernel::new(KernelKind::WendlandC2),
        nu: None,
        xi: None,
        c0: 10.0,
        g: DVec2::ZERO,
        shift: shift.map(|(model, correction)| ShiftParams {
            model,
            a: 2.0,
            beta: 0.3,
            u_ref: 1.0,
            surface_c: SURFACE_C,
            surface: ShiftSurface::Fill,
            correction,
        }),
        jump: Default::default(),
    }
}

fn push(p: &mut Particles, x: DVec2, dx: f64) {
    push_h(p, x, dx, 1.3 * dx);
}

fn push_h(p: &mut Particles, x: DVec2, dx: f64, h: f64) {
    p.push(NewParticle {
        x,
        v: DVec2::ZERO,
        rho: 1000.0,
        m: 1000.0 * dx * dx,
        h,
        kind: Kind::Fluid,
        level: 0,
        group: 0,
        open: 0,
    });
}

/// Nearest-neighbour distance spread (std / mean), a regularity measure.
fn spacing_spread(p: &Particles, d: &Domain) -> f64 {
    let nn: Vec<f64> = (0..p.len())
        .map(|i| {
            (0..p.len()).filter(|&j| j != i).map(|j| d.delta(p.x[i], p.x[j]).length()).fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mean = nn.iter().sum::<f64>() / nn.len() as f64;
    (nn.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / nn.len() as f64).sqrt() / mean
}

/// A periodic box 1 x 0.5: left half coarse (dx = 1/40, h = 1.3 dx), right half fine
/// (dx = 1/80, h = `h_ratio` times the coarse h), both lattices cell-centred so that the
/// interfaces at x = 0.5 and x = 0 (periodic) are clean.
fn two_resolution_lattice(h_ratio: f64) -> (Particles, Domain) {
    let d = Domain { min: DVec2::ZERO, max: DVec2::new(1.0, 0.5), periodic: [true, true] };
    let mut p = Particles::new();
    let (dc, df) = (1.0 / 40.0, 1.0 / 80.0);
    for j in 0..20 {
        for i in 0..20 {
            push(&mut p, DVec2::new((i as f64 + 0.5) * dc, (j as f64 + 0.5) * dc), dc);
        }
    }
    for j in 0..40 {
        for i in 0..40 {
            push_h(&mut p, DVec2::new(0.5 + (i as f64 + 0.5) * df, (j as f64 + 0.5) * df), df, h_ratio * 1.3 * dc);
        }
    }
    (p, d)
}

/// Largest shifting speed in the bulk of each half and near the two interfaces.
fn bulk_and_interface(p: &Particles) -> (f64, f64) {
    let dc = 1.0 / 40.0;
    let (mut bulk, mut interface) = (0.0f64, 0.0f64);
    for i in 0..p.len() {
        let x = p.x[i].x;
        let dist = x.min(1.0 - x).min((x - 0.5).abs());
        let s = p.shift[i].length();
        if dist > 2.0 * SUPPORT * 1.3 * dc {
            bulk = bulk.max(s);
        } else {
            interface = interface.max(s);
        }
    }
    (bulk, interface)
}

/// A 30 x 30 periodic lattice with every particle moved by up to `jitter` dx in each direction.
fn perturbed_lattice(jitter: f64, seed: u64) -> (Particles, Domain) {
    let d = Domain { min: DVec2::ZERO, max: DVec2::splat(1.0), periodic: [true, true] };
    let dx = 1.0 / 30.0;
    let mut rng = Rng(seed);
    let mut p = Particles::new();
    for j in 0..30 {
        for i in 0..30 {
            let jit = DVec2::new(rng.range(-jitter, jitter), rng.range(-jitter, jitter)) * dx;
            push(&mut p, DVec2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx) + jit, dx);
        }
    }
    (p, d)
}

/// Mean shifting speed on a lattice perturbed by 10% of dx: the model's own scale for
/// "a disorder worth correcting".
fn disorder_scale(model: ShiftModel) -> f64 {
    let (mut p, d) = perturbed_lattice(0.1, 7);
    shift_velocities(&mut p, &d, model);
    (0..p.len()).map(|i| p.shift[i].length()).sum::<f64>() / p.len() as f64
}

/// Shifts the two-resolution lattice with the given h ratio under each model; checks that the
/// bulk does not move and that the interface push stays below `bound` times the model's
/// 10%-disorder push.
fn check_two_resolution(h_ratio: f64, bounds: &[(ShiftModel, f64)]) {
    for &(model, bound) in bounds {
        let (mut p, d) = two_resolution_lattice(h_ratio);
        shift_velocities(&mut p, &d, model);
        let (bulk, interface) = bulk_and_interface(&p);
        let scale = disorder_scale(model);
        eprintln!(
            "{model:?}, h ratio {h_ratio}: bulk {bulk:.3e}, interface {interface:.3e}, 10% disorder {scale:.3e} (u_ref = 1)"
        );
        assert!(bulk < 1e-12, "{model:?}: bulk of a regular lattice must not move: {bulk}");
        assert!(interface < bound * scale, "{model:?}: interface {interface} against disorder scale {scale}");
    }
}

#[test]
fn two_resolution_lattice_bulk_still_interface_push_bounded() {
    // The mass jumps by 4 across the interface. The smoothing length jumps by 0.9, as after the
    // paper's split (h_k = alpha h, alpha = 0.9), which keeps h nearly continuous while the
    // mass drops. Acceptance: the bulk of each half does not move at all (symmetry), and the
    // push at the interface is below what a 10% disorder of the lattice produces with the same
    // model: a fifth of it for the Fickian model (measured: 0.086). For the Xu model the bound is
    // all of it (measured: 0.82; its 1/r^2 pair term is dominated by the nearest, unequal
    // neighbours): the interface is pushed nearly as hard as a disordered lattice, so this only
    // checks that it is not pushed harder. Xu-Fickian takes Fickian's push at the interface
    // (measured: 0.127 of Xu's disorder push), held to Fickian's bound.
    check_two_resolution(0.9, &[(ShiftModel::Fickian, 0.2), (ShiftModel::Xu, 1.0), (ShiftModel::XuFickian, 0.2)]);
}

#[test]
fn two_resolution_lattice_with_an_h_jump_is_reported() {
    // With h from the spacing (h ratio 0.5 here, the default split) the pair kernels change
    // width across the jump and neither model keeps the interface put. Recorded, not hidden:
    // this test holds the measured figures (interface over 10%-disorder push: Fickian 1.32,
    // Xu 3.8; Xu-Fickian 1.95, Fickian's push at A = 2 over Xu's disorder push at beta = 0.3)
    // to what we document, so that a change that makes them worse fails.
    check_two_resolution(0.5, &[(ShiftModel::Fickian, 1.6), (ShiftModel::Xu, 4.5), (ShiftModel::XuFickian, 2.2)]);
}

/// Shifting alone, `iterations` times with `u_ref dt = 0.02` of the fine spacing, on the
/// two-resolution lattice: returns the interface push before and after (over the model's
/// 10%-disorder push) and the largest displacement in fine spacings.
fn settle_two_resolution(h_ratio: f64, model: ShiftModel, iterations: usize) -> (f64, f64, f64) {
    let (mut p, d) = two_resolution_lattice(h_ratio);
    let df = 1.0 / 80.0;
    let x0 = p.x.clone();
    let scale = disorder_scale(model);
    shift_velocities(&mut p, &d, model);
    let first = bulk_and_interface(&p).1 / scale;
    for _ in 0..iterations {
        for i in 0..p.len() {
            p.x[i] = d.wrap(p.x[i] + 0.02 * df * p.shift[i]);
        }
        shift_velocities(&mut p, &d, model);
    }
    let last = bulk_and_interface(&p).1 / scale;
    let moved = (0..p.len()).map(|i| d.delta(p.x[i], x0[i]).length()).fold(0.0, f64::max) / df;
    (first, last, moved)
}

#[test]
fn two_resolution_lattice_settles_next_to_its_start() {
    // The interface of the default split (h ratio 0.5) is pushed at first (previous test), but a
    // fixed point of shifting lies next to it: under shifting alone the push dies away while no
    // particle moves more than a fraction of the fine spacing, and the refined case starts from
    // there. Measured (Wendland C2, 100 iterations of u_ref dt = 0.02 dx_fine): Fickian push 1.32
    // -> 0.053 of the 10%-disorder push, largest displacement 0.09 dx_fine (0.006 after 400
    // iterations); Xu 3.77 -> 1.29, 0.43 dx_fine. Bounds: Fickian below 0.2 of the disorder
    // push after 100 iterations (the "at rest" bound, reached after a settling of 2
    // fine spacings of shifting travel), displacement below 0.25 dx_fine; Xu, whose interface
    // is a weaker fixed point (its 1/r^2 pair term weighs the nearest, unequal neighbours),
    // must at least settle to half its first push.
    let (first, last, moved) = settle_two_resolution(0.5, ShiftModel::Fickian, 100);
    eprintln!(
        "Fickian, h ratio 0.5: interface push {first:.3} -> {last:.3} of the disorder push, moved {moved:.3} dx_fine"
    );
    assert!(first > 1.0, "the unsettled interface is pushed (the previous test's figure): {first}");
    assert!(last < 0.2, "Fickian interface after settling: {last}");
    assert!(moved < 0.25, "Fickian settling displacement {moved} dx_fine");
    let (first, last, moved) = settle_two_resolution(0.5, ShiftModel::Xu, 100);
    eprintln!("Xu, h ratio 0.5: interface push {first:.3} -> {last:.3} of the disorder push, moved {moved:.3} dx_fine");
    assert!(last < 0.5 * first, "Xu interface after settling: {first} -> {last}");
    let (first, last, moved) = settle_two_resolution(0.5, ShiftModel::XuFickian, 100);
    eprintln!(
        "XuFickian, h ratio 0.5: interface push {first:.3} -> {last:.3} of the (Xu) disorder push, moved {moved:.3} dx_fine"
    );
    assert!(last < 0.5 * first, "Xu-Fickian interface after settling: {first} -> {last}");
}

/// The acceleration (m/s^2) a uniform pressure `p0` (Pa) exerts on each particle (the paper's
/// pressure term, eq. 6, with the mean-h pair kernel; nothing else on).
fn uniform_pressure_accel(p: &mut Particles, d: &Domain, p0: f64) -> Vec<DVec2> {
    evaluate_at_rest(p, d, p0, None);
    p.a.clone()
}

#[test]
fn the_interface_settles_where_a_uniform_pressure_exerts_no_force() {
    // Why the Fickian push at the default split's jump is not an error to remove: with equal
    // densities the pressure term under a uniform pressure p0 is `a_i = -(2 p0 / rho) sum_j V_j
    // gradW(x_ij, hbar_ij)`, the very sum the Fickian model shifts down (`-A h_i u_ref` times
    // it). So the two-resolution lattice, on which a uniform pressure pushes the edge particles
    // (lesson 5), is not a state at rest of the momentum equation either, and the point
    // Fickian shifting settles to is the one where the uniform pressure's force vanishes.
    // Measured (1 000 Pa, rho 1 000, Wendland C2): largest edge acceleration 12.6 m/s^2 on the
    // lattice, 0.50 after 100 shifting iterations (a 25th; the settling test's iterations). A
    // gradient that left the lattice itself in place (taken at the fine h with the coarse
    // particles seen as their split's children: push round-off; tried 2026-12-20, not kept)
    // keeps the 12.6 m/s^2: in lesson 5's box under 4 000 Pa (Fickian A 10) the kinetic energy
    // at t = 0.3 s was 0.33 J/m against 0.067 with the mean-h sum and 0.080 unshifted, and in
    // lesson 1's tank the pressure error went from 2% to 9.5% in 20 steps. Bounds: the shift
    // and the force are parallel at every particle (cosine above 1 - 1e-9: the same sum), and
    // the force falls below a tenth after settling.
    let (mut p, d) = two_resolution_lattice(0.5);
    let df = 1.0 / 80.0;
    let dc = 1.0 / 40.0;
    let edge = |x: f64| x.min(1.0 - x).min((x - 0.5).abs()) < 2.0 * SUPPORT * 1.3 * dc;
    let max_edge = |p: &Particles, a: &[DVec2]| {
        (0..p.len()).filter(|&i| edge(p.x[i].x)).map(|i| a[i].length()).fold(0.0, f64::max)
    };
    let a0 = uniform_pressure_accel(&mut p, &d, 1000.0);
    shift_velocities(&mut p, &d, ShiftModel::Fickian);
    for (i, (&s, &a)) in p.shift.iter().zip(&a0).enumerate() {
        if a.length() > 1e-9 {
            let cos = s.dot(a) / (s.length() * a.length());
            assert!(cos > 1.0 - 1e-9, "particle {i}: shift {s:?} not along the pressure force {a:?}");
        }
    }
    let before = max_edge(&p, &a0);
    for _ in 0..100 {
        for i in 0..p.len() {
            p.x[i] = d.wrap(p.x[i] + 0.02 * df * p.shift[i]);
        }
        shift_velocities(&mut p, &d, ShiftModel::Fickian);
    }
    let a1 = uniform_pressure_accel(&mut p, &d, 1000.0);
    let after = max_edge(&p, &a1);
    eprintln!("uniform 1000 Pa: largest edge acceleration {before:.4} m/s^2 on the lattice, {after:.4} after settling");
    assert!(before > 1.0, "a uniform pressure pushes the two-resolution lattice's edge: {before}");
    assert!(
        after < 0.1 * before,
        "settled by Fickian shifting, the edge feels no uniform pressure: {before} -> {after}"
    );
}

/// A 30 x 30 lattice in the unit box (not periodic), jittered by `jitter` dx, in the linear
/// field v = (G y, E x), evaluated with Fickian shifting and the velocity correction; returns
/// the particles, the box and the largest relative error of the stored velocity gradient over
/// the particles more than a support from the box's edges.
fn linear_field(jitter: f64) -> (Particles, Domain, f64) {
    // The periodic test lattice in a closed box.
    let (mut p, _) = perturbed_lattice(jitter, 11);
    let d = Domain { min: DVec2::ZERO, max: DVec2::splat(1.0), periodic: [false, false] };
    let (g, e) = (2.0, -0.5);
    let nl = neighbour_lists(&p, &d);
    for i in 0..p.len() {
        p.v[i] = DVec2::new(g * p.x[i].y, e * p.x[i].x);
        p.v_eval[i] = p.v[i];
        p.rho_eval[i] = p.rho[i];
        p.p[i] = 0.0;
    }
    evaluate(&mut p, &nl, &d, &rate_params(Some((ShiftModel::Fickian, ShiftCorrection::Velocity))));
    let mut worst = 0.0f64;
    for i in (0..p.len()).filter(|&i| p.x[i].min_element() > 0.1 && p.x[i].max_element() < 0.9) {
        // Columns are d/dx and d/dy: dv_x/dy = G, dv_y/dx = E, the others 0.
        let gv = p.grad_v[i];
        worst = worst.max((gv.y_axis.x - g).abs() / g.abs()).max((gv.x_axis.y - e).abs() / e.abs());
        worst = worst.max(gv.x_axis.x.abs() / g.abs()).max(gv.y_axis.y.abs() / g.abs());
    }
    (p, d, worst)
}

#[test]
fn the_velocity_correction_moves_a_shifted_particle_onto_the_field() {
    // `physics.shifting.correction = "velocity"`: the rate pass stores `grad v = sum_j V_j (v_j -
    // v_i) gradW_ij` and the drift adds `dt (grad v) delta` to a shifted particle's velocity.
    // The stored gradient of a linear field: on the lattice within 5% (the Wendland C2 gradient
    // moment is 2.6% weak at h/dx 1.3; measured below), with a 10% jitter within 20% (the SPH
    // gradient is not renormalised; measured 11.5%): the correction is a first-order one.
    let (_, _, lattice) = linear_field(0.0);
    let (mut p, d, jittered) = linear_field(0.1);
    eprintln!(
        "velocity gradient of a linear field: largest relative error {lattice:.4} on the lattice, {jittered:.4} jittered by 0.1 dx"
    );
    assert!(lattice < 0.05, "the stored velocity gradient on a lattice: {lattice}");
    assert!(jittered < 0.2, "the stored velocity gradient on a jittered lattice: {jittered}");
    let shifted = (0..p.len()).filter(|&i| p.shift[i].length() > 0.0).count();
    assert!(shifted > 100, "the jittered lattice's particles are shifted: {shifted}");
    // One drift with the correction: v changes by dt (grad v) delta, to round-off.
    let before: Vec<DVec2> = p.v.clone();
    let expect: Vec<DVec2> = (0..p.len()).map(|i| p.grad_v[i] * p.shift[i]).collect();
    let dt = 1e-3;
    for i in 0..p.len() {
        p.a[i] = DVec2::ZERO;
    }
    kick_drift_predict(&mut p, Substep::global(dt), &d, true);
    for i in 0..p.len() {
        let dv = p.v[i] - before[i];
        assert!((dv - dt * expect[i]).length() <= 1e-15, "particle {i}: {dv:?} against {:?}", dt * expect[i]);
    }
    // Without it the drift leaves the velocity alone.
    let before: Vec<DVec2> = p.v.clone();
    kick_drift_predict(&mut p, Substep::global(dt), &d, false);
    assert_eq!(p.v, before);
}

#[test]
fn perturbed_lattice_becomes_more_regular() {
    // Property of the models: shifting alone makes a 20%-perturbed lattice more regular (the spread
    // of nearest-neighbour spacings falls) for every model.
    for model in [ShiftModel::Fickian, ShiftModel::Xu, ShiftModel::XuFickian] {
        let (mut p, d) = perturbed_lattice(0.2, 42);
        let dx = 1.0 / 30.0;
        let s0 = spacing_spread(&p, &d);
        // Shifting alone: x += dt delta, with dt such that u_ref dt = 0.02 dx.
        let dt = 0.02 * dx;
        for _ in 0..100 {
            shift_velocities(&mut p, &d, model);
            for i in 0..p.len() {
                p.x[i] = d.wrap(p.x[i] + dt * p.shift[i]);
            }
        }
        let s1 = spacing_spread(&p, &d);
        eprintln!("{model:?}: nearest-neighbour spacing spread {s0:.4} -> {s1:.4}");
        assert!(s1 < 0.5 * s0, "{model:?}: spread {s0} -> {s1}");
    }
}

#[test]
fn xu_fickian_is_xu_at_one_resolution_and_fickian_at_the_jump() {
    // The hybrid model picks per particle: on a perturbed lattice of one resolution every
    // particle takes Xu's velocity, bit for bit; on the two-resolution lattice the particles
    // with a neighbour of the other h take Fickian's, the others Xu's.
    let (mut p, d) = perturbed_lattice(0.1, 3);
    let mut q = p.clone();
    shift_velocities(&mut p, &d, ShiftModel::Xu);
    shift_velocities(&mut q, &d, ShiftModel::XuFickian);
    assert!((0..p.len()).all(|i| p.shift[i] == q.shift[i]), "one resolution: the hybrid must be Xu");
    let (mut xu, d) = two_resolution_lattice(0.5);
    let (mut fi, mut hy) = (xu.clone(), xu.clone());
    shift_velocities(&mut xu, &d, ShiftModel::Xu);
    shift_velocities(&mut fi, &d, ShiftModel::Fickian);
    shift_velocities(&mut hy, &d, ShiftModel::XuFickian);
    let (mut n_f, mut n_x) = (0, 0);
    for i in 0..hy.len() {
        if hy.shift[i] == fi.shift[i] && hy.shift[i] != xu.shift[i] {
            n_f += 1;
        } else {
            assert_eq!(hy.shift[i], xu.shift[i], "particle {i} takes neither model's velocity");
            n_x += 1;
        }
    }
    // Two interfaces 0.5 long: coarse particles within 2 h_c (2.6 coarse spacings) of them and
    // fine ones within 2 h_c (5.2 fine spacings) see the other resolution.
    eprintln!("hybrid on the two-resolution lattice: {n_f} particles Fickian, {n_x} Xu");
    assert!(n_f > 200 && n_x > 800, "{n_f} Fickian, {n_x} Xu");
}
