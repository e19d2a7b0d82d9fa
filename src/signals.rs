//! How a command ends early: on SIGINT (Ctrl-C), SIGTERM or SIGHUP, or a standard output closed
//! under it, its temporary files are removed first (`screwbatch::io::temporary`), and then it
//! ends as that signal ends a process, so that the shell sees the usual status (130, 143, 141).
//! A thread of its own waits for the signals, which every other thread blocks: the cleaning runs
//! as ordinary code, not in a signal handler.

/// The signals that end a command after its cleaning.
const ENDING: [libc::c_int; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];

/// Blocks the ending signals in this thread, and so in every thread it starts (they inherit the
/// mask), and starts the thread that waits for them. The first thing `main` does, before any other
/// thread exists. Child processes start with an empty mask (the standard library resets it).
pub fn install() {
    // SAFETY: plain calls on a local signal set; no other thread exists yet.
    let set = unsafe {
        let mut set = std::mem::zeroed::<libc::sigset_t>();
        libc::sigemptyset(&mut set);
        for s in ENDING {
            libc::sigaddset(&mut set, s);
        }
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return; // Signals then end the command as they always did.
        }
        set
    };
    let waiter = std::thread::Builder::new().name("signals".into()).spawn(move || {
        loop {
            let mut signal = 0;
            // SAFETY: waits on the set blocked above.
            if unsafe { libc::sigwait(&set, &mut signal) } == 0 {
                end(Some(signal));
            }
        }
    });
    if waiter.is_err() {
        // Without the waiter, the signals must not stay blocked.
        // SAFETY: as above.
        unsafe { libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut()) };
    }
}

/// Removes the temporary files still being written, and ends the process: by `signal`, as its
/// default action does, or with status 2 (an error already said).
pub fn end(signal: Option<libc::c_int>) -> ! {
    // Held until the process ends, so that nothing is renamed into place after the cleaning.
    let (_, _held) = screwbatch::io::temporary::remove_all();
    if let Some(signal) = signal {
        // SAFETY: the default action for one signal, unblocked in this thread, then raised in it.
        unsafe {
            let mut set = std::mem::zeroed::<libc::sigset_t>();
            libc::sigemptyset(&mut set);
            libc::sigaddset(&mut set, signal);
            libc::signal(signal, libc::SIG_DFL);
            libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
            libc::raise(signal);
        }
    }
    std::process::exit(signal.map_or(2, |s| 128 + s))
}
