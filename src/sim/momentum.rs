//! Momentum: pressure gradient (Vacondio et al. 2013, eq. 6) and laminar viscosity (eq. 7).
//!
//! Pressure, from the variational derivation; it conserves linear momentum exactly for any mix
//! of smoothing lengths:
//!
//! ```text
//! a_i^p = - sum_j m_j / (rho_i rho_j) [ p_i gradW(x_ij, h_j) + p_j gradW(x_ij, h_i) ]
//! ```
//!
//! Viscosity (Morris et al. 1997 form with the symmetric kernel-gradient average; the printed
//! average mixes sign conventions and would vanish for equal h):
//!
//! ```text
//! a_i^nu = sum_j m_j 4 nu (x_ij . gradWbar_ij) / ((rho_i + rho_j) (r_ij^2 + 0.01 hbar_ij^2)) v_ij
//! hbar_ij = (h_i + h_j)/2,  gradWbar_ij = (gradW(x_ij,h_i) + gradW(x_ij,h_j))/2
//! ```
//!
//! The denominator is the *sum* `rho_i + rho_j` (Lo & Shao 2002; Morris's `(mu_i + mu_j)/(rho_i
//! rho_j)` for equal density): it makes the sum the Brookshaw Laplacian `2 nu sum V_j x.gradW/r^2
//! v_ij`. Reading `rho_ij` as the mean `(rho_i + rho_j)/2` doubles the viscosity; the Taylor-Green
//! decay rate and the Poiseuille steady profile both measure this factor (tests/validation.rs).
//!
//! With `gradW = x_ij F`, both pair coefficients are symmetric in `(i, j)` apart from the factor
//! `m_j` and the antisymmetric `x_ij` or `v_ij`, so `m_i a_ij = -m_j a_ji`: momentum to round-off.

/// Pressure pair coefficient `c` with `a_i += c x_ij`:
/// `c = -m_j (p_i F(r,h_j) + p_j F(r,h_i)) / (rho_i rho_j)`.
#[inline(always)]
pub fn pressure_coeff(m_j: f64, rho_i: f64, rho_j: f64, p_i: f64, p_j: f64, f_hi: f64, f_hj: f64) -> f64 {
    -m_j * (p_i * f_hj + p_j * f_hi) / (rho_i * rho_j)
}

/// Viscous pair coefficient `c` with `a_i += c v_ij`:
/// `c = m_j 4 nu r^2 (F_i + F_j)/2 / ((rho_i + rho_j) (r^2 + 0.01 hbar^2))`. Never positive.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn viscous_coeff(
    m_j: f64,
    nu: f64,
    r2: f64,
    f_hi: f64,
    f_hj: f64,
    rho_i: f64,
    rho_j: f64,
    h_i: f64,
    h_j: f64,
) -> f64 {
    let hbar = 0.5 * (h_i + h_j);
    m_j * 2.0 * nu * r2 * (f_hi + f_hj) / ((rho_i + rho_j) * (r2 + 0.01 * hbar * hbar))
}
