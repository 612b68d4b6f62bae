//! Output files written safely: every file goes to a temporary sibling first
//! and is renamed into place, so a reader never sees a half-written file and
//! an interrupted run never destroys an earlier result. A set of files that
//! belong together ([`write_all_atomic`]) is written whole before the first
//! rename, so a failed write (a full disk) leaves the old set as it was.
//! Temporary files are made by the `tempfile` crate, named
//! `.NAME.tmp-PID.RANDOM` (`.NAME.tmp-PID.RANDOM.EXT` where the extension
//! matters; [`temporary_file`]); those of a process that is gone (a killed
//! run) are removed by [`remove_stale_temporaries`]. A folder that one command
//! writes is locked ([`lock_dir`]), so that a second command on the same
//! folder is refused instead of overwriting the first one's files.

pub mod table;

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

fn io_err(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source,
    }
}

/// A new, empty temporary sibling of `path` (hidden, same folder, so the
/// final rename is atomic on one file system), made by the `tempfile`
/// crate with a name no other writer (thread or process) can share:
/// `.NAME.tmp-PID.RANDOM`, or `.NAME.tmp-PID.RANDOM.EXT` when
/// `keep_extension` (for encoders that pick the format by it). It is
/// removed when dropped unless persisted; a killed process leaves it, and
/// the PID in its name lets [`remove_stale_temporaries`] tell it is stale.
pub fn temporary_file(path: &Path, keep_extension: bool) -> Result<tempfile::NamedTempFile> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_string());
    let suffix = match path.extension() {
        Some(ext) if keep_extension => format!(".{}", ext.to_string_lossy()),
        _ => String::new(),
    };
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let prefix = format!(".{name}.tmp-{}.", std::process::id());
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(&suffix).rand_bytes(6);
    // tempfile makes its files 0600 (private); an output file is an
    // ordinary file, 0666 less the umask (0644 under the usual 022), as
    // `File::create` would make it
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir).map_err(|e| io_err(path, e))
}

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_all_atomic(&[(path, bytes)])
}

/// Writes a set of files that belong together (a run's `timeseries.csv`
/// and `summary.json`): every one to its temporary file
/// ([`temporary_file`]) first, and only when all are written and flushed
/// are they renamed into place (`NamedTempFile::persist`), in the order
/// given (put last the file that readers take as the mark of a complete
/// set). A failed write (a full disk) removes the temporary files and
/// leaves the old set untouched.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<()> {
    let mut written = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        // on an error the files made so far are dropped, which removes them
        let mut tmp = temporary_file(path, false)?;
        tmp.write_all(bytes)
            .and_then(|()| tmp.as_file().sync_all())
            .map_err(|e| io_err(path, e))?;
        written.push(tmp);
    }
    for ((path, _), tmp) in files.iter().zip(written) {
        // on an error the rest are dropped (removed) with the iterator
        tmp.persist(path).map_err(|e| io_err(path, e.error))?;
    }
    Ok(())
}

/// Runs `write` on a temporary sibling of `path` ([`temporary_file`],
/// keeping `path`'s extension), then renames it into place. `write`
/// receives the temporary path (for libraries that write files
/// themselves, such as the PNG encoder). On error the temporary is
/// removed.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = temporary_file(path, true)?.into_temp_path();
    write(&tmp)?;
    tmp.persist(path).map_err(|e| io_err(path, e.error))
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

/// The process id a temporary file name carries: `.NAME.tmp-PID`,
/// `.NAME.tmp-PID.EXT`, `.NAME.tmp-PID.RANDOM` or `.NAME.tmp-PID.RANDOM.EXT`
/// ([`temporary_file`]'s names, and those of braidworm before it); `None`
/// for any other name.
pub fn temporary_owner(file_name: &str) -> Option<u32> {
    if !file_name.starts_with('.') {
        return None;
    }
    let (_, rest) = file_name.rsplit_once(".tmp-")?;
    let mut parts = rest.split('.');
    let digits = parts.next()?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    // at most a random part and an extension after the PID, both plain
    let tail: Vec<&str> = parts.collect();
    if tail.len() > 2
        || tail
            .iter()
            .any(|t| t.is_empty() || !t.bytes().all(|b| b.is_ascii_alphanumeric()))
    {
        return None;
    }
    digits.parse().ok()
}

/// Whether a process with id `pid` exists (on this machine). Where that
/// cannot be told, it is taken to exist.
pub fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    #[cfg(unix)]
    {
        let Ok(pid) = libc::pid_t::try_from(pid) else {
            return true;
        };
        if pid <= 0 {
            return true;
        }
        // SAFETY: signal 0 sends nothing; it only checks that the process
        // exists and may be signalled.
        let r = unsafe { libc::kill(pid, 0) };
        r == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        true
    }
}

/// Removes the temporary files ([`temporary_owner`]'s names)
/// that a process which is gone left in `dir` (a run killed while writing);
/// those of a live process (a run still writing) stay. Returns the names
/// removed.
pub fn remove_stale_temporaries(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = temporary_owner(&name) else {
            continue;
        };
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && !process_alive(pid) && std::fs::remove_file(entry.path()).is_ok() {
            removed.push(name);
        }
    }
    removed.sort();
    removed
}

