//! Output files that are either complete or absent: each is written to a
//! temporary name in its destination folder and renamed over the final name
//! only once fully written and flushed, so that a crash or a kill leaves the
//! old file or the new one, never half of one.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

/// An output that could not be written, naming the file or folder.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The path names no file (it ends in `..` or is empty).
    #[error("{} is not a file path", .0.display())]
    NotAFilePath(PathBuf),
    /// The temporary file could not be created in the folder.
    #[error("cannot write in {}: {source}", dir.display())]
    Create {
        /// The destination folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Writing, flushing or syncing the file failed.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The finished file could not be renamed into place.
    #[error("cannot create {}: {source}", path.display())]
    Rename {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// An output folder could not be created.
    #[error("cannot create output folder {}: {source}", dir.display())]
    CreateDir {
        /// The folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// An output folder exists but cannot be written in.
    #[error("output folder {} is not writable: {source}", dir.display())]
    NotWritable {
        /// The folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// A file being written; it appears under its final name on [`AtomicFile::commit`]
/// and is removed if dropped uncommitted.
pub struct AtomicFile {
    final_path: PathBuf,
    temp_path: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `path` (its folder must exist).
    ///
    /// # Errors
    ///
    /// [`OutputError::NotAFilePath`] or [`OutputError::Create`].
    pub fn create(path: &Path) -> Result<AtomicFile, OutputError> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = path
            .file_name()
            .ok_or_else(|| OutputError::NotAFilePath(path.to_path_buf()))?;
        let temp_path = dir.join(format!(
            ".{}.tmp-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        let file = File::create(&temp_path).map_err(|source| OutputError::Create {
            dir: dir.clone(),
            source,
        })?;
        Ok(AtomicFile {
            final_path: path.to_path_buf(),
            temp_path,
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
    /// [`OutputError::Write`] or [`OutputError::Rename`]; the temporary
    /// file is removed either way.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let writer = self.writer.take().expect("writer present until commit");
        let write_err = |source| OutputError::Write {
            path: self.final_path.clone(),
            source,
        };
        let file = match writer.into_inner().map_err(|e| e.into_error()) {
            Ok(f) => f,
            Err(e) => {
                let _ = std::fs::remove_file(&self.temp_path);
                return Err(write_err(e));
            }
        };
        if let Err(e) = file.sync_all() {
            drop(file);
            let _ = std::fs::remove_file(&self.temp_path);
            return Err(write_err(e));
        }
        drop(file);
        if let Err(source) = std::fs::rename(&self.temp_path, &self.final_path) {
            let _ = std::fs::remove_file(&self.temp_path);
            return Err(OutputError::Rename {
                path: self.final_path.clone(),
                source,
            });
        }
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.is_some() {
            self.writer = None;
            let _ = std::fs::remove_file(&self.temp_path);
        }
    }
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
    let probe = dir.join(format!(".reach-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|source| OutputError::NotWritable {
        dir: dir.to_path_buf(),
        source,
    })?;
    let _ = std::fs::remove_file(probe);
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
