//! `braidworm._braidworm`: the Python extension module of braidworm
//! (pyo3 + numpy, an abi3 wheel built by maturin from `python/`). The
//! package `python/braidworm/` re-exports it; its types and units are in
//! `python/braidworm/__init__.pyi`. Everything here is a thin layer over the
//! library: scenarios (`src/scenario/`), a batch simulation (`src/sim.rs`),
//! the analytic model (`src/analytic/`), sweeps (`src/sweep/`) and
//! `reproduce` (`src/reproduce.rs`).

use braidworm::builder::build_batch;
use braidworm::controller::{ControlSet, HoopCommand};
use braidworm::scenario::{Allowed, Scenario as RsScenario, EMBEDDED, KEYS};
use braidworm::sensors::BatchSensors;
use braidworm::sim::{Backend, Device, Simulation};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

create_exception!(
    braidworm,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be used: a value out of range or of the wrong type \
     (attributes key, value, range and reason), or TOML that does not parse (key None)."
);
create_exception!(
    braidworm,
    BackendError,
    PyRuntimeError,
    "The GPU backend could not be opened or failed while stepping."
);

/// The allowed values of `key` as the key table gives them (`[10, 179]`,
/// `1..=64 or "every_ring"`, `cam, sine, table`), or `None`.
fn allowed_range(key: &str) -> Option<String> {
    let entry = KEYS.iter().find(|e| e.key == key)?;
    match entry.combined() {
        Allowed::Real(r) => Some(r.real()),
        Allowed::Int(r) => Some(r.int()),
        Allowed::CountOr(r, name) => Some(format!("{} or \"{name}\"", r.int())),
        Allowed::RealOr(r, name) => Some(format!("{} or \"{name}\"", r.real())),
        Allowed::OneOf(names) => Some(names.join(", ")),
        Allowed::Relation(text) => Some(text.to_string()),
        Allowed::Any => None,
    }
}

/// A library error as the Python exception it is.
fn py_err(e: braidworm::Error) -> PyErr {
    Python::attach(|py| match e {
        braidworm::Error::InvalidScenario {
            ref location,
            ref key,
            ref value,
            ref reason,
        } => {
            let err = ScenarioError::new_err(e.to_string());
            let v = err.value(py);
            let _ = v.setattr("key", key.as_str());
            let _ = v.setattr("value", value.as_str());
            let _ = v.setattr("reason", reason.as_str());
            let _ = v.setattr("location", location.trim_end_matches([':', ' ']));
            let _ = v.setattr("range", allowed_range(key));
            err
        }
        braidworm::Error::ScenarioSyntax { ref location, .. } => {
            let err = ScenarioError::new_err(e.to_string());
            let v = err.value(py);
            let _ = v.setattr("key", py.None());
            let _ = v.setattr("value", py.None());
            let _ = v.setattr("range", py.None());
            let _ = v.setattr("reason", e.to_string());
            let _ = v.setattr("location", location.trim_end_matches([':', ' ']));
            err
        }
        braidworm::Error::OutOfDomain { .. } => PyValueError::new_err(e.to_string()),
        braidworm::Error::Io { ref source, .. }
            if source.kind() == std::io::ErrorKind::NotFound =>
        {
            PyFileNotFoundError::new_err(e.to_string())
        }
        braidworm::Error::Io { .. } => PyOSError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    })
}

fn gpu_err(e: braidworm::gpu::GpuError) -> PyErr {
    BackendError::new_err(e.to_string())
}

/// A Python value as TOML value text (for an override).
fn toml_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = value.extract::<bool>() {
        return Ok(b.to_string());
    }
    if let Ok(i) = value.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(f) = value.extract::<f64>() {
        return Ok(match f {
            f if f.is_nan() => "nan".to_string(),
            f if f == f64::INFINITY => "inf".to_string(),
            f if f == f64::NEG_INFINITY => "-inf".to_string(),
            // `{:?}` keeps a decimal point (`45.0`) and every digit
            f => format!("{f:?}"),
        });
    }
    if let Ok(s) = value.extract::<String>() {
        return Ok(toml::Value::String(s).to_string());
    }
    if let Ok(list) = value.cast::<PyList>() {
        let items: PyResult<Vec<String>> = list.iter().map(|v| toml_text(&v)).collect();
        return Ok(format!("[{}]", items?.join(", ")));
    }
    if let Ok(t) = value.cast::<pyo3::types::PyTuple>() {
        let items: PyResult<Vec<String>> = t.iter().map(|v| toml_text(&v)).collect();
        return Ok(format!("[{}]", items?.join(", ")));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "an override value must be a bool, int, float, str or list, not {}",
        value.get_type().name()?
    )))
}

/// A JSON value as a Python object (dicts, lists, floats, ints, str, None).
fn json_to_py(py: Python<'_>, v: &serde_json::Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        serde_json::Value::Null => py.None(),
        serde_json::Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        serde_json::Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any().unbind(),
            (None, Some(f)) => f.into_pyobject(py)?.into_any().unbind(),
            _ => py.None(),
        },
        serde_json::Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        serde_json::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any().unbind()
        }
        serde_json::Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, json_to_py(py, item)?)?;
            }
            dict.into_any().unbind()
        }
    })
}

fn to_py<T: serde::Serialize>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    let json = serde_json::to_value(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    json_to_py(py, &json)
}

