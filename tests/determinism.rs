//! The same case gives bitwise-equal state with 1 and with 2 threads.

mod common;
use common::*;

fn state(name: &str, sets: &[&str], threads: usize, steps: usize) -> Vec<u64> {
    let src = case(name, sets);
    let mut sim = src.scene.build(threads);
    for _ in 0..steps {
        sim.step().expect("stable");
    }
    let p = &sim.parts;
    let mut bits = Vec::new();
    for i in 0..p.len() {
        bits.extend([p.x[i].x, p.x[i].y, p.v[i].x, p.v[i].y, p.rho[i]].map(f64::to_bits));
        bits.push(p.id[i]);
    }
    bits.push(sim.time.to_bits());
    bits.push(sim.diagnostics().kinetic_energy.to_bits());
    bits
}

#[test]
fn bitwise_equal_with_one_and_two_threads() {
    // The dam break exercises walls, gravity, diffusion and the periodic re-sort (every 20 steps).
    for (name, sets) in
        [("dam_break.toml", &["resolution.dx=0.02"][..]), ("taylor_green.toml", &["resolution.dx=0.04"][..])]
    {
        let a = state(name, sets, 1, 60);
        let b = state(name, sets, 2, 60);
        assert!(a == b, "{name}: state differs between 1 and 2 threads");
    }
}
