//! The converged cavity solution at a scene's Reynolds number: shipped at
//! Ghia et al.'s five numbers, otherwise solved once by
//! [`super::solver::converged`] and kept in a cache folder, so that no
//! run waits on the same number twice.
//!
//! A number is solved at its value rounded to six significant figures
//! (the centrelines move with `Re` by far less than their stored digits
//! over that span), which is also the cache's key. The cache folder is
//! `$SPH_CACHE_DIR` if set, else `$XDG_CACHE_HOME/sph-tube`, else
//! `$HOME/.cache/sph-tube`; each solution is one small JSON file there,
//! written whole (a temporary file renamed), so a run interrupted while
//! writing it leaves no torn file. A file that cannot be read back is
//! solved again and replaced. Where no folder can be found or written,
//! the solution is kept for the process only.

use super::solver;
use serde::{Deserialize, Serialize};
use sph_core::analytic::{CavityConverged, MAX_STEADY_RE, shipped_converged};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The cache file's format; a file of another is solved again.
const FORMAT: u32 = 1;

/// Where a converged solution came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// Shipped with the project (Ghia et al.'s five numbers).
    Shipped,
    /// Read from this cache file.
    Cached(PathBuf),
    /// Solved now, taking these seconds, and written to this cache file
    /// (`None` where it could not be written).
    Solved(f64, Option<PathBuf>),
    /// Solved earlier by this process.
    Memory,
}

/// The cache file's contents.
#[derive(Debug, Serialize, Deserialize)]
struct Entry {
    format: u32,
    /// The Reynolds number solved.
    re: f64,
    /// Cells a side of each grid.
    grids: Vec<usize>,
    /// The observed orders at the 30 points, least to largest.
    orders: Vec<f64>,
    solution: CavityConverged,
}

/// The number `re` is solved at: rounded to six significant figures.
pub fn solved_at(re: f64) -> f64 {
    format!("{re:.5e}").parse().unwrap_or(re)
}

/// The cache folder (see the module's account), if one can be named.
pub fn cache_dir() -> Option<PathBuf> {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    var("SPH_CACHE_DIR")
        .map(PathBuf::from)
        .or_else(|| var("XDG_CACHE_HOME").map(|d| PathBuf::from(d).join("sph-tube")))
        .or_else(|| var("HOME").map(|d| PathBuf::from(d).join(".cache").join("sph-tube")))
}

/// The cache file of the number `re` (already rounded) in `dir`.
pub fn cache_file(dir: &Path, re: f64) -> PathBuf {
    dir.join(format!("cavity-re{re:.5e}.json"))
}

/// Solutions this process solved or read, by the bits of their number.
static MEMORY: Mutex<Vec<(u64, CavityConverged)>> = Mutex::new(Vec::new());

/// Where the converged solution at `re` would come from without solving:
/// shipped, or the cache file that holds it; `None` where it would be
/// solved (the cache file it would go to, if any, is [`cache_dir`]'s).
pub fn available(re: f64) -> Option<Source> {
    if shipped_converged(re).is_some() {
        return Some(Source::Shipped);
    }
    let re = solved_at(re);
    let file = cache_file(&cache_dir()?, re);
    read(&file, re).map(|_| Source::Cached(file))
}

/// The converged solution at `re` (`0 < re ≤` [`MAX_STEADY_RE`]) and where
/// it came from.
pub fn converged(re: f64) -> Result<(CavityConverged, Source), String> {
    if let Some(c) = shipped_converged(re) {
        return Ok((*c, Source::Shipped));
    }
    if !(re > 0.0 && re <= MAX_STEADY_RE) {
        return Err(format!(
            "the cavity's steady reference is given for 0 < Re ≤ {MAX_STEADY_RE}, not {re}"
        ));
    }
    let re = solved_at(re);
    let memory = || MEMORY.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, c)) = memory().iter().find(|(k, _)| *k == re.to_bits()) {
        return Ok((*c, Source::Memory));
    }
    let dir = cache_dir();
    if let Some(file) = dir.as_ref().map(|d| cache_file(d, re))
        && let Some(c) = read(&file, re)
    {
        memory().push((re.to_bits(), c));
        return Ok((c, Source::Cached(file)));
    }
    tracing::info!(
        re,
        "solving the cavity's converged reference (grids of 128, 256 and 512 cells; about a minute)"
    );
    let t = std::time::Instant::now();
    let c = solver::converged(re, solver::LEVELS, |g, s| {
        tracing::debug!(
            cells = g.n,
            newton = g.iterations,
            seconds = s,
            "cavity grid solved"
        );
    })?;
    let seconds = t.elapsed().as_secs_f64();
    if !c.solution.is_plausible() {
        return Err(format!(
            "the cavity's reference at Re = {re} is not a clockwise primary vortex: {:?}",
            c.solution
        ));
    }
    let median = c.orders[c.orders.len() / 2];
    if !(1.5..=2.5).contains(&median) {
        tracing::warn!(
            re,
            median,
            "the cavity's reference grids show an order far from 2: the extrapolation is less sure"
        );
    }
    let written = dir.and_then(|d| match write(&d, re, &c) {
        Ok(file) => Some(file),
        Err(e) => {
            tracing::warn!("the cavity's reference is not cached: {e}");
            None
        }
    });
    memory().push((re.to_bits(), c.solution));
    Ok((c.solution, Source::Solved(seconds, written)))
}

/// The solution in `file` if it holds the number `re` whole.
fn read(file: &Path, re: f64) -> Option<CavityConverged> {
    let text = std::fs::read_to_string(file).ok()?;
    let e: Entry = match serde_json::from_str(&text) {
        Ok(e) => e,
        Err(err) => {
            tracing::warn!(
                "{}: not a cavity reference ({err}); solving again",
                file.display()
            );
            return None;
        }
    };
    (e.format == FORMAT && e.re == re && e.solution.is_plausible()).then_some(e.solution)
}

/// Writes the solution into `dir` whole; the file's path.
fn write(dir: &Path, re: f64, c: &solver::Converged) -> Result<PathBuf, String> {
    let file = cache_file(dir, re);
    let entry = Entry {
        format: FORMAT,
        re,
        grids: c.grids.clone(),
        orders: c.orders.clone(),
        solution: c.solution,
    };
    let text = serde_json::to_string_pretty(&entry).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let tmp = dir.join(format!(".cavity-re{re:.5e}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, &file).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: {e}", file.display())
    })?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_number_is_solved_at_six_significant_figures() {
        assert_eq!(solved_at(399.99999999999994), 400.0);
        assert_eq!(solved_at(1234.5678), 1234.57);
        assert_eq!(
            cache_file(Path::new("/c"), 250.0),
            Path::new("/c/cavity-re2.50000e2.json")
        );
    }

    #[test]
    fn a_file_of_another_number_or_format_or_a_torn_one_is_not_read() {
        let dir = std::env::temp_dir().join(format!("sph-cavity-cache-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let c = solver::Converged {
            solution: *sph_core::analytic::GhiaRe::Re100.converged(),
            grids: vec![128, 256, 512],
            orders: vec![2.0; 30],
        };
        let file = write(&dir, 100.0, &c).unwrap();
        assert_eq!(read(&file, 100.0), Some(c.solution));
        assert_eq!(read(&file, 200.0), None);
        let text = std::fs::read_to_string(&file).unwrap();
        std::fs::write(&file, &text[..text.len() / 2]).unwrap();
        assert_eq!(read(&file, 100.0), None);
        std::fs::write(&file, text.replace("\"format\": 1", "\"format\": 2")).unwrap();
        assert_eq!(read(&file, 100.0), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
