//! Conserved quantities, error bounds and the stability check.
//!
//! Sums are taken over fixed chunks of particles and the chunk results added in order, so every
//! figure is bitwise identical whatever the thread count.

use super::domain::Domain;
use super::particles::{Kind, Particles};
use glam::DVec2;
use rayon::prelude::*;
use serde::Serialize;

const SUM_CHUNK: usize = 4096;

/// The slots `0..n` as ranges of `len` (the last one shorter), in parallel: a light loop over
/// the store (a test, a maximum, a filter) runs each range as a plain sequential loop. Rayon's
/// adaptors item by item (`filter`, `position_first`, `map` with `reduce`) cost more than such
/// a loop's own work: the stability check took 18 ns a particle through `position_first`
/// against 4 ns this way (BENCHMARKS.md, "Light loops over the store").
pub(crate) fn slot_chunks(n: usize, len: usize) -> impl IndexedParallelIterator<Item = std::ops::Range<usize>> {
    (0..n.div_ceil(len)).into_par_iter().map(move |c| c * len..((c + 1) * len).min(n))
}

/// The reduction of an argmax over `(slot, value)` pairs: the larger value, the lower slot among
/// equals (NaN values never win), so a parallel reduction finds the same slot on any thread
/// count.
pub(crate) fn larger_lower_slot(a: (usize, f64), b: (usize, f64)) -> (usize, f64) {
    if b.1 > a.1 || (b.1 == a.1 && b.0 < a.0) { b } else { a }
}

/// A deterministic parallel sum of `f(i)` over fluid particles: each chunk of slots summed in
/// slot order, the chunks' sums added in chunk order.
pub fn fluid_sum<T, F>(parts: &Particles, f: F) -> T
where
    T: Send + Copy + Default + std::ops::Add<Output = T>,
    F: Fn(usize) -> T + Sync,
{
    let fluid = |i: &usize| parts.kind[*i] == Kind::Fluid;
    let partial: Vec<T> =
        slot_chunks(parts.len(), SUM_CHUNK).map(|r| r.filter(fluid).fold(T::default(), |s, i| s + f(i))).collect();
    partial.into_iter().fold(T::default(), |a, b| a + b)
}

/// A parallel reduction of `f(i)` over fluid particles by `op` from `identity`, for an `op`
/// whose result does not depend on the order it combines in (a maximum, a minimum,
/// [`larger_lower_slot`]): then any thread count gives the same value.
pub(crate) fn fluid_reduce<T, F, Op>(parts: &Particles, identity: T, f: F, op: Op) -> T
where
    T: Send + Sync + Copy,
    F: Fn(usize) -> T + Sync,
    Op: Fn(T, T) -> T + Sync + Send,
{
    let fluid = |i: &usize| parts.kind[*i] == Kind::Fluid;
    slot_chunks(parts.len(), SUM_CHUNK).map(|r| r.filter(fluid).map(&f).fold(identity, &op)).reduce(|| identity, &op)
}

/// Whole-system figures at one instant.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Diagnostics {
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Kinetic energy sum m |v|^2 / 2 (J/m).
    pub kinetic_energy: f64,
    /// Total fluid mass (kg/m).
    pub mass: f64,
    /// Total fluid momentum (kg m/s per m).
    pub momentum: [f64; 2],
    /// Largest fluid speed (m/s).
    pub v_max: f64,
    /// Smallest `rho/rho0 - 1` over the fluid.
    pub density_err_min: f64,
    /// Largest `rho/rho0 - 1` over the fluid.
    pub density_err_max: f64,
}

/// Computes [`Diagnostics`].
pub fn diagnostics(parts: &Particles, rho0: f64) -> Diagnostics {
    let ke = fluid_sum(parts, |i| 0.5 * parts.m[i] * parts.v[i].length_squared());
    let mass = fluid_sum(parts, |i| parts.m[i]);
    let mom: DVec2 = fluid_sum(parts, |i| parts.m[i] * parts.v[i]);
    let none = (0.0, f64::INFINITY, f64::NEG_INFINITY);
    let bounds = |a: (f64, f64, f64), b: (f64, f64, f64)| (a.0.max(b.0), a.1.min(b.1), a.2.max(b.2));
    let of = |i: usize| {
        let e = parts.rho[i] / rho0 - 1.0;
        (parts.v[i].length_squared(), e, e)
    };
    let (v2, lo, hi) = fluid_reduce(parts, none, of, bounds);
    let n = parts.fluid_count();
    Diagnostics {
        fluid_particles: n,
        kinetic_energy: ke,
        mass,
        momentum: mom.to_array(),
        v_max: v2.sqrt(),
        density_err_min: if n > 0 { lo } else { 0.0 },
        density_err_max: if n > 0 { hi } else { 0.0 },
    }
}

/// What went wrong with one particle.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// Slot of the particle at the time of the check.
    pub slot: usize,
    /// Which quantity.
    pub quantity: &'static str,
    /// Its value.
    pub value: f64,
    /// What was allowed.
    pub limit: String,
}

/// Finds the lowest-slot fluid particle that is not finite, whose density is outside
/// `rho0 (1 +- density_bound)`, or that left the domain (grown by `margin` on closed axes).
pub fn check_stability(
    p: &Particles,
    domain: &Domain,
    rho0: f64,
    density_bound: f64,
    margin: f64,
) -> Option<Violation> {
    // A cheap test over every particle in parallel, then the message for the first one that
    // fails it (building a candidate violation per particle cost 8% of a step).
    let sound = |i: usize| {
        let (x, v) = (p.x[i], p.v[i]);
        let e = p.rho[i] / rho0 - 1.0;
        p.kind[i] != Kind::Fluid
            || (x.is_finite()
                && v.is_finite()
                && e.is_finite()
                && e.abs() <= density_bound
                && domain.contains_closed(x, margin))
    };
    let i = slot_chunks(p.len(), SUM_CHUNK).find_map_first(|mut r| r.find(|&i| !sound(i)))?;
    let bad = |quantity, value: f64, limit: String| Some(Violation { slot: i, quantity, value, limit });
    let (x, v, rho) = (p.x[i], p.v[i], p.rho[i]);
    if !x.is_finite() {
        return bad("position", if x.x.is_finite() { x.y } else { x.x }, "finite".into());
    }
    if !v.is_finite() {
        return bad("velocity", if v.x.is_finite() { v.y } else { v.x }, "finite".into());
    }
    let e = rho / rho0 - 1.0;
    if !e.is_finite() || e.abs() > density_bound {
        return bad("density rho/rho0 - 1", e, format!("|rho/rho0 - 1| <= {density_bound}"));
    }
    let out_x = !domain.periodic[0] && (x.x < domain.min.x - margin || x.x > domain.max.x + margin);
    bad(
        if out_x { "position x" } else { "position y" },
        if out_x { x.x } else { x.y },
        format!("inside the domain [{:?}, {:?}] grown by {margin:.3e} m", domain.min.to_array(), domain.max.to_array()),
    )
}
