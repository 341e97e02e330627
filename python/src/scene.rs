//! `nightdrive.Scene`: a resolved scene (`scene::load`) with settable vehicle poses and lamp
//! states, rendered by the CPU reference (`render-cpu`) or the GPU renderer through
//! `live-scene`, and illuminance grids (`render-cpu`'s `grid`).

use std::path::PathBuf;

use glam::DVec3;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use photometry::rotation::Euler;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use render_cpu::{PreparedScene, Quantity, RenderOptions};

use crate::{NightdriveError, py_err};

/// A scene: geometry, materials, vehicles with their lamps, views.
#[pyclass(module = "nightdrive._nightdrive")]
pub struct Scene {
    path: PathBuf,
    scene: scene::Scene,
}

fn err(msg: String) -> PyErr {
    NightdriveError::new_err(msg)
}

impl Scene {
    fn vehicle(&self, name: &str) -> PyResult<usize> {
        self.scene.vehicle_by_name(name).ok_or_else(|| {
            let known: Vec<&str> = self
                .scene
                .vehicles
                .iter()
                .map(|v| v.name.as_str())
                .collect();
            err(format!(
                "the scene has no vehicle named {name:?}; its vehicles: {}",
                known.join(", ")
            ))
        })
    }

    fn lamp(&self, name: &str) -> PyResult<usize> {
        self.scene.lamp_by_name(name).ok_or_else(|| {
            let known: Vec<&str> = self.scene.lamps.iter().map(|l| l.name.as_str()).collect();
            err(format!(
                "the scene has no lamp named {name:?}; its lamps: {}",
                known.join(", ")
            ))
        })
    }

    /// A vehicle's lamps of `group`, switched on (`analysis::scene_source::vehicle_lamps`);
    /// the vehicle named, else the first.
    fn group_lamps(
        &self,
        vehicle: Option<&str>,
        group: &str,
    ) -> PyResult<Vec<analysis::scene_source::VehicleLamp>> {
        let v = match vehicle {
            Some(name) => self.vehicle(name)?,
            None => 0,
        };
        analysis::scene_source::vehicle_lamps(&self.scene, v, group)
            .map_err(|e| err(format!("{}: {e}", self.path.display())))
    }

    /// The named view, else "driver", else the first (as `nightdrive render` picks).
    fn view(&self, name: Option<&str>) -> PyResult<scene::View> {
        let names = || self.scene.view_names().join(", ");
        match name {
            Some(n) => self.scene.view_by_name(n).cloned().ok_or_else(|| {
                err(format!(
                    "the scene has no view named {n:?}; its views: {}",
                    names()
                ))
            }),
            None => self
                .scene
                .view_by_name("driver")
                .or_else(|| self.scene.views.first())
                .cloned()
                .ok_or_else(|| err("the scene defines no view".into())),
        }
    }
}

/// Image size from the arguments and the view's default, keeping the view's aspect when only
/// one is given (as `nightdrive render --width/--height`).
fn image_size(view: &scene::View, width: Option<u32>, height: Option<u32>) -> PyResult<(u32, u32)> {
    let [vw, vh] = view.image_size;
    let aspect = vw.max(1) as f64 / vh.max(1) as f64;
    let (w, h) = match (width, height) {
        (Some(w), Some(h)) => (w, h),
        (Some(w), None) => (w, ((w as f64 / aspect).round() as u32).max(1)),
        (None, Some(h)) => (((h as f64 * aspect).round() as u32).max(1), h),
        (None, None) => (vw, vh),
    };
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(err(format!(
            "image size {w}×{h} is out of range (1…16384 pixels per side)"
        )));
    }
    Ok((w, h))
}

fn finite3(v: [f64; 3], what: &str) -> PyResult<[f64; 3]> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(err(format!("{what}: expected finite numbers, found {v:?}")))
    }
}

