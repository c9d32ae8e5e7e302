//! Output files that are either complete or absent: each is written to a
//! temporary name in its destination folder and renamed over the final name
//! only once fully written and flushed, so that a crash or a kill leaves the
//! old file or the new one, never half of one.
//!
//! Outputs never harm: only regular files are written (a destination that
//! exists as anything else, a device, a FIFO, a folder or a symbolic link,
//! is refused before anything is written), and each temporary is created
//! exclusively (`O_CREAT | O_EXCL`, which never follows a symbolic link)
//! under an unpredictable name, `.NAME.PID.XXXXXXXX.reach-tmp` with eight
//! random characters, and removed on every error path, on SIGINT, SIGTERM
//! and SIGHUP, and (after a SIGKILL) by the next command that writes in the
//! folder ([`super::cleanup`]).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub use super::cleanup::TEMP_SUFFIX;
pub use super::kinds::{check_destination, OutputError};

/// A file being written; it appears under its final name on [`AtomicFile::commit`]
/// and is removed if dropped uncommitted.
pub struct AtomicFile {
    final_path: PathBuf,
    temp_path: Option<tempfile::TempPath>,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `path` (its folder must exist).
    ///
    /// # Errors
    ///
    /// [`OutputError::NotAFilePath`] or [`OutputError::Create`].
    pub fn create(path: &Path) -> Result<AtomicFile, OutputError> {
        let dir = super::kinds::parent_of(path).to_path_buf();
        let name = path
            .file_name()
            .ok_or_else(|| OutputError::NotAFilePath(path.to_path_buf()))?;
        check_destination(path)?;
        crate::io::cleanup::remove_stale_once(&dir);
        let (file, temp_path) = temp_in(&dir, &name.to_string_lossy())?.into_parts();
        Ok(AtomicFile {
            final_path: path.to_path_buf(),
            temp_path: Some(temp_path),
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.final_path
    }

    /// The writer.
    ///
    /// # Panics
    ///
    /// Never: the writer is present until [`AtomicFile::commit`] consumes the file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("writer present until commit")
    }

    /// Writes `bytes`.
    ///
    /// # Errors
    ///
    /// [`OutputError::Write`] naming the file.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        let path = self.final_path.clone();
        self.writer()
            .write_all(bytes)
            .map_err(|source| OutputError::Write { path, source })
    }

    /// Flushes, syncs and renames the file to its final name.
    ///
    /// # Errors
    ///
    /// [`OutputError::Write`], [`OutputError::NotRegular`] or
    /// [`OutputError::Rename`]; the temporary file is removed either way.
    pub fn commit(self) -> Result<(), OutputError> {
        self.finish_pending()?.commit()
    }

    /// Flushes and syncs the file, keeping it under its temporary name until
    /// [`PendingFile::commit`]: how a set of files is completed first and
    /// renamed into place together.
    ///
    /// # Errors
    ///
    /// [`OutputError::Write`]; the temporary file is removed.
    pub fn finish_pending(mut self) -> Result<PendingFile, OutputError> {
        let writer = self.writer.take().expect("writer present until finished");
        let write_err = |source| OutputError::Write {
            path: self.final_path.clone(),
            source,
        };
        // On every error below, dropping `self` removes the temporary.
        let file = writer.into_inner().map_err(|e| write_err(e.into_error()))?;
        file.sync_all().map_err(write_err)?;
        // The file stays open, and so locked (live), until it is renamed.
        Ok(PendingFile {
            final_path: self.final_path.clone(),
            temp: self.temp_path.take(),
            _held: file,
        })
    }
}

/// A complete file under its temporary name, renamed into place by
/// [`PendingFile::commit`] and removed if dropped.
pub struct PendingFile {
    final_path: PathBuf,
    temp: Option<tempfile::TempPath>,
    /// The open temporary: its lock tells other processes it is live
    /// ([`crate::io::cleanup::hold`]).
    _held: File,
}

impl PendingFile {
    /// The final path.
    pub fn path(&self) -> &Path {
        &self.final_path
    }

    /// Renames the file to its final name.
    ///
    /// # Errors
    ///
    /// [`OutputError::NotRegular`] when the destination has become something
    /// other than a regular file, or [`OutputError::Rename`]; the temporary
    /// is removed either way.
    pub fn commit(mut self) -> Result<(), OutputError> {
        crate::io::cleanup::guarded(|| {
            // The destination is checked again: it may have become a device
            // or a link since the file was begun.
            check_destination(&self.final_path)?;
            let temp = self.temp.take().expect("temporary present until commit");
            crate::io::cleanup::unregister(&temp);
            temp.persist(&self.final_path)
                .map_err(|e| OutputError::Rename {
                    path: self.final_path.clone(),
                    source: e.error,
                })?;
            Ok(())
        })
    }
}

