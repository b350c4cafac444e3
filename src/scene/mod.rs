//! Scenes: the TOML case files, their validation and the simulation they build.
//!
//! Loading is two-staged so that every error says where: serde (with `deny_unknown_fields`)
//! reports syntax, unknown keys and wrong types with the file, line and column the `toml` crate
//! gives; then every declared parameter ([`params::PARAMS`]) is range-checked and the scene's
//! consistency checked (c0 against u_max, blocks inside the domain, the periodic box against the
//! kernel support, ...), each error located at the offending key.
//!
//! Each element has one file with its table, its checks and what it becomes: [`wall`],
//! [`bodies`], [`probe`], [`open`], [`zone`]; `source.rs` reads a file, `check.rs` holds the
//! scene-wide checks, `compile.rs` the solver's parameters, `generate.rs` the particles.

pub mod analytic;
pub mod bodies;
mod check;
mod compile;
mod edit;
mod generate;
pub mod geometry;
pub mod lesson;
pub mod open;
mod param_decl;
pub mod params;
pub mod probe;
pub mod shape;
mod source;
pub mod types;
pub mod wall;
pub mod zone;

pub use check::{BYTES_PER_PARTICLE, default_max_particles};
pub use compile::SKIN;
pub use edit::SceneEdit;
pub(crate) use source::*;
pub use types::*;

use crate::sim::domain::Domain;
use crate::sim::eos::Tait;
use crate::sim::kernel::{Kernel, SUPPORT};
use crate::sim::motion::RigidMotion;
use crate::sim::particles::{Kind, NewParticle, Particles};
use crate::sim::refinement::RefineParams;
use crate::sim::refinement::split::SplitRule;
use crate::sim::refinement::zones::{Zone, ZoneShape};
use crate::sim::{SimParams, Simulation};
use analytic::Analytic;
use glam::DVec2;
use params::PARAMS;
use std::path::Path;

/// A scene error with its location.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct SceneError {
    /// File name as given (or `--set` for an override).
    pub file: String,
    /// 1-based line and column, when known.
    pub position: Option<(usize, usize)>,
    /// The dotted key concerned, when known.
    pub key: Option<String>,
    /// What was wrong and what was expected.
    pub message: String,
}

impl SceneError {
    fn render(&self) -> String {
        match self.position {
            Some((l, c)) => format!("{}:{l}:{c}: {}", self.file, self.message),
            None => format!("{}: {}", self.file, self.message),
        }
    }
}

/// A parsed scene and the text it came from (for locating errors).
#[derive(Clone, Debug)]
pub struct SceneSource {
    /// The scene.
    pub scene: Scene,
    /// File label used in messages.
    pub file: String,
    /// The source text.
    pub text: String,
    /// Keys set from the command line (their errors are reported as `--set`).
    pub overridden: Vec<String>,
    /// Keys or tables an edit replaced ([`SceneEdit`]), with the edit's label: their errors
    /// name the edit, not the file.
    pub replaced: Vec<(String, String)>,
    /// The file it was read from ([`SceneSource::load`]); `None` for text parsed directly. A run
    /// refuses to write an output over it.
    pub path: Option<std::path::PathBuf>,
}

impl SceneSource {
    /// Loads, applies overrides and validates in one go.
    pub fn open(path: &Path, sets: &[String]) -> Result<Self, SceneError> {
        let mut src = Self::load(path)?;
        src.apply_sets(sets)?;
        src.validate()?;
        Ok(src)
    }
}
