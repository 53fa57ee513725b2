//! Writing files safely.
//!
//! Two policies, one per kind of target:
//!
//! - **Files facevo manages** (outputs, manifests, journals and session files inside a
//!   directory facevo writes): [`write_atomic`] writes a temporary file beside the target, then
//!   renames it into place, so an interrupted run never leaves a truncated file. It replaces
//!   only regular files: a symlink, device, FIFO or directory in that place is not facevo's, and
//!   the write is refused with an error that says what is there.
//! - **A path the user names with `-o FILE`**: [`output_target`] / [`write_output`]. `-` is
//!   standard output; a regular file (or a new one) is replaced atomically as above; a
//!   character or block device, a FIFO or a socket is written through (opened and written,
//!   never replaced); a symlink is **followed**: the link stays and its target is written by the
//!   same rules (a link to a regular file replaces that file atomically, a link to
//!   `/dev/stdout` writes to standard output). A link to nothing and a directory are refused.
//!
//! Temporary names are `.NAME.PID.N.tmp` beside `NAME`; [`remove_temporaries`] clears those a
//! killed run left behind.
//!
//! Files are recognised by their content with [`sha256_hex`] (outputs in manifests, a rig's
//! source mesh).

use std::fs::{File, FileType};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// A temporary path in the same directory as `target` (so the rename is atomic), unique per
/// process and call: `.NAME.PID.N.tmp`.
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

/// Whether `file_name` is a temporary of `name` made by [`temp_path_for`].
fn is_temporary_of(file_name: &str, name: &str) -> bool {
    let Some(rest) = file_name
        .strip_prefix('.')
        .and_then(|r| r.strip_prefix(name))
        .and_then(|r| r.strip_prefix('.'))
        .and_then(|r| r.strip_suffix(".tmp"))
    else {
        return false;
    };
    let mut parts = rest.split('.');
    let digits =
        |p: Option<&str>| p.is_some_and(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()));
    digits(parts.next()) && digits(parts.next()) && parts.next().is_none()
}

/// Removes the temporaries (`.NAME.PID.N.tmp`, files or folders) that interrupted writes of
/// `names` left in `dir`, whoever made them: call it only while holding the lock that makes
/// this process the only writer of those names. Returns how many were removed. A missing
/// `dir` has none.
pub fn remove_temporaries<S: AsRef<str>>(dir: &Path, names: &[S]) -> io::Result<usize> {
    let read = match std::fs::read_dir(dir) {
        Ok(r) => r,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(named(dir, e)),
    };
    let mut removed = 0;
    for entry in read {
        let entry = entry.map_err(|e| named(dir, e))?;
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if !file_name.starts_with('.') || !file_name.ends_with(".tmp") {
            continue;
        }
        if names
            .iter()
            .any(|n| is_temporary_of(&file_name, n.as_ref()))
        {
            let path = entry.path();
            let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
            let r = if is_dir {
                std::fs::remove_dir_all(&path)
            } else {
                std::fs::remove_file(&path)
            };
            match r {
                Ok(()) => removed += 1,
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(e) => return Err(named(&path, e)),
            }
        }
    }
    Ok(removed)
}

/// Removes the temporaries an interrupted [`write_atomic`] of `target` left beside it (see
/// [`remove_temporaries`]; the caller must be the only writer of `target`).
pub fn remove_temporaries_of(target: &Path) -> io::Result<usize> {
    let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Ok(0);
    };
    let dir = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    remove_temporaries(dir, &[name])
}

/// `error` with `path` in front of its message.
pub fn named(path: &Path, error: io::Error) -> io::Error {
    io::Error::new(error.kind(), format!("{}: {error}", path.display()))
}

