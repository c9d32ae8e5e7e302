//! One writer per output folder: an advisory lock (`flock`) on a small file
//! that names its holder. A second command writing the same folder is
//! refused at once (exit status 2, naming the process that holds it)
//! instead of mixing its files with the first's. The kernel drops the lock
//! when its holder exits, however it exits, so a killed command never
//! leaves a folder locked; the file it leaves is taken over by the next.
//!
//! Where the lock lives: beside the folder, `PARENT/.NAME.reach-lock`
//! ([`beside`]), since a folder swapped in whole ([`super::StagedFolder`])
//! is itself replaced; a sweep, which writes its folder in place, takes the
//! same lock, so that no command replaces a folder a sweep is writing.
//! Only a folder that has no name in a parent (`/`) is locked inside
//! ([`inside`]).

use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use super::kinds::{check_destination, OutputError};

/// The suffix of every lock file.
pub const LOCK_SUFFIX: &str = ".reach-lock";

/// How much of a holder's description is read back (it is a short line).
const HOLDER_BYTES: u64 = 200;

/// An output folder held by this process until dropped.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
    file: File,
    access: Access,
}

/// How a command writes a folder, which decides who else may.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Replaces the folder whole, or writes it as a whole in place (a
    /// replication, a merge, a sweep): no other writer at the same time
    /// (`LOCK_EX`).
    Whole,
    /// Writes files of its own into it, each atomically or as a set renamed
    /// in together (a run's series, an animation, an exported model, a
    /// plot's figures, an assessment): any number of these at once, but
    /// none while an [`Access::Whole`] writer holds it (`LOCK_SH`), so that
    /// none is swept away by a swap or mixed into another command's folder.
    Files,
}

/// The lock file of an output folder: `PARENT/.NAME.reach-lock`.
pub fn beside(target: &Path) -> Result<PathBuf, OutputError> {
    let name = super::kinds::folder_name(target)?;
    let name = super::kinds::embedded_name(&name.to_string_lossy()).into_owned();
    Ok(super::kinds::parent_of(target).join(format!(".{name}{LOCK_SUFFIX}")))
}

/// The lock file of a folder that has no name in a parent (`/`): `DIR/.reach-lock`.
pub fn inside(dir: &Path) -> PathBuf {
    dir.join(LOCK_SUFFIX)
}

/// This process, as the lock file describes its holder.
fn describe_self() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_default();
    let host = if host.is_empty() { "?".into() } else { host };
    format!("reach process {} on host {host}", std::process::id())
}

/// What the lock file says of its holder, short and printable.
fn holder_of(file: &mut File) -> String {
    let mut text = String::new();
    let _ = file.take(HOLDER_BYTES).read_to_string(&mut text);
    let line: String = text
        .lines()
        .next()
        .unwrap_or("")
        .chars()
        .filter(|c| !c.is_control())
        .take(120)
        .collect();
    if line.is_empty() {
        "another reach process".into()
    } else {
        line
    }
}

/// The lock of the folder `dir` that a command writes files into: the one
/// a command replacing it whole takes (`PARENT/.NAME.reach-lock`, the
/// folder spelled through its real path, so that `.` and `results/..` are
/// named too); inside it where it has no name (`/`) or where its parent
/// cannot be written (no command can replace such a folder whole, since
/// its staging folder would live in that parent).
///
/// # Errors
///
/// As [`FolderLock::acquire_for`].
pub fn of_folder(dir: &Path, access: Access) -> Result<FolderLock, OutputError> {
    let named = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let parent_writable = |path: &Path| {
        let parent = super::kinds::parent_of(path);
        rustix::fs::access(parent, rustix::fs::Access::WRITE_OK).is_ok()
    };
    match beside(&named) {
        // A lock file already there is locked even where the parent cannot
        // be written (a sweep's, a killed command's), so that every writer
        // of the folder meets on the one file.
        Ok(path) if parent_writable(&path) || std::fs::symlink_metadata(&path).is_ok() => {
            FolderLock::acquire_for(&path, dir, access)
        }
        _ => FolderLock::acquire_for(&inside(dir), dir, access),
    }
}

impl FolderLock {
    /// Takes the lock `lock_path` for `folder` for a writer of the whole
    /// folder ([`Access::Whole`]), without waiting.
    ///
    /// # Errors
    ///
    /// As [`FolderLock::acquire_for`].
    pub fn acquire(lock_path: &Path, folder: &Path) -> Result<FolderLock, OutputError> {
        FolderLock::acquire_for(lock_path, folder, Access::Whole)
    }

