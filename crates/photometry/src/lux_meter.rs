//! The virtual lux meter: illuminance at points on surfaces from one lamp placed directly in
//! world coordinates, no occlusion — what `nightdrive lux` prints and `nightdrive.lux` (Python)
//! returns, from this one code path.
//!
//! `E = f_tilt · I(d) · cos α / r²` (lx), `v = point − lamp`, `r = |v|`, `d = lamp_from_world · v`,
//! `cos α = n̂ · (−v̂)` ([`crate::illuminance::point_illuminance_lx`]), 0 where the surface faces
//! away. `f_tilt` is the file's TILT factor at the lamp's tilt (its up axis from the world's +z,
//! [`crate::tilt`]), 1 for a file without tilt data.
//!
//! The lamp is placed by `world_from_lamp = T(pos) · Rz(yaw) · Ry(pitch) · Rx(roll)`
//! ([`world_from_lamp_deg`], the z-y'-x'' rotation of [`crate::rotation`]): positive yaw turns
//! the beam left, positive pitch aims it down, positive roll puts the right side down.

use glam::{DAffine3, DMat3, DVec3};

use crate::rotation::Euler;
use crate::sample::Sampler;
use crate::tilt::{TiltTable, tilt_deg_from_up};

/// `world_from_lamp = T(position) · Rz(yaw) · Ry(pitch) · Rx(roll)`, position in metres,
/// `[yaw, pitch, roll]` in degrees (module doc).
pub fn world_from_lamp_deg(position_m: DVec3, rotation_deg: [f64; 3]) -> DAffine3 {
    let [yaw, pitch, roll] = rotation_deg;
    DAffine3::from_mat3_translation(Euler::from_deg(yaw, pitch, roll).to_rotation(), position_m)
}

/// One lamp placed for measuring: its sampler, its placement and its tilt factor there.
/// `Send + Sync`: one meter serves many threads.
#[derive(Clone, Debug)]
pub struct LuxMeter<'a> {
    sampler: &'a Sampler,
    world_from_lamp: DAffine3,
    lamp_from_world: DMat3,
    tilt_factor: f64,
}

impl<'a> LuxMeter<'a> {
    /// A meter for the lamp sampled by `sampler`, with the file's TILT table `tilt` (None for
    /// none), placed by `world_from_lamp`.
    pub fn new(sampler: &'a Sampler, tilt: Option<&TiltTable>, world_from_lamp: DAffine3) -> Self {
        let tilt_factor = tilt.map_or(1.0, |t| {
            t.multiplier_at(tilt_deg_from_up(world_from_lamp.matrix3 * DVec3::Z))
        });
        Self {
            sampler,
            world_from_lamp,
            lamp_from_world: world_from_lamp.matrix3.inverse(),
            tilt_factor,
        }
    }

    /// The TILT factor at this placement (1 without tilt data).
    pub fn tilt_factor(&self) -> f64 {
        self.tilt_factor
    }

    /// The lamp's placement.
    pub fn world_from_lamp(&self) -> &DAffine3 {
        &self.world_from_lamp
    }

    /// Illuminance in lx at `point_m` (world, metres) on a surface with normal `normal` (world,
    /// any length > 0), with the checks a user boundary needs: an error says what is wrong
    /// with the point (a zero normal, a point on the lamp), the caller says where.
    #[inline]
    pub fn lux_at(&self, point_m: DVec3, normal: DVec3) -> Result<f64, &'static str> {
        if normal.length_squared() == 0.0 {
            return Err("the normal is the zero vector");
        }
        let v = point_m - self.world_from_lamp.translation;
        if v.length_squared() == 0.0 {
            return Err("the point coincides with the lamp position (r = 0)");
        }
        let e = crate::illuminance::point_illuminance_lx(v, normal, |v| {
            self.sampler.intensity_cd(self.lamp_from_world * v)
        });
        Ok(self.tilt_factor * e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth;

    /// The meter is the sampler's own illuminance (bit for bit) times the tilt factor, and
    /// refuses a zero normal and a point on the lamp.
    #[test]
    fn meter_is_the_samplers_illuminance() {
        let dist = synth::low_beam();
        let sampler = dist.sampler();
        let xf = world_from_lamp_deg(DVec3::new(0.0, 0.3, 0.65), [2.0, 1.0, -0.5]);
        let meter = LuxMeter::new(&sampler, None, xf);
        assert_eq!(meter.tilt_factor(), 1.0);
        for k in 0..200 {
            let p = DVec3::new(5.0 + k as f64 * 0.37, -4.0 + (k % 17) as f64 * 0.5, 0.0);
            let n = DVec3::new(0.0, (k % 3) as f64 * 0.1, 1.0);
            assert_eq!(
                meter.lux_at(p, n).unwrap(),
                sampler.illuminance_lx(&xf, p, n),
                "{p}"
            );
        }
        assert!(meter.lux_at(DVec3::X, DVec3::ZERO).is_err());
        assert!(meter.lux_at(xf.translation, DVec3::Z).is_err());
    }

    /// Signs of the placement: yaw +30° takes the beam axis left (+y), roll +15° lifts +y.
    #[test]
    fn placement_signs() {
        let fwd = world_from_lamp_deg(DVec3::ZERO, [30.0, 0.0, 0.0]).transform_vector3(DVec3::X);
        assert!(fwd.y > 0.49 && fwd.x > 0.86, "{fwd}");
        let down = world_from_lamp_deg(DVec3::ZERO, [0.0, 10.0, 0.0]).transform_vector3(DVec3::X);
        assert!(down.z < -0.17, "{down}");
    }
}