/// What a file type is, in words: "a symbolic link", "a FIFO", ….
pub fn kind_of(t: FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_symlink() {
        "a symbolic link"
    } else if t.is_dir() {
        "a directory"
    } else if t.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

/// Ok when `target` does not exist or is a regular file (not a symlink): the only things
/// [`write_atomic`] replaces. The error names the path and what is there.
pub fn check_replaceable(target: &Path) -> io::Result<()> {
    match std::fs::symlink_metadata(target) {
        Ok(m) if m.file_type().is_file() => Ok(()),
        Ok(m) => Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            format!(
                "{} is {}, not a file facevo wrote; facevo replaces only regular files here \
                 and leaves it alone (remove it, or write somewhere else)",
                target.display(),
                kind_of(m.file_type())
            ),
        )),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(named(target, e)),
    }
}

/// Writes `bytes` to `target` atomically (temporary file, fsync, rename). Refuses a target
/// that exists and is not a regular file ([`check_replaceable`]).
pub fn write_atomic(target: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(target, |f| f.write_all(bytes))
}

/// Lets `write` fill a temporary file beside `target`, then fsyncs and renames it into place.
/// On any error the temporary file is removed and `target` is left as it was. Refuses a
/// target that exists and is not a regular file ([`check_replaceable`]).
pub fn write_atomic_with(
    target: &Path,
    write: impl FnOnce(&mut std::fs::File) -> io::Result<()>,
) -> io::Result<()> {
    check_replaceable(target)?;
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

/// Where a user-named output (`-o FILE`) goes; see the module documentation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum OutputTarget {
    /// `-`.
    Stdout,
    /// A regular file, or a new one: replaced atomically. The path is the file itself (a
    /// symlink's resolved target).
    Replace(PathBuf),
    /// A device, FIFO or socket (directly or through a symlink): opened and written.
    Through(PathBuf),
}

/// Decides how `-o path` is written: `-` is standard output, a regular or new file is
/// replaced atomically, anything else that can be opened for writing is written through, and
/// symlinks are followed. A dangling symlink and a directory are errors naming the path.
pub fn output_target(path: &Path) -> io::Result<OutputTarget> {
    if path.as_os_str() == "-" {
        return Ok(OutputTarget::Stdout);
    }
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => {
            let is_link = std::fs::symlink_metadata(path).is_ok_and(|l| l.file_type().is_symlink());
            Ok(OutputTarget::Replace(if is_link {
                std::fs::canonicalize(path).map_err(|e| named(path, e))?
            } else {
                path.to_path_buf()
            }))
        }
        Ok(m) if m.is_dir() => Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{}: is a directory, expected a file to write",
                path.display()
            ),
        )),
        Ok(_) => Ok(OutputTarget::Through(path.to_path_buf())),
        Err(e) if e.kind() == io::ErrorKind::NotFound => match dangling_link(path) {
            Some(to) => Err(io::Error::new(
                io::ErrorKind::NotFound,
                format!(
                    "{}: is {to}; facevo writes through links but does not create their \
                     targets",
                    path.display()
                ),
            )),
            None => Ok(OutputTarget::Replace(path.to_path_buf())),
        },
        Err(e) => Err(named(path, e)),
    }
}

/// Opens a [`OutputTarget::Through`] target for writing (no create, no truncate).
pub fn open_through(path: &Path) -> io::Result<File> {
    File::options()
        .write(true)
        .open(path)
        .map_err(|e| named(path, e))
}

/// Writes `bytes` to a user-named output (`-o FILE`) by the rules of [`output_target`]. Errors
/// name the path.
pub fn write_output(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_output_with(path, |w| w.write_all(bytes))
}

/// [`write_output`] for output made while it is written (a population of 100 000 lines need not
/// be held in memory): `write` fills a buffered writer on standard output, the temporary file of
/// an atomic replacement, or the device written through. Errors name the path.
pub fn write_output_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let through = |w: &mut dyn Write| -> io::Result<()> {
        let mut w = io::BufWriter::new(w);
        write(&mut w)?;
        w.flush()
    };
    match output_target(path)? {
        OutputTarget::Stdout => through(&mut io::stdout().lock())
            .map_err(|e| io::Error::new(e.kind(), format!("standard output: {e}"))),
        OutputTarget::Replace(p) => write_atomic_with(&p, |f| through(f)).map_err(|e| named(&p, e)),
        OutputTarget::Through(p) => through(&mut open_through(&p)?).map_err(|e| named(&p, e)),
    }
}

