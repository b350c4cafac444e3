//! `[refinement]` and `[[zone]]`: how particles split and merge and where, their checks, and
//! the solver's zones and refinement parameters.

use super::*;

use super::types::default_true;
use crate::sim::jump::JumpTreatment;
use crate::sim::refinement::gradient::SplitField;
use crate::sim::refinement::merge::{MergeDensity, MergeH};
use crate::sim::refinement::split::{Orient, Pattern, SplitH};
use serde::{Deserialize, Serialize};

/// `[refinement]`: how particles split and merge.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RefinementCfg {
    /// Daughter pattern.
    #[serde(default)]
    pub pattern: Pattern,
    /// Daughter distance over the mother's h (default: [`Pattern::default_eps`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eps: Option<f64>,
    /// Daughter h over mother h in the density-error functional (and for `split_h = "alpha"`).
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    /// Daughters' h: "spacing" (keep h/dx) or "alpha" (the paper).
    #[serde(default)]
    pub split_h: SplitH,
    /// Pattern orientation: "velocity" (the paper) or "axes".
    #[serde(default)]
    pub orient: Orient,
    /// Merged h: "spacing" (keep h/dx) or "kernel" (kernel matching, the paper).
    #[serde(default)]
    pub merge_h: MergeH,
    /// Merged density: "volume" (the default: the pair's volume is kept), "mean" or
    /// "summation" (Shepard re-summation at the merged position).
    #[serde(default)]
    pub merge_density: MergeDensity,
    /// Merge candidates have mass below this fraction of the target.
    #[serde(default = "default_r_merge")]
    pub r_merge: f64,
    /// Split when the mass exceeds this multiple of the target (default: 1.02 r_merge / lambda_min).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r_split: Option<f64>,
    /// A merged particle's mass must stay below this multiple of the target.
    #[serde(default = "default_r_merge_max")]
    pub r_merge_max: f64,
    /// Transition band (m) over which the target spacing doubles outside a zone (default 4 h).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<f64>,
    /// Fewest steps between refinement passes; 0: no passes (the zones are kept, drawn and
    /// editable, but nothing is split or merged: the scene's uniform base).
    #[serde(default = "default_every")]
    pub every: u64,
    /// The pair terms at the resolution jump: "symmetric" (the paper's) or "corrected".
    #[serde(default)]
    pub jump: JumpTreatment,
    /// What a split's daughters start from: "copy" (the mother's velocity and density, the
    /// paper) or "gradient" (extrapolated along their corrected gradients).
    #[serde(default)]
    pub split_field: SplitField,
}

fn default_alpha() -> f64 {
    0.9
}
fn default_r_merge() -> f64 {
    0.6
}
fn default_r_merge_max() -> f64 {
    1.2
}
fn default_every() -> u64 {
    1
}

impl RefinementCfg {
    /// `eps`, or its default for the pattern, the daughters' h and `h_over_dx`.
    pub fn eps_for(&self, h_over_dx: f64) -> f64 {
        self.eps.unwrap_or_else(|| self.pattern.default_eps(self.split_h, h_over_dx))
    }
}

impl Default for RefinementCfg {
    fn default() -> Self {
        RefinementCfg {
            pattern: Pattern::default(),
            eps: None,
            alpha: default_alpha(),
            split_h: SplitH::default(),
            orient: Orient::default(),
            merge_h: MergeH::default(),
            merge_density: MergeDensity::default(),
            r_merge: default_r_merge(),
            r_split: None,
            r_merge_max: default_r_merge_max(),
            band: None,
            every: default_every(),
            jump: JumpTreatment::default(),
            split_field: SplitField::default(),
        }
    }
}

/// `[[zone]]`: a refinement zone. Its file form writes the scene's [`Shape`] (`shape = "box"`
/// with `min` and `max`, or `shape = "circle"` with `center` and `radius`, the zone shapes,
/// [`Shape::ZONE`]) beside the zone's own keys; parsed, the shape is the solver's own
/// [`ZoneShape`].
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(try_from = "ZoneFile", into = "ZoneFile")]
pub struct ZoneCfg {
    /// Shape and position (m).
    pub shape: ZoneShape,
    /// Target spacing inside (m).
    pub dx: f64,
    /// Whether the zone acts.
    pub enabled: bool,
    /// Name of a wall whose motion the zone follows.
    pub wall: Option<String>,
    /// Name of a body whose translation the zone follows (the zone keeps its offset from the
    /// body: give its shape where it is at t = 0, around the body and its wake).
    pub body: Option<String>,
}

/// The file form of [`ZoneCfg`]. (Unknown keys are refused by the flattened shape, as for
/// walls.)
#[derive(Clone, Debug, Serialize, Deserialize)]
struct ZoneFile {
    #[serde(flatten)]
    shape: Shape,
    dx: f64,
    #[serde(default = "default_true")]
    enabled: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    wall: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    body: Option<String>,
}

