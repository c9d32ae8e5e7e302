//! What a command leaves behind when it is interrupted: nothing. Every
//! temporary output file registers here while it exists; on SIGINT, SIGTERM
//! or SIGHUP ([`install_signal_handlers`]) the registered files are removed
//! and the process exits with status 128 + the signal (130, 143, 129). A
//! temporary left by a process that was killed outright (SIGKILL, a power
//! cut) carries that process's id in its name, and the next command that
//! writes in its folder removes it ([`remove_stale`]).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, Once};

/// The suffix of every temporary output file: how this module knows the
/// temporaries it may remove (made by [`super::atomic`]).
pub const TEMP_SUFFIX: &str = ".reach-tmp";

static LIVE: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());
static LIVE_DIRS: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());

fn live_dirs() -> std::sync::MutexGuard<'static, BTreeSet<PathBuf>> {
    LIVE_DIRS.lock().unwrap_or_else(|e| e.into_inner())
}

/// Records a staging folder of this process, to be removed on a signal.
pub fn register_dir(path: &Path) {
    live_dirs().insert(path.to_path_buf());
}

/// Forgets a staging folder (swapped in, or removed).
pub fn unregister_dir(path: &Path) {
    live_dirs().remove(path);
}

fn live() -> std::sync::MutexGuard<'static, BTreeSet<PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Records a temporary file of this process, to be removed on a signal.
pub fn register(path: &Path) {
    live().insert(path.to_path_buf());
}

/// Forgets a temporary (it was renamed into place or removed).
pub fn unregister(path: &Path) {
    live().remove(path);
}

/// The temporaries of this process that exist now.
pub fn registered() -> Vec<PathBuf> {
    live().iter().cloned().collect()
}

/// Removes every registered temporary and staging folder (what a signal
/// does before exiting).
pub fn remove_registered() {
    for p in std::mem::take(&mut *live()) {
        let _ = std::fs::remove_file(p);
    }
    for d in std::mem::take(&mut *live_dirs()) {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Installs, once per process, a thread that on SIGINT, SIGTERM or SIGHUP
/// removes the registered temporaries and exits with status 128 + the
/// signal. Without it the default action (termination) would leave them.
///
/// # Errors
///
/// When the signal handlers cannot be registered.
pub fn install_signal_handlers() -> std::io::Result<()> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        match signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
            Ok(mut signals) => {
                std::thread::spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        remove_registered();
                        std::process::exit(128 + sig);
                    }
                });
            }
            Err(e) => result = Err(e),
        }
    });
    result
}

/// The process id in a temporary's name, `.NAME.PID.RANDOM.reach-tmp`.
fn owner(name: &str) -> Option<u32> {
    let stem = name.strip_prefix('.')?.strip_suffix(TEMP_SUFFIX)?;
    let mut parts = stem.rsplitn(3, '.');
    let _random = parts.next()?;
    parts.next()?.parse().ok()
}

/// Whether a process with this id is running (Linux: /proc/PID exists).
pub(crate) fn running(pid: u32) -> bool {
    Path::new("/proc").join(pid.to_string()).exists()
}

/// Removes the temporaries in `dir` left by processes that no longer run
/// (killed before they could clean up). Only regular files of this naming
/// scheme are touched; a temporary of a running process is left alone.
/// Returns the files removed.
pub fn remove_stale(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name.to_str().and_then(owner) else {
            continue;
        };
        let is_file = e.file_type().is_ok_and(|t| t.is_file());
        if is_file && pid != std::process::id() && !running(pid) {
            let p = e.path();
            if std::fs::remove_file(&p).is_ok() {
                removed.push(p);
            }
        }
    }
    removed
}

/// [`remove_stale`], once per folder per process (every output calls it,
/// so that a command cleans the folders it writes in).
pub fn remove_stale_once(dir: &Path) {
    static CLEANED: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());
    let key = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let first = CLEANED
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(key);
    if first {
        remove_stale(dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn owners_are_read_from_the_names() {
        assert_eq!(owner(".pd.csv.1234.Ab3dEf9h.reach-tmp"), Some(1234));
        assert_eq!(owner(".probe.77.zzzzzzzz.reach-tmp"), Some(77));
        assert_eq!(owner("pd.csv"), None);
        assert_eq!(owner(".pd.csv.x.Ab3dEf9h.reach-tmp"), None);
        assert_eq!(owner(".pd.csv.tmp-12"), None);
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        // No process has id 4000000000 (above Linux's limit).
        let dead = dir.path().join(".a.csv.4000000000.abcdefgh.reach-tmp");
        let mine = dir
            .path()
            .join(format!(".a.csv.{}.abcdefgh.reach-tmp", std::process::id()));
        let other = dir.path().join("a.csv");
        for p in [&dead, &mine, &other] {
            std::fs::write(p, b"x").unwrap();
        }
        // A folder of the same name is not touched.
        let folder = dir.path().join(".b.4000000000.abcdefgh.reach-tmp");
        std::fs::create_dir(&folder).unwrap();
        assert_eq!(remove_stale(dir.path()), vec![dead.clone()]);
        assert!(!dead.exists() && mine.exists() && other.exists() && folder.exists());
    }
}