/// Whether `a` and `b` name the same existing file (through symlinks; hard links included).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    matches!(
        (std::fs::canonicalize(a), std::fs::canonicalize(b)),
        (Ok(x), Ok(y)) if x == y
    )
}

/// Refuses `-o output` when it would replace a file the command reads: one of `inputs`
/// (each with what it is, for the message; through symlinks and hard links), or any path
/// inside one of `dirs` (a session or study directory, whose files facevo manages). `-` and
/// devices written through are never refused.
pub fn refuse_overwriting_inputs(
    output: &Path,
    inputs: &[(&str, &Path)],
    dirs: &[(&str, &Path)],
) -> io::Result<()> {
    let target = match output_target(output)? {
        OutputTarget::Replace(p) => p,
        OutputTarget::Stdout | OutputTarget::Through(_) => return Ok(()),
    };
    let refuse = |what: &str, input: &Path, how: &str| {
        Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            format!(
                "{}: {how} the {what} {}, which this command reads; refusing to write over it \
                 (name a file elsewhere with -o)",
                output.display(),
                input.display()
            ),
        ))
    };
    for &(what, input) in inputs {
        if same_file(&target, input) {
            return refuse(what, input, "is");
        }
    }
    // Where the file is or would be: its folder resolved (it may not exist yet).
    let resolved = match (target.parent(), target.file_name()) {
        (Some(parent), Some(name)) => {
            let parent = if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            };
            std::fs::canonicalize(parent).map(|p| p.join(name)).ok()
        }
        _ => None,
    };
    for &(what, dir) in dirs {
        if let (Some(file), Ok(dir_path)) = (&resolved, std::fs::canonicalize(dir)) {
            if file.starts_with(&dir_path) {
                return refuse(what, dir, "is inside");
            }
        }
    }
    Ok(())
}

/// Reads a whole input file of at most `limit` bytes. Endless or huge inputs (`/dev/zero`, a
/// wrong file) end in an error after `limit + 1` bytes instead of filling memory (callers add
/// the path).
pub fn read_limited(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    use std::io::Read;
    let file = File::open(path)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "more than {limit} bytes: expected an input file of at most that size (is it \
                 the right file?)"
            ),
        ));
    }
    Ok(bytes)
}

/// The largest small text input read whole (an archetype file, a list of participants: a few
/// kilobytes): the limit only stops a wrong or endless file.
pub const MAX_TEXT_INPUT_BYTES: u64 = 64 << 20;

/// [`read_limited`] for text: not UTF-8 is an error too.
pub fn read_limited_text(path: &Path, limit: u64) -> io::Result<String> {
    String::from_utf8(read_limited(path, limit)?)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("not UTF-8 text: {e}")))
}

/// Whether `dir` exists and holds anything: a session or study is only created in a new or
/// empty folder, so nothing already there is overwritten.
pub fn is_nonempty_dir(dir: &Path) -> io::Result<bool> {
    Ok(dir.exists() && std::fs::read_dir(dir)?.next().is_some())
}

/// Creates `dir` (and its parents) and proves it takes new files by creating and removing a
/// probe file in it. The error names the directory.
pub fn check_writable_dir(dir: &Path) -> io::Result<()> {
    let not_writable = |e: io::Error| {
        io::Error::new(
            e.kind(),
            format!("{}: output directory not writable: {e}", dir.display()),
        )
    };
    create_output_dir(dir).map_err(not_writable)?;
    let probe = temp_path_for(&dir.join(".facevo-probe"));
    let result = File::options()
        .write(true)
        .create_new(true)
        .open(&probe)
        .and_then(|mut f| f.write_all(b"probe"));
    let _ = std::fs::remove_file(&probe);
    result.map_err(not_writable)
}

