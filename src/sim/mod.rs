//! The solver: variable-resolution weakly compressible SPH (Vacondio et al. 2013), plain data in
//! and out, with no knowledge of its viewers.
//!
//! [`Simulation::step`] runs a short list of timed stages: drift (integrate), neighbours,
//! boundary, rates (density rate and forces, fused), kick (integrate), check, then moves the
//! attached zones and runs the refinement pass (refine) when it is due. With per-level stepping
//! (`SimParams::multi_step`) the first four repeat for each substep of a cycle, and the check,
//! the zones and the refinement pass follow the cycle, when every particle is synchronised.

pub mod boundary;
pub mod continuity;
pub mod diagnostics;
pub mod domain;
pub mod eos;
pub mod fields;
pub mod forces;
pub mod integrate;
pub mod kernel;
pub mod momentum;
pub mod motion;
pub mod neighbors;
pub mod open;
pub mod particles;
pub mod rates;
pub mod refinement;
pub mod shifting;

use diagnostics::Diagnostics;
use domain::Domain;
use eos::Tait;
use glam::DVec2;
use integrate::DtLimits;
use kernel::Kernel;
use neighbors::{CellGrid, LevelGrids, NeighborList};
use particles::{Kind, Particles};
use rates::RateParams;
use std::sync::Arc;
use std::time::Instant;

/// Everything the step needs besides the particles. Fields marked *live* may be changed between
/// steps; the others fix the particle set and need a rebuild.
#[derive(Clone, Debug, PartialEq)]
pub struct SimParams {
    /// Smoothing kernel (restart).
    pub kernel: Kernel,
    /// Equation of state (restart).
    pub eos: Tait,
    /// The lowest pressure a wall particle takes (Pa, the equation of state's scale); `None`:
    /// none (restart).
    pub wall_p_floor: Option<f64>,
    /// Kinematic viscosity (m^2/s); `None`: no viscous term (live).
    pub nu: Option<f64>,
    /// Body force (m/s^2); `None`: none (live).
    pub body_force: Option<DVec2>,
    /// Density diffusion coefficient; `None`: off (live).
    pub xi: Option<f64>,
    /// Particle shifting; `None`: off (live).
    pub shift: Option<shifting::ShiftParams>,
    /// CFL number (live).
    pub cfl: f64,
    /// Largest allowed `|rho/rho0 - 1|` before the run is declared unstable (live).
    pub density_bound: f64,
    /// The domain (restart).
    pub domain: Domain,
    /// Per wall group (walls, then bodies): its prescribed rigid motion, or `None` when its
    /// particles stay put (they may still carry a tangential velocity, a sliding lid).
    pub motions: Vec<Option<motion::RigidMotion>>,
    /// The bodies whose loads are computed after each rate pass (empty: no force pass).
    pub bodies: Vec<forces::BodyParams>,
    /// Re-sort the particle store into cell order every this many steps (0: never).
    pub resort_every: u64,
    /// Verlet skin of the neighbour lists, as a fraction of the smallest h: lists hold pairs
    /// within `2 max(h_i, h_j) + skin h_min` and are rebuilt only when a particle has moved more
    /// than half the skin since the last build (or the particle set changed). 0: every step.
    pub skin: f64,
    /// Splitting and coalescing; `None`: off.
    pub refine: Option<refinement::RefineParams>,
    /// Inlets and outlets (empty: none, and no cost).
    pub open: Vec<open::OpenBoundary>,
    /// Per-level time stepping (live, beyond the paper): particles of coarser levels step with
    /// `dt_0 2^k` in power-of-two bins synchronised at the coarsest step
    /// ([`integrate::assign_bins`]); `false`: every particle takes the finest step.
    pub multi_step: bool,
}

/// The most bins of per-level stepping: steps up to `dt_0 2^MAX_BIN` (three levels below the
/// finest).
pub const MAX_BIN: u8 = 3;

/// Wall-clock seconds spent in each stage.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, PartialEq)]
pub struct StageTimes {
    /// Neighbour grid, optional re-sort and neighbour lists.
    pub neighbours: f64,
    /// Wall pressure and velocity extrapolation.
    pub boundary: f64,
    /// Equation of state, density rate and forces.
    pub rates: f64,
    /// Kicks, drift and the time-step limits.
    pub integrate: f64,
    /// Stability check.
    pub check: f64,
    /// Splitting and coalescing (tag and mutate; the neighbour rebuild a pass causes counts
    /// as `neighbours`).
    pub refine: f64,
}

