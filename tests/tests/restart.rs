//! A run stopped with a checkpoint and resumed ends bit-identical to an
//! uninterrupted one; a damaged checkpoint is refused.

use sph_run::RunOptions;
use sph_run::Status;
use sph_tests::{case, temp_dir};

fn opts(out: &std::path::Path) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        progress: false,
        ..Default::default()
    }
}

#[test]
fn resumed_couette_with_moving_wall_particles_is_bit_identical() {
    // Model 3's wall particles move with the lid; the checkpoint must put
    // them, and the list built from them, back as they were.
    let mut scene = case(
        "couette",
        &[
            "resolution.particles=300",
            "time.end=0.05",
            "wall_model=dummy",
            "probes.error_times=[0.02]",
        ],
    );
    scene.walls[1].velocity = [0.002, 0.0];
    whole_and_resumed_agree(&scene, 0.0311, "dummy");
}

#[test]
fn resumed_semi_analytic_walls_are_bit_identical() {
    // Model 4 keeps no state between steps: its shares are recomputed from
    // the walls' pose at every evaluation, so a resumed run must retrace
    // the uninterrupted one exactly, a moving lid included.
    let mut scene = case(
        "couette",
        &[
            "resolution.particles=300",
            "time.end=0.05",
            "wall_model=semi_analytic",
            "probes.error_times=[0.02]",
        ],
    );
    scene.walls[1].velocity = [0.002, 0.0];
    whole_and_resumed_agree(&scene, 0.0311, "semi");
}

#[test]
fn resumed_implicit_solve_under_wall_particles_is_bit_identical() {
    // The implicit solve's fixed point on the wall particles' ghost
    // velocities keeps the directions it explored from step to step; the
    // checkpoint must carry them, or the resumed steps would stop at other
    // iterates of the same tolerance.
    let scene = case(
        "poiseuille_implicit",
        &[
            "resolution.particles=300",
            "time.end=0.4",
            "wall_model=dummy",
            "probes.error_times=[0.2]",
        ],
    );
    whole_and_resumed_agree(&scene, 0.15, "implicit-dummy");
}

#[test]
fn resumed_particle_normalisation_is_bit_identical() {
    // The laminar tensors are measured anew at every evaluation, so the
    // checkpoint need not carry them; the implicit solve keeps its own copy
    // for the wall particles' constant.
    let scene = case(
        "poiseuille_implicit",
        &[
            "resolution.particles=300",
            "time.end=0.4",
            "wall_model=dummy",
            "viscosity.laminar.normalisation=particle",
            "probes.error_times=[0.2]",
        ],
    );
    whole_and_resumed_agree(&scene, 0.15, "implicit-dummy-tensors");
}

/// Runs `scene` whole and stopped at `stop_at` then resumed, and checks
/// that both end with the same files.
fn whole_and_resumed_agree(scene: &sph_run::Scene, stop_at: f64, tag: &str) {
    let whole = temp_dir(&format!("whole-{tag}"));
    let a = sph_run::run(scene, &opts(&whole)).unwrap();
    let piece = temp_dir(&format!("piece-{tag}"));
    let mut o = opts(&piece);
    o.stop_at = Some(stop_at);
    let first = sph_run::run(scene, &o).unwrap();
    assert_eq!(first.status, Status::Interrupted);
    let b = sph_run::resume(&opts(&piece)).unwrap();
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.reference_errors_at, b.reference_errors_at);
    for f in ["particles.csv", "profile.csv", "timeseries.csv"] {
        let x = std::fs::read(whole.join(f)).unwrap();
        let y = std::fs::read(piece.join(f)).unwrap();
        assert!(x == y, "{f} differs after resuming");
    }
    let _ = std::fs::remove_dir_all(whole);
    let _ = std::fs::remove_dir_all(piece);
}

#[test]
fn resumed_run_is_bit_identical() {
    // The tube (walls, friction, continuity density) with VTK frames, so
    // every piece of state a run carries is exercised; under both
    // continuity integrators (Heun carries its last rate across steps too).
    for integrator in ["verlet", "heun"] {
        resumed_tube_is_bit_identical(integrator);
    }
}

fn resumed_tube_is_bit_identical(integrator: &str) {
    let set = format!("integrator={integrator}");
    let scene = case(
        "tube",
        &[
            "resolution.particles=300",
            "time.end=0.03",
            "time.until_settled=false",
            "output.vtk_interval=0.01",
            &set,
        ],
    );
    let whole = temp_dir(&format!("whole-{integrator}"));
    let a = sph_run::run(&scene, &opts(&whole)).unwrap();
    let piece = temp_dir(&format!("piece-{integrator}"));
    let mut o = opts(&piece);
    o.stop_at = Some(0.0123);
    o.checkpoint_every = Some(0.005);
    let first = sph_run::run(&scene, &o).unwrap();
    assert_eq!(first.status, Status::Interrupted);
    assert!(first.stopped_at.unwrap() >= 0.0123 && first.steps < a.steps);
    let b = sph_run::resume(&opts(&piece)).unwrap();
    assert_eq!(b.status, Status::Completed);
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.end_time.to_bits(), b.end_time.to_bits());
    assert_eq!(a.state_digest, b.state_digest, "{integrator}");
    for f in [
        "particles.csv",
        "profile.csv",
        "pressure.csv",
        "timeseries.csv",
        "particles.pvd",
        "vtk/frame_00003.vtu",
    ] {
        let x = std::fs::read(whole.join(f)).unwrap();
        let y = std::fs::read(piece.join(f)).unwrap();
        assert!(x == y, "{integrator}: {f} differs after resuming");
    }
    // A checkpoint of another format version is refused by its version,
    // even with a checksum that matches: the version (a varint, one byte)
    // follows the 8-byte magic.
    let path = piece.join("checkpoint.bin");
    let good = std::fs::read(&path).unwrap();
    let mut old = good[..good.len() - 8].to_vec();
    assert_eq!(old[8] as u32, sph_run::checkpoint::FORMAT);
    old[8] -= 1;
    let sum = sph_run::fnv1a(&old);
    old.extend_from_slice(&sum.to_le_bytes());
    std::fs::write(&path, &old).unwrap();
    let e = sph_run::resume(&opts(&piece)).unwrap_err();
    let want = format!("format version {}", sph_run::checkpoint::FORMAT - 1);
    assert!(e.to_string().contains(&want), "{e}");
    // A damaged checkpoint is refused, not half-used.
    let mut bytes = good;
    bytes.truncate(bytes.len() - 5);
    std::fs::write(&path, bytes).unwrap();
    let e = sph_run::resume(&opts(&piece)).unwrap_err();
    assert!(e.to_string().contains("damaged"), "{e}");
    let _ = std::fs::remove_dir_all(whole);
    let _ = std::fs::remove_dir_all(piece);
}
