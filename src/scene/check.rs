//! A scene's checks beyond the single keys' ranges: the domain, the blocks, the refinement
//! table, the analytic solution, wall layers, and the particle budget.

use super::*;
use crate::sim::jump::JumpTreatment;

/// Memory per particle (bytes) the particle budget assumes: a Taylor-Green run peaks at about
/// 560 B per particle (the difference of the peak resident memory of 40 000 and 160 000
/// particles, 3 steps, 2026-12-23: state, neighbour lists with their skin, the lists' cell grids
/// with their packed candidates, the pair-once pass's colouring and scratch, sort buffers);
/// refinement buffers, the explorer's snapshots and the allocator's slack get 1.8 times that,
/// and the budget itself is half the available memory.
pub const BYTES_PER_PARTICLE: f64 = 1024.0;

/// The default particle budget: half the memory available now (`MemAvailable` of
/// /proc/meminfo; 8 GiB where that cannot be read) over [`BYTES_PER_PARTICLE`].
pub fn default_max_particles() -> u64 {
    let available = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| {
            let line = m.lines().find(|l| l.starts_with("MemAvailable:"))?;
            line.split_whitespace().nth(1)?.parse::<f64>().ok().map(|kib| kib * 1024.0)
        })
        .unwrap_or(8.0 * 1024.0 * 1024.0 * 1024.0);
    (0.5 * available / BYTES_PER_PARTICLE) as u64
}

impl SceneSource {
    /// Refuses a scene whose [`Scene::particle_estimate`] exceeds `max` particles, before any
    /// particle is made, with the estimate, its memory and how to proceed.
    pub fn check_budget(&self, max: u64) -> Result<(), SceneError> {
        let (fluid, walls) = (self.scene.fluid_estimate(), self.scene.wall_estimate());
        let n = fluid + walls;
        if n <= max as f64 {
            return Ok(());
        }
        // One wall or body that holds most of the count is the one to name (a polyline given in
        // the wrong unit), not the spacing.
        let s = &self.scene;
        let elements = s.walls.iter().enumerate().map(|(k, w)| (format!("wall[{k}]"), w.geom.name(), s.wall_sites(w)));
        let bodies = s.bodies.iter().enumerate().map(|(k, b)| (format!("body[{k}]"), "body", s.body_sites(b)));
        if let Some((key, shape, m)) = elements.chain(bodies).max_by(|a, b| a.2.total_cmp(&b.2))
            && m > 0.5 * n
        {
            return Err(self.error_at(
                &key,
                format!(
                    "`{key}` ({shape}) alone gives about {m:.3e} wall particles at `resolution.dx` = {} (the scene about \
                     {n:.3e}, {:.3e} bytes at {BYTES_PER_PARTICLE} B each); the limit is {max} particles \
                     (--max-particles; by default half the available memory): check its size and unit (m), or raise \
                     the limit with --max-particles",
                    s.resolution.dx,
                    n * BYTES_PER_PARTICLE
                ),
            ));
        }
        Err(self.error_at(
            "resolution.dx",
            format!(
                "`resolution.dx` = {} gives about {n:.3e} particles ({fluid:.3e} fluid, {:.3e} in walls), about {:.3e} \
                 bytes at {BYTES_PER_PARTICLE} B each; the limit is {max} particles (--max-particles; by default \
                 half the available memory): coarsen dx, shrink the blocks or walls, or raise the limit with --max-particles",
                self.scene.resolution.dx,
                walls,
                n * BYTES_PER_PARTICLE
            ),
        ))
    }

    /// Refuses a scene with no fluid particle left once the walls' solids are cut out of its
    /// blocks (every block inside a box or circle wall): such a run has nothing to compute.
    pub fn check_fluid_left(&self) -> Result<(), SceneError> {
        if self.scene.has_fluid() {
            return Ok(());
        }
        Err(self.error_at(
            "block[0]",
            "no fluid particle is left once the solid walls are cut out of the `[[block]]`s: every block lies \
             inside a `box` or `circle` wall"
                .into(),
        ))
    }

    /// Checks every declared parameter's range and the scene's consistency.
    pub fn validate(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        if s.version != 1 {
            return Err(
                self.error_at("version", format!("`version` = {}: this vrsph reads scene version 1", s.version))
            );
        }
        for decl in PARAMS {
            if let Some(v) = (decl.get)(s) {
                decl.check(&v).map_err(|m| self.error_at(decl.key, m))?;
            }
        }
        lesson::validate(self)?;
        self.validate_domain()?;
        self.validate_blocks()?;
        let h = s.resolution.h_over_dx * s.resolution.dx;
        for (k, w) in s.walls.iter().enumerate() {
            self.validate_wall(k, w, h)?;
        }
        self.validate_bodies()?;
        self.validate_open()?;
        self.validate_zones()?;
        self.validate_refinement()?;
        self.validate_analytic()
    }

