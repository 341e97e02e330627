//! OSI's object frame onto nightdrive's vehicle frame (`docs/conventions.md`, "ASAM OSI
//! frames").
//!
//! Both are right-handed with x forward, y left, z up, and both rotate z-y'-x'' with the
//! right-hand rule (`osi_common.proto`, `Orientation3d`: "yaw first (around the z-axis), pitch
//! second (around the new y-axis) and roll third (around the new x-axis)", DIN ISO 8855), so
//! OSI's yaw, pitch and roll are nightdrive's, in radians: positive pitch is nose down in both.
//! Only the origins differ:
//!
//! - OSI `base.position` is the centre of the bounding box (`osi_common.proto`, `BaseMoving`:
//!   "the center (x,y,z) of the bounding box"), in the world;
//! - nightdrive's vehicle origin is on the ground below the middle of the front axle.
//!
//! So `world_from_vehicle = world_from_osi_object · osi_object_from_vehicle`, where
//! `osi_object_from_vehicle` is the translation to the front axle's middle on the box's floor:
//! `(f.x, f.y, −height / 2)` with `f` = `vehicle_attributes.bbcenter_to_front`
//! (`osi_object.proto`, `VehicleAttributes`; the floor of the box is the tyres' contact plane).
//! A sender that gives only `bbcenter_to_rear` (`r`) gets `(r.x + wheelbase_m, r.y)`, one that
//! gives neither `(length / 2 − front_overhang_m, 0)`, both from [`VehicleGeometryDefaults`].

use glam::{DAffine3, DMat3, DVec3};

use crate::messages::{BaseMoving, MovingObject};

/// What a sender may leave out about where a vehicle's front axle is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleGeometryDefaults {
    /// Front axle ahead of the rear axle, m, for senders that give `bbcenter_to_rear` only.
    pub wheelbase_m: f64,
    /// Front of the bounding box ahead of the front axle, m, for senders that give neither
    /// axle.
    pub front_overhang_m: f64,
}

impl Default for VehicleGeometryDefaults {
    /// A mid-size car: 2.7 m wheelbase, 0.9 m front overhang.
    fn default() -> Self {
        Self {
            wheelbase_m: 2.7,
            front_overhang_m: 0.9,
        }
    }
}

/// `R = Rz(yaw) · Ry(pitch) · Rx(roll)` from OSI's `Orientation3d` (rad; unset angles are 0):
/// `photometry::rotation`, nightdrive's one implementation of the convention, through
/// `sim_link::rotation_zyx`.
pub fn world_from_osi_object_rotation(yaw_rad: f64, pitch_rad: f64, roll_rad: f64) -> DMat3 {
    sim_link::rotation_zyx(
        yaw_rad.to_degrees(),
        pitch_rad.to_degrees(),
        roll_rad.to_degrees(),
    )
}

/// OSI's object frame (origin the bounding-box centre) in the world, from `base`.
pub fn world_from_osi_object(base: &BaseMoving) -> DAffine3 {
    let o = base.orientation.clone().unwrap_or_default();
    let r = world_from_osi_object_rotation(
        o.yaw.unwrap_or(0.0),
        o.pitch.unwrap_or(0.0),
        o.roll.unwrap_or(0.0),
    );
    let t = base
        .position
        .as_ref()
        .map(|p| p.to_dvec3())
        .unwrap_or(DVec3::ZERO);
    DAffine3::from_mat3_translation(r, t)
}

/// nightdrive's vehicle origin (ground, below the middle of the front axle) in OSI's object
/// frame: a translation only (the axes agree).
pub fn osi_object_from_vehicle(
    object: &MovingObject,
    defaults: &VehicleGeometryDefaults,
) -> DAffine3 {
    let dim = object
        .base
        .as_ref()
        .and_then(|b| b.dimension.clone())
        .unwrap_or_default();
    let half_height_m = dim.height.unwrap_or(0.0) / 2.0;
    let attrs = object.vehicle_attributes.as_ref();
    let front = attrs.and_then(|a| a.bbcenter_to_front.as_ref());
    let rear = attrs.and_then(|a| a.bbcenter_to_rear.as_ref());
    let (x, y) = match (front, rear) {
        (Some(f), _) => (f.x.unwrap_or(0.0), f.y.unwrap_or(0.0)),
        (None, Some(r)) => (
            r.x.unwrap_or(0.0) + defaults.wheelbase_m,
            r.y.unwrap_or(0.0),
        ),
        (None, None) => (
            dim.length.unwrap_or(0.0) / 2.0 - defaults.front_overhang_m,
            0.0,
        ),
    };
    DAffine3::from_translation(DVec3::new(x, y, -half_height_m))
}

/// `world_from_vehicle = world_from_osi_object · osi_object_from_vehicle`.
pub fn world_from_vehicle(object: &MovingObject, defaults: &VehicleGeometryDefaults) -> DAffine3 {
    let base = object.base.clone().unwrap_or_default();
    world_from_osi_object(&base) * osi_object_from_vehicle(object, defaults)
}

