//! Bodies: prescribed motion, the load from the fluid, and its balance with the fluid's
//! momentum.

use crate::common;

use common::{case, edited, scene};
use glam::DVec2;
use vrsph::sim::particles::Kind;

/// A closed 1 x 1 m tank of water under gravity with a disk of radius `r` at (0.5, 0.5) and
/// the body table `motion` (TOML lines after `[body.motion]`).
fn tank_with_disk(dx: f64, r: f64, motion: &str, extra: &str) -> String {
    format!(
        r#"version = 1
name = "disk"
[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
[fluid]
rho0 = 1000.0
u_max = 3.2
c0 = 32.0
[resolution]
dx = {dx}
kernel = "cubic_spline"
[time]
end = 1.0
[physics.viscosity]
nu = 1.0e-3
[physics.body_force]
y = -9.81
[physics.density_diffusion]
xi = 0.2
[[block]]
min = [0.0, 0.0]
max = [1.0, 0.7]
initial = "hydrostatic"
[[wall]]
shape = "container"
min = [0.0, 0.0]
max = [1.0, 1.0]
[[body]]
name = "disk"
shape = "circle"
center = [0.5, 0.35]
radius = {r}
u_ref = 1.0
[body.motion]
{motion}
{extra}
"#
    )
}

fn fluid_momentum_rate(sim: &vrsph::sim::Simulation) -> (DVec2, DVec2, f64) {
    let p = &sim.parts;
    let (mut ma, mut m, mut scale) = (DVec2::ZERO, 0.0, 0.0);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid {
            ma += p.m[i] * p.a[i];
            m += p.m[i];
            scale += p.m[i] * p.a[i].length();
        }
    }
    (ma, m * sim.params.body_force.unwrap_or_default(), scale)
}

/// Fluid plus walls conserve momentum: the fluid's momentum rate is its weight minus the loads
/// on every wall group (container and body), to round-off, also while the body accelerates and
/// turns.
#[test]
fn loads_balance_the_fluid_momentum_to_round_off() {
    let motion = "law = \"ramp\"\nvelocity = [0.5, 0.2]\nramp = 0.05\nangular_velocity = 3.0";
    let src = scene(&common::replaced(&tank_with_disk(0.02, 0.1, motion, ""), "end = 1.0", "end = 0.1"));
    let mut sim = src.scene.build(2);
    for _ in 0..40 {
        sim.step().expect("stable");
    }
    let body = sim.rigid()[1].center;
    let loads = sim.loads_of(&[(0, DVec2::ZERO), (1, body)]);
    let (ma, weight, scale) = fluid_momentum_rate(&sim);
    let residual = ma - weight + loads[0].force + loads[1].force;
    assert!(loads[1].force.length() > 1.0, "the body feels the fluid: {:?}", loads[1]);
    assert!(residual.length() < 1e-12 * scale, "residual {residual:?} against sum |m a| = {scale:.3e}");
    // The solver's own body load is the same sum.
    assert_eq!(sim.loads[0], loads[1]);
}

/// Archimedes: a submerged disk at rest in water at rest feels its displaced weight,
/// `rho0 g pi r^2` upward, and no sideways force. 3% covers the disk's staircase of rings at 10
/// particles per radius (the area of the rings' Voronoi cells differs from pi r^2 by about 1%)
/// and the wall pressure extrapolation's error (0.4-0.5% on the hydrostatic tank).
#[test]
fn a_submerged_disk_feels_its_buoyancy() {
    let (dx, r) = (0.01, 0.1);
    let src = scene(&tank_with_disk(dx, r, "law = \"fixed\"", ""));
    let mut sim = src.scene.build(0);
    while sim.time < 0.3 {
        sim.step().expect("stable");
    }
    // Average over the last 0.1 s to see through the settling's acoustic ringing.
    let (mut f, mut t) = (DVec2::ZERO, 0.0);
    while sim.time < 0.4 {
        sim.step().expect("stable");
        f += sim.last_dt.dt() * sim.loads[0].force;
        t += sim.last_dt.dt();
    }
    let f = f / t;
    let want = 1000.0 * 9.81 * std::f64::consts::PI * r * r;
    assert!((f.y - want).abs() < 0.03 * want, "buoyancy {:.3} N/m, expected {want:.3}", f.y);
    assert!(f.x.abs() < 0.01 * want, "sideways {:.3e} N/m", f.x);
}

