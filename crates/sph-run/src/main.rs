//! The `sph` command line.
fn main() {}
