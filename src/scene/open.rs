//! `[[inlet]]` and `[[outlet]]`: their checks, the solver's [`OpenBoundary`] values and the
//! buffer particles at `t = 0`.

use super::types::{Scene, default_one, is_one, is_zero};
use super::{SceneError, SceneSource};
use crate::sim::kernel::SUPPORT;
use crate::sim::open::{OpenBoundary, OpenKind, Profile};
use crate::sim::particles::{Kind, NewParticle, Particles};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// `[[inlet]]`: a velocity inlet on the segment `a`-`b`, with a buffer of `layers` columns
/// behind it (on the side away from the domain's centre). The profile is given by exactly one
/// of `u` (uniform), `u_max` or `u_mean` (parabolic across the segment) and `table`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InletCfg {
    /// Segment start (m).
    pub a: [f64; 2],
    /// Segment end (m).
    pub b: [f64; 2],
    /// Uniform inflow speed along the inward normal (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u: Option<f64>,
    /// Parabolic profile with this largest speed, mid-segment (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_max: Option<f64>,
    /// Parabolic profile with this mean speed (m/s): `u_max = 3/2 u_mean`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_mean: Option<f64>,
    /// Piecewise-linear profile `[[s, u], ...]`: `s` the distance from `a` (m), increasing;
    /// `u` the speed (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Vec<[f64; 2]>>,
    /// Smooth start (s): the speed grows as `sin^2(pi t / (2 ramp))` until `ramp` (default 0:
    /// full speed at once).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub ramp: f64,
    /// Buffer columns (default: the kernel support plus the lists' skin, `ceil((2 + skin) h/dx) + 1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layers: Option<u32>,
    /// A factor on the speed, the live `inlet.scale` (default 1).
    #[serde(default = "default_one", skip_serializing_if = "is_one")]
    pub scale: f64,
}

/// `[[outlet]]`: an outlet on the segment `a`-`b`, with a buffer of `layers` columns behind it.
/// The buffer's velocity is extrapolated with zero normal gradient; its pressure too, unless
/// `pressure` prescribes it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutletCfg {
    /// Segment start (m).
    pub a: [f64; 2],
    /// Segment end (m).
    pub b: [f64; 2],
    /// Prescribed pressure (Pa, gauge: the equation of state's background pressure is added);
    /// absent: zero-gradient extrapolation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure: Option<f64>,
    /// With `pressure`: let outgoing pressure waves leave, `p_b = p_out + rho0 c0 (u_n - u_ref)`
    /// (`u_n` the buffer's mean outflow speed, `u_ref` the speed that carries away what the
    /// inlets bring in), instead of reflecting them (default false; needs `pressure` and an inlet).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub absorbing: bool,
    /// Buffer columns (default as for an inlet).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layers: Option<u32>,
}

/// The fewest buffer columns that cover the kernel support and the lists' skin (`skin` in
/// units of h; a buffer deeper than both never shows a fluid particle the particles that wait
/// for a rebuild).
pub fn min_layers(h_over_dx: f64, skin: f64) -> u32 {
    ((SUPPORT + skin) * h_over_dx - 1e-9).ceil() as u32
}

impl InletCfg {
    /// The profile the keys give (`None` unless exactly one of `u`, `u_max`, `u_mean`, `table`).
    pub fn profile(&self) -> Option<Profile> {
        match (self.u, self.u_max, self.u_mean, &self.table) {
            (Some(u), None, None, None) => Some(Profile::Uniform(u)),
            (None, Some(u), None, None) => Some(Profile::Parabolic(u)),
            (None, None, Some(u), None) => Some(Profile::Parabolic(1.5 * u)),
            (None, None, None, Some(t)) => Some(Profile::Table(t.iter().map(|p| (p[0], p[1])).collect())),
            _ => None,
        }
    }
}

impl Scene {
    /// A unit normal of the segment `a`-`b` and the signed distance of the domain's centre from
    /// the segment's line along it (m).
    fn centre_side(&self, a: [f64; 2], b: [f64; 2]) -> (DVec2, f64) {
        let (a, b) = (DVec2::from(a), DVec2::from(b));
        let c = 0.5 * (DVec2::from(self.domain.min) + DVec2::from(self.domain.max));
        let n = (b - a).perp().normalize_or_zero();
        (n, (c - a).dot(n))
    }

    /// The inward unit normal of the segment `a`-`b`: the side holding the domain's centre.
    fn inward(&self, a: [f64; 2], b: [f64; 2]) -> DVec2 {
        let (n, side) = self.centre_side(a, b);
        if side >= 0.0 { n } else { -n }
    }