/// A prescribed motion moves the body exactly: after any number of steps its particles' mean is
/// the start plus the integrated velocity, the particles keep their distances (rigid), and
/// they move with `V + omega x r`.
#[test]
fn a_body_follows_its_motion_law() {
    let table =
        "law = \"table\"\ntable = [[0.0, 0.0, 0.0], [0.02, 0.4, 0.0], [0.05, 0.4, -0.3]]\nangular_velocity = -2.0";
    let src = scene(&common::replaced(&tank_with_disk(0.02, 0.1, table, ""), "end = 1.0", "end = 0.1"));
    let mut sim = src.scene.build(2);
    let of_body = |sim: &vrsph::sim::Simulation| {
        let p = &sim.parts;
        let mut pts: Vec<(u64, DVec2, DVec2)> = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Wall && p.group[i] == 1)
            .map(|i| (p.id[i], p.x[i], p.v[i]))
            .collect();
        pts.sort_by_key(|q| q.0);
        pts
    };
    let start = of_body(&sim);
    let mean0 = start.iter().map(|q| q.1).sum::<DVec2>() / start.len() as f64;
    while sim.time < 0.06 {
        sim.step().expect("stable");
    }
    let t = sim.time;
    // int V dt of the table: 0.004 + 0.012 + 0.4 (t - 0.05) along x; -0.0045 - 0.3 (t - 0.05) along y.
    let want = DVec2::new(0.004 + 0.012 + 0.4 * (t - 0.05), -0.0045 - 0.3 * (t - 0.05));
    let now = of_body(&sim);
    let mean = now.iter().map(|q| q.1).sum::<DVec2>() / now.len() as f64;
    assert!((mean - mean0 - want).length() < 1e-9, "moved {:?}, expected {want:?}", mean - mean0);
    assert!((sim.rigid()[1].center - DVec2::new(0.5, 0.35) - want).length() < 1e-12);
    assert!((sim.rigid()[1].angle - (-2.0 * t)).abs() < 1e-12);
    for k in [0, now.len() / 3, now.len() - 1] {
        let (r0, r1) = (start[k].1 - mean0, now[k].1 - mean);
        assert!((r0.length() - r1.length()).abs() < 1e-9, "rigid");
        let v = DVec2::new(0.4, -0.3) + -2.0 * r1.perp();
        assert!((now[k].2 - v).length() < 1e-9, "particle velocity {:?}, expected {v:?}", now[k].2);
    }
}

/// A table's stream direction and reference speed come from the velocity it holds at its end,
/// so a transverse pulse that triggers a wake (faster than the final speed) tilts neither.
#[test]
fn a_table_with_a_transverse_pulse_keeps_the_stream_of_its_final_velocity() {
    let pulse = "law = \"table\"\ntable = [[0.0, 0.0, 0.0], [0.02, 0.4, 0.0], [0.03, 0.4, 0.3], [0.04, 0.4, 0.0]]";
    let src = scene(&common::replaced(
        &common::replaced(&tank_with_disk(0.02, 0.1, pulse, ""), "u_ref = 1.0\n", ""),
        "end = 1.0",
        "end = 0.1",
    ));
    let b = &src.scene.body_params()[0];
    assert!((b.stream - DVec2::new(-1.0, 0.0)).length() < 1e-15, "stream {:?}", b.stream);
    assert!((b.u_ref - 0.4).abs() < 1e-15, "u_ref {}", b.u_ref);
    // A table that brings the body back to rest keeps its fastest row.
    let stop = "law = \"table\"\ntable = [[0.0, 0.0, 0.0], [0.02, 0.0, 0.4], [0.04, 0.0, 0.0]]";
    let src = scene(&common::replaced(
        &common::replaced(&tank_with_disk(0.02, 0.1, stop, ""), "u_ref = 1.0\n", ""),
        "end = 1.0",
        "end = 0.1",
    ));
    let b = &src.scene.body_params()[0];
    assert!((b.stream - DVec2::new(0.0, -1.0)).length() < 1e-15, "stream {:?}", b.stream);
    assert!((b.u_ref - 0.4).abs() < 1e-15, "u_ref {}", b.u_ref);
}

