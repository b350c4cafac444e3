//! Prescribed rigid motion of a wall group (a moving wall or a body): a translation velocity law
//! `V(t)` and an optional constant angular velocity `omega` about the group's reference point.
//!
//! A particle of the group at `x`, with the reference point at `c(t)`, moves with
//!
//! ```text
//! v(x, t) = V(t) + omega e_z x (x - c),      a(x, t) = dV/dt - omega^2 (x - c)
//! c(t + dt) = c(t) + int_t^{t+dt} V,          the particle rotates by omega dt about c
//! ```
//!
//! The displacement over a step is exact for the constant and piecewise-linear (table) laws, a
//! table's pieces integrated one by one, and the 3-point Gauss-Legendre quadrature of `V` for
//! the smooth ones (error of order `dt^7 V^(6)`). The acceleration enters the wall's
//! pressure extrapolation (Adami et al. 2012, eq. 27: `g - a_w`).

use glam::DVec2;

/// SPHERIC Test 6 (the moving square, Colagrossi's data as PySPH fits it): the peak of the
/// acceleration pulse (m/s^2 per m/s of final speed).
pub const SPHERIC6_A: f64 = 2.8209512;
/// SPHERIC Test 6: time of the acceleration peak (s).
pub const SPHERIC6_T0: f64 = 0.525652151;
/// SPHERIC Test 6: width of the acceleration pulse (s).
pub const SPHERIC6_SIGMA: f64 = 0.14142151;

/// How the translation velocity `V(t)` (m/s) evolves.
#[derive(Clone, Debug, PartialEq)]
pub enum VelocityLaw {
    /// `V = velocity` at all times (the walls' `moves = true`).
    Constant(DVec2),
    /// `V = velocity sin^2(pi t / (2 ramp))` for `t < ramp`, then `velocity`: a start with
    /// continuous acceleration, zero at both ends of the ramp.
    Ramp {
        /// Final velocity (m/s).
        velocity: DVec2,
        /// Duration of the start (s), positive.
        ramp: f64,
    },
    /// Piecewise-linear velocity through `(t, V)` points with increasing `t`; constant before
    /// the first and after the last.
    Table(Vec<(f64, DVec2)>),
    /// SPHERIC Test 6: `a(t) = |U| A exp(-(t - t0)^2 / (2 sigma^2))` along `U`, integrated in
    /// closed form (`V = |U| A sigma sqrt(pi/2) [erf((t - t0)/(sigma sqrt 2)) + erf(t0/(sigma
    /// sqrt 2))]`, `V(0) = 0`). The pulse's area is `A sigma sqrt(2 pi) = 0.999998`, but it is
    /// cut at `t = 0`, 3.7 widths before its peak, so the speed levels off at `0.99990 |U|` (by `t = 1.3` s), as the fitted law does.
    Spheric6 {
        /// Final velocity (m/s); 1 m/s along x is the benchmark.
        velocity: DVec2,
    },
}

impl VelocityLaw {
    /// `V(t)` (m/s).
    pub fn velocity(&self, t: f64) -> DVec2 {
        match self {
            VelocityLaw::Constant(v) => *v,
            VelocityLaw::Ramp { velocity, ramp } => {
                if t >= *ramp {
                    *velocity
                } else if t <= 0.0 {
                    DVec2::ZERO
                } else {
                    let s = (0.5 * std::f64::consts::PI * t / ramp).sin();
                    *velocity * (s * s)
                }
            }
            VelocityLaw::Table(pts) => table_at(pts, t),
            VelocityLaw::Spheric6 { velocity } => {
                let k = SPHERIC6_SIGMA * std::f64::consts::SQRT_2;
                let u = velocity.length();
                if u == 0.0 {
                    return DVec2::ZERO;
                }
                let s = SPHERIC6_A
                    * SPHERIC6_SIGMA
                    * (0.5 * std::f64::consts::PI).sqrt()
                    * (libm::erf((t - SPHERIC6_T0) / k) + libm::erf(SPHERIC6_T0 / k));
                *velocity * s
            }
        }
    }

    /// Whether `dV/dt` can be non-zero.
    pub fn is_accelerated(&self) -> bool {
        !matches!(self, VelocityLaw::Constant(_))
    }

    /// `dV/dt` (m/s^2); at a table's corner, the slope of the segment that starts there.
    pub fn acceleration(&self, t: f64) -> DVec2 {
        match self {
            VelocityLaw::Constant(_) => DVec2::ZERO,
            VelocityLaw::Ramp { velocity, ramp } => {
                if t <= 0.0 || t >= *ramp {
                    DVec2::ZERO
                } else {
                    let w = std::f64::consts::PI / ramp;
                    // d/dt sin^2(w t / 2) = (w / 2) sin(w t)
                    *velocity * (0.5 * w * (w * t).sin())
                }
            }
            VelocityLaw::Table(pts) => {
                let k = pts.partition_point(|p| p.0 <= t);
                if k == 0 || k == pts.len() {
                    DVec2::ZERO
                } else {
                    let (a, b) = (pts[k - 1], pts[k]);
                    (b.1 - a.1) / (b.0 - a.0)
                }
            }
            VelocityLaw::Spheric6 { velocity } => {
                let z = (t - SPHERIC6_T0) / SPHERIC6_SIGMA;
                *velocity * (SPHERIC6_A * (-0.5 * z * z).exp())
            }
        }
    }
}