/// The pose sim-link's receiver holds for a vehicle: the vehicle origin in the world, OSI's
/// angles in degrees, and the speed along the vehicle's x (`base.velocity` projected on it;
/// OSI's velocity is the bounding-box centre's, in the world). Steering is 0: OSI's
/// `steering_wheel_angle` is the hand wheel's, not the road wheels'.
pub fn pose(object: &MovingObject, defaults: &VehicleGeometryDefaults) -> sim_link::receiver::Pose {
    let base = object.base.clone().unwrap_or_default();
    let o = base.orientation.clone().unwrap_or_default();
    let w = world_from_vehicle(object, defaults);
    let forward = w.matrix3 * DVec3::X;
    let speed_mps = base
        .velocity
        .as_ref()
        .map(|v| v.to_dvec3().dot(forward))
        .unwrap_or(0.0);
    sim_link::receiver::Pose {
        position_m: w.translation,
        yaw_deg: o.yaw.unwrap_or(0.0).to_degrees(),
        pitch_deg: o.pitch.unwrap_or(0.0).to_degrees(),
        roll_deg: o.roll.unwrap_or(0.0).to_degrees(),
        speed_mps,
        steering_deg: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::{Dimension3d, Orientation3d, Vector3d, VehicleAttributes};
    use std::f64::consts::FRAC_PI_2;

    fn v(x: f64, y: f64, z: f64) -> Option<Vector3d> {
        Some(Vector3d::from_dvec3(DVec3::new(x, y, z)))
    }

    /// A 4.6 × 1.8 × 1.4 m car: front axle 1.4 m ahead of the box centre, rear axle 1.3 m
    /// behind it, both 0.4 m below it.
    fn car(position: Option<Vector3d>, yaw: f64, pitch: f64) -> MovingObject {
        MovingObject {
            base: Some(BaseMoving {
                dimension: Some(Dimension3d {
                    length: Some(4.6),
                    width: Some(1.8),
                    height: Some(1.4),
                }),
                position,
                orientation: Some(Orientation3d {
                    roll: Some(0.0),
                    pitch: Some(pitch),
                    yaw: Some(yaw),
                }),
                velocity: v(0.0, 20.0, 0.0),
            }),
            vehicle_attributes: Some(VehicleAttributes {
                bbcenter_to_front: v(1.4, 0.0, -0.4),
                bbcenter_to_rear: v(-1.3, 0.0, -0.4),
                ..Default::default()
            }),
            ..Default::default()
        }
    }

    fn close(a: DVec3, b: DVec3) {
        assert!((a - b).length() < 1e-12, "{a} != {b}");
    }

    #[test]
    fn unrotated_vehicle_origin_is_front_axle_on_the_box_floor() {
        let p = pose(&car(v(10.0, 5.0, 0.7), 0.0, 0.0), &Default::default());
        close(p.position_m, DVec3::new(11.4, 5.0, 0.0));
    }

    /// Yawed 90° (facing world +y, north): the front axle, 1.4 m ahead of the centre, is 1.4 m
    /// north of it; the speed along the heading is the full 20 m/s northward velocity.
    #[test]
    fn yawed_90_degrees() {
        let p = pose(&car(v(10.0, 5.0, 0.7), FRAC_PI_2, 0.0), &Default::default());
        close(p.position_m, DVec3::new(10.0, 6.4, 0.0));
        assert!((p.yaw_deg - 90.0).abs() < 1e-12);
        assert!((p.speed_mps - 20.0).abs() < 1e-9, "{}", p.speed_mps);
    }

    /// Pitched 0.1 rad nose down (positive pitch, right-hand rule about y = left): the front
    /// axle point (1.4, 0, −0.7) in the object frame goes to
    /// (1.4 cos θ − 0.7 sin θ, 0, −1.4 sin θ − 0.7 cos θ) about the centre, worked by hand:
    /// Ry(θ)·(x, 0, z) = (x cos θ + z sin θ, 0, −x sin θ + z cos θ).
    #[test]
    fn pitched_nose_down() {
        let th: f64 = 0.1;
        let p = pose(&car(v(0.0, 0.0, 0.7), 0.0, th), &Default::default());
        let expect = DVec3::new(
            1.4 * th.cos() - 0.7 * th.sin(),
            0.0,
            0.7 - 1.4 * th.sin() - 0.7 * th.cos(),
        );
        close(p.position_m, expect);
        assert!(p.position_m.z < 0.0, "nose down puts the front axle lower");
        assert!((p.pitch_deg - th.to_degrees()).abs() < 1e-12);
        // The vehicle's forward axis dips: what sim-link's Pose says, the same rotation.
        assert!(p.forward().z < 0.0);
    }

    #[test]
    fn fallbacks_when_the_axles_are_not_given() {
        let d = VehicleGeometryDefaults::default();
        let mut c = car(v(0.0, 0.0, 0.7), 0.0, 0.0);
        c.vehicle_attributes.as_mut().unwrap().bbcenter_to_front = None;
        close(pose(&c, &d).position_m, DVec3::new(-1.3 + 2.7, 0.0, 0.0));
        c.vehicle_attributes = None;
        close(pose(&c, &d).position_m, DVec3::new(2.3 - 0.9, 0.0, 0.0));
    }

    /// The composition is the one a plain point transform gives: a point given in the vehicle
    /// frame lands where the box-centre frame puts it.
    #[test]
    fn composition_agrees_with_point_transform() {
        let c = car(v(3.0, -4.0, 0.9), 0.7, -0.05);
        let d = VehicleGeometryDefaults::default();
        let w = world_from_vehicle(&c, &d);
        let lamp_in_vehicle = DVec3::new(0.75, 0.62, 0.65);
        let lamp_in_object = DVec3::new(1.4, 0.0, -0.7) + lamp_in_vehicle;
        let via_object =
            world_from_osi_object(c.base.as_ref().unwrap()).transform_point3(lamp_in_object);
        close(w.transform_point3(lamp_in_vehicle), via_object);
        let p = pose(&c, &d);
        close(
            p.world_from_vehicle().transform_point3(lamp_in_vehicle),
            via_object,
        );
    }
}