/// A disk spun up in fluid at rest is braked by it: the moment opposes the rotation.
#[test]
fn a_spinning_disk_is_braked() {
    let src = scene(&tank_with_disk(0.02, 0.1, "law = \"fixed\"\nangular_velocity = 5.0", ""));
    let mut sim = src.scene.build(2);
    let mut m = 0.0;
    while sim.time < 0.1 {
        sim.step().expect("stable");
        m += sim.last_dt.dt() * sim.loads[0].moment;
    }
    assert!(m < 0.0, "angular impulse {m:.3e} N m s per m");
}

/// The same loads with 1 and 2 threads (the moving square, coarse).
#[test]
fn body_loads_are_deterministic() {
    let src = edited(case("moving_square.toml", &[]), |s| {
        assert_eq!(s.resolution.dx, 0.1);
        s.resolution.dx = 0.25;
        s.zones[0].dx = 0.125;
    });
    let run = |threads| {
        let mut sim = src.scene.build(threads);
        let mut out = Vec::new();
        for _ in 0..150 {
            sim.step().expect("stable");
            out.push(sim.loads[0]);
        }
        out
    };
    assert_eq!(run(1), run(2));
}

/// The moving square at a quarter of its resolution (D/5 outside the zone, D/10 in it) to
/// t = 3: the drag history is smooth, no metrics row (a 0.02 s mean) after the start-up (t >= 1)
/// strays from the mean by more than the mean itself (the issue's criterion: no pressure-noise
/// spike larger than the drag), and the metrics and summary carry the body's columns and keys.
#[test]
fn the_coarse_moving_square_has_a_smooth_drag_history() {
    let src = edited(case("moving_square.toml", &[]), |s| {
        assert_eq!((s.resolution.dx, s.zones[0].dx), (0.1, 0.05));
        s.resolution.dx = 0.2;
        s.zones[0].dx = 0.1;
        s.bodies[0].average_from = Some(1.0);
    });
    let dir = tempfile::tempdir().unwrap();
    let metrics = dir.path().join("m.csv");
    let opts =
        vrsph::run::RunOptions { until: Some(3.0), threads: 2, metrics: Some(metrics.clone()), ..Default::default() };
    let out = vrsph::run::run(&src, &opts).unwrap();
    assert!(out.summary.stable, "{:?}", out.summary.error);
    let csv = common::Csv::read(&metrics);
    let (t, cd, fx) = (csv.col("time"), csv.col("body.square.cd"), csv.col("body.square.fx"));
    csv.col("body.square.fy");
    csv.col("body.square.cl");
    let (cd_p, cd_v) = (csv.col("body.square.cd_p"), csv.col("body.square.cd_v"));
    let rows = csv.rows;
    let late: Vec<&Vec<f64>> = rows.iter().filter(|r| r[t] >= 1.0).collect();
    let mean = late.iter().map(|r| r[cd]).sum::<f64>() / late.len() as f64;
    let b = &out.summary.bodies[0];
    eprintln!("coarse moving square: C_D mean over [1, 3] {mean:.3}, summary {:?}", b);
    for r in &late {
        assert!((r[cd] - mean).abs() < mean, "t = {:.3}: C_D {:.3} against the mean {mean:.3}", r[t], r[cd]);
        // C_D = 2 F_drag / (rho0 U^2 D) with rho0 = U = D = 1, the stream along -x.
        assert!((r[cd] + 2.0 * r[fx]).abs() < 1e-5 * r[cd].abs().max(1.0));
        // The drag's pressure and viscous parts make it up (to the rows' six digits), and
        // the shear on a body towed through still water drags it: a positive viscous part,
        // smaller than the whole at Re 100 (in the SPHERIC reference a fifth to a tenth of it).
        assert!(
            (r[cd_p] + r[cd_v] - r[cd]).abs() < 1e-5 * r[cd].abs().max(1.0),
            "parts {} + {} against {}",
            r[cd_p],
            r[cd_v],
            r[cd]
        );
        assert!(r[cd_v] > 0.0 && r[cd_v] < r[cd], "t = {:.3}: viscous part {} of {}", r[t], r[cd_v], r[cd]);
    }
    // The summary's time mean agrees with the rows' mean (they average the same loads).
    let cd_mean = b.cd_mean.unwrap();
    assert!((cd_mean - mean).abs() < 0.05 * mean, "summary {cd_mean} against rows {mean}");
    assert!((1.0..4.0).contains(&cd_mean), "a bluff body's drag at Re 100 (1.3-2.5): {cd_mean}");
    assert_eq!((b.name.as_str(), b.average_from), ("square", 1.0));
}

