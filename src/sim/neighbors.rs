//! Neighbour search: a uniform cell grid (counting sort) and flat neighbour lists.
//!
//! Cells are at least the largest support radius `2 h_max` wide, so every pair that can interact
//! lies in the 3 x 3 block of cells around a particle. A pair `(i, j)` interacts when
//! `r_ij < 2 max(h_i, h_j)`: within *either* particle's support, which the variable-h
//! momentum equation needs (method section 6). Wall particles only gather fluid neighbours
//! (for pressure extrapolation); fluid particles gather fluid and wall neighbours.
//!
//! The lists are built in parallel over fixed chunks of particles, each chunk holding its own
//! flat `offsets + indices` arrays that are reused from step to step. The chunking does not depend
//! on the thread count and each list is filled in a fixed cell order, so the lists, and everything
//! computed from them, are identical with 1 or N threads.
//!
//! With a margin (a Verlet skin, [`NeighborList::build_with_margin`]) the lists also hold pairs
//! a little beyond the support and stay complete for several steps; users skip pairs outside
//! the support (`r >= 2 max(h_i, h_j)`), where every kernel term is zero anyway.
//!
//! [`brute_force`] is the O(N^2) oracle the tests compare against.

use super::domain::Domain;
use super::kernel::pair_radius;
use super::particles::{Kind, Particles};
use glam::DVec2;
use rayon::prelude::*;

/// Particles per list chunk (independent of the thread count: determinism).
pub const CHUNK: usize = 256;

/// A uniform grid of cells with particles counting-sorted into them.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    origin: DVec2,
    width: DVec2,
    n: [usize; 2],
    periodic: [bool; 2],
    /// `start[c]..start[c + 1]` indexes `order` for cell `c` (row-major, x fastest).
    start: Vec<u32>,
    /// Particle slots sorted by cell, in slot order within a cell.
    order: Vec<u32>,
    cell_of: Vec<u32>,
}

impl CellGrid {
    /// Builds the grid over all particles. `min_width` is the smallest cell width (the largest
    /// support radius). Periodic axes must hold at least 3 cells (checked by scene validation).
    pub fn build(&mut self, parts: &Particles, domain: &Domain, min_width: f64) {
        let n_p = parts.len();
        self.periodic = domain.periodic;
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for x in &parts.x {
            lo = lo.min(*x);
            hi = hi.max(*x);
        }
        if n_p == 0 {
            lo = domain.min;
            hi = domain.max;
        }
        for ax in 0..2 {
            if domain.periodic[ax] {
                let l = domain.max[ax] - domain.min[ax];
                let n = ((l / min_width).floor() as usize).max(1);
                self.n[ax] = n;
                self.origin[ax] = domain.min[ax];
                self.width[ax] = l / n as f64;
            } else {
                let ext = (hi[ax] - lo[ax]).max(0.0);
                let n = ((ext / min_width).floor() as usize + 1).min(1 << 14);
                self.n[ax] = n;
                self.origin[ax] = lo[ax];
                self.width[ax] = (ext / n as f64).max(min_width);
            }
        }
        let n_cells = self.n[0] * self.n[1];
        self.cell_of.resize(n_p, 0);
        let (origin, width, n) = (self.origin, self.width, self.n);
        parts.x.par_iter().zip(self.cell_of.par_iter_mut()).with_min_len(1024).for_each(|(x, c)| {
            let cx = (((x.x - origin.x) / width.x).floor() as isize).clamp(0, n[0] as isize - 1);
            let cy = (((x.y - origin.y) / width.y).floor() as isize).clamp(0, n[1] as isize - 1);
            *c = (cy as usize * n[0] + cx as usize) as u32;
        });
        self.start.clear();
        self.start.resize(n_cells + 1, 0);
        for &c in &self.cell_of {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            self.start[c + 1] += self.start[c];
        }
        self.order.resize(n_p, 0);
        let mut fill: Vec<u32> = self.start[..n_cells].to_vec();
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.order[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
    }

    /// Particle slots in cell order: a permutation that puts spatial neighbours next to each
    /// other in memory (used to re-sort the store).
    pub fn cell_order(&self) -> &[u32] {
        &self.order
    }

    /// Cells to visit along one axis around cell `c` (at most 3, each once).
    #[inline]
    fn axis_cells(c: isize, n: isize, periodic: bool) -> ([isize; 3], usize) {
        let mut out = [0isize; 3];
        let mut k = 0;
        if periodic && n < 3 {
            // Too few cells to wrap without visiting one twice: visit each cell once.
            for (slot, cell) in out.iter_mut().zip(0..n) {
                *slot = cell;
                k += 1;
            }
            return (out, k);
        }
        for d in -1..=1isize {
            let mut y = c + d;
            if y < 0 || y >= n {
                if !periodic {
                    continue;
                }
                y = y.rem_euclid(n);
            }
            out[k] = y;
            k += 1;
        }
        (out, k)
    }

    /// Calls `f(j)` for every particle in the 3 x 3 cells around cell `c`, in a fixed order.
    #[inline]
    fn for_each_candidate(&self, c: u32, mut f: impl FnMut(u32)) {
        let c = c as usize;
        let (cx, cy) = ((c % self.n[0]) as isize, (c / self.n[0]) as isize);
        let (nx, ny) = (self.n[0] as isize, self.n[1] as isize);
        let (ys, ky) = Self::axis_cells(cy, ny, self.periodic[1]);
        let (xs, kx) = Self::axis_cells(cx, nx, self.periodic[0]);
        for &y in &ys[..ky] {
            for &x in &xs[..kx] {
                let cell = (y * nx + x) as usize;
                for &j in &self.order[self.start[cell] as usize..self.start[cell + 1] as usize] {
                    f(j);
                }
            }
        }
    }
}

#[derive(Clone, Debug, Default)]
struct ListChunk {
    offsets: Vec<u32>,
    idx: Vec<u32>,
}

/// Flat neighbour lists, one per particle, stored in fixed-size chunks.
#[derive(Clone, Debug, Default)]
pub struct NeighborList {
    chunks: Vec<ListChunk>,
    len: usize,
}

impl NeighborList {
    /// Rebuilds the lists from a grid built over the same particles (pairs within either
    /// support, no margin).
    pub fn build(&mut self, grid: &CellGrid, parts: &Particles, domain: &Domain) {
        self.build_with_margin(grid, parts, domain, 0.0);
    }

