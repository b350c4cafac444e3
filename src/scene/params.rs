//! Every tunable parameter, declared once: key, unit, range, help, and whether it can change
//! while a run goes on. The declarations drive validation of scene files, `--set key=value`,
//! `vrsph params`, and the explorer's parameter panel.

pub use super::param_decl::{ParamDecl, ParamKind, ParamValue};
use super::types::{
    BinBand, BodyForceCfg, DiffusionCfg, MultiStep, RefinementCfg, Scene, ShiftCorrection, ShiftModel, ShiftSurface,
    ShiftingCfg, ViscosityCfg,
};
use crate::sim::jump::JumpTreatment;
use crate::sim::kernel::KernelKind;
use crate::sim::refinement::gradient::SplitField;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// Largest lattice jitter of a fluid block, in units of dx (below half a spacing, so that
/// neighbouring points cannot swap or meet).
pub const JITTER_MAX: f64 = 0.49;

/// The scene-file name of a choice (its serde name: `"hex_centre"`).
fn choice_of<T: Serialize>(v: &T) -> ParamValue {
    ParamValue::Choice(serde_json::to_value(v).ok().and_then(|x| x.as_str().map(str::to_string)).unwrap_or_default())
}

/// The choice named `v`, as the scene file would read it.
pub fn parse_choice<T: DeserializeOwned>(v: &ParamValue) -> Option<T> {
    match v {
        ParamValue::Choice(name) => serde_json::from_value(serde_json::Value::String(name.clone())).ok(),
        ParamValue::Real(_) => None,
    }
}

/// The scene's `[refinement]` table, created with its defaults if absent (setting a refinement
/// key turns refinement on, like any other term).
fn refinement(s: &mut Scene) -> &mut RefinementCfg {
    s.refinement.get_or_insert_with(RefinementCfg::default)
}

fn real(v: &ParamValue) -> f64 {
    match v {
        ParamValue::Real(x) => *x,
        ParamValue::Choice(_) => f64::NAN,
    }
}

/// A choice value parsed by `from_name` (`None` for a real or an unknown name, which the
/// table's kind has already refused).
fn choice<T>(v: &ParamValue, from_name: fn(&str) -> Option<T>) -> Option<T> {
    match v {
        ParamValue::Choice(name) => from_name(name),
        ParamValue::Real(_) => None,
    }
}

const fn r(min: f64, max: f64) -> ParamKind {
    ParamKind::Real { min, max }
}

