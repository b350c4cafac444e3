//! Body loads in the runner: interval means for the metrics rows and the summary's averages,
//! fluctuation, lift amplitude and Strouhal number over each body's averaging window.

pub use crate::numerics::dominant_frequency;
use crate::sim::Simulation;
use crate::sim::forces::BodyParams;
use glam::DVec2;
use serde::Serialize;

/// The summary of one body's load over its averaging window.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BodySummary {
    /// The body's name.
    pub name: String,
    /// Time mean of the drag coefficient over the window.
    pub cd_mean: Option<f64>,
    /// Root mean square of `C_D - cd_mean` over the window's metrics rows (the fluctuation).
    pub cd_rms: Option<f64>,
    /// Time mean of the lift coefficient over the window.
    pub cl_mean: Option<f64>,
    /// Half the peak-to-peak of `C_L` over the window's metrics rows.
    pub cl_amplitude: Option<f64>,
    /// The largest `C_D` of the window's metrics rows (each an interval mean over
    /// `output.metrics_every`; Schafer & Turek's "C_D max" of a periodic flow).
    pub cd_max: Option<f64>,
    /// The largest `C_L` of the window's metrics rows.
    pub cl_max: Option<f64>,
    /// `f d_ref / u_ref` with `f` the dominant frequency of `C_L` over the window; null when
    /// `C_L` does not oscillate (amplitude below 0.01, fewer than two periods in the window, or a
    /// spectral peak whose sinusoid has less than half the amplitude: noise).
    pub strouhal: Option<f64>,
    /// The largest `C_D` of the periodic fit: the window's rows fitted by least squares to a
    /// mean and the first four harmonics of the lift frequency (the one behind `strouhal`), its
    /// maximum over a period. The benchmark's "C_D max" of a periodic flow, without the
    /// acoustic noise of a weakly compressible run that `cd_max` keeps. Null when `strouhal` is.
    pub cd_max_fit: Option<f64>,
    /// The largest `C_L` of the same fit of `C_L` (null when `strouhal` is).
    pub cl_max_fit: Option<f64>,
    /// Half the peak-to-peak of the fitted `C_L` (null when `strouhal` is).
    pub cl_amplitude_fit: Option<f64>,
    /// Start of the window (s).
    pub average_from: f64,
    /// End of the window: the run's end (s).
    pub average_to: f64,
}

/// Per body: the load accumulated since the last metrics row, the window's integrals and the
/// row series in the window.
pub(super) struct BodyLog {
    params: Vec<BodyParams>,
    rho0: f64,
    /// Since the last row: integral of F dt (N s/m), of its viscous part, and the time
    /// covered (s).
    acc: Vec<DVec2>,
    acc_v: Vec<DVec2>,
    acc_t: f64,
    /// In the window: integral of (C_D, C_L) dt and the time covered.
    win: Vec<DVec2>,
    win_t: Vec<f64>,
    /// Rows in the window: (t, C_D, C_L) per body.
    rows: Vec<Vec<(f64, f64, f64)>>,
}

impl BodyLog {
    pub(super) fn new(sim: &Simulation) -> Self {
        let n = sim.params.bodies.len();
        BodyLog {
            params: sim.params.bodies.clone(),
            rho0: sim.params.eos.rho0,
            acc: vec![DVec2::ZERO; n],
            acc_v: vec![DVec2::ZERO; n],
            acc_t: 0.0,
            win: vec![DVec2::ZERO; n],
            win_t: vec![0.0; n],
            rows: vec![Vec::new(); n],
        }
    }

    /// After a step of length `dt` that ended at `sim.time`: the end-of-step load counts for it.
    pub(super) fn step(&mut self, sim: &Simulation, dt: f64) {
        for (k, l) in sim.loads.iter().enumerate().take(self.params.len()) {
            self.acc[k] += dt * l.force;
            self.acc_v[k] += dt * l.viscous;
            let b = &self.params[k];
            if sim.time - dt >= b.average_from - 1e-12 {
                let (cd, cl) = b.coefficients(l.force, self.rho0);
                self.win[k] += dt * DVec2::new(cd, cl);
                self.win_t[k] += dt;
            }
        }
        self.acc_t += dt;
    }

