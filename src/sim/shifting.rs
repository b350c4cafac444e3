//! Particle shifting (Vacondio et al. 2013, eq. 10: `dx_i/dt = v_i + delta_i`; only positions
//! move, velocities are not corrected, so momentum stays exact).
//!
//! The paper's variable-mass shifting formula (its eq. 11) is lost. Two variable-mass-aware
//! models and their hybrid are offered, selectable per scene and changeable during a run:
//!
//! ```text
//! fickian (Lind et al. 2012):  delta_i = -A h_i u_ref grad C_i,
//!                              grad C_i = sum_j V_j gradW(x_ij, hbar_ij),  hbar_ij = (h_i + h_j)/2
//! xu (Xu et al. 2009):         delta_i = beta u_ref sum_j V_j x_ij / r_ij^3
//! xu_fickian:                  xu where every fluid neighbour has h_j = h_i (to 1%),
//!                              fickian (with A) where one has not
//! ```
//!
//! Both weight each neighbour by its volume `V_j = m_j/rho_j`, so that a fine neighbour pushes
//! less than a coarse one. In the Fickian model the pair kernel uses the mean smoothing length:
//! with the neighbour's `h_j` alone (the scatter form), the kernel sum `C` of a two-resolution
//! lattice overshoots 1 at the jump (the fine and coarse half-sums have different widths) and the
//! lattice is pushed at 0.43 `u_ref` (A = 2, h ratio 2); with `hbar_ij` the push falls to 0.21
//! `u_ref` at an h ratio of 2 and 0.013 `u_ref` at 0.9, the ratio the paper's split (`h_k = 0.9 h`)
//! produces (tests/suite/shifting.rs). The default split keeps h/dx, so h halves across its jump:
//! there the interface push is 1.3 times what a 10% lattice disorder produces, a known limit
//! (tests/suite/shifting.rs holds it there). The Xu model is the original with Xu's `rbar_i^2` replaced by the
//! particle's own area `V_i` and each term weighted by `V_j / V_i` (their product is `V_j`); on a
//! lattice, `V_i` is about a third of `rbar_i^2`, so `beta` here is about three times Xu's.
//! The Fickian model is the better one at a resolution jump: on the two-resolution lattice with
//! h ratio 0.9 its interface push is 0.09 of what a 10% lattice disorder produces, the Xu
//! model's 0.82 (its 1/r^2 pair term is dominated by the nearest, unequal neighbours).
//!
//! The Xu-Fickian model keeps Xu's in the bulk (where it orders a lattice better, and a uniform
//! run is the Xu run bit for bit) and hands the particles next to a resolution jump to Fickian's,
//! which settles there: a zone edge along a flow under Xu keeps a band of disturbed volumes that
//! acts as a partial wall (the Schafer-Turek 2D-1 cylinder with three levels: C_D +11% with Xu,
//! within the benchmark with Xu-Fickian; docs/results/2026-12-21-open-boundaries.md).
//!
//! `A` (Lind: 1-6) and `beta` (0.1-1; 0.3 moves a 10%-disordered lattice about as fast as
//! `A = 2`) are dimensionless; `u_ref` is the scene's reference
//! speed (`fluid.u_max`), so that shifting does not vanish in a flow at rest and is deterministic.
//! Near a free surface `grad C` points out of the fluid and shifting would pull particles off the
//! surface, so it is switched off where the kernel sum `C_i = sum_j V_j W(r_ij, hbar_ij) + V_i
//! W(0, h_i)` falls below `surface_c` (0.9 of a full support). The layers under such a
//! particle miss part of the air too (`C` 0.99 one spacing down on a lattice) and would be
//! pushed up into the surface: with [`ShiftSurface::Tangential`] (the default under a body
//! force) a particle with a surface neighbour keeps only the part of its shifting velocity
//! along the surface, the normal being the direction of the Fickian gradient (Lind et al.
//! 2012); with [`ShiftSurface::Fill`] (the default without one, where a low `C` is a void in
//! the flow) it is shifted in full. The uniform hydrostatic tank with Fickian A = 10 at t =
//! 0.5 s: pressure L2 0.43% tangential, 8.7% fill (the surface lifted; docs/results/2026-12-21-refined-hydrostatic-tank.md).
//!
//! A shifted particle keeps its velocity ([`ShiftCorrection::None`], the paper's eq. 10), so
//! it carries it to where the field differs by `dt (delta . grad) v`: across a shear layer that
//! acts as a diffusion of momentum. [`ShiftCorrection::Velocity`] corrects it to the field's
//! value at the new position (Lind et al. 2012's Taylor correction, for the velocity alone), at
//! the price of exact momentum: in the Schafer-Turek 2D-2 channel with a D/20 zone it let the
//! street grow to a lift amplitude of 0.7 at St 0.32 where without it the wake stayed steady
//! (at D/20 everywhere the wake stays steady with it too; docs/results/2026-12-21-open-boundaries.md).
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
    /// Xu's model in the bulk, Fickian's at a resolution jump: a particle with a fluid neighbour
    /// of another smoothing length (by more than [`JUMP_H_TOL`]) is shifted with `-A h u_ref grad
    /// C`, every other one with `beta u_ref sum_j V_j x_ij / r^3`. A uniform run is the Xu run.
    XuFickian,
}

