//! The neighbour cache: the cell grids and the Verlet neighbour lists of the particle store, and
//! the policy that decides when they are stale. Lists hold the pairs within
//! `2 max(h_i, h_j) + margin` (the margin a skin of `SimParams::skin h_min`) and are rebuilt
//! only once some particle has moved half the margin since the last build, when the particle set
//! changed, or at a re-sort of the store into cell order (every `SimParams::resort_every`
//! steps). The boundaries (`boundaries.rs`: the open ones) add and remove their particles just
//! before a rebuild, when the lists are remade anyway.

use super::diagnostics::{larger_lower_slot, slot_chunks};
use super::domain::Domain;
use super::neighbors::{CellGrid, LevelGrids, NeighborList};
use super::particles::Particles;
use super::{SimParams, integrate, kernel};
use glam::DVec2;
use serde::Serialize;

/// Why the lists were rebuilt, counted over a run (the summary's `neighbour_rebuilds`): the
/// particle set changed (a refinement pass, an open boundary, particles moved by hand), a
/// particle moved half the skin, or only the scheduled re-sort was due. A rebuild is counted
/// under the first of these that holds.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RebuildCauses {
    /// Rebuilds for a changed particle set (also those of a refinement pass at a re-sort).
    pub particle_set: u64,
    /// Rebuilds because some particle had moved half the skin since the last build, by the
    /// refinement level of the particle that had moved farthest (index = level, 0 the base
    /// spacing).
    pub moved_by_level: Vec<u64>,
    /// Of `moved_by_level`, those whose farthest particle's shifting speed `|delta_i|` (m/s)
    /// exceeded its flow speed `|v_i|`: the shifting, not the flow, used up the skin.
    pub moved_by_shifting: u64,
    /// Rebuilds at the re-sort into cell order alone (no particle had moved half the skin).
    pub resort: u64,
}

/// The grids and lists, with the positions they were built for.
#[derive(Default)]
pub(crate) struct NeighbourCache {
    /// The grid of the coarsest support, used for the re-sort's permutation.
    grid: CellGrid,
    /// One grid per refinement level (the lists' and the open boundaries' searches).
    pub(crate) levels: LevelGrids,
    /// The neighbour lists.
    pub(crate) nbrs: NeighborList,
    /// Positions at the last build (empty: stale).
    x_built: Vec<DVec2>,
    /// The margin beyond the support the lists were built with (m).
    pub(crate) margin_built: f64,
    /// The step whose rebuild last re-sorted the store.
    last_resort_step: u64,
    /// Why each rebuild since the start was made.
    pub(crate) causes: RebuildCauses,
}

impl NeighbourCache {
    /// Forces a rebuild at the next refresh (after particles were moved by hand).
    pub(crate) fn invalidate(&mut self) {
        self.x_built.clear();
    }

    /// The square of the largest displacement (m^2) of any particle since the lists were built
    /// (infinite when they were built for another particle set).
    pub(crate) fn moved2_since_build(&self, parts: &Particles, d: &Domain) -> f64 {
        self.farthest_since_build(parts, d).map_or(f64::INFINITY, |(_, d2)| d2)
    }

    /// The particle that has moved farthest since the lists were built (the lowest slot among
    /// equals, so the same for any thread count) and the square of its displacement (m^2);
    /// `None` when they were built for another particle set.
    fn farthest_since_build(&self, parts: &Particles, d: &Domain) -> Option<(usize, f64)> {
        use rayon::prelude::*;
        if self.x_built.len() != parts.len() {
            return None;
        }
        let moved = |i: usize| (i, d.delta(parts.x[i], self.x_built[i]).length_squared());
        let found = slot_chunks(parts.len(), 4096)
            .map(|r| r.map(moved).fold((0, f64::NEG_INFINITY), larger_lower_slot))
            .reduce(|| (0, f64::NEG_INFINITY), larger_lower_slot);
        // At least 0, as a maximum from 0 (an empty store, or one of NaN positions, moved by nothing).
        Some((found.0, found.1.max(0.0)))
    }

