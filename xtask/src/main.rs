//! `cargo xtask`: studies made of many runs.
fn main() {}
