//! Reading the files a user names (a configuration, a sweep
//! specification, a model file) within a size cap, so that a device or a
//! pipe without end, or a runaway file, is refused before it fills the
//! memory.

use std::io::Read;
use std::path::Path;

use super::ConfigError;

/// The most bytes a configuration file (`--config`, a sweep's `base.file`)
/// or a sweep specification may hold: 16 MiB, a thousand times the largest
/// written by hand, so that `--config /dev/zero` or a runaway generator is
/// refused before it fills the memory (the TOML tree takes several times
/// its text).
pub const MAX_CONFIG_BYTES: u64 = 16 << 20;

/// How long an input that is a named FIFO may wait for its first bytes (s):
/// a FIFO no process writes is refused after this instead of blocking the
/// command forever (a shell's anonymous pipe, `--config <(...)`, always has
/// had a writer, and is read however slow).
pub const FIFO_WAIT_S: i64 = 5;

/// The file system of anonymous pipes (Linux's `PIPEFS_MAGIC`).
const PIPEFS_MAGIC: i64 = 0x5049_5045;

/// Opens an input file the user names, never blocking: a regular file as
/// it is; a named FIFO opened without waiting for a writer, then given
/// [`FIFO_WAIT_S`] for its first bytes or end; a shell's pipe as it is; a
/// device, a socket or a folder refused by its kind before it is opened (a
/// terminal or a tape would block, `/dev/zero` never ends).
///
/// # Errors
///
/// [`std::io::ErrorKind::InvalidInput`] naming the kind refused, or the
/// FIFO without a writer; the system's error opening it.
pub fn open_input(path: &Path) -> std::io::Result<std::fs::File> {
    use rustix::fs::{fcntl_getfl, fcntl_setfl, FileType, Mode, OFlags};
    let refuse = |what: &str| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{what}, not a file to read"),
        )
    };
    // The kind, followed through links, before opening: opening a FIFO or
    // a terminal may itself block.
    let kind = FileType::from_raw_mode(rustix::fs::stat(path)?.st_mode);
    match kind {
        FileType::RegularFile | FileType::Fifo => {}
        FileType::Directory => return Err(refuse("a folder")),
        FileType::CharacterDevice | FileType::BlockDevice => return Err(refuse("a device")),
        FileType::Socket => return Err(refuse("a socket")),
        _ => return Err(refuse("not a regular file")),
    }
    let flags = OFlags::RDONLY | OFlags::NONBLOCK | OFlags::CLOEXEC | OFlags::NOCTTY;
    let fd = rustix::fs::open(path, flags, Mode::empty())?;
    // Checked again on what was opened: the name may have changed since.
    let kind = FileType::from_raw_mode(rustix::fs::fstat(&fd)?.st_mode);
    // A shell's pipe (`<(...)`, `cmd | reach ... /dev/stdin`) has had its
    // writer from the start: it is read as it comes, however slow. Only a
    // named FIFO may have none.
    let anonymous =
        rustix::fs::fstatfs(&fd).is_ok_and(|s| i128::from(s.f_type) == i128::from(PIPEFS_MAGIC));
    if kind == FileType::Fifo && !anonymous {
        let mut polled = [rustix::event::PollFd::new(
            &fd,
            rustix::event::PollFlags::IN,
        )];
        let wait = rustix::event::Timespec {
            tv_sec: FIFO_WAIT_S,
            tv_nsec: 0,
        };
        if rustix::event::poll(&mut polled, Some(&wait))? == 0 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "a named FIFO that gave nothing to read within {FIFO_WAIT_S} s (does a \
                     process write to it?)"
                ),
            ));
        }
    } else if !matches!(kind, FileType::RegularFile | FileType::Fifo) {
        return Err(refuse("not a regular file"));
    }
    // Reads block again as a file's do (a pipe's writer may be slower).
    fcntl_setfl(&fd, fcntl_getfl(&fd)? - OFlags::NONBLOCK)?;
    Ok(std::fs::File::from(fd))
}

/// The text of the file at `path`, refused if it holds more than `cap`
/// bytes (`what` names the kind of file in that error): at most `cap + 1`
/// bytes are read, so that a device or a pipe without end (`/dev/zero`) is
/// refused as soon as it passes the cap, and a pipe or a device within the
/// cap reads as a file does. Every input file the user names is read
/// through this.
///
/// # Errors
///
/// The file's own read error; [`std::io::ErrorKind::InvalidData`] for text
/// over the cap or not UTF-8.
pub fn read_capped(path: &Path, cap: u64, what: &str) -> std::io::Result<String> {
    let mut bytes = Vec::new();
    open_input(path)?
        .take(cap.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "more than {cap} bytes ({} MiB), the most {what} may hold",
                cap >> 20
            ),
        ));
    }
    String::from_utf8(bytes)
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"))
}

/// A configuration file's text, to [`MAX_CONFIG_BYTES`].
///
/// # Errors
///
/// [`ConfigError::Read`] naming the file.
pub(super) fn read_config(path: &Path) -> Result<String, ConfigError> {
    read_capped(path, MAX_CONFIG_BYTES, "a configuration file").map_err(|source| {
        ConfigError::Read {
            path: path.to_path_buf(),
            source,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_are_read_to_their_cap() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f");
        std::fs::write(&p, "12345").unwrap();
        assert_eq!(read_capped(&p, 5, "a file").unwrap(), "12345");
        let e = read_capped(&p, 4, "a test file").unwrap_err();
        assert!(
            e.to_string().contains("the most a test file may hold"),
            "{e}"
        );
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        assert!(read_capped(&p, 5, "a file").is_err());
        // A device is refused by its kind, before it is read at all.
        let zero = read_capped(Path::new("/dev/zero"), 1 << 20, "a file").unwrap_err();
        assert!(zero.to_string().contains("a device"), "{zero}");
        // A pipe past the cap is refused once it passes it.
        let (r, w) = rustix::pipe::pipe().unwrap();
        let writer = std::thread::spawn(move || {
            let mut w = std::fs::File::from(w);
            let _ = std::io::Write::write_all(&mut w, &[b'#'; 4096]);
        });
        let path = format!("/proc/self/fd/{}", std::os::fd::AsRawFd::as_raw_fd(&r));
        let over = read_capped(Path::new(&path), 1000, "a file").unwrap_err();
        assert!(over.to_string().contains("more than 1000 bytes"), "{over}");
        drop(r);
        writer.join().unwrap();
    }
}
