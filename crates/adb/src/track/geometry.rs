//! The road and the stimulus vehicle of a scenario, in the world frame (x east, y north, z up).
//!
//! The centre line starts at the origin heading +x. On a curve of radius R it is a circle about
//! (0, R) for a left curve and (0, −R) for a right one; a lane at lateral offset o (positive
//! left) is the concentric circle of radius R − o (left curve) or R + o (right curve). A point is
//! placed by the centre line's station s (angle φ = s / R) and its offset:
//!
//! ```text
//! straight:    p = (s, o),                        heading 0
//! left curve:  p = (0, R) + (R − o)(sin φ, −cos φ),  heading +φ
//! right curve: p = (0, −R) + (R + o)(sin φ, cos φ),  heading −φ
//! ```
//!
//! The ego vehicle drives the right lane (offset −w/2, right-hand traffic); an oncoming stimulus
//! stands in the left lane (+w/2) facing it, a preceding one in the ego's lane facing away, both
//! at station 0 and not moving (the implementation the scenarios come from scores the range to a
//! fixed fixture; no stimulus speed is given anywhere we could read).

use glam::{DMat4, DVec2, DVec3};

use super::scenario::{Road, Scenario, Stimulus};

/// A stimulus vehicle's photometer: where it is and which way its aperture faces.
#[derive(Clone, Debug, PartialEq)]
pub struct Photometer {
    pub name: &'static str,
    /// In the stimulus vehicle's frame (x forward, y left, z up; origin on the ground below the
    /// front axle), m.
    pub position_m: DVec3,
    /// The aperture's normal in the stimulus frame: +x (forward) for an oncoming vehicle, −x
    /// (rearward) for a preceding one, square to its long axis.
    pub normal: DVec3,
}

/// The oncoming stimulus's photometer: the driver's eye, 1.9 m behind the front axle, 0.37 m
/// left of the centre line, 1.2 m up (the scene format's default eye point).
pub fn oncoming_photometers() -> Vec<Photometer> {
    vec![Photometer {
        name: "driver's eye",
        position_m: DVec3::new(-1.9, 0.37, 1.2),
        normal: DVec3::X,
    }]
}

/// The preceding stimulus's photometers: both exterior mirrors (1.2 m behind the front axle,
/// ±1.0 m, 1.0 m up) and just behind the rear window, centred on the interior mirror (3.3 m
/// behind the front axle, on the centre line, 1.25 m up), all facing rearward.
pub fn preceding_photometers() -> Vec<Photometer> {
    let back = -DVec3::X;
    vec![
        Photometer {
            name: "left mirror",
            position_m: DVec3::new(-1.2, 1.0, 1.0),
            normal: back,
        },
        Photometer {
            name: "right mirror",
            position_m: DVec3::new(-1.2, -1.0, 1.0),
            normal: back,
        },
        Photometer {
            name: "rear window",
            position_m: DVec3::new(-3.3, 0.0, 1.25),
            normal: back,
        },
    ]
}

/// What the ego's camera detects of the stimulus and the law keeps out of the beam: the
/// photometers and the lamps facing the ego (headlamps 0.7 m ahead of the front axle, ±0.7 m,
/// 0.65 m up; rear lamps 3.5 m behind it, ±0.75 m, 0.8 m up), stimulus frame.
pub fn protected_points(stimulus: Stimulus) -> Vec<DVec3> {
    match stimulus {
        Stimulus::Oncoming => {
            let mut p: Vec<DVec3> = oncoming_photometers()
                .iter()
                .map(|f| f.position_m)
                .collect();
            p.push(DVec3::new(0.7, 0.7, 0.65));
            p.push(DVec3::new(0.7, -0.7, 0.65));
            p
        }
        Stimulus::Preceding => {
            let mut p: Vec<DVec3> = preceding_photometers()
                .iter()
                .map(|f| f.position_m)
                .collect();
            p.push(DVec3::new(-3.5, 0.75, 0.8));
            p.push(DVec3::new(-3.5, -0.75, 0.8));
            p
        }
    }
}

/// A scenario's road laid out (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Centre-line radius, None on a straight.
    pub radius_m: Option<f64>,
    pub left: bool,
    pub lane_width_m: f64,
}

impl Layout {
    pub fn new(scenario: &Scenario, lane_width_m: f64) -> Self {
        let left = matches!(scenario.road, Road::Curve { left: true, .. });
        Self {
            radius_m: scenario.radius_m(),
            left,
            lane_width_m,
        }
    }

    /// The ego lane's offset (m, positive left).
    pub fn ego_offset_m(&self) -> f64 {
        -0.5 * self.lane_width_m
    }

    /// Position (m) and heading (rad, from +x toward +y) at centre-line station `s_m`, offset
    /// `offset_m`.
    pub fn pose(&self, s_m: f64, offset_m: f64) -> (DVec2, f64) {
        match self.radius_m {
            None => (DVec2::new(s_m, offset_m), 0.0),
            Some(r) => {
                let phi = s_m / r;
                if self.left {
                    let rho = r - offset_m;
                    (DVec2::new(rho * phi.sin(), r - rho * phi.cos()), phi)
                } else {
                    let rho = r + offset_m;
                    (DVec2::new(rho * phi.sin(), -r + rho * phi.cos()), -phi)
                }
            }
        }
    }

    /// Centre-line metres per metre driven along the lane at `offset_m`.
    pub fn station_per_lane_m(&self, offset_m: f64) -> f64 {
        match self.radius_m {
            None => 1.0,
            Some(r) => {
                let rho = if self.left {
                    r - offset_m
                } else {
                    r + offset_m
                };
                r / rho
            }
        }
    }

    /// The stimulus vehicle's `world_from_vehicle`.
    pub fn world_from_stimulus(&self, stimulus: Stimulus) -> DMat4 {
        let (offset, turn) = match stimulus {
            Stimulus::Oncoming => (0.5 * self.lane_width_m, std::f64::consts::PI),
            Stimulus::Preceding => (self.ego_offset_m(), 0.0),
        };
        let (p, heading) = self.pose(0.0, offset);
        DMat4::from_translation(p.extend(0.0)) * DMat4::from_rotation_z(heading + turn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::scenario::SCENARIOS;

    #[test]
    fn lanes_are_concentric_and_headings_follow_the_curve() {
        let s = &SCENARIOS[1]; // left curve, R 100 m
        let l = Layout::new(s, 3.6);
        let (p, h) = l.pose(100.0 * std::f64::consts::FRAC_PI_2, -1.8);
        // A quarter turn left on the 101.8 m circle about (0, 100): at (101.8, 100), heading 90°.
        assert!((p - DVec2::new(101.8, 100.0)).length() < 1e-9, "{p}");
        assert!((h - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let r = Layout::new(&SCENARIOS[4], 3.6); // right curve, R 230 m
        let (p, h) = r.pose(230.0 * 0.1, -1.8);
        // Inner lane of a right curve: radius 228.2 m about (0, −230).
        assert!(((p - DVec2::new(0.0, -230.0)).length() - 228.2).abs() < 1e-9);
        assert!((h + 0.1).abs() < 1e-12);
        // The oncoming stimulus faces the ego: its forward axis is −x at station 0.
        let w = l.world_from_stimulus(Stimulus::Oncoming);
        assert!((w.transform_vector3(DVec3::X) + DVec3::X).length() < 1e-12);
        assert!((w.w_axis.truncate() - DVec3::new(0.0, 1.8, 0.0)).length() < 1e-12);
    }
}
