//! `sph_tube._native`: the Python bindings of the `sph` simulator.
//!
//! A thin layer over `sph-run`: a scene is the driver's [`sph_run::Scene`]
//! (read from a file, a built-in case, RON text or a Python dict, with the
//! CLI's `--set` overrides), a simulation is [`sph_run::Simulation`]
//! stepped through [`sph_run::Stepper`] (the run loop's own stop rules, so a
//! scene stepped here ends in the state `sph run` ends in, bit for bit),
//! and a whole run is [`sph_run::run`], writing exactly what `sph run`
//! writes. Dicts cross the boundary as JSON through Python's `json`
//! module; particle fields leave as fresh numpy arrays (copies).
//!
//! The interpreter's lock is released while stepping; every 50 ms of
//! stepping (at the end of a step) the bindings take it back to look for a
//! signal, so Ctrl-C stops a call at the end of its step and raises
//! `KeyboardInterrupt`, the simulation left whole and able to go on.

use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike2};
use pyo3::IntoPyObjectExt;
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sph_run::reference::Analytic;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

create_exception!(
    sph_tube,
    SceneError,
    PyValueError,
    "A scene was refused: the message names the file, the field and what is wrong \
     (attributes `file`, `field`, `line`, `column`, `reason`; absent parts are None)."
);
create_exception!(
    sph_tube,
    SimulationError,
    PyRuntimeError,
    "A run failed while stepping: the watchdog stopped it, a value became non-finite, \
     the neighbour search or the implicit solve failed. Attribute `diagnosis` holds the \
     watchdog's record as a dict, and each of its fields is an attribute too (step, time, \
     particle, position, quantity, value, limit, limits, binding, advice); None for the \
     other failures. `path`: the output folder of a whole run (its summary and time \
     series up to the failure are there), None for a Simulation."
);
create_exception!(
    sph_tube,
    OutputError,
    PyOSError,
    "An output folder could not be claimed or a file not written (attribute `path`)."
);
create_exception!(
    sph_tube,
    CheckpointError,
    PyValueError,
    "A checkpoint could not be resumed (attribute `path`): missing, damaged, of another \
     format, of another run, or written by other code."
);

/// How long the bindings step with the interpreter's lock released before
/// they look for a signal (at the end of the step that passes it).
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Sets attributes on a new exception's value.
fn with_attrs(py: Python<'_>, err: PyErr, attrs: &[(&str, Py<PyAny>)]) -> PyErr {
    let value = err.value(py);
    for (k, v) in attrs {
        // An attribute that cannot be set leaves the message, which
        // carries everything, intact.
        let _ = value.setattr(*k, v.bind(py));
    }
    err
}

fn none(py: Python<'_>) -> Py<PyAny> {
    py.None()
}

fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> Py<PyAny> {
    v.into_py_any(py).unwrap_or_else(|_| py.None())
}

/// A refused scene as `SceneError`, with its parts as attributes.
fn scene_error(py: Python<'_>, e: &sph_run::SceneError) -> PyErr {
    use sph_run::SceneError as E;
    let err = SceneError::new_err(e.to_string());
    let (file, field, line, col, reason) = match e {
        E::Io { file, message } => (file.clone(), None, None, None, message.clone()),
        E::Syntax {
            file,
            line,
            col,
            message,
        } => (file.clone(), None, Some(*line), Some(*col), message.clone()),
        E::Field {
            file,
            field,
            message,
        } => (
            file.clone(),
            Some(field.clone()),
            None,
            None,
            message.clone(),
        ),
    };
    with_attrs(
        py,
        err,
        &[
            ("file", obj(py, file)),
            ("field", field.map_or_else(|| none(py), |f| obj(py, f))),
            ("line", line.map_or_else(|| none(py), |l| obj(py, l))),
            ("column", col.map_or_else(|| none(py), |c| obj(py, c))),
            ("reason", obj(py, reason)),
        ],
    )
}

