//! Output files written safely: every file goes to a temporary sibling first
//! and is renamed into place, so a reader never sees a half-written file and
//! an interrupted run never destroys an earlier result.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

fn io_err(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Temporary sibling of `path` used while writing it (hidden, same folder,
/// so the final rename is atomic on one file system).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_string());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temporary_path(path);
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io_err(path, e));
    }
    Ok(())
}

/// Runs `write` on a temporary sibling of `path`, then renames it into place.
/// `write` receives the temporary path (for libraries that write files
/// themselves, such as the PNG encoder). On error the temporary is removed.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = temporary_path(path);
    // Keep the extension so encoders that pick a format by it still work.
    let tmp = match path.extension() {
        Some(ext) => {
            tmp.with_extension(format!("{}.{}", std::process::id(), ext.to_string_lossy()))
        }
        None => tmp,
    };
    match write(&tmp) {
        Ok(()) => std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io_err(path, e)
        }),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Creates the output directory `dir` (and parents) or says why it cannot.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    // Probe writability now, before any long computation starts.
    let probe = dir.join(format!(".braidworm-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| io_err(dir, e))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
