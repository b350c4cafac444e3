//! The headless runner behind `vrsph run`: steps a scene to its end, writes the metrics time
//! series and the JSON summary, and stops cleanly on instability or Ctrl-C.

mod bodies;
mod probes;

pub use bodies::{BodySummary, dominant_frequency};

use crate::scene::SceneSource;
use crate::scene::analytic::Analytic;
use crate::sim::{SimError, Simulation, StageTimes};
use glam::DVec2;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// How to run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Simulated end time (s); default: the scene's `time.end`.
    pub until: Option<f64>,
    /// Number of steps instead of an end time.
    pub steps: Option<u64>,
    /// Solver threads (0: all cores).
    pub threads: usize,
    /// Where to write the JSON summary.
    pub summary: Option<PathBuf>,
    /// Where to write the metrics CSV.
    pub metrics: Option<PathBuf>,
    /// Show a progress bar (only on a terminal).
    pub progress: bool,
    /// Set to stop the run early (Ctrl-C); the summary still gets written.
    pub stop: Option<Arc<AtomicBool>>,
    /// Log to rerun (feature `rerun`).
    pub rerun: Option<crate::log::RerunTarget>,
    /// Log one rerun frame every this many steps (0 counts as 1).
    pub rerun_every: u64,
    /// The field that colours the logged particles (default `speed`).
    pub rerun_field: Option<String>,
    /// Particle budget for refinement (splits beyond it are refused and counted); None: none.
    pub max_particles: Option<u64>,
    /// Write each `[[probe]]` to `DIR/NAME.csv`.
    pub probes: Option<PathBuf>,
    /// Write ParaView frames (`.vtu`) and `run.pvd` to this directory.
    pub vtk: Option<PathBuf>,
    /// A ParaView frame every this many steps (0 counts as 1), and at the end.
    pub vtk_every: u64,
}

/// The JSON summary of a run (every key is documented in the README).
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Case name.
    pub case: String,
    /// Fluid particles at the end.
    pub particles: usize,
    /// Wall particles.
    pub wall_particles: usize,
    /// Fluid particles per step, averaged over the steps taken (the count at the start when
    /// no step was taken): with `steps`, the cost of a run whose count changes.
    pub particles_mean: f64,
    /// The most fluid particles at the start of any step or at the end.
    pub particles_max: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached (s).
    pub sim_time: f64,
    /// Wall-clock time of the stepping loop (s).
    pub wall_secs: f64,
    /// Fluid particle-steps per wall-clock second.
    pub particle_steps_per_sec: f64,
    /// Directed fluid neighbour-list entries visited per wall-clock second by the rate pass
    /// (the lists include the Verlet skin).
    pub interactions_per_sec: f64,
    /// Solver threads.
    pub threads: usize,
    /// (M_end - M_0) / M_0 for the fluid mass.
    pub mass_rel_drift: f64,
    /// |P_end - P_0| of the fluid momentum (kg m/s per m).
    pub momentum_abs_drift: f64,
    /// Kinetic energy at the end (J/m).
    pub kinetic_energy: f64,
    /// Range of rho/rho0 - 1 at the end.
    pub density_err_range: [f64; 2],
    /// The last time step (s).
    pub dt_last: f64,
    /// False when the run stopped on an instability.
    pub stable: bool,
    /// True when the run was stopped early by the user.
    pub interrupted: bool,
    /// The instability diagnostic, or null.
    pub error: Option<String>,
    /// Analytic error norms at the end (cases with an analytic solution).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub errors: Option<BTreeMap<String, f64>>,
    /// Seconds spent in each stage.
    pub stage_secs: StageTimes,
    /// Frames logged to rerun, when logging.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rerun_frames: Option<u64>,
    /// ParaView frames written, with `--vtk`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vtk_frames: Option<usize>,
    /// Splitting and coalescing, when the scene refines.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refinement: Option<RefinementSummary>,
    /// Each body's load over its averaging window, when the scene has bodies.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<BodySummary>,
}

/// The `refinement` object of the summary.
#[derive(Clone, Debug, Serialize)]
pub struct RefinementSummary {
    /// Mothers split over the run.
    pub splits: u64,
    /// Pairs merged over the run.
    pub merges: u64,
    /// Splits not made over the run because they would have exceeded the particle budget
    /// (`--max-particles`).
    pub splits_refused: u64,
    /// Fluid particles per refinement level at the end (index = level).
    pub particles_per_level: Vec<usize>,
}

impl RefinementSummary {
    /// The summary of a run's refinement totals and its particles per level at the end.
    pub fn new(total: &crate::sim::refinement::RefineCounts, particles_per_level: Vec<usize>) -> Self {
        RefinementSummary {
            splits: total.splits,
            merges: total.merges,
            splits_refused: total.refused,
            particles_per_level,
        }
    }
}

