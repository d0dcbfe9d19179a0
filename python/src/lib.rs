//! Python bindings of centrode: problems, mechanisms and their analysis as numpy arrays, the
//! synthesis objective with its gradient, residuals, Jacobian and constraints, parallel batch
//! evaluation with the GIL released, and the optimizers. Built by maturin into the package
//! `centrode` (see `python/pyproject.toml` and the stub `python/centrode/_centrode.pyi`).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::IntoPyObjectExt;

use centrode::analysis::{analyze, AnalysisRequest};
use centrode::kinematics::{DriverByName, Icr, MechanismBuilder};
use centrode::optim::{Budget, BudgetError, Constrained, Method, Penalty};
use centrode::synthesis::report::report;
use centrode::synthesis::{Evaluator, SynthOptions};

create_exception!(
    centrode,
    CentrodeError,
    PyValueError,
    "A problem file, a mechanism or an argument that centrode cannot use; the message names \
     the file, the entry and what is wrong, as the command line does."
);

fn err(e: impl std::fmt::Display) -> PyErr {
    CentrodeError::new_err(centrode::error::bounded(&e.to_string()))
}

/// An argument read as numpy's `np.asarray(value, dtype=float64)` reads it (lists, tuples,
/// integer or float32 arrays, views of any order or stride, scalars), its values in C order
/// with its shape; an error naming the argument where it is not an array of numbers.
fn float_array(value: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    if let Ok(a) = value.cast::<numpy::PyArrayDyn<f64>>() {
        let a = a.readonly();
        let view = a.as_array();
        let values = match view.as_slice() {
            Some(v) => v.to_vec(),
            None => view.iter().copied().collect(),
        };
        return Ok((values, view.shape().to_vec()));
    }
    let np = value.py().import("numpy")?;
    let kwargs = PyDict::new(value.py());
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let converted = np
        .getattr("asarray")?
        .call((value,), Some(&kwargs))
        .map_err(|e| err(format!("{name}: not an array of numbers ({e})")))?;
    let a = converted
        .cast::<numpy::PyArrayDyn<f64>>()
        .map_err(|_| err(format!("{name}: not an array of numbers")))?
        .readonly();
    let view = a.as_array();
    Ok((view.iter().copied().collect(), view.shape().to_vec()))
}

/// A 1-D argument (a scalar counts as one value).
fn float_vector(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let (values, shape) = float_array(value, name)?;
    match shape.len() {
        0 | 1 => Ok(values),
        _ => Err(err(format!(
            "{name}: expected a 1-D array, got shape {}",
            shape_text(&shape)
        ))),
    }
}

/// A 2-D argument with `columns` columns (a 1-D one of that length counts as one row):
/// its values in C order and its number of rows.
fn float_rows(value: &Bound<'_, PyAny>, name: &str, columns: usize) -> PyResult<(Vec<f64>, usize)> {
    let (values, shape) = float_array(value, name)?;
    match shape[..] {
        [c] if c == columns => Ok((values, 1)),
        [r, c] if c == columns => Ok((values, r)),
        _ => Err(err(format!(
            "{name}: expected shape (rows, {columns}), got {}",
            shape_text(&shape)
        ))),
    }
}

/// A count argument: a non-negative integer (a ValueError naming it otherwise, never an
/// OverflowError).
fn count(value: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
    let n: i128 = value.extract().map_err(|_| {
        err(format!(
            "{name}: expected a non-negative integer, got {value}"
        ))
    })?;
    u64::try_from(n).map_err(|_| err(format!("{name}: expected a non-negative integer, got {n}")))
}

/// `threads`: 0 or -1 for one per core (joblib's -1), else a positive count.
fn threads_of(value: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(0);
    };
    let n: i64 = value
        .extract()
        .map_err(|_| err(format!("threads: expected an integer, got {value}")))?;
    match n {
        -1 | 0 => Ok(0),
        n if n > 0 => Ok(n as usize),
        n => Err(err(format!(
            "threads: expected a positive count, 0 or -1 (one per core), got {n}"
        ))),
    }
}

/// `seed`: None draws one from fresh entropy (numpy's), an integer is used as it is, a
/// `numpy.random.Generator` gives the next integer it draws.
fn seed_of(py: Python<'_>, seed: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    let np = py.import("numpy")?;
    let draw = |generator: &Bound<'_, PyAny>| -> PyResult<u64> {
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", np.getattr("uint64")?)?;
        kwargs.set_item("endpoint", true)?;
        generator
            .call_method("integers", (0u64, u64::MAX), Some(&kwargs))?
            .extract()
    };
    match seed {
        None => draw(&np.getattr("random")?.call_method0("default_rng")?),
        Some(s) if s.is_none() => draw(&np.getattr("random")?.call_method0("default_rng")?),
        Some(s) if s.is_instance(&np.getattr("random")?.getattr("Generator")?)? => draw(s),
        Some(s) => count(s, "seed"),
    }
}

/// Python's own repr of a value (quotes and escapes as Python writes them).
fn py_repr<'py, T: IntoPyObjectExt<'py>>(py: Python<'py>, value: T) -> PyResult<String> {
    Ok(value.into_bound_py_any(py)?.repr()?.to_string())
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A problem file: a mechanism, what to analyse and, optionally, what to synthesise.
#[pyclass(module = "centrode._centrode", frozen)]
struct Problem {
    inner: centrode::problem::Problem,
}

#[pymethods]
impl Problem {
    /// Reads and validates a problem file (TOML).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Problem> {
        if !path.exists() {
            return Err(pyo3::exceptions::PyFileNotFoundError::new_err((
                2,
                "No such file or directory",
                path.display().to_string(),
            )));
        }
        centrode::problem::Problem::load(&path)
            .and_then(|inner| inner.validate().map(|()| Problem { inner }))
            .map_err(err)
    }

    /// Pickled as its text and path (target files are read again from beside the path).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        Ok((
            py.get_type::<Problem>().getattr("from_toml")?,
            (
                self.inner.text().to_string(),
                self.inner.path.display().to_string(),
            ),
        ))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Problem({}, title={})",
            py_repr(py, self.inner.path.display().to_string())?,
            py_repr(py, self.inner.file.title.clone())?
        ))
    }

    /// Parses a problem from TOML text; `path` names it in messages and resolves the target
    /// files it refers to (default: `problem.toml` in the working directory).
    #[staticmethod]
    #[pyo3(signature = (text, path = None))]
    fn from_toml(text: &str, path: Option<PathBuf>) -> PyResult<Problem> {
        let path = path.unwrap_or_else(|| PathBuf::from("problem.toml"));
        centrode::problem::Problem::parse(&path, text)
            .and_then(|inner| inner.validate().map(|()| Problem { inner }))
            .map_err(err)
    }

    /// The problem's title.
    #[getter]
    fn title(&self) -> String {
        self.inner.file.title.clone()
    }

    /// The unit of length the file names ("" where none).
    #[getter]
    fn units(&self) -> String {
        self.inner.file.units.clone().unwrap_or_default()
    }

    /// The mechanism.
    fn mechanism(&self) -> PyResult<Mechanism> {
        self.inner.mechanism().map(Mechanism::wrap).map_err(err)
    }

    /// The file's [analysis]: the sweep over its inputs with its centres, as
    /// :meth:`Mechanism.analyze` returns it.
    #[pyo3(signature = (accelerations = false))]
    fn analyze<'py>(&self, py: Python<'py>, accelerations: bool) -> PyResult<Bound<'py, PyDict>> {
        let mech = self.inner.mechanism().map_err(err)?;
        let mut request = self.inner.analysis_request(&mech).map_err(err)?;
        request.accelerations = accelerations;
        let a = py.detach(|| analyze(&mech, &request));
        analysis_dict(py, &mech, &request, &a)
    }

    /// The [synthesis] section as a synthesis problem.
    fn synthesis(&self) -> PyResult<SynthesisProblem> {
        let sp = self.inner.synthesis().map_err(err)?;
        SynthesisProblem::new(Some(self.inner.clone()), sp)
    }
}

/// The thread pool of an object's last batch and its size, kept for the next (starting threads
/// costs more than a small batch).
#[derive(Default)]
struct KeptPool(Mutex<Option<(usize, Arc<rayon::ThreadPool>)>>);

impl KeptPool {
    /// The pool of `threads` threads (0: one per core), made once and kept.
    fn get(&self, threads: usize) -> PyResult<Arc<rayon::ThreadPool>> {
        let mut slot = self.0.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((n, pool)) = slot.as_ref() {
            if *n == threads {
                return Ok(pool.clone());
            }
        }
        let pool = Arc::new(
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| err(format!("threads: {e}")))?,
        );
        *slot = Some((threads, pool.clone()));
        Ok(pool)
    }
}

/// An analyzer of one mechanism and the analysis it last wrote: kept from call to call.
struct Kept<'m> {
    analyzer: centrode::analysis::Analyzer<'m>,
    analysis: centrode::analysis::Analysis,
}

self_cell::self_cell!(
    /// A mechanism with its analyzer (reused buffers from one analysis to the next).
    struct AnalyzerCell {
        owner: Arc<centrode::Mechanism>,
        #[not_covariant]
        dependent: Kept,
    }
);

/// A mechanism: named points, rigid bodies, one driver.
#[pyclass(module = "centrode._centrode", frozen)]
struct Mechanism {
    inner: Arc<centrode::Mechanism>,
    kept: Mutex<AnalyzerCell>,
    pool: KeptPool,
}

impl Mechanism {
    fn wrap(inner: centrode::Mechanism) -> Mechanism {
        let inner = Arc::new(inner);
        let kept = AnalyzerCell::new(inner.clone(), |m| Kept {
            analyzer: centrode::analysis::Analyzer::new(m),
            analysis: centrode::analysis::Analysis::default(),
        });
        Mechanism {
            inner,
            kept: Mutex::new(kept),
            pool: KeptPool::default(),
        }
    }
}

