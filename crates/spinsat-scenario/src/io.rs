//! Atomic file output shared by every writer in the project.

use std::io::Write;
use std::path::Path;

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
    tempfile::Builder::new()
        .prefix(".spinsat-")
        .suffix(".tmp")
        .tempfile_in(dir)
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
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}
