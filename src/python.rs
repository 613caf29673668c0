//! The thin PyO3 binding of the kernel: `wheelrail._core`.
//!
//! Small inputs are copied into owned Rust values, the roughness is read in place, the GIL is
//! released for the run, and the outputs come back as owned numpy arrays. This is the one place
//! that converts kernel errors to Python: input errors become `InputError` (a `ValueError`) with
//! the attributes `parameter` and `reason`, an allocation that fails `MemoryError`, numerical
//! failures `SimulationError` (a `RuntimeError`) with `time`, `step` and, in an ensemble,
//! `realisation`. The attributes are set from the kernel's error fields, never parsed from text.

use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::cache::Slot;
use crate::contact::{Contact, CreepLaw};
use crate::ensemble::{Channel, Ensemble, EnsembleConfig, EnsembleWorkspace, Window, BAND_OUTPUTS};
use crate::error::{try_filled, try_with_capacity, Error};
use crate::integrate::RunOptions;
use crate::model::{Model, Operating, Wheel};
use crate::moving::{MovingModel, RailModes};
use crate::record::{Recording, SERIES};
use crate::stability::stability_limit;
use crate::statistics::Summary;
use crate::synth::Synthesiser;
use crate::tf::TransferFunction;
use crate::track::{Realisation, TrackModel};
use crate::wheel::WheelModes;
use num_complex::Complex64;

pyo3::create_exception!(
    wheelrail,
    InputError,
    pyo3::exceptions::PyValueError,
    "Invalid input. The message is \"parameter: reason\"; the attributes `parameter` (the name, \
     e.g. \"dt\" or \"contact.small_mass\") and `reason` (what is wrong) hold its two parts \
     (None when raised without them)."
);
pyo3::create_exception!(
    wheelrail,
    SimulationError,
    pyo3::exceptions::PyRuntimeError,
    "The simulation failed numerically (for example, the time step is too large). Attributes: \
     `time` (s) and `step` where it diverged, and `realisation` (the index) in an ensemble; \
     None where they do not apply."
);

/// Set `name = value` on the exception object of `err`.
fn with_attrs<'py, V: IntoPyObject<'py> + Clone>(
    py: Python<'py>,
    err: PyErr,
    attrs: &[(&str, V)],
) -> PyErr {
    let value = err.value(py);
    for (name, v) in attrs {
        if let Err(e) = value.setattr(*name, v.clone()) {
            return e;
        }
    }
    err
}

/// An `InputError` with its message "parameter: reason" and both attributes.
fn input_error(py: Python<'_>, parameter: &str, reason: &str) -> PyErr {
    let err = InputError::new_err(format!("{parameter}: {reason}"));
    with_attrs(py, err, &[("parameter", parameter), ("reason", reason)])
}

