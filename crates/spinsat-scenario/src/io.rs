//! Atomic file output shared by every writer in the project, and the registry of the
//! temporary files and folders it uses, so that an interrupted program can remove them
//! (see [`remove_temporaries`]).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files and folders that exist until they are renamed into place. The lock
/// is also held while a rename commits an output, so [`remove_temporaries`] never runs in
/// the middle of one.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn registry() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner())
}

/// Note a temporary file or folder to remove if the program is interrupted.
pub fn register_temporary(path: &Path) {
    registry().push(path.to_path_buf());
}

/// Run `commit` (the renames that put an output in place) so that an interruption sees
/// either none or all of it, then forget `temporaries`, which it consumed.
pub fn commit<T>(temporaries: &[&Path], commit: impl FnOnce() -> T) -> T {
    let mut live = registry();
    let out = commit();
    live.retain(|p| !temporaries.contains(&p.as_path()));
    out
}

/// Remove every registered temporary file and folder (waiting for a commit in progress
/// to finish). For a signal handler: afterwards, every output is either the previous one
/// or the complete new one, and no temporary is left.
pub fn remove_temporaries() {
    let mut live = registry();
    for p in live.drain(..) {
        if p.is_dir() {
            let _ = std::fs::remove_dir_all(&p);
        } else {
            let _ = std::fs::remove_file(&p);
        }
    }
    // Keep the lock: the process is about to exit, and no commit may start now.
    std::mem::forget(live);
}

/// Write `bytes` to `path` through a temporary file in the same directory that is then
/// renamed over the target, so a reader never sees a half-written file and a failed or
/// interrupted write leaves the previous file intact. Creates missing parent directories.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = temp_beside(path)?;
    tmp.write_all(bytes)?;
    persist(tmp, path)
}

/// A temporary file in the directory of `path` (created if missing), deleted if dropped
/// before [`persist`].
pub fn temp_beside(path: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let tmp = tempfile::Builder::new()
        .prefix(".spinsat-")
        .suffix(".tmp")
        .tempfile_in(dir)?;
    register_temporary(tmp.path());
    Ok(tmp)
}

/// Make `tmp` an ordinary file (0644; a temporary file is private, 0600), sync it and
/// rename it over `path`.
pub fn persist(mut tmp: tempfile::NamedTempFile, path: &Path) -> std::io::Result<()> {
    tmp.flush()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    tmp.as_file().sync_all()?;
    let tmp_path = tmp.path().to_path_buf();
    commit(&[&tmp_path], || {
        tmp.persist(path).map(|_| ()).map_err(|e| e.error)
    })
}
