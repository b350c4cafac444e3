//! The explorer, headless: egui_kittest with the wgpu renderer on lavapipe (Mesa's software
//! Vulkan). Loads a case, steps it inline (deterministic), checks the controls, the rendered
//! particles, the colour change with the field, a zone added and removed through the UI, and
//! that a blow-up is shown without breaking the app.
#![cfg(feature = "gui")]

use crate::common;
use eframe::egui;
use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};
use vrsph::app::ExplorerApp;
use vrsph::app::solver::Command;
use vrsph::scene::params::ParamValue;

fn harness(app: ExplorerApp) -> Harness<'static, ExplorerApp> {
    harness_sized(app, egui::vec2(1200.0, 900.0))
}

fn harness_sized(app: ExplorerApp, size: egui::Vec2) -> Harness<'static, ExplorerApp> {
    let rs = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    vrsph::render::install(&rs);
    Harness::builder()
        .with_size(size)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut ExplorerApp| app.ui(ui), app)
}

/// Pixels of the canvas area (between the side panels) that are saturated colours, i.e. drawn
/// particles rather than the dark background or grey walls.
fn coloured_pixels(img: &image::RgbaImage) -> (usize, Vec<[u8; 3]>) {
    let mut n = 0;
    let mut samples = Vec::new();
    for y in (60..img.height() - 20).step_by(3) {
        for x in (340..img.width() - 320).step_by(3) {
            let p = img.get_pixel(x, y).0;
            let (mx, mn) = (p[0].max(p[1]).max(p[2]), p[0].min(p[1]).min(p[2]));
            if mx as i32 - mn as i32 > 60 {
                n += 1;
            }
            samples.push([p[0], p[1], p[2]]);
        }
    }
    (n, samples)
}

/// The share of the canvas's saturated pixels whose colour lies within 4/255 per channel of an
/// entry of `map`'s table: the shader colours from the same table as the legend.
fn share_on_map(img: &image::RgbaImage, map: vrsph::colormap::ColorMap) -> f64 {
    let lut: Vec<[f32; 3]> = (0..vrsph::colormap::LUT_SIZE).map(|i| map.entry(i)).collect();
    let (mut n, mut on) = (0usize, 0usize);
    for y in (60..img.height() - 20).step_by(3) {
        for x in (340..img.width() - 320).step_by(3) {
            let p = img.get_pixel(x, y).0;
            if (p[0].max(p[1]).max(p[2]) as i32 - p[0].min(p[1]).min(p[2]) as i32) <= 60 {
                continue;
            }
            n += 1;
            let near = lut.iter().any(|c| (0..3).all(|k| (c[k] * 255.0 - p[k] as f32).abs() <= 4.0));
            on += near as usize;
        }
    }
    on as f64 / n.max(1) as f64
}

fn tg() -> ExplorerApp {
    let src = common::case("taylor_green.toml", &["resolution.dx=0.04"]);
    ExplorerApp::inline(src)
}

#[test]
fn controls_render_and_colour_by_field() {
    let mut app = tg();
    app.step_inline(20);
    let mut h = harness(app);
    h.run();
    for label in ["Play", "Step", "Reset", "Fit", "Add zone", "Save scene", "Open"] {
        h.get_by_label(label);
    }
    let img = h.render().expect("render");
    let (n_speed, speed) = coloured_pixels(&img);
    assert!(n_speed > 5000, "particles drawn: {n_speed} coloured pixels");
    let on = share_on_map(&img, vrsph::colormap::ColorMap::Viridis);
    assert!(on > 0.99, "{:.1}% of the particle pixels on the viridis table", 100.0 * on);
    h.snapshot_options("explorer_taylor_green_speed", &SnapshotOptions::new().threshold(2.0).max_failed_pixels(2000));

    h.state_mut().send(Command::SetField("vorticity".into()));
    h.run();
    let img = h.render().expect("render");
    let (n_vort, vort) = coloured_pixels(&img);
    assert!(n_vort > 3000, "vorticity drawn: {n_vort}");
    let on = share_on_map(&img, vrsph::colormap::ColorMap::Diverging);
    assert!(on > 0.99, "{:.1}% of the particle pixels on the diverging table", 100.0 * on);
    let changed = speed
        .iter()
        .zip(&vort)
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| (*x as i32 - *y as i32).abs() > 40))
        .count();
    assert!(changed > speed.len() / 5, "colours must change with the field: {changed} of {} samples", speed.len());
    h.get_by_label("vorticity [1/s]");
}

