//! What evaluating each pair once saves (issue 41), measured before the solver's pass was built
//! and kept as its ceiling: the symmetric terms of the rate pass (the continuity divergence,
//! pressure and viscosity, with the solver's own pair formulas and kernel) over the solver's
//! own neighbour lists of the default Taylor-Green case, evaluated three ways on one thread:
//!
//! - **gather**: every particle sums over its whole list (each pair twice);
//! - **pair once**: every pair `i < j` is evaluated once and its terms added to both ends
//!   (`m_i a_ij = -m_j a_ji` for momentum; the divergence term with each side's volume), one
//!   thread writing anywhere: the ceiling of the arithmetic saving;
//! - **two-pass** (printed as a comment line): a thread-count-independent scheme that was
//!   tried and not taken: each pair `i < j` evaluated once into a buffer beside `i`'s list, then
//!   every particle gathering its sums from the buffer through a mirror index. The buffer's
//!   traffic eats the saving as N grows (and the mirror index costs a list build's time).
//!
//! The solver's pass (`src/sim/pair_once.rs`) colours the cells instead, so that threads
//! write disjoint particles; `cargo bench --bench throughput` measures it in the step.
//!
//! Reports the median time of each over the repetitions, their ratio, and the largest
//! difference between the results, relative to the largest acceleration and to the largest
//! sum of a particle's divergence terms' magnitudes (the divergence of the Taylor-Green field
//! nearly cancels): round-off, the sums being added in another order.
//!
//! `cargo bench --bench pair_once` (`-- --quick` for 3 repetitions instead of 7).

use glam::DVec2;
use std::path::Path;
use std::time::Instant;
use vrsph::scene::SceneSource;
use vrsph::sim::continuity::divergence_term;
use vrsph::sim::domain::Domain;
use vrsph::sim::kernel::{Kernel, pair_radius};
use vrsph::sim::momentum::{pressure_coeff, viscous_coeff};
use vrsph::sim::neighbors::NeighborList;
use vrsph::sim::particles::Particles;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// The inputs of the pass, copied out of a simulation.
struct Inputs<'a> {
    x: &'a [DVec2],
    v: &'a [DVec2],
    rho: &'a [f64],
    p: &'a [f64],
    m: &'a [f64],
    h: &'a [f64],
    nbrs: &'a NeighborList,
    domain: Domain,
    kernel: Kernel,
    nu: f64,
}

/// `(d, r2, F)` of a pair within its support, as the solver's pair function computes them.
#[inline(always)]
fn pair(s: &Inputs, i: usize, j: usize) -> Option<(DVec2, f64, f64)> {
    let d = s.domain.delta(s.x[i], s.x[j]);
    let r2 = d.length_squared();
    let rad = pair_radius(s.h[i], s.h[j]);
    if r2 >= rad * rad {
        return None;
    }
    Some((d, r2, s.kernel.f(r2.sqrt(), 0.5 * (s.h[i] + s.h[j]))))
}

fn gather(s: &Inputs, a: &mut [DVec2], drho: &mut [f64]) {
    for i in 0..s.x.len() {
        let (mut acc, mut div) = (DVec2::ZERO, 0.0);
        for &j in s.nbrs.of(i) {
            let j = j as usize;
            let Some((d, r2, f)) = pair(s, i, j) else { continue };
            let vij = s.v[i] - s.v[j];
            div += divergence_term(s.rho[i], s.m[j] / s.rho[j], vij.dot(d), f);
            acc += pressure_coeff(s.m[j], s.rho[i], s.rho[j], s.p[i], s.p[j], f) * d;
            acc += viscous_coeff(s.m[j], s.nu, r2, f, s.rho[i], s.rho[j], s.h[i], s.h[j]) * vij;
        }
        a[i] = acc;
        drho[i] = div;
    }
}

fn pair_once(s: &Inputs, a: &mut [DVec2], drho: &mut [f64]) {
    a.fill(DVec2::ZERO);
    drho.fill(0.0);
    for i in 0..s.x.len() {
        for &j in s.nbrs.of(i) {
            let j = j as usize;
            if j <= i {
                continue;
            }
            let Some((d, r2, f)) = pair(s, i, j) else { continue };
            let vij = s.v[i] - s.v[j];
            let vd = vij.dot(d);
            // The coefficients without the neighbour's mass: m_j c for i, -m_i c for j.
            let cp = pressure_coeff(1.0, s.rho[i], s.rho[j], s.p[i], s.p[j], f);
            let cv = viscous_coeff(1.0, s.nu, r2, f, s.rho[i], s.rho[j], s.h[i], s.h[j]);
            let t = cp * d + cv * vij;
            a[i] += s.m[j] * t;
            a[j] -= s.m[i] * t;
            drho[i] += divergence_term(s.rho[i], s.m[j] / s.rho[j], vd, f);
            drho[j] += divergence_term(s.rho[j], s.m[i] / s.rho[i], vd, f);
        }
    }
}

/// Flat copy of the lists with, for every entry `(i, j)` with `j < i`, the index of the entry
/// `(j, i)` in `j`'s list (`u32::MAX` for `j > i`).
struct Flat {
    start: Vec<usize>,
    idx: Vec<u32>,
    mirror: Vec<u32>,
}

fn flat(s: &Inputs) -> Flat {
    let n = s.x.len();
    let mut start = vec![0usize; n + 1];
    let mut idx = Vec::new();
    for i in 0..n {
        idx.extend_from_slice(s.nbrs.of(i));
        start[i + 1] = idx.len();
    }
    let mirror = (0..n)
        .flat_map(|i| {
            let (idx, start) = (&idx, &start);
            (start[i]..start[i + 1]).map(move |k| {
                let j = idx[k] as usize;
                if j > i {
                    return u32::MAX;
                }
                let pos = idx[start[j]..start[j + 1]].iter().position(|&q| q as usize == i).expect("symmetric");
                (start[j] + pos) as u32
            })
        })
        .collect();
    Flat { start, idx, mirror }
}

