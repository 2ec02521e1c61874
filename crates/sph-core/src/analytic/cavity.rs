//! The lid-driven cavity: the tables of Ghia, Ghia & Shin (1982) and the converged solution.

/// Ghia, Ghia & Shin (1982), Table I, Re = 100: `(y/L, u/U)` along the
/// vertical line through the centre of a lid-driven square cavity, the lid
/// at `y = L` moving at `U` in `+x`.
pub const GHIA_RE100_U: [(f64, f64); 17] = [
    (1.0000, 1.00000),
    (0.9766, 0.84123),
    (0.9688, 0.78871),
    (0.9609, 0.73722),
    (0.9531, 0.68717),
    (0.8516, 0.23151),
    (0.7344, 0.00332),
    (0.6172, -0.13641),
    (0.5000, -0.20581),
    (0.4531, -0.21090),
    (0.2813, -0.15662),
    (0.1719, -0.10150),
    (0.1016, -0.06434),
    (0.0703, -0.04775),
    (0.0625, -0.04192),
    (0.0547, -0.03717),
    (0.0000, 0.00000),
];

/// Ghia, Ghia & Shin (1982), Table II, Re = 100: `(x/L, v/U)` along the
/// horizontal line through the centre.
pub const GHIA_RE100_V: [(f64, f64); 17] = [
    (1.0000, 0.00000),
    (0.9688, -0.05906),
    (0.9609, -0.07391),
    (0.9531, -0.08864),
    (0.9453, -0.10313),
    (0.9063, -0.16914),
    (0.8594, -0.22445),
    (0.8047, -0.24533),
    (0.5000, 0.05454),
    (0.2344, 0.17527),
    (0.2266, 0.17507),
    (0.1563, 0.16077),
    (0.0938, 0.12317),
    (0.0781, 0.10890),
    (0.0703, 0.10091),
    (0.0625, 0.09233),
    (0.0000, 0.00000),
];

/// Ghia, Ghia & Shin (1982), Table I, Re = 400: `(y/L, u/U)` along the
/// vertical line through the centre.
pub const GHIA_RE400_U: [(f64, f64); 17] = [
    (1.0000, 1.00000),
    (0.9766, 0.75837),
    (0.9688, 0.68439),
    (0.9609, 0.61756),
    (0.9531, 0.55892),
    (0.8516, 0.29093),
    (0.7344, 0.16256),
    (0.6172, 0.02135),
    (0.5000, -0.11477),
    (0.4531, -0.17119),
    (0.2813, -0.32726),
    (0.1719, -0.24299),
    (0.1016, -0.14612),
    (0.0703, -0.10338),
    (0.0625, -0.09266),
    (0.0547, -0.08186),
    (0.0000, 0.00000),
];

/// Ghia, Ghia & Shin (1982), Table II, Re = 400: `(x/L, v/U)` along the
/// horizontal line through the centre, as printed. The entry at
/// `x = 0.9063`, −0.23827, breaks the monotone run of its neighbours
/// (−0.22847 at 0.9453, −0.44993 at 0.8594) and lies 0.152 `U` from the
/// converged solution there (−0.38984), where every other entry of both
/// tables lies within 0.0062 `U` of it: a misprint. It is left as printed
/// and counted in the RMS against the table, where it alone lifts the
/// table's own RMS from the converged solution from 0.25% to 2.78%.
pub const GHIA_RE400_V: [(f64, f64); 17] = [
    (1.0000, 0.00000),
    (0.9688, -0.12146),
    (0.9609, -0.15663),
    (0.9531, -0.19254),
    (0.9453, -0.22847),
    (0.9063, -0.23827),
    (0.8594, -0.44993),
    (0.8047, -0.38598),
    (0.5000, 0.05186),
    (0.2344, 0.30174),
    (0.2266, 0.30203),
    (0.1563, 0.28124),
    (0.0938, 0.22965),
    (0.0781, 0.20920),
    (0.0703, 0.19713),
    (0.0625, 0.18360),
    (0.0000, 0.00000),
];

