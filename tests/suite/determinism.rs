//! The same case gives bitwise-equal state with 1 and with 2 threads (the determinism contract:
//! no reduction order or scheduling reaches the physics). Covered: walls, gravity, density
//! diffusion and the periodic re-sort (dam break); Taylor-Green with Xu shifting; the refined
//! Taylor-Green with Fickian shifting, splits and merges, and a wall moving through it, with one
//! global step and with per-level steps.

use crate::common;
use common::*;
use vrsph::scene::SceneSource;

/// Positions, velocities, densities, masses, h and ids after `steps` steps, the time, the
/// kinetic energy, the rebuilds' causes, and the run's split and merge counts.
fn state(src: &SceneSource, threads: usize, steps: usize) -> (Vec<u64>, [u64; 2]) {
    let mut sim = src.scene.build(threads);
    for _ in 0..steps {
        sim.step().expect("stable");
    }
    let p = &sim.parts;
    let mut bits = Vec::new();
    for i in 0..p.len() {
        bits.extend([p.x[i].x, p.x[i].y, p.v[i].x, p.v[i].y, p.rho[i], p.m[i], p.h[i]].map(f64::to_bits));
        bits.push(p.id[i]);
    }
    bits.push(sim.time.to_bits());
    bits.push(sim.diagnostics().kinetic_energy.to_bits());
    // Why the lists were rebuilt: the farthest particle is found the same way on any thread count.
    let c = sim.rebuild_causes();
    bits.extend([c.particle_set, c.resort, c.moved_by_shifting]);
    bits.extend(&c.moved_by_level);
    (bits, [sim.total_refine.splits, sim.total_refine.merges])
}

fn same_with_one_and_two_threads(name: &str, src: &SceneSource, steps: usize) -> [u64; 2] {
    let (a, ra) = state(src, 1, steps);
    let (b, rb) = state(src, 2, steps);
    assert!(a == b, "{name}: state differs between 1 and 2 threads");
    assert_eq!(ra, rb, "{name}: refinement counts differ");
    ra
}

#[test]
fn bitwise_equal_with_one_and_two_threads() {
    // Determinism: the same case gives bit-identical states with one and two threads (dam break;
    // jittered Taylor-Green with Xu shifting).
    same_with_one_and_two_threads("dam break", &case("dam_break.toml", &["resolution.dx=0.02"]), 60);
    let xu = case("taylor_green.toml", &["resolution.dx=0.04", "physics.shifting.model=xu", "physics.shifting.beta=1"]);
    assert!(xu.scene.physics.shifting.is_some());
    same_with_one_and_two_threads("Taylor-Green, Xu shifting", &jittered(xu, 0.1), 60);
}

#[test]
fn bitwise_equal_with_refinement_shifting_and_a_moving_wall() {
    // The refined Taylor-Green at half its resolution (base 25 x 25, zone at dx/2), a 5%-jittered
    // start, and a box wall moving through the zone at 1 m/s (it pushes particles across the
    // zone's edge, so they split and merge).
    let walled = case_with("taylor_green_refined.toml", &moving_box([0.1, 0.45], [0.2, 0.55]));
    let src = half_resolution_refined(jittered(walled, 0.05));
    assert!(src.scene.physics.shifting.is_some());
    let [splits, merges] = same_with_one_and_two_threads("refined Taylor-Green", &src, 80);
    assert!(splits > 100 && merges > 0, "the run must split and merge: {splits} splits, {merges} merges");
}

#[test]
fn bitwise_equal_with_per_level_steps() {
    // The walled, refined Taylor-Green of the test above with per-level stepping: the bins, the
    // substeps and the partial rate passes give the same bits with 1 and 2 threads.
    let walled = case_with("taylor_green_refined.toml", &moving_box([0.1, 0.45], [0.2, 0.55]));
    let src = edited(half_resolution_refined(jittered(walled, 0.05)), |s| {
        s.time.multi_step = vrsph::scene::MultiStep::Levels;
    });
    let [splits, _] = same_with_one_and_two_threads("refined Taylor-Green, per-level steps", &src, 40);
    assert!(splits > 100, "{splits} splits");
}

#[test]
fn bitwise_equal_with_a_moving_body_and_its_zone() {
    // Determinism: the moving square (a body on the SPHERIC 6 law, Xu shifting, its zone
    // travelling with it) from t = 0.45 s, when the square moves and particles split ahead of
    // it and merge behind: 1 and 2 threads give bit-identical states, body loads included.
    let src = case("moving_square.toml", &[]);
    assert!(!src.scene.bodies.is_empty() && !src.scene.zones.is_empty());
    let mut one = src.scene.build(1);
    let mut two = src.scene.build(2);
    while one.time < 0.45 {
        one.step().unwrap();
        two.step().unwrap();
    }
    for _ in 0..40 {
        one.step().unwrap();
        two.step().unwrap();
    }
    let bits = |s: &vrsph::sim::Simulation| -> Vec<u64> {
        let p = &s.parts;
        let mut v: Vec<u64> = (0..p.len())
            .flat_map(|i| [p.x[i].x, p.x[i].y, p.v[i].x, p.v[i].y, p.rho[i], p.m[i]])
            .map(f64::to_bits)
            .collect();
        v.extend(s.loads.iter().flat_map(|l| [l.force.x, l.force.y]).map(f64::to_bits));
        v
    };
    assert_eq!(one.parts.len(), two.parts.len());
    assert!(bits(&one) == bits(&two), "1 and 2 threads differ");
    assert!(one.total_refine.splits > 0 && one.total_refine.merges > 0, "{:?}", one.total_refine);
}
