//! Probe lines in the runner: one CSV per `[[probe]]` (`time, s, x, y, vx, vy, p, vorticity,
//! shepard`), a row per point every `every` seconds of simulated time.

use super::observe::{Frame, Observer};
use crate::scene::Scene;
use crate::sim::Simulation;
use glam::DVec2;
use std::io::Write;
use std::path::Path;

struct Probe {
    points: Vec<DVec2>,
    /// Distance of each point from the first (m).
    s: Vec<f64>,
    group: Option<usize>,
    every: f64,
    next: f64,
    out: std::io::BufWriter<std::fs::File>,
}

/// The scene's probes and their files.
pub(super) struct Probes {
    probes: Vec<Probe>,
}

impl Probes {
    /// Creates `DIR/NAME.csv` for every probe (and `DIR`), before any work is done.
    pub(super) fn new(dir: Option<&Path>, scene: &Scene) -> anyhow::Result<Self> {
        let Some(dir) = dir else { return Ok(Probes { probes: Vec::new() }) };
        std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
        let mut probes = Vec::new();
        for p in &scene.probes {
            let path = dir.join(format!("{}.csv", p.name));
            let f =
                std::fs::File::create(&path).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", path.display()))?;
            let mut out = std::io::BufWriter::new(f);
            writeln!(out, "time,s,x,y,vx,vy,p,vorticity,shepard")?;
            let points: Vec<DVec2> = p.points().into_iter().map(DVec2::from).collect();
            let s = points.iter().map(|x| x.distance(points[0])).collect();
            probes.push(Probe {
                points,
                s,
                group: p.body.as_deref().and_then(|n| scene.body_group(n)),
                every: p.every.unwrap_or(scene.output.metrics_every),
                next: 0.0,
                out,
            });
        }
        Ok(Probes { probes })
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
            let shift = p.group.and_then(|g| sim.rigid.get(g)).map_or(DVec2::ZERO, |r| r.travel);
            pts.extend(p.points.iter().map(|x| sim.params.domain.wrap(*x + shift)));
        }
        let samples = sim.sample(&pts);
        let mut at = 0;
        for p in self.probes.iter_mut().filter(|p| due(p)) {
            let n = p.points.len();
            let (pts, samples) = (&pts[at..at + n], &samples[at..at + n]);
            at += n;
            for ((x, s), q) in pts.iter().zip(&p.s).zip(samples) {
                writeln!(
                    p.out,
                    "{:.9e},{s:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.4}",
                    sim.time, x.x, x.y, q.v.x, q.v.y, q.p, q.vorticity, q.shepard
                )?;
            }
            p.next = if p.every > 0.0 { (sim.time / p.every).floor() * p.every + p.every } else { sim.time };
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
        for p in &mut self.probes {
            p.out.flush()?;
        }
        Ok(())
    }
}