/// Parses JSON text into a Python object through Python's `json` module.
fn from_json(py: Python<'_>, text: &str) -> PyResult<Py<PyAny>> {
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// Serialises a value to JSON and reads it back as a Python object.
fn to_py<T: serde::Serialize>(py: Python<'_>, v: &T) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    from_json(py, &text)
}

/// A failure while stepping as `SimulationError`, the watchdog's
/// diagnosis attached.
fn step_error(py: Python<'_>, e: &sph_run::sim::StepError) -> PyErr {
    diagnosed(py, format!("simulation failed: {e}"), e)
}

/// `SimulationError` with `message`: the watchdog's diagnosis as the dict
/// `diagnosis` and each of its fields as an attribute (`step`, `time`,
/// `particle`, `position`, `quantity`, `value`, `limit`, `limits`,
/// `binding`, `advice`), None for failures the watchdog did not diagnose.
fn diagnosed(py: Python<'_>, message: String, e: &sph_run::sim::StepError) -> PyErr {
    let err = SimulationError::new_err(message);
    let diagnosis = match e {
        sph_run::sim::StepError::Watchdog(d) => to_py(py, &**d).ok(),
        _ => None,
    };
    let mut attrs: Vec<(String, Py<PyAny>)> = Vec::new();
    for k in [
        "step", "time", "particle", "position", "quantity", "value", "limit", "limits", "binding",
        "advice",
    ] {
        let v = (diagnosis.as_ref())
            .and_then(|d| d.bind(py).get_item(k).ok())
            .map_or_else(|| none(py), |v| v.unbind());
        attrs.push((k.to_string(), v));
    }
    attrs.push(("diagnosis".into(), diagnosis.unwrap_or_else(|| none(py))));
    // A whole run's failure names its output folder (set by the caller).
    attrs.push(("path".into(), none(py)));
    let refs: Vec<(&str, Py<PyAny>)> = attrs
        .iter()
        .map(|(k, v)| (k.as_str(), v.clone_ref(py)))
        .collect();
    with_attrs(py, err, &refs)
}

/// A run's failure as the matching exception, with the message `sph run`
/// prints.
fn run_error(py: Python<'_>, e: &sph_run::RunError, out: &std::path::Path) -> PyErr {
    use sph_run::RunError as E;
    match e {
        E::Io { path, .. } => with_attrs(
            py,
            OutputError::new_err(e.to_string()),
            &[("path", obj(py, path.display().to_string()))],
        ),
        E::Busy(_) => with_attrs(
            py,
            OutputError::new_err(e.to_string()),
            &[("path", obj(py, out.display().to_string()))],
        ),
        E::Resume { path, .. } => with_attrs(
            py,
            CheckpointError::new_err(e.to_string()),
            &[("path", obj(py, path.display().to_string()))],
        ),
        E::Scene(s) => {
            let err = SceneError::new_err(e.to_string());
            let field = match s {
                sph_run::sim::StepError::Scene { field, .. } => obj(py, field.clone()),
                _ => none(py),
            };
            with_attrs(
                py,
                err,
                &[
                    ("file", none(py)),
                    ("field", field),
                    ("line", none(py)),
                    ("column", none(py)),
                    ("reason", obj(py, s.to_string())),
                ],
            )
        }
        E::Reference(_) => SimulationError::new_err(e.to_string()),
        E::Simulation(s) => {
            let msg = format!(
                "{e}\n(the summary and time series up to the failure are in {})",
                out.display()
            );
            with_attrs(
                py,
                diagnosed(py, msg, s),
                &[("path", obj(py, out.display().to_string()))],
            )
        }
    }
}

/// The overrides of a `{path: value}` dict as the CLI's `key=value`
/// items (values as JSON), after `particles` and `neighbors`.
fn override_items(
    py: Python<'_>,
    overrides: Option<&Bound<'_, PyDict>>,
    particles: Option<usize>,
    neighbors: Option<&str>,
) -> PyResult<Vec<String>> {
    let mut items = Vec::new();
    if let Some(n) = particles {
        items.push(format!("resolution.particles={n}"));
    }
    if let Some(s) = neighbors {
        let strategy: sph_neighbors::Strategy = s
            .parse()
            .map_err(|e: String| PyValueError::new_err(format!("neighbors={s:?}: {e}")))?;
        items.push(format!("neighbors={}", strategy.name()));
    }
    if let Some(d) = overrides {
        let json = py.import("json")?;
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyValueError::new_err(format!(
                    "overrides: a key must be a dotted path string, got {}",
                    k.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                ))
            })?;
            let value: String = json
                .call_method1("dumps", (&v,))
                .map_err(|e| {
                    PyValueError::new_err(format!(
                        "overrides[{key:?}]: the value is not JSON-serialisable: {e}"
                    ))
                })?
                .extract()?;
            items.push(format!("{key}={value}"));
        }
    }
    Ok(items)
}