    /// The spacing at a point (m): the finest enabled zone holding it at t = 0, else `dx`.
    pub fn dx_at(&self, x: DVec2) -> f64 {
        let domain = self.sim_domain();
        self.sim_zones()
            .iter()
            .filter(|z| z.enabled && z.shape.distance_in(x, &domain) == 0.0)
            .map(|z| z.dx)
            .fold(self.resolution.dx, f64::min)
    }

    fn open_boundary(&self, a: [f64; 2], b: [f64; 2], layers: Option<u32>, kind: OpenKind) -> OpenBoundary {
        let mid = 0.5 * (DVec2::from(a) + DVec2::from(b));
        let dx = self.dx_at(mid);
        let level = (self.resolution.dx / dx).log2().round().max(0.0) as u8;
        let layers = layers.unwrap_or_else(|| min_layers(self.resolution.h_over_dx, self.resolution.skin) + 1);
        OpenBoundary {
            a: DVec2::from(a),
            b: DVec2::from(b),
            normal: self.inward(a, b),
            depth: layers as f64 * dx,
            dx,
            h: self.resolution.h_over_dx * dx,
            level,
            kind,
        }
    }

    /// The open boundaries as the solver sees them: inlets, then outlets.
    pub fn open_boundaries(&self) -> Vec<OpenBoundary> {
        let p_b = self.fluid.background_pressure;
        let inlets = self.inlets.iter().map(|i| {
            let profile = i.profile().unwrap_or(Profile::Uniform(0.0));
            self.open_boundary(i.a, i.b, i.layers, OpenKind::Inlet { profile, ramp: i.ramp, scale: i.scale })
        });
        let outlets = self.outlets.iter().map(|o| {
            let kind = OpenKind::Outlet { pressure: o.pressure.map(|p| p + p_b), absorbing: o.absorbing };
            self.open_boundary(o.a, o.b, o.layers, kind)
        });
        inlets.chain(outlets).collect()
    }

    /// Appends every open boundary's buffer particles at `t = 0` (rest density; the first rate
    /// pass sets their state).
    pub(super) fn push_buffers(&self, parts: &mut Particles) {
        let domain = self.sim_domain();
        let rho0 = self.fluid.rho0;
        for (k, ob) in self.open_boundaries().iter().enumerate() {
            for x in ob.buffer_sites() {
                let (s, _) = ob.coords(x, &domain);
                parts.push(NewParticle {
                    x: domain.wrap(x),
                    v: ob.inflow(s, 0.0),
                    rho: rho0,
                    m: rho0 * ob.dx * ob.dx,
                    h: ob.h,
                    kind: Kind::Buffer,
                    level: ob.level,
                    group: 0,
                    open: k as u16,
                });
            }
        }
    }
}

impl SceneSource {
    /// Checks the `[[inlet]]` and `[[outlet]]` tables.
    pub(super) fn validate_open(&self) -> Result<(), SceneError> {
        for (k, i) in self.scene.inlets.iter().enumerate() {
            let key = format!("inlet[{k}]");
            self.check_open_segment(&key, i.a, i.b, i.layers)?;
            self.check_inlet(&key, i)?;
        }
        for (k, o) in self.scene.outlets.iter().enumerate() {
            let key = format!("outlet[{k}]");
            self.check_open_segment(&key, o.a, o.b, o.layers)?;
            self.check_outlet(&key, o)?;
        }
        self.check_open_overlaps(self.open_edges())?;
        self.check_buffers_clear_of_walls()
    }

