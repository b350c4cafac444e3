//! The pair terms at a resolution jump.
//!
//! The momentum-conserving pressure term (`momentum.rs`, eq. 6) and the continuity term (eq. 5)
//! are not even zeroth-order consistent where fluid particles of two smoothing lengths meet: the
//! kernel-gradient sum `sum_j V_j gradW_ij` of a particle next to the jump is not zero on any
//! arrangement that a split leaves, so a uniform or hydrostatic pressure pushes the particles
//! there, and the tank at rest with a zone written into it is stirred.
//!
//! [`JumpTreatment::Corrected`] evaluates, for a fluid particle with a fluid neighbour of another
//! smoothing length (the *jump band*), the pressure gradient in its difference form with the
//! kernel-gradient correction of Bonet & Lok (1999), and the velocity divergence with the same
//! correction:
//!
//! ```text
//! L_i = ( sum_j V_j (x_j - x_i) (x) gradW_ij )^-1          (2x2; the identity on a full lattice)
//! a_i^p    = -(1/rho_i) sum_j V_j (p_j - p_i) L_i gradW_ij
//! drho_i/dt =  rho_i    sum_j V_j (v_i - v_j) . L_i gradW_ij  (+ the diffusion term, unchanged)
//! ```
//!
//! Both are exact for a linear field on any arrangement of the neighbours, mixed smoothing
//! lengths included: a hydrostatic pressure is balanced by gravity across the jump. This is the
//! first-order consistent gradient that Muta, Negi and Ramachandran (2024) and Hu et al. build
//! their variable-resolution schemes on; here it is applied in the band only, and the
//! symmetric, momentum-conserving form keeps every other pair. The price: the band's pressure
//! pairs are no longer antisymmetric, so linear momentum is exact only without a jump and
//! drifts with one (measured in `tests/suite/jump.rs`). Where the neighbourhood is too
//! truncated for the inverse (`det` of the matrix below [`DET_MIN`]: a free surface or an
//! empty corner at the jump) the particle keeps the symmetric form, and so does a band particle
//! with a wall particle in its support: next to a wall the pair's symmetric term is what holds
//! the fluid off the wall and what the wall's load sums (`forces.rs`), and the difference form's
//! share from an extrapolated wall pressure is near zero (the towed cylinder's drag fell to a
//! third with it).

use super::domain::Domain;
use super::kernel::Kernel;
use super::neighbors::NeighborList;
use super::particles::Kind;
use super::rates::{Pair, pair};
use glam::{DMat2, DVec2};
use serde::{Deserialize, Serialize};

/// Below this determinant of `L_i^-1` (1 on a full lattice, about 0.5 where half the support
/// is empty) the band particle keeps the symmetric form.
pub const DET_MIN: f64 = 0.5;

/// Relative difference of smoothing lengths that makes a neighbour count as across a jump.
const H_TOL: f64 = 0.05;

/// How the pair terms are evaluated at a resolution jump.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum JumpTreatment {
    /// Every pair with the symmetric, momentum-conserving terms (the paper's scheme).
    #[default]
    Symmetric,
    /// The band's particles with the corrected difference forms (first-order consistent).
    Corrected,
}

impl JumpTreatment {
    /// The scene-file names, in declaration order.
    pub const NAMES: &'static [&'static str] = &["symmetric", "corrected"];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            JumpTreatment::Symmetric => "symmetric",
            JumpTreatment::Corrected => "corrected",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(s: &str) -> Option<JumpTreatment> {
        match s {
            "symmetric" => Some(JumpTreatment::Symmetric),
            "corrected" => Some(JumpTreatment::Corrected),
            _ => None,
        }
    }
}

