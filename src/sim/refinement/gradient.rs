//! The field a split's daughters start from (beyond the paper, which gives every daughter its
//! mother's velocity and density): with [`SplitField::Gradient`] each daughter takes the
//! mother's value extrapolated to its own position along the kernel-gradient-corrected
//! gradient (Bonet and Lok 1999) of the mother's fluid neighbours,
//!
//! ```text
//! v_d   = v_i   + G_i (x_d - x_i),   G_i   = [sum_j V_j (v_j - v_i) (x) gradW_ij] L_i^-1
//! rho_d = rho_i + g_i . (x_d - x_i), g_i   = L_i^-1 sum_j V_j (rho_j - rho_i) gradW_ij
//! L_i   = sum_j V_j (x_j - x_i) (x) gradW_ij
//! ```
//!
//! exact for linear fields on any arrangement. The pattern's offsets are symmetric and its
//! daughters of equal mass, so `sum_d m_d (x_d - x_i) = 0` and the daughters' momentum is the
//! mother's (to round-off). A mother with a wall particle in its support, or a neighbourhood
//! too sparse to invert (determinant of `L_i` below [`super::super::jump::DET_MIN`]), keeps
//! the copy.

use crate::sim::domain::Domain;
use crate::sim::jump::correction_inverse;
use crate::sim::kernel::Kernel;
use crate::sim::neighbors::NeighborList;
use crate::sim::particles::{Kind, Particles};
use crate::sim::rates::{Pair, pair};
use glam::{DMat2, DVec2};
use serde::{Deserialize, Serialize};

/// What a split's daughters start from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SplitField {
    /// The mother's velocity and density (the paper).
    #[default]
    Copy,
    /// The mother's velocity and density extrapolated along their corrected gradients.
    Gradient,
}

impl SplitField {
    /// The names a scene file writes, in declaration order.
    pub const NAMES: &'static [&'static str] = &["copy", "gradient"];

    /// The name a scene file writes.
    pub fn name(self) -> &'static str {
        match self {
            SplitField::Copy => "copy",
            SplitField::Gradient => "gradient",
        }
    }

    /// The treatment of a name, `None` for an unknown one.
    pub fn from_name(s: &str) -> Option<SplitField> {
        match s {
            "copy" => Some(SplitField::Copy),
            "gradient" => Some(SplitField::Gradient),
            _ => None,
        }
    }
}

/// A mother's velocity gradient `G` (1/s, `G[a][b] = dv_a/dx_b` as columns `b`) and density
/// gradient `g` (kg/m^4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldGradient {
    /// Velocity gradient: `G x` is the velocity change over the offset `x`.
    pub grad_v: DMat2,
    /// Density gradient.
    pub grad_rho: DVec2,
}

impl FieldGradient {
    /// The velocity and density at offset `o` (m) from the mother.
    pub fn at(&self, v: DVec2, rho: f64, o: DVec2) -> (DVec2, f64) {
        (v + self.grad_v * o, rho + self.grad_rho.dot(o))
    }
}