/// Times the stages of a step: each `lap` adds the time since the last lap (or the start) to a
/// stage's total.
struct Stopwatch(Instant);

impl Stopwatch {
    fn start() -> Self {
        Stopwatch(Instant::now())
    }

    /// Adds the time since the last lap to `total` (s) and starts the next lap.
    fn lap(&mut self, total: &mut f64) {
        let now = Instant::now();
        *total += (now - self.0).as_secs_f64();
        self.0 = now;
    }
}

impl StageTimes {
    /// Stage names and values, in step order.
    pub fn entries(&self) -> [(&'static str, f64); 6] {
        [
            ("integrate", self.integrate),
            ("neighbours", self.neighbours),
            ("boundary", self.boundary),
            ("rates", self.rates),
            ("check", self.check),
            ("refine", self.refine),
        ]
    }

    fn add(&mut self, o: &StageTimes) {
        self.neighbours += o.neighbours;
        self.boundary += o.boundary;
        self.rates += o.rates;
        self.integrate += o.integrate;
        self.check += o.check;
        self.refine += o.refine;
    }

    /// Sum of all stages (s).
    pub fn total(&self) -> f64 {
        self.entries().iter().map(|e| e.1).sum()
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SimError {
    /// A particle became non-finite, too dense or too rarefied, or left the domain.
    #[error(
        "unstable at step {step} (t = {time:.6e} s): particle {id} at ({x:.6e}, {y:.6e}) m: {quantity} = {value:.6e}, expected {limit}"
    )]
    Unstable {
        /// The step that produced the state.
        step: u64,
        /// Simulated time after it (s).
        time: f64,
        /// Stable particle id.
        id: u64,
        /// Position x (m).
        x: f64,
        /// Position y (m).
        y: f64,
        /// What went wrong.
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// What was allowed.
        limit: String,
    },
}

/// A time step below this fraction of the first step's stops the run as unstable (the step
/// has collapsed: a particle's acceleration or speed has run away).
pub const DT_COLLAPSE: f64 = 1e-6;

/// A running simulation.
pub struct Simulation {
    /// The particles (fluid and wall).
    pub parts: Particles,
    /// Parameters.
    pub params: SimParams,
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The last step's time-step limits.
    pub last_dt: DtLimits,
    /// Time spent in the last step's stages.
    pub last_times: StageTimes,
    /// Time spent in each stage since the start.
    pub total_times: StageTimes,
    /// Neighbour-list entries visited since the start (directed entries of fluid particles,
    /// summed over rate passes; with the Verlet skin about 1.3x the interacting pairs).
    pub interactions: u64,
    /// Fluid particles' rate evaluations since the start (with one global step, the fluid
    /// particles of every step; per-level stepping evaluates a coarse particle once per own step).
    pub evaluations: u64,
    /// What the last refinement pass did.
    pub last_refine: refinement::RefineCounts,
    /// Splits and merges since the start.
    pub total_refine: refinement::RefineCounts,
    grid: CellGrid,
    levels: LevelGrids,
    nbrs: NeighborList,
    /// Positions at the last neighbour build, and the margin used then (m).
    x_built: Vec<DVec2>,
    margin_built: f64,
    /// The step whose neighbour rebuild last re-sorted the store.
    last_resort_step: u64,
    /// The first step's time step (s), against which a collapsing one is judged.
    dt_first: Option<f64>,
    /// The step of the last refinement pass (none yet: the first step runs one).
    last_refine_step: Option<u64>,
    /// The zones were edited since the last refinement pass (the next step runs one).
    zones_edited: bool,
    /// Neighbour builds since the start.
    pub neighbour_builds: u64,
    /// Cycles since the start: calls of [`Simulation::step`] that advanced (each one global
    /// step, or one coarsest step of `2^k` substeps with per-level stepping; `steps` counts
    /// the substeps).
    pub cycles: u64,
    /// The bins in the store were assigned for these neighbour lists (their build count), this
    /// particle count, fluid count and bin limit, and their largest bin: reused while all
    /// four stay and every particle's own limit still allows its bin. `None`: every bin is 0.
    bins_for: Option<((u64, usize, usize, u8), u8)>,
    /// A refinement pass changed the particle set since the last rate pass: under per-level
    /// stepping the next cycle evaluates the flagged particles (`Particles::stale`) again before
    /// its opening kicks (the inherited rates of daughters and merged particles do not split by
    /// bins).
    rates_stale: bool,
    /// Per wall group: its reference point and rotation now.
    pub rigid: Vec<motion::RigidState>,
    /// Per body of `params.bodies`: the load of the last rate pass.
    pub loads: Vec<forces::Load>,
    /// The open boundaries' mass budget and waiting particles.
    pub open_state: open::OpenState,
    pool: Arc<rayon::ThreadPool>,
}

impl Simulation {
    /// Builds a simulation and evaluates the rates of the initial state. `threads = 0` uses
    /// every core.
    pub fn new(parts: Particles, params: SimParams, threads: usize) -> Self {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("vrsph-solver-{i}"))
            .build()
            .expect("failed to start the solver thread pool");
        let mut sim = Simulation {
            parts,
            params,
            time: 0.0,
            steps: 0,
            last_dt: DtLimits::default(),
            last_times: StageTimes::default(),
            total_times: StageTimes::default(),
            interactions: 0,
            evaluations: 0,
            last_refine: Default::default(),
            total_refine: Default::default(),
            grid: CellGrid::default(),
            levels: LevelGrids::default(),
            nbrs: NeighborList::default(),
            x_built: Vec::new(),
            margin_built: 0.0,
            last_resort_step: 0,
            dt_first: None,
            last_refine_step: None,
            zones_edited: false,
            neighbour_builds: 0,
            cycles: 0,
            bins_for: None,
            rates_stale: false,
            rigid: Vec::new(),
            loads: Vec::new(),
            open_state: open::OpenState::default(),
            pool: Arc::new(pool),
        };
        sim.rigid = sim
            .params
            .motions
            .iter()
            .map(|m| motion::RigidState { center: m.as_ref().map_or(DVec2::ZERO, |m| m.center), ..Default::default() })
            .collect();
        // A fixed body has no motion law; its reference point (the moment's, the outline's) is
        // its centre all the same.
        for b in &sim.params.bodies {
            if let (Some(r), Some(None)) =
                (sim.rigid.get_mut(b.group as usize), sim.params.motions.get(b.group as usize))
            {
                r.center = b.center;
            }
        }
        for i in 0..sim.parts.len() {
            sim.parts.v_eval[i] = sim.parts.v[i];
            sim.parts.rho_eval[i] = sim.parts.rho[i];
        }
        let pool = sim.pool.clone();
        pool.install(|| {
            let mut t = StageTimes::default();
            sim.sort_and_find_neighbours(true, &mut t, 0.0);
            sim.evaluate_rates(&mut t, 0.0, integrate::Substep::global(0.0));
        });
        // The counters count the run's steps, not the set-up.
        sim.evaluations = 0;
        sim
    }