impl ZoneCfg {
    /// A zone table's own keys, beside its shape's (as [`super::WallCfg::OWN_KEYS`]).
    pub const OWN_KEYS: &'static [&'static str] = &["dx", "enabled", "wall", "body"];
}

impl TryFrom<ZoneFile> for ZoneCfg {
    type Error = String;

    /// Narrows the scene's shape to the solver's zone shapes; another shape is refused with
    /// the zone shapes named.
    fn try_from(f: ZoneFile) -> Result<Self, String> {
        let shape = match f.shape {
            Shape::Box { min, max } => ZoneShape::Box { min, max },
            Shape::Circle { center, radius } => ZoneShape::Circle { center, radius },
            other => return Err(other.refused_for("a zone", Shape::ZONE).unwrap_or_default()),
        };
        let ZoneFile { dx, enabled, wall, body, .. } = f;
        Ok(ZoneCfg { shape, dx, enabled, wall, body })
    }
}

impl From<ZoneCfg> for ZoneFile {
    fn from(z: ZoneCfg) -> Self {
        let ZoneCfg { shape, dx, enabled, wall, body } = z;
        let shape = match shape {
            ZoneShape::Box { min, max } => Shape::Box { min, max },
            ZoneShape::Circle { center, radius } => Shape::Circle { center, radius },
        };
        ZoneFile { shape, dx, enabled, wall, body }
    }
}

impl ZoneCfg {
    /// The scene-file form of a solver zone of `scene`: an attachment is written as the name of
    /// the body or the wall it follows. (A zone follows a wall only by its name, so a followed
    /// wall has one; a solver zone built in code and attached to an unnamed wall is written
    /// without its attachment.)
    pub fn from_zone(z: &Zone, scene: &Scene) -> Self {
        let (wall, body) = match z.attach.and_then(|g| scene.group_of(g)) {
            Some(GroupElement::Body(k)) => (None, Some(scene.bodies[k].name.clone())),
            Some(GroupElement::Wall(k)) => (scene.walls[k].name.clone(), None),
            None => (None, None),
        };
        ZoneCfg { shape: z.shape, dx: z.dx, enabled: z.enabled, wall, body }
    }

    /// The solver's zone (a wall's or a body's name resolved to its group: walls first, then
    /// bodies).
    pub fn zone(&self, scene: &Scene) -> Zone {
        let attach = self
            .wall
            .as_deref()
            .and_then(|n| scene.wall_group(n))
            .or_else(|| self.body.as_deref().and_then(|n| scene.body_group(n)));
        Zone { shape: self.shape, dx: self.dx, enabled: self.enabled, attach }
    }
}

impl SceneSource {
    /// Zones: each zone's own fields ([`SceneSource::validate_zone`]), then that a zone finer
    /// than the base makes particles split.
    pub(super) fn validate_zones(&self) -> Result<(), SceneError> {
        for (k, z) in self.scene.zones.iter().enumerate() {
            self.validate_zone(k, z)?;
        }
        self.check_zones_split()
    }

    /// One zone: shape fields, target spacing (at most four levels), attachment.
    fn validate_zone(&self, k: usize, z: &ZoneCfg) -> Result<(), SceneError> {
        let s = &self.scene;
        let dx = s.resolution.dx;
        let key = format!("zone[{k}]");
        if let ZoneShape::Circle { radius, .. } = z.shape
            && radius <= 0.0
        {
            return Err(self.error_at(
                &format!("{key}.radius"),
                format!("`{key}.radius` = {radius}: a circle zone needs a positive radius (m)"),
            ));
        }
        if !(z.dx > 0.0 && z.dx <= 4.0 * dx) {
            return Err(self.error_at(
                &format!("{key}.dx"),
                format!("`{key}.dx` = {}: expected a target spacing in (0, 4 dx] = (0, {}] m", z.dx, 4.0 * dx),
            ));
        }
        // Four levels at most: each level quarters the mass, and the neighbour search of the
        // finest particles scans cells sized for the coarsest, (h_max / h_min)^2 more
        // candidates (256 at four levels).
        if z.dx < dx / 16.0 * (1.0 - 1e-12) {
            return Err(self.error_at(
                &format!("{key}.dx"),
                format!(
                    "`{key}.dx` = {} asks for more than 16x refinement of dx = {dx} (four levels): the particle \
                     count would grow 256-fold and the neighbour search with it; refine the base dx instead",
                    z.dx
                ),
            ));
        }
        self.validate_zone_attachment(&key, z)
    }