    /// Takes the lock `lock_path` for `folder` for `access`, without waiting.
    ///
    /// # Errors
    ///
    /// [`OutputError::Busy`] when another process holds it;
    /// [`OutputError::NotRegular`] when the lock file's name is taken by
    /// something other than a regular file; [`OutputError::Create`] when it
    /// cannot be made (the folder is not writable).
    pub fn acquire_for(
        lock_path: &Path,
        folder: &Path,
        access: Access,
    ) -> Result<FolderLock, OutputError> {
        use rustix::fs::{flock, fstat, FlockOperation, OFlags};
        use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
        let dir = lock_path.parent().unwrap_or(Path::new("."));
        loop {
            check_destination(lock_path)?;
            let open = |write: bool| {
                std::fs::OpenOptions::new()
                    .read(true)
                    .write(write)
                    .create(write)
                    .truncate(false)
                    .mode(0o644)
                    .custom_flags((OFlags::NOFOLLOW | OFlags::CLOEXEC).bits() as i32)
                    .open(lock_path)
            };
            // Another user's lock file (0644) can still be locked: `flock`
            // needs no write access; its holder line is then left as is.
            let (mut file, writable) = match open(true) {
                Ok(f) => {
                    // Readable by every user whatever the umask, so that
                    // another's command can lock it (a file not ours stays).
                    use std::os::unix::fs::PermissionsExt;
                    let _ = f.set_permissions(std::fs::Permissions::from_mode(0o644));
                    (f, true)
                }
                Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied => (
                    open(false).map_err(|_| OutputError::Create {
                        dir: lock_path.to_path_buf(),
                        source: e,
                    })?,
                    false,
                ),
                Err(source) => {
                    return Err(OutputError::Create {
                        dir: dir.to_path_buf(),
                        source,
                    })
                }
            };
            let operation = match access {
                Access::Whole => FlockOperation::NonBlockingLockExclusive,
                Access::Files => FlockOperation::NonBlockingLockShared,
            };
            // A sharer letting go takes the lock whole for an instant (to
            // see whether it is the last): a command arriving then tries a
            // few times (0.1 s) before it takes the folder for held.
            let locked = (0..20).any(|i| {
                if i > 0 {
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
                flock(&file, operation).is_ok()
            });
            if !locked {
                return Err(OutputError::Busy {
                    folder: folder.to_path_buf(),
                    holder: holder_of(&mut file),
                });
            }
            // The holder before us removes the file as it lets go: the lock
            // is ours only if the name still leads to the file we locked.
            let ours = fstat(&file).ok();
            let named = std::fs::symlink_metadata(lock_path).ok();
            let same = match (ours, named) {
                (Some(a), Some(b)) => a.st_ino == b.ino() && a.st_dev == b.dev(),
                _ => false,
            };
            if !same {
                continue;
            }
            // Sharers each write their line at the start: the last one
            // written names a holder, which is all a refusal needs.
            let text = format!("{}\n", describe_self());
            let written = if writable {
                file.set_len(0)
                    .and_then(|()| (&file).write_all(text.as_bytes()))
            } else {
                Ok(())
            };
            written.map_err(|source| OutputError::Write {
                path: lock_path.to_path_buf(),
                source,
            })?;
            // A signal removes a whole holder's file, and a sharer's if it
            // is the last holder.
            match access {
                Access::Whole => super::cleanup::guarded(|| super::cleanup::register(lock_path)),
                Access::Files => {
                    if let Ok(dup) = file.try_clone() {
                        super::cleanup::guarded(|| {
                            super::cleanup::register_shared_lock(lock_path, dup)
                        });
                    }
                }
            }
            return Ok(FolderLock {
                path: lock_path.to_path_buf(),
                file,
                access,
            });
        }
    }
}

impl FolderLock {
    /// How this lock holds its folder.
    pub fn access(&self) -> Access {
        self.access
    }
}

impl Drop for FolderLock {
    /// Removes the lock file while still holding it (a process that opened
    /// it meanwhile sees that its name leads elsewhere, and tries again).
    ///
    /// A sharer removes it only if it can take it whole at once, i.e. it
    /// is the last holder (the conversion is not atomic: whoever takes the
    /// lock in between keeps the file).
    fn drop(&mut self) {
        use rustix::fs::{flock, FlockOperation};
        super::cleanup::guarded(|| {
            super::cleanup::unregister_shared_lock(&self.path);
            let last = self.access == Access::Whole
                || flock(&self.file, FlockOperation::NonBlockingLockExclusive).is_ok();
            if last {
                super::cleanup::unregister(&self.path);
                let _ = std::fs::remove_file(&self.path);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_holder_is_refused_naming_the_first() {
        let dir = tempfile::tempdir().unwrap();
        let path = beside(&dir.path().join("results")).unwrap();
        assert!(path.ends_with(".results.reach-lock"));
        let first = FolderLock::acquire(&path, dir.path()).unwrap();
        match FolderLock::acquire(&path, dir.path()) {
            Err(OutputError::Busy { holder, .. }) => {
                assert!(holder.contains(&std::process::id().to_string()), "{holder}")
            }
            other => panic!("expected Busy, got {other:?}"),
        }
        drop(first);
        assert!(!path.exists(), "the lock file goes with its holder");
        let again = FolderLock::acquire(&path, dir.path()).unwrap();
        drop(again);
    }

    #[test]
    fn a_lock_file_left_by_a_killed_holder_is_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let path = inside(dir.path());
        std::fs::write(&path, "reach process 1 on host gone\n").unwrap();
        let lock = FolderLock::acquire(&path, dir.path()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(&std::process::id().to_string()), "{text}");
        drop(lock);
    }

    #[test]
    fn a_link_at_the_lock_name_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = inside(dir.path());
        std::os::unix::fs::symlink("/etc/passwd", &path).unwrap();
        assert!(matches!(
            FolderLock::acquire(&path, dir.path()),
            Err(OutputError::NotRegular { .. })
        ));
    }
}
