//! The particles a scene starts with (fluid blocks, walls, bodies, open boundaries' buffers)
//! and the cheap upper estimate of their count that the particle budget checks.

use super::*;

/// Lattice sites of spacing `dx` in the rectangle `[lo, hi]`, one more per axis (an upper count).
pub(super) fn lattice_sites(lo: DVec2, hi: DVec2, dx: f64) -> f64 {
    ((hi.x - lo.x) / dx + 1.0) * ((hi.y - lo.y) / dx + 1.0)
}

impl Scene {
    /// An upper estimate of the particles [`Scene::particles`] makes (fluid blocks, then every
    /// wall's layers), from the geometry alone: cheap for any scene, so a scene that would not
    /// fit in memory is refused before anything is allocated. Refinement zones are not counted
    /// (they add particles while the run goes on).
    pub fn particle_estimate(&self) -> f64 {
        self.fluid_estimate() + self.wall_estimate()
    }

    /// Lattice sites in the fluid blocks (an upper estimate of the fluid particles).
    pub(super) fn fluid_estimate(&self) -> f64 {
        self.blocks.iter().map(|b| lattice_sites(DVec2::from(b.min), DVec2::from(b.max), self.resolution.dx)).sum()
    }

    /// An upper estimate of the wall particles: the sites in each container's or box's grown
    /// rectangle, in each circle, along each polyline's layers.
    pub(super) fn wall_estimate(&self) -> f64 {
        let bodies: f64 = self.bodies.iter().map(|b| self.body_sites(b)).sum();
        self.walls.iter().map(|w| self.wall_sites(w)).sum::<f64>() + bodies
    }

    /// An upper estimate of one body's particles: the sites of its bounding box.
    pub(super) fn body_sites(&self, b: &BodyCfg) -> f64 {
        let (lo, hi) = geometry::body_bounds(b);
        lattice_sites(lo, hi, self.resolution.dx)
    }

    /// The lattice sites of block `bi` that hold fluid: jittered as the block asks, outside
    /// every solid wall (a site also inside an earlier block is the caller's to drop).
    pub(super) fn fluid_sites<'a>(&'a self, bi: usize, b: &'a BlockCfg) -> impl Iterator<Item = DVec2> + 'a {
        let dx = self.resolution.dx;
        geometry::block_points(b.min, b.max, dx)
            .into_iter()
            .enumerate()
            .map(move |(k, x)| if b.jitter > 0.0 { x + b.jitter * dx * geometry::jitter_offset(bi, k) } else { x })
            .filter(move |&x| !self.walls.iter().any(|w| geometry::inside_solid(w, x)))
            .filter(move |&x| !self.bodies.iter().any(|b| geometry::inside_body(b, x)))
    }

    /// Whether any fluid is left once the solid walls are cut out of the blocks (stops at the
    /// first fluid site; makes no particles).
    pub fn has_fluid(&self) -> bool {
        self.blocks.iter().enumerate().any(|(bi, b)| self.fluid_sites(bi, b).next().is_some())
    }

    /// Generates the particles: fluid blocks (minus anything inside solid walls), then walls.
    pub fn particles(&self) -> Particles {
        let mut parts = Particles::new();
        self.push_fluid(&mut parts);
        self.push_walls(&mut parts);
        self.push_buffers(&mut parts);
        parts
    }

    /// The fluid blocks' particles, at rest, hydrostatic or in the analytic state.
    fn push_fluid(&self, parts: &mut Particles) {
        let dx = self.resolution.dx;
        let h = self.resolution.h_over_dx * dx;
        let eos = self.eos();
        let analytic = self.analytic();
        let g = self.physics.body_force.as_ref().map_or(0.0, |b| DVec2::new(b.x, b.y).length());
        let mut seen = Vec::new();
        for (bi, b) in self.blocks.iter().enumerate() {
            for x in self.fluid_sites(bi, b) {
                // Overlapping blocks: keep the first particle at a lattice site.
                if seen.iter().any(|&(lo, hi): &(DVec2, DVec2)| x.x > lo.x && x.x < hi.x && x.y > lo.y && x.y < hi.y) {
                    continue;
                }
                let (v, p) = match b.initial {
                    Initial::Rest => (DVec2::ZERO, 0.0),
                    Initial::Hydrostatic => (DVec2::ZERO, self.fluid.rho0 * g * (b.max[1] - x.y)),
                    Initial::TaylorGreen => {
                        let a = analytic.as_ref();
                        (
                            a.and_then(|a| a.velocity(x, 0.0)).unwrap_or_default(),
                            a.and_then(|a| a.pressure(x, 0.0)).unwrap_or(0.0),
                        )
                    }
                };
                let rho = eos.density(p + eos.p_background);
                parts.push(NewParticle {
                    x,
                    v: v + DVec2::from(b.velocity),
                    rho,
                    m: rho * dx * dx,
                    h,
                    kind: Kind::Fluid,
                    level: 0,
                    group: 0,
                    open: 0,
                });
            }
            seen.push((DVec2::from(b.min), DVec2::from(b.max)));
        }
    }

    /// The walls' and bodies' particles (a body's group: [`Scene::body_group_index`]).
    fn push_walls(&self, parts: &mut Particles) {
        let dx = self.resolution.dx;
        let h = self.resolution.h_over_dx * dx;
        let domain = self.sim_domain();
        for (k, w) in self.walls.iter().enumerate() {
            for x in geometry::wall_points(w, dx, w.layers_for(self.resolution.h_over_dx)) {
                parts.push(NewParticle {
                    x: domain.wrap(x),
                    v: DVec2::from(w.velocity_at(x.to_array())),
                    rho: self.fluid.rho0,
                    m: self.fluid.rho0 * dx * dx,
                    h,
                    kind: Kind::Wall,
                    level: 0,
                    group: k as u16,
                    open: 0,
                });
            }
        }
        let origin = DVec2::from(self.domain.min);
        for (k, b) in self.bodies.iter().enumerate() {
            let motion = b.rigid_motion();
            let group = self.body_group_index(k) as u16;
            let dx = self.body_dx(b);
            let h = self.resolution.h_over_dx * dx;
            for x in geometry::body_points(
                b,
                dx,
                b.layers.unwrap_or_else(|| layers_covering_support(self.resolution.h_over_dx)),
                origin,
            ) {
                let v = motion.as_ref().map_or(DVec2::ZERO, |m| m.velocity_at(0.0, domain.delta(x, m.center)));
                parts.push(NewParticle {
                    x: domain.wrap(x),
                    v,
                    rho: self.fluid.rho0,
                    m: self.fluid.rho0 * dx * dx,
                    h,
                    kind: Kind::Wall,
                    level: 0,
                    group,
                    open: 0,
                });
            }
        }
    }

    /// The particle spacing of a body (m): the finest enabled zone that holds the body's centre
    /// at t = 0 (the fluid around it will be split to that spacing), else the base `dx`. A
    /// body at the base spacing under finer fluid would let the small particles through its
    /// gaps and see a coarse, noisy wall.
    pub fn body_dx(&self, b: &BodyCfg) -> f64 {
        self.dx_at(geometry::body_center(b))
    }
}
