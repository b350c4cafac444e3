//! The explorer: an eframe app that drives the solver on its own thread, draws the particles
//! with the wgpu renderer and lets the user edit refinement zones and parameters live.
//!
//! Panels: top (case picker, open, save), left (run controls, status, colour, parameters,
//! zones, stage timings), right (case description, hovered particle, plots, help), centre
//! (the canvas: particles, walls, zones; pan with the right or middle button, zoom with the
//! wheel, draw and drag zones with the left button).

pub mod lab;
pub mod lesson;
pub mod solver;
pub mod view;

use crate::colormap;
use crate::render::{ParticleCallback, Uniforms};
use crate::scene::SceneSource;
use crate::scene::params::{PARAMS, ParamKind, ParamValue};
use crate::sim::fields::{self, FIELDS};
use crate::sim::refinement::zones::{Zone, ZoneShape};
use eframe::egui::{self, Color32, Key, Pos2, Rect, Sense, Stroke, Vec2};
use glam::DVec2;
use solver::{Command, Snapshot, SolverCore, SolverThread};
use std::path::{Path, PathBuf};
use std::time::Instant;
use view::View;

/// Where the solver runs.
pub enum Driver {
    /// On its own thread (the desktop app).
    Thread(SolverThread),
    /// Inline, one tick per frame (tests, screenshots): deterministic.
    Inline(Box<SolverCore>),
}

impl Driver {
    /// Applies a command (an inline solver publishes its new snapshot into `snap` at once).
    fn send(&mut self, snap: &mut Option<Snapshot>, c: Command) {
        match self {
            Driver::Thread(t) => t.send(c),
            Driver::Inline(core) => {
                core.apply(c);
                *snap = Some(core.snapshot());
            }
        }
    }

    /// A new snapshot, if there is one: the thread's latest, or an inline tick's.
    fn poll(&mut self) -> Option<Snapshot> {
        match self {
            Driver::Thread(t) => t.latest(),
            Driver::Inline(core) => (core.busy() && core.tick()).then(|| core.snapshot()),
        }
    }

    /// Steps an inline solver `n` times and publishes (a threaded one is left alone).
    fn step_inline(&mut self, snap: &mut Option<Snapshot>, n: u32) {
        if let Driver::Inline(core) = self {
            core.apply(Command::Step(n));
            core.tick();
            *snap = Some(core.snapshot());
        }
    }
}

/// What a left-button drag on the canvas does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Move zones (drag inside) or resize them (drag the handle); pan on empty space.
    Select,
    /// Draw a new box zone.
    Box,
    /// Draw a new circle zone.
    Circle,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Drag {
    Pan,
    Move(usize, DVec2),
    Resize(usize),
    Create(DVec2),
}

/// History for the plots.
#[derive(Default)]
struct History {
    t: Vec<f64>,
    ke: Vec<f64>,
    count: Vec<f64>,
    err: Vec<f64>,
    /// Per body: (C_D, C_L) at each recorded time.
    coeffs: Vec<Vec<[f64; 2]>>,
}

/// The compare mode: the same scene, uniform at its finest zone's spacing, in a second solver
/// that follows the first one's play, pause, step, reset and live parameters.
struct Compare {
    driver: Driver,
    snap: Option<Snapshot>,
    /// The uniform spacing (m).
    dx: f64,
}

/// The uniform twin of a scene for the compare mode: its zones and `[refinement]` removed and
/// `resolution.dx` set to the finest enabled zone's spacing, so it holds everywhere the
/// resolution the refined run has only in its zones. `zones` are the zones in force (edited
/// ones included). Errors say why there is no twin (no zone, or the validation's message).
pub fn uniform_twin(src: &SceneSource, zones: &[Zone]) -> Result<(SceneSource, f64), String> {
    let dx = zones.iter().filter(|z| z.enabled).map(|z| z.dx).fold(f64::INFINITY, f64::min);
    if !dx.is_finite() {
        return Err("compare: the scene has no enabled zone, so nothing is refined to compare against".into());
    }
    let mut twin = src.clone();
    twin.scene.zones.clear();
    twin.scene.refinement = None;
    twin.scene.resolution.dx = dx.min(twin.scene.resolution.dx);
    twin.scene.name = format!("{} (uniform dx {dx:.3e})", twin.scene.name);
    twin.validate().map_err(|e| format!("compare: the uniform twin is not valid: {e}"))?;
    Ok((twin, dx))
}

/// The explorer app.
pub struct ExplorerApp {
    driver: Driver,
    compare: Option<Compare>,
    snap: Option<Snapshot>,
    view: View,
    fit_pending: bool,
    tool: Tool,
    drag: Option<Drag>,
    draft_zones: Option<Vec<Zone>>,
    zone_dx_factor: f64,
    auto_range: bool,
    fixed_range: [f32; 2],
    steps_per_snapshot: u32,
    cases: Vec<PathBuf>,
    open_path: String,
    save_path: String,
    message: Option<String>,
    history: History,
    last_frame: Option<Instant>,
    frame_ms: f64,
    hover_world: Option<DVec2>,
    lab: lab::SplitLabWindow,
    lesson: Option<lesson::LessonState>,
    lessons: Vec<PathBuf>,
}

/// Lists `cases/*.toml` beside the working directory (or the source tree).
pub fn list_cases() -> Vec<PathBuf> {
    list_toml_in("cases")
}

/// Lists `DIR/*.toml` beside the working directory, or else in the source tree, sorted.
fn list_toml_in(dir: &str) -> Vec<PathBuf> {
    let dirs = [PathBuf::from(dir), Path::new(env!("CARGO_MANIFEST_DIR")).join(dir)];
    for d in dirs {
        if let Ok(rd) = std::fs::read_dir(&d) {
            let mut v: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            v.sort();
            return v;
        }
    }
    Vec::new()
}