#[test]
fn a_zone_added_in_the_ui_refines_and_deleting_it_coarsens() {
    let mut h = harness(tg());
    h.run();
    let n0 = h.state().snapshot().unwrap().diag.fluid_particles;
    h.get_by_label("Add zone").click();
    h.run();
    let n1 = h.state().snapshot().unwrap().diag.fluid_particles;
    assert!(n1 > n0, "adding a zone must split particles: {n0} -> {n1}");
    assert_eq!(h.state().snapshot().unwrap().zones.len(), 1);
    h.get_by_label("Delete").click();
    h.run();
    let n2 = h.state().snapshot().unwrap().diag.fluid_particles;
    assert!(n2 < n1, "deleting the zone must merge particles: {n1} -> {n2}");
    assert!(h.state().snapshot().unwrap().zones.is_empty());
}

/// Clicks Reset and takes five steps: the run must go on without an error.
fn reset_and_step_again(h: &mut Harness<'static, ExplorerApp>) {
    h.get_by_label("Reset").click();
    h.run();
    h.state_mut().step_inline(5);
    h.run();
    let snap = h.state().snapshot().unwrap();
    assert!(snap.error.is_none() && snap.steps == 5, "{:?} after {} steps", snap.error, snap.steps);
}

#[test]
fn a_blow_up_is_shown_and_reset_recovers() {
    let mut app = tg();
    app.send(Command::SetParam("time.density_bound".into(), ParamValue::Real(0.001)));
    app.step_inline(50);
    let mut h = harness(app);
    h.run();
    let snap = h.state().snapshot().unwrap();
    assert!(snap.error.as_deref().is_some_and(|e| e.contains("unstable at step")), "{:?}", snap.error);
    h.get_by_label_contains("Stopped: unstable at step");
    // The app stays usable: relax the bound, reset, and step again.
    h.state_mut().send(Command::SetParam("time.density_bound".into(), ParamValue::Real(0.5)));
    reset_and_step_again(&mut h);
}

#[test]
fn a_refused_parameter_change_is_said_and_the_run_goes_on() {
    // The corrected jump terms (live) on the refined Taylor-Green, then Xu shifting alone, which
    // the scene's checks refuse with them: the change is dropped, the controls say why, and the
    // run keeps its Xu-Fickian shifting and steps on.
    let src = common::case("taylor_green_refined.toml", &["resolution.dx=0.04"]);
    let mut app = ExplorerApp::inline(src);
    app.send(Command::SetParam("refinement.jump".into(), ParamValue::Choice("corrected".into())));
    app.send(Command::SetParam("physics.shifting.model".into(), ParamValue::Choice("xu".into())));
    app.step_inline(3);
    let mut h = harness(app);
    h.run();
    let snap = h.state().snapshot().unwrap();
    assert!(snap.error.is_none() && snap.steps == 3, "{:?} after {} steps", snap.error, snap.steps);
    let notice = snap.notice.clone().unwrap_or_default();
    assert!(notice.contains("not changed") && notice.contains("xu_fickian"), "{notice}");
    let shifting = snap.scene.scene.physics.shifting.as_ref().expect("shifting");
    assert_eq!(shifting.model, vrsph::sim::shifting::ShiftModel::XuFickian);
    let jump = snap.scene.scene.refinement.as_ref().map(|r| r.jump);
    assert_eq!(jump, Some(vrsph::sim::jump::JumpTreatment::Corrected));
    h.get_by_label_contains("not changed");
    let img = h.render().expect("render");
    img.save(std::env::temp_dir().join("vrsph_refused_change.png")).unwrap();
}