/// The corrected terms' sums over one particle's neighbours, gathered in the rate pass beside
/// the symmetric ones (the correction matrix is constant over the sums, so it is applied once,
/// at the end: one pass, one kernel evaluation per pair).
#[derive(Clone, Copy, Default)]
pub struct BandSums {
    /// A fluid neighbour within the support has another smoothing length.
    mixed: bool,
    /// A wall particle is within the support.
    wall: bool,
    /// `L_i^-1` = `sum_j V_j (x_j - x_i) (x) gradW_ij` = `-sum_j V_j F d (x) d`: xx, xy, yy.
    m: [f64; 3],
    /// `sum_j -m_j (p_j - p_i) F x_ij / (rho_i rho_j)` over the neighbours not in finer bins
    /// (m/s^2, before the correction).
    pub dp: DVec2,
    /// The same over the fluid neighbours in finer bins (per-level stepping).
    pub dp_x: DVec2,
    /// The viscous accelerations from the fluid neighbours in finer bins.
    pub visc_x: DVec2,
    /// `sum_j V_j F (v_i - v_j)_a (x_ij)_b` (1/s), the divergence's tensor.
    t: [f64; 4],
}

impl BandSums {
    /// Adds neighbour `j` (within the support) and its share of the matrix: `vol_j` its volume
    /// (m^2), `f` the pair's `F`, `d = x_i - x_j`; its kind and the two smoothing lengths decide
    /// whether it is across a jump or a wall.
    #[inline(always)]
    pub fn add_matrix(&mut self, hi: f64, hj: f64, kind_j: Kind, vol_j: f64, f: f64, d: DVec2) {
        self.mixed |= kind_j == Kind::Fluid && (hj - hi).abs() > H_TOL * hi;
        self.wall |= kind_j == Kind::Wall;
        let w = -vol_j * f;
        self.m[0] += w * d.x * d.x;
        self.m[1] += w * d.x * d.y;
        self.m[2] += w * d.y * d.y;
    }

    /// Adds neighbour `j`'s share of the velocity divergence's tensor: `v_ij = v_i - v_j`.
    #[inline(always)]
    pub fn add_divergence(&mut self, vol_j: f64, f: f64, v_ij: DVec2, d: DVec2) {
        let w = vol_j * f;
        self.t[0] += w * v_ij.x * d.x;
        self.t[1] += w * v_ij.x * d.y;
        self.t[2] += w * v_ij.y * d.x;
        self.t[3] += w * v_ij.y * d.y;
    }

    /// Adds neighbour `j`'s corrected pressure term `dp` ([`pressure_difference`]); `finer`: `j`
    /// is a fluid neighbour in a finer bin, whose share (with its viscous acceleration `visc`) is
    /// kicked with its step.
    #[inline(always)]
    pub fn add_pressure(&mut self, dp: DVec2, finer: bool, visc: DVec2) {
        if finer {
            self.dp_x += dp;
            self.visc_x += visc;
        } else {
            self.dp += dp;
        }
    }

    /// The correction matrix `L_i` if the particle is in the band, has no wall particle in its
    /// support, and its neighbourhood is full enough to invert (determinant at least
    /// [`DET_MIN`]); `None`: the symmetric terms apply.
    pub fn matrix(&self) -> Option<DMat2> {
        if self.mixed && !self.wall { correction_inverse(self.m) } else { None }
    }

    /// The corrected density rate's divergence part, `rho_i sum_j V_j v_ij . L_i gradW_ij`.
    pub fn divergence(&self, rho_i: f64, l: DMat2) -> f64 {
        let [t_xx, t_xy, t_yx, t_yy] = self.t;
        rho_i * (t_xx * l.x_axis.x + t_xy * l.y_axis.x + t_yx * l.x_axis.y + t_yy * l.y_axis.y)
    }
}

/// The correction matrix `L_i` from the sums `[xx, xy, yy]` of `L_i^-1 = sum_j V_j (x_j - x_i)
/// (x) gradW_ij` (symmetric), or `None` where the neighbourhood is too truncated to invert
/// (determinant below [`DET_MIN`]). Also the split's gradient correction
/// ([`crate::sim::refinement::gradient`]).
pub fn correction_inverse(m: [f64; 3]) -> Option<DMat2> {
    let [xx, xy, yy] = m;
    let det = xx * yy - xy * xy;
    (det >= DET_MIN).then(|| DMat2::from_cols(DVec2::new(yy, -xy), DVec2::new(-xy, xx)) / det)
}