/// A scenario: the robot, its actuation, ground and solver (a validated
/// TOML scenario of `assets/scenarios/`; keys in `docs/scenario-keys.md`).
#[pyclass(module = "braidworm", frozen)]
#[derive(Clone)]
struct Scenario {
    inner: RsScenario,
    /// The TOML it was parsed from (a file's text with overrides applied).
    text: String,
    origin: String,
}

#[pymethods]
impl Scenario {
    /// Loads a scenario file, or an embedded scenario by name
    /// (`braidworm.scenarios()`), as `braidworm run` does.
    #[staticmethod]
    fn load(path_or_name: PathBuf) -> PyResult<Self> {
        let p = path_or_name.as_path();
        let bare = p.components().count() == 1 && p.extension().is_none();
        if !p.exists() && bare {
            let name = p.to_string_lossy();
            let Some((_, text)) = EMBEDDED.iter().find(|(n, _)| *n == name) else {
                let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
                return Err(PyFileNotFoundError::new_err(format!(
                    "{name}: neither a file nor an embedded scenario ({})",
                    names.join(", ")
                )));
            };
            let origin = format!("{name}.toml (embedded)");
            let inner = RsScenario::from_toml_str(text, &origin).map_err(py_err)?;
            return Ok(Scenario {
                inner,
                text: text.to_string(),
                origin,
            });
        }
        let text = std::fs::read_to_string(p).map_err(|source| {
            py_err(braidworm::Error::Io {
                path: p.display().to_string(),
                source,
            })
        })?;
        Self::from_toml(&text, &p.display().to_string())
    }

    /// Parses a scenario from TOML text; `origin` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "scenario.toml"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        let inner = RsScenario::from_toml_str(text, origin).map_err(py_err)?;
        Ok(Scenario {
            inner,
            text: text.to_string(),
            origin: origin.to_string(),
        })
    }

    /// The scenario as TOML text: the file's (or embedded scenario's)
    /// text with the overrides applied, keys left out taking their
    /// defaults (`docs/scenario-keys.md`); `Scenario.from_toml(s.to_toml())
    /// == s`.
    fn to_toml(&self) -> String {
        self.text.clone()
    }

    /// A copy with `overrides` applied: `{"geometry.alpha_deg": 45, ...}`
    /// (dotted keys as `braidworm run --set` takes them), validated.
    fn with_overrides(&self, overrides: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut pairs = Vec::with_capacity(overrides.len());
        for (k, v) in overrides.iter() {
            let name = k.extract::<String>()?;
            // dotted keys, or the short names sweeps take (`waves`)
            let Some((key, _unit)) = braidworm::sweep::canonical_key(&name) else {
                return Err(Python::attach(|py| {
                    let err = ScenarioError::new_err(format!(
                        "unknown scenario key `{name}` (did you mean `{}`?)",
                        braidworm::sweep::closest_key(&name)
                    ));
                    let e = err.value(py);
                    let _ = e.setattr("key", name.as_str());
                    let _ = e.setattr("value", py.None());
                    let _ = e.setattr("range", py.None());
                    let _ = e.setattr("reason", "unknown key");
                    let _ = e.setattr("location", "");
                    err
                }));
            };
            pairs.push((key.to_string(), toml_text(&v)?));
        }
        let inner = RsScenario::from_toml_with_overrides(&self.text, &self.origin, &pairs)
            .map_err(py_err)?;
        let text = braidworm::toml_keys::apply_overrides(&self.text, &self.origin, &pairs)
            .map_err(py_err)?;
        Ok(Scenario {
            inner,
            text,
            origin: self.origin.clone(),
        })
    }

    /// The scenario's `name`.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The scenario as nested dicts (sections of keys; SI units, degrees
    /// where the key ends in `_deg`).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.inner)
    }

    /// Simulated duration of a run, s (`solver.duration`).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.solver.duration
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?} from {})", self.inner.name, self.origin)
    }
}

/// The embedded scenarios' names (usable wherever a scenario file goes).
#[pyfunction]
fn scenarios() -> Vec<&'static str> {
    EMBEDDED.iter().map(|(n, _)| *n).collect()
}

fn parse_backend(backend: &str) -> PyResult<Backend> {
    backend.parse().map_err(PyValueError::new_err)
}

/// Many variants stepped together on one backend (`src/sim.rs`).
#[pyclass(module = "braidworm")]
struct Batch {
    sim: Simulation,
    scenarios: Vec<Scenario>,
    /// The sensor names of the whole batch (every robot's, in the order of
    /// `BatchSensors::names`, each name once).
    sensor_names: Vec<String>,
    /// `sensor_columns[robot][i]`: the column of the robot's `i`-th sensor
    /// value in `sensor_names`.
    sensor_columns: Vec<Vec<usize>>,
    /// Whether `set_commands` took the actuators over from the scenarios'
    /// controllers.
    external: bool,
}

/// The union of every robot's sensor names and where each robot's values go.
fn sensor_layout(sim: &Simulation) -> (Vec<String>, Vec<Vec<usize>>) {
    let mut names: Vec<String> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut columns = Vec::with_capacity(sim.model.robots.len());
    for r in 0..sim.model.robots.len() {
        let own = BatchSensors::names(&sim.model, &sim.sensor_map, r);
        columns.push(
            own.into_iter()
                .map(|n| {
                    *index.entry(n.clone()).or_insert_with(|| {
                        names.push(n);
                        names.len() - 1
                    })
                })
                .collect(),
        );
    }
    (names, columns)
}

