//! Points on each side of the stability edges that docs/results/2026-12-22-stability-maps.md states from the
//! stability maps (`studies/stability_dam_xi_c0.toml`): the dam break without density
//! diffusion blows up at c0 / u_max = 40, and is stopped with a diagnostic naming step,
//! particle, quantity and bound; with the shipped xi = 0.2 the same speed of sound is stable.
//! The map measured the blow-up at t = 0.276 s; the test allows any time before 0.5 s.

use crate::common;
use common::*;

fn dam(xi: &str) -> vrsph::scene::SceneSource {
    case("dam_break.toml", &["fluid.c0=112", &format!("physics.density_diffusion.xi={xi}"), "time.end=0.5"])
}

#[test]
fn dam_break_without_diffusion_blows_up_at_c0_forty_times_u_max() {
    let mut sim = dam("0").scene.build(2);
    let err = loop {
        if sim.time >= 0.5 {
            panic!("xi = 0 at c0 = 40 u_max ran to t = 0.5: the documented edge moved");
        }
        if let Err(e) = sim.step() {
            break e.to_string();
        }
    };
    assert!(sim.time > 0.1, "blew up at t = {} (the map: 0.276 s)", sim.time);
    for word in ["step", "particle", "density", "expected"] {
        assert!(err.contains(word), "{err}");
    }
}

#[test]
fn dam_break_with_the_shipped_diffusion_is_stable_at_c0_forty_times_u_max() {
    let mut sim = dam("0.2").scene.build(2);
    while sim.time < 0.5 {
        sim.step().unwrap_or_else(|e| panic!("xi = 0.2 at c0 = 40 u_max: {e}"));
    }
}

#[test]
fn a_collapsing_time_step_stops_the_run_with_a_diagnostic() {
    // One particle's acceleration runs away (set by hand to 1e30 m/s^2 after a normal step):
    // the force limit 0.25 sqrt(h / |a|) then asks for a step 1e-14 of the first one, which is
    // diagnosed at once (below 1e-6 of the first step) instead of crawling on for ever.
    let mut sim = case("taylor_green.toml", &["resolution.dx=0.04"]).scene.build(1);
    sim.step().unwrap();
    let (t, steps) = (sim.time, sim.steps);
    let k = 37;
    sim.parts.a[k] = glam::DVec2::new(1e30, 0.0);
    let err = sim.step().expect_err("a collapsed step must stop the run").to_string();
    assert!(err.contains("time step") && err.contains("force"), "{err}");
    assert!(err.contains(&format!("particle {}", sim.parts.id[k])), "{err}");
    assert_eq!((sim.time, sim.steps), (t, steps), "nothing advanced");
}

#[test]
fn the_stability_check_names_the_lowest_unsound_fluid_slot() {
    // The check scans the store in chunks of slots (4096) in parallel and must report the
    // lowest-slot fluid particle that fails, whichever chunk finds one first, and skip the
    // particles that are not fluid. A store of 10 000 sound particles, then failures placed
    // on both sides of a chunk edge.
    use glam::DVec2;
    use vrsph::sim::diagnostics::check_stability;
    use vrsph::sim::particles::{Kind, NewParticle, Particles};
    let d = vrsph::sim::domain::Domain { min: DVec2::ZERO, max: DVec2::splat(1.0), periodic: [false, false] };
    let mut p = Particles::new();
    for i in 0..10_000 {
        let x = DVec2::new((i % 100) as f64 * 0.01, (i / 100) as f64 * 0.01);
        let kind = if i % 7 == 3 { Kind::Wall } else { Kind::Fluid };
        p.push(NewParticle { x, v: DVec2::ZERO, rho: 1000.0, m: 0.1, h: 0.013, kind, level: 0, group: 0, open: 0 });
    }
    let check = |p: &Particles| check_stability(p, &d, 1000.0, 0.5, 0.1).map(|v| (v.slot, v.quantity));
    assert_eq!(check(&p), None, "a sound store");
    // A wall particle out of bounds is not the fluid's failure (slot 4091 is a wall).
    assert_eq!(p.kind[4091], Kind::Wall);
    p.rho[4091] = 5000.0;
    assert_eq!(check(&p), None, "a wall particle failed the check");
    p.rho[9000] = 2000.0;
    assert_eq!(check(&p), Some((9000, "density rho/rho0 - 1")));
    p.v[4096].x = f64::NAN;
    assert_eq!(check(&p), Some((4096, "velocity")));
    p.x[4095].y = -1.0;
    assert_eq!(check(&p), Some((4095, "position y")));
    p.x[18].x = f64::INFINITY;
    assert_eq!(check(&p), Some((18, "position")));
}
