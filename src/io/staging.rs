//! A folder of results that is wholly old or wholly new: a command writing a
//! set of files builds the whole set in a fresh hidden folder beside the
//! target, `.NAME.PID.XXXXXXXX.reach-new`, and [`StagedFolder::commit`]
//! swaps it in with one atomic exchange (Linux `renameat2` with
//! `RENAME_EXCHANGE`; elsewhere, or where the file system refuses it: the
//! old folder renamed aside, the new one renamed in). What the old folder
//! held beyond the command's own outputs (other results, such as
//! `results/calibrated/`, or a user's files) is then moved across; the old
//! outputs are removed. A failure before the exchange leaves the target as
//! it was and removes the staging folder; a kill leaves it too, and the next
//! command staging the same target finishes what the killed one began
//! ([`recover_stale`]).

use std::path::{Path, PathBuf};

use super::atomic::OutputError;

/// The suffix of every staging folder.
pub const STAGING_SUFFIX: &str = ".reach-new";

/// A folder being built to replace `target` as a whole.
pub struct StagedFolder {
    target: PathBuf,
    staging: HiddenFolder,
    /// The names the command writes: the old folder's entries of these
    /// names are replaced, every other entry is kept.
    owned: Vec<String>,
}

fn err(dir: &Path, source: std::io::Error) -> OutputError {
    OutputError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    }
}

/// The prefix of the staging folders of `target`: `.NAME.`.
fn prefix_of(target: &Path) -> Result<String, OutputError> {
    let name = target
        .file_name()
        .ok_or_else(|| OutputError::NotAFilePath(target.to_path_buf()))?;
    Ok(format!(".{}.", name.to_string_lossy()))
}

fn parent_of(target: &Path) -> PathBuf {
    match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Moves every entry of `from` that `to` lacks and that is not one of
/// `owned` into `to`.
fn carry_over(from: &Path, to: &Path, owned: &[String]) -> Result<(), OutputError> {
    let entries = std::fs::read_dir(from).map_err(|e| err(from, e))?;
    for e in entries.flatten() {
        let name = e.file_name();
        let name_s = name.to_string_lossy();
        if owned.iter().any(|o| *o == name_s) {
            continue;
        }
        let dest = to.join(&name);
        if std::fs::symlink_metadata(&dest).is_err() {
            std::fs::rename(e.path(), &dest).map_err(|source| OutputError::Rename {
                path: dest.clone(),
                source,
            })?;
        }
    }
    Ok(())
}

/// Finishes what a killed command began on `target`: for each staging
/// folder of `target` whose process no longer runs, the entries `target`
/// lacks that are not among `owned` (moved there during a swap the kill
/// interrupted) are moved back, and the folder is removed. Returns the
/// folders recovered.
pub fn recover_stale(target: &Path, owned: &[String]) -> Vec<PathBuf> {
    let Ok(prefix) = prefix_of(target) else {
        return Vec::new();
    };
    let mut done = Vec::new();
    for path in stale_folders(&parent_of(target), &prefix) {
        if target.is_dir() && carry_over(&path, target, owned).is_err() {
            continue;
        }
        if std::fs::remove_dir_all(&path).is_ok() {
            done.push(path);
        }
    }
    done
}

/// The folders in `parent` named `PREFIX` + `PID.XXXXXXXX` +
/// [`STAGING_SUFFIX`] whose process no longer runs (never this one's): what
/// killed commands left of their staging folders and file sets.
pub(super) fn stale_folders(parent: &Path, prefix: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let pid = name
                .strip_prefix(prefix)
                .and_then(|r| r.strip_suffix(STAGING_SUFFIX))
                .and_then(|rest| rest.split('.').next()?.parse::<u32>().ok());
            let dead = pid.is_some_and(|p| p != std::process::id() && !super::cleanup::running(p));
            dead && e.file_type().is_ok_and(|t| t.is_dir())
        })
        .map(|e| e.path())
        .collect()
}

/// A hidden folder that a set of files is completed in (a staging folder,
/// a file set's): registered for the signal handlers from its creation, and
/// removed when dropped unless [`HiddenFolder::release`]d.
pub(super) struct HiddenFolder(Option<PathBuf>);

impl HiddenFolder {
    /// Makes `parent/PREFIX` + `PID.XXXXXXXX` + [`STAGING_SUFFIX`], the
    /// name [`stale_folders`] recognises.
    ///
    /// # Errors
    ///
    /// [`OutputError::CreateDir`] naming `parent`.
    pub(super) fn create(parent: &Path, prefix: &str) -> Result<HiddenFolder, OutputError> {
        let dir = tempfile::Builder::new()
            .prefix(&format!("{prefix}{}.", std::process::id()))
            .suffix(STAGING_SUFFIX)
            .rand_bytes(8)
            .tempdir_in(parent)
            .map_err(|e| err(parent, e))?
            .keep();
        super::cleanup::register_dir(&dir);
        Ok(HiddenFolder(Some(dir)))
    }

    /// The folder.
    ///
    /// # Panics
    ///
    /// Never: the folder is there until [`HiddenFolder::release`].
    pub(super) fn path(&self) -> &Path {
        self.0
            .as_deref()
            .expect("staging folder present until commit")
    }

    /// The folder, from now on neither removed on drop nor by the signal
    /// handlers.
    pub(super) fn release(mut self) -> PathBuf {
        let dir = self.0.take().expect("staging folder present until commit");
        super::cleanup::unregister_dir(&dir);
        dir
    }
}

