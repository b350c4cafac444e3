//! Validation against analytic solutions: Taylor-Green decay and convergence, Poiseuille
//! start-up, the hydrostatic column. Tolerances and their reasons are stated at each check.

use crate::common;
use common::*;
use vrsph::run::{RunOptions, run};
use vrsph::scene::SceneSource;

fn errors_at(src: &SceneSource, t: f64) -> std::collections::BTreeMap<String, f64> {
    errors_and_time(src, t).0
}

/// [`errors_at`] with the time the run ended at (s; the step that reaches `t` can pass it).
fn errors_and_time(src: &SceneSource, t: f64) -> (std::collections::BTreeMap<String, f64>, f64) {
    let out = run(src, &RunOptions { until: Some(t), threads: 2, ..Default::default() }).expect("run");
    assert!(out.summary.stable, "{:?}", out.summary.error);
    mass_kept(src, &out.summary);
    (out.summary.errors.expect("errors"), out.summary.sim_time)
}

#[test]
fn taylor_green_decay_and_convergence() {
    // The shipped case (cubic spline at h/dx 1.3, Xu shifting beta 1) at 50 x 50 and 25 x 25
    // particles, Re 100, to its end, t = 0.5. Measured: 50^2 decay error 0.23%, velocity L2
    // 1.24%; 25^2 L2 2.77%: a ratio of 0.45, order 1.2 (docs/results/2026-12-15-taylor-green-default-case.md has 25^2 to 200^2).
    // Tolerances: decay 0.5% and L2 1.5% at 50^2 (the measured figures with a margin of 2x and
    // 1.2x; the uniform Wendland C2 runs of before gave 1.34% and 3.1% here), and the fine
    // error below 0.6 of the coarse one (at least order 0.7).
    // (Before shifting this test stopped at t = 0.05, ahead of the tensile instability; with
    // the cubic spline both resolutions are at 0.25% there, the start-up's compressible error,
    // so that early time no longer shows convergence.)
    let (fine, t_end) = errors_and_time(&case("taylor_green.toml", &["resolution.dx=0.02"]), 0.5);
    let coarse = errors_at(&case("taylor_green.toml", &["resolution.dx=0.04"]), 0.5);
    eprintln!(
        "Taylor-Green t = 0.5: 50^2 decay {:.4}, L2 {:.4}; 25^2 L2 {:.4}",
        fine["decay_rel"], fine["velocity_l2_rel"], coarse["velocity_l2_rel"]
    );
    assert!(fine["decay_rel"] < 5e-3, "decay error {}", fine["decay_rel"]);
    assert!(fine["velocity_l2_rel"] < 1.5e-2, "L2 {}", fine["velocity_l2_rel"]);
    assert!(
        fine["velocity_l2_rel"] < 0.6 * coarse["velocity_l2_rel"],
        "fine {} vs coarse {}",
        fine["velocity_l2_rel"],
        coarse["velocity_l2_rel"]
    );
    // `decay_rel` is measured against the code's own exact amplitude; that amplitude is checked
    // here against exp(-8 pi^2 nu t / L^2) written out (nu 0.01 m^2/s, L 1 m, t the run's end),
    // so that an error in the reference cannot hide one in the solver. (With a doubled
    // viscosity, the reading of rho_ij as a mean in eq. 7, the decay error here would be 33%.)
    let exact = (-8.0 * std::f64::consts::PI.powi(2) * 0.01 * t_end).exp();
    let reference = fine["amplitude_exact"];
    assert!((reference / exact - 1.0).abs() < 1e-12, "the case's exact amplitude {reference} against {exact}");
}

/// The Poiseuille case narrowed to 10 particles along the periodic x (the flow is 1D).
fn poiseuille(sets: &[&str]) -> SceneSource {
    poiseuille_case("poiseuille.toml", sets)
}

/// A Poiseuille case file narrowed to 10 base particles along the periodic x.
fn poiseuille_case(file: &str, sets: &[&str]) -> SceneSource {
    narrow_poiseuille(case(file, sets))
}