/// `cylinder_re20.toml` in a 20 x 10 D tank to t = 10 (C_D over [8, 10]), the cylinder at
/// (4, 5), at base spacing `dx`; with `zone_dx`, one zone at that spacing from 6 D behind to
/// 3.5 D ahead and 5 D high (half the tank) following the body, else no refinement.
///
/// The fluid starts from its lattice jittered by 1e-6 dx. The exact lattice is an unstable
/// equilibrium whose break-up amplifies round-off: with the rate pass's terms summed in
/// another order the uniform D/5 run's drag moved by 1% and its lift's spectrum grew a
/// spurious peak, where from jittered starts both passes agree to 3e-4 in the drag and show no
/// peak (docs/results/2026-12-22-pair-once.md).
fn small_tank_cylinder(sets: &[&str], dx: f64, zone_dx: Option<f64>) -> vrsph::scene::SceneSource {
    edited(case("cylinder_re20.toml", sets), |s| {
        assert_eq!(s.blocks.len(), 1);
        s.blocks[0].jitter = 1e-6;
        use vrsph::scene::Shape;
        use vrsph::sim::refinement::zones::ZoneShape;
        assert_eq!(s.domain.max, [40.0, 20.0]);
        s.domain.max = [20.0, 10.0];
        s.blocks[0].max = [20.0, 10.0];
        let Shape::Container { max, .. } = &mut s.walls[0].geom else { panic!("a container") };
        *max = [20.0, 10.0];
        let Shape::Circle { center, .. } = &mut s.bodies[0].geom else { panic!("a circle") };
        assert_eq!(*center, [4.0, 10.0]);
        *center = [4.0, 5.0];
        s.bodies[0].average_from = Some(8.0);
        assert_eq!(s.probes[0].a, [3.5, 10.0]);
        s.probes[0].a = [3.5, 5.0];
        s.probes[0].b = [-1.5, 5.0];
        s.time.end = 10.0;
        s.resolution.dx = dx;
        match zone_dx {
            Some(zdx) => {
                s.zones.truncate(1);
                s.zones[0].shape = ZoneShape::Box { min: [-2.0, 2.5], max: [7.5, 7.5] };
                s.zones[0].dx = zdx;
            }
            None => {
                s.zones.clear();
                s.refinement = None;
            }
        }
    })
}

