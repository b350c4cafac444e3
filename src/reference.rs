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
         expected; non-finite numbers, out-of-range values, a zone deeper than dx/16, a negative `band`, `attach` to \
         a wall that does not move, a wall no fluid can reach, no fluid left after the walls, an open boundary off \
         the domain's edge, a body the lattice cannot represent), a bad `--set`, `--until`, `--threads` or count \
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
         `tests/cli.rs` checks that this file is what the code says. Do not edit it by hand.\n\n",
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
    out.push_str("\n## Exit codes\n\n| code | meaning |\n|---|---|\n");
    for (code, what) in EXIT_CODES {
        out.push_str(&format!("| {code} | {} |\n", cell(what)));
    }
    out
}