/// A `SimulationError` with `time`, `step` and `realisation` from the kernel's error.
fn simulation_error(py: Python<'_>, e: &Error, realisation: Option<usize>) -> PyErr {
    let err = SimulationError::new_err(e.to_string());
    let (time, step) = match e.location() {
        Some((t, s)) => (Some(t), Some(s)),
        None => (None, None),
    };
    let value = err.value(py);
    let set = value
        .setattr("time", time)
        .and_then(|_| value.setattr("step", step))
        .and_then(|_| value.setattr("realisation", realisation));
    match set {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// The one conversion of kernel errors: input errors to `InputError` (with `parameter` and
/// `reason`), allocation failures to `MemoryError`, the rest to `SimulationError`.
fn to_py(e: Error) -> PyErr {
    Python::attach(|py| to_py_in(py, &e, None))
}

fn to_py_in(py: Python<'_>, e: &Error, realisation: Option<usize>) -> PyErr {
    if let Error::OutOfMemory { .. } = e {
        return PyMemoryError::new_err(e.to_string());
    }
    match (e.is_input(), e.parameter()) {
        (true, Some(parameter)) => input_error(py, &parameter, &e.reason()),
        (true, None) => InputError::new_err(e.to_string()),
        _ => simulation_error(py, e, realisation),
    }
}

fn input_err(name: &str, reason: impl std::fmt::Display) -> PyErr {
    Python::attach(|py| input_error(py, name, &reason.to_string()))
}

/// The statistics of a run as a dict (the names of `wheelrail.SimulationResult`).
fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("peak_vertical_force", s.peak_vertical_force)?;
    d.set_item("min_vertical_force", s.min_vertical_force)?;
    d.set_item("mean_vertical_force", s.mean_vertical_force)?;
    d.set_item("rms_vertical_force", s.rms_vertical_force)?;
    d.set_item("peak_lateral_force", s.peak_lateral_force)?;
    d.set_item("rms_lateral_force", s.rms_lateral_force)?;
    d.set_item("contact_loss_fraction", s.contact_loss_fraction)?;
    d.set_item("contact_loss_events", s.contact_loss_events)?;
    d.set_item("wheel_lateral_drift", s.wheel_lateral_drift)?;
    d.set_item("samples", s.samples)?;
    Ok(d)
}

/// A copy of `x`, allocated fallibly (`MemoryError`).
fn copy(x: &[f64], what: &str) -> PyResult<Vec<f64>> {
    let mut v = try_with_capacity(x.len(), what).map_err(to_py)?;
    v.extend_from_slice(x);
    Ok(v)
}

/// The parameters of a model as they cross the boundary (plain values).
struct Params {
    track: TrackModel,
    wheel: Wheel,
    contact: Contact,
    op: Operating,
}

impl Params {
    /// From the model dict that `wheelrail.simulation._kernel_args` lays out: `track` (four
    /// (b, a) pairs), `realisation`, `load`, `offset`, `speed`, `lateral`, `wheel`
    /// (M_wx, M_wy), optionally `wheel_modes` (None, or the five lists frequencies (Hz),
    /// damping, modal_mass (kg), vertical, lateral of the modes the contact sees, rotation
    /// already split) and `contact` (a dict of the `Contact` fields).
    fn from_dict(model: &Bound<'_, PyDict>) -> PyResult<Params> {
        fn item<'py, T: FromPyObjectOwned<'py>>(
            model: &Bound<'py, PyDict>,
            name: &str,
        ) -> PyResult<T> {
            model
                .get_item(name)?
                .ok_or_else(|| input_err(name, "missing"))?
                .extract::<T>()
                .map_err(|e| input_err(name, Into::<PyErr>::into(e)))
        }
        let contact = model
            .get_item("contact")?
            .ok_or_else(|| input_err("contact", "missing"))?;
        let contact = contact
            .cast::<PyDict>()
            .map_err(|_| input_err("contact", "expected a dict"))?;
        type ModeLists = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);
        let modes = match model.get_item("wheel_modes")? {
            None => WheelModes::default(),
            Some(m) if m.is_none() => WheelModes::default(),
            Some(m) => {
                let (frequencies, damping, modal_mass, vertical, lateral) = m
                    .extract::<ModeLists>()
                    .map_err(|e| input_err("wheel.modes", Into::<PyErr>::into(e)))?;
                WheelModes {
                    frequencies,
                    damping,
                    modal_mass,
                    vertical,
                    lateral,
                }
            }
        };
        let mut params = Params::new(
            item(model, "track")?,
            &item::<String>(model, "realisation")?,
            item(model, "load")?,
            item(model, "offset")?,
            item(model, "speed")?,
            item(model, "lateral")?,
            item(model, "wheel")?,
            contact,
        )?;
        params.wheel.modes = modes;
        Ok(params)
    }

    #[allow(clippy::too_many_arguments)]
    fn new(
        track: Vec<(Vec<f64>, Vec<f64>)>,
        realisation: &str,
        load: f64,
        offset: f64,
        speed: f64,
        lateral: bool,
        wheel: (f64, f64),
        contact: &Bound<'_, PyDict>,
    ) -> PyResult<Params> {
        let names = ["vertical", "lateral", "cross", "torsional"];
        if track.len() != 4 {
            return Err(input_err(
                "track",
                format!("expected 4 transfer functions, got {}", track.len()),
            ));
        }
        let tfs = track
            .iter()
            .zip(names)
            .map(|((b, a), name)| TransferFunction::new(name, b, a))
            .collect::<Result<Vec<_>, _>>()
            .map_err(to_py)?;
        let realisation = match realisation {
            "modal" => Realisation::Modal,
            "companion" => Realisation::Companion,
            other => {
                return Err(input_err(
                    "track.realisation",
                    format!("expected 'modal' or 'companion', got {other:?}"),
                ))
            }
        };
        let [vertical, lateral_tf, cross, torsional]: [TransferFunction; 4] =
            tfs.try_into().expect("four transfer functions");
        let get = |name: &str| -> PyResult<f64> {
            contact
                .get_item(name)?
                .ok_or_else(|| input_err(&format!("contact.{name}"), "missing"))?
                .extract::<f64>()
                .map_err(|e| input_err(&format!("contact.{name}"), e))
        };
        let creep_law = match contact
            .get_item("creep_law")?
            .ok_or_else(|| input_err("contact.creep_law", "missing"))?
            .extract::<String>()?
            .as_str()
        {
            "simplified" => CreepLaw::Simplified,
            "hertz" => CreepLaw::Hertz,
            other => {
                return Err(input_err(
                    "contact.creep_law",
                    format!("expected 'simplified' or 'hertz', got {other:?}"),
                ))
            }
        };
        Ok(Params {
            track: TrackModel {
                vertical,
                lateral: lateral_tf,
                cross,
                torsional,
                realisation,
            },
            wheel: Wheel {
                vertical_mass: wheel.0,
                lateral_mass: wheel.1,
                modes: WheelModes::default(),
            },
            contact: Contact {
                hertz_constant: get("hertz_constant")?,
                youngs_modulus: get("youngs_modulus")?,
                poisson_ratio: get("poisson_ratio")?,
                head_height: get("head_height")?,
                small_mass: get("small_mass")?,
                lateral_stiffness_ratio: get("lateral_stiffness_ratio")?,
                creep_law,
                creep_coefficient: get("creep_coefficient")?,
                wheel_radius: get("wheel_radius")?,
            },
            op: Operating {
                load,
                offset,
                speed,
                lateral,
            },
        })
    }

    fn model(&self) -> Result<Model, Error> {
        Model::new(&self.track, &self.wheel, &self.contact, &self.op)
    }

    /// Every parameter as bits (lengths before each list, enums by index): two parameter sets
    /// with the same key build the same model, bit for bit (signed zeros and NaN payloads
    /// included, which `==` on f64 would confuse).
    fn key(&self) -> Vec<u64> {
        let mut k = Vec::with_capacity(128);
        let list = |k: &mut Vec<u64>, v: &[f64]| {
            k.push(v.len() as u64);
            k.extend(v.iter().map(|x| x.to_bits()));
        };
        let t = &self.track;
        for tf in [&t.vertical, &t.lateral, &t.cross, &t.torsional] {
            // (the name is in the model's error messages)
            k.push(tf.name.len() as u64);
            k.extend(tf.name.bytes().map(u64::from));
            list(&mut k, &tf.num);
            list(&mut k, &tf.den);
        }
        k.push(t.realisation as u64);
        let w = &self.wheel;
        list(&mut k, &[w.vertical_mass, w.lateral_mass]);
        let m = &w.modes;
        for v in [
            &m.frequencies,
            &m.damping,
            &m.modal_mass,
            &m.vertical,
            &m.lateral,
        ] {
            list(&mut k, v);
        }
        let c = &self.contact;
        list(
            &mut k,
            &[
                c.hertz_constant,
                c.youngs_modulus,
                c.poisson_ratio,
                c.head_height,
                c.small_mass,
                c.lateral_stiffness_ratio,
                c.creep_coefficient,
                c.wheel_radius,
            ],
        );
        k.push(c.creep_law as u64);
        let o = &self.op;
        list(&mut k, &[o.load, o.offset, o.speed]);
        k.push(u64::from(o.lateral));
        k
    }

    /// [`Params::model`], reusing the model of the previous call when the parameters are the
    /// same bits: a loop of `simulate()` calls of one model (the usual study) then skips the
    /// track's realisation, whose eigen-decomposition of the four transfer functions costs
    /// ~0.11 ms (2 % of a paper-case run). A clone of the cached model is exactly the model
    /// `Model::new` builds again (the construction is deterministic).
    fn model_cached(&self) -> Result<Model, Error> {
        static LAST: Slot<(Vec<u64>, Model)> = Slot::new();
        let key = self.key();
        if let Some(m) = LAST.peek(|(k, m)| (*k == key).then(|| m.clone())) {
            return Ok(m);
        }
        let model = self.model()?;
        LAST.put((key, model.clone()));
        Ok(model)
    }
}

