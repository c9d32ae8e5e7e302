//! A folder of results that is wholly old or wholly new: a command writing a
//! set of files builds the whole set in a fresh hidden folder beside the
//! target, `.NAME.PID.XXXXXXXX.reach-new`, and [`StagedFolder::commit`]
//! swaps it in with one atomic exchange (Linux `renameat2` with
//! `RENAME_EXCHANGE`; elsewhere, or where the file system refuses it: the
//! old folder renamed aside, the new one renamed in). What the old folder
//! held beyond the command's own outputs (other results, such as
//! `results/calibrated/`, or a user's files) is then moved across; the old
//! outputs are removed.
//!
//! The discipline every command follows, before it computes anything
//! ([`StagedFolder::create`]): the target must be a folder (or absent), not
//! a symbolic link, not a mount point, writable, and each name it owns
//! there a regular file (or absent); the target's lock
//! ([`super::lock::FolderLock`], beside it) is taken, so that a second
//! writer is refused; and what a killed command left of a swap of this
//! very target is finished ([`recover_stale`]). A failure before the
//! exchange leaves the target as it was and removes the staging folder; a
//! kill leaves it too, and the next command staging the same target
//! finishes what the killed one began.

use std::path::{Path, PathBuf};

use super::cleanup::{SWAPPED_OUT, UNSWAPPED};
use super::hidden::{stale_folders, HiddenFolder, STAGING_SUFFIX};
use super::kinds::{check_destination, check_folder, parent_of, OutputError};
use super::lock::{self, FolderLock};

// The markers (`cleanup::UNSWAPPED`, `cleanup::SWAPPED_OUT`): a staging
// folder holds `.reach-unswapped` until it is swapped in, so one left with
// it was never swapped (a partial new set, removed whole); the target gets
// `.reach-old` just before the swap, which the old folder carries out, so
// a staging-named folder with it holds an old folder a kill cut off
// between the exchange and the carrying over. A folder of that name with
// neither marker is not this machinery's (a user's folder named
// `.results.1.ABCDEFGH.reach-new`): recovery leaves it alone, unless it
// is empty.

/// The names a command writes in its folder: the old folder's entries of
/// these names are replaced, every other entry is kept.
#[derive(Debug, Clone, Default)]
pub struct Owned {
    names: Vec<String>,
    folders: Vec<String>,
}

impl Owned {
    /// Also owns the folders `folders` (a sweep's `runs/`): each must be a
    /// folder, not a link, where it exists.
    #[must_use]
    pub fn with_folders(mut self, folders: &[&str]) -> Owned {
        self.folders
            .extend(folders.iter().map(|s| (*s).to_string()));
        self
    }

    /// Whether `name` is one of the command's.
    pub fn owns(&self, name: &str) -> bool {
        self.names.iter().any(|n| n == name) || self.folders.iter().any(|n| n == name)
    }
}

impl From<Vec<String>> for Owned {
    fn from(names: Vec<String>) -> Owned {
        Owned {
            names,
            ..Owned::default()
        }
    }
}

/// A folder being built to replace `target` as a whole.
pub struct StagedFolder {
    target: PathBuf,
    staging: HiddenFolder,
    owned: Owned,
    _lock: FolderLock,
}

/// The prefix of the staging folders of `target`: `.NAME.`.
fn prefix_of(target: &Path) -> Result<String, OutputError> {
    let name = super::kinds::folder_name(target)?;
    Ok(format!(
        ".{}.",
        super::kinds::embedded_name(&name.to_string_lossy())
    ))
}

/// Whether `name` is a temporary, a hidden folder's or a lock's: the
/// output machinery.
fn is_machinery(name: &str) -> bool {
    name.ends_with(super::cleanup::TEMP_SUFFIX)
        || name.ends_with(STAGING_SUFFIX)
        || name.ends_with(lock::LOCK_SUFFIX)
}

/// How [`carry_over`] treats the output machinery it finds.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Machinery {
    /// Move it like any entry: it may be another command's, live, writing
    /// inside the folder (`results/calibrated`'s staging folder).
    Move,
    /// Leave what no live process holds (a killed run's partial series):
    /// a recovery never carries a temporary into place.
    DropAbandoned,
}