impl ShiftModel {
    /// The scene-file names, in declaration order.
    pub const NAMES: &'static [&'static str] = &["fickian", "xu", "xu_fickian"];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            ShiftModel::Fickian => "fickian",
            ShiftModel::Xu => "xu",
            ShiftModel::XuFickian => "xu_fickian",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(s: &str) -> Option<ShiftModel> {
        match s {
            "fickian" => Some(ShiftModel::Fickian),
            "xu" => Some(ShiftModel::Xu),
            "xu_fickian" => Some(ShiftModel::XuFickian),
            _ => None,
        }
    }
}

/// What shifting does next to a low kernel sum (a particle whose `C` is below `surface_c`,
/// itself never shifted).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ShiftSurface {
    /// Its neighbours are shifted in full, towards it: a void or cavity inside the flow (the
    /// wake of a towed body) is filled. The default without a body force.
    Fill,
    /// A free surface: a particle with such a neighbour is shifted along the surface only
    /// ([`tangential`]; Lind et al. 2012), so the layers under it are not pushed up into it.
    /// The default with a body force (a liquid under gravity has a free surface).
    Tangential,
}

impl ShiftSurface {
    /// The scene-file names, in declaration order.
    pub const NAMES: &'static [&'static str] = &["fill", "tangential"];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            ShiftSurface::Fill => "fill",
            ShiftSurface::Tangential => "tangential",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(s: &str) -> Option<ShiftSurface> {
        match s {
            "fill" => Some(ShiftSurface::Fill),
            "tangential" => Some(ShiftSurface::Tangential),
            _ => None,
        }
    }
}

/// What a shifted particle's velocity does (Lind et al. 2012 correct the hydrodynamic
/// variables of a shifted particle by a Taylor expansion, `phi' = phi + dr . grad phi`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ShiftCorrection {
    /// Positions move, velocities do not (the paper's eq. 10; momentum exact). A shifted particle
    /// carries its velocity to where the field differs by `dt (delta . grad) v`, which acts as a
    /// diffusion of momentum.
    #[default]
    None,
    /// The velocity is corrected to the field's value at the new position: `v += dt (grad v)
    /// delta` at the drift, with `grad v = sum_j V_j (v_j - v_i) gradW_ij`. Momentum is no
    /// longer exact (the corrections do not sum to zero).
    Velocity,
}

