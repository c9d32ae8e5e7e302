//! A set of files written into a folder that other files share (a time
//! series' own folder, the current folder), where swapping the whole folder
//! ([`super::StagedFolder`]) would move files that are not the command's:
//! every file of the set is completed in a hidden folder inside the target,
//! `.reach-set.PID.XXXXXXXX.reach-new`, and only when all of them are
//! complete are they renamed into place, one rename each. A failure while
//! the set is being made (a full disk, a figure that cannot be drawn) leaves
//! every old file as it was and no new one; only a kill during the final
//! renames (a few system calls) can leave part of the set new. A killed
//! command's hidden folder is removed by the next set made in that folder.

use std::path::{Path, PathBuf};

use super::hidden::{stale_folders, HiddenFolder};
use super::kinds::{check_destination, OutputError};

/// The prefix of every file set's hidden folder.
const PREFIX: &str = ".reach-set.";

// The file every set's hidden folder holds from its making: a folder of a
// set's name without it is not this machinery's (a user's), and is left
// alone unless empty.
use super::cleanup::SET_MARKER as MARKER;

/// A set of files being completed before they replace their namesakes in
/// a folder.
pub struct FileSet {
    dir: PathBuf,
    staging: HiddenFolder,
}

/// Removes the hidden folders of file sets in `dir` that no live process
/// holds; returns them.
fn remove_stale_sets(dir: &Path) -> Vec<PathBuf> {
    stale_folders(dir, PREFIX)
        .into_iter()
        .filter(|p| {
            let marked = std::fs::symlink_metadata(p.join(MARKER)).is_ok_and(|m| m.is_file());
            super::cleanup::guarded(|| {
                if marked {
                    super::cleanup::remove_marked_last(p)
                } else {
                    std::fs::remove_dir(p)
                }
            })
            .is_ok()
        })
        .collect()
}

impl FileSet {
    /// Starts a set of files for the folder `dir` (which must exist), first
    /// removing what killed commands left of theirs.
    ///
    /// # Errors
    ///
    /// [`OutputError::CreateDir`] when the hidden folder cannot be made.
    pub fn create(dir: &Path) -> Result<FileSet, OutputError> {
        remove_stale_sets(dir);
        // Made and marked with no signal's clean-up in between.
        let staging = super::cleanup::guarded(|| {
            let staging = HiddenFolder::create(dir, PREFIX)?;
            super::hidden::create_marker(&staging.path().join(MARKER))
                .map_err(|e| OutputError::create_dir(staging.path(), e))?;
            Ok::<_, OutputError>(staging)
        })?;
        Ok(FileSet {
            dir: dir.to_path_buf(),
            staging,
        })
    }

    /// The hidden folder to write the set in.
    ///
    /// # Panics
    ///
    /// Never: the folder is there until [`FileSet::commit`].
    pub fn path(&self) -> &Path {
        self.staging.path()
    }

    /// Renames every file of the set into the target folder, in name order,
    /// and returns their final paths.
    ///
    /// # Errors
    ///
    /// [`OutputError::NotRegular`] when a destination has become something
    /// other than a regular file (checked for every file before any is
    /// renamed), [`OutputError::Rename`] when a rename fails.
    pub fn commit(self) -> Result<Vec<PathBuf>, OutputError> {
        // No signal's clean-up runs between the renames.
        super::cleanup::guarded(|| self.rename_in())
    }