/// The result of a run: the summary and the simulation in its final state.
pub struct RunOutcome {
    /// The summary (also written to `--summary`).
    pub summary: Summary,
    /// The final simulation.
    pub sim: Simulation,
}

struct Metrics {
    out: Option<std::io::BufWriter<std::fs::File>>,
    keys: &'static [&'static str],
    bodies: bodies::BodyLog,
}

impl Metrics {
    fn new(path: Option<&PathBuf>, analytic: Option<&Analytic>, sim: &Simulation) -> anyhow::Result<Self> {
        let bodies = bodies::BodyLog::new(sim);
        let keys = analytic.map_or(&[][..], |a| a.error_keys());
        let out = match path {
            Some(p) => {
                let mut w = std::io::BufWriter::new(
                    std::fs::File::create(p).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", p.display()))?,
                );
                write!(
                    w,
                    "time,step,dt,particles,kinetic_energy,mass,momentum_x,momentum_y,v_max,density_err_min,density_err_max"
                )?;
                for k in keys {
                    write!(w, ",{k}")?;
                }
                writeln!(w, "{}", bodies.header())?;
                Some(w)
            }
            None => None,
        };
        Ok(Metrics { out, keys, bodies })
    }

    fn row(&mut self, sim: &Simulation, analytic: Option<&Analytic>) -> anyhow::Result<()> {
        let body_cols = self.bodies.row(sim);
        let Some(w) = self.out.as_mut() else { return Ok(()) };
        let d = sim.diagnostics();
        write!(
            w,
            "{:.9e},{},{:.6e},{},{:.9e},{:.12e},{:.9e},{:.9e},{:.6e},{:.6e},{:.6e}",
            sim.time,
            sim.steps,
            sim.last_dt.dt(),
            d.fluid_particles,
            d.kinetic_energy,
            d.mass,
            d.momentum[0],
            d.momentum[1],
            d.v_max,
            d.density_err_min,
            d.density_err_max
        )?;
        let errs = analytic.map(|a| a.errors(sim)).unwrap_or_default();
        for k in self.keys {
            match errs.get(*k) {
                Some(v) => write!(w, ",{v:.6e}")?,
                None => write!(w, ",")?,
            }
        }
        writeln!(w, "{body_cols}")?;
        Ok(())
    }
}

