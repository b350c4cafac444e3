//! The reference tables of `docs/reference.md`, made from the code's own tables so that they
//! cannot drift: the declared parameters ([`crate::scene::params::PARAMS`]), the colourable
//! fields ([`crate::sim::fields::FIELDS`]) and the command line's exit codes ([`EXIT_CODES`],
//! which `vrsph` returns). `vrsph doc` prints the page; a test checks the file against it.

use crate::scene::params::{PARAMS, ParamKind};
use crate::sim::fields::FIELDS;

/// Exit code: the command did what it was asked (a sweep with unstable rows included).
pub const EXIT_OK: u8 = 0;
/// Exit code: a system error (an output that cannot be created, another sweep holding the
/// directory, no window or GPU adapter).
pub const EXIT_SYSTEM: u8 = 1;
/// Exit code: bad input, refused before anything runs.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code: the run stopped on an instability.
pub const EXIT_UNSTABLE: u8 = 3;
/// Exit code: interrupted by Ctrl-C, SIGTERM or SIGHUP.
pub const EXIT_INTERRUPTED: u8 = 130;

/// Every exit code and what it means.
pub const EXIT_CODES: &[(u8, &str)] = &[
    (EXIT_OK, "done: the run reached its end, `check` found the scene good, a sweep ran (unstable rows are results)"),
    (
        EXIT_SYSTEM,
        "a system error: an output file (`--summary`, `--metrics`, `--rerun`, a sweep's table) cannot be created, \
         reported before the first step; another sweep holds the `--out` directory; the explorer cannot open a window \
         or a GPU adapter",
    ),
    (
        EXIT_BAD_INPUT,
        "bad input, before anything runs: a scene or sweep file error (`file:line:column`, the key, what was \
         expected; non-finite numbers, out-of-range values, a zone deeper than dx/16, a negative `band`, a zone \
         following a wall that does not move, a wall no fluid can reach, no fluid left after the walls, an open \
         boundary off the domain's edge, a body the lattice cannot represent), a bad `--set`, `--until`, `--threads` or count \
         flag, an output over the scene or over another output, a scene over the particle budget \
         (`--max-particles`), a feature this build lacks (`explore` without `gui`, `--rerun` without `rerun`), an \
         unknown `--field`; for `sweep`, also every configuration refused",
    ),
    (
        EXIT_UNSTABLE,
        "unstable: the diagnostic names the step, the particle, the quantity and its bound (NaN, density beyond \
         `time.density_bound`, fluid leaving the domain, a collapsing time step, or non-finite totals); the summary \
         has `\"stable\": false`",
    ),
    (EXIT_INTERRUPTED, "interrupted by Ctrl-C, SIGTERM or SIGHUP; the summary has `\"interrupted\": true`"),
];