impl ShiftCorrection {
    /// The scene-file names, in declaration order.
    pub const NAMES: &'static [&'static str] = &["none", "velocity"];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            ShiftCorrection::None => "none",
            ShiftCorrection::Velocity => "velocity",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(s: &str) -> Option<ShiftCorrection> {
        match s {
            "none" => Some(ShiftCorrection::None),
            "velocity" => Some(ShiftCorrection::Velocity),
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
    /// What its neighbours do.
    pub surface: ShiftSurface,
    /// What a shifted particle's velocity does.
    pub correction: ShiftCorrection,
}

impl ShiftParams {
    /// No shifting: what the rate pass reads when a scene shifts nothing (every coefficient
    /// zero).
    pub const OFF: ShiftParams = ShiftParams {
        model: ShiftModel::Fickian,
        a: 0.0,
        beta: 0.0,
        u_ref: 0.0,
        surface_c: 0.0,
        surface: ShiftSurface::Fill,
        correction: ShiftCorrection::None,
    };
}

/// Default Fickian coefficient `A`.
pub const A_DEFAULT: f64 = 2.0;
/// Default Xu coefficient `beta`.
pub const BETA_DEFAULT: f64 = 0.3;

/// Kernel-sum threshold for "near a free surface": 0.9 of a full support (a particle in the
/// bulk of a lattice has `C` within 1% of 1 for both kernels at h/dx >= 1.3).
pub const SURFACE_C: f64 = 0.9;

/// Relative difference of smoothing lengths above which a fluid neighbour counts as being of
/// another resolution ([`ShiftModel::XuFickian`]): 1%, far below any split's ratio (0.5 by
/// default, 0.9 for the paper's) and far above round-off.
pub const JUMP_H_TOL: f64 = 0.01;

/// Particle i's shifting sums over its neighbours, built by [`ShiftSums::add`] inside the rate
/// pass's pair loop (so the sums cost no pass of their own).
#[derive(Clone, Copy, Debug, Default)]
pub struct ShiftSums {
    /// The kernel sum `C_i = sum_j V_j W(r_ij, hbar_ij)` (plus the self term).
    pub c: f64,
    /// The model's gradient sum: `sum_j V_j gradW(x_ij, hbar_ij)` (Fickian, 1/m) or `sum_j V_j
    /// x_ij / r^3` (Xu and Xu-Fickian, dimensionless).
    pub grad: DVec2,
    /// The Fickian gradient sum (1/m): Xu-Fickian's gradient where [`ShiftSums::jump`] is set;
    /// for every model the inward normal near a free surface ([`tangential`]). The Fickian model
    /// keeps it in `grad` and leaves this zero.
    pub grad_f: DVec2,
    /// A fluid neighbour has another smoothing length (Xu-Fickian: Fickian's gradient is used;
    /// every model: a low kernel sum is not taken for a free surface).
    pub jump: bool,
    /// The surface treatment reads `grad_f` and `jump` ([`ShiftSurface::Tangential`]); without
    /// it the Xu and Fickian models do not sum them, so their pair loops do only their own work.
    pub surface: bool,
}

impl ShiftSums {
    /// Nothing summed.
    pub const ZERO: ShiftSums =
        ShiftSums { c: 0.0, grad: DVec2::ZERO, grad_f: DVec2::ZERO, jump: false, surface: false };

    /// The sums with particle i's self term `V_i W(0, h_i)` in `C`; `surface`: the surface
    /// treatment will read the normal and the jump flag.
    pub fn new(self_c: f64, surface: bool) -> Self {
        ShiftSums { c: self_c, surface, ..Default::default() }
    }

    /// The Fickian gradient `sum_j V_j gradW(x_ij, hbar_ij)` (1/m), whatever the model.
    pub fn fickian_grad(&self, model: ShiftModel) -> DVec2 {
        if model == ShiftModel::Fickian { self.grad } else { self.grad_f }
    }

    /// Adds one neighbour's terms: its share of the kernel sum, `V_j W(r, hbar_ij)`, and of the
    /// model's gradient sum. `d = x_i - x_j`, `r2 = |d|^2`, `r = |d|`; `f` is the pair's `F(r,
    /// hbar_ij)`, which the rate pass has computed for its other terms; `fluid_j` says whether j
    /// is fluid (a wall of another spacing is not a resolution jump).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        kernel: &Kernel,
        model: ShiftModel,
        vol_j: f64,
        d: DVec2,
        r2: f64,
        r: f64,
        hi: f64,
        hj: f64,
        f: f64,
        fluid_j: bool,
    ) {
        // Mean-h pair kernel; the same as h_i for equal sizes.
        let hb = 0.5 * (hi + hj);
        let jump = fluid_j && (hj - hi).abs() > JUMP_H_TOL * hi.max(hj);
        self.add_pair(model, vol_j, d, r2 * r, kernel.w(r, hb), f, jump);
    }

    /// [`ShiftSums::add`] from the pair's shared terms (the pass that evaluates each pair once
    /// adds them to both ends): `r3 = r^2 r`, `w = W(r, hbar_ij)`, `f = F(r, hbar_ij)`;
    /// `jump`: j is a fluid neighbour of another smoothing length.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn add_pair(&mut self, model: ShiftModel, vol_j: f64, d: DVec2, r3: f64, w: f64, f: f64, jump: bool) {
        self.c += vol_j * w;
        match model {
            ShiftModel::Xu => {
                self.grad += vol_j / r3 * d;
                if self.surface {
                    self.grad_f += vol_j * f * d;
                }
            }
            ShiftModel::Fickian => self.grad += vol_j * f * d,
            ShiftModel::XuFickian => {
                self.grad += vol_j / r3 * d;
                self.grad_f += vol_j * f * d;
            }
        }
        if self.surface || model == ShiftModel::XuFickian {
            self.jump |= jump;
        }
    }
}

/// The shifting velocity `s` of a particle within a kernel support of a free surface, without
/// its component along the surface normal, estimated by the direction of the Fickian gradient
/// `grad_c` (Lind et al. 2012): the particle may slide along the surface but is not pushed
/// into it or off it. For the Fickian model, whose velocity lies along `grad_c`, nothing is
/// left. Unchanged where `grad_c` is zero.
pub fn tangential(s: DVec2, grad_c: DVec2) -> DVec2 {
    let g2 = grad_c.length_squared();
    if g2 > 0.0 { s - (s.dot(grad_c) / g2) * grad_c } else { s }
}

/// Particle i's shifting velocity (m/s) from its sums: zero near a free surface (`C` below
/// `surface_c`), else `beta u_ref grad` (Xu; Xu-Fickian away from a jump) or `-A h_i u_ref grad`
/// (Fickian; Xu-Fickian at a jump, from `grad_f`), capped at [`SHIFT_CAP`] `u_ref`.
pub fn shift_velocity(sp: &ShiftParams, sums: &ShiftSums, hi: f64) -> DVec2 {
    if sums.c < sp.surface_c {
        return DVec2::ZERO;
    }
    let s = match sp.model {
        ShiftModel::Xu => sp.beta * sp.u_ref * sums.grad,
        ShiftModel::Fickian => -sp.a * hi * sp.u_ref * sums.grad,
        ShiftModel::XuFickian if sums.jump => -sp.a * hi * sp.u_ref * sums.grad_f,
        ShiftModel::XuFickian => sp.beta * sp.u_ref * sums.grad,
    };
    let cap = SHIFT_CAP * sp.u_ref;
    if s.length_squared() > cap * cap { s * (cap / s.length()) } else { s }
}