#[pymethods]
impl Mechanism {
    /// Builds a mechanism from `points` (name -> (x, y) or (x, y, fixed)), `bodies`
    /// (name -> list of point names), `driver` ({"segment": [from, to]},
    /// {"body": name, "relative_to": name}, {"distance": [from, to]} for a linear actuator
    /// or {"slide": point} for a slide's travel) and `slides` (a list of {"point": name, "on":
    /// [a, b]}: pins in slots, the point on the line through the guide points a and b of
    /// another body; with "kind": "prismatic" and "slider": body, a prismatic pair whose
    /// slider keeps its angle to the guide); checked as a problem file is.
    #[staticmethod]
    #[pyo3(signature = (points, bodies, driver, slides = None))]
    fn from_dicts(
        points: &Bound<'_, PyDict>,
        bodies: &Bound<'_, PyDict>,
        driver: std::collections::HashMap<String, Bound<'_, PyAny>>,
        slides: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Mechanism> {
        let mut b = MechanismBuilder::new();
        // Dicts keep their insertion order: the file order of points and bodies.
        for (name, v) in points.iter() {
            let name: String = name.extract()?;
            let v: Vec<f64> = v.extract().map_err(|_| {
                err(format!(
                    "point \"{name}\": give (x, y) or (x, y, fixed) as numbers"
                ))
            })?;
            let fixed = match v.len() {
                2 => false,
                3 => v[2] != 0.0,
                n => {
                    return Err(err(format!(
                        "point \"{name}\": give (x, y) or (x, y, fixed), got {n} values"
                    )))
                }
            };
            b = b.with_point(name, v[0], v[1], fixed);
        }
        for (name, pts) in bodies.iter() {
            let name: String = name.extract()?;
            let pts: Vec<String> = pts
                .extract()
                .map_err(|_| err(format!("body \"{name}\": give a list of point names")))?;
            b = b.body(name, pts);
        }
        if let Some(slides) = slides.filter(|s| !s.is_none()) {
            for (k, s) in slides.try_iter()?.enumerate() {
                let s = s?;
                let bad = || {
                    err(format!(
                        "slides[{k}]: give {{\"point\": name, \"on\": [a, b]}}"
                    ))
                };
                let s = s.cast::<PyDict>().map_err(|_| bad())?;
                let (Some(point), Some(on)) = (s.get_item("point")?, s.get_item("on")?) else {
                    return Err(bad());
                };
                if let Some(key) = s
                    .keys()
                    .iter()
                    .map(|k| k.extract::<String>().unwrap_or_default())
                    .find(|k| !["point", "on", "kind", "slider", "travel"].contains(&k.as_str()))
                {
                    return Err(err(format!(
                        "slides[{k}]: unknown key \"{key}\"; a slide has \"point\", \"on\" and optionally \"kind\", \"slider\" and \"travel\""
                    )));
                }
                if let Some(t) = s.get_item("travel")? {
                    let t: [f64; 2] = t.extract().map_err(|_| {
                        err(format!(
                            "slides[{k}]: \"travel\" is [min, max], two numbers"
                        ))
                    })?;
                    let p: String = point.extract().map_err(|_| bad())?;
                    b = b.travel(p, t);
                }
                let point: String = point.extract().map_err(|_| bad())?;
                let on: Vec<String> = on.extract().map_err(|_| bad())?;
                let text = |key: &str| -> PyResult<Option<String>> {
                    s.get_item(key)?
                        .map(|v| v.extract::<String>().map_err(|_| bad()))
                        .transpose()
                };
                let (kind, slider) = (text("kind")?, text("slider")?);
                b = match kind.as_deref() {
                    None | Some("pin-in-slot") if slider.is_none() => b.slide(point, on),
                    Some("prismatic") => b.prismatic(point, on, slider.as_deref()),
                    None | Some("pin-in-slot") => {
                        return Err(err(format!(
                            "slides[{k}]: \"slider\" names the body of a prismatic pair; add \"kind\": \"prismatic\""
                        )))
                    }
                    Some(other) => {
                        return Err(err(format!(
                            "slides[{k}]: unknown kind {other:?}; give \"pin-in-slot\" or \"prismatic\""
                        )))
                    }
                };
            }
        }
        let known = ["segment", "body", "relative_to", "distance", "slide"];
        if let Some(k) = driver.keys().find(|k| !known.contains(&k.as_str())) {
            return Err(err(format!(
                "driver: unknown key {k:?}; give {{\"segment\": [from, to]}}, {{\"body\": .., \"relative_to\": ..}}, {{\"distance\": [from, to]}} or {{\"slide\": point}}"
            )));
        }
        let get = |k: &str| driver.get(k);
        let driver = match (
            get("segment"),
            get("body"),
            get("relative_to"),
            get("distance"),
            get("slide"),
        ) {
            (Some(seg), None, None, None, None) => {
                DriverByName::Segment(seg.extract::<Vec<String>>()?)
            }
            (None, Some(a), Some(r), None, None) => DriverByName::Relative {
                body: a.extract()?,
                relative_to: r.extract()?,
            },
            (None, None, None, Some(d), None) => DriverByName::Distance(d.extract::<Vec<String>>()?),
            (None, None, None, None, Some(p)) => DriverByName::Slide(p.extract()?),
            _ => return Err(err(
                "driver: give one of {\"segment\": [from, to]}, {\"body\": .., \"relative_to\": ..}, {\"distance\": [from, to]} (a linear actuator) or {\"slide\": point} (a slide's travel)",
            )),
        };
        b.driver(driver).build().map(Mechanism::wrap).map_err(err)
    }

    /// Point names, file order.
    #[getter]
    fn points(&self) -> Vec<String> {
        self.inner.points.iter().map(|p| p.name.clone()).collect()
    }

    /// The mechanism as what :meth:`from_dicts` takes: points (name -> (x, y, fixed)), bodies
    /// (name -> point names), the driver (``{"segment": [from, to]}``, ``{"body": ..,
    /// "relative_to": ..}``, ``{"distance": [from, to]}`` or ``{"slide": point}``) and the slides (a list of ``{"point": .., "on": [a, b]}``, empty
    /// without), so that ``Mechanism.from_dicts(*m.to_dicts())`` is ``m``.
    #[allow(clippy::type_complexity)]
    fn to_dicts<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyDict>,
        Bound<'py, PyDict>,
        Bound<'py, PyDict>,
        Bound<'py, pyo3::types::PyList>,
    )> {
        let m = &*self.inner;
        let points = PyDict::new(py);
        for p in &m.points {
            points.set_item(&p.name, (p.initial.x, p.initial.y, p.fixed))?;
        }
        let bodies = PyDict::new(py);
        for b in &m.bodies {
            let names: Vec<&str> = b
                .points
                .iter()
                .map(|&p| m.points[p].name.as_str())
                .collect();
            bodies.set_item(&b.name, names)?;
        }
        let driver = PyDict::new(py);
        match m.driver {
            centrode::kinematics::mechanism::Driver::Segment { from, to, .. } => {
                driver.set_item("segment", [&m.points[from].name, &m.points[to].name])?;
            }
            centrode::kinematics::mechanism::Driver::Relative { body, relative_to } => {
                driver.set_item("body", &m.bodies[body].name)?;
                driver.set_item("relative_to", &m.bodies[relative_to].name)?;
            }
            centrode::kinematics::mechanism::Driver::Distance { from, to } => {
                driver.set_item("distance", [&m.points[from].name, &m.points[to].name])?;
            }
            centrode::kinematics::mechanism::Driver::Travel { slide } => {
                driver.set_item("slide", &m.points[m.slides[slide].point].name)?;
            }
        }
        let slides = pyo3::types::PyList::empty(py);
        for s in &m.slides {
            let d = PyDict::new(py);
            d.set_item("point", &m.points[s.point].name)?;
            d.set_item("on", [&m.points[s.on.0].name, &m.points[s.on.1].name])?;
            if let Some(b) = s.slider {
                d.set_item("kind", "prismatic")?;
                d.set_item("slider", &m.bodies[b].name)?;
            }
            if let Some(t) = s.travel {
                d.set_item("travel", t.to_vec())?;
            }
            slides.append(d)?;
        }
        Ok((points, bodies, driver, slides))
    }