/// Runs a validated scene.
pub fn run(src: &SceneSource, opts: &RunOptions) -> anyhow::Result<RunOutcome> {
    // The summary is written at the end: make sure it can be, before any work is done.
    if let Some(p) = &opts.summary {
        std::fs::File::create(p).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", p.display()))?;
    }
    let scene = &src.scene;
    let analytic = scene.analytic();
    let mut probes = probes::Probes::new(opts.probes.as_deref(), scene)?;
    let mut vtk = opts.vtk.as_deref().map(|d| crate::log::vtk::VtkWriter::new(d, opts.vtk_every)).transpose()?;
    let mut sim = scene.build(opts.threads);
    let mut metrics = Metrics::new(opts.metrics.as_ref(), analytic.as_ref(), &sim)?;
    probes.sample(&sim, true)?;
    if let Some(v) = vtk.as_mut() {
        v.frame(&sim, true)?;
    }
    if let Some(max) = opts.max_particles {
        sim.set_particle_budget(usize::try_from(max).unwrap_or(usize::MAX));
    }
    let d0 = sim.diagnostics();
    let end = opts.until.unwrap_or(scene.time.end);
    metrics.row(&sim, analytic.as_ref())?;
    let every = scene.output.metrics_every;
    let mut next_row = every;

    let bar = if opts.progress {
        let b = match opts.steps {
            Some(n) => indicatif::ProgressBar::new(n),
            None => indicatif::ProgressBar::new(1000),
        };
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% {msg} [{elapsed_precise} < {eta_precise}]")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };

    sim.interactions = 0;
    #[cfg(feature = "rerun")]
    let mut logger = match &opts.rerun {
        Some(t) => {
            let mut l = crate::log::rerun::RerunLogger::new(
                t,
                opts.rerun_every,
                opts.rerun_field.as_deref().unwrap_or("speed"),
            )?;
            l.log_static(src, &sim)?;
            l.log_frame(&sim, analytic.as_ref(), true)?;
            Some(l)
        }
        None => None,
    };
    #[cfg(not(feature = "rerun"))]
    if opts.rerun.is_some() {
        anyhow::bail!(crate::log::NOT_BUILT);
    }
    let start = Instant::now();
    let mut error: Option<SimError> = None;
    let mut interrupted = false;
    let mut fluid_steps: u64 = 0;
    let mut particles_max = sim.parts.fluid_count();
    loop {
        let done = match opts.steps {
            Some(n) => sim.steps >= n,
            None => sim.time >= end,
        };
        if done {
            break;
        }
        if opts.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)) {
            interrupted = true;
            break;
        }
        let n_fluid = sim.parts.fluid_count();
        particles_max = particles_max.max(n_fluid);
        let r = sim.step();
        fluid_steps += n_fluid as u64;
        if let Err(e) = r {
            error = Some(e);
            break;
        }
        metrics.bodies.step(&sim, sim.last_dt.dt());
        probes.sample(&sim, false)?;
        if let Some(v) = vtk.as_mut() {
            v.frame(&sim, false)?;
        }
        #[cfg(feature = "rerun")]
        if let Some(l) = logger.as_mut() {
            l.log_frame(&sim, analytic.as_ref(), false)?;
        }
        if sim.time >= next_row - 1e-12 * end {
            metrics.row(&sim, analytic.as_ref())?;
            next_row = if every > 0.0 { (sim.time / every).floor() * every + every } else { sim.time };
        }
        if let Some(b) = bar.as_ref().filter(|_| sim.steps.is_multiple_of(20)) {
            {
                match opts.steps {
                    Some(_) => b.set_position(sim.steps),
                    None => b.set_position(((sim.time / end) * 1000.0).min(1000.0) as u64),
                }
                b.set_message(format!("t = {:.4e} s, step {}, dt {:.2e} s", sim.time, sim.steps, sim.last_dt.dt()));
            }
        }
    }
    let wall = start.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    metrics.row(&sim, analytic.as_ref())?;
    #[cfg(feature = "rerun")]
    let rerun_frames = match logger {
        Some(mut l) => {
            if !sim.steps.is_multiple_of(opts.rerun_every.max(1)) {
                l.log_frame(&sim, analytic.as_ref(), true)?;
            }
            let n = l.frames();
            l.finish()?;
            Some(n)
        }
        None => None,
    };
    #[cfg(not(feature = "rerun"))]
    let rerun_frames: Option<u64> = None;
    if let Some(w) = metrics.out.as_mut() {
        w.flush()?;
    }
    probes.finish()?;
    if let Some(v) = vtk.as_mut() {
        v.frame(&sim, true)?;
    }

    let d = sim.diagnostics();
    // A run whose own totals are not finite did not produce a result, whatever the step said.
    let error_text = error.map(|e| e.to_string()).or_else(|| {
        let totals = [("sim_time", sim.time), ("fluid mass", d.mass), ("kinetic_energy", d.kinetic_energy)];
        totals.iter().find(|(_, v)| !v.is_finite()).map(|(k, v)| {
            format!("the run's {k} is not finite ({v}) at step {} ({} fluid particles)", sim.steps, d.fluid_particles)
        })
    });
    let stable = error_text.is_none();
    let summary = Summary {
        case: scene.name.clone(),
        particles: d.fluid_particles,
        wall_particles: sim.parts.len() - d.fluid_particles,
        particles_mean: if sim.steps > 0 && fluid_steps > 0 {
            fluid_steps as f64 / sim.steps as f64
        } else {
            d0.fluid_particles as f64
        },
        particles_max: particles_max.max(d.fluid_particles),
        steps: sim.steps,
        sim_time: sim.time,
        wall_secs: wall,
        particle_steps_per_sec: if wall > 0.0 { fluid_steps as f64 / wall } else { 0.0 },
        interactions_per_sec: if wall > 0.0 { sim.interactions as f64 / wall } else { 0.0 },
        threads: sim.threads(),
        mass_rel_drift: (d.mass - d0.mass) / d0.mass,
        momentum_abs_drift: (DVec2::from(d.momentum) - DVec2::from(d0.momentum)).length(),
        kinetic_energy: d.kinetic_energy,
        density_err_range: [d.density_err_min, d.density_err_max],
        dt_last: sim.last_dt.dt(),
        stable,
        interrupted,
        error: error_text,
        errors: analytic.as_ref().filter(|_| stable).map(|a| a.errors(&sim)),
        stage_secs: sim.total_times,
        rerun_frames,
        vtk_frames: vtk.as_ref().map(|v| v.frames()),
        refinement: sim
            .params
            .refine
            .as_ref()
            .map(|_| RefinementSummary::new(&sim.total_refine, sim.particles_per_level())),
        bodies: metrics.bodies.summaries(sim.time),
    };
    if let Some(p) = &opts.summary {
        let text = serde_json::to_string_pretty(&summary)?;
        std::fs::write(p, text + "\n").map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?;
    }
    Ok(RunOutcome { summary, sim })
}