#[test]
fn a_panic_in_the_solver_is_shown_and_reset_recovers() {
    // A panic inside a step (injected through the test hook) is caught where the step runs,
    // the run stops with the step named, the UI keeps drawing, and a reset brings it back.
    let mut app = tg();
    app.step_inline(3);
    app.send(Command::InjectPanic);
    app.step_inline(1);
    let mut h = harness(app);
    h.run();
    let snap = h.state().snapshot().unwrap();
    assert!(snap.error.as_deref().is_some_and(|e| e.contains("panicked at step 3")), "{:?}", snap.error);
    h.get_by_label_contains("Stopped: the solver panicked at step 3");
    assert!(h.render().is_ok(), "the app still renders");
    reset_and_step_again(&mut h);
}

#[test]
fn a_body_is_drawn_moving_with_its_loads() {
    let src = common::edited(common::case("moving_square.toml", &[]), |s| {
        assert_eq!(s.resolution.dx, 0.1);
        s.resolution.dx = 0.25;
        s.zones[0].dx = 0.125;
    });
    let mut app = ExplorerApp::inline(src);
    app.step_inline(200);
    let mut h = harness(app);
    h.run();
    let snap = h.state().snapshot().unwrap();
    let b = &snap.bodies[0];
    // The square has moved: its outline's left edge is past x = 1.
    let left = b.outline.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    assert!(left > 1.0 + 1e-3, "outline {:?}", b.outline);
    assert!(b.cd.is_finite() && b.force[0] < 0.0, "the fluid pushes back: {b:?}");
    // The Bodies panel lists it (the outline and its label are painted, not widgets: checked by
    // eye in docs/results/2026-12-15-bodies.md's screenshot).
    h.get_by_label("Bodies");
    h.get_by_label("square");
}

#[test]
fn compare_mode_runs_the_uniform_twin_beside_the_refined_run() {
    // The refined Taylor-Green at half its resolution (base 25^2, zone at dx/2 = 0.02): the twin
    // is uniform at 0.02, 50 x 50 = 2 500 particles, with no zones.
    let src = common::case("taylor_green_refined.toml", &["resolution.dx=0.04"]);
    let mut src = src;
    for z in &mut src.scene.zones {
        assert_eq!(z.dx, 0.01, "the case's zone");
        z.dx = 0.02;
    }
    src.validate().unwrap();
    let mut app = ExplorerApp::inline(src);
    app.set_compare(true).unwrap();
    app.step_inline(10);
    let twin = app.compare_snapshot().expect("the twin runs");
    assert_eq!(twin.diag.fluid_particles, 2500);
    assert!(twin.zones.is_empty() && twin.refinement.is_none());
    assert_eq!(twin.steps, 10);
    let main = app.snapshot().unwrap();
    assert_eq!(main.steps, 10);
    assert!(main.diag.fluid_particles > 625 && main.diag.fluid_particles < 2500, "{}", main.diag.fluid_particles);
    // Live parameters follow; both draw.
    app.send(Command::SetParam("physics.density_diffusion.xi".into(), ParamValue::Real(0.1)));
    let mut h = harness(app);
    h.run();
    h.get_by_label("Compare with uniform");
    let img = h.render().expect("render");
    // Coloured particles in both halves of the canvas (x from 340 to 880 px).
    let half = |x0: u32, x1: u32| {
        (80..img.height() - 40)
            .step_by(3)
            .flat_map(|y| (x0..x1).step_by(3).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = img.get_pixel(x, y).0;
                p[0].max(p[1]).max(p[2]) as i32 - p[0].min(p[1]).min(p[2]) as i32 > 60
            })
            .count()
    };
    let (left, right) = (half(345, 605), half(615, 875));
    assert!(left > 1000 && right > 1000, "particles drawn left {left}, right {right}");
    img.save(std::env::temp_dir().join("vrsph_compare.png")).unwrap();
    // The twin at the base spacing (25 x 25), at a spacing of the user's (40 x 40), and a
    // spacing the domain does not divide refused with the scene's reason, the twin kept.
    use vrsph::app::TwinDx;
    let app = h.state_mut();
    app.set_twin_dx(TwinDx::Base).unwrap();
    app.step_inline(2);
    assert_eq!(app.compare_snapshot().unwrap().diag.fluid_particles, 625);
    assert_eq!(app.snapshot().unwrap().steps, 2, "both restarted");
    app.set_twin_dx(TwinDx::Other(0.025)).unwrap();
    app.step_inline(1);
    assert_eq!(app.compare_snapshot().unwrap().diag.fluid_particles, 1600);
    let e = app.set_twin_dx(TwinDx::Other(0.03)).unwrap_err();
    assert!(e.contains("whole number of dx"), "{e}");
    assert_eq!(app.twin_dx(), TwinDx::Other(0.025));
    assert_eq!(app.compare_snapshot().unwrap().diag.fluid_particles, 1600);
    h.run();
    h.render().expect("render").save(std::env::temp_dir().join("vrsph_compare_any_dx.png")).unwrap();
    // Off again: one canvas.
    assert!(h.state_mut().set_compare(false).is_ok());
    assert!(h.state().compare_snapshot().is_none());
    // A scene without a zone has nothing to compare with.
    let mut plain = tg();
    assert!(plain.set_compare(true).unwrap_err().contains("no enabled zone"));
}