    /// The domain's extent, the speed of sound against u_max, the periodic extent against the
    /// kernel support.
    fn validate_domain(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        let (lo, hi) = (DVec2::from(s.domain.min), DVec2::from(s.domain.max));
        for ax in 0..2 {
            if hi[ax].partial_cmp(&lo[ax]) != Some(std::cmp::Ordering::Greater)
                || !lo[ax].is_finite()
                || !hi[ax].is_finite()
            {
                return Err(self.error_at(
                    "domain.max",
                    format!(
                        "`domain.max` must exceed `domain.min` on both axes (got {:?} and {:?})",
                        s.domain.min, s.domain.max
                    ),
                ));
            }
        }
        let c0 = s.fluid.c0();
        if c0 < 5.0 * s.fluid.u_max {
            return Err(self.error_at(
                "fluid.c0",
                format!(
                    "`fluid.c0` = {c0} is too small for `fluid.u_max` = {}: c0 must be at least 5 u_max (Mach <= 0.2, density variation about 4%); 10 u_max is the usual choice",
                    s.fluid.u_max
                ),
            ));
        }
        let dx = s.resolution.dx;
        let h = s.resolution.h_over_dx * dx;
        for ax in 0..2 {
            if s.domain.periodic[ax] && hi[ax] - lo[ax] < 3.0 * SUPPORT * h {
                return Err(self.error_at(
                    "domain.periodic",
                    format!(
                        "the periodic {} extent {} m is smaller than 3 kernel supports (3 x 2h = {} m, from `resolution.dx` and `resolution.h_over_dx`): enlarge the domain or refine dx",
                        ["x", "y"][ax],
                        hi[ax] - lo[ax],
                        3.0 * SUPPORT * h
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Fluid blocks: at least one, inside the domain, whole numbers of dx, jitter, the initial
    /// state's requirements.
    fn validate_blocks(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        let (lo, hi) = (DVec2::from(s.domain.min), DVec2::from(s.domain.max));
        let dx = s.resolution.dx;
        let tol = 1e-9 * (DVec2::from(s.domain.max) - DVec2::from(s.domain.min)).max_element();
        if s.blocks.is_empty() {
            return Err(self.error_at("block", "the scene has no fluid: add at least one [[block]]".into()));
        }
        for (k, b) in s.blocks.iter().enumerate() {
            let key = format!("block[{k}]");
            for ax in 0..2 {
                if b.max[ax].partial_cmp(&b.min[ax]) != Some(std::cmp::Ordering::Greater) {
                    return Err(self
                        .error_at(&format!("{key}.max"), format!("`{key}.max` must exceed `{key}.min` on both axes")));
                }
                if b.min[ax] < lo[ax] - tol || b.max[ax] > hi[ax] + tol {
                    return Err(self.error_at(
                        &format!("{key}.min"),
                        format!(
                            "fluid block {k} (`block[{k}]`) [{:?}, {:?}] lies outside the domain [{:?}, {:?}]",
                            b.min, b.max, s.domain.min, s.domain.max
                        ),
                    ));
                }
                let n = (b.max[ax] - b.min[ax]) / dx;
                if (n - n.round()).abs() > 1e-6 {
                    return Err(self.error_at(
                        &format!("{key}.max"),
                        format!(
                            "fluid block {k} (`block[{k}]`) is {} m wide on {}, not a whole number of dx = {dx} m",
                            b.max[ax] - b.min[ax],
                            ["x", "y"][ax]
                        ),
                    ));
                }
            }
            if !(b.jitter >= 0.0 && b.jitter <= params::JITTER_MAX) {
                return Err(self.error_at(
                    &format!("{key}.jitter"),
                    format!("`{key}.jitter` = {}: expected a fraction of dx in [0, {}]", b.jitter, params::JITTER_MAX),
                ));
            }
            if matches!(b.initial, Initial::Hydrostatic) && s.physics.body_force.is_none() {
                return Err(self.error_at(
                    &format!("{key}.initial"),
                    "`initial = \"hydrostatic\"` needs [physics.body_force]".into(),
                ));
            }
            if matches!(b.initial, Initial::TaylorGreen) && !matches!(s.analytic, Some(AnalyticCfg::TaylorGreen { .. }))
            {
                return Err(self.error_at(
                    &format!("{key}.initial"),
                    "`initial = \"taylor_green\"` needs [analytic] kind = \"taylor_green\"".into(),
                ));
            }
        }
        Ok(())
    }

    /// The `[refinement]` table's combined constraints (single keys are checked by the table).
    pub(super) fn validate_refinement(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        if let Some(r) = &s.refinement {
            let eps = r.eps_for(s.resolution.h_over_dx);
            if !(eps > 0.0 && eps <= 1.0) {
                return Err(
                    self.error_at("refinement.eps", format!("`refinement.eps` = {eps}: expected a value in (0, 1]"))
                );
            }
            // The ranges of single keys (band, alpha, r_merge, ...) are checked by the parameter table.
            if !(r.r_merge > 0.0
                && r.r_merge < 1.0
                && r.r_merge_max.is_finite()
                && r.r_merge_max - 2.0 * r.r_merge >= 0.0)
            {
                return Err(self.error_at(
                    "refinement.r_merge",
                    format!("`refinement.r_merge` = {} must lie in (0, 1) with r_merge_max >= 2 r_merge", r.r_merge),
                ));
            }
            if let Some(rs) = r.r_split {
                let rule = SplitRule::solve_for(&Kernel::new(s.resolution.kernel), r.pattern, eps, r.alpha, r.split_h);
                if rs * rule.lambda_min() < r.r_merge {
                    return Err(self.error_at("refinement.r_split", format!("`refinement.r_split` = {rs} lets the lightest daughter (mass fraction {:.4}) fall below `r_merge` = {}: daughters would merge straight back; use r_split >= {:.3}", rule.lambda_min(), r.r_merge, r.r_merge / rule.lambda_min())));
                }
            }
            // Xu shifting pushes the band's particles across the jump, and the corrected
            // difference forms do not push back as the symmetric ones do: the moving square
            // and the refined tank blow up (docs/results/2026-12-22-corrected-jump.md).
            let xu_only =
                s.physics.shifting.as_ref().is_some_and(|c| c.model == ShiftModel::Xu && c.coefficient() > 0.0);
            // Without shifting the corrected terms let the band's particles cluster (the refined
            // tank with the default split: a density error of -51% at t = 0.79 s, same report).
            let shifted = s.physics.shifting.as_ref().is_some_and(|c| c.coefficient() > 0.0);
            if r.jump == JumpTreatment::Corrected && !shifted {
                return Err(self.error_at(
                    "refinement.jump",
                    "`refinement.jump` = \"corrected\" needs particle shifting (the corrected terms do not keep the particles at the jump ordered as the symmetric ones do): add [physics.shifting] with model = \"fickian\" or \"xu_fickian\" and a positive coefficient, or use jump = \"symmetric\"".into(),
                ));
            }
            if r.jump == JumpTreatment::Corrected && xu_only {
                return Err(self.error_at(
                    "refinement.jump",
                    "`refinement.jump` = \"corrected\" with `physics.shifting.model` = \"xu\" is unstable at the jump (Xu shifting pushes the particles there across it and the corrected terms do not resist); use model = \"xu_fickian\" (Fickian next to the jump) or \"fickian\", or jump = \"symmetric\"".into(),
                ));
            }
        }
        Ok(())
    }

    /// The analytic solution's requirements on the scene.
    pub(super) fn validate_analytic(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        let (lo, hi) = (DVec2::from(s.domain.min), DVec2::from(s.domain.max));
        let tol = 1e-9 * (DVec2::from(s.domain.max) - DVec2::from(s.domain.min)).max_element();
        match &s.analytic {
            Some(AnalyticCfg::TaylorGreen { u }) => {
                if !(s.domain.periodic[0] && s.domain.periodic[1]) {
                    return Err(self.error_at(
                        "analytic",
                        "the Taylor-Green solution needs a doubly periodic domain (`domain.periodic = [true, true]`)"
                            .into(),
                    ));
                }
                if ((hi.x - lo.x) - (hi.y - lo.y)).abs() > tol {
                    return Err(self.error_at("analytic", "the Taylor-Green solution needs a square domain".into()));
                }
                if !(*u > 0.0 && u.is_finite()) {
                    return Err(self
                        .error_at("analytic.u", format!("`analytic.u` = {u}: expected a positive amplitude in m/s")));
                }
            }
            Some(AnalyticCfg::Poiseuille) => {
                if s.physics.viscosity.is_none() || s.physics.body_force.as_ref().is_none_or(|b| b.x == 0.0) {
                    return Err(self.error_at(
                        "analytic",
                        "the Poiseuille solution needs [physics.viscosity] and a non-zero `physics.body_force.x`"
                            .into(),
                    ));
                }
                if !s.domain.periodic[0] || s.domain.periodic[1] || s.walls.is_empty() {
                    return Err(self.error_at(
                        "analytic",
                        "the Poiseuille solution needs a domain periodic in x only, with walls at its y bounds".into(),
                    ));
                }
            }
            Some(AnalyticCfg::Hydrostatic) if s.physics.body_force.is_none() => {
                return Err(self.error_at("analytic", "the hydrostatic solution needs [physics.body_force]".into()));
            }
            _ => {}
        }
        Ok(())
    }

    /// A wall's or body's `layers`, when set: enough to cover the kernel support, at most 16.
    pub(crate) fn check_layers(&self, key: &str, layers: Option<u32>) -> Result<(), SceneError> {
        let res = &self.scene.resolution;
        let (dx, h) = (res.dx, res.h_over_dx * res.dx);
        if let Some(layers) = layers
            && (layers as f64 * dx < SUPPORT * h - 1e-9 * dx || layers > 16)
        {
            return Err(self.error_at(
                &format!("{key}.layers"),
                format!(
                    "`{key}.layers` = {} makes the wall {:.3} dx thick; it must cover the kernel support 2h = {:.3} dx (at least {} layers, at most 16; leave it out to follow h/dx)",
                    layers,
                    layers as f64,
                    SUPPORT * h / dx,
                    (SUPPORT * h / dx - 1e-9).ceil()
                ),
            ));
        }
        Ok(())
    }
}
