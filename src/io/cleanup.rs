//! What a command leaves behind when it is interrupted: nothing. Every
//! temporary output file registers here while it exists; on SIGINT, SIGTERM
//! or SIGHUP ([`install_signal_handlers`]) the registered files are removed
//! and the process exits with status 128 + the signal (130, 143, 129). A
//! temporary left by a process that was killed outright (SIGKILL, a power
//! cut) carries that process's id in its name, and the next command that
//! writes in its folder removes it ([`remove_stale`]).

use std::cell::Cell;
use std::collections::BTreeSet;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, LazyLock, Mutex, Once, RwLock};

/// The suffix of every temporary output file: how this module knows the
/// temporaries it may remove (made by [`super::atomic`]).
pub const TEMP_SUFFIX: &str = ".reach-tmp";

static LIVE: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());
static LIVE_DIRS: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());

fn live_dirs() -> std::sync::MutexGuard<'static, BTreeSet<PathBuf>> {
    LIVE_DIRS.lock().unwrap_or_else(|e| e.into_inner())
}

static CREATED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The lock files this process holds shared, each with a duplicate of its
/// descriptor (the same open file, so the same `flock`): a signal removes
/// one only if this process can take it whole, i.e. it is the last holder.
static SHARED_LOCKS: Mutex<Vec<(PathBuf, std::fs::File)>> = Mutex::new(Vec::new());

fn shared_locks() -> std::sync::MutexGuard<'static, Vec<(PathBuf, std::fs::File)>> {
    SHARED_LOCKS.lock().unwrap_or_else(|e| e.into_inner())
}

/// Records a lock file held shared, with a duplicate of its descriptor.
pub fn register_shared_lock(path: &Path, file: std::fs::File) {
    shared_locks().push((path.to_path_buf(), file));
}

/// Forgets a lock file held shared (let go).
pub fn unregister_shared_lock(path: &Path) {
    shared_locks().retain(|(p, _)| p != path);
}

/// Records folders a command created for its outputs (innermost first),
/// to be removed on a signal where they are still empty.
pub fn register_created(dirs: &[PathBuf]) {
    CREATED
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .extend(dirs.iter().cloned());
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
    for (p, file) in std::mem::take(&mut *shared_locks()) {
        let flock = rustix::fs::FlockOperation::NonBlockingLockExclusive;
        if rustix::fs::flock(&file, flock).is_ok() {
            let _ = std::fs::remove_file(p);
        }
    }
    for d in std::mem::take(&mut *live_dirs()) {
        let _ = remove_marked_last(&d);
    }
    let created = std::mem::take(&mut *CREATED.lock().unwrap_or_else(|e| e.into_inner()));
    for d in created {
        let _ = std::fs::remove_dir(d);
    }
}

/// The file a staging folder holds until it is swapped in (see
/// `super::staging`).
pub(crate) const UNSWAPPED: &str = ".reach-unswapped";

/// The file an old folder carries out of its target at a swap (see
/// `super::staging`).
pub(crate) const SWAPPED_OUT: &str = ".reach-old";

/// The file a file set's hidden folder holds from its making (see
/// `super::fileset`).
pub(crate) const SET_MARKER: &str = ".reach-set-marker";

/// Removes the hidden folder `dir` and what it holds, its markers
/// ([`UNSWAPPED`], [`SWAPPED_OUT`], [`SET_MARKER`]) last: a kill part-way
/// through leaves a folder still marked, which the next command's recovery
/// knows for its own and finishes removing (`remove_dir_all` takes
/// entries in the folder's order, the marker often first, and would leave
/// an unmarked folder no recovery may touch).
///
/// # Errors
///
/// The first error removing an entry or the folder.
pub(crate) fn remove_marked_last(dir: &Path) -> std::io::Result<()> {
    const MARKERS: [&str; 3] = [UNSWAPPED, SWAPPED_OUT, SET_MARKER];
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        if MARKERS.iter().any(|m| e.file_name() == *m) {
            continue;
        }
        // A link is removed, never followed.
        if e.file_type()?.is_dir() {
            std::fs::remove_dir_all(e.path())?;
        } else {
            std::fs::remove_file(e.path())?;
        }
    }
    for m in MARKERS {
        match std::fs::remove_file(dir.join(m)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
    }
    std::fs::remove_dir(dir)
}

/// The gate between the signal thread's clean-up and every operation that
/// makes, registers, renames or removes an output: an operation holds it
/// shared ([`guarded`]); the clean-up takes it alone, so that no worker
/// thread can create a temporary after the clean-up removed the others, or
/// rename a file into a folder the clean-up is removing.
static GATE: RwLock<()> = RwLock::new(());

