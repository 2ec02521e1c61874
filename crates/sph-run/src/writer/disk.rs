//! The file-system calls a run makes to write its folder, each one a point
//! where a test build can make it fail.
//!
//! Every create, write, sync, rename and removal of a run's outputs goes
//! through this module. Built with the `fault-injection` feature (which
//! only the test crates turn on), the environment variable `SPH_FAULT`
//! picks one call to fail:
//!
//! - `OP:N` or `OP:N:ERR` makes the `N`-th (from 0) call of kind `OP`
//!   (`open`, `write`, `sync`, `rename`, `remove`) fail with `ERR` (`eio`,
//!   the default, or `enospc`), and prints `injected fault: OP #N` on
//!   standard error so that a test knows the fault was reached;
//! - `abort:N` ends the process at once (as `kill -9` would) at the start
//!   of the `N`-th atomic file write.
//!
//! Without the feature every check is an empty inline function: the
//! shipped binary carries nothing of this.

use std::fs::File;
use std::io::Write as _;
use std::path::Path;

/// A kind of file-system call that a fault can be injected into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Op {
    /// Creating a file or a folder.
    Open,
    /// One write of at most [`WRITE_CHUNK`] bytes.
    Write,
    /// Syncing a file or a folder to the disk.
    Sync,
    /// Renaming a temporary over its target.
    Rename,
    /// Removing an earlier run's file or folder.
    Remove,
}

/// The largest write a single call makes (a file is written in chunks of
/// this size, each a fault point, as the system's own writes would be).
pub(crate) const WRITE_CHUNK: usize = 1 << 16;

/// Creates (or truncates) the file `path` for writing.
pub(crate) fn create(path: &Path) -> std::io::Result<File> {
    fault(Op::Open)?;
    File::create(path)
}

/// Opens (creating it if needed, never truncating) the lock file `path`.
pub(crate) fn open_lock(path: &Path) -> std::io::Result<File> {
    fault(Op::Open)?;
    std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
}

/// Creates the folder `path` and its parents.
pub(crate) fn create_dir_all(path: &Path) -> std::io::Result<()> {
    fault(Op::Open)?;
    std::fs::create_dir_all(path)
}

/// Writes all of `bytes` into `file`, in chunks of [`WRITE_CHUNK`].
pub(crate) fn write_all(file: &mut File, bytes: &[u8]) -> std::io::Result<()> {
    for chunk in bytes.chunks(WRITE_CHUNK) {
        fault(Op::Write)?;
        file.write_all(chunk)?;
    }
    Ok(())
}

/// Syncs `file`'s data and metadata to the disk.
pub(crate) fn sync(file: &File) -> std::io::Result<()> {
    fault(Op::Sync)?;
    file.sync_all()
}

/// Syncs the folder `dir`, so that a rename into it survives a crash.
pub(crate) fn sync_dir(dir: &Path) -> std::io::Result<()> {
    fault(Op::Sync)?;
    File::open(dir)?.sync_all()
}

/// Renames `from` over `to`.
pub(crate) fn rename(from: &Path, to: &Path) -> std::io::Result<()> {
    fault(Op::Rename)?;
    std::fs::rename(from, to)
}

/// Removes the file `path`.
pub(crate) fn remove_file(path: &Path) -> std::io::Result<()> {
    fault(Op::Remove)?;
    std::fs::remove_file(path)
}

/// Removes the folder `path` with everything in it.
pub(crate) fn remove_dir_all(path: &Path) -> std::io::Result<()> {
    fault(Op::Remove)?;
    std::fs::remove_dir_all(path)
}

#[cfg(not(feature = "fault-injection"))]
#[inline(always)]
fn fault(_: Op) -> std::io::Result<()> {
    Ok(())
}

/// The start of an atomic write (a kill point for `SPH_FAULT=abort:N`).
#[cfg(not(feature = "fault-injection"))]
#[inline(always)]
pub(crate) fn abort_point() {}

#[cfg(feature = "fault-injection")]
pub(crate) use injection::abort_point;
#[cfg(feature = "fault-injection")]
use injection::fault;

#[cfg(feature = "fault-injection")]
mod injection {
    use super::Op;
    use std::sync::OnceLock;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// The one call to fail, read once from `SPH_FAULT`.
    enum Plan {
        Fail { op: Op, n: usize, errno: i32 },
        Abort { n: usize },
    }

    const OPS: [(&str, Op); 5] = [
        ("open", Op::Open),
        ("write", Op::Write),
        ("sync", Op::Sync),
        ("rename", Op::Rename),
        ("remove", Op::Remove),
    ];

    fn plan() -> Option<&'static Plan> {
        static PLAN: OnceLock<Option<Plan>> = OnceLock::new();
        PLAN.get_or_init(|| {
            let text = std::env::var("SPH_FAULT").ok()?;
            let mut parts = text.split(':');
            let op = parts.next()?;
            let n: usize = parts.next()?.parse().ok()?;
            if op == "abort" {
                return Some(Plan::Abort { n });
            }
            let op = OPS.iter().find(|(name, _)| *name == op)?.1;
            let errno = match parts.next().unwrap_or("eio") {
                "enospc" => 28,
                _ => 5,
            };
            Some(Plan::Fail { op, n, errno })
        })
        .as_ref()
    }

    /// Counts a call of kind `op` and fails it if it is the planned one.
    pub(crate) fn fault(op: Op) -> std::io::Result<()> {
        static COUNTS: [AtomicUsize; 5] = [const { AtomicUsize::new(0) }; 5];
        let Some(&Plan::Fail { op: at, n, errno }) = plan() else {
            return Ok(());
        };
        let k = OPS.iter().position(|(_, o)| *o == op).unwrap_or(0);
        if op == at && COUNTS[k].fetch_add(1, Ordering::SeqCst) == n {
            use std::io::Write as _;
            let _ = writeln!(std::io::stderr(), "injected fault: {} #{n}", OPS[k].0);
            return Err(std::io::Error::from_raw_os_error(errno));
        }
        Ok(())
    }

    /// Ends the process at the planned atomic write.
    pub(crate) fn abort_point() {
        static WRITES: AtomicUsize = AtomicUsize::new(0);
        if let Some(&Plan::Abort { n }) = plan()
            && WRITES.fetch_add(1, Ordering::SeqCst) == n
        {
            std::process::abort();
        }
    }
}