    /// A zone's attachment: at most one of `wall` and `body`, each naming a wall or a body the
    /// scene has; a wall the zone follows must move.
    fn validate_zone_attachment(&self, key: &str, z: &ZoneCfg) -> Result<(), SceneError> {
        let s = &self.scene;
        let given: Vec<&str> =
            [("wall", z.wall.is_some()), ("body", z.body.is_some())].iter().filter(|g| g.1).map(|g| g.0).collect();
        if given.len() > 1 {
            return Err(self.error_at(
                &format!("{key}.{}", given[1]),
                format!(
                    "`{key}`: set one of `wall` (a wall's name) and `body` (a body's name), not {}",
                    given.join(" and ")
                ),
            ));
        }
        if let Some(name) = &z.wall
            && s.wall_group(name).is_none()
        {
            let names: Vec<&str> = s.walls.iter().filter_map(|w| w.name.as_deref()).collect();
            return Err(self.error_at(
                &format!("{key}.wall"),
                format!(
                    "`{key}.wall` = {name:?}: the scene has no wall of that name (named walls: {names:?}; a \
                     `[[wall]]` takes a name with `name = \"...\"`)"
                ),
            ));
        }
        if let Some(name) = &z.body
            && s.body_group(name).is_none()
        {
            let names: Vec<&str> = s.bodies.iter().map(|b| b.name.as_str()).collect();
            return Err(self.error_at(
                &format!("{key}.body"),
                format!("`{key}.body` = {name:?}: the scene has no such body (bodies: {names:?})"),
            ));
        }
        if let Some(name) = &z.wall
            && let Some(w) = s.wall_group(name)
            && !s.walls[w].moves
        {
            return Err(self.error_at(
                &format!("{key}.wall"),
                format!(
                    "`{key}.wall` = {name:?}: wall {w} does not move (`moves = false`), so the zone would stay \
                     where it is; remove `wall`, or set the wall's `moves = true` and a `velocity`"
                ),
            ));
        }
        Ok(())
    }

    /// A zone finer than the base that no particle would ever split for is refused.
    fn check_zones_split(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        // A zone finer than the base that no particle would ever split for is a silent no-op:
        // a base particle splits when its mass exceeds r_split times the zone's target mass,
        // (dx / dx_zone)^2 times smaller.
        if s.zones.iter().any(|z| z.enabled && z.dx < s.resolution.dx)
            && let Some(rp) = s.refine_params()
        {
            for (k, z) in s.zones.iter().enumerate().filter(|(_, z)| z.enabled && z.dx < s.resolution.dx) {
                let ratio = (s.resolution.dx / z.dx).powi(2);
                if ratio <= rp.r_split {
                    return Err(self.error_at(
                        &format!("zone[{k}].dx"),
                        format!(
                            "`zone[{k}].dx` = {}: a base particle (dx = {}) has {ratio:.3} times the zone's target mass, \
                             but it splits only above r_split = {:.3} times (the lightest of the pattern's daughters \
                             carries {:.3} of the mass), so no particle would split; ask for dx <= {:.4e} m, or set \
                             `refinement.r_split` below {ratio:.3}, or use the square pattern",
                            z.dx,
                            s.resolution.dx,
                            rp.r_split,
                            rp.rule.lambda_min(),
                            s.resolution.dx / rp.r_split.sqrt() * (1.0 - 1e-9)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

impl Scene {
    /// The zones as the solver sees them.
    pub fn sim_zones(&self) -> Vec<Zone> {
        self.zones.iter().map(|z| z.zone(self)).collect()
    }

    /// The refinement settings in force (`None` when the scene has neither `[refinement]` nor
    /// a zone). Solves the split's mass fractions for the scene's kernel.
    pub fn refine_params(&self) -> Option<RefineParams> {
        if self.refinement.is_none() && self.zones.is_empty() {
            return None;
        }
        let c = self.refinement.clone().unwrap_or_default();
        let kernel = Kernel::new(self.resolution.kernel);
        let rule = SplitRule::solve_for(&kernel, c.pattern, c.eps_for(self.resolution.h_over_dx), c.alpha, c.split_h);
        let h = self.resolution.h_over_dx * self.resolution.dx;
        Some(RefineParams {
            r_split: c.r_split.unwrap_or(1.02 * c.r_merge / rule.lambda_min()),
            rule,
            split_h: c.split_h,
            orient: c.orient,
            split_field: c.split_field,
            merge_h: c.merge_h,
            merge_density: c.merge_density,
            r_merge: c.r_merge,
            r_merge_max: c.r_merge_max,
            band: c.band.unwrap_or(4.0 * h),
            base_dx: self.resolution.dx,
            h_over_dx: self.resolution.h_over_dx,
            rho0: self.fluid.rho0,
            every: c.every,
            max_particles: usize::MAX,
        })
    }
}
