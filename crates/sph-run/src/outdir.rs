//! An output folder held by one run at a time, whose files always come
//! from one run.
//!
//! A run claims its folder before it writes anything: it takes an advisory
//! lock on `DIR/.lock` (held until the run ends; a second run into the
//! folder is refused), removes the temporary files that killed writers
//! left, and then removes every output an earlier run wrote there,
//! `summary.json` first. So at any kill point the folder holds files of
//! this run only, and `summary.json`, written last, marks a complete set.
//! A fresh run also writes `DIR/.run`, its run id, which its checkpoints
//! carry: `--resume DIR` refuses a checkpoint that another run wrote.

use crate::writer::{WriteError, disk};
use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};

/// The run id of the run that last started fresh in the folder.
pub const RUN_ID: &str = ".run";
/// The files this module writes (besides the lock, which stays).
pub(crate) const FILES: &[&str] = &[RUN_ID];

/// A claimed output folder; the lock is released when it is dropped.
#[derive(Debug)]
pub struct OutDir {
    path: PathBuf,
    _lock: File,
}

/// Why a folder could not be claimed.
#[derive(Debug, thiserror::Error)]
pub enum ClaimError {
    /// Another run holds the folder.
    #[error("{0}: another run is writing into this folder (its lock {0}/.lock is held)")]
    Busy(PathBuf),
    /// The folder cannot be created, locked or written.
    #[error("{path}: {source}")]
    Io {
        /// The folder or file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ClaimError + '_ {
    move |source| ClaimError::Io {
        path: path.to_path_buf(),
        source,
    }
}

impl OutDir {
    /// Creates `dir` if needed, takes its lock, proves it writable and
    /// removes the temporary files (`.NAME.tmp-PID`, `.write-test-PID`)
    /// that interrupted writers left behind (no other run can be writing: the lock is ours).
    pub fn claim(dir: &Path) -> Result<OutDir, ClaimError> {
        disk::create_dir_all(dir).map_err(io(dir))?;
        let lock_path = dir.join(".lock");
        let lock = disk::open_lock(&lock_path).map_err(io(&lock_path))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(ClaimError::Busy(dir.to_path_buf())),
            Err(TryLockError::Error(e)) => return Err(io(&lock_path)(e)),
        }
        crate::writer::prepare_dir(dir).map_err(io(dir))?;
        let out = OutDir {
            path: dir.to_path_buf(),
            _lock: lock,
        };
        out.remove_temporaries();
        Ok(out)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn remove_temporaries(&self) {
        for d in [self.path.clone(), self.path.join("vtk")] {
            let Ok(entries) = std::fs::read_dir(&d) else {
                continue;
            };
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with('.')
                    && (name.contains(".tmp-") || name.starts_with(".write-test-"))
                {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
    }

    /// Removes every output `outputs` names (the first first: the summary,
    /// whose absence marks the folder's set incomplete; a name ending in
    /// `/` is a folder), but those `keep` names (a resumed run continues
    /// its checkpoint, its VTK series and its run id).
    pub fn clear(&self, outputs: &[&str], keep: &[&str]) -> Result<(), WriteError> {
        for name in outputs.iter().filter(|n| !keep.contains(n)) {
            let p = self.path.join(name.trim_end_matches('/'));
            let r = match std::fs::symlink_metadata(&p) {
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                Ok(m) if m.is_dir() => disk::remove_dir_all(&p),
                _ => disk::remove_file(&p),
            };
            match r {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(WriteError::at(&p, e));
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Starts a fresh run: clears every output `outputs` names and writes a
    /// new run id.
    pub fn start_fresh(&self, outputs: &[&str]) -> Result<String, WriteError> {
        self.clear(outputs, &[])?;
        let id = new_run_id();
        let path = self.path.join(RUN_ID);
        crate::writer::write_atomic(&path, id.as_bytes()).map_err(|e| WriteError::at(&path, e))?;
        Ok(id)
    }

    /// The run id of the run that last started fresh in this folder.
    pub fn run_id(&self) -> Option<String> {
        std::fs::read_to_string(self.path.join(RUN_ID))
            .ok()
            .map(|s| s.trim().to_string())
    }
}

/// A run id: the time, the process and a counter, hashed.
fn new_run_id() -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNT: AtomicU64 = AtomicU64::new(0);
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let text = format!(
        "{t}-{}-{}",
        std::process::id(),
        COUNT.fetch_add(1, Ordering::SeqCst)
    );
    format!("{:016x}", crate::fnv1a(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_claim_of_a_held_folder_is_refused_until_the_first_ends() {
        let dir = std::env::temp_dir().join(format!("sph-outdir-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let first = OutDir::claim(&dir).unwrap();
        assert!(matches!(OutDir::claim(&dir), Err(ClaimError::Busy(_))));
        drop(first);
        let again = OutDir::claim(&dir).unwrap();
        // A fresh start removes what an earlier run left, temporaries too.
        std::fs::write(dir.join("summary.json"), "{}").unwrap();
        std::fs::create_dir_all(dir.join("vtk")).unwrap();
        std::fs::write(dir.join("vtk").join("frame_0.vtu"), "").unwrap();
        std::fs::write(dir.join(".profile.csv.tmp-1"), "").unwrap();
        drop(again);
        let again = OutDir::claim(&dir).unwrap();
        assert!(!dir.join(".profile.csv.tmp-1").exists());
        let id = again
            .start_fresh(&["summary.json", "vtk/", RUN_ID])
            .unwrap();
        assert!(!dir.join("summary.json").exists() && !dir.join("vtk").exists());
        assert_eq!(again.run_id().as_deref(), Some(id.as_str()));
        drop(again);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
