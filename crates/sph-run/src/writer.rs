//! The one way a run writes a file: whole or not at all, and only a file
//! the run's modules have named.
//!
//! A file is written to a temporary name in the same folder, flushed to
//! the disk, then renamed over its target, so that a reader (or a run that
//! is killed) sees the old file or the new one, never a part. Every name a
//! run may write is declared once, as a constant of the module that writes
//! it, and gathered in one list (`crate::run::outputs`): a fresh run clears
//! exactly that list, and the [`Writer`] refuses a name that is not on it,
//! so no output can be forgotten by the clearing.

use std::path::{Path, PathBuf};

pub(crate) mod disk;

/// Writes `bytes` to `path` atomically (a temporary file in the same
/// folder, written, synced, renamed over `path`, and the folder synced so
/// that the rename itself survives a crash; a failed write removes the
/// temporary).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    disk::abort_point();
    let written = disk::create(&tmp).and_then(|mut f| {
        disk::write_all(&mut f, bytes)?;
        disk::sync(&f)
    });
    // A failed write (a full disk) leaves no partial temporary behind.
    written
        .and_then(|()| disk::rename(&tmp, path))
        .inspect_err(|_| {
            let _ = std::fs::remove_file(&tmp);
        })?;
    disk::sync_dir(dir)
}

/// Creates the output folder and proves it writable, before any work.
pub fn prepare_dir(dir: &Path) -> std::io::Result<()> {
    disk::create_dir_all(dir)?;
    let probe = dir.join(format!(".write-test-{}", std::process::id()));
    disk::create(&probe)?;
    disk::remove_file(&probe)
}

/// An output folder's writer: each file by a name on the run's list.
#[derive(Debug, Clone)]
pub struct Writer {
    dir: PathBuf,
    names: &'static [&'static str],
}

/// Why a file was not written: the file, and the cause.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct WriteError {
    /// The file.
    pub path: PathBuf,
    /// Cause.
    pub source: std::io::Error,
}

impl WriteError {
    /// The error `source` on `path`.
    pub fn at(path: &Path, source: std::io::Error) -> Self {
        Self {
            path: path.to_path_buf(),
            source,
        }
    }
}

impl Writer {
    /// A writer into `dir` of the files `names` (a folder name ends in
    /// `/` and takes files under it).
    pub fn new(dir: &Path, names: &'static [&'static str]) -> Self {
        Self {
            dir: dir.to_path_buf(),
            names,
        }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where `name` lies.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Writes file `name` (on the list, or under a folder on it) whole.
    pub fn put(&self, name: &str, bytes: &[u8]) -> Result<(), WriteError> {
        let path = self.path(name);
        if !self.registered(name) {
            return Err(WriteError {
                path,
                source: std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "not one of the files a run declares (sph_run::run::outputs)",
                ),
            });
        }
        if let Some(parent) = path.parent()
            && parent != self.dir
        {
            disk::create_dir_all(parent).map_err(|source| WriteError {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        write_atomic(&path, bytes).map_err(|source| WriteError { path, source })
    }

    /// Whether `name` is on the list (or under a folder on it).
    fn registered(&self, name: &str) -> bool {
        self.names.iter().any(|n| match n.strip_suffix('/') {
            Some(folder) => name
                .strip_prefix(folder)
                .is_some_and(|rest| rest.starts_with('/') && !rest[1..].contains('/')),
            None => *n == name,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::Writer;

    #[test]
    fn a_name_off_the_list_is_refused_and_nothing_is_written() {
        let dir = std::env::temp_dir().join(format!("sph-writer-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let w = Writer::new(&dir, &["a.csv", "frames/"]);
        w.put("a.csv", b"1").unwrap();
        w.put("frames/f0.vtu", b"2").unwrap();
        let e = w.put("b.csv", b"3").unwrap_err();
        assert!(e.to_string().contains("b.csv"), "{e}");
        assert!(w.put("frames/x/f0.vtu", b"4").is_err());
        assert!(!dir.join("b.csv").exists());
        assert_eq!(std::fs::read(dir.join("frames/f0.vtu")).unwrap(), b"2");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