#[test]
fn poiseuille_profile_matches_the_series() {
    // 40 particles across. Wendland C2 at h/dx = 1.3: the discrete Laplacian's lattice sum
    // -sum V_j y^2 F is 0.974 of its continuum value and the 0.01 h^2 regularisation removes
    // about 1.3% more, so the viscosity is about 4% low and the profile about 4% high
    // (measured 2.9% at t = 0.225, volume-weighted, 3.9% at steady state). Tolerance 5%. With the cubic spline
    // (lattice sum 1.0105) the two effects cancel: measured 0.21%, tolerance 1%. The case ships
    // with the cubic spline.
    let w = errors_at(&poiseuille(&["resolution.kernel=wendland_c2"]), 0.225);
    assert!(w["velocity_l2_rel"] < 0.05, "Wendland L2 {}", w["velocity_l2_rel"]);
    let shipped = poiseuille(&[]);
    assert_eq!(shipped.scene.resolution.kernel, vrsph::sim::kernel::KernelKind::CubicSpline);
    let c = errors_at(&shipped, 0.225);
    assert!(c["velocity_l2_rel"] < 0.01, "cubic L2 {}", c["velocity_l2_rel"]);
    assert!(c["velocity_linf_rel"] < 0.01, "cubic Linf {}", c["velocity_linf_rel"]);
}

#[test]
fn poiseuille_with_a_refined_wall_band() {
    // cases/poiseuille_refined.toml: a zone at dx/2 over 0 < y < 0.2 mm (8 base rows at the
    // lower wall) splits those particles into four (the default square split, h from the
    // spacing). Measured at t = 0.225 (velocity L2): Wendland C2 2.94% refined against 2.94%
    // uniform; cubic spline 0.28% refined against 0.21% uniform (the paper's hexagon with
    // h = 0.9 h: 1.29%, docs/results/2026-12-13-refinement-study.md). Tolerances: the uniform ones (Wendland 5%,
    // cubic 1%), and within 0.5 points of the uniform Wendland run.
    let wendland = "resolution.kernel=wendland_c2";
    let uniform = errors_at(&poiseuille(&[wendland]), 0.225)["velocity_l2_rel"];
    let refined_src = poiseuille_case("poiseuille_refined.toml", &[wendland]);
    let out = run(&refined_src, &RunOptions { until: Some(0.225), threads: 2, ..Default::default() }).expect("run");
    let s = &out.summary;
    assert!(s.stable, "{:?}", s.error);
    assert!(s.mass_rel_drift.abs() < 1e-12);
    let rf = s.refinement.as_ref().expect("refinement summary");
    assert!(rf.splits >= 80 && rf.particles_per_level.len() == 2, "{rf:?}");
    let refined = s.errors.as_ref().unwrap()["velocity_l2_rel"];
    // The refined case as shipped (cubic spline).
    let cubic = errors_at(&poiseuille_case("poiseuille_refined.toml", &[]), 0.225)["velocity_l2_rel"];
    eprintln!(
        "Poiseuille t = 0.225, L2: Wendland refined {refined:.4}, uniform {uniform:.4}; cubic refined {cubic:.4}"
    );
    assert!(refined < 0.05, "Wendland refined {refined}");
    assert!((refined - uniform).abs() < 0.005, "Wendland refined {refined} vs uniform {uniform}");
    assert!(cubic < 0.01, "cubic refined {cubic}");
}

#[test]
fn hydrostatic_column_pressure() {
    // 0.4 m of water, walls below and at the sides, free surface on top, started hydrostatic.
    // Wendland C2 at h/dx = 1.3: the pressure gradient's lattice moment is 0.974, so the
    // equilibrium pressure is 2.7% above rho0 g depth, plus an undamped acoustic oscillation of
    // 1-2% (measured up to 5.0% at t <= 1 s); tolerance 6%. Cubic spline (moment 1.0105), as
    // the case ships: measured 0.40% at t = 0.5 and 0.52% at t = 1; tolerance 1% (the
    // start-up's acoustic oscillation reaches 1.8% near t = 0.1-0.25, below 1.5% after).
    let w = errors_at(&case("hydrostatic_tank.toml", &["resolution.kernel=wendland_c2"]), 0.5);
    assert!(w["pressure_l2_rel"] < 0.06, "Wendland {}", w["pressure_l2_rel"]);
    let shipped = case("hydrostatic_tank.toml", &[]);
    assert_eq!(shipped.scene.resolution.kernel, vrsph::sim::kernel::KernelKind::CubicSpline);
    let c = &uniform_tank().0;
    assert!(c["pressure_l2_rel"] < 0.01, "cubic {}", c["pressure_l2_rel"]);
    // The water stays essentially at rest: spurious speeds below 2% of sqrt(g H) = 2 m/s.
    assert!(c["velocity_max"] < 0.04, "spurious speed {}", c["velocity_max"]);
}

