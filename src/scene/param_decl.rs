//! The declaration of one tunable parameter ([`ParamDecl`]): its key, unit, kind and range,
//! help, and how it is read from and written to a scene. The table of every declaration is
//! [`super::params::PARAMS`].

use super::types::Scene;
/// The kind of value and its allowed range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamKind {
    /// A real number in `[min, max]`.
    Real {
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
    },
    /// One of a list of names.
    Choice(&'static [&'static str]),
}

/// A parameter value.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// A number.
    Real(f64),
    /// A name.
    Choice(String),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Real(x) => write!(f, "{x}"),
            ParamValue::Choice(s) => write!(f, "\"{s}\""),
        }
    }
}

/// One declared parameter.
#[derive(Clone, Copy)]
pub struct ParamDecl {
    /// Dotted key, as in the scene file (`physics.density_diffusion.xi`).
    pub key: &'static str,
    /// SI unit ("1" for dimensionless).
    pub unit: &'static str,
    /// Kind and range.
    pub kind: ParamKind,
    /// What it does and why the range.
    pub help: &'static str,
    /// True when it may change during a run; false when it applies on reset.
    pub live: bool,
    /// The value that switches its term on from the explorer's "enable" button when the term
    /// is off (`get` gives `None`); `None`: no such button (refinement is switched on by drawing
    /// a zone, optional keys by their defaults).
    pub on: Option<f64>,
    /// Reads it from a scene (`None`: the term it belongs to is off).
    pub get: fn(&Scene) -> Option<ParamValue>,
    /// Writes it into a scene (turning its term on if needed). The value has been checked
    /// against `kind` already.
    pub set: fn(&mut Scene, &ParamValue),
}

impl std::fmt::Debug for ParamDecl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParamDecl").field("key", &self.key).finish()
    }
}

impl ParamDecl {
    /// Checks a value against the declared kind and range; the error says why.
    pub fn check(&self, v: &ParamValue) -> Result<(), String> {
        match (self.kind, v) {
            (ParamKind::Real { min, max }, ParamValue::Real(x)) => {
                if x.is_finite() && *x >= min && *x <= max {
                    Ok(())
                } else {
                    Err(format!(
                        "`{}` = {x} is out of range: expected a number in [{min}, {max}] {} ({})",
                        self.key, self.unit, self.help
                    ))
                }
            }
            (ParamKind::Choice(names), ParamValue::Choice(s)) => {
                if names.contains(&s.as_str()) {
                    Ok(())
                } else {
                    Err(format!("`{}` = \"{s}\" is not one of {}", self.key, quote_list(names)))
                }
            }
            (ParamKind::Real { .. }, ParamValue::Choice(s)) => {
                Err(format!("`{}` expects a number ({}), found \"{s}\"", self.key, self.unit))
            }
            (ParamKind::Choice(names), ParamValue::Real(x)) => {
                Err(format!("`{}` expects one of {}, found {x}", self.key, quote_list(names)))
            }
        }
    }

    /// Parses the text of `--set key=text` for this parameter.
    pub fn parse(&self, text: &str) -> Result<ParamValue, String> {
        let t = text.trim();
        let v = match self.kind {
            ParamKind::Real { .. } => ParamValue::Real(
                t.parse::<f64>()
                    .map_err(|_| format!("`{}` expects a number ({}), found `{t}`", self.key, self.unit))?,
            ),
            ParamKind::Choice(_) => ParamValue::Choice(t.trim_matches('"').to_string()),
        };
        self.check(&v)?;
        Ok(v)
    }

    /// A one-line description for listings: key, unit, range, live or restart, help.
    pub fn describe(&self) -> String {
        let range = match self.kind {
            ParamKind::Real { min, max } => format!("[{min}, {max}] {}", self.unit),
            ParamKind::Choice(n) => n.join(" | "),
        };
        let when = if self.live { "live" } else { "restart" };
        format!("{:<36} {:<28} {:<8} {}", self.key, range, when, self.help)
    }
}

fn quote_list(names: &[&str]) -> String {
    names.iter().map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(", ")
}
