//! The right panel: the case's description, the particle under the cursor, bodies, errors,
//! plots and help.

use crate::app::*;

impl ExplorerApp {
    pub(in crate::app) fn info(&mut self, ui: &mut egui::Ui) {
        let Some(s) = self.snap.clone() else { return };
        ui.heading(&s.scene.scene.name);
        ui.label(unwrap_paragraphs(&s.scene.scene.description));
        ui.separator();
        self.probe_section(ui, &s);
        self.bodies_section(ui, &s);
        self.errors_section(ui, &s);
        ui.separator();
        self.plots_section(ui, &s);
        ui.separator();
        ui.collapsing("Help", |ui| {
            ui.label("space: play / pause\ns: single step\nr: reset\nf: fit the domain\nwheel: zoom, right or middle drag: pan\nleft drag: move a zone (Select), or draw one (Draw box / circle)\nhover: inspect a particle");
        });
    }

    /// The particle under the cursor.
    fn probe_section(&self, ui: &mut egui::Ui, s: &Snapshot) {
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
    }

    /// Each body's drag and lift coefficients, force and moment.
    fn bodies_section(&self, ui: &mut egui::Ui, s: &Snapshot) {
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
    }

    /// The errors against the analytic solution.
    fn errors_section(&self, ui: &mut egui::Ui, s: &Snapshot) {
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
    }

    /// Kinetic energy, particle count, error and each body's coefficients against time.
    fn plots_section(&self, ui: &mut egui::Ui, s: &Snapshot) {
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
    }
}
