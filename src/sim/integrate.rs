//! Time integration: kick-drift-kick leapfrog with a predicted evaluation state, and the
//! time-step limits (method section 6).
//!
//! One step from `t_n` to `t_n + dt`, with rates `a_n`, `D_n = drho/dt` known:
//!
//! ```text
//! v_{n+1/2}   = v_n   + dt/2 a_n            rho_{n+1/2} = rho_n + dt/2 D_n          (kick)
//! x_{n+1}     = x_n + dt (v_{n+1/2} + delta_n)                                      (drift, delta = shifting)
//! v*          = v_{n+1/2} + dt/2 a_n        rho*        = rho_{n+1/2} + dt/2 D_n    (predict)
//! a_{n+1}, D_{n+1} = rates(x_{n+1}, v*, rho*)                                       (one neighbour pass)
//! v_{n+1}     = v_{n+1/2} + dt/2 a_{n+1}    rho_{n+1}   = rho_{n+1/2} + dt/2 D_{n+1} (kick)
//! ```
//!
//! For rates that do not depend on `v` and `rho` this is velocity Verlet (second order,
//! symplectic). The velocity- and density-dependent terms are evaluated at the Euler prediction
//! `v* = v_n + dt a_n`, whose error is `O(dt^2)`, so the local error stays `O(dt^3)`: second order
//! with one neighbour search and one rate pass per step.
//!
//! ```text
//! dt = min( CFL h_min / (c0 + v_max),  0.125 h_min^2 / nu,  0.25 sqrt(h_min / |a|_max) )
//! ```

use super::domain::Domain;
use super::particles::{Kind, Particles};
use rayon::prelude::*;

/// The three time-step limits (s) and the one in force.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DtLimits {
    /// Acoustic (CFL) limit.
    pub cfl: f64,
    /// Viscous limit (infinite without viscosity).
    pub viscous: f64,
    /// Force limit (infinite with no acceleration).
    pub force: f64,
}

impl DtLimits {
    /// The step: the smallest limit.
    pub fn dt(&self) -> f64 {
        self.cfl.min(self.viscous).min(self.force)
    }
}

/// Time-step limits from the current state (deterministic: max-reductions only).
pub fn dt_limits(parts: &Particles, cfl: f64, c0: f64, nu: Option<f64>) -> DtLimits {
    let (v_max2, a_max2) = (0..parts.len())
        .into_par_iter()
        .with_min_len(1024)
        .filter(|&i| parts.kind[i] == Kind::Fluid)
        .map(|i| (parts.v[i].length_squared(), parts.a[i].length_squared()))
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    let h_min = parts.h_min_fluid();
    let a_max = a_max2.sqrt();
    DtLimits {
        cfl: cfl * h_min / (c0 + v_max2.sqrt()),
        viscous: nu.filter(|&n| n > 0.0).map_or(f64::INFINITY, |n| 0.125 * h_min * h_min / n),
        force: if a_max > 0.0 { 0.25 * (h_min / a_max).sqrt() } else { f64::INFINITY },
    }
}

/// First kick, drift and prediction: afterwards `v`, `rho` hold the half-step values, `x` the
/// new positions, `v_eval`, `rho_eval` the predicted end-of-step state. Walls are moved by their
/// motion law (`Simulation::step`), not here; open-boundary buffer particles drift with `v`.
pub fn kick_drift_predict(parts: &mut Particles, dt: f64, domain: &Domain) {
    let half = 0.5 * dt;
    let Particles { x, v, rho, a, drho, v_eval, rho_eval, shift, kind, .. } = parts;
    x.par_iter_mut()
        .zip(v.par_iter_mut())
        .zip(rho.par_iter_mut())
        .zip(v_eval.par_iter_mut())
        .zip(rho_eval.par_iter_mut())
        .enumerate()
        .with_min_len(1024)
        .for_each(|(i, ((((xi, vi), rhoi), ve), re))| {
            if kind[i] == Kind::Fluid {
                *vi += half * a[i];
                *rhoi += half * drho[i];
                *xi = domain.wrap(*xi + dt * (*vi + shift[i]));
                *ve = *vi + half * a[i];
                *re = *rhoi + half * drho[i];
            } else if kind[i] == Kind::Buffer {
                // Open-boundary buffer: drifts with its prescribed or extrapolated velocity.
                *xi = domain.wrap(*xi + dt * *vi);
                *ve = *vi;
                *re = *rhoi;
            }
        });
}

/// Second kick with the new rates.
pub fn final_kick(parts: &mut Particles, dt: f64) {
    let half = 0.5 * dt;
    let Particles { v, rho, a, drho, kind, .. } = parts;
    v.par_iter_mut().zip(rho.par_iter_mut()).enumerate().with_min_len(1024).for_each(|(i, (vi, rhoi))| {
        if kind[i] == Kind::Fluid {
            *vi += half * a[i];
            *rhoi += half * drho[i];
        }
    });
}