#[test]
fn per_level_steps_show_in_the_status_and_the_step_bin_field() {
    // The refined Taylor-Green at half resolution with per-level steps, after a few cycles: the
    // panel has the multi_step choice, the status row lists the particles per step
    // (the numbers the solver reports), and colouring by step_bin draws two colours (the zone
    // and its band at the finest step, the rest at twice it).
    let src = common::half_resolution_refined(common::case("taylor_green_refined.toml", &["time.multi_step=levels"]));
    let mut app = ExplorerApp::inline(src);
    app.step_inline(6);
    let bins = app.snapshot().unwrap().per_bin.clone().expect("bins with per-level steps");
    assert!(bins.len() == 2 && bins.iter().all(|&n| n > 100), "{bins:?}");
    app.send(Command::SetField("step_bin".into()));
    let mut h = harness(app);
    h.run();
    h.get_by_label("by step");
    h.get_by_label(&format!("1dt: {}  2dt: {}", bins[0], bins[1]));
    h.get_by_label("multi_step");
    let img = h.render().expect("render");
    let (n, samples) = coloured_pixels(&img);
    assert!(n > 3000, "particles drawn: {n}");
    let distinct: std::collections::BTreeSet<[u8; 3]> = samples
        .iter()
        .filter(|p| p.iter().max().unwrap() - p.iter().min().unwrap() > 60)
        .map(|p| p.map(|c| c / 32))
        .collect();
    assert!(distinct.len() >= 2, "one colour only: {distinct:?}");
    img.save(std::env::temp_dir().join("vrsph_step_bins.png")).unwrap();
}

#[test]
fn split_lab_solves_the_published_masses_and_e_follows_eps() {
    // The lab opens from the top bar and shows the paper's reference split (cubic spline,
    // hexagon + centre, eps 0.4, alpha 0.9) with the masses of Vacondio et al. 2013 (vertices
    // 0.1368824, centre 0.1787056, to the 7 digits shown); moving eps changes E, and at
    // eps 0.2 the split is at least 100 times worse (the functional's minimum is near 0.375).
    let mut h = harness(tg());
    h.run();
    h.get_by_label("Split lab").click();
    h.run();
    assert!(h.state_mut().lab_mut().open, "the button opens the lab");
    h.get_by_label("Split one particle");
    h.get_by_label("0.1368824");
    h.get_by_label("0.1787056");
    let e_ref = h.state_mut().lab_mut().split_result().rule.error_rel;
    h.get_by_label(&format!("E / int W^2 = {e_ref:.4e}"));
    let img = h.render().expect("render");
    img.save(std::env::temp_dir().join("vrsph_split_lab.png")).unwrap();
    // The eps slider itself, from the keyboard: focused, each arrow press moves it one step.
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "x h: daughter distance").focus();
    h.run();
    for _ in 0..3 {
        h.key_press(egui::Key::ArrowLeft);
        h.run();
    }
    let moved = h.state_mut().lab_mut().split.eps;
    assert!(moved < 0.4, "the slider moved eps: {moved}");
    let e_moved = h.state_mut().lab_mut().split_result().rule.error_rel;
    assert!(e_moved != e_ref, "E follows the slider: {e_moved:.4e} at eps {moved}");
    h.get_by_label(&format!("E / int W^2 = {e_moved:.4e}"));
    h.state_mut().lab_mut().split.eps = 0.2;
    h.run();
    let e_02 = h.state_mut().lab_mut().split_result().rule.error_rel;
    h.get_by_label(&format!("E / int W^2 = {e_02:.4e}"));
    assert!(e_02 > 100.0 * e_ref, "E at eps 0.2: {e_02:.3e}, at 0.4: {e_ref:.3e}");
    // The curve's minimum lies between 0.3 and 0.45, and the button goes there.
    h.get_by_label("Go to the least E").click();
    h.run();
    let eps = h.state_mut().lab_mut().split.eps;
    assert!((0.3..0.45).contains(&eps), "least-E eps {eps}");
    let e_min = h.state_mut().lab_mut().split_result().rule.error_rel;
    assert!(e_min <= e_ref, "{e_min} vs {e_ref}");
    // The merge tab: two equal particles one spacing apart, merged by kernel matching.
    h.get_by_label("Merge two").click();
    h.run();
    h.get_by_label("kernel matching (paper)");
    let m = h.state_mut().lab_mut().merge_result().merged;
    assert!((m.m - 2.0).abs() < 1e-12 && m.h > 1.0 && m.h < 1.2, "{m:?}");
}