#[test]
fn shifting_does_not_lift_a_free_surface() {
    // The shipped tank with Fickian shifting (A = 10) to t = 0.5. The layers under a free
    // surface miss the air above in their kernel sums, so the Fickian gradient pushes them up
    // into the surface; the tank has a body force, so `physics.shifting.surface` defaults to
    // `tangential` and they are shifted along the surface only. Measured: tangential 0.43%
    // (A = 2: 0.35%; no shifting 0.40%), fill 8.7% (A = 2: 4.7%), the surface 6 mm up by
    // t = 0.3 s. Tolerances: tangential within the unshifted case's own bound (1%), and fill
    // above 3%, so that the check fails if the treatment stops making the difference.
    let tangential = errors_at(&case("hydrostatic_tank.toml", &["physics.shifting.a=10"]), 0.5);
    assert!(tangential["pressure_l2_rel"] < 0.01, "tangential {}", tangential["pressure_l2_rel"]);
    let fill =
        errors_at(&case("hydrostatic_tank.toml", &["physics.shifting.a=10", "physics.shifting.surface=fill"]), 0.5);
    assert!(fill["pressure_l2_rel"] > 0.03, "fill {}", fill["pressure_l2_rel"]);
}

#[test]
fn a_resolution_jump_in_the_tank_with_fickian_shifting() {
    // Lesson 1: the shipped tank with a zone at dx/2 over [0.1, 0.3]^2 and vrsph's default
    // split, here with Fickian shifting (A = 10, tangential at the surface), to t = 0.5 s; the
    // largest pressure L2 and speed over the metrics rows of [0.1, 0.5] s (the start-up's first
    // 0.1 s left out, as for every still tank). Measured (2026-12-24, release, 3cc6be6):
    // pressure 3.44% (at t = 0.15 s), speed 0.146 m/s (at t = 0.1 s); the uniform tank 1.52% and
    // 0.033 m/s; the lesson's defects: without shifting 12.8% and 0.364 m/s, with `surface =
    // fill` 9.7% and 0.152 m/s. (To t = 1 s the jump keeps an acoustic oscillation going, 2.4%
    // at t = 0.5 s and 0.8% at t = 1; one instant is a lottery, the rows are not.) Bounds: 5%
    // and 0.25 m/s, between the Fickian run and the defects: `fill` fails the pressure bound
    // by 1.9x, no shifting both (2.6x and 1.5x).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lessons").join("01_resolution_jump.toml");
    let src = SceneSource::open(&path, &["physics.shifting.model=fickian".into(), "physics.shifting.a=10".into()])
        .unwrap_or_else(|e| panic!("{e}"));
    let (p, v) = still_tank(&src);
    eprintln!("lesson 1 with Fickian shifting over [0.1, 0.5] s: pressure L2 {p:.4}, speed {v:.4}");
    assert!(p < 0.05, "refined tank: pressure L2 {p}");
    assert!(v < 0.25, "refined tank: spurious speed {v}");
}

