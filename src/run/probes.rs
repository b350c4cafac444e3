//! Probe lines in the runner: one CSV per `[[probe]]` (`time, s, x, y, vx, vy, p, vorticity,
//! shepard`), a row per point every `every` seconds of simulated time; for a probe that
//! follows a body, the recirculation length behind it, and for a probe with a reference
//! profile, the difference of its time-mean from it (the summary's `probes`).

use super::Summary;
use super::observe::{Frame, Observer};
use crate::scene::Scene;
use crate::scene::types::{ProbeField, ProbeReference};
use crate::sim::Simulation;
use glam::DVec2;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// The summary's entry for a probe that follows a body or has a reference profile.
#[derive(Clone, Debug, Serialize)]
pub struct ProbeSummary {
    /// The probe's name.
    pub name: String,
    /// The body it follows (absent: it follows none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
    /// The recirculation behind the body (absent without a body).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub wake: Option<WakeSummary>,
    /// The comparison with the reference profile (absent without one).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceSummary>,
}

/// A body-following probe's recirculation.
#[derive(Clone, Debug, Serialize)]
pub struct WakeSummary {
    /// Distance along the probe (m) from its first point to where the window-mean streamwise
    /// velocity in the body's frame turns from reversed to downstream (linear between points):
    /// with the first point on the body's rear surface, the recirculation length L_w. 0 when
    /// the flow is nowhere reversed; null when it is reversed up to the probe's end or no
    /// sample fell in the window.
    pub recirculation_length: Option<f64>,
    /// `recirculation_length / d_ref` of the body (L_w / D).
    pub lw_over_d: Option<f64>,
    /// The most negative window-mean streamwise velocity along the probe over `u_ref` (the
    /// strength of the reversed flow; positive when there is none).
    pub reversed_min: Option<f64>,
    /// Samples in the window (one per `every`).
    pub samples: usize,
    /// The body's averaging window (s).
    pub average_from: f64,
}

/// A probe's time-mean profile against its `[probe.reference]`.
#[derive(Clone, Debug, Serialize)]
pub struct ReferenceSummary {
    /// sqrt(mean over the reference points of (mean - reference)^2) / scale, the mean profile
    /// taken linearly between the probe's points; null when no sample fell in the window or
    /// a reference point has no fluid sample on either side.
    pub reference_rms: Option<f64>,
    /// The largest |mean - reference| / scale over the reference points.
    pub reference_max: Option<f64>,
    /// The compared field (`vx`, `vy` or `p`).
    pub reference_field: ProbeField,
    /// Reference points compared.
    pub reference_points: usize,
    /// Samples in the window (one per `every`).
    pub reference_samples: usize,
    /// Start of the window (s).
    pub reference_from: f64,
    /// The reference's source, as the case gives it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_source: Option<String>,
}

/// The recirculation length of a mean streamwise velocity profile `u` at distances `s` (m):
/// where `u` first turns from negative to non-negative after being negative, interpolated
/// linearly; 0 when `u` is never negative, `None` when it is negative up to the last point.
pub fn recirculation_length(s: &[f64], u: &[f64]) -> Option<f64> {
    let Some(first) = u.iter().position(|&v| v < 0.0) else { return Some(0.0) };
    let k = (first + 1..u.len()).find(|&k| u[k] >= 0.0)?;
    let (u0, u1) = (u[k - 1], u[k]);
    Some(s[k - 1] + (s[k] - s[k - 1]) * (-u0) / (u1 - u0))
}

/// A running time-mean of one value at each point of a probe line.
struct MeanProfile {
    sum: Vec<f64>,
    /// Finite samples per point (none where no fluid reaches).
    count: Vec<u32>,
    samples: usize,
}

impl MeanProfile {
    fn new(points: usize) -> Self {
        MeanProfile { sum: vec![0.0; points], count: vec![0; points], samples: 0 }
    }

    /// Adds one sample of every point (a non-finite value, a point no fluid reaches, is left
    /// out of that point's mean).
    fn add(&mut self, values: impl Iterator<Item = f64>) {
        for ((acc, n), v) in self.sum.iter_mut().zip(&mut self.count).zip(values) {
            if v.is_finite() {
                *acc += v;
                *n += 1;
            }
        }
        self.samples += 1;
    }

    /// The mean profile: the distances `s` of the points with a sample, and their means.
    fn profile(&self, s: &[f64]) -> (Vec<f64>, Vec<f64>) {
        s.iter()
            .zip(self.sum.iter().zip(&self.count))
            .filter(|(_, (_, n))| **n > 0)
            .map(|(&s, (&v, &n))| (s, v / f64::from(n)))
            .unzip()
    }
}

/// The time-mean of `field` along a probe with a reference profile.
struct RefMean {
    cfg: ProbeReference,
    mean: MeanProfile,
}

