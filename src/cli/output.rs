//! Writing a command's main output (`-o FILE`) by the rules of [`facevo::fsutil::output_target`]:
//! `-` or no path is standard output; a regular or new file is written to a temporary file and
//! renamed into place on [`Output::commit`], so a failed command never leaves a truncated file;
//! a device or FIFO is written through; symlinks are followed.

use anyhow::Context;
use facevo::fsutil::{open_through, output_target, temp_path_for, OutputTarget};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

enum Sink {
    Stdout(io::BufWriter<io::Stdout>),
    File(io::BufWriter<std::fs::File>),
}

/// Where a command's output goes; see the module documentation.
pub struct Output {
    sink: Sink,
    /// What errors name: the path, or "standard output".
    label: String,
    /// (temporary, target) while a replaced file is not yet committed.
    pending: Option<(PathBuf, PathBuf)>,
}

impl Output {
    /// `None` or `-` means standard output.
    pub fn create(path: Option<&Path>) -> anyhow::Result<Self> {
        let stdout = || Output {
            sink: Sink::Stdout(io::BufWriter::new(io::stdout())),
            label: "standard output".into(),
            pending: None,
        };
        let Some(p) = path else {
            return Ok(stdout());
        };
        let label = p.display().to_string();
        Ok(match output_target(p)? {
            OutputTarget::Stdout => stdout(),
            OutputTarget::Replace(target) => {
                facevo::fsutil::check_replaceable(&target)?;
                let tmp = temp_path_for(&target);
                let file = std::fs::File::create(&tmp).with_context(|| {
                    format!("cannot write {label}: cannot create {}", tmp.display())
                })?;
                Output {
                    sink: Sink::File(io::BufWriter::new(file)),
                    label,
                    pending: Some((tmp, target)),
                }
            }
            OutputTarget::Through(target) => Output {
                sink: Sink::File(io::BufWriter::new(open_through(&target)?)),
                label,
                pending: None,
            },
        })
    }

    /// Flushes and, for a replaced file, fsyncs and moves it into place.
    pub fn commit(mut self) -> anyhow::Result<()> {
        self.flush()?;
        if let Some((tmp, target)) = self.pending.take() {
            if let Sink::File(f) = &self.sink {
                f.get_ref()
                    .sync_all()
                    .with_context(|| format!("cannot write {}", self.label))?;
            }
            if let Err(e) = std::fs::rename(&tmp, &target) {
                let _ = std::fs::remove_file(&tmp);
                return Err(e).with_context(|| format!("cannot write {}", target.display()));
            }
        }
        Ok(())
    }

    fn named(&self, e: io::Error) -> io::Error {
        io::Error::new(e.kind(), format!("cannot write {}: {e}", self.label))
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.sink {
            Sink::Stdout(w) => w.write(buf),
            Sink::File(w) => w.write(buf),
        }
        .map_err(|e| self.named(e))
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.sink {
            Sink::Stdout(w) => w.flush(),
            Sink::File(w) => w.flush(),
        }
        .map_err(|e| self.named(e))
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // Not committed (an error happened): remove the partial temporary file. (The buffer of
        // a written-through device is dropped with it: its error is already reported.)
        if let Some((tmp, _)) = &self.pending {
            let _ = std::fs::remove_file(tmp);
        }
    }
}