/// Whether SIGINT, SIGTERM or SIGHUP has arrived, set by the handler
/// itself (before the signal thread wakes): what [`hold_if_signalled`]
/// reads.
static SIGNALLED: LazyLock<Arc<AtomicBool>> = LazyLock::new(|| Arc::new(AtomicBool::new(false)));

thread_local! {
    /// How deep this thread is in [`guarded`] sections (the gate is taken
    /// once, by the outermost).
    static DEPTH: Cell<u32> = const { Cell::new(0) };
}

/// Runs `f` holding the gate shared: a signal's clean-up waits for it, and
/// once the clean-up has begun `f` never starts (the thread waits until the
/// process exits). Sections nest.
pub fn guarded<T>(f: impl FnOnce() -> T) -> T {
    if DEPTH.with(Cell::get) > 0 {
        return f();
    }
    let _gate = GATE.read().unwrap_or_else(|e| e.into_inner());
    DEPTH.with(|d| d.set(1));
    struct Reset;
    impl Drop for Reset {
        fn drop(&mut self) {
            DEPTH.with(|d| d.set(0));
        }
    }
    let _reset = Reset;
    f()
}

/// Whether SIGINT, SIGTERM or SIGHUP has arrived.
pub fn signalled() -> bool {
    SIGNALLED.load(Ordering::SeqCst)
}

/// Waits for the exit of a process whose signal has arrived, so that a
/// failure the clean-up caused (a file renamed into a folder just removed)
/// is never reported, nor its status returned, in place of the signal's.
/// Returns at once when no signal has arrived.
pub fn hold_if_signalled() {
    if signalled() {
        // The signal thread ends the process within moments; should it
        // not (it could not start), the command goes on to its own end
        // after a bound, rather than hang.
        let start = std::time::Instant::now();
        while start.elapsed() < std::time::Duration::from_secs(10) {
            std::thread::park_timeout(std::time::Duration::from_millis(100));
        }
    }
}

/// Ends the process with `code`, unless a signal has arrived: then the
/// signal thread ends it with the signal's status. The gate is held from
/// the last check to the exit, so no clean-up can begin in between.
pub fn exit(code: i32) -> ! {
    hold_if_signalled();
    let _gate = GATE.read().unwrap_or_else(|e| e.into_inner());
    if signalled() {
        drop(_gate);
        hold_if_signalled();
    }
    std::process::exit(code)
}

/// Installs, once per process, the handlers of SIGINT, SIGTERM and SIGHUP:
/// the handler only records the signal; a thread then waits for every
/// output operation in progress ([`guarded`]), removes the registered
/// temporaries and hidden folders, and exits with status 128 + the signal.
/// Without it the default action (termination) would leave them.
///
/// # Errors
///
/// When the signal handlers cannot be registered.
pub fn install_signal_handlers() -> std::io::Result<()> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        // The thread's handler first: a signal that arrives before the
        // flag's handler is registered is still the thread's to act on,
        // while a flag set with no thread to act would hold the exit
        // forever.
        match signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
            Ok(mut signals) => {
                std::thread::spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        SIGNALLED.store(true, Ordering::SeqCst);
                        let _gate = GATE.write().unwrap_or_else(|e| e.into_inner());
                        remove_registered();
                        std::process::exit(128 + sig);
                    }
                });
            }
            Err(e) => {
                result = Err(e);
                return;
            }
        }
        for sig in [SIGINT, SIGTERM, SIGHUP] {
            // The flag is set in the handler (an atomic store), so that it
            // is seen before the thread above has woken.
            if let Err(e) = signal_hook::flag::register(sig, Arc::clone(&SIGNALLED)) {
                result = Err(e);
                return;
            }
        }
    });
    result
}

/// The process id in a temporary's name, `.NAME.PID.RANDOM.reach-tmp`
/// (RANDOM: eight characters, no dot): how a temporary is recognised. The
/// id only says who made it; whether its maker still runs is told by its
/// lock ([`abandoned`]), which a process of another PID namespace or host
/// holds as well.
fn owner(name: &str) -> Option<u32> {
    let stem = name.strip_prefix('.')?.strip_suffix(TEMP_SUFFIX)?;
    let mut parts = stem.rsplitn(3, '.');
    let random = parts.next()?;
    let pid = parts.next()?;
    parts.next().filter(|n| !n.is_empty())?;
    let digits = !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit());
    if random.len() != 8 || !digits {
        return None;
    }
    pid.parse().ok()
}

