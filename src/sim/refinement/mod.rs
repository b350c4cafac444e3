//! Dynamic refinement: splitting where a zone asks for finer particles, coalescing where the
//! target is coarser (method sections 3 to 5).
//!
//! Each refinement pass is *tag* (parallel and pure: every fluid particle compares its mass
//! with the target mass `rho0 dx_t(x)^2` of its position and, for merge candidates, picks its
//! closest candidate neighbour), then *mutate* (serial, through the particle store: daughters
//! appended, merged particles written in place, the rest removed in one stable compaction),
//! then the caller rebuilds the neighbour lists. Daughters carry their mother's rates (`a`,
//! `drho`, `shift`) and a merged particle its pair's mass-weighted ones, so no rate pass is
//! needed before the next step's kick.
//!
//! With `R = m / m_target`: split when `R > r_split`, merge candidates when `R < r_merge`, and a
//! pair merges only if its merged mass stays below `r_merge_max` times both targets and each is
//! the other's closest candidate (so each particle merges at most once per pass). Hysteresis:
//! a split's lightest daughter has `R >= lambda_min r_split`, which must be at least `r_merge`,
//! or daughters would merge straight back; scene validation enforces it. Coarsening goes by
//! pairs, so daughters of mass `m/4` (the default square split) come back as `m/2` then `m`:
//! `r_merge` must exceed 1/2 for the halves to merge again, and `r_merge_max` must let their
//! pair (1.0) through. Defaults: `r_merge` 0.6, `r_merge_max` 1.2, so `r_split` = 1.02 x 0.6 /
//! 0.25 = 2.45: a zone splits particles once it asks for `dx / 1.57` or finer. (With the
//! paper's hexagon, `lambda_min` 0.114, the band is 8.9 wide and the scene must set
//! `r_merge = 0.4`, `r_merge_max = 1.0` for a zone at dx/2 to split.)

pub mod gradient;
pub mod lab;
pub mod merge;
pub mod split;
pub mod zones;

use super::domain::Domain;
use super::kernel::Kernel;
use super::neighbors::NeighborList;
use super::particles::{Kind, NewParticle, Particles};
use glam::DVec2;
use merge::{MergeDensity, MergeH, MergeInput};
use rayon::prelude::*;
use split::{SplitH, SplitRule};
use zones::Zone;

/// Refinement settings, fixed for a run (the zones, which may change between steps, are the
/// refiner's: [`crate::sim::Simulation::zones_mut`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RefineParams {
    /// The solved split.
    pub rule: SplitRule,
    /// Daughters' smoothing length.
    pub split_h: SplitH,
    /// How the split pattern is turned.
    pub orient: split::Orient,
    /// What the daughters start from ([`gradient::SplitField`]).
    pub split_field: gradient::SplitField,
    /// Merged smoothing length.
    pub merge_h: MergeH,
    /// Merged density.
    pub merge_density: MergeDensity,
    /// Split when `m / m_target > r_split`.
    pub r_split: f64,
    /// Merge candidates: `m / m_target < r_merge`.
    pub r_merge: f64,
    /// Merged mass must stay below `r_merge_max m_target`.
    pub r_merge_max: f64,
    /// Transition band (m): the target spacing doubles over this distance outside a zone.
    pub band: f64,
    /// Base spacing (m).
    pub base_dx: f64,
    /// Smoothing length over spacing.
    pub h_over_dx: f64,
    /// Reference density (kg/m^3).
    pub rho0: f64,
    /// The fewest steps between passes (a pass runs at a step whose neighbour rebuild is due).
    pub every: u64,
    /// Particle budget (all kinds): a split that would take the count above it is not made
    /// (counted in [`RefineCounts::refused`]). `usize::MAX`: no budget.
    pub max_particles: usize,
}

impl RefineParams {
    /// Target mass (kg/m) at `x` in `domain` under `zones` (they reach across its periodic
    /// edges).
    pub fn target_mass(&self, zones: &[Zone], x: DVec2, domain: &Domain) -> f64 {
        let dx = zones::target_dx(zones, self.base_dx, self.band, x, domain);
        self.rho0 * dx * dx
    }

