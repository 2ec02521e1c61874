"""The Python bindings: scenes and their errors, overrides, particle arrays,
the same results as the command line, interruption, checkpoints."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import sph_tube
from conftest import REPO, sph_binary

# A short Poiseuille start-up: 289 particles, 0.04 s, an error time that does
# not fall on the step grid (so the steps must be cut as the CLI cuts them).
SHORT = {"time.end": 0.04, "probes.error_times": [0.0173]}


def short_scene(**extra):
    return sph_tube.load("poiseuille", particles=300, overrides={**SHORT, **extra})


# ---------------------------------------------------------------- scenes


def test_cases_are_listed_with_descriptions():
    cases = sph_tube.cases()
    assert "poiseuille" in cases and "tube" in cases
    assert all(isinstance(d, str) and d for d in cases.values())
    assert sph_tube.case_source("couette").lstrip().startswith(("//", "("))


def test_a_case_a_file_ron_text_and_a_dict_give_the_same_scene(tmp_path):
    by_name = sph_tube.load("couette")
    path = tmp_path / "couette.ron"
    path.write_text(sph_tube.case_source("couette"))
    by_file = sph_tube.load(path)
    by_text = sph_tube.Scene.from_ron(sph_tube.case_source("couette"))
    by_dict = sph_tube.load(by_name.to_dict())
    assert by_name.to_ron() == by_file.to_ron() == by_text.to_ron() == by_dict.to_ron()
    assert by_file.file == str(path)
    assert by_dict.file == "<dict>"
    # A dict with fields left out takes the defaults, as a scene file does.
    box = {"min": [0, 0], "max": [1e-3, 1e-3]}
    sparse = {"name": "sparse", "domain": {**box, "periodic": [True, True]}, "fluid": [{"rect": box}]}
    assert sph_tube.load(sparse).to_dict()["h_over_dx"] == sph_tube.load("tube").to_dict()["h_over_dx"]


def test_overrides_particles_and_neighbours_act_as_on_the_command_line():
    s = sph_tube.load(
        "tube",
        particles=500,
        neighbors="bvh",
        overrides={"viscosity.alpha": 0.05, "walls.*.friction": 0.3, "density": "summation"},
    )
    d = s.to_dict()
    assert d["resolution"] == {"particles": 500}
    assert d["neighbors"] == "bvh"
    assert d["viscosity"]["artificial"]["alpha"] == 0.05
    assert all(w["friction"] == 0.3 for w in d["walls"])
    assert d["density"] == "summation"
    # with_overrides returns a changed copy; the scene itself is unchanged.
    t = s.with_overrides({"time.end": 0.5})
    assert t.to_dict()["time"]["end"] == 0.5 and s.to_dict()["time"]["end"] != 0.5


def test_check_returns_what_sph_check_prints_as_a_dict():
    c = sph_tube.load("poiseuille", particles=300).check()
    d = c["derived"]
    assert d["particles"] == 289
    assert d["h"] == pytest.approx(1.3 * d["dx"], rel=1e-12)
    assert c["kernel"] == "cubic_spline" and c["neighbors"] == "grid"
    assert c["text"].startswith("scene        poiseuille")
    assert "time step" in c["text"] and d["predicted_steps"] > 0
    exe = sph_binary()
    if exe:
        cli = subprocess.run(
            [exe, "check", "poiseuille", "--particles", "300"],
            capture_output=True, text=True, check=True,
        )
        assert cli.stdout == c["text"]


# ---------------------------------------------------------------- errors


def test_a_bad_scene_raises_scene_error_naming_file_field_and_reason(tmp_path):
    with pytest.raises(sph_tube.SceneError) as e:
        sph_tube.load("poiseuille", overrides={"h_over_dx": -1.0})
    assert e.value.field == "h_over_dx" and e.value.file == "<built-in poiseuille>"
    assert "h_over_dx" in str(e.value) and e.value.reason
    assert isinstance(e.value, ValueError)

    with pytest.raises(sph_tube.SceneError) as e:
        sph_tube.load("poiseuille", overrides={"viscosity.alfa": 1})
    assert e.value.field == "viscosity.alfa"

    d = sph_tube.load("poiseuille").to_dict()
    d["viscosity"] = {"laminar": {"nu": "thick"}}
    with pytest.raises(sph_tube.SceneError) as e:
        sph_tube.load(d)
    assert e.value.field == "viscosity.laminar.nu" and "expected f64" in str(e.value)

    with pytest.raises(sph_tube.SceneError) as e:
        sph_tube.load("no_such_case_or_file")
    assert "no such file" in str(e.value)

    bad = tmp_path / "bad.ron"
    bad.write_text("(name: \"x\", h_over_dx: )")
    with pytest.raises(sph_tube.SceneError) as e:
        sph_tube.load(bad)
    assert e.value.file == str(bad) and e.value.line == 1 and e.value.column is not None

    with pytest.raises(ValueError, match="threads=0"):
        sph_tube.Simulation(short_scene(), threads=0)
    with pytest.raises(ValueError, match="stop_at"):
        sph_tube.run(short_scene(), tmp_path / "o", stop_at=-1.0)


def test_the_watchdog_raises_simulation_error_with_its_diagnosis(out):
    scene = short_scene(**{"watchdog.max_density_deviation": 1e-9})
    sim = sph_tube.Simulation(scene)
    with pytest.raises(sph_tube.SimulationError) as e:
        sim.run()
    d = e.value.diagnosis
    assert d["quantity"].startswith("|rho/rho0 - 1|") or "density" in d["quantity"]
    assert d["value"] > d["limit"] == 1e-9 and len(d["position"]) == 2 and d["advice"]
    assert (e.value.step, e.value.quantity, e.value.limit) == (d["step"], d["quantity"], 1e-9)
    assert e.value.path is None
    # The whole run fails the same way and leaves its summary.
    with pytest.raises(sph_tube.SimulationError) as e:
        sph_tube.run(scene, out)
    assert e.value.diagnosis["step"] == d["step"]
    assert json.loads((out / "summary.json").read_text())["status"] == "failed"
    assert e.value.path == str(out) and e.value.step == d["step"]


def test_an_output_folder_that_is_a_file_raises_output_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(sph_tube.OutputError) as e:
        sph_tube.run(short_scene(), blocker)
    assert isinstance(e.value, OSError) and str(blocker) in str(e.value)


# ---------------------------------------------------------------- arrays


def test_particle_fields_are_arrays_of_the_right_shapes_and_types():
    sim = sph_tube.Simulation(short_scene())
    n = len(sim)
    assert n == 289
    for name, shape, dtype in [
        ("positions", (n, 2), np.float64),
        ("velocities", (n, 2), np.float64),
        ("density", (n,), np.float64),
        ("pressure", (n,), np.float64),
        ("mass", (n,), np.float64),
        ("ids", (n,), np.uint32),
    ]:
        a = getattr(sim, name)
        assert a.shape == shape and a.dtype == dtype, name
    assert sorted(sim.ids.tolist()) == list(range(n))
    rho0 = sim.scene.to_dict()["material"]["rho0"]
    assert np.allclose(sim.density, rho0, rtol=1e-2)
    # Copies: changing one changes nothing in the simulation.
    x = sim.positions
    x[:] = 0.0
    assert not np.all(sim.positions == 0.0)
    assert sim.step(5) == 5 and sim.steps == 5 and sim.time > 0
    ts = sim.time_series
    assert set(ts) == {"t", "u_centre", "kinetic_energy", "max_density_deviation"}
    assert ts["t"][0] == 0.0 and len(ts["t"]) >= 1
    loads = sim.wall_loads()
    assert len(loads) == 2 and set(loads[0]) == {
        "force",
        "torque",
        "contact",
        "pairs",
        "impulse",
        "angular_impulse",
    }
    # From rest, the liquid's momentum is the body force's impulse less
    # the walls' integrated loads, to round-off.
    p = (sim.mass[:, None] * sim.velocities).sum(axis=0)
    g = np.array(sim.scene.to_dict()["body_force"])
    body = sim.mass.sum() * g * sim.time
    walls = np.sum([w["impulse"] for w in loads], axis=0)
    assert np.linalg.norm(p - (body - walls)) <= 1e-9 * np.linalg.norm(body)


def test_the_reference_is_the_analytic_start_up_flow():
    sim = sph_tube.Simulation(short_scene())
    sim.run()
    v = sim.reference_velocity(sim.positions)
    assert v.shape == (len(sim), 2) and np.all(v[:, 1] == 0.0)
    # The run's own error at the particles is what summary.json reports:
    # a few per cent of the peak at 300 particles, at 0.04 s.
    err = np.sqrt(np.mean((sim.velocities[:, 0] - v[:, 0]) ** 2)) / np.abs(v[:, 0]).max()
    assert 0.0 < err < 0.05
    # Start-up from rest: the analytic velocity grows with time.
    assert np.all(sim.reference_velocity(sim.positions, t=0.02)[:, 0] <= v[:, 0] + 1e-15)
    with pytest.raises(ValueError, match="no pressure field"):
        sim.reference_pressure(sim.positions)
    tank = sph_tube.Simulation(sph_tube.load("hydrostatic", particles=300))
    p = tank.reference_pressure(tank.positions)
    assert p.shape == (len(tank),) and p.min() >= 0.0
    with pytest.raises(ValueError, match="no reference"):
        sph_tube.Simulation(sph_tube.load("box", particles=300)).reference_velocity([[0.0, 0.0]])


# ---------------------------------------------------------------- same results


def test_stepped_from_python_ends_in_the_state_sph_run_ends_in(tmp_path):
    scene = short_scene()
    sim = sph_tube.Simulation(scene, threads=1)
    assert sim.run() == "end"
    digest = sim.state_digest()
    # Any thread count and neighbour search: the same state.
    other = sph_tube.Simulation(scene.with_overrides(neighbors="bvh"), threads=2)
    other.run()
    assert other.state_digest() == digest
    summary = sph_tube.run(scene, tmp_path / "py")
    assert summary["state_digest"] == digest and summary["steps"] == sim.steps
    # The errors the summary reports, from the stepped state.
    assert sim.reference_errors() == summary["reference_errors"]
    exe = sph_binary()
    if os.environ.get("SPH_BIN") or exe:
        assert exe, "SPH_BIN is set but names no file"
        ron = tmp_path / "scene.ron"
        ron.write_text(scene.to_ron())
        subprocess.run(
            [exe, "run", str(ron), "--out", str(tmp_path / "cli"), "--quiet"],
            check=True, capture_output=True,
        )
        cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
        assert cli["state_digest"] == digest
        # The same files, too.
        assert sorted(p.name for p in (tmp_path / "cli").iterdir()) == sorted(
            p.name for p in (tmp_path / "py").iterdir()
        )


def test_run_in_pieces_retraces_the_run_made_whole():
    scene = short_scene()
    whole = sph_tube.Simulation(scene)
    whole.run()
    pieces = sph_tube.Simulation(scene)
    assert pieces.run(until=0.011) == "until" and 0.011 <= pieces.time < 0.04
    pieces.step(3)
    assert pieces.run() == "end" and pieces.finished == "end"
    assert pieces.state_digest() == whole.state_digest()
    assert pieces.step(10) == 0  # the run is over


def test_checkpoint_and_resume_are_bit_identical(tmp_path):
    scene = short_scene()
    whole = sph_tube.run(scene, tmp_path / "whole")
    first = sph_tube.run(scene, tmp_path / "pieces", stop_at=0.02)
    assert first["status"] == "interrupted" and first["stopped_at"] >= 0.02 and (tmp_path / "pieces" / "checkpoint.bin").is_file()
    second = sph_tube.resume(tmp_path / "pieces")
    assert second["status"] == "completed"
    assert second["state_digest"] == whole["state_digest"]
    with pytest.raises(sph_tube.CheckpointError):
        sph_tube.resume(tmp_path / "no_such_run")


# ---------------------------------------------------------------- interruption

INTERRUPTED = textwrap.dedent(
    """
    import sys, sph_tube
    scene = sph_tube.load("poiseuille", particles=300,
                          overrides={"time.end": 50.0, "probes.error_times": []})
    what = sys.argv[1]
    try:
        if what == "step":
            sim = sph_tube.Simulation(scene)
            print("ready", flush=True)
            sim.run()
        else:
            print("ready", flush=True)
            sph_tube.run(scene, sys.argv[2])
    except KeyboardInterrupt:
        if what == "step":
            n, t = sim.steps, sim.time
            assert n > 0 and 0 < t < 50
            assert sim.step(2) == 2 and sim.steps == n + 2  # whole, and goes on
        print("interrupted", flush=True)
        sys.exit(0)
    print("not interrupted", flush=True)
    sys.exit(1)
    """
)


@pytest.mark.parametrize("what", ["step", "run"])
def test_ctrl_c_stops_at_the_end_of_a_step_and_raises_keyboard_interrupt(tmp_path, what):
    out = tmp_path / "out"
    p = subprocess.Popen(
        [sys.executable, "-c", INTERRUPTED, what, str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 0, stderr
    assert stdout.strip() == "interrupted"
    if what == "run":
        summary = json.loads((out / "summary.json").read_text())
        assert summary["status"] == "interrupted"
        assert (out / "checkpoint.bin").is_file()


def test_the_interpreter_runs_other_threads_while_a_simulation_steps():
    import threading

    sim = sph_tube.Simulation(
        sph_tube.load("poiseuille", particles=300, overrides={"time.end": 3.0, "probes.error_times": []}),
        threads=1,
    )
    worker = threading.Thread(target=sim.run)
    ticks = 0
    t0 = time.perf_counter()
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - t0
    assert sim.finished == "end"
    # A held lock would let this loop run about once per 50 ms poll; a
    # released one lets it run every millisecond or so (a sleep of 1 ms
    # lasts 1-2 ms on a loaded machine: at least five times the polls).
    assert elapsed > 0.1, elapsed
    assert ticks > 5 * elapsed / 0.05, (ticks, elapsed)
