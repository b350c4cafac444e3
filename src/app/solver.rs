//! The solver side of the explorer: a [`SolverCore`] that owns the simulation, applies commands
//! and publishes snapshots, run either on its own named thread ([`SolverThread`]) or inline,
//! one tick per frame (tests and screenshots, deterministic).
//!
//! Commands go over a bounded channel; snapshots come back over a bounded channel with
//! `try_send`, so neither side ever blocks the other. A blow-up pauses the run with its
//! diagnostic in the snapshot; a panic inside a step is caught and reported the same way.

use crate::render::Instance;
use crate::run::RefinementSummary;
use crate::run::observe::{Frame, Observer};
use crate::scene::SceneSource;
use crate::scene::analytic::Analytic;
use crate::scene::params::{self, ParamValue};
use crate::sim::Simulation;
use crate::sim::diagnostics::Diagnostics;
use crate::sim::fields;
use crate::sim::particles::Kind;
use crate::sim::refinement::zones::Zone;
use glam::DVec2;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, sync_channel};
use std::time::Instant;

/// What the UI asks of the solver.
#[derive(Clone, Debug)]
pub enum Command {
    /// Replace the scene and reset.
    Load(Box<SceneSource>),
    /// Rebuild from the current scene (restart parameters apply).
    Reset,
    /// Start or stop stepping.
    SetRunning(bool),
    /// Take this many steps, then pause.
    Step(u32),
    /// Set a declared parameter (live ones apply on the next step, restart ones on reset).
    SetParam(String, ParamValue),
    /// Colour by this field.
    SetField(String),
    /// Replace the refinement zones (add, move, resize, enable or remove).
    SetZones(Vec<Zone>),
    /// Steps between snapshots.
    SetStepsPerSnapshot(u32),
    /// Report the particle nearest to this point (m) in the next snapshots.
    Probe(Option<[f64; 2]>),
    /// Start (Some) or stop (None) logging to rerun (feature `rerun`).
    SetRerun(Option<crate::log::RerunTarget>),
    /// End the solver thread.
    Shutdown,
    /// Test hook: panic inside the next step (the explorer's recovery from a solver panic is
    /// tested with it).
    #[doc(hidden)]
    InjectPanic,
}

/// Everything about one particle, for the hover panel.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleInfo {
    /// Stable id.
    pub id: u64,
    /// Position (m).
    pub x: [f64; 2],
    /// Velocity (m/s).
    pub v: [f64; 2],
    /// Mass (kg/m).
    pub m: f64,
    /// Smoothing length (m).
    pub h: f64,
    /// Density (kg/m^3).
    pub rho: f64,
    /// Pressure (Pa).
    pub p: f64,
    /// Vorticity (1/s).
    pub vorticity: f64,
    /// Refinement level.
    pub level: u8,
    /// Fluid or wall.
    pub wall: bool,
    /// The body the particle belongs to, if it is a body's.
    pub body: Option<String>,
}

/// A body as the explorer shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyView {
    /// Name.
    pub name: String,
    /// Outline where the body is now (m).
    pub outline: Vec<[f64; 2]>,
    /// Force from the fluid (N/m), the last rate pass's.
    pub force: [f64; 2],
    /// Moment about its centre (N m/m).
    pub moment: f64,
    /// Drag coefficient.
    pub cd: f64,
    /// Lift coefficient.
    pub cl: f64,
}

