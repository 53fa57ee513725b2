//! Writing a command's main output to stdout or, atomically, to a file.

use anyhow::Context;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

enum Sink {
    Stdout(io::BufWriter<io::Stdout>),
    File(io::BufWriter<std::fs::File>),
}

/// Standard output, or a temporary file renamed onto the target on [`Output::commit`], so a
/// failed command never leaves a truncated file behind.
pub struct Output {
    sink: Sink,
    /// (temporary, target) while a file output is not yet committed.
    pending: Option<(PathBuf, PathBuf)>,
}

impl Output {
    /// `None` or `-` means standard output.
    pub fn create(path: Option<&Path>) -> anyhow::Result<Self> {
        match path {
            Some(p) if p.as_os_str() != "-" => {
                let tmp = facevo::fsutil::temp_path_for(p);
                let file = std::fs::File::create(&tmp)
                    .with_context(|| format!("cannot create {}", tmp.display()))?;
                Ok(Output {
                    sink: Sink::File(io::BufWriter::new(file)),
                    pending: Some((tmp, p.to_path_buf())),
                })
            }
            _ => Ok(Output {
                sink: Sink::Stdout(io::BufWriter::new(io::stdout())),
                pending: None,
            }),
        }
    }

    /// Flushes and, for a file, moves it into place.
    pub fn commit(mut self) -> anyhow::Result<()> {
        self.flush()?;
        if let Sink::File(f) = &self.sink {
            f.get_ref().sync_all()?;
        }
        if let Some((tmp, target)) = self.pending.take() {
            std::fs::rename(&tmp, &target)
                .with_context(|| format!("cannot write {}", target.display()))?;
        }
        Ok(())
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.sink {
            Sink::Stdout(w) => w.write(buf),
            Sink::File(w) => w.write(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.sink {
            Sink::Stdout(w) => w.flush(),
            Sink::File(w) => w.flush(),
        }
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // Not committed (an error happened): remove the partial temporary file.
        if let Some((tmp, _)) = &self.pending {
            let _ = std::fs::remove_file(tmp);
        }
    }
}
