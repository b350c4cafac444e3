//! `[[body]]`: checking a body's table and turning it into the solver's motion and load
//! parameters. A body's particles form a wall group of the particle store ([`Scene::group_of`]).

use super::geometry;
use super::types::{Scene, Shape, is_zero};
use super::{SceneError, SceneSource};
use crate::sim::forces::BodyParams;
use crate::sim::motion::{RigidMotion, VelocityLaw};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The fewest particle spacings a body must span at its narrowest: with fewer it has at most
/// two wall particles across, and neither its outline nor its loads are resolved (a radius of
/// 1e-6 m on a 0.02 m lattice became one particle and reported C_D = 3.4e5).
pub const MIN_BODY_SPACINGS: f64 = 3.0;

/// The most vertices a polygon body may have: far finer than any lattice resolves, and few
/// enough that checking the outline for self-intersection stays instant.
pub const MAX_POLYGON_POINTS: usize = 100_000;

/// How a body's translation velocity evolves.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MotionLaw {
    /// At rest (the default).
    #[default]
    Fixed,
    /// `velocity sin^2(pi t / (2 ramp))` up to `ramp`, then `velocity` (a smooth start).
    Ramp,
    /// Piecewise-linear through `table = [[t, vx, vy], ...]`.
    Table,
    /// SPHERIC Test 6's moving square: `a(t) = |velocity| 2.8209512 exp(-(t - 0.525652151)^2 /
    /// (2 0.14142151^2))` along `velocity`, integrated exactly.
    Spheric6,
}

/// `[body.motion]`.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MotionCfg {
    /// The translation law.
    #[serde(default)]
    pub law: MotionLaw,
    /// Final velocity (m/s) of `ramp` and `spheric6`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 2]>,
    /// Duration of the `ramp` start (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ramp: Option<f64>,
    /// `[t, vx, vy]` rows of the `table` law (s, m/s), `t` increasing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Vec<[f64; 3]>>,
    /// Constant angular velocity about the body's centre (rad/s, counter-clockwise).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub angular_velocity: f64,
}

/// `[[body]]`: a solid body of wall particles (the same wall treatment as `[[wall]]`) with a
/// prescribed motion, whose force and moment from the fluid are measured. (Unknown keys are
/// refused by the flattened geometry, as for walls.)
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct BodyCfg {
    /// Name: the metrics columns `body.NAME.fx`, `.fy`, `.cd`, `.cl` and zones' `body`.
    pub name: String,
    /// The shape and its keys.
    #[serde(flatten)]
    pub geom: Shape,
    /// Particle layers inside the surface (default: enough for the kernel support,
    /// `ceil(2 h/dx)`; a thinner body is filled).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layers: Option<u32>,
    /// The motion (default: fixed).
    #[serde(default)]
    pub motion: MotionCfg,
    /// Reference speed of the coefficients (m/s); default: the motion's final speed, else
    /// `fluid.u_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_ref: Option<f64>,
    /// Reference length of the coefficients (m); default: the extent across the stream
    /// (diameter, box side, polygon width).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d_ref: Option<f64>,
    /// Direction of the stream relative to the body (drag is measured along it, lift along its
    /// left normal); default: opposite the motion's final velocity for a moving body, +x for a
    /// fixed one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stream: Option<[f64; 2]>,
    /// Start of the window (s) over which the summary averages the coefficients (default: half
    /// the end time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub average_from: Option<f64>,
}

/// A name fit for a metrics column or a file: letters, digits, `_` or `-`, not empty.
pub(super) fn is_plain_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

