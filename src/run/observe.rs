//! What watches a run: the runner is `start; loop { step; observers }; finish`, and every
//! output of a run (the metrics table, probes, ParaView frames, the rerun log, the summary's
//! running totals, the command line's progress bar) is an [`Observer`]. The explorer's rerun
//! logging is the same observer.

use super::Summary;
use super::bodies::BodyLog;
use crate::scene::analytic::Analytic;
use crate::sim::Simulation;
use glam::DVec2;
use std::path::Path;

/// The state an observer sees: the simulation and the scene's analytic solution, if any.
pub struct Frame<'a> {
    /// The simulation after the step (or at the start or the end).
    pub sim: &'a Simulation,
    /// The analytic solution to compare with.
    pub analytic: Option<&'a Analytic>,
}

/// Watches a run. Every method may fail (a file that cannot be written): the run then stops
/// with that error.
pub trait Observer {
    /// Once, with the initial state, before the first step.
    fn start(&mut self, _f: &Frame) -> anyhow::Result<()> {
        Ok(())
    }
    /// After every step.
    fn step(&mut self, f: &Frame) -> anyhow::Result<()>;
    /// Once, with the final state (after the end, an instability or an interrupt).
    fn finish(&mut self, _f: &Frame) -> anyhow::Result<()> {
        Ok(())
    }
    /// Adds what this observer knows to the run's summary.
    fn report(&self, _s: &mut Summary) {}
}

/// The time (s) of the sample after one at `time` for a sampler every `every` s: the next
/// multiple of `every` (0: every step, so `time` itself). The metrics rows, the probes and the
/// front tracker share it.
pub(super) fn next_sample(time: f64, every: f64) -> f64 {
    if every > 0.0 { (time / every).floor() * every + every } else { time }
}

/// The metrics table (`--metrics FILE.csv`, the `csv` crate): a row at the start, then every
/// `output.metrics_every` seconds of simulated time, and at the end. Header and rows come from
/// one list of named columns, so they cannot drift apart. It also keeps the bodies' load
/// statistics (their windows follow the rows), which it reports to the summary.
pub struct Metrics {
    out: Option<csv::Writer<std::fs::File>>,
    wrote_header: bool,
    keys: &'static [&'static str],
    bodies: BodyLog,
    every: f64,
    next_row: f64,
    end: f64,
}

impl Metrics {
    /// Creates the file (when `path` is given) before any work is done. `every`: simulated
    /// seconds between rows (0: every step); `end`: the run's end time (s), for the tolerance of
    /// the row schedule.
    pub fn new(
        path: Option<&Path>,
        analytic: Option<&Analytic>,
        sim: &Simulation,
        every: f64,
        end: f64,
    ) -> anyhow::Result<Self> {
        let out = path
            .map(|p| csv::Writer::from_path(p).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", p.display())))
            .transpose()?;
        Ok(Metrics {
            out,
            wrote_header: false,
            keys: analytic.map_or(&[][..], |a| a.error_keys()),
            bodies: BodyLog::new(sim),
            every,
            next_row: every,
            end,
        })
    }

    /// One row: the named columns of the current state.
    fn row(&mut self, f: &Frame) -> anyhow::Result<()> {
        let sim = f.sim;
        let bodies = self.bodies.row(sim);
        let Some(w) = self.out.as_mut() else { return Ok(()) };
        let d = sim.diagnostics();
        let mut cols: Vec<(String, String)> = vec![
            ("time".into(), format!("{:.9e}", sim.time)),
            ("step".into(), sim.steps.to_string()),
            ("dt".into(), format!("{:.6e}", sim.last_dt.dt())),
            ("particles".into(), d.fluid_particles.to_string()),
            ("kinetic_energy".into(), format!("{:.9e}", d.kinetic_energy)),
            ("mass".into(), format!("{:.12e}", d.mass)),
            ("momentum_x".into(), format!("{:.9e}", d.momentum[0])),
            ("momentum_y".into(), format!("{:.9e}", d.momentum[1])),
            ("v_max".into(), format!("{:.6e}", d.v_max)),
            ("density_err_min".into(), format!("{:.6e}", d.density_err_min)),
            ("density_err_max".into(), format!("{:.6e}", d.density_err_max)),
        ];
        if !sim.params.open.is_empty() {
            cols.push(("mass_in".into(), format!("{:.12e}", sim.open_state().mass_in)));
            cols.push(("mass_out".into(), format!("{:.12e}", sim.open_state().mass_out)));
        }
        let errs = f.analytic.map(|a| a.errors(sim)).unwrap_or_default();
        for k in self.keys {
            cols.push(((*k).into(), errs.get(*k).map(|v| format!("{v:.6e}")).unwrap_or_default()));
        }
        cols.extend(bodies);
        if !self.wrote_header {
            w.write_record(cols.iter().map(|c| c.0.as_str()))?;
            self.wrote_header = true;
        }
        w.write_record(cols.iter().map(|c| c.1.as_str()))?;
        Ok(())
    }
}

impl Observer for Metrics {
    fn start(&mut self, f: &Frame) -> anyhow::Result<()> {
        self.row(f)
    }

