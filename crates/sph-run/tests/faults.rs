//! Every file-system call a run makes, failed in turn: the run exits 1 with
//! a message naming the file, and its folder holds whole files of one run
//! (or of the earlier run), never a torn file or a mix; a checkpoint whose
//! write failed leaves the previous one, which resumes to the uninterrupted
//! run's state bit for bit.
//!
//! The faults are injected by the `sph` binary's own test build
//! (`SPH_FAULT`, the `fault-injection` feature, `writer::disk`): the N-th
//! create, write, sync, rename or removal fails with EIO (and writes with
//! ENOSPC too), for every N until the run makes fewer calls than that.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sph"))
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sph-faults-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The run's scene: the Poiseuille channel at 289 particles, 14 steps.
const SCENE: &[&str] = &[
    "poiseuille",
    "--particles",
    "300",
    "--set",
    "time.end=0.01",
    "--set",
    "probes.error_times=[]",
];
/// The run's scene with `extra` arguments.
fn scene(extra: &[&'static str]) -> Vec<&'static str> {
    SCENE.iter().chain(extra).copied().collect()
}

/// Another scene's run, whose files an earlier run leaves in the folder.
const EARLIER: &[&str] = &["tube", "--particles", "300", "--set", "time.end=0.004"];

/// `sph run ARGS --out DIR` (or `sph run --resume DIR`), one thread, quiet,
/// with the fault `fault` planned.
fn sph_run(args: &[&str], out: &Path, resume: bool, fault: Option<&str>) -> Output {
    let mut c = sph();
    c.arg("run").args(["--quiet", "--threads", "1"]);
    if resume {
        c.arg("--resume").arg(out).args(args);
    } else {
        c.args(args).arg("--out").arg(out);
    }
    if let Some(f) = fault {
        c.env("SPH_FAULT", f);
    }
    c.output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every file under `dir` (folders' files by their relative path) with its
/// bytes; an absent folder is empty.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, rel: &str, into: &mut BTreeMap<String, Vec<u8>>) {
        let Ok(entries) = std::fs::read_dir(root.join(rel)) else {
            return;
        };
        for e in entries {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let rel = if rel.is_empty() {
                name
            } else {
                format!("{rel}/{name}")
            };
            if e.file_type().unwrap().is_dir() {
                walk(root, &rel, into);
            } else {
                into.insert(rel.clone(), std::fs::read(root.join(&rel)).unwrap());
            }
        }
    }
    let mut m = BTreeMap::new();
    walk(dir, "", &mut m);
    m
}

/// The files a run writes whose bytes differ between two runs of one
/// scene (the run id, wall-clock times): compared by what they hold.
fn varies(name: &str) -> bool {
    name.starts_with('.') || name == "summary.json" || name == "checkpoint.bin"
}

/// The state digest in a folder's summary.
fn digest(files: &BTreeMap<String, Vec<u8>>) -> Option<String> {
    let v: serde_json::Value = serde_json::from_slice(files.get("summary.json")?).ok()?;
    Some(v["state_digest"].as_str()?.to_string())
}

/// A fault scenario: an optional earlier state of the folder, then the
/// faulted command.
struct Scenario {
    tag: &'static str,
    /// Runs that set the folder up before the faulted command (each into
    /// the folder, none faulted).
    setup: Vec<Vec<&'static str>>,
    /// The faulted command's arguments.
    args: Vec<&'static str>,
    /// Whether the faulted command is `--resume` (with `args` after it).
    resume: bool,
    /// Whether the run checkpoints (a surviving checkpoint must resume).
    checkpoints: bool,
}

/// The folder's files after `s`'s setup and after its command unfaulted.
struct Reference {
    before: BTreeMap<String, Vec<u8>>,
    after: BTreeMap<String, Vec<u8>>,
}

fn prepare(s: &Scenario, dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let _ = std::fs::remove_dir_all(dir);
    for args in &s.setup {
        let o = sph_run(args, dir, false, None);
        assert!(o.status.success(), "{}: setup: {}", s.tag, stderr(&o));
    }
    snapshot(dir)
}

fn reference(s: &Scenario) -> Reference {
    let dir = temp(&format!("{}-ref", s.tag));
    let before = prepare(s, &dir);
    let o = sph_run(&s.args, &dir, s.resume, None);
    assert!(o.status.success(), "{}: {}", s.tag, stderr(&o));
    let after = snapshot(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    Reference { before, after }
}

/// The VTK collection, rewritten whole after each frame.
const PVD: &str = "particles.pvd";

/// Whether the collection `part` is the complete run's `full` as it stood
/// after one of its frames: the same head and tail, the first of its
/// frames.
fn listing_so_far(part: &[u8], full: &[u8]) -> bool {
    let lines = |b: &[u8]| -> Vec<String> {
        String::from_utf8_lossy(b)
            .lines()
            .map(String::from)
            .collect()
    };
    let (part, full) = (lines(part), lines(full));
    let frames = |l: &[String]| l.iter().filter(|x| x.starts_with("<DataSet")).count();
    let (k, n) = (frames(&part), frames(&full));
    k <= n
        && part.len() + n == full.len() + k
        && part[..part.len() - 2] == full[..full.len() - 2 - (n - k)]
        && part[part.len() - 2..] == full[full.len() - 2..]
}

/// What the folder must hold after a failed run: no temporary, no
/// summary unless its set is whole, and every file byte for byte the
/// earlier state's or the completed run's (the VTK collection as it stood
/// after one of its frames), all from one of them (a resume continues its
/// checkpoint's VTK series, so there both are allowed).
fn check_folder(s: &Scenario, r: &Reference, dir: &Path, what: &str) {
    let now = snapshot(dir);
    for name in now.keys() {
        assert!(
            !name.contains(".tmp-"),
            "{what}: a temporary stayed: {name}"
        );
    }
    let mut from_before = Vec::new();
    let mut from_after = Vec::new();
    for (name, bytes) in now.iter().filter(|(n, _)| !varies(n)) {
        let a = r.before.get(name) == Some(bytes);
        let b = r.after.get(name) == Some(bytes)
            || (name == PVD
                && r.after
                    .get(name)
                    .is_some_and(|full| listing_so_far(bytes, full)));
        assert!(a || b, "{what}: {name} is of neither run (torn?)");
        if a && !b {
            from_before.push(name.clone());
        }
        if b && !a {
            from_after.push(name.clone());
        }
    }
    if !s.resume {
        assert!(
            from_before.is_empty() || from_after.is_empty(),
            "{what}: a mix of two runs: earlier {from_before:?}, new {from_after:?}"
        );
    }
    if now.contains_key("summary.json") {
        // The summary is written last: with it, the set is the whole run's.
        let whole = if digest(&now) == digest(&r.after) {
            &r.after
        } else {
            &r.before
        };
        assert_eq!(
            digest(&now),
            digest(whole),
            "{what}: summary of neither run"
        );
        let names = |m: &BTreeMap<String, Vec<u8>>| {
            m.keys()
                .filter(|n| !n.starts_with('.'))
                .cloned()
                .collect::<Vec<_>>()
        };
        assert_eq!(
            names(&now),
            names(whole),
            "{what}: summary beside a partial set"
        );
    }
}

/// Fails every call of every kind of `s`'s command in turn and checks each
/// outcome; returns the number of faults injected.
fn every_fault(s: &Scenario) -> usize {
    let r = reference(s);
    let dir = temp(s.tag);
    let dir_text = dir.display().to_string();
    let mut injected = 0;
    for (op, err, cause) in [
        ("open", "eio", "Input/output error"),
        ("write", "eio", "Input/output error"),
        ("write", "enospc", "No space left on device"),
        ("sync", "eio", "Input/output error"),
        ("rename", "eio", "Input/output error"),
        ("remove", "eio", "Input/output error"),
    ] {
        for n in 0.. {
            assert!(n < 400, "{}: more than 400 {op} calls", s.tag);
            prepare(s, &dir);
            let fault = format!("{op}:{n}:{err}");
            let what = format!("{}, {fault}", s.tag);
            let o = sph_run(&s.args, &dir, s.resume, Some(&fault));
            let text = stderr(&o);
            if !text.contains("injected fault") {
                // Past the run's last call of this kind: it completed.
                assert!(o.status.success(), "{what}: {text}");
                assert_eq!(digest(&snapshot(&dir)), digest(&r.after), "{what}");
                break;
            }
            injected += 1;
            assert_eq!(o.status.code(), Some(1), "{what}: {text}");
            let line = text
                .lines()
                .find(|l| l.starts_with("error: "))
                .unwrap_or_else(|| panic!("{what}: no error line in {text}"));
            assert!(
                line.contains(&dir_text) && line.contains(cause),
                "{what}: the message names no file of the folder, or not the cause: {line}"
            );
            check_folder(s, &r, &dir, &what);
            if s.checkpoints && dir.join("checkpoint.bin").is_file() {
                // The checkpoint that survived resumes to the uninterrupted
                // run's state, bit for bit.
                let o = sph_run(&[], &dir, true, None);
                assert!(o.status.success(), "{what}: resume: {}", stderr(&o));
                let done = snapshot(&dir);
                assert_eq!(digest(&done), digest(&r.after), "{what}: resumed state");
                for (name, bytes) in r.after.iter().filter(|(n, _)| !varies(n)) {
                    assert_eq!(done.get(name), Some(bytes), "{what}: resumed {name}");
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!("{}: {injected} faults injected", s.tag);
    injected
}

#[test]
fn a_fresh_run_into_a_new_folder_fails_cleanly_at_every_call() {
    let n = every_fault(&Scenario {
        tag: "fresh",
        setup: vec![],
        args: scene(&[]),
        resume: false,
        checkpoints: false,
    });
    assert!(n >= 30, "only {n} fault points");
}

#[test]
fn a_fresh_run_over_an_earlier_run_fails_cleanly_at_every_call() {
    let n = every_fault(&Scenario {
        tag: "over",
        setup: vec![EARLIER.to_vec()],
        args: scene(&[]),
        resume: false,
        checkpoints: false,
    });
    assert!(n >= 40, "only {n} fault points");
}

#[test]
fn a_checkpointing_run_fails_cleanly_and_its_last_checkpoint_resumes() {
    let n = every_fault(&Scenario {
        tag: "ckpt",
        setup: vec![EARLIER.to_vec()],
        args: scene(&["--checkpoint-every", "0.003"]),
        resume: false,
        checkpoints: true,
    });
    assert!(n >= 40, "only {n} fault points");
}

#[test]
fn a_resume_fails_cleanly_and_resumes_again() {
    let n = every_fault(&Scenario {
        tag: "resume",
        setup: vec![scene(&[
            "--set",
            "output.vtk_interval=0.002",
            "--stop-at",
            "0.005",
        ])],
        args: vec![],
        resume: true,
        checkpoints: true,
    });
    assert!(n >= 20, "only {n} fault points");
}

#[test]
fn a_run_with_vtk_frames_fails_cleanly_at_every_call() {
    let n = every_fault(&Scenario {
        tag: "vtk",
        setup: vec![EARLIER.to_vec()],
        args: scene(&["--set", "output.vtk_interval=0.002"]),
        resume: false,
        checkpoints: false,
    });
    assert!(n >= 50, "only {n} fault points");
}

/// A run killed (as by `kill -9`) at each of its writes in turn never
/// leaves files of two runs: the earlier run's files are gone before the
/// first of the new run's is written.
#[test]
fn a_kill_at_any_write_never_leaves_files_of_two_runs() {
    let d = temp("kill");
    let mut k = 0;
    loop {
        // Run A complete, then run B killed at its k-th write.
        assert!(sph_run(EARLIER, &d, false, None).status.success());
        let before = snapshot(&d);
        let o = sph_run(SCENE, &d, false, Some(&format!("abort:{k}")));
        let now = snapshot(&d);
        for (f, bytes) in before.iter().filter(|(f, _)| !f.starts_with('.')) {
            assert_ne!(
                now.get(f),
                Some(bytes),
                "killed at write {k}: {f} of the earlier run survived"
            );
        }
        if o.status.success() {
            // Past the last write: the run completed, its summary last.
            assert!(now.contains_key("summary.json"));
            break;
        }
        assert!(!now.contains_key("summary.json"), "killed at write {k}");
        k += 1;
        assert!(k < 50, "a run makes fewer than 50 writes");
    }
    assert!(k >= 5, "only {k} write points");
    let _ = std::fs::remove_dir_all(d);
}
