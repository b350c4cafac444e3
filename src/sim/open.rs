//! Open boundaries: velocity inlets and outlets with buffer layers, after Tafuni, Dominguez,
//! Vacondio and Crespo (2018, CMAME 342, "A versatile algorithm for the treatment of open
//! boundary conditions in SPH", the scheme in DualSPHysics).
//!
//! An open boundary is a straight segment `a`-`b` of the domain's edge with a buffer of
//! `layers` lattice columns behind it (outside the fluid). Buffer particles ([`Kind::Buffer`])
//! are neighbours of the fluid like any fluid particle, but are not integrated: their state is
//! prescribed or extrapolated every rate pass, and they drift with their own velocity.
//!
//! ```text
//! ghost node  x_g = x_b + 2 d_b n          (d_b < 0: the buffer particle's signed distance,
//!                                           n: the boundary's inward unit normal)
//! [ sum V_j W_j            sum V_j (x_j - x_g) W_j      ] [ f_g     ]   [ sum V_j f_j W_j     ]
//! [ sum V_j grad W_j   sum V_j (x_j - x_g) (x) grad W_j ] [ grad f_g ] = [ sum V_j f_j grad W_j ]
//! ```
//!
//! over the fluid `j` within the buffer particle's support of the ghost node (`W_j = W(x_g -
//! x_j, h_b)`, `V_j = m_j / rho_j`), the first-order corrected interpolation of Liu & Liu
//! (2006) that Tafuni et al. use, falling back to the Shepard value (zeroth order) where the
//! scaled determinant is below 1e-3 (their threshold).
//!
//! - **Inlet**: the velocity is prescribed (a profile over the segment times a smooth start),
//!   the pressure extrapolated to first order, `p_b = p_g + (x_b - x_g) . grad p_g` (plus the
//!   hydrostatic `rho0 g . (x_b - x_g)` the gradient already holds). A buffer particle that
//!   crosses the segment into the fluid becomes fluid (counted in `mass_in`), and a new buffer
//!   particle starts `layers dx` behind it.
//! - **Outlet**: a fluid particle that crosses the segment outwards becomes a buffer particle
//!   (counted in `mass_out`); its velocity is the ghost node's (zero normal gradient: the
//!   "do-nothing" outflow), with the normal component kept outflowing, and its pressure the
//!   ghost node's or a prescribed one. Past the buffer's end it is removed.
//!
//! Particles are added and removed only when the neighbour lists are rebuilt
//! ([`materialise`]), so the open boundaries add no rebuilds: the buffer is deeper than the
//! kernel support by the lists' skin, and a column that has entered the fluid leaves its
//! replacement waiting (as a [`Pending`] position) only at the buffer's far end, which no fluid
//! particle sees.

use super::diagnostics::slot_chunks;
use super::domain::Domain;
use super::eos::Tait;
use super::kernel::{Kernel, SUPPORT};
use super::neighbors::LevelGrids;
use super::particles::{Kind, NewParticle, Particles};
use glam::DVec2;
use rayon::prelude::*;

/// The inflow velocity profile across an inlet, along its inward normal (m/s).
#[derive(Clone, Debug, PartialEq)]
pub enum Profile {
    /// The same speed everywhere.
    Uniform(f64),
    /// `u(s) = 4 u_max s (L - s) / L^2`, `s` the distance from `a` along the segment of length
    /// `L` (mean `2/3 u_max`).
    Parabolic(f64),
    /// Piecewise linear in `s` (m from `a`), held constant beyond the ends; `(s, u)` sorted by `s`.
    Table(Vec<(f64, f64)>),
}

impl Profile {
    /// The speed at `s` metres from `a` along a segment of length `len` (m/s).
    pub fn speed(&self, s: f64, len: f64) -> f64 {
        match self {
            Profile::Uniform(u) => *u,
            Profile::Parabolic(u_max) => {
                let s = s.clamp(0.0, len);
                4.0 * u_max * s * (len - s) / (len * len)
            }
            Profile::Table(t) => match t.iter().position(|&(sk, _)| sk > s) {
                None => t.last().map_or(0.0, |p| p.1),
                Some(0) => t[0].1,
                Some(k) => {
                    let ((s0, u0), (s1, u1)) = (t[k - 1], t[k]);
                    u0 + (u1 - u0) * (s - s0) / (s1 - s0)
                }
            },
        }
    }
}

