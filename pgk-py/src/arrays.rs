//! Arrays in and out: states of shape (6,) or (N, 6), read in place when they are
//! C-contiguous float64 (one copy otherwise), results written into new arrays or the
//! caller's `out=`, the batch split into blocks run on a rayon pool with the GIL released.

use std::ops::Range;
use std::sync::Mutex;

use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;

/// States per block of a batch: one rayon task, gathered into the batch API's states.
pub const BLOCK: usize = 1024;

/// The rayon pool of this process, made anew in a child after `fork` (the parent's
/// threads do not exist there, so its pool would never run a task).
pub fn pool() -> std::sync::Arc<rayon::ThreadPool> {
    static POOL: Mutex<Option<(u32, std::sync::Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    let mut guard = POOL
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some((owner, pool)) = guard.as_ref()
        && *owner == pid
    {
        return pool.clone();
    }
    // The parent's pool is forgotten, not dropped: its threads are not in this process.
    if let Some(old) = guard.take() {
        std::mem::forget(old);
    }
    let pool = std::sync::Arc::new(
        rayon::ThreadPoolBuilder::new()
            .build()
            .or_else(|_| rayon::ThreadPoolBuilder::new().num_threads(1).build())
            .unwrap_or_else(|e| panic!("cannot start a thread: {e}")),
    );
    *guard = Some((pid, pool.clone()));
    pool
}

/// A float64 array argument, read in place or copied once.
pub struct Input<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
    copy: Option<Vec<f64>>,
    /// The shape as given.
    pub shape: Vec<usize>,
}

impl<'py> Input<'py> {
    /// The values in C order.
    pub fn values(&self) -> &[f64] {
        match &self.copy {
            Some(v) => v,
            // Checked C-contiguous when the input was read.
            None => self.array.as_slice().unwrap_or(&[]),
        }
    }
}

/// `obj` as a float64 array: a numpy array of dtype float64 as it is, any other sequence
/// of numbers converted by `numpy.asarray`; another dtype is a `TypeError` naming `name`.
pub fn input<'py>(py: Python<'py>, name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Input<'py>> {
    // A float64 array, the common case, without a look at numpy's module.
    let converted;
    let array = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a,
        Err(_) => {
            converted = convert(py, name, obj)?;
            &converted
        }
    };
    let array = array
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
    let shape = array.shape().to_vec();
    let copy = if array.is_c_contiguous() {
        None
    } else {
        Some(array.as_array().iter().copied().collect())
    };
    Ok(Input { array, copy, shape })
}

/// `obj`, not a float64 array, as one: a sequence of numbers by `numpy.asarray`; a numpy
/// array of another dtype is a `TypeError` naming `name`.
fn convert<'py>(
    py: Python<'py>,
    name: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let np = py.import("numpy")?;
    let arr = if obj.is_instance(&np.getattr("ndarray")?)? {
        obj.clone()
    } else {
        np.call_method1("asarray", (obj,)).map_err(|e| {
            PyTypeError::new_err(format!("{name}: expected an array of numbers ({e})"))
        })?
    };
    match arr.cast::<PyArrayDyn<f64>>() {
        Ok(a) => Ok(a.clone()),
        Err(_) => {
            let dtype: String = arr.getattr("dtype")?.str()?.extract()?;
            Err(PyTypeError::new_err(format!(
                "{name}: expected a float64 array, got dtype {dtype}"
            )))
        }
    }
}

/// A batch of states of width `width`: shape `(width,)` (one state, `single`) or
/// `(N, width)`.
pub struct States<'py> {
    /// The values.
    pub input: Input<'py>,
    /// The number of states.
    pub n: usize,
    /// Whether the argument was one state (results without the leading axis).
    pub single: bool,
}

impl<'py> States<'py> {
    /// State `k`'s values.
    pub fn row(&self, k: usize, width: usize) -> &[f64] {
        &self.input.values()[k * width..(k + 1) * width]
    }
}

/// `obj` as states of `width` values, `name` in the messages.
pub fn states<'py>(
    py: Python<'py>,
    name: &str,
    obj: &Bound<'py, PyAny>,
    width: usize,
) -> PyResult<States<'py>> {
    let input = input(py, name, obj)?;
    let (n, single) = match input.shape.as_slice() {
        [w] if *w == width => (1, true),
        [n, w] if *w == width => (*n, false),
        s => {
            return Err(PyValueError::new_err(format!(
                "{name}: expected shape ({width},) or (N, {width}), got {}",
                shape_text(s)
            )));
        }
    };
    Ok(States { input, n, single })
}

/// `obj` (or zeros when `None`) as states shaped like `like`, `name` in the messages.
pub fn states_like<'py>(
    py: Python<'py>,
    name: &str,
    obj: Option<&Bound<'py, PyAny>>,
    like: &States<'py>,
    width: usize,
) -> PyResult<Option<States<'py>>> {
    let Some(obj) = obj else {
        return Ok(None);
    };
    let s = states(py, name, obj, width)?;
    if s.input.shape != like.input.shape {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {} (the shape of x), got {}",
            shape_text(&like.input.shape),
            shape_text(&s.input.shape)
        )));
    }
    Ok(Some(s))
}

