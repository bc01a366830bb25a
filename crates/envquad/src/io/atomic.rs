//! All-or-nothing file writes: write a temporary file beside the target, then rename it.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// Distinguishes temporary files of concurrent writes from one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Symbolic links followed before a chain is taken to be a loop (Linux's own limit).
const MAX_LINK_DEPTH: usize = 40;

/// Writes a file so that it either appears complete at `path` or not at all.
///
/// `write` receives a buffered writer on a new temporary file in the same directory as the
/// file to replace, named `.tmp-{process id}-{n}.{file name}` (so it keeps the extension).
/// When it returns `Ok`, the data is flushed and synced and the temporary file renamed over
/// that file (replacing an existing one, atomically on POSIX file systems). If `write`, the
/// flush or the rename fails, or `write` panics, the temporary file is removed and `path` is
/// left as it was. Errors are [`Error::Io`] naming `path`.
///
/// The file replaced is the one [`check_output_path`] resolves: a symbolic link is followed
/// (the link stays, the file it points to is replaced), and an existing target that is not a
/// regular file — a directory, FIFO, device or socket — is refused before anything is
/// written, since renaming over it would silently turn it into a plain file.
pub fn write_atomically(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    let target = check_output_path(path)?;
    let (temp_path, file) = create_temp_beside(path, &target)?;
    let guard = RemoveOnDrop(Some(temp_path));
    let result = (|| -> std::io::Result<()> {
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        let file: File = out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(guard.path(), &target)
    })();
    match result {
        Ok(()) => {
            guard.disarm();
            Ok(())
        }
        Err(e) => Err(Error::io(path, e)),
    }
}

/// Checks, before any work is done, that [`write_atomically`] can write `path`, and returns
/// the file it would replace: `path` with its symbolic links followed.
///
/// Refused, as an [`Error::Io`] naming `path`: a path without a file name, a folder that does
/// not exist or is not a folder, and an existing target that is not a regular file (a
/// directory, FIFO, character or block device, socket). A target that does not exist yet is
/// fine. Commands with several outputs call this for each before writing the first, so a bad
/// location cannot fail them half-way.
pub fn check_output_path(path: &Path) -> Result<PathBuf> {
    let target = resolve_links(path)?;
    if target.file_name().is_none() {
        return Err(refusal(path, std::io::ErrorKind::InvalidInput, "the path does not name a file".into()));
    }
    let dir = parent_dir(&target);
    match std::fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(refusal(path, std::io::ErrorKind::NotADirectory, format!("{} is not a folder", dir.display()))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(refusal(path, std::io::ErrorKind::NotFound, format!("the folder {} does not exist", dir.display())))
        }
        Err(e) => return Err(Error::io(path, e)),
    }
    match std::fs::symlink_metadata(&target) {
        Ok(m) if m.is_file() => Ok(target),
        Ok(m) => {
            let via = if target != path { format!(" (the link leads to {})", target.display()) } else { String::new() };
            Err(refusal(
                path,
                std::io::ErrorKind::InvalidInput,
                format!("exists and is {}, not a regular file{via}; refusing to replace it", file_kind(&m.file_type())),
            ))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(target),
        Err(e) => Err(Error::io(path, e)),
    }
}

/// Follows `path`'s chain of symbolic links to the path it ends at (which need not exist: a
/// dangling link names the file to create). Relative link targets are taken from the link's
/// own folder.
fn resolve_links(path: &Path) -> Result<PathBuf> {
    let mut current = path.to_path_buf();
    for _ in 0..MAX_LINK_DEPTH {
        match std::fs::symlink_metadata(&current) {
            Ok(m) if m.file_type().is_symlink() => {
                let next = std::fs::read_link(&current).map_err(|e| Error::io(path, e))?;
                current = if next.is_absolute() { next } else { parent_dir(&current).join(next) };
            }
            _ => return Ok(current),
        }
    }
    Err(refusal(path, std::io::ErrorKind::InvalidInput, format!("more than {MAX_LINK_DEPTH} symbolic links in a row (a loop?)")))
}