/// The corrected pressure pair term before the correction matrix: `-m_j (p_j - p_i) F x_ij /
/// (rho_i rho_j)` (m/s^2 once multiplied by `L_i`).
#[inline(always)]
pub fn pressure_difference(m_j: f64, rho_i: f64, rho_j: f64, p_i: f64, p_j: f64, d: DVec2, f: f64) -> DVec2 {
    (-m_j * (p_j - p_i) * f / (rho_i * rho_j)) * d
}

/// Whether a neighbour list (of a particle of smoothing length `hi`) holds a fluid particle of
/// another smoothing length, within the support or in the lists' skin: only such a particle
/// can be in the jump band. Most particles are far from any jump, and this scan of the
/// smoothing lengths spares them the band's sums (whose [`BandSums::matrix`] would be `None`).
#[inline]
pub fn near_jump(hi: f64, h: &[f64], kind: &[Kind], list: &[u32]) -> bool {
    list.iter().any(|&j| kind[j as usize] == Kind::Fluid && (h[j as usize] - hi).abs() > H_TOL * hi)
}

/// The correction matrix `L_i` of fluid particle `i` if it is in the jump band (a fluid
/// neighbour of another smoothing length within its support, no wall particle in it) and its
/// neighbourhood is full enough to invert; `None` otherwise (the symmetric terms apply). The same sums, in the same
/// order, as the rate pass's [`BandSums`], so the two give the same bits.
#[allow(clippy::too_many_arguments)]
pub fn band_matrix(
    i: usize,
    x: &[DVec2],
    rho: &[f64],
    m: &[f64],
    h: &[f64],
    kind: &[Kind],
    nbrs: &NeighborList,
    domain: &Domain,
    kernel: &Kernel,
) -> Option<DMat2> {
    let hi = h[i];
    let list = nbrs.of(i);
    if !near_jump(hi, h, kind, list) {
        return None;
    }
    let mut sums = BandSums::default();
    for &j in list {
        let j = j as usize;
        let Some(Pair { d, f, .. }) = pair(kernel, domain, x[i], x[j], hi, h[j]) else { continue };
        sums.add_matrix(hi, h[j], kind[j], m[j] / rho[j], f, d);
    }
    sums.matrix()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sums of a particle at the origin with a full ring of neighbours at spacing `s`
    /// (h = 1.3 s), one of them of kind `odd` and smoothing length `h_odd`.
    fn ring(odd: Kind, h_odd: f64) -> BandSums {
        let (s, kernel) = (0.1, Kernel::new(super::super::kernel::KernelKind::CubicSpline));
        let hi = 1.3 * s;
        let mut sums = BandSums::default();
        for a in -3i32..=3 {
            for b in -3i32..=3 {
                let d = -DVec2::new(a as f64, b as f64) * s;
                if d == DVec2::ZERO || d.length() >= 2.0 * hi {
                    continue;
                }
                let (kind, hj) = if (a, b) == (1, 0) { (odd, h_odd) } else { (Kind::Fluid, hi) };
                sums.add_matrix(hi, hj, kind, s * s, kernel.f(d.length(), 0.5 * (hi + hj)), d);
            }
        }
        sums
    }

    #[test]
    fn the_band_is_a_fluid_neighbour_of_another_h_and_no_wall() {
        let hi = 0.13;
        // Same h everywhere: not in the band. One fluid neighbour at half the h: in it, and on a
        // full lattice the matrix is close to the identity.
        assert!(ring(Kind::Fluid, hi).matrix().is_none());
        let l = ring(Kind::Fluid, 0.5 * hi).matrix().expect("in the band");
        assert!((l.determinant() - 1.0).abs() < 0.2, "{l:?}");
        // Within the 5% tolerance: not a jump. A wall particle of another h is not a jump, and a
        // wall in the support keeps a band particle symmetric.
        assert!(ring(Kind::Fluid, 1.04 * hi).matrix().is_none());
        assert!(ring(Kind::Wall, 0.5 * hi).matrix().is_none());
        let mut s = ring(Kind::Fluid, 0.5 * hi);
        s.add_matrix(hi, hi, Kind::Wall, 0.0, 0.0, DVec2::ZERO);
        assert!(s.matrix().is_none(), "a wall in the support");
    }
}
