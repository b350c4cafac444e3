//! The headless runner behind `vrsph run`: steps a scene to its end, writes the metrics time
//! series and the JSON summary, and stops cleanly on instability or Ctrl-C.

mod bodies;
mod front;
mod logging;
pub mod observe;
mod outputs;
mod probes;

pub use bodies::{BodySummary, dominant_frequency};
pub use front::{FrontSummary, front_distance};
pub use logging::rerun_observer;
pub use outputs::{check_outputs, same_file};
pub use probes::{ProbeSummary, recirculation_length};

use crate::scene::SceneSource;
use crate::scene::analytic::Analytic;
use crate::sim::{SimError, Simulation, StageTimes};
use observe::{Frame, Metrics, Observer, Tally};
use serde::Serialize;
use std::collections::BTreeMap;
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

/// The JSON summary of a run (every key is documented in [`crate::reference::SUMMARY_KEYS`]).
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
    /// Neighbour-list builds (each a cell-grid and list rebuild; with the Verlet skin far
    /// fewer than `steps`): with `stage_secs.neighbours`, what the neighbour stage cost.
    pub neighbour_builds: u64,
    /// Why the lists were rebuilt (their sum is `neighbour_builds`): where the neighbour work
    /// of a refined run goes.
    pub neighbour_rebuilds: crate::sim::RebuildCauses,
    /// Simulated time reached (s).
    pub sim_time: f64,
    /// Wall-clock time of the stepping loop (s).
    pub wall_secs: f64,
    /// Fluid particle-steps per wall-clock second (steps of the finest level's `dt`, also with
    /// per-level stepping, whose saving shows here and in `evaluations`).
    pub particle_steps_per_sec: f64,
    /// Fluid particles' rate evaluations over the run: `particles_mean * steps` with one global
    /// step; with `time.multi_step = "levels"` a particle of bin k is evaluated once every
    /// 2^k steps.
    pub evaluations: u64,
    /// With refinement: the rate evaluations the cost model allows per-level stepping on the
    /// run's layouts (each fluid particle `k` levels coarser than the finest present evaluated
    /// once every `2^k` finest steps, `k` at most 3), summed over the steps; `evaluations`
    /// over this is how far a run is from that ceiling (1: at it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluations_ideal: Option<u64>,
    /// With refinement: `particles_mean * steps / evaluations_ideal`, the most per-level
    /// stepping could save in evaluations over one global step on this run's layouts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub per_level_ceiling: Option<f64>,
    /// With per-level stepping: the solver's calls (`cycles`, each one coarsest step of several
    /// substeps) and the fluid particles per bin at the end (`bins[k]` step with `dt 2^k`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub multi_step: Option<MultiStepSummary>,
    /// Directed fluid neighbour-list entries visited per wall-clock second by the rate pass
    /// (the lists include the Verlet skin).
    pub interactions_per_sec: f64,
    /// Solver threads.
    pub threads: usize,
    /// The fluid mass budget `(M_end - M_0 - mass_in + mass_out) / M_0`: round-off where
    /// nothing but the open boundaries changes the mass.
    pub mass_rel_drift: f64,
    /// Fluid mass that entered through inlets (kg/m); 0 without open boundaries.
    pub mass_in: f64,
    /// Fluid mass that left through outlets (kg/m); 0 without open boundaries.
    pub mass_out: f64,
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
    /// Each probe that follows a body or has a reference profile.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<ProbeSummary>,
    /// The surge front of `[front]`, when the scene has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front: Option<FrontSummary>,
}

/// The summary's `multi_step` block.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct MultiStepSummary {
    /// Cycles (calls of the solver's step), each one coarsest step of `2^k` substeps.
    pub cycles: u64,
    /// Fluid particles per time-step bin at the end (empty when the last cycle had one bin).
    pub bins: Vec<usize>,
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

/// Whether `t` (s) is a time a run can end at: finite and above 0. The one check behind
/// `--until`, a sweep file's `until` and [`run_with`].
pub fn is_end_time(t: f64) -> bool {
    t.is_finite() && t > 0.0
}

/// Runs a validated scene (see [`run_with`]).
pub fn run(src: &SceneSource, opts: &RunOptions) -> anyhow::Result<RunOutcome> {
    run_with(src, opts, Vec::new())
}

/// Runs a validated scene: `start; loop { step; observers }; finish`. The observers are the
/// ones `opts` asks for (metrics, probes, ParaView frames, rerun) and `extra` (the command
/// line's progress bar); the summary is made from the final state and each observer's report.
pub fn run_with(
    src: &SceneSource,
    opts: &RunOptions,
    extra: Vec<Box<dyn Observer + Send>>,
) -> anyhow::Result<RunOutcome> {
    let end = check_request(src, opts)?;
    let scene = &src.scene;
    let analytic = scene.analytic();
    let mut sim = scene.build(opts.threads);
    if let Some(max) = opts.max_particles {
        sim.set_particle_budget(usize::try_from(max).unwrap_or(usize::MAX));
    }
    let mut observers = observers_for(src, opts, &sim, analytic.as_ref(), end, extra)?;
    for o in &mut observers {
        o.start(&Frame { sim: &sim, analytic: analytic.as_ref() })?;
    }
    let (error, interrupted, wall) = step_until(&mut sim, opts, end, &mut observers, analytic.as_ref())?;
    let f = Frame { sim: &sim, analytic: analytic.as_ref() };
    for o in &mut observers {
        o.finish(&f)?;
    }
    let mut summary = summary_of(&sim, scene, analytic.as_ref(), wall, error, interrupted);
    for o in &observers {
        o.report(&mut summary);
    }
    if let Some(p) = &opts.summary {
        let text = serde_json::to_string_pretty(&summary)?;
        std::fs::write(p, text + "\n").map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?;
    }
    Ok(RunOutcome { summary, sim })
}