#[test]
fn the_packing_error_field_shows_where_splits_part_density_and_packing() {
    // Lesson 1's tank with its zone (the default split), 300 steps in: the packing error (the
    // kernel-summed density over the carried one) is drawn with the diverging map, both signs
    // present. Looked at (the PNG saved below): red along the zone's rim, where the fine
    // particles next to the coarse ones pack more than their density says; a fainter blue ring
    // of coarse neighbours outside it; deep blue along the free surface, whose kernel sums are
    // truncated (it sets the auto range); white elsewhere.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lessons").join("01_resolution_jump.toml");
    let src = vrsph::scene::SceneSource::open(&path, &[]).unwrap();
    let mut app = ExplorerApp::inline(src);
    app.step_inline(300);
    let error = app.snapshot().map(|s| s.error.clone());
    assert!(error.is_some_and(|e| e.is_none()), "the run failed");
    app.send(Command::SetField("packing_error".into()));
    let mut h = harness(app);
    h.run();
    assert_eq!(h.state().snapshot().unwrap().field, "packing_error");
    let img = h.render().expect("render");
    let (n, samples) = coloured_pixels(&img);
    assert!(n > 200, "coloured particles drawn: {n}");
    let red = samples.iter().filter(|p| p[0] as i32 - p[2] as i32 > 60).count();
    let blue = samples.iter().filter(|p| p[2] as i32 - p[0] as i32 > 60).count();
    assert!(red > 20 && blue > 20, "both signs: {red} red, {blue} blue pixels");
    img.save(std::env::temp_dir().join("vrsph_packing_error.png")).unwrap();
}

#[test]
fn every_lesson_loads_steps_through_and_runs() {
    // Each lesson in lessons/ opens with its first step shown; "Next step" applies each step's
    // changes (the test checks the parameters, the field, the lab and the compare mode against
    // the file) and the scene runs a few steps after each, without an error.
    use vrsph::scene::params;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lessons");
    let mut files: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert!(files.len() >= 5, "{files:?}");
    for f in files {
        let src = vrsph::scene::SceneSource::open(&f, &[]).unwrap();
        let lesson = src.scene.lesson.clone().expect("a lesson table");
        // A desktop-sized window: the split lab (lesson 5) opens beside the lesson panel.
        let mut h = harness_sized(ExplorerApp::inline(src), egui::vec2(1600.0, 900.0));
        h.run_steps(2);
        h.get_by_label(&lesson.title);
        for (k, step) in lesson.steps.iter().enumerate() {
            if k > 0 {
                h.get_by_label("Next step").click();
                h.run_steps(2);
            }
            assert_eq!(h.state().lesson().unwrap().step, k, "{}", f.display());
            h.state_mut().step_inline(3);
            h.run_steps(2);
            h.get_by_label(&format!("step {} of {}", k + 1, lesson.steps.len()));
            let s = h.state().snapshot().unwrap().clone();
            assert!(s.error.is_none(), "{} step {k}: {:?}", f.display(), s.error);
            for (key, v, _) in step.params().unwrap() {
                let got = (params::param(&key).unwrap().get)(&s.scene.scene);
                assert_eq!(got, Some(v), "{} step {k}: {key}", f.display());
            }
            if let Some(field) = &step.field {
                assert_eq!(&s.field, field, "{} step {k}", f.display());
            }
            if let Some(lab) = &step.lab {
                let l = h.state_mut().lab_mut();
                assert!(l.open);
                if let Some(e) = lab.eps {
                    assert_eq!(l.split.eps, e);
                }
            }
            if let Some(on) = step.compare {
                assert_eq!(h.state().compare_snapshot().is_some(), on, "{} step {k}", f.display());
            }
        }
    }
}

