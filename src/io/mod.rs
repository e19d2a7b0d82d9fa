//! Files in and out: NPY arrays, JSON and PNG, each written whole or not at all where it
//! replaces a file (`output`), a study's files as one folder (`folder`), and what is being
//! written known by name, so that an interrupted command removes it (`temporary`); a study's
//! folder read back, its `summary.json` (`summary`) and a capability map's files (`maps`), by
//! the one set of rules the command line and the Python package share.

pub mod folder;
pub mod maps;
pub mod network;
pub mod npy;
pub mod output;
#[cfg(feature = "cli")]
pub mod plots;
pub mod summary;
pub mod temporary;
pub mod view;

pub use output::write_whole;

/// Temporary files are private (0600); the files they become are ordinary outputs (0644).
pub(crate) fn readable<'a, 'b>(
    builder: &'b mut tempfile::Builder<'a, 'a>,
) -> &'b mut tempfile::Builder<'a, 'a> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    builder
}