impl BodyCfg {
    /// A body table's own keys, beside its shape's (as [`super::WallCfg::OWN_KEYS`]).
    pub const OWN_KEYS: &'static [&'static str] =
        &["name", "layers", "motion", "u_ref", "d_ref", "stream", "average_from"];

    /// The prescribed motion; `None` for a fixed body that does not rotate.
    pub fn rigid_motion(&self) -> Option<RigidMotion> {
        let m = &self.motion;
        let v = DVec2::from(m.velocity.unwrap_or([1.0, 0.0]));
        let law = match m.law {
            MotionLaw::Fixed if m.angular_velocity == 0.0 => return None,
            MotionLaw::Fixed => VelocityLaw::Constant(DVec2::ZERO),
            MotionLaw::Ramp => VelocityLaw::Ramp { velocity: v, ramp: m.ramp.unwrap_or(0.0) },
            MotionLaw::Table => {
                VelocityLaw::Table(m.table.iter().flatten().map(|r| (r[0], DVec2::new(r[1], r[2]))).collect())
            }
            MotionLaw::Spheric6 => VelocityLaw::Spheric6 { velocity: v },
        };
        Some(RigidMotion { law, omega: m.angular_velocity, center: geometry::body_center(self) })
    }

    /// The motion's characteristic velocity (m/s): the final velocity of `ramp` and `spheric6`,
    /// a table's last row (the velocity it holds; its fastest row when the last is at rest), zero
    /// when fixed. A transverse pulse in a table (a wake's trigger) then does not tilt the stream.
    pub fn final_velocity(&self) -> DVec2 {
        let m = &self.motion;
        match m.law {
            MotionLaw::Fixed => DVec2::ZERO,
            MotionLaw::Ramp | MotionLaw::Spheric6 => DVec2::from(m.velocity.unwrap_or([1.0, 0.0])),
            MotionLaw::Table => {
                let rows: Vec<DVec2> = m.table.iter().flatten().map(|r| DVec2::new(r[1], r[2])).collect();
                // The velocity the table holds after its last row; a table that ends at rest
                // (a body brought back to a stop) is characterised by its fastest row instead.
                match rows.last() {
                    Some(&last) if last.length() > 0.0 => last,
                    _ => rows.into_iter().fold(DVec2::ZERO, |a, b| if b.length() > a.length() { b } else { a }),
                }
            }
        }
    }

    /// The stream direction relative to the body (unit): `stream`, else opposite the motion's
    /// characteristic velocity, else +x.
    pub fn stream_dir(&self) -> DVec2 {
        if let Some(s) = self.stream {
            return DVec2::from(s).normalize_or(DVec2::X);
        }
        (-self.final_velocity()).normalize_or(DVec2::X)
    }
}

impl Scene {
    /// The solver's view of each body (group, reference values, stream direction).
    pub fn body_params(&self) -> Vec<BodyParams> {
        self.bodies
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let stream = b.stream_dir();
                let u = b.final_velocity().length();
                BodyParams {
                    name: b.name.clone(),
                    group: self.body_group_index(k) as u16,
                    u_ref: b.u_ref.unwrap_or(if u > 0.0 { u } else { self.fluid.u_max }),
                    d_ref: b.d_ref.unwrap_or_else(|| geometry::body_extent(b, stream.perp())),
                    stream,
                    average_from: b.average_from.unwrap_or(0.5 * self.time.end),
                    center: geometry::body_center(b),
                }
            })
            .collect()
    }

    /// The wall group of the body called `name`.
    pub fn body_group(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name).map(|k| self.body_group_index(k))
    }

    /// The wall group of body `k`: the particle store numbers the walls' groups first, then the
    /// bodies' (the one place that says so; [`Scene::group_of`] reads it back).
    pub fn body_group_index(&self, k: usize) -> usize {
        self.walls.len() + k
    }

    /// The element whose particles form wall group `group`, if any.
    pub fn group_of(&self, group: usize) -> Option<GroupElement> {
        match group.checked_sub(self.walls.len()) {
            None => Some(GroupElement::Wall(group)),
            Some(k) => (k < self.bodies.len()).then_some(GroupElement::Body(k)),
        }
    }
}

/// The scene element a wall group of the particle store belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GroupElement {
    /// `[[wall]]` number `k` (0-based, in file order).
    Wall(usize),
    /// `[[body]]` number `k`.
    Body(usize),
}

