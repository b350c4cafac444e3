//! Particle shifting (Vacondio et al. 2013, eq. 10: `dx_i/dt = v_i + delta_i`; only positions
//! move, velocities are not corrected, so momentum stays exact).
//!
//! The paper's variable-mass shifting formula (its eq. 11) is lost. Two variable-mass-aware
//! models are offered, selectable per scene and changeable during a run:
//!
//! ```text
//! fickian (Lind et al. 2012):  delta_i = -A h_i u_ref grad C_i,
//!                              grad C_i = sum_j V_j gradW(x_ij, hbar_ij),  hbar_ij = (h_i + h_j)/2
//! xu (Xu et al. 2009):         delta_i = beta u_ref sum_j V_j x_ij / r_ij^3
//! ```
//!
//! Both weight each neighbour by its volume `V_j = m_j/rho_j`, so that a fine neighbour pushes
//! less than a coarse one. In the Fickian model the pair kernel uses the mean smoothing length:
//! with the neighbour's `h_j` alone (the scatter form), the kernel sum `C` of a two-resolution
//! lattice overshoots 1 at the jump (the fine and coarse half-sums have different widths) and the
//! lattice is pushed at 0.43 `u_ref` (A = 2, h ratio 2); with `hbar_ij` the push falls to 0.21
//! `u_ref` at an h ratio of 2 and 0.013 `u_ref` at 0.9, the ratio the paper's split (`h_k = 0.9 h`)
//! produces (tests/shifting.rs). The default split keeps h/dx, so h halves across its jump:
//! there the interface push is 1.3 times what a 10% lattice disorder produces, a known limit
//! (tests/shifting.rs holds it there). The Xu model is the original with Xu's `rbar_i^2` replaced by the
//! particle's own area `V_i` and each term weighted by `V_j / V_i` (their product is `V_j`); on a
//! lattice, `V_i` is about a third of `rbar_i^2`, so `beta` here is about three times Xu's.
//! The Fickian model is the better one at a resolution jump: on the two-resolution lattice with
//! h ratio 0.9 its interface push is 0.09 of what a 10% lattice disorder produces, the Xu
//! model's 0.82 (its 1/r^2 pair term is dominated by the nearest, unequal neighbours).
//!
//! `A` (Lind: 1-6) and `beta` (0.1-1; 0.3 moves a 10%-disordered lattice about as fast as
//! `A = 2`) are dimensionless; `u_ref` is the scene's reference
//! speed (`fluid.u_max`), so that shifting does not vanish in a flow at rest and is deterministic.
//! Near a free surface `grad C` points out of the fluid and shifting would pull particles off the
//! surface, so it is switched off where the kernel sum `C_i = sum_j V_j W(r_ij, hbar_ij) + V_i
//! W(0, h_i)` falls below `surface_c` (0.9 of a full support).
//!
//! The shifting velocity is capped at `|delta_i| <= 3 u_ref` ([`SHIFT_CAP`]), a displacement of
//! at most `3 CFL h u_ref / c0` (0.075 h at c0 = 10 u_ref) per step. It stops a pair brought
//! unusually close from flinging a particle through a wall by Xu's `1/r^2` pair term: without it
//! the refined moving square lost a particle through the tank's lid at t = 1.72 s. It does not
//! bind on the default Taylor-Green from its lattice or jittered by 0.1 dx (errors identical to
//! the uncapped run; measured with Wendland C2, the case's kernel then); a cap at `u_ref` did
//! (max-speed decay 0.88% became 1.22% from the jittered start).

use crate::sim::kernel::Kernel;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Largest shifting speed, in units of the reference speed `u_ref`.
pub const SHIFT_CAP: f64 = 3.0;

/// Shifting models.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ShiftModel {
    /// Lind et al. (2012): `delta = -A h u_ref grad C`, volume-weighted, mean-h pair kernel.
    #[default]
    Fickian,
    /// Xu et al. (2009): `delta = beta u_ref sum_j V_j x_ij / r^3`.
    Xu,
}

impl ShiftModel {
    /// The scene-file names, in declaration order.
    pub const NAMES: &'static [&'static str] = &["fickian", "xu"];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            ShiftModel::Fickian => "fickian",
            ShiftModel::Xu => "xu",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(s: &str) -> Option<ShiftModel> {
        match s {
            "fickian" => Some(ShiftModel::Fickian),
            "xu" => Some(ShiftModel::Xu),
            _ => None,
        }
    }
}

/// Constants of the shifting model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShiftParams {
    /// Which model.
    pub model: ShiftModel,
    /// Fickian coefficient `A` (dimensionless).
    pub a: f64,
    /// Xu coefficient `beta` (dimensionless).
    pub beta: f64,
    /// Reference speed `u_ref` (m/s).
    pub u_ref: f64,
    /// Kernel sum below which a particle counts as near a free surface and is not shifted.
    pub surface_c: f64,
}

/// Default Fickian coefficient `A`.
pub const A_DEFAULT: f64 = 2.0;
/// Default Xu coefficient `beta`.
pub const BETA_DEFAULT: f64 = 0.3;

/// Kernel-sum threshold for "near a free surface": 0.9 of a full support (a particle in the
/// bulk of a lattice has `C` within 1% of 1 for both kernels at h/dx >= 1.3).
pub const SURFACE_C: f64 = 0.9;

/// One neighbour's terms of particle i's shifting sums (called inside the rate pass's pair loop,
/// so the sums cost no pass of their own): its share of the kernel sum `C_i`,
/// `V_j W(r, hbar_ij)`, and of the model's gradient sum, `V_j gradW(x_ij, hbar_ij)` (Fickian) or
/// `V_j x_ij / r^3` (Xu). `d = x_i - x_j`, `r2 = |d|^2`, `r = |d|`; `f` is the pair's
/// `F(r, hbar_ij)`, which the rate pass has computed for its other terms.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pair_terms(
    kernel: &Kernel,
    model: ShiftModel,
    vol_j: f64,
    d: DVec2,
    r2: f64,
    r: f64,
    hi: f64,
    hj: f64,
    f: f64,
) -> (f64, DVec2) {
    // Mean-h pair kernel; the same as h_i for equal sizes.
    let hb = 0.5 * (hi + hj);
    let c = vol_j * kernel.w(r, hb);
    let g = match model {
        ShiftModel::Xu => vol_j / (r2 * r) * d,
        ShiftModel::Fickian => vol_j * f * d,
    };
    (c, g)
}

/// Particle i's shifting velocity (m/s) from its sums: zero near a free surface (`c_sum`
/// below `surface_c`), else `beta u_ref grad` (Xu) or `-A h_i u_ref grad` (Fickian), capped at
/// [`SHIFT_CAP`] `u_ref`.
pub fn shift_velocity(sp: &ShiftParams, c_sum: f64, grad: DVec2, hi: f64) -> DVec2 {
    if c_sum < sp.surface_c {
        return DVec2::ZERO;
    }
    let s = match sp.model {
        ShiftModel::Xu => sp.beta * sp.u_ref * grad,
        ShiftModel::Fickian => -sp.a * hi * sp.u_ref * grad,
    };
    let cap = SHIFT_CAP * sp.u_ref;
    if s.length_squared() > cap * cap { s * (cap / s.length()) } else { s }
}