/// A scene: everything a run needs, validated (the scene file's fields, in
/// SI units). Build one with `sph_tube.load(...)`, `Scene.case(...)`,
/// `Scene.from_file(...)`, `Scene.from_ron(...)` or `Scene.from_dict(...)`;
/// it is immutable: `with_overrides` returns a changed copy.
#[pyclass(module = "sph_tube", frozen)]
#[derive(Clone)]
struct Scene {
    inner: sph_run::Scene,
    /// The name errors use for it (a path, `<built-in NAME>`, `<dict>`).
    file: String,
}

impl Scene {
    fn loaded(py: Python<'_>, text: &str, file: &str, items: &[String]) -> PyResult<Scene> {
        let inner = sph_run::Scene::load(text, file, items).map_err(|e| scene_error(py, &e))?;
        Ok(Scene {
            inner,
            file: file.to_string(),
        })
    }
}

#[pymethods]
impl Scene {
    /// A built-in case by name (`sph_tube.cases()` lists them), with a
    /// particle count, a neighbour search and overrides
    /// (`{"viscosity.alpha": 0.05, "walls.*.friction": 0.3}`) as in
    /// `sph run CASE --particles N --neighbors S --set KEY=VALUE`.
    #[staticmethod]
    #[pyo3(signature = (name, *, particles=None, neighbors=None, overrides=None))]
    fn case(
        py: Python<'_>,
        name: &str,
        particles: Option<usize>,
        neighbors: Option<&str>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Scene> {
        let Some(text) = sph_run::cases::get(name) else {
            let names: Vec<&str> = sph_run::cases::CASES.iter().map(|c| c.0).collect();
            let e = sph_run::SceneError::Io {
                file: name.to_string(),
                message: format!("not a built-in case ({})", names.join(", ")),
            };
            return Err(scene_error(py, &e));
        };
        let items = override_items(py, overrides, particles, neighbors)?;
        Scene::loaded(py, text, &format!("<built-in {name}>"), &items)
    }

    /// A scene file (RON), with the same options as `Scene.case`.
    #[staticmethod]
    #[pyo3(signature = (path, *, particles=None, neighbors=None, overrides=None))]
    fn from_file(
        py: Python<'_>,
        path: PathBuf,
        particles: Option<usize>,
        neighbors: Option<&str>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Scene> {
        let shown = path.display().to_string();
        if !path.exists() {
            let e = sph_run::SceneError::Io {
                file: shown,
                message: "no such file".into(),
            };
            return Err(scene_error(py, &e));
        }
        let (text, file) =
            sph_run::read_scene_source(Some(&shown)).map_err(|e| scene_error(py, &e))?;
        let items = override_items(py, overrides, particles, neighbors)?;
        Scene::loaded(py, &text, &file, &items)
    }

    /// A scene from RON text (the scene file's format); `file` is the name
    /// errors use.
    #[staticmethod]
    #[pyo3(signature = (text, *, file="<string>", particles=None, neighbors=None, overrides=None))]
    fn from_ron(
        py: Python<'_>,
        text: &str,
        file: &str,
        particles: Option<usize>,
        neighbors: Option<&str>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Scene> {
        let items = override_items(py, overrides, particles, neighbors)?;
        Scene::loaded(py, text, file, &items)
    }

    /// A scene from a dict of the scene file's fields (the form `to_dict`
    /// returns; fields left out take their defaults). A misspelt field or
    /// a value of the wrong type is refused with its path.
    #[staticmethod]
    #[pyo3(signature = (scene, *, file="<dict>", particles=None, neighbors=None, overrides=None))]
    fn from_dict(
        py: Python<'_>,
        scene: &Bound<'_, PyDict>,
        file: &str,
        particles: Option<usize>,
        neighbors: Option<&str>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Scene> {
        let text: String = py
            .import("json")?
            .call_method1("dumps", (scene,))
            .map_err(|e| {
                let err = sph_run::SceneError::Field {
                    file: file.to_string(),
                    field: "<scene>".into(),
                    message: format!("not JSON-serialisable: {e}"),
                };
                scene_error(py, &err)
            })?
            .extract()?;
        let mut de = serde_json::Deserializer::from_str(&text);
        let inner: sph_run::Scene = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let err = sph_run::SceneError::Field {
                file: file.to_string(),
                field: if path == "." { "<scene>".into() } else { path },
                // A dict has no lines: the JSON text's position is noise.
                message: e
                    .into_inner()
                    .to_string()
                    .split(" at line ")
                    .next()
                    .unwrap_or_default()
                    .to_string(),
            };
            scene_error(py, &err)
        })?;
        let items = override_items(py, overrides, particles, neighbors)?;
        Scene::loaded(py, &inner.to_ron(), file, &items)
    }

    /// A copy with overrides applied (`{"time.end": 0.5}`), validated again.
    #[pyo3(signature = (overrides=None, *, particles=None, neighbors=None))]
    fn with_overrides(
        &self,
        py: Python<'_>,
        overrides: Option<&Bound<'_, PyDict>>,
        particles: Option<usize>,
        neighbors: Option<&str>,
    ) -> PyResult<Scene> {
        let items = override_items(py, overrides, particles, neighbors)?;
        Scene::loaded(py, &self.inner.to_ron(), &self.file, &items)
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The scene's one-line description.
    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    /// Where the scene came from (a path, `<built-in NAME>`, `<dict>`).
    #[getter]
    fn file(&self) -> &str {
        &self.file
    }

    /// The scene as a dict of its fields, every default filled in
    /// (`Scene.from_dict` reads it back).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.inner)
    }

    /// The scene as RON text, every default filled in (a scene file).
    fn to_ron(&self) -> String {
        self.inner.to_ron()
    }

    /// What `sph check` reports, as a dict: `derived` (particle count,
    /// spacing `dx`, smoothing length `h`, mass, viscosity `nu`, the
    /// time-step limits and the binding one, the predicted steps, the
    /// reference's peak speed, Reynolds number and settling time, each
    /// wall's contact law), the viscosity, wall model, density scheme,
    /// kernel and neighbour search in words, and `text`, the lines
    /// `sph check` prints.
    fn check(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let sim = sph_run::Simulation::new(&self.inner)
            .map_err(|e| run_error(py, &sph_run::RunError::Scene(e), std::path::Path::new("")))?;
        to_py(py, &sph_run::check::Report::of(&sim))
    }

    fn __repr__(&self) -> String {
        format!("Scene({:?} from {})", self.inner.name, self.file)
    }
}

/// rayon pools by thread count, built once each (a notebook that makes a
/// hundred simulations does not start a hundred pools).
fn pool(threads: Option<usize>) -> PyResult<Arc<rayon::ThreadPool>> {
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let max = sph_run::MAX_THREADS_PER_CORE * cores;
    let n = threads.unwrap_or(cores);
    if n == 0 || n > max {
        return Err(PyValueError::new_err(format!(
            "threads={n}: must be between 1 and {max} ({} per core on this machine's {cores}); leave it out for one per core",
            sph_run::MAX_THREADS_PER_CORE
        )));
    }
    let mut pools = POOLS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|p| p.into_inner());
    if let Some(p) = pools.get(&n) {
        return Ok(Arc::clone(p));
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .thread_name(move |i| format!("sph-{n}-{i}"))
        .build()
        .map(Arc::new)
        .map_err(|e| PyRuntimeError::new_err(format!("threads={n}: {e}")))?;
    pools.insert(n, Arc::clone(&p));
    Ok(p)
}

/// What a simulation holds: the state and the run loop's stop rules.
struct Run {
    sim: sph_run::Simulation,
    stepper: sph_run::Stepper,
}

/// A simulation of a scene, stepped from Python by the rules `sph run`
/// steps by (each step cut to land on the scene's error times and its end;
/// over at the end, at `time.max_steps`, or once settled under
/// `time.until_settled`), so it ends in the state `sph run` ends in, bit
/// for bit (compare `state_digest`). Particle fields are returned as new
/// numpy arrays (copies), in the simulation's storage order (which the
/// periodic reordering changes; `ids` gives each particle's stable id).
#[pyclass(module = "sph_tube")]
struct Simulation {
    run: Run,
    scene: Scene,
    pool: Arc<rayon::ThreadPool>,
    threads: usize,
}

impl Simulation {
    /// Steps while `go` says so, the lock released, looking for a signal
    /// every [`SIGNAL_POLL`]; returns the steps taken.
    fn stepping(
        &mut self,
        py: Python<'_>,
        mut go: impl FnMut(&sph_run::Simulation, u64) -> bool + Send,
    ) -> PyResult<u64> {
        let mut taken = 0u64;
        loop {
            let run = &mut self.run;
            let (n, result) = py.detach(|| {
                self.pool.install(|| {
                    let t0 = Instant::now();
                    let mut n = 0u64;
                    while t0.elapsed() < SIGNAL_POLL {
                        if run.stepper.finished(&run.sim).is_some() || !go(&run.sim, taken + n) {
                            return (n, Ok(true));
                        }
                        if let Err(e) = run.stepper.step(&mut run.sim) {
                            return (n, Err(e));
                        }
                        n += 1;
                    }
                    (n, Ok(false))
                })
            });
            taken += n;
            match result {
                Err(e) => return Err(step_error(py, &e)),
                Ok(true) => return Ok(taken),
                Ok(false) => py.check_signals()?,
            }
        }
    }

    fn field2(&self, py: Python<'_>, f: impl Fn(usize) -> [f64; 2]) -> Py<PyArray2<f64>> {
        let n = self.run.sim.particles.len();
        let flat: Vec<f64> = (0..n).flat_map(&f).collect();
        numpy::ndarray::Array2::from_shape_vec((n, 2), flat)
            .map(|a| PyArray2::from_owned_array(py, a).unbind())
            .expect("n rows of two")
    }
}

#[pymethods]
impl Simulation {
    /// Builds the simulation of `scene` (particles on their lattice, walls,
    /// the first evaluation); `threads` as `sph run --threads` (default:
    /// one per core). Results do not depend on the thread count.
    #[new]
    #[pyo3(signature = (scene, *, threads=None))]
    fn new(py: Python<'_>, scene: &Scene, threads: Option<usize>) -> PyResult<Self> {
        let pool = pool(threads)?;
        let inner = scene.inner.clone();
        let built = py.detach(|| pool.install(|| sph_run::Simulation::new(&inner)));
        let sim = built
            .map_err(|e| run_error(py, &sph_run::RunError::Scene(e), std::path::Path::new("")))?;
        let stepper = sph_run::Stepper::new(&sim);
        Ok(Simulation {
            threads: pool.current_num_threads(),
            run: Run { sim, stepper },
            scene: scene.clone(),
            pool,
        })
    }

    /// Takes `n` steps (fewer if the run is over first); returns the steps
    /// taken. Ctrl-C stops it at the end of a step (KeyboardInterrupt).
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<u64> {
        self.stepping(py, move |_, taken| taken < n)
    }

    /// Steps until the run is over (the scene's end, `max_steps`, or
    /// settled), or, with `until`, until the first step that reaches that
    /// time, as `sph run --stop-at` does (the step is not cut: a run made
    /// in pieces retraces one made whole). Returns why it stopped:
    /// `"end"`, `"max_steps"`, `"settled"` or `"until"`.
    #[pyo3(signature = (until=None))]
    fn run(&mut self, py: Python<'_>, until: Option<f64>) -> PyResult<&'static str> {
        if let Some(t) = until
            && !t.is_finite()
        {
            return Err(PyValueError::new_err(format!(
                "until={t}: must be a finite time in seconds"
            )));
        }
        let eps = 1e-12 * self.scene.inner.time.end;
        self.stepping(py, move |sim, _| until.is_none_or(|t| sim.time < t - eps))?;
        Ok(match self.run.stepper.finished(&self.run.sim) {
            Some(sph_run::Finished::End) => "end",
            Some(sph_run::Finished::MaxSteps) => "max_steps",
            Some(sph_run::Finished::Settled) => "settled",
            None => "until",
        })
    }

    /// Why the run is over (`"end"`, `"max_steps"`, `"settled"`), or None
    /// while it goes on.
    #[getter]
    fn finished(&self) -> Option<&'static str> {
        self.run.stepper.finished(&self.run.sim).map(|f| match f {
            sph_run::Finished::End => "end",
            sph_run::Finished::MaxSteps => "max_steps",
            sph_run::Finished::Settled => "settled",
        })
    }

    /// Simulated time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.run.sim.time
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.run.sim.steps
    }

    /// Worker threads the simulation steps on.
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }

