//! `nightdrive.Lamp`: a photometry file (IES LM-63 or EULUMDAT) as `photometry` loads it, with
//! the fields of `nightdrive info` and vectorised sampling.

use std::path::PathBuf;

use glam::DVec3;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use photometry::LampFile;
use photometry::lux_meter::{LuxMeter, world_from_lamp_deg};
use photometry::sample::Sampler;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::{NightdriveError, py_err, rows3, vec1};

/// Values computed per task of a vectorised call.
const CHUNK: usize = 4096;

/// A lamp's photometry: the fields of `nightdrive info` as attributes, candela and flux.
#[pyclass(module = "nightdrive._nightdrive", frozen)]
pub struct Lamp {
    path: PathBuf,
    file: LampFile,
    sampler: Sampler,
}

impl Lamp {
    /// A lux meter for this lamp placed by `pose`.
    /// A lux meter for this lamp at `position_m` (world, m), rotated by `[yaw, pitch, roll]`
    /// in degrees.
    pub fn meter(&self, position_m: [f64; 3], rotation_deg: [f64; 3]) -> LuxMeter<'_> {
        LuxMeter::new(
            &self.sampler,
            self.file.tilt.as_ref(),
            world_from_lamp_deg(DVec3::from_array(position_m), rotation_deg),
        )
    }
}

/// `nightdrive.load(path)`: reads a photometry file.
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<Lamp> {
    let file = py.detach(|| photometry::load_file(&path)).map_err(py_err)?;
    let sampler = file.distribution.sampler();
    Ok(Lamp {
        path,
        file,
        sampler,
    })
}

