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

/// A converged solution of the lid-driven cavity at Ghia et al.'s interior
/// points: the steady stream-function / vorticity equations on uniform
/// grids of 128, 256 and 512 cells a side (second-order central
/// differences, Thom's wall vorticity), Richardson-extrapolated to zero
/// spacing from the two finest (`cargo xtask cavity-reference`; the observed
/// order is 2.00–2.02 at every point at Re = 100, 1.97–2.24 at 1000). Ghia's
/// own values lie 0.40% (Re = 100) and 0.75% (Re = 1000) of `U` RMS from
/// these, so a method that converges reads that far from Ghia's tables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CavityConverged {
    /// `u/U` at the interior points of Ghia's Table I, in its order.
    pub u: [f64; 15],
    /// `v/U` at the interior points of Ghia's Table II, in its order.
    pub v: [f64; 15],
    /// The primary vortex's extrema: the least `u/U` along `x = L/2`, the
    /// largest and the least `v/U` along `y = L/2` (each grid's from a
    /// parabola through its extreme node and their neighbours, then
    /// extrapolated). At Re = 100 they match Marchi, Suero & Araki (2009) and
    /// at Re = 1000 Botella & Peyret (1998) to within 1e-5.
    pub extrema: [f64; 3],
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

/// One Ghia table: `(position/L, velocity/U)` pairs, the walls' included.
pub type GhiaTable = [(f64, f64); 17];

/// A Reynolds number at which Ghia et al. tabulated the centrelines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GhiaRe {
    /// Re = 100 ([`GHIA_RE100_U`], [`GHIA_RE100_V`]).
    Re100,
    /// Re = 1000 ([`GHIA_RE1000_U`], [`GHIA_RE1000_V`]).
    Re1000,
}

impl GhiaRe {
    /// The tabulated number within 1% of `re`; `None` at any other.
    pub fn of(re: f64) -> Option<Self> {
        if (re / 100.0 - 1.0).abs() <= 0.01 {
            Some(Self::Re100)
        } else if (re / 1000.0 - 1.0).abs() <= 0.01 {
            Some(Self::Re1000)
        } else {
            None
        }
    }

    /// The Reynolds number itself.
    pub fn number(self) -> f64 {
        match self {
            Self::Re100 => 100.0,
            Self::Re1000 => 1000.0,
        }
    }

    /// The converged solution at this Reynolds number's points.
    pub fn converged(self) -> &'static CavityConverged {
        match self {
            Self::Re100 => &CONVERGED_RE100,
            Self::Re1000 => &CONVERGED_RE1000,
        }
    }

    /// `u` along `x = L/2` and `v` along `y = L/2`.
    pub fn tables(self) -> (&'static GhiaTable, &'static GhiaTable) {
        match self {
            Self::Re100 => (&GHIA_RE100_U, &GHIA_RE100_V),
            Self::Re1000 => (&GHIA_RE1000_U, &GHIA_RE1000_V),
        }
    }
}

/// The lid-driven square cavity of side `L` (lower-left corner `origin`),
/// its top wall sliding at `U` along `+x`, at `Re = U L / ν`; compared with
/// Ghia et al.'s centreline tables at the Reynolds number `tabulated`
/// ([`GhiaRe`]).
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
    /// The Reynolds number of the tables it is compared with.
    pub tabulated: GhiaRe,
}

impl LidCavity {
    /// `Re = U L / ν`.
    pub fn reynolds(&self) -> f64 {
        self.speed.abs() * self.side / self.nu
    }

    /// Ghia et al.'s `u` and `v` tables at [`LidCavity::tabulated`].
    pub fn tables(&self) -> (&'static GhiaTable, &'static GhiaTable) {
        self.tabulated.tables()
    }
}
