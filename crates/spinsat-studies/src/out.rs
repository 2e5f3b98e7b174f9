//! Output folders of the studies. A sweep replaces its folder whole, like the report (a
//! staging folder renamed into place: an interrupted run leaves the previous output
//! intact). A Monte Carlo folder is shared by the tasks of an array job: each writes its
//! own shard file atomically, and the folder is created with its marker in one rename, so
//! that two tasks starting together never see each other's half-made folder.

use std::path::{Path, PathBuf};

use spinsat_report::ReportFile;
use spinsat_scenario::io;

/// The marker of a sweep folder.
pub const SWEEP_MARKER: &str = ".spinsat-sweep";
/// The marker of a Monte Carlo folder.
pub const MONTECARLO_MARKER: &str = ".spinsat-montecarlo";

fn parent_of(dir: &Path) -> PathBuf {
    match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn staging(dir: &Path) -> std::io::Result<tempfile::TempDir> {
    let parent = parent_of(dir);
    std::fs::create_dir_all(&parent)?;
    let name = dir
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let t = tempfile::Builder::new()
        .prefix(&format!(".{name}.new-"))
        .tempdir_in(&parent)?;
    io::register_temporary(t.path());
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(t.path(), std::fs::Permissions::from_mode(0o755))?;
    }
    Ok(t)
}

fn write_all(root: &Path, files: &[ReportFile]) -> std::io::Result<()> {
    for f in files {
        let path = root.join(&f.path);
        if let Some(p) = path.parent() {
            std::fs::create_dir_all(p)?;
        }
        std::fs::write(&path, &f.bytes)?;
    }
    Ok(())
}

/// Replace `dir` by a folder holding exactly `files` (the caller has checked that `dir`
/// holds only a previous output of the same kind).
pub fn replace_folder(dir: &Path, files: &[ReportFile]) -> std::io::Result<()> {
    let stage = staging(dir)?;
    write_all(stage.path(), files)?;
    let staged = stage.keep();
    let parent = parent_of(dir);
    let name = dir
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    io::commit(&[&staged], || {
        if dir.exists() {
            std::fs::rename(dir, &old)?;
        }
        std::fs::rename(&staged, dir)?;
        if old.exists() {
            std::fs::remove_dir_all(&old)?;
        }
        Ok(())
    })
}

/// Make sure `dir` exists and holds `marker` (with `text`): when it does not exist, it is
/// created with the marker already in it by one rename, so a sibling task that races
/// this one finds either no folder or a marked one.
pub fn ensure_folder(dir: &Path, marker: &str, text: &str) -> std::io::Result<()> {
    if dir.join(marker).exists() {
        return Ok(());
    }
    let stage = staging(dir)?;
    std::fs::write(stage.path().join(marker), text)?;
    let staged = stage.keep();
    let moved = io::commit(&[&staged], || std::fs::rename(&staged, dir));
    if moved.is_err() {
        let _ = std::fs::remove_dir_all(&staged);
        if dir.join(marker).exists() {
            return Ok(());
        }
        if dir.is_dir() {
            // An empty folder the user made: mark it in place.
            io::write_atomic(&dir.join(marker), text.as_bytes())?;
            return Ok(());
        }
        return moved;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_are_replaced_whole_and_marked_once() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let f = |p: &str, b: &str| ReportFile {
            path: p.into(),
            bytes: b.as_bytes().to_vec(),
        };
        replace_folder(&dir, &[f("a.txt", "1"), f("figures/b.svg", "2")]).unwrap();
        replace_folder(&dir, &[f("c.txt", "3")]).unwrap();
        assert!(!dir.join("a.txt").exists());
        assert_eq!(std::fs::read_to_string(dir.join("c.txt")).unwrap(), "3");
        let mc = tmp.path().join("mc");
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| ensure_folder(&mc, MONTECARLO_MARKER, "m").unwrap());
            }
        });
        assert_eq!(std::fs::read_dir(&mc).unwrap().count(), 1);
        assert!(
            std::fs::read_dir(tmp.path()).unwrap().all(|e| !e
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(".new-")),
            "no staging folder is left"
        );
    }
}