    /// Counts a rebuild under its cause: `farthest` from [`Self::farthest_since_build`],
    /// `moved` whether that particle had used up half the margin.
    fn count_cause(&mut self, parts: &Particles, farthest: Option<(usize, f64)>, moved: bool) {
        let c = &mut self.causes;
        match farthest {
            None => c.particle_set += 1,
            Some((i, _)) if moved => {
                let level = parts.level[i] as usize;
                if c.moved_by_level.len() <= level {
                    c.moved_by_level.resize(level + 1, 0);
                }
                c.moved_by_level[level] += 1;
                if parts.shift[i].length_squared() > parts.v[i].length_squared() {
                    c.moved_by_shifting += 1;
                }
            }
            Some(_) => c.resort += 1,
        }
    }

    /// Whether the store is due for its re-sort by cell (every `every` steps) at the rebuild of
    /// the step after `steps` (or the one standing for it).
    pub(crate) fn resort_due(&self, steps: u64, every: u64) -> bool {
        every > 0 && steps + 1 >= self.last_resort_step + every
    }

    /// [`NeighbourCache::resort_due`], counting the re-sort as made (the caller makes it).
    pub(crate) fn take_resort(&mut self, steps: u64, every: u64) -> bool {
        let due = self.resort_due(steps, every);
        if due {
            self.last_resort_step = steps + 1;
        }
        due
    }

    /// Whether the next step will rebuild the lists anyway: a re-sort is due, or a particle
    /// moving at the fastest speed for one more step of `dt` would leave half the margin.
    pub(crate) fn rebuild_imminent(&self, parts: &Particles, d: &Domain, steps: u64, every: u64, dt: f64) -> bool {
        if self.resort_due(steps, every) {
            return true;
        }
        let v_max = integrate::fluid_speed_max(parts);
        let next = self.moved2_since_build(parts, d).sqrt() + dt * v_max;
        2.0 * next >= self.margin_built
    }

    /// Rebuilds the grids and lists if they are stale (or `resort`, which first re-sorts the
    /// store into cell order): `before_build` (the boundaries adding and removing their
    /// particles) runs first. Returns whether it rebuilt.
    pub(crate) fn refresh(
        &mut self,
        parts: &mut Particles,
        params: &SimParams,
        resort: bool,
        before_build: impl FnOnce(&mut Particles),
    ) -> bool {
        // Stale once some particle has moved half the skin (or the particle set changed).
        let farthest = self.farthest_since_build(parts, &params.domain);
        let moved = farthest.is_some_and(|(_, d2)| 4.0 * d2 >= self.margin_built * self.margin_built);
        if !(resort || moved || farthest.is_none()) {
            return false;
        }
        self.count_cause(parts, farthest, moved);
        before_build(parts);
        let margin = params.skin * parts.h_min();
        if resort {
            // Cells of the coarsest support (the permutation's order; finer cells measured no
            // better): spatial neighbours end up close in memory.
            let width = kernel::SUPPORT * parts.h_max() + margin;
            self.grid.build_cells(parts, &params.domain, width);
            let perm = self.grid.cell_order().to_vec();
            parts.permute(&perm);
        }
        self.levels.build(parts, &params.domain, margin);
        self.nbrs.build_levels(&self.levels, parts, &params.domain, margin);
        self.x_built.clone_from(&parts.x);
        self.margin_built = margin;
        true
    }

    /// The particles of `0..n` a pass visits (those with `visits(slot)`) and their list
    /// entries, for the `evaluations` and `interactions` counters.
    pub(crate) fn list_work(&self, n: usize, visits: impl Fn(usize) -> bool + Sync) -> (u64, u64) {
        use rayon::prelude::*;
        let add = |(c, e): (u64, u64), (dc, de): (u64, u64)| (c + dc, e + de);
        slot_chunks(n, 4096)
            .map(|r| r.filter(|&i| visits(i)).map(|i| (1, self.nbrs.of(i).len() as u64)).fold((0, 0), add))
            .reduce(|| (0, 0), add)
    }
}