    /// The scene simulated.
    #[getter]
    fn scene(&self) -> Scene {
        self.scene.clone()
    }

    /// Fluid particle count.
    fn __len__(&self) -> usize {
        self.run.sim.particles.len()
    }

    /// Positions, shape (N, 2), m.
    #[getter]
    fn positions(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        let x = &self.run.sim.particles.x;
        self.field2(py, |i| [x[i].x, x[i].y])
    }

    /// Velocities, shape (N, 2), m/s.
    #[getter]
    fn velocities(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        let v = &self.run.sim.particles.v;
        self.field2(py, |i| [v[i].x, v[i].y])
    }

    /// Densities, shape (N,), kg/m³.
    #[getter]
    fn density(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        PyArray1::from_slice(py, &self.run.sim.particles.rho).unbind()
    }

    /// Pressures by the equation of state (15), shape (N,), Pa.
    #[getter]
    fn pressure(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        PyArray1::from_vec(py, self.run.sim.pressures()).unbind()
    }

    /// Masses, shape (N,), kg per metre of depth.
    #[getter]
    fn mass(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        PyArray1::from_slice(py, &self.run.sim.particles.m).unbind()
    }

    /// Each particle's stable id (its place in the initial lattice),
    /// shape (N,), uint32.
    #[getter]
    fn ids(&self, py: Python<'_>) -> Py<PyArray1<u32>> {
        PyArray1::from_slice(py, &self.run.sim.particles.id).unbind()
    }