    /// An inlet's or outlet's segment: at least 2 dx long, on an edge of the domain along a
    /// closed axis, with a buffer deep enough.
    fn check_open_segment(&self, key: &str, a: [f64; 2], b: [f64; 2], layers: Option<u32>) -> Result<(), SceneError> {
        let s = &self.scene;
        let min = min_layers(s.resolution.h_over_dx, s.resolution.skin);
        let len = DVec2::from(a).distance(DVec2::from(b));
        let dx = s.dx_at(0.5 * (DVec2::from(a) + DVec2::from(b)));
        if len < 2.0 * dx {
            return Err(self.error_at(
                &format!("{key}.b"),
                format!(
                    "`{key}`: the segment from `a` to `b` is {len} m long; it must span at least 2 dx = {} m",
                    2.0 * dx
                ),
            ));
        }
        let Some(edge) = s.edge_of(a, b, 1e-3 * dx) else {
            return Err(self.error_at(
                &format!("{key}.a"),
                format!(
                    "`{key}`: the segment from {a:?} to {b:?} does not lie on an edge of the domain [{:?}, {:?}] \
                     (x = {} or {}, y = {} or {}, within the domain's extent): an open boundary's buffer lies behind \
                     it, outside the fluid; inside the domain the buffer would be laid over fluid particles",
                    s.domain.min, s.domain.max, s.domain.min[0], s.domain.max[0], s.domain.min[1], s.domain.max[1]
                ),
            ));
        };
        let axis = edge.axis;
        if s.domain.periodic[axis] {
            return Err(self.error_at(
                &format!("{key}.a"),
                format!("`{key}`: the segment faces along {}, which `domain.periodic` makes periodic; an open boundary needs a closed axis", ["x", "y"][axis]),
            ));
        }
        if let Some(l) = layers
            && !(min..=32).contains(&l)
        {
            return Err(self.error_at(
                &format!("{key}.layers"),
                format!(
                    "`{key}.layers` = {l}: expected {min} to 32 columns (the buffer must cover the kernel support 2h and the lists' skin {} h)",
                    s.resolution.skin
                ),
            ));
        }
        Ok(())
    }

    /// An inlet's own keys: one profile, speeds in [0, u_max], ramp and scale.
    fn check_inlet(&self, key: &str, i: &InletCfg) -> Result<(), SceneError> {
        let s = &self.scene;
        let Some(profile) = i.profile() else {
            return Err(self.error_at(
                key,
                format!("`{key}`: give exactly one of `u` (uniform, m/s), `u_max` or `u_mean` (parabolic, m/s) and `table` ([[s, u], ...])"),
            ));
        };
        let speeds: Vec<f64> = match &profile {
            Profile::Uniform(u) | Profile::Parabolic(u) => vec![*u],
            Profile::Table(t) => {
                if t.len() < 2 || t.windows(2).any(|w| w[1].0 <= w[0].0) {
                    return Err(self.error_at(
                        &format!("{key}.table"),
                        format!("`{key}.table` needs at least 2 rows [s, u] with s (m from `a`) increasing"),
                    ));
                }
                t.iter().map(|p| p.1).collect()
            }
        };
        if let Some(u) = speeds.iter().find(|u| **u < 0.0) {
            return Err(self.error_at(
                key,
                format!(
                    "`{key}`: inflow speed {u} m/s: expected >= 0 (an inlet lets fluid in; use an outlet for outflow)"
                ),
            ));
        }
        let top = speeds.iter().copied().fold(0.0, f64::max) * i.scale;
        if top > s.fluid.u_max {
            return Err(self.error_at(
                key,
                format!("`{key}`: inflow speed up to {top} m/s exceeds `fluid.u_max` = {} m/s (the speed of sound is set from it)", s.fluid.u_max),
            ));
        }
        if i.ramp < 0.0 {
            return Err(
                self.error_at(&format!("{key}.ramp"), format!("`{key}.ramp` = {}: expected a time >= 0 s", i.ramp))
            );
        }
        if !(0.0..=2.0).contains(&i.scale) {
            return Err(self.error_at(
                &format!("{key}.scale"),
                format!("`{key}.scale` = {}: expected a factor in [0, 2]", i.scale),
            ));
        }
        Ok(())
    }

    /// An outlet's own keys: `absorbing` needs a pressure and an inlet.
    fn check_outlet(&self, key: &str, o: &super::types::OutletCfg) -> Result<(), SceneError> {
        if o.absorbing && o.pressure.is_none() {
            return Err(self.error_at(
                &format!("{key}.absorbing"),
                format!("`{key}.absorbing` needs `pressure`: it absorbs waves about a prescribed outlet pressure"),
            ));
        }
        if o.absorbing && self.scene.inlets.is_empty() {
            return Err(self.error_at(
                &format!("{key}.absorbing"),
                format!("`{key}`: an absorbing outlet measures waves against the flow the inlets bring in, and this scene has no inlet: leave `absorbing` out (the pressure is then held)"),
            ));
        }
        Ok(())
    }

    /// The open boundaries with their keys and edges (each already checked to lie on one).
    fn open_edges(&self) -> Vec<(String, Edge)> {
        let s = &self.scene;
        let segs = s.inlets.iter().map(|i| (i.a, i.b)).enumerate().map(|(k, ab)| (format!("inlet[{k}]"), ab));
        let outs = s.outlets.iter().map(|o| (o.a, o.b)).enumerate().map(|(k, ab)| (format!("outlet[{k}]"), ab));
        segs.chain(outs)
            .filter_map(|(key, (a, b))| {
                let dx = s.dx_at(0.5 * (DVec2::from(a) + DVec2::from(b)));
                s.edge_of(a, b, 1e-3 * dx).map(|e| (key, e))
            })
            .collect()
    }

