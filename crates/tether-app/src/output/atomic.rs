//! All-or-nothing output: files are written under temporary names in the
//! output directory and renamed to their final names only when every one of
//! them is complete.
//!
//! A temporary name is `.<final name>.tmp-<pid>` (hidden, and never the name
//! of a complete output). Dropping an [`AtomicOutputs`] without
//! [`commit`](AtomicOutputs::commit)ting removes its temporaries, and the
//! output directory (and its parents) too if this run created them and
//! they are empty again. Every live temporary is also recorded in a
//! process-wide list, which [`remove_tracked`] empties (the `tether`
//! command calls it from its SIGINT/SIGTERM handler before exiting with
//! status 130). Only a process killed outright (SIGKILL) may leave
//! temporaries behind — and never a file with a final name written by the
//! interrupted run.
//!
//! Files of a previous run in the same directory are left alone by a failed
//! run and replaced, each by one rename, by a successful one.

use std::fs::{self, File, OpenOptions};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::AppError;

/// Temporaries that exist now, removed on an interrupt.
static LIVE_TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Records a temporary file so that an interrupt removes it.
pub fn track(path: &Path) {
    let mut live = LIVE_TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner());
    live.push(path.to_path_buf());
}

/// Forgets a temporary file (renamed or removed).
pub fn untrack(path: &Path) {
    let mut live = LIVE_TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner());
    live.retain(|p| p != path);
}

/// Removes every tracked temporary file; returns how many were removed.
pub fn remove_tracked() -> usize {
    let mut live = LIVE_TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner());
    let n = live.iter().filter(|p| fs::remove_file(p).is_ok()).count();
    live.clear();
    n
}

/// One file being written: its temporary and final paths.
#[derive(Debug, Clone)]
struct Pending {
    tmp: PathBuf,
    fin: PathBuf,
}

/// A set of files written to temporary names in one directory, renamed to
/// their final names together by [`commit`](Self::commit).
#[derive(Debug)]
pub struct AtomicOutputs {
    dir: PathBuf,
    /// Directories this run created, innermost first.
    created_dirs: Vec<PathBuf>,
    files: Vec<Pending>,
    committed: bool,
}

/// The temporary name used for the final name `name`:
/// `.<name>.tmp-<pid>`.
pub fn temp_name(name: &str) -> String {
    format!(".{name}.tmp-{}", std::process::id())
}

impl AtomicOutputs {
    /// Prepares output into `dir`, creating it (and its parents) if missing.
    pub fn new(dir: &Path) -> Result<Self, AppError> {
        let created_dirs: Vec<PathBuf> = dir
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
            .map(Path::to_path_buf)
            .collect();
        fs::create_dir_all(dir).map_err(|e| AppError::output(dir, e))?;
        if !dir.is_dir() {
            return Err(AppError::output(
                dir,
                io::Error::other("exists and is not a directory"),
            ));
        }
        Ok(AtomicOutputs {
            dir: dir.to_path_buf(),
            created_dirs,
            files: Vec::new(),
            committed: false,
        })
    }

    /// The output directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Creates the temporary file for the final name `name` (a plain file
    /// name inside the directory) and returns it open for writing.
    pub fn create(&mut self, name: &str) -> Result<File, AppError> {
        let tmp = self.dir.join(temp_name(name));
        let fin = self.dir.join(name);
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(&tmp)
            .map_err(|e| AppError::output(&tmp, e))?;
        track(&tmp);
        self.files.push(Pending { tmp, fin });
        Ok(file)
    }

    /// Renames every temporary to its final name. If a rename fails, the
    /// files already renamed by this call are removed again, so no partial
    /// set of this run's outputs is left. Returns the final paths.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, AppError> {
        let mut done: Vec<PathBuf> = Vec::with_capacity(self.files.len());
        for f in &self.files {
            if let Err(e) = fs::rename(&f.tmp, &f.fin) {
                for d in &done {
                    let _ = fs::remove_file(d);
                }
                return Err(AppError::output(&f.fin, e));
            }
            untrack(&f.tmp);
            done.push(f.fin.clone());
        }
        self.committed = true;
        Ok(done)
    }
}

impl Drop for AtomicOutputs {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        for f in &self.files {
            let _ = fs::remove_file(&f.tmp);
            untrack(&f.tmp);
        }
        for d in &self.created_dirs {
            // Only succeeds if the directory is empty.
            if fs::remove_dir(d).is_err() {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn commit_renames_all() {
        let d = tempfile::tempdir().unwrap();
        let mut o = AtomicOutputs::new(d.path()).unwrap();
        writeln!(o.create("a.txt").unwrap(), "a").unwrap();
        writeln!(o.create("b.txt").unwrap(), "b").unwrap();
        assert!(d.path().join(temp_name("a.txt")).exists());
        assert!(!d.path().join("a.txt").exists());
        let paths = o.commit().unwrap();
        assert_eq!(paths.len(), 2);
        let names: Vec<_> = fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        assert_eq!(fs::read_to_string(d.path().join("b.txt")).unwrap(), "b\n");
    }

    #[test]
    fn drop_removes_temporaries_and_created_dir() {
        let d = tempfile::tempdir().unwrap();
        let sub = d.path().join("new/out");
        {
            let mut o = AtomicOutputs::new(&sub).unwrap();
            writeln!(o.create("a.txt").unwrap(), "a").unwrap();
        }
        assert!(!sub.exists());
        // An existing directory is kept, with its old files.
        fs::write(d.path().join("a.txt"), "old").unwrap();
        {
            let mut o = AtomicOutputs::new(d.path()).unwrap();
            writeln!(o.create("a.txt").unwrap(), "new").unwrap();
        }
        assert_eq!(fs::read_to_string(d.path().join("a.txt")).unwrap(), "old");
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn failed_commit_leaves_no_partial_set() {
        let d = tempfile::tempdir().unwrap();
        let mut o = AtomicOutputs::new(d.path()).unwrap();
        writeln!(o.create("a.txt").unwrap(), "a").unwrap();
        o.create("b.txt").unwrap();
        // Make the second rename fail: a non-empty directory at its final name.
        fs::create_dir(d.path().join("b.txt")).unwrap();
        fs::write(d.path().join("b.txt/x"), "").unwrap();
        assert!(o.commit().is_err());
        assert!(!d.path().join("a.txt").exists());
        assert!(!d.path().join(temp_name("a.txt")).exists());
        assert!(!d.path().join(temp_name("b.txt")).exists());
    }
}