/// What an open boundary prescribes.
#[derive(Clone, Debug, PartialEq)]
pub enum OpenKind {
    /// A velocity inlet.
    Inlet {
        /// The velocity profile at full speed.
        profile: Profile,
        /// Smooth start (s): the speed is scaled by `sin^2(pi t / (2 ramp))` until `ramp`.
        ramp: f64,
        /// A live factor on the profile (the explorer's inflow slider; 1 in a file).
        scale: f64,
    },
    /// An outlet.
    Outlet {
        /// Prescribed pressure (Pa, as the equation of state gives it, background included);
        /// `None`: extrapolated with zero normal gradient.
        pressure: Option<f64>,
        /// With a prescribed pressure: let outgoing plane waves leave, `p_b = p_out + rho0 c0
        /// (u_n - u_ref)`, `u_n` the buffer's mean outflow speed, `u_ref` the speed that carries
        /// away the inlets' volume rate through the absorbing outlets; false: the pressure is
        /// held (and reflects a wave with the opposite sign).
        absorbing: bool,
    },
}

/// One open boundary, as the solver sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenBoundary {
    /// Segment start (m).
    pub a: DVec2,
    /// Segment end (m).
    pub b: DVec2,
    /// Inward unit normal (into the fluid).
    pub normal: DVec2,
    /// Buffer depth behind the segment (m): `layers dx`.
    pub depth: f64,
    /// The buffer's lattice spacing (m).
    pub dx: f64,
    /// The buffer particles' smoothing length (m).
    pub h: f64,
    /// Their refinement level.
    pub level: u8,
    /// Inlet or outlet.
    pub kind: OpenKind,
}

impl OpenBoundary {
    /// Unit tangent from `a` to `b`.
    pub fn tangent(&self) -> DVec2 {
        (self.b - self.a).normalize_or_zero()
    }

    /// Segment length (m).
    pub fn len(&self) -> f64 {
        (self.b - self.a).length()
    }

    /// `(s, d)`: the distance of `x` along the segment from `a`, and its signed distance from
    /// the segment's line (positive on the fluid side), both in m.
    pub fn coords(&self, x: DVec2, domain: &Domain) -> (f64, f64) {
        let r = domain.delta(x, self.a);
        (r.dot(self.tangent()), r.dot(self.normal))
    }

    /// Whether `s` lies over the segment.
    fn spans(&self, s: f64) -> bool {
        s >= 0.0 && s <= self.len()
    }

    /// Inflow velocity at `s` and time `t` (m/s); zero for an outlet.
    pub fn inflow(&self, s: f64, t: f64) -> DVec2 {
        match &self.kind {
            OpenKind::Inlet { profile, ramp, scale } => {
                let r =
                    if *ramp > 0.0 && t < *ramp { (0.5 * std::f64::consts::PI * t / ramp).sin().powi(2) } else { 1.0 };
                self.normal * (scale * r * profile.speed(s, self.len()))
            }
            OpenKind::Outlet { .. } => DVec2::ZERO,
        }
    }

    /// The volume rate an inlet delivers at time `t` (m^2/s, per metre of depth): its buffer
    /// columns' speeds times the spacing, as the particles bring it; 0 for an outlet.
    pub fn volume_rate(&self, t: f64) -> f64 {
        if !self.is_inlet() {
            return 0.0;
        }
        (0..self.columns()).map(|k| self.inflow((k as f64 + 0.5) * self.dx, t).dot(self.normal)).sum::<f64>() * self.dx
    }

    /// Buffer columns along the segment: `len / dx`, at least one.
    pub fn columns(&self) -> usize {
        (self.len() / self.dx).round().max(1.0) as usize
    }

