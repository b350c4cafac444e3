//! The canvas view: world <-> screen transform, pan and zoom.

use eframe::egui::{Pos2, Rect, Vec2, pos2};
use glam::DVec2;

/// A 2D camera: the world point at the canvas centre and pixels per metre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// World point at the canvas centre (m).
    pub center: DVec2,
    /// Pixels per metre.
    pub scale: f64,
}

impl Default for View {
    fn default() -> Self {
        View { center: DVec2::new(0.5, 0.5), scale: 400.0 }
    }
}

impl View {
    /// Fits the box `[lo, hi]` into `rect` with a 5% margin.
    pub fn fit(lo: DVec2, hi: DVec2, rect: Rect) -> Self {
        let size = (hi - lo).max(DVec2::splat(1e-12));
        let sx = rect.width() as f64 / size.x;
        let sy = rect.height() as f64 / size.y;
        View { center: 0.5 * (lo + hi), scale: 0.95 * sx.min(sy) }
    }

    /// Screen position of a world point.
    pub fn to_screen(&self, rect: Rect, w: DVec2) -> Pos2 {
        let c = rect.center();
        pos2(c.x + ((w.x - self.center.x) * self.scale) as f32, c.y - ((w.y - self.center.y) * self.scale) as f32)
    }

    /// World point under a screen position.
    pub fn to_world(&self, rect: Rect, p: Pos2) -> DVec2 {
        let c = rect.center();
        DVec2::new(self.center.x + (p.x - c.x) as f64 / self.scale, self.center.y - (p.y - c.y) as f64 / self.scale)
    }

    /// Pans by a screen-space drag.
    pub fn pan(&mut self, drag: Vec2) {
        self.center -= DVec2::new(drag.x as f64, -drag.y as f64) / self.scale;
    }

    /// Zooms by `factor` keeping the world point under `anchor` fixed.
    pub fn zoom_at(&mut self, rect: Rect, anchor: Pos2, factor: f64) {
        let w = self.to_world(rect, anchor);
        self.scale = (self.scale * factor).clamp(1e-3, 1e12);
        let w2 = self.to_world(rect, anchor);
        self.center += w - w2;
    }

    /// NDC per metre for a canvas of this size.
    pub fn ndc_scale(&self, rect: Rect) -> [f32; 2] {
        [(2.0 * self.scale / rect.width() as f64) as f32, (2.0 * self.scale / rect.height() as f64) as f32]
    }
}