/// "a symbolic link to TARGET, which does not exist" when `path` is a link to nothing.
fn dangling_link(path: &Path) -> Option<String> {
    let link = std::fs::symlink_metadata(path).ok()?;
    if !link.file_type().is_symlink() || std::fs::metadata(path).is_ok() {
        return None;
    }
    let to = std::fs::read_link(path).ok()?;
    Some(format!(
        "a symbolic link to {}, which does not exist",
        to.display()
    ))
}

/// Ok when `dir` can be an output directory: missing (it will be made) or a directory.
/// Something else in its place is an error that says what it is; the errors do not repeat
/// the path: callers name it.
pub fn check_output_dir(dir: &Path) -> io::Result<()> {
    let what = match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => kind_of(m.file_type()).to_string(),
        Err(_) => match dangling_link(dir) {
            Some(link) => link,
            None => return Ok(()),
        },
        Ok(_) => return Ok(()),
    };
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!("it is {what}, expected a directory to write into (name a new or existing one)"),
    ))
}

/// Creates output directory `dir` (and its parents) if missing, after
/// [`check_output_dir`].
pub fn create_output_dir(dir: &Path) -> io::Result<()> {
    check_output_dir(dir)?;
    std::fs::create_dir_all(dir)
}

/// An advisory lock on `path` (created if missing): exclusive or shared. When another process
/// holds it, `waiting` is called once and the call blocks until the lock is free.
pub fn lock_file(path: &Path, exclusive: bool, waiting: impl FnOnce()) -> io::Result<File> {
    let f = File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
        .map_err(|e| named(path, e))?;
    let tried = if exclusive {
        f.try_lock()
    } else {
        f.try_lock_shared()
    };
    match tried {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            waiting();
            if exclusive { f.lock() } else { f.lock_shared() }.map_err(|e| named(path, e))?;
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(named(path, e)),
    }
    Ok(f)
}

/// The files `dir/*.EXT`, sorted; a directory that does not exist has none (the folders of
/// per-user files appear with their first file).
pub fn files_with_extension(dir: &Path, ext: &str) -> io::Result<Vec<PathBuf>> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    let mut paths = Vec::new();
    for entry in entries {
        let path = entry?.path();
        if path.extension().is_some_and(|e| e == ext) {
            paths.push(path);
        }
    }
    paths.sort();
    Ok(paths)
}

/// SHA-256 (lower-case hex) of byte strings concatenated (a file, or a sequence's frames in
/// order).
pub fn sha256_hex<'a>(parts: impl IntoIterator<Item = &'a [u8]>) -> String {
    use sha2::Digest;
    let mut h = sha2::Sha256::new();
    for p in parts {
        h.update(p);
    }
    to_hex(&h.finalize())
}

