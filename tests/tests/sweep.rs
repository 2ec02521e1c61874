//! Two shards and a collect give the same runs.csv as one unsharded sweep,
//! and a second sweep over finished runs runs nothing.

use std::path::PathBuf;
use xtask::sweep::{self, SweepConfig, TIMING_COLUMNS, ViscModel, WallModel};

fn config(out: PathBuf, shard: Option<(usize, usize)>) -> SweepConfig {
    let text = sph_run::cases::get("tube").unwrap().to_string();
    SweepConfig {
        scene: (text, "tube".into()),
        overrides: vec![
            "time.end=0.004".into(),
            "time.until_settled=false".into(),
            "output.plots=false".into(),
        ],
        particles: vec![120, 240],
        neighbors: vec!["grid".parse().unwrap(), "bvh".parse().unwrap()],
        walls: vec![WallModel::Penalty],
        viscosity: vec![ViscModel::Fixed, ViscModel::Laminar],
        out,
        shard,
        jobs: 2,
    }
}

/// runs.csv without the columns that measure the machine (wall times).
fn physics_columns(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("runs.csv"))
        .unwrap()
        .lines()
        .map(|l| {
            let cols: Vec<&str> = l.split(',').collect();
            cols[..cols.len() - TIMING_COLUMNS].join(",")
        })
        .collect()
}

#[test]
fn shards_plus_collect_equal_one_sweep() {
    let root = sph_tests::temp_dir("sweep");
    let whole = root.join("whole");
    let cfg = config(whole.clone(), None);
    let specs = sweep::plan(&cfg).unwrap();
    assert_eq!(specs.len(), 8);
    assert_eq!(sweep::run(&cfg, &specs).unwrap(), 8);
    assert_eq!(
        sweep::collect(&specs, std::slice::from_ref(&whole), &whole).unwrap(),
        0
    );
    // Resumable: everything is there, nothing runs again.
    assert_eq!(sweep::run(&cfg, &specs).unwrap(), 0);

    let (a, b, merged) = (root.join("a"), root.join("b"), root.join("merged"));
    for (k, dir) in [(0, &a), (1, &b)] {
        let cfg = config(dir.clone(), Some((k, 2)));
        assert_eq!(sweep::run(&cfg, &specs).unwrap(), 4);
    }
    // Each shard alone is incomplete; together they are the matrix.
    assert_eq!(
        sweep::collect(&specs, std::slice::from_ref(&a), &merged).unwrap(),
        4
    );
    assert_eq!(sweep::collect(&specs, &[a, b], &merged).unwrap(), 0);
    let (w, m) = (physics_columns(&whole), physics_columns(&merged));
    assert_eq!(w.len(), 9);
    assert_eq!(w, m);
    // The report says the strategies agreed.
    let report = std::fs::read_to_string(merged.join("report.md")).unwrap();
    assert!(report.contains("4 pairs of runs differing only in the neighbour strategy were compared: every one has a bit-identical"), "{report}");
    let _ = std::fs::remove_dir_all(root);
}
