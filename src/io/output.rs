//! An output file, written only where we own the path: a regular file, or a path that does not
//! exist yet, is written into a temporary file beside it and renamed over it once whole, so that
//! a failure or an interruption leaves nothing half-written; a FIFO, a device or a standard
//! stream (`/dev/stdout`) is written in place, as a user who names one means; a folder is
//! refused. Nothing that is not a regular file is ever renamed over or removed.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::temporary::{self, Tracked};
use crate::error::{Error, Result};

/// How an output path is written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Destination {
    /// A regular file, or nothing yet: replaced whole, by a rename over this path (the link's
    /// target where the path is a symbolic link to a file).
    Replace(PathBuf),
    /// A FIFO, a device, or a standard stream: written in place, as it is.
    InPlace,
}

impl Destination {
    /// What `path` is, as an output.
    ///
    /// ```
    /// use screwbatch::io::output::Destination;
    /// let dir = tempfile::tempdir()?;
    /// let new = dir.path().join("poses.npy");
    /// assert_eq!(Destination::of(&new)?, Destination::Replace(new.clone()));
    /// assert!(Destination::of(dir.path()).unwrap_err().to_string().contains("is a folder"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn of(path: &Path) -> Result<Destination> {
        // The standard streams and the devices are what they are named, whatever a stream has
        // been redirected to: a regular file behind `/dev/stdout` is the shell's to truncate.
        if path.starts_with("/dev") || path.starts_with("/proc") {
            return match std::fs::metadata(path) {
                Ok(m) if m.is_dir() => Err(folder(path)),
                Ok(_) => Ok(Destination::InPlace),
                Err(e) => Err(Error::io(path, e)),
            };
        }
        match std::fs::symlink_metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Destination::Replace(path.into())),
            Err(e) => Err(Error::io(path, e)),
            Ok(link) => match std::fs::metadata(path) {
                Ok(m) if m.is_file() && link.is_symlink() => {
                    let target = std::fs::canonicalize(path).map_err(|e| Error::io(path, e))?;
                    Ok(Destination::Replace(target))
                }
                Ok(m) if m.is_file() => Ok(Destination::Replace(path.into())),
                Ok(m) if m.is_dir() => Err(folder(path)),
                Ok(_) => Ok(Destination::InPlace),
                Err(_) => Err(Error::Format {
                    path: path.into(),
                    message: "is a symbolic link to nothing: name the file it should be".into(),
                }),
            },
        }
    }
}

fn folder(path: &Path) -> Error {
    Error::Format { path: path.into(), message: "is a folder, not a file: name a file in it".into() }
}

/// An output being written ([`Output::create`]); [`Output::finish`] puts it in place. Dropped
/// unfinished, it leaves nothing behind (where it replaces a file).
pub struct Output {
    /// The path as named, for messages.
    path: PathBuf,
    file: File,
    /// Where it is a temporary file: the file's name, the path it becomes, and its entry in the
    /// table of temporaries.
    staged: Option<(tempfile::TempPath, PathBuf, Tracked)>,
}