/// Moves every entry of `from` into `to`, except the names `owned` (at the
/// top) and the unswapped marker. A folder that `to` has too (made there
/// meanwhile by another command, such as `mkdir -p results/sweeps/new`
/// during a swap of `results`) is merged into, entry by entry; a file that
/// `to` has too was written there meanwhile, and stands (it would have
/// replaced the old one anyway). An entry that cannot be moved is left in
/// `from`, and the first such failure returned after every other entry
/// was moved: the caller then keeps `from`.
fn carry_over(
    from: &Path,
    to: &Path,
    owned: Option<&Owned>,
    machinery: Machinery,
) -> Result<(), OutputError> {
    let entries = std::fs::read_dir(from).map_err(|e| OutputError::create_dir(from, e))?;
    let mut first_failure = None;
    for e in entries.flatten() {
        let name = e.file_name();
        let name_s = name.to_string_lossy();
        if owned.is_some_and(|o| o.owns(&name_s)) || name_s == UNSWAPPED || name_s == SWAPPED_OUT {
            continue;
        }
        // A temporary no one holds, and anything of a temporary's or a
        // hidden folder's name that is neither a file nor a folder (a FIFO
        // planted as `x.reach-tmp`), stays out of the results.
        if machinery == Machinery::DropAbandoned
            && is_machinery(&name_s)
            && (!e.file_type().is_ok_and(|t| t.is_file() || t.is_dir())
                || super::cleanup::abandoned(&e.path()).is_some())
        {
            continue;
        }
        let dest = to.join(&name);
        let moved = match std::fs::symlink_metadata(&dest) {
            Err(_) => std::fs::rename(e.path(), &dest).map_err(|source| OutputError::Rename {
                path: dest.clone(),
                source,
            }),
            Ok(m) if m.is_dir() && e.file_type().is_ok_and(|t| t.is_dir()) => {
                carry_over(&e.path(), &dest, None, machinery)
            }
            Ok(_) => Ok(()),
        };
        if let Err(failure) = moved {
            first_failure.get_or_insert(failure);
        }
    }
    first_failure.map_or(Ok(()), Err)
}

/// Finishes what a killed command began on `target`, to be called holding
/// the target's lock (so that every staging folder of it is a dead
/// command's): a staging folder never swapped in is removed; one holding
/// the old folder after an interrupted swap gives back the entries
/// `target` lacks (a user's files, other results; never the command's own
/// names, nor a temporary no one holds) and is removed, or, where the
/// target is gone (a kill between the two renames where the file system
/// has no exchange), is renamed back to it. A folder whose entries cannot
/// all be given back is kept for the next command. Returns the folders
/// recovered.
pub fn recover_stale(target: &Path, owned: &Owned) -> Vec<PathBuf> {
    let Ok(prefix) = prefix_of(target) else {
        return Vec::new();
    };
    let mut done = Vec::new();
    let marked = |dir: &Path, name: &str| {
        std::fs::symlink_metadata(dir.join(name)).is_ok_and(|m| m.is_file())
    };
    for path in stale_folders(parent_of(target), &prefix) {
        let swapped = !marked(&path, UNSWAPPED);
        if swapped && !marked(&path, SWAPPED_OUT) {
            // Neither marker: not provably ours. Only an empty one (a kill
            // between its making and its marking) is removed.
            if super::cleanup::guarded(|| std::fs::remove_dir(&path)).is_ok() {
                done.push(path);
            }
            continue;
        }
        let target_there = std::fs::symlink_metadata(target).is_ok();
        if swapped && !target_there {
            if super::cleanup::guarded(|| std::fs::rename(&path, target)).is_ok() {
                done.push(path);
            }
            continue;
        }
        let back = || carry_over(&path, target, Some(owned), Machinery::DropAbandoned);
        if swapped && target.is_dir() && back().is_err() {
            continue;
        }
        if super::cleanup::guarded(|| super::cleanup::remove_marked_last(&path)).is_ok() {
            done.push(path);
        }
    }
    // A kill between the exchange and the marker's removal leaves the
    // marker in the new folder; one before the exchange, the old folder's
    // marker in the target.
    for name in [UNSWAPPED, SWAPPED_OUT] {
        if marked(target, name) {
            let _ = std::fs::remove_file(target.join(name));
        }
    }
    done
}

