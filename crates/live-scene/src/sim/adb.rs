//! [`AdbDriver`]: the glare-free high beam (`adb::law`) on a live scene. The law commands the own
//! vehicle's adaptive lamps from road users to protect: a detection list, or the scene's other
//! vehicles as they stand ([`traffic_detections`]).

pub use adb::law::{ControlledLamp, Detection, DimRegion, Law, LawConfig, LawError};
use glam::{DMat4, DVec3};
use photometry::adaptive::AdaptiveState;
use scene::{LampId, Scene, Vehicle, VehicleId};

use crate::LiveScene;

/// Height of a vehicle's rear lamps above the ground, m, and how far inside its body's sides they
/// sit (a body of the scene's box or glTF kind).
const REAR_LAMP_HEIGHT_M: f64 = 0.8;
const REAR_LAMP_INSET_M: f64 = 0.15;
/// Bounds shorter than this are a vehicle's lamp lenses alone, not a body, m.
const MIN_BODY_LENGTH_M: f64 = 1.0;
/// Rear lamps of a vehicle without a body: 3.5 m behind its front axle, ±0.75 m (the track test's
/// stimulus, `adb::track::geometry`).
const DEFAULT_REAR_LAMP_M: DVec3 = DVec3::new(-3.5, 0.75, REAR_LAMP_HEIGHT_M);

/// The points of scene vehicle `v` that a glare-free high beam keeps out of the beam, in `v`'s
/// own frame: its driver's eye (`eye_m`), each of its lamps (an oncoming car's headlamps) and two
/// rear lamps (at the back of its body, 0.15 m inside its sides, 0.8 m up, or 3.5 m behind the
/// front axle and ±0.75 m without a body).
pub fn protected_points_m(scene: &Scene, v: &Vehicle) -> Vec<DVec3> {
    let mut p = vec![v.eye_m];
    p.extend(
        v.lamps
            .iter()
            .filter_map(|&l| scene.lamps.get(l))
            .map(|l| l.parent_from_lamp().transform_point3(DVec3::ZERO)),
    );
    // The bounds hold the lamps' lens quads too: a vehicle without a body has bounds a few cm
    // long, which are no body.
    let rear = match v.body_bounds_m() {
        Some((lo, hi)) if hi.x - lo.x > MIN_BODY_LENGTH_M => DVec3::new(
            lo.x,
            (hi.y - REAR_LAMP_INSET_M).max(0.0),
            REAR_LAMP_HEIGHT_M.clamp(lo.z, hi.z),
        ),
        _ => DEFAULT_REAR_LAMP_M,
    };
    p.push(rear);
    p.push(rear * DVec3::new(1.0, -1.0, 1.0));
    p
}

/// Every scene vehicle but `own` as a detection seen at `time_s`: id = its scene index, points
/// ([`protected_points_m`]) in `own`'s vehicle frame as the vehicles stand now.
pub fn traffic_detections(scene: &Scene, own: VehicleId, time_s: f64) -> Vec<Detection> {
    let Some(ego) = scene.vehicles.get(own) else {
        return Vec::new();
    };
    let ego_from_world = ego.world_from_vehicle.inverse();
    scene
        .vehicles
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != own)
        .map(|(i, v)| {
            let ego_from_v: DMat4 = ego_from_world * v.world_from_vehicle;
            Detection {
                id: i as u32,
                time_s,
                points_m: protected_points_m(scene, v)
                    .into_iter()
                    .map(|p| ego_from_v.transform_point3(p))
                    .collect(),
            }
        })
        .collect()
}

/// The law and the scene lamps it commands.
#[derive(Clone, Debug)]
pub struct AdbDriver {
    law: Law,
    /// The own vehicle's adaptive lamps, in the law's lamp order.
    lamps: Vec<LampId>,
    own: VehicleId,
    regions: Vec<Vec<DimRegion>>,
    refused: u64,
}