impl Output {
    /// Opens `path` for writing as its [`Destination`] says.
    ///
    /// ```
    /// use std::io::Write;
    /// use screwbatch::io::output::Output;
    /// let dir = tempfile::tempdir()?;
    /// let path = dir.path().join("out.txt");
    /// let mut out = Output::create(&path)?;
    /// out.file().write_all(b"whole")?;
    /// assert!(!path.exists()); // not yet
    /// out.finish()?;
    /// assert_eq!(std::fs::read(&path)?, b"whole");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn create(path: &Path) -> Result<Output> {
        match Destination::of(path)? {
            Destination::InPlace => {
                let file =
                    std::fs::OpenOptions::new().write(true).open(path).map_err(|e| Error::io(path, e))?;
                Ok(Output { path: path.into(), file, staged: None })
            }
            Destination::Replace(target) => {
                let dir = match target.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d,
                    _ => Path::new("."),
                };
                if !dir.is_dir() {
                    let message = format!("its folder {} does not exist", dir.display());
                    return Err(Error::Format { path: path.into(), message });
                }
                let (tmp, tracked) = temporary::create(
                    false,
                    || super::readable(&mut tempfile::Builder::new()).tempfile_in(dir),
                    |t| t.path(),
                )
                .map_err(|e| Error::io(path, e))?;
                let (file, tmp) = tmp.into_parts();
                Ok(Output { path: path.into(), file, staged: Some((tmp, target, tracked)) })
            }
        }
    }

    /// The file to write into.
    pub fn file(&mut self) -> &mut File {
        &mut self.file
    }

    /// The path as named.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes the file and puts it in place.
    pub fn finish(self) -> Result<()> {
        let Output { path, mut file, staged } = self;
        file.flush().map_err(|e| Error::io(&path, e))?;
        drop(file);
        if let Some((tmp, target, _tracked)) = staged {
            temporary::settle(|| tmp.persist(&target)).map_err(|e| Error::io(&path, e.error))?;
        }
        Ok(())
    }
}

/// Writes a file whole ([`Output`]): a failure in `write` leaves nothing half-written where a file
/// is replaced.
pub fn write_whole(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    let mut out = Output::create(path)?;
    {
        let mut buffered = std::io::BufWriter::new(out.file());
        write(&mut buffered).map_err(|e| Error::io(path, e))?;
        buffered.flush().map_err(|e| Error::io(path, e))?;
    }
    out.finish()
}

/// What identifies a path, however it is spelled: an existing one by its device and inode, one
/// still to be made by its folder's real path and its name.
fn identity(path: &Path) -> Option<Identity> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let Ok(m) = std::fs::metadata(path) {
            return Some(Identity::Node(m.dev(), m.ino()));
        }
    }
    #[cfg(not(unix))]
    if let Ok(p) = std::fs::canonicalize(path) {
        return Some(Identity::Name(p));
    }
    let name = path.file_name()?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(Identity::Name(std::fs::canonicalize(dir).ok()?.join(name)))
}

#[derive(PartialEq, Eq)]
enum Identity {
    #[cfg(unix)]
    Node(u64, u64),
    Name(PathBuf),
}

/// Refuses two outputs on one path, and an output that is also an input, however the paths are
/// spelled (`P.npy` and `./P.npy`, a link and its target). Each path comes with the name of the
/// argument that gave it (a flag, `--out`), for the message.
///
/// ```
/// use screwbatch::io::output::distinct;
/// let dir = tempfile::tempdir()?;
/// let (a, b) = (dir.path().join("a.npy"), dir.path().join("b.npy"));
/// let again = dir.path().join(".").join("a.npy");
/// assert!(distinct(&[("--out", &a), ("--status-out", &b)], &[]).is_ok());
/// let e = distinct(&[("--out", &a), ("--status-out", &again)], &[]).unwrap_err();
/// assert!(e.to_string().contains("--out and --status-out name the same file"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn distinct(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> Result<()> {
    let ids: Vec<_> = outputs.iter().map(|(_, p)| identity(p)).collect();
    for (i, (flag, path)) in outputs.iter().enumerate() {
        let Some(id) = &ids[i] else { continue };
        if let Some(j) = ids[..i].iter().position(|other| other.as_ref() == Some(id)) {
            return Err(Error::Usage(format!(
                "{} and {flag} name the same file ({}): give each output its own path",
                outputs[j].0,
                path.display()
            )));
        }
        // A stream (a terminal, a FIFO) may be both read and written: only files and folders
        // are lost when an output replaces an input.
        let stream = std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir());
        let input = inputs.iter().find(|(_, p)| !stream && identity(p).as_ref() == Some(id));
        if let Some((input, _)) = input {
            return Err(Error::Usage(format!(
                "{flag} {} is also an input ({input}): write the output to another path",
                path.display()
            )));
        }
    }
    Ok(())
}
