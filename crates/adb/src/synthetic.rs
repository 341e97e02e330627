//! The built-in synthetic ADB vehicle: what `nightdrive adb-test --synthetic-ego` tests, and the
//! lamp the unit tests use. Closed-form lamps only (`photometry::synth`), so it needs no file.
//!
//! - **Matrix high beam** ([`matrix_high_beam`]): the synthetic driving beam
//!   (`photometry::synth::high_beam`, 50 000 cd peak on H-V) cut into 62 segments that are H-V
//!   windows of it, each the full height (V −90…90°): 60 columns 1° wide from H −30° to +30°,
//!   and one wide segment on each side (H −90…−30° and 30…90°). All at level 1 it is the
//!   synthetic high beam.
//! - **Vehicle** ([`ego_scene`]): "ego" at the world origin with a pair of synthetic low beams
//!   (`photometry::synth::low_beam`, cut-off 0.57° down) at x 0.7 m, y ±0.7 m, z 0.65 m, and a
//!   pair of matrix high beams at x 0.7 m, y ±0.55 m, z 0.68 m, all aimed straight ahead, all
//!   on. The low beams are always on (an ADB adds to the lower beam); the law drives the matrix
//!   modules.

use std::sync::Arc;

use glam::{DMat4, DVec3};
use photometry::adaptive::{AdaptiveModel, HvWindow, Segment};
use scene::{Euler, LampInstance, PhotometricFrame, Scene, Vehicle, VehiclePose};

/// The low beams' aim below the file's own (pitch, positive down), degrees: their cut-off
/// (0.57° down in the file) sits at 1.07° down, 1.9 %.
pub const LOW_BEAM_PITCH_DEG: f64 = 0.5;

/// The column edges of [`matrix_high_beam`] (degrees of H): −90, −30, −29, …, 30, 90.5 (the last
/// edge past 90° so that H = 90° is inside the last segment).
pub fn matrix_edges_deg() -> Vec<f64> {
    let mut e = vec![-90.0];
    e.extend((-30..=30).map(f64::from));
    e.push(90.5);
    e
}

/// The synthetic matrix high beam (module docs).
pub fn matrix_high_beam() -> AdaptiveModel {
    let file = Arc::new(photometry::synth::high_beam());
    let edges = matrix_edges_deg();
    let segments = edges
        .windows(2)
        .enumerate()
        .map(|(k, w)| Segment {
            name: format!("s{k:02}"),
            distribution: file.clone(),
            window: Some(HvWindow::new([w[0], w[1]], [-90.0, 90.0]).expect("valid columns")),
        })
        .collect();
    AdaptiveModel::segmented(segments).expect("62 segments")
}

/// The synthetic ADB vehicle as a scene with one vehicle, "ego" (module docs).
pub fn ego_scene() -> Scene {
    let world_from_vehicle = DMat4::IDENTITY;
    let low = Arc::new(photometry::synth::low_beam());
    let high = Arc::new(photometry::synth::high_beam());
    let mut lamps = Vec::new();
    for (side, sign) in [("left", 1.0), ("right", -1.0)] {
        let mut l = LampInstance::new(
            &format!("ego/low-beam-{side}"),
            low.clone(),
            DVec3::new(0.7, sign * 0.7, 0.65),
            Euler::new(0.0, LOW_BEAM_PITCH_DEG.to_radians(), 0.0),
            PhotometricFrame::default(),
            Some(0),
            &world_from_vehicle,
        );
        l.group = "low-beam".into();
        lamps.push(l);
    }
    for (side, sign) in [("left", 1.0), ("right", -1.0)] {
        let mut l = LampInstance::new(
            &format!("ego/matrix-{side}"),
            high.clone(),
            DVec3::new(0.7, sign * 0.55, 0.68),
            Euler::default(),
            PhotometricFrame::default(),
            Some(0),
            &world_from_vehicle,
        )
        .with_adaptive(matrix_high_beam());
        l.group = "high-beam".into();
        lamps.push(l);
    }
    Scene {
        name: "synthetic ADB vehicle".into(),
        description: "built in: synthetic low beams and 62-segment matrix high beams".into(),
        vehicles: vec![Vehicle {
            name: "ego".into(),
            pose: VehiclePose::default(),
            world_from_vehicle,
            lamps: (0..lamps.len()).collect(),
            eye_m: DVec3::new(-1.9, 0.37, 1.2),
            body_meshes: Vec::new(),
            body_local: Vec::new(),
        }],
        lamps,
        ..Scene::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use photometry::frame::direction_from_hv_deg;

    #[test]
    fn the_matrix_fully_on_is_the_high_beam() {
        let m = matrix_high_beam();
        let hb = photometry::synth::high_beam();
        let s = m.sampler();
        let full = m.full_state();
        for h in [
            -89.0, -45.0, -30.0, -10.5, -0.1, 0.0, 2.0, 29.99, 30.0, 60.0, 90.0,
        ] {
            for v in [-10.0, 0.0, 3.0] {
                let d = direction_from_hv_deg(h, v);
                let (a, b) = (s.intensity_cd(&full, d), hb.intensity_cd(d));
                assert!(
                    (a - b).abs() <= 1e-9 * b.max(1.0),
                    "H {h} V {v}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn the_ego_scene_has_two_adaptive_lamps_on_one_vehicle() {
        let s = ego_scene();
        assert_eq!(s.vehicles.len(), 1);
        assert_eq!(s.lamps.iter().filter(|l| l.adaptive().is_some()).count(), 2);
        assert!(s.lamps.iter().all(|l| l.vehicle == Some(0) && l.on));
    }
}