impl ExplorerApp {
    /// An app whose solver runs on its own thread.
    pub fn threaded(src: SceneSource, threads: usize, ctx: &egui::Context) -> Self {
        let c = ctx.clone();
        let t = SolverThread::spawn(src.clone(), threads, move || c.request_repaint());
        Self::with_driver(Driver::Thread(t), &src)
    }

    /// An app whose solver ticks inline, once per frame (deterministic; for tests).
    pub fn inline(src: SceneSource) -> Self {
        let core = SolverCore::new(src.clone(), 1);
        Self::with_driver(Driver::Inline(Box::new(core)), &src)
    }

    fn with_driver(driver: Driver, src: &SceneSource) -> Self {
        let mut app = ExplorerApp {
            driver,
            compare: None,
            snap: None,
            view: View::default(),
            fit_pending: true,
            tool: Tool::Select,
            drag: None,
            draft_zones: None,
            zone_dx_factor: 0.5,
            auto_range: true,
            fixed_range: [0.0, 1.0],
            steps_per_snapshot: 5,
            cases: list_cases(),
            open_path: relative_to_cwd(&src.file),
            save_path: "saved_scene.toml".into(),
            message: None,
            history: History::default(),
            last_frame: None,
            frame_ms: 0.0,
            hover_world: None,
            lab: lab::SplitLabWindow::default(),
            lesson: None,
            lessons: lesson::list_lessons(),
        };
        if let Driver::Inline(core) = &mut app.driver {
            app.snap = Some(core.snapshot());
        }
        app.start_lesson(src.scene.lesson.clone(), Path::new(&src.file));
        app
    }

    /// Sends a command to the solver (and the commands that keep it in step to the compare
    /// mode's uniform twin).
    pub fn send(&mut self, c: Command) {
        if let Some(cmp) = &mut self.compare {
            let mirror = match &c {
                Command::SetRunning(_) | Command::Step(_) | Command::Reset | Command::SetField(_) => true,
                Command::SetStepsPerSnapshot(_) => true,
                Command::SetParam(k, _) => !k.starts_with("refinement.") && k != "resolution.dx",
                _ => false,
            };
            if mirror {
                cmp.driver.send(&mut cmp.snap, c.clone());
            }
        }
        if matches!(c, Command::Load(_)) {
            self.compare = None;
        }
        self.driver.send(&mut self.snap, c);
    }

    /// Turns the compare mode on (the uniform twin of the current scene starts at t = 0 beside
    /// it, and the refined run is reset so that both start together) or off. Returns why it
    /// cannot be turned on.
    pub fn set_compare(&mut self, on: bool) -> Result<(), String> {
        if !on {
            self.compare = None;
            self.fit_pending = true;
            return Ok(());
        }
        let Some(s) = &self.snap else { return Err("compare: no scene loaded".into()) };
        let (twin, dx) = uniform_twin(&s.scene, &s.zones)?;
        let running = s.running;
        let driver = match &self.driver {
            Driver::Thread(_) => Driver::Thread(SolverThread::spawn(twin, 1, || {})),
            Driver::Inline(_) => Driver::Inline(Box::new(SolverCore::new(twin, 1))),
        };
        let mut cmp = Compare { driver, snap: None, dx };
        if let Driver::Inline(core) = &mut cmp.driver {
            cmp.snap = Some(core.snapshot());
        }
        self.compare = Some(cmp);
        // The canvas halves: fit the domain again.
        self.fit_pending = true;
        self.send(Command::Reset);
        self.send(Command::SetStepsPerSnapshot(self.steps_per_snapshot));
        self.send(Command::SetRunning(running));
        Ok(())
    }

    /// The split lab's window (its settings and solved split).
    pub fn lab_mut(&mut self) -> &mut lab::SplitLabWindow {
        &mut self.lab
    }

    /// The compare mode's uniform twin's snapshot, when the mode is on.
    pub fn compare_snapshot(&self) -> Option<&Snapshot> {
        self.compare.as_ref().and_then(|c| c.snap.as_ref())
    }

    /// Ticks an inline solver `n` times (tests).
    pub fn step_inline(&mut self, n: u32) {
        self.driver.step_inline(&mut self.snap, n);
        if let Some(cmp) = &mut self.compare {
            cmp.driver.step_inline(&mut cmp.snap, n);
        }
    }

    /// The current snapshot.
    pub fn snapshot(&self) -> Option<&Snapshot> {
        self.snap.as_ref()
    }

    fn poll(&mut self) {
        if let Some(cmp) = &mut self.compare
            && let Some(s) = cmp.driver.poll()
        {
            cmp.snap = Some(s);
        }
        if let Some(s) = self.driver.poll() {
            self.record(&s);
            self.snap = Some(s);
        }
    }

    fn record(&mut self, s: &Snapshot) {
        let h = &mut self.history;
        if h.t.last().is_some_and(|&t| s.time < t) {
            *h = History::default();
        }
        if h.t.last() == Some(&s.time) {
            return;
        }
        h.t.push(s.time);
        h.ke.push(s.diag.kinetic_energy);
        h.count.push(s.diag.fluid_particles as f64);
        h.err.push(
            s.errors
                .as_ref()
                .and_then(|e| e.get("velocity_l2_rel").or(e.get("pressure_l2_rel")).copied())
                .unwrap_or(f64::NAN),
        );
        h.coeffs.resize(s.bodies.len(), Vec::new());
        for (c, b) in h.coeffs.iter_mut().zip(&s.bodies) {
            c.push([b.cd, b.cl]);
        }
        if h.t.len() > 4000 {
            for v in [&mut h.t, &mut h.ke, &mut h.count, &mut h.err] {
                v.drain(..2000);
            }
            for c in &mut h.coeffs {
                c.drain(..2000.min(c.len()));
            }
        }
    }