    /// Whether this is an absorbing outlet.
    pub fn absorbs(&self) -> bool {
        matches!(self.kind, OpenKind::Outlet { pressure: Some(_), absorbing: true })
    }

    /// Whether this is an inlet.
    pub fn is_inlet(&self) -> bool {
        matches!(self.kind, OpenKind::Inlet { .. })
    }

    /// The buffer's lattice at `t = 0`: `depth / dx` columns behind the segment, centred on the
    /// lattice `a + (k + 1/2) dx t - (l + 1/2) dx n`.
    pub fn buffer_sites(&self) -> Vec<DVec2> {
        let (cols, layers) = (self.columns(), self.layers());
        let mut out = Vec::with_capacity(cols * layers);
        for l in 0..layers {
            for k in 0..cols {
                out.push(self.buffer_site(k, l));
            }
        }
        out
    }

    /// Buffer columns behind the segment, `depth / dx`.
    pub fn layers(&self) -> usize {
        (self.depth / self.dx).round() as usize
    }

    /// The buffer's lattice site of column `k` along the segment and layer `l` behind it.
    pub fn buffer_site(&self, k: usize, l: usize) -> DVec2 {
        self.a + (k as f64 + 0.5) * self.dx * self.tangent() - (l as f64 + 0.5) * self.dx * self.normal
    }
}

/// A buffer particle waiting to be added at the next neighbour rebuild: the replacement of an
/// inlet particle that entered the fluid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pending {
    /// Where it starts (m), at time `t`.
    pub x: DVec2,
    /// When it was due (s).
    pub t: f64,
    /// Its open boundary.
    pub open: u16,
}

/// The mass budget and the waiting particles of the open boundaries.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OpenState {
    /// Fluid mass that entered through inlets since the start (kg/m).
    pub mass_in: f64,
    /// Fluid mass that left through outlets since the start (kg/m).
    pub mass_out: f64,
    /// Particles to add at the next rebuild.
    pub pending: Vec<Pending>,
    /// Buffer particles that entered the fluid, fluid particles that left, since the start.
    pub entered: u64,
    /// See `entered`.
    pub left: u64,
}

/// The scaled determinant below which the first-order interpolation falls back to Shepard's.
const DET_MIN: f64 = 1e-3;

/// Value and gradient of `f` at `xg` from the fluid, first-order corrected; the gradient is
/// `None` where the Shepard fallback gave the value. `None` when no fluid particle is within
/// the support.
#[allow(clippy::too_many_arguments)]
fn interpolate<const N: usize>(
    parts: &Particles,
    grids: &LevelGrids,
    domain: &Domain,
    kernel: &Kernel,
    xg: DVec2,
    h: f64,
    margin: f64,
    f: impl Fn(usize) -> [f64; N],
) -> Option<([f64; N], Option<[DVec2; N]>)> {
    // Rows: [W, grad_x W, grad_y W]; columns [1, (x_j - x_g)/h, (y_j - y_g)/h]: scaled by h so
    // that the determinant is dimensionless (-> Tafuni's threshold applies at any h).
    let mut m = [[0.0f64; 3]; 3];
    let mut rhs = [[0.0f64; 3]; N];
    let rad = SUPPORT * h;
    grids.for_each_candidate(xg, h, margin, |j| {
        let j = j as usize;
        if parts.kind[j] != Kind::Fluid {
            return;
        }
        let d = domain.delta(xg, parts.x[j]); // x_g - x_j
        let r = d.length();
        if r >= rad {
            return;
        }
        let vol = parts.m[j] / parts.rho_eval[j];
        let w = kernel.w(r, h) * vol * h * h;
        let g = d * (kernel.f(r, h) * vol * h * h * h); // h grad W, dimensionless
        let row = [w, g.x, g.y];
        let col = [1.0, -d.x / h, -d.y / h];
        for a in 0..3 {
            for b in 0..3 {
                m[a][b] += row[a] * col[b];
            }
        }
        let fj = f(j);
        for k in 0..N {
            for a in 0..3 {
                rhs[k][a] += row[a] * fj[k];
            }
        }
    });
    if m[0][0] <= 0.0 {
        return None;
    }
    let det = det3(&m);
    let mut val = [0.0; N];
    if det.abs() < DET_MIN {
        for k in 0..N {
            val[k] = rhs[k][0] / m[0][0];
        }
        return Some((val, None));
    }
    let mut grad = [DVec2::ZERO; N];
    for k in 0..N {
        let s = solve3(&m, &rhs[k], det);
        val[k] = s[0];
        grad[k] = DVec2::new(s[1], s[2]) / h;
    }
    Some((val, Some(grad)))
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Cramer's rule for `m s = r` with `det = det(m)`.
fn solve3(m: &[[f64; 3]; 3], r: &[f64; 3], det: f64) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let mut mc = *m;
        for row in 0..3 {
            mc[row][c] = r[row];
        }
        *o = det3(&mc) / det;
    }
    out
}