impl RefMean {
    /// The window-mean profile against the reference: (rms, max) over `scale`, or `None` when
    /// no sample fell in the window or a reference point lies beyond the sampled points.
    fn compare(&self, s: &[f64]) -> Option<(f64, f64)> {
        let (s, mean) = self.mean.profile(s);
        let (first, last) = (*s.first()?, *s.last()?);
        let tol = 1e-9 * (last - first).abs().max(1e-300);
        let mut sq = 0.0;
        let mut max = 0.0f64;
        for [sr, vr] in &self.cfg.points {
            if *sr < first - tol || *sr > last + tol {
                return None;
            }
            let v = if s.len() == 1 {
                mean[0]
            } else {
                let k = s.partition_point(|x| x < sr).clamp(1, s.len() - 1);
                let (s0, s1) = (s[k - 1], s[k]);
                mean[k - 1] + (mean[k] - mean[k - 1]) * ((sr - s0) / (s1 - s0)).clamp(0.0, 1.0)
            };
            let d = (v - vr) / self.cfg.scale;
            sq += d * d;
            max = max.max(d.abs());
        }
        Some(((sq / self.cfg.points.len() as f64).sqrt(), max))
    }
}

struct Probe {
    points: Vec<DVec2>,
    /// Distance of each point from the first (m).
    s: Vec<f64>,
    /// Index in `Probes::bodies` of the body the line follows.
    body: Option<usize>,
    every: f64,
    next: f64,
    name: String,
    /// The CSV (with `--probes DIR`).
    out: Option<std::io::BufWriter<std::fs::File>>,
    /// A body-following probe's running mean of the streamwise body-frame velocity.
    wake: Option<MeanProfile>,
    reference: Option<RefMean>,
}

/// The scene's probes and their files.
pub(super) struct Probes {
    probes: Vec<Probe>,
    /// The scene's bodies: the group a probe follows, its wake's frame and reference values.
    bodies: Vec<crate::sim::forces::BodyParams>,
}

impl Probes {
    /// Creates `DIR/NAME.csv` for every probe (and `DIR`), before any work is done. Without a
    /// directory only the probes that follow a body or have a reference are sampled, for the
    /// summary.
    pub(super) fn new(dir: Option<&Path>, scene: &Scene) -> anyhow::Result<Self> {
        if let Some(dir) = dir {
            std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
        }
        let mut probes = Vec::new();
        for p in &scene.probes {
            let body = p.body.as_deref().and_then(|n| scene.bodies.iter().position(|b| b.name == n));
            let out = match dir {
                Some(dir) => {
                    let path = dir.join(format!("{}.csv", p.name));
                    let f = std::fs::File::create(&path)
                        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", path.display()))?;
                    let mut out = std::io::BufWriter::new(f);
                    writeln!(out, "time,s,x,y,vx,vy,p,vorticity,shepard")?;
                    Some(out)
                }
                None if body.is_some() || p.reference.is_some() => None,
                None => continue,
            };
            let points: Vec<DVec2> = p.points().into_iter().map(DVec2::from).collect();
            let s = points.iter().map(|x| x.distance(points[0])).collect();
            probes.push(Probe {
                wake: body.map(|_| MeanProfile::new(points.len())),
                reference: p.reference.clone().map(|cfg| RefMean { cfg, mean: MeanProfile::new(points.len()) }),
                points,
                s,
                body,
                every: p.every.unwrap_or(scene.output.metrics_every),
                next: 0.0,
                name: p.name.clone(),
                out,
            });
        }
        Ok(Probes { probes, bodies: scene.body_params() })
    }

    /// Samples the probes that are due at `sim.time` (all of them with `force`), in one pass
    /// of [`Simulation::sample`] (it computes the vorticity of every particle once).
    fn sample(&mut self, sim: &Simulation, force: bool) -> anyhow::Result<()> {
        let due = |p: &Probe| force || sim.time >= p.next - 1e-12 * p.every.max(1e-300);
        if !self.probes.iter().any(due) {
            return Ok(());
        }
        let mut pts: Vec<DVec2> = Vec::new();
        for p in self.probes.iter().filter(|p| due(p)) {
            let group = p.body.map(|k| self.bodies[k].group as usize);
            let shift = group.and_then(|g| sim.rigid().get(g)).map_or(DVec2::ZERO, |r| r.travel);
            pts.extend(p.points.iter().map(|x| sim.params.domain.wrap(*x + shift)));
        }
        let samples = sim.sample(&pts);
        let mut at = 0;
        for p in self.probes.iter_mut().filter(|p| due(p)) {
            let n = p.points.len();
            let (pts, samples) = (&pts[at..at + n], &samples[at..at + n]);
            at += n;
            if let Some(out) = &mut p.out {
                for ((x, s), q) in pts.iter().zip(&p.s).zip(samples) {
                    writeln!(
                        out,
                        "{:.9e},{s:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.4}",
                        sim.time, x.x, x.y, q.v.x, q.v.y, q.p, q.vorticity, q.shepard
                    )?;
                }
            }
            if let Some(w) = &mut p.wake
                && let Some(b) = p.body.map(|k| &self.bodies[k])
                && sim.time >= b.average_from - 1e-12
            {
                // The body's translation velocity: the frame the probe moves in.
                let vb = sim
                    .params
                    .motions
                    .get(b.group as usize)
                    .and_then(|m| m.as_ref())
                    .map_or(DVec2::ZERO, |m| m.velocity_at(sim.time, DVec2::ZERO));
                w.add(samples.iter().map(|q| (q.v - vb).dot(b.stream)));
            }
            if let Some(r) = &mut p.reference
                && sim.time >= r.cfg.from - 1e-12
            {
                let field = r.cfg.field;
                r.mean.add(samples.iter().map(|q| match field {
                    ProbeField::Vx => q.v.x,
                    ProbeField::Vy => q.v.y,
                    ProbeField::P => q.p,
                }));
            }
            p.next = super::observe::next_sample(sim.time, p.every);
        }
        Ok(())
    }
}