/// The lowest and highest value `set_commands` takes for an actuator's
/// activation and for its wave gain (`src/controller.rs`, `HoopCommand`:
/// the command `clamp(activation + wave_gain * w_wave, 0, 1)`; a gain of -1
/// with activation 1 is the complement of the wave, 2 saturates at half
/// the wave).
const ACTIVATION_RANGE: (f64, f64) = (0.0, 1.0);
const WAVE_GAIN_RANGE: (f64, f64) = (-2.0, 2.0);

fn render_err(e: braidworm::render::RenderError) -> PyErr {
    match e {
        braidworm::render::RenderError::Usage(m) => PyValueError::new_err(m),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// Wall time a chunk of frames stepped without the GIL aims at: signals
/// (Ctrl-C) are checked between chunks.
const CHUNK_WALL: Duration = Duration::from_millis(100);

#[pymethods]
impl Batch {
    /// A batch of `scenarios` (one robot each) from rest, on `backend`
    /// ("auto", "cpu" or "gpu"; auto takes a hardware GPU, else the CPU).
    /// Every scenario must share `solver.frame_dt`; the batch runs at the
    /// finest substep any of them needs ("auto"), which an explicit
    /// `solver.substep` must equal.
    #[new]
    #[pyo3(signature = (scenarios, backend = "auto", threads = 0))]
    fn new(
        py: Python<'_>,
        scenarios: Vec<Scenario>,
        backend: &str,
        threads: usize,
    ) -> PyResult<Self> {
        let backend = parse_backend(backend)?;
        if scenarios.is_empty() {
            return Err(PyValueError::new_err("a batch needs at least one scenario"));
        }
        // one substep for the batch: the finest that any "auto" scenario
        // needs (finer is as accurate), which an explicit one must equal
        let (h, substeps) = braidworm::scenario::batch_substep(scenarios.iter().map(|s| &s.inner))
            .map_err(|i| {
                let s = &scenarios[i].inner;
                let h = scenarios
                    .iter()
                    .map(|s| s.inner.substep())
                    .fold(f64::INFINITY, f64::min);
                PyValueError::new_err(format!(
                    "{:?} steps solver.substep = {} s with {} substeps a frame, the batch {h} s: \
                     a batch steps every robot with one substep and frame (make one batch per \
                     substep, or leave solver.substep = \"auto\")",
                    s.name,
                    s.substep(),
                    s.substeps_per_frame(),
                ))
            })?;
        let specs = scenarios
            .iter()
            .map(|s| s.inner.robot_spec())
            .collect::<braidworm::Result<Vec<_>>>()
            .map_err(py_err)?;
        let mut sim = py
            .detach(|| {
                let device = Device::open(backend)?;
                device.simulation(build_batch(&specs), h, substeps)
            })
            .map_err(gpu_err)?;
        sim.threads = threads;
        let (sensor_names, sensor_columns) = sensor_layout(&sim);
        Ok(Batch {
            sim,
            scenarios,
            sensor_names,
            sensor_columns,
            external: false,
        })
    }

    /// Steps `frames` frames (`solver.frame_dt` each) without holding the
    /// GIL; Ctrl-C (KeyboardInterrupt) stops it between frames, leaving
    /// the batch at the last whole frame (`time` says where).
    #[pyo3(signature = (frames = 1))]
    fn step(&mut self, py: Python<'_>, frames: u64) -> PyResult<()> {
        let mut left = frames;
        let mut chunk = 1u64;
        while left > 0 && !self.sim.all_failed() {
            let n = chunk.min(left);
            let sim = &mut self.sim;
            let started = Instant::now();
            py.detach(|| sim.try_step_frames(n)).map_err(gpu_err)?;
            left -= n;
            py.check_signals()?;
            // chunks of about CHUNK_WALL: few returns to Python, a quick Ctrl-C
            let took = started.elapsed().max(Duration::from_micros(1));
            let per_frame = took.as_secs_f64() / n as f64;
            chunk = ((CHUNK_WALL.as_secs_f64() / per_frame) as u64).clamp(1, 4096);
        }
        Ok(())
    }

    /// Steps until `duration` s of simulated time have passed since the
    /// start (the frames `braidworm run` steps for `solver.duration`).
    fn run_for(&mut self, py: Python<'_>, duration: f64) -> PyResult<()> {
        let frames = braidworm::progress::frames_for(&self.sim, duration);
        let done = self.sim.state.step / self.sim.substeps_per_frame as u64;
        self.step(py, frames.saturating_sub(done))
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Robots in the batch.
    fn __len__(&self) -> usize {
        self.sim.model.robots.len()
    }

    /// `"cpu"` or `"gpu"`.
    #[getter]
    fn backend(&self) -> &'static str {
        self.sim.backend_name()
    }

    /// Why backend "auto" fell back to the CPU, if it did.
    #[getter]
    fn fallback_warning(&self) -> Option<String> {
        self.sim.fallback_warning().map(str::to_string)
    }

    /// Which robots failed their health check (no longer stepped).
    #[getter]
    fn failed(&self) -> Vec<bool> {
        self.sim.failed.clone()
    }

    /// Actuators of each robot (its hoops, or hoop sectors with
    /// `control.sectors`; docs/control.md), in the order `set_commands`
    /// and the sensors number them.
    #[getter]
    fn actuators(&self) -> Vec<usize> {
        self.sim
            .model
            .robots
            .iter()
            .map(|r| (r.hoops.end - r.hoops.start) as usize)
            .collect()
    }

    /// The names of the sensors, as `timeseries.csv` names them
    /// (docs/control.md, "Sensors"): the keys of `sensors()` and the
    /// columns of `sensor_array()`.
    #[getter]
    fn sensor_names(&self) -> Vec<String> {
        self.sensor_names.clone()
    }

    /// The body's sensors at the end of the last frame (at rest before the
    /// first): a dict of name (units in the names, as `timeseries.csv`;
    /// docs/control.md) to a `(robots,)` float64 array; NaN for a robot
    /// without that sensor (fewer actuators or rings). Includes each
    /// actuator's command (`actuator<k>_command_gain`,
    /// `actuator<k>_command_activation`) as it stands now. CPU backend only
    /// for now.
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (rows, cols, flat) = self.sensor_matrix("sensors")?;
        let dict = PyDict::new(py);
        for (j, name) in self.sensor_names.iter().enumerate() {
            let column: Vec<f64> = (0..rows).map(|r| flat[r * cols + j]).collect();
            dict.set_item(name, PyArray1::from_vec(py, column))?;
        }
        Ok(dict)
    }

    /// The sensors of `sensors()` as one `(robots, len(sensor_names))`
    /// float64 array (columns in the order of `sensor_names`). CPU backend
    /// only for now.
    fn sensor_array<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (rows, cols, flat) = self.sensor_matrix("sensor_array")?;
        PyArray1::from_vec(py, flat).reshape([rows, cols])
    }

    /// Commands every actuator of every robot from the next frame on,
    /// held until the next call (docs/control.md, "Commands and
    /// actuators"): actuator k of robot r is driven toward
    /// `clamp(activation[r, k] + wave_gain[r, k] * w_wave(t), 0, 1)`,
    /// `w_wave` the robot's travelling wave of `[actuation]`. Both are
    /// `(robots, max(actuators))` arrays (`wave_gain` also a number; None:
    /// 0, the activation alone); entries past a robot's own actuators are
    /// ignored. `activation` in [0, 1], `wave_gain` in [-2, 2];
    /// `activation = 0, wave_gain = 1` is the cam. The first call takes the
    /// actuators over from the scenarios' controllers (`[control]`), which
    /// no longer run on this batch. CPU backend only for now.
    #[pyo3(signature = (activation, wave_gain = None))]
    fn set_commands(
        &mut self,
        py: Python<'_>,
        activation: &Bound<'_, PyAny>,
        wave_gain: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        self.cpu_only("set_commands")?;
        let actuators = self.actuators();
        let robots = actuators.len();
        let width = actuators.iter().copied().max().unwrap_or(0);
        let read = |name: &str,
                    value: &Bound<'_, PyAny>,
                    range: (f64, f64)|
         -> PyResult<Vec<f64>> {
            let array = py
                .import("numpy")?
                .getattr("asarray")?
                .call1((value, "float64"))
                .map_err(|e| {
                    PyValueError::new_err(format!(
                        "set_commands: {name} must be an array of numbers, expected ({robots}, {width}) \
                         (robots, actuators): {e}"
                    ))
                })?;
            let array = array.cast_into::<PyArrayDyn<f64>>()?;
            let shape = array.shape().to_vec();
            let values: Vec<f64> =
                match shape.as_slice() {
                    [] if name == "wave_gain" => {
                        vec![array.readonly().as_array().sum(); robots * width]
                    }
                    [r, k] if *r == robots && *k == width => {
                        array.readonly().as_array().iter().copied().collect()
                    }
                    _ => {
                        return Err(PyValueError::new_err(format!(
                        "set_commands: {name} has shape {shape:?}, expected ({robots}, {width}) \
                         (robots, actuators: the batch's robots and the most actuators any has; \
                         per robot {actuators:?}){}",
                        if name == "wave_gain" { ", or a number" } else { "" }
                    )))
                    }
                };
            for (r, &n) in actuators.iter().enumerate() {
                for k in 0..n {
                    let v = values[r * width + k];
                    if !(v >= range.0 && v <= range.1) {
                        return Err(PyValueError::new_err(format!(
                            "set_commands: {name}[{r}, {k}] = {v}: must be in [{}, {}]",
                            range.0, range.1
                        )));
                    }
                }
            }
            Ok(values)
        };
        let activation = read("activation", activation, ACTIVATION_RANGE)?;
        let gain = match wave_gain {
            Some(g) => read("wave_gain", g, WAVE_GAIN_RANGE)?,
            None => vec![0.0; robots * width],
        };
        if !self.external {
            // the commands hold from now on: no controller rewrites them
            self.sim.controllers = ControlSet {
                controllers: Vec::new(),
            };
            self.external = true;
        }
        for (r, robot) in self.sim.model.robots.iter().enumerate() {
            for (k, hoop) in (robot.hoops.start as usize..robot.hoops.end as usize).enumerate() {
                self.sim.state.hoop_command[hoop] = HoopCommand {
                    activation: activation[r * width + k] as f32,
                    wave_gain: gain[r * width + k] as f32,
                };
            }
        }
        Ok(())
    }

    /// Progress of each robot, m: a `(robots,)` float64 array of its centre
    /// of mass's x (world), or, for a robot in a pipe route
    /// (`[[pipe.route]]`), the arclength of the route's centreline point
    /// nearest its centre of mass (`src/metrics/route.rs`); at the end of
    /// the last frame its samples hold (a failed robot's last), at rest
    /// before the first.
    fn progress<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let sim = &self.sim;
        let values = sim
            .model
            .robots
            .iter()
            .enumerate()
            .map(|(r, robot)| match sim.samples[r].last() {
                Some(sample) => match sample.route {
                    Some(route) => route.com_s,
                    None => sample.com[0],
                },
                None => {
                    let com =
                        braidworm::render::rest_centre_of_mass(&sim.model, r, sim.state.origin[r]);
                    match &robot.params.route {
                        Some(route) => {
                            let frame = glam::DVec3::from_array(sim.state.frame_origin[r]);
                            route.nearest(com - frame).s
                        }
                        None => com.x,
                    }
                }
            })
            .collect();
        PyArray1::from_vec(py, values)
    }

    /// World node positions, m: a `(robots, nodes, 3)` float64 array (a
    /// copy; on the GPU backend read back from the device). Robots with
    /// fewer nodes than the largest are padded with NaN.
    fn positions<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let sim = &mut self.sim;
        py.detach(|| sim.sync_state()).map_err(gpu_err)?;
        let robots = &self.sim.model.robots;
        let nodes = robots
            .iter()
            .map(|r| r.node_count as usize)
            .max()
            .unwrap_or(0);
        let mut out = vec![f64::NAN; robots.len() * nodes * 3];
        let state = &self.sim.state;
        for (r, robot) in robots.iter().enumerate() {
            let origin = state.origin[r];
            let start = robot.robot_node_start as usize;
            for n in 0..robot.node_count as usize {
                let p = state.position[start + n];
                for k in 0..3 {
                    out[(r * nodes + n) * 3 + k] = origin[k] + p[k] as f64;
                }
            }
        }
        let flat = PyArray1::from_vec(py, out);
        flat.reshape([robots.len(), nodes, 3])
    }

    /// Per-robot figures (speed in m/s, slip, Q, cost of transport, peak
    /// cable tension in N, health, ...; units in the key names), each over
    /// its own scenario's `solver.warmup_cycles`: one dict per robot, or
    /// with `columns=True` one dict of key to a `(robots,)` array
    /// (`pandas.DataFrame(batch.summaries(columns=True))`): numbers as
    /// float64 (NaN for a figure a robot has none of), whole numbers as
    /// int64, and the nested parts (`failure`, `route`) as lists of dicts
    /// or None.
    #[pyo3(signature = (columns = false))]
    fn summaries(&self, py: Python<'_>, columns: bool) -> PyResult<Py<PyAny>> {
        let mut rows = Vec::with_capacity(self.scenarios.len());
        for (r, s) in self.scenarios.iter().enumerate() {
            let summary = braidworm::metrics::summarise(
                &self.sim.model.robots[r],
                &self.sim.samples[r],
                s.inner.solver.warmup_cycles,
            );
            rows.push(
                serde_json::to_value(&summary)
                    .map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
            );
        }
        if !columns {
            let list = PyList::empty(py);
            for row in &rows {
                list.append(json_to_py(py, row)?)?;
            }
            return Ok(list.into_any().unbind());
        }
        let keys: Vec<String> = match rows.first() {
            Some(serde_json::Value::Object(map)) => map.keys().cloned().collect(),
            _ => Vec::new(),
        };
        let dict = PyDict::new(py);
        for key in keys {
            let values: Vec<&serde_json::Value> = rows
                .iter()
                .map(|row| row.get(&key).unwrap_or(&serde_json::Value::Null))
                .collect();
            let integers = values.iter().all(|v| v.is_i64() || v.is_u64());
            let numbers = values.iter().all(|v| v.is_number() || v.is_null());
            if integers {
                let v: Vec<i64> = values.iter().map(|v| v.as_i64().unwrap_or(0)).collect();
                dict.set_item(&key, PyArray1::from_vec(py, v))?;
            } else if numbers && values.iter().any(|v| v.is_number()) {
                // serde_json writes a NaN figure as null
                let v: Vec<f64> = values
                    .iter()
                    .map(|v| v.as_f64().unwrap_or(f64::NAN))
                    .collect();
                dict.set_item(&key, PyArray1::from_vec(py, v))?;
            } else {
                let list = PyList::empty(py);
                for v in values {
                    list.append(json_to_py(py, v)?)?;
                }
                dict.set_item(&key, list)?;
            }
        }
        Ok(dict.into_any().unbind())
    }

    /// Per-frame samples, one dict per robot of column name (units in the
    /// names, as `timeseries.csv`) to a float64 array.
    fn timeseries(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        let mut out = Vec::new();
        for samples in &self.sim.samples {
            let dict = PyDict::new(py);
            for (name, values) in braidworm::metrics::timeseries::columns(samples) {
                dict.set_item(name, PyArray1::from_vec(py, values))?;
            }
            out.push(dict.into_any().unbind());
        }
        Ok(out)
    }

    /// Renders the batch (headless wgpu; camera "side", "iso", "top",
    /// "follow" or "follow-route" (a robot in a pipe route: the follow view
    /// turned with the route; elsewhere as "follow"); width and height in pixels; the overlay names time and
    /// speed; one tile per robot). A `.png` path: a snapshot of the batch
    /// as it is now (`duration` None). A `.mp4` (H.264 through ffmpeg,
    /// which must be on PATH) or `.gif` path: a video of the next
    /// `duration` s of simulated time, stepping the batch meanwhile, one
    /// video frame every 1/`fps` s (at the first frame boundary at or
    /// after it, as `braidworm render`); Ctrl-C stops it between video
    /// frames, leaving no file.
    #[pyo3(signature = (path, camera = "iso", width = 1280, height = 720, duration = None, fps = 30.0))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &mut self,
        py: Python<'_>,
        path: PathBuf,
        camera: &str,
        width: u32,
        height: u32,
        duration: Option<f64>,
        fps: f64,
    ) -> PyResult<()> {
        use braidworm::render::video::{VideoFormat, VideoWriter};
        let camera: braidworm::render::CameraKind = camera
            .parse()
            .map_err(|e: String| PyValueError::new_err(e))?;
        let is_png = path
            .extension()
            .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("png"));
        if is_png {
            if let Some(d) = duration {
                return Err(PyValueError::new_err(format!(
                    "render({}): duration = {d} s: a .png is a snapshot of now (leave duration \
                     None), a video is a .mp4 or .gif",
                    path.display()
                )));
            }
            let sim = &mut self.sim;
            return py
                .detach(|| {
                    sim.sync_state()
                        .map_err(|e| braidworm::render::RenderError::Usage(e.to_string()))?;
                    braidworm::render::snapshot_png_with(sim, &path, camera, width, height)
                })
                .map_err(render_err);
        }
        VideoFormat::of(&path).map_err(|_| {
            PyValueError::new_err(format!(
                "render({}): the file must end in .png (a snapshot), .mp4 (through ffmpeg) or \
                 .gif (a video)",
                path.display()
            ))
        })?;
        let Some(duration) = duration else {
            return Err(PyValueError::new_err(format!(
                "render({}): a video needs duration, the simulated time to record in s",
                path.display()
            )));
        };
        if !(fps.is_finite() && fps > 0.0 && fps <= 240.0) {
            return Err(PyValueError::new_err(format!(
                "render: fps = {fps}: must be in (0, 240] frames per second"
            )));
        }
        let frames = (duration * fps).round();
        if !(duration.is_finite() && (1.0..=1e6).contains(&frames)) {
            return Err(PyValueError::new_err(format!(
                "render: duration = {duration} s at fps = {fps} gives {frames} video frames: \
                 need 1 to 1000000"
            )));
        }
        let frames = frames as u64;
        let frame_dt = self.sim.h * self.sim.substeps_per_frame as f64;
        let sim = &mut self.sim;
        let (mut animator, mut writer) = py
            .detach(|| {
                sim.sync_state()
                    .map_err(|e| braidworm::render::RenderError::Usage(e.to_string()))?;
                let ctx = braidworm::render::render_context(sim)?;
                let options = braidworm::render::RenderOptions {
                    overlay: true,
                    camera,
                    width,
                    height,
                    duration,
                    ..braidworm::render::RenderOptions::default()
                };
                let animator = braidworm::render::Animator::new(ctx, sim, options)?;
                let writer = VideoWriter::create(&path, width, height, fps)?;
                Ok::<_, braidworm::render::RenderError>((animator, writer))
            })
            .map_err(render_err)?;
        let mut done = 0u64;
        for k in 0..frames {
            let t = k as f64 / fps;
            // the first frame boundary at or after t (src/cli/render.rs)
            let wanted = ((t / frame_dt) - 1e-9).ceil().max(0.0) as u64;
            let (animator, writer) = (&mut animator, &mut writer);
            let stepped = py.detach(|| {
                if wanted > done {
                    sim.try_step_frames(wanted - done)?;
                }
                // (a GPU batch is drawn from its own node buffer)
                let mut frame = animator.render(sim)?;
                let (w, h) = (animator.renderer().width(), animator.renderer().height());
                braidworm::render::overlay::draw(&mut frame.pixels, w, h, &frame.overlay);
                writer.push(&frame.pixels)
            });
            done = done.max(wanted);
            // a dropped writer stops ffmpeg and removes its file
            stepped.map_err(|e| match e {
                braidworm::render::RenderError::Gpu(g) => gpu_err(g),
                other => render_err(other),
            })?;
            py.check_signals()?;
        }
        // the rest of the duration's frames, so the batch ends `duration` on
        let last = ((duration / frame_dt) - 1e-9).ceil().max(0.0) as u64;
        if last > done {
            py.detach(|| sim.try_step_frames(last - done))
                .map_err(gpu_err)?;
        }
        py.detach(|| writer.finish()).map_err(render_err)
    }

    fn __repr__(&self) -> String {
        format!(
            "Batch({} robots, t = {:.3} s, backend {})",
            self.sim.model.robots.len(),
            self.sim.time(),
            self.sim.backend_name()
        )
    }
}