    /// Number of threads in the solver's pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// The neighbour lists of the last evaluation. With a skin they also hold pairs up to
    /// `skin h_min` beyond the support; [`Simulation::neighbours_in_support`] filters them.
    pub fn neighbours(&self) -> &NeighborList {
        &self.nbrs
    }

    /// Neighbours of `i` within the support `2 max(h_i, h_j)`, in list order.
    pub fn neighbours_in_support(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        let (x, h, d) = (&self.parts.x, &self.parts.h, &self.params.domain);
        self.nbrs.of(i).iter().map(|&j| j as usize).filter(move |&j| {
            let rad = kernel::pair_radius(h[i], h[j]);
            d.delta(x[i], x[j]).length_squared() < rad * rad
        })
    }

    /// Forces a neighbour rebuild at the next evaluation (after moving particles by hand).
    pub fn invalidate_neighbours(&mut self) {
        self.x_built.clear();
    }

    /// Whole-system diagnostics now.
    pub fn diagnostics(&self) -> Diagnostics {
        self.pool.install(|| diagnostics::diagnostics(&self.parts, self.params.eos.rho0))
    }

    /// The loads of the last rate pass on any wall groups `(group, reference point)`: the body
    /// loads the solver keeps in [`Simulation::loads`] use the same function.
    pub fn loads_of(&self, groups: &[(u16, DVec2)]) -> Vec<forces::Load> {
        let rp = self.rate_params();
        self.pool.install(|| forces::group_loads(&self.parts, &self.nbrs, &self.params.domain, &rp, groups))
    }