    /// Pickled as :meth:`to_dicts`.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (
            Bound<'py, PyDict>,
            Bound<'py, PyDict>,
            Bound<'py, PyDict>,
            Bound<'py, pyo3::types::PyList>,
        ),
    )> {
        Ok((
            py.get_type::<Mechanism>().getattr("from_dicts")?,
            self.to_dicts(py)?,
        ))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Mechanism(points={}, bodies={})",
            py_repr(py, self.points())?,
            py_repr(py, self.bodies())?
        ))
    }

    /// Body names, file order.
    #[getter]
    fn bodies(&self) -> Vec<String> {
        self.inner.bodies.iter().map(|b| b.name.clone()).collect()
    }

    /// Initial coordinates, shape (points, 2).
    fn initial_coordinates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let x = self.inner.initial_coordinates();
        rows(py, &x, 2)
    }

    /// Sweeps the inputs `phi_deg` (degrees from the initial pose; any array-like) on the
    /// branch of the initial pose; for a length driver (an actuator or a slide's travel) the
    /// inputs are given as `inputs=` in the length unit instead, and the dict holds `input`
    /// in place of `phi_deg` (velocities and accelerations are then per unit length). `centres` lists the centres as a problem file's `icr` does:
    /// (body, relative_to), (body, relative_to, frame) or dicts with those keys. Returns a dict
    /// of numpy arrays: `phi_deg`, `positions` (n, points, 2; the file's length unit),
    /// `velocities` (per radian of input) and with `accelerations` `accelerations` (per radian
    /// squared), NaN where there is none; `residual`, `assembled`, `has_velocity`; `centres`
    /// (n, centres, 2; +-inf at infinity, NaN where undefined), `centre_at_infinity` and
    /// `centre_directions` (unit vectors of the centres at infinity); `centre_names`,
    /// `point_names`.
    #[pyo3(signature = (phi_deg = None, centres = None, accelerations = false, *, inputs = None))]
    fn analyze<'py>(
        &self,
        py: Python<'py>,
        phi_deg: Option<&Bound<'py, PyAny>>,
        centres: Option<&Bound<'py, PyAny>>,
        accelerations: bool,
        inputs: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let centres = centre_requests(centres)?;
        let mut request = AnalysisRequest {
            phi: sweep_inputs(&self.inner, phi_deg, inputs)?,
            accelerations,
            ..AnalysisRequest::default()
        };
        for (a, r, frame) in centres {
            let idx = |n: &str| {
                self.inner
                    .body_index(n)
                    .ok_or_else(|| err(format!("centres: unknown body \"{n}\"")))
            };
            let (ia, ir) = (idx(&a)?, idx(&r)?);
            if ia == ir {
                return Err(err(format!(
                    "centres: \"{a}\" has no centre relative to itself"
                )));
            }
            let frame = frame.as_deref().map(idx).transpose()?;
            request = request.with_centre_in(ia, ir, frame);
        }
        // The kept analyzer, unless another thread is using it (then a fresh one): the lock
        // is only tried, never waited for, while the GIL is released.
        match self.kept.try_lock() {
            Ok(mut guard) => {
                let cell: &mut AnalyzerCell = &mut guard;
                py.detach(|| {
                    cell.with_dependent_mut(|_, k| {
                        k.analyzer.analyze_into(&request, &mut k.analysis)
                    })
                });
                cell.with_dependent(|_, k| analysis_dict(py, &self.inner, &request, &k.analysis))
            }
            Err(_) => {
                let a = py.detach(|| analyze(&self.inner, &request));
                analysis_dict(py, &self.inner, &request, &a)
            }
        }
    }

    /// Sweeps many designs of this topology over the same inputs `phi_deg` (for a length
    /// driver `inputs=`, in the length unit, as for [`Mechanism::analyze`]): `designs` holds
    /// their initial coordinates, shape (designs, points, 2) in the order of `point_names`.
    /// Returns a dict: `positions` (designs, inputs, points, 2; the closest configuration
    /// where not assembled) and `assembled` (designs, inputs). In parallel on `threads`
    /// threads (0: one per core), the GIL released; each design's positions are those
    /// `analyze` gives for it, bit for bit.
    #[pyo3(signature = (designs, phi_deg = None, threads = None, *, inputs = None))]
    fn paths<'py>(
        &self,
        py: Python<'py>,
        designs: &Bound<'py, PyAny>,
        phi_deg: Option<&Bound<'py, PyAny>>,
        threads: Option<&Bound<'py, PyAny>>,
        inputs: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let threads = threads_of(threads)?;
        let np = self.inner.points.len();
        let (x0, shape) = float_array(designs, "designs")?;
        if !matches!(shape[..], [_, p, 2] if p == np) {
            return Err(err(format!(
                "designs: shape {}; expected (designs, {np}, 2)",
                shape_text(&shape)
            )));
        }
        let phi = sweep_inputs(&self.inner, phi_deg, inputs)?;
        let pool = self.pool.get(threads)?;
        let mech = self.inner.clone();
        let nd = x0.len() / (2 * np).max(1);
        let n = phi.len();
        let p = interruptible(py, &pool, move |stop| {
            // The result in memory that numpy's own large arrays would get (huge pages where
            // the system gives them on request; made here, without the GIL): a large result
            // costs page faults otherwise.
            let mut x = large_zeroed(nd * n * 2 * np);
            let mut assembled = vec![false; nd * n];
            match centrode::analysis::paths_into(&mech, &x0, &phi, &mut x, &mut assembled, &stop) {
                Ok(true) => Ok(Ok(centrode::analysis::Paths {
                    designs: nd,
                    inputs: n,
                    n_x: 2 * mech.points.len(),
                    x,
                    assembled,
                })),
                Ok(false) => Err(()),
                Err(e) => Ok(Err(e)),
            }
        })?
        .map_err(|e| err(format!("designs: {e}")))?;
        let d = PyDict::new(py);
        d.set_item(
            "positions",
            p.x.into_pyarray(py).reshape([p.designs, p.inputs, np, 2])?,
        )?;
        d.set_item(
            "assembled",
            p.assembled
                .into_pyarray(py)
                .reshape([p.designs, p.inputs])?,
        )?;
        Ok(d)
    }
}

/// The `centres` argument: each entry `(body, relative_to)`, `(body, relative_to, frame)`
/// (tuples or lists, as a problem file writes `icr`) or a dict with `body`, `relative_to` and
/// optionally `frame` (the body in whose initial frame the centre is expressed).
fn centre_requests(
    centres: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<(String, String, Option<String>)>> {
    let Some(centres) = centres.filter(|c| !c.is_none()) else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for (k, entry) in centres.try_iter()?.enumerate() {
        let entry = entry?;
        let bad = || {
            err(format!(
                "centres[{k}]: expected (body, relative_to), (body, relative_to, frame) or a \
                 dict with body, relative_to and frame, got {entry}"
            ))
        };
        if let Ok(d) = entry.cast::<PyDict>() {
            let name = |key: &str| -> PyResult<Option<String>> {
                d.get_item(key)?
                    .map(|v| v.extract::<String>())
                    .transpose()
                    .map_err(|_| bad())
            };
            for key in d.keys() {
                let key: String = key.extract().map_err(|_| bad())?;
                if !["body", "relative_to", "frame"].contains(&key.as_str()) {
                    return Err(err(format!(
                        "centres[{k}]: unknown key `{key}` (expected body, relative_to, frame)"
                    )));
                }
            }
            let (Some(b), Some(r)) = (name("body")?, name("relative_to")?) else {
                return Err(bad());
            };
            out.push((b, r, name("frame")?));
            continue;
        }
        let names: Vec<String> = entry.extract().map_err(|_| bad())?;
        match <[String; 2]>::try_from(names.clone()) {
            Ok([b, r]) => out.push((b, r, None)),
            Err(_) => match <[String; 3]>::try_from(names) {
                Ok([b, r, f]) => out.push((b, r, Some(f))),
                Err(_) => return Err(bad()),
            },
        }
    }
    Ok(out)
}

/// Runs `job` on `pool` without the GIL while this thread waits for it, checking for Ctrl-C
/// every 20 ms (Python's signal handlers run here) and turning it into the job's interrupt
/// flag, which the job checks before each item (each worker finishes the one at hand). The
/// job answers Err(()) when it was stopped; the signal's exception (KeyboardInterrupt) is
/// raised then.
fn interruptible<R: Send + 'static>(
    py: Python<'_>,
    pool: &Arc<rayon::ThreadPool>,
    job: impl FnOnce(Arc<AtomicBool>) -> Result<R, ()> + Send + 'static,
) -> PyResult<R> {
    let interrupt = Arc::new(AtomicBool::new(false));
    let (send, receive) = std::sync::mpsc::channel();
    // A Receiver is not Sync; a closure without the GIL borrows it through a lock.
    let receive = Mutex::new(receive);
    let wait = |timeout: Option<Duration>| {
        let r = receive.lock().unwrap_or_else(|p| p.into_inner());
        match timeout {
            Some(t) => r.recv_timeout(t),
            None => r
                .recv()
                .map_err(|_| std::sync::mpsc::RecvTimeoutError::Disconnected),
        }
    };
    let flag = interrupt.clone();
    let inner = pool.clone();
    pool.spawn(move || {
        let _ = send.send(inner.install(|| job(flag)));
    });
    loop {
        match py.detach(|| wait(Some(Duration::from_millis(20)))) {
            Ok(Ok(r)) => return Ok(r),
            Ok(Err(())) => return Err(PyKeyboardInterrupt::new_err("interrupted")),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    interrupt.store(true, Ordering::Relaxed);
                    let _ = py.detach(|| wait(None));
                    return Err(e);
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(err("the batch stopped unexpectedly"))
            }
        }
    }
}

/// `len` zeros, in memory advised for transparent huge pages on Linux when it is large (as
/// numpy advises its own arrays of 4 MiB or more): a large result then costs one page fault
/// per 2 MiB instead of one per 4 KiB. The zeros come from the allocator's fresh pages
/// (`calloc`), so the pages are first touched where the result is written.
fn large_zeroed(len: usize) -> Vec<f64> {
    #[allow(unused_mut)]
    let mut v = vec![0.0f64; len];
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let bytes = len * std::mem::size_of::<f64>();
        if bytes >= 4 << 20 {
            let start = v.as_mut_ptr() as usize;
            let first = start.div_ceil(HUGE) * HUGE;
            let end = (start + bytes) / HUGE * HUGE;
            if end > first {
                // SAFETY: the range lies inside the vector's own allocation (2 MiB-aligned
                // within it); the advice changes how the kernel backs it, not its contents.
                unsafe {
                    libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE);
                }
            }
        }
    }
    v
}

/// An (n * width) slice as an (n, width) array.
fn rows<'py>(py: Python<'py>, v: &[f64], width: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = v.len() / width.max(1);
    let a = v.to_vec().into_pyarray(py);
    a.reshape([n, width])
}

/// The inputs of a sweep as the library takes them: `phi_deg` (degrees) for an angle driver,
/// `inputs` (the length unit) for a length driver; exactly the one the driver takes, finite.
fn sweep_inputs(
    mech: &centrode::Mechanism,
    phi_deg: Option<&Bound<'_, PyAny>>,
    inputs: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<f64>> {
    let length = mech.input_kind().is_length();
    let (values, name) = match (phi_deg, inputs, length) {
        (Some(v), None, false) => (v, "phi_deg"),
        (None, Some(v), true) => (v, "inputs"),
        (_, Some(_), false) => {
            return Err(err(
                "inputs: the driver turns; give its inputs as phi_deg, in degrees",
            ))
        }
        (Some(_), _, true) => {
            return Err(err(
                "phi_deg: the driver is a length (an actuator or a slide's travel); give its inputs as inputs=, in the length unit",
            ))
        }
        (None, None, false) => return Err(err("phi_deg: give the inputs, in degrees")),
        (None, None, true) => return Err(err("inputs: give the inputs, in the length unit")),
    };
    let v = float_vector(values, name)?;
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(err(format!("{name}: every input must be finite, got {x}")));
    }
    Ok(if length {
        v
    } else {
        v.iter().map(|d| d.to_radians()).collect()
    })
}