/// The uniform D/5 small-tank cylinder, run once for the two tests that read it (the first to
/// ask runs it, the other waits): its summary and its wake probe's file.
fn uniform_small_tank() -> &'static (vrsph::run::Summary, String) {
    static RUN: std::sync::OnceLock<(vrsph::run::Summary, String)> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let src = small_tank_cylinder(&[], 0.2, None);
        let dir = tempfile::tempdir().unwrap();
        let opts = vrsph::run::RunOptions { threads: 2, probes: Some(dir.path().to_path_buf()), ..Default::default() };
        let out = vrsph::run::run(&src, &opts).unwrap();
        assert!(out.summary.stable, "{:?}", out.summary.error);
        (out.summary, std::fs::read_to_string(dir.path().join("wake_axis.csv")).unwrap())
    })
}

fn small_tank_cd(src: &vrsph::scene::SceneSource) -> f64 {
    let out = vrsph::run::run(src, &vrsph::run::RunOptions { threads: 2, ..Default::default() }).unwrap();
    assert!(out.summary.stable, "{:?}", out.summary.error);
    out.summary.bodies[0].cd_mean.unwrap()
}

/// A resolution edge along the flow beside a towed body adds no drag with the case's Fickian
/// shifting: D/2.5 far field and a D/5 zone half the tank high against uniform D/5. Measured
/// (release): 2.500 against 2.495 (+0.2%); with Xu shifting (beta 1) the same zone gives 2.803
/// (+12%): Xu pushes the particles at the jump (tests/shifting.rs), and the edge acts as a
/// constriction (docs/results/2026-12-15-bodies.md; at D/5 and D/10, +8.4% against +1.3%). Bounds: Fickian within
/// 3% of uniform (the quick study's goal for equal drag); Xu more than 6% above, so that the
/// comparison is shown to see the effect it guards against.
///
/// The three runs start from their lattices jittered by 1e-6 dx (`small_tank_cylinder`; from
/// the exact lattice the gap moved with the order in which the rate pass sums its terms,
/// docs/results/2026-12-22-pair-once.md).
#[test]
fn a_zone_edge_along_the_flow_adds_no_drag() {
    let uniform = uniform_small_tank().0.bodies[0].cd_mean.unwrap();
    let fickian = small_tank_cd(&small_tank_cylinder(&[], 0.4, Some(0.2)));
    let xu =
        small_tank_cd(&small_tank_cylinder(&["physics.shifting.model=xu", "physics.shifting.beta=1"], 0.4, Some(0.2)));
    eprintln!("C_D uniform D/5 {uniform:.3}, half-height D/5 zone: Fickian {fickian:.3}, Xu {xu:.3}");
    assert!((fickian - uniform).abs() < 0.03 * uniform, "Fickian: {fickian} against uniform {uniform}");
    assert!(xu > 1.06 * uniform, "Xu's constriction: {xu} against uniform {uniform}");
}