impl Drop for PendingFile {
    fn drop(&mut self) {
        if let Some(t) = self.temp.take() {
            // Dropping the TempPath removes the file.
            crate::io::cleanup::guarded(|| {
                crate::io::cleanup::unregister(&t);
                drop(t);
            });
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        self.writer = None;
        if let Some(t) = self.temp_path.take() {
            crate::io::cleanup::guarded(|| {
                crate::io::cleanup::unregister(&t);
                drop(t);
            });
        }
    }
}

/// A new temporary file in `dir` for the output `name`, created
/// exclusively under an unpredictable name, readable like any output
/// (mode 0644 before the umask), locked as live
/// ([`crate::io::cleanup::hold`]) and registered for the signal handlers,
/// all before any signal's clean-up can run.
fn temp_in(dir: &Path, name: &str) -> Result<tempfile::NamedTempFile, OutputError> {
    use std::os::unix::fs::PermissionsExt;
    crate::io::cleanup::guarded(|| loop {
        let temp = tempfile::Builder::new()
            .prefix(&format!(
                ".{}.{}.",
                super::kinds::embedded_name(name),
                std::process::id()
            ))
            .suffix(TEMP_SUFFIX)
            .rand_bytes(8)
            .permissions(std::fs::Permissions::from_mode(0o644))
            .tempfile_in(dir)
            .map_err(|source| OutputError::Create {
                dir: dir.to_path_buf(),
                source,
            })?;
        // Another command's clean-up may have taken it for abandoned in
        // the instant before the lock: then it is made again.
        let held =
            crate::io::cleanup::hold(temp.as_file()).map_err(|source| OutputError::Create {
                dir: dir.to_path_buf(),
                source,
            })?;
        if held {
            crate::io::cleanup::register(temp.path());
            return Ok(temp);
        }
    })
}

/// Writes `bytes` to `path` atomically.
///
/// # Errors
///
/// As [`AtomicFile::create`], [`AtomicFile::write_all`] and [`AtomicFile::commit`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}

/// Writes the CSV file `path` atomically: `records` writes the header and
/// the rows through a `csv::Writer`.
///
/// # Errors
///
/// An [`OutputError`] naming the file (which then does not appear).
pub fn write_csv(
    path: &Path,
    records: impl FnOnce(&mut csv::Writer<&mut BufWriter<File>>) -> Result<(), csv::Error>,
) -> Result<(), OutputError> {
    let mut f = AtomicFile::create(path)?;
    let written = {
        let mut w = csv::Writer::from_writer(f.writer());
        records(&mut w).and_then(|()| w.flush().map_err(csv::Error::from))
    };
    written.map_err(|e| OutputError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    f.commit()
}

/// Makes sure `dir` exists (creating it and its missing parents) and can be
/// written in, before anything runs. Returns the folders it created,
/// innermost first, so that a command that fails can remove them again
/// ([`remove_created_dirs`]).
///
/// # Errors
///
/// [`OutputError::CreateDir`] or [`OutputError::NotWritable`].
pub fn prepare_dir(dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    // One rule for every command: an output folder that is a link is
    // refused (links among its parents are followed).
    super::kinds::check_folder(dir)?;
    let mut missing = Vec::new();
    let mut d = Some(dir);
    while let Some(p) = d.filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
        missing.push(p.to_path_buf());
        d = p.parent();
    }
    std::fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    })?;
    super::kinds::check_folder(dir)?;
    // The probe is an exclusive temporary like any other, removed at once.
    let probe = temp_in(dir, "probe").map_err(|e| match e {
        OutputError::Create { dir, source } => OutputError::NotWritable { dir, source },
        e => e,
    })?;
    crate::io::cleanup::guarded(|| {
        crate::io::cleanup::unregister(probe.path());
        drop(probe);
    });
    crate::io::cleanup::remove_stale_once(dir);
    Ok(missing)
}

/// Removes the folders [`prepare_dir`] created, where they are still empty.
pub fn remove_created_dirs(created: &[PathBuf]) {
    for d in created {
        let _ = std::fs::remove_dir(d);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncommitted_file_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        {
            let mut f = AtomicFile::create(&p).unwrap();
            f.writer().write_all(b"half").unwrap();
        }
        assert!(!p.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn commit_replaces_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        std::fs::write(&p, "old").unwrap();
        let mut f = AtomicFile::create(&p).unwrap();
        f.write_all(b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    }

    #[test]
    fn prepared_folders_are_removed_when_empty() {
        let dir = tempfile::tempdir().unwrap();
        let deep = dir.path().join("a/b/c");
        let created = prepare_dir(&deep).unwrap();
        assert_eq!(created.len(), 3);
        assert!(deep.is_dir());
        remove_created_dirs(&created);
        assert!(!dir.path().join("a").exists());
    }
}