impl Batch {
    /// Refuses `what` on a GPU batch: the closed-loop sensors and
    /// commands run on the CPU reference only for now (docs/control.md,
    /// "Backends").
    fn cpu_only(&self, what: &str) -> PyResult<()> {
        if self.sim.gpu_batch().is_some() {
            return Err(BackendError::new_err(format!(
                "Batch.{what}: the closed-loop sensors and actuator commands need the CPU \
                 backend for now (this batch runs on the GPU; make it with backend=\"cpu\"; \
                 docs/control.md, \"Backends\")"
            )));
        }
        Ok(())
    }

    /// The sensors as a row-major `(robots, sensor_names)` matrix.
    fn sensor_matrix(&self, what: &str) -> PyResult<(usize, usize, Vec<f64>)> {
        self.cpu_only(what)?;
        let sim = &self.sim;
        let (rows, cols) = (sim.model.robots.len(), self.sensor_names.len());
        let mut flat = vec![f64::NAN; rows * cols];
        for (r, columns) in self.sensor_columns.iter().enumerate() {
            let values =
                sim.sensors
                    .values(&sim.model, &sim.sensor_map, r, &sim.state.hoop_command);
            for (&c, v) in columns.iter().zip(values) {
                flat[r * cols + c] = v;
            }
        }
        Ok((rows, cols, flat))
    }
}