    fn rate_params(&self) -> RateParams {
        RateParams {
            kernel: self.params.kernel,
            nu: self.params.nu,
            xi: self.params.xi,
            c0: self.params.eos.c0,
            g: self.params.body_force.unwrap_or(DVec2::ZERO),
            shift: self.params.shift,
        }
    }

    /// Rebuilds the neighbour lists if they are stale (or `resort`), for the state at time `at`
    /// (s): the open boundaries add and remove their particles first.
    fn sort_and_find_neighbours(&mut self, resort: bool, t: &mut StageTimes, at: f64) {
        let mut sw = Stopwatch::start();
        // Stale once some particle has moved half the skin (or the particle set changed).
        let stale = resort || 4.0 * self.moved2_since_build() >= self.margin_built * self.margin_built;
        if stale {
            let rho0 = self.params.eos.rho0;
            open::materialise(&mut self.parts, &self.params.open, &self.params.domain, rho0, at, &mut self.open_state);
            let margin = self.params.skin * self.parts.h_min();
            if resort {
                // Cells of the coarsest support (the permutation's order; finer cells measured no
                // better): spatial neighbours end up close in memory.
                let width = kernel::SUPPORT * self.parts.h_max() + margin;
                self.grid.build(&self.parts, &self.params.domain, width);
                let perm = self.grid.cell_order().to_vec();
                self.parts.permute(&perm);
            }
            self.levels.build(&self.parts, &self.params.domain, margin);
            self.nbrs.build_levels(&self.levels, &self.parts, &self.params.domain, margin);
            self.x_built.clone_from(&self.parts.x);
            self.margin_built = margin;
            self.neighbour_builds += 1;
        }
        sw.lap(&mut t.neighbours);
    }

    /// Equation of state, wall extrapolation (walls accelerated as at time `at`), rates and
    /// body loads.
    fn evaluate_rates(&mut self, t: &mut StageTimes, at: f64, sub: integrate::Substep) {
        let mut sw = Stopwatch::start();
        let eos = self.params.eos;
        self.fluid_pressures();
        if !self.params.open.is_empty() {
            open::extrapolate(
                &mut self.parts,
                &self.levels,
                &self.params.domain,
                &self.params.kernel,
                &eos,
                &self.params.open,
                self.params.body_force.unwrap_or(DVec2::ZERO),
                at,
                self.margin_built,
            );
        }
        // Each moving group's acceleration enters its pressure extrapolation (g - a_w): the law's
        // dV/dt and, for a turning group, the centripetal -omega^2 r.
        let (motions, rigid, domain) = (&self.params.motions, &self.rigid, self.params.domain);
        let wall_accel = |group: u16, x: DVec2| match (motions.get(group as usize), rigid.get(group as usize)) {
            (Some(Some(m)), Some(r)) if m.law.is_accelerated() || m.omega != 0.0 => {
                m.acceleration_at(at, domain.delta(x, r.center))
            }
            _ => DVec2::ZERO,
        };
        boundary::extrapolate_walls(
            &mut self.parts,
            &self.nbrs,
            &self.params.domain,
            &self.params.kernel,
            &eos,
            self.params.wall_p_floor,
            self.params.body_force.unwrap_or(DVec2::ZERO),
            &wall_accel,
        );
        sw.lap(&mut t.boundary);
        let rp = self.rate_params();
        rates::evaluate_ending(&mut self.parts, &self.nbrs, &self.params.domain, &rp, sub);
        if !self.params.bodies.is_empty() {
            let groups: Vec<(u16, DVec2)> = self
                .params
                .bodies
                .iter()
                .map(|b| (b.group, self.rigid.get(b.group as usize).map_or(DVec2::ZERO, |r| r.center)))
                .collect();
            self.loads = forces::group_loads(&self.parts, &self.nbrs, &self.params.domain, &rp, &groups);
        }
        sw.lap(&mut t.rates);
        let p = &self.parts;
        let (evaluated, fluid_pairs) = self.list_work(|i| p.kind[i] == Kind::Fluid && sub.ends(p.bin[i]));
        self.interactions += fluid_pairs;
        self.evaluations += evaluated;
    }

