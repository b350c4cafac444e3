//! The particle store: a structure of arrays and the only code that adds, removes or reorders
//! particles. Every field of every particle lives in one `Vec` per quantity; all of them are
//! permuted, grown and compacted together here, so no other module can let them fall out of step.
//!
//! Each particle carries its own mass `m` (kg per metre of depth, 2D) and smoothing length `h`
//! (m); both change only through a split or a merge, never in time.

use glam::{DMat2, DVec2};

/// What a particle is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// Fluid: integrated in time.
    Fluid = 0,
    /// Boundary (wall) particle: prescribed velocity, pressure extrapolated from the fluid.
    Wall = 1,
    /// Open-boundary buffer particle (`sim::open`): a neighbour of the fluid like a fluid
    /// particle, its state prescribed or extrapolated, drifting with its own velocity; its
    /// `open` is the index of its open boundary.
    Buffer = 2,
}

/// The data that creates one particle.
#[derive(Clone, Copy, Debug)]
pub struct NewParticle {
    /// Position (m).
    pub x: DVec2,
    /// Velocity (m/s); for a wall, its prescribed velocity.
    pub v: DVec2,
    /// Density (kg/m^3).
    pub rho: f64,
    /// Mass (kg/m, 2D).
    pub m: f64,
    /// Smoothing length (m).
    pub h: f64,
    /// Fluid, wall or buffer.
    pub kind: Kind,
    /// Refinement level (0 = base resolution).
    pub level: u8,
    /// Wall group of a wall particle (the scene's walls, then its bodies); 0 for the others.
    pub group: u16,
    /// Open boundary (index among the scene's inlets, then outlets) of a buffer particle; 0
    /// for the others.
    pub open: u16,
}