    /// Refinement level of a particle of mass `m`: the number of splits that would give it,
    /// `round(ln(m0/m) / ln(n))`, `n` the number of daughters.
    pub fn level_of(&self, m: f64) -> u8 {
        let m0 = self.rho0 * self.base_dx * self.base_dx;
        let n = self.rule.lambda.iter().filter(|&&l| l > 0.0).count().max(2) as f64;
        ((m0 / m).ln() / n.ln()).round().clamp(0.0, 255.0) as u8
    }
}

/// What one pass did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RefineCounts {
    /// Mothers split.
    pub splits: u64,
    /// Pairs merged.
    pub merges: u64,
    /// Splits not made because they would have exceeded the particle budget.
    pub refused: u64,
}

#[derive(Clone, Copy, PartialEq)]
enum Tag {
    Keep,
    Split,
    Merge,
}

/// One refinement pass: `tag`, `merge_partners`, `merged_states`, then `apply`.
/// Returns what it did; the particle set is changed in place.
pub fn refine(
    parts: &mut Particles,
    nbrs: &NeighborList,
    domain: &Domain,
    kernel: &Kernel,
    rp: &RefineParams,
    zones: &[Zone],
) -> RefineCounts {
    let (targets, tags) = tag(parts, domain, rp, zones);
    if tags.iter().all(|t| *t == Tag::Keep) {
        return RefineCounts::default();
    }
    let pairs = merge_partners(parts, nbrs, domain, rp, &targets, &tags);
    let merged = merged_states(parts, nbrs, domain, kernel, rp, &pairs);
    // The particles whose rates lose a neighbour or a neighbour's state: each mother and merged
    // pair and their list neighbours (the daughters are marked as they are made).
    let changed = (0..parts.len()).filter(|&i| tags[i] == Tag::Split).chain(pairs.iter().flat_map(|&(a, b)| [a, b]));
    for i in changed.collect::<Vec<_>>() {
        parts.stale[i] = true;
        for &j in nbrs.of(i) {
            parts.stale[j as usize] = true;
        }
    }
    let grads: Vec<Option<gradient::FieldGradient>> = if rp.split_field == gradient::SplitField::Gradient {
        (0..parts.len())
            .into_par_iter()
            .with_min_len(1024)
            .map(|i| {
                (tags[i] == Tag::Split).then(|| gradient::field_gradient(parts, nbrs, domain, kernel, i)).flatten()
            })
            .collect()
    } else {
        Vec::new()
    };
    apply(parts, domain, rp, &tags, &pairs, &merged, &grads)
}

/// Tags every fluid particle (parallel, pure): with `R = m / m_target` of its position, split
/// when `R > r_split`, merge candidate when `R < r_merge`, else keep. Returns the target masses
/// (kg/m) and the tags, by slot.
fn tag(parts: &Particles, domain: &Domain, rp: &RefineParams, zones: &[Zone]) -> (Vec<f64>, Vec<Tag>) {
    (0..parts.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|i| {
            if parts.kind[i] != Kind::Fluid {
                return (0.0, Tag::Keep);
            }
            let mt = rp.target_mass(zones, parts.x[i], domain);
            let r = parts.m[i] / mt;
            let t = if r > rp.r_split {
                Tag::Split
            } else if r < rp.r_merge {
                Tag::Merge
            } else {
                Tag::Keep
            };
            (mt, t)
        })
        .unzip()
}

