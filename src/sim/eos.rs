//! Tait equation of state (method section 1): `p = B [ (rho/rho0)^gamma - 1 ] + p_b`,
//! `B = c0^2 rho0 / gamma`. `p_b` is an optional background pressure (0 by default).

/// The equation of state, with its constants precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tait {
    /// Reference density (kg/m^3).
    pub rho0: f64,
    /// Artificial speed of sound (m/s).
    pub c0: f64,
    /// Polytropic exponent (7 for water).
    pub gamma: f64,
    /// Background pressure (Pa).
    pub p_background: f64,
    b: f64,
}

impl Tait {
    /// Builds the EOS; `B = c0^2 rho0 / gamma`.
    pub fn new(rho0: f64, c0: f64, gamma: f64, p_background: f64) -> Self {
        Tait { rho0, c0, gamma, p_background, b: c0 * c0 * rho0 / gamma }
    }

    /// Pressure (Pa) at density `rho` (kg/m^3).
    #[inline(always)]
    pub fn pressure(&self, rho: f64) -> f64 {
        let r = rho / self.rho0;
        let rg = if self.gamma == 7.0 {
            let r2 = r * r;
            r2 * r2 * r2 * r
        } else {
            r.powf(self.gamma)
        };
        self.b * (rg - 1.0) + self.p_background
    }

    /// Density (kg/m^3) at pressure `p` (Pa): the inverse of [`Tait::pressure`]. The base is
    /// floored at 1e-6 so that a strongly negative pressure cannot give a NaN.
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        let base = ((p - self.p_background) / self.b + 1.0).max(1e-6);
        self.rho0 * base.powf(1.0 / self.gamma)
    }
}
