//! The `screwbatch` command line: a thin shell over the library.

mod cli;

fn main() -> std::process::ExitCode {
    quiet_headless_vulkan();
    match cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", cli::explain(&e));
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