/// The analysis as a dict of arrays: phi_deg (n,) (input for a length driver), positions, velocities and accelerations
/// (n, points, 2; NaN where not available), residual (n,), assembled, other_mode and has_velocity
/// (n,) booleans, centres (n, centres, 2: +-inf along the direction of a centre at infinity, NaN
/// where undefined) and centre_names.
fn analysis_dict<'py>(
    py: Python<'py>,
    mech: &centrode::Mechanism,
    request: &AnalysisRequest,
    a: &centrode::analysis::Analysis,
) -> PyResult<Bound<'py, PyDict>> {
    let s = &a.sweep;
    let (n, np) = (s.len(), mech.points.len());
    let d = PyDict::new(py);
    let with_nan = |v: &[f64], ok: &[bool]| -> Vec<f64> {
        v.chunks(2 * np)
            .zip(ok)
            .flat_map(|(row, &k)| row.iter().map(move |&x| if k { x } else { f64::NAN }))
            .collect()
    };
    let shape = [n, np, 2];
    let kind = mech.input_kind();
    d.set_item(
        if kind.is_length() { "input" } else { "phi_deg" },
        s.phi
            .iter()
            .map(|p| centrode::analysis::shown_input(kind, *p))
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("positions", s.x.clone().into_pyarray(py).reshape(shape)?)?;
    d.set_item(
        "velocities",
        with_nan(&s.xdot, &s.has_velocity)
            .into_pyarray(py)
            .reshape(shape)?,
    )?;
    if request.accelerations {
        d.set_item(
            "accelerations",
            with_nan(&a.xddot, &a.has_acceleration)
                .into_pyarray(py)
                .reshape(shape)?,
        )?;
    }
    d.set_item("residual", s.residual.clone().into_pyarray(py))?;
    d.set_item("assembled", s.assembled.clone().into_pyarray(py))?;
    d.set_item("has_velocity", s.has_velocity.clone().into_pyarray(py))?;
    let other: Vec<bool> = (0..n)
        .map(|k| centrode::analysis::in_other_mode(mech, s.assembled[k], s.residual[k]))
        .collect();
    d.set_item("other_mode", other.into_pyarray(py))?;
    let nc = a.pairs.len();
    let mut c = Vec::with_capacity(n * nc * 2);
    for k in 0..n {
        for icr in a.centres_at(k) {
            match *icr {
                Icr::Finite(p) => c.extend([p.x, p.y]),
                Icr::AtInfinity { direction } => c.extend([
                    f64::INFINITY.copysign(direction.x),
                    f64::INFINITY.copysign(direction.y),
                ]),
                Icr::Undefined => c.extend([f64::NAN, f64::NAN]),
            }
        }
    }
    let c: Bound<'py, PyArray3<f64>> = c.into_pyarray(py).reshape([n, nc, 2])?;
    d.set_item("centres", c)?;
    // Centres at infinity as a mask and unit directions (NaN where the centre is finite or
    // undefined): the direction is what `centres` cannot hold in its +-inf entries.
    let mut at_infinity = Vec::with_capacity(n * nc);
    let mut directions = Vec::with_capacity(n * nc * 2);
    for k in 0..n {
        for icr in a.centres_at(k) {
            match *icr {
                Icr::AtInfinity { direction } => {
                    at_infinity.push(true);
                    directions.extend([direction.x, direction.y]);
                }
                _ => {
                    at_infinity.push(false);
                    directions.extend([f64::NAN, f64::NAN]);
                }
            }
        }
    }
    d.set_item(
        "centre_at_infinity",
        at_infinity.into_pyarray(py).reshape([n, nc])?,
    )?;
    d.set_item(
        "centre_directions",
        directions.into_pyarray(py).reshape([n, nc, 2])?,
    )?;
    d.set_item(
        "centre_names",
        a.pairs
            .iter()
            .map(|&(i, j)| {
                format!(
                    "{} relative to {}",
                    mech.bodies[i].name, mech.bodies[j].name
                )
            })
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "point_names",
        mech.points
            .iter()
            .map(|p| p.name.clone())
            .collect::<Vec<_>>(),
    )?;
    Ok(d)
}

self_cell::self_cell!(
    /// A synthesis problem with its evaluator (reusable buffers, no allocation per call).
    struct EvalCell {
        owner: Arc<centrode::synthesis::SynthesisProblem>,
        #[not_covariant]
        dependent: Evaluator,
    }
);

/// A synthesis problem: design vector z, penalized objective F(z), its exact gradient, the
/// residual vector r(z) with |r|^2 = F and its Jacobian, the constraints g(z) <= 0.
#[pyclass(module = "centrode._centrode", frozen)]
struct SynthesisProblem {
    /// The problem file it comes from; None for a problem built in code.
    problem: Option<centrode::problem::Problem>,
    /// The keyword arguments of `SynthesisProblem.build` (pickled to build it again).
    built: Option<Py<PyDict>>,
    sp: Arc<centrode::synthesis::SynthesisProblem>,
    eval: Mutex<EvalCell>,
    /// The thread pool of the last batch and its size, kept for the next (starting threads
    /// costs more than a small batch).
    pool: KeptPool,
}

impl SynthesisProblem {
    fn new(
        problem: Option<centrode::problem::Problem>,
        sp: centrode::synthesis::SynthesisProblem,
    ) -> PyResult<SynthesisProblem> {
        let sp = Arc::new(sp);
        let eval = EvalCell::new(sp.clone(), |p| Evaluator::new(p));
        Ok(SynthesisProblem {
            problem,
            built: None,
            sp,
            eval: Mutex::new(eval),
            pool: KeptPool::default(),
        })
    }