    /// The time series so far, as arrays: `t`, `u_centre`,
    /// `kinetic_energy`, `max_density_deviation` (sampled every
    /// `probes.sample_interval`, as `timeseries.csv`).
    #[getter]
    fn time_series<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.run.stepper.samples();
        let d = PyDict::new(py);
        let col =
            |f: fn(&sph_run::probes::Sample) -> f64| -> Vec<f64> { s.iter().map(f).collect() };
        d.set_item("t", PyArray1::from_vec(py, col(|x| x.t)))?;
        d.set_item("u_centre", PyArray1::from_vec(py, col(|x| x.u_centre)))?;
        d.set_item(
            "kinetic_energy",
            PyArray1::from_vec(py, col(|x| x.kinetic_energy)),
        )?;
        d.set_item(
            "max_density_deviation",
            PyArray1::from_vec(py, col(|x| x.max_density_deviation)),
        )?;
        Ok(d)
    }

    /// The load the liquid puts on each wall at the last evaluation, one
    /// dict a wall: `force` (fx, fy) in N/m and `torque` in N·m/m about the
    /// wall's torque centre (the whole load), its two parts, `contact`
    /// (the penalty contact) and `pairs` (the wall model's pair terms), and
    /// the whole load integrated from the run's start, `impulse` (N·s/m)
    /// and `angular_impulse` (N·m·s/m): the difference of two readings over
    /// the time between them is the exact mean load over that interval.
    fn wall_loads<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let loads = self.run.sim.wall_loads();
        let integrals = self.run.sim.wall_impulses().total();
        let list = PyList::empty(py);
        let parts = loads.contact.iter().zip(&loads.pairs);
        for ((total, (c, p)), j) in loads.total().iter().zip(parts).zip(&integrals) {
            let d = PyDict::new(py);
            d.set_item("force", (total.force[0], total.force[1]))?;
            d.set_item("torque", total.torque)?;
            d.set_item("contact", to_py(py, c)?)?;
            d.set_item("pairs", to_py(py, p)?)?;
            d.set_item("impulse", (j.force[0], j.force[1]))?;
            d.set_item("angular_impulse", j.torque)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The scene's analytic velocity at `points` (shape (N, 2)) and time
    /// `t` (default: now), shape (N, 2); ValueError where the scene's
    /// reference fixes no velocity field (none, hydrostatic, the cylinder
    /// array's drag, the cavity's tables).
    #[pyo3(signature = (points, t=None))]
    fn reference_velocity(
        &self,
        py: Python<'_>,
        points: PyArrayLike2<'_, f64, AllowTypeChange>,
        t: Option<f64>,
    ) -> PyResult<Py<PyArray2<f64>>> {
        let r = self.reference()?;
        let t = t.unwrap_or(self.run.sim.time);
        let pts = points.as_array();
        if pts.ncols() != 2 {
            return Err(PyValueError::new_err(format!(
                "points: shape (N, 2) expected, got {:?}",
                pts.shape()
            )));
        }
        let mut out = numpy::ndarray::Array2::<f64>::zeros((pts.nrows(), 2));
        for (k, row) in pts.rows().into_iter().enumerate() {
            let v = r.velocity_at([row[0], row[1]], t).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "the scene's reference ({:?}) fixes no velocity field",
                    self.scene.inner.reference
                ))
            })?;
            out[[k, 0]] = v[0];
            out[[k, 1]] = v[1];
        }
        Ok(PyArray2::from_owned_array(py, out).unbind())
    }

    /// The scene's analytic pressure at `points` (shape (N, 2)), shape
    /// (N,); ValueError where the reference fixes no pressure (all but the
    /// hydrostatic tank).
    fn reference_pressure(
        &self,
        py: Python<'_>,
        points: PyArrayLike2<'_, f64, AllowTypeChange>,
    ) -> PyResult<Py<PyArray1<f64>>> {
        let r = self.reference()?;
        let pts = points.as_array();
        if pts.ncols() != 2 {
            return Err(PyValueError::new_err(format!(
                "points: shape (N, 2) expected, got {:?}",
                pts.shape()
            )));
        }
        let p: Option<Vec<f64>> = pts
            .rows()
            .into_iter()
            .map(|row| r.pressure(row[1]))
            .collect();
        let p = p.ok_or_else(|| {
            PyValueError::new_err(format!(
                "the scene's reference ({:?}) fixes no pressure field",
                self.scene.inner.reference
            ))
        })?;
        Ok(PyArray1::from_vec(py, p).unbind())
    }

    /// The errors of the present state against the scene's analytic
    /// reference, as `summary.json`'s `reference_errors` reports them at the
    /// end: a dict with `quantity` (velocity or pressure), `time`, the
    /// `particles` compared, the `scale` (the steady peak speed, or the
    /// floor's hydrostatic pressure), `l2` and `max` relative to it, and the
    /// same relative to the scale at this time (`scale_at_time`,
    /// `l2_at_time`, `max_at_time`); None where the scene has no reference
    /// or its reference fixes no field at the particles.
    fn reference_errors(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        sph_run::run::reference_errors(&self.run.sim)
            .map(|e| to_py(py, &e))
            .transpose()
    }

    /// FNV-1a hash (16 hex digits) of every particle's position, velocity
    /// and density bits: equal digests, equal states (`summary.json`'s
    /// `state_digest` is the same hash).
    fn state_digest(&self) -> String {
        self.run.sim.state_digest()
    }

    /// Particles that have left the liquid's space (past a wall by more
    /// than half a spacing, or outside the domain along an open axis).
    fn particles_outside(&self) -> usize {
        self.run.sim.particles_outside()
    }

    /// What `sph check` reports of the scene (see `Scene.check`).
    fn check(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &sph_run::check::Report::of(&self.run.sim))
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation({:?}, {} particles, t = {:.6e} s, {} steps)",
            self.scene.inner.name,
            self.run.sim.particles.len(),
            self.run.sim.time,
            self.run.sim.steps
        )
    }
}

