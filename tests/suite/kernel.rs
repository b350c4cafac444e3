//! Kernel moments: normalisation, the gradient's first moment, consistency of F with dW/dr,
//! compact support.

use vrsph::sim::kernel::{Kernel, KernelKind};

/// Midpoint quadrature over the disk of radius 2h on an n x n grid.
fn moments(k: &Kernel, h: f64, n: usize) -> (f64, f64, f64, f64) {
    let l = 2.0 * h;
    let d = 2.0 * l / n as f64;
    let (mut m0, mut mxx, mut myy, mut mxy) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            let x = -l + (i as f64 + 0.5) * d;
            let y = -l + (j as f64 + 0.5) * d;
            let r = (x * x + y * y).sqrt();
            let f = k.f(r, h);
            m0 += k.w(r, h) * d * d;
            // -integral x_a dW/dx_b: should be delta_ab.
            mxx -= x * x * f * d * d;
            myy -= y * y * f * d * d;
            mxy -= x * y * f * d * d;
        }
    }
    (m0, mxx, myy, mxy)
}

#[test]
fn normalisation_and_gradient_moments() {
    // Analytic moments: int W = 1 and -int x_a dW/dx_b = delta_ab for every h (quadrature).
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        let k = Kernel::new(kind);
        for h in [0.01, 0.5, 2.0] {
            let (m0, mxx, myy, mxy) = moments(&k, h, 800);
            // Midpoint quadrature with 400 points per h: error ~1e-5 (kernels are C1/C2 at the
            // support edge); 1e-4 leaves room and still catches any wrong constant.
            assert!((m0 - 1.0).abs() < 1e-4, "{kind:?} h={h}: integral W = {m0}");
            assert!((mxx - 1.0).abs() < 1e-4, "{kind:?} h={h}: -int x dW/dx = {mxx}");
            assert!((myy - 1.0).abs() < 1e-4, "{kind:?} h={h}: -int y dW/dy = {myy}");
            assert!(mxy.abs() < 1e-10, "{kind:?} h={h}: off-diagonal {mxy}");
        }
    }
}

#[test]
fn gradient_factor_matches_finite_difference() {
    // Oracle: dW/dr against a central finite difference of W; F = (dW/dr)/r is never positive.
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        let k = Kernel::new(kind);
        let h = 0.7;
        for i in 1..200 {
            let r = i as f64 * 0.01 * h;
            let e = 1e-6 * h;
            let fd = (k.w(r + e, h) - k.w(r - e, h)) / (2.0 * e);
            let an = k.dwdr(r, h);
            assert!((fd - an).abs() < 1e-6 * k.w0(h) / h, "{kind:?} r/h={}: fd {fd} vs {an}", r / h);
            assert!(k.f(r, h) <= 0.0);
        }
    }
}

#[test]
fn compact_support_and_self_value() {
    // Definition: W and F vanish from r = 2h on; W(0, h) is the kernel's w0(h); F(0) is finite.
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        let k = Kernel::new(kind);
        let h = 1.3;
        assert_eq!(k.w(2.0 * h, h), 0.0);
        assert_eq!(k.f(2.0 * h, h), 0.0);
        assert_eq!(k.w(2.0 * h + 1e-9, h), 0.0);
        assert!(k.w(2.0 * h - 1e-6, h) >= 0.0);
        assert!((k.w(0.0, h) - k.w0(h)).abs() < 1e-15);
        assert!(k.f(0.0, h).is_finite());
    }
}

/// `Kernel::w_and_f` (one reciprocal of h for both, the pair-once pass's) against `w` and `f`
/// apart: the same values to round-off, 1e-14 of the kernel's peak, over the whole support and
/// beyond it (zero there), for both kernels and three smoothing lengths.
#[test]
fn w_and_f_together_equal_w_and_f_apart() {
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        let k = Kernel::new(kind);
        for h in [0.013, 0.5, 2.0] {
            let (w0, f0) = (k.w(0.0, h), k.f(1e-9 * h, h).abs());
            for n in 0..=220 {
                let r = h * n as f64 / 100.0;
                let (w, f) = k.w_and_f(r, h);
                assert!((w - k.w(r, h)).abs() <= 1e-14 * w0, "{kind:?} h {h} r {r}: W {w} against {}", k.w(r, h));
                assert!((f - k.f(r, h)).abs() <= 1e-14 * f0, "{kind:?} h {h} r {r}: F {f} against {}", k.f(r, h));
                if r >= 2.0 * h {
                    assert_eq!((w, f), (0.0, 0.0));
                }
            }
        }
    }
}