macro_rules! store {
    ($($(#[$meta:meta])* $name:ident : $ty:ty = $default:expr),* $(,)?) => {
        /// Structure of arrays holding every particle, fluid and wall.
        #[derive(Clone, Debug, Default)]
        pub struct Particles {
            $($(#[$meta])* pub $name: Vec<$ty>,)*
            next_id: u64,
        }

        impl Particles {
            fn push_defaults(&mut self) {
                $(self.$name.push($default);)*
            }

            /// Reorders every array: new slot `k` holds old particle `perm[k]`.
            /// `perm` must be a permutation of `0..len`.
            pub fn permute(&mut self, perm: &[u32]) {
                debug_assert_eq!(perm.len(), self.len());
                $(
                    let old = std::mem::take(&mut self.$name);
                    self.$name = perm.iter().map(|&k| old[k as usize]).collect();
                )*
            }

            /// Removes every particle with `remove[i] == true`, keeping the order of the rest.
            pub fn remove_marked(&mut self, remove: &[bool]) {
                debug_assert_eq!(remove.len(), self.len());
                $(
                    let mut k = 0;
                    self.$name.retain(|_| { let keep = !remove[k]; k += 1; keep });
                )*
            }

            fn check_lengths(&self) -> bool {
                let n = self.x.len();
                true $(&& self.$name.len() == n)*
            }
        }
    };
}

store! {
    /// Position (m).
    x: DVec2 = DVec2::ZERO,
    /// Velocity (m/s). For walls: the prescribed wall velocity.
    v: DVec2 = DVec2::ZERO,
    /// Density (kg/m^3).
    rho: f64 = 0.0,
    /// Pressure (Pa), from the equation of state at the last rate evaluation; for walls, the
    /// extrapolated pressure.
    p: f64 = 0.0,
    /// Mass (kg/m).
    m: f64 = 0.0,
    /// Smoothing length (m).
    h: f64 = 0.0,
    /// Fluid or wall.
    kind: Kind = Kind::Fluid,
    /// Refinement level.
    level: u8 = 0,
    /// Wall group of a wall particle (the scene's walls, then its bodies); 0 for the others.
    group: u16 = 0,
    /// Open boundary of a buffer particle (`sim::open`); 0 for the others.
    open: u16 = 0,
    /// Stable identifier (never reused), for diagnostics that name a particle.
    id: u64 = 0,
    /// Acceleration at the last rate evaluation (m/s^2). Under per-level stepping, without the
    /// pressure and viscous pair terms of finer-bin fluid neighbours (those are in `a_x`).
    a: DVec2 = DVec2::ZERO,
    /// Per-level stepping: the pressure and viscous pair accelerations (m/s^2) from the fluid
    /// neighbours of the next finer bin, evaluated at that bin's step ends and kicked with its
    /// step (`integrate`), so each pair's two impulses fall at the same times. Zero with one
    /// global step.
    a_x: DVec2 = DVec2::ZERO,
    /// Density rate at the last rate evaluation (kg/m^3/s).
    drho: f64 = 0.0,
    /// Predicted velocity used by the rate evaluation (m/s). For walls: the extrapolated
    /// no-slip velocity `2 v_w - v~` (Adami et al. 2012).
    v_eval: DVec2 = DVec2::ZERO,
    /// Predicted density used by the rate evaluation (kg/m^3).
    rho_eval: f64 = 0.0,
    /// Shifting velocity (m/s), added to the drift only.
    shift: DVec2 = DVec2::ZERO,
    /// Shifting with the velocity correction only ([`crate::sim::shifting::ShiftCorrection`]):
    /// the velocity gradient `dv_a/dx_b = sum_j V_j (v_j - v_i)_a dW/dx_b` (1/s, columns `b`)
    /// at the last rate evaluation; the drift adds `dt (grad v) delta` to the velocity.
    grad_v: DMat2 = DMat2::ZERO,
    /// Shifting with the tangential surface treatment only: the Fickian gradient `sum_j V_j
    /// gradW(x_ij, hbar_ij)` (1/m) at the last rate evaluation, whose direction is the inward
    /// normal near a free surface.
    shift_n: DVec2 = DVec2::ZERO,
    /// Shifting with the tangential surface treatment only: the kernel sum `C` fell below
    /// `surface_c` at the last rate evaluation, with no neighbour of another h (the particle is
    /// on a free surface).
    surface: bool = false,
    /// Time-step bin of a fluid particle under per-level stepping (`integrate::assign_bins`):
    /// it steps with `dt_0 2^bin`. 0 (the finest step) with one global step and for every
    /// particle that is not fluid.
    bin: u8 = 0,
    /// Set by a refinement pass on the particles whose last rates it left inconsistent with
    /// their neighbours' (daughters, merged particles and their list neighbours): under
    /// per-level stepping they are evaluated again before the next cycle (`Simulation`).
    stale: bool = false,
}

impl Particles {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of particles (fluid and wall).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there is no particle.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Appends a particle and returns its slot.
    pub fn push(&mut self, p: NewParticle) -> usize {
        self.push_defaults();
        let i = self.len() - 1;
        self.overwrite(i, p);
        self.id[i] = self.next_id;
        self.next_id += 1;
        debug_assert!(self.check_lengths());
        i
    }

    /// Gives slot `i` a new state (a merge writes the merged particle into the survivor's
    /// slot); its id stays, the evaluation state starts at the new velocity and density.
    pub fn overwrite(&mut self, i: usize, p: NewParticle) {
        self.x[i] = p.x;
        self.v[i] = p.v;
        self.v_eval[i] = p.v;
        self.rho[i] = p.rho;
        self.rho_eval[i] = p.rho;
        self.m[i] = p.m;
        self.h[i] = p.h;
        self.kind[i] = p.kind;
        self.level[i] = p.level;
        self.group[i] = p.group;
        self.open[i] = p.open;
    }

    /// Number of fluid particles.
    pub fn fluid_count(&self) -> usize {
        self.kind.iter().filter(|&&k| k == Kind::Fluid).count()
    }

    /// Largest smoothing length present (m), 0 when empty.
    pub fn h_max(&self) -> f64 {
        self.h.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest smoothing length present (m), 0 when empty.
    pub fn h_min(&self) -> f64 {
        let m = self.h.iter().copied().fold(f64::INFINITY, f64::min);
        if m.is_finite() { m } else { 0.0 }
    }

    /// Smallest smoothing length among fluid particles (m), infinity when there is none.
    pub fn h_min_fluid(&self) -> f64 {
        self.h.iter().zip(&self.kind).filter(|(_, k)| **k == Kind::Fluid).map(|(h, _)| *h).fold(f64::INFINITY, f64::min)
    }
}
