//! Sweep files (`studies/*.toml`): a base case, named configurations (each a set of overrides)
//! and optional grids, expanded into the list of runs. The format is documented in
//! `docs/sweeps.md`.

use crate::scene::{SceneError, SceneSource, line_col, params, read_text};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `[quick]`: what `--quick` changes in every configuration (a short smoke run of a study).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct QuickCfg {
    /// End time (s) of every run.
    until: Option<f64>,
    /// Steps of every run instead of an end time.
    steps: Option<u64>,
    /// Overrides applied on top of each configuration's own.
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    /// Configurations left out (their names before grid expansion).
    #[serde(default)]
    skip: Vec<String>,
}

/// `[[config]]`: one named configuration.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigCfg {
    name: String,
    /// Another case file (relative to the sweep file).
    case: Option<String>,
    until: Option<f64>,
    steps: Option<u64>,
    /// Declared parameters (any `--set` key) and their values.
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    /// `false`: the case without its zones and `[refinement]` (the uniform run).
    refinement: Option<bool>,
    /// Zones replacing the case's zones (`[[config.zone]]`, the `[[zone]]` format).
    #[serde(rename = "zone")]
    zones: Option<Vec<toml::Table>>,
    /// A grid of its own (expanded with the sweep's grid; its keys win).
    #[serde(default)]
    grid: BTreeMap<String, Vec<toml::Value>>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepCfg {
    #[serde(default)]
    description: String,
    /// The base case (relative to the sweep file).
    case: String,
    until: Option<f64>,
    steps: Option<u64>,
    /// The plotted error column.
    error: Option<String>,
    /// A configuration the others' `error` column is measured against.
    reference: Option<String>,
    /// A value (a literature or analytic one) every row's `error` column is measured against.
    reference_value: Option<f64>,
    quick: Option<QuickCfg>,
    #[serde(default)]
    grid: BTreeMap<String, Vec<toml::Value>>,
    /// Two (or one) keys of `[grid]`: draw the stability map over them.
    map: Option<Vec<String>>,
    #[serde(default, rename = "config")]
    configs: Vec<toml::Spanned<ConfigCfg>>,
}

/// A parsed sweep file, expanded into its runs.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file as given.
    pub path: PathBuf,
    /// Its `description`.
    pub description: String,
    /// The plotted column: a summary `errors` key (`velocity_l2_rel`) or a body coefficient
    /// (`body.cylinder.cd_mean`); `None`: the first error key the rows have.
    pub error: Option<String>,
    /// The configuration the plotted column is measured against (`|y - y_ref| / |y_ref|`).
    pub reference: Option<String>,
    /// A value the plotted column is measured against instead (`|y - v| / |v|`: a benchmark's
    /// figure); exclusive with `reference`.
    pub reference_value: Option<f64>,
    /// The runs, in order.
    pub configs: Vec<Config>,
    /// The stability map's axes: each a `[grid]` key and its values as `--set` takes them
    /// (x first; one axis for a one-parameter map).
    pub map: Vec<(String, Vec<String>)>,
}

/// One run of a sweep: a case and its overrides.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Name (the entry's name, with `[key=value,...]` for a grid point).
    pub name: String,
    /// The case file.
    pub case: PathBuf,
    /// The case file as the sweep file names it (relative to the sweep file).
    pub case_label: String,
    /// End time (s), or the case's `time.end`.
    pub until: Option<f64>,
    /// Steps instead of an end time.
    pub steps: Option<u64>,
    /// `key=value` overrides, in order.
    pub sets: Vec<(String, String)>,
    /// `Some(false)`: zones and `[refinement]` removed.
    pub refinement: Option<bool>,
    /// Zones replacing the case's.
    pub zones: Option<Vec<toml::Table>>,
    /// Where the entry is in the sweep file (line, column).
    pub position: (usize, usize),
}

/// A value of a `set` table or grid as the text `--set` takes.
fn value_text(v: &toml::Value) -> Option<String> {
    match v {
        toml::Value::String(s) => Some(s.clone()),
        toml::Value::Integer(i) => Some(i.to_string()),
        toml::Value::Float(f) => Some(f.to_string()),
        toml::Value::Boolean(b) => Some(b.to_string()),
        _ => None,
    }
}

/// A grid as the product of its axes, in key order: each point a list of `(key, value text)`.
fn grid_points(
    grid: &BTreeMap<String, Vec<toml::Value>>,
    err: &dyn Fn(String) -> SceneError,
) -> Result<Vec<Vec<(String, String)>>, SceneError> {
    let mut points: Vec<Vec<(String, String)>> = vec![vec![]];
    for (k, vs) in grid {
        if vs.is_empty() {
            return Err(err(format!("grid `{k}`: expected at least one value")));
        }
        let mut next = Vec::new();
        for p in &points {
            for v in vs {
                let t = value_text(v)
                    .ok_or_else(|| err(format!("grid `{k}`: expected numbers or names, found {}", v.type_str())))?;
                let mut q = p.clone();
                q.push((k.clone(), t));
                next.push(q);
            }
        }
        points = next;
    }
    Ok(points)
}

