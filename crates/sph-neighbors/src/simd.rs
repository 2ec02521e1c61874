//! Run-time choice of the vector paths.

/// Whether the AVX2 paths run: the processor has AVX2 and the environment
/// variable `SPH_PORTABLE` is unset, empty or `0` (set it to force the
/// portable paths, which give the same results). Detected once.
pub fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::sync::OnceLock;
        static USE: OnceLock<bool> = OnceLock::new();
        *USE.get_or_init(|| {
            std::env::var_os("SPH_PORTABLE").is_none_or(|v| v.is_empty() || v == "0")
                && std::is_x86_feature_detected!("avx2")
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
