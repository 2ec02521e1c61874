//! The hashes a run carries: FNV-1a of checkpoints, state digests, run
//! ids and scene identities, and the hash of the source that made a run.

/// A hash of the source of the crates that decide a run's result and of
/// `Cargo.lock` (see `build.rs`): written into every `summary.json`, and
/// part of the key under which `cargo xtask sweep` keeps finished runs, so
/// a code change re-runs them.
pub const SOURCE_HASH: &str = env!("SPH_SOURCE_HASH");

/// FNV-1a (64-bit) of `bytes`: the checksum of checkpoints and the hash
/// behind state digests, run ids and scene identities.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = Fnv1a::new();
    h.write(bytes);
    h.finish()
}

/// An FNV-1a (64-bit) hash fed piece by piece.
#[derive(Debug, Clone, Copy)]
pub struct Fnv1a(u64);

impl Fnv1a {
    /// The hash of nothing (the offset basis).
    pub fn new() -> Self {
        Self(0xcbf29ce484222325)
    }

    /// Feeds `bytes`.
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= *b as u64;
            self.0 = self.0.wrapping_mul(0x100000001b3);
        }
    }

    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}
