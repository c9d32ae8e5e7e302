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
    crate::io::kinds::open_input(path)?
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
        let zero = read_capped(Path::new("/dev/zero"), 1 << 20, "a file").unwrap_err();
        assert!(
            zero.to_string().contains("more than 1048576 bytes"),
            "{zero}"
        );
    }
}
