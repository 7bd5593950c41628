//! All-or-nothing output: a command's files are one unit, committed into
//! the output directory together or not at all.
//!
//! # How a commit works
//!
//! 1. [`AtomicOutputs::new`] creates the output directory if needed and,
//!    inside it, a fresh *staging directory* `.tether-new-XXXXXX` (random
//!    name, created exclusively with mode 0700 by the `tempfile` crate). Every
//!    file is written there ([`AtomicOutputs::create`] opens it with
//!    `O_CREAT | O_EXCL`), so no predictable path is ever opened and a
//!    symbolic link planted by someone else is never followed.
//! 2. [`AtomicOutputs::commit`] takes an exclusive advisory lock
//!    (`flock(2)`) on the output directory itself, so that commits of
//!    several `tether` processes into one directory happen one after the
//!    other: **a second run waits** for the first one's commit (which takes
//!    milliseconds), then replaces its files. Both succeed; the directory
//!    holds the files of the run that committed last, never a mix. (On
//!    systems without `flock` the commits are not serialised across
//!    processes.)
//! 3. Under the lock, every file the command *owns* in the directory (see
//!    below) is checked first: one that is a directory (or anything else
//!    that is not a file or a symbolic link) stops the commit before any
//!    file is moved. Then the owned files of the previous run are moved
//!    aside into a second fresh directory `.tether-old-XXXXXX`, the new files
//!    are renamed from the staging directory to their final names, and only
//!    then is the old directory deleted. If any rename fails, every file
//!    already moved is moved back: **a failed commit leaves the previous
//!    outputs exactly as they were** (same files, same bytes).
//! 4. Interrupts: the `tether` command's SIGINT/SIGTERM handler calls
//!    [`interrupt`]. A commit that has begun is completed first (the
//!    handler waits for it), then the staging directories and tracked
//!    temporaries of unfinished outputs are removed, with the directories a
//!    run created if they are empty again. [`Interrupted`] says which
//!    directories were committed, so the message can say what is true.
//!
//! # Which files a command owns
//!
//! The *owned* names of an output directory are the file names the command
//! writes there ([`crate::output::RUN_OWNED_FILES`] for `tether run`:
//! `summary.json`, `timeseries.csv`, `run.mcap` and `contacts.csv`). A
//! commit replaces every owned file: one that this run does not produce
//! (e.g. `contacts.csv` of an earlier run with a structure) is removed, so
//! that every owned file comes from one run. Files with other names are
//! never touched.
//!
//! Only a process killed outright (SIGKILL, power loss) can leave a
//! `.tether-new-*` or `.tether-old-*` directory behind; if it dies in the
//! middle of a commit, the previous run's files are in `.tether-old-*`.
//!
//! # Test hook
//!
//! For tests only: the environment variable `TETHER_TEST_COMMIT_DELAY_MS`
//! makes every rename of a commit wait that many milliseconds first (as on
//! a slow network filesystem), so a test can interrupt a commit in the
//! middle. It has no other effect and is not meant for users.

use std::fs::{self, File, OpenOptions};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use crate::error::AppError;

/// The environment variable of the test hook that slows every rename of a
/// commit (milliseconds; see the module documentation).
pub const COMMIT_DELAY_ENV: &str = "TETHER_TEST_COMMIT_DELAY_MS";

/// Prefix of the staging directories (inside the output directory).
pub const STAGING_PREFIX: &str = ".tether-new-";
/// Prefix of the directories that hold the previous files during a commit.
pub const BACKUP_PREFIX: &str = ".tether-old-";

/// Temporary files (outside a staging directory) that exist now, removed
/// on an interrupt.
static LIVE_TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Staging directories that exist now, with the directories their run
/// created (innermost first): removed on an interrupt.
static LIVE_STAGING: Mutex<Vec<(PathBuf, Vec<PathBuf>)>> = Mutex::new(Vec::new());

/// Held for the whole of a commit; the interrupt handler takes it to wait
/// for a commit in progress. Holds the directories committed so far.
static COMMITS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Set by [`interrupt`]: no commit starts after it.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Records a temporary file so that an interrupt removes it.
pub fn track(path: &Path) {
    lock(&LIVE_TEMPORARIES).push(path.to_path_buf());
}

/// Forgets a temporary file (renamed or removed).
pub fn untrack(path: &Path) {
    lock(&LIVE_TEMPORARIES).retain(|p| p != path);
}