/// The folder holding `path` (`.` for a bare file name).
fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// An [`Error::Io`] naming `path` with `message` as the OS-style reason.
fn refusal(path: &Path, kind: std::io::ErrorKind, message: String) -> Error {
    Error::io(path, std::io::Error::new(kind, message))
}

/// "a directory", "a FIFO", ... for the error message.
fn file_kind(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "a special file"
    }
}

/// Creates a new temporary file in `target`'s folder, named after it (same extension);
/// errors name `path`, the name the caller gave.
fn create_temp_beside(path: &Path, target: &Path) -> Result<(PathBuf, File)> {
    let file_name = target.file_name().ok_or_else(|| refusal(path, std::io::ErrorKind::InvalidInput, "the path does not name a file".into()))?;
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut temp_name = std::ffi::OsString::from(format!(".tmp-{}-{n}.", std::process::id()));
    temp_name.push(file_name);
    let dir = parent_dir(target);
    remove_stale_temporaries(&dir);
    let temp_path = dir.join(temp_name);
    let file = OpenOptions::new().write(true).create_new(true).open(&temp_path).map_err(|e| Error::io(path, e))?;
    Ok((temp_path, file))
}

/// Removes the temporary files that dead processes left in `dir`: `.tmp-{pid}-{n}.{name}`
/// regular files whose process no longer runs (a write cut short by `kill -9` or a power
/// cut, which no destructor could clean up). Linux only, where `/proc/{pid}` says whether a
/// process runs; elsewhere, or without `/proc`, nothing is removed. A temporary file of a
/// running process — this one included — is left alone, and so is anything else: failures
/// here are ignored (the write itself reports its own).
pub fn remove_stale_temporaries(dir: &Path) {
    if !cfg!(target_os = "linux") || !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(stale_temp_pid) else { continue };
        if pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        if entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// The process id in a temporary file's name `.tmp-{pid}-{n}.{name}`, or `None` for any
/// other name.
fn stale_temp_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix(".tmp-")?;
    let (pid, rest) = rest.split_once('-')?;
    let (n, file) = rest.split_once('.')?;
    let digits = |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
    (digits(pid) && digits(n) && !file.is_empty()).then(|| pid.parse().ok()).flatten()
}

/// Several output files written all or nothing, for commands with more than one output
/// (an image and its sidecars, a rule and its history).
///
/// [`OutputBatch::stage`] writes each file in full to a temporary file beside its target
/// (through any writer that takes a path, e.g. [`super::write_exr`]); only
/// [`OutputBatch::commit`] renames them into place, one after the other. A failure while
/// staging — or dropping the batch uncommitted — removes every temporary file and leaves
/// all targets as they were.
#[derive(Default)]
pub struct OutputBatch {
    /// (name given by the caller, file to replace, its staged temporary file).
    staged: Vec<(PathBuf, PathBuf, RemoveOnDrop)>,
}

impl OutputBatch {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// Writes `path`'s future contents: `write` is given the path of a temporary file with the
    /// same extension to write to. Errors about that temporary file are reported as `path`'s.
    pub fn stage(&mut self, path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
        let target = check_output_path(path)?;
        let (temp_path, file) = create_temp_beside(path, &target)?;
        drop(file);
        let guard = RemoveOnDrop(Some(temp_path));
        write(guard.path()).map_err(|e| rename_error_path(e, guard.path(), path))?;
        self.staged.push((path.to_path_buf(), target, guard));
        Ok(())
    }

    /// Renames every staged file into place, in the order staged. The targets are checked
    /// again first ([`check_output_path`]), so a FIFO or folder that appeared meanwhile is
    /// refused before any of them is replaced.
    pub fn commit(self) -> Result<()> {
        for (path, target, _) in &self.staged {
            if check_output_path(path)? != *target {
                return Err(refusal(path, std::io::ErrorKind::Other, "the output path changed while it was being written".into()));
            }
        }
        for (path, target, guard) in self.staged {
            std::fs::rename(guard.path(), &target).map_err(|e| Error::io(&path, e))?;
            guard.disarm();
        }
        Ok(())
    }
}