/// The cylinder at Re 20, coarse and uniform: D/5 everywhere (no zones) in a 20 x 10 D tank
/// (blockage 10%), towed to t = 10 (10 diameters). The literature's steady, unbounded C_D is
/// 2.00-2.19 (Fornberg 1980 2.00, Dennis & Chang 1970 2.05, Tritton 1959 2.09, Calhoun 2002
/// 2.19); 10% blockage raises it and at t = 10 a towed start is still above its steady value,
/// so the bound is one-sided loose: [2.0, 2.8]. Measured 2.421 from the jittered start
/// (docs/results/2026-12-22-pair-once.md; the exact lattice's earlier figures are in
/// docs/results/2026-12-15-bodies.md).
/// The summary's recirculation length is the one its wake probe's file gives: the first zero of
/// the window's mean `vx - U` behind the cylinder, from `DIR/wake_axis.csv` independently of
/// the solver.
#[test]
fn the_coarse_cylinder_at_re_20_has_the_literature_drag() {
    let (summary, text) = uniform_small_tank();
    let mut profile: std::collections::BTreeMap<u64, (f64, f64, u32)> = Default::default();
    for line in text.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        if f[0] >= 8.0 - 1e-9 && f[4].is_finite() {
            let e = profile.entry((f[1] * 1e6).round() as u64).or_insert((f[1], 0.0, 0));
            e.1 += f[4] - 1.0;
            e.2 += 1;
        }
    }
    // vx - U > 0: the fluid overtakes the cylinder, reversed flow in its frame.
    let pts: Vec<(f64, f64)> = profile.values().map(|&(s, sum, n)| (s, sum / f64::from(n))).collect();
    let from_file = match pts.iter().position(|p| p.1 > 0.0) {
        None => Some(0.0),
        Some(i) => {
            pts[i..].windows(2).find(|w| w[1].1 <= 0.0).map(|w| w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1))
        }
    };
    let p = &summary.probes[0];
    eprintln!("coarse cylinder wake: {p:?}, from the file {from_file:?}");
    assert_eq!(p.name, "wake_axis");
    let w = p.wake.as_ref().expect("a body-following probe reports its wake");
    assert_eq!(w.samples, 5, "samples every 0.5 s over [8, 10]");
    match (w.recirculation_length, from_file) {
        // The file holds 7 significant digits of vx: about 1e-5 m of L_w where the mean profile
        // crosses zero at 0.05 U/m; 1e-4 m (D/10 000) is the bound.
        (Some(a), Some(b)) => assert!((a - b).abs() < 1e-4, "summary {a} against the file's {b}"),
        (a, b) => assert_eq!(a, b),
    }
    let b = &summary.bodies[0];
    eprintln!("coarse cylinder, Re 20: {b:?}");
    let cd = b.cd_mean.unwrap();
    assert!((2.0..2.8).contains(&cd), "C_D {cd}");
    assert!(b.cl_mean.unwrap().abs() < 0.05 * cd, "a symmetric wake has no mean lift: {:?}", b.cl_mean);
    assert!(b.strouhal.is_none(), "no shedding at Re 20: {:?}", b.strouhal);
}