/// Run the kernel; returns a dict of numpy arrays, the kept outputs (all, or `outputs`) at every
/// `every`-th sample, and `statistics` (a dict) over the samples `i >= settle` (see
/// `wheelrail.simulate`).
#[pyfunction]
#[pyo3(signature = (roughness, dt, *, model, check_step = true, outputs = None, every = 1, settle = 0))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    roughness: PyReadonlyArray1<'py, f64>,
    dt: f64,
    model: &Bound<'py, PyDict>,
    check_step: bool,
    outputs: Option<Vec<String>>,
    every: usize,
    settle: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let params = Params::from_dict(model)?;
    let rec = match &outputs {
        None => Recording {
            every,
            ..Recording::default()
        },
        Some(names) => Recording::from_names(names, every).map_err(to_py)?,
    };
    if every < 1 {
        return Err(input_err("every", "must be at least 1, got 0"));
    }
    // Read in place (no copy of a long record): the readonly borrow keeps it alive and
    // unaliased by other Rust code while the GIL is released.
    let r: &[f64] = roughness
        .as_slice()
        .map_err(|_| input_err("roughness", "must be a contiguous 1-D array"))?;
    let opts = RunOptions {
        check_step,
        ..RunOptions::default()
    };
    // A full recording returns no statistics: `statistics()` computes them from its series on
    // demand (the same code, the same bits), so a plain simulate() costs what it did.
    let full = rec.is_full();
    let (series, summary) = py
        .detach(move || {
            params.model_cached().and_then(|m| {
                if full {
                    m.simulate(r, dt, &opts).map(|s| (s, None))
                } else {
                    m.record(r, dt, &opts, &rec, settle)
                        .map(|(s, m)| (s, Some(m)))
                }
            })
        })
        .map_err(to_py)?;
    series_dict(py, series, summary, outputs.as_deref())
}

