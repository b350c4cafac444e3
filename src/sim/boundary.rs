//! Solid walls of boundary particles (Adami, Hu & Adams 2012, J. Comput. Phys. 231).
//!
//! Each wall particle `w` gathers its fluid neighbours `f` and takes
//!
//! ```text
//! p_w   = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf ] / sum_f W_wf      (Adami eq. 27)
//! rho_w = EOS^-1(p_w)
//! v~_w  = sum_f v_f W_wf / sum_f W_wf,   v^_w = 2 v_w - v~_w                            (no-slip, eq. 22-23)
//! ```
//!
//! A free-slip wall (`slip = true`) takes `v^_w = v~_w` instead: the viscous term then sees the
//! fluid's own velocity on the wall's side and no shear from it, a zero-gradient condition on the
//! velocity along the wall. (The other usual free-slip treatment leaves the wall out of the
//! viscous sum; giving it the fluid's velocity keeps the sum over the full support, so a flow
//! along the wall is not slowed by a truncated Laplacian either.)
//!
//! The pressure is floored where the scene asks (`fluid.wall_pressure_floor`), nowhere by
//! default: a floor at 0 in a flow whose pressure is a gauge pressure (a channel with its
//! outlet at 0) removed the suction on most of a cylinder's surface (54 of its 66 wall
//! particles at the floor in Schafer-Turek 2D-2 at t = 1.6 s) and with it most of the lift.
//!
//! `W_wf = W(r_wf, h_w)`. The prescribed wall velocity `v_w` enters the continuity equation
//! (no penetration), the extrapolated `v^_w` the viscous term (no slip). A wall with no fluid
//! neighbour keeps `p = p_b`, `rho = rho0`, `v^ = v_w`.

use super::diagnostics::slot_chunks;
use super::domain::Domain;
use super::eos::Tait;
use super::kernel::Kernel;
use super::neighbors::NeighborList;
use super::particles::{Kind, Particles};
use glam::DVec2;
use rayon::prelude::*;

/// Updates `p`, `rho_eval` and `v_eval` of every wall particle from the fluid's evaluation state
/// (of those with `only[i]`, when given: the rest keep their values). `floor` is the lowest
/// wall pressure (Pa; `None`: none), `g` the body force (m/s^2), `accel(group, x)` the
/// acceleration of the wall particle of `group` at `x` (m/s^2; zero for fixed and uniformly
/// moving walls), `slip[group]` whether the group is a free-slip wall (past the end: no-slip).
#[allow(clippy::too_many_arguments)]
pub fn extrapolate_walls(
    parts: &mut Particles,
    nbrs: &NeighborList,
    domain: &Domain,
    kernel: &Kernel,
    eos: &Tait,
    floor: Option<f64>,
    g: DVec2,
    accel: &(dyn Fn(u16, DVec2) -> DVec2 + Sync),
    slip: &[bool],
    only: Option<&[bool]>,
) {
    let (x, h, kind, v, group) = (&parts.x, &parts.h, &parts.kind, &parts.v, &parts.group);
    let (p_f, rho_f, v_f) = (&parts.p, &parts.rho_eval, &parts.v_eval);
    let out: Vec<(usize, f64, f64, DVec2)> = slot_chunks(parts.len(), 256)
        .flat_map_iter(|r| r.filter(|&i| kind[i] == Kind::Wall && only.is_none_or(|o| o[i])))
        .map(|i| {
            let (mut sw, mut sp, mut srx, mut sv) = (0.0, 0.0, DVec2::ZERO, DVec2::ZERO);
            for &j in nbrs.of(i) {
                let j = j as usize;
                let d = domain.delta(x[i], x[j]);
                let w = kernel.w(d.length(), h[i]);
                sw += w;
                sp += p_f[j] * w;
                srx += rho_f[j] * w * d;
                sv += v_f[j] * w;
            }
            if sw > 0.0 {
                let p = (sp + (g - accel(group[i], x[i])).dot(srx)) / sw;
                let p = floor.map_or(p, |f| p.max(f));
                let v_fluid = sv / sw;
                let free = slip.get(group[i] as usize).copied().unwrap_or(false);
                (i, p, eos.density(p), if free { v_fluid } else { 2.0 * v[i] - v_fluid })
            } else {
                (i, eos.p_background, eos.rho0, v[i])
            }
        })
        .collect();
    for (i, p, rho, vhat) in out {
        parts.p[i] = p;
        parts.rho_eval[i] = rho;
        parts.rho[i] = rho;
        parts.v_eval[i] = vhat;
    }
}