// ---- the analytic model (src/analytic/)

/// Axial strain of a four-bar cell, eq. (8): `(e' - e) / e` for hoop
/// contraction `c` (m), cell width `d` (m) and initial angle `alpha_deg`.
#[pyfunction]
fn analytic_strain(alpha_deg: f64, d: f64, contraction: f64) -> PyResult<f64> {
    braidworm::analytic::FourBar::from_degrees(d, alpha_deg)
        .and_then(|cell| cell.strain(contraction))
        .map_err(py_err)
}

fn kinematics_of(
    alpha_deg: f64,
    d: f64,
    contraction: f64,
    waves: f64,
    wave_speed: f64,
    body_length: f64,
    q: f64,
) -> PyResult<braidworm::analytic::Kinematics> {
    let cell = braidworm::analytic::FourBar::from_degrees(d, alpha_deg).map_err(py_err)?;
    let wave = braidworm::cam::TravellingWave::from_wave_speed(
        braidworm::cam::Waveform::Sine,
        waves,
        body_length,
        wave_speed,
        braidworm::cam::WaveDirection::HeadToTail,
    )
    .map_err(py_err)?;
    braidworm::analytic::Kinematics::new(cell, contraction, wave, q).map_err(py_err)
}

/// Kinematics of a point of the body under a sine wave (eqs. 10-12):
/// a dict of mean speed (m/s), ideal mean speed (Q = 0, m/s), stride per
/// cycle (m), cycle time (s), frequency (Hz), mean strain, and the arrays
/// `t` (s), `position` (m) and `velocity` (m/s) at `samples` times over
/// `cycles` cycles.
#[pyfunction]
#[pyo3(signature = (alpha_deg, d, contraction, waves, wave_speed, body_length, q = 0.0, cycles = 1.0, samples = 200))]
#[allow(clippy::too_many_arguments)]
fn analytic_kinematics(
    py: Python<'_>,
    alpha_deg: f64,
    d: f64,
    contraction: f64,
    waves: f64,
    wave_speed: f64,
    body_length: f64,
    q: f64,
    cycles: f64,
    samples: usize,
) -> PyResult<Py<PyAny>> {
    let k = kinematics_of(alpha_deg, d, contraction, waves, wave_speed, body_length, q)?;
    let samples = samples.max(2);
    let t: Vec<f64> = (0..samples)
        .map(|i| cycles * k.cycle_time() * i as f64 / (samples - 1) as f64)
        .collect();
    let position = t
        .iter()
        .map(|&t| k.position(t))
        .collect::<braidworm::Result<Vec<_>>>()
        .map_err(py_err)?;
    let velocity = t
        .iter()
        .map(|&t| k.velocity(t))
        .collect::<braidworm::Result<Vec<_>>>()
        .map_err(py_err)?;
    let dict = PyDict::new(py);
    dict.set_item("mean_speed_m_per_s", k.mean_speed())?;
    dict.set_item("ideal_mean_speed_m_per_s", k.ideal_mean_speed())?;
    dict.set_item("stride_per_cycle_m", k.stride_per_cycle())?;
    dict.set_item("cycle_time_s", k.cycle_time())?;
    dict.set_item("frequency_hz", k.frequency())?;
    dict.set_item("mean_strain", k.mean_strain())?;
    dict.set_item("t", PyArray1::from_vec(py, t))?;
    dict.set_item("position", PyArray1::from_vec(py, position))?;
    dict.set_item("velocity", PyArray1::from_vec(py, velocity))?;
    Ok(dict.into_any().unbind())
}