/// The output dict of a run: the kept series as row views of one (rows, n) block (handed to
/// numpy without a copy), `in_contact` if asked for, and `statistics` (None for a full recording).
fn series_dict<'py>(
    py: Python<'py>,
    series: crate::record::Series,
    summary: Option<Summary>,
    outputs: Option<&[String]>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = series.len();
    let (rows, kept, in_contact) = series.into_parts();
    let block = rows.into_pyarray(py).reshape([kept.len(), n])?;
    let out = PyDict::new(py);
    for (row, k) in kept.iter().enumerate() {
        out.set_item(SERIES[*k], block.get_item(row)?)?;
    }
    let wants_contact = outputs.is_none_or(|o| o.iter().any(|s| s == "in_contact"));
    if wants_contact {
        out.set_item("in_contact", in_contact.into_pyarray(py))?;
    }
    match summary {
        Some(s) => out.set_item("statistics", summary_dict(py, &s)?)?,
        None => out.set_item("statistics", py.None())?,
    }
    Ok(out)
}

/// The rail modes of a discrete track from the dict `wheelrail.moving` lays out: `lam_re`,
/// `lam_im`, `weight`, `shapes_re`, `shapes_im` ((n_nodes, 2, m) flattened in C order),
/// `node_x`, `element_phi` and optionally `residual` ((n_el, 4, 4) flattened, or None) and
/// `local` ((n_el, 7) flattened, or None).
fn rail_modes(modes: &Bound<'_, PyDict>) -> PyResult<RailModes> {
    // float64 numpy arrays, copied once (a memcpy, not a sequence walk: the shapes of the
    // recommended mode set are ~1e6 numbers).
    let get = |name: &str| -> PyResult<Option<Vec<f64>>> {
        let what = format!("track.modes.{name}");
        match modes.get_item(name)? {
            None => Err(input_err(&what, "missing")),
            Some(v) if v.is_none() => Ok(None),
            Some(v) => {
                let a = v
                    .extract::<PyReadonlyArray1<'_, f64>>()
                    .map_err(|_| input_err(&what, "expected a 1-D float64 array"))?;
                let sl = a
                    .as_slice()
                    .map_err(|_| input_err(&what, "must be a contiguous 1-D array"))?;
                Ok(Some(copy(sl, &what)?))
            }
        }
    };
    let need = |name: &str| -> PyResult<Vec<f64>> {
        get(name)?.ok_or_else(|| input_err(&format!("track.modes.{name}"), "missing"))
    };
    let complex = |re: Vec<f64>, im: Vec<f64>, name: &str| -> PyResult<Vec<Complex64>> {
        if re.len() != im.len() {
            return Err(input_err(
                &format!("track.modes.{name}"),
                "real and imaginary parts differ in length",
            ));
        }
        Ok(re
            .iter()
            .zip(&im)
            .map(|(a, b)| Complex64::new(*a, *b))
            .collect())
    };
    let residual = match get("residual")? {
        None => Vec::new(),
        Some(flat) => {
            if flat.len() % 16 != 0 {
                return Err(input_err(
                    "track.modes.residual",
                    format!("expected 16 entries per element, got {}", flat.len()),
                ));
            }
            flat.chunks_exact(16)
                .map(|b| std::array::from_fn(|i| std::array::from_fn(|j| b[4 * i + j])))
                .collect()
        }
    };
    let local = match get("local")? {
        None => Vec::new(),
        Some(flat) => {
            if flat.len() % 7 != 0 {
                return Err(input_err(
                    "track.modes.local",
                    format!("expected 7 entries per element, got {}", flat.len()),
                ));
            }
            flat.chunks_exact(7)
                .map(|q| std::array::from_fn(|k| q[k]))
                .collect()
        }
    };
    Ok(RailModes {
        lam: complex(need("lam_re")?, need("lam_im")?, "lam")?,
        weight: need("weight")?,
        shapes: complex(need("shapes_re")?, need("shapes_im")?, "shapes")?,
        node_x: need("node_x")?,
        element_phi: need("element_phi")?,
        residual,
        local,
    })
}