impl Observer for Probes {
    fn start(&mut self, f: &Frame) -> anyhow::Result<()> {
        self.sample(f.sim, true)
    }

    fn step(&mut self, f: &Frame) -> anyhow::Result<()> {
        self.sample(f.sim, false)
    }

    /// Flushes the files.
    fn finish(&mut self, _f: &Frame) -> anyhow::Result<()> {
        for out in self.probes.iter_mut().filter_map(|p| p.out.as_mut()) {
            out.flush()?;
        }
        Ok(())
    }

    fn report(&self, summary: &mut Summary) {
        for p in &self.probes {
            if p.wake.is_none() && p.reference.is_none() {
                continue;
            }
            let body = p.body.map(|k| &self.bodies[k]);
            let wake = p.wake.as_ref().zip(body).map(|(w, b)| {
                // Points no fluid reached are left out of the profile.
                let (s, mean) = w.profile(&p.s);
                let length = (!mean.is_empty()).then(|| recirculation_length(&s, &mean)).flatten();
                WakeSummary {
                    recirculation_length: length,
                    lw_over_d: length.map(|l| l / b.d_ref),
                    reversed_min: (!mean.is_empty())
                        .then(|| mean.iter().copied().fold(f64::INFINITY, f64::min) / b.u_ref),
                    samples: w.samples,
                    average_from: b.average_from,
                }
            });
            let reference = p.reference.as_ref().map(|r| {
                let cmp = r.compare(&p.s);
                ReferenceSummary {
                    reference_rms: cmp.map(|c| c.0),
                    reference_max: cmp.map(|c| c.1),
                    reference_field: r.cfg.field,
                    reference_points: r.cfg.points.len(),
                    reference_samples: r.mean.samples,
                    reference_from: r.cfg.from,
                    reference_source: r.cfg.source.clone(),
                }
            });
            summary.probes.push(ProbeSummary {
                name: p.name.clone(),
                body: body.map(|b| b.name.clone()),
                wake,
                reference,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{MeanProfile, RefMean, recirculation_length};
    use crate::scene::types::{ProbeField, ProbeReference};

    #[test]
    fn a_reference_is_compared_with_the_mean_profile_between_points() {
        // Two samples averaging to 0, 1, 2 at s = 0, 0.5, 1; the reference at s = 0.25 (mean 0.5,
        // equal) and 0.75 (mean 1.5 against 2): differences 0 and -0.5, over the scale 2.
        let cfg = ProbeReference {
            field: ProbeField::Vx,
            points: vec![[0.25, 0.5], [0.75, 2.0]],
            scale: 2.0,
            from: 0.0,
            source: None,
        };
        let r = RefMean { cfg, mean: MeanProfile { sum: vec![0.0, 2.0, 4.0], count: vec![2, 2, 2], samples: 2 } };
        let (rms, max) = r.compare(&[0.0, 0.5, 1.0]).unwrap();
        assert!((rms - (0.0625f64 / 2.0).sqrt()).abs() < 1e-15, "{rms}");
        assert!((max - 0.25).abs() < 1e-15, "{max}");
        // A point no fluid reached is left out, and a reference point beyond the sampled ones
        // has no value: no comparison.
        let cfg = ProbeReference { points: vec![[0.9, 0.0]], ..r.cfg.clone() };
        let r = RefMean { cfg, mean: MeanProfile { sum: vec![0.0, 2.0, 0.0], count: vec![2, 2, 0], samples: 2 } };
        assert_eq!(r.compare(&[0.0, 0.5, 1.0]), None);
        // No sample in the window: none either.
        let r = RefMean { mean: MeanProfile::new(3), ..r };
        assert_eq!(r.compare(&[0.0, 0.5, 1.0]), None);
    }

    #[test]
    fn the_recirculation_ends_where_the_reversed_flow_does() {
        let s = [0.0, 0.1, 0.2, 0.3, 0.4];
        // Reversed from the wall on, turning downstream between 0.2 and 0.3 (a quarter of the way).
        assert!((recirculation_length(&s, &[0.0, -0.3, -0.1, 0.3, 0.6]).unwrap() - 0.225).abs() < 1e-12);
        assert_eq!(recirculation_length(&s, &[0.0, 0.1, 0.2, 0.3, 0.4]), Some(0.0), "no bubble");
        assert_eq!(recirculation_length(&s, &[0.0, -0.1, -0.2, -0.1, -0.05]), None, "longer than the probe");
    }
}