    fn step(&mut self, f: &Frame) -> anyhow::Result<()> {
        let sim = f.sim;
        self.bodies.step(sim, sim.last_dt.dt());
        if sim.time >= self.next_row - 1e-12 * self.end {
            self.row(f)?;
            self.next_row = next_sample(sim.time, self.every);
        }
        Ok(())
    }

    fn finish(&mut self, f: &Frame) -> anyhow::Result<()> {
        self.row(f)?;
        if let Some(w) = self.out.as_mut() {
            w.flush()?;
        }
        Ok(())
    }

    fn report(&self, s: &mut Summary) {
        s.bodies = self.bodies.summaries(s.sim_time);
    }
}

/// The summary's running totals: fluid particles at the start of each step (their mean and
/// maximum) and the initial mass and momentum (their drifts).
pub struct Tally {
    fluid_steps: u64,
    steps: u64,
    /// The solver's step count at the last call (a call of `Simulation::step` may take several
    /// substeps with per-level stepping).
    sim_steps: u64,
    current: usize,
    max: usize,
    mass: [f64; 2],
    /// Mass in and out through the open boundaries, at the start and at the end.
    flux: [(f64, f64); 2],
    momentum: [DVec2; 2],
    /// With refinement: the cost model's ideal evaluations so far ([`ideal_weight`] per step),
    /// and the current layout's weight.
    ideal: f64,
    ideal_now: Option<f64>,
}

/// The rate evaluations one finest step ideally costs with per-level stepping on the current
/// layout: a fluid particle `k` levels coarser than the finest present steps with `2^k` times
/// the finest step (at most [`crate::sim::MAX_BIN`] levels apart), so counts `2^-k`. `None`
/// without refinement.
pub fn ideal_weight(sim: &crate::sim::Simulation) -> Option<f64> {
    sim.params.refine.as_ref()?;
    let per_level = sim.particles_per_level();
    let finest = per_level.iter().rposition(|&n| n > 0)?;
    Some(
        per_level
            .iter()
            .enumerate()
            .map(|(l, &n)| n as f64 / f64::from(1u32 << (finest - l).min(crate::sim::MAX_BIN as usize)))
            .sum(),
    )
}

impl Tally {
    /// Empty totals (filled from `start` and `finish`).
    pub fn new() -> Self {
        Tally {
            fluid_steps: 0,
            steps: 0,
            sim_steps: 0,
            current: 0,
            max: 0,
            mass: [0.0; 2],
            flux: [(0.0, 0.0); 2],
            momentum: [DVec2::ZERO; 2],
            ideal: 0.0,
            ideal_now: None,
        }
    }
}

impl Default for Tally {
    fn default() -> Self {
        Self::new()
    }
}

impl Observer for Tally {
    fn start(&mut self, f: &Frame) -> anyhow::Result<()> {
        let d = f.sim.diagnostics();
        self.current = f.sim.parts.fluid_count();
        self.max = self.current;
        self.sim_steps = f.sim.steps;
        self.mass = [d.mass; 2];
        let o = f.sim.open_state();
        self.flux = [(o.mass_in, o.mass_out); 2];
        self.momentum = [DVec2::from(d.momentum); 2];
        self.ideal_now = ideal_weight(f.sim);
        Ok(())
    }

    fn step(&mut self, f: &Frame) -> anyhow::Result<()> {
        // The count before this step is the one the step cost, for each of its substeps (steps
        // of the finest level: particle-steps are counted as with one global step).
        let taken = f.sim.steps - self.sim_steps;
        self.sim_steps = f.sim.steps;
        self.fluid_steps += self.current as u64 * taken;
        self.steps += taken;
        if let Some(w) = self.ideal_now {
            self.ideal += w * taken as f64;
            self.ideal_now = ideal_weight(f.sim);
        }
        self.current = f.sim.parts.fluid_count();
        self.max = self.max.max(self.current);
        Ok(())
    }

    fn finish(&mut self, f: &Frame) -> anyhow::Result<()> {
        let d = f.sim.diagnostics();
        self.mass[1] = d.mass;
        self.flux[1] = (f.sim.open_state().mass_in, f.sim.open_state().mass_out);
        self.momentum[1] = DVec2::from(d.momentum);
        self.max = self.max.max(d.fluid_particles);
        Ok(())
    }

    fn report(&self, s: &mut Summary) {
        s.particles_mean =
            if self.steps > 0 { self.fluid_steps as f64 / self.steps as f64 } else { self.current as f64 };
        s.particles_max = self.max;
        s.particle_steps_per_sec = if s.wall_secs > 0.0 { self.fluid_steps as f64 / s.wall_secs } else { 0.0 };
        let (mass_in, mass_out) = (self.flux[1].0 - self.flux[0].0, self.flux[1].1 - self.flux[0].1);
        s.mass_in = mass_in;
        s.mass_out = mass_out;
        s.mass_rel_drift = (self.mass[1] - self.mass[0] - mass_in + mass_out) / self.mass[0];
        s.momentum_abs_drift = (self.momentum[1] - self.momentum[0]).length();
        if self.ideal_now.is_some() && self.ideal > 0.0 {
            s.evaluations_ideal = Some(self.ideal.round() as u64);
            s.per_level_ceiling = Some(self.fluid_steps as f64 / self.ideal);
        }
    }
}
