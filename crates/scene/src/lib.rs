//! nightdrive scenes: everything a renderer or an analysis needs to know about the world, with no
//! rendering in it.
//!
//! - [`load`] reads a scene file (TOML, `docs/scene-format.md`) into a resolved [`Scene`]:
//!   world-space triangle meshes with one material each, materials, every lamp of every vehicle
//!   and every fixed luminaire with its `world_from_lamp`, vehicles, and named views.
//! - [`transform`]: Tait–Bryan (z-y'-x'', ISO 8855) ↔ matrix, aim in percent, H-V angles.
//! - [`material`]: the one night-time luminance model both renderers follow.
//! - [`road`]: procedural centre lines (straight, arc, clothoid) and road meshes.
//!
//! Units: metres, radians inside (degrees only in files), cd, lx, cd/m². World frame: x east,
//! y north, z up. Vehicle and lamp frames: x forward, y left, z up. Transforms are `dest_from_src`.

#![forbid(unsafe_code)]

pub mod cutoff;
pub mod error;
pub mod format;
mod furniture;
mod gltf_check;
pub mod gltf_import;
pub mod lamp;
mod load;
pub mod material;
pub mod mesh;
pub mod opendrive;
pub mod road;
pub mod transform;
pub mod vehicle;
pub mod view;

use std::path::PathBuf;

use glam::DVec3;

pub use error::{ImportError, InvalidValue, Location, SceneError, UnknownName};
pub use lamp::{Adaptive, FrameMapping, LampColor, LampId, LampInstance, PhotometricFrame};
pub use load::{load, load_str};
pub use material::{LampLens, Material, MaterialId, MaterialKind, ShadingGeometry};
pub use mesh::Mesh;
pub use road::Alignment;
pub use transform::Euler;
pub use vehicle::{Vehicle, VehicleId, VehiclePose};
pub use view::{Projection, View, ViewKind};

/// Light that is there without any lamp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment {
    /// Luminance of the sky seen where no geometry is hit (cd/m²).
    pub sky_luminance_cd_m2: f64,
    /// Uniform ambient illuminance on every surface (lx); a renderer adds `ρ_d · E / π`.
    pub ambient_illuminance_lx: f64,
}

impl Default for Environment {
    fn default() -> Self {
        Self {
            sky_luminance_cd_m2: 0.001,
            ambient_illuminance_lx: 0.0,
        }
    }
}

/// Something worth telling the user that did not stop the load.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneWarning {
    pub at: Location,
    pub message: String,
}

/// A resolved scene, ready to render.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    pub name: String,
    pub description: String,
    /// The file it was loaded from.
    pub source: Option<PathBuf>,
    /// Every file read (scene files, includes, lamps, models), for watching and summaries.
    pub files: Vec<PathBuf>,
    /// World-space triangle meshes, one material each.
    pub meshes: Vec<Mesh>,
    pub materials: Vec<Material>,
    /// Every lamp: vehicle lamps and fixed luminaires.
    pub lamps: Vec<LampInstance>,
    pub vehicles: Vec<Vehicle>,
    pub views: Vec<View>,
    pub environment: Environment,
    /// The procedural road's centre line, when the scene has one.
    pub road: Option<Alignment>,
    /// Map coordinates of the world origin (m): an imported OpenDRIVE map is shifted by −this so
    /// world coordinates stay small (f32 on GPUs). Zero for procedural scenes.
    pub map_origin_m: DVec3,
    pub warnings: Vec<SceneWarning>,
}

impl Scene {
    /// Total triangle count.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(Mesh::triangle_count).sum()
    }

    pub fn material_by_name(&self, name: &str) -> Option<MaterialId> {
        self.materials.iter().position(|m| m.name == name)
    }

    pub fn view_by_name(&self, name: &str) -> Option<&View> {
        self.views.iter().find(|v| v.name == name)
    }

    pub fn vehicle_by_name(&self, name: &str) -> Option<VehicleId> {
        self.vehicles.iter().position(|v| v.name == name)
    }

    pub fn lamp_by_name(&self, name: &str) -> Option<LampId> {
        self.lamps.iter().position(|l| l.name == name)
    }

    /// Names of every view, in order.
    pub fn view_names(&self) -> Vec<&str> {
        self.views.iter().map(|v| v.name.as_str()).collect()
    }

    /// Index of the view called `name`, or an error that lists the scene's views.
    pub fn view_index(&self, name: &str) -> Result<usize, UnknownName> {
        self.views
            .iter()
            .position(|v| v.name == name)
            .ok_or_else(|| UnknownName {
                what: "view",
                name: name.to_string(),
                known: self.view_names().iter().map(|s| s.to_string()).collect(),
            })
    }

    /// Moves a vehicle: updates its `world_from_vehicle`, the `world_from_lamp` of its lamps, its
    /// body meshes and the views riding on it. Cheap (no reload); the viewer and simulator call
    /// it per frame. Out-of-range ids are ignored.
    pub fn set_vehicle_pose(&mut self, vehicle: VehicleId, pose: VehiclePose) {
        let Some(v) = self.vehicles.get_mut(vehicle) else {
            return;
        };
        v.pose = pose;
        v.world_from_vehicle = pose.world_from_vehicle();
        let w = v.world_from_vehicle;
        for &l in &v.lamps {
            if let Some(lamp) = self.lamps.get_mut(l) {
                lamp.update_world(&w);
            }
        }
        for (&mi, local) in v.body_meshes.iter().zip(&v.body_local) {
            if let Some(m) = self.meshes.get_mut(mi) {
                *m = local.transformed(&w);
            }
        }
        for view in self.views.iter_mut().filter(|x| x.vehicle == Some(vehicle)) {
            view.world_from_camera = w * view.parent_from_camera;
        }
    }

    /// Re-aims lamp `lamp` in its parent frame (vehicle or world) and updates its derived
    /// transforms and tilt factor. Out-of-range ids are ignored.
    pub fn set_lamp_aim(&mut self, lamp: LampId, aim: Euler) {
        let Some(l) = self.lamps.get(lamp) else {
            return;
        };
        let world_from_parent = l
            .vehicle
            .and_then(|v| self.vehicles.get(v))
            .map_or(glam::DMat4::IDENTITY, |v| v.world_from_vehicle);
        self.lamps[lamp].set_aim(aim, &world_from_parent);
    }

    /// Commands adaptive lamp `lamp` (segment levels or a pixel image); refused for a plain lamp,
    /// an out-of-range id, or a state that does not fit the lamp's model.
    pub fn set_lamp_adaptive_state(
        &mut self,
        lamp: LampId,
        state: photometry::adaptive::AdaptiveState,
    ) -> Result<(), photometry::adaptive::AdaptiveError> {
        match self.lamps.get_mut(lamp) {
            Some(l) => l.set_adaptive_state(state),
            None => Err(photometry::adaptive::AdaptiveError::WrongControl {
                expected: "a lamp of the scene",
                found: "a lamp id past the last lamp",
            }),
        }
    }

    /// Sets lamp `lamp`'s colour (and its working-space RGB). Out-of-range ids are ignored.
    pub fn set_lamp_color(&mut self, lamp: LampId, color: LampColor) {
        if let Some(l) = self.lamps.get_mut(lamp) {
            l.set_color(color);
        }
    }

    /// Switches every lamp of `group` (e.g. "low-beam", "high-beam") on or off; returns how many.
    pub fn set_group_on(&mut self, group: &str, on: bool) -> usize {
        let mut n = 0;
        for l in self.lamps.iter_mut().filter(|l| l.group == group) {
            l.on = on;
            n += 1;
        }
        n
    }
}
