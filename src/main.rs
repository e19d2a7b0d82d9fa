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
    // Before any other thread: the library's one rule for Mesa's display-seeking Vulkan layer,
    // which it would otherwise apply at the first GPU use (its doc says why).
    screwbatch::gpu::context::quiet_headless_vulkan();
    signals::install();
    match cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            tell!("error: {}", cli::explain(&e));
            std::process::ExitCode::from(2)
        }
    }
}
