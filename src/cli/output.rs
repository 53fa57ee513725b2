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

/// Writes a population to `path` (`None` or `-`: standard output) by [`write_output`]'s rules:
/// JSON Lines for a name ending in `.jsonl` (so that the file is what its name says, for the
/// tools that read it by extension), else the text format with `header` as its comment.
pub fn write_population(
    path: Option<&Path>,
    inds: &[facevo::population::Individual],
    header: &str,
) -> anyhow::Result<()> {
    let jsonl = path
        .and_then(|p| p.extension())
        .is_some_and(|e| e.eq_ignore_ascii_case("jsonl"));
    write_output(path, |mut out| {
        if jsonl {
            facevo::population::write_jsonl(&mut out, inds)
        } else {
            facevo::population::write_text(&mut out, inds, header)
        }
    })
}