/// The corrected gradients of particle `i`'s velocity and density over its fluid neighbours,
/// `None` with a wall particle in its support or a neighbourhood too sparse to invert.
pub fn field_gradient(
    parts: &Particles,
    nbrs: &NeighborList,
    domain: &Domain,
    kernel: &Kernel,
    i: usize,
) -> Option<FieldGradient> {
    let (xi, vi, ri, hi) = (parts.x[i], parts.v[i], parts.rho[i], parts.h[i]);
    // With d = x_i - x_j, gradW_ij = F d: L_i = -sum V_j F d (x) d, the velocity's tensor
    // sum V_j F (v_j - v_i) (x) d and the density's vector sum V_j F (rho_j - rho_i) d.
    let (mut l, mut t, mut s) = ([0.0f64; 3], DMat2::ZERO, DVec2::ZERO);
    for &j in nbrs.of(i) {
        let j = j as usize;
        let Some(Pair { d, f, .. }) = pair(kernel, domain, xi, parts.x[j], hi, parts.h[j]) else { continue };
        match parts.kind[j] {
            Kind::Wall => return None,
            Kind::Fluid => {}
            _ => continue,
        }
        let w = parts.m[j] / parts.rho[j] * f;
        l[0] -= w * d.x * d.x;
        l[1] -= w * d.x * d.y;
        l[2] -= w * d.y * d.y;
        let dv = parts.v[j] - vi;
        t += DMat2::from_cols(w * d.x * dv, w * d.y * dv);
        s += (w * (parts.rho[j] - ri)) * d;
    }
    let l_inv = correction_inverse(l)?;
    Some(FieldGradient { grad_v: t * l_inv, grad_rho: l_inv * s })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::kernel::KernelKind;
    use crate::sim::neighbors::CellGrid;
    use crate::sim::particles::NewParticle;

    /// A jittered lattice (spacing 0.01 m, up to 0.2 dx off) carrying linear velocity and
    /// density fields, with the particle nearest the centre returned.
    fn lattice(wall_at_centre: bool) -> (Particles, NeighborList, Domain, Kernel, usize) {
        let kernel = Kernel::new(KernelKind::WendlandC2);
        let domain = Domain { min: DVec2::ZERO, max: DVec2::splat(1.0), periodic: [false, false] };
        let dx = 0.01;
        let mut parts = Particles::new();
        let mut centre = 0;
        for iy in 0..11 {
            for ix in 0..11 {
                // A deterministic jitter: no two offsets alike.
                let k = (ix * 11 + iy) as f64;
                let jit = DVec2::new((k * 0.37).sin(), (k * 0.61).cos()) * 0.2 * dx;
                let x = DVec2::new(0.45 + ix as f64 * dx, 0.45 + iy as f64 * dx) + jit;
                if ix == 5 && iy == 5 {
                    centre = parts.len();
                }
                let wall = wall_at_centre && ix == 6 && iy == 5;
                parts.push(NewParticle {
                    x,
                    v: DVec2::new(1.0 + 3.0 * x.x - 2.0 * x.y, -0.5 + 4.0 * x.x + 1.5 * x.y),
                    rho: 1000.0 + 20.0 * x.x - 30.0 * x.y,
                    m: 1000.0 * dx * dx,
                    h: 1.3 * dx,
                    kind: if wall { Kind::Wall } else { Kind::Fluid },
                    level: 0,
                    group: 0,
                    open: 0,
                });
            }
        }
        let mut grid = CellGrid::default();
        grid.build(&parts, &domain, crate::sim::kernel::SUPPORT * parts.h_max());
        let mut nbrs = NeighborList::default();
        nbrs.build(&grid, &parts, &domain);
        (parts, nbrs, domain, kernel, centre)
    }

    #[test]
    fn linear_fields_are_extrapolated_exactly_on_a_jittered_lattice() {
        let (parts, nbrs, domain, kernel, i) = lattice(false);
        let g = field_gradient(&parts, &nbrs, &domain, &kernel, i).expect("a full neighbourhood");
        let grad_v = DMat2::from_cols(DVec2::new(3.0, 4.0), DVec2::new(-2.0, 1.5));
        assert!((g.grad_v - grad_v).abs().to_cols_array().iter().all(|e| *e < 1e-9), "{:?}", g.grad_v);
        assert!((g.grad_rho - DVec2::new(20.0, -30.0)).length() < 1e-8, "{:?}", g.grad_rho);
        // A daughter a quarter spacing off takes the field's value there; four symmetric
        // daughters of equal mass keep the mother's momentum.
        let offsets = [DVec2::new(1.0, 1.0), DVec2::new(-1.0, 1.0), DVec2::new(-1.0, -1.0), DVec2::new(1.0, -1.0)];
        let mut momentum = DVec2::ZERO;
        for o in offsets.map(|o| o * 0.0025) {
            let x = parts.x[i] + o;
            let (v, rho) = g.at(parts.v[i], parts.rho[i], o);
            let exact = DVec2::new(1.0 + 3.0 * x.x - 2.0 * x.y, -0.5 + 4.0 * x.x + 1.5 * x.y);
            assert!((v - exact).length() < 1e-12);
            assert!((rho - (1000.0 + 20.0 * x.x - 30.0 * x.y)).abs() < 1e-9);
            momentum += 0.25 * parts.m[i] * v;
        }
        assert!((momentum - parts.m[i] * parts.v[i]).length() < 1e-15);
    }

    #[test]
    fn a_mother_next_to_a_wall_copies() {
        let (parts, nbrs, domain, kernel, i) = lattice(true);
        assert_eq!(field_gradient(&parts, &nbrs, &domain, &kernel, i), None);
    }
}