impl Drop for HiddenFolder {
    /// Removes a folder that will not be committed (and forgets it for the
    /// signal handlers).
    fn drop(&mut self) {
        if let Some(dir) = self.0.take() {
            super::cleanup::unregister_dir(&dir);
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}

impl StagedFolder {
    /// Starts a new set of files for `target` (whose parent must exist),
    /// whose names are among `owned`; first finishes what a killed command
    /// left of a swap of `target` ([`recover_stale`]).
    ///
    /// # Errors
    ///
    /// [`OutputError::NotRegular`] when `target` exists and is not a folder
    /// (a link among them), [`OutputError::CreateDir`] when the staging
    /// folder cannot be made.
    pub fn create(target: &Path, owned: Vec<String>) -> Result<StagedFolder, OutputError> {
        recover_stale(target, &owned);
        if let Ok(meta) = std::fs::symlink_metadata(target) {
            if !meta.file_type().is_dir() {
                return Err(OutputError::NotRegular {
                    path: target.to_path_buf(),
                    kind: if meta.file_type().is_symlink() {
                        "a symbolic link"
                    } else {
                        "not a folder"
                    },
                });
            }
        }
        let staging = HiddenFolder::create(&parent_of(target), &prefix_of(target)?)?;
        Ok(StagedFolder {
            target: target.to_path_buf(),
            staging,
            owned,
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
    /// the owned names and that the new set lacks are kept.
    ///
    /// # Errors
    ///
    /// [`OutputError::Rename`] when the swap fails (the target is then as
    /// it was) or an entry cannot be moved across.
    pub fn commit(self) -> Result<(), OutputError> {
        // From here a signal must not remove the staging path: after the
        // exchange it holds the old folder and what it kept.
        let staging = self.staging.release();
        let rename_err = |source| OutputError::Rename {
            path: self.target.clone(),
            source,
        };
        if std::fs::symlink_metadata(&self.target).is_err() {
            return std::fs::rename(&staging, &self.target).map_err(|e| {
                let _ = std::fs::remove_dir_all(&staging);
                rename_err(e)
            });
        }
        let old = match exchange(&staging, &self.target) {
            Ok(()) => staging,
            Err(_) => {
                // No atomic exchange here: aside, then in.
                let aside = staging.with_extension("old");
                std::fs::rename(&self.target, &aside).map_err(|e| {
                    let _ = std::fs::remove_dir_all(&staging);
                    rename_err(e)
                })?;
                if let Err(e) = std::fs::rename(&staging, &self.target) {
                    let _ = std::fs::rename(&aside, &self.target);
                    let _ = std::fs::remove_dir_all(&staging);
                    return Err(rename_err(e));
                }
                aside
            }
        };
        carry_over(&old, &self.target, &self.owned)?;
        std::fs::remove_dir_all(&old).map_err(|e| err(&old, e))?;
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
mod tests {
    use super::*;
    use crate::io::testing::names;

    #[test]
    fn a_new_set_replaces_the_old_and_keeps_what_is_not_its_own() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("results");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("pd.csv"), "old").unwrap();
        std::fs::write(target.join("pd_rigid.csv"), "old").unwrap();
        std::fs::create_dir(target.join("calibrated")).unwrap();
        std::fs::write(target.join("calibrated/keep"), "x").unwrap();
        let owned: Vec<String> = ["pd.csv", "pd_rigid.csv"].map(String::from).to_vec();
        let staged = StagedFolder::create(&target, owned).unwrap();
        std::fs::write(staged.path().join("pd.csv"), "new").unwrap();
        // Until the commit the old set stands.
        assert_eq!(
            std::fs::read_to_string(target.join("pd.csv")).unwrap(),
            "old"
        );
        staged.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(target.join("pd.csv")).unwrap(),
            "new"
        );
        // The old rigid series is gone (not part of the new set); the
        // calibrated folder stayed.
        assert_eq!(names(&target), vec!["calibrated", "pd.csv"]);
        assert!(target.join("calibrated/keep").exists());
        assert_eq!(names(root.path()), vec!["results"]);
    }

    #[test]
    fn a_dropped_set_leaves_the_old_and_no_trace() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("new");
        {
            let staged = StagedFolder::create(&target, Vec::new()).unwrap();
            std::fs::write(staged.path().join("a"), "x").unwrap();
        }
        assert!(names(root.path()).is_empty());
        // A link as the target is refused.
        std::os::unix::fs::symlink(root.path(), &target).unwrap();
        assert!(matches!(
            StagedFolder::create(&target, Vec::new()),
            Err(OutputError::NotRegular { .. })
        ));
    }

    #[test]
    fn a_swap_cut_off_by_a_kill_is_finished_by_the_next_command() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("results");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("pd.csv"), "new").unwrap();
        // What a kill just after the exchange leaves: the old folder, with
        // a foreign folder not yet moved across, under a dead process's id.
        let stale = root.path().join(".results.4000000000.abcdefgh.reach-new");
        std::fs::create_dir_all(stale.join("calibrated")).unwrap();
        std::fs::write(stale.join("pd.csv"), "old").unwrap();
        let owned = vec!["pd.csv".to_string()];
        assert_eq!(recover_stale(&target, &owned), vec![stale.clone()]);
        assert_eq!(names(&target), vec!["calibrated", "pd.csv"]);
        assert_eq!(
            std::fs::read_to_string(target.join("pd.csv")).unwrap(),
            "new"
        );
        assert!(!stale.exists());
    }
}