/// Run the kernel with the vertical track a moving contact over a finite rail's modes (see
/// `wheelrail.simulate` with a `DiscreteTrack`): `modes` as [`rail_modes`] reads it, `start` the
/// contact's rail coordinate at t = 0 (m), `path_speed` its speed along the rail (m/s, 0 holds
/// it); the rest as [`simulate`].
#[pyfunction]
#[pyo3(signature = (roughness, dt, *, model, modes, start, path_speed, check_step = true, outputs = None, every = 1, settle = 0))]
#[allow(clippy::too_many_arguments)]
fn simulate_moving<'py>(
    py: Python<'py>,
    roughness: PyReadonlyArray1<'py, f64>,
    dt: f64,
    model: &Bound<'py, PyDict>,
    modes: &Bound<'py, PyDict>,
    start: f64,
    path_speed: f64,
    check_step: bool,
    outputs: Option<Vec<String>>,
    every: usize,
    settle: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let params = Params::from_dict(model)?;
    let modes = rail_modes(modes)?;
    if every < 1 {
        return Err(input_err("every", "must be at least 1, got 0"));
    }
    let rec = match &outputs {
        None => Recording {
            every,
            ..Recording::default()
        },
        Some(names) => Recording::from_names(names, every).map_err(to_py)?,
    };
    let r: &[f64] = roughness
        .as_slice()
        .map_err(|_| input_err("roughness", "must be a contiguous 1-D array"))?;
    let opts = RunOptions {
        check_step,
        ..RunOptions::default()
    };
    let full = rec.is_full();
    let (series, summary) = py
        .detach(move || {
            MovingModel::new(
                &params.track,
                modes,
                start,
                path_speed,
                &params.wheel,
                &params.contact,
                &params.op,
            )
            .and_then(|m| {
                if full {
                    m.simulate(r, dt, &opts).map(|s| (s, None))
                } else {
                    m.record(r, dt, &opts, &rec, settle)
                        .map(|(s, m)| (s, Some(m)))
                }
            })
        })
        .map_err(to_py)?;
    series_dict(py, series, summary, outputs.as_deref())
}

/// The statistics of recorded series over the samples `i >= settle` (`wheelrail.simulate`'s,
/// computed on demand for a full recording): the kernel's own accumulation.
#[pyfunction]
#[pyo3(signature = (vertical_force, lateral_force, wheel_lateral, *, load, settle))]
fn statistics<'py>(
    py: Python<'py>,
    vertical_force: PyReadonlyArray1<'py, f64>,
    lateral_force: PyReadonlyArray1<'py, f64>,
    wheel_lateral: PyReadonlyArray1<'py, f64>,
    load: f64,
    settle: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let contiguous = |name: &str| input_err(name, "must be a contiguous 1-D array");
    let fv = vertical_force
        .as_slice()
        .map_err(|_| contiguous("vertical_force"))?;
    let fl = lateral_force
        .as_slice()
        .map_err(|_| contiguous("lateral_force"))?;
    let yw = wheel_lateral
        .as_slice()
        .map_err(|_| contiguous("wheel_lateral"))?;
    if fl.len() != fv.len() || yw.len() != fv.len() {
        return Err(input_err(
            "lateral_force",
            "must have the length of vertical_force",
        ));
    }
    let s = crate::statistics::summarise(fv, fl, yw, settle, load);
    summary_dict(py, &s)
}

