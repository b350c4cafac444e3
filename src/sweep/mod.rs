//! `vrsph sweep`: the speed-accuracy trade, measured. A sweep file names a base case and its
//! configurations (named sets of overrides, grids expanded as a product); the sweep runs them
//! one after the other, goes on past unstable or refused ones (recorded with their diagnostic),
//! resumes where an interrupted sweep stopped, and writes `DIR/sweep.csv` (one row a
//! configuration) and the plot `DIR/sweep.svg` / `.png` (error against wall time, log-log, the
//! Pareto front drawn), and with `map = [KEY_X, KEY_Y]` the stability map `DIR/map.svg` /
//! `.png` over two grid keys. `docs/sweeps.md` documents the file and the columns.

mod file;
pub mod plot;
pub mod table;

pub use file::{Config, Sweep};
pub use table::Row;

use crate::run::{RunOptions, run};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// How to run a sweep.
#[derive(Clone, Debug, Default)]
pub struct SweepOptions {
    /// Output directory (`sweep.csv`, `sweep.svg`, `sweep.png`, `runs/NAME.json`).
    pub out: PathBuf,
    /// Solver threads per run (0: all cores).
    pub threads: usize,
    /// The particle budget of every run (scenes above it are refused, splits beyond it refused).
    pub max_particles: u64,
    /// Set to stop (Ctrl-C): the run in progress is dropped (it is rerun on resume), the rows
    /// so far are kept.
    pub stop: Option<Arc<AtomicBool>>,
}

/// What a sweep did.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// This sweep's rows, in the sweep file's order (the CSV also keeps rows of configurations
    /// no longer in the file).
    pub rows: Vec<Row>,
    /// Configurations run now.
    pub ran: usize,
    /// Configurations found in the CSV with the same settings, not run again.
    pub reused: usize,
    /// True when stopped early.
    pub interrupted: bool,
    /// The CSV written.
    pub csv: PathBuf,
    /// The plots written (none when no row has a plottable error).
    pub plots: Vec<PathBuf>,
}

/// A configuration's name as a file name.
fn slug(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' { c } else { '_' }).collect()
}

/// Writes `DIR/STEM.svg` and its PNG rendering `DIR/STEM.png`; returns both paths.
fn write_svg_png(dir: &std::path::Path, stem: &str, svg: &str) -> anyhow::Result<[PathBuf; 2]> {
    let (svg_path, png_path) = (dir.join(format!("{stem}.svg")), dir.join(format!("{stem}.png")));
    std::fs::write(&svg_path, svg).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", svg_path.display()))?;
    std::fs::write(&png_path, plot::png(svg)?)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", png_path.display()))?;
    Ok([svg_path, png_path])
}

/// What a sweep tells its caller as it goes (the command line draws its progress bar from it).
#[derive(Clone, Debug, PartialEq)]
pub enum SweepEvent<'a> {
    /// The sweep starts `total` configurations.
    Started {
        /// Configurations in the sweep.
        total: usize,
    },
    /// Configuration `index` (from 0) starts running.
    Running {
        /// Its index.
        index: usize,
        /// Its name.
        name: &'a str,
    },
    /// Configuration `index` is done (run, reused or refused): a line saying how.
    Done {
        /// Its index.
        index: usize,
        /// `[k/n] NAME: status, wall time: diagnostic`.
        line: String,
    },
    /// The sweep has run its last configuration (or was interrupted).
    Finished,
}

/// Runs a sweep (see the module doc), telling nobody how it goes.
pub fn run_sweep(sweep: &Sweep, opts: &SweepOptions) -> anyhow::Result<SweepOutcome> {
    run_sweep_with(sweep, opts, &mut |_| {})
}