fn table_at(pts: &[(f64, DVec2)], t: f64) -> DVec2 {
    let Some(first) = pts.first() else { return DVec2::ZERO };
    let k = pts.partition_point(|p| p.0 <= t);
    if k == 0 {
        return first.1;
    }
    if k == pts.len() {
        return pts[k - 1].1;
    }
    let (a, b) = (pts[k - 1], pts[k]);
    a.1 + (b.1 - a.1) * ((t - a.0) / (b.0 - a.0))
}

/// The prescribed rigid motion of one wall group.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidMotion {
    /// Translation velocity law.
    pub law: VelocityLaw,
    /// Angular velocity (rad/s, counter-clockwise), about the reference point.
    pub omega: f64,
    /// The reference point at t = 0 (m): a body's centre (the rotation axis).
    pub center: DVec2,
}

impl RigidMotion {
    /// A translation at constant velocity `v` (m/s), no rotation.
    pub fn constant(v: DVec2) -> Self {
        RigidMotion { law: VelocityLaw::Constant(v), omega: 0.0, center: DVec2::ZERO }
    }

    /// Displacement of the reference point from `t` to `t + dt` (m): exact for the constant and
    /// table laws (a table's pieces are integrated one by one), 3-point Gauss-Legendre for the
    /// smooth ones.
    pub fn displacement(&self, t: f64, dt: f64) -> DVec2 {
        match &self.law {
            VelocityLaw::Constant(v) => return dt * *v,
            VelocityLaw::Table(pts) => {
                let end = t + dt;
                let mut cuts: Vec<f64> = vec![t];
                cuts.extend(pts.iter().map(|p| p.0).filter(|&c| c > t && c < end));
                cuts.push(end);
                return cuts
                    .windows(2)
                    .map(|w| 0.5 * (w[1] - w[0]) * (table_at(pts, w[0]) + table_at(pts, w[1])))
                    .sum();
            }
            _ => {}
        }
        const G: f64 = 0.774_596_669_241_483_4; // sqrt(3/5)
        let (mid, half) = (t + 0.5 * dt, 0.5 * dt);
        let f = |s: f64| self.law.velocity(mid + s * half);
        half * ((5.0 / 9.0) * (f(-G) + f(G)) + (8.0 / 9.0) * f(0.0))
    }

    /// Velocity (m/s) at `t` of the point at offset `r` (m) from the reference point.
    pub fn velocity_at(&self, t: f64, r: DVec2) -> DVec2 {
        self.law.velocity(t) + self.omega * r.perp()
    }

    /// Acceleration (m/s^2) at `t` of the point at offset `r` from the reference point.
    pub fn acceleration_at(&self, t: f64, r: DVec2) -> DVec2 {
        self.law.acceleration(t) - self.omega * self.omega * r
    }
}

/// A moving group's reference point and its rotation angle since the start, advanced each step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RigidState {
    /// Reference point (m): the body's centre (wrapped into the domain on periodic axes).
    pub center: DVec2,
    /// Rotation since the start (rad).
    pub angle: f64,
    /// Displacement of the reference point since the start (m), not wrapped.
    pub travel: DVec2,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spheric6_reaches_its_speed_and_matches_its_acceleration() {
        let law = VelocityLaw::Spheric6 { velocity: DVec2::X };
        assert!(law.velocity(0.0).length() < 1e-12);
        let k = SPHERIC6_SIGMA * std::f64::consts::SQRT_2;
        let end =
            SPHERIC6_A * SPHERIC6_SIGMA * (0.5 * std::f64::consts::PI).sqrt() * (1.0 + libm::erf(SPHERIC6_T0 / k));
        assert!((law.velocity(8.0).x - end).abs() < 1e-12, "{}", law.velocity(8.0).x);
        assert!((end - 0.99990).abs() < 1e-5, "{end}");
        // dV/dt by central differences against the closed form.
        for t in [0.2, 0.5, 0.53, 0.9] {
            let e = 1e-5;
            let fd = (law.velocity(t + e) - law.velocity(t - e)) / (2.0 * e);
            assert!((fd - law.acceleration(t)).length() < 1e-7, "t = {t}");
        }
    }

    #[test]
    fn displacement_integrates_the_velocity() {
        let m = RigidMotion {
            law: VelocityLaw::Ramp { velocity: DVec2::new(2.0, 0.0), ramp: 1.0 },
            omega: 0.0,
            center: DVec2::ZERO,
        };
        // int_0^1 2 sin^2(pi t/2) dt = 1; then 2 m/s.
        let n = 1000;
        let d: DVec2 = (0..n).map(|k| m.displacement(k as f64 / n as f64, 1.0 / n as f64)).sum();
        assert!((d.x - 1.0).abs() < 1e-12, "{}", d.x);
        assert!((m.displacement(1.0, 0.5).x - 1.0).abs() < 1e-15);
        let t = VelocityLaw::Table(vec![(0.0, DVec2::ZERO), (1.0, DVec2::Y), (2.0, DVec2::Y)]);
        assert_eq!(t.velocity(0.5), DVec2::new(0.0, 0.5));
        assert_eq!(t.velocity(5.0), DVec2::Y);
        assert_eq!(t.acceleration(0.5), DVec2::Y);
        assert_eq!(t.acceleration(1.5), DVec2::ZERO);
    }
}
