//! Throughput benchmark: the default case, Taylor-Green (its kernel and h/dx unless `--set`),
//! at about 10k, 40k and 160k particles with 1 and 2 threads. Reports particle-steps and pair
//! interactions per second (median of repeated runs measured in one process) and the 1 -> 2
//! thread speed-up (of the pair-once pass, the solver's default), and the pair-once pass against
//! the gather, paired (each repetition runs both, the gather first).
//!
//! `cargo bench --bench throughput` (add `-- --quick` for fewer repetitions, `-- --skin X` to
//! set the neighbour lists' Verlet skin in units of h_min; the scene default is 0.3, 0 rebuilds
//! the lists every step; `-- --set KEY=VALUE` (repeatable) to override a declared parameter of
//! the case, e.g. `--set physics.shifting.beta=0` for the case without shifting).

use std::path::Path;
use std::time::Instant;
use vrsph::scene::SceneSource;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let reps = if quick { 3 } else { 5 };
    let args: Vec<String> = std::env::args().collect();
    let skin: Option<f64> =
        args.iter().position(|a| a == "--skin").and_then(|k| args.get(k + 1)).and_then(|v| v.parse().ok());
    let sets: Vec<String> = args.windows(2).filter(|w| w[0] == "--set").map(|w| w[1].clone()).collect();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/taylor_green.toml");
    let res = SceneSource::open(&path, &sets).expect("scene").scene.resolution;
    println!(
        "# Taylor-Green, {}, h/dx {}; median of {reps} runs each; skin {}; sets {sets:?}",
        res.kernel.name(),
        res.h_over_dx,
        skin.map_or("0.3 (default)".to_string(), |s| s.to_string())
    );
    println!(
        "{:>8} {:>7} {:>10} {:>6} {:>14} {:>16} {:>10} {:>12}",
        "N", "threads", "pass", "steps", "Mpart-steps/s", "Minteractions/s", "us/step", "nbr share"
    );
    let mut per_n = Vec::new();
    for (dx, steps) in [(0.01, 60), (0.005, 30), (0.0025, 12)] {
        let mut all = vec![format!("resolution.dx={dx}")];
        all.extend(sets.iter().cloned());
        let src = SceneSource::open(&path, &all).expect("scene");
        let mut rates = [0.0; 2];
        for (k, threads) in [1usize, 2].into_iter().enumerate() {
            // Paired: each repetition runs the gather, then the pair-once pass (`pair_once.rs`).
            let mut ps = [Vec::new(), Vec::new()];
            let mut ip = [Vec::new(), Vec::new()];
            let mut share = [Vec::new(), Vec::new()];
            let mut n = 0;
            for _ in 0..reps {
                for (mode, once) in [false, true].into_iter().enumerate() {
                    let mut sim = src.scene.build(threads);
                    if let Some(s) = skin {
                        sim.params.skin = s;
                    }
                    sim.set_pair_once(once);
                    sim.step().expect("warm-up step");
                    n = sim.parts.fluid_count();
                    let i0 = sim.interactions;
                    let t0 = sim.total_times;
                    let start = Instant::now();
                    for _ in 0..steps {
                        sim.step().expect("stable");
                    }
                    let secs = start.elapsed().as_secs_f64();
                    ps[mode].push((n * steps) as f64 / secs);
                    ip[mode].push((sim.interactions - i0) as f64 / secs);
                    share[mode].push((sim.total_times.neighbours - t0.neighbours) / secs);
                }
            }
            let m = [median(ps[0].clone()), median(ps[1].clone())];
            rates[k] = m[1];
            for (mode, name) in ["gather", "pair once"].into_iter().enumerate() {
                println!(
                    "{:>8} {:>7} {:>10} {:>6} {:>14.3} {:>16.1} {:>10.0} {:>11.0}%",
                    n,
                    threads,
                    name,
                    steps,
                    m[mode] / 1e6,
                    median(ip[mode].clone()) / 1e6,
                    n as f64 / m[mode] * 1e6,
                    100.0 * median(share[mode].clone())
                );
            }
            let ratio: Vec<f64> = ps[1].iter().zip(&ps[0]).map(|(o, g)| o / g).collect();
            println!("{:>8} pair once / gather, {threads} thread(s): {:.2}x (median of the pairs)", "", median(ratio));
        }
        per_n.push((src.scene.particles().fluid_count(), rates));
        println!("{:>8} speed-up 1 -> 2 threads: {:.2}x", "", rates[1] / rates[0]);
    }
    // Cost growth with N: time per step scales as N^alpha between successive sizes.
    for w in per_n.windows(2) {
        let ((n0, r0), (n1, r1)) = (w[0], w[1]);
        let alpha = 1.0 + (r0[1] / r1[1]).ln() / (n1 as f64 / n0 as f64).ln();
        println!("cost per step grows as N^{alpha:.2} from N = {n0} to {n1} (2 threads)");
    }
}