/// `e` with the temporary file's name replaced by the name the caller gave.
fn rename_error_path(e: Error, temp: &Path, path: &Path) -> Error {
    match e {
        Error::Io { path: p, source } if p == temp => Error::io(path, source),
        Error::Format { path: p, message } if p == temp => Error::format(path, message),
        Error::Unsupported { path: p, message } if p == temp => Error::unsupported(path, message),
        other => other,
    }
}

/// Removes the temporary file when dropped, unless disarmed after a successful rename.
struct RemoveOnDrop(Option<PathBuf>);

impl RemoveOnDrop {
    fn path(&self) -> &Path {
        self.0.as_deref().expect("temporary path present until disarmed")
    }
    fn disarm(mut self) {
        self.0 = None;
    }
}

impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = std::fs::remove_file(p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    #[test]
    fn temporaries_of_dead_processes_are_removed_on_the_next_write() {
        let dir = tempfile::tempdir().unwrap();
        // A process that has exited: its id is free (until reused, when its file is kept).
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let alive = std::process::id();
        let stale = format!(".tmp-{dead}-0.out.exr");
        let live = format!(".tmp-{alive}-999999.out.exr");
        let other = [".tmp-x-1.a", ".tmp-12-.a", "tmp-1-1.a", ".tmp-1-1"];
        for n in [stale.as_str(), live.as_str()].iter().chain(other.iter()) {
            std::fs::write(dir.path().join(n), b"partial").unwrap();
        }
        // A folder of that name is not a temporary file of ours.
        std::fs::create_dir(dir.path().join(format!(".tmp-{dead}-1.d"))).unwrap();
        write_atomically(&dir.path().join("new.txt"), |w| w.write_all(b"x")).unwrap();
        let left = entries(dir.path());
        if cfg!(target_os = "linux") && !Path::new(&format!("/proc/{dead}")).exists() {
            assert!(!left.contains(&stale), "{left:?}");
        }
        assert!(left.contains(&live), "{left:?}");
        for n in other {
            assert!(left.contains(&n.to_string()), "{n}: {left:?}");
        }
        assert!(left.contains(&format!(".tmp-{dead}-1.d")), "{left:?}");
        assert_eq!(stale_temp_pid(".tmp-123-4.x.png"), Some(123));
        assert_eq!(stale_temp_pid(".tmp-123-4x.png"), None);
    }

    #[test]
    fn success_writes_file_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.bin");
        write_atomically(&p, |w| w.write_all(b"hello")).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"hello");
        write_atomically(&p, |w| w.write_all(b"replaced")).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"replaced");
        assert_eq!(entries(dir.path()), vec!["out.bin".to_string()]);
    }

    #[test]
    fn failing_closure_leaves_nothing_and_keeps_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.bin");
        let err = write_atomically(&p, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("disk on fire"))
        })
        .unwrap_err();
        assert!(matches!(err, Error::Io { .. }), "{err:?}");
        assert!(err.to_string().contains("out.bin") && err.to_string().contains("disk on fire"), "{err}");
        assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));

        std::fs::write(&p, b"old").unwrap();
        assert!(write_atomically(&p, |_| Err(std::io::Error::other("no"))).is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(entries(dir.path()), vec!["out.bin".to_string()]);
    }

    #[test]
    fn panicking_closure_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.bin");
        let r = std::panic::catch_unwind(|| write_atomically(&p, |_| panic!("boom")));
        assert!(r.is_err());
        assert!(entries(dir.path()).is_empty());
    }

    #[test]
    fn missing_directory_is_io_error_naming_path() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("no/such/dir/out.bin");
        let err = write_atomically(&p, |w| w.write_all(b"x")).unwrap_err();
        assert!(matches!(err, Error::Io { .. }), "{err:?}");
        assert!(err.to_string().contains("no/such/dir/out.bin"), "{err}");
        assert!(entries(dir.path()).is_empty());
    }

    #[test]
    fn target_is_a_directory_fails_and_cleans_up() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub");
        std::fs::create_dir(&p).unwrap();
        std::fs::write(p.join("keep"), b"k").unwrap();
        assert!(write_atomically(&p, |w| w.write_all(b"x")).is_err());
        assert_eq!(entries(dir.path()), vec!["sub".to_string()]);
    }

    #[test]
    fn a_symlink_is_followed_and_stays_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.txt");
        std::fs::write(&real, b"old").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink("real.txt", &link).unwrap();
        write_atomically(&link, |w| w.write_all(b"new")).unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link was replaced");
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
        // A dangling link creates the file it names.
        let dangling = dir.path().join("dangling.txt");
        std::os::unix::fs::symlink(dir.path().join("made.txt"), &dangling).unwrap();
        write_atomically(&dangling, |w| w.write_all(b"made")).unwrap();
        assert_eq!(std::fs::read(dir.path().join("made.txt")).unwrap(), b"made");
        assert!(std::fs::symlink_metadata(&dangling).unwrap().file_type().is_symlink());
        assert_eq!(entries(dir.path()), vec!["dangling.txt", "link.txt", "made.txt", "real.txt"]);
    }

    #[test]
    fn a_fifo_or_a_link_to_one_is_refused_and_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        match std::process::Command::new("mkfifo").arg(&fifo).status() {
            Ok(s) if s.success() => {}
            _ => {
                eprintln!("skipping: mkfifo unavailable");
                return;
            }
        }
        let err = write_atomically(&fifo, |w| w.write_all(b"x")).unwrap_err();
        assert!(matches!(err, Error::Io { .. }), "{err:?}");
        let msg = err.to_string();
        assert!(msg.contains("fifo") && msg.contains("FIFO") && msg.contains("not a regular file"), "{msg}");
        let link = dir.path().join("to_fifo");
        std::os::unix::fs::symlink(&fifo, &link).unwrap();
        let msg = write_atomically(&link, |w| w.write_all(b"x")).unwrap_err().to_string();
        assert!(msg.contains("to_fifo") && msg.contains("the link leads to"), "{msg}");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced");
        assert_eq!(entries(dir.path()), vec!["fifo", "to_fifo"]);
    }

    #[test]
    fn check_output_path_names_the_missing_or_non_folder() {
        let dir = tempfile::tempdir().unwrap();
        let msg = check_output_path(&dir.path().join("nodir/out.csv")).unwrap_err().to_string();
        assert!(msg.contains("nodir/out.csv") && msg.contains("does not exist"), "{msg}");
        let file = dir.path().join("plain");
        std::fs::write(&file, b"").unwrap();
        let msg = check_output_path(&file.join("out.csv")).unwrap_err().to_string();
        assert!(msg.contains("plain/out.csv") && msg.contains("is not a folder"), "{msg}");
        let msg = check_output_path(dir.path()).unwrap_err().to_string();
        assert!(msg.contains("is a directory"), "{msg}");
        assert_eq!(check_output_path(&file).unwrap(), file);
    }

    #[test]
    fn a_batch_appears_all_at_once_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
        std::fs::write(&a, b"old a").unwrap();
        let mut batch = OutputBatch::new();
        batch.stage(&a, |p| write_atomically(p, |w| w.write_all(b"new a"))).unwrap();
        let err = batch.stage(&b, |p| Err(Error::io(p, std::io::Error::other("disk on fire")))).unwrap_err();
        assert!(err.to_string().contains("b.txt: disk on fire"), "named by the caller's path: {err}");
        drop(batch);
        assert_eq!(std::fs::read(&a).unwrap(), b"old a", "nothing replaced before commit");
        assert_eq!(entries(dir.path()), vec!["a.txt"]);

        let mut batch = OutputBatch::new();
        batch.stage(&a, |p| write_atomically(p, |w| w.write_all(b"new a"))).unwrap();
        batch.stage(&b, |p| write_atomically(p, |w| w.write_all(b"new b"))).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        batch.commit().unwrap();
        assert_eq!((std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap()), (b"new a".to_vec(), b"new b".to_vec()));
        assert_eq!(entries(dir.path()), vec!["a.txt", "b.txt"]);
    }
}
