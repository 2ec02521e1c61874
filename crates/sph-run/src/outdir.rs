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

use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};

/// Every file (and the VTK folder) a run may write, `summary.json` first:
/// what a fresh run removes before it writes.
pub const OUTPUTS: [&str; 14] = [
    "summary.json",
    "profile.csv",
    "pressure.csv",
    "timeseries.csv",
    "wall_forces.csv",
    "particles.csv",
    "particles_at_failure.csv",
    "profile.svg",
    "settling.svg",
    "particles.svg",
    "particles.pvd",
    "checkpoint.bin",
    "vtk",
    ".run",
];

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
    /// removes the temporary files (`.NAME.tmp-PID`) that interrupted
    /// writers left behind (no other run can be writing: the lock is ours).
    pub fn claim(dir: &Path) -> Result<OutDir, ClaimError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let lock_path = dir.join(".lock");
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(io(&lock_path))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(ClaimError::Busy(dir.to_path_buf())),
            Err(TryLockError::Error(e)) => return Err(io(&lock_path)(e)),
        }
        crate::output::prepare_dir(dir).map_err(io(dir))?;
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
                if name.starts_with('.') && name.contains(".tmp-") {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
    }

    /// Removes every output of an earlier run (`summary.json` first), for a
    /// fresh run; `keep` names the ones a resumed run continues
    /// (`checkpoint.bin`, the VTK series, the run id).
    pub fn clear(&self, keep: &[&str]) -> std::io::Result<()> {
        for name in OUTPUTS.iter().filter(|n| !keep.contains(n)) {
            let p = self.path.join(name);
            let r = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            match r {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
                _ => {}
            }
        }
        Ok(())
    }

    /// Starts a fresh run: clears the folder and writes a new run id.
    pub fn start_fresh(&self) -> std::io::Result<String> {
        self.clear(&[])?;
        let id = new_run_id();
        crate::output::write_atomic(&self.path.join(".run"), id.as_bytes())?;
        Ok(id)
    }

    /// The run id of the run that last started fresh in this folder.
    pub fn run_id(&self) -> Option<String> {
        std::fs::read_to_string(self.path.join(".run"))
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
        let id = again.start_fresh().unwrap();
        assert!(!dir.join("summary.json").exists() && !dir.join("vtk").exists());
        assert_eq!(again.run_id().as_deref(), Some(id.as_str()));
        drop(again);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