impl AdbDriver {
    /// A law with `config` for the adaptive lamps of scene vehicle `own` (none: a driver that
    /// commands nothing; see [`Self::lamps`]). The lamps' mountings are taken as the scene has
    /// them.
    pub fn new(scene: &Scene, own: VehicleId, config: LawConfig) -> Result<Self, LawError> {
        let lamps: Vec<LampId> = scene
            .vehicles
            .get(own)
            .map(|v| {
                v.lamps
                    .iter()
                    .copied()
                    .filter(|&l| scene.lamps[l].adaptive().is_some())
                    .collect()
            })
            .unwrap_or_default();
        let controlled = lamps
            .iter()
            .filter_map(|&l| ControlledLamp::from_scene_lamp(&scene.lamps[l]))
            .collect();
        Ok(Self {
            law: Law::new(config, controlled)?,
            regions: vec![Vec::new(); lamps.len()],
            lamps,
            own,
            refused: 0,
        })
    }

    /// The scene lamps the law commands.
    pub fn lamps(&self) -> &[LampId] {
        &self.lamps
    }

    /// The own vehicle.
    pub fn own(&self) -> VehicleId {
        self.own
    }

    pub fn law(&self) -> &Law {
        &self.law
    }

    /// Per lamp of [`Self::lamps`], the H-V regions dimmed at the last update (margin included).
    pub fn regions(&self) -> &[Vec<DimRegion>] {
        &self.regions
    }

    /// Commands the scene refused (a law's state that did not fit its lamp: never expected).
    pub fn refused(&self) -> u64 {
        self.refused
    }

    /// One law update at `now_s` with the own vehicle at `speed_kmh` and `detections` (ego
    /// vehicle frame): the state of each lamp of [`Self::lamps`].
    pub fn commands(
        &mut self,
        now_s: f64,
        speed_kmh: f64,
        detections: &[Detection],
    ) -> Vec<(LampId, AdaptiveState)> {
        let commands = self.law.update(now_s, speed_kmh, detections);
        let mut out = Vec::with_capacity(commands.len());
        for ((&lamp, c), regions) in self.lamps.iter().zip(commands).zip(&mut self.regions) {
            *regions = c.regions;
            out.push((lamp, c.state));
        }
        out
    }

    /// [`Self::commands`], applied to `live`'s lamps.
    pub fn update(
        &mut self,
        live: &mut LiveScene,
        now_s: f64,
        speed_kmh: f64,
        detections: &[Detection],
    ) {
        for (lamp, state) in self.commands(now_s, speed_kmh, detections) {
            if live.set_lamp_adaptive_state(lamp, state).is_err() {
                self.refused += 1;
            }
        }
    }

    /// [`Self::commands`], applied to `scene`'s lamps.
    pub fn update_scene(
        &mut self,
        scene: &mut Scene,
        now_s: f64,
        speed_kmh: f64,
        detections: &[Detection],
    ) {
        for (lamp, state) in self.commands(now_s, speed_kmh, detections) {
            if scene.set_lamp_adaptive_state(lamp, state).is_err() {
                self.refused += 1;
            }
        }
    }

    /// One update on the scene's own traffic ([`traffic_detections`]) at `now_s`.
    pub fn update_on_traffic(&mut self, live: &mut LiveScene, now_s: f64, speed_kmh: f64) {
        let d = traffic_detections(live.scene(), self.own, now_s);
        self.update(live, now_s, speed_kmh, &d);
    }
}

/// The law of every vehicle with an adaptive lamp, run once on the scene's traffic as it stands
/// (each vehicle protects every other one; the first update applies its targets at once, with no
/// slew) with the vehicles at `speed_kmh`, and applied to the scene's lamps: what `render --adb`
/// shows. Returns the drivers (their lamps and regions).
pub fn apply_to_scene(
    scene: &mut Scene,
    config: LawConfig,
    speed_kmh: f64,
) -> Result<Vec<AdbDriver>, LawError> {
    let mut drivers = Vec::new();
    for v in 0..scene.vehicles.len() {
        let mut d = AdbDriver::new(scene, v, config)?;
        if d.lamps().is_empty() {
            continue;
        }
        let detections = traffic_detections(scene, v, 0.0);
        d.update_scene(scene, 0.0, speed_kmh, &detections);
        drivers.push(d);
    }
    Ok(drivers)
}
