//! Atomic file writes: write a temporary file beside the target, then rename it into place, so
//! an interrupted run never leaves a truncated output.

use std::io;
use std::path::{Path, PathBuf};

/// A temporary path in the same directory as `target` (so the rename is atomic), unique per
/// process and call.
pub fn temp_path_for(target: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = target
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    target.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// Writes `bytes` to `target` atomically (temporary file, fsync, rename).
pub fn write_atomic(target: &Path, bytes: &[u8]) -> io::Result<()> {
    use std::io::Write;
    write_atomic_with(target, |f| f.write_all(bytes))
}

/// Lets `write` fill a temporary file beside `target`, then fsyncs and renames it into place.
/// On any error the temporary file is removed and `target` is left as it was.
pub fn write_atomic_with(
    target: &Path,
    write: impl FnOnce(&mut std::fs::File) -> io::Result<()>,
) -> io::Result<()> {
    let tmp = temp_path_for(target);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        write(&mut f)?;
        f.sync_all()?;
        std::fs::rename(&tmp, target)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Replaces directory `target` by a directory that `fill` populates: `fill` writes into a
/// temporary sibling, which then takes `target`'s place (the old one is removed first). On
/// error the temporary directory is removed and `target` is left as it was.
pub fn replace_dir_with(
    target: &Path,
    fill: impl FnOnce(&Path) -> io::Result<()>,
) -> io::Result<()> {
    let tmp = temp_path_for(target);
    let result = (|| {
        std::fs::create_dir_all(&tmp)?;
        fill(&tmp)?;
        if target.exists() {
            std::fs::remove_dir_all(target)?;
        }
        std::fs::rename(&tmp, target)
    })();
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("facevo-fsutil-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("a.txt");
        write_atomic(&target, b"one").unwrap();
        write_atomic(&target, b"two").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(names.len(), 1);
        let failed = write_atomic_with(&target, |f| {
            use std::io::Write;
            f.write_all(b"partial")?;
            Err(io::Error::other("injected"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read(&target).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        let seq = dir.join("seq");
        replace_dir_with(&seq, |d| std::fs::write(d.join("a"), "1")).unwrap();
        assert!(replace_dir_with(&seq, |_| Err(io::Error::other("no"))).is_err());
        assert_eq!(std::fs::read(seq.join("a")).unwrap(), b"1");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
