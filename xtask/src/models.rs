//! The wall models a study runs, by the names scenes use: every one the
//! registry holds, so that a model added there joins every table.

use sph_run::scene::WallModelKind;

/// Every wall model's name, in the registry's order.
pub fn every_wall_model() -> Vec<&'static str> {
    WallModelKind::ALL.iter().map(|m| m.name()).collect()
}

/// The names of the models that hold the liquid to the wall (no slip),
/// those a no-slip benchmark compares.
pub fn no_slip_wall_models() -> Vec<&'static str> {
    (WallModelKind::ALL.iter())
        .filter(|m| m.is_no_slip())
        .map(|m| m.name())
        .collect()
}
