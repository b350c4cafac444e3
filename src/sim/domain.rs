//! The simulation box: bounds, periodic axes, minimum-image displacements and wrapping.

use glam::DVec2;

/// The fluid domain. On a periodic axis `[min, max)` is one period; on a closed axis the
/// fluid must stay inside `[min - margin, max + margin]` or the run is declared unstable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    /// Lower corner (m).
    pub min: DVec2,
    /// Upper corner (m).
    pub max: DVec2,
    /// Periodic in x, in y.
    pub periodic: [bool; 2],
}

impl Domain {
    /// Edge lengths (m).
    #[inline]
    pub fn size(&self) -> DVec2 {
        self.max - self.min
    }

    /// `x_i - x_j` with the minimum-image convention on periodic axes.
    #[inline(always)]
    pub fn delta(&self, xi: DVec2, xj: DVec2) -> DVec2 {
        let mut d = xi - xj;
        let l = self.max - self.min;
        if self.periodic[0] {
            if d.x > 0.5 * l.x {
                d.x -= l.x;
            } else if d.x < -0.5 * l.x {
                d.x += l.x;
            }
        }
        if self.periodic[1] {
            if d.y > 0.5 * l.y {
                d.y -= l.y;
            } else if d.y < -0.5 * l.y {
                d.y += l.y;
            }
        }
        d
    }

    /// Maps a position back into the period on periodic axes; closed axes are untouched.
    #[inline]
    pub fn wrap(&self, mut x: DVec2) -> DVec2 {
        let l = self.max - self.min;
        if self.periodic[0] {
            x.x = self.min.x + (x.x - self.min.x).rem_euclid(l.x);
            if x.x >= self.max.x {
                x.x = self.min.x;
            }
        }
        if self.periodic[1] {
            x.y = self.min.y + (x.y - self.min.y).rem_euclid(l.y);
            if x.y >= self.max.y {
                x.y = self.min.y;
            }
        }
        x
    }

    /// True when `x` lies inside the box grown by `margin` on the closed axes.
    #[inline]
    pub fn contains_closed(&self, x: DVec2, margin: f64) -> bool {
        (self.periodic[0] || (x.x >= self.min.x - margin && x.x <= self.max.x + margin))
            && (self.periodic[1] || (x.y >= self.min.y - margin && x.y <= self.max.y + margin))
    }
}