/// Fits eq. (12)'s strain loss Q to a measured trajectory of a point
/// (times in s, positions in m) for the cell and sine wave given: a dict
/// of `q`, `offset` (m) and `rms_residual` (m).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn analytic_fit_q(
    py: Python<'_>,
    times: Vec<f64>,
    positions: Vec<f64>,
    alpha_deg: f64,
    d: f64,
    contraction: f64,
    waves: f64,
    wave_speed: f64,
    body_length: f64,
) -> PyResult<Py<PyAny>> {
    let k = kinematics_of(
        alpha_deg,
        d,
        contraction,
        waves,
        wave_speed,
        body_length,
        0.0,
    )?;
    let fit = k.fit_q(&times, &positions).map_err(py_err)?;
    let dict = PyDict::new(py);
    dict.set_item("q", fit.q)?;
    dict.set_item("offset", fit.offset)?;
    dict.set_item("rms_residual", fit.rms_residual)?;
    Ok(dict.into_any().unbind())
}

// ---- sweeps and reproduce

/// Collects a sweep's rows and rewrites `results.csv`/`results.json`
/// after every batch (as `braidworm sweep` does, `src/cli/sweep.rs`).
struct Writer<'a> {
    sweep: &'a braidworm::sweep::Sweep,
    dir: &'a Path,
    rows: std::collections::BTreeMap<usize, braidworm::sweep::ResultRow>,
}

