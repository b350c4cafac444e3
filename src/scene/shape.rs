//! One shape type for every element of a scene that has one: walls, bodies and refinement
//! zones write `shape = "..."` and that shape's own keys (the other shapes' keys are refused
//! as unknown). Each element takes the shapes that mean something for it
//! ([`Shape::WALL`], [`Shape::BODY`], [`Shape::ZONE`]) and refuses the others with the ones
//! it takes named.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A shape of a scene element, in metres.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// Layers outside the sides of the rectangle `[min, max]` (a tank or channel; walls only).
    Container {
        /// Lower corner (m).
        min: [f64; 2],
        /// Upper corner (m).
        max: [f64; 2],
        /// The sides that get a wall (default: all four).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sides: Option<Vec<Side>>,
    },
    /// The rectangle `[min, max]`: a solid obstacle, a body, or a zone.
    Box {
        /// Lower corner (m).
        min: [f64; 2],
        /// Upper corner (m).
        max: [f64; 2],
    },
    /// The disk of `radius` about `center`.
    Circle {
        /// Centre (m).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
    /// The simple polygon through `points` (either orientation; closed automatically; bodies).
    Polygon {
        /// Vertices (m).
        points: Vec<[f64; 2]>,
    },
    /// Layers along the open polyline `points`, on the right of the direction of travel
    /// (walls only).
    Polyline {
        /// Vertices (m).
        points: Vec<[f64; 2]>,
    },
}

/// The bounding box (m) of the points `pts`.
pub(crate) fn bounds(pts: &[DVec2]) -> (DVec2, DVec2) {
    let lo = pts.iter().fold(DVec2::INFINITY, |a, p| a.min(*p));
    let hi = pts.iter().fold(DVec2::NEG_INFINITY, |a, p| a.max(*p));
    (lo, hi)
}

/// `"NAME" is not a shape for ELEMENT: expected one of ...`.
pub(crate) fn not_a_shape_for(name: &str, element: &str, allowed: &[&str]) -> String {
    let list: Vec<String> = allowed.iter().map(|s| format!("\"{s}\"")).collect();
    format!("\"{name}\" is not a shape for {element}: expected one of {}", list.join(", "))
}

/// The sides of a container.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// y = min.y
    Bottom,
    /// y = max.y
    Top,
    /// x = min.x
    Left,
    /// x = max.x
    Right,
}

impl Shape {
    /// The shapes a `[[wall]]` takes.
    pub const WALL: &'static [&'static str] = &["container", "box", "circle", "polyline"];
    /// The shapes a `[[body]]` takes (a closed outline whose loads are measured).
    pub const BODY: &'static [&'static str] = &["circle", "box", "polygon"];
    /// The shapes a `[[zone]]` takes (the solver's zone shapes).
    pub const ZONE: &'static [&'static str] = &["box", "circle"];

    /// The shape's name as the scene file writes it.
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Container { .. } => "container",
            Shape::Box { .. } => "box",
            Shape::Circle { .. } => "circle",
            Shape::Polygon { .. } => "polygon",
            Shape::Polyline { .. } => "polyline",
        }
    }

    /// `None` when the shape is one of `allowed` (an element's list above), else the message
    /// that refuses it for `element` (say, "a wall"), naming the shapes it takes.
    pub fn refused_for(&self, element: &str, allowed: &[&str]) -> Option<String> {
        let name = self.name();
        (!allowed.contains(&name)).then(|| not_a_shape_for(name, element, allowed))
    }

    /// The shapes an element takes, from its table's key (`wall[0]`, `body[1].shape`, ...), with
    /// the element's name for messages.
    pub fn taken_by(key: &str) -> Option<(&'static str, &'static [&'static str])> {
        [("wall[", "a wall", Shape::WALL), ("body[", "a body", Shape::BODY), ("zone[", "a zone", Shape::ZONE)]
            .into_iter()
            .find(|(prefix, _, _)| key.starts_with(prefix))
            .map(|(_, element, allowed)| (element, allowed))
    }

    /// The vertices of a polygon or polyline (empty for the other shapes).
    pub fn points(&self) -> Vec<DVec2> {
        match self {
            Shape::Polygon { points } | Shape::Polyline { points } => points.iter().map(|p| DVec2::from(*p)).collect(),
            _ => Vec::new(),
        }
    }

    /// The shape's bounding box (m): of the rectangle, the disk or the vertices.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        match self {
            Shape::Container { min, max, .. } | Shape::Box { min, max } => (DVec2::from(*min), DVec2::from(*max)),
            Shape::Circle { center, radius } => (DVec2::from(*center) - *radius, DVec2::from(*center) + *radius),
            Shape::Polygon { .. } | Shape::Polyline { .. } => bounds(&self.points()),
        }
    }
}