/// A configuration's overrides at one grid point: its `set`, then the point's values, then the
/// `[quick]` table's (each later one replacing an earlier value of the same key).
fn point_sets(
    set: &BTreeMap<String, toml::Value>,
    point: &[(String, String)],
    quick: Option<&QuickCfg>,
    err: &dyn Fn(String) -> SceneError,
    quick_err: &dyn Fn(String) -> SceneError,
) -> Result<Vec<(String, String)>, SceneError> {
    let mut sets: Vec<(String, String)> = Vec::new();
    let mut put = |k: &str, t: String| {
        sets.retain(|(sk, _)| sk != k);
        sets.push((k.to_string(), t));
    };
    for (k, v) in set {
        let t = value_text(v)
            .ok_or_else(|| err(format!("set `{k}`: expected a number or a name, found {}", v.type_str())))?;
        put(k, t);
    }
    for (k, v) in point {
        put(k, v.clone());
    }
    for (k, v) in quick.map(|q| &q.set).into_iter().flatten() {
        let t = value_text(v)
            .ok_or_else(|| quick_err(format!("`{k}`: expected a number or a name, found {}", v.type_str())))?;
        put(k, t);
    }
    Ok(sets)
}

/// The last segment of a dotted key (`physics.density_diffusion.xi` -> `xi`), for names.
fn short_key(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

impl Sweep {
    /// Reads a sweep file; `quick` applies its `[quick]` table. Errors name the file, line and
    /// column and what was expected.
    pub fn load(path: &Path, quick: bool) -> Result<Sweep, SceneError> {
        Self::parse(&read_text(path, "sweep")?, path, quick)
    }

    /// Parses a sweep file's text (`path` locates the cases and names the file in messages).
    pub fn parse(text: &str, path: &Path, quick: bool) -> Result<Sweep, SceneError> {
        let file = path.display().to_string();
        let at = |offset: Option<usize>, key: Option<&str>, message: String| SceneError {
            file: file.clone(),
            position: offset.map(|o| line_col(text, o)),
            key: key.map(str::to_string),
            message,
        };
        let cfg: SweepCfg =
            toml::from_str(text).map_err(|e| at(e.span().map(|s| s.start), None, e.message().trim().to_string()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let quick_cfg = if quick {
            Some(cfg.quick.clone().ok_or_else(|| {
                at(None, Some("quick"), "--quick: the sweep file has no [quick] table (until, steps, set, skip)".into())
            })?)
        } else {
            None
        };
        if cfg.configs.is_empty() && cfg.grid.is_empty() {
            return Err(at(None, Some("config"), "expected at least one [[config]] entry or a [grid] table".into()));
        }
        let implicit = [toml::Spanned::new(
            0..0,
            ConfigCfg {
                name: "base".into(),
                case: None,
                until: None,
                steps: None,
                set: BTreeMap::new(),
                refinement: None,
                zones: None,
                grid: BTreeMap::new(),
            },
        )];
        let entries: &[toml::Spanned<ConfigCfg>] = if cfg.configs.is_empty() { &implicit } else { &cfg.configs };
        if let Some(q) = &cfg.quick {
            let names: Vec<&str> = entries.iter().map(|e| e.get_ref().name.as_str()).collect();
            if let Some(s) = q.skip.iter().find(|s| !names.contains(&s.as_str())) {
                return Err(at(
                    None,
                    Some("quick.skip"),
                    format!(
                        "`{s}` names no configuration: `skip` takes [[config]] names as written, before any grid expands them ({})",
                        names.join(", ")
                    ),
                ));
            }
        }
        let mut configs = Vec::new();
        for entry in entries {
            let offset = entry.span().start;
            let c = entry.get_ref();
            let err = |m: String| at(Some(offset), Some("config"), format!("configuration `{}`: {m}", c.name));
            if c.name.trim().is_empty() {
                return Err(err("expected a non-empty name".into()));
            }
            if quick_cfg.as_ref().is_some_and(|q| q.skip.contains(&c.name)) {
                continue;
            }
            if c.refinement == Some(true) {
                return Err(err("`refinement = true` is the case as it is: leave it out, or write false".into()));
            }
            if c.refinement == Some(false) && c.zones.is_some() {
                return Err(err("`refinement = false` removes the zones: give either it or [[config.zone]]".into()));
            }
            let mut grid = cfg.grid.clone();
            grid.extend(c.grid.clone());
            let quick_err = |m: String| at(None, Some("quick.set"), m);
            for p in grid_points(&grid, &err)? {
                let sets = point_sets(&c.set, &p, quick_cfg.as_ref(), &err, &quick_err)?;
                for (k, _) in &sets {
                    if params::param(k).is_none() {
                        return Err(err(format!("`{k}` is not a declared parameter (see `vrsph params`)")));
                    }
                }
                let name = if p.is_empty() {
                    c.name.clone()
                } else {
                    let parts: Vec<String> = p.iter().map(|(k, v)| format!("{}={v}", short_key(k))).collect();
                    format!("{}[{}]", c.name, parts.join(","))
                };
                let (until, steps) = match &quick_cfg {
                    Some(q) if q.until.is_some() || q.steps.is_some() => (q.until, q.steps),
                    _ => (c.until.or(cfg.until), c.steps.or(cfg.steps)),
                };
                configs.push(Config {
                    name,
                    case: dir.join(c.case.as_deref().unwrap_or(&cfg.case)),
                    case_label: c.case.clone().unwrap_or_else(|| cfg.case.clone()),
                    until,
                    steps,
                    sets,
                    refinement: c.refinement,
                    zones: c.zones.clone(),
                    position: line_col(text, offset),
                });
            }
        }
        for (i, c) in configs.iter().enumerate() {
            if configs[..i].iter().any(|d| d.name == c.name) {
                let (l, col) = c.position;
                return Err(SceneError {
                    file: file.clone(),
                    position: Some((l, col)),
                    key: Some("config".into()),
                    message: format!("configuration `{}` appears twice: names must be unique", c.name),
                });
            }
        }
        if let Some(v) = cfg.reference_value {
            if cfg.reference.is_some() {
                return Err(at(
                    None,
                    Some("reference_value"),
                    "reference_value and reference: give one (a value or a configuration to measure against)".into(),
                ));
            }
            if !(v.is_finite() && v != 0.0) {
                return Err(at(
                    None,
                    Some("reference_value"),
                    format!("reference_value {v}: expected a finite, nonzero number (errors are relative to it)"),
                ));
            }
        }
        let mut reference = cfg.reference;
        if let Some(r) = &reference
            && !configs.iter().any(|c| &c.name == r)
        {
            if quick_cfg.as_ref().is_some_and(|q| q.skip.contains(r)) {
                // A quick run that skips the reference plots the column itself.
                reference = None;
            } else {
                return Err(at(None, Some("reference"), format!("reference `{r}` is not one of the configurations")));
            }
        }
        let mut map = Vec::new();
        for k in cfg.map.iter().flatten() {
            let vs = cfg.grid.get(k).ok_or_else(|| {
                at(None, Some("map"), format!("map axis `{k}` is not a key of [grid] (the map is drawn over the grid)"))
            })?;
            map.push((k.clone(), vs.iter().filter_map(value_text).collect()));
        }
        if cfg.map.as_ref().is_some_and(|m| m.is_empty() || m.len() > 2) {
            return Err(at(None, Some("map"), "map: expected one or two keys of [grid]".into()));
        }
        Ok(Sweep {
            path: path.to_path_buf(),
            description: cfg.description,
            error: cfg.error,
            reference,
            reference_value: cfg.reference_value,
            configs,
            map,
        })
    }
}

impl Config {
    /// The settings that decide the result, as one canonical JSON text: a row of the CSV with
    /// the same name and settings is not run again.
    pub fn settings(&self) -> String {
        let sets: BTreeMap<&str, &str> = self.sets.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        let zones = self.zones.as_ref().map(|z| {
            let mut t = toml::Table::new();
            t.insert("zone".into(), toml::Value::Array(z.iter().cloned().map(toml::Value::Table).collect()));
            toml::to_string(&t).unwrap_or_default()
        });
        serde_json::json!({
            "case": self.case_label,
            "until": self.until,
            "steps": self.steps,
            "set": sets,
            "refinement": self.refinement,
            "zones": zones,
        })
        .to_string()
    }

    /// The scene of this configuration, validated and checked against the particle budget;
    /// the error says what and where (the case file, or `--set` for an override).
    pub fn open(&self, max_particles: u64) -> Result<SceneSource, SceneError> {
        let mut src = if self.refinement.is_some() || self.zones.is_some() {
            let base = SceneSource::load(&self.case)?;
            let mut table: toml::Table = toml::from_str(&base.text).map_err(|e| SceneError {
                file: base.file.clone(),
                position: None,
                key: None,
                message: e.message().to_string(),
            })?;
            table.remove("zone");
            if self.refinement == Some(false) {
                table.remove("refinement");
            }
            if let Some(z) = &self.zones {
                table.insert("zone".into(), toml::Value::Array(z.iter().cloned().map(toml::Value::Table).collect()));
            }
            let text = toml::to_string(&table).map_err(|e| SceneError {
                file: base.file.clone(),
                position: None,
                key: None,
                message: e.to_string(),
            })?;
            SceneSource::parse(&text, &format!("{} (zones as configuration `{}` gives them)", base.file, self.name))?
        } else {
            SceneSource::load(&self.case)?
        };
        let sets: Vec<String> = self.sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        src.apply_sets(&sets)?;
        src.validate()?;
        src.check_budget(max_particles)?;
        src.check_fluid_left()?;
        Ok(src)
    }
}
