//! A quiet adapter probe on machines with no display.
//!
//! wgpu enables `VK_KHR_wayland_surface` on its Vulkan instance wherever the loader
//! offers it, and Mesa's implicit device-select layer (`VK_LAYER_MESA_device_select`)
//! then asks the Wayland compositor for the default GPU in `vkEnumeratePhysicalDevices`.
//! libwayland's `wl_display_connect` prints `error: XDG_RUNTIME_DIR is invalid or not
//! set in the environment.` to stderr when that variable is unset, once per
//! enumeration, and the layer falls back to its other rules. Harmless, but it reads as a
//! failure. With the variable set to a private empty directory the connection fails
//! silently (no socket there) and the layer chooses exactly as before.

use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
use std::path::PathBuf;

/// Sets `XDG_RUNTIME_DIR` to a private directory (mode 0700, owned by this user, under
/// the temp dir) where it is unset or not an absolute path and no Wayland display is
/// named by an absolute path. Call it first thing in `main`, before any thread starts:
/// the environment is process-wide. Returns the directory set, if any. Does nothing
/// where a desktop session has set the variable (Wayland works as usual) or where no
/// safe directory can be had (the message then stays, still harmless).
pub fn quiet_wayland_probe() -> Option<PathBuf> {
    let set =
        std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| d.to_string_lossy().starts_with('/'));
    let absolute_display =
        std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| d.to_string_lossy().starts_with('/'));
    if set || absolute_display {
        return None;
    }
    let uid = std::fs::metadata("/proc/self").ok()?.uid();
    let dir = std::env::temp_dir().join(format!("ptkit-runtime-{uid}"));
    match std::fs::DirBuilder::new().mode(0o700).create(&dir) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(_) => return None,
    }
    // Someone else's directory, a link or a loose mode: not ours to use.
    let meta = std::fs::symlink_metadata(&dir).ok()?;
    if !meta.is_dir() || meta.uid() != uid || meta.permissions().mode() & 0o077 != 0 {
        return None;
    }
    std::env::set_var("XDG_RUNTIME_DIR", &dir);
    Some(dir)
}
