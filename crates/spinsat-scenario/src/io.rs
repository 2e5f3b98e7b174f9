//! Atomic file output shared by every writer in the project.

use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` through a temporary file in the same directory that is then
/// renamed over the target, so a reader never sees a half-written file and a failed or
/// interrupted write leaves the previous file intact. Creates missing parent directories.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_parts(path, &[bytes])
}

/// As [`write_atomic`], the file being the concatenation of `parts`.
pub fn write_atomic_parts(path: &Path, parts: &[impl AsRef<[u8]>]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".spinsat-")
        .suffix(".tmp")
        .tempfile_in(dir)?;
    for p in parts {
        tmp.write_all(p.as_ref())?;
    }
    // A temporary file is private (0600); the file it becomes is an ordinary output.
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
