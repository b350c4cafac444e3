//! The lesson panel: a scene's `[lesson]` shown beside the canvas one step at a time, with a
//! "Next step" button that applies the next step's changes ([`crate::scene::lesson`]).

use super::solver::Command;
use super::{ExplorerApp, unwrap_paragraphs};
use crate::scene::lesson::{LabCfg, LessonCfg};
use eframe::egui;
use std::path::{Path, PathBuf};

/// The lesson in progress: its steps and the one shown.
#[derive(Clone, Debug)]
pub struct LessonState {
    /// The lesson table of the scene.
    pub lesson: LessonCfg,
    /// The file it came from (for "Start over").
    pub path: PathBuf,
    /// The step shown (its changes applied).
    pub step: usize,
}

/// Lists `lessons/*.toml` beside the working directory (or the source tree).
pub fn list_lessons() -> Vec<PathBuf> {
    super::list_toml_in("lessons")
}

impl ExplorerApp {
    /// The lesson in progress, if the scene has one.
    pub fn lesson(&self) -> Option<&LessonState> {
        self.lesson.as_ref()
    }

    /// Starts the lesson of a freshly loaded scene (its first step's changes applied).
    pub(super) fn start_lesson(&mut self, lesson: Option<LessonCfg>, path: &Path) {
        self.lesson = lesson.map(|lesson| LessonState { lesson, path: path.to_path_buf(), step: 0 });
        if self.lesson.is_some() {
            self.apply_lesson_step(0);
        }
    }

    /// Goes to the next step of the lesson and applies its changes (the "Next step" button).
    /// Returns false at the last step.
    pub fn next_lesson_step(&mut self) -> bool {
        let Some(l) = &mut self.lesson else { return false };
        if l.step + 1 >= l.lesson.steps.len() {
            return false;
        }
        l.step += 1;
        let k = l.step;
        self.apply_lesson_step(k);
        true
    }

    fn apply_lesson_step(&mut self, k: usize) {
        let Some(step) = self.lesson.as_ref().and_then(|l| l.lesson.steps.get(k)).cloned() else { return };
        let mut reset = step.reset;
        match step.params() {
            Ok(ps) => {
                for (key, v, live) in ps {
                    reset |= !live;
                    self.send(Command::SetParam(key, v));
                }
            }
            Err(e) => self.message = Some(format!("lesson step {}: {e}", k + 1)),
        }
        if let Some(f) = step.field {
            self.send(Command::SetField(f));
        }
        if let Some(lab) = &step.lab {
            self.apply_lab(lab);
        }
        if let Some(on) = step.compare
            && on != self.compare.is_some()
            && let Err(e) = self.set_compare(on)
        {
            self.message = Some(e);
        }
        if reset {
            self.send(Command::Reset);
        }
        if let Some(r) = step.run {
            self.send(Command::SetRunning(r));
        }
    }

    fn apply_lab(&mut self, c: &LabCfg) {
        let lab = &mut self.lab;
        lab.open = true;
        if let Some(t) = c.tab {
            lab.tab = t;
        }
        let s = &mut lab.split;
        s.kernel = c.kernel.unwrap_or(s.kernel);
        s.pattern = c.pattern.unwrap_or(s.pattern);
        s.eps = c.eps.unwrap_or(s.eps);
        s.alpha = c.alpha.unwrap_or(s.alpha);
        s.split_h = c.split_h.unwrap_or(s.split_h);
        let m = &mut lab.merge;
        m.kernel = c.kernel.unwrap_or(m.kernel);
        m.mass_ratio = c.mass_ratio.unwrap_or(m.mass_ratio);
        m.distance = c.distance.unwrap_or(m.distance);
        m.merge_h = c.merge_h.unwrap_or(m.merge_h);
    }

    /// The panel beside the canvas: title, step k of n, the text and the buttons.
    pub(super) fn lesson_panel(&mut self, ui: &mut egui::Ui) {
        let Some(l) = &self.lesson else { return };
        let n = l.lesson.steps.len();
        let k = l.step;
        let title = l.lesson.title.clone();
        let text = unwrap_paragraphs(&l.lesson.steps[k].text);
        let path = l.path.clone();
        ui.heading(title);
        ui.label(format!("step {} of {n}", k + 1));
        ui.separator();
        ui.label(text);
        ui.separator();
        ui.horizontal(|ui| {
            let last = k + 1 >= n;
            let next = ui
                .add_enabled(!last, egui::Button::new("Next step"))
                .on_hover_text("apply the next step's changes and show its text")
                .clicked();
            if next {
                self.next_lesson_step();
            }
            if ui.button("Start over").on_hover_text("load the lesson again from its file").clicked() {
                self.load(&path);
            }
        });
    }
}
