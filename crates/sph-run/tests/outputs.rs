//! The `sph` binary's promises about its output folder: one run's files
//! only, one run at a time, checkpoints that resume only their own run,
//! bounded inputs, and a clean stop on SIGINT.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sph"))
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sph-outputs-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(args: &[&str], out: &Path) -> Output {
    sph()
        .arg("run")
        .args(args)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--threads", "1"])
        .output()
        .unwrap()
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn status(dir: &Path) -> String {
    sph_run::Summary::read(dir).unwrap().status.to_string()
}

#[test]
fn a_folder_holds_the_files_of_one_run_only() {
    let d = temp("mix");
    // A complete run, then a failed one (a watchdog bound no step can keep)
    // into the same folder: nothing of the first survives beside the failure.
    let o = run(&["tube", "--set", "time.end=0.005"], &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(d.join("particles.csv").exists() && d.join("profile.svg").exists());
    let o = run(
        &[
            "tube",
            "--set",
            "time.end=0.05",
            "--set",
            "watchdog.max_density_deviation=1e-12",
        ],
        &d,
    );
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(status(&d), "failed");
    for stale in [
        "particles.csv",
        "profile.csv",
        "profile.svg",
        "pressure.csv",
    ] {
        assert!(
            !d.join(stale).exists(),
            "{stale} of the earlier run survived"
        );
    }
    assert!(d.join("particles_at_failure.csv").exists());
    // And a complete run after the failure leaves no failure dump.
    let o = run(&["tube", "--set", "time.end=0.005"], &d);
    assert!(o.status.success());
    assert!(
        !d.join("particles_at_failure.csv").exists(),
        "{:?}",
        files(&d)
    );
    assert_eq!(status(&d), "completed");
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn a_held_folder_is_refused_and_temporaries_are_cleared() {
    let d = temp("lock");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join(".summary.json.tmp-999999"), b"torn").unwrap();
    // Hold the lock as a running sph would.
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(d.join(".lock"))
        .unwrap();
    lock.try_lock().unwrap();
    let o = run(&["tube", "--set", "time.end=0.005"], &d);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("another run is writing"));
    assert!(!d.join("summary.json").exists());
    drop(lock);
    let o = run(&["tube", "--set", "time.end=0.005"], &d);
    assert!(o.status.success());
    assert!(
        !d.join(".summary.json.tmp-999999").exists(),
        "{:?}",
        files(&d)
    );
    let _ = std::fs::remove_dir_all(d);
}

fn resume(dir: &Path, extra: &[&str]) -> Output {
    sph()
        .args(["run", "--quiet", "--threads", "1", "--resume"])
        .arg(dir)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn a_checkpoint_resumes_only_its_own_intact_run() {
    let d = temp("ckpt");
    let stop = ["tube", "--set", "time.end=0.01", "--stop-at", "0.004"];
    let o = run(&stop, &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(status(&d), "interrupted");
    let good = std::fs::read(d.join("checkpoint.bin")).unwrap();
    // One flipped bit anywhere: refused as damaged.
    for at in [9, good.len() / 2, good.len() - 1] {
        let mut bad = good.clone();
        bad[at] ^= 0x10;
        std::fs::write(d.join("checkpoint.bin"), &bad).unwrap();
        let o = resume(&d, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "byte {at}: {err}");
        assert!(err.contains("damaged"), "byte {at}: {err}");
    }
    // Another run's intact checkpoint, copied in: refused.
    let other = temp("ckpt-other");
    assert!(run(&stop, &other).status.success());
    std::fs::copy(other.join("checkpoint.bin"), d.join("checkpoint.bin")).unwrap();
    let o = resume(&d, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("belongs to another run"), "{err}");
    // Its own checkpoint resumes.
    std::fs::write(d.join("checkpoint.bin"), &good).unwrap();
    let o = resume(&d, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(status(&d), "completed");
    // A fresh run of another scene into the folder removes the old
    // checkpoint, so a later resume cannot bring back the old scene.
    assert!(run(&stop, &other).status.success());
    let fresh = [
        "poiseuille",
        "--set",
        "time.end=0.01",
        "--set",
        "probes.error_times=[]",
    ];
    assert!(run(&fresh, &other).status.success());
    assert!(!other.join("checkpoint.bin").exists());
    let o = resume(&other, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(status(&other), "completed");
    // Resuming a folder that does not exist creates nothing.
    let missing = temp("ckpt-missing");
    let o = resume(&missing, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!missing.exists());
    let _ = std::fs::remove_dir_all(d);
    let _ = std::fs::remove_dir_all(other);
}

#[test]
fn thread_counts_are_bounded() {
    let d = temp("threads");
    for t in ["0", "100000"] {
        let o = sph()
            .args(["run", "tube", "--quiet", "--threads", t, "--out"])
            .arg(&d)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "--threads {t}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--threads"));
        assert!(!d.exists());
    }
}

#[cfg(unix)]
#[test]
fn sigint_stops_cleanly_with_a_checkpoint_that_resumes() {
    let d = temp("sigint");
    // A run far longer than the test, interrupted once it has claimed its
    // folder (the handler is installed before that): whenever the signal
    // lands, the run stops at the end of that step.
    let mut child = sph()
        .arg("run")
        .args([
            "tube",
            "--set",
            "time.end=100",
            "--quiet",
            "--threads",
            "1",
            "--out",
        ])
        .arg(&d)
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !d.join(".run").exists() {
        assert!(
            t0.elapsed().as_secs() < 60,
            "the run never claimed its folder"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    assert_eq!(child.wait().unwrap().code(), Some(130));
    assert_eq!(status(&d), "interrupted");
    for f in [
        "checkpoint.bin",
        "timeseries.csv",
        "particles.csv",
        "summary.json",
    ] {
        assert!(
            d.join(f).exists(),
            "{f} missing after SIGINT: {:?}",
            files(&d)
        );
    }
    assert!(
        !files(&d).iter().any(|f| f.contains(".tmp-")),
        "{:?}",
        files(&d)
    );
    // The checkpoint goes on: a little further, then stop again.
    let t = sph_run::Summary::read(&d).unwrap().end_time;
    let o = resume(&d, &["--stop-at", &format!("{}", t + 1e-3)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(sph_run::Summary::read(&d).unwrap().end_time > t);
    let _ = std::fs::remove_dir_all(d);
}

/// Every file under `dir`, folders' files by their relative path.
fn tree(dir: &Path) -> Vec<String> {
    let mut v = Vec::new();
    for name in files(dir) {
        let p = dir.join(&name);
        if p.is_dir() {
            v.extend(files(&p).into_iter().map(|f| format!("{name}/{f}")));
        } else {
            v.push(name);
        }
    }
    v
}

/// Every shipped case run in turn into one folder, with checkpoints and VTK
/// frames on every other one: after each, the folder holds exactly the
/// files the same run writes into a folder of its own (the outputs a fresh
/// run clears are the outputs the run's writers name, so none of an
/// earlier run's can stay behind).
#[test]
fn every_case_in_turn_into_one_folder_leaves_the_last_runs_files_only() {
    let shared = temp("cases-shared");
    let alone = temp("cases-alone");
    // The first case again at the end, so that the last one's files must
    // go too.
    let cases = sph_run::cases::CASES
        .iter()
        .chain(&sph_run::cases::CASES[..1]);
    for (k, (case, _)) in cases.enumerate() {
        // Forty steps of the case at 400 particles, so that the case
        // analyses (the cavity's window, the decay's fit) have samples.
        let over = vec!["resolution.particles=400".to_string()];
        let scene = sph_run::Scene::load(sph_run::cases::get(case).unwrap(), case, &over).unwrap();
        let dt = sph_run::Simulation::new(&scene)
            .unwrap()
            .derived
            .limits
            .dt();
        let end = format!("time.end={:e}", 40.0 * dt);
        let mut args = vec![*case, "--particles", "400", "--set", end.as_str()];
        args.extend(["--set", "probes.error_times=[]"]);
        let (vtk, every) = (
            format!("output.vtk_interval={:e}", 10.0 * dt),
            format!("{:e}", 20.0 * dt),
        );
        if k % 2 == 0 {
            args.extend(["--set", vtk.as_str(), "--checkpoint-every", every.as_str()]);
        }
        let _ = std::fs::remove_dir_all(&alone);
        let o = run(&args, &alone);
        assert!(
            o.status.success(),
            "{case}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let o = run(&args, &shared);
        assert!(
            o.status.success(),
            "{case}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let want: Vec<String> = tree(&alone).into_iter().filter(|f| f != ".run").collect();
        let got: Vec<String> = tree(&shared).into_iter().filter(|f| f != ".run").collect();
        assert_eq!(got, want, "{case}: the folder holds another run's files");
    }
    let _ = std::fs::remove_dir_all(shared);
    let _ = std::fs::remove_dir_all(alone);
}