/// Bytes as lower-case hex, two digits each.
pub fn to_hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("facevo-fsutil-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn limited_reads_stop_after_the_limit() {
        let dir = dir("limited");
        let file = dir.join("f");
        std::fs::write(&file, [7u8; 1000]).unwrap();
        assert_eq!(read_limited(&file, 1000).unwrap().len(), 1000);
        let e = read_limited(&file, 999).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidData);
        #[cfg(unix)]
        {
            let e = read_limited(Path::new("/dev/zero"), 3 << 20).unwrap_err();
            assert!(e.to_string().contains("more than 3145728 bytes"), "{e}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn outputs_over_inputs_or_inside_managed_folders_are_refused() {
        let dir = dir("inputs");
        let input = dir.join("skin.png");
        std::fs::write(&input, "texture").unwrap();
        let link = dir.join("alias.png");
        std::os::unix::fs::symlink(&input, &link).unwrap();
        let session = dir.join("s");
        std::fs::create_dir_all(session.join("gen-001")).unwrap();
        let inputs = [("texture", input.as_path())];
        let dirs = [("session", session.as_path())];
        let check = |out: &Path| refuse_overwriting_inputs(out, &inputs, &dirs);
        for out in [&input, &link] {
            let e = check(out).unwrap_err().to_string();
            assert!(
                e.contains("is the texture") && e.contains("skin.png"),
                "{e}"
            );
        }
        for out in [
            session.join("session.json"),
            session.join("gen-001/new.tsv"),
            dir.join("s/../s/x.csv"),
        ] {
            let e = check(&out).unwrap_err().to_string();
            assert!(e.contains("is inside the session"), "{e}");
        }
        // Elsewhere, standard output and devices are fine; nothing was written.
        for out in [
            dir.join("out.png"),
            dir.join("s.csv"),
            "-".into(),
            "/dev/null".into(),
        ] {
            check(&out).unwrap();
        }
        assert_eq!(std::fs::read(&input).unwrap(), b"texture");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = dir("atomic");
        let target = dir.join("a.txt");
        write_atomic(&target, b"one").unwrap();
        write_atomic(&target, b"two").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(names.len(), 1);
        let failed = write_atomic_with(&target, |f| {
            f.write_all(b"partial")?;
            Err(io::Error::other("injected"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read(&target).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn atomic_write_refuses_what_is_not_a_regular_file() {
        let dir = dir("refuse");
        let real = dir.join("real");
        std::fs::write(&real, "mine").unwrap();
        let link = dir.join("link");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let e = write_atomic(&link, b"x").unwrap_err().to_string();
        assert!(e.contains("symbolic link"), "{e}");
        assert_eq!(std::fs::read(&real).unwrap(), b"mine");
        assert!(write_atomic(&dir, b"x").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temporaries_of_a_name_are_recognised_and_removed() {
        assert!(is_temporary_of(".a.gif.123.0.tmp", "a.gif"));
        assert!(is_temporary_of(".a.9.12.tmp", "a"));
        assert!(!is_temporary_of(".a.gif.123.0.tmp", "a"));
        assert!(!is_temporary_of(".a.x.0.tmp", "a"));
        assert!(!is_temporary_of("a.1.2.tmp", "a"));
        let dir = dir("temps");
        std::fs::write(dir.join(".a.gif.1.2.tmp"), "x").unwrap();
        std::fs::create_dir_all(dir.join(".a.1.3.tmp")).unwrap();
        std::fs::write(dir.join(".a.1.3.tmp/frame_0000.png"), "x").unwrap();
        std::fs::write(dir.join(".b.gif.1.2.tmp"), "x").unwrap();
        std::fs::write(dir.join("notes.txt"), "x").unwrap();
        assert_eq!(remove_temporaries(&dir, &["a.gif", "a"]).unwrap(), 2);
        let mut left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, [".b.gif.1.2.tmp", "notes.txt"]);
        assert_eq!(remove_temporaries_of(&dir.join("b.gif")).unwrap(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn output_targets() {
        let dir = dir("targets");
        assert_eq!(output_target(Path::new("-")).unwrap(), OutputTarget::Stdout);
        let f = dir.join("f");
        assert_eq!(output_target(&f).unwrap(), OutputTarget::Replace(f.clone()));
        assert!(output_target(&dir).is_err());
        #[cfg(unix)]
        assert_eq!(
            output_target(Path::new("/dev/null")).unwrap(),
            OutputTarget::Through("/dev/null".into())
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn writable_directories_are_probed() {
        let dir = dir("probe");
        check_writable_dir(&dir.join("new/sub")).unwrap();
        assert_eq!(std::fs::read_dir(dir.join("new/sub")).unwrap().count(), 0);
        let file = dir.join("file");
        std::fs::write(&file, "x").unwrap();
        let e = check_writable_dir(&file.join("out"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not writable") && e.contains("file/out"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