impl Simulation {
    fn reference(&self) -> PyResult<Analytic> {
        Analytic::resolved(&self.scene.inner, self.run.sim.derived.nu).ok_or_else(|| {
            PyValueError::new_err(format!(
                "the scene {:?} has no reference solution (its `reference` is {:?})",
                self.scene.inner.name, self.scene.inner.reference
            ))
        })
    }
}

/// Runs `job` on a thread of its own while this thread, the lock
/// released, waits for it and looks for a signal every [`SIGNAL_POLL`]; a
/// signal asks the run to stop at the end of its step (it then writes its
/// outputs so far and a checkpoint) and is raised once the run has ended.
fn watched<R: Send>(py: Python<'_>, job: impl FnOnce() -> R + Send) -> PyResult<R> {
    sph_run::clear_stop();
    let (result, interrupted) = std::thread::scope(|s| {
        let handle = s.spawn(job);
        let mut interrupted = None;
        loop {
            let done = py.detach(|| {
                let t0 = Instant::now();
                while !handle.is_finished() && t0.elapsed() < SIGNAL_POLL {
                    std::thread::sleep(Duration::from_millis(2));
                }
                handle.is_finished()
            });
            if done {
                break;
            }
            if interrupted.is_none()
                && let Err(e) = py.check_signals()
            {
                sph_run::request_stop();
                interrupted = Some(e);
            }
        }
        (handle.join(), interrupted)
    });
    sph_run::clear_stop();
    let result = result.map_err(|_| PyRuntimeError::new_err("the run panicked"))?;
    match interrupted {
        Some(e) => Err(e),
        None => Ok(result),
    }
}