/// Removes every tracked temporary file and staging directory (and the
/// empty directories their runs created); returns how many temporaries and
/// staging directories were removed.
pub fn remove_tracked() -> usize {
    let mut n = 0;
    {
        let mut live = lock(&LIVE_TEMPORARIES);
        n += live.iter().filter(|p| fs::remove_file(p).is_ok()).count();
        live.clear();
    }
    let mut staging = lock(&LIVE_STAGING);
    for (dir, created) in staging.drain(..) {
        if fs::remove_dir_all(&dir).is_ok() {
            n += 1;
        }
        remove_empty_dirs(&created);
    }
    n
}

/// What [`interrupt`] found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Interrupted {
    /// Output directories whose commit had completed (their files are this
    /// run's, complete).
    pub committed: Vec<PathBuf>,
    /// Temporaries and staging directories removed (unfinished outputs).
    pub removed: usize,
}

impl Interrupted {
    /// The message for standard error: what was written, what was not.
    pub fn message(&self) -> String {
        if self.committed.is_empty() {
            "interrupted: no output was written (files already in the output directory are \
             unchanged)"
                .to_string()
        } else {
            let dirs: Vec<String> = self
                .committed
                .iter()
                .map(|d| d.display().to_string())
                .collect();
            format!(
                "interrupted: the complete outputs in {} had been written before the interrupt; \
                 anything else was not written",
                dirs.join(", ")
            )
        }
    }
}

/// Stops every output for an interrupt: waits for a commit in progress to
/// finish (it completes or rolls back), forbids new commits, removes the
/// temporaries and staging directories of unfinished outputs and reports
/// what had been committed. Called by the SIGINT/SIGTERM handler of the
/// `tether` command just before it exits; a commit started after this call
/// fails.
pub fn interrupt() -> Interrupted {
    INTERRUPTED.store(true, Ordering::SeqCst);
    // Waits for a commit in progress; keeps new ones out until the process
    // exits (the guard is leaked on purpose).
    let guard = lock(&COMMITS);
    let committed = guard.clone();
    std::mem::forget(guard);
    let removed = remove_tracked();
    Interrupted { committed, removed }
}

/// Whether [`interrupt`] has been called (the process is about to exit).
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Removes the directories in `created` (innermost first) while they are
/// empty.
fn remove_empty_dirs(created: &[PathBuf]) {
    for d in created {
        // Only succeeds if the directory is empty.
        if fs::remove_dir(d).is_err() {
            break;
        }
    }
}

/// Whether writing the outputs `owned` into `dir` would replace the file
/// `input` (e.g. a scenario file named `summary.json` inside its own output
/// directory): compares canonical paths, so links and `..` are seen
/// through. False when either does not exist.
pub fn would_replace(dir: &Path, owned: &[&str], input: &Path) -> bool {
    let (Ok(dir), Ok(input)) = (dir.canonicalize(), input.canonicalize()) else {
        return false;
    };
    owned.iter().any(|n| dir.join(n) == input)
}

/// The file of an output directory that a commit may replace: `None` when
/// absent, `Some(())` when it is a file or a symbolic link, an error when
/// it is something else (a directory, a socket, …) — tether never removes
/// those.
fn replaceable(path: &Path) -> Result<Option<()>, AppError> {
    match fs::symlink_metadata(path) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(AppError::output(path, e)),
        Ok(m) if m.is_file() || m.file_type().is_symlink() => Ok(Some(())),
        Ok(m) => {
            let what = if m.is_dir() {
                "a directory"
            } else {
                "not a regular file"
            };
            Err(AppError::output(
                path,
                io::Error::other(format!(
                    "{what} is in the way of an output file (tether replaces only files); \
                     nothing was written, the files already there are unchanged"
                )),
            ))
        }
    }
}

/// The exclusive `flock(2)` lock on an output directory, released when
/// dropped (the directory is closed).
struct DirLock {
    _file: Option<File>,
}

impl DirLock {
    /// Locks `dir`, waiting for another process's commit if need be.
    #[cfg(unix)]
    fn acquire(dir: &Path) -> io::Result<DirLock> {
        use rustix::fs::{flock, FlockOperation};
        let file = File::open(dir)?;
        if flock(&file, FlockOperation::NonBlockingLockExclusive).is_err() {
            flock(&file, FlockOperation::LockExclusive).map_err(io::Error::from)?;
        }
        Ok(DirLock { _file: Some(file) })
    }

    /// Without `flock`: no lock across processes.
    #[cfg(not(unix))]
    fn acquire(_dir: &Path) -> io::Result<DirLock> {
        Ok(DirLock { _file: None })
    }
}

/// The rename of a commit, slowed by the test hook [`COMMIT_DELAY_ENV`].
fn hooked_rename(from: &Path, to: &Path) -> io::Result<()> {
    if let Some(ms) = std::env::var(COMMIT_DELAY_ENV)
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
    fs::rename(from, to)
}