    /// The particles a pass visits (those with `visits(slot)`) and their neighbour-list
    /// entries, for the `evaluations` and `interactions` counters.
    fn list_work(&self, visits: impl Fn(usize) -> bool) -> (u64, u64) {
        (0..self.parts.len()).filter(|&i| visits(i)).fold((0, 0), |(n, e), i| (n + 1, e + self.nbrs.of(i).len() as u64))
    }

    /// Moves every group with a prescribed motion from `t` to `t + dt`: positions by the exact
    /// displacement and rotation, velocities at `t + dt`. Returns each group's displacement.
    fn move_rigid(&mut self, t: f64, dt: f64) -> Vec<DVec2> {
        use rayon::prelude::*;
        if self.params.motions.iter().all(Option::is_none) {
            return Vec::new();
        }
        let domain = self.params.domain;
        let steps: Vec<Option<(DVec2, DVec2, f64)>> = self
            .params
            .motions
            .iter()
            .zip(&self.rigid)
            .map(|(m, r)| m.as_ref().map(|m| (r.center, m.displacement(t, dt), m.omega * dt)))
            .collect();
        let motions = &self.params.motions;
        let Particles { x, v, kind, group, .. } = &mut self.parts;
        x.par_iter_mut().zip(v.par_iter_mut()).enumerate().with_min_len(1024).for_each(|(i, (xi, vi))| {
            if kind[i] != Kind::Wall {
                return;
            }
            let g = group[i] as usize;
            let (Some(Some((c, d, dth))), Some(Some(m))) = (steps.get(g), motions.get(g)) else { return };
            if m.omega == 0.0 {
                *xi = domain.wrap(*xi + *d);
                *vi = m.law.velocity(t + dt);
            } else {
                let r = DVec2::from_angle(*dth).rotate(domain.delta(*xi, *c));
                *xi = domain.wrap(*c + *d + r);
                *vi = m.velocity_at(t + dt, r);
            }
        });
        let mut out = vec![DVec2::ZERO; steps.len()];
        for (k, s) in steps.iter().enumerate() {
            if let Some((c, d, dth)) = s {
                let r = &mut self.rigid[k];
                r.center = domain.wrap(*c + *d);
                r.angle += dth;
                r.travel += *d;
                out[k] = *d;
            }
        }
        out
    }

    fn move_attached_zones(&mut self, moved: &[DVec2]) {
        let Some(rp) = self.params.refine.as_mut() else { return };
        for z in rp.zones.iter_mut() {
            let Some(k) = z.attach else { continue };
            if let Some(d) = moved.get(k).filter(|d| **d != DVec2::ZERO) {
                z.shape.translate(*d);
                // The group's particles wrap at a periodic edge; the zone goes with them.
                z.shape.wrap(&self.params.domain);
            }
        }
    }

    /// The square of the largest displacement (m^2) of any particle since the neighbour lists
    /// were built (infinite when they were built for another particle set).
    fn moved2_since_build(&self) -> f64 {
        use rayon::prelude::*;
        if self.x_built.len() != self.parts.len() {
            return f64::INFINITY;
        }
        let d = &self.params.domain;
        self.parts
            .x
            .par_iter()
            .zip(self.x_built.par_iter())
            .with_min_len(4096)
            .map(|(x, x0)| d.delta(*x, *x0).length_squared())
            .reduce(|| 0.0, f64::max)
    }

    /// Whether the store is due for its re-sort by cell (every `resort_every` steps) at the
    /// rebuild of the next step (or the one standing for it).
    fn resort_due(&self) -> bool {
        let every = self.params.resort_every;
        every > 0 && self.steps + 1 >= self.last_resort_step + every
    }

    /// [`Simulation::resort_due`], counting the re-sort as made (the caller makes it).
    fn take_resort(&mut self) -> bool {
        let due = self.resort_due();
        if due {
            self.last_resort_step = self.steps + 1;
        }
        due
    }

    /// Whether the next step will rebuild the neighbour lists anyway: a re-sort is due, or a
    /// particle moving at the fastest speed for one more step would leave half the skin. A
    /// refinement pass runs only then, so that it adds no rebuild of its own. Under per-level
    /// stepping this still looks one finest step ahead, although the next pass can come only a
    /// cycle later, so passes are rarer there; looking a cycle ahead was measured (quick
    /// cylinder tank: C_D -4.1% of uniform D/20 instead of -3.2%, 11% more rebuilds) and not
    /// kept.
    fn rebuild_imminent(&self) -> bool {
        if self.resort_due() {
            return true;
        }
        let v_max = integrate::fluid_speed_max(&self.parts);
        let next = self.moved2_since_build().sqrt() + self.last_dt.dt() * v_max;
        2.0 * next >= self.margin_built
    }