/// The run summary's keys (`--summary FILE.json`): the keys (backticked, in markdown) and what
/// each holds, with its sub-keys backticked. `tests/suite/cli.rs` checks a run's summary against it.
pub const SUMMARY_KEYS: &[(&str, &str)] = &[
    ("`case`", "the scene's `name`"),
    ("`particles`, `wall_particles`", "fluid and wall particle counts at the end"),
    (
        "`particles_mean`, `particles_max`",
        "fluid particles per step averaged over the steps taken, and the most at any step (they differ \
         from `particles` when the run splits or merges)",
    ),
    ("`steps`, `sim_time`", "steps taken, simulated time reached (s)"),
    ("`neighbour_builds`", "neighbour-list rebuilds (the Verlet skin keeps them below `steps`)"),
    (
        "`neighbour_rebuilds`",
        "why the lists were rebuilt (the counts sum to `neighbour_builds`): `particle_set` (the particles \
         changed: a refinement pass, an open boundary), `moved_by_level` (a particle had moved half the skin; \
         counted by the level of the one that had moved farthest), `moved_by_shifting` (of those, the ones \
         whose farthest particle's shifting speed exceeded its flow speed), `resort` (the scheduled re-sort \
         into cell order alone)",
    ),
    ("`wall_secs`", "wall-clock seconds of the stepping loop (setup excluded)"),
    (
        "`particle_steps_per_sec`",
        "fluid particles x steps / `wall_secs` (steps of the finest level, also with per-level stepping)",
    ),
    (
        "`multi_step`",
        "with `time.multi_step = \"levels\"` only: `cycles` (solver calls, each one coarsest step of 2^k \
         substeps) and `bins` (fluid particles per time-step bin at the end: `bins[k]` step with 2^k \
         times the finest step)",
    ),
    (
        "`evaluations`",
        "fluid particles' rate evaluations over the run: particles x steps with one global step; with \
         `time.multi_step = \"levels\"` a particle k levels coarser than the finest is evaluated once \
         every 2^k steps",
    ),
    (
        "`evaluations_ideal`",
        "with refinement only: the evaluations the cost model allows per-level stepping on the run's \
         layouts (a particle k levels coarser than the finest present evaluated once every 2^k finest \
         steps, k at most 3), summed over the steps; `evaluations_ideal / evaluations` is the fraction \
         of that ceiling a run reaches",
    ),
    (
        "`per_level_ceiling`",
        "with refinement only: `particles_mean * steps / evaluations_ideal`, the most per-level stepping \
         could save in evaluations over one global step on these layouts",
    ),
    (
        "`interactions_per_sec`",
        "fluid neighbour-list entries (directed) visited per second by the rate pass; the lists include \
         the Verlet skin (pairs up to 0.3 h_min beyond the support, skipped at once), so about 1.3x the \
         pairs that interact",
    ),
    ("`threads`", "solver threads"),
    (
        "`mass_rel_drift`",
        "the fluid mass budget (M_end - M_0 - mass_in + mass_out)/M_0 (0 to round-off: masses are per \
         particle, and only the open boundaries add or remove fluid)",
    ),
    (
        "`mass_in`, `mass_out`",
        "fluid mass that entered through `[[inlet]]`s and left through `[[outlet]]`s (kg/m; 0 without \
         them)",
    ),
    (
        "`momentum_abs_drift`",
        "|P_end - P_0| of the fluid momentum (kg m/s per metre of depth); non-zero with walls or body \
         forces, which exchange momentum",
    ),
    ("`kinetic_energy`", "at the end (J/m)"),
    ("`density_err_range`", "[min, max] of rho/rho0 - 1 at the end"),
    ("`dt_last`", "last time step (s)"),
    ("`stable`", "false when the run stopped on an instability"),
    ("`interrupted`", "true when stopped by Ctrl-C, SIGTERM or SIGHUP"),
    ("`error`", "the instability diagnostic (step, particle id and position, quantity, value, bound), or null"),
    (
        "`errors`",
        "for cases with an analytic solution, at the end: `velocity_l2_rel` = sqrt(sum V |v - \
         v_exact|^2 / sum V |v_exact|^2) over fluid particles (V = m/rho, the volume: the integral \
         norm, fair to mixed particle sizes); `velocity_linf_rel` = max |v - v_exact| / max \
         |v_exact| (Taylor-Green: over the exact amplitude); Taylor-Green also `decay_rel` = \
         |A/A_exact - 1| with A the least-squares amplitude of the particle velocities on the exact \
         mode, `decay_max_rel` = |max |v| / A_exact - 1| (the largest particle speed, PySPH's \
         definition of the decay error), `amplitude`, `amplitude_exact`; hydrostatic: `pressure_l2_rel`, \
         `pressure_linf_rel` (over rho0 g depth), `velocity_max`",
    ),
    (
        "`stage_secs`",
        "seconds in each stage of the step: `integrate`, `neighbours`, `boundary`, `rates`, `check`, \
         `refine`",
    ),
    ("`rerun_frames`", "frames logged, with `--rerun`"),
    ("`vtk_frames`", "ParaView frames written, with `--vtk`"),
    (
        "`refinement`",
        "scenes that refine: `splits` and `merges` (totals over the run), `splits_refused` (splits not \
         made because they would have passed the particle budget, `--max-particles`; a warning says so), \
         `particles_per_level` (fluid particles per level at the end; level = round(ln(m0/m)/ln n), n \
         daughters per split)",
    ),
    (
        "`bodies`",
        "scenes with `[[body]]`: one object per body, `name`, `cd_mean` and `cl_mean` (time means of the \
         drag and lift coefficients from `average_from` to the end), `cd_rms` (root mean square of C_D - \
         cd_mean over the metrics rows in the window: the fluctuation), `cl_amplitude` (half the \
         peak-to-peak of C_L over those rows), `cd_max` and `cl_max` (the largest C_D and C_L of those \
         rows), `strouhal` (f d_ref / u_ref, f the dominant frequency of C_L in the window; null when \
         C_L does not oscillate: amplitude below 0.01, fewer than two periods, or a spectral peak \
         carrying less than half the amplitude), `cd_max_fit`, `cl_max_fit` and `cl_amplitude_fit` (the \
         largest C_D and C_L, and C_L's half peak-to-peak, of a least-squares fit of the window's rows \
         to a mean and the first four harmonics of the lift frequency: the benchmark's maxima of a \
         periodic flow without the acoustic noise the raw `cd_max` keeps; null when `strouhal` is), \
         `average_from`, `average_to` (s); null values when the run ended before the window",
    ),
    (
        "`probes`",
        "each `[[probe]]` that follows a body or has a `[probe.reference]` (sampled whether or not \
         `--probes` is given): `name`; with a body, `body`, `recirculation_length` (m along the probe from its first point to where the mean \
         streamwise velocity in the body's frame over the body's window, `(v - V_body) . s`, turns from \
         reversed to downstream, linear between points; with the probe starting on the body's rear \
         surface this is the wake length L_w; 0 when nowhere reversed, null when reversed up to the \
         probe's end), `lw_over_d` (the same over `d_ref`), `reversed_min` (the most negative mean \
         streamwise velocity over `u_ref`), `samples`, `average_from`; with a reference, \
         `reference_rms` (sqrt of the mean over the reference's points of ((mean - value) / scale)^2, \
         the probe's time-mean of `field` from `from` to the end taken linearly between its points; \
         null when no sample fell in the window), `reference_max` (the largest \
         |mean - value| / scale), `reference_field`, `reference_points`, `reference_samples`, \
         `reference_from`, `reference_source`",
    ),
    (
        "`front`",
        "scenes with `[front]`: `position` (m from `origin` along `direction` at the end: the largest \
         projection of a fluid particle with at least two fluid neighbours in its support), `history` \
         (`[t, position]` every `output.metrics_every`); with a `reference` of `[T, Z]` rows (Z = \
         position / length, T = t sqrt(|g| / length)), `reference_rms` (RMS of Z against the rows \
         with Z up to `z_max`, the run's Z linear between samples), `offset` (s: the delay of the run's \
         history, 0 to 0.2 s on a 1 ms grid, with the smallest RMS) and `reference_rms_shifted`, \
         `speed` and `reference_speed` (least-squares dZ/dT of the run and of the rows over the rows' T \
         range), `reference_points`, `reference_source`",
    ),
];

