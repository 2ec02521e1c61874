//! The scenes built into the binary (copies of `cases/*.ron`).

/// `(name, RON text)` of every built-in case.
pub const CASES: &[(&str, &str)] = &[
    ("tube", include_str!("../../../cases/tube.ron")),
    ("poiseuille", include_str!("../../../cases/poiseuille.ron")),
    (
        "channel_inflow",
        include_str!("../../../cases/channel_inflow.ron"),
    ),
    (
        "poiseuille_implicit",
        include_str!("../../../cases/poiseuille_implicit.ron"),
    ),
    ("box", include_str!("../../../cases/box.ron")),
    ("dam_break", include_str!("../../../cases/dam_break.ron")),
    ("couette", include_str!("../../../cases/couette.ron")),
    (
        "hydrostatic",
        include_str!("../../../cases/hydrostatic.ron"),
    ),
    (
        "pysph_poiseuille",
        include_str!("../../../cases/pysph_poiseuille.ron"),
    ),
    (
        "taylor_green",
        include_str!("../../../cases/taylor_green.ron"),
    ),
    (
        "stokes_plate",
        include_str!("../../../cases/stokes_plate.ron"),
    ),
    (
        "taylor_couette",
        include_str!("../../../cases/taylor_couette.ron"),
    ),
    (
        "tube_cylinder",
        include_str!("../../../cases/tube_cylinder.ron"),
    ),
    (
        "cylinder_array",
        include_str!("../../../cases/cylinder_array.ron"),
    ),
    ("cavity", include_str!("../../../cases/cavity.ron")),
    (
        "schafer_turek_2d1",
        include_str!("../../../cases/schafer_turek_2d1.ron"),
    ),
];

/// The default scene: the paper's tube.
pub const DEFAULT: &str = "tube";

/// The RON text of a built-in case.
pub fn get(name: &str) -> Option<&'static str> {
    CASES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}