    fn load(&mut self, path: &Path) {
        match SceneSource::open(path, &[]) {
            Ok(src) => {
                self.open_path = relative_to_cwd(&path.display().to_string());
                self.message = None;
                self.fit_pending = true;
                self.history = History::default();
                self.draft_zones = None;
                let lesson = src.scene.lesson.clone();
                self.send(Command::Load(Box::new(src)));
                self.start_lesson(lesson, path);
            }
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    fn zones(&self) -> Vec<Zone> {
        self.draft_zones.clone().or_else(|| self.snap.as_ref().map(|s| s.zones.clone())).unwrap_or_default()
    }

    fn set_zones(&mut self, z: Vec<Zone>) {
        self.send(Command::SetZones(z));
        self.draft_zones = None;
    }

    /// Adds a box zone over the middle third of the view's domain at half the base spacing
    /// (also the "Add zone" button).
    pub fn add_default_zone(&mut self) {
        let Some(s) = &self.snap else { return };
        let d = &s.scene.scene.domain;
        let (lo, hi) = (DVec2::from(d.min), DVec2::from(d.max));
        let a = lo + (hi - lo) / 3.0;
        let b = lo + 2.0 * (hi - lo) / 3.0;
        let mut z = self.zones();
        z.push(Zone {
            shape: ZoneShape::Box { min: a.to_array(), max: b.to_array() },
            dx: s.scene.scene.resolution.dx * self.zone_dx_factor,
            enabled: true,
            attach: None,
        });
        self.set_zones(z);
    }

    /// Draws the whole UI into `ui`.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let now = Instant::now();
        if let Some(t) = self.last_frame {
            let ms = (now - t).as_secs_f64() * 1e3;
            self.frame_ms = if self.frame_ms == 0.0 { ms } else { 0.9 * self.frame_ms + 0.1 * ms };
        }
        self.last_frame = Some(now);
        self.poll();
        self.keyboard(ui);

        egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
        egui::Panel::left("controls").default_size(300.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
        });
        egui::Panel::right("info").default_size(280.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.info(ui));
        });
        if self.lesson.is_some() {
            egui::Panel::right("lesson").default_size(300.0).show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.lesson_panel(ui));
            });
        }
        egui::CentralPanel::default().show(ui, |ui| self.canvas(ui));
        self.lab.show(ui.ctx());
        if let Driver::Inline(core) = &self.driver
            && core.busy()
        {
            ui.ctx().request_repaint();
        }
    }

    fn keyboard(&mut self, ui: &egui::Ui) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let (space, s, r, f) = ui.input(|i| {
            (i.key_pressed(Key::Space), i.key_pressed(Key::S), i.key_pressed(Key::R), i.key_pressed(Key::F))
        });
        let running = self.snap.as_ref().is_some_and(|s| s.running);
        if space {
            self.send(Command::SetRunning(!running));
        }
        if s {
            self.send(Command::Step(1));
        }
        if r {
            self.send(Command::Reset);
        }
        if f {
            self.fit_pending = true;
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.strong("vrsph");
            let current = self.snap.as_ref().map(|s| s.scene.scene.name.clone()).unwrap_or_default();
            let mut pick: Option<PathBuf> = None;
            egui::ComboBox::from_label("case").selected_text(current).show_ui(ui, |ui| {
                for c in &self.cases {
                    let name = c.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
                    if ui.selectable_label(false, name).clicked() {
                        pick = Some(c.clone());
                    }
                }
            });
            if !self.lessons.is_empty() {
                egui::ComboBox::from_label("lesson").selected_text("open a lesson").show_ui(ui, |ui| {
                    for c in &self.lessons {
                        let name = c.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
                        if ui.selectable_label(false, name).clicked() {
                            pick = Some(c.clone());
                        }
                    }
                });
            }
            if let Some(p) = pick {
                self.load(&p);
            }
            ui.separator();
            ui.add(
                egui::TextEdit::singleline(&mut self.open_path).desired_width(220.0).hint_text("path to a scene .toml"),
            );
            if ui.button("Open").clicked() {
                let p = PathBuf::from(self.open_path.clone());
                self.load(&p);
            }
            ui.separator();
            let lbl = ui.label("save as");
            ui.add(egui::TextEdit::singleline(&mut self.save_path).desired_width(160.0)).labelled_by(lbl.id);
            let save = ui
                .button("Save scene")
                .on_hover_text(
                    "Write the scene, with its current parameters and zones, as TOML that `vrsph run` accepts",
                )
                .clicked();
            if save && let Some(s) = &self.snap {
                match std::fs::write(&self.save_path, s.scene.scene.to_toml()) {
                    Ok(()) => self.message = Some(format!("saved {}", self.save_path)),
                    Err(e) => self.message = Some(format!("cannot write {}: {e}", self.save_path)),
                }
            }
            ui.separator();
            ui.toggle_value(&mut self.lab.open, "Split lab").on_hover_text(
                "One particle split (or two merged) by the simulation's rule: the daughters' masses, \
                 the density error they leave and how it depends on eps and alpha",
            );
            ui.separator();
            let mut on = self.compare.is_some();
            let toggled = ui
                .checkbox(&mut on, "Compare with uniform")
                .on_hover_text(
                    "Run the same scene uniform at the finest zone's spacing beside this one (both restart), \
                     with their particle counts, steps per second and errors: what refinement buys",
                )
                .changed();
            if toggled && let Err(e) = self.set_compare(on) {
                self.message = Some(e);
            }
            if let Some(m) = &self.message {
                ui.separator();
                ui.colored_label(Color32::from_rgb(220, 160, 60), m);
            }
        });
    }

    fn controls(&mut self, ui: &mut egui::Ui) {
        let Some(s) = self.snap.clone() else {
            ui.label("starting the solver...");
            return;
        };
        ui.heading("Run");
        ui.horizontal(|ui| {
            let label = if s.running { "Pause" } else { "Play" };
            if ui.button(label).on_hover_text("space").clicked() {
                self.send(Command::SetRunning(!s.running));
            }
            if ui.button("Step").on_hover_text("s").clicked() {
                self.send(Command::Step(1));
            }
            if ui.button("Reset").on_hover_text("r: rebuild from the scene; restart parameters apply").clicked() {
                self.history = History::default();
                self.send(Command::Reset);
            }
            if ui.button("Fit").on_hover_text("f").clicked() {
                self.fit_pending = true;
            }
        });
        if ui
            .add(egui::Slider::new(&mut self.steps_per_snapshot, 1..=200).logarithmic(true).text("steps / frame"))
            .changed()
        {
            self.send(Command::SetStepsPerSnapshot(self.steps_per_snapshot));
        }
        let mut stream = s.logging;
        let toggle = ui.checkbox(&mut stream, "stream to a rerun viewer");
        let toggle = toggle.on_hover_text(if cfg!(feature = "rerun") {
            "log every snapshot to a rerun viewer at rerun+http://127.0.0.1:9876/proxy (start `rerun` first)"
        } else {
            "this build has no rerun support (feature `rerun`)"
        });
        if toggle.changed() {
            let target = stream.then(|| crate::log::RerunTarget::Connect(crate::log::DEFAULT_VIEWER_URL.into()));
            self.send(Command::SetRerun(target));
        }
        if let Some(e) = &s.error {
            ui.colored_label(Color32::from_rgb(230, 80, 80), format!("Stopped: {e}"));
            ui.label("Reset, or change parameters and reset.");
        }
        if let Some(n) = &s.notice {
            ui.colored_label(Color32::from_rgb(220, 160, 60), n);
        }
        ui.separator();
        egui::Grid::new("status").num_columns(2).show(ui, |ui| {
            ui.label("time");
            ui.label(format!("{:.5} s", s.time));
            ui.end_row();
            ui.label("step");
            ui.label(format!("{}", s.steps));
            ui.end_row();
            ui.label("dt");
            ui.label(format!("{:.3e} s", s.dt));
            ui.end_row();
            ui.label("particles");
            ui.label(format!("{} fluid", s.diag.fluid_particles));
            ui.end_row();
            ui.label("by level");
            ui.label(s.per_level.iter().enumerate().map(|(l, n)| format!("L{l}: {n}")).collect::<Vec<_>>().join("  "));
            ui.end_row();
            // Wall-clock figures are not shown for the inline driver (tests): its snapshots
            // must not depend on the machine's speed.
            let timed = matches!(self.driver, Driver::Thread(_));
            let shown = |v: String| if timed { v } else { "-".to_string() };
            ui.label("steps/s");
            ui.label(shown(format!("{:.1}", s.steps_per_sec)));
            ui.end_row();
            ui.label("splits/merges per s");
            ui.label(shown(format!("{:.0} / {:.0}", s.refine_per_sec[0], s.refine_per_sec[1])));
            ui.end_row();
            ui.label("frame");
            ui.label(shown(format!("{:.1} ms", self.frame_ms)));
            ui.end_row();
        });
        ui.separator();
        ui.heading("Colour");
        let mut field = s.field.clone();
        egui::ComboBox::from_label("colour by").selected_text(field.clone()).show_ui(ui, |ui| {
            for f in FIELDS {
                ui.selectable_value(&mut field, f.name.to_string(), f.name).on_hover_text(f.help);
            }
        });
        if field != s.field {
            self.send(Command::SetField(field));
        }
        ui.checkbox(&mut self.auto_range, "auto range");
        if !self.auto_range {
            ui.horizontal(|ui| {
                ui.add(egui::DragValue::new(&mut self.fixed_range[0]).speed(0.01).prefix("min "));
                ui.add(egui::DragValue::new(&mut self.fixed_range[1]).speed(0.01).prefix("max "));
            });
        } else {
            self.fixed_range = self.range(&s);
        }
        self.legend(ui, &s);
        ui.separator();
        self.zone_panel(ui, &s);
        ui.separator();
        ui.heading("Parameters");
        for decl in PARAMS {
            let Some(value) = (decl.get)(&s.scene.scene) else {
                if let Some(v) = decl.on {
                    ui.horizontal(|ui| {
                        ui.weak(decl.key).on_hover_text(decl.help);
                        if ui.small_button("enable").on_hover_text(format!("switch this term on at {v}")).clicked() {
                            self.send(Command::SetParam(decl.key.into(), ParamValue::Real(v)));
                        }
                    });
                }
                continue;
            };
            ui.horizontal(|ui| {
                let tag = if decl.live { "" } else { " (reset)" };
                match (decl.kind, value) {
                    (ParamKind::Real { min, max }, ParamValue::Real(mut x)) => {
                        let speed = (x.abs() * 0.01).max(1e-12);
                        let r = ui.add(egui::DragValue::new(&mut x).range(min..=max).speed(speed).max_decimals(6));
                        let r = r.on_hover_text(format!("{} [{}]: {}{}", decl.key, decl.unit, decl.help, tag));
                        if r.changed() {
                            self.send(Command::SetParam(decl.key.into(), ParamValue::Real(x)));
                        }
                    }
                    (ParamKind::Choice(names), ParamValue::Choice(mut c)) => {
                        let before = c.clone();
                        let short = decl.key.rsplit('.').next().unwrap_or(decl.key);
                        egui::ComboBox::new(decl.key, short).selected_text(c.clone()).show_ui(ui, |ui| {
                            for n in names {
                                ui.selectable_value(&mut c, n.to_string(), *n);
                            }
                        });
                        if c != before {
                            self.send(Command::SetParam(decl.key.into(), ParamValue::Choice(c)));
                        }
                    }
                    _ => {}
                }
                if matches!(decl.kind, ParamKind::Real { .. }) {
                    let short = decl.key.rsplit('.').next().unwrap_or(decl.key);
                    ui.label(format!("{short} {}{tag}", decl.unit)).on_hover_text(decl.help);
                } else {
                    ui.label(tag.trim()).on_hover_text(decl.help);
                }
            });
        }
        ui.separator();
        ui.heading("Stage timings (last step)");
        let timed = matches!(self.driver, Driver::Thread(_));
        egui::Grid::new("timings").num_columns(2).show(ui, |ui| {
            for (n, ms) in &s.stage_ms {
                ui.label(*n);
                ui.label(if timed { format!("{ms:.2} ms") } else { "-".into() });
                ui.end_row();
            }
        });
    }

    fn zone_panel(&mut self, ui: &mut egui::Ui, s: &Snapshot) {
        ui.heading("Refinement zones");
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.tool, Tool::Select, "Select")
                .on_hover_text("drag a zone to move it, its corner handle to resize");
            ui.selectable_value(&mut self.tool, Tool::Box, "Draw box");
            ui.selectable_value(&mut self.tool, Tool::Circle, "Draw circle");
        });
        ui.horizontal(|ui| {
            ui.add(egui::Slider::new(&mut self.zone_dx_factor, 0.1..=1.0).text("new zone dx / base dx"));
        });
        if ui.button("Add zone").on_hover_text("a box over the middle of the domain").clicked() {
            self.add_default_zone();
        }
        let mut zones = self.zones();
        let mut changed = false;
        let mut remove = None;
        let base = s.scene.scene.resolution.dx;
        for (k, z) in zones.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                changed |= ui.checkbox(&mut z.enabled, format!("zone {k}")).changed();
                let kind = match z.shape {
                    ZoneShape::Box { .. } => "box",
                    ZoneShape::Circle { .. } => "circle",
                };
                ui.label(kind);
                changed |= ui
                    .add(
                        egui::DragValue::new(&mut z.dx)
                            .range(base / 64.0..=4.0 * base)
                            .speed(base * 0.01)
                            .prefix("dx ")
                            .max_decimals(5),
                    )
                    .on_hover_text("target spacing inside the zone (m)")
                    .changed();
                if ui.small_button("Delete").clicked() {
                    remove = Some(k);
                }
            });
        }
        if let Some(k) = remove {
            zones.remove(k);
            changed = true;
        }
        if changed {
            self.set_zones(zones);
        }
        if let Some(r) = &s.refinement {
            ui.label(format!("splits {}  merges {}", r.splits, r.merges));
        }
    }

    fn range(&self, s: &Snapshot) -> [f32; 2] {
        if !self.auto_range {
            return self.fixed_range;
        }
        let [lo, hi] = s.range;
        let [a, b] = colormap::display_range(colormap::for_field(&s.field), lo as f64, hi as f64);
        [a as f32, b as f32]
    }

    fn legend(&self, ui: &mut egui::Ui, s: &Snapshot) {
        let decl = fields::field(&s.field);
        let [lo, hi] = self.range(s);
        let cm = colormap::for_field(&s.field);
        let (rect, _) = ui.allocate_exact_size(Vec2::new(ui.available_width().min(260.0), 14.0), Sense::hover());
        let n = 64;
        for k in 0..n {
            let t0 = k as f32 / n as f32;
            let c = cm.rgba8(t0 + 0.5 / n as f32);
            let r = Rect::from_min_max(
                Pos2::new(rect.left() + rect.width() * t0, rect.top()),
                Pos2::new(rect.left() + rect.width() * (k + 1) as f32 / n as f32, rect.bottom()),
            );
            ui.painter().rect_filled(r, 0.0, Color32::from_rgb(c[0], c[1], c[2]));
        }
        let unit = decl.map_or("", |d| d.unit);
        ui.horizontal(|ui| {
            ui.label(format!("{lo:.3e}"));
            ui.label(format!("{} [{unit}]", s.field));
            ui.label(format!("{hi:.3e}"));
        });
    }

    fn info(&mut self, ui: &mut egui::Ui) {
        let Some(s) = self.snap.clone() else { return };
        ui.heading(&s.scene.scene.name);
        ui.label(unwrap_paragraphs(&s.scene.scene.description));
        ui.separator();
        ui.heading("Particle under the cursor");
        match &s.probe {
            Some(p) => {
                egui::Grid::new("probe").num_columns(2).show(ui, |ui| {
                    let rows = [
                        (
                            "id",
                            match (&p.body, p.wall) {
                                (Some(b), _) => format!("{} (body {b})", p.id),
                                (None, true) => format!("{} (wall)", p.id),
                                _ => format!("{}", p.id),
                            },
                        ),
                        ("x", format!("({:.4e}, {:.4e}) m", p.x[0], p.x[1])),
                        ("v", format!("({:.4e}, {:.4e}) m/s", p.v[0], p.v[1])),
                        ("mass", format!("{:.4e} kg/m", p.m)),
                        ("h", format!("{:.4e} m", p.h)),
                        ("rho", format!("{:.3} kg/m^3", p.rho)),
                        ("p", format!("{:.4e} Pa", p.p)),
                        ("vorticity", format!("{:.4e} 1/s", p.vorticity)),
                        ("level", format!("{}", p.level)),
                    ];
                    for (k, v) in rows {
                        ui.label(k);
                        ui.label(v);
                        ui.end_row();
                    }
                });
            }
            None => {
                ui.weak("hover a particle");
            }
        }
        if !s.bodies.is_empty() {
            ui.separator();
            ui.heading("Bodies");
            egui::Grid::new("bodies").num_columns(5).striped(true).show(ui, |ui| {
                for k in ["body", "C_D", "C_L", "F (N/m)", "M (N m/m)"] {
                    ui.strong(k);
                }
                ui.end_row();
                for b in &s.bodies {
                    ui.label(&b.name);
                    ui.label(format!("{:.3}", b.cd));
                    ui.label(format!("{:.3}", b.cl));
                    ui.label(format!("({:.3e}, {:.3e})", b.force[0], b.force[1]));
                    ui.label(format!("{:.3e}", b.moment));
                    ui.end_row();
                }
            });
        }
        if let Some(e) = &s.errors {
            ui.separator();
            ui.heading("Error against the analytic solution");
            egui::Grid::new("errors").num_columns(2).show(ui, |ui| {
                for (k, v) in e {
                    ui.label(k);
                    ui.label(format!("{v:.4e}"));
                    ui.end_row();
                }
            });
        }
        ui.separator();
        ui.heading("Plots");
        let h = &self.history;
        let series = |y: &[f64]| -> Vec<[f64; 2]> {
            h.t.iter().zip(y).filter(|(_, v)| v.is_finite()).map(|(t, v)| [*t, *v]).collect()
        };
        for (name, y) in [("kinetic energy [J/m]", &h.ke), ("fluid particles", &h.count), ("analytic L2 error", &h.err)]
        {
            let pts = series(y);
            if pts.is_empty() {
                continue;
            }
            ui.label(name);
            egui_plot::Plot::new(name).height(110.0).allow_scroll(false).show(ui, |p| {
                p.line(egui_plot::Line::new(name, egui_plot::PlotPoints::from(pts)));
            });
        }
        for (k, b) in s.bodies.iter().enumerate() {
            let Some(c) = h.coeffs.get(k) else { continue };
            let n = c.len().min(h.t.len());
            let t = &h.t[h.t.len() - n..];
            let line = |i: usize| -> Vec<[f64; 2]> {
                t.iter().zip(&c[c.len() - n..]).filter(|(_, v)| v[i].is_finite()).map(|(t, v)| [*t, v[i]]).collect()
            };
            let title = format!("{}: C_D and C_L", b.name);
            ui.label(&title);
            egui_plot::Plot::new(title.clone())
                .height(110.0)
                .allow_scroll(false)
                .legend(egui_plot::Legend::default())
                .show(ui, |p| {
                    p.line(egui_plot::Line::new("C_D", egui_plot::PlotPoints::from(line(0))));
                    p.line(egui_plot::Line::new("C_L", egui_plot::PlotPoints::from(line(1))));
                });
        }
        ui.separator();
        ui.collapsing("Help", |ui| {
            ui.label("space: play / pause\ns: single step\nr: reset\nf: fit the domain\nwheel: zoom, right or middle drag: pan\nleft drag: move a zone (Select), or draw one (Draw box / circle)\nhover: inspect a particle");
        });
    }

    fn canvas(&mut self, ui: &mut egui::Ui) {
        let full = ui.available_rect_before_wrap();
        // Compare mode: the refined run on the left (where zones are edited), its uniform twin
        // on the right, at the same zoom.
        let (rect, twin_rect) = if self.compare.is_some() {
            let w = (full.width() - 6.0) / 2.0;
            (
                Rect::from_min_size(full.min, egui::vec2(w, full.height())),
                Some(Rect::from_min_size(Pos2::new(full.min.x + w + 6.0, full.min.y), egui::vec2(w, full.height()))),
            )
        } else {
            (full, None)
        };
        let resp = ui.allocate_rect(rect, Sense::click_and_drag());
        if let Some(tr) = twin_rect {
            ui.allocate_rect(tr, Sense::hover());
        }
        let Some(s) = self.snap.clone() else { return };
        let d = &s.scene.scene.domain;
        if self.fit_pending {
            // Fit the domain and any walls.
            let (mut lo, mut hi) = (DVec2::from(d.min), DVec2::from(d.max));
            for inst in s.instances.iter() {
                let p = DVec2::new(inst.pos[0] as f64, inst.pos[1] as f64);
                lo = lo.min(p);
                hi = hi.max(p);
            }
            self.view = View::fit(lo, hi, rect);
            self.fit_pending = false;
        }
        // Zoom and pan.
        if resp.hovered() {
            let (scroll, pos) = ui.input(|i| (i.smooth_scroll_delta.y, i.pointer.hover_pos()));
            if scroll != 0.0
                && let Some(p) = pos
            {
                self.view.zoom_at(rect, p, (scroll as f64 * 0.002).exp());
            }
        }
        if resp.dragged_by(egui::PointerButton::Secondary) || resp.dragged_by(egui::PointerButton::Middle) {
            self.view.pan(resp.drag_delta());
        }
        self.zone_interaction(&resp, rect, &s);
        // Hover probe.
        let hw = resp.hover_pos().map(|p| self.view.to_world(rect, p));
        if hw != self.hover_world {
            self.hover_world = hw;
            self.send(Command::Probe(hw.map(|w| w.to_array())));
        }

        let painter = ui.painter_at(rect);
        let range = self.range(&s);
        self.draw_scene(&painter, rect, &s, range, 0);
        let twin = twin_rect.zip(self.compare.as_ref().and_then(|c| c.snap.clone()));
        if let Some((tr, t)) = &twin {
            self.draw_scene(&ui.painter_at(*tr), *tr, t, range, 1);
        }
        // Zones.
        for (k, z) in self.zones().iter().enumerate() {
            let col = if z.enabled { Color32::from_rgb(255, 200, 60) } else { Color32::from_gray(120) };
            let stroke = Stroke::new(2.0, col);
            match z.shape {
                ZoneShape::Box { min, max } => {
                    let a = self.view.to_screen(rect, DVec2::from(min));
                    let b = self.view.to_screen(rect, DVec2::from(max));
                    painter.rect_stroke(Rect::from_two_pos(a, b), 0.0, stroke, egui::StrokeKind::Middle);
                    painter.circle_filled(Pos2::new(b.x, a.y), 5.0, col);
                    painter.text(
                        Pos2::new(a.x + 4.0, b.y + 4.0),
                        egui::Align2::LEFT_TOP,
                        format!("zone {k}: dx {:.3e}", z.dx),
                        egui::FontId::proportional(12.0),
                        col,
                    );
                }
                ZoneShape::Circle { center, radius } => {
                    let c = self.view.to_screen(rect, DVec2::from(center));
                    let r = (radius * self.view.scale) as f32;
                    painter.circle_stroke(c, r, stroke);
                    painter.circle_filled(Pos2::new(c.x + r, c.y), 5.0, col);
                    painter.text(
                        Pos2::new(c.x - r, c.y - r - 14.0),
                        egui::Align2::LEFT_TOP,
                        format!("zone {k}: dx {:.3e}", z.dx),
                        egui::FontId::proportional(12.0),
                        col,
                    );
                }
            }
        }
        if let Some(Drag::Create(start)) = self.drag
            && let Some(p) = resp.hover_pos().or(ui.input(|i| i.pointer.interact_pos()))
        {
            let a = self.view.to_screen(rect, start);
            let stroke = Stroke::new(1.5, Color32::from_rgb(255, 230, 150));
            if self.tool == Tool::Circle {
                painter.circle_stroke(a, a.distance(p), stroke);
            } else {
                painter.rect_stroke(Rect::from_two_pos(a, p), 0.0, stroke, egui::StrokeKind::Middle);
            }
        }
        if let Some((tr, t)) = &twin {
            let dx = self.compare.as_ref().map_or(0.0, |c| c.dx);
            Self::compare_label(&painter, rect, "refined", &s);
            Self::compare_label(&ui.painter_at(*tr), *tr, &format!("uniform, dx {dx:.3e}"), t);
        }
    }

    /// Draws one snapshot in `rect`: the background, its particles (through the renderer's
    /// buffers `view`: 0 the main run, 1 the compare mode's twin), the domain outline and the
    /// bodies with their C_D, at the main view's zoom and the colour range `range`.
    fn draw_scene(&self, painter: &egui::Painter, rect: Rect, s: &Snapshot, range: [f32; 2], view: usize) {
        painter.rect_filled(rect, 0.0, Color32::from_rgb(18, 18, 24));
        let cb = ParticleCallback {
            uniforms: Uniforms {
                center: [self.view.center.x as f32, self.view.center.y as f32],
                scale: self.view.ndc_scale(rect),
                min_radius: [2.0 / rect.width().max(1.0), 2.0 / rect.height().max(1.0)],
                range,
                colormap: colormap::for_field(&s.field).index(),
                _pad: [0; 3],
            },
            instances: s.instances.clone(),
            generation: s.generation,
            view,
        };
        painter.add(egui_wgpu::Callback::new_paint_callback(rect, cb));
        let d = &s.scene.scene.domain;
        let a = self.view.to_screen(rect, DVec2::from(d.min));
        let b = self.view.to_screen(rect, DVec2::from(d.max));
        painter.rect_stroke(
            Rect::from_two_pos(a, b),
            0.0,
            Stroke::new(1.0, Color32::from_gray(90)),
            egui::StrokeKind::Middle,
        );
        // Bodies: filled outlines over their particles.
        for b in &s.bodies {
            let pts: Vec<Pos2> = b.outline.iter().map(|p| self.view.to_screen(rect, DVec2::from(*p))).collect();
            let fill = Color32::from_rgba_unmultiplied(150, 155, 170, 200);
            painter.add(egui::Shape::convex_polygon(pts.clone(), fill, Stroke::new(1.5, Color32::from_gray(230))));
            if let Some(top) = pts.iter().min_by(|a, b| a.y.total_cmp(&b.y)) {
                painter.text(
                    Pos2::new(top.x, top.y - 4.0),
                    egui::Align2::CENTER_BOTTOM,
                    format!("{}  C_D {:.2}", b.name, b.cd),
                    egui::FontId::proportional(12.0),
                    Color32::from_gray(230),
                );
            }
        }
    }

    /// The compare mode's caption of one side: particles, steps per second, time and the error.
    fn compare_label(painter: &egui::Painter, rect: Rect, what: &str, s: &Snapshot) {
        let err = s
            .errors
            .as_ref()
            .and_then(|e| e.get("velocity_l2_rel").or(e.get("pressure_l2_rel")))
            .map(|e| format!(", L2 error {:.2}%", 100.0 * e))
            .unwrap_or_default();
        let drag = s.bodies.first().map(|b| format!(", C_D {:.3}", b.cd)).unwrap_or_default();
        // On a dark plate, so that it reads over the particles.
        painter.rect_filled(
            Rect::from_min_size(rect.left_top(), egui::vec2(rect.width().min(330.0), 56.0)),
            4.0,
            Color32::from_rgba_unmultiplied(10, 10, 16, 215),
        );
        painter.text(
            rect.left_top() + egui::vec2(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            format!(
                "{what}\n{} particles, {:.0} steps/s, t = {:.3} s\n{}",
                s.diag.fluid_particles,
                s.steps_per_sec,
                s.time,
                format!("{err}{drag}").trim_start_matches(", ")
            ),
            egui::FontId::proportional(13.0),
            Color32::from_gray(235),
        );
    }

    fn zone_interaction(&mut self, resp: &egui::Response, rect: Rect, s: &Snapshot) {
        let Some(pos) = resp.interact_pointer_pos() else {
            return;
        };
        let w = self.view.to_world(rect, pos);
        if resp.drag_started_by(egui::PointerButton::Primary) {
            let zones = self.zones();
            self.drag = Some(match self.tool {
                Tool::Box | Tool::Circle => Drag::Create(w),
                Tool::Select => {
                    let handle_px = 8.0;
                    let mut found = Drag::Pan;
                    for (k, z) in zones.iter().enumerate().rev() {
                        let handle = match z.shape {
                            ZoneShape::Box { min, max } => DVec2::new(max[0], min[1]),
                            ZoneShape::Circle { center, radius } => DVec2::new(center[0] + radius, center[1]),
                        };
                        if self.view.to_screen(rect, handle).distance(pos) < handle_px {
                            found = Drag::Resize(k);
                            break;
                        }
                        if z.shape.distance(w) == 0.0 {
                            found = Drag::Move(k, w);
                            break;
                        }
                    }
                    found
                }
            });
        }
        if resp.dragged_by(egui::PointerButton::Primary) {
            match self.drag {
                Some(Drag::Pan) => self.view.pan(resp.drag_delta()),
                Some(Drag::Move(k, last)) => {
                    let mut z = self.zones();
                    if let Some(zone) = z.get_mut(k) {
                        zone.shape.translate(w - last);
                    }
                    self.draft_zones = Some(z);
                    self.drag = Some(Drag::Move(k, w));
                }
                Some(Drag::Resize(k)) => {
                    let mut z = self.zones();
                    if let Some(zone) = z.get_mut(k) {
                        match &mut zone.shape {
                            ZoneShape::Box { min, max } => {
                                max[0] = w.x.max(min[0] + 1e-9);
                                min[1] = w.y.min(max[1] - 1e-9);
                            }
                            ZoneShape::Circle { center, radius } => {
                                *radius = (w - DVec2::from(*center)).length().max(1e-9)
                            }
                        }
                    }
                    self.draft_zones = Some(z);
                }
                _ => {}
            }
        }
        if resp.drag_stopped_by(egui::PointerButton::Primary) {
            match self.drag.take() {
                Some(Drag::Create(start)) => {
                    let dx = s.scene.scene.resolution.dx * self.zone_dx_factor;
                    let shape = if self.tool == Tool::Circle {
                        ZoneShape::Circle { center: start.to_array(), radius: (w - start).length() }
                    } else {
                        ZoneShape::Box { min: start.min(w).to_array(), max: start.max(w).to_array() }
                    };
                    let big_enough = match shape {
                        ZoneShape::Box { min, max } => max[0] - min[0] > 0.0 && max[1] - min[1] > 0.0,
                        ZoneShape::Circle { radius, .. } => radius > 0.0,
                    };
                    if big_enough {
                        let mut z = self.zones();
                        z.push(Zone { shape, dx, enabled: true, attach: None });
                        self.set_zones(z);
                    }
                }
                Some(Drag::Move(..)) | Some(Drag::Resize(_)) => {
                    if let Some(z) = self.draft_zones.take() {
                        self.set_zones(z);
                    }
                }
                _ => {}
            }
        }
    }
}

