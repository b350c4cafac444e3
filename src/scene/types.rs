//! The serde types of a scene file (`cases/*.toml`, `version = 1`). Unknown keys are refused.

use crate::sim::kernel::KernelKind;
use serde::{Deserialize, Serialize};

// Each element's table lives beside its checks; they are all reachable from here.
pub use super::bodies::{BodyCfg, GroupElement, MotionCfg, MotionLaw};
pub use super::open::{InletCfg, OutletCfg};
pub use super::probe::{FrontCfg, ProbeCfg, ProbeField, ProbeReference};
pub use super::shape::{Shape, Side};
pub use super::wall::{SideVelocity, WallCfg, layers_covering_support};
pub use super::zone::{RefinementCfg, ZoneCfg};

/// A complete scene: everything a run needs.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// File format version; must be 1.
    pub version: u32,
    /// Short identifier of the case.
    pub name: String,
    /// What the case shows, what to look at, what to try (shown by the explorer).
    #[serde(default)]
    pub description: String,
    /// The fluid domain and its periodic axes.
    pub domain: DomainCfg,
    /// Fluid properties.
    pub fluid: FluidCfg,
    /// Spacing, kernel and h/dx.
    pub resolution: ResolutionCfg,
    /// End time and time-step control.
    pub time: TimeCfg,
    /// The physics terms the scene uses; an absent term costs nothing.
    #[serde(default)]
    pub physics: PhysicsCfg,
    /// Fluid blocks, filled on a lattice of spacing `resolution.dx`.
    #[serde(default, rename = "block")]
    pub blocks: Vec<BlockCfg>,
    /// Walls of boundary particles.
    #[serde(default, rename = "wall")]
    pub walls: Vec<WallCfg>,
    /// Bodies: solid shapes of wall particles with a prescribed motion and a measured load.
    #[serde(default, rename = "body", skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<BodyCfg>,
    /// Probe lines sampled during a run (`vrsph run --probes DIR`).
    #[serde(default, rename = "probe", skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<ProbeCfg>,
    /// A surge-front tracker (the dam break's leading edge), reported in the summary's `front`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front: Option<FrontCfg>,
    /// Velocity inlets (open boundaries).
    #[serde(default, rename = "inlet", skip_serializing_if = "Vec::is_empty")]
    pub inlets: Vec<InletCfg>,
    /// Outlets (open boundaries).
    #[serde(default, rename = "outlet", skip_serializing_if = "Vec::is_empty")]
    pub outlets: Vec<OutletCfg>,
    /// Splitting and coalescing settings (on when this table or any zone is present).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refinement: Option<RefinementCfg>,
    /// Refinement zones.
    #[serde(default, rename = "zone", skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<ZoneCfg>,
    /// Analytic solution to compare with, when the case has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analytic: Option<AnalyticCfg>,
    /// Output settings.
    #[serde(default)]
    pub output: OutputCfg,
    /// A guided exercise for the explorer (`lessons/`); runs ignore it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lesson: Option<crate::scene::lesson::LessonCfg>,
}

/// `[domain]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DomainCfg {
    /// Lower corner (m).
    pub min: [f64; 2],
    /// Upper corner (m).
    pub max: [f64; 2],
    /// Periodic in x, in y.
    #[serde(default)]
    pub periodic: [bool; 2],
}

/// `[fluid]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidCfg {
    /// Reference density (kg/m^3).
    pub rho0: f64,
    /// Largest expected speed (m/s); sets `c0 = 10 u_max` when `c0` is absent.
    pub u_max: f64,
    /// Artificial speed of sound (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c0: Option<f64>,
    /// Tait exponent.
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Background pressure added to the equation of state (Pa).
    #[serde(default)]
    pub background_pressure: f64,
    /// The lowest pressure a wall particle's extrapolation may give (Pa, on the equation of
    /// state's scale, background included); absent: none, Adami et al.'s extrapolation as
    /// published. A floor at 0 keeps a wall from pulling a free surface's particles onto it;
    /// in a flow whose pressure is a gauge pressure (a channel with its outlet at 0, a closed
    /// box) it cuts off every suction on the walls and bodies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_pressure_floor: Option<f64>,
}

fn default_gamma() -> f64 {
    7.0
}

impl FluidCfg {
    /// The speed of sound in force: `c0`, or `10 u_max`.
    pub fn c0(&self) -> f64 {
        self.c0.unwrap_or(10.0 * self.u_max)
    }
}

