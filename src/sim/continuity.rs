//! Continuity with density diffusion (Vacondio et al. 2013, eqs. 5 and 8):
//!
//! ```text
//! d rho_i/dt = rho_i sum_j V_j v_ij . gradW_ij
//!            + xi h_i c0 sum_j V_j (rho_j - rho_i) (x_j - x_i) . gradW_ij / (r_ij^2 + 0.01 h_i^2)
//! ```
//!
//! Both sums use the pair's symmetrised kernel `gradW_ij = gradW(x_ij, hbar_ij)`, `hbar_ij =
//! (h_i + h_j)/2`, as the momentum equation does (`momentum.rs`; the paper's sums take the
//! neighbour's `h_j`, the same for equal h). The diffusion term is the diffusive,
//! dimensionally consistent reading of the printed eq. 8 (which as printed has the wrong sign and
//! lacks a density factor): it is Molteni & Colagrossi (2009) without their factor 2, so
//! `xi = 0.2` here is their `delta = 0.1`. With `gradW = x_ij F`, `(x_j - x_i) . gradW = -r^2 F`.

/// The velocity-divergence term of one pair: `rho_i V_j (v_ij . x_ij) F(r, hbar_ij)`.
#[inline(always)]
pub fn divergence_term(rho_i: f64, vol_j: f64, vij_dot_xij: f64, f: f64) -> f64 {
    rho_i * vol_j * vij_dot_xij * f
}

/// The diffusion term of one pair without the `xi h_i c0` prefactor:
/// `V_j (rho_j - rho_i) (-r^2 F(r, hbar_ij)) / (r^2 + 0.01 h_i^2)`.
#[inline(always)]
pub fn diffusion_term(vol_j: f64, rho_i: f64, rho_j: f64, r2: f64, f: f64, h_i: f64) -> f64 {
    vol_j * (rho_j - rho_i) * (-r2 * f) / (r2 + 0.01 * h_i * h_i)
}