/// The pairs to merge, `(a, b)` with `a < b`: mutually closest merge candidates within each
/// other's pair radius whose merged mass stays below `r_merge_max` times both targets (parallel
/// search, pure). Equal distances go to the lower slot.
fn merge_partners(
    parts: &Particles,
    nbrs: &NeighborList,
    domain: &Domain,
    rp: &RefineParams,
    targets: &[f64],
    tags: &[Tag],
) -> Vec<(usize, usize)> {
    let n = parts.len();
    let best: Vec<Option<u32>> = (0..n)
        .into_par_iter()
        .with_min_len(1024)
        .map(|a| {
            if tags[a] != Tag::Merge {
                return None;
            }
            let mut best: Option<(f64, u32)> = None;
            for &b in nbrs.of(a) {
                let bu = b as usize;
                if tags[bu] != Tag::Merge || parts.kind[bu] != Kind::Fluid {
                    continue;
                }
                if parts.m[a] + parts.m[bu] > rp.r_merge_max * targets[a].min(targets[bu]) {
                    continue;
                }
                let r2 = domain.delta(parts.x[a], parts.x[bu]).length_squared();
                let rad = super::kernel::pair_radius(parts.h[a], parts.h[bu]);
                if r2 >= rad * rad {
                    continue; // in the lists' skin only
                }
                if best.is_none_or(|(d, j)| r2 < d || (r2 == d && b < j)) {
                    best = Some((r2, b));
                }
            }
            best.map(|(_, j)| j)
        })
        .collect();
    (0..n)
        .filter_map(|a| {
            let b = best[a]? as usize;
            (a < b && best[b] == Some(a as u32)).then_some((a, b))
        })
        .collect()
}

/// The merged particle of each pair, from the state before any change (parallel, pure).
fn merged_states(
    parts: &Particles,
    nbrs: &NeighborList,
    domain: &Domain,
    kernel: &Kernel,
    rp: &RefineParams,
    pairs: &[(usize, usize)],
) -> Vec<merge::Merged> {
    let input = |i: usize, near: DVec2| MergeInput {
        x: near - domain.delta(near, parts.x[i]),
        v: parts.v[i],
        m: parts.m[i],
        h: parts.h[i],
        rho: parts.rho[i],
    };
    pairs
        .par_iter()
        .map(|&(a, b)| {
            let ia = input(a, parts.x[a]);
            let ib = input(b, parts.x[a]);
            let resummed = (rp.merge_density == MergeDensity::Summation).then(|| {
                let xm = merge::merged_position(&ia, &ib);
                let (mut num, mut den) = (0.0, 0.0);
                for j in nbrs.of(a).iter().map(|&j| j as usize).chain(std::iter::once(a)) {
                    if parts.kind[j] != Kind::Fluid {
                        continue;
                    }
                    let w = kernel.w(domain.delta(xm, parts.x[j]).length(), parts.h[j]);
                    num += parts.m[j] * w;
                    den += parts.m[j] / parts.rho[j] * w;
                }
                num / den
            });
            merge::merge(kernel, &ia, &ib, rp.h_over_dx, rp.merge_h, rp.merge_density, resummed)
        })
        .collect()
}

/// Changes the particle set (serial, through the store): each merged particle written over its
/// pair's lower slot with the pair's mass-weighted rates, the higher slot removed; then, in slot
/// order while the particle budget allows, each split's daughters appended with the mother's
/// rates and the mother removed.
fn apply(
    parts: &mut Particles,
    domain: &Domain,
    rp: &RefineParams,
    tags: &[Tag],
    pairs: &[(usize, usize)],
    merged: &[merge::Merged],
    grads: &[Option<gradient::FieldGradient>],
) -> RefineCounts {
    let n = parts.len();
    let mut remove = vec![false; n];
    let mut counts = RefineCounts::default();
    apply_merges(parts, domain, rp, pairs, merged, &mut remove, &mut counts);
    apply_splits(parts, domain, rp, tags, grads, n - pairs.len(), &mut remove, &mut counts);
    if counts.splits + counts.merges > 0 {
        parts.remove_marked(&remove);
    }
    counts
}

