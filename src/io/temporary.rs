//! The temporary files and folders being written, known by name, so that a command stopped by a
//! signal removes them before it ends (`remove_all`): a run ended by Ctrl-C leaves nothing
//! behind. Creating, renaming and removing them happens under one lock, so that an interruption
//! waits for a rename under way and never removes a file that has just become an output.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// Every temporary path alive, by a number of its own; `true` for a folder.
static LIVE: Mutex<Live> = Mutex::new(Live { next: 0, paths: BTreeMap::new() });

struct Live {
    next: u64,
    paths: BTreeMap<u64, (PathBuf, bool)>,
}

fn live() -> MutexGuard<'static, Live> {
    // A panic while the lock was held leaves the table as it was: still the truth.
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// A temporary path known to [`remove_all`] until this is dropped (the file itself is removed,
/// or renamed into place, by its owner: a `tempfile` handle).
pub struct Tracked(u64);

impl Drop for Tracked {
    fn drop(&mut self) {
        live().paths.remove(&self.0);
    }
}

/// Runs `create` (which makes a temporary file or folder and gives its path) under the lock, and
/// keeps its path known until the `Tracked` is dropped.
pub(crate) fn create<T>(
    folder: bool,
    create: impl FnOnce() -> std::io::Result<T>,
    path: impl Fn(&T) -> &Path,
) -> std::io::Result<(T, Tracked)> {
    let mut live = live();
    let made = create()?;
    let id = live.next;
    live.next += 1;
    live.paths.insert(id, (path(&made).to_path_buf(), folder));
    Ok((made, Tracked(id)))
}

/// A scratch file in the system's temporary folder, removed when the handle is dropped or, if
/// the command is interrupted, by [`remove_all`]: a file a command hands to another program.
///
/// ```
/// let (file, _tracked) = screwbatch::io::temporary::scratch_file(".urdf")?;
/// assert!(file.path().to_string_lossy().ends_with(".urdf"));
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn scratch_file(suffix: &str) -> std::io::Result<(tempfile::NamedTempFile, Tracked)> {
    create(false, || tempfile::Builder::new().suffix(suffix).tempfile(), |f| f.path())
}

/// Runs `f` (a rename that puts a temporary in place) under the lock, so that an interruption
/// comes before it or after it, never during.
pub(crate) fn settle<T>(f: impl FnOnce() -> T) -> T {
    let _live = live();
    f()
}

/// Removes every temporary file and folder still being written, and holds the lock until the
/// process ends, so that nothing more is renamed into place: for a signal's handler, which ends
/// the process next. Returns the number of paths removed.
///
/// ```
/// // Nothing is being written here: nothing to remove.
/// let (removed, _held) = screwbatch::io::temporary::remove_all();
/// assert_eq!(removed, 0);
/// ```
pub fn remove_all() -> (usize, MutexGuard<'static, impl Sized>) {
    let live = live();
    let removed = live
        .paths
        .values()
        .filter(|(path, folder)| {
            if *folder { std::fs::remove_dir_all(path) } else { std::fs::remove_file(path) }.is_ok()
        })
        .count();
    (removed, live)
}
