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
//! or  rho_M = sum m_j W_j(x_M) / sum V_j W_j(x_M)                      (re-summation, Shepard)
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
    /// Kernel matching at the merged position (the paper): about 1.1 h for neighbours. Paired
    /// with the paper's split h it keeps the merged particle's h close to its neighbours'.
    Kernel,
    /// `h_M = (h/dx) sqrt(m_M/rho_M)`: h/dx stays constant. The default, paired with the
    /// default split (daughters' h from the spacing).
    #[default]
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
    /// Re-summation at the merged position, Shepard-normalised:
    /// `rho_M = sum_j m_j W(x_M - x_j, h_j) / sum_j V_j W(x_M - x_j, h_j)` over the lower-slot
    /// particle of the pair and its neighbours (the partner among them) before the merge
    /// (`V_j = m_j / rho_j`). The normalisation removes the
    /// kernel's lattice-sum bias (Wendland C2 at h/dx 1.3 sums to 0.99), which would otherwise
    /// put a 1% density jump, a pressure jump of `0.01 rho0 c0^2`, on every merged particle.
    Summation,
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

/// Merges two particles. `resummed` is the Shepard re-summed density at the merged position,
/// used when `dm` is [`MergeDensity::Summation`] (the caller sums over the neighbours; see
/// [`merged_position`]); otherwise ignored.
pub fn merge(
    kernel: &Kernel,
    a: &MergeInput,
    b: &MergeInput,
    h_over_dx: f64,
    hm: MergeH,
    dm: MergeDensity,
    resummed: Option<f64>,
) -> Merged {
    let m = a.m + b.m;
    let x = merged_position(a, b);
    let v = (a.m * a.v + b.m * b.v) / m;
    let by_volume = m / (a.m / a.rho + b.m / b.rho);
    let rho = match dm {
        MergeDensity::Volume => by_volume,
        MergeDensity::Mean => (a.m * a.rho + b.m * b.rho) / m,
        MergeDensity::Summation => resummed.unwrap_or(by_volume),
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

/// The merged particle's position (m): the centre of mass of the pair.
pub fn merged_position(a: &MergeInput, b: &MergeInput) -> DVec2 {
    (a.m * a.x + b.m * b.x) / (a.m + b.m)
}
