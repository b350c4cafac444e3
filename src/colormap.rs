//! Colour maps shared by the explorer's shader (shaders/particles.wgsl has the same
//! polynomials) and the rerun logger: viridis for magnitudes, a blue-white-red diverging map
//! for signed fields (vorticity, pressure).

/// The colour maps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorMap {
    /// Viridis (perceptually uniform, sequential).
    #[default]
    Viridis,
    /// Blue - white - red (Moreland's cool-warm end points), for fields signed around zero.
    Diverging,
}

impl ColorMap {
    /// Index passed to the shader.
    pub fn index(self) -> u32 {
        match self {
            ColorMap::Viridis => 0,
            ColorMap::Diverging => 1,
        }
    }

    /// Colour at `t` in [0, 1] (clamped), as linear-ish sRGB components in [0, 1].
    pub fn rgb(self, t: f32) -> [f32; 3] {
        let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
        match self {
            ColorMap::Viridis => {
                // Polynomial fit to matplotlib's viridis (degree 6).
                const C: [[f32; 3]; 7] = [
                    [0.277_727_33, 0.005_407_344_5, 0.334_099_8],
                    [0.105_093_04, 1.404_613_5, 1.384_590_1],
                    [-0.330_861_83, 0.214_847_56, 0.095_095_16],
                    [-4.634_230_6, -5.799_101, -19.332_441],
                    [6.228_27, 14.179_933, 56.690_55],
                    [4.776_385, -13.745_146, -65.353_03],
                    [-5.435_456, 4.645_852_6, 26.312_435],
                ];
                let mut c = [0.0f32; 3];
                for (k, ch) in c.iter_mut().enumerate() {
                    let mut v = C[6][k];
                    for i in (0..6).rev() {
                        v = C[i][k] + t * v;
                    }
                    *ch = v.clamp(0.0, 1.0);
                }
                c
            }
            ColorMap::Diverging => {
                let blue = [0.230, 0.299, 0.754];
                let white = [0.865, 0.865, 0.865];
                let red = [0.706, 0.016, 0.150];
                let (a, b, s) = if t < 0.5 { (blue, white, t * 2.0) } else { (white, red, (t - 0.5) * 2.0) };
                [a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s, a[2] + (b[2] - a[2]) * s]
            }
        }
    }

    /// Colour at `t` as 8-bit RGBA.
    pub fn rgba8(self, t: f32) -> [u8; 4] {
        let c = self.rgb(t);
        [(c[0] * 255.0).round() as u8, (c[1] * 255.0).round() as u8, (c[2] * 255.0).round() as u8, 255]
    }
}