/// Runs `scene` whole and writes exactly what `sph run` writes into `out`
/// (the summary last); returns the summary (`summary.json`) as a dict.
/// `checkpoint_every` and `stop_at` as `sph run --checkpoint-every` and
/// `--stop-at` (go on with `resume(out)`); `progress` logs the run's
/// progress to standard error. Ctrl-C stops the run at the end of its
/// step with its outputs so far and a checkpoint, then raises
/// KeyboardInterrupt. A failure while stepping raises SimulationError
/// (the summary and time series up to it are written).
#[pyfunction]
#[pyo3(signature = (scene, out, *, threads=None, checkpoint_every=None, stop_at=None, progress=false))]
fn run(
    py: Python<'_>,
    scene: &Scene,
    out: PathBuf,
    threads: Option<usize>,
    checkpoint_every: Option<f64>,
    stop_at: Option<f64>,
    progress: bool,
) -> PyResult<Py<PyAny>> {
    let opts = options(out, checkpoint_every, stop_at, progress, false)?;
    let pool = pool(threads)?;
    let inner = scene.inner.clone();
    let result = watched(py, || pool.install(|| sph_run::run(&inner, &opts)))?;
    let summary = result.map_err(|e| run_error(py, &e, &opts.out))?;
    to_py(py, &summary)
}

