//! A study's output folder, replaced as a whole: the new study is written into a temporary
//! folder beside it and swapped into place once every file is written, so that a reader never
//! sees the files of two studies mixed, and a failure or an interruption leaves the old study
//! as it was. A folder that holds anything but a study's files is never replaced.

use std::path::{Path, PathBuf};

use super::temporary::{self, Tracked};
use crate::error::{Error, Result};

/// The name of the file that makes a folder a study's: every study writes one.
pub const SUMMARY: &str = "summary.json";

/// A study being written ([`StudyFolder::create`]) into [`StudyFolder::path`];
/// [`StudyFolder::commit`] puts it in place of the folder named.
///
/// ```
/// use screwbatch::io::folder::StudyFolder;
/// let dir = tempfile::tempdir()?;
/// let out = dir.path().join("study");
/// let study = StudyFolder::create(&out)?;
/// std::fs::write(study.path().join("summary.json"), "{}")?;
/// assert!(!out.exists()); // not yet
/// study.commit()?;
/// assert!(out.join("summary.json").exists());
/// // A second study replaces the first as a whole.
/// let study = StudyFolder::create(&out)?;
/// std::fs::write(study.path().join("summary.json"), "{\"second\": true}")?;
/// study.commit()?;
/// assert_eq!(std::fs::read_to_string(out.join("summary.json"))?, "{\"second\": true}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct StudyFolder {
    /// The folder as named, for messages, and the real path it replaces.
    named: PathBuf,
    target: PathBuf,
    /// The temporary folder beside the target: the new study is in `new` inside it, and once
    /// swapped the old one, until it is removed with the rest.
    staging: tempfile::TempDir,
    new: PathBuf,
    _tracked: Tracked,
}

impl StudyFolder {
    /// Checks that `out` may hold the study (it is absent, an empty folder, or a study's folder:
    /// a [`SUMMARY`] beside plain files), and makes the temporary folder beside it, so that a
    /// study fails before its work rather than after.
    pub fn create(out: &Path) -> Result<StudyFolder> {
        let target = replaceable(out)?;
        let parent = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
        let (staging, tracked) =
            temporary::create(true, || tempfile::Builder::new().tempdir_in(&parent), |d| d.path())
                .map_err(|e| Error::io(out, e))?;
        let new = staging.path().join("study");
        std::fs::create_dir(&new).map_err(|e| Error::io(out, e))?;
        #[cfg(unix)]
        {
            // An ordinary folder once in place (a temporary one is private).
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&new, std::fs::Permissions::from_mode(0o755));
        }
        Ok(StudyFolder { named: out.into(), target, staging, new, _tracked: tracked })
    }

    /// Where the study's files are written until [`StudyFolder::commit`].
    pub fn path(&self) -> &Path {
        &self.new
    }

    /// The folder as named.
    pub fn named(&self) -> &Path {
        &self.named
    }

    /// Puts the study in place of the folder named, and removes the old study.
    pub fn commit(self) -> Result<()> {
        let named = &self.named;
        temporary::settle(|| -> Result<()> {
            // Checked again: the folder may have changed while the study ran.
            replaceable(named)?;
            if std::fs::symlink_metadata(&self.target).is_err() {
                return std::fs::rename(&self.new, &self.target).map_err(|e| Error::io(named, e));
            }
            if exchange(&self.new, &self.target).is_ok() {
                return Ok(());
            }
            // Where the file system cannot swap two folders: the old aside, the new in its place.
            let old = self.staging.path().join("old");
            std::fs::rename(&self.target, &old).map_err(|e| Error::io(named, e))?;
            std::fs::rename(&self.new, &self.target).map_err(|e| {
                let _ = std::fs::rename(&old, &self.target);
                Error::io(named, e)
            })
        })?;
        // The old study, now inside the temporary folder, goes with it.
        let staging = self.staging;
        staging.close().map_err(|e| Error::io(named, e))
    }
}

/// Swaps two paths atomically (Linux's `renameat2` with `RENAME_EXCHANGE`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes()).map_err(std::io::Error::other);
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: two NUL-terminated paths, relative to the current folder.
    let done = unsafe {
        libc::renameat2(libc::AT_FDCWD, a.as_ptr(), libc::AT_FDCWD, b.as_ptr(), libc::RENAME_EXCHANGE)
    };
    if done == 0 { Ok(()) } else { Err(std::io::Error::last_os_error()) }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::ErrorKind::Unsupported.into())
}

/// The real path that a study may replace at `out`, or why not.
fn replaceable(out: &Path) -> Result<PathBuf> {
    let refuse = |message: String| Error::Format { path: out.into(), message };
    let m = match std::fs::metadata(out) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if std::fs::symlink_metadata(out).is_ok() {
                return Err(refuse("is a symbolic link to nothing: name the folder it should be".into()));
            }
            return Ok(out.into());
        }
        Err(e) => return Err(Error::io(out, e)),
        Ok(m) => m,
    };
    if !m.is_dir() {
        return Err(refuse("is not a folder: a study writes a folder of files; name a new one".into()));
    }
    let target = std::fs::canonicalize(out).map_err(|e| Error::io(out, e))?;
    if target.parent().is_none() {
        return Err(refuse("is the root folder: name a new folder for the study".into()));
    }
    let entries: Vec<_> = std::fs::read_dir(&target)
        .and_then(|d| d.collect::<std::io::Result<Vec<_>>>())
        .map_err(|e| Error::io(out, e))?;
    if entries.is_empty() {
        return Ok(target);
    }
    let foreign: Vec<String> = entries
        .iter()
        .filter(|e| !e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    let study = entries.iter().any(|e| e.file_name() == SUMMARY);
    if !study || !foreign.is_empty() {
        let why = if study {
            format!("it holds more than a study's files ({})", list(&foreign))
        } else {
            let names: Vec<String> =
                entries.iter().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
            format!("it is not a study's folder (no {SUMMARY}; it holds {})", list(&names))
        };
        return Err(refuse(format!(
            "{why}, and a study replaces its folder as a whole: name a new or empty folder"
        )));
    }
    Ok(target)
}

/// Up to three names, and how many more.
fn list(names: &[String]) -> String {
    let mut sorted = names.to_vec();
    sorted.sort();
    let shown = sorted.iter().take(3).cloned().collect::<Vec<_>>().join(", ");
    match sorted.len() {
        n if n > 3 => format!("{shown} and {} more", n - 3),
        _ => shown,
    }
}
