//! What an output path is, checked before anything is written: the one
//! error type of outputs ([`OutputError`]), and the checks every writer
//! shares: a file's destination must be a regular file or absent
//! ([`check_destination`]), an output folder a folder or absent, never a
//! link ([`check_folder`]).

use std::path::{Path, PathBuf};

use thiserror::Error;

/// An output that could not be written, naming the file or folder.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The path names no file (it ends in `..` or is empty).
    #[error("{} is not a file path (it ends in /, . or ..): give a file name, e.g. {}", crate::sim::param::shown(.0), crate::sim::param::shown(&.0.join("out.csv")))]
    NotAFilePath(PathBuf),
    /// The destination exists and is not a regular file (nothing was
    /// written).
    #[error("{} is {kind}, not a regular file: refusing to write over it", crate::sim::param::shown(&path))]
    NotRegular {
        /// The destination.
        path: PathBuf,
        /// What it is ("a device", "a FIFO", ...).
        kind: &'static str,
    },
    /// The temporary file could not be created in the folder.
    #[error("cannot write in {}: {source}", crate::sim::param::shown(&dir))]
    Create {
        /// The destination folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Writing, flushing or syncing the file failed.
    #[error("cannot write {}: {source}", crate::sim::param::shown(&path))]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The finished file could not be renamed into place.
    #[error("cannot create {}: {source}", crate::sim::param::shown(&path))]
    Rename {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// An output folder could not be created.
    #[error("cannot create output folder {}: {source}", crate::sim::param::shown(&dir))]
    CreateDir {
        /// The folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// An output folder exists as something else (a link among them:
    /// every command refuses a link as its output folder, or inside it).
    #[error("{} is {kind}, not a folder: refusing to write in it", crate::sim::param::shown(&path))]
    NotAFolder {
        /// The path.
        path: PathBuf,
        /// What it is.
        kind: &'static str,
    },
    /// An output folder to be replaced whole is named by `.` or `..`,
    /// which name no entry of a parent that could be swapped.
    #[error("{} names no folder by its name (it is or ends in . or ..): give the folder's name, e.g. {}", crate::sim::param::shown(.0), suggest_name(.0))]
    NoFolderName(PathBuf),
    /// The parent of a folder replaced whole is not writable: its lock and
    /// its staging folder are made there.
    #[error("{} must be writable to replace {} as a whole (its lock and staging folder are made beside it): {source}", crate::sim::param::shown(&parent), crate::sim::param::shown(&target))]
    ParentNotWritable {
        /// The folder replaced whole.
        target: PathBuf,
        /// Its parent.
        parent: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A mount point inside a folder replaced whole: its entries are
    /// carried across by renaming, which a mount point refuses.
    #[error("{} is a mount point inside {}: a folder replaced whole carries its other entries across by renaming, which a mount point refuses; unmount it or write the results elsewhere", crate::sim::param::shown(&entry), crate::sim::param::shown(&folder))]
    MountInside {
        /// The folder.
        folder: PathBuf,
        /// The mount point inside it.
        entry: PathBuf,
    },
    /// Another process is writing the output folder (its lock is held).
    #[error("{} is being written by another command ({holder}): wait for it to end, or write elsewhere", crate::sim::param::shown(&folder))]
    Busy {
        /// The folder.
        folder: PathBuf,
        /// The holder, as its lock file names it.
        holder: String,
    },
    /// The output folder is a mount point, which cannot be replaced whole.
    #[error("{} is a mount point: a folder of results is swapped in whole, which a mount point cannot be; write to a folder inside it (e.g. {})", crate::sim::param::shown(.0), crate::sim::param::shown(&.0.join("results")))]
    MountPoint(PathBuf),
    /// An output folder exists but cannot be written in.
    #[error("output folder {} is not writable: {source}", crate::sim::param::shown(&dir))]
    NotWritable {
        /// The folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// `path` spelled through its parent (`../results` for `.` in
/// `results/`), for [`OutputError::NoFolderName`].
fn suggest_name(path: &Path) -> String {
    std::fs::canonicalize(path)
        .map(|p| crate::sim::param::shown(&p).to_string())
        .unwrap_or_else(|_| "results".to_string())
}

/// The folder `path` lies in: its parent, or `.` for a bare name (where
/// `Path::parent` gives the empty path).
pub fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The longest name, in bytes, that the output machinery's own names embed
/// whole: a temporary `.NAME.PID.XXXXXXXX.reach-tmp`, a staging folder
/// `.NAME.PID.XXXXXXXX.reach-new` and a lock `.NAME.reach-lock` add at
/// most 34 bytes to it, well inside `NAME_MAX` (255 bytes on Linux).
pub const EMBEDDED_NAME_BYTES: usize = 128;

/// `name` as the machinery's names embed it: whole when at most
/// [`EMBEDDED_NAME_BYTES`] long; else its first 100 bytes (cut at a
/// character) and `~` and a 64-bit FNV-1a hash of the whole name in hex.
/// A final name that fits `NAME_MAX` thus never fails for its temporary's
/// name only after the work, and the form is the same in every process,
/// as the staging folders' recovery and the locks need.
pub fn embedded_name(name: &str) -> std::borrow::Cow<'_, str> {
    if name.len() <= EMBEDDED_NAME_BYTES {
        return name.into();
    }
    let mut cut = 100;
    while !name.is_char_boundary(cut) {
        cut -= 1;
    }
    let hash = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{}~{hash:016x}", &name[..cut]).into()
}

impl OutputError {
    /// [`OutputError::CreateDir`] naming `dir`.
    pub(crate) fn create_dir(dir: &Path, source: std::io::Error) -> OutputError {
        OutputError::CreateDir {
            dir: dir.to_path_buf(),
            source,
        }
    }
}

/// The name of a folder to be replaced whole, as its parent lists it.
/// `.`, `..` and a path ending in `/.` or `/..` name none (Rust's
/// `file_name` reads `out/.` as `out`, whose swap the kernel then refuses
/// only after the work).
///
/// # Errors
///
/// [`OutputError::NoFolderName`].
pub fn folder_name(target: &Path) -> Result<&std::ffi::OsStr, OutputError> {
    use std::os::unix::ffi::OsStrExt;
    let bytes = target.as_os_str().as_bytes();
    let trimmed = bytes.strip_suffix(b"/").unwrap_or(bytes);
    let dotted = trimmed == b"."
        || trimmed == b".."
        || trimmed.ends_with(b"/.")
        || trimmed.ends_with(b"/..");
    match target.file_name() {
        Some(name) if !dotted => Ok(name),
        _ => Err(OutputError::NoFolderName(target.to_path_buf())),
    }
}

/// Checks that `path`, if it exists, is a regular file (not followed if it
/// is a symbolic link).
///
/// # Errors
///
/// [`OutputError::NotRegular`] naming what it is.
pub fn check_destination(path: &Path) -> Result<(), OutputError> {
    use std::os::unix::ffi::OsStrExt;
    // `newdir/` names a folder, never a file (the rename would fail only
    // after the work).
    if path.as_os_str().as_bytes().ends_with(b"/") {
        return Err(OutputError::NotAFilePath(path.to_path_buf()));
    }
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return Ok(());
    };
    let t = meta.file_type();
    if t.is_file() {
        return Ok(());
    }
    use std::os::unix::fs::FileTypeExt;
    let kind = if t.is_symlink() {
        "a symbolic link"
    } else if t.is_dir() {
        "a folder"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    };
    Err(OutputError::NotRegular {
        path: path.to_path_buf(),
        kind,
    })
}

/// Checks that `path`, where it exists, is a folder and not a link (a
/// planted link would lead the command's files elsewhere).
///
/// # Errors
///
/// [`OutputError::NotRegular`] naming what it is.
pub fn check_folder(path: &Path) -> Result<(), OutputError> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if !m.file_type().is_dir() => Err(OutputError::NotAFolder {
            path: path.to_path_buf(),
            kind: if m.file_type().is_symlink() {
                "a symbolic link (give the folder it leads to)"
            } else {
                "a file"
            },
        }),
        _ => Ok(()),
    }
}