#[test]
fn the_refined_tank_stays_hydrostatic_with_the_papers_h_rule() {
    // cases/hydrostatic_tank_refined.toml: the shipped tank with a zone at dx/2 over
    // [0.1, 0.3]^2, split on the square + centre with the daughters at 0.9 of their mother's h
    // (the paper's rule) and kernel-matched merges, Fickian shifting A 10 (tangential at the
    // surface), to t = 1 s (its end). Measured (release, 2 threads, 44 s): pressure L2 at most
    // 0.95% over the metrics rows of [0.1, 1] s (mean 0.4-0.7% per quarter second), 0.66% at t = 1,
    // the largest speed 0.021 m/s at the end; the uniform tank reaches 1.8% in its start-up
    // oscillation. Without shifting 0.60% at t = 1 but up to 2.0% over [0.1, 0.6] s; the default
    // split (square, h from the spacing, half the mother's h) with the same shifting up to 3.4% over
    // [0.1, 1] s (1.08% at t = 1, the lesson 1 test above), and without shifting 11.3% (lesson 1).
    // Tolerances: the uniform tank's bound, 1%, at every metrics row after the first 0.1 s (the
    // start-up's settling, when the uniform tank itself is above it), and 0.04 m/s for the speed,
    // its bound too.
    let src = case("hydrostatic_tank_refined.toml", &[]);
    let rf = src.scene.refinement.clone().expect("refinement");
    assert_eq!(rf.split_h, vrsph::sim::refinement::split::SplitH::Alpha);
    let dir = tempfile::tempdir().unwrap();
    let metrics = dir.path().join("m.csv");
    let out =
        run(&src, &RunOptions { until: Some(1.0), threads: 2, metrics: Some(metrics.clone()), ..Default::default() })
            .expect("run");
    let s = &out.summary;
    assert!(s.stable, "{:?}", s.error);
    assert!(s.mass_rel_drift.abs() < 1e-12);
    let csv = Csv::read(&metrics);
    let (ct, cp) = (csv.col("time"), csv.col("pressure_l2_rel"));
    let all: Vec<(f64, f64)> = csv.rows.iter().map(|r| (r[ct], r[cp])).collect();
    assert!(all.iter().all(|&(t, p)| t.is_finite() && p.is_finite()), "a metrics row is not a number");
    let rows: Vec<(f64, f64)> = all.into_iter().filter(|&(t, _)| t >= 0.1).collect();
    assert!(rows.len() > 50, "{} rows", rows.len());
    let worst = rows.iter().cloned().fold((0.0, 0.0), |a, r| if r.1 > a.1 { r } else { a });
    let e = s.errors.as_ref().expect("errors");
    eprintln!(
        "refined tank: pressure L2 worst {:.4} (t = {:.2}), end {:.4}, speed {:.4}",
        worst.1, worst.0, e["pressure_l2_rel"], e["velocity_max"]
    );
    assert!(worst.1 < 0.01, "refined tank pressure L2 {} at t = {}", worst.1, worst.0);
    assert!(e["pressure_l2_rel"] < 0.01, "refined tank {}", e["pressure_l2_rel"]);
    assert!(e["velocity_max"] < 0.04, "refined tank spurious speed {}", e["velocity_max"]);
}

#[test]
fn taylor_green_with_a_refinement_zone() {
    // The shipped refined case (base 50 x 50, a zone asking for dx/2 over the central quarter;
    // cubic spline, Xu-Fickian shifting: Xu beta 1 in the bulk, Fickian A 5 next to the jump)
    // to t = 0.5, where the error is set by particle disorder and falls with dx, against the
    // uniform case at 50 x 50 and 100 x 100 (its own settings, which the hybrid model reduces
    // to at one resolution: like against like). All three start from a 5%-jittered lattice.
    // Measured (volume-weighted velocity L2): refined 1.104%, uniform 50^2 1.345%, uniform
    // 100^2 0.774%, ratios 0.82 and 1.43. A quarter of the domain is refined, so an interface
    // that added nothing would give about sqrt(0.75 x 1.345^2 + 0.25 x 0.774^2) = 1.23%: here
    // it adds nothing measurable. (At half this resolution, base 25 x 25, it does: refined
    // 3.68% against uniform 25^2 2.83% and 50^2 1.35%, docs/results/2026-12-20-refined-taylor-green-shifting.md; with Fickian A 10
    // everywhere, the settings before, the refined 25^2 run gave 3.46% against its own
    // uniform 5.25%.) How well one run knows its error: starts jittered by 0.05 dx (1 +- 1e-6)
    // spread the refined error by about +-4% with either rate pass, the splits and merges
    // turning round-off into another particle set, so ratios to the coarse run of 0.81 to 0.87
    // (docs/results/2026-12-22-pair-once.md). Tolerances: refined below 0.9 x the coarse error
    // (below the 0.915 an interface that cost nothing would give, with the spread as margin)
    // and below 1.75 x the fine one. (The cost side is in docs/results/2026-12-13-refinement-study.md.)
    let refined = jittered(case("taylor_green_refined.toml", &[]), 0.05);
    let r = {
        let src = refined;
        let out = run(&src, &RunOptions { until: Some(0.5), threads: 2, ..Default::default() }).expect("run");
        let s = &out.summary;
        assert!(s.stable, "{:?}", s.error);
        assert!(s.mass_rel_drift.abs() < 1e-12, "mass drift {}", s.mass_rel_drift);
        let rf = s.refinement.as_ref().expect("refinement summary");
        assert!(rf.splits > 100 && rf.merges > 50 && rf.particles_per_level.len() >= 2, "{rf:?}");
        s.errors.as_ref().unwrap()["velocity_l2_rel"]
    };
    let uniform = |dx: &str| errors_at(&jittered(case("taylor_green.toml", &[dx]), 0.05), 0.5)["velocity_l2_rel"];
    let coarse = uniform("resolution.dx=0.02");
    let fine = uniform("resolution.dx=0.01");
    eprintln!("Taylor-Green t = 0.5, L2: refined {r:.4}, uniform 50^2 {coarse:.4}, uniform 100^2 {fine:.4}");
    assert!(r < 0.9 * coarse, "refined {r} vs uniform coarse {coarse}");
    assert!(r < 1.75 * fine, "refined {r} vs uniform fine {fine}");
}