/// What the UI draws: a self-contained copy of the state, made once per publish.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// Increases with every snapshot.
    pub generation: u64,
    /// The scene (as edited: parameters and zones included).
    pub scene: Arc<SceneSource>,
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Last time step (s).
    pub dt: f64,
    /// Solver steps per wall-clock second, measured over the last publish interval.
    pub steps_per_sec: f64,
    /// Splits and merges per wall-clock second over the last interval.
    pub refine_per_sec: [f64; 2],
    /// Instances for the renderer.
    pub instances: Arc<Vec<Instance>>,
    /// The colour field.
    pub field: String,
    /// Its range over the fluid particles (1st and 99th percentiles).
    pub range: [f32; 2],
    /// Refinement zones.
    pub zones: Vec<Zone>,
    /// Whole-system figures.
    pub diag: Diagnostics,
    /// Fluid particles per level.
    pub per_level: Vec<usize>,
    /// Fluid particles per time-step bin (per-level stepping), `None` with one global step.
    pub per_bin: Option<Vec<usize>>,
    /// Refinement totals.
    pub refinement: Option<RefinementSummary>,
    /// Per-stage milliseconds of the last step.
    pub stage_ms: Vec<(&'static str, f64)>,
    /// Analytic errors, when the case has them.
    pub errors: Option<BTreeMap<String, f64>>,
    /// The instability diagnostic, when the run stopped on one.
    pub error: Option<String>,
    /// Whether the solver is stepping.
    pub running: bool,
    /// The probed particle.
    pub probe: Option<ParticleInfo>,
    /// Notes for the user (restart parameters pending, ...).
    pub notice: Option<String>,
    /// Whether the run is being streamed to rerun.
    pub logging: bool,
    /// The bodies, their outlines and loads.
    pub bodies: Vec<BodyView>,
}

/// The solver state machine, independent of threads.
pub struct SolverCore {
    src: Arc<SceneSource>,
    sim: Simulation,
    analytic: Option<Analytic>,
    threads: usize,
    running: bool,
    steps_left: u32,
    steps_per_snapshot: u32,
    field: String,
    probe: Option<[f64; 2]>,
    error: Option<String>,
    notice: Option<String>,
    generation: u64,
    last_publish: Instant,
    steps_at_publish: u64,
    refine_at_publish: [u64; 2],
    /// The rerun log, the run observer `vrsph run --rerun-*` uses (a frame per tick).
    logger: Option<Box<dyn Observer + Send>>,
    /// Set by [`Command::InjectPanic`]: the next step panics.
    panic_next: bool,
}

impl SolverCore {
    /// Builds the core for a validated scene.
    pub fn new(src: SceneSource, threads: usize) -> Self {
        let sim = Self::build(&src, threads);
        let analytic = src.scene.analytic();
        SolverCore {
            src: Arc::new(src),
            sim,
            analytic,
            threads,
            running: false,
            steps_left: 0,
            steps_per_snapshot: 5,
            field: "speed".into(),
            probe: None,
            error: None,
            notice: None,
            generation: 0,
            last_publish: Instant::now(),
            steps_at_publish: 0,
            refine_at_publish: [0, 0],
            logger: None,
            panic_next: false,
        }
    }

    /// Whether a rerun stream is open.
    pub fn logging(&self) -> bool {
        self.logger.is_some()
    }

