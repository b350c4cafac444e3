//! The top bar (case and lesson pickers, open, save, the split lab, compare mode) and the
//! keyboard shortcuts.

use crate::app::*;

impl ExplorerApp {
    pub(in crate::app) fn keyboard(&mut self, ui: &egui::Ui) {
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

    pub(in crate::app) fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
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
            self.twin_dx_choice(ui);
            if let Some(m) = &self.message {
                ui.separator();
                ui.colored_label(Color32::from_rgb(220, 160, 60), m);
            }
        });
    }

    /// The compare twin's spacing: the finest zone's, the base, or any dx (applied when its
    /// field's edit ends, not at every keystroke: each change restarts both runs; an invalid
    /// spacing is refused with the scene's message).
    fn twin_dx_choice(&mut self, ui: &mut egui::Ui) {
        use crate::app::TwinDx;
        let now = self.twin_dx();
        let mut pick = now;
        let other = TwinDx::Other(self.twin_dx_edit);
        egui::ComboBox::from_id_salt("twin_dx")
            .selected_text(format!("at {}", now.label()))
            .show_ui(ui, |ui| {
                for c in [TwinDx::Finest, TwinDx::Base, other] {
                    ui.selectable_value(&mut pick, c, c.label());
                }
            })
            .response
            .on_hover_text(
                "The uniform twin's spacing: the finest zone's (what refinement saves against), \
                 the base (what the zones improve on), or any",
            );
        if matches!(pick, TwinDx::Other(_)) {
            let step = self.twin_dx_edit * 0.01;
            let r = ui.add(egui::DragValue::new(&mut self.twin_dx_edit).speed(step).range(1e-6..=1e3).suffix(" m"));
            if r.lost_focus() || r.drag_stopped() {
                pick = TwinDx::Other(self.twin_dx_edit);
            }
        }
        if pick != now
            && let Err(e) = self.set_twin_dx(pick)
        {
            self.message = Some(e);
        }
    }
}