/// Marks `file` (an output's temporary, a hidden folder opened for
/// reading) as live for as long as it stays open: an exclusive advisory
/// lock (`flock`), which the kernel drops when its holder exits, however it
/// exits. Returns false when another holds it (a clean-up that took the
/// object for abandoned in the instant between its creation and this lock),
/// or when the object was removed meanwhile: the maker then makes another.
///
/// The lock is shared: a file system that emulates `flock` with POSIX locks
/// (NFS) grants a shared lock on a file open only for reading, as a
/// folder always is.
///
/// # Errors
///
/// When the lock cannot be taken for a reason other than another's hold
/// (the file system has no locks): the maker then stops, rather than make
/// objects no one could tell live.
pub(crate) fn hold(file: &File) -> std::io::Result<bool> {
    use rustix::fs::{flock, fstat, FlockOperation};
    match flock(file, FlockOperation::NonBlockingLockShared) {
        Ok(()) => Ok(fstat(file).is_ok_and(|st| st.st_nlink > 0)),
        Err(rustix::io::Errno::WOULDBLOCK) => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// Opens `path` for reading without following a link or blocking on a
/// FIFO.
pub(crate) fn open_nofollow(path: &Path) -> std::io::Result<File> {
    use rustix::fs::OFlags;
    use std::os::unix::fs::OpenOptionsExt;
    let flags = (OFlags::NOFOLLOW | OFlags::NONBLOCK | OFlags::CLOEXEC).bits();
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(flags as i32)
        .open(path)
}

/// The object at `path` (a regular file or a folder, never a link), opened
/// and locked, when no live process holds it ([`hold`]): it is then
/// abandoned, and stays locked (so that no one else takes it) until the
/// returned file is dropped. Where the exclusive lock cannot be tried at
/// all (NFS on a file open for reading), nothing is taken for abandoned.
pub(crate) fn abandoned(path: &Path) -> Option<File> {
    let file = open_nofollow(path).ok()?;
    let kind = file.metadata().ok()?.file_type();
    if !(kind.is_file() || kind.is_dir()) {
        return None;
    }
    rustix::fs::flock(&file, rustix::fs::FlockOperation::NonBlockingLockExclusive)
        .is_ok()
        .then_some(file)
}

/// Removes the temporaries in `dir` whose maker no longer runs (killed
/// before it could clean up): regular files of this naming scheme that no
/// process holds (see `abandoned`). A live temporary, of this process or of
/// any other (in another PID namespace, on another host sharing the
/// folder), is left alone. Returns the files removed.
pub fn remove_stale(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name();
        // This process's own are never stale (where locks belong to the
        // process, as NFS's do, its own lock would not keep them).
        let Some(pid) = name.to_str().and_then(owner) else {
            continue;
        };
        if pid == std::process::id() {
            continue;
        }
        if !e.file_type().is_ok_and(|t| t.is_file()) {
            continue;
        }
        let p = e.path();
        if let Some(_locked) = abandoned(&p) {
            if guarded(|| std::fs::remove_file(&p)).is_ok() {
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
    fn only_temporaries_no_process_holds_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        // Made by a process that is gone: no one holds its lock.
        let dead = dir.path().join(".a.csv.4000000002.abcdefgh.reach-tmp");
        // This process's own is never taken for stale, held or not.
        let mine = dir
            .path()
            .join(format!(".a.csv.{}.abcdefgh.reach-tmp", std::process::id()));
        std::fs::write(&mine, b"x").unwrap();
        // Held (as a live maker holds its temporary), under an id no
        // process of this namespace has (4000000000 is above Linux's limit).
        let live = dir.path().join(".a.csv.4000000000.abcdefgh.reach-tmp");
        let other = dir.path().join("a.csv");
        // Not of the naming scheme: a target `a` must not claim `a.csv.5`'s.
        let foreign = dir.path().join(".a.csv.5.4000000000.abcdefgh.x");
        for p in [&dead, &live, &other, &foreign] {
            std::fs::write(p, b"x").unwrap();
        }
        let held = File::open(&live).unwrap();
        assert!(hold(&held).unwrap());
        // A folder of the same name is not touched.
        let folder = dir.path().join(".b.4000000000.abcdefgh.reach-tmp");
        std::fs::create_dir(&folder).unwrap();
        assert_eq!(remove_stale(dir.path()), vec![dead.clone()]);
        assert!(!dead.exists() && live.exists() && other.exists() && folder.exists());
        assert!(foreign.exists() && mine.exists());
        drop(held);
        assert_eq!(remove_stale(dir.path()), vec![live.clone()]);
    }

    #[test]
    fn a_held_object_removed_before_its_lock_is_not_held() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x");
        std::fs::write(&p, b"x").unwrap();
        let f = File::open(&p).unwrap();
        std::fs::remove_file(&p).unwrap();
        assert!(!hold(&f).unwrap(), "an unlinked file must be made again");
    }
}