/// The statistics of each row of `roughness` (rows, n) over the samples `i >= settle`, the rows
/// run `BATCH` at a time in the batched kernel (`Model::summaries`; each row's statistics are
/// those of `simulate` on it): a list with a statistics dict per row, or the row's error
/// converted as `ensemble` converts a realisation's. `avx512=False` runs the AVX2 path on a CPU
/// with AVX-512 (the same bits). Used by benches/bench_batch.py.
#[pyfunction]
#[pyo3(signature = (roughness, dt, *, model, settle = 0, check_step = true, avx512 = true))]
fn batch_statistics<'py>(
    py: Python<'py>,
    roughness: PyReadonlyArray2<'py, f64>,
    dt: f64,
    model: &Bound<'py, PyDict>,
    settle: usize,
    check_step: bool,
    avx512: bool,
) -> PyResult<Bound<'py, PyList>> {
    let params = Params::from_dict(model)?;
    let r = roughness
        .as_slice()
        .map_err(|_| input_err("roughness", "must be a C-contiguous 2-D array"))?;
    let (_, n) = roughness.as_array().dim();
    if n == 0 {
        return Err(input_err("roughness", "needs at least 2 samples, got 0"));
    }
    let opts = RunOptions {
        check_step,
        avx512,
        ..RunOptions::default()
    };
    let out = py
        .detach(move || {
            let rows: Vec<&[f64]> = r.chunks(n).collect();
            params
                .model()
                .and_then(|m| m.summaries(&rows, dt, &opts, settle))
        })
        .map_err(to_py)?;
    let list = PyList::empty(py);
    for (i, o) in out.iter().enumerate() {
        match o {
            Ok(s) => list.append(summary_dict(py, s)?)?,
            Err(e) => list.append(to_py_in(py, e, Some(i)).into_value(py))?,
        }
    }
    Ok(list)
}

/// Table 2 of the paper as the kernel holds it (`src/paper.rs`): {name: (b, a)}.
#[pyfunction]
fn _table2<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    use crate::paper::{CROSS, LATERAL, TORSIONAL, VERTICAL};
    let out = PyDict::new(py);
    out.set_item("vertical", (VERTICAL.0.to_vec(), VERTICAL.1.to_vec()))?;
    out.set_item("lateral", (LATERAL.0.to_vec(), LATERAL.1.to_vec()))?;
    out.set_item("cross", (CROSS.0.to_vec(), CROSS.1.to_vec()))?;
    out.set_item("torsional", (TORSIONAL.0.to_vec(), TORSIONAL.1.to_vec()))?;
    Ok(out)
}

/// The RK4 stability limit (s) of the model linearised at static equilibrium, and the limiting
/// eigenvalue (rad/s) as a complex number.
#[pyfunction]
#[pyo3(signature = (*, model))]
#[allow(clippy::too_many_arguments)]
fn stability_limit_py<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyDict>,
) -> PyResult<(f64, num_complex::Complex64)> {
    let params = Params::from_dict(model)?;
    py.detach(move || params.model().and_then(|m| stability_limit(&m)))
        .map_err(to_py)
}

/// A row-major (rows, cols) float64 array from a flat vector.
fn array2<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    numpy::ndarray::Array2::from_shape_vec((rows, cols), v)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| SimulationError::new_err(format!("internal: array shape: {e}")))
}

/// Every field of an ensemble's configuration as bits (lengths before lists), after the model's
/// key: two calls with the same key run the same ensemble, bit for bit.
fn ensemble_key(params: &Params, cfg: &EnsembleConfig) -> Vec<u64> {
    let mut k = params.key();
    let list = |k: &mut Vec<u64>, v: &[f64]| {
        k.push(v.len() as u64);
        k.extend(v.iter().map(|x| x.to_bits()));
    };
    list(&mut k, &cfg.amplitudes);
    k.extend([cfg.period as u64, cfg.samples as u64, cfg.dt.to_bits()]);
    k.push(cfg.settle as u64);
    list(&mut k, &cfg.band_edges);
    k.push(cfg.keep.len() as u64);
    k.extend(cfg.keep.iter().map(|c| c.name().len() as u64));
    k.extend(
        cfg.keep
            .iter()
            .flat_map(|c| c.name().bytes().map(u64::from)),
    );
    k.push(cfg.window as u64);
    let r = &cfg.run;
    k.extend([
        u64::from(r.check_step),
        r.runaway_factor.to_bits(),
        u64::from(r.portable_simd),
        u64::from(r.avx512),
    ]);
    k
}

/// The ensemble of the previous `ensemble` call and its threads' workspaces, kept for the next
/// call with the same key: `wheelrail.ensemble` calls once per chunk (progress, bounded
/// buffers), and building the ensemble (its FFT plans, the Hann window, the model's stability
/// check) and allocating and faulting in ~20 MB of workspace per thread cost ~30 ms a call,
/// ~2 ms per realisation at 16 realisations per chunk. One configuration is kept (the memory of
/// its workspaces stays allocated until a call with another configuration replaces it); a call
/// made while another runs builds its own, and so does a call that finds the slot busy
/// (`crate::cache::Slot` never waits: a forked process may have inherited its lock held).
struct EnsembleCache {
    key: Vec<u64>,
    ens: Ensemble,
    spare: Vec<EnsembleWorkspace>,
}

