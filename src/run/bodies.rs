//! Body loads in the runner: interval means for the metrics rows and the summary's averages,
//! fluctuation, lift amplitude and Strouhal number over each body's averaging window.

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
    /// Since the last row: integral of F dt (N s/m) and the time covered (s).
    acc: Vec<DVec2>,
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
            let f = if self.acc_t > 0.0 {
                self.acc[k] / self.acc_t
            } else {
                sim.loads.get(k).map_or(DVec2::ZERO, |l| l.force)
            };
            let (cd, cl) = b.coefficients(f, self.rho0);
            let n = &b.name;
            s.push((format!("body.{n}.fx"), format!("{:.6e}", f.x)));
            s.push((format!("body.{n}.fy"), format!("{:.6e}", f.y)));
            s.push((format!("body.{n}.cd"), format!("{cd:.6e}")));
            s.push((format!("body.{n}.cl"), format!("{cl:.6e}")));
            if sim.time >= b.average_from - 1e-12 && self.acc_t > 0.0 {
                self.rows[k].push((sim.time, cd, cl));
            }
            self.acc[k] = DVec2::ZERO;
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
                let strouhal = cl_amplitude
                    .filter(|&a| a >= 0.01)
                    .and_then(|_| dominant_frequency(rows))
                    .map(|f| f * b.d_ref / b.u_ref);
                BodySummary {
                    name: b.name.clone(),
                    cd_mean,
                    cd_rms,
                    cl_mean: mean.map(|m| m.y),
                    cl_amplitude,
                    cd_max,
                    cl_max: (!rows.is_empty()).then_some(hi),
                    strouhal,
                    average_from: b.average_from,
                    average_to: end,
                }
            })
            .collect()
    }
}

/// The dominant frequency (Hz) of the third column of `rows` (times may be unevenly spaced):
/// the peak of the discrete-time Fourier transform of the mean-removed signal, searched from two
/// periods per window to the rows' Nyquist frequency on a grid ten times finer than `1/T`.
/// `None` with fewer than 8 rows, when the peak lies below two periods per window, or when the
/// sinusoid at the peak has less than half the signal's half peak-to-peak (noise, not an
/// oscillation).
pub fn dominant_frequency(rows: &[(f64, f64, f64)]) -> Option<f64> {
    if rows.len() < 8 {
        return None;
    }
    let t0 = rows[0].0;
    let span = rows[rows.len() - 1].0 - t0;
    if span <= 0.0 {
        return None;
    }
    let mean = rows.iter().map(|r| r.2).sum::<f64>() / rows.len() as f64;
    let nyquist = 0.5 * (rows.len() - 1) as f64 / span;
    let power = |f: f64| {
        let w = 2.0 * std::f64::consts::PI * f;
        let (mut c, mut s) = (0.0, 0.0);
        for r in rows {
            let ph = w * (r.0 - t0);
            c += (r.2 - mean) * ph.cos();
            s += (r.2 - mean) * ph.sin();
        }
        c * c + s * s
    };
    let df = 0.1 / span;
    let n = ((nyquist - 0.5 / span) / df).floor().max(0.0) as usize;
    let (mut best, mut best_p) = (0.0, -1.0);
    for i in 0..=n {
        let f = 0.5 / span + i as f64 * df;
        let p = power(f);
        if p > best_p {
            best = f;
            best_p = p;
        }
    }
    // The best-fitting sinusoid's amplitude (2 |X(f)| / N for even sampling) must carry at least
    // half the signal's half peak-to-peak: a periodic signal, not noise with a peak somewhere.
    let (lo, hi) = rows.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| (a.0.min(r.2), a.1.max(r.2)));
    let fitted = 2.0 * best_p.sqrt() / rows.len() as f64;
    (best * span >= 2.0 && fitted >= 0.25 * (hi - lo)).then_some(best)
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
}