impl SceneSource {
    /// Checks the `[[body]]` tables (names, shapes, layers, motion, references), then the
    /// probes.
    pub(super) fn validate_bodies(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        let mut names = std::collections::HashSet::with_capacity(s.bodies.len());
        for (k, b) in s.bodies.iter().enumerate() {
            let key = format!("body[{k}]");
            let err = |field: &str, msg: String| {
                let at = if field.is_empty() { key.clone() } else { format!("{key}.{field}") };
                Err(self.error_at(&at, msg))
            };
            if !is_plain_name(&b.name) {
                return err(
                    "name",
                    format!(
                        "`{key}.name` = {:?}: expected letters, digits, '_' or '-' (it names metrics columns)",
                        b.name
                    ),
                );
            }
            if !names.insert(b.name.as_str()) {
                return err("name", format!("`{key}.name` = {:?}: another body has this name", b.name));
            }
            self.validate_body_shape(&key, b)?;
            self.check_layers(&key, b.layers)?;
            self.validate_motion(&key, &b.motion)?;
            if let Some(u) = b.u_ref
                && u <= 0.0
            {
                return err("u_ref", format!("`{key}.u_ref` = {u}: expected a positive speed (m/s)"));
            }
            if let Some(d) = b.d_ref
                && d <= 0.0
            {
                return err("d_ref", format!("`{key}.d_ref` = {d}: expected a positive length (m)"));
            }
            if b.stream.is_some_and(|v| DVec2::from(v).length() == 0.0) {
                return err("stream", format!("`{key}.stream` must be a non-zero direction"));
            }
            if b.u_ref.is_none() && b.final_velocity().length() == 0.0 && s.fluid.u_max <= 0.0 {
                return err("u_ref", format!("`{key}`: a fixed body needs `u_ref` (m/s)"));
            }
            if let Some(a) = b.average_from
                && !(a >= 0.0 && a < s.time.end)
            {
                return err(
                    "average_from",
                    format!("`{key}.average_from` = {a}: expected a time in [0, time.end = {}) s", s.time.end),
                );
            }
            self.check_body_stays_inside(k, b)?;
        }
        self.validate_probes()?;
        self.validate_front()
    }

    /// Checks a body's shape: a positive radius, an ordered box, a simple polygon of at most
    /// [`MAX_POLYGON_POINTS`] vertices; and that the lattice can represent it: at least
    /// [`MIN_BODY_SPACINGS`] particle spacings across its narrowest width.
    fn validate_body_shape(&self, key: &str, b: &BodyCfg) -> Result<(), SceneError> {
        let err = |field: &str, msg: String| Err(self.error_at(&format!("{key}.{field}"), msg));
        // Each shape's key for the messages, and its narrowest width (m).
        let (field, width) = match &b.geom {
            Shape::Circle { radius: r, .. } => {
                if *r <= 0.0 {
                    return err("radius", format!("`{key}.radius` = {r}: expected a positive radius in m"));
                }
                ("radius", 2.0 * r)
            }
            Shape::Box { min: a, max: c } => {
                if !(c[0] > a[0] && c[1] > a[1]) {
                    return err("max", format!("`{key}.max` must exceed `{key}.min` on both axes"));
                }
                ("max", (c[0] - a[0]).min(c[1] - a[1]))
            }
            other @ (Shape::Container { .. } | Shape::Polyline { .. }) => {
                let msg = other.refused_for("a body", Shape::BODY).unwrap_or_default();
                return err(
                    "shape",
                    format!("`{key}.shape` = {msg} (a body is a closed outline whose loads are measured)"),
                );
            }
            Shape::Polygon { points: pts } => {
                let area: f64 =
                    (0..pts.len()).map(|i| DVec2::from(pts[i]).perp_dot(DVec2::from(pts[(i + 1) % pts.len()]))).sum();
                if pts.len() < 3 || area == 0.0 {
                    return err("points", format!("`{key}.points` needs at least 3 vertices enclosing an area"));
                }
                if pts.len() > MAX_POLYGON_POINTS {
                    return err(
                        "points",
                        format!(
                            "`{key}.points` has {} vertices: at most {MAX_POLYGON_POINTS} (the lattice resolves no finer outline)",
                            pts.len()
                        ),
                    );
                }
                let v: Vec<DVec2> = pts.iter().map(|p| DVec2::from(*p)).collect();
                if let Some(k) = (0..v.len()).find(|&k| v[k] == v[(k + 1) % v.len()]) {
                    return err(
                        "points",
                        format!(
                            "`{key}.points`: vertex {} repeats vertex {k}: give each corner once",
                            (k + 1) % v.len()
                        ),
                    );
                }
                if let Some((i, j)) = geometry::self_intersection(&v) {
                    return err(
                        "points",
                        format!(
                            "`{key}.points`: edge {i} (vertex {i} to {}) and edge {j} (vertex {j} to {}) cross or touch: \
                             a body is a simple polygon, its outline never meeting itself",
                            i + 1,
                            (j + 1) % v.len()
                        ),
                    );
                }
                ("points", geometry::min_width(&v))
            }
        };
        let dx = self.scene.body_dx(b);
        if width < MIN_BODY_SPACINGS * dx {
            return err(
                field,
                format!(
                    "`{key}` (\"{}\") is {width:.4e} m across at its narrowest, {:.3} particle spacings of {dx} m: the \
                     lattice cannot represent it (at least {MIN_BODY_SPACINGS} spacings across, or its outline and its \
                     loads are not resolved); make it larger or refine around it (a [[zone]] that follows it)",
                    b.name,
                    width / dx
                ),
            );
        }
        Ok(())
    }