#[test]
fn editing_zones_mid_run_keeps_attached_zones_where_they_start() {
    // The scene (what "Save scene" writes and a reset rebuilds) describes t = 0. After the
    // moving square has travelled, sending its zones back unchanged (what any zone edit in the
    // panel does) must leave the scene's zone where the file put it, around the square's
    // starting position, not where the zone has moved to.
    use vrsph::app::solver::SolverCore;
    let src = common::case("moving_square.toml", &["resolution.dx=0.04"]);
    let before = src.scene.zones.clone();
    assert!(before[0].body.is_some(), "the case's zone follows the square");
    let mut core = SolverCore::new(src, 1);
    core.apply(Command::Step(300));
    core.tick();
    let s = core.snapshot();
    let moved = s.zones.clone();
    // Far more than the 1e-9 m the scene's zone is held to below.
    let travel = moved[0].shape.center().x - before[0].shape.center().x;
    assert!(travel > 1e-3, "the live zone moved with the square: {travel} m by t = {}", s.time);
    core.apply(Command::SetZones(moved.clone()));
    let after = core.snapshot();
    let (
        vrsph::sim::refinement::zones::ZoneShape::Box { min: a, max: b },
        vrsph::sim::refinement::zones::ZoneShape::Box { min: c, max: d },
    ) = (after.scene.scene.zones[0].shape, before[0].shape)
    else {
        panic!("box zones")
    };
    for k in 0..2 {
        assert!((a[k] - c[k]).abs() < 1e-9 && (b[k] - d[k]).abs() < 1e-9, "scene zone {a:?}-{b:?}, file {c:?}-{d:?}");
    }
    assert_eq!(after.zones[0].shape, moved[0].shape, "the live zone stays where it is");
}

#[test]
fn open_boundaries_are_drawn_and_the_inflow_is_live() {
    let mut app = ExplorerApp::inline(common::case("channel_open.toml", &[]));
    app.step_inline(100);
    let mut h = harness(app);
    h.run();
    let snap = h.state().snapshot().unwrap();
    let buffers = snap.instances.iter().filter(|i| i.kind == 2).count();
    assert!(buffers >= 2 * 20 * 4, "{buffers} buffer particles drawn (2 boundaries x 20 columns x 4 layers)");
    // The inflow scale is a live parameter of the panel.
    h.get_by_label("scale 1");
    h.state_mut().send(Command::SetParam("inlet.scale".into(), ParamValue::Real(0.5)));
    h.state_mut().step_inline(10);
    h.run();
    let snap = h.state().snapshot().unwrap();
    assert_eq!(snap.scene.scene.inlets[0].scale, 0.5);
    // The wall pressure floor, absent in an open case, is offered ("enable") and applies live.
    h.get_by_label("fluid.wall_pressure_floor");
    assert_eq!(snap.scene.scene.fluid.wall_pressure_floor, None);
    h.state_mut().send(Command::SetParam("fluid.wall_pressure_floor".into(), ParamValue::Real(0.0)));
    h.state_mut().step_inline(10);
    h.run();
    let snap = h.state().snapshot().unwrap();
    assert_eq!(snap.scene.scene.fluid.wall_pressure_floor, Some(0.0));
    h.get_by_label("wall_pressure_floor Pa");
    let img = h.render().expect("rendered");
    img.save(std::env::temp_dir().join("vrsph_open_floor.png")).unwrap();
}
