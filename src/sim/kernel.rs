//! Smoothing kernels in 2D with compact support `2h`.
//!
//! Each kernel is written as `W(r, h) = sigma / h^2 * f(q)`, `q = r / h`, so that the
//! self-contribution is `W(0, h) = sigma / h^2` (used by coalescing, method section 4).
//! The solver only ever needs `W` and the *gradient factor* `F(r, h) = (dW/dr) / r`, from which
//! `grad W(x_ij, h) = x_ij * F(r_ij, h)` (the gradient with respect to `x_i` of the kernel centred
//! on `x_j`). `F` is finite at `r = 0` for both kernels, so no division by `r` is ever needed.

use serde::{Deserialize, Serialize};

/// Ratio of support radius to smoothing length for every kernel here.
pub const SUPPORT: f64 = 2.0;

/// The kernels the scene can name (`resolution.kernel`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Wendland C2 (Wendland 1995), 2D normalisation `7 / (4 pi h^2)`. The default: no pairing
    /// instability, smooth, positive Fourier transform.
    #[default]
    WendlandC2,
    /// The M4 cubic spline (Monaghan & Lattanzio 1985), 2D normalisation `10 / (7 pi h^2)`.
    CubicSpline,
}

impl KernelKind {
    /// Names accepted in scene files, in declaration order.
    pub const NAMES: &'static [&'static str] = &["wendland_c2", "cubic_spline"];

    /// The scene-file name of this kernel.
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::WendlandC2 => "wendland_c2",
            KernelKind::CubicSpline => "cubic_spline",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "wendland_c2" => Some(KernelKind::WendlandC2),
            "cubic_spline" => Some(KernelKind::CubicSpline),
            _ => None,
        }
    }
}

/// A kernel: a cheap `Copy` value evaluated in the inner loops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kernel {
    /// Which kernel.
    pub kind: KernelKind,
    /// Dimensionless normalisation: `W(0, h) * h^2` for the cubic spline is `sigma`; for
    /// Wendland C2 also `sigma` (the polynomial is 1 at q = 0 for both).
    pub sigma: f64,
}

impl Kernel {
    /// The kernel of this kind.
    pub fn new(kind: KernelKind) -> Self {
        let sigma = match kind {
            KernelKind::WendlandC2 => 7.0 / (4.0 * std::f64::consts::PI),
            KernelKind::CubicSpline => 10.0 / (7.0 * std::f64::consts::PI),
        };
        Kernel { kind, sigma }
    }

    /// `(W(r, h), F(r, h))` together (1/m^2, 1/m^4), with one reciprocal of `h` for both instead
    /// of the four divisions of [`Kernel::w`] and [`Kernel::f`] apart: the rate pass that
    /// evaluates each pair once needs both for a shifting scene. Equal to them to round-off.
    #[inline(always)]
    pub fn w_and_f(&self, r: f64, h: f64) -> (f64, f64) {
        let ih = 1.0 / h;
        let q = r * ih;
        let ih2 = ih * ih;
        let nw = self.sigma * ih2;
        let nf = nw * ih2;
        match self.kind {
            KernelKind::WendlandC2 => {
                if q >= 2.0 {
                    (0.0, 0.0)
                } else {
                    let t = 1.0 - 0.5 * q;
                    let t2 = t * t;
                    (nw * t2 * t2 * (2.0 * q + 1.0), -5.0 * nf * t2 * t)
                }
            }
            KernelKind::CubicSpline => {
                if q >= 2.0 {
                    (0.0, 0.0)
                } else if q >= 1.0 {
                    let t = 2.0 - q;
                    (nw * 0.25 * t * t * t, -0.75 * nf * t * t / q)
                } else {
                    (nw * (1.0 - 1.5 * q * q + 0.75 * q * q * q), nf * (-3.0 + 2.25 * q))
                }
            }
        }
    }

    /// `W(r, h)` in 1/m^2. Zero for `r >= 2h`.
    #[inline(always)]
    pub fn w(&self, r: f64, h: f64) -> f64 {
        let q = r / h;
        let norm = self.sigma / (h * h);
        match self.kind {
            KernelKind::WendlandC2 => {
                if q >= 2.0 {
                    0.0
                } else {
                    let t = 1.0 - 0.5 * q;
                    let t2 = t * t;
                    norm * t2 * t2 * (2.0 * q + 1.0)
                }
            }
            KernelKind::CubicSpline => {
                if q >= 2.0 {
                    0.0
                } else if q >= 1.0 {
                    let t = 2.0 - q;
                    norm * 0.25 * t * t * t
                } else {
                    norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
                }
            }
        }
    }

    /// `F(r, h) = (dW/dr)(r, h) / r` in 1/m^4; `grad W(x_ij, h) = x_ij * F`. Non-positive, zero
    /// for `r >= 2h`, finite at `r = 0`.
    #[inline(always)]
    pub fn f(&self, r: f64, h: f64) -> f64 {
        let q = r / h;
        let norm = self.sigma / (h * h * h * h);
        match self.kind {
            KernelKind::WendlandC2 => {
                if q >= 2.0 {
                    0.0
                } else {
                    // dW/dq = -5 q (1 - q/2)^3, divided by q.
                    let t = 1.0 - 0.5 * q;
                    -5.0 * norm * t * t * t
                }
            }
            KernelKind::CubicSpline => {
                if q >= 2.0 {
                    0.0
                } else if q >= 1.0 {
                    let t = 2.0 - q;
                    -0.75 * norm * t * t / q
                } else {
                    norm * (-3.0 + 2.25 * q)
                }
            }
        }
    }

    /// `dW/dr` in 1/m^3.
    #[inline]
    pub fn dwdr(&self, r: f64, h: f64) -> f64 {
        self.f(r, h) * r
    }

    /// `W(0, h) = sigma / h^2`.
    #[inline]
    pub fn w0(&self, h: f64) -> f64 {
        self.sigma / (h * h)
    }
}

/// Interaction radius of a pair (m): a pair interacts within *either* particle's support,
/// `r < 2 max(h_i, h_j)` (method section 6). The one definition of the pair rule.
#[inline(always)]
pub fn pair_radius(hi: f64, hj: f64) -> f64 {
    SUPPORT * hi.max(hj)
}
