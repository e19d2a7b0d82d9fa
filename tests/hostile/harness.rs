//! Running the command line as a hostile case does: bounded in memory and time, with what it
//! printed, and the folder it wrote into compared before and after.

use std::collections::BTreeMap;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The address space a case may take: room for the binary, its threads' stacks and a batch of a
/// few blocks (the file commands hold about three blocks of 128 MiB), but far below what a whole
/// hostile file, or a grid sized by a hostile option, would take. The GPU's driver maps more, so
/// the cases that open an adapter are given [`GPU_MEMORY`].
pub const MEMORY: u64 = 2 << 30;
pub const GPU_MEMORY: u64 = 8 << 30;

/// How long a case may run: each is refused or done within seconds on this machine's test build
/// (two cores, several test threads), so a minute means it hung.
pub const TIME: Duration = Duration::from_secs(60);

/// What a case printed and how it ended.
#[derive(Debug)]
pub struct Outcome {
    /// The exit status; `None` if a signal ended it.
    pub code: Option<i32>,
    /// The signal that ended it, if one did.
    pub signal: Option<i32>,
    pub stdout: String,
    /// The standard output as bytes (an NPY written to `/dev/stdout`).
    pub stdout_bytes: Vec<u8>,
    pub stderr: String,
    pub elapsed: Duration,
}

impl Outcome {
    /// Refused as our errors are: status 2, one `error:` line naming `fragment`, and no panic.
    pub fn refused(&self, fragment: &str) -> &Self {
        assert_eq!(self.code, Some(2), "expected status 2 with {fragment:?}: {self:#?}");
        self.said(fragment)
    }

    /// Succeeded, quietly as to panics.
    pub fn ok(&self) -> &Self {
        assert_eq!(self.code, Some(0), "expected success: {self:#?}");
        self.no_panic()
    }

    /// Its stderr holds `fragment` (case-sensitive), and no panic.
    pub fn said(&self, fragment: &str) -> &Self {
        assert!(self.stderr.contains(fragment), "stderr lacks {fragment:?}: {self:#?}");
        self.no_panic()
    }

    pub fn no_panic(&self) -> &Self {
        assert!(
            !self.stderr.contains("panicked") && !self.stderr.contains("RUST_BACKTRACE"),
            "a panic: {self:#?}"
        );
        assert_ne!(self.code, Some(101), "a panic's status: {self:#?}");
        assert_ne!(self.signal, Some(libc::SIGABRT), "an abort: {self:#?}");
        assert_ne!(self.signal, Some(libc::SIGKILL), "killed (out of memory, or out of time): {self:#?}");
        self
    }
}

/// The command line, ready to be run as a case ([`Case::run`]).
pub struct Case {
    command: Command,
    memory: u64,
}

/// `screwbatch ARGS…` as a case, with the default memory limit and no standard input (the
/// command line reads no input from it).
pub fn screwbatch<S: AsRef<std::ffi::OsStr>>(args: impl IntoIterator<Item = S>) -> Case {
    let mut command = Command::new(env!("CARGO_BIN_EXE_screwbatch"));
    command.args(args);
    Case { command, memory: MEMORY }
}

impl Case {
    /// Another memory limit (bytes of address space).
    pub fn memory(mut self, bytes: u64) -> Self {
        self.memory = bytes;
        self
    }

    /// Runs in `dir` (relative paths are its).
    pub fn in_dir(mut self, dir: &Path) -> Self {
        self.command.current_dir(dir);
        self
    }

    /// Starts it, bounded, without waiting: for the signal cases. Its standard error is piped.
    pub fn spawn(mut self, stdout: Stdio) -> std::process::Child {
        let memory = self.memory;
        // SAFETY: setrlimit is async-signal-safe, and nothing else runs between fork and exec.
        unsafe {
            self.command.pre_exec(move || limit_memory(memory));
        }
        self.command.stdin(Stdio::null()).stdout(stdout).stderr(Stdio::piped()).spawn().unwrap()
    }