    /// Assigns the bins of the next cycle and returns the largest ([`integrate::assign_bins`]):
    /// with per-level stepping and more than one level of fluid present, up to the levels'
    /// spread (at most [`MAX_BIN`]); otherwise every bin is 0 (one global step).
    fn assign_bins(&mut self, dt: f64, t: &mut StageTimes) -> u8 {
        let spread = if self.params.multi_step {
            let (lo, hi) = self
                .parts
                .level
                .iter()
                .zip(&self.parts.kind)
                .filter(|(_, k)| **k == Kind::Fluid)
                .fold((u8::MAX, 0u8), |(lo, hi), (l, _)| (lo.min(*l), hi.max(*l)));
            hi.saturating_sub(lo).min(MAX_BIN)
        } else {
            0
        };
        let stale = std::mem::take(&mut self.rates_stale);
        if spread == 0 {
            if stale {
                // One step: inherited rates keep momentum (each pair's kicks have one weight).
                self.parts.stale.fill(false);
            }
            if self.bins_for.take().is_some() {
                // Back to one step: the finer-bin shares rejoin the accelerations.
                self.parts.bin.fill(0);
                self.resplit(t);
            }
            return 0;
        }
        let p = &self.params;
        let key = (self.neighbour_builds, self.parts.len(), self.parts.fluid_count(), spread);
        let kept = match self.bins_for {
            Some((k, top)) if k == key && integrate::bins_hold(&self.parts, dt, p.cfl, p.eos.c0, p.nu, spread) => {
                Some(top)
            }
            _ => None,
        };
        let (top, changed) = match kept {
            Some(top) => (top, false),
            None => {
                let before = self.parts.bin.clone();
                let top = integrate::assign_bins(&mut self.parts, &self.nbrs, dt, p.cfl, p.eos.c0, p.nu, spread);
                self.bins_for = Some((key, top));
                (top, before != self.parts.bin)
            }
        };
        if stale {
            self.evaluate_stale(t);
        }
        if changed {
            self.resplit(t);
        }
        top
    }

    /// Every fluid particle's pressure from its evaluation density (the equation of state).
    fn fluid_pressures(&mut self) {
        use rayon::prelude::*;
        let eos = self.params.eos;
        let Particles { p, rho_eval, kind, .. } = &mut self.parts;
        p.par_iter_mut().zip(rho_eval.par_iter()).zip(kind.par_iter()).with_min_len(2048).for_each(|((p, r), k)| {
            if *k == Kind::Fluid {
                *p = eos.pressure(*r);
            }
        });
    }

    /// Per-level stepping after a refinement pass changed the particle set: evaluates again,
    /// from the evaluation state in the store (inherited by daughters and merged particles),
    /// the rates of the particles the pass flagged and of their neighbours in the new lists, so
    /// that every pair's two halves are again equal and opposite; then clears the flags.
    fn evaluate_stale(&mut self, t: &mut StageTimes) {
        use rayon::prelude::*;
        let mut sw = Stopwatch::start();
        let p = &self.parts;
        let only: Vec<bool> = (0..p.len())
            .into_par_iter()
            .with_min_len(1024)
            .map(|i| p.kind[i] == Kind::Fluid && (p.stale[i] || self.nbrs.of(i).iter().any(|&j| p.stale[j as usize])))
            .collect();
        self.fluid_pressures();
        let rp = self.rate_params();
        rates::evaluate_only(&mut self.parts, &self.nbrs, &self.params.domain, &rp, &only);
        let (n, e) = self.list_work(|i| only[i]);
        self.evaluations += n;
        self.interactions += e;
        self.parts.stale.fill(false);
        sw.lap(&mut t.rates);
    }

    /// Splits the last accelerations again by the bins in the store ([`rates::resplit`]).
    fn resplit(&mut self, t: &mut StageTimes) {
        let mut sw = Stopwatch::start();
        let rp = self.rate_params();
        rates::resplit(&mut self.parts, &self.nbrs, &self.params.domain, &rp);
        let p = &self.parts;
        self.interactions += self.list_work(|i| p.kind[i] == Kind::Fluid && p.bin[i] > 0).1;
        sw.lap(&mut t.rates);
    }