/// A set of files written into a private staging directory and committed
/// into the output directory together by [`commit`](Self::commit) (see the
/// module documentation).
#[derive(Debug)]
pub struct AtomicOutputs {
    dir: PathBuf,
    /// Directories this run created, innermost first.
    created_dirs: Vec<PathBuf>,
    /// The staging directory (removed with its contents when dropped).
    staging: Option<tempfile::TempDir>,
    /// The names written, in order.
    files: Vec<String>,
    /// The names owned in the output directory besides `files`.
    owned: Vec<String>,
}

impl AtomicOutputs {
    /// Prepares output into `dir`, creating it (and its parents) if
    /// missing; the command owns only the names it writes.
    pub fn new(dir: &Path) -> Result<Self, AppError> {
        Self::with_owned(dir, &[])
    }

    /// As [`new`](Self::new); the commit also removes the files named in
    /// `owned` that this run does not write (stale outputs of an earlier
    /// run of the same command).
    pub fn with_owned(dir: &Path, owned: &[&str]) -> Result<Self, AppError> {
        let created_dirs: Vec<PathBuf> = dir
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty() && fs::symlink_metadata(a).is_err())
            .map(Path::to_path_buf)
            .collect();
        fs::create_dir_all(dir).map_err(|e| AppError::output(dir, e))?;
        if !dir.is_dir() {
            return Err(AppError::output(
                dir,
                io::Error::other("exists and is not a directory"),
            ));
        }
        let staging = tempfile::Builder::new()
            .prefix(STAGING_PREFIX)
            .tempdir_in(dir)
            .map_err(|e| {
                remove_empty_dirs(&created_dirs);
                AppError::output(dir, e)
            })?;
        lock(&LIVE_STAGING).push((staging.path().to_path_buf(), created_dirs.clone()));
        Ok(AtomicOutputs {
            dir: dir.to_path_buf(),
            created_dirs,
            staging: Some(staging),
            files: Vec::new(),
            owned: owned.iter().map(|s| s.to_string()).collect(),
        })
    }

    /// The output directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The staging directory the files are written to before the commit.
    pub fn staging_dir(&self) -> &Path {
        self.staging.as_ref().map_or(&self.dir, |s| s.path())
    }

    /// Creates the file for the final name `name` (a plain file name) in
    /// the staging directory — exclusively: an existing file or link there
    /// is an error — and returns it open for writing.
    pub fn create(&mut self, name: &str) -> Result<File, AppError> {
        if name.is_empty()
            || name.contains(['/', '\\'])
            || name == "."
            || name == ".."
            || self.files.iter().any(|f| f == name)
        {
            return Err(AppError::output(
                self.dir.join(name),
                io::Error::new(io::ErrorKind::InvalidInput, "not a new plain file name"),
            ));
        }
        let path = self.staging_dir().join(name);
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(|e| AppError::output(&path, e))?;
        self.files.push(name.to_string());
        Ok(file)
    }

    /// Commits the files into the output directory (see the module
    /// documentation): on success every owned file there is this run's; on
    /// failure the directory is as it was. Returns the final paths.
    pub fn commit(self) -> Result<Vec<PathBuf>, AppError> {
        self.commit_with(&mut hooked_rename)
    }

    /// [`commit`](Self::commit) with the rename function given (tests
    /// inject failures through it).
    fn commit_with(
        mut self,
        rename: &mut dyn FnMut(&Path, &Path) -> io::Result<()>,
    ) -> Result<Vec<PathBuf>, AppError> {
        let mut commits = lock(&COMMITS);
        if INTERRUPTED.load(Ordering::SeqCst) {
            return Err(AppError::output(
                &self.dir,
                io::Error::new(io::ErrorKind::Interrupted, "interrupted before the commit"),
            ));
        }
        let _dir_lock = DirLock::acquire(&self.dir).map_err(|e| AppError::output(&self.dir, e))?;
        let staging = self.staging_dir().to_path_buf();
        // Every owned name: the new files, then the others.
        let mut names: Vec<String> = self.files.clone();
        for o in &self.owned {
            if !names.contains(o) {
                names.push(o.clone());
            }
        }
        // Check before moving anything.
        let mut present = Vec::new();
        for n in &names {
            if replaceable(&self.dir.join(n))?.is_some() {
                present.push(n.clone());
            }
        }
        let backup = if present.is_empty() {
            None
        } else {
            Some(
                tempfile::Builder::new()
                    .prefix(BACKUP_PREFIX)
                    .tempdir_in(&self.dir)
                    .map_err(|e| AppError::output(&self.dir, e))?,
            )
        };
        let mut moved_old: Vec<&String> = Vec::new();
        let mut moved_new: Vec<&String> = Vec::new();
        let mut failure: Option<AppError> = None;
        if let Some(b) = &backup {
            for n in &present {
                let (from, to) = (self.dir.join(n), b.path().join(n));
                if let Err(e) = rename(&from, &to) {
                    failure = Some(AppError::output(&from, e));
                    break;
                }
                moved_old.push(n);
            }
        }
        if failure.is_none() {
            for n in &self.files {
                let (from, to) = (staging.join(n), self.dir.join(n));
                if let Err(e) = rename(&from, &to) {
                    failure = Some(AppError::output(&to, e));
                    break;
                }
                moved_new.push(n);
            }
        }
        if let Some(err) = failure {
            // Roll back: the new files back into staging, the old ones back
            // in place.
            let mut stuck = Vec::new();
            for n in moved_new.iter().rev() {
                if fs::rename(self.dir.join(n), staging.join(n)).is_err() {
                    stuck.push((*n).clone());
                }
            }
            for n in moved_old.iter().rev() {
                let b = backup.as_ref().expect("files were moved into it");
                if fs::rename(b.path().join(n), self.dir.join(n)).is_err() {
                    stuck.push((*n).clone());
                }
            }
            if stuck.is_empty() {
                return Err(err);
            }
            // Keep the previous files where they are now and say so.
            let kept = backup.map(|b| b.keep());
            return Err(AppError::output(
                &self.dir,
                io::Error::other(format!(
                    "{err}; and the previous files {} could not be put back{}",
                    stuck.join(", "),
                    kept.map(|k| format!(": they are in {}", k.display()))
                        .unwrap_or_default()
                )),
            ));
        }
        // Committed. The previous files go; the staging directory is empty.
        drop(backup);
        #[cfg(unix)]
        if let Ok(d) = File::open(&self.dir) {
            let _ = d.sync_all();
        }
        commits.push(self.dir.clone());
        self.forget_staging();
        Ok(self.files.iter().map(|n| self.dir.join(n)).collect())
    }

    /// Removes the staging directory and forgets it.
    fn forget_staging(&mut self) {
        if let Some(s) = self.staging.take() {
            let path = s.path().to_path_buf();
            drop(s);
            lock(&LIVE_STAGING).retain(|(p, _)| *p != path);
        }
    }
}

