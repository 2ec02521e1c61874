//! A simulation stepped by hand through `Stepper` takes the steps a run of
//! its scene takes: it lands on the error times and the end, stops where
//! the run stops (settled, max steps), and ends in the same state bit for
//! bit.

use sph_run::{Finished, RunOptions, Simulation, Stepper};
use sph_tests::{case, temp_dir};

/// Steps `scene` through a `Stepper` and runs it whole; returns (digest
/// stepped, digest run, why the stepped run ended, steps of each).
fn both(scene: &sph_run::Scene, tag: &str) -> (String, String, Finished, u64, u64) {
    let mut sim = Simulation::new(scene).unwrap();
    let mut stepper = Stepper::new(&sim);
    let finished = loop {
        if let Some(f) = stepper.step(&mut sim).unwrap() {
            break f;
        }
    };
    let out = temp_dir(tag);
    let opts = RunOptions {
        out: out.clone(),
        ..Default::default()
    };
    let summary = sph_run::run(scene, &opts).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    (
        sim.state_digest(),
        summary.state_digest,
        finished,
        sim.steps,
        summary.steps,
    )
}

#[test]
fn stepped_poiseuille_lands_on_the_error_times_and_matches_the_run() {
    // Error times that do not fall on the step's own grid: the run cuts
    // the steps before them, and so must the stepper.
    let scene = case(
        "poiseuille",
        &[
            "resolution.particles=300",
            "time.end=0.04",
            "probes.error_times=[0.00731, 0.0213]",
        ],
    );
    let (a, b, finished, na, nb) = both(&scene, "stepper-pois");
    assert_eq!(finished, Finished::End);
    assert_eq!(na, nb);
    assert_eq!(a, b);
}

#[test]
fn stepped_run_stops_at_max_steps_and_when_settled_as_the_run_does() {
    let scene = case(
        "couette",
        &["resolution.particles=300", "time.max_steps=37"],
    );
    let (a, b, finished, na, nb) = both(&scene, "stepper-max");
    assert_eq!((finished, na, nb), (Finished::MaxSteps, 37, 37));
    assert_eq!(a, b);

    // A quickly settling channel (the band wide, the liquid light) stops
    // early under `until_settled`, at the same step as the run.
    let scene = case(
        "couette",
        &[
            "resolution.particles=300",
            "time.end=2",
            "time.until_settled=true",
            "time.settle_band=0.05",
        ],
    );
    let (a, b, finished, na, nb) = both(&scene, "stepper-settled");
    assert_eq!(finished, Finished::Settled);
    assert_eq!(na, nb);
    assert_eq!(a, b);
}