/// Refuses a run that cannot produce a result before any work is done (an output over the
/// scene file or over another output, no time or step count to run to, a summary file that
/// cannot be created); returns the end time (s).
fn check_request(src: &SceneSource, opts: &RunOptions) -> anyhow::Result<f64> {
    check_outputs(src, opts).map_err(anyhow::Error::msg)?;
    let end = opts.until.unwrap_or(src.scene.time.end);
    if opts.steps.is_none() && !is_end_time(end) {
        anyhow::bail!("the end time {end} s is not a finite time above 0 s: nothing to run to");
    }
    if opts.steps == Some(0) {
        anyhow::bail!("0 steps: a run takes at least 1 step");
    }
    // The summary is written at the end: make sure it can be, before any work is done.
    if let Some(p) = &opts.summary {
        std::fs::File::create(p).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", p.display()))?;
    }
    Ok(end)
}

/// The observers a run has: the tally, metrics and probes always (each does nothing it is
/// not asked for), the front tracker, ParaView and rerun when asked, then `extra`.
fn observers_for(
    src: &SceneSource,
    opts: &RunOptions,
    sim: &Simulation,
    analytic: Option<&Analytic>,
    end: f64,
    extra: Vec<Box<dyn Observer + Send>>,
) -> anyhow::Result<Vec<Box<dyn Observer + Send>>> {
    let scene = &src.scene;
    let mut observers: Vec<Box<dyn Observer + Send>> = vec![
        Box::new(Tally::new()),
        Box::new(Metrics::new(opts.metrics.as_deref(), analytic, sim, scene.output.metrics_every, end)?),
        Box::new(probes::Probes::new(opts.probes.as_deref(), scene)?),
    ];
    if let Some(f) =
        front::Front::new(scene.front.as_ref(), scene.output.metrics_every, sim.params.body_force.unwrap_or_default())
    {
        observers.push(Box::new(f));
    }
    if let Some(d) = opts.vtk.as_deref() {
        observers.push(Box::new(crate::log::vtk::VtkWriter::new(d, opts.vtk_every)?));
    }
    if let Some(t) = &opts.rerun {
        let field = opts.rerun_field.as_deref().unwrap_or("speed");
        observers.push(logging::rerun_observer(t, opts.rerun_every, field, src)?);
    }
    observers.extend(extra);
    Ok(observers)
}

/// Steps to `end` (or `opts.steps`), the observers after each step, until the end, a stop
/// request or an instability: returns the instability, whether the run was interrupted, and
/// the loop's wall time (s).
fn step_until(
    sim: &mut Simulation,
    opts: &RunOptions,
    end: f64,
    observers: &mut [Box<dyn Observer + Send>],
    analytic: Option<&Analytic>,
) -> anyhow::Result<(Option<SimError>, bool, f64)> {
    sim.interactions = 0;
    let start = Instant::now();
    let mut error: Option<SimError> = None;
    let mut interrupted = false;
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
        if let Err(e) = sim.step() {
            error = Some(e);
            break;
        }
        let f = Frame { sim, analytic };
        for o in observers.iter_mut() {
            o.step(&f)?;
        }
    }
    Ok((error, interrupted, start.elapsed().as_secs_f64()))
}

/// The summary from the final state, before the observers' reports are added.
fn summary_of(
    sim: &Simulation,
    scene: &crate::scene::Scene,
    analytic: Option<&Analytic>,
    wall: f64,
    error: Option<SimError>,
    interrupted: bool,
) -> Summary {
    let d = sim.diagnostics();
    // A run whose own totals are not finite did not produce a result, whatever the step said.
    let error_text = error.map(|e| e.to_string()).or_else(|| {
        let totals = [("sim_time", sim.time), ("fluid mass", d.mass), ("kinetic_energy", d.kinetic_energy)];
        totals.iter().find(|(_, v)| !v.is_finite()).map(|(k, v)| {
            format!("the run's {k} is not finite ({v}) at step {} ({} fluid particles)", sim.steps, d.fluid_particles)
        })
    });
    let stable = error_text.is_none();
    Summary {
        case: scene.name.clone(),
        particles: d.fluid_particles,
        wall_particles: sim.parts.len() - d.fluid_particles,
        particles_mean: 0.0,
        particles_max: 0,
        steps: sim.steps,
        sim_time: sim.time,
        neighbour_builds: sim.neighbour_builds,
        neighbour_rebuilds: sim.rebuild_causes().clone(),
        wall_secs: wall,
        particle_steps_per_sec: 0.0,
        evaluations: sim.evaluations,
        evaluations_ideal: None,
        per_level_ceiling: None,
        multi_step: sim
            .params
            .multi_step
            .then(|| MultiStepSummary { cycles: sim.cycles, bins: sim.particles_per_bin().unwrap_or_default() }),
        interactions_per_sec: if wall > 0.0 { sim.interactions as f64 / wall } else { 0.0 },
        threads: sim.threads(),
        mass_rel_drift: 0.0,
        mass_in: 0.0,
        mass_out: 0.0,
        momentum_abs_drift: 0.0,
        kinetic_energy: d.kinetic_energy,
        density_err_range: [d.density_err_min, d.density_err_max],
        dt_last: sim.last_dt.dt(),
        stable,
        interrupted,
        error: error_text,
        errors: analytic.filter(|_| stable).map(|a| a.errors(sim)),
        stage_secs: sim.total_times,
        rerun_frames: None,
        vtk_frames: None,
        refinement: sim
            .params
            .refine
            .as_ref()
            .map(|_| RefinementSummary::new(&sim.total_refine, sim.particles_per_level())),
        bodies: Vec::new(),
        probes: Vec::new(),
        front: None,
    }
}