#[test]
fn the_refined_case_at_the_default_resolution_meets_the_default_case_bounds() {
    // The refined case at the default case's resolution: base 100 x 100, the zone at 200 x 200
    // over the central quarter (18 300 particles), to t = 0.5, from its lattice and from the
    // lattice jittered by 0.1 dx. Measured: lattice decay 0.091%, max-speed decay 0.001%,
    // velocity L2 0.650%; jittered 0.108%, 0.111%, 0.657% (the uniform 100 x 100: 0.093%,
    // 0.137%, 0.645%; the previous refined settings, Fickian A 10 with Wendland C2, from the
    // lattice: 1.25%, 0.36%, 2.14%). Bounds: the default case's, the goals (decay 0.5%,
    // L2 1%, max-speed decay 0.6%): the refined variant within the same bounds.
    let refined = double_resolution_refined(case("taylor_green_refined.toml", &[]));
    meets_the_default_bounds("refined Taylor-Green 100^2 + 200^2 zone", refined);
}

#[test]
fn the_default_case_is_accurate_from_a_lattice_and_from_a_jittered_start() {
    // cases/taylor_green.toml as shipped (100 x 100, Re 100, cubic spline at h/dx 1.3, Xu
    // shifting with beta = 1) to its end, t = 0.5, from its lattice and from the lattice
    // jittered by 0.1 dx (PySPH's start). Measured: lattice decay 0.093%, max-speed decay 0.137%,
    // velocity L2 0.645%; jittered 0.271%, 0.082%, 0.757% (without shifting the lattice start
    // ends 65% off; with Wendland C2, the previous default, 0.09/0.93/0.96% and
    // 0.29/0.88/0.92%). Bounds: the goals, set by the best WCSPH codes on this case
    // (PySPH EDAC: 0.63% max-speed decay, 0.9% L1 velocity): decay 0.5%, L2 1%, max-speed
    // decay 0.6%. The max-speed figure is the largest particle speed, so particle noise (up)
    // and the amplitude's decay error (down) partly cancel in it; the decay and L2 bounds
    // hold the amplitude and the field on their own.
    let shipped = case("taylor_green.toml", &[]);
    assert!(shipped.scene.physics.shifting.is_some(), "the default case ships with shifting");
    meets_the_default_bounds("default Taylor-Green", shipped);
}

/// Runs `src` to t = 0.5 from its lattice and from the lattice jittered by 0.1 dx and holds
/// both to issue 10's goals for the default case: decay 0.5%, velocity L2 1%, max-speed decay
/// 0.6%.
fn meets_the_default_bounds(label: &str, src: SceneSource) {
    for (name, src) in [("lattice", src.clone()), ("jittered 0.1 dx", jittered(src, 0.1))] {
        let e = errors_at(&src, 0.5);
        eprintln!(
            "{label}, {name}: decay {:.4}, max-speed decay {:.4}, L2 {:.4}",
            e["decay_rel"], e["decay_max_rel"], e["velocity_l2_rel"]
        );
        assert!(e["decay_rel"] < 5e-3, "{label}, {name}: decay {}", e["decay_rel"]);
        assert!(e["velocity_l2_rel"] < 1e-2, "{label}, {name}: L2 {}", e["velocity_l2_rel"]);
        assert!(e["decay_max_rel"] < 6e-3, "{label}, {name}: max-speed decay {}", e["decay_max_rel"]);
    }
}