/// Ghia, Ghia & Shin (1982), Table I, Re = 1000: `(y/L, u/U)` along the
/// vertical line through the centre.
pub const GHIA_RE1000_U: [(f64, f64); 17] = [
    (1.0000, 1.00000),
    (0.9766, 0.65928),
    (0.9688, 0.57492),
    (0.9609, 0.51117),
    (0.9531, 0.46604),
    (0.8516, 0.33304),
    (0.7344, 0.18719),
    (0.6172, 0.05702),
    (0.5000, -0.06080),
    (0.4531, -0.10648),
    (0.2813, -0.27805),
    (0.1719, -0.38289),
    (0.1016, -0.29730),
    (0.0703, -0.22220),
    (0.0625, -0.20196),
    (0.0547, -0.18109),
    (0.0000, 0.00000),
];

/// Ghia, Ghia & Shin (1982), Table II, Re = 1000: `(x/L, v/U)` along the
/// horizontal line through the centre.
pub const GHIA_RE1000_V: [(f64, f64); 17] = [
    (1.0000, 0.00000),
    (0.9688, -0.21388),
    (0.9609, -0.27669),
    (0.9531, -0.33714),
    (0.9453, -0.39188),
    (0.9063, -0.51550),
    (0.8594, -0.42665),
    (0.8047, -0.31966),
    (0.5000, 0.02526),
    (0.2344, 0.32235),
    (0.2266, 0.33075),
    (0.1563, 0.37095),
    (0.0938, 0.32627),
    (0.0781, 0.30353),
    (0.0703, 0.29012),
    (0.0625, 0.27485),
    (0.0000, 0.00000),
];

/// Ghia, Ghia & Shin (1982), Table I, Re = 3200: `(y/L, u/U)` along the
/// vertical line through the centre.
pub const GHIA_RE3200_U: [(f64, f64); 17] = [
    (1.0000, 1.00000),
    (0.9766, 0.53236),
    (0.9688, 0.48296),
    (0.9609, 0.46547),
    (0.9531, 0.46101),
    (0.8516, 0.34682),
    (0.7344, 0.19791),
    (0.6172, 0.07156),
    (0.5000, -0.04272),
    (0.4531, -0.08664),
    (0.2813, -0.24427),
    (0.1719, -0.34323),
    (0.1016, -0.41933),
    (0.0703, -0.37827),
    (0.0625, -0.35344),
    (0.0547, -0.32407),
    (0.0000, 0.00000),
];

/// Ghia, Ghia & Shin (1982), Table II, Re = 3200: `(x/L, v/U)` along the
/// horizontal line through the centre.
pub const GHIA_RE3200_V: [(f64, f64); 17] = [
    (1.0000, 0.00000),
    (0.9688, -0.39017),
    (0.9609, -0.47425),
    (0.9531, -0.52357),
    (0.9453, -0.54053),
    (0.9063, -0.44307),
    (0.8594, -0.37401),
    (0.8047, -0.31184),
    (0.5000, 0.00999),
    (0.2344, 0.28188),
    (0.2266, 0.29030),
    (0.1563, 0.37119),
    (0.0938, 0.42768),
    (0.0781, 0.41906),
    (0.0703, 0.40917),
    (0.0625, 0.39560),
    (0.0000, 0.00000),
];

/// Ghia, Ghia & Shin (1982), Table I, Re = 5000: `(y/L, u/U)` along the
/// vertical line through the centre.
pub const GHIA_RE5000_U: [(f64, f64); 17] = [
    (1.0000, 1.00000),
    (0.9766, 0.48223),
    (0.9688, 0.46120),
    (0.9609, 0.45992),
    (0.9531, 0.46036),
    (0.8516, 0.33556),
    (0.7344, 0.20087),
    (0.6172, 0.08183),
    (0.5000, -0.03039),
    (0.4531, -0.07404),
    (0.2813, -0.22855),
    (0.1719, -0.33050),
    (0.1016, -0.40435),
    (0.0703, -0.43643),
    (0.0625, -0.42901),
    (0.0547, -0.41165),
    (0.0000, 0.00000),
];