#[pymethods]
impl Scene {
    /// Reads a scene file (TOML, docs/scene-format.md) with its includes, lamps and models.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Scene> {
        let scene = py.detach(|| scene::load(&path)).map_err(py_err)?;
        Ok(Scene { path, scene })
    }

    /// The scene file as given to `load`.
    #[getter]
    fn file(&self) -> PathBuf {
        self.path.clone()
    }

    #[getter]
    fn name(&self) -> &str {
        &self.scene.name
    }

    /// View names, in file order.
    #[getter]
    fn views(&self) -> Vec<String> {
        self.scene.views.iter().map(|v| v.name.clone()).collect()
    }

    /// Vehicle names, in file order.
    #[getter]
    fn vehicles(&self) -> Vec<String> {
        self.scene.vehicles.iter().map(|v| v.name.clone()).collect()
    }

    /// Lamp names, in scene order.
    #[getter]
    fn lamps(&self) -> Vec<String> {
        self.scene.lamps.iter().map(|l| l.name.clone()).collect()
    }

    #[getter]
    fn triangle_count(&self) -> usize {
        self.scene.triangle_count()
    }

    /// A vehicle's pose: position_m (world), rotation_deg (yaw, pitch, roll), dynamic_pitch_deg.
    fn pose<'py>(&self, py: Python<'py>, vehicle: &str) -> PyResult<Bound<'py, PyDict>> {
        let v = &self.scene.vehicles[self.vehicle(vehicle)?];
        let d = PyDict::new(py);
        d.set_item("position_m", v.pose.position_m.to_array())?;
        d.set_item("rotation_deg", v.pose.attitude.to_deg())?;
        d.set_item("dynamic_pitch_deg", v.pose.dynamic_pitch_rad.to_degrees())?;
        Ok(d)
    }

    /// Moves a vehicle (its lamps, body and the views riding on it follow).
    #[pyo3(signature = (vehicle, position_m=None, rotation_deg=None, dynamic_pitch_deg=None))]
    fn set_pose(
        &mut self,
        vehicle: &str,
        position_m: Option<[f64; 3]>,
        rotation_deg: Option<[f64; 3]>,
        dynamic_pitch_deg: Option<f64>,
    ) -> PyResult<()> {
        let id = self.vehicle(vehicle)?;
        let mut pose = self.scene.vehicles[id].pose;
        if let Some(p) = position_m {
            pose.position_m = DVec3::from_array(finite3(p, "position_m")?);
        }
        if let Some(r) = rotation_deg {
            let [y, p, r] = finite3(r, "rotation_deg")?;
            pose.attitude = Euler::from_deg(y, p, r);
        }
        if let Some(d) = dynamic_pitch_deg {
            if !d.is_finite() {
                return Err(err(format!(
                    "dynamic_pitch_deg: expected a finite number, found {d}"
                )));
            }
            pose.dynamic_pitch_rad = d.to_radians();
        }
        self.scene.set_vehicle_pose(id, pose);
        Ok(())
    }

    /// A lamp's state: group, vehicle, on, dim, aim_deg (yaw, pitch, roll in its parent frame),
    /// position_m (in its parent frame), file.
    fn lamp_state<'py>(&self, py: Python<'py>, lamp: &str) -> PyResult<Bound<'py, PyDict>> {
        let l = &self.scene.lamps[self.lamp(lamp)?];
        let d = PyDict::new(py);
        d.set_item("group", &l.group)?;
        d.set_item(
            "vehicle",
            l.vehicle
                .and_then(|v| self.scene.vehicles.get(v))
                .map(|v| v.name.clone()),
        )?;
        d.set_item("on", l.on)?;
        d.set_item("dim", l.dim)?;
        d.set_item("aim_deg", l.aim().to_deg())?;
        d.set_item("position_m", l.position_m().to_array())?;
        d.set_item("file", &l.file)?;
        Ok(d)
    }

    /// Sets a lamp's state: on/off, dimming factor (0…1), aim (yaw, pitch, roll in degrees in
    /// its parent frame).
    #[pyo3(signature = (lamp, on=None, dim=None, aim_deg=None))]
    fn set_lamp(
        &mut self,
        lamp: &str,
        on: Option<bool>,
        dim: Option<f64>,
        aim_deg: Option<[f64; 3]>,
    ) -> PyResult<()> {
        let id = self.lamp(lamp)?;
        if let Some(d) = dim {
            if !(0.0..=1.0).contains(&d) {
                return Err(err(format!("dim: expected a factor in 0…1, found {d}")));
            }
            self.scene.lamps[id].dim = d;
        }
        if let Some(on) = on {
            self.scene.lamps[id].on = on;
        }
        if let Some(a) = aim_deg {
            let [y, p, r] = finite3(a, "aim_deg")?;
            self.scene.set_lamp_aim(id, Euler::from_deg(y, p, r));
        }
        Ok(())
    }

    /// Switches every lamp of `group` on or off; returns how many lamps it has.
    fn set_group(&mut self, group: &str, on: bool) -> PyResult<usize> {
        match self.scene.set_group_on(group, on) {
            0 => Err(err(format!("the scene has no lamp in group {group:?}"))),
            n => Ok(n),
        }
    }

    /// One view as a float32 (height, width) array of `quantity` ("luminance": cd/m² toward
    /// the eye; "illuminance": lx on the visible surface). `backend`: "cpu" (reference ray
    /// caster), "gpu", or "auto" (the GPU where an adapter exists, else the CPU). Returns the
    /// array and the backend that rendered it.
    #[pyo3(signature = (view, quantity, backend, width, height, shadows))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments, one to one
    fn render_raw<'py>(
        &self,
        py: Python<'py>,
        view: Option<&str>,
        quantity: &str,
        backend: &str,
        width: Option<u32>,
        height: Option<u32>,
        shadows: bool,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, &'static str)> {
        let q = match quantity {
            "luminance" => Quantity::Luminance,
            "illuminance" => Quantity::Illuminance,
            other => {
                return Err(err(format!(
                    "quantity: expected \"luminance\" or \"illuminance\", found {other:?}"
                )));
            }
        };
        if !matches!(backend, "auto" | "cpu" | "gpu") {
            return Err(err(format!(
                "backend: expected \"auto\", \"cpu\" or \"gpu\", found {backend:?}"
            )));
        }
        let view = self.view(view)?;
        let (w, h) = image_size(&view, width, height)?;
        let scene = &self.scene;
        let (values, used) = py.detach(|| -> PyResult<(Vec<f32>, &'static str)> {
            if backend != "cpu" {
                let settings = live_scene::headless::FrameSettings {
                    width: w,
                    height: h,
                    shadows,
                    variant: render_gpu::Variant::Map2d,
                };
                match live_scene::headless::render_view(scene, &view, settings) {
                    Ok(img) => {
                        let v = match q {
                            Quantity::Luminance => img.luminance_cd_m2,
                            Quantity::Illuminance => img.illuminance_lx,
                        };
                        return Ok((v, "gpu"));
                    }
                    Err(live_scene::LiveError::Gpu(render_gpu::GpuError::NoAdapter(_)))
                        if backend == "auto" => {}
                    Err(e) => return Err(py_err(e)),
                }
            }
            let prepared = PreparedScene::new(scene);
            let opts = RenderOptions {
                width: w,
                height: h,
                shadows,
                per_lamp: false,
            };
            let frame = prepared.render(&view, &opts, None);
            Ok((frame.quantity(q).to_vec(), "cpu"))
        })?;
        let arr = values.into_pyarray(py).reshape([h as usize, w as usize])?;
        Ok((arr, used))
    }

    /// Illuminance (lx, every lamp that is on, shadows on) on a grid of `nv` × `nu` nodes:
    /// node (i, j) at `origin_m + i/(nu−1)·u_m + j/(nv−1)·v_m`, the receiving side along
    /// u × v; a float64 (nv, nu) array (`nightdrive grid`).
    fn grid<'py>(
        &self,
        py: Python<'py>,
        origin_m: [f64; 3],
        u_m: [f64; 3],
        v_m: [f64; 3],
        nu: usize,
        nv: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if !(1..=100_000).contains(&nu) || !(1..=100_000).contains(&nv) {
            return Err(err(format!(
                "grid: expected 1…100000 nodes along each edge, found {nu}×{nv}"
            )));
        }
        if nu * nv > 20_000_000 {
            return Err(err(format!(
                "grid: {nu}×{nv} nodes is more than 20 million"
            )));
        }
        let plane = render_cpu::grid::GridPlane {
            origin_m: DVec3::from_array(finite3(origin_m, "origin_m")?),
            u_m: DVec3::from_array(finite3(u_m, "u_m")?),
            v_m: DVec3::from_array(finite3(v_m, "v_m")?),
            nu,
            nv,
        };
        if plane.normal() == DVec3::ZERO {
            return Err(err(
                "grid: u_m and v_m must span a plane (u × v is zero)".into()
            ));
        }
        let scene = &self.scene;
        let values = py.detach(|| PreparedScene::new(scene).grid_illuminance_lx(&plane));
        values.into_pyarray(py).reshape([nv, nu])
    }

    /// Seeing distance, eye glare and oncoming veil (`analysis::sensitivity::driving_metrics`,
    /// as `nightdrive report` computes them) of a vehicle's lamps of `group`, switched on, as
    /// JSON: in the vehicle frame, on the IIHS roads (straight, left and right curves).
    #[pyo3(signature = (vehicle, group))]
    fn driving_metrics_json(
        &self,
        py: Python<'_>,
        vehicle: Option<&str>,
        group: &str,
    ) -> PyResult<String> {
        let lamps = self.group_lamps(vehicle, group)?;
        py.detach(|| {
            let at: Vec<analysis::sensitivity::LampAt<'_>> = lamps
                .iter()
                .map(|l| analysis::sensitivity::LampAt {
                    source: l as &dyn analysis::source::HvSource,
                    position_m: l.position_in_vehicle_m(),
                })
                .collect();
            let m = analysis::sensitivity::driving_metrics(
                &at,
                &analysis::seeing::SeeingSetup::default(),
                &analysis::glare::GlareSetup::default(),
                &analysis::seeing::Road::iihs(),
            );
            serde_json::to_string(&m).map_err(py_err)
        })
    }

    /// A vehicle's lamps of `group` (one, or a left/right pair), switched on, against a
    /// regulation's table as JSON (`analysis::check::CheckReport`): `aim` "as-installed" (the
    /// scene's mounting) or "regulation" (virtual aiming), H-V in the vehicle frame.
    #[pyo3(signature = (vehicle, group, regulation, aim))]
    fn check_json(
        &self,
        py: Python<'_>,
        vehicle: Option<&str>,
        group: &str,
        regulation: &str,
        aim: &str,
    ) -> PyResult<String> {
        let mode = crate::check::aim_mode(aim)?;
        let lamps = self.group_lamps(vehicle, group)?;
        if lamps.len() > 2 {
            return Err(err(format!(
                "group {group:?} has {} lamps; a check takes one lamp or a left/right pair",
                lamps.len()
            )));
        }
        py.detach(|| {
            let reg = analysis::regulation::lookup(regulation).map_err(py_err)?;
            let refs: Vec<&dyn analysis::source::HvSource> = lamps
                .iter()
                .map(|l| l as &dyn analysis::source::HvSource)
                .collect();
            let mut r = analysis::check::run_check_aimed_by(&reg, &refs, mode, &[]);
            if mode == analysis::check::AimMode::AsIs {
                r.aim.mode = "as-installed".into();
            }
            serde_json::to_string(&r).map_err(py_err)
        })
    }

    /// Replaces a lamp's photometry with the file at `path` (its placement, aim and state kept).
    fn set_lamp_file(&mut self, py: Python<'_>, lamp: &str, path: PathBuf) -> PyResult<()> {
        let id = self.lamp(lamp)?;
        let file = py.detach(|| photometry::load_file(&path)).map_err(py_err)?;
        let l = &mut self.scene.lamps[id];
        l.flux_lm = Some(file.distribution.flux_lm());
        l.distribution = std::sync::Arc::new(file.distribution);
        l.tilt = file.tilt.map(std::sync::Arc::new);
        l.file = path;
        // The setter recomputes what derives from the photometry (the tilt factor).
        let aim = l.aim();
        self.scene.set_lamp_aim(id, aim);
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "<nightdrive.Scene {} ({} vehicles, {} lamps, {} views)>",
            self.path.display(),
            self.scene.vehicles.len(),
            self.scene.lamps.len(),
            self.scene.views.len()
        )
    }
}
