//! `nightdrive._nightdrive`: the compiled half of the `nightdrive` Python package.
//!
//! Thin bindings over the library crates — `photometry` (lamps, the virtual lux meter),
//! `scene` + `render-cpu` / `live-scene` (scenes, renders, grids), `analysis` (regulation
//! checks) and `colorimetry` (colour) — with no domain logic of their own. The pure-Python
//! half (`pysrc/nightdrive/__init__.py`) checks and reshapes numpy arguments, turns the JSON
//! this module returns into dicts, and documents the API; this module takes C-contiguous
//! float64 arrays and releases the GIL around every loop over points or pixels.
//!
//! Errors are `nightdrive.NightdriveError` (a `ValueError`) with the message the CLI prints:
//! the error and its causes joined by ": ", located as file:line:col where the input has one.

use glam::DVec3;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

pub mod check;
pub mod lamp;
pub mod scene;

pyo3::create_exception!(
    _nightdrive,
    NightdriveError,
    PyValueError,
    "Bad input to nightdrive: the message is the one the CLI prints (file:line:col where the input has a location)."
);

/// The CLI's message for an error: the error and its causes, joined by ": " (anyhow's `{:#}`).
pub(crate) fn py_err(e: impl Into<anyhow::Error>) -> PyErr {
    NightdriveError::new_err(format!("{:#}", e.into()))
}

/// A slice of an N×3 C-contiguous float64 array, or a `NightdriveError` naming `what`.
pub(crate) fn rows3<'a>(a: &'a PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<&'a [f64]> {
    if a.shape()[1] != 3 {
        return Err(NightdriveError::new_err(format!(
            "{what}: expected an N×3 array, found N×{}",
            a.shape()[1]
        )));
    }
    a.as_slice()
        .map_err(|_| NightdriveError::new_err(format!("{what}: expected a C-contiguous array")))
}

/// A slice of a C-contiguous float64 vector.
pub(crate) fn vec1<'a>(a: &'a PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| NightdriveError::new_err(format!("{what}: expected a C-contiguous array")))
}

/// Rows per task of the parallel loops.
const CHUNK_ROWS: usize = 4096;

/// `nightdrive.lux` (documented in the Python package): illuminance in lx at each point from one
/// lamp, no occlusion, exactly as `nightdrive lux` computes it.
#[pyfunction]
#[pyo3(signature = (lamp, points_m, normals, position_m, rotation_deg))]
fn lux<'py>(
    py: Python<'py>,
    lamp: PyRef<'py, lamp::Lamp>,
    points_m: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    position_m: [f64; 3],
    rotation_deg: [f64; 3],
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = rows3(&points_m, "points")?;
    let n = rows3(&normals, "normals")?;
    // One normal (a 1×3 array) serves every point.
    let single = n.len() == 3;
    if !single && p.len() != n.len() {
        return Err(NightdriveError::new_err(format!(
            "points and normals: expected as many rows (or one normal), found {} and {}",
            p.len() / 3,
            n.len() / 3
        )));
    }
    let meter = lamp.meter(position_m, rotation_deg);
    let mut lux = vec![0.0; p.len() / 3];
    // Each task fills its chunk and reports its first bad row; the first in row order wins.
    let bad = py.detach(|| {
        lux.par_chunks_mut(CHUNK_ROWS)
            .enumerate()
            .filter_map(|(k, out)| {
                let base = k * CHUNK_ROWS;
                let rows = &p[3 * base..3 * (base + out.len())];
                for (i, (o, p)) in out.iter_mut().zip(rows.chunks_exact(3)).enumerate() {
                    let r = base + i;
                    let n = if single {
                        &n[..3]
                    } else {
                        &n[3 * r..3 * r + 3]
                    };
                    match meter.lux_at(DVec3::new(p[0], p[1], p[2]), DVec3::new(n[0], n[1], n[2])) {
                        Ok(e) => *o = e,
                        Err(msg) => return Some((base + i, msg)),
                    }
                }
                None
            })
            .min_by_key(|(row, _)| *row)
    });
    if let Some((row, msg)) = bad {
        return Err(NightdriveError::new_err(format!("points[{row}]: {msg}")));
    }
    Ok(lux.into_pyarray(py))
}

/// `nightdrive.color` (documented in the Python package): the JSON of `nightdrive color --json`
/// from exactly one of a CCT in K (with `method`), a CIE 1931 xy or a spectrum CSV.
#[pyfunction]
#[pyo3(signature = (cct_k, xy, spectrum, method, space))]
fn color_json(
    cct_k: Option<f64>,
    xy: Option<[f64; 2]>,
    spectrum: Option<std::path::PathBuf>,
    method: &str,
    space: &str,
) -> PyResult<String> {
    use colorimetry::report::{CctMethod, ColorReport};
    let space = colorimetry::RgbSpace::by_name(space).ok_or_else(|| {
        NightdriveError::new_err(format!(
            "space: unknown colour space {space:?}; expected one of {}",
            colorimetry::RgbSpace::NAMES.join(", ")
        ))
    })?;
    let report = match (cct_k, xy, spectrum) {
        (Some(k), None, None) => {
            let m = CctMethod::by_name(method).ok_or_else(|| {
                NightdriveError::new_err(format!(
                    "method: expected one of {}, found {method:?}",
                    CctMethod::NAMES.join(", ")
                ))
            })?;
            ColorReport::from_cct(k, m, space).map_err(|e| py_err(anyhow::anyhow!("cct {e}")))
        }
        (None, Some(xy), None) => {
            ColorReport::from_xy(xy, space).map_err(|e| py_err(anyhow::anyhow!("xy: {e}")))
        }
        (None, None, Some(path)) => ColorReport::from_spectrum(&path, space).map_err(py_err),
        _ => Err(NightdriveError::new_err(
            "give exactly one of cct, xy or spectrum",
        )),
    }?;
    serde_json::to_string(&report.to_json()).map_err(py_err)
}

#[pymodule]
fn _nightdrive(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("NightdriveError", m.py().get_type::<NightdriveError>())?;
    m.add_class::<lamp::Lamp>()?;
    m.add_class::<scene::Scene>()?;
    m.add_function(wrap_pyfunction!(lamp::load, m)?)?;
    m.add_function(wrap_pyfunction!(lux, m)?)?;
    m.add_function(wrap_pyfunction!(check::check_json, m)?)?;
    m.add_function(wrap_pyfunction!(check::regulation_beam, m)?)?;
    m.add_function(wrap_pyfunction!(color_json, m)?)?;
    Ok(())
}
