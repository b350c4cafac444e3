//! Particle shifting (Vacondio et al. 2013, eq. 10: `dx_i/dt = v_i + delta_i`; only positions
//! move, velocities are not corrected, so momentum stays exact).
//!
//! The paper's variable-mass shifting formula (its eq. 11) is lost. Implemented here: the
//! Fickian model of Lind et al. (2012), which is consistent for mixed particle sizes because it
//! weights each neighbour by its volume (the concentration `C` is ~1 on both sides of a
//! resolution jump):
//!
//! ```text
//! delta_i = -A h_i u_ref grad C_i,    grad C_i = sum_j V_j gradW(x_ij, h_j)
//! ```
//!
//! `A` is dimensionless (Lind: 1-6), `u_ref` the scene's reference speed (`fluid.u_max`), so the
//! shifting velocity does not vanish in a flow at rest and is deterministic. Near a free surface
//! `grad C` points out of the fluid and shifting would pull particles off the surface, so it is
//! switched off where the kernel sum `C_i = sum_j V_j W(r_ij, h_j) + V_i W(0, h_i)` falls below
//! `surface_c` (0.9 of a full support).

/// The shifting velocity's pair contribution to `grad C_i`: `V_j x_ij F(r, h_j)` (per component).
#[inline(always)]
pub fn grad_c_term(vol_j: f64, f_hj: f64) -> f64 {
    vol_j * f_hj
}

/// Constants of the shifting model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShiftParams {
    /// Fickian coefficient `A` (dimensionless).
    pub a: f64,
    /// Reference speed `u_ref` (m/s).
    pub u_ref: f64,
    /// Kernel sum below which a particle counts as near a free surface and is not shifted.
    pub surface_c: f64,
}

/// Kernel-sum threshold for "near a free surface": 0.9 of a full support (a particle in the
/// bulk of a lattice has `C` within 1% of 1 for both kernels at h/dx >= 1.3).
pub const SURFACE_C: f64 = 0.9;