    /// A metrics row's columns, named: each body's mean force over the interval since the
    /// last row (the instantaneous load for the first row), then resets the interval.
    pub(super) fn row(&mut self, sim: &Simulation) -> Vec<(String, String)> {
        let mut s = Vec::new();
        for (k, b) in self.params.iter().enumerate() {
            let (f, fv) = if self.acc_t > 0.0 {
                (self.acc[k] / self.acc_t, self.acc_v[k] / self.acc_t)
            } else {
                sim.loads.get(k).map_or((DVec2::ZERO, DVec2::ZERO), |l| (l.force, l.viscous))
            };
            let (cd, cl) = b.coefficients(f, self.rho0);
            // The drag's parts: the viscous terms' and the rest (the pressure's).
            let cd_v = b.coefficients(fv, self.rho0).0;
            let cd_p = b.coefficients(f - fv, self.rho0).0;
            let n = &b.name;
            s.push((format!("body.{n}.fx"), format!("{:.6e}", f.x)));
            s.push((format!("body.{n}.fy"), format!("{:.6e}", f.y)));
            s.push((format!("body.{n}.cd"), format!("{cd:.6e}")));
            s.push((format!("body.{n}.cl"), format!("{cl:.6e}")));
            s.push((format!("body.{n}.cd_p"), format!("{cd_p:.6e}")));
            s.push((format!("body.{n}.cd_v"), format!("{cd_v:.6e}")));
            if sim.time >= b.average_from - 1e-12 && self.acc_t > 0.0 {
                self.rows[k].push((sim.time, cd, cl));
            }
            self.acc[k] = DVec2::ZERO;
            self.acc_v[k] = DVec2::ZERO;
        }
        self.acc_t = 0.0;
        s
    }

    /// The summaries at the end of a run.
    pub(super) fn summaries(&self, end: f64) -> Vec<BodySummary> {
        self.params
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let wt = self.win_t[k];
                let mean = (wt > 0.0).then(|| self.win[k] / wt);
                let rows = &self.rows[k];
                let cd_mean = mean.map(|m| m.x);
                let cd_rms = cd_mean
                    .filter(|_| !rows.is_empty())
                    .map(|m| (rows.iter().map(|r| (r.1 - m) * (r.1 - m)).sum::<f64>() / rows.len() as f64).sqrt());
                let (lo, hi) =
                    rows.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| (a.0.min(r.2), a.1.max(r.2)));
                let cl_amplitude = (!rows.is_empty()).then_some(0.5 * (hi - lo));
                let cd_max = rows.iter().map(|r| r.1).reduce(f64::max);
                let freq = cl_amplitude.filter(|&a| a >= 0.01).and_then(|_| dominant_frequency(rows));
                let strouhal = freq.map(|f| f * b.d_ref / b.u_ref);
                let cd_fit = freq.and_then(|f| periodic_fit(rows, |r| r.1, f, FIT_HARMONICS));
                let cl_fit = freq.and_then(|f| periodic_fit(rows, |r| r.2, f, FIT_HARMONICS));
                BodySummary {
                    name: b.name.clone(),
                    cd_mean,
                    cd_rms,
                    cl_mean: mean.map(|m| m.y),
                    cl_amplitude,
                    cd_max,
                    cl_max: (!rows.is_empty()).then_some(hi),
                    strouhal,
                    cd_max_fit: cd_fit.map(|(_, hi)| hi),
                    cl_max_fit: cl_fit.map(|(_, hi)| hi),
                    cl_amplitude_fit: cl_fit.map(|(lo, hi)| 0.5 * (hi - lo)),
                    average_from: b.average_from,
                    average_to: end,
                }
            })
            .collect()
    }
}

/// Harmonics of the lift frequency in the periodic fit: `C_L` is odd (f, 3f), `C_D` even (2f,
/// 4f); four keep both to their second term.
const FIT_HARMONICS: usize = 4;

