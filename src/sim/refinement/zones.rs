//! Refinement zones (method section 5): shapes with a target spacing. Outside every zone the
//! base spacing applies; where zones overlap the finest wins; around each zone the target
//! spacing grows linearly over a transition band, so that neighbouring particles differ by at
//! most about one split level.

use crate::sim::domain::Domain;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A zone's shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ZoneShape {
    /// Axis-aligned rectangle.
    Box {
        /// Lower corner (m).
        min: [f64; 2],
        /// Upper corner (m).
        max: [f64; 2],
    },
    /// Disk.
    Circle {
        /// Centre (m).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
}

impl ZoneShape {
    /// Distance (m) from `x` to the shape, 0 inside.
    pub fn distance(&self, x: DVec2) -> f64 {
        match *self {
            ZoneShape::Box { min, max } => {
                let d = (DVec2::from(min) - x).max(x - DVec2::from(max)).max(DVec2::ZERO);
                d.length()
            }
            ZoneShape::Circle { center, radius } => ((x - DVec2::from(center)).length() - radius).max(0.0),
        }
    }

    /// Distance (m) from `x` to the shape in a domain with periodic axes: the least distance
    /// over the periodic images of `x` (so a zone at a periodic edge refines across it).
    pub fn distance_in(&self, x: DVec2, domain: &Domain) -> f64 {
        let l = domain.size();
        let shifts = |periodic: bool| if periodic { &[0.0, -1.0, 1.0][..] } else { &[0.0][..] };
        let mut best = f64::INFINITY;
        for &i in shifts(domain.periodic[0]) {
            for &j in shifts(domain.periodic[1]) {
                best = best.min(self.distance(x + DVec2::new(i * l.x, j * l.y)));
                if best == 0.0 {
                    return 0.0;
                }
            }
        }
        best
    }

    /// The shape's centre (m).
    pub fn center(&self) -> DVec2 {
        match *self {
            ZoneShape::Box { min, max } => 0.5 * (DVec2::from(min) + DVec2::from(max)),
            ZoneShape::Circle { center, .. } => DVec2::from(center),
        }
    }

    /// Moves the shape by whole periods so that its centre lies inside the domain on its
    /// periodic axes (a zone carried across a periodic edge by the wall it follows).
    pub fn wrap(&mut self, domain: &Domain) {
        let c = self.center();
        let d = domain.wrap(c) - c;
        if d != DVec2::ZERO {
            self.translate(d);
        }
    }

    /// Moves the shape by `d` (m).
    pub fn translate(&mut self, d: DVec2) {
        match self {
            ZoneShape::Box { min, max } => {
                *min = (DVec2::from(*min) + d).to_array();
                *max = (DVec2::from(*max) + d).to_array();
            }
            ZoneShape::Circle { center, .. } => *center = (DVec2::from(*center) + d).to_array(),
        }
    }
}

/// A refinement zone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Zone {
    /// Shape and position.
    pub shape: ZoneShape,
    /// Target particle spacing inside (m).
    pub dx: f64,
    /// Whether the zone acts.
    pub enabled: bool,
    /// Index of a wall the zone moves with (its prescribed velocity), if any.
    pub attach: Option<usize>,
}

/// Target spacing (m) at `x`. Inside one or more zones: the finest of their `dx` (a zone may
/// also ask for coarser particles than the base); outside all zones: the base spacing. Around
/// each zone the target grows as `dx_z (1 + d / band)` with the distance `d` (across periodic
/// edges: [`ZoneShape::distance_in`]), so a finer zone's influence fades over a transition band
/// (the spacing doubles over one `band`).
pub fn target_dx(zones: &[Zone], base_dx: f64, band: f64, x: DVec2, domain: &Domain) -> f64 {
    let mut inside: Option<f64> = None;
    let mut near = f64::INFINITY;
    for z in zones.iter().filter(|z| z.enabled) {
        let d = z.shape.distance_in(x, domain);
        if d == 0.0 {
            inside = Some(inside.map_or(z.dx, |t| t.min(z.dx)));
        } else {
            near = near.min(z.dx * (1.0 + d / band));
        }
    }
    inside.unwrap_or(base_dx).min(near)
}