/// Sets the state of every buffer particle for a rate pass at time `t`: velocity, pressure and
/// density (`rho`, `rho_eval`, `p`, `v`, `v_eval`), from the fluid's evaluation state (its `p`
/// must be current). `g` is the body force (m/s^2), `margin` the lists' skin (m).
#[allow(clippy::too_many_arguments)]
pub fn extrapolate(
    parts: &mut Particles,
    grids: &LevelGrids,
    domain: &Domain,
    kernel: &Kernel,
    eos: &Tait,
    open: &[OpenBoundary],
    g: DVec2,
    t: f64,
    margin: f64,
) {
    let ps = &*parts;
    let out: Vec<(usize, f64, DVec2, f64)> = slot_chunks(ps.len(), 256)
        .flat_map_iter(|r| r.filter(|&i| ps.kind[i] == Kind::Buffer))
        .map(|i| {
            let ob = &open[ps.open[i] as usize];
            let (s, d) = ob.coords(ps.x[i], domain);
            let xg = ps.x[i] - 2.0 * d.min(0.0) * ob.normal;
            let dxb = domain.delta(ps.x[i], xg);
            let hydro = eos.rho0 * g.dot(dxb);
            match &ob.kind {
                OpenKind::Inlet { .. } => {
                    // The first-order gradient holds the hydrostatic part; the Shepard fallback
                    // has none and adds it explicitly.
                    let p = interpolate(ps, grids, domain, kernel, xg, ps.h[i], margin, |j| [ps.p[j]])
                        .map_or(eos.p_background, |(v, gr)| v[0] + gr.map_or(hydro, |gr| gr[0].dot(dxb)));
                    (i, d, ob.inflow(s, t), p)
                }
                OpenKind::Outlet { .. } => {
                    let got = interpolate(ps, grids, domain, kernel, xg, ps.h[i], margin, |j| {
                        [ps.p[j], ps.v_eval[j].x, ps.v_eval[j].y]
                    });
                    let (p, v) =
                        got.map_or((eos.p_background, ps.v[i]), |(v, _)| (v[0] + hydro, DVec2::new(v[1], v[2])));
                    // Keep the flow leaving: a buffer particle must not drift back into the fluid.
                    let vn = v.dot(ob.normal);
                    let v = if vn > 0.0 { v - vn * ob.normal } else { v };
                    (i, d, v, p)
                }
            }
        })
        .collect();
    // Absorbing outlets: the buffer's mean outflow speed now against the speed that carries
    // away what the inlets bring in (steady incompressible flow).
    let outlet_len: f64 = open.iter().filter(|ob| ob.absorbs()).map(OpenBoundary::len).sum();
    let mut fluct = vec![0.0; open.len()];
    if outlet_len > 0.0 {
        let u_ref = open.iter().map(|ob| ob.volume_rate(t)).sum::<f64>() / outlet_len;
        let mut sum = vec![(0.0, 0usize); open.len()];
        for &(i, d, v, _) in &out {
            let k = parts.open[i] as usize;
            // Only the buffer proper: particles past its end wait for removal at the next rebuild.
            if d > -open[k].depth {
                sum[k].0 -= v.dot(open[k].normal);
                sum[k].1 += 1;
            }
        }
        for (f, &(s, n)) in fluct.iter_mut().zip(&sum) {
            *f = if n > 0 { s / n as f64 - u_ref } else { 0.0 };
        }
    }
    for (i, _, v, p) in out {
        let k = parts.open[i] as usize;
        let p = match open[k].kind {
            // A plane wave leaving (p' = rho0 c0 u'_n) passes; no wave comes back.
            OpenKind::Outlet { pressure: Some(p_out), absorbing: true } => p_out + eos.rho0 * eos.c0 * fluct[k],
            OpenKind::Outlet { pressure: Some(p_out), absorbing: false } => p_out,
            _ => p,
        };
        let rho = eos.density(p);
        parts.v[i] = v;
        parts.v_eval[i] = v;
        parts.p[i] = p;
        parts.rho[i] = rho;
        parts.rho_eval[i] = rho;
    }
}

