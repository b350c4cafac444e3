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

/// Refinement settings (the zones are live; the rest is fixed for a run).
#[derive(Clone, Debug, PartialEq)]
pub struct RefineParams {
    /// The solved split.
    pub rule: SplitRule,
    /// Daughters' smoothing length.
    pub split_h: SplitH,
    /// How the split pattern is turned.
    pub orient: split::Orient,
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
    /// The zones.
    pub zones: Vec<Zone>,
    /// Particle budget (all kinds): a split that would take the count above it is not made
    /// (counted in [`RefineCounts::refused`]). `usize::MAX`: no budget.
    pub max_particles: usize,
}

impl RefineParams {
    /// Target mass (kg/m) at `x` in `domain` (zones reach across its periodic edges).
    pub fn target_mass(&self, x: DVec2, domain: &Domain) -> f64 {
        let dx = zones::target_dx(&self.zones, self.base_dx, self.band, x, domain);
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

/// One refinement pass. Returns what it did; the particle set is changed in place.
pub fn refine(
    parts: &mut Particles,
    nbrs: &NeighborList,
    domain: &Domain,
    kernel: &Kernel,
    rp: &RefineParams,
) -> RefineCounts {
    let n = parts.len();
    // Tag (parallel, pure).
    let (targets, tags): (Vec<f64>, Vec<Tag>) = (0..n)
        .into_par_iter()
        .with_min_len(1024)
        .map(|i| {
            if parts.kind[i] != Kind::Fluid {
                return (0.0, Tag::Keep);
            }
            let mt = rp.target_mass(parts.x[i], domain);
            let r = parts.m[i] / mt;
            (
                mt,
                if r > rp.r_split {
                    Tag::Split
                } else if r < rp.r_merge {
                    Tag::Merge
                } else {
                    Tag::Keep
                },
            )
        })
        .unzip();
    if tags.iter().all(|t| *t == Tag::Keep) {
        return RefineCounts::default();
    }
    // Closest merge candidate of each candidate (parallel, pure). Ties: lower slot.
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

    // Pairs: mutual closest candidates, the lower slot keeps the result.
    let pairs: Vec<(usize, usize)> = (0..n)
        .filter_map(|a| {
            let b = best[a]? as usize;
            (a < b && best[b] == Some(a as u32)).then_some((a, b))
        })
        .collect();
    // Merged particles, computed from the state before any mutation (parallel, pure).
    let input = |i: usize, near: DVec2| MergeInput {
        x: near - domain.delta(near, parts.x[i]),
        v: parts.v[i],
        m: parts.m[i],
        h: parts.h[i],
        rho: parts.rho[i],
    };
    let merged: Vec<merge::Merged> = pairs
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
        .collect();

    // Mutate (serial).
    let mut remove = vec![false; n];
    let mut counts = RefineCounts::default();
    for (&(a, b), mg) in pairs.iter().zip(&merged) {
        let (wa, wb) = (parts.m[a] / mg.m, parts.m[b] / mg.m);
        parts.a[a] = wa * parts.a[a] + wb * parts.a[b];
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
            },
        );
        remove[b] = true;
        counts.merges += 1;
    }
    // Live particles once the merges are applied; splits go in slot order until the budget.
    let mut live = n - pairs.len();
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
        let (a, drho, shift, rho) = (parts.a[i], parts.drho[i], parts.shift[i], parts.rho[i]);
        for d in ds {
            let k = parts.push(NewParticle {
                x: domain.wrap(d.x),
                v: parts.v[i],
                rho,
                m: d.m,
                h: d.h,
                kind: Kind::Fluid,
                level: rp.level_of(d.m),
                group: 0,
            });
            parts.a[k] = a;
            parts.drho[k] = drho;
            parts.shift[k] = shift;
            remove.push(false);
        }
        remove[i] = true;
        counts.splits += 1;
    }
    if counts.splits + counts.merges > 0 {
        parts.remove_marked(&remove);
    }
    counts
}
