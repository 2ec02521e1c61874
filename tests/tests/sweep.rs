//! Two shards and a collect give the same runs.csv as one unsharded sweep,
//! and a second sweep over finished runs runs nothing.

use std::path::PathBuf;
use xtask::sweep::{self, SweepConfig, TIMING_COLUMNS, ViscModel, WallModelKind};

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
        walls: vec![WallModelKind::Penalty],
        viscosity: vec![ViscModel::Fixed, ViscModel::Laminar],
        out,
        shard,
        jobs: 2,
        strategy_steps: None,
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
    // A run made by other code (another source hash) is not taken for
    // this code's: it runs again.
    let summary = whole.join("runs").join(&specs[0].key).join("summary.json");
    let text = std::fs::read_to_string(&summary).unwrap();
    let stale = text.replace(sph_run::SOURCE_HASH, "0000000000000000");
    assert_ne!(stale, text);
    std::fs::write(&summary, stale).unwrap();
    assert_eq!(sweep::run(&cfg, &specs).unwrap(), 1);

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

#[test]
fn strategy_checks_and_the_shared_finest_run() {
    // With `strategy_steps`, the first strategy runs the matrix to the end
    // and every strategy runs the first steps of each run; the compensated
    // run at the finest count is the fixed one and is made once.
    let root = sph_tests::temp_dir("sweep-check");
    let mut cfg = config(root.clone(), None);
    cfg.viscosity = vec![ViscModel::Fixed, ViscModel::Compensated];
    cfg.strategy_steps = Some(30);
    let specs = sweep::plan(&cfg).unwrap();
    // Per (count, viscosity): one full grid run and a check per strategy.
    assert_eq!(specs.len(), 12);
    assert_eq!(specs.iter().filter(|s| s.check).count(), 8);
    assert!(
        specs
            .iter()
            .filter(|s| s.check)
            .all(|s| s.scene.time.max_steps == Some(30))
    );
    // At 240 particles the compensated runs (full and checks) are the fixed
    // ones: 3 runs fewer.
    assert_eq!(sweep::run(&cfg, &specs).unwrap(), 9);
    assert_eq!(
        sweep::collect(&specs, std::slice::from_ref(&root), &root).unwrap(),
        0
    );
    let csv = std::fs::read_to_string(root.join("runs.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 12);
    let full = |visc: &str| {
        rows.iter()
            .find(|r| r[0] == "240" && r[4] == visc && r[5] == "full")
            .unwrap()
            .clone()
    };
    let (f, c) = (full("fixed"), full("compensated"));
    assert_eq!(f[6..], c[6..], "the shared run is one run");
    let report = std::fs::read_to_string(root.join("report.md")).unwrap();
    assert!(
        report.contains("4 pairs of runs differing only in the neighbour strategy were compared over the strategy checks: every one has a bit-identical end state"),
        "{report}"
    );
    let _ = std::fs::remove_dir_all(root);
}