    /// Rebuilds the lists with pairs within `2 max(h_i, h_j) + margin` (m): a Verlet skin, so
    /// that the lists stay complete while no particle has moved more than `margin / 2` since.
    /// The grid's cells must be at least `2 h_max + margin` wide.
    pub fn build_with_margin(&mut self, grid: &CellGrid, parts: &Particles, domain: &Domain, margin: f64) {
        let n = parts.len();
        self.len = n;
        let n_chunks = n.div_ceil(CHUNK);
        self.chunks.resize_with(n_chunks, ListChunk::default);
        let (x, h, kind) = (&parts.x, &parts.h, &parts.kind);
        self.chunks.par_iter_mut().enumerate().for_each(|(ci, chunk)| {
            chunk.offsets.clear();
            chunk.idx.clear();
            chunk.offsets.push(0);
            let end = ((ci + 1) * CHUNK).min(n);
            for i in ci * CHUNK..end {
                let (xi, hi, wall_i) = (x[i], h[i], kind[i] == Kind::Wall);
                grid.for_each_candidate(grid.cell_of[i], |j| {
                    let ju = j as usize;
                    if ju == i || (wall_i && kind[ju] == Kind::Wall) {
                        return;
                    }
                    let d = domain.delta(xi, x[ju]);
                    let rad = pair_radius(hi, h[ju]) + margin;
                    if d.length_squared() < rad * rad {
                        chunk.idx.push(j);
                    }
                });
                chunk.offsets.push(chunk.idx.len() as u32);
            }
        });
    }

    /// Neighbours of particle `i` (slots), in a fixed order.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        let c = &self.chunks[i / CHUNK];
        let k = i % CHUNK;
        &c.idx[c.offsets[k] as usize..c.offsets[k + 1] as usize]
    }

    /// Number of particles the lists were built for.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when built for no particle.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// The O(N^2) oracle: the same pair rule as [`NeighborList`], each list sorted by slot.
pub fn brute_force(parts: &Particles, domain: &Domain) -> Vec<Vec<u32>> {
    let n = parts.len();
    (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| {
                    if j == i || (parts.kind[i] == Kind::Wall && parts.kind[j] == Kind::Wall) {
                        return false;
                    }
                    let d = domain.delta(parts.x[i], parts.x[j]);
                    let rad = pair_radius(parts.h[i], parts.h[j]);
                    d.length_squared() < rad * rad
                })
                .map(|j| j as u32)
                .collect()
        })
        .collect()
}