/// A shape as Python writes it: `(6,)`, `(3, 6)`.
pub fn shape_text(s: &[usize]) -> String {
    match s {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            s.iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The output array: `out` when given (float64, C-contiguous, writeable, of `shape`, else
/// a `ValueError`/`TypeError` naming `out`), else a new one.
pub fn output<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let Some(out) = out else {
        return Ok(PyArrayDyn::<f64>::zeros(py, shape, false));
    };
    let arr = out.cast::<PyArrayDyn<f64>>().map_err(|_| {
        PyTypeError::new_err("out: expected a float64 numpy array (C-contiguous, writeable)")
    })?;
    if arr.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "out: expected shape {}, got {}",
            shape_text(shape),
            shape_text(arr.shape())
        )));
    }
    if !arr.is_c_contiguous() {
        return Err(PyValueError::new_err("out: expected a C-contiguous array"));
    }
    Ok(arr.clone())
}

/// What a batch found: each state's status (0: computed) and the first refusal.
pub struct Outcome {
    /// Per state: 0, or the code of its error ([`status_code`]).
    pub status: Vec<u8>,
    /// The first refused state and why.
    pub first: Option<(usize, pgk_generated::Error)>,
}

/// The status code of a refusal (`pgk.STATUS` names them).
pub fn status_code(e: &pgk_generated::Error) -> u8 {
    use pgk_generated::Error as E;
    match e {
        E::NonFinite { .. } => 1,
        E::Unreachable { .. } => 2,
        E::Stroke { .. } => 3,
        E::Singular { .. } => 4,
        E::OrientationSingular { .. } => 5,
        E::InvalidParams { .. } => 6,
        E::NonFiniteResult => 7,
        E::NoConvergence { .. } => 8,
        E::GuessUnreachable { .. } => 9,
        E::AssemblyMode { .. } => 10,
        E::MassNotPositiveDefinite => 11,
    }
}

/// The names of the status codes, 0 first.
pub const STATUS_NAMES: [&str; 12] = [
    "ok",
    "non_finite_input",
    "unreachable",
    "stroke",
    "singular",
    "orientation_singular",
    "invalid_params",
    "non_finite_result",
    "no_convergence",
    "guess_unreachable",
    "assembly_mode",
    "mass_not_positive_definite",
];

/// Runs `compute` over the `n` states in blocks, writing state `k`'s `width` values into
/// `out[k * width..]` (NaN where refused): the blocks on this process's pool with the GIL
/// released when there is more than one.
pub fn run<T: Send>(
    py: Python<'_>,
    n: usize,
    width: usize,
    out: &mut [f64],
    compute: impl Fn(Range<usize>, &mut Vec<Result<T, pgk_generated::Error>>) + Sync,
    write: impl Fn(&T, &mut [f64]) + Sync,
) -> Outcome {
    let mut status = vec![0_u8; n];
    let block = |b: usize, o: &mut [f64], s: &mut [u8]| {
        let range = b * BLOCK..(b * BLOCK + s.len());
        let mut results = Vec::with_capacity(s.len());
        compute(range.clone(), &mut results);
        let mut first = None;
        for (k, ((r, o), s)) in results
            .iter()
            .zip(o.chunks_exact_mut(width))
            .zip(s.iter_mut())
            .enumerate()
        {
            match r {
                Ok(v) => write(v, o),
                Err(e) => {
                    o.fill(f64::NAN);
                    *s = status_code(e);
                    first = first.or(Some((range.start + k, *e)));
                }
            }
        }
        first
    };
    let firsts: Vec<Option<(usize, pgk_generated::Error)>> = if n <= BLOCK {
        vec![block(0, out, &mut status)]
    } else {
        py.detach(|| {
            pool().install(|| {
                out.par_chunks_mut(BLOCK * width)
                    .zip(status.par_chunks_mut(BLOCK))
                    .enumerate()
                    .map(|(b, (o, s))| block(b, o, s))
                    .collect()
            })
        })
    };
    Outcome {
        status,
        first: firsts.into_iter().flatten().next(),
    }
}

/// How a batch reports refused states: `"raise"` (a `pgk.ModelError` naming the first)
/// or `"status"` (the results and a uint8 status array, NaN where refused).
pub fn finish<'py>(
    py: Python<'py>,
    result: Bound<'py, PyArrayDyn<f64>>,
    outcome: Outcome,
    single: bool,
    errors: &str,
) -> PyResult<Bound<'py, PyAny>> {
    if errors == "status" {
        let status = numpy::PyArray1::from_vec(py, outcome.status);
        let status = if single {
            status.get_item(0)?
        } else {
            status.into_any()
        };
        return Ok(PyTuple::new(py, [result.into_any(), status])?.into_any());
    }
    if let Some((k, e)) = outcome.first {
        let message = e.to_string().replace('\n', " ");
        return Err(crate::errors::ModelError::new_err(if single {
            message
        } else {
            format!("state {k}: {message}")
        }));
    }
    Ok(result.into_any())
}

/// `errors=` checked: `"raise"` or `"status"`.
pub fn check_errors(errors: &str) -> PyResult<()> {
    match errors {
        "raise" | "status" => Ok(()),
        other => Err(PyValueError::new_err(format!(
            "errors: expected \"raise\" or \"status\", got {other:?}"
        ))),
    }
}
