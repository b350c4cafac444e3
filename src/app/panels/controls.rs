//! The left panel: run controls, status, colour field and legend, refinement zones,
//! parameters and stage timings.

use crate::app::*;

impl ExplorerApp {
    /// The left panel, section by section.
    pub(in crate::app) fn controls(&mut self, ui: &mut egui::Ui) {
        let Some(s) = self.snap.clone() else {
            ui.label("starting the solver...");
            return;
        };
        self.run_section(ui, &s);
        ui.separator();
        self.status_section(ui, &s);
        ui.separator();
        self.colour_section(ui, &s);
        ui.separator();
        self.zone_panel(ui, &s);
        ui.separator();
        self.parameters_section(ui, &s);
        ui.separator();
        self.timings_section(ui, &s);
    }

    /// Play, step, reset, fit, steps per frame, the rerun toggle, the stop diagnostic.
    fn run_section(&mut self, ui: &mut egui::Ui, s: &Snapshot) {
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
    }

    /// Time, step, dt, particles by level, and (threaded driver only) the speed figures.
    fn status_section(&mut self, ui: &mut egui::Ui, s: &Snapshot) {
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
            if let Some(bins) = &s.per_bin {
                ui.label("by step")
                    .on_hover_text("per-level stepping: fluid particles stepping with 1, 2, 4 ... times dt");
                ui.label(
                    bins.iter()
                        .enumerate()
                        .map(|(k, n)| format!("{}dt: {n}", 1u32 << k))
                        .collect::<Vec<_>>()
                        .join("  "),
                );
                ui.end_row();
            }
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
    }

    /// The colour field, its range and legend.
    fn colour_section(&mut self, ui: &mut egui::Ui, s: &Snapshot) {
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
            self.fixed_range = self.range(s);
        }
        self.legend(ui, s);
    }

    /// Every declared parameter with its unit, range and help; "enable" for a term that is off.
    fn parameters_section(&mut self, ui: &mut egui::Ui, s: &Snapshot) {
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
    }

    /// The last step's stage timings (threaded driver only).
    fn timings_section(&mut self, ui: &mut egui::Ui, s: &Snapshot) {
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

    pub(in crate::app) fn zone_panel(&mut self, ui: &mut egui::Ui, s: &Snapshot) {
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

    pub(in crate::app) fn range(&self, s: &Snapshot) -> [f32; 2] {
        if !self.auto_range {
            return self.fixed_range;
        }
        let [lo, hi] = s.range;
        let [a, b] = colormap::display_range(colormap::for_field(&s.field), lo as f64, hi as f64);
        [a as f32, b as f32]
    }

    pub(in crate::app) fn legend(&self, ui: &mut egui::Ui, s: &Snapshot) {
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
}