    /// One refinement pass (tag, mutate), if refinement is on and due: the first step, the step
    /// after the zones were edited ([`Simulation::zones_mut`]), and otherwise at least `every`
    /// steps after the last pass at a step whose next neighbour rebuild is imminent. The pass is
    /// folded into that rebuild: the lists are rebuilt for the new particle set at once (so the
    /// next step does not rebuild again) and no rate pass is added. Daughters inherit their
    /// mother's rates, a merged particle the mass-weighted rates of its pair, which is what the
    /// next step's first kick needs.
    fn refine_pass(&mut self, t: &mut StageTimes, force: bool) {
        self.last_refine = refinement::RefineCounts::default();
        let Some(rp) = self.params.refine.as_ref() else { return };
        let due = force
            || self.zones_edited
            || match self.last_refine_step {
                None => rp.every > 0,
                Some(last) => rp.every > 0 && self.steps >= last + rp.every && self.rebuild_imminent(),
            };
        if !due {
            return;
        }
        let mut sw = Stopwatch::start();
        let c = refinement::refine(&mut self.parts, &self.nbrs, &self.params.domain, &self.params.kernel, rp);
        self.last_refine_step = Some(self.steps);
        self.zones_edited = false;
        sw.lap(&mut t.refine);
        if c.splits + c.merges > 0 {
            self.rates_stale = true;
            // This rebuild stands for the next step's: a re-sort due then is made now.
            let resort = self.take_resort();
            self.invalidate_neighbours();
            self.sort_and_find_neighbours(resort, t, self.time);
        }
        self.last_refine = c;
        self.total_refine.splits += c.splits;
        self.total_refine.merges += c.merges;
        self.total_refine.refused += c.refused;
    }

    /// Runs a refinement pass now, outside a step (for example after a zone was edited), and
    /// returns what it did. The rates are evaluated again for the new particle set, so that
    /// what is drawn is consistent.
    pub fn refine_now(&mut self) -> refinement::RefineCounts {
        let pool = self.pool.clone();
        let mut t = StageTimes::default();
        pool.install(|| {
            self.refine_pass(&mut t, true);
            if self.last_refine.splits + self.last_refine.merges > 0 {
                self.evaluate_rates(&mut t, self.time, integrate::Substep::global(0.0));
            }
        });
        self.total_times.add(&t);
        self.last_refine
    }

    /// Sets the particle budget for refinement: splits that would take the particle count (all
    /// kinds) above `max` are not made, and counted in `total_refine.refused`.
    pub fn set_particle_budget(&mut self, max: usize) {
        if let Some(r) = self.params.refine.as_mut() {
            r.max_particles = max;
        }
    }

    /// The refinement zones (empty when refinement is off).
    pub fn zones(&self) -> &[refinement::zones::Zone] {
        self.params.refine.as_ref().map_or(&[], |r| &r.zones)
    }

    /// Mutable access to the zones, to add, move, resize, enable or remove them between steps;
    /// `None` when refinement is off. Taking them counts as an edit: the next step runs a
    /// refinement pass.
    pub fn zones_mut(&mut self) -> Option<&mut Vec<refinement::zones::Zone>> {
        self.zones_edited = true;
        self.params.refine.as_mut().map(|r| &mut r.zones)
    }

    /// Fluid particles per time-step bin (index = bin: steps of `dt_0 2^bin`), of the last
    /// cycle; `None` when it took one global step.
    pub fn particles_per_bin(&self) -> Option<Vec<usize>> {
        self.bins_for?;
        Some(self.fluid_per_class(&self.parts.bin))
    }

    /// Fluid particles per refinement level (index = level).
    pub fn particles_per_level(&self) -> Vec<usize> {
        self.fluid_per_class(&self.parts.level)
    }

    /// Fluid particles per value of a per-particle class (a level, a bin), index = value.
    fn fluid_per_class(&self, class: &[u8]) -> Vec<usize> {
        let mut out = Vec::new();
        for (k, c) in self.parts.kind.iter().zip(class) {
            if *k == Kind::Fluid {
                if out.len() <= *c as usize {
                    out.resize(*c as usize + 1, 0);
                }
                out[*c as usize] += 1;
            }
        }
        out
    }

