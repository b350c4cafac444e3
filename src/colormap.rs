//! Colour maps from one source: a lookup table of [`LUT_SIZE`] entries per map, sampled from
//! the `colorous` gradients (d3-scale-chromatic's viridis for magnitudes, its RdBu reversed,
//! blue-white-red, for fields signed around zero: vorticity, pressure). The explorer's shader
//! (shaders/particles.wgsl) receives these tables as a uniform array ([`ColorMap::shader_lut`])
//! and interpolates them exactly as [`ColorMap::rgb`] does, so the legend, the split lab, the
//! rerun logger and the particles on screen share one table.

/// Entries per map in the lookup table.
pub const LUT_SIZE: usize = 256;

/// The colour maps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorMap {
    /// Viridis (perceptually uniform, sequential).
    #[default]
    Viridis,
    /// Blue - white - red (RdBu reversed), for fields signed around zero.
    Diverging,
}

impl ColorMap {
    /// Every map, in shader index order.
    pub const ALL: [ColorMap; 2] = [ColorMap::Viridis, ColorMap::Diverging];

    /// Index passed to the shader (the map's block in [`ColorMap::shader_lut`]).
    pub fn index(self) -> u32 {
        match self {
            ColorMap::Viridis => 0,
            ColorMap::Diverging => 1,
        }
    }

    /// Entry `i` of the map's table (`i < LUT_SIZE`), sRGB components in [0, 1].
    pub fn entry(self, i: usize) -> [f32; 3] {
        TABLES[self.index() as usize * LUT_SIZE + i]
    }

    /// Colour at `t` in [0, 1] (clamped; NaN gives the low end), sRGB components in [0, 1]:
    /// linear interpolation between the table's entries at `t (LUT_SIZE - 1)`, as the shader
    /// does.
    pub fn rgb(self, t: f32) -> [f32; 3] {
        let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
        let x = t * (LUT_SIZE - 1) as f32;
        let i = (x.floor() as usize).min(LUT_SIZE - 1);
        let j = (i + 1).min(LUT_SIZE - 1);
        let f = x - i as f32;
        let (a, b) = (self.entry(i), self.entry(j));
        [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f]
    }

    /// Colour at `t` as 8-bit RGBA.
    pub fn rgba8(self, t: f32) -> [u8; 4] {
        let c = self.rgb(t);
        [(c[0] * 255.0).round() as u8, (c[1] * 255.0).round() as u8, (c[2] * 255.0).round() as u8, 255]
    }

    /// Every map's table, one after the other in index order, as the shader's
    /// `array<vec4<f32>, 512>` (alpha 1).
    pub fn shader_lut() -> Vec<[f32; 4]> {
        Self::ALL.iter().flat_map(|m| (0..LUT_SIZE).map(move |i| m.entry(i))).map(|c| [c[0], c[1], c[2], 1.0]).collect()
    }
}

/// Every map's table, one after the other in index order, sampled from `colorous` once (the
/// rerun logger colours every particle of every frame through it).
static TABLES: std::sync::LazyLock<Vec<[f32; 3]>> = std::sync::LazyLock::new(|| {
    ColorMap::ALL
        .iter()
        .flat_map(|m| {
            (0..LUT_SIZE).map(move |i| {
                let c = match m {
                    ColorMap::Viridis => colorous::VIRIDIS.eval_rational(i, LUT_SIZE),
                    ColorMap::Diverging => colorous::RED_BLUE.eval_rational(LUT_SIZE - 1 - i, LUT_SIZE),
                };
                [c.r as f32 / 255.0, c.g as f32 / 255.0, c.b as f32 / 255.0]
            })
        })
        .collect()
});

/// How a field is shown (the explorer's canvas and legend, the rerun log): its colour map,
/// from the field registry's `diverging` flag.
pub fn for_field(name: &str) -> ColorMap {
    if crate::sim::fields::field(name).is_some_and(|f| f.diverging) { ColorMap::Diverging } else { ColorMap::Viridis }
}

/// The value range a field's colours span, from the values' range `[lo, hi]`: symmetric about
/// zero for a diverging field (so that white is zero), widened by 0.5 either side when empty.
pub fn display_range(map: ColorMap, lo: f64, hi: f64) -> [f64; 2] {
    if map == ColorMap::Diverging {
        let m = lo.abs().max(hi.abs()).max(1e-30);
        [-m, m]
    } else if hi > lo {
        [lo, hi]
    } else {
        [lo - 0.5, lo + 0.5]
    }
}

/// The radius (m) a particle of mass `m` and density `rho` is drawn with: half its own
/// spacing `sqrt(m / rho)`, so a lattice's discs touch.
pub fn disc_radius(m: f64, rho: f64) -> f64 {
    0.5 * (m / rho).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_middle() {
        // Viridis runs from dark purple (#440154) to yellow (#fde725); the diverging map from
        // blue through near-white to red.
        assert_eq!(ColorMap::Viridis.rgba8(0.0), [0x44, 0x01, 0x54, 255]);
        assert_eq!(ColorMap::Viridis.rgba8(1.0), [0xfd, 0xe7, 0x25, 255]);
        let [r, g, b, _] = ColorMap::Diverging.rgba8(0.0);
        assert!(b > r && b > g, "blue low end");
        let [r, g, b, _] = ColorMap::Diverging.rgba8(1.0);
        assert!(r > g && r > b, "red high end");
        let [r, g, b, _] = ColorMap::Diverging.rgba8(0.5);
        assert!(r.min(g).min(b) > 230, "white middle: {r} {g} {b}");
        assert_eq!(ColorMap::Viridis.rgba8(f32::NAN), ColorMap::Viridis.rgba8(0.0));
    }

    #[test]
    fn table_is_what_rgb_interpolates() {
        let lut = ColorMap::shader_lut();
        assert_eq!(lut.len(), ColorMap::ALL.len() * LUT_SIZE);
        for m in ColorMap::ALL {
            for i in [0, 1, 100, LUT_SIZE - 1] {
                let t = i as f32 / (LUT_SIZE - 1) as f32;
                let e = lut[m.index() as usize * LUT_SIZE + i];
                let c = m.rgb(t);
                assert!((0..3).all(|k| (c[k] - e[k]).abs() < 1e-6), "{m:?} {i}");
            }
        }
    }
}
