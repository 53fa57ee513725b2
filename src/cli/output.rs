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
    let jsonl = path.is_some_and(|p| has_extension(p, "jsonl"));
    write_output(path, |mut out| {
        if jsonl {
            facevo::population::write_jsonl(&mut out, inds)
        } else {
            facevo::population::write_text(&mut out, inds, header)
        }
    })
}

/// Whether `path`'s name ends in `.EXT`, in any case: how commands choose a format by name.
pub fn has_extension(path: &Path, ext: &str) -> bool {
    (path.extension().and_then(|e| e.to_str())).is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Whether `path` can be written: its folder exists, and nothing is in its place that
/// [`facevo::fsutil::write_output`] refuses (a folder, a link to nothing). Commands check it
/// before their work (a render, a mesh analysis), so a mistyped `-o` costs none of it.
pub fn check_target(path: &Path) -> anyhow::Result<()> {
    if path.as_os_str() == "-" {
        return Ok(());
    }
    if path.as_os_str().as_encoded_bytes().ends_with(b"/") {
        anyhow::bail!(
            "cannot write {}: a name ending in / is a folder; expected a file name",
            path.display()
        );
    }
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match std::fs::metadata(folder) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => anyhow::bail!(
            "cannot write {}: {} is not a folder",
            path.display(),
            folder.display()
        ),
        Err(_) => anyhow::bail!(
            "cannot write {}: the folder {} does not exist (create it first, or name an \
             existing one with -o)",
            path.display(),
            folder.display()
        ),
    }
    facevo::fsutil::output_target(path)?;
    Ok(())
}