/// Writes each merged particle over its pair's lower slot, with the pair's mass-weighted
/// rates, and marks the higher slot for removal.
fn apply_merges(
    parts: &mut Particles,
    domain: &Domain,
    rp: &RefineParams,
    pairs: &[(usize, usize)],
    merged: &[merge::Merged],
    remove: &mut [bool],
    counts: &mut RefineCounts,
) {
    for (&(a, b), mg) in pairs.iter().zip(merged) {
        let (wa, wb) = (parts.m[a] / mg.m, parts.m[b] / mg.m);
        // Per-level stepping's finer-bin share is folded in: the pass's caller evaluates the
        // new set's rates again before their bins are used.
        parts.a[a] = wa * (parts.a[a] + parts.a_x[a]) + wb * (parts.a[b] + parts.a_x[b]);
        parts.a_x[a] = DVec2::ZERO;
        parts.drho[a] = wa * parts.drho[a] + wb * parts.drho[b];
        parts.shift[a] = wa * parts.shift[a] + wb * parts.shift[b];
        parts.overwrite(
            a,
            NewParticle {
                x: domain.wrap(mg.x),
                v: mg.v,
                rho: mg.rho,
                m: mg.m,
                h: mg.h,
                kind: Kind::Fluid,
                level: rp.level_of(mg.m),
                group: 0,
                open: 0,
            },
        );
        remove[b] = true;
        counts.merges += 1;
    }
}

/// Appends each split's daughters (in slot order, while the budget allows `live` more) with
/// the mother's rates, and marks the mother for removal. With `grads` (one entry per slot,
/// [`gradient::SplitField::Gradient`]) a daughter takes its mother's velocity and density
/// extrapolated to its position; otherwise (or a `None` entry) copies of them.
#[allow(clippy::too_many_arguments)]
fn apply_splits(
    parts: &mut Particles,
    domain: &Domain,
    rp: &RefineParams,
    tags: &[Tag],
    grads: &[Option<gradient::FieldGradient>],
    mut live: usize,
    remove: &mut Vec<bool>,
    counts: &mut RefineCounts,
) {
    // The slots before any daughter: `remove` has one entry per particle so far.
    let n = remove.len();
    for i in 0..n {
        if tags[i] != Tag::Split {
            continue;
        }
        let ds = split::daughters(
            &rp.rule,
            parts.x[i],
            parts.v[i],
            parts.m[i],
            parts.h[i],
            parts.rho[i],
            rp.h_over_dx,
            rp.split_h,
            rp.orient,
        );
        if live + ds.len() - 1 > rp.max_particles {
            counts.refused += 1;
            continue;
        }
        live += ds.len() - 1;
        let (a, drho, shift, rho) = (parts.a[i] + parts.a_x[i], parts.drho[i], parts.shift[i], parts.rho[i]);
        let (x0, v0, grad) = (parts.x[i], parts.v[i], grads.get(i).copied().flatten());
        for d in ds {
            let (v, rho) = grad.map_or((v0, rho), |g| g.at(v0, rho, d.x - x0));
            let k = parts.push(NewParticle {
                x: domain.wrap(d.x),
                v,
                rho,
                m: d.m,
                h: d.h,
                kind: Kind::Fluid,
                level: rp.level_of(d.m),
                group: 0,
                open: 0,
            });
            parts.a[k] = a;
            parts.stale[k] = true;
            parts.drho[k] = drho;
            parts.shift[k] = shift;
            remove.push(false);
        }
        remove[i] = true;
        counts.splits += 1;
    }
}

#[cfg(test)]
mod tests {
    //! Each stage of a pass on four particles in a row, base spacing 0.01 m, no zone (target
    //! mass `rho0 dx^2` = 0.1 kg/m): masses 0.3 (split), 0.04, 0.04 and 0.04 (merge
    //! candidates) at x = 0, 0.03, 0.038 and 0.047 m.
    use super::*;
    use crate::sim::kernel::KernelKind;
    use crate::sim::neighbors::CellGrid;
    use crate::sim::particles::NewParticle;
    use split::{Orient, Pattern};

