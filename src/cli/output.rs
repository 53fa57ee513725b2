//! A command's main output (`-o FILE`, or standard output without one), written by the rules of
//! [`facevo::fsutil::write_output_with`]: a regular or new file is replaced atomically, so a
//! failed command never leaves a truncated file; a device or FIFO is written through; symlinks
//! are followed.

use std::io::{self, Write};
use std::path::Path;

/// Writes `path` (`None` or `-`: standard output) with `write`.
pub fn write_output(
    path: Option<&Path>,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> anyhow::Result<()> {
    // The kind stays, so that a reader closing the pipe ends the command as `main` says.
    facevo::fsutil::write_output_with(path.unwrap_or(Path::new("-")), write)
        .map_err(|e| io::Error::new(e.kind(), format!("cannot write {e}")).into())
}