/// All declared parameters.
pub const PARAMS: &[ParamDecl] = &[
    ParamDecl {
        key: "fluid.rho0",
        unit: "kg/m^3",
        kind: r(1e-3, 1e5),
        help: "reference density",
        live: false,
        on: None,
        get: |s| Some(ParamValue::Real(s.fluid.rho0)),
        set: |s, v| s.fluid.rho0 = real(v),
    },
    ParamDecl {
        key: "fluid.u_max",
        unit: "m/s",
        kind: r(1e-12, 1e4),
        help: "largest expected speed; c0 defaults to 10 u_max",
        live: false,
        on: None,
        get: |s| Some(ParamValue::Real(s.fluid.u_max)),
        set: |s, v| s.fluid.u_max = real(v),
    },
    ParamDecl {
        key: "fluid.c0",
        unit: "m/s",
        kind: r(1e-12, 1e5),
        help: "artificial speed of sound; at least 5 u_max (Mach <= 0.2)",
        live: false,
        on: None,
        get: |s| Some(ParamValue::Real(s.fluid.c0())),
        set: |s, v| s.fluid.c0 = Some(real(v)),
    },
    ParamDecl {
        key: "fluid.gamma",
        unit: "1",
        kind: r(1.0, 7.0),
        help: "Tait exponent",
        live: false,
        on: None,
        get: |s| Some(ParamValue::Real(s.fluid.gamma)),
        set: |s, v| s.fluid.gamma = real(v),
    },
    ParamDecl {
        key: "fluid.background_pressure",
        unit: "Pa",
        kind: r(0.0, 1e9),
        help: "constant added to the equation of state",
        live: false,
        on: None,
        get: |s| Some(ParamValue::Real(s.fluid.background_pressure)),
        set: |s, v| s.fluid.background_pressure = real(v),
    },
    ParamDecl {
        key: "fluid.wall_pressure_floor",
        unit: "Pa",
        kind: r(-1e9, 1e9),
        help: "lowest pressure a wall particle takes (absent: none); 0 keeps walls from pulling a free surface's particles, but cuts off suction on bodies",
        live: true,
        on: Some(0.0),
        get: |s| s.fluid.wall_pressure_floor.map(ParamValue::Real),
        set: |s, v| s.fluid.wall_pressure_floor = Some(real(v)),
    },
    ParamDecl {
        key: "resolution.dx",
        unit: "m",
        kind: r(1e-7, 1e3),
        help: "base particle spacing",
        live: false,
        on: None,
        get: |s| Some(ParamValue::Real(s.resolution.dx)),
        set: |s, v| s.resolution.dx = real(v),
    },
    ParamDecl {
        key: "resolution.h_over_dx",
        unit: "1",
        kind: r(1.0, 2.5),
        help: "smoothing length over spacing: below 1 too few neighbours, above 2.5 cost without accuracy",
        live: false,
        on: None,
        get: |s| Some(ParamValue::Real(s.resolution.h_over_dx)),
        set: |s, v| s.resolution.h_over_dx = real(v),
    },
    ParamDecl {
        key: "resolution.skin",
        unit: "h_min",
        kind: r(0.0, 1.0),
        help: "the neighbour lists' Verlet skin: lists hold pairs up to skin h_min beyond the support and are rebuilt once a particle has moved half of it; wider lists cost more per rate pass and less in rebuilds (0: rebuilt every step; the best value depends on the case)",
        live: false,
        on: None,
        get: |s| Some(ParamValue::Real(s.resolution.skin)),
        set: |s, v| s.resolution.skin = real(v),
    },
    ParamDecl {
        key: "resolution.kernel",
        unit: "",
        kind: ParamKind::Choice(KernelKind::NAMES),
        help: "smoothing kernel",
        live: false,
        on: None,
        get: |s| Some(ParamValue::Choice(s.resolution.kernel.name().to_string())),
        set: |s, v| {
            if let Some(k) = choice(v, KernelKind::from_name) {
                s.resolution.kernel = k;
            }
        },
    },
    ParamDecl {
        key: "block.jitter",
        unit: "1",
        kind: r(0.0, JITTER_MAX),
        help: "start from a disturbed lattice: every fluid block's points moved by up to this fraction of dx on each axis (deterministic; 0: a perfect lattice)",
        live: false,
        on: None,
        // The first block's value; one out of range is left to the block check, which names
        // the block and the value's line and column.
        get: |s| s.blocks.first().map(|b| b.jitter).filter(|j| (0.0..=JITTER_MAX).contains(j)).map(ParamValue::Real),
        set: |s, v| s.blocks.iter_mut().for_each(|b| b.jitter = real(v)),
    },
    ParamDecl {
        key: "time.end",
        unit: "s",
        kind: r(1e-12, 1e6),
        help: "simulated end time",
        live: true,
        on: None,
        get: |s| Some(ParamValue::Real(s.time.end)),
        set: |s, v| s.time.end = real(v),
    },
    ParamDecl {
        key: "time.cfl",
        unit: "1",
        kind: r(0.01, 0.5),
        help: "CFL number of the acoustic time-step limit",
        live: true,
        on: None,
        get: |s| Some(ParamValue::Real(s.time.cfl)),
        set: |s, v| s.time.cfl = real(v),
    },
    ParamDecl {
        key: "time.density_bound",
        unit: "1",
        kind: r(0.001, 0.9),
        help: "largest |rho/rho0 - 1| before the run stops as unstable",
        live: true,
        on: None,
        get: |s| Some(ParamValue::Real(s.time.density_bound)),
        set: |s, v| s.time.density_bound = real(v),
    },
    ParamDecl {
        key: "time.multi_step",
        unit: "1",
        kind: ParamKind::Choice(MultiStep::NAMES),
        help: "time stepping: off (every particle takes the finest level's step, the paper's scheme) or levels (a particle k levels coarser steps with 2^k times the finest step, at most 8x; one next to a finer level takes the finer step; synchronised at the coarsest step; momentum exact to round-off (a coarse particle kicks its finer neighbours' pair forces with their step); off by default until every refined case is measured with it)",
        live: true,
        on: None,
        get: |s| Some(ParamValue::Choice(s.time.multi_step.name().into())),
        set: |s, v| {
            if let Some(m) = choice(v, MultiStep::from_name) {
                s.time.multi_step = m;
            }
        },
    },
    ParamDecl {
        key: "time.bin_band",
        unit: "",
        kind: ParamKind::Choice(BinBand::NAMES),
        help: "per-level stepping's band round a finer bin: lists (a particle with a finer-bin particle in its neighbour list takes that bin: the narrowest band that keeps every pair within the CFL limit of its mean h), none (every particle keeps its own limit's bin: up to 4/3 over a 2:1 pair's limit; for study) or wide (two rings of list neighbours)",
        live: true,
        on: None,
        get: |s| Some(ParamValue::Choice(s.time.bin_band.name().into())),
        set: |s, v| {
            if let Some(b) = choice(v, BinBand::from_name) {
                s.time.bin_band = b;
            }
        },
    },
    ParamDecl {
        key: "physics.viscosity.nu",
        unit: "m^2/s",
        kind: r(0.0, 1e3),
        help: "kinematic viscosity (laminar, Morris 1997)",
        live: true,
        on: Some(1e-3),
        get: |s| s.physics.viscosity.as_ref().map(|v| ParamValue::Real(v.nu)),
        set: |s, v| s.physics.viscosity = Some(ViscosityCfg { nu: real(v) }),
    },
    ParamDecl {
        key: "physics.density_diffusion.xi",
        unit: "1",
        kind: r(0.0, 1.0),
        help: "density diffusion coefficient (0.2 = Molteni-Colagrossi delta 0.1)",
        live: true,
        on: Some(0.2),
        get: |s| s.physics.density_diffusion.as_ref().map(|d| ParamValue::Real(d.xi)),
        set: |s, v| s.physics.density_diffusion = Some(DiffusionCfg { xi: real(v) }),
    },
    ParamDecl {
        key: "physics.shifting.model",
        unit: "1",
        kind: ParamKind::Choice(ShiftModel::NAMES),
        help: "shifting model: fickian (delta = -A h u_max grad C), xu (delta = beta u_max sum V_j x_ij/r^3), or xu_fickian (xu in the bulk, fickian where a fluid neighbour has another h)",
        live: true,
        on: None,
        get: |s| s.physics.shifting.as_ref().map(|d| ParamValue::Choice(d.model.name().into())),
        set: |s, v| {
            if let Some(m) = choice(v, ShiftModel::from_name) {
                s.physics.shifting.get_or_insert_with(ShiftingCfg::default).model = m;
            }
        },
    },
    ParamDecl {
        key: "physics.shifting.a",
        unit: "1",
        kind: r(0.0, 10.0),
        help: "Fickian shifting coefficient A (Lind 2012: 1-6); delta = -A h u_max grad C",
        live: true,
        on: Some(2.0),
        get: |s| s.physics.shifting.as_ref().map(|d| ParamValue::Real(d.a)),
        set: |s, v| s.physics.shifting.get_or_insert_with(ShiftingCfg::default).a = real(v),
    },
    ParamDecl {
        key: "physics.shifting.beta",
        unit: "1",
        kind: r(0.0, 2.0),
        help: "Xu shifting coefficient beta (0.1-1); delta = beta u_max sum_j V_j x_ij / r^3",
        live: true,
        on: Some(1.0),
        get: |s| s.physics.shifting.as_ref().map(|d| ParamValue::Real(d.beta)),
        set: |s, v| s.physics.shifting.get_or_insert_with(ShiftingCfg::default).beta = real(v),
    },
    ParamDecl {
        key: "physics.shifting.surface",
        unit: "1",
        kind: ParamKind::Choice(ShiftSurface::NAMES),
        help: "next to a particle with a low kernel sum (C < 0.9, not shifted itself): fill (neighbours shifted in full, towards it: fills a void) or tangential (shifted along the surface only: a free surface is not lifted); default tangential with a body force, fill without",
        live: true,
        on: None,
        get: |s| {
            s.physics
                .shifting
                .as_ref()
                .map(|d| ParamValue::Choice(d.surface_for(s.physics.body_force.is_some()).name().into()))
        },
        set: |s, v| {
            if let Some(m) = choice(v, ShiftSurface::from_name) {
                s.physics.shifting.get_or_insert_with(ShiftingCfg::default).surface = Some(m);
            }
        },
    },
    ParamDecl {
        key: "physics.shifting.correction",
        unit: "1",
        kind: ParamKind::Choice(ShiftCorrection::NAMES),
        help: "a shifted particle's velocity: none (the paper's: only positions move, momentum exact; the shift carries momentum across the flow like a diffusion) or velocity (corrected to the field at the new position, v += dt (grad v) delta, Lind et al. 2012; momentum not exact)",
        live: true,
        on: None,
        get: |s| s.physics.shifting.as_ref().map(|d| ParamValue::Choice(d.correction.name().into())),
        set: |s, v| {
            if let Some(m) = choice(v, ShiftCorrection::from_name) {
                s.physics.shifting.get_or_insert_with(ShiftingCfg::default).correction = m;
            }
        },
    },
    ParamDecl {
        key: "physics.body_force.x",
        unit: "m/s^2",
        kind: r(-1e6, 1e6),
        help: "body force, x component",
        live: true,
        on: Some(0.0),
        get: |s| s.physics.body_force.as_ref().map(|b| ParamValue::Real(b.x)),
        set: |s, v| s.physics.body_force.get_or_insert_with(BodyForceCfg::default).x = real(v),
    },
    ParamDecl {
        key: "physics.body_force.y",
        unit: "m/s^2",
        kind: r(-1e6, 1e6),
        help: "body force, y component (gravity: -9.81)",
        live: true,
        on: Some(-9.81),
        get: |s| s.physics.body_force.as_ref().map(|b| ParamValue::Real(b.y)),
        set: |s, v| s.physics.body_force.get_or_insert_with(BodyForceCfg::default).y = real(v),
    },
    ParamDecl {
        key: "refinement.pattern",
        unit: "1",
        kind: ParamKind::Choice(&["square", "square_centre", "hex_centre"]),
        help: "split pattern: square (4 daughters, the default), square_centre (5), hex_centre (7, the paper)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| choice_of(&r.pattern)),
        set: |s, v| {
            if let Some(x) = parse_choice(v) {
                refinement(s).pattern = x;
            }
        },
    },
    ParamDecl {
        key: "refinement.eps",
        unit: "1",
        kind: r(0.01, 1.0),
        help: "daughter distance over the mother's h (default 0.4; lattice-filling 0.272 for the square with h from the spacing)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().and_then(|r| r.eps).map(ParamValue::Real),
        set: |s, v| refinement(s).eps = Some(real(v)),
    },
    ParamDecl {
        key: "refinement.alpha",
        unit: "1",
        kind: r(0.3, 1.5),
        help: "daughter h over mother h in the density-error functional and for split_h = alpha (paper: 0.9)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| ParamValue::Real(r.alpha)),
        set: |s, v| refinement(s).alpha = real(v),
    },
    ParamDecl {
        key: "refinement.split_h",
        unit: "1",
        kind: ParamKind::Choice(&["spacing", "alpha"]),
        help: "daughters' h: spacing (keep h/dx, equal masses; the default) or alpha (alpha h, the paper)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| choice_of(&r.split_h)),
        set: |s, v| {
            if let Some(x) = parse_choice(v) {
                refinement(s).split_h = x;
            }
        },
    },
    ParamDecl {
        key: "refinement.orient",
        unit: "1",
        kind: ParamKind::Choice(&["velocity", "axes"]),
        help: "split pattern turned to the mother's velocity (the paper; default) or to the axes",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| choice_of(&r.orient)),
        set: |s, v| {
            if let Some(x) = parse_choice(v) {
                refinement(s).orient = x;
            }
        },
    },
    ParamDecl {
        key: "refinement.merge_h",
        unit: "1",
        kind: ParamKind::Choice(&["spacing", "kernel"]),
        help: "merged h: spacing (keep h/dx; default) or kernel (kernel matching, the paper)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| choice_of(&r.merge_h)),
        set: |s, v| {
            if let Some(x) = parse_choice(v) {
                refinement(s).merge_h = x;
            }
        },
    },
    ParamDecl {
        key: "refinement.merge_density",
        unit: "1",
        kind: ParamKind::Choice(&["volume", "mean", "summation"]),
        help: "merged density: volume (keep the pair's volume; default), mean, summation (Shepard re-summation)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| choice_of(&r.merge_density)),
        set: |s, v| {
            if let Some(x) = parse_choice(v) {
                refinement(s).merge_density = x;
            }
        },
    },
    ParamDecl {
        key: "refinement.r_merge",
        unit: "1",
        kind: r(0.01, 0.99),
        help: "merge candidates: mass below this fraction of the target (default 0.6)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| ParamValue::Real(r.r_merge)),
        set: |s, v| refinement(s).r_merge = real(v),
    },
    ParamDecl {
        key: "refinement.r_split",
        unit: "1",
        kind: r(1.0, 100.0),
        help: "split when the mass exceeds this multiple of the target (default 1.02 r_merge / lightest daughter)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().and_then(|r| r.r_split).map(ParamValue::Real),
        set: |s, v| refinement(s).r_split = Some(real(v)),
    },
    ParamDecl {
        key: "refinement.r_merge_max",
        unit: "1",
        kind: r(0.02, 100.0),
        help: "a merged particle's mass stays below this multiple of the target, at least 2 r_merge (default 1.2)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| ParamValue::Real(r.r_merge_max)),
        set: |s, v| refinement(s).r_merge_max = real(v),
    },
    ParamDecl {
        key: "refinement.band",
        unit: "m",
        kind: r(0.0, 1e6),
        help: "distance over which the target spacing doubles outside a zone (default 4 h; 0: no transition)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().and_then(|r| r.band).map(ParamValue::Real),
        set: |s, v| refinement(s).band = Some(real(v)),
    },
    ParamDecl {
        key: "refinement.every",
        unit: "steps",
        kind: r(0.0, 1e6),
        help: "fewest steps between refinement passes, a whole number (default 1; 0: no passes); a pass runs at a step whose neighbour rebuild is due",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| ParamValue::Real(r.every as f64)),
        set: |s, v| refinement(s).every = real(v).round() as u64,
    },
    ParamDecl {
        key: "refinement.jump",
        unit: "1",
        kind: ParamKind::Choice(JumpTreatment::NAMES),
        help: "pair terms at a resolution jump: symmetric (the paper's, momentum exact) or corrected (next to a neighbour of another h: the kernel-gradient-corrected difference forms of the pressure gradient and the velocity divergence, exact for linear fields; momentum drifts)",
        live: true,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| ParamValue::Choice(r.jump.name().into())),
        set: |s, v| {
            if let Some(j) = choice(v, JumpTreatment::from_name) {
                refinement(s).jump = j;
            }
        },
    },
    ParamDecl {
        key: "refinement.split_field",
        unit: "1",
        kind: ParamKind::Choice(SplitField::NAMES),
        help: "what a split's daughters start from: copy (the mother's velocity and density, the paper) or gradient (the mother's values extrapolated to each daughter along their kernel-gradient-corrected gradients; momentum kept; a mother next to a wall copies)",
        live: false,
        on: None,
        get: |s| s.refinement.as_ref().map(|r| ParamValue::Choice(r.split_field.name().into())),
        set: |s, v| {
            if let Some(f) = choice(v, SplitField::from_name) {
                refinement(s).split_field = f;
            }
        },
    },
    ParamDecl {
        key: "inlet.scale",
        unit: "1",
        kind: r(0.0, 2.0),
        help: "factor on every inlet's inflow profile (1: as the file gives it)",
        live: true,
        on: None,
        get: |s| s.inlets.first().map(|i| ParamValue::Real(i.scale)),
        set: |s, v| s.inlets.iter_mut().for_each(|i| i.scale = real(v)),
    },
    ParamDecl {
        key: "output.metrics_every",
        unit: "s",
        kind: r(0.0, 1e6),
        help: "simulated time between metrics rows (0: every step)",
        live: true,
        on: None,
        get: |s| Some(ParamValue::Real(s.output.metrics_every)),
        set: |s, v| s.output.metrics_every = real(v),
    },
];

/// Looks a declaration up by key.
pub fn param(key: &str) -> Option<&'static ParamDecl> {
    PARAMS.iter().find(|p| p.key == key)
}