/// One pair's cached terms: `d`, `F`, and the symmetric pressure and viscous coefficients
/// without the neighbour's mass.
#[derive(Clone, Copy, Default)]
struct Cached {
    d: DVec2,
    f: f64,
    cp: f64,
    cv: f64,
}

/// Deterministic pair once: pass A evaluates each pair `i < j` once into its entry of `i`'s
/// list (any thread count: each entry written by its owner alone); pass B gathers every
/// particle's sum in its list's order, reading `j < i` pairs through the mirror index.
#[allow(clippy::needless_range_loop)]
fn two_pass(s: &Inputs, fl: &Flat, buf: &mut [Cached], a: &mut [DVec2], drho: &mut [f64]) {
    let n = s.x.len();
    for i in 0..n {
        for k in fl.start[i]..fl.start[i + 1] {
            let j = fl.idx[k] as usize;
            if j <= i {
                continue;
            }
            buf[k] = match pair(s, i, j) {
                Some((d, r2, f)) => Cached {
                    d,
                    f,
                    cp: pressure_coeff(1.0, s.rho[i], s.rho[j], s.p[i], s.p[j], f),
                    cv: viscous_coeff(1.0, s.nu, r2, f, s.rho[i], s.rho[j], s.h[i], s.h[j]),
                },
                None => Cached::default(),
            };
        }
    }
    for i in 0..n {
        let (mut acc, mut div) = (DVec2::ZERO, 0.0);
        for k in fl.start[i]..fl.start[i + 1] {
            let j = fl.idx[k] as usize;
            let c = if j > i {
                buf[k]
            } else {
                let c = buf[fl.mirror[k] as usize];
                Cached { d: -c.d, ..c }
            };
            if c.f == 0.0 {
                continue;
            }
            let vij = s.v[i] - s.v[j];
            div += divergence_term(s.rho[i], s.m[j] / s.rho[j], vij.dot(c.d), c.f);
            acc += s.m[j] * (c.cp * c.d + c.cv * vij);
        }
        a[i] = acc;
        drho[i] = div;
    }
}

/// The largest sum over a particle's pairs of the divergence terms' magnitudes.
fn term_scale(s: &Inputs) -> f64 {
    (0..s.x.len())
        .map(|i| {
            s.nbrs
                .of(i)
                .iter()
                .filter_map(|&j| {
                    let j = j as usize;
                    pair(s, i, j).map(|(d, _, f)| {
                        divergence_term(s.rho[i], s.m[j] / s.rho[j], (s.v[i] - s.v[j]).dot(d), f).abs()
                    })
                })
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

fn max_rel_diff(a: &[DVec2], b: &[DVec2]) -> f64 {
    let scale = a.iter().map(|v| v.length()).fold(0.0, f64::max);
    a.iter().zip(b).map(|(x, y)| (*x - *y).length()).fold(0.0, f64::max) / scale
}

fn time(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    median(
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn main() {
    let reps = if std::env::args().any(|a| a == "--quick") { 3 } else { 7 };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/taylor_green.toml");
    println!("# Taylor-Green (the case's kernel, h/dx and viscosity), one thread, median of {reps}");
    println!(
        "{:>8} {:>12} {:>12} {:>8} {:>14} {:>14}",
        "N", "gather ms", "once ms", "ratio", "a rel diff", "drho diff/terms"
    );
    for dx in ["0.01", "0.005", "0.0025"] {
        let src = SceneSource::open(&path, &[format!("resolution.dx={dx}")]).expect("scene");
        let sim = src.scene.build(1);
        let parts: &Particles = &sim.parts;
        let s = Inputs {
            x: &parts.x,
            v: &parts.v,
            rho: &parts.rho,
            p: &parts.p,
            m: &parts.m,
            h: &parts.h,
            nbrs: sim.neighbours(),
            domain: sim.params.domain,
            kernel: sim.params.kernel,
            nu: sim.params.nu.unwrap_or(0.0),
        };
        let n = parts.len();
        let (mut a1, mut d1) = (vec![DVec2::ZERO; n], vec![0.0; n]);
        let (mut a2, mut d2) = (vec![DVec2::ZERO; n], vec![0.0; n]);
        let tg = time(reps, || gather(&s, &mut a1, &mut d1));
        let to = time(reps, || pair_once(&s, &mut a2, &mut d2));
        let fl = flat(&s);
        let t_flat = time(reps, || {
            std::hint::black_box(flat(&s));
        });
        let mut buf = vec![Cached::default(); fl.idx.len()];
        let (mut a3, mut d3) = (vec![DVec2::ZERO; n], vec![0.0; n]);
        let t2 = time(reps, || two_pass(&s, &fl, &mut buf, &mut a3, &mut d3));
        println!(
            "# two-pass {n}: {:.2} ms (gather/two-pass {:.2}), mirror build {:.2} ms, a rel diff {:.2e}",
            t2 * 1e3,
            tg / t2,
            t_flat * 1e3,
            max_rel_diff(&a1, &a3)
        );
        // The divergence of the Taylor-Green field nearly cancels in each sum: compare with the
        // size of the sum's terms, not of the sum.
        let dscale = term_scale(&s);
        let ddiff = d1.iter().zip(&d2).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / dscale;
        println!(
            "{n:>8} {:>12.2} {:>12.2} {:>8.2} {:>14.2e} {:>14.2e}",
            tg * 1e3,
            to * 1e3,
            tg / to,
            max_rel_diff(&a1, &a2),
            ddiff
        );
    }
}
