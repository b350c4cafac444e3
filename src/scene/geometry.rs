//! Particle generation: fluid blocks on a lattice and wall particles for each wall shape.
//!
//! Fluid particles sit at `min + (i + 1/2) dx`; container walls continue the same lattice
//! outward, so the first wall layer is `dx/2` outside the fluid edge and the wall surface lies
//! exactly on the container's rectangle (Adami et al. 2012 placement).

use super::types::{Side, WallCfg, WallShape};
use glam::DVec2;

/// Wall particle positions of one wall, `layers` deep.
pub fn wall_points(w: &WallCfg, dx: f64, layers: u32) -> Vec<DVec2> {
    let layers = layers as i64;
    let mut out = Vec::new();
    match w.shape {
        WallShape::Container => {
            let (lo, hi) = (DVec2::from(w.min.unwrap_or_default()), DVec2::from(w.max.unwrap_or_default()));
            let sides = w.sides_or_all();
            let has = |s: Side| sides.contains(&s);
            let nx = ((hi.x - lo.x) / dx).round() as i64;
            let ny = ((hi.y - lo.y) / dx).round() as i64;
            let x0 = if has(Side::Left) { -layers } else { 0 };
            let x1 = if has(Side::Right) { nx + layers } else { nx };
            let y0 = if has(Side::Bottom) { -layers } else { 0 };
            let y1 = if has(Side::Top) { ny + layers } else { ny };
            for j in y0..y1 {
                for i in x0..x1 {
                    let inside_x = (0..nx).contains(&i);
                    let inside_y = (0..ny).contains(&j);
                    if inside_x && inside_y {
                        continue;
                    }
                    // A point outside the rectangle belongs to the band of each side it is beyond;
                    // a corner point needs both of its sides.
                    let ok_x = inside_x || (i < 0 && has(Side::Left)) || (i >= nx && has(Side::Right));
                    let ok_y = inside_y || (j < 0 && has(Side::Bottom)) || (j >= ny && has(Side::Top));
                    if ok_x && ok_y {
                        out.push(lo + DVec2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
                    }
                }
            }
        }
        WallShape::Box => {
            let (lo, hi) = (DVec2::from(w.min.unwrap_or_default()), DVec2::from(w.max.unwrap_or_default()));
            let nx = ((hi.x - lo.x) / dx).round().max(1.0) as i64;
            let ny = ((hi.y - lo.y) / dx).round().max(1.0) as i64;
            for j in 0..ny {
                for i in 0..nx {
                    // Only the outer `layers` rings: the interior never sees the fluid.
                    let ring = i.min(j).min(nx - 1 - i).min(ny - 1 - j);
                    if ring < layers {
                        out.push(lo + DVec2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
                    }
                }
            }
        }
        WallShape::Circle => {
            let c = DVec2::from(w.center.unwrap_or_default());
            let radius = w.radius.unwrap_or(0.0);
            for k in 0..layers {
                let rk = radius - (k as f64 + 0.5) * dx;
                if rk <= 0.0 {
                    out.push(c);
                    break;
                }
                let n = ((2.0 * std::f64::consts::PI * rk / dx).round() as usize).max(1);
                for m in 0..n {
                    let th = 2.0 * std::f64::consts::PI * m as f64 / n as f64;
                    out.push(c + rk * DVec2::new(th.cos(), th.sin()));
                }
            }
        }
        WallShape::Polyline => {
            let pts = w.points.clone().unwrap_or_default();
            for seg in pts.windows(2) {
                let (a, b) = (DVec2::from(seg[0]), DVec2::from(seg[1]));
                let len = (b - a).length();
                if len == 0.0 {
                    continue;
                }
                let t = (b - a) / len;
                let right = DVec2::new(t.y, -t.x);
                let n = ((len / dx).round() as usize).max(1);
                for k in 0..layers {
                    for m in 0..n {
                        let s = (m as f64 + 0.5) * len / n as f64;
                        out.push(a + s * t + (k as f64 + 0.5) * dx * right);
                    }
                }
            }
        }
    }
    out
}

/// True when `x` lies inside a solid wall (box or circle), where no fluid is placed.
pub fn inside_solid(w: &WallCfg, x: DVec2) -> bool {
    match w.shape {
        WallShape::Box => {
            let (lo, hi) = (DVec2::from(w.min.unwrap_or_default()), DVec2::from(w.max.unwrap_or_default()));
            x.x > lo.x && x.x < hi.x && x.y > lo.y && x.y < hi.y
        }
        WallShape::Circle => (x - DVec2::from(w.center.unwrap_or_default())).length() < w.radius.unwrap_or(0.0),
        WallShape::Container | WallShape::Polyline => false,
    }
}

/// Lattice points of a fluid block `[min, max]` at spacing `dx`.
pub fn block_points(min: [f64; 2], max: [f64; 2], dx: f64) -> Vec<DVec2> {
    let lo = DVec2::from(min);
    let nx = ((max[0] - min[0]) / dx).round() as i64;
    let ny = ((max[1] - min[1]) / dx).round() as i64;
    let mut out = Vec::with_capacity((nx.max(0) * ny.max(0)) as usize);
    for j in 0..ny {
        for i in 0..nx {
            out.push(lo + DVec2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
        }
    }
    out
}

/// A deterministic offset in `[-1, 1]^2` for point `k` of block `block` (splitmix64 of the
/// pair), so that a jittered lattice is the same on every run and with any thread count.
pub fn jitter_offset(block: usize, k: usize) -> DVec2 {
    let mut z = (block as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (k as u64).wrapping_add(0x632B_E59B_D9B4_E019);
    let mut next = || {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut x = z;
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        x ^= x >> 31;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    DVec2::new(next(), next())
}