impl Drop for AtomicOutputs {
    /// An uncommitted set: its staging directory is removed, and the
    /// directories this run created if they are empty again.
    fn drop(&mut self) {
        if self.staging.is_some() {
            self.forget_staging();
            remove_empty_dirs(&self.created_dirs);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn commit_renames_all() {
        let d = tempfile::tempdir().unwrap();
        let mut o = AtomicOutputs::new(d.path()).unwrap();
        writeln!(o.create("a.txt").unwrap(), "a").unwrap();
        writeln!(o.create("b.txt").unwrap(), "b").unwrap();
        assert!(o.staging_dir().join("a.txt").exists());
        assert!(!d.path().join("a.txt").exists());
        let paths = o.commit().unwrap();
        assert_eq!(paths.len(), 2);
        assert_eq!(names(d.path()), ["a.txt", "b.txt"]);
        assert_eq!(fs::read_to_string(d.path().join("b.txt")).unwrap(), "b\n");
    }

    #[test]
    fn drop_removes_staging_and_created_dir() {
        let d = tempfile::tempdir().unwrap();
        let sub = d.path().join("new/out");
        {
            let mut o = AtomicOutputs::new(&sub).unwrap();
            writeln!(o.create("a.txt").unwrap(), "a").unwrap();
        }
        assert!(!d.path().join("new").exists());
        // An existing directory is kept, with its old files.
        fs::write(d.path().join("a.txt"), "old").unwrap();
        {
            let mut o = AtomicOutputs::new(d.path()).unwrap();
            writeln!(o.create("a.txt").unwrap(), "new").unwrap();
        }
        assert_eq!(fs::read_to_string(d.path().join("a.txt")).unwrap(), "old");
        assert_eq!(names(d.path()), ["a.txt"]);
    }

    /// A rename failing at any point of the commit leaves the previous files
    /// exactly as they were, and no trace of the failed run.
    #[test]
    fn failed_commit_at_any_rename_restores_the_previous_files() {
        for fail_at in 0..5 {
            let d = tempfile::tempdir().unwrap();
            fs::write(d.path().join("a.txt"), "old a").unwrap();
            fs::write(d.path().join("b.txt"), "old b").unwrap();
            fs::write(d.path().join("stale.txt"), "old stale").unwrap();
            fs::write(d.path().join("mine.txt"), "not owned").unwrap();
            let mut o = AtomicOutputs::with_owned(d.path(), &["stale.txt"]).unwrap();
            writeln!(o.create("a.txt").unwrap(), "new a").unwrap();
            writeln!(o.create("b.txt").unwrap(), "new b").unwrap();
            let mut k = 0;
            let mut rename = |from: &Path, to: &Path| {
                k += 1;
                if k - 1 == fail_at {
                    Err(io::Error::other("injected"))
                } else {
                    fs::rename(from, to)
                }
            };
            let e = o.commit_with(&mut rename).unwrap_err();
            assert!(e.to_string().contains("injected"), "{e}");
            assert_eq!(
                names(d.path()),
                ["a.txt", "b.txt", "mine.txt", "stale.txt"],
                "fail at {fail_at}"
            );
            for (n, text) in [
                ("a.txt", "old a"),
                ("b.txt", "old b"),
                ("stale.txt", "old stale"),
                ("mine.txt", "not owned"),
            ] {
                assert_eq!(fs::read_to_string(d.path().join(n)).unwrap(), text);
            }
        }
    }

    #[test]
    fn commit_removes_stale_owned_files_only() {
        let d = tempfile::tempdir().unwrap();
        fs::write(d.path().join("stale.txt"), "old").unwrap();
        fs::write(d.path().join("mine.txt"), "user's").unwrap();
        let mut o = AtomicOutputs::with_owned(d.path(), &["a.txt", "stale.txt"]).unwrap();
        writeln!(o.create("a.txt").unwrap(), "a").unwrap();
        o.commit().unwrap();
        assert_eq!(names(d.path()), ["a.txt", "mine.txt"]);
    }

    #[test]
    fn a_directory_in_the_way_stops_the_commit_before_anything_moves() {
        let d = tempfile::tempdir().unwrap();
        fs::write(d.path().join("a.txt"), "old a").unwrap();
        fs::create_dir(d.path().join("b.txt")).unwrap();
        fs::write(d.path().join("b.txt/x"), "inside").unwrap();
        let mut o = AtomicOutputs::new(d.path()).unwrap();
        writeln!(o.create("a.txt").unwrap(), "new a").unwrap();
        writeln!(o.create("b.txt").unwrap(), "new b").unwrap();
        let e = o.commit().unwrap_err().to_string();
        assert!(e.contains("b.txt") && e.contains("a directory"), "{e}");
        assert_eq!(names(d.path()), ["a.txt", "b.txt"]);
        assert_eq!(fs::read_to_string(d.path().join("a.txt")).unwrap(), "old a");
        assert_eq!(
            fs::read_to_string(d.path().join("b.txt/x")).unwrap(),
            "inside"
        );
    }

    #[cfg(unix)]
    #[test]
    fn planted_links_are_not_followed() {
        let d = tempfile::tempdir().unwrap();
        let victim = d.path().join("victim");
        fs::write(&victim, "precious").unwrap();
        let out = d.path().join("out");
        fs::create_dir(&out).unwrap();
        // A link at an output name is replaced, its target untouched.
        std::os::unix::fs::symlink(&victim, out.join("a.txt")).unwrap();
        let mut o = AtomicOutputs::new(&out).unwrap();
        // A link planted in the staging directory makes `create` fail
        // rather than write through it.
        std::os::unix::fs::symlink(&victim, o.staging_dir().join("b.txt")).unwrap();
        assert!(o.create("b.txt").is_err());
        writeln!(o.create("a.txt").unwrap(), "new").unwrap();
        o.commit().unwrap();
        assert_eq!(fs::read_to_string(&victim).unwrap(), "precious");
        assert_eq!(fs::read_to_string(out.join("a.txt")).unwrap(), "new\n");
        assert!(!fs::symlink_metadata(out.join("a.txt"))
            .unwrap()
            .file_type()
            .is_symlink());
    }

    #[test]
    fn replace_check_sees_through_paths() {
        let d = tempfile::tempdir().unwrap();
        fs::write(d.path().join("summary.json"), "name = \"x\"").unwrap();
        let sub = d.path().join("sub");
        fs::create_dir(&sub).unwrap();
        let input = sub.join("../summary.json");
        assert!(would_replace(d.path(), &["summary.json"], &input));
        assert!(!would_replace(&sub, &["summary.json"], &input));
        assert!(!would_replace(d.path(), &["run.mcap"], &input));
    }
}