#[test]
fn lid_driven_cavity_centre_lines_match_ghia() {
    // The shipped case (Re 100, Adami no-slip walls, the lid's particles sliding at U = 1 m/s,
    // density diffusion xi = 0.1 and Xu shifting) at half its resolution, dx = 0.02 (50 x 50
    // fluid particles), to t = 10 s, its probes' time-mean over [5, 10] s against Ghia, Ghia &
    // Shin (1982) Tables I and II. The flow is steady from about t = 5 s at this resolution.
    // The case itself, dx = 0.01 to t = 40 s, is within 2% of U
    // (docs/results/2026-12-22-lid-driven-cavity.md); this run was measured at 1.68% (u) and
    // 1.72% (v) (1.6% and 1.5% without diffusion and shifting). Tolerance 2.5% of U: the
    // measured figures with a margin of about half again (the window holds 11 samples of a
    // flow with some particle noise); a cavity whose vortex were as weak as the one reported
    // before this case (7-9% off) fails it.
    let src = edited(case("lid_driven_cavity.toml", &["resolution.dx=0.02"]), |s| {
        for p in &mut s.probes {
            p.reference.as_mut().expect("the case's probes have references").from = 5.0;
        }
    });
    let out = run(&src, &RunOptions { until: Some(10.0), threads: 2, ..Default::default() }).expect("run");
    assert!(out.summary.stable, "{:?}", out.summary.error);
    assert_eq!(out.summary.probes.len(), 2);
    for p in &out.summary.probes {
        let r = p.reference.as_ref().expect("reference block");
        let rms = r.reference_rms.expect("a comparison");
        eprintln!("lid-driven cavity dx 0.02, {}: RMS {rms:.4} of U, max {:.4}", p.name, r.reference_max.unwrap());
        assert_eq!(r.reference_points, 15);
        assert!(r.reference_samples >= 10, "{} samples", r.reference_samples);
        assert!(rms < 0.025, "{}: RMS {rms} of U against Ghia et al.", p.name);
    }
}

#[test]
fn dam_break_front_follows_martin_and_moyce_after_the_gate_delay() {
    // The shipped dam break (dx = 0.01, a = 0.4 m column, n^2 = 1) to t = 0.8 s, its `[front]`
    // against Martin & Moyce (1952), rows up to Z = 3.5. Measured
    // (docs/results/2026-12-22-dam-break-front.md): raw RMS 0.24 in Z, best delay 0.032 s with
    // RMS 0.055, dZ/dT 1.49 against the experiment's 1.34 over the same rows. The model opens
    // the gate at once and has no bed friction, so its front leads: the test holds that the lead
    // is a delay of a few hundredths of a second (0.01 to 0.06 s, a gate's lift time) after
    // which the shapes agree (RMS below 0.1, under half a row's spacing of 0.22 in Z), and that
    // the speed is within -10% and +20% of the experiment's (measured +11%).
    let out = run(&case("dam_break.toml", &[]), &RunOptions { until: Some(0.8), threads: 2, ..Default::default() })
        .expect("run");
    assert!(out.summary.stable, "{:?}", out.summary.error);
    let f = out.summary.front.expect("the front block");
    eprintln!(
        "dam break front: rms {:?}, offset {:?} s, shifted rms {:?}, speed {:?} vs {:?}, {:?} rows",
        f.reference_rms, f.offset, f.reference_rms_shifted, f.speed, f.reference_speed, f.reference_points
    );
    assert!(f.reference_points.unwrap() >= 10, "{:?} rows compared", f.reference_points);
    let offset = f.offset.unwrap();
    assert!((0.01..=0.06).contains(&offset), "offset {offset} s");
    assert!(f.reference_rms_shifted.unwrap() < 0.1, "shifted RMS {:?}", f.reference_rms_shifted);
    let ratio = f.speed.unwrap() / f.reference_speed.unwrap();
    assert!((0.9..1.2).contains(&ratio), "speed ratio {ratio}");
}