/// Ghia, Ghia & Shin (1982), Table II, Re = 5000: `(x/L, v/U)` along the
/// horizontal line through the centre.
pub const GHIA_RE5000_V: [(f64, f64); 17] = [
    (1.0000, 0.00000),
    (0.9688, -0.49774),
    (0.9609, -0.55069),
    (0.9531, -0.55408),
    (0.9453, -0.52876),
    (0.9063, -0.41442),
    (0.8594, -0.36214),
    (0.8047, -0.30018),
    (0.5000, 0.00945),
    (0.2344, 0.27280),
    (0.2266, 0.28066),
    (0.1563, 0.35368),
    (0.0938, 0.42951),
    (0.0781, 0.43648),
    (0.0703, 0.43329),
    (0.0625, 0.42447),
    (0.0000, 0.00000),
];

/// The interior points of Ghia et al.'s Table I (`y/L` along `x = L/2`),
/// the same at every Reynolds number, in the tables' order.
pub const U_POINTS: [f64; 15] = [
    0.9766, 0.9688, 0.9609, 0.9531, 0.8516, 0.7344, 0.6172, 0.5000, 0.4531, 0.2813, 0.1719, 0.1016,
    0.0703, 0.0625, 0.0547,
];

/// The interior points of Ghia et al.'s Table II (`x/L` along `y = L/2`).
pub const V_POINTS: [f64; 15] = [
    0.9688, 0.9609, 0.9531, 0.9453, 0.9063, 0.8594, 0.8047, 0.5000, 0.2344, 0.2266, 0.1563, 0.0938,
    0.0781, 0.0703, 0.0625,
];

/// The highest Reynolds number a steady cavity reference is given for. The
/// two-dimensional cavity's steady flow loses stability near Re ≈ 8,000
/// (its first Hopf bifurcation; Auteri, Parolini & Quartapelle 2002,
/// Bruneau & Saad 2006), and the project's solver is checked (its observed
/// order, its grids against a finer one, Ghia's tables) up to this number.
pub const MAX_STEADY_RE: f64 = 5000.0;

/// A converged solution of the lid-driven cavity at Ghia et al.'s interior
/// points ([`U_POINTS`], [`V_POINTS`]): the steady stream-function /
/// vorticity equations on uniform grids of 128, 256 and 512 cells a side
/// (second-order central differences, Thom's wall vorticity),
/// Richardson-extrapolated to zero spacing from the two finest (the
/// project's own solver, `sph_run::cavity::solver`, printed by
/// `cargo xtask cavity-reference`). The observed order between the three
/// grids is 2.00–2.02 at every point at Re = 100 and 1.97–2.24 at 1000.
/// Ghia's own values lie 0.40% (Re = 100) and 0.75% (Re = 1000) of `U`
/// RMS from these, so a method that converges reads that far from Ghia's
/// tables.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CavityConverged {
    /// `u/U` at [`U_POINTS`].
    pub u: [f64; 15],
    /// `v/U` at [`V_POINTS`].
    pub v: [f64; 15],
    /// The primary vortex's extrema: the least `u/U` along `x = L/2`, the
    /// largest and the least `v/U` along `y = L/2` (each grid's from a
    /// parabola through its extreme node and their neighbours, then
    /// extrapolated). At Re = 100 they match Marchi, Suero & Araki (2009) and
    /// at Re = 1000 Botella & Peyret (1998) to within 1e-5.
    pub extrema: [f64; 3],
}

impl CavityConverged {
    /// Whether every value is finite and the extrema are ordered as a
    /// clockwise primary vortex's (`u_min < 0 < v_max`, `v_min < 0`).
    pub fn is_plausible(&self) -> bool {
        let [u_min, v_max, v_min] = self.extrema;
        self.u
            .iter()
            .chain(&self.v)
            .chain(&self.extrema)
            .all(|x| x.is_finite())
            && u_min < 0.0
            && v_max > 0.0
            && v_min < 0.0
    }
}

/// [`CavityConverged`] at Re = 100.
pub const CONVERGED_RE100: CavityConverged = CavityConverged {
    u: [
        0.843482, 0.791609, 0.740710, 0.691183, 0.236445, 0.004150, -0.138809, -0.209149,
        -0.213978, -0.157649, -0.101729, -0.064411, -0.046627, -0.041975, -0.037220,
    ],
    v: [
        -0.062293, -0.077902, -0.093339, -0.108509, -0.177158, -0.233713, -0.253542, 0.057537,
        0.179559, 0.179355, 0.164805, 0.126385, 0.111777, 0.103599, 0.094808,
    ],
    extrema: [-0.214042, 0.179573, -0.253803],
};

