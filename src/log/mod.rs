//! Logging a run: to rerun (feature `rerun`), a `.rrd` file for headless inspection in CI or a
//! live viewer; to ParaView (`vtk`, always built).

#[cfg(feature = "rerun")]
pub mod rerun;
pub mod vtk;

/// Where a recording goes.
#[derive(Clone, Debug, PartialEq)]
pub enum RerunTarget {
    /// Save to a `.rrd` file.
    File(std::path::PathBuf),
    /// Stream to a running viewer at this gRPC URL (`rerun+http://127.0.0.1:9876/proxy`).
    Connect(String),
    /// Start a viewer (the `rerun` executable on the PATH) and stream to it.
    Spawn,
}

/// The default address of a local rerun viewer.
pub const DEFAULT_VIEWER_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// The message for a binary built without rerun support.
pub const NOT_BUILT: &str =
    "this vrsph was built without rerun support; rebuild with `cargo build --release --features rerun`";

/// The rerun logger as a run observer (`vrsph run --rerun-*`, the explorer's "stream to a rerun
/// viewer"): opens the recording, which logs `src` and the initial state at `start`, a frame
/// every `every` steps coloured by `field`, and flushes at `finish`. The one place where the
/// `rerun` feature decides: without it, an error saying how to build it.
pub fn rerun_observer(
    target: &RerunTarget,
    every: u64,
    field: &str,
    src: &crate::scene::SceneSource,
) -> anyhow::Result<Box<dyn crate::run::observe::Observer + Send>> {
    #[cfg(feature = "rerun")]
    {
        let logger = rerun::RerunLogger::new(target, every, field)?;
        Ok(Box::new(rerun::RerunObserver { logger, src: src.clone() }))
    }
    #[cfg(not(feature = "rerun"))]
    {
        let _ = (target, every, field, src);
        anyhow::bail!(NOT_BUILT)
    }
}