/// The least-squares fit of `value(row)` over `rows` to `a0 + sum_k (a_k cos 2 pi k f t + b_k
/// sin 2 pi k f t)`, `k = 1..=harmonics`, and the fit's least and largest value over one period
/// (sampled at 2 000 points). `None` with fewer rows than twice the unknowns or a singular
/// system (a coefficient that is not finite).
pub fn periodic_fit(
    rows: &[(f64, f64, f64)],
    value: impl Fn(&(f64, f64, f64)) -> f64,
    f: f64,
    harmonics: usize,
) -> Option<(f64, f64)> {
    let m = 2 * harmonics + 1;
    if rows.len() < 2 * m || f.is_nan() || f <= 0.0 {
        return None;
    }
    let t0 = rows[0].0;
    let w = 2.0 * std::f64::consts::PI * f;
    let basis = |t: f64, out: &mut [f64]| {
        out[0] = 1.0;
        for k in 1..=harmonics {
            let ph = k as f64 * w * (t - t0);
            out[2 * k - 1] = ph.cos();
            out[2 * k] = ph.sin();
        }
    };
    // Normal equations A x = y, A = sum phi phi^T.
    let mut a = vec![vec![0.0; m]; m];
    let mut y = vec![0.0; m];
    let mut phi = vec![0.0; m];
    for r in rows {
        basis(r.0, &mut phi);
        let v = value(r);
        for (i, row) in a.iter_mut().enumerate() {
            y[i] += phi[i] * v;
            for (aij, pj) in row.iter_mut().zip(&phi) {
                *aij += phi[i] * pj;
            }
        }
    }
    let x = crate::numerics::solve(a, y);
    if !x.iter().all(|c| c.is_finite()) {
        return None;
    }
    let samples = 2000;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..samples {
        basis(t0 + i as f64 / (samples as f64 * f), &mut phi);
        let v: f64 = phi.iter().zip(&x).map(|(p, c)| p * c).sum();
        lo = lo.min(v);
        hi = hi.max(v);
    }
    lo.is_finite().then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_frequency_of_a_sampled_sine() {
        let rows: Vec<_> = (0..400)
            .map(|k| {
                let t = 10.0 + 0.05 * k as f64;
                (t, 0.0, 0.3 + 0.2 * (2.0 * std::f64::consts::PI * 0.83 * t + 0.4).sin())
            })
            .collect();
        let f = dominant_frequency(&rows).expect("a frequency");
        assert!((f - 0.83).abs() < 0.005, "{f}");
        let flat: Vec<_> = (0..400).map(|k| (0.05 * k as f64, 0.0, 1.0 + 1e-3 * (0.1 * k as f64).sin())).collect();
        // 0.1 rad per row, 0.32 Hz over 20 s: 6 periods, found; a slow drift of one period is not.
        assert!(dominant_frequency(&flat).is_some());
        // White noise has a highest peak somewhere, but no oscillation.
        let mut z: u64 = 7;
        let noise: Vec<_> = (0..400)
            .map(|k| {
                z = z.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (0.05 * k as f64, 0.0, (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
            })
            .collect();
        assert!(dominant_frequency(&noise).is_none());
        let slow: Vec<_> = (0..400).map(|k| (0.05 * k as f64, 0.0, (0.3 * k as f64 / 400.0).sin())).collect();
        assert!(dominant_frequency(&slow).is_none());
    }

    /// A street's loads as a weakly compressible run gives them: C_L = 1.0 sin(2 pi f t) plus a
    /// third harmonic, C_D = 3.2 + 0.03 cos(4 pi f t), each with uniform noise of +-0.1 (the
    /// acoustic noise of the 2D-2 rows). The rows' maxima overshoot by about the noise; the fit
    /// recovers the clean maxima to a few thousandths (the noise's mean over 600 rows is
    /// 0.1/sqrt(3 * 600) = 0.0024 per coefficient).
    #[test]
    fn the_periodic_fit_recovers_the_maxima_under_noise() {
        let f = 3.0;
        let mut z: u64 = 11;
        let mut noise = move || {
            z = z.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            0.2 * ((z >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        };
        let tau = 2.0 * std::f64::consts::PI;
        let rows: Vec<_> = (0..600)
            .map(|k| {
                let t = 5.0 + 0.005 * k as f64;
                let cl = (tau * f * t).sin() + 0.05 * (3.0 * tau * f * t).sin();
                let cd = 3.2 + 0.03 * (2.0 * tau * f * t).cos();
                (t, cd + noise(), cl + noise())
            })
            .collect();
        let found = dominant_frequency(&rows).expect("a frequency");
        assert!((found - f).abs() < 0.003 * f, "{found}");
        let raw_cd = rows.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
        let (_, cd_max) = periodic_fit(&rows, |r| r.1, found, FIT_HARMONICS).expect("a fit");
        let (cl_min, cl_max) = periodic_fit(&rows, |r| r.2, found, FIT_HARMONICS).expect("a fit");
        // The clean maxima: 3.23, and max of sin x + 0.05 sin 3x = 0.95 (at x = pi/2, where
        // sin 3x = -1).
        let clean_cl = (0..100_000)
            .map(|i| {
                let x = tau * i as f64 / 100_000.0;
                x.sin() + 0.05 * (3.0 * x).sin()
            })
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(raw_cd > 3.29, "the rows overshoot: {raw_cd}");
        assert!((cd_max - 3.23).abs() < 0.01, "{cd_max}");
        assert!((cl_max - clean_cl).abs() < 0.015, "{cl_max} vs {clean_cl}");
        assert!((cl_min + clean_cl).abs() < 0.015, "{cl_min}");
    }
}