/// [`CavityConverged`] at Re = 400 (observed order 2.00–2.06).
pub const CONVERGED_RE400: CavityConverged = CavityConverged {
    u: [
        0.760307, 0.686760, 0.620220, 0.561744, 0.291997, 0.162538, 0.021019, -0.115054, -0.171452,
        -0.328720, -0.243748, -0.146141, -0.103319, -0.092600, -0.081805,
    ],
    v: [
        -0.125375, -0.161414, -0.198093, -0.234666, -0.389836, -0.453834, -0.385634, 0.052057,
        0.303451, 0.303827, 0.283518, 0.231664, 0.211004, 0.198811, 0.185135,
    ],
    extrema: [-0.328732, 0.303834, -0.454066],
};

/// [`CavityConverged`] at Re = 1000.
pub const CONVERGED_RE1000: CavityConverged = CavityConverged {
    u: [
        0.663997, 0.580392, 0.517208, 0.472471, 0.337183, 0.188645, 0.057003, -0.062059, -0.108179,
        -0.280433, -0.388579, -0.300372, -0.222928, -0.202329, -0.181253,
    ],
    v: [
        -0.228340, -0.293378, -0.355132, -0.410295, -0.526426, -0.426399, -0.320201, 0.025798,
        0.325392, 0.334038, 0.376927, 0.332988, 0.309961, 0.296304, 0.280716,
    ],
    extrema: [-0.388575, 0.376953, -0.527076],
};

/// [`CavityConverged`] at Re = 3200, extrapolated from grids of 512 and
/// 1024 cells (observed order between 256, 512 and 1024: 1.95–2.15). The
/// three grids a run solves give values within 1.7e-4 `U` of these (7e-5
/// RMS).
pub const CONVERGED_RE3200: CavityConverged = CavityConverged {
    u: [
        0.527739, 0.481004, 0.465427, 0.461810, 0.348193, 0.201816, 0.077207, -0.036900, -0.081219,
        -0.242621, -0.345565, -0.432923, -0.408313, -0.385418, -0.356499,
    ],
    v: [
        -0.439726, -0.519776, -0.561010, -0.567238, -0.443511, -0.378756, -0.313678, 0.014261,
        0.288155, 0.296539, 0.377248, 0.432753, 0.422462, 0.411295, 0.396152,
    ],
    extrema: [-0.435901, 0.433007, -0.568458],
};

/// [`CavityConverged`] at Re = 5000, extrapolated from grids of 512 and
/// 1024 cells (observed order between 256, 512 and 1024: 1.59–1.97, median
/// 1.93). The three grids a run solves (128, 256, 512) give values within
/// 4e-4 `U` of these (2e-4 RMS).
pub const CONVERGED_RE5000: CavityConverged = CavityConverged {
    u: [
        0.496843, 0.478250, 0.477916, 0.478518, 0.348411, 0.204589, 0.081240, -0.032091, -0.076134,
        -0.236178, -0.338347, -0.417081, -0.446193, -0.436806, -0.416814,
    ],
    v: [
        -0.521303, -0.571552, -0.570339, -0.541036, -0.430255, -0.376517, -0.310422, 0.011731,
        0.281144, 0.289416, 0.365406, 0.440910, 0.447402, 0.443778, 0.434343,
    ],
    extrema: [-0.447296, 0.447496, -0.576109],
};

/// One Ghia table: `(position/L, velocity/U)` pairs, the walls' included.
pub type GhiaTable = [(f64, f64); 17];

/// A Reynolds number at which Ghia et al. tabulated the centrelines (and
/// the project ships the converged solution).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GhiaRe {
    /// Re = 100.
    Re100,
    /// Re = 400.
    Re400,
    /// Re = 1000.
    Re1000,
    /// Re = 3200.
    Re3200,
    /// Re = 5000.
    Re5000,
}

impl GhiaRe {
    /// Every tabulated number, in increasing order.
    pub const ALL: [GhiaRe; 5] = [
        Self::Re100,
        Self::Re400,
        Self::Re1000,
        Self::Re3200,
        Self::Re5000,
    ];