    fn design(&self, z: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let z = float_vector(z, "z")?;
        if z.len() != self.sp.n() {
            return Err(err(format!(
                "z has {} values; the design vector has {} ({})",
                z.len(),
                self.sp.n(),
                self.sp
                    .variables()
                    .iter()
                    .map(|v| v.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        if let Some(v) = z.iter().find(|v| !v.is_finite()) {
            return Err(err(format!("z: every value must be finite, got {v}")));
        }
        Ok(z)
    }

    /// r(z) and, if `jacobian`, dr/dz (row-major; empty otherwise).
    fn residuals_of(&self, z: &[f64], jacobian: bool) -> (Vec<f64>, Vec<f64>) {
        self.with_eval(|ev| {
            let m = ev.n_penalized_residuals();
            let mut r = vec![0.0; m];
            let mut j = if jacobian {
                vec![0.0; m * z.len()]
            } else {
                Vec::new()
            };
            ev.penalized_residuals(z, &mut r, jacobian.then_some(&mut j[..]));
            (r, j)
        })
    }

    /// g(z) and dg/dz (row-major).
    fn constraints_of(&self, z: &[f64]) -> (Vec<f64>, Vec<f64>) {
        self.with_eval(|ev| {
            let m = ev.n_constraints();
            let (mut g, mut j) = (vec![0.0; m], vec![0.0; m * z.len()]);
            ev.constraints(z, &mut g, &mut j);
            (g, j)
        })
    }

    fn pool(&self, threads: usize) -> PyResult<Arc<rayon::ThreadPool>> {
        self.pool.get(threads)
    }

    fn with_eval<R>(&self, f: impl FnOnce(&mut Evaluator<'_>) -> R) -> R {
        let mut cell = self.eval.lock().unwrap_or_else(|p| p.into_inner());
        cell.with_dependent_mut(|_, ev| f(ev))
    }
}

#[pymethods]
impl SynthesisProblem {
    /// The targets of the file, in its order: one dict each with `name`, `kind` ("icr",
    /// "path", "pose", "angle") and what it follows (`body`, `relative_to`, `frame`; `point`;
    /// `segment`), `weight`, `points` (n, 2; the file's length unit; (0, 2) for an angle
    /// target), `angles_deg` (pose and angle targets), `timing` ("prescribed", "offset",
    /// "free", "nearest") and `inputs_deg` (degrees: the prescribed inputs, those less the
    /// offset for offset timing, the grid for nearest; None for free timing, whose inputs are
    /// design variables), from the initial pose unless `absolute_inputs` (driver angles).
    #[getter]
    fn targets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyList>> {
        use centrode::synthesis::model::{Follows, InputModel};
        let m = self.sp.mechanism();
        let body = |b: usize| m.bodies[b].name.clone();
        let point = |p: usize| m.points[p].name.clone();
        let list = pyo3::types::PyList::empty(py);
        for t in self.sp.targets().iter().filter(|t| !t.assembly_only) {
            let d = PyDict::new(py);
            d.set_item("name", &t.name)?;
            match t.follows {
                Follows::Icr {
                    body: b,
                    relative_to,
                    frame,
                } => {
                    d.set_item("kind", "icr")?;
                    d.set_item("body", body(b))?;
                    d.set_item("relative_to", body(relative_to))?;
                    d.set_item("frame", frame.map(body))?;
                }
                Follows::Path { point: p } => {
                    d.set_item("kind", "path")?;
                    d.set_item("point", point(p))?;
                }
                Follows::Pose { point: p, a, b, .. } => {
                    d.set_item("kind", "pose")?;
                    d.set_item("point", point(p))?;
                    d.set_item("segment", [point(a), point(b)])?;
                }
                Follows::Angle { a, b, .. } => {
                    d.set_item("kind", "angle")?;
                    d.set_item("segment", [point(a), point(b)])?;
                }
            }
            d.set_item("weight", t.weight)?;
            let xy: Vec<f64> = if t.follows.has_position() {
                t.points.iter().flat_map(|p| [p.x, p.y]).collect()
            } else {
                Vec::new()
            };
            let n = xy.len() / 2;
            d.set_item("points", xy.into_pyarray(py).reshape([n, 2])?)?;
            if t.follows.has_angle() {
                let a: Vec<f64> = t
                    .angles
                    .iter()
                    .map(|&a| centrode::analysis::input_degrees(a))
                    .collect();
                d.set_item("angles_deg", a.into_pyarray(py))?;
            }
            let degrees = |v: &[f64]| {
                v.iter()
                    .map(|&p| centrode::analysis::input_degrees(p))
                    .collect::<Vec<_>>()
                    .into_pyarray(py)
                    .into_any()
            };
            let (timing, inputs) = match &t.inputs {
                InputModel::Prescribed { base } => ("prescribed", Some(degrees(base))),
                InputModel::Offset { base, .. } => ("offset", Some(degrees(base))),
                InputModel::Free { .. } => ("free", None),
                InputModel::Nearest { grid } => ("nearest", Some(degrees(grid))),
                InputModel::Between { .. } => continue,
            };
            d.set_item("timing", timing)?;
            d.set_item("inputs_deg", inputs)?;
            // Inputs that are driver angles (phi = input - the initial driver angle).
            d.set_item("absolute_inputs", t.absolute)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The mechanism of design z: the problem's mechanism with the initial coordinates x0(z)
    /// (an error where two points of one body coincide or a coordinate is not finite).
    fn mechanism(&self, z: &Bound<'_, PyAny>) -> PyResult<Mechanism> {
        let z = self.design(z)?;
        let mut m = self.sp.mechanism().clone();
        let mut x0 = m.initial_coordinates();
        self.sp.initial_coordinates(&z, &mut x0);
        centrode::analysis::check_design(&m, &x0).map_err(|e| err(format!("z: {e}")))?;
        m.set_initial_coordinates(&x0);
        Ok(Mechanism::wrap(m))
    }

    /// Design z evaluated target by target: a dict with `objective` (F(z)) and `targets`, one
    /// dict per target of the file, in its order, of arrays over its points: `input_deg` (the input where the point is
    /// matched, degrees from the initial pose), `target` and `achieved` (points, 2; NaN where
    /// there is none: an angle target, a pose not assembled or a centre at infinity),
    /// `error` (distance, NaN where none), `assembled` (bool), and `target_angle_deg`,
    /// `achieved_angle_deg`, `angle_error_deg` (NaN for targets without an angle).
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        z: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let z = self.design(z)?;
        let (f, rows) = py.detach(|| self.with_eval(|ev| ev.report(&z)));
        let out = PyDict::new(py);
        out.set_item("objective", f)?;
        let targets = pyo3::types::PyList::empty(py);
        let nan = f64::NAN;
        // The problem's own assembly checks (`assemble_over`, the motion between targets) are
        // targets without points: not shown.
        for (t, target) in rows.into_iter().zip(self.sp.targets()) {
            if target.assembly_only {
                continue;
            }
            let n = t.len();
            let d = PyDict::new(py);
            let deg = |v: Option<f64>| v.map_or(nan, f64::to_degrees);
            d.set_item(
                "input_deg",
                t.iter()
                    .map(|r| centrode::analysis::input_degrees(r.phi))
                    .collect::<Vec<_>>()
                    .into_pyarray(py),
            )?;
            let points = |f: &dyn Fn(&centrode::synthesis::PointResult) -> Option<[f64; 2]>| {
                t.iter()
                    .flat_map(|r| f(r).unwrap_or([nan, nan]))
                    .collect::<Vec<_>>()
            };
            d.set_item(
                "target",
                points(&|r| r.has_position.then(|| [r.target.x, r.target.y]))
                    .into_pyarray(py)
                    .reshape([n, 2])?,
            )?;
            d.set_item(
                "achieved",
                points(&|r| r.achieved.map(|p| [p.x, p.y]))
                    .into_pyarray(py)
                    .reshape([n, 2])?,
            )?;
            let column = |f: &dyn Fn(&centrode::synthesis::PointResult) -> f64| {
                t.iter().map(f).collect::<Vec<_>>().into_pyarray(py)
            };
            d.set_item("error", column(&|r| r.error.unwrap_or(nan)))?;
            d.set_item(
                "assembled",
                t.iter()
                    .map(|r| r.assembled)
                    .collect::<Vec<_>>()
                    .into_pyarray(py),
            )?;
            d.set_item("target_angle_deg", column(&|r| deg(r.target_angle)))?;
            d.set_item("achieved_angle_deg", column(&|r| deg(r.achieved_angle)))?;
            d.set_item("angle_error_deg", column(&|r| deg(r.angle_error)))?;
            targets.append(d)?;
        }
        out.set_item("targets", targets)?;
        Ok(out)
    }

    /// Pickled as its problem file's text and path, or as the arguments it was built from.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        match (&self.problem, &self.built) {
            (Some(problem), _) => Ok((
                py.get_type::<Problem>().getattr("synthesis")?,
                (Problem {
                    inner: problem.clone(),
                },)
                    .into_bound_py_any(py)?,
            )),
            (None, Some(kwargs)) => Ok((
                py.get_type::<SynthesisProblem>().getattr("_build_from")?,
                (kwargs.clone_ref(py),).into_bound_py_any(py)?,
            )),
            (None, None) => Err(err("this synthesis problem cannot be pickled")),
        }
    }

    /// `SynthesisProblem.build(**kwargs)` (for pickle).
    #[staticmethod]
    fn _build_from(kwargs: &Bound<'_, PyDict>) -> PyResult<SynthesisProblem> {
        let mech = kwargs
            .get_item("mechanism")?
            .ok_or_else(|| err("mechanism: missing"))?;
        let mech = mech
            .cast::<Mechanism>()
            .map_err(|_| err("mechanism: not a Mechanism"))?;
        let rest = kwargs.copy()?;
        rest.del_item("mechanism")?;
        build_synthesis(&mech.get().inner, &rest, kwargs)
    }

    /// A synthesis problem built in code, without a problem file: `mechanism` (a
    /// :class:`Mechanism`), `free` (the points whose coordinates are design variables),
    /// `bounds` ((lower, upper) for every free coordinate), `targets` (a list of dicts, see
    /// docs/python.md) and the settings a file's `[synthesis]` takes (`title`, `units`,
    /// `bounds_for`, `penalty_weight`, `constraint_weight`, `far_distance`, `tolerance`,
    /// `length_scale`, `min_link_length`, `max_link_length`, `min_separation`,
    /// `min_ternary_angle_deg`, `singular_margin`, `assemble_over`, `motion_step_deg`,
    /// `pivot_region`, `transmission_angle_deg`), validated as a file is.
    #[staticmethod]
    #[pyo3(signature = (mechanism, free, bounds, targets, **settings))]
    fn build(
        py: Python<'_>,
        mechanism: &Bound<'_, Mechanism>,
        free: &Bound<'_, PyAny>,
        bounds: &Bound<'_, PyAny>,
        targets: &Bound<'_, PyAny>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<SynthesisProblem> {
        let kwargs = match settings {
            Some(s) => s.copy()?,
            None => PyDict::new(py),
        };
        kwargs.set_item("free", free)?;
        kwargs.set_item("bounds", bounds)?;
        kwargs.set_item("targets", targets)?;
        let all = kwargs.copy()?;
        all.set_item("mechanism", mechanism)?;
        build_synthesis(&mechanism.get().inner, &kwargs, &all)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let origin = match &self.problem {
            Some(p) => p.path.display().to_string(),
            None => "<built in code>".to_string(),
        };
        Ok(format!(
            "SynthesisProblem({}, variables={}, constraints={})",
            py_repr(py, origin)?,
            self.sp.n(),
            self.constraint_names().len()
        ))
    }

    /// The design variables' names, in z order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.sp.variables().iter().map(|v| v.name.clone()).collect()
    }

    /// Lower and upper bounds of z.
    #[getter]
    fn bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (lo, hi) = self.sp.bounds();
        (lo.into_pyarray(py), hi.into_pyarray(py))
    }

    /// The file's design.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.sp.initial_design().into_pyarray(py)
    }

    /// The names of the constraints g(z) <= 0, in order.
    #[getter]
    fn constraint_names(&self) -> Vec<String> {
        self.sp.constraint_names()
    }

    /// `n` designs around the file's: each variable moved by up to `share` of its range,
    /// uniformly (ChaCha8 seeded by `seed`), clamped to the bounds; shape (n, variables).
    #[pyo3(signature = (n, share = 0.02, seed = 1))]
    fn perturbed_designs<'py>(
        &self,
        py: Python<'py>,
        n: usize,
        share: f64,
        seed: u64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if !(share.is_finite() && share >= 0.0) {
            return Err(err(format!(
                "share must be finite and non-negative, got {share}"
            )));
        }
        let d = self.sp.perturbed_designs(n, share, seed);
        rows(py, &d.concat(), self.sp.n())
    }

    /// F(z): the penalized objective every optimizer ranks by.
    fn objective(&self, py: Python<'_>, z: &Bound<'_, PyAny>) -> PyResult<f64> {
        let z = &self.design(z)?;
        // A call of microseconds keeps the GIL (releasing it would cost a good part of that).
        let _ = py;
        Ok(self.with_eval(|ev| ev.objective(z)))
    }

    /// The exact gradient dF/dz.
    fn gradient<'py>(
        &self,
        py: Python<'py>,
        z: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let z = &self.design(z)?;
        let mut g = vec![0.0; z.len()];
        self.with_eval(|ev| ev.objective_and_gradient(z, &mut g));
        Ok(g.into_pyarray(py))
    }