static ENSEMBLE: Slot<EnsembleCache> = Slot::new();

/// Run a batch of ensemble realisations (see `wheelrail.ensemble`): one per row of `phases`.
///
/// Returns a dict: the scalar statistics as (m,) arrays (NaN, and -1 events, for a failed
/// realisation), `band_levels` {output: (m, bands)}, `kept` {series: (m, samples)} and
/// `failures`, a list of (row, message, time, step) for realisations that diverged (time and
/// step None for other numerical failures) and the `SimulationError` itself, whose
/// `realisation` is `first + row`. Input errors raise `InputError` for the batch, a failed
/// allocation `MemoryError`. `window`: "hann" or None (rectangular).
#[pyfunction]
#[pyo3(signature = (phases, amplitudes, *, period, samples, dt, settle, band_edges, keep, workers, check_step, model, window = None, first = 0))]
#[allow(clippy::too_many_arguments)]
fn ensemble<'py>(
    py: Python<'py>,
    phases: PyReadonlyArray2<'py, f64>,
    amplitudes: PyReadonlyArray1<'py, f64>,
    period: usize,
    samples: usize,
    dt: f64,
    settle: usize,
    band_edges: Vec<f64>,
    keep: Vec<String>,
    workers: usize,
    check_step: bool,
    model: &Bound<'py, PyDict>,
    window: Option<String>,
    first: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let params = Params::from_dict(model)?;
    let window = match window.as_deref() {
        None => Window::Rectangular,
        Some(name) => Window::from_name(name).map_err(to_py)?,
    };
    let amplitudes: Vec<f64> = amplitudes
        .as_slice()
        .map_err(|_| input_err("amplitudes", "must be a contiguous, aligned 1-D array"))?
        .to_vec();
    let (rows, lines) = phases.as_array().dim();
    if lines != amplitudes.len() {
        return Err(input_err(
            "phases",
            format!(
                "expected {} phases per row (one per line), got shape ({rows}, {lines})",
                amplitudes.len()
            ),
        ));
    }
    let phases = copy(
        phases
            .as_slice()
            .map_err(|_| input_err("phases", "must be a C-contiguous, aligned 2-D array"))?,
        "the phases",
    )?;
    let keep = keep
        .iter()
        .map(|k| Channel::from_name(k))
        .collect::<Result<Vec<_>, _>>()
        .map_err(to_py)?;
    let cfg = EnsembleConfig {
        amplitudes,
        period,
        samples,
        dt,
        settle,
        band_edges,
        keep: keep.clone(),
        window,
        run: RunOptions {
            check_step,
            ..RunOptions::default()
        },
    };
    let (outcomes, bands) = py
        .detach(move || -> Result<_, Error> {
            let key = ensemble_key(&params, &cfg);
            let cached = ENSEMBLE.take_if(|c| c.key == key);
            let (ens, mut spare) = match cached {
                Some(c) => (c.ens, c.spare),
                None => (Ensemble::new(params.model()?, cfg)?, Vec::new()),
            };
            let bands = ens.bands();
            let out = ens.run_batch_in(&phases, workers, &mut spare);
            ENSEMBLE.put(EnsembleCache { key, ens, spare });
            Ok((out?, bands))
        })
        .map_err(to_py)?;

    let nan = f64::NAN;
    let filled = |len: usize, what: &str| try_filled(len, nan, what).map_err(to_py);
    let mut scalars: [Vec<f64>; 7] = [
        filled(rows, "statistics")?,
        filled(rows, "statistics")?,
        filled(rows, "statistics")?,
        filled(rows, "statistics")?,
        filled(rows, "statistics")?,
        filled(rows, "statistics")?,
        filled(rows, "statistics")?,
    ];
    let mut events = try_filled(rows, -1i64, "statistics").map_err(to_py)?;
    let size = rows.saturating_mul(bands);
    let mut levels: [Vec<f64>; 4] = [
        filled(size, "band levels")?,
        filled(size, "band levels")?,
        filled(size, "band levels")?,
        filled(size, "band levels")?,
    ];
    let mut kept: Vec<Vec<f64>> = keep
        .iter()
        .map(|c| try_filled(rows.saturating_mul(samples), nan, c.name()))
        .collect::<Result<_, _>>()
        .map_err(to_py)?;
    let failures = PyList::empty(py);
    for (i, outcome) in outcomes.into_iter().enumerate() {
        match outcome {
            Ok(o) => {
                let s = o.summary;
                let values = [
                    s.peak_vertical_force,
                    s.min_vertical_force,
                    s.mean_vertical_force,
                    s.rms_vertical_force,
                    s.peak_lateral_force,
                    s.rms_lateral_force,
                    s.contact_loss_fraction,
                ];
                for (col, v) in scalars.iter_mut().zip(values) {
                    col[i] = v;
                }
                events[i] = i64::try_from(s.contact_loss_events).unwrap_or(i64::MAX);
                for (dst, src) in levels.iter_mut().zip(o.band_levels.chunks(bands)) {
                    dst[i * bands..(i + 1) * bands].copy_from_slice(src);
                }
                for (dst, src) in kept.iter_mut().zip(&o.kept) {
                    dst[i * samples..(i + 1) * samples].copy_from_slice(src);
                }
            }
            Err(e) if e.is_input() => return Err(to_py(e)),
            Err(e @ Error::OutOfMemory { .. }) => return Err(to_py(e)),
            Err(e) => {
                let (time, step) = match e.location() {
                    Some((t, s)) => (Some(t), Some(s)),
                    None => (None, None),
                };
                let err = simulation_error(py, &e, Some(first + i));
                failures.append((i, e.to_string(), time, step, err.value(py)))?;
            }
        }
    }
    let out = PyDict::new(py);
    let names = [
        "peak_vertical_force",
        "min_vertical_force",
        "mean_vertical_force",
        "rms_vertical_force",
        "peak_lateral_force",
        "rms_lateral_force",
        "contact_loss_fraction",
    ];
    for (name, col) in names.into_iter().zip(scalars) {
        out.set_item(name, col.into_pyarray(py))?;
    }
    out.set_item("contact_loss_events", events.into_pyarray(py))?;
    let band_dict = PyDict::new(py);
    for (name, v) in BAND_OUTPUTS.into_iter().zip(levels) {
        band_dict.set_item(name, array2(py, v, rows, bands)?)?;
    }
    out.set_item("band_levels", band_dict)?;
    let kept_dict = PyDict::new(py);
    for (c, v) in keep.iter().zip(kept) {
        kept_dict.set_item(c.name(), array2(py, v, rows, samples)?)?;
    }
    out.set_item("kept", kept_dict)?;
    out.set_item("failures", failures)?;
    Ok(out)
}