/// Whether `path` (a folder) is the root of a mounted file system, which
/// cannot be renamed or exchanged (`EBUSY`): Linux's statx attribute where
/// the kernel gives it, else a device that differs from the parent's.
fn is_mount_point(path: &Path) -> bool {
    use rustix::fs::{statx, AtFlags, StatxAttributes, StatxFlags, CWD};
    use std::os::unix::fs::MetadataExt;
    if let Ok(st) = statx(
        CWD,
        path,
        AtFlags::SYMLINK_NOFOLLOW | AtFlags::NO_AUTOMOUNT,
        StatxFlags::empty(),
    ) {
        if st.stx_attributes_mask.contains(StatxAttributes::MOUNT_ROOT) {
            return st.stx_attributes.contains(StatxAttributes::MOUNT_ROOT);
        }
    }
    let parent = parent_of(path);
    match (std::fs::symlink_metadata(path), std::fs::metadata(parent)) {
        (Ok(a), Ok(b)) => a.dev() != b.dev(),
        _ => false,
    }
}

/// The checks of [`StagedFolder::create`] that need no lock: the kind of
/// `target` and of each owned name in it.
///
/// # Errors
///
/// [`OutputError::NotRegular`], [`OutputError::MountPoint`] or
/// [`OutputError::NotWritable`].
pub fn check_target(target: &Path, owned: &Owned) -> Result<(), OutputError> {
    prefix_of(target)?;
    if std::fs::symlink_metadata(target).is_err() {
        return Ok(());
    }
    check_folder(target)?;
    if is_mount_point(target) {
        return Err(OutputError::MountPoint(target.to_path_buf()));
    }
    // Its entries are moved across at the swap: it must be writable.
    if let Err(e) = rustix::fs::access(target, rustix::fs::Access::WRITE_OK) {
        return Err(OutputError::NotWritable {
            dir: target.to_path_buf(),
            source: e.into(),
        });
    }
    let entries = std::fs::read_dir(target).map_err(|e| OutputError::create_dir(target, e))?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if owned.folders.contains(&name) {
            check_folder(&e.path())?;
        } else if owned.owns(&name) {
            check_destination(&e.path())?;
        } else if e.file_type().is_ok_and(|t| t.is_dir()) && is_mount_point(&e.path()) {
            return Err(OutputError::MountInside {
                folder: target.to_path_buf(),
                entry: e.path(),
            });
        }
    }
    Ok(())
}

impl StagedFolder {
    /// Starts a new set of files for `target` (whose parent must exist),
    /// whose names are among `owned`, before anything is computed: checks
    /// `target` ([`check_target`]), takes its lock, finishes what a killed
    /// command left of a swap of it ([`recover_stale`]) and makes the
    /// staging folder.
    ///
    /// # Errors
    ///
    /// As [`check_target`]; [`OutputError::Busy`] when another command
    /// holds the target; [`OutputError::CreateDir`] or
    /// [`OutputError::Create`] when the parent is not writable.
    pub fn create(target: &Path, owned: impl Into<Owned>) -> Result<StagedFolder, OutputError> {
        let owned = owned.into();
        check_target(target, &owned)?;
        let parent_err = |e: OutputError| match e {
            OutputError::Create { source, .. } | OutputError::CreateDir { source, .. } => {
                OutputError::ParentNotWritable {
                    target: target.to_path_buf(),
                    parent: parent_of(target).to_path_buf(),
                    source,
                }
            }
            e => e,
        };
        let lock = FolderLock::acquire(&lock::beside(target)?, target).map_err(parent_err)?;
        recover_stale(target, &owned);
        // Checked again: a kill's recovery may have moved entries in.
        check_target(target, &owned)?;
        let prefix = prefix_of(target)?;
        // Made and marked with no signal's clean-up in between.
        let staging = super::cleanup::guarded(|| {
            let staging = HiddenFolder::create(parent_of(target), &prefix).map_err(parent_err)?;
            super::hidden::create_marker(&staging.path().join(UNSWAPPED))
                .map_err(|e| OutputError::create_dir(staging.path(), e))?;
            Ok::<_, OutputError>(staging)
        })?;
        Ok(StagedFolder {
            target: target.to_path_buf(),
            staging,
            owned,
            _lock: lock,
        })
    }