/// `[resolution]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ResolutionCfg {
    /// Base particle spacing (m).
    pub dx: f64,
    /// Smoothing length over spacing.
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
    /// Kernel.
    #[serde(default)]
    pub kernel: KernelKind,
    /// The neighbour lists' Verlet skin as a fraction of the smallest h (`SimParams::skin`):
    /// wider lists, rebuilt less often (default [`crate::scene::SKIN`]).
    #[serde(default = "default_skin", skip_serializing_if = "is_default_skin")]
    pub skin: f64,
}

fn default_h_over_dx() -> f64 {
    1.3
}

fn default_skin() -> f64 {
    super::SKIN
}

fn is_default_skin(s: &f64) -> bool {
    *s == super::SKIN
}

/// `[time]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeCfg {
    /// End time (s).
    pub end: f64,
    /// CFL number.
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Largest allowed `|rho/rho0 - 1|`.
    #[serde(default = "default_density_bound")]
    pub density_bound: f64,
    /// Per-level time stepping: `"off"` (every particle takes the finest step) or `"levels"`.
    #[serde(default, skip_serializing_if = "MultiStep::is_off")]
    pub multi_step: MultiStep,
    /// Per-level stepping's band round a finer bin: which coarser particles take the finer step.
    #[serde(default, skip_serializing_if = "BinBand::is_default")]
    pub bin_band: BinBand,
}

/// `time.multi_step`: one global time step, or per-level steps (`dt_0 2^k` for particles `k`
/// levels coarser than the finest, synchronised at the coarsest step).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum MultiStep {
    /// Every particle takes the finest level's step (the paper's scheme).
    #[default]
    Off,
    /// Per-level steps in power-of-two bins.
    Levels,
}

impl MultiStep {
    /// The scene-file names, in declaration order.
    pub const NAMES: &'static [&'static str] = &["off", "levels"];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            MultiStep::Off => "off",
            MultiStep::Levels => "levels",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(s: &str) -> Option<MultiStep> {
        match s {
            "off" => Some(MultiStep::Off),
            "levels" => Some(MultiStep::Levels),
            _ => None,
        }
    }

    /// True for one global step.
    pub fn is_off(&self) -> bool {
        *self == MultiStep::Off
    }
}

/// `time.bin_band`: under per-level stepping, the coarser particles that take a finer
/// neighbour's step (`SimParams::bin_band`, [`crate::sim::integrate::assign_bins`]).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum BinBand {
    /// None: every particle keeps the bin of its own step limit. At a 2:1 jump a coarse
    /// particle then steps up to 4/3 over the CFL limit of its pairs with finer ones (their
    /// mean h is 3/4 of its own); for measuring what the band does, not for production.
    None,
    /// The default: a particle with a finer-bin particle in its neighbour list (the support
    /// and the lists' skin) takes that bin, the narrowest band that keeps every pair within
    /// the CFL limit of its mean h for as long as the lists hold.
    #[default]
    Lists,
    /// Two rings: also the list neighbours of those particles.
    Wide,
}

impl BinBand {
    /// The scene-file names, in declaration order.
    pub const NAMES: &'static [&'static str] = &["none", "lists", "wide"];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            BinBand::None => "none",
            BinBand::Lists => "lists",
            BinBand::Wide => "wide",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(s: &str) -> Option<BinBand> {
        match s {
            "none" => Some(BinBand::None),
            "lists" => Some(BinBand::Lists),
            "wide" => Some(BinBand::Wide),
            _ => None,
        }
    }

    /// The rings of list neighbours that take a finer bin (0, 1 or 2).
    pub fn rings(self) -> u8 {
        match self {
            BinBand::None => 0,
            BinBand::Lists => 1,
            BinBand::Wide => 2,
        }
    }

    /// True for the default band.
    pub fn is_default(&self) -> bool {
        *self == BinBand::Lists
    }
}

fn default_cfl() -> f64 {
    0.25
}
fn default_density_bound() -> f64 {
    0.5
}

/// `[physics]`: each present table turns a term on.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PhysicsCfg {
    /// Laminar (Morris) viscosity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscosity: Option<ViscosityCfg>,
    /// Body force (gravity or a driving force).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_force: Option<BodyForceCfg>,
    /// Density diffusion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_diffusion: Option<DiffusionCfg>,
    /// Particle shifting.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shifting: Option<ShiftingCfg>,
}

pub use crate::sim::shifting::{ShiftCorrection, ShiftModel, ShiftSurface};

/// `[physics.shifting]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShiftingCfg {
    /// The model.
    #[serde(default)]
    pub model: ShiftModel,
    /// Fickian coefficient A (dimensionless).
    #[serde(default = "default_shift_a")]
    pub a: f64,
    /// Xu coefficient beta (dimensionless).
    #[serde(default = "default_shift_beta")]
    pub beta: f64,
    /// Next to a free surface or void; `None`: `tangential` when the scene has a body force,
    /// else `fill` ([`ShiftingCfg::surface_for`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<ShiftSurface>,
    /// What a shifted particle's velocity does (`none`: the paper's; `velocity`: corrected to
    /// the field at its new position).
    #[serde(default, skip_serializing_if = "is_default_correction")]
    pub correction: ShiftCorrection,
}

