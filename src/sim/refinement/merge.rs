//! Particle coalescing (Vacondio et al. 2013, section 3).
//!
//! Two particles `a`, `b` become one `M`:
//!
//! ```text
//! m_M = m_a + m_b,   x_M = (m_a x_a + m_b x_b)/m_M,   v_M = (m_a v_a + m_b v_b)/m_M
//! h_M from  m_M W(0, h_M) = m_a W(x_M - x_a, h_a) + m_b W(x_M - x_b, h_b)
//!     i.e.  h_M = sqrt( sigma m_M / (m_a W_a + m_b W_b) )         (kernel matching, the paper)
//! or  h_M = (h/dx) sqrt(m_M / rho_M)                               (from the spacing)
//! rho_M = m_M / (V_a + V_b)                                        (volume conservation, default)
//! ```
//!
//! Mass, centroid and momentum are exact; the kinetic energy drops by
//! `m_a m_b |v_a - v_b|^2 / (2 m_M)`.

use crate::sim::kernel::Kernel;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// How the merged particle gets its smoothing length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MergeH {
    /// Kernel matching at the merged position (the paper): about 1.1 h for neighbours. The
    /// default: paired with the paper's split h it keeps the merged particle's h close to its
    /// neighbours' (Taylor-Green refined: L2 error 1.27% against 1.73% with `Spacing`, and a
    /// time step twice as long, since the smallest h sets it).
    #[default]
    Kernel,
    /// `h_M = (h/dx) sqrt(m_M/rho_M)`: h/dx stays constant.
    Spacing,
}

/// How the merged particle gets its density.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MergeDensity {
    /// `rho_M = m_M / (V_a + V_b)`.
    #[default]
    Volume,
    /// Mass-weighted mean of the two densities, `(m_a rho_a + m_b rho_b)/m_M`.
    Mean,
}

/// One side of a merge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MergeInput {
    /// Position (m), already unwrapped next to the partner on periodic axes.
    pub x: DVec2,
    /// Velocity (m/s).
    pub v: DVec2,
    /// Mass (kg/m).
    pub m: f64,
    /// Smoothing length (m).
    pub h: f64,
    /// Density (kg/m^3).
    pub rho: f64,
}

/// The merged particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Merged {
    /// Position (m).
    pub x: DVec2,
    /// Velocity (m/s).
    pub v: DVec2,
    /// Mass (kg/m).
    pub m: f64,
    /// Smoothing length (m).
    pub h: f64,
    /// Density (kg/m^3).
    pub rho: f64,
}

/// Merges two particles.
pub fn merge(kernel: &Kernel, a: &MergeInput, b: &MergeInput, h_over_dx: f64, hm: MergeH, dm: MergeDensity) -> Merged {
    let m = a.m + b.m;
    let x = (a.m * a.x + b.m * b.x) / m;
    let v = (a.m * a.v + b.m * b.v) / m;
    let rho = match dm {
        MergeDensity::Volume => m / (a.m / a.rho + b.m / b.rho),
        MergeDensity::Mean => (a.m * a.rho + b.m * b.rho) / m,
    };
    let h = match hm {
        MergeH::Kernel => {
            let s = a.m * kernel.w((x - a.x).length(), a.h) + b.m * kernel.w((x - b.x).length(), b.h);
            (kernel.sigma * m / s).sqrt()
        }
        MergeH::Spacing => h_over_dx * (m / rho).sqrt(),
    };
    Merged { x, v, m, h, rho }
}