    /// The tabulated number within 1% of `re`; `None` at any other.
    pub fn of(re: f64) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|t| (re / t.number() - 1.0).abs() <= 0.01)
    }

    /// The Reynolds number itself.
    pub fn number(self) -> f64 {
        match self {
            Self::Re100 => 100.0,
            Self::Re400 => 400.0,
            Self::Re1000 => 1000.0,
            Self::Re3200 => 3200.0,
            Self::Re5000 => 5000.0,
        }
    }

    /// The converged solution at this Reynolds number.
    pub fn converged(self) -> &'static CavityConverged {
        match self {
            Self::Re100 => &CONVERGED_RE100,
            Self::Re400 => &CONVERGED_RE400,
            Self::Re1000 => &CONVERGED_RE1000,
            Self::Re3200 => &CONVERGED_RE3200,
            Self::Re5000 => &CONVERGED_RE5000,
        }
    }

    /// `u` along `x = L/2` and `v` along `y = L/2`.
    pub fn tables(self) -> (&'static GhiaTable, &'static GhiaTable) {
        match self {
            Self::Re100 => (&GHIA_RE100_U, &GHIA_RE100_V),
            Self::Re400 => (&GHIA_RE400_U, &GHIA_RE400_V),
            Self::Re1000 => (&GHIA_RE1000_U, &GHIA_RE1000_V),
            Self::Re3200 => (&GHIA_RE3200_U, &GHIA_RE3200_V),
            Self::Re5000 => (&GHIA_RE5000_U, &GHIA_RE5000_V),
        }
    }
}

/// The shipped converged solution at `re` where `re` is one of the
/// tabulated numbers to within a millionth (the centrelines change with
/// `Re` by far less than their six stored digits over that span).
pub fn shipped_converged(re: f64) -> Option<&'static CavityConverged> {
    GhiaRe::ALL
        .into_iter()
        .find(|t| (re / t.number() - 1.0).abs() <= 1e-6)
        .map(GhiaRe::converged)
}

/// The lid-driven square cavity of side `L` (lower-left corner `origin`),
/// its top wall sliding at `U` along `+x`, at `Re = U L / ν`; compared with
/// the converged solution at its Reynolds number and with Ghia et al.'s
/// centreline tables where they tabulated one within 1% (`ghia`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidCavity {
    /// Lower-left corner (m).
    pub origin: [f64; 2],
    /// Side `L` (m).
    pub side: f64,
    /// Lid speed `U` (m/s).
    pub speed: f64,
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
    /// Ghia et al.'s tables within 1% of this Reynolds number, if any.
    pub ghia: Option<GhiaRe>,
}

impl LidCavity {
    /// `Re = U L / ν`.
    pub fn reynolds(&self) -> f64 {
        self.speed.abs() * self.side / self.nu
    }

    /// Ghia et al.'s `u` and `v` tables, where they tabulated this number.
    pub fn tables(&self) -> Option<(&'static GhiaTable, &'static GhiaTable)> {
        self.ghia.map(GhiaRe::tables)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every table lists the same points as [`U_POINTS`] / [`V_POINTS`],
    /// the walls' rows at either end, and the wall values of the boundary
    /// condition (the lid's `u = 1`, zero elsewhere).
    #[test]
    fn every_table_has_the_shared_points_and_the_wall_values() {
        for re in GhiaRe::ALL {
            let (tu, tv) = re.tables();
            for (table, points, lid) in [(tu, &U_POINTS, 1.0), (tv, &V_POINTS, 0.0)] {
                assert_eq!(table[0], (1.0, lid), "{re:?}");
                assert_eq!(table[16], (0.0, 0.0), "{re:?}");
                let inner: Vec<f64> = table[1..16].iter().map(|p| p.0).collect();
                assert_eq!(inner, points.to_vec(), "{re:?}");
            }
            assert!(re.converged().is_plausible(), "{re:?}");
        }
    }

    #[test]
    fn the_tabulated_numbers_are_found_within_one_percent_and_shipped_within_a_millionth() {
        assert_eq!(GhiaRe::of(399.0), Some(GhiaRe::Re400));
        assert_eq!(GhiaRe::of(450.0), None);
        assert!(shipped_converged(400.0 * (1.0 + 1e-9)).is_some());
        assert!(shipped_converged(399.0).is_none());
    }
}
