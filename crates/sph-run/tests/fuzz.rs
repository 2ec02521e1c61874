//! No input makes scene parsing, validation or building panic: random
//! mutations of real scene files and random overrides are either accepted
//! or refused with an error.

use proptest::prelude::*;
use sph_run::{Scene, Simulation, cases};

/// Builds the scene if it is small enough to build quickly in a test.
fn try_build(scene: &Scene) {
    let n_est = match scene.resolution {
        sph_run::scene::Resolution::Particles(n) => n as f64,
        sph_run::scene::Resolution::Spacing(dx) => {
            scene.fluid.iter().map(|r| r.area() / (dx * dx)).sum()
        }
    };
    if n_est < 5000.0 {
        let _ = Simulation::new(scene);
    }
}

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    Replace(usize, char),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1usize..8).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), "[ -~]{1,6}").prop_map(|(a, s)| Edit::Insert(a, s)),
        (
            any::<usize>(),
            prop::sample::select(vec![
                '(', ')', '[', ']', ',', ':', '-', '0', '9', '.', 'e', 'N', '"', ' ', 'x'
            ])
        )
            .prop_map(|(a, c)| Edit::Replace(a, c)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for e in edits {
        let n = chars.len().max(1);
        match e {
            Edit::Delete(a, k) => {
                let a = a % n;
                let b = (a + k).min(chars.len());
                if a < b {
                    chars.drain(a..b);
                }
            }
            Edit::Insert(a, s) => {
                let a = a % (chars.len() + 1);
                for (k, c) in s.chars().enumerate() {
                    chars.insert(a + k, c);
                }
            }
            Edit::Replace(a, c) => {
                if !chars.is_empty() {
                    let a = a % chars.len();
                    chars[a] = *c;
                }
            }
        }
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenes_never_panic(
        which in 0usize..cases::CASES.len(),
        edits in prop::collection::vec(edit(), 1..6),
    ) {
        let text = apply(cases::CASES[which].1, &edits);
        if let Ok(scene) = Scene::load(&text, "fuzz.ron", &[]) {
            try_build(&scene);
        }
    }

    #[test]
    fn random_overrides_never_panic(
        key in prop::sample::select(vec![
            "resolution.particles", "resolution.spacing", "h_over_dx", "time.end",
            "material.sound_speed", "viscosity.alpha", "viscosity.laminar.nu", "walls.0.friction",
            "walls.1.contact", "domain.max", "fluid.0.min", "body_force", "kernel", "density",
            "neighbors", "probes.bins", "timestep.cfl", "walls.7.velocity", "nonsense.key",
        ]),
        value in prop_oneof![
            Just("-1".to_string()), Just("0".to_string()), Just("1e308".to_string()),
            Just("[1, 2]".to_string()), Just("(0.001, 0.0)".to_string()), Just("null".to_string()),
            Just("grid".to_string()), Just("{\"frequency\":{\"omega\":-1,\"zeta\":0}}".to_string()),
            "[ -~]{0,12}",
            any::<f64>().prop_map(|f| f.to_string()),
            any::<i64>().prop_map(|i| i.to_string()),
        ],
    ) {
        let o = vec![format!("{key}={value}")];
        if let Ok(scene) = Scene::load(cases::get("tube").unwrap(), "tube", &o) {
            try_build(&scene);
        }
    }
}