/// Continues the run whose checkpoint is in `out` (written by
/// `run(..., stop_at=...)`, `checkpoint_every`, an interruption, or
/// `sph run`), writing its outputs there; the result is bit-identical to
/// an uninterrupted run. Returns the summary as a dict.
#[pyfunction]
#[pyo3(signature = (out, *, threads=None, checkpoint_every=None, stop_at=None, progress=false, allow_code_change=false))]
fn resume(
    py: Python<'_>,
    out: PathBuf,
    threads: Option<usize>,
    checkpoint_every: Option<f64>,
    stop_at: Option<f64>,
    progress: bool,
    allow_code_change: bool,
) -> PyResult<Py<PyAny>> {
    let opts = options(out, checkpoint_every, stop_at, progress, allow_code_change)?;
    let pool = pool(threads)?;
    let result = watched(py, || pool.install(|| sph_run::resume(&opts)))?;
    let summary = result.map_err(|e| run_error(py, &e, &opts.out))?;
    to_py(py, &summary)
}

fn options(
    out: PathBuf,
    checkpoint_every: Option<f64>,
    stop_at: Option<f64>,
    progress: bool,
    allow_code_change: bool,
) -> PyResult<sph_run::RunOptions> {
    for (name, v) in [("checkpoint_every", checkpoint_every), ("stop_at", stop_at)] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(PyValueError::new_err(format!(
                "{name} must be a positive number of seconds, got {v}"
            )));
        }
    }
    Ok(sph_run::RunOptions {
        out,
        progress,
        checkpoint_every,
        stop_at,
        allow_code_change,
    })
}

/// The built-in cases: a dict of name to one-line description.
#[pyfunction]
fn cases(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (name, text) in sph_run::cases::CASES {
        let desc = sph_run::Scene::parse(text, name)
            .map(|s| s.description)
            .unwrap_or_default();
        d.set_item(*name, desc)?;
    }
    Ok(d)
}

/// The built-in case's scene file (RON text), as `cases/NAME.ron` holds it.
#[pyfunction]
fn case_source(py: Python<'_>, name: &str) -> PyResult<&'static str> {
    sph_run::cases::get(name).ok_or_else(|| {
        let names: Vec<&str> = sph_run::cases::CASES.iter().map(|c| c.0).collect();
        scene_error(
            py,
            &sph_run::SceneError::Io {
                file: name.to_string(),
                message: format!("not a built-in case ({})", names.join(", ")),
            },
        )
    })
}

/// The hash of the simulator's source the module was built from (a
/// checkpoint carries the hash of the code that wrote it).
#[pyfunction]
fn source_hash() -> &'static str {
    sph_run::SOURCE_HASH
}

/// Log lines (the runs' progress, warnings) go to the process's standard
/// error, filtered by `SPH_LOG` (the syntax of `RUST_LOG`); by default
/// warnings, and the progress lines that `progress=True` asks for.
fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_env("SPH_LOG").unwrap_or_else(|_| {
        tracing_subscriber::EnvFilter::new("warn,sph_run::run::observers::progress=info")
    });
    // Another library of the process may have set a subscriber first: its
    // own then receives the lines.
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .log_internal_errors(false)
        .with_ansi(false)
        .compact()
        .try_init();
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    init_logging();
    m.add_class::<Scene>()?;
    m.add_class::<Simulation>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(resume, m)?)?;
    m.add_function(wrap_pyfunction!(cases, m)?)?;
    m.add_function(wrap_pyfunction!(case_source, m)?)?;
    m.add_function(wrap_pyfunction!(source_hash, m)?)?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    m.add("CheckpointError", py.get_type::<CheckpointError>())?;
    m.add("MAX_SCENE_BYTES", sph_run::MAX_SCENE_BYTES)?;
    Ok(())
}
