//! Writing summaries so that a reader never sees half of one.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` through a temporary file in the same folder and renames it onto `path`: a
/// run that fails or is killed meanwhile leaves the old file or none, never a partial one.
/// Errors name the path.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let named =
        |e: std::io::Error| std::io::Error::new(e.kind(), format!("{}: {e}", path.display()));
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    // Readable by others as any file a tool writes (0666 less the umask), not the temporary
    // file's private 0600, which a rename would keep.
    #[cfg(unix)]
    let builder = {
        let mut builder = tempfile::Builder::new();
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
        builder
    };
    #[cfg(not(unix))]
    let builder = tempfile::Builder::new();
    let mut tmp = builder.tempfile_in(dir).map_err(named)?;
    tmp.write_all(bytes).map_err(named)?;
    tmp.as_file().sync_data().map_err(named)?;
    tmp.persist(path).map_err(|e| named(e.error))?;
    Ok(())
}