/// The metrics file's columns (`--metrics FILE.csv`), in markdown.
pub const METRICS_TEXT: &str = "One row at t = 0, every `output.metrics_every` of simulated time, and at the end: \
     `time, step, dt, particles, kinetic_energy, mass, momentum_x, momentum_y, v_max, density_err_min, \
     density_err_max`, with open boundaries `mass_in, mass_out` (kg/m since the start), then the case's analytic \
     error keys, then per body `body.NAME.fx`, `.fy` (force from the fluid, N per metre of depth, averaged over the \
     interval since the previous row: a low-pass filter of the per-step load), `.cd`, `.cl` (the same as \
     coefficients), `.cd_p`, `.cd_v` (the drag's pressure and viscous parts, eq. 6's and eq. 7's pairs: \
     `cd_p + cd_v = cd`).";

/// A range bound as a reader writes it: `1e-12`, not `0.000000000001`.
fn num(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) { format!("{x:e}") } else { format!("{x}") }
}

/// A table cell: `|` escaped, so that a choice list stays in its cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The text of `docs/reference.md`.
pub fn markdown() -> String {
    let mut out = String::from(
        "# Reference\n\nGenerated from the code's own tables by `vrsph doc > docs/reference.md`; \
         `tests/suite/cli.rs` checks that this file is what the code says. Do not edit it by hand.\n\n",
    );
    out.push_str(
        "## Declared parameters (`vrsph params`)\n\nEach is a key of the scene file and of `--set KEY=VALUE`, \
         range-checked the same way everywhere. `live`: may change during a run (the explorer's panel applies it \
         at once); `restart`: applies on reset.\n\n| key | unit | range | when | meaning |\n|---|---|---|---|---|\n",
    );
    for p in PARAMS {
        let range = match p.kind {
            ParamKind::Real { min, max } => format!("[{}, {}]", num(min), num(max)),
            ParamKind::Choice(names) => names.join(" | "),
        };
        let when = if p.live { "live" } else { "restart" };
        out.push_str(&format!("| `{}` | {} | {} | {when} | {} |\n", p.key, p.unit, cell(&range), cell(p.help)));
    }
    out.push_str(
        "\n## Fields (`vrsph fields`)\n\nThe per-particle fields the explorer colours by, `--rerun-field` logs \
         and `--vtk` writes.\n\n| name | unit | meaning | colour map |\n|---|---|---|---|\n",
    );
    for f in FIELDS {
        let map = if f.diverging { "diverging, symmetric about 0" } else { "sequential" };
        out.push_str(&format!("| `{}` | {} | {} | {map} |\n", f.name, f.unit, cell(f.help)));
    }
    out.push_str(
        "\n## The summary (`--summary FILE.json`)\n\nOne JSON object per run; `vrsph sweep` keeps one per \
         configuration in `DIR/runs/`.\n\n| key | meaning |\n|---|---|\n",
    );
    for (keys, what) in SUMMARY_KEYS {
        out.push_str(&format!("| {keys} | {} |\n", cell(what)));
    }
    out.push_str(&format!("\n## The metrics (`--metrics FILE.csv`)\n\n{METRICS_TEXT}\n"));
    out.push_str("\n## Exit codes\n\n| code | meaning |\n|---|---|\n");
    for (code, what) in EXIT_CODES {
        out.push_str(&format!("| {code} | {} |\n", cell(what)));
    }
    out
}