    /// Checks a body's `[body.motion]`: the keys its law needs, and none it does not use.
    fn validate_motion(&self, key: &str, m: &super::types::MotionCfg) -> Result<(), SceneError> {
        let err = |field: &str, msg: String| Err(self.error_at(&format!("{key}.{field}"), msg));
        let mkey = "motion";
        if !m.angular_velocity.is_finite() {
            return err(&format!("{mkey}.angular_velocity"), "expected a finite angular velocity (rad/s)".into());
        }
        let unused = |field: &str, set: bool| {
            if set {
                err(
                    &format!("{mkey}.{field}"),
                    format!("`{key}.{mkey}.{field}` is not used by law = {:?}", m.law).to_lowercase(),
                )
            } else {
                Ok(())
            }
        };
        match m.law {
            MotionLaw::Fixed => {
                unused("velocity", m.velocity.is_some())?;
                unused("ramp", m.ramp.is_some())?;
                unused("table", m.table.is_some())?;
            }
            MotionLaw::Ramp => {
                unused("table", m.table.is_some())?;
                if m.velocity.is_none() {
                    return err(mkey, format!("`{key}.{mkey}`: law = \"ramp\" needs `velocity` (m/s)"));
                }
                let r = m.ramp.unwrap_or(f64::NAN);
                if !(r > 0.0 && r.is_finite()) {
                    return err(
                        &format!("{mkey}.ramp"),
                        format!("`{key}.{mkey}.ramp`: law = \"ramp\" needs a positive start time `ramp` (s)"),
                    );
                }
            }
            MotionLaw::Spheric6 => {
                unused("table", m.table.is_some())?;
                unused("ramp", m.ramp.is_some())?;
            }
            MotionLaw::Table => {
                unused("velocity", m.velocity.is_some())?;
                unused("ramp", m.ramp.is_some())?;
                let rows = m.table.as_deref().unwrap_or(&[]);
                if rows.is_empty() {
                    return err(mkey, format!("`{key}.{mkey}`: law = \"table\" needs `table = [[t, vx, vy], ...]`"));
                }
                if let Some(i) = rows.windows(2).position(|w| w[1][0] <= w[0][0]) {
                    return err(
                        &format!("{mkey}.table"),
                        format!(
                            "`{key}.{mkey}.table` row {}: t = {} must exceed the previous row's t = {}",
                            i + 1,
                            rows[i + 1][0],
                            rows[i][0]
                        ),
                    );
                }
            }
        }
        Ok(())
    }

