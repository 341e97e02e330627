//! Vehicles: pose in the world, lamps, driver's eye, body meshes.

use glam::{DMat4, DVec3};
use serde::{Deserialize, Serialize};

use crate::mesh::Mesh;
use crate::transform::{Euler, parent_from_child};

/// Index into [`crate::Scene::vehicles`].
pub type VehicleId = usize;

/// Where a vehicle stands. The vehicle frame (ISO 8855): x forward, y left, z up, origin on the
/// ground below the middle of the front axle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct VehiclePose {
    /// Origin of the vehicle frame in world coordinates (m).
    pub position_m: DVec3,
    /// Static attitude (positive yaw left, positive pitch nose DOWN, positive roll right side down).
    pub attitude: Euler,
    /// Extra pitch from load or braking (rad, positive nose down), added to `attitude.pitch_rad`.
    pub dynamic_pitch_rad: f64,
}

impl VehiclePose {
    /// `world_from_vehicle = T(position) · Rz(yaw) · Ry(pitch + dynamic_pitch) · Rx(roll)`.
    pub fn world_from_vehicle(&self) -> DMat4 {
        let mut e = self.attitude;
        e.pitch_rad += self.dynamic_pitch_rad;
        parent_from_child(self.position_m, e)
    }
}

/// A vehicle in the resolved scene.
#[derive(Clone, Debug)]
pub struct Vehicle {
    pub name: String,
    pub pose: VehiclePose,
    /// Cached [`VehiclePose::world_from_vehicle`].
    pub world_from_vehicle: DMat4,
    /// Its lamps (indices into [`crate::Scene::lamps`]).
    pub lamps: Vec<usize>,
    /// Driver's eye point in the vehicle frame (m).
    pub eye_m: DVec3,
    /// Its body meshes (indices into [`crate::Scene::meshes`]) ...
    pub body_meshes: Vec<usize>,
    /// ... and the same meshes in the VEHICLE frame, from which they are re-posed.
    pub body_local: Vec<Mesh>,
}

impl Vehicle {
    /// Axis-aligned bounds (min, max) of the body meshes in the VEHICLE frame, m; `None` without
    /// a body.
    pub fn body_bounds_m(&self) -> Option<(DVec3, DVec3)> {
        self.body_local
            .iter()
            .filter_map(Mesh::bounds_m)
            .reduce(|(lo, hi), (a, b)| (lo.min(a), hi.max(b)))
    }
}
