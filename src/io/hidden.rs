//! The hidden folders a set of files is completed in (a staging folder
//! beside a target, a file set's inside a shared folder),
//! `PREFIX` + `PID.XXXXXXXX` + [`STAGING_SUFFIX`]: each is locked as live
//! by its maker ([`super::cleanup::hold`]) for as long as it is being
//! written, so that another command removes only what a killed one left
//! ([`stale_folders`]).

use std::fs::File;
use std::path::{Path, PathBuf};

use super::kinds::OutputError;

/// The suffix of every staging folder.
pub const STAGING_SUFFIX: &str = ".reach-new";

/// Whether `rest` (a hidden folder's name without its prefix) is exactly
/// `PID.XXXXXXXX` + [`STAGING_SUFFIX`]: a target `out` never claims
/// `out.5000`'s folders (`.out.5000.PID.XXXXXXXX.reach-new`).
fn is_staging_rest(rest: &str) -> bool {
    let Some(core) = rest.strip_suffix(STAGING_SUFFIX) else {
        return false;
    };
    let Some((pid, random)) = core.split_once('.') else {
        return false;
    };
    !pid.is_empty()
        && pid.bytes().all(|b| b.is_ascii_digit())
        && random.len() == 8
        && !random.contains('.')
}

/// The folders in `parent` named exactly `PREFIX` + `PID.XXXXXXXX` +
/// [`STAGING_SUFFIX`] that no live process holds
/// ([`super::cleanup::abandoned`]; never a link): what killed commands left
/// of their staging folders and file sets. Whether the process of that id
/// runs decides nothing: an id may belong to another PID namespace or
/// host.
pub(crate) fn stale_folders(parent: &Path, prefix: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_prefix(prefix).is_some_and(is_staging_rest)
                && e.file_type().is_ok_and(|t| t.is_dir())
                && super::cleanup::abandoned(&e.path()).is_some()
        })
        .map(|e| e.path())
        .collect()
}

/// Makes the empty marker file `path` (never through a link: `O_NOFOLLOW`),
/// or leaves the one there.
///
/// # Errors
///
/// The system's error, for a link or another kind of object at `path` too.
pub(crate) fn create_marker(path: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::OpenOptionsExt;
    let flags = rustix::fs::OFlags::NOFOLLOW | rustix::fs::OFlags::CLOEXEC;
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .custom_flags(flags.bits() as i32)
        .open(path)?;
    if file.metadata()?.is_file() {
        Ok(())
    } else {
        Err(std::io::Error::from(std::io::ErrorKind::AlreadyExists))
    }
}

/// A hidden folder that a set of files is completed in (a staging folder,
/// a file set's): locked as live ([`super::cleanup::hold`]) and registered
/// for the signal handlers from its creation, and removed when dropped
/// unless [`HiddenFolder::release`]d.
pub(crate) struct HiddenFolder {
    dir: Option<PathBuf>,
    _held: Option<File>,
}

impl HiddenFolder {
    /// Makes `parent/PREFIX` + `PID.XXXXXXXX` + [`STAGING_SUFFIX`], the
    /// name [`stale_folders`] recognises.
    ///
    /// # Errors
    ///
    /// [`OutputError::CreateDir`] naming `parent`.
    pub(crate) fn create(parent: &Path, prefix: &str) -> Result<HiddenFolder, OutputError> {
        super::cleanup::guarded(|| loop {
            let dir = tempfile::Builder::new()
                .prefix(&format!("{prefix}{}.", std::process::id()))
                .suffix(STAGING_SUFFIX)
                .rand_bytes(8)
                .tempdir_in(parent)
                .map_err(|e| OutputError::create_dir(parent, e))?
                .keep();
            let opened = super::cleanup::open_nofollow(&dir);
            let held = opened.and_then(|f| super::cleanup::hold(&f).map(|h| (f, h)));
            match held {
                Ok((file, true)) => {
                    super::cleanup::register_dir(&dir);
                    return Ok(HiddenFolder {
                        dir: Some(dir),
                        _held: Some(file),
                    });
                }
                // Another command's clean-up took it for abandoned in the
                // instant before the lock: it is made again.
                Ok((_, false)) => {
                    let _ = super::cleanup::remove_marked_last(&dir);
                }
                Err(e) => {
                    let _ = super::cleanup::remove_marked_last(&dir);
                    return Err(OutputError::create_dir(parent, e));
                }
            }
        })
    }

    /// The folder.
    ///
    /// # Panics
    ///
    /// Never: the folder is there until [`HiddenFolder::release`].
    pub(crate) fn path(&self) -> &Path {
        self.dir
            .as_deref()
            .expect("staging folder present until commit")
    }

    /// The folder, from now on neither removed on drop nor by the signal
    /// handlers.
    pub(crate) fn release(mut self) -> PathBuf {
        let dir = self
            .dir
            .take()
            .expect("staging folder present until commit");
        super::cleanup::unregister_dir(&dir);
        dir
    }
}

impl Drop for HiddenFolder {
    /// Removes a folder that will not be committed (and forgets it for the
    /// signal handlers).
    fn drop(&mut self) {
        if let Some(dir) = self.dir.take() {
            super::cleanup::guarded(|| {
                super::cleanup::unregister_dir(&dir);
                let _ = super::cleanup::remove_marked_last(&dir);
            });
        }
    }
}