/// Maps `f` over `n` items in parallel with the GIL released.
fn par_map<F>(py: Python<'_>, n: usize, f: F) -> Vec<f64>
where
    F: Fn(usize) -> f64 + Sync + Send,
{
    py.detach(|| {
        let mut out = vec![0.0; n];
        out.par_chunks_mut(CHUNK).enumerate().for_each(|(k, c)| {
            for (i, o) in c.iter_mut().enumerate() {
                *o = f(k * CHUNK + i);
            }
        });
        out
    })
}

#[pymethods]
impl Lamp {
    /// The file as given to `load`.
    #[getter]
    fn file(&self) -> PathBuf {
        self.path.clone()
    }

    /// "ies" or "ldt".
    #[getter]
    fn format(&self) -> &'static str {
        self.file.format.name()
    }

    #[getter]
    fn version(&self) -> &str {
        &self.file.version
    }

    /// "A", "B" or "C".
    #[getter]
    fn photometric_type(&self) -> String {
        self.file.distribution.photometric_type.letter().to_string()
    }

    #[getter]
    fn lamps(&self) -> i64 {
        self.file.lamps
    }

    /// lm per lamp; None for absolute photometry.
    #[getter]
    fn lumens_per_lamp(&self) -> Option<f64> {
        self.file.lumens_per_lamp
    }

    #[getter]
    fn candela_multiplier(&self) -> f64 {
        self.file.candela_multiplier
    }

    #[getter]
    fn ballast_factor(&self) -> f64 {
        self.file.ballast_factor
    }

    #[getter]
    fn vertical_angle_count(&self) -> usize {
        self.file.vertical_angle_count
    }

    #[getter]
    fn horizontal_angle_count(&self) -> usize {
        self.file.horizontal_angle_count
    }

    #[getter]
    fn symmetry(&self) -> &'static str {
        self.file.symmetry.name()
    }

    /// cd, every multiplier applied.
    #[getter]
    fn max_candela(&self) -> f64 {
        self.file.distribution.max_candela()
    }

    /// (a_deg, b_deg, h_deg, v_deg) of the first grid node with `max_candela`.
    #[getter]
    fn max_at(&self) -> (f64, f64, f64, f64) {
        let dist = &self.file.distribution;
        let peak = dist.peak();
        let (h, v) = photometry::frame::hv_deg_from_direction(
            photometry::frame::direction_from_native(dist.photometric_type, peak.a_deg, peak.b_deg),
        );
        (peak.a_deg, peak.b_deg, h, v)
    }

    /// lm: the exact integral of the sampled distribution over its measured range.
    #[getter]
    fn flux_lm(&self) -> f64 {
        self.file.distribution.flux_lm()
    }

    /// [(name, value)] in file order.
    #[getter]
    fn keywords(&self) -> Vec<(String, String)> {
        self.file.keywords.clone()
    }

    /// The TILT section as JSON (`null` without one).
    #[getter]
    fn tilt_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.file.tilt).map_err(py_err)
    }

    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.file.warnings.iter().map(|w| w.to_string()).collect()
    }

    /// The expanded grid's vertical (B) angles, degrees.
    #[getter]
    fn vertical_deg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.file.distribution.vertical_deg.clone().into_pyarray(py)
    }

    /// The expanded grid's horizontal (A) angles, degrees.
    #[getter]
    fn horizontal_deg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.file
            .distribution
            .horizontal_deg
            .clone()
            .into_pyarray(py)
    }

    /// Candela (cd) at native angles (`nightdrive sample`): flat float64 arrays.
    fn sample_native<'py>(
        &self,
        py: Python<'py>,
        a_deg: PyReadonlyArray1<'py, f64>,
        b_deg: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (a, b) = (vec1(&a_deg, "a_deg")?, vec1(&b_deg, "b_deg")?);
        same_len(a.len(), b.len())?;
        let d = &self.file.distribution;
        Ok(par_map(py, a.len(), |i| d.intensity_at(a[i], b[i])).into_pyarray(py))
    }

    /// Candela (cd) at automotive H-V angles: flat float64 arrays.
    fn sample_hv<'py>(
        &self,
        py: Python<'py>,
        h_deg: PyReadonlyArray1<'py, f64>,
        v_deg: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (h, v) = (vec1(&h_deg, "h_deg")?, vec1(&v_deg, "v_deg")?);
        same_len(h.len(), v.len())?;
        let d = &self.file.distribution;
        Ok(par_map(py, h.len(), |i| d.intensity_at_hv(h[i], v[i])).into_pyarray(py))
    }

    /// Candela (cd) toward N×3 directions in the lamp frame (x forward, y left, z up; any
    /// length > 0).
    fn intensity_rows<'py>(
        &self,
        py: Python<'py>,
        directions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = rows3(&directions, "directions")?;
        let s = &self.sampler;
        let n = d.len() / 3;
        Ok(par_map(py, n, |i| {
            s.intensity_cd(DVec3::new(d[3 * i], d[3 * i + 1], d[3 * i + 2]))
        })
        .into_pyarray(py))
    }

    /// The measuring screen (`analysis::screen::sample_screen`, as `nightdrive screen`):
    /// `quantity` "cd" (intensity) or "lx" (illuminance on a flat screen `distance_m` ahead) on
    /// H-V nodes from `h_range_deg` and `v_range_deg` every `step_deg`; returns the H and V axes
    /// (degrees) and the (nv, nh) values.
    #[allow(clippy::type_complexity)] // the three arrays Python unpacks
    fn screen_raw<'py>(
        &self,
        py: Python<'py>,
        h_range_deg: (f64, f64),
        v_range_deg: (f64, f64),
        step_deg: f64,
        quantity: &str,
        distance_m: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, numpy::PyArray2<f64>>,
    )> {
        use analysis::screen::{Quantity, sample_screen};
        let q = match quantity {
            "cd" => Quantity::Cd,
            "lx" => Quantity::Lx,
            other => {
                return Err(NightdriveError::new_err(format!(
                    "quantity: expected \"cd\" or \"lx\", found {other:?}"
                )));
            }
        };
        let ok = |r: (f64, f64)| r.0.is_finite() && r.1.is_finite() && r.0 < r.1;
        if !(ok(h_range_deg) && ok(v_range_deg)) {
            return Err(NightdriveError::new_err(
                "h_range_deg, v_range_deg: expected finite (low, high) with low < high",
            ));
        }
        let nodes = ((h_range_deg.1 - h_range_deg.0) / step_deg + 1.0)
            * ((v_range_deg.1 - v_range_deg.0) / step_deg + 1.0);
        if !(step_deg > 0.0 && nodes <= 20e6) {
            return Err(NightdriveError::new_err(format!(
                "step_deg: expected > 0 and at most 20 million nodes, found {step_deg}"
            )));
        }
        if !(distance_m > 0.0 && distance_m.is_finite()) {
            return Err(NightdriveError::new_err(format!(
                "distance_m: expected a distance > 0, found {distance_m}"
            )));
        }
        let s = &self.sampler;
        let g = py.detach(|| sample_screen(s, h_range_deg, v_range_deg, step_deg, q, distance_m));
        let (nh, nv) = (g.h_deg.len(), g.v_deg.len());
        let values = numpy::PyArrayMethods::reshape(&g.values.into_pyarray(py), [nv, nh])?;
        Ok((g.h_deg.into_pyarray(py), g.v_deg.into_pyarray(py), values))
    }

    /// Luminous flux, lm (same as `flux_lm`).
    fn flux(&self) -> f64 {
        self.file.distribution.flux_lm()
    }

    fn __repr__(&self) -> String {
        format!(
            "<nightdrive.Lamp {} ({} type {}, {:.1} cd max)>",
            self.path.display(),
            self.file.format.name(),
            self.file.distribution.photometric_type.letter(),
            self.file.distribution.max_candela()
        )
    }
}

fn same_len(a: usize, b: usize) -> PyResult<()> {
    if a != b {
        return Err(NightdriveError::new_err(format!(
            "expected arrays of the same length, found {a} and {b}"
        )));
    }
    Ok(())
}