    fn setup() -> (Particles, NeighborList, Domain, Kernel, RefineParams) {
        let kernel = Kernel::new(KernelKind::WendlandC2);
        let domain = Domain { min: DVec2::ZERO, max: DVec2::splat(1.0), periodic: [false, false] };
        let mut parts = Particles::new();
        for (x, m) in [(0.0, 0.3), (0.03, 0.04), (0.038, 0.04), (0.047, 0.04)] {
            let h = 1.3 * (m / 1000.0f64).sqrt();
            let v = DVec2::new(x, 1.0);
            parts.push(NewParticle {
                x: DVec2::new(0.5 + x, 0.5),
                v,
                rho: 1000.0,
                m,
                h,
                kind: Kind::Fluid,
                level: 0,
                group: 0,
                open: 0,
            });
        }
        let mut grid = CellGrid::default();
        grid.build(&parts, &domain, crate::sim::kernel::SUPPORT * parts.h_max());
        let mut nbrs = NeighborList::default();
        nbrs.build(&grid, &parts, &domain);
        let rule = SplitRule::solve_for(&kernel, Pattern::Square, 0.272, 0.9, SplitH::Spacing);
        let rp = RefineParams {
            rule,
            split_h: SplitH::Spacing,
            orient: Orient::Axes,
            split_field: gradient::SplitField::Copy,
            merge_h: MergeH::Spacing,
            merge_density: MergeDensity::Volume,
            r_split: 2.45,
            r_merge: 0.6,
            r_merge_max: 1.2,
            band: 0.0,
            base_dx: 0.01,
            h_over_dx: 1.3,
            rho0: 1000.0,
            every: 1,
            max_particles: usize::MAX,
        };
        (parts, nbrs, domain, kernel, rp)
    }

    #[test]
    fn tag_compares_each_mass_with_its_target() {
        let (parts, _, domain, _, rp) = setup();
        let (targets, tags) = tag(&parts, &domain, &rp, &[]);
        assert!(targets.iter().all(|t| (t - 0.1).abs() < 1e-15), "{targets:?}");
        assert!(tags == [Tag::Split, Tag::Merge, Tag::Merge, Tag::Merge]);
    }

    #[test]
    fn partners_are_mutually_closest_within_the_mass_bound() {
        // 1-2 are 0.008 apart, 2-3 0.009: 1 and 2 pick each other, 3's closest (2) is taken,
        // so 3 stays. Merged mass 0.08 < 1.2 x 0.1.
        let (parts, nbrs, domain, _, mut rp) = setup();
        let (targets, tags) = tag(&parts, &domain, &rp, &[]);
        assert_eq!(merge_partners(&parts, &nbrs, &domain, &rp, &targets, &tags), vec![(1, 2)]);
        // A bound below the pair's mass: nothing merges.
        rp.r_merge_max = 0.7;
        assert!(merge_partners(&parts, &nbrs, &domain, &rp, &targets, &tags).is_empty());
    }

    #[test]
    fn merged_states_conserve_mass_centroid_and_momentum() {
        let (parts, nbrs, domain, kernel, rp) = setup();
        let m = merged_states(&parts, &nbrs, &domain, &kernel, &rp, &[(1, 2)]);
        let (ma, mb) = (parts.m[1], parts.m[2]);
        assert!((m[0].m - (ma + mb)).abs() < 1e-15);
        let c = (ma * parts.x[1] + mb * parts.x[2]) / (ma + mb);
        assert!((m[0].x - c).length() < 1e-15);
        let p = ma * parts.v[1] + mb * parts.v[2];
        assert!((m[0].m * m[0].v - p).length() < 1e-15);
    }

    #[test]
    fn apply_replaces_pairs_and_mothers() {
        // One split into four, one merge of two: 4 - 1 + 4 - 1 = 6 particles, mass unchanged.
        let (mut parts, nbrs, domain, kernel, rp) = setup();
        let mass: f64 = parts.m.iter().sum();
        let c = refine(&mut parts, &nbrs, &domain, &kernel, &rp, &[]);
        assert_eq!((c.splits, c.merges, c.refused), (1, 1, 0));
        assert_eq!(parts.len(), 6);
        assert!((parts.m.iter().sum::<f64>() - mass).abs() < 1e-15);
        // With a budget of 5 particles the split is refused and counted.
        let (mut parts, nbrs, domain, kernel, mut rp) = setup();
        rp.max_particles = 5;
        let c = refine(&mut parts, &nbrs, &domain, &kernel, &rp, &[]);
        assert_eq!((c.splits, c.merges, c.refused), (0, 1, 1));
        assert_eq!(parts.len(), 3);
    }
}