/// Name of the lock file in a locked folder ([`lock_dir`]).
pub const LOCK_FILE: &str = ".braidworm.lock";

/// A folder locked by this process ([`lock_dir`]); unlocked, and its lock
/// file removed, when dropped.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    /// The locked lock file; `None` where the file system has no locks.
    file: Option<File>,
}

impl DirLock {
    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        if let Some(file) = self.file.take() {
            // removed while still locked: a process that opened it in the
            // meantime finds, once it has the lock, that the name is gone
            // (see `lock_dir`) and starts over
            let _ = std::fs::remove_file(&self.path);
            drop(file);
        }
    }
}

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds the lock.
    #[error(
        "{dir} is in use by another braidworm ({holder}): two commands writing one folder \
         would overwrite each other's files; wait for it to finish, or give another --out \
         folder (sweep shards: one folder each, joined by `braidworm merge`)"
    )]
    Held {
        /// The folder.
        dir: String,
        /// What the lock file says of its holder (`pid 1234 on node7: braidworm sweep ...`).
        holder: String,
    },
    /// The lock file cannot be made or read.
    #[error(transparent)]
    Io(#[from] Error),
}

/// The first line of the lock file: who holds it.
fn holder_line() -> String {
    let command: Vec<String> = std::env::args()
        .map(|a| a.replace(['\n', '\r'], " "))
        .collect();
    let host = hostname();
    let on = if host.is_empty() {
        String::new()
    } else {
        format!(" on {host}")
    };
    format!("pid {}{on}: {}", std::process::id(), command.join(" "))
}

fn hostname() -> String {
    #[cfg(unix)]
    {
        let mut buffer = [0u8; 256];
        // SAFETY: the buffer is writable for its length.
        let r = unsafe { libc::gethostname(buffer.as_mut_ptr().cast(), buffer.len()) };
        if r == 0 {
            let end = buffer.iter().position(|&b| b == 0).unwrap_or(buffer.len());
            return String::from_utf8_lossy(&buffer[..end]).into_owned();
        }
    }
    std::env::var("HOSTNAME").unwrap_or_default()
}

/// Whether `file` is the file at `path` now (not one removed since it was
/// opened).
fn is_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        path.exists()
    }
}

/// Locks the folder `dir` (which exists) for this process: an advisory
/// lock on `dir/.braidworm.lock`, which then names this process (pid,
/// host, command). A second process asking for it gets
/// [`LockError::Held`] with that line. The operating system releases the
/// lock when the process ends, however it ends, so the lock file a killed
/// run leaves behind is taken over by the next. On a file system without
/// locks nothing is locked.
pub fn lock_dir(dir: &Path) -> std::result::Result<DirLock, LockError> {
    let path = dir.join(LOCK_FILE);
    loop {
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| io_err(&path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                let holder = text.lines().next().unwrap_or("").trim().to_string();
                return Err(LockError::Held {
                    dir: dir.display().to_string(),
                    holder: if holder.is_empty() {
                        "a process that has not yet written its id".to_string()
                    } else {
                        holder
                    },
                });
            }
            Err(std::fs::TryLockError::Error(_)) => {
                // no locks here (some network file systems): go on unlocked,
                // removing the lock file only if it was just made, empty
                if file.metadata().is_ok_and(|m| m.len() == 0) {
                    let _ = std::fs::remove_file(&path);
                }
                return Ok(DirLock { path, file: None });
            }
        }
        if !is_at(&file, &path) {
            // its last holder removed it after we opened it: take the new one
            continue;
        }
        let line = holder_line();
        file.set_len(0)
            .and_then(|()| file.write_all(format!("{line}\n").as_bytes()))
            .and_then(|()| file.flush())
            .map_err(|e| io_err(&path, e))?;
        return Ok(DirLock {
            path,
            file: Some(file),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_carry_their_process() {
        let pid = std::process::id();
        let dir = std::env::temp_dir().join(format!("braidworm-tmpnames-{pid}"));
        std::fs::create_dir_all(&dir).unwrap();
        let json = temporary_file(&dir.join("summary.json"), false).unwrap();
        let png = temporary_file(&dir.join("a.png"), true).unwrap();
        let json_name = json
            .path()
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        let png_name = png
            .path()
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        assert!(
            json_name.starts_with(&format!(".summary.json.tmp-{pid}.")),
            "{json_name}"
        );
        assert!(
            png_name.starts_with(&format!(".a.png.tmp-{pid}.")),
            "{png_name}"
        );
        assert!(png_name.ends_with(".png"), "{png_name}");
        for name in [
            json_name,
            png_name,
            format!(".summary.json.tmp-{pid}"),
            format!(".a.png.tmp-{pid}.png"),
        ] {
            assert_eq!(temporary_owner(&name), Some(pid), "{name}");
        }
        drop((json, png));
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "dropped: removed"
        );
        let _ = std::fs::remove_dir(&dir);
        for name in [
            "summary.json",
            ".braidworm.lock",
            ".x.tmp-",
            ".x.tmp-12a",
            "x.tmp-12",
            ".x.tmp-12.a.b.c",
            ".x.tmp-12..png",
            ".x.tmp-12.a-b",
        ] {
            assert_eq!(temporary_owner(name), None, "{name}");
        }
        assert!(process_alive(pid));
    }
}