    fn frame(&self) -> Frame<'_> {
        Frame { sim: &self.sim, analytic: self.analytic.as_ref() }
    }

    fn set_rerun(&mut self, t: Option<crate::log::RerunTarget>) {
        if let Some(mut l) = self.logger.take() {
            let _ = l.finish(&self.frame());
        }
        if let Some(t) = t {
            let made = crate::run::rerun_observer(&t, 1, &self.field, &self.src).and_then(|mut l| {
                l.start(&self.frame())?;
                Ok(l)
            });
            match made {
                Ok(l) => self.logger = Some(l),
                Err(e) => self.notice = Some(format!("rerun: {e:#}")),
            }
        }
    }

    /// The scene's simulation, with refinement held to the default particle budget.
    fn build(src: &SceneSource, threads: usize) -> Simulation {
        let mut sim = src.scene.build(threads);
        sim.set_particle_budget(crate::scene::default_max_particles() as usize);
        sim
    }

    fn rebuild(&mut self) {
        self.sim = Self::build(&self.src, self.threads);
        self.analytic = self.src.scene.analytic();
        self.error = None;
        self.notice = None;
        self.steps_at_publish = 0;
        self.refine_at_publish = [0, 0];
    }

    /// Applies one command. Returns false on `Shutdown`.
    pub fn apply(&mut self, c: Command) -> bool {
        match c {
            Command::Load(src) => {
                self.src = Arc::new(*src);
                self.running = false;
                self.rebuild();
            }
            Command::Reset => self.rebuild(),
            Command::SetRunning(r) => self.running = r && self.error.is_none(),
            Command::Step(n) => {
                if self.error.is_none() {
                    self.steps_left = n;
                }
            }
            Command::SetParam(key, v) => self.set_param(&key, v),
            Command::SetField(f) => {
                if fields::field(&f).is_some() {
                    self.field = f;
                }
            }
            Command::SetZones(z) => {
                // The scene describes t = 0: an attached zone is written where it was then,
                // its group's travel since the start taken off, so that a saved scene or a
                // reset puts it around its body or wall again.
                let (sim, src) = (&self.sim, Arc::make_mut(&mut self.src));
                let at_start = |z: &Zone| {
                    let mut z = z.clone();
                    if let Some(r) = z.attach.and_then(|k| sim.rigid().get(k)) {
                        z.shape.translate(-r.travel);
                        z.shape.wrap(&sim.params.domain);
                    }
                    crate::scene::ZoneCfg::from_zone(&z, &src.scene)
                };
                let zones = z.iter().map(at_start).collect();
                // Replacing zones cannot fail: they are checked when the scene is validated.
                let _ = src.apply(&crate::scene::SceneEdit::Zones { zones, by: "the explorer's zone tools".into() });
                if self.sim.params.refine.is_none() {
                    // The scene had no refinement: switch it on with the defaults.
                    self.sim.params.refine = src.scene.refine_params();
                }
                if let Some(zs) = self.sim.zones_mut() {
                    *zs = z;
                }
                if self.error.is_none() {
                    self.sim.refine_now();
                }
            }
            Command::SetStepsPerSnapshot(n) => self.steps_per_snapshot = n.max(1),
            Command::Probe(p) => self.probe = p,
            Command::SetRerun(t) => self.set_rerun(t),
            Command::Shutdown => return false,
            Command::InjectPanic => self.panic_next = true,
        }
        true
    }

    fn set_param(&mut self, key: &str, v: ParamValue) {
        let Some(decl) = params::param(key) else { return };
        let before = Arc::clone(&self.src);
        let src = Arc::make_mut(&mut self.src);
        let edit = crate::scene::SceneEdit::Param { key: key.to_string(), value: v };
        if let Err(e) = src.apply(&edit).and_then(|()| src.validate()) {
            // Refused (the value's range or the scene's checks, the ones a file gets): the run
            // goes on with the scene as it was, and the user is told why.
            self.src = before;
            self.notice = Some(format!("`{key}` not changed: {e}"));
            return;
        }
        let src = &self.src;
        if decl.live {
            src.scene.apply_live(&mut self.sim.params);
        } else {
            self.notice = Some(format!("`{key}` applies on reset"));
        }
    }

    /// Advances as the state asks (running: `steps_per_snapshot` steps; single steps pending:
    /// those) and returns whether anything changed.
    pub fn tick(&mut self) -> bool {
        let n = if self.running { self.steps_per_snapshot } else { self.steps_left };
        if n == 0 || self.error.is_some() {
            return false;
        }
        for _ in 0..n {
            if self.sim.time >= self.src.scene.time.end && self.running {
                self.running = false;
                self.notice = Some(format!("reached time.end = {} s", self.src.scene.time.end));
                break;
            }
            let inject = std::mem::take(&mut self.panic_next);
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                assert!(!inject, "injected panic (test hook)");
                self.sim.step()
            }));
            match r {
                Ok(Ok(())) => {}
                Ok(Err(e)) => {
                    self.error = Some(e.to_string());
                    self.running = false;
                    break;
                }
                Err(_) => {
                    self.error = Some(format!("the solver panicked at step {}; reset to continue", self.sim.steps));
                    self.running = false;
                    break;
                }
            }
        }
        self.steps_left = 0;
        if let Some(mut l) = self.logger.take() {
            match l.step(&self.frame()) {
                Ok(()) => self.logger = Some(l),
                Err(e) => self.notice = Some(format!("rerun: {e:#}")),
            }
        }
        true
    }

    /// Makes a snapshot of the current state.
    pub fn snapshot(&mut self) -> Snapshot {
        self.generation += 1;
        let now = Instant::now();
        let dt_wall = (now - self.last_publish).as_secs_f64().max(1e-9);
        let steps_per_sec = (self.sim.steps.saturating_sub(self.steps_at_publish)) as f64 / dt_wall;
        let tr = self.sim.total_refine;
        let refine_per_sec = [
            (tr.splits.saturating_sub(self.refine_at_publish[0])) as f64 / dt_wall,
            (tr.merges.saturating_sub(self.refine_at_publish[1])) as f64 / dt_wall,
        ];
        self.last_publish = now;
        self.steps_at_publish = self.sim.steps;
        self.refine_at_publish = [tr.splits, tr.merges];
        let p = &self.sim.parts;
        let values = self.sim.field_values(&self.field).unwrap_or_else(|| vec![0.0; p.len()]);
        let mut fluid_vals: Vec<f32> = Vec::with_capacity(p.len());
        let instances: Vec<Instance> = (0..p.len())
            .map(|i| {
                let v = values[i] as f32;
                if p.kind[i] == Kind::Fluid && v.is_finite() {
                    fluid_vals.push(v);
                }
                Instance {
                    pos: [p.x[i].x as f32, p.x[i].y as f32],
                    // Half the particle's own spacing sqrt(m/rho): discs tile the fluid
                    // whatever h/dx a split or merge left.
                    radius: crate::colormap::disc_radius(p.m[i], p.rho[i]) as f32,
                    value: v,
                    kind: p.kind[i] as u32,
                }
            })
            .collect();
        // Auto range: the 1st to 99th percentile, so a few outliers (a merged particle's h,
        // a pressure spike) do not wash out the rest.
        let (lo, hi) = robust_range(&mut fluid_vals);
        let probe = self.probe.and_then(|q| self.probe_at(DVec2::from(q)));
        let per_level = self.sim.particles_per_level();
        Snapshot {
            generation: self.generation,
            scene: self.src.clone(),
            time: self.sim.time,
            steps: self.sim.steps,
            dt: self.sim.last_dt.dt(),
            steps_per_sec,
            refine_per_sec,
            instances: Arc::new(instances),
            field: self.field.clone(),
            range: [lo, hi],
            zones: self.sim.zones().to_vec(),
            diag: self.sim.diagnostics(),
            refinement: self.sim.params.refine.as_ref().map(|_| RefinementSummary::new(&tr, per_level.clone())),
            per_level,
            per_bin: self.sim.particles_per_bin(),
            stage_ms: self.sim.last_times.entries().iter().map(|(n, s)| (*n, s * 1e3)).collect(),
            errors: self.analytic.as_ref().filter(|_| self.error.is_none()).map(|a| a.errors(&self.sim)),
            error: self.error.clone(),
            running: self.running,
            probe,
            notice: self.notice.clone(),
            logging: self.logging(),
            bodies: self.body_views(),
        }
    }

    fn body_views(&self) -> Vec<BodyView> {
        crate::scene::bodies::bodies_now(&self.src.scene.bodies, &self.sim)
            .into_iter()
            .map(|b| BodyView {
                outline: b.outline.iter().map(|p| p.to_array()).collect(),
                force: b.load.force.to_array(),
                moment: b.load.moment,
                cd: b.cd,
                cl: b.cl,
                name: b.name,
            })
            .collect()
    }

    fn probe_at(&self, q: DVec2) -> Option<ParticleInfo> {
        let p = &self.sim.parts;
        let dom = &self.sim.params.domain;
        let (i, d2) =
            (0..p.len()).map(|i| (i, dom.delta(p.x[i], q).length_squared())).min_by(|a, b| a.1.total_cmp(&b.1))?;
        if d2.sqrt() > p.h[i] {
            return None;
        }
        let eos = self.sim.params.eos;
        let wall = p.kind[i] == Kind::Wall;
        Some(ParticleInfo {
            id: p.id[i],
            x: p.x[i].to_array(),
            v: p.v[i].to_array(),
            m: p.m[i],
            h: p.h[i],
            rho: p.rho[i],
            p: if wall { p.p[i] } else { eos.pressure(p.rho[i]) },
            vorticity: self.sim.vorticity_of(i),
            level: p.level[i],
            wall,
            body: self.sim.params.bodies.iter().find(|b| wall && b.group == p.group[i]).map(|b| b.name.clone()),
        })
    }

    /// Whether the solver wants to keep ticking without new commands.
    pub fn busy(&self) -> bool {
        (self.running || self.steps_left > 0) && self.error.is_none()
    }
}