    /// F(z) and its gradient in one evaluation.
    fn objective_and_gradient<'py>(
        &self,
        py: Python<'py>,
        z: &Bound<'py, PyAny>,
    ) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
        let z = &self.design(z)?;
        let mut g = vec![0.0; z.len()];
        let f = self.with_eval(|ev| ev.objective_and_gradient(z, &mut g));
        Ok((f, g.into_pyarray(py)))
    }

    /// The residual vector r(z), |r|^2 = F(z).
    fn residuals<'py>(
        &self,
        py: Python<'py>,
        z: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let z = &self.design(z)?;
        let (r, _) = py.detach(|| self.residuals_of(z, false));
        Ok(r.into_pyarray(py))
    }

    /// What each entry of `residuals(z)` measures, as a dict of arrays in r's order:
    /// `target`, `point`, `input` (0-based indices; -1 where none: geometric constraints have
    /// no target, a swept input's entries no point, a point matched to its nearest sample no
    /// fixed input), `kind` (`x`, `y`: sqrt(w) times the error along the axis, the file's
    /// length unit; `angle`: sqrt(w) l times the angle error in radians; `assembly`: a swept
    /// input's assembly penalty; `pose_condition`, `geometric`: sqrt(rho) max(0, g)) and
    /// `name` (the condition's or constraint's name; empty for the others). A centre's x and
    /// y are the bounded error, within a share (d / R)^2 / 2 of sqrt(w) times the distance d
    /// (R the far distance); where the design does not assemble, a point's first entry
    /// carries the assembly penalty.
    fn residual_layout<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        use centrode::synthesis::ResidualKind;
        let layout = self.sp.residual_layout(true);
        let index = |f: &dyn Fn(&centrode::synthesis::ResidualEntry) -> Option<usize>| {
            layout
                .iter()
                .map(|e| f(e).map_or(-1, |v| v as i64))
                .collect::<Vec<i64>>()
        };
        let d = PyDict::new(py);
        d.set_item("target", index(&|e| e.target).into_pyarray(py))?;
        d.set_item("point", index(&|e| e.point).into_pyarray(py))?;
        d.set_item("input", index(&|e| e.input).into_pyarray(py))?;
        let (kinds, names): (Vec<&str>, Vec<String>) = layout
            .iter()
            .map(|e| match &e.kind {
                ResidualKind::X => ("x", String::new()),
                ResidualKind::Y => ("y", String::new()),
                ResidualKind::Angle => ("angle", String::new()),
                ResidualKind::Assembly => ("assembly", String::new()),
                ResidualKind::PoseCondition(n) => ("pose_condition", n.clone()),
                ResidualKind::Geometric(n) => ("geometric", n.clone()),
            })
            .unzip();
        d.set_item("kind", kinds)?;
        d.set_item("name", names)?;
        Ok(d)
    }

    /// The Jacobian dr/dz, shape (residuals, variables).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        z: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let z = &self.design(z)?;
        let (_, j) = py.detach(|| self.residuals_of(z, true));
        rows(py, &j, z.len())
    }

    /// The constraint values g(z) (feasible where every one is <= 0).
    fn constraints<'py>(
        &self,
        py: Python<'py>,
        z: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let z = &self.design(z)?;
        let (g, _) = py.detach(|| self.constraints_of(z));
        Ok(g.into_pyarray(py))
    }

    /// The constraints' Jacobian dg/dz, shape (constraints, variables).
    fn constraint_jacobian<'py>(
        &self,
        py: Python<'py>,
        z: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let z = &self.design(z)?;
        let (_, j) = py.detach(|| self.constraints_of(z));
        rows(py, &j, z.len())
    }

    /// F for every row of the 2-D array `candidates`, in parallel on `threads` threads (0:
    /// one per core) with the GIL released; each value depends on its row only, so the result
    /// is the same for any thread count.
    #[pyo3(signature = (candidates, threads = None))]
    fn objectives<'py>(
        &self,
        py: Python<'py>,
        candidates: &Bound<'py, PyAny>,
        threads: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let threads = threads_of(threads)?;
        let n = self.sp.n();
        let (values, _) = float_rows(candidates, "candidates", n)?;
        let rows: Vec<Vec<f64>> = values.chunks(n.max(1)).map(<[f64]>::to_vec).collect();
        if rows.iter().flatten().any(|v| !v.is_finite()) {
            return Err(err("candidates: every value must be finite"));
        }
        let sp = self.sp.clone();
        let pool = self.pool(threads)?;
        let f = interruptible(py, &pool, move |stop| {
            centrode::synthesis::objectives_until(&sp, &rows, stop).ok_or(())
        })?;
        Ok(f.into_pyarray(py))
    }

    /// Runs an optimizer (see :func:`centrode.synthesize`).
    #[pyo3(signature = (optimizer = "auto", seed = None, budget = None, seconds = None, threads = None, callback = None))]
    #[allow(clippy::too_many_arguments)]
    fn synthesize(
        &self,
        py: Python<'_>,
        optimizer: &str,
        seed: Option<&Bound<'_, PyAny>>,
        budget: Option<&Bound<'_, PyAny>>,
        seconds: Option<f64>,
        threads: Option<&Bound<'_, PyAny>>,
        callback: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<SynthesisResult> {
        let seed = seed_of(py, seed)?;
        let budget = match budget {
            Some(b) if !b.is_none() => Some(count(b, "budget")?),
            _ => None,
        };
        let threads = threads_of(threads)?;
        let method = Method::parse(optimizer.trim()).ok_or_else(|| {
            err(format!(
                "optimizer: unknown optimizer \"{optimizer}\" (choose one of {})",
                Method::names()
            ))
        })?;
        let run_budget = Budget::new(method, budget, seconds).map_err(|e| match e {
            BudgetError::NoEvaluations => err(format!("budget: {e}")),
            BudgetError::Seconds(_) => err(format!("seconds: {e}")),
        })?;
        let mut settings = match &self.problem {
            Some(p) => p.optimizer_settings().map_err(err)?,
            None => centrode::optim::Settings::default(),
        };
        settings.seed = seed;
        let interrupt = Arc::new(AtomicBool::new(false));
        let opts = SynthOptions {
            method,
            settings,
            threads,
            budget: run_budget.with_interrupt(interrupt.clone()),
        };
        // The run goes on in its own thread without the GIL; this thread checks for Ctrl-C
        // (Python's signal handlers run here) and turns it into the interrupt flag.
        // Progress (evaluations, best objective) as the run reports it, handed to `callback`
        // from this thread (which holds the GIL between its waits).
        let progress = Arc::new(Mutex::new((0u64, f64::INFINITY)));
        let sp = self.sp.clone();
        let run_opts = opts.clone();
        let latest = progress.clone();
        let handle = std::thread::spawn(move || {
            let report = move |e: u64, f: f64| {
                *latest.lock().unwrap_or_else(|p| p.into_inner()) = (e, f);
            };
            centrode::synthesis::synthesize(&sp, &run_opts, Some(&report))
        });
        let mut interrupted = false;
        let mut raised: Option<PyErr> = None;
        let mut seen = (0u64, f64::INFINITY);
        while !handle.is_finished() {
            py.detach(|| std::thread::sleep(Duration::from_millis(20)));
            if py.check_signals().is_err() {
                interrupt.store(true, Ordering::Relaxed);
                interrupted = true;
            }
            let now = *progress.lock().unwrap_or_else(|p| p.into_inner());
            if let (Some(cb), false) = (callback, interrupt.load(Ordering::Relaxed)) {
                if now.0 != seen.0 {
                    seen = now;
                    if let Err(e) = cb.call1((now.0, now.1)) {
                        // StopIteration ends the run with its result (scipy's convention);
                        // any other exception is raised once the run has stopped.
                        interrupt.store(true, Ordering::Relaxed);
                        if !e.is_instance_of::<pyo3::exceptions::PyStopIteration>(py) {
                            raised = Some(e);
                        }
                    }
                }
            }
        }
        if let Some(e) = raised {
            let _ = handle.join();
            return Err(e);
        }
        let result = handle
            .join()
            .map_err(|_| err("the optimizer stopped unexpectedly"))?
            .map_err(err)?;
        if interrupted {
            return Err(PyKeyboardInterrupt::new_err(format!(
                "synthesis interrupted after {} evaluations (best objective {:e})",
                result.evaluations, result.best_f
            )));
        }
        let path = match &self.problem {
            Some(p) => p.path.display().to_string(),
            None => "<built in code>".to_string(),
        };
        let rep = report(&path, &self.sp, &result, &opts);
        let toml = match &self.problem {
            Some(p) => Some(p.with_design(&self.sp, &result.best_z, &rep).map_err(err)?),
            None => None,
        };
        // The design as a mechanism (what `mechanism()` gives where there is no best.toml).
        let mut design = self.sp.mechanism().clone();
        let mut x0 = design.initial_coordinates();
        self.sp.initial_coordinates(&result.best_z, &mut x0);
        design.set_initial_coordinates(&x0);
        let json = serde_json::to_string(&rep).map_err(err)?;
        let success = result.feasible
            && (result.stop.converged()
                || matches!(
                    result.stop,
                    centrode::optim::StopReason::Confident
                        | centrode::optim::StopReason::TargetReached
                ));
        Ok(SynthesisResult {
            design: result.best_z.clone(),
            in_units: rep.design.values().copied().collect(),
            names: self.names(),
            objective: result.best_f,
            nfev: result.evaluations,
            njev: result.gradient_evaluations,
            success,
            message: centrode::synthesis::report::stop_text(result.stop).to_string(),
            seed,
            rms_error: rep.rms_error,
            feasible: rep.feasible,
            summary: centrode::synthesis::report::summary_lines(&rep),
            report_json: json,
            toml,
            design_mech: mech_state(&design),
        })
    }
}