    /// A body must start inside the domain and, on closed axes, stay there until `time.end`
    /// (its travel integrated from the motion law).
    fn check_body_stays_inside(&self, k: usize, b: &BodyCfg) -> Result<(), SceneError> {
        let s = &self.scene;
        let (lo, hi) = geometry::body_bounds(b);
        let travel = b.rigid_motion().map_or((DVec2::ZERO, DVec2::ZERO), |m| {
            let n = 2000;
            let dt = s.time.end / n as f64;
            let (mut d, mut dmin, mut dmax) = (DVec2::ZERO, DVec2::ZERO, DVec2::ZERO);
            for i in 0..n {
                d += m.displacement(i as f64 * dt, dt);
                dmin = dmin.min(d);
                dmax = dmax.max(d);
            }
            (dmin, dmax)
        });
        // A rotating body sweeps the circle through its farthest point.
        let (lo, hi) = if b.motion.angular_velocity != 0.0 {
            let c = geometry::body_center(b);
            let r = (lo - c).length().max((hi - c).length()).max((DVec2::new(lo.x, hi.y) - c).length());
            (c - r, c + r)
        } else {
            (lo, hi)
        };
        for ax in 0..2 {
            if s.domain.periodic[ax] {
                continue;
            }
            let (a, z) = (lo[ax] + travel.0[ax], hi[ax] + travel.1[ax]);
            if lo[ax] < s.domain.min[ax] || hi[ax] > s.domain.max[ax] || a < s.domain.min[ax] || z > s.domain.max[ax] {
                return Err(self.error_at(
                    &format!("body[{k}]"),
                    format!(
                        "`body[{k}]` (\"{}\") spans [{a:.4}, {z:.4}] m along {} between t = 0 and time.end = {} s, \
                         outside the domain's [{}, {}] m: the body must stay inside the fluid domain",
                        b.name,
                        ["x", "y"][ax],
                        s.time.end,
                        s.domain.min[ax],
                        s.domain.max[ax]
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl BodyCfg {
    /// The body's outline (m) at t = 0: 48 points round a circle, the 4 corners of a box (or a
    /// container's rectangle), a polygon's (or polyline's) vertices.
    pub fn outline(&self) -> Vec<DVec2> {
        match &self.geom {
            Shape::Circle { center, radius } => {
                let c = DVec2::from(*center);
                (0..48).map(|k| c + *radius * DVec2::from_angle(k as f64 * std::f64::consts::TAU / 48.0)).collect()
            }
            Shape::Box { min: a, max: b } | Shape::Container { min: a, max: b, .. } => {
                vec![DVec2::new(a[0], a[1]), DVec2::new(b[0], a[1]), DVec2::new(b[0], b[1]), DVec2::new(a[0], b[1])]
            }
            Shape::Polygon { .. } | Shape::Polyline { .. } => self.geom.points(),
        }
    }

    /// The outline (m) where the body is now: turned by `state.angle` about its centre, which
    /// is at `state.center`.
    pub fn outline_at(&self, state: &crate::sim::motion::RigidState) -> Vec<DVec2> {
        let c0 = geometry::body_center(self);
        let rot = DVec2::from_angle(state.angle);
        self.outline().into_iter().map(|p| state.center + rot.rotate(p - c0)).collect()
    }
}

/// A body where it is now, with the load of the last rate pass (what the explorer and the rerun
/// log show).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyNow {
    /// Name.
    pub name: String,
    /// Outline where the body is now (m).
    pub outline: Vec<DVec2>,
    /// Force (N/m) and moment (N m/m) from the fluid.
    pub load: crate::sim::forces::Load,
    /// Drag coefficient.
    pub cd: f64,
    /// Lift coefficient.
    pub cl: f64,
}

/// Each body of `sim` (built from a scene with these `[[body]]` tables) where it is now.
pub fn bodies_now(cfgs: &[BodyCfg], sim: &crate::sim::Simulation) -> Vec<BodyNow> {
    let rho0 = sim.params.eos.rho0;
    (sim.params.bodies.iter().zip(cfgs).enumerate())
        .map(|(k, (bp, cfg))| {
            let load = sim.loads.get(k).copied().unwrap_or_default();
            let state = sim.rigid().get(bp.group as usize).copied().unwrap_or_default();
            let (cd, cl) = bp.coefficients(load.force, rho0);
            BodyNow { name: bp.name.clone(), outline: cfg.outline_at(&state), load, cd, cl }
        })
        .collect()
}