    /// Runs it to its end, killing it past [`TIME`] (which fails the case: it hung).
    pub fn run(mut self) -> Outcome {
        use std::io::Read;
        use std::os::unix::process::ExitStatusExt;
        let memory = self.memory;
        // SAFETY: as in `spawn`.
        unsafe {
            self.command.pre_exec(move || limit_memory(memory));
        }
        let mut child =
            self.command.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        let start = Instant::now();
        let (mut out, mut err) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
        let reader = std::thread::spawn(move || {
            let mut s = Vec::new();
            out.read_to_end(&mut s).unwrap();
            s
        });
        let err_reader = std::thread::spawn(move || {
            let mut s = Vec::new();
            err.read_to_end(&mut s).unwrap();
            s
        });
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break status;
            }
            if start.elapsed() > TIME {
                child.kill().unwrap();
                panic!("the case ran past {TIME:?}: {:?}", self.command);
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let elapsed = start.elapsed();
        let stdout_bytes = reader.join().unwrap();
        Outcome {
            code: status.code(),
            signal: status.signal(),
            stdout: String::from_utf8_lossy(&stdout_bytes).into(),
            stdout_bytes,
            stderr: String::from_utf8_lossy(&err_reader.join().unwrap()).into(),
            elapsed,
        }
    }
}

fn limit_memory(bytes: u64) -> std::io::Result<()> {
    let limit = libc::rlimit { rlim_cur: bytes, rlim_max: bytes };
    // SAFETY: a plain system call on a local struct.
    if unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

/// What a folder holds, recursively: each entry's path (relative), kind, and for files their
/// bytes' length and modification time, so that a change, an addition or a removal shows.
pub type Listing = BTreeMap<PathBuf, String>;

pub fn listing(dir: &Path) -> Listing {
    fn walk(root: &Path, dir: &Path, out: &mut Listing) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries {
            let e = e.unwrap();
            let path = e.path();
            let m = std::fs::symlink_metadata(&path).unwrap();
            let kind = kind(&m);
            let rel = path.strip_prefix(root).unwrap().to_path_buf();
            let what = match kind {
                "file" => format!("file {} bytes, modified {:?}", m.len(), m.modified().unwrap()),
                other => other.to_string(),
            };
            out.insert(rel, what);
            if m.is_dir() {
                walk(root, &path, out);
            }
        }
    }
    let mut out = Listing::new();
    walk(dir, dir, &mut out);
    out
}

/// The kind of a file: "file", "folder", "link", "fifo", "char device", "block device", "socket".
pub fn kind(m: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = m.file_type();
    if t.is_file() {
        "file"
    } else if t.is_dir() {
        "folder"
    } else if t.is_symlink() {
        "link"
    } else if t.is_fifo() {
        "fifo"
    } else if t.is_char_device() {
        "char device"
    } else if t.is_block_device() {
        "block device"
    } else {
        "socket"
    }
}

/// No temporary file or folder of ours (`.tmp…`, tempfile's prefix) anywhere under `dir`.
pub fn no_temporaries(dir: &Path) {
    let left: Vec<_> = listing(dir)
        .into_keys()
        .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with(".tmp")))
        .collect();
    assert!(left.is_empty(), "temporary files left in {}: {left:?}", dir.display());
}

/// `dir` holds what `before` listed, unchanged, and nothing else.
pub fn unchanged(dir: &Path, before: &Listing) {
    let after = listing(dir);
    assert_eq!(&after, before, "{} changed", dir.display());
}

/// A FIFO at `path`.
pub fn fifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a plain system call on a NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0, "{}", std::io::Error::last_os_error());
}

/// A character device at `path` that behaves as `/dev/null` does (its major and minor numbers:
/// 1, 3), made by us in our own folder, so that a regression replaces our node and never the
/// machine's.
pub fn null_device(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a plain system call on a NUL-terminated path.
    let made = unsafe { libc::mknod(c.as_ptr(), libc::S_IFCHR | 0o666, libc::makedev(1, 3)) };
    assert_eq!(made, 0, "mknod {}: {}", path.display(), std::io::Error::last_os_error());
}

/// A float64 (N, C) NPY file of `rows` at `path`.
pub fn npy(path: &Path, columns: usize, rows: &[f64]) {
    screwbatch::io::npy::write(path, &[rows.len() / columns, columns], rows).unwrap();
}

/// The Panda's home configuration, `n` times: (n, 7).
pub fn panda_q(n: usize) -> Vec<f64> {
    let home = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    (0..n).flat_map(|_| home).collect()
}

/// `p` as a `&str` argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