impl eframe::App for ExplorerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        ExplorerApp::ui(self, ui);
    }
}

/// Opens the explorer window on a scene (blocks until it is closed), coloured by `field`
/// (`None`: speed, or the field a lesson's first step names).
pub fn run_explorer(src: SceneSource, threads: usize, field: Option<&str>) -> anyhow::Result<()> {
    let field = field.map(str::to_string);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1400.0, 860.0]).with_title("vrsph explorer"),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let exit_after = std::env::var("VRSPH_EXIT_AFTER_SECS").ok().and_then(|s| s.parse::<f64>().ok());
    let autoplay = std::env::var("VRSPH_AUTOPLAY").is_ok();
    eframe::run_native(
        "vrsph",
        options,
        Box::new(move |cc| {
            let rs =
                cc.wgpu_render_state.as_ref().ok_or_else(|| anyhow::anyhow!("the wgpu renderer is not available"))?;
            crate::render::install(rs);
            let mut app = ExplorerApp::threaded(src, threads, &cc.egui_ctx);
            if let Some(f) = field {
                app.send(Command::SetField(f));
            }
            if autoplay {
                app.send(Command::SetRunning(true));
            }
            Ok(Box::new(TimedApp { app, start: Instant::now(), exit_after }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the explorer failed: {e}"))
}

/// Wraps the app with an optional timed exit (`VRSPH_EXIT_AFTER_SECS`, for smoke tests and
/// screenshots).
struct TimedApp {
    app: ExplorerApp,
    start: Instant,
    exit_after: Option<f64>,
}

impl eframe::App for TimedApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.app.ui(ui);
        if let Some(t) = self.exit_after {
            if self.start.elapsed().as_secs_f64() > t {
                eprintln!("vrsph: frame time {:.1} ms (moving average)", self.app.frame_ms);
                ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
            }
            ui.ctx().request_repaint();
        }
    }
}

/// Joins hard-wrapped lines of a description into paragraphs (blank lines separate them).
pub fn unwrap_paragraphs(text: &str) -> String {
    text.trim()
        .split("\n\n")
        .map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect::<Vec<_>>()
        .join("\n\n")
}

/// `path` relative to the working directory when it lies below it (shorter to show, and the
/// same on every checkout).
pub fn relative_to_cwd(path: &str) -> String {
    let p = Path::new(path);
    std::env::current_dir()
        .ok()
        .and_then(|cwd| p.strip_prefix(&cwd).ok().map(|r| r.display().to_string()))
        .unwrap_or_else(|| path.to_string())
}