/// `SynthesisProblem.build`: the builder of the library, given the keyword arguments `kwargs`
/// (`free`, `bounds`, `targets` and the settings); `all` (the same with the mechanism) is kept
/// for pickling.
fn build_synthesis(
    mech: &centrode::Mechanism,
    kwargs: &Bound<'_, PyDict>,
    all: &Bound<'_, PyDict>,
) -> PyResult<SynthesisProblem> {
    use centrode::synthesis::builder::{TargetRequest, Timing};
    let get = |key: &str| kwargs.get_item(key);
    let number = |v: &Bound<'_, PyAny>, key: &str| -> PyResult<f64> {
        v.extract::<f64>()
            .map_err(|_| err(format!("{key}: expected a number, got {v}")))
    };
    let pair = |v: &Bound<'_, PyAny>, key: &str| -> PyResult<[f64; 2]> {
        let values = float_vector(v, key)?;
        <[f64; 2]>::try_from(values)
            .map_err(|_| err(format!("{key}: expected two numbers (lower, upper)")))
    };
    let free: Vec<String> = get("free")?
        .ok_or_else(|| err("free: missing"))?
        .extract()
        .map_err(|_| err("free: expected a list of point names"))?;
    let [lo, hi] = pair(
        &get("bounds")?.ok_or_else(|| err("bounds: missing"))?,
        "bounds",
    )?;
    let mut b = centrode::synthesis::SynthesisProblem::builder(mech.clone())
        .free(free)
        .bounds(lo, hi);
    const SETTINGS: [&str; 17] = [
        "title",
        "units",
        "bounds_for",
        "penalty_weight",
        "constraint_weight",
        "far_distance",
        "tolerance",
        "length_scale",
        "min_link_length",
        "max_link_length",
        "min_separation",
        "min_ternary_angle_deg",
        "singular_margin",
        "assemble_over",
        "motion_step_deg",
        "pivot_region",
        "transmission_angle_deg",
    ];
    for (key, value) in kwargs.iter() {
        let key: String = key.extract()?;
        let k = key.as_str();
        if ["free", "bounds", "targets"].contains(&k) {
            continue;
        }
        b = match k {
            "title" => b.title(value.extract::<String>()?),
            "units" => b.length_unit(value.extract::<String>()?),
            "bounds_for" => {
                let d = value
                    .cast::<PyDict>()
                    .map_err(|_| err("bounds_for: expected a dict of name -> (lower, upper)"))?;
                let mut b = b;
                for (name, v) in d.iter() {
                    let name: String = name.extract()?;
                    let [l, u] = pair(&v, &format!("bounds_for[{name}]"))?;
                    b = b.bounds_for(name, l, u);
                }
                b
            }
            "penalty_weight" => b.penalty_weight(number(&value, k)?),
            "constraint_weight" => b.constraint_weight(number(&value, k)?),
            "far_distance" => b.far_distance(number(&value, k)?),
            "tolerance" => b.tolerance(number(&value, k)?),
            "length_scale" => b.length_scale(number(&value, k)?),
            "min_link_length" => b.min_link_length(number(&value, k)?),
            "max_link_length" => b.max_link_length(number(&value, k)?),
            "min_separation" => b.min_separation(number(&value, k)?),
            "min_ternary_angle_deg" => b.min_ternary_angle_deg(number(&value, k)?),
            "singular_margin" => b.singular_margin(number(&value, k)?),
            "motion_step_deg" => b.motion_step_deg(number(&value, k)?),
            "assemble_over" => {
                let [f, t] = pair(&value, k)?;
                b.assemble_over(f, t)
            }
            "transmission_angle_deg" => {
                let [mn, mx] = pair(&value, k)?;
                b.transmission_angle_deg(mn, mx)
            }
            "pivot_region" => {
                let (values, shape) = float_array(&value, k)?;
                if shape != [2, 2] {
                    return Err(err(
                        "pivot_region: expected ((x_min, x_max), (y_min, y_max))",
                    ));
                }
                b.pivot_region([values[0], values[1]], [values[2], values[3]])
            }
            _ => {
                return Err(err(format!(
                    "unknown setting `{key}` (expected one of {})",
                    SETTINGS.join(", ")
                )))
            }
        };
    }
    let targets = get("targets")?.ok_or_else(|| err("targets: missing"))?;
    for (t, entry) in targets.try_iter()?.enumerate() {
        let entry = entry?;
        let d = entry
            .cast::<PyDict>()
            .map_err(|_| err(format!("targets[{t}]: expected a dict")))?;
        let name = |key: &str| -> PyResult<Option<String>> {
            d.get_item(key)?
                .map(|v| v.extract::<String>())
                .transpose()
                .map_err(|_| err(format!("targets[{t}].{key}: expected a name")))
        };
        let required = |key: &str| -> PyResult<String> {
            name(key)?.ok_or_else(|| err(format!("targets[{t}]: `{key}` is missing")))
        };
        let degrees = |key: &str| -> PyResult<Option<Vec<f64>>> {
            d.get_item(key)?
                .map(|v| float_vector(&v, &format!("targets[{t}].{key}")))
                .transpose()
        };
        let kind = required("kind")?;
        let allowed: &[&str] = match kind.as_str() {
            "icr" => &["body", "relative_to", "frame", "points"],
            "path" => &["point", "points"],
            "pose" => &["point", "segment", "points", "angles_deg", "angle_length"],
            "angle" => &["segment", "angles_deg", "angle_length"],
            other => {
                return Err(err(format!(
                    "targets[{t}].kind: unknown kind \"{other}\" (expected icr, path, pose, angle)"
                )))
            }
        };
        const COMMON: [&str; 9] = [
            "kind",
            "weight",
            "timing",
            "inputs_deg",
            "offset_deg",
            "offset_bounds_deg",
            "first_bounds_deg",
            "max_step_deg",
            "descending",
        ];
        for key in d.keys() {
            let key: String = key.extract()?;
            if !allowed.contains(&key.as_str()) && !COMMON.contains(&key.as_str()) {
                let mut all: Vec<&str> = allowed.to_vec();
                all.extend(COMMON.iter().skip(1));
                return Err(err(format!(
                    "targets[{t}]: unknown key `{key}` for a {kind} target (expected one of {})",
                    all.join(", ")
                )));
            }
        }
        let points = || -> PyResult<Vec<[f64; 2]>> {
            let v = d
                .get_item("points")?
                .ok_or_else(|| err(format!("targets[{t}]: `points` is missing")))?;
            let (values, shape) = float_array(&v, &format!("targets[{t}].points"))?;
            if !matches!(shape[..], [_, 2]) {
                return Err(err(format!(
                    "targets[{t}].points: expected shape (points, 2), got {}",
                    shape_text(&shape)
                )));
            }
            Ok(values.chunks(2).map(|c| [c[0], c[1]]).collect())
        };
        let angles = || -> PyResult<Vec<f64>> {
            degrees("angles_deg")?
                .ok_or_else(|| err(format!("targets[{t}]: `angles_deg` is missing")))
        };
        let inputs = degrees("inputs_deg")?;
        let timing_name = name("timing")?.unwrap_or_else(|| {
            if inputs.is_some() {
                "prescribed"
            } else {
                "free"
            }
            .to_string()
        });
        let bounds_of = |key: &str| -> PyResult<Option<[f64; 2]>> {
            d.get_item(key)?
                .map(|v| pair(&v, &format!("targets[{t}].{key}")))
                .transpose()
        };
        let missing_inputs = || {
            err(format!(
                "targets[{t}]: `{timing_name}` timing needs `inputs_deg`"
            ))
        };
        let timing = match timing_name.as_str() {
            "prescribed" => Timing::Prescribed(inputs.clone().ok_or_else(missing_inputs)?),
            "offset" => Timing::Offset {
                inputs: inputs.clone().ok_or_else(missing_inputs)?,
                offset: d
                    .get_item("offset_deg")?
                    .map(|v| number(&v, "offset_deg"))
                    .transpose()?,
                bounds: bounds_of("offset_bounds_deg")?,
            },
            "free" => Timing::Free {
                inputs: inputs.clone(),
                first_bounds: bounds_of("first_bounds_deg")?,
                max_step: d
                    .get_item("max_step_deg")?
                    .map(|v| number(&v, "max_step_deg"))
                    .transpose()?,
                descending: d
                    .get_item("descending")?
                    .map(|v| v.extract::<bool>())
                    .transpose()?
                    .unwrap_or(false),
            },
            "nearest" => Timing::Nearest(inputs.clone().ok_or_else(missing_inputs)?),
            other => {
                return Err(err(format!(
                    "targets[{t}].timing: unknown timing \"{other}\" (expected prescribed, offset, free, nearest)"
                )))
            }
        };
        let segment = || -> PyResult<[String; 2]> {
            let v = d
                .get_item("segment")?
                .ok_or_else(|| err(format!("targets[{t}]: `segment` is missing")))?;
            let names: Vec<String> = v
                .extract()
                .map_err(|_| err(format!("targets[{t}].segment: expected two point names")))?;
            <[String; 2]>::try_from(names)
                .map_err(|_| err(format!("targets[{t}].segment: expected two point names")))
        };
        let mut request = match kind.as_str() {
            "icr" => {
                let r = TargetRequest::centre(
                    &required("body")?,
                    &required("relative_to")?,
                    points()?,
                    timing,
                );
                match name("frame")? {
                    Some(f) => r.in_frame(&f),
                    None => r,
                }
            }
            "path" => TargetRequest::path(&required("point")?, points()?, timing),
            "pose" => {
                let (p, a) = (points()?, angles()?);
                if p.len() != a.len() {
                    return Err(err(format!(
                        "targets[{t}]: {} points and {} angles",
                        p.len(),
                        a.len()
                    )));
                }
                let [s0, s1] = segment()?;
                let poses: Vec<[f64; 3]> =
                    p.iter().zip(&a).map(|(p, &a)| [p[0], p[1], a]).collect();
                TargetRequest::pose(&required("point")?, [&s0, &s1], poses, timing)
            }
            _ => {
                let [s0, s1] = segment()?;
                TargetRequest::angle([&s0, &s1], angles()?, timing)
            }
        };
        if let Some(w) = d.get_item("weight")? {
            request = request.weight(number(&w, "weight")?);
        }
        if let Some(l) = d.get_item("angle_length")? {
            request = request.angle_length(number(&l, "angle_length")?);
        }
        b = b.target(request);
    }
    let sp = b.build().map_err(err)?;
    let mut out = SynthesisProblem::new(None, sp)?;
    out.built = Some(all.copy()?.unbind());
    Ok(out)
}

/// Everything a [`SynthesisResult`] holds, as Python pickles it.
type ResultState = (
    (Vec<f64>, Vec<f64>, Vec<String>),
    (f64, u64, u64, bool, String, u64),
    (Option<f64>, bool, Vec<String>, String, Option<String>),
    MechState,
);

