//! Computes `SPH_SOURCE_HASH`: an FNV-1a hash of the source files of the
//! crates that decide a run's result (sph-core, sph-neighbors,
//! sph-boundary, sph-run, the built-in cases) and of `Cargo.lock`, in a
//! fixed order. The sweep keys its finished runs by scene and this hash, so
//! results made by other code are never taken for this code's.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else if p
            .extension()
            .is_some_and(|x| x == "rs" || x == "ron" || x == "toml")
        {
            out.push(p);
        }
    }
}

fn main() {
    let here = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let root = here.join("../..");
    let mut list = Vec::new();
    for c in ["sph-core", "sph-neighbors", "sph-boundary", "sph-run"] {
        let dir = root.join("crates").join(c);
        files(&dir.join("src"), &mut list);
        list.push(dir.join("Cargo.toml"));
        println!("cargo:rerun-if-changed={}", dir.join("src").display());
        println!(
            "cargo:rerun-if-changed={}",
            dir.join("Cargo.toml").display()
        );
    }
    files(&root.join("cases"), &mut list);
    list.push(root.join("Cargo.lock"));
    println!("cargo:rerun-if-changed={}", root.join("cases").display());
    println!(
        "cargo:rerun-if-changed={}",
        root.join("Cargo.lock").display()
    );
    // Paths relative to the root, so every checkout of the same code agrees.
    let mut named: Vec<(String, PathBuf)> = list
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(&root)
                .map(|r| r.to_string_lossy().replace('\\', "/"))
                .unwrap_or_else(|_| p.to_string_lossy().into_owned());
            (rel, p)
        })
        .collect();
    named.sort();
    // FNV-1a, as `sph_run::fnv1a` (a build script cannot use its crate).
    let mut h: u64 = 0xcbf29ce484222325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= *b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    };
    for (rel, p) in &named {
        eat(rel.as_bytes());
        eat(&std::fs::read(p).unwrap_or_default());
    }
    println!("cargo:rustc-env=SPH_SOURCE_HASH={h:016x}");
}