/// The solver on its own named thread.
pub struct SolverThread {
    tx: SyncSender<Command>,
    rx: Receiver<Snapshot>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl SolverThread {
    /// Starts the thread. `repaint` is called after every snapshot.
    pub fn spawn(src: SceneSource, threads: usize, repaint: impl Fn() + Send + 'static) -> Self {
        let (tx, cmd_rx) = sync_channel::<Command>(64);
        let (snap_tx, rx) = sync_channel::<Snapshot>(2);
        let handle = std::thread::Builder::new()
            .name("vrsph-solver".into())
            .spawn(move || {
                let mut core = SolverCore::new(src, threads);
                let _ = snap_tx.try_send(core.snapshot());
                repaint();
                loop {
                    // Paused: wait for a command; running: take what is there and step.
                    let first = if core.busy() {
                        match cmd_rx.try_recv() {
                            Ok(c) => Some(c),
                            Err(TryRecvError::Empty) => None,
                            Err(TryRecvError::Disconnected) => return,
                        }
                    } else {
                        match cmd_rx.recv() {
                            Ok(c) => Some(c),
                            Err(_) => return,
                        }
                    };
                    let mut changed = first.is_some();
                    if let Some(c) = first {
                        if !core.apply(c) {
                            return;
                        }
                        while let Ok(c) = cmd_rx.try_recv() {
                            if !core.apply(c) {
                                return;
                            }
                        }
                    }
                    changed |= core.tick();
                    if changed {
                        // A full channel means the UI has not drawn the last two yet: skip.
                        let _ = snap_tx.try_send(core.snapshot());
                        repaint();
                    }
                }
            })
            .expect("failed to start the solver thread");
        SolverThread { tx, rx, handle: Some(handle) }
    }

    /// Sends a command without blocking (dropped if 64 are already queued).
    pub fn send(&self, c: Command) {
        let _ = self.tx.try_send(c);
    }

    /// The newest snapshot that arrived, if any.
    pub fn latest(&self) -> Option<Snapshot> {
        let mut last = None;
        while let Ok(s) = self.rx.try_recv() {
            last = Some(s);
        }
        last
    }
}

impl Drop for SolverThread {
    fn drop(&mut self) {
        let _ = self.tx.try_send(Command::Shutdown);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The 1st and 99th percentiles of `v` (reordered in place); (0, 1) when empty.
pub fn robust_range(v: &mut [f32]) -> (f32, f32) {
    if v.is_empty() {
        return (0.0, 1.0);
    }
    let n = v.len();
    let (a, b) = ((n - 1) / 100, (n - 1) - (n - 1) / 100);
    let lo = *v.select_nth_unstable_by(a, |x, y| x.total_cmp(y)).1;
    let hi = *v.select_nth_unstable_by(b, |x, y| x.total_cmp(y)).1;
    (lo, hi)
}