impl braidworm::sweep::Observer for Writer<'_> {
    fn batch_done(
        &mut self,
        rows: Vec<braidworm::sweep::ResultRow>,
    ) -> Result<(), braidworm::sweep::SweepError> {
        for row in rows {
            self.rows.insert(row.id, row);
        }
        let rows: Vec<_> = self.rows.values().cloned().collect();
        braidworm::sweep::results::write_results(self.dir, self.sweep, &rows, None)
    }
}

fn sweep_err(e: braidworm::sweep::SweepError) -> PyErr {
    match e {
        braidworm::sweep::SweepError::Invalid { .. }
        | braidworm::sweep::SweepError::Variant { .. }
        | braidworm::sweep::SweepError::Usage(_)
        | braidworm::sweep::SweepError::Results { .. } => ScenarioError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// Runs the sweep file `path` into the folder `out` (`results.csv`,
/// `results.json`; a folder holding part of the same sweep is resumed, as
/// `braidworm sweep` does; the folder is locked meanwhile). `overrides`
/// are `--set` values (`{"waves": 3}`), `duration` in s. Returns a dict
/// of `variants`, `ran`, `failed` and the `results_csv` path.
#[pyfunction]
#[pyo3(signature = (path, out, backend = "auto", overrides = None, duration = None))]
fn sweep(
    py: Python<'_>,
    path: PathBuf,
    out: PathBuf,
    backend: &str,
    overrides: Option<&Bound<'_, PyDict>>,
    duration: Option<f64>,
) -> PyResult<Py<PyAny>> {
    use braidworm::sweep::{results, Override, RunOptions, Runner, Sweep};
    let backend = parse_backend(backend)?;
    let mut list = Vec::new();
    if let Some(o) = overrides {
        for (k, v) in o.iter() {
            let (key, value) = (k.extract::<String>()?, toml_text(&v)?);
            list.push(Override {
                option: format!("overrides[{key:?}]"),
                key,
                value,
            });
        }
    }
    if let Some(d) = duration {
        list.push(Override {
            key: "solver.duration".into(),
            value: format!("{d:?}"),
            option: format!("duration={d}"),
        });
    }
    let sweep = Sweep::load_with_overrides(&path, &list).map_err(sweep_err)?;
    results::read_existing(&out, &sweep, None).map_err(sweep_err)?;
    braidworm::output::ensure_dir(&out).map_err(py_err)?;
    let _lock = braidworm::output::lock_dir(&out).map_err(|e| PyOSError::new_err(e.to_string()))?;
    let existing = results::read_existing(&out, &sweep, None).map_err(sweep_err)?;
    let done: std::collections::BTreeSet<usize> = existing.iter().map(|r| r.id).collect();
    let pending: Vec<usize> = (0..sweep.variants.len())
        .filter(|id| !done.contains(id))
        .collect();
    braidworm::output::remove_stale_temporaries(&out);
    results::write_results(&out, &sweep, &existing, None).map_err(sweep_err)?;
    let mut writer = Writer {
        sweep: &sweep,
        dir: &out,
        rows: existing.into_iter().map(|r| (r.id, r)).collect(),
    };
    let options = RunOptions {
        batch_size: None,
        threads: 0,
    };
    py.detach(|| {
        let runner = Runner::open(backend)?;
        runner.run(&sweep, &pending, &options, &mut writer)
    })
    .map_err(sweep_err)?;
    let dict = PyDict::new(py);
    dict.set_item("variants", sweep.variants.len())?;
    dict.set_item("ran", pending.len())?;
    dict.set_item(
        "failed",
        writer.rows.values().filter(|r| r.failure.is_some()).count(),
    )?;
    dict.set_item("results_csv", out.join(results::RESULTS_CSV))?;
    Ok(dict.into_any().unbind())
}

/// `braidworm reproduce`: the paper's figures and nine claims into `out`
/// (`report.md`, `claims.json`, figures). Returns the report as a dict
/// (claims with their numbers and verdicts, figures, wall time in s).
#[pyfunction]
#[pyo3(signature = (out, quick = true, backend = "auto"))]
fn reproduce(py: Python<'_>, out: PathBuf, quick: bool, backend: &str) -> PyResult<Py<PyAny>> {
    use braidworm::reproduce::{Mode, Options};
    let options = Options {
        mode: if quick { Mode::Quick } else { Mode::Full },
        backend: parse_backend(backend)?,
        threads: 0,
    };
    let report = py
        .detach(|| braidworm::reproduce::reproduce(&out, &options, &mut |_| {}))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    to_py(py, &report)
}

/// The braidworm library's version and the git revision it was built from.
#[pyfunction]
fn version() -> &'static str {
    braidworm::LONG_VERSION
}

#[pymodule]
fn _braidworm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scenario>()?;
    m.add_class::<Batch>()?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("BackendError", m.py().get_type::<BackendError>())?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(analytic_strain, m)?)?;
    m.add_function(wrap_pyfunction!(analytic_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(analytic_fit_q, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    Ok(())
}