/// Runs a sweep, telling `report` as each configuration starts and ends.
pub fn run_sweep_with(
    sweep: &Sweep,
    opts: &SweepOptions,
    report: &mut dyn FnMut(SweepEvent),
) -> anyhow::Result<SweepOutcome> {
    std::fs::create_dir_all(opts.out.join("runs"))
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", opts.out.display()))?;
    let csv = opts.out.join("sweep.csv");
    let mut all = table::read(&csv)?;
    let (mut ran, mut reused, mut interrupted) = (0, 0, false);
    let n = sweep.configs.len();
    report(SweepEvent::Started { total: n });
    // Each configuration's resume key, computed once.
    let settings: Vec<String> = sweep.configs.iter().map(Config::settings).collect();
    for (i, c) in sweep.configs.iter().enumerate() {
        if opts.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)) {
            interrupted = true;
            break;
        }
        let settings = &settings[i];
        let case = c.case_label.clone();
        let done = |r: &Row| {
            r.get("name") == Some(&c.name)
                && r.get("settings") == Some(settings)
                && r.get("status") != Some(table::STATUS_FAILED)
        };
        if all.iter().any(done) {
            reused += 1;
            let line = format!("[{}/{n}] {}: in {} already, not rerun", i + 1, c.name, csv.display());
            report(SweepEvent::Done { index: i, line });
            continue;
        }
        report(SweepEvent::Running { index: i, name: &c.name });
        let row = match c.open(opts.max_particles) {
            Err(e) => table::Row::refused(&c.name, &case, settings, &c.sets, &e.to_string()),
            Ok(src) => {
                let ro = RunOptions {
                    until: c.until,
                    steps: c.steps,
                    threads: opts.threads,
                    summary: Some(opts.out.join("runs").join(format!("{}.json", slug(&c.name)))),
                    stop: opts.stop.clone(),
                    max_particles: Some(opts.max_particles),
                    ..RunOptions::default()
                };
                match run(&src, &ro) {
                    Ok(out) if out.summary.interrupted => {
                        interrupted = true;
                        break;
                    }
                    Ok(out) => table::Row::from_summary(&c.name, &case, settings, &c.sets, &out.summary),
                    Err(e) => table::Row::failed(&c.name, &case, settings, &c.sets, &format!("{e:#}")),
                }
            }
        };
        let line = format!(
            "[{}/{n}] {}: {}{}{}",
            i + 1,
            c.name,
            row.get("status").unwrap_or(""),
            row.get("wall_secs").map(|w| format!(", {w} s")).unwrap_or_default(),
            row.get("diagnostic").map(|d| format!(": {d}")).unwrap_or_default()
        );
        report(SweepEvent::Done { index: i, line });
        all.retain(|r| r.get("name") != Some(&c.name));
        all.push(row);
        ran += 1;
        table::write(&csv, &all)?;
    }
    report(SweepEvent::Finished);
    if ran == 0 && !csv.exists() {
        table::write(&csv, &all)?;
    }
    let rows: Vec<Row> = sweep
        .configs
        .iter()
        .zip(&settings)
        .filter_map(|(c, k)| all.iter().find(|r| r.get("name") == Some(&c.name) && r.get("settings") == Some(k)))
        .cloned()
        .collect();
    let mut plots = Vec::new();
    if let Some(column) = sweep.error.clone().or_else(|| plot::default_column(&rows)) {
        let title =
            if sweep.description.is_empty() { sweep.path.display().to_string() } else { sweep.description.clone() };
        let against = match (&sweep.reference, sweep.reference_value) {
            (Some(r), _) => plot::Against::Row(r),
            (None, Some(v)) => plot::Against::Value(v),
            (None, None) => plot::Against::Nothing,
        };
        let data = plot::PlotData::new(&rows, &column, against, &title);
        if !data.points.is_empty() {
            plots.extend(write_svg_png(&opts.out, "sweep", &data.svg()?)?);
        }
    }
    let title = format!("stability map: {}", sweep.path.display());
    if let Some(map) = plot::MapData::new(&rows, &sweep.map, sweep.error.as_deref(), &title) {
        plots.extend(write_svg_png(&opts.out, "map", &map.svg()?)?);
    }
    Ok(SweepOutcome { rows, ran, reused, interrupted, csv, plots })
}