/// A mechanism as plain data: points (name, x, y, fixed), bodies (name, point names), the
/// driver (its kind, "segment", "relative", "distance" or "slide", and up to two names) and
/// the slides (point, guide points, the prismatic slider's body or "", the travel limits).
type MechState = (
    Vec<(String, f64, f64, bool)>,
    Vec<(String, Vec<String>)>,
    (String, String, String),
    Vec<(String, String, String, String, Option<[f64; 2]>)>,
);

fn mech_state(m: &centrode::Mechanism) -> MechState {
    use centrode::kinematics::mechanism::Driver;
    let points = m
        .points
        .iter()
        .map(|p| (p.name.clone(), p.initial.x, p.initial.y, p.fixed))
        .collect();
    let bodies = m
        .bodies
        .iter()
        .map(|b| {
            let names = b.points.iter().map(|&p| m.points[p].name.clone()).collect();
            (b.name.clone(), names)
        })
        .collect();
    let name = |p: usize| m.points[p].name.clone();
    let driver = match m.driver {
        Driver::Segment { from, to, .. } => ("segment".into(), name(from), name(to)),
        Driver::Relative { body, relative_to } => (
            "relative".into(),
            m.bodies[body].name.clone(),
            m.bodies[relative_to].name.clone(),
        ),
        Driver::Distance { from, to } => ("distance".into(), name(from), name(to)),
        Driver::Travel { slide } => ("slide".into(), name(m.slides[slide].point), String::new()),
    };
    let slides = m
        .slides
        .iter()
        .map(|s| {
            let slider = s
                .slider
                .map(|b| m.bodies[b].name.clone())
                .unwrap_or_default();
            (name(s.point), name(s.on.0), name(s.on.1), slider, s.travel)
        })
        .collect();
    (points, bodies, driver, slides)
}

fn mech_from_state((points, bodies, driver, slides): &MechState) -> PyResult<Mechanism> {
    let mut b = MechanismBuilder::new();
    for (name, x, y, fixed) in points {
        b = b.with_point(name.clone(), *x, *y, *fixed);
    }
    for (name, pts) in bodies {
        b = b.body(name.clone(), pts.clone());
    }
    for (p, a, c, slider, travel) in slides {
        b = if slider.is_empty() {
            b.slide(p.clone(), [a.clone(), c.clone()])
        } else {
            b.prismatic(p.clone(), [a.clone(), c.clone()], Some(slider.as_str()))
        };
        if let Some(t) = travel {
            b = b.travel(p.clone(), *t);
        }
    }
    let (kind, a, c) = driver;
    let driver = match kind.as_str() {
        "segment" => DriverByName::Segment(vec![a.clone(), c.clone()]),
        "relative" => DriverByName::Relative {
            body: a.clone(),
            relative_to: c.clone(),
        },
        "distance" => DriverByName::Distance(vec![a.clone(), c.clone()]),
        "slide" => DriverByName::Slide(a.clone()),
        other => {
            return Err(err(format!(
                "a pickled mechanism with an unknown driver {other:?}"
            )))
        }
    };
    b.driver(driver).build().map(Mechanism::wrap).map_err(err)
}

impl SynthesisResult {
    fn state(&self) -> ResultState {
        (
            (
                self.design.clone(),
                self.in_units.clone(),
                self.names.clone(),
            ),
            (
                self.objective,
                self.nfev,
                self.njev,
                self.success,
                self.message.clone(),
                self.seed,
            ),
            (
                self.rms_error,
                self.feasible,
                self.summary.clone(),
                self.report_json.clone(),
                self.toml.clone(),
            ),
            self.design_mech.clone(),
        )
    }
}

/// The result of a synthesis run.
#[pyclass(module = "centrode._centrode", frozen)]
struct SynthesisResult {
    design: Vec<f64>,
    /// The design in the file's units (inputs in its angle unit), as `report()["design"]`.
    in_units: Vec<f64>,
    names: Vec<String>,
    /// The best design's penalized objective F (also `fun`).
    #[pyo3(get)]
    objective: f64,
    /// Objective evaluations (scipy's name; an evaluation with gradient counts once).
    #[pyo3(get)]
    nfev: u64,
    /// Of which with the gradient (scipy's name).
    #[pyo3(get)]
    njev: u64,
    /// Whether the run ended by a convergence test, `auto`'s evidence or the target, with a
    /// feasible design (scipy's name).
    #[pyo3(get)]
    success: bool,
    /// Why the run stopped, as the command line says it (scipy's name).
    #[pyo3(get)]
    message: String,
    /// The seed the run used (drawn from fresh entropy where `seed=None`).
    #[pyo3(get)]
    seed: u64,
    /// RMS distance between the targets and what the design achieves, in the file's length
    /// unit (None where no target point is reached: none assembles).
    #[pyo3(get)]
    rms_error: Option<f64>,
    /// Whether the design assembles wherever the problem needs it to and holds every
    /// constraint.
    #[pyo3(get)]
    feasible: bool,
    /// The summary the command line prints, line by line.
    #[pyo3(get)]
    summary: Vec<String>,
    report_json: String,
    /// best.toml (None for a problem built in code, which has no file).
    toml: Option<String>,
    /// The design as a mechanism.
    design_mech: MechState,
}

#[pymethods]
impl SynthesisResult {
    /// The best design z.
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.design.clone().into_pyarray(py)
    }

    /// The best design z (scipy's name).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.z(py)
    }

    /// The best design's penalized objective F (scipy's name).
    #[getter]
    fn fun(&self) -> f64 {
        self.objective
    }

    /// The best design by variable name, in the file's units (coordinates in its length unit,
    /// inputs in its angle unit, as `report()["design"]` and `best.toml` give them; `x` is the
    /// solver's vector, inputs in radians).
    #[getter]
    fn design(&self) -> Vec<(String, f64)> {
        self.names
            .iter()
            .cloned()
            .zip(self.in_units.iter().copied())
            .collect()
    }

    /// The report (as `result.json` of the command line), parsed.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.report_json.as_str(),))
    }

    /// The optimized mechanism as a problem file (`best.toml` of the command line).
    fn to_toml(&self) -> PyResult<String> {
        self.toml.clone().ok_or_else(|| {
            err(
                "a problem built in code has no problem file to write best.toml from; \
                 use mechanism() or x",
            )
        })
    }

    /// The optimized mechanism.
    fn mechanism(&self) -> PyResult<Mechanism> {
        match &self.toml {
            Some(toml) => {
                let p =
                    centrode::problem::Problem::parse(Path::new("best.toml"), toml).map_err(err)?;
                p.mechanism().map(Mechanism::wrap).map_err(err)
            }
            None => mech_from_state(&self.design_mech),
        }
    }

    /// Pickled as its fields.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (ResultState,))> {
        Ok((
            py.get_type::<SynthesisResult>().getattr("_restore")?,
            (self.state(),),
        ))
    }

    /// The result from the state `__reduce__` gives (for pickle).
    #[staticmethod]
    fn _restore(state: ResultState) -> SynthesisResult {
        let (
            (design, in_units, names),
            (objective, nfev, njev, success, message, seed),
            (rms_error, feasible, summary, report_json, toml),
            design_mech,
        ) = state;
        SynthesisResult {
            design,
            in_units,
            names,
            objective,
            nfev,
            njev,
            success,
            message,
            seed,
            rms_error,
            feasible,
            summary,
            report_json,
            toml,
            design_mech,
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "SynthesisResult(objective={:e}, rms_error={}, feasible={}, nfev={}, success={}, message='{}')",
            self.objective,
            self.rms_error.map_or("None".to_string(), |r| r.to_string()),
            if self.feasible { "True" } else { "False" },
            self.nfev,
            if self.success { "True" } else { "False" },
            self.message
        )
    }
}

/// Plans the campaign file `file` into the folder `out` (as `centrode campaign plan`);
/// returns the manifest's JSON text.
#[pyfunction]
fn _campaign_plan(file: PathBuf, out: PathBuf) -> PyResult<String> {
    let c = centrode::campaign::Campaign::load(&file).map_err(err)?;
    let m = centrode::campaign::plan(&c, &out).map_err(err)?;
    serde_json::to_string(&m).map_err(err)
}

/// Runs the task `id` of the campaign in `dir` and writes its result (as a shard of
/// `centrode campaign run` does); returns the result's JSON text. Ctrl-C stops it
/// (KeyboardInterrupt; nothing is written).
#[pyfunction]
fn _campaign_run_task(py: Python<'_>, dir: PathBuf, id: String) -> PyResult<String> {
    let m = centrode::campaign::Manifest::load(&dir).map_err(err)?;
    let task = m
        .tasks
        .iter()
        .find(|t| t.id == id)
        .cloned()
        .ok_or_else(|| {
            err(format!(
                "{}: no task {id}",
                dir.join("manifest.json").display()
            ))
        })?;
    let pool = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .map_err(|e| err(format!("threads: {e}")))?,
    );
    let outcome = interruptible(py, &pool, move |flag| {
        match centrode::campaign::run_task(&dir, &m, &task, flag) {
            Ok(Some(r)) => Ok(Ok(r)),
            Ok(None) => Err(()),
            Err(e) => Ok(Err(e.to_string())),
        }
    })?;
    let result = outcome.map_err(err)?;
    serde_json::to_string(&result).map_err(err)
}

/// The compiled core of the centrode package (Rust): problems, mechanisms, their analysis,
/// synthesis problems and optimizers; see the package `centrode` and docs/python.md.
#[pymodule]
fn _centrode(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Problem>()?;
    m.add_class::<Mechanism>()?;
    m.add_class::<SynthesisProblem>()?;
    m.add_class::<SynthesisResult>()?;
    m.add_function(wrap_pyfunction!(_campaign_plan, m)?)?;
    m.add_function(wrap_pyfunction!(_campaign_run_task, m)?)?;
    m.add("CentrodeError", m.py().get_type::<CentrodeError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