/// Moves particles across the open boundaries after a drift to time `t`: inlet buffer
/// particles that crossed into the fluid become fluid (their replacements wait in
/// `state.pending`), fluid particles that crossed an outlet become its buffer particles.
pub fn exchange(parts: &mut Particles, open: &[OpenBoundary], domain: &Domain, t: f64, state: &mut OpenState) {
    if open.is_empty() {
        return;
    }
    for i in 0..parts.len() {
        match parts.kind[i] {
            Kind::Buffer => {
                let k = parts.open[i] as usize;
                let ob = &open[k];
                if !ob.is_inlet() {
                    continue;
                }
                let (_, d) = ob.coords(parts.x[i], domain);
                if d >= 0.0 {
                    parts.kind[i] = Kind::Fluid;
                    parts.open[i] = 0;
                    parts.a[i] = DVec2::ZERO;
                    parts.a_x[i] = DVec2::ZERO;
                    parts.drho[i] = 0.0;
                    state.mass_in += parts.m[i];
                    state.entered += 1;
                    state.pending.push(Pending {
                        x: domain.wrap(parts.x[i] - ob.depth * ob.normal),
                        t,
                        open: k as u16,
                    });
                }
            }
            Kind::Fluid => {
                for (k, ob) in open.iter().enumerate() {
                    if ob.is_inlet() {
                        continue;
                    }
                    let (s, d) = ob.coords(parts.x[i], domain);
                    if d < 0.0 && d > -ob.depth && ob.spans(s) {
                        parts.kind[i] = Kind::Buffer;
                        parts.open[i] = k as u16;
                        parts.shift[i] = DVec2::ZERO;
                        state.mass_out += parts.m[i];
                        state.left += 1;
                        break;
                    }
                }
            }
            Kind::Wall => {}
        }
    }
}

/// At a neighbour rebuild: removes the outlet buffer particles past the buffer's end and adds
/// the pending inlet particles, advanced with the inflow to time `t`.
pub fn materialise(
    parts: &mut Particles,
    open: &[OpenBoundary],
    domain: &Domain,
    rho0: f64,
    t: f64,
    state: &mut OpenState,
) {
    if open.is_empty() {
        return;
    }
    let gone: Vec<bool> = (0..parts.len())
        .map(|i| {
            parts.kind[i] == Kind::Buffer && {
                let ob = &open[parts.open[i] as usize];
                let (s, d) = ob.coords(parts.x[i], domain);
                d <= -ob.depth || (!ob.is_inlet() && !(-ob.dx..=ob.len() + ob.dx).contains(&s))
            }
        })
        .collect();
    if gone.iter().any(|&g| g) {
        parts.remove_marked(&gone);
    }
    for p in state.pending.drain(..) {
        let ob = &open[p.open as usize];
        let (s, _) = ob.coords(p.x, domain);
        let v = ob.inflow(s, t);
        let m = rho0 * ob.dx * ob.dx;
        parts.push(NewParticle {
            x: domain.wrap(p.x + (t - p.t) * v),
            v,
            rho: rho0,
            m,
            h: ob.h,
            kind: Kind::Buffer,
            level: ob.level,
            group: 0,
            open: p.open,
        });
    }
}
