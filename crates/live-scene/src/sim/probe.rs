//! [`ProbeSink`]: illuminance at road probe points instead of an image, so `serve` runs and
//! answers deterministically without a GPU.

use glam::DVec3;
use sim_link::server::{FrameInput, FrameOutput, FrameSink, SinkError};

use super::SimRig;

/// Illuminance (lx) on the road at points ahead of the own vehicle's scene position, from every
/// lamp of the scene with its current state (no occlusion). The frame checksum hashes these
/// values. The file's TILT factor is not applied here (the stand-in's figures are its own).
pub struct ProbeSink {
    rig: SimRig,
    probes_m: Vec<DVec3>,
}

impl ProbeSink {
    pub fn new(rig: SimRig) -> Self {
        let w = rig.live().scene().vehicles[rig.own()].world_from_vehicle;
        // Lane centre and 2 m either side, 10 … 75 m ahead, on the ground (vehicle frame z = 0).
        let probes_m = [10.0, 25.0, 50.0, 75.0]
            .iter()
            .flat_map(|x| [-2.0, 0.0, 2.0].map(|y| w.transform_point3(DVec3::new(*x, y, 0.0))))
            .collect();
        ProbeSink { rig, probes_m }
    }

    /// The rig (tests look at its scene).
    pub fn rig(&self) -> &SimRig {
        &self.rig
    }

    /// The rig, to apply a state by hand (tests).
    pub fn rig_mut(&mut self) -> &mut SimRig {
        &mut self.rig
    }

    /// Number of probe points.
    pub fn probe_count(&self) -> usize {
        self.probes_m.len()
    }

    /// Illuminance of every lamp at every probe, lamp-major (lx), on the ground (normal +z).
    pub fn illuminance(&self) -> Vec<f64> {
        let scene = self.rig.live().scene();
        let mut out = Vec::with_capacity(scene.lamps.len() * self.probes_m.len());
        for lamp in &scene.lamps {
            let origin = lamp.world_position_m();
            for p in &self.probes_m {
                let d = *p - origin;
                out.push(photometry::illuminance::point_illuminance_lx(
                    d,
                    DVec3::Z,
                    |d| lamp.intensity_cd(d),
                ));
            }
        }
        out
    }
}

impl FrameSink for ProbeSink {
    fn render(&mut self, input: &FrameInput<'_>) -> Result<FrameOutput, SinkError> {
        self.rig.apply(input.state);
        let e = self.illuminance();
        Ok(FrameOutput {
            checksum: sim_link::probe::checksum(&vec![e]),
        })
    }

    fn counts(&self) -> sim_link::server::SinkCounts {
        self.rig.counts()
    }
}