    fn rename_in(self) -> Result<Vec<PathBuf>, OutputError> {
        let staging = self.path().to_path_buf();
        let read_err = |source| OutputError::CreateDir {
            dir: staging.clone(),
            source,
        };
        let mut names: Vec<_> = std::fs::read_dir(&staging)
            .map_err(read_err)?
            .map(|e| e.map(|e| e.file_name()))
            .collect::<Result<_, _>>()
            .map_err(read_err)?;
        names.retain(|n| n != MARKER);
        names.sort();
        // Two sets renamed into one folder at once (two plots of one run)
        // never interleave: each set's renames hold the folder's own
        // `flock`, waiting for it up to 2 s (renames take microseconds; a
        // folder another holds that long, such as a live command's hidden
        // folder given as the output, is refused rather than waited on).
        let refused = |source: std::io::Error| OutputError::Rename {
            path: self.dir.clone(),
            source,
        };
        let folder = std::fs::File::open(&self.dir).map_err(refused)?;
        let locked = (0..2000).any(|i| {
            if i > 0 {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            rustix::fs::flock(
                &folder,
                rustix::fs::FlockOperation::NonBlockingLockExclusive,
            )
            .is_ok()
        });
        if !locked {
            return Err(refused(std::io::Error::from(
                std::io::ErrorKind::WouldBlock,
            )));
        }
        let finals: Vec<PathBuf> = names.iter().map(|n| self.dir.join(n)).collect();
        for f in &finals {
            check_destination(f)?;
        }
        for (n, f) in names.iter().zip(&finals) {
            std::fs::rename(staging.join(n), f).map_err(|source| OutputError::Rename {
                path: f.clone(),
                source,
            })?;
        }
        Ok(finals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::testing::names;

    #[test]
    fn a_set_replaces_its_namesakes_only_when_committed() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.png"), "old").unwrap();
        std::fs::write(dir.path().join("series.csv"), "input").unwrap();
        let set = FileSet::create(dir.path()).unwrap();
        std::fs::write(set.path().join("a.png"), "new").unwrap();
        std::fs::write(set.path().join("b.png"), "new").unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.path().join("a.png")).unwrap(),
            "old"
        );
        let finals = set.commit().unwrap();
        assert_eq!(
            finals,
            vec![dir.path().join("a.png"), dir.path().join("b.png")]
        );
        assert_eq!(names(dir.path()), vec!["a.png", "b.png", "series.csv"]);
        assert_eq!(
            std::fs::read_to_string(dir.path().join("a.png")).unwrap(),
            "new"
        );
    }

    #[test]
    fn a_dropped_set_changes_nothing_and_a_killed_one_is_removed_later() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.png"), "old").unwrap();
        {
            let set = FileSet::create(dir.path()).unwrap();
            std::fs::write(set.path().join("a.png"), "new").unwrap();
        }
        assert_eq!(names(dir.path()), vec!["a.png"]);
        assert_eq!(
            std::fs::read_to_string(dir.path().join("a.png")).unwrap(),
            "old"
        );
        let stale = dir.path().join(".reach-set.4000000000.abcdefgh.reach-new");
        std::fs::create_dir(&stale).unwrap();
        std::fs::write(stale.join(MARKER), "").unwrap();
        std::fs::write(stale.join("a.png"), "half").unwrap();
        // A live set, of a process whose id means nothing here (another
        // PID namespace): its lock keeps it.
        let live = dir.path().join(".reach-set.4000000001.abcdefgh.reach-new");
        std::fs::create_dir(&live).unwrap();
        let held = std::fs::File::open(&live).unwrap();
        assert!(crate::io::cleanup::hold(&held).unwrap());
        drop(FileSet::create(dir.path()).unwrap());
        assert_eq!(
            names(dir.path()),
            vec![".reach-set.4000000001.abcdefgh.reach-new", "a.png"]
        );
        drop(held);
        drop(FileSet::create(dir.path()).unwrap());
        assert_eq!(names(dir.path()), vec!["a.png"]);
    }

    #[test]
    fn a_destination_that_is_not_a_regular_file_stops_the_whole_set() {
        let dir = tempfile::tempdir().unwrap();
        std::os::unix::fs::symlink("/dev/null", dir.path().join("b.png")).unwrap();
        let set = FileSet::create(dir.path()).unwrap();
        std::fs::write(set.path().join("a.png"), "new").unwrap();
        std::fs::write(set.path().join("b.png"), "new").unwrap();
        assert!(matches!(set.commit(), Err(OutputError::NotRegular { .. })));
        assert_eq!(names(dir.path()), vec!["b.png"]);
    }
}