/// The roughness series of one ensemble realisation: one period synthesised from `amplitudes`
/// and `phases` by the kernel's inverse FFT, repeated to `samples` (see `wheelrail.ensemble`).
#[pyfunction]
#[pyo3(signature = (amplitudes, phases, *, period, samples))]
fn ensemble_roughness<'py>(
    py: Python<'py>,
    amplitudes: PyReadonlyArray1<'py, f64>,
    phases: PyReadonlyArray1<'py, f64>,
    period: usize,
    samples: usize,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let a = amplitudes
        .as_slice()
        .map_err(|_| input_err("amplitudes", "must be a contiguous, aligned 1-D array"))?
        .to_vec();
    let p = phases
        .as_slice()
        .map_err(|_| input_err("phases", "must be a contiguous, aligned 1-D array"))?
        .to_vec();
    let r = py
        .detach(move || -> Result<Vec<f64>, Error> {
            let mut s = Synthesiser::new(period, a.len())?;
            let mut out = try_filled(samples, 0.0, "the roughness series")?;
            s.series(&a, &p, &mut out)?;
            Ok(out)
        })
        .map_err(to_py)?;
    Ok(r.into_pyarray(py))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // Class-level defaults, so that an error raised without them (e.g. by Python code) has the
    // attributes too.
    let input = py.get_type::<InputError>();
    input.setattr("parameter", py.None())?;
    input.setattr("reason", py.None())?;
    let simulation = py.get_type::<SimulationError>();
    for name in ["time", "step", "realisation"] {
        simulation.setattr(name, py.None())?;
    }
    m.add("InputError", input)?;
    m.add("SimulationError", simulation)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_moving, m)?)?;
    let f = wrap_pyfunction!(stability_limit_py, m)?;
    m.add("stability_limit", f)?;
    m.add_function(wrap_pyfunction!(ensemble, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble_roughness, m)?)?;
    m.add_function(wrap_pyfunction!(_table2, m)?)?;
    m.add_function(wrap_pyfunction!(statistics, m)?)?;
    m.add_function(wrap_pyfunction!(batch_statistics, m)?)?;
    m.add("BATCH", crate::batch::BATCH)?;
    Ok(())
}