    /// No two open boundaries share a stretch of an edge (an inlet and an outlet on one segment,
    /// or two inlets that would double the inflow); touching at an end is allowed. Sorted along
    /// each edge, so linear after the sort.
    fn check_open_overlaps(&self, mut edges: Vec<(String, Edge)>) -> Result<(), SceneError> {
        edges.sort_by(|(_, p), (_, q)| (p.axis, p.upper).cmp(&(q.axis, q.upper)).then(p.lo.total_cmp(&q.lo)));
        let tol = 1e-3 * self.scene.resolution.dx;
        for w in edges.windows(2) {
            let ((ka, a), (kb, b)) = (&w[0], &w[1]);
            if a.axis == b.axis && a.upper == b.upper && b.lo < a.hi - tol {
                return Err(self.error_at(
                    &format!("{kb}.a"),
                    format!(
                        "`{kb}` and `{ka}` share the stretch [{:.6}, {:.6}] m of the edge {} = {}: open boundaries on \
                         one edge must not overlap (two inlets would double the inflow, an inlet and an outlet \
                         fight over the same buffer); they may meet end to end",
                        b.lo,
                        a.hi.min(b.hi),
                        ["x", "y"][a.axis],
                        a.at
                    ),
                ));
            }
        }
        Ok(())
    }

    /// No open boundary's buffer lies where a wall has its particles (an inlet on a side that a
    /// container closes). The buffer's lattice is sampled: every site, or about 4 000 of them
    /// along a very long edge.
    fn check_buffers_clear_of_walls(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        // The keys in the order of `open_boundaries`: inlets, then outlets.
        let keys = (0..s.inlets.len())
            .map(|k| format!("inlet[{k}]"))
            .chain((0..s.outlets.len()).map(|k| format!("outlet[{k}]")));
        for (key, ob) in keys.zip(s.open_boundaries()) {
            let (cols, layers) = (ob.columns(), ob.layers().max(1));
            let stride = (cols * layers / 4000).max(1);
            for c in (0..cols).step_by(stride) {
                for l in 0..layers {
                    let x = ob.buffer_site(c, l);
                    let hit = s.walls.iter().enumerate().find(|(_, w)| {
                        super::geometry::in_wall_band(w, x, s.resolution.dx, w.layers_for(s.resolution.h_over_dx))
                    });
                    if let Some((k, w)) = hit {
                        return Err(self.error_at(
                            &format!("{key}.a"),
                            format!(
                                "`{key}`: its buffer (behind the segment, {:.4} m deep) lies on `wall[{k}]` ({}) at \
                                 ({:.4}, {:.4}): an open boundary replaces the wall on its stretch of the edge; remove \
                                 that side of the wall there (a container's `sides`, or box walls beside the opening)",
                                ob.depth,
                                w.geom.name(),
                                x.x,
                                x.y
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Where an open boundary lies on the domain's edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// The axis the edge faces (0: the edge is x = const, 1: y = const).
    pub axis: usize,
    /// Whether it is the domain's upper edge on that axis.
    pub upper: bool,
    /// The edge's coordinate (m).
    pub at: f64,
    /// The segment's extent along the edge (m).
    pub lo: f64,
    /// The segment's other end along the edge (m).
    pub hi: f64,
}

impl Scene {
    /// The domain edge that the segment `a`-`b` lies on (both ends within `tol` of it, and
    /// within the domain's extent along it), or `None`.
    pub fn edge_of(&self, a: [f64; 2], b: [f64; 2], tol: f64) -> Option<Edge> {
        let (lo, hi) = (self.domain.min, self.domain.max);
        for axis in 0..2 {
            let other = 1 - axis;
            for (upper, at) in [(false, lo[axis]), (true, hi[axis])] {
                if (a[axis] - at).abs() > tol || (b[axis] - at).abs() > tol {
                    continue;
                }
                let (s0, s1) = (a[other].min(b[other]), a[other].max(b[other]));
                if s0 >= lo[other] - tol && s1 <= hi[other] + tol {
                    return Some(Edge { axis, upper, at, lo: s0, hi: s1 });
                }
            }
        }
        None
    }
}
