//! The memory this process may still take, so that a grid, a table or a batch sized by an
//! option is refused by name before it is allocated, rather than aborting the process when the
//! allocation fails (or waking the kernel's out-of-memory killer when it does not).

/// Bytes this process may still allocate: the memory the system has available (Linux's
/// `MemAvailable`), and no more than its address-space limit (`RLIMIT_AS`) leaves; `None` where
/// neither is known.
pub fn available() -> Option<u64> {
    #[cfg(target_os = "linux")]
    {
        let system = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
            let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
            let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kib.saturating_mul(1024))
        });
        let mut limit = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        // SAFETY: a plain query into a local struct.
        let limited = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut limit) } == 0
            && limit.rlim_cur != libc::RLIM_INFINITY;
        let address_space = limited.then(|| {
            // What the process maps already counts against its limit (`statm`'s first field, pages).
            let pages = std::fs::read_to_string("/proc/self/statm")
                .ok()
                .and_then(|t| t.split_whitespace().next()?.parse::<u64>().ok())
                .unwrap_or(0);
            // SAFETY: a plain query.
            let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) }.max(4096) as u64;
            (limit.rlim_cur as u64).saturating_sub(pages.saturating_mul(page))
        });
        match (system, address_space) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
    #[cfg(not(target_os = "linux"))]
    None
}

/// Whether `bytes` fit in what the process may still take ([`available`]); if not, how much
/// against how much, to end a sentence that names the thing sized ("the grid needs …":
/// "140537 MiB, more than the 22000 MiB available here").
///
/// ```
/// use screwbatch::memory::fits;
/// assert!(fits(1 << 20).is_ok()); // a MiB
/// let why = fits(1 << 70).unwrap_err(); // a zebibyte
/// assert!(why.starts_with("1125899906842624 MiB, more than the"), "{why}");
/// ```
pub fn fits(bytes: u128) -> Result<(), String> {
    // Past the address space of any machine, whatever is known of this one.
    let at_most = available().map_or(u64::MAX as u128 / 2, u128::from);
    if bytes <= at_most {
        return Ok(());
    }
    let mib = |b: u128| b >> 20;
    Err(match available() {
        Some(a) => format!("{} MiB, more than the {} MiB available here", mib(bytes), mib(a.into())),
        None => format!("{} MiB, more than any machine has", mib(bytes)),
    })
}
