//! The `screwbatch` command line: a thin shell over the library.

#[macro_use]
mod macros {
    /// `println!` for a command's results: a standard output closed early (`| head`) ends the
    /// command quietly, as a pipe's writer ends ([`crate::cli::closed_stdout`]), instead of
    /// panicking.
    macro_rules! say {
        () => { $crate::cli::say(format_args!("")) };
        ($($arg:tt)*) => { $crate::cli::say(format_args!($($arg)*)) };
    }

    /// `eprintln!` for what a command says beside its results (warnings, notes, errors): a
    /// standard error closed under it loses them, and the command goes on.
    macro_rules! tell {
        ($($arg:tt)*) => {{
            use std::io::Write;
            let _ = writeln!(std::io::stderr(), $($arg)*);
        }};
    }
}

mod cli;
mod signals;

fn main() -> std::process::ExitCode {
    quiet_headless_vulkan();
    signals::install();
    match cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            tell!("error: {}", cli::explain(&e));
            std::process::ExitCode::from(2)
        }
    }
}

/// Mesa's implicit Vulkan layer `VK_LAYER_MESA_device_select` orders the devices by the display
/// server's, and on a machine without one prints `error: XDG_RUNTIME_DIR is invalid or not set`
/// for every instance, which is no error of ours: we choose the adapter ourselves. Where there
/// is no display and the user has not asked the layer for a device (`MESA_VK_DEVICE_SELECT`),
/// it is switched off (`NODEVICE_SELECT=1`, the layer's own switch).
fn quiet_headless_vulkan() {
    let set = |k: &str| std::env::var_os(k).is_some_and(|v| !v.is_empty());
    if !["WAYLAND_DISPLAY", "DISPLAY", "MESA_VK_DEVICE_SELECT", "NODEVICE_SELECT"].iter().any(|k| set(k)) {
        // SAFETY: the first thing main does, before any other thread exists.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}
