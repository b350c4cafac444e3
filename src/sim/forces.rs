//! Forces on bodies from the fluid.
//!
//! The fluid particle `i` feels from the wall particle `j` the pair accelerations of the rate
//! pass (pressure, eq. 6; viscosity, eq. 7):
//!
//! ```text
//! m_i a_ij = m_i [ c^p_ij x_ij + c^nu_ij (v_i - v^_j) ]
//! ```
//!
//! and the wall particle feels `-m_i a_ij` (Newton's third law, the same pairs the rate pass
//! visits). The force on a group is the sum over its particles, the moment is taken about the
//! group's reference point:
//!
//! ```text
//! F = - sum_{j in body} sum_i m_i a_ij,     M = - sum_{j in body} (x_j - c) x sum_i m_i a_ij
//! ```
//!
//! so fluid plus walls conserve momentum to round-off: `sum_fluid m_i a_i = M_fluid g - sum_groups
//! F_group` (tests/suite/bodies.rs). Forces and moments are per metre of depth (N/m, N).

use super::diagnostics::slot_chunks;
use super::domain::Domain;
use super::momentum::{pressure_coeff, viscous_coeff};
use super::neighbors::NeighborList;
use super::particles::{Kind, Particles};
use super::rates::{Pair, RateParams, pair};
use glam::DVec2;
use rayon::prelude::*;

/// Force (N/m) and moment (N, counter-clockwise) on one wall group.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Load {
    /// Force from the fluid (N per m of depth).
    pub force: DVec2,
    /// Of `force`, the viscous terms' part (eq. 7's pairs; N per m of depth): the rest is the
    /// pressure's (eq. 6), the split the SPHERIC references give their drag in.
    pub viscous: DVec2,
    /// Moment about the group's reference point (N m per m of depth).
    pub moment: f64,
}

/// The loads on the wall groups `groups[k] = (group, reference point)`, in that order, from the
/// evaluation state the rate pass used (`x`, `v_eval`, `rho_eval`, `p`). Deterministic: each
/// wall particle's sum is formed in its list order, the particles' sums in slot order.
pub fn group_loads(
    parts: &Particles,
    nbrs: &NeighborList,
    domain: &Domain,
    rp: &RateParams,
    groups: &[(u16, DVec2)],
) -> Vec<Load> {
    let mut slot_of = vec![usize::MAX; groups.iter().map(|g| g.0 as usize + 1).max().unwrap_or(0)];
    for (k, g) in groups.iter().enumerate() {
        slot_of[g.0 as usize] = k;
    }
    let (x, h, m, kind, group) = (&parts.x, &parts.h, &parts.m, &parts.kind, &parts.group);
    let (v_eval, rho, p) = (&parts.v_eval, &parts.rho_eval, &parts.p);
    let kernel = rp.kernel;
    let nu = rp.nu.unwrap_or(0.0);
    let on_wall: Vec<(usize, DVec2, DVec2, f64)> = slot_chunks(parts.len(), 256)
        .flat_map_iter(|r| r.filter(|&j| kind[j] == Kind::Wall))
        .filter_map(|j| {
            let k = *slot_of.get(group[j] as usize)?;
            if k == usize::MAX {
                return None;
            }
            let (mut f, mut fv) = (DVec2::ZERO, DVec2::ZERO);
            for &i in nbrs.of(j) {
                let i = i as usize;
                if kind[i] != Kind::Fluid {
                    continue;
                }
                let Some(Pair { d, r2, f: fk, .. }) = pair(&kernel, domain, x[i], x[j], h[i], h[j]) else { continue };
                let mut a = pressure_coeff(m[j], rho[i], rho[j], p[i], p[j], fk) * d;
                if rp.nu.is_some() {
                    let av = viscous_coeff(m[j], nu, r2, fk, rho[i], rho[j], h[i], h[j]) * (v_eval[i] - v_eval[j]);
                    a += av;
                    fv -= m[i] * av;
                }
                f -= m[i] * a;
            }
            let arm = domain.delta(x[j], groups[k].1);
            Some((k, f, fv, arm.perp_dot(f)))
        })
        .collect();
    let mut out = vec![Load::default(); groups.len()];
    for (k, f, fv, mz) in on_wall {
        out[k].force += f;
        out[k].viscous += fv;
        out[k].moment += mz;
    }
    out
}

/// A body whose load the solver reports.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyParams {
    /// Name (the metrics columns `body.NAME.*`).
    pub name: String,
    /// Its wall group.
    pub group: u16,
    /// Reference speed for the coefficients (m/s).
    pub u_ref: f64,
    /// Reference length for the coefficients (m): the diameter or side across the stream.
    pub d_ref: f64,
    /// Unit vector of the stream relative to the body: drag is the force along it, lift the
    /// force along its left normal `(-s_y, s_x)`.
    pub stream: DVec2,
    /// Start of the averaging window of the summary (s).
    pub average_from: f64,
    /// The body's reference point at t = 0 (m): the moment's, and where a fixed body stays.
    pub center: DVec2,
}

impl BodyParams {
    /// Drag and lift coefficients `C = 2 F / (rho0 u_ref^2 d_ref)` of a force (N/m).
    pub fn coefficients(&self, force: DVec2, rho0: f64) -> (f64, f64) {
        let q = 0.5 * rho0 * self.u_ref * self.u_ref * self.d_ref;
        (force.dot(self.stream) / q, force.dot(self.stream.perp()) / q)
    }
}