    /// The folder to write the new set in.
    ///
    /// # Panics
    ///
    /// Never: the folder is there until [`StagedFolder::commit`].
    pub fn path(&self) -> &Path {
        self.staging.path()
    }

    /// Swaps the new set in; entries of the old folder that are not among
    /// the owned names and that the new set lacks are kept. No signal's
    /// clean-up runs during it.
    ///
    /// # Errors
    ///
    /// [`OutputError::NotRegular`] when an owned name of the target has
    /// become other than a regular file, [`OutputError::Rename`] when the
    /// swap fails (the target is then as it was) or an entry cannot be
    /// moved across.
    pub fn commit(self) -> Result<(), OutputError> {
        super::cleanup::guarded(|| self.swap())
    }

    fn swap(self) -> Result<(), OutputError> {
        check_target(&self.target, &self.owned)?;
        // From here a failure must not remove the staging path blindly:
        // after the exchange it holds the old folder and what it kept.
        let staging = self.staging.release();
        let rename_err = |source| OutputError::Rename {
            path: self.target.clone(),
            source,
        };
        let marker = self.target.join(UNSWAPPED);
        if std::fs::symlink_metadata(&self.target).is_err() {
            return std::fs::rename(&staging, &self.target)
                .map_err(|e| {
                    let _ = super::cleanup::remove_marked_last(&staging);
                    rename_err(e)
                })
                .and_then(|()| {
                    std::fs::remove_file(&marker)
                        .map_err(|e| OutputError::create_dir(&self.target, e))
                });
        }
        // The old folder's mark, which it carries out at the exchange.
        let swapped_out = self.target.join(SWAPPED_OUT);
        if let Err(e) = super::hidden::create_marker(&swapped_out) {
            let _ = super::cleanup::remove_marked_last(&staging);
            return Err(OutputError::create_dir(&self.target, e));
        }
        let unmark = || {
            let _ = std::fs::remove_file(&swapped_out);
        };
        let old = match exchange(&staging, &self.target) {
            Ok(()) => staging,
            Err(_) => {
                // No atomic exchange here: aside (onto an empty hidden
                // folder of the staging name's form), then in.
                let aside =
                    HiddenFolder::create(parent_of(&self.target), &prefix_of(&self.target)?)
                        .inspect_err(|_| {
                            unmark();
                            let _ = super::cleanup::remove_marked_last(&staging);
                        })?
                        .release();
                std::fs::rename(&self.target, &aside).map_err(|e| {
                    unmark();
                    let _ = std::fs::remove_dir(&aside);
                    let _ = super::cleanup::remove_marked_last(&staging);
                    rename_err(e)
                })?;
                if let Err(e) = std::fs::rename(&staging, &self.target) {
                    let _ = std::fs::rename(&aside, &self.target);
                    unmark();
                    let _ = super::cleanup::remove_marked_last(&staging);
                    return Err(rename_err(e));
                }
                aside
            }
        };
        std::fs::remove_file(&marker).map_err(|e| OutputError::create_dir(&self.target, e))?;
        // An entry that cannot be moved (it failed to rename) keeps the
        // old folder, which the next command's recovery tries again: the
        // old folder is removed only once nothing of it is left to move.
        carry_over(&old, &self.target, Some(&self.owned), Machinery::Move)?;
        super::cleanup::remove_marked_last(&old).map_err(|source| OutputError::Write {
            path: old.clone(),
            source,
        })?;
        Ok(())
    }
}

#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).map_err(std::io::Error::from)
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

#[cfg(test)]
mod tests;