/// A probe line samples the fluid by Shepard-normalised interpolation: across the Taylor-Green
/// vortex at t = 0 (50 x 50, particle velocities exact there) the sampled velocity is the
/// analytic one to the interpolation's smoothing error, `1 - W^(k)` for the mode `k = 2 pi`:
/// about 1% of the amplitude at h = 0.026 m; the bound is 2%. A probe also writes its rows
/// where `--probes` says, one per point and sample.
#[test]
fn a_probe_line_samples_the_analytic_field() {
    let probe = "[[probe]]\nname = \"mid\"\na = [0.0, 0.25]\nb = [1.0, 0.25]\nn = 41\nevery = 0.01\n";
    let src = common::case_with("taylor_green.toml", probe);
    let src = edited(src, |s| {
        assert_eq!(s.resolution.dx, 0.01);
        s.resolution.dx = 0.02;
    });
    let dir = tempfile::tempdir().unwrap();
    let opts = vrsph::run::RunOptions {
        until: Some(0.02),
        threads: 2,
        probes: Some(dir.path().join("probes")),
        ..Default::default()
    };
    let out = vrsph::run::run(&src, &opts).unwrap();
    let text = std::fs::read_to_string(dir.path().join("probes/mid.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time,s,x,y,vx,vy,p,vorticity,shepard");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let times: std::collections::BTreeSet<u64> = rows.iter().map(|r| (r[0] * 1e9) as u64).collect();
    // t = 0, 0.01, 0.02 and the end (the end may coincide with the last sample).
    assert!((3..=4).contains(&times.len()), "{times:?}");
    assert_eq!(rows.len(), 41 * times.len());
    let analytic = src.scene.analytic().unwrap();
    let (mut worst, mut amp) = (0.0f64, 0.0f64);
    for r in rows.iter().filter(|r| r[0] == 0.0) {
        let x = glam::DVec2::new(r[2], r[3]);
        let v = analytic.velocity(x, 0.0).unwrap();
        worst = worst.max((glam::DVec2::new(r[4], r[5]) - v).length());
        amp = amp.max(v.length());
        assert!((r[8] - 1.0).abs() < 0.02, "Shepard sum {} inside the fluid", r[8]);
    }
    eprintln!("probe against Taylor-Green at t = 0: worst {:.4} of the amplitude", worst / amp);
    assert!(worst < 0.02 * amp, "worst {worst:.4e} against amplitude {amp:.3}");
    assert!(out.summary.stable);
}

/// A fixed body (no motion law) keeps its centre as its reference point: the outline the
/// explorer draws is round it, and the moment is about it (it used to be about the origin,
/// with the outline drawn there).
#[test]
fn a_fixed_body_is_drawn_and_measured_about_its_centre() {
    let src = case("schafer_turek_2d1.toml", &[]);
    let sim = src.scene.build(1);
    let g = sim.params.bodies[0].group as usize;
    assert_eq!(sim.rigid()[g].center, DVec2::new(0.2, 0.2));
    let now = vrsph::scene::bodies::bodies_now(&src.scene.bodies, &sim);
    let n = now[0].outline.len() as f64;
    let c = now[0].outline.iter().fold(DVec2::ZERO, |a, p| a + *p) / n;
    assert!((c - DVec2::new(0.2, 0.2)).length() < 1e-9, "outline centred at {c}");
}

/// Walls take the suction the fluid has: in a closed box of fluid at rest under a uniform
/// pressure of -50 Pa (no gravity), every wall particle with fluid neighbours carries -50 Pa
/// after a step (Adami's extrapolation of a uniform field is exact), unless the scene floors
/// the wall pressure (`fluid.wall_pressure_floor`), when it carries the floor. Schafer-Turek
/// 2D-2 lost most of its lift to a floor at 0 (docs/results/2026-12-21-open-boundaries.md).
#[test]
fn walls_take_the_fluids_suction_unless_floored() {
    let text = r#"version = 1
name = "suction"
[domain]
min = [0.0, 0.0]
max = [0.2, 0.2]
[fluid]
rho0 = 1000.0
u_max = 1.0
[resolution]
dx = 0.01
[time]
end = 1.0
[[block]]
min = [0.0, 0.0]
max = [0.2, 0.2]
[[wall]]
shape = "container"
min = [0.0, 0.0]
max = [0.2, 0.2]
"#;
    let wall_pressures = |text: &str| {
        let mut sim = scene(text).scene.build(1);
        let eos = sim.params.eos;
        for i in 0..sim.parts.len() {
            if sim.parts.kind[i] == Kind::Fluid {
                sim.parts.rho[i] = eos.density(-50.0);
            }
        }
        sim.step().expect("stable");
        let p = &sim.parts;
        // The wall particles of the first layer (within dx of the fluid).
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Wall)
            .filter(|&i| {
                let x = p.x[i];
                x.x > -0.01 && x.x < 0.21 && x.y > -0.01 && x.y < 0.21
            })
            .map(|i| p.p[i])
            .collect::<Vec<f64>>()
    };
    let free = wall_pressures(text);
    assert!(free.len() > 40, "{} first-layer wall particles", free.len());
    for p in &free {
        assert!((p + 50.0).abs() < 0.5, "a wall particle at {p} Pa next to fluid at -50 Pa");
    }
    let floored = wall_pressures(&common::replaced(text, "u_max = 1.0", "u_max = 1.0\nwall_pressure_floor = 0.0"));
    assert_eq!(floored.len(), free.len());
    assert!(floored.iter().all(|&p| p == 0.0), "floored at 0: {floored:?}");
}