    /// Advances one time step, or with per-level stepping one cycle (the coarsest bin's step,
    /// `2^k` substeps of the finest `dt`, after which every particle has completed its steps;
    /// `steps` counts the substeps, `cycles` the calls). On an unstable state returns the
    /// diagnostic and leaves the state as the failing step produced it (the caller may inspect
    /// it, change parameters or reset); with per-level stepping the check runs at the cycle's
    /// end.
    pub fn step(&mut self) -> Result<(), SimError> {
        let pool = self.pool.clone();
        pool.install(|| self.step_inner())
    }

    fn step_inner(&mut self) -> Result<(), SimError> {
        let mut t = StageTimes::default();
        let mut sw = Stopwatch::start();
        let lim = integrate::dt_limits(&self.parts, self.params.cfl, self.params.eos.c0, self.params.nu);
        let dt = lim.dt();
        // A collapsing step is an instability, not a run that never ends: stop, before moving
        // anything, at the particle whose acceleration or speed sets it.
        let first = *self.dt_first.get_or_insert(dt);
        if dt.is_nan() || dt < DT_COLLAPSE * first {
            use rayon::prelude::*;
            let (i, _) = (0..self.parts.len())
                .into_par_iter()
                .filter(|&i| self.parts.kind[i] == Kind::Fluid)
                .map(|i| (i, self.parts.a[i].length() + self.parts.v[i].length() / first.max(f64::MIN_POSITIVE)))
                .reduce(|| (0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 || (b.1 == a.1 && b.0 < a.0) { b } else { a });
            return Err(SimError::Unstable {
                step: self.steps + 1,
                time: self.time,
                id: self.parts.id.get(i).copied().unwrap_or(0),
                x: self.parts.x.get(i).map_or(f64::NAN, |x| x.x),
                y: self.parts.x.get(i).map_or(f64::NAN, |x| x.y),
                quantity: "time step",
                value: dt,
                limit: format!(
                    "at least {DT_COLLAPSE:e} of the first step's {first:.6e} s (limits: CFL {:.3e}, viscous {:.3e}, force {:.3e} s)",
                    lim.cfl, lim.viscous, lim.force
                ),
            });
        }
        // Per-level stepping: the cycle has 2^top substeps of dt; one global step: one.
        let top = self.assign_bins(dt, &mut t);
        sw.lap(&mut t.integrate);
        let mut moved: Vec<DVec2> = Vec::new();
        let correct = self.params.shift.is_some_and(|s| s.correction == shifting::ShiftCorrection::Velocity);
        for s in 0..(1u32 << top) {
            let sub = integrate::Substep { dt0: dt, s };
            let mut sw = Stopwatch::start();
            integrate::kick_drift_predict(&mut self.parts, sub, &self.params.domain, correct);
            let d = self.move_rigid(self.time, dt);
            moved.resize(d.len(), DVec2::ZERO);
            moved.iter_mut().zip(&d).for_each(|(m, d)| *m += *d);
            open::exchange(
                &mut self.parts,
                &self.params.open,
                &self.params.domain,
                self.time + dt,
                &mut self.open_state,
            );
            sw.lap(&mut t.integrate);

            let resort = self.take_resort();
            self.sort_and_find_neighbours(resort, &mut t, self.time + dt);
            self.evaluate_rates(&mut t, self.time + dt, sub);

            let mut sw = Stopwatch::start();
            integrate::final_kick(&mut self.parts, sub);
            sw.lap(&mut t.integrate);
            self.time += dt;
            self.steps += 1;
        }
        self.cycles += 1;
        self.last_dt = lim;
        let mut sw = Stopwatch::start();

        let margin = 4.0 * kernel::SUPPORT * self.parts.h_max();
        let bad = diagnostics::check_stability(
            &self.parts,
            &self.params.domain,
            self.params.eos.rho0,
            self.params.density_bound,
            margin,
        );
        sw.lap(&mut t.check);
        if bad.is_none() {
            self.move_attached_zones(&moved);
            self.refine_pass(&mut t, false);
        }
        self.last_times = t;
        self.total_times.add(&t);
        match bad {
            None => Ok(()),
            Some(v) => Err(SimError::Unstable {
                step: self.steps,
                time: self.time,
                id: self.parts.id[v.slot],
                x: self.parts.x[v.slot].x,
                y: self.parts.x[v.slot].y,
                quantity: v.quantity,
                value: v.value,
                limit: v.limit,
            }),
        }
    }
}
