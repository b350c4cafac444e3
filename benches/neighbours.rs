//! Neighbour-list rebuilds on a mixed-resolution state: one cell grid sized by the coarsest
//! support (the former search) against one grid per smoothing-length class (`LevelGrids`, what
//! the solver uses), on the refined Taylor-Green vortex after its zone has split (h ratio 2) and
//! on the uniform one (a single class: both searches are the same). Checks that both give the
//! same lists, then prints the median of 7 timings of 20 rebuilds each.
//!
//! `cargo bench --bench neighbours` (BENCHMARKS.md, "Neighbour search for mixed h").

use std::time::Instant;
use vrsph::scene::SceneSource;
use vrsph::sim::kernel::SUPPORT;
use vrsph::sim::neighbors::{CellGrid, LevelGrids, NeighborList};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    for (case, levels3) in [
        ("cases/taylor_green_refined.toml", true),
        ("cases/taylor_green_refined.toml", false),
        ("cases/taylor_green.toml", false),
    ] {
        let mut src = SceneSource::open(std::path::Path::new(case), &[]).expect("case");
        if levels3 {
            // A third level: dx/4 over the centre [0.4, 0.6]^2 (h ratio 4 to the base).
            let mut z = src.scene.zones[0].clone();
            assert_eq!(z.dx, 0.01, "the case's zone");
            (z.shape, z.dx) =
                (vrsph::sim::refinement::zones::ZoneShape::Box { min: [0.4, 0.4], max: [0.6, 0.6] }, 0.005);
            src.scene.zones.push(z);
            src.validate().expect("three levels");
        }
        let mut sim = src.scene.build(2);
        for _ in 0..60 {
            sim.step().expect("stable");
        }
        let (parts, domain) = (&sim.parts, sim.params.domain);
        let margin = 0.3 * parts.h_min();
        let (mut grid, mut levels) = (CellGrid::default(), LevelGrids::default());
        let (mut a, mut b) = (NeighborList::default(), NeighborList::default());
        let single = |grid: &mut CellGrid, nl: &mut NeighborList| {
            grid.build(parts, &domain, SUPPORT * parts.h_max() + margin);
            nl.build_with_margin(grid, parts, &domain, margin);
        };
        let multi = |levels: &mut LevelGrids, nl: &mut NeighborList| {
            levels.build(parts, &domain, margin);
            nl.build_levels(levels, parts, &domain, margin);
        };
        single(&mut grid, &mut a);
        multi(&mut levels, &mut b);
        let mut pairs = 0usize;
        for i in 0..parts.len() {
            let (mut x, mut y) = (a.of(i).to_vec(), b.of(i).to_vec());
            x.sort();
            y.sort();
            assert_eq!(x, y, "particle {i}");
            pairs += x.len();
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("pool");
        let time = |f: &mut dyn FnMut()| {
            median(
                (0..7)
                    .map(|_| {
                        let t = Instant::now();
                        for _ in 0..20 {
                            f();
                        }
                        t.elapsed().as_secs_f64() / 20.0
                    })
                    .collect(),
            )
        };
        let (ts, tm) =
            pool.install(|| (time(&mut || single(&mut grid, &mut a)), time(&mut || multi(&mut levels, &mut b))));
        println!(
            "{case}{}: {} particles, {} classes, {pairs} list entries; rebuild: one grid {:.3} ms, class grids {:.3} ms, ratio {:.2}",
            if levels3 { " + a dx/4 zone" } else { "" },
            parts.len(),
            levels.classes(),
            ts * 1e3,
            tm * 1e3,
            ts / tm
        );
    }
}