fn is_default_correction(c: &ShiftCorrection) -> bool {
    *c == ShiftCorrection::None
}

impl ShiftingCfg {
    /// The active model's coefficient: `a` for Fickian, `beta` for Xu, the larger of the two for
    /// Xu-Fickian (0: shifting off).
    pub fn coefficient(&self) -> f64 {
        match self.model {
            ShiftModel::Fickian => self.a,
            ShiftModel::Xu => self.beta,
            ShiftModel::XuFickian => self.a.max(self.beta),
        }
    }

    /// The surface treatment in force: the one set, else `tangential` with a body force (a
    /// liquid under gravity has a free surface) and `fill` without one (a low kernel sum is a
    /// void inside the flow).
    pub fn surface_for(&self, body_force: bool) -> ShiftSurface {
        self.surface.unwrap_or(if body_force { ShiftSurface::Tangential } else { ShiftSurface::Fill })
    }
}

fn default_shift_a() -> f64 {
    crate::sim::shifting::A_DEFAULT
}

fn default_shift_beta() -> f64 {
    crate::sim::shifting::BETA_DEFAULT
}

impl Default for ShiftingCfg {
    fn default() -> Self {
        ShiftingCfg {
            model: ShiftModel::Fickian,
            a: default_shift_a(),
            beta: default_shift_beta(),
            surface: None,
            correction: ShiftCorrection::None,
        }
    }
}

/// `[physics.viscosity]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ViscosityCfg {
    /// Kinematic viscosity (m^2/s).
    pub nu: f64,
}

/// `[physics.body_force]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct BodyForceCfg {
    /// x component (m/s^2).
    #[serde(default)]
    pub x: f64,
    /// y component (m/s^2).
    #[serde(default)]
    pub y: f64,
}

/// `[physics.density_diffusion]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DiffusionCfg {
    /// Coefficient xi (0.2 here is Molteni & Colagrossi's delta = 0.1).
    pub xi: f64,
}

/// Initial state of a fluid block.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Initial {
    /// At rest, `rho = rho0`.
    #[default]
    Rest,
    /// At rest with the hydrostatic pressure of the body force below the block's top.
    Hydrostatic,
    /// The Taylor-Green vortex at t = 0 (velocity and pressure), needs `[analytic]` of that kind.
    TaylorGreen,
}

/// `[[block]]`: a rectangle of fluid.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BlockCfg {
    /// Lower corner (m).
    pub min: [f64; 2],
    /// Upper corner (m).
    pub max: [f64; 2],
    /// Initial state.
    #[serde(default)]
    pub initial: Initial,
    /// Initial velocity added to the initial state (m/s).
    #[serde(default)]
    pub velocity: [f64; 2],
    /// Random displacement of each lattice point, up to this fraction of dx on each axis
    /// (deterministic: a hash of the point's index), in [0, `JITTER_MAX`]. 0 (the default): a
    /// perfect lattice.
    /// A perfect lattice is an unstable equilibrium in some flows (Taylor-Green: the error
    /// jumps from 0.6% to 7% between t = 0.05 and 0.1 at 50 x 50); a small jitter avoids it.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub jitter: f64,
}

pub(crate) fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// `[analytic]`: the analytic solution the run is compared with.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AnalyticCfg {
    /// Taylor-Green vortex of amplitude `u` (m/s) in a doubly periodic square.
    TaylorGreen {
        /// Velocity amplitude (m/s).
        u: f64,
    },
    /// Poiseuille start-up flow (Morris et al. 1997) between walls at the domain's y bounds,
    /// driven by `physics.body_force.x`.
    Poiseuille,
    /// Hydrostatic pressure `rho0 |g| (top - y)` below the top of the first block.
    Hydrostatic,
}

/// `[output]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputCfg {
    /// Simulated time between metrics rows (s); 0: every step.
    #[serde(default = "default_metrics_every")]
    pub metrics_every: f64,
}

fn default_metrics_every() -> f64 {
    0.01
}

impl Default for OutputCfg {
    fn default() -> Self {
        OutputCfg { metrics_every: default_metrics_every() }
    }
}

/// Serde's default for flags that are on unless set.
pub(crate) fn default_true() -> bool {
    true
}

/// Serde's default of 1.
pub(crate) fn default_one() -> f64 {
    1.0
}

/// Serde's test for a value left at 1.
pub(crate) fn is_one(x: &f64) -> bool {
    *x == 1.0
}
