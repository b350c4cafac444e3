//! The files a run writes, checked before any of them is opened: no output may be the scene file
//! the run reads, and no two outputs may be the same file (`--summary` and `--metrics` given one
//! path would leave only the summary). Two paths are the same file when they resolve to the same
//! place (`./a.json` and `a.json`, a symbolic link and its target) or, on Unix, when both exist
//! and share a device and inode (hard links).

use super::RunOptions;
use crate::scene::SceneSource;
use std::path::{Path, PathBuf};

/// One file or directory a run reads or writes, with the flag that names it.
struct Place {
    /// `--summary`, `--probes (probe "wake")`, `the scene file`.
    what: String,
    path: PathBuf,
}

/// `path` made absolute and free of `.`, `..` and links as far as it exists: the existing part
/// canonicalised, the rest appended.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(c) = std::fs::canonicalize(path) {
        return c;
    }
    match (path.parent(), path.file_name()) {
        (Some(parent), Some(name)) => {
            let parent = if parent.as_os_str().is_empty() { Path::new(".") } else { parent };
            resolved(parent).join(name)
        }
        _ => path.to_path_buf(),
    }
}

/// Whether two paths name the same file (see the module doc).
pub fn same_file(a: &Path, b: &Path) -> bool {
    if resolved(a) == resolved(b) {
        return true;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return ma.dev() == mb.dev() && ma.ino() == mb.ino();
        }
    }
    false
}

/// Refuses outputs that would overwrite the scene file or each other (see the module doc); the
/// message names both flags and the path. Nothing is written either way.
pub fn check_outputs(src: &SceneSource, opts: &RunOptions) -> Result<(), String> {
    let mut outputs: Vec<Place> = Vec::new();
    let mut file = |what: &str, path: &Path| outputs.push(Place { what: what.to_string(), path: path.to_path_buf() });
    if let Some(p) = &opts.summary {
        file("--summary", p);
    }
    if let Some(p) = &opts.metrics {
        file("--metrics", p);
    }
    if let Some(crate::log::RerunTarget::File(p)) = &opts.rerun {
        file("--rerun", p);
    }
    if let Some(dir) = &opts.probes {
        file("--probes", dir);
        for p in &src.scene.probes {
            file(&format!("--probes (probe \"{}\")", p.name), &dir.join(format!("{}.csv", p.name)));
        }
    }
    if let Some(dir) = &opts.vtk {
        file("--vtk", dir);
        file("--vtk (its collection run.pvd)", &dir.join("run.pvd"));
    }
    for (i, a) in outputs.iter().enumerate() {
        if let Some(input) = &src.path
            && same_file(&a.path, input)
        {
            return Err(format!(
                "{} {} is the scene file this run reads: writing it would destroy the scene; nothing was written",
                a.what,
                a.path.display()
            ));
        }
        if let Some(b) = outputs[..i].iter().find(|b| same_file(&a.path, &b.path)) {
            return Err(format!(
                "{} and {} both name {}: each output needs a file of its own; nothing was written",
                b.what,
                a.what,
                a.path.display()
            ));
        }
        // A ParaView frame (DIR/frame_STEP.vtu) that another output would be.
        if let Some(dir) = &opts.vtk
            && a.path.parent().is_some_and(|p| same_file(p, dir))
            && a.path
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("frame_") && n.ends_with(".vtu"))
        {
            return Err(format!(
                "{} {} is where --vtk writes its frames (frame_STEP.vtu): give it another name; nothing was written",
                a.what,
                a.path.display()
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_that_alias_are_the_same_file() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let a = dir.join("a.json");
        std::fs::write(&a, "x").unwrap();
        std::fs::create_dir(dir.join("sub")).unwrap();
        assert!(same_file(&a, &dir.join(".").join("a.json")));
        assert!(same_file(&a, &dir.join("sub").join("..").join("a.json")));
        assert!(same_file(&dir.join("new.csv"), &dir.join("sub/../new.csv")), "not there yet: still one place");
        assert!(!same_file(&a, &dir.join("b.json")));
        #[cfg(unix)]
        {
            let link = dir.join("link.json");
            std::os::unix::fs::symlink(&a, &link).unwrap();
            assert!(same_file(&a, &link));
            let hard = dir.join("hard.json");
            std::fs::hard_link(&a, &hard).unwrap();
            assert!(same_file(&a, &hard));
        }
    }
}
