//! [`SimRig`]: a live scene plus what the simulator may change, with the scene's own values kept
//! to return to.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

use adb::law::{Detection, LawConfig, LawError};
use glam::DVec3;
use photometry::adaptive::{AdaptiveModel, AdaptiveState};
use scene::{Euler, LampInstance, Scene, VehicleId, VehiclePose};
use sim_link::protocol::EyeFrame;
use sim_link::receiver::{AdaptiveCommand, DetectionList, Pose, SimState, VehicleState};
use sim_link::server::SinkCounts;

use super::AdbDriver;
use crate::{LiveError, LiveScene};

/// A received adaptive command as the state of `lamp`, None when it does not fit the lamp: a
/// plain lamp, levels for a pixel lamp or another number of them, a pixel frame for a matrix
/// lamp or of another size than its grid. Pixel bytes become transmissions value / 255.
pub fn adaptive_state(lamp: &LampInstance, command: &AdaptiveCommand) -> Option<AdaptiveState> {
    let model = lamp.adaptive()?.sampler.model();
    match (model, command) {
        (AdaptiveModel::Segmented(s), AdaptiveCommand::Levels(l)) if s.len() == l.len() => {
            Some(AdaptiveState::Levels(l.to_vec()))
        }
        (
            AdaptiveModel::Pixel { grid, .. },
            AdaptiveCommand::Pixels {
                width,
                height,
                transmission,
                ..
            },
        ) if grid.width == *width as u32 && grid.height == *height as u32 => {
            let px: Arc<[f32]> = transmission.iter().map(|&b| b as f32 / 255.0).collect();
            Some(AdaptiveState::Pixels(px))
        }
        _ => None,
    }
}

/// The law as the rig runs it.
#[derive(Clone)]
struct RigAdb {
    driver: AdbDriver,
    /// The law's clock: seconds since this instant.
    epoch: Instant,
    /// The own vehicle's speed until a pose packet gives one, km/h.
    fallback_speed_kmh: f64,
    /// The generation of the detection list given to the law last.
    detections_seen: Option<u64>,
}

/// The scene the simulator drives (`docs/sim-protocol.md`, "Vehicles and lamps"). Protocol
/// vehicle id 0 is the own vehicle; ids 1, 2, … are the other scene vehicles in scene order.
/// A lamp index is the lamp's place in its vehicle's lamp list: scene-file order, a pair as two
/// places (the declared side, then its mirrored twin). Ids and indices the scene does not have
/// change nothing.
#[derive(Clone)]
pub struct SimRig {
    live: LiveScene,
    own: VehicleId,
    /// Scene vehicle per protocol id.
    vehicle_of_id: Vec<VehicleId>,
    base_aim: Vec<Euler>,
    base_on: Vec<bool>,
    base_dim: Vec<f64>,
    base_pose: Vec<VehiclePose>,
    /// Per scene lamp, the generation of the adaptive command applied last (0: none).
    adaptive_applied: Vec<u64>,
    counts: SinkCounts,
    adb: Option<RigAdb>,
}

/// A protocol pose as a scene pose (no dynamic pitch: the simulator's pitch is the body's).
pub fn scene_pose(p: &Pose) -> VehiclePose {
    VehiclePose {
        position_m: p.position_m,
        attitude: Euler::from_deg(p.yaw_deg, p.pitch_deg, p.roll_deg),
        dynamic_pitch_rad: 0.0,
    }
}

impl SimRig {
    /// The rig of `scene`, whose vehicle `vehicle` (default: "ego", else the first) is the own
    /// vehicle.
    pub fn new(scene: Scene, vehicle: Option<&str>) -> Result<Self, LiveError> {
        if scene.vehicles.is_empty() {
            return Err(LiveError::NoVehicle {
                scene: scene.name.clone(),
            });
        }
        let own = match vehicle {
            Some(name) => scene
                .vehicle_by_name(name)
                .ok_or_else(|| LiveError::UnknownVehicle {
                    name: name.to_string(),
                    known: scene.vehicles.iter().map(|v| v.name.clone()).collect(),
                })?,
            None => scene.vehicle_by_name("ego").unwrap_or(0),
        };
        let mut vehicle_of_id = vec![own];
        vehicle_of_id.extend((0..scene.vehicles.len()).filter(|v| *v != own));
        Ok(SimRig {
            own,
            vehicle_of_id,
            base_aim: scene.lamps.iter().map(|l| l.aim()).collect(),
            base_on: scene.lamps.iter().map(|l| l.on).collect(),
            base_dim: scene.lamps.iter().map(|l| l.dim).collect(),
            base_pose: scene.vehicles.iter().map(|v| v.pose).collect(),
            adaptive_applied: vec![0; scene.lamps.len()],
            counts: SinkCounts::default(),
            adb: None,
            live: LiveScene::new(scene),
        })
    }

    /// Runs the glare-free high beam with `config` on every frame ([`Self::apply_at`]): it
    /// commands the own vehicle's adaptive lamps (their simulator commands are overridden), from
    /// the simulator's detection list once one arrived, else from the scene's other vehicles as
    /// posed. The own vehicle's speed is its pose packet's, `fallback_speed_kmh` before one.
    /// Returns the lamps commanded (0: the own vehicle has no adaptive lamp).
    pub fn enable_adb(
        &mut self,
        config: LawConfig,
        fallback_speed_kmh: f64,
        now: Instant,
    ) -> Result<usize, LawError> {
        let driver = AdbDriver::new(self.live.scene(), self.own, config)?;
        let n = driver.lamps().len();
        self.adb = Some(RigAdb {
            driver,
            epoch: now,
            fallback_speed_kmh,
            detections_seen: None,
        });
        Ok(n)
    }

    /// The law, when [`Self::enable_adb`] started it.
    pub fn adb(&self) -> Option<&AdbDriver> {
        self.adb.as_ref().map(|a| &a.driver)
    }

    /// What the rig applied of the adaptive commands and the law.
    pub fn counts(&self) -> SinkCounts {
        let mut c = self.counts;
        if let Some(a) = &self.adb {
            c.adaptive_refused += a.driver.refused();
        }
        c
    }

    /// The live scene with the state applied last.
    pub fn live(&self) -> &LiveScene {
        &self.live
    }

    /// The own vehicle.
    pub fn own(&self) -> VehicleId {
        self.own
    }

    /// The scene vehicle of protocol id `id`.
    pub fn vehicle_of_id(&self, id: usize) -> Option<VehicleId> {
        self.vehicle_of_id.get(id).copied()
    }

    /// Whether lamp `lamp` is on in the scene file.
    pub fn scene_lamp_on(&self, lamp: usize) -> bool {
        self.base_on[lamp]
    }

    /// Vehicle `vehicle`'s pose in the scene file.
    pub fn scene_pose_of(&self, vehicle: VehicleId) -> VehiclePose {
        self.base_pose[vehicle]
    }

    /// The own vehicle's pose as the scene file places it, in the protocol's terms.
    pub fn own_scene_pose(&self) -> Pose {
        let p = self.base_pose[self.own];
        let [yaw_deg, pitch_deg, roll_deg] = p.attitude.to_deg();
        Pose {
            position_m: p.position_m,
            yaw_deg,
            pitch_deg: pitch_deg + p.dynamic_pitch_rad.to_degrees(),
            roll_deg,
            ..Default::default()
        }
    }

    /// Applies poses and lamp states; lamps never commanded keep the scene's own state, vehicles
    /// never posed keep the scene's pose, and ids past the scene's vehicles are ignored. Then,
    /// with the law on, one law update (at the present).
    pub fn apply(&mut self, state: &SimState) {
        self.apply_at(state, Instant::now());
    }

    /// [`Self::apply`] with the law's update at `now`. Each adaptive command is applied once
    /// (by its generation); one that does not fit its lamp ([`adaptive_state`]) changes nothing
    /// and is counted as refused.
    pub fn apply_at(&mut self, state: &SimState, now: Instant) {
        self.apply_vehicle(self.own, &state.own);
        for (id, v) in &state.others {
            if let Some(vid) = self.vehicle_of_id(*id as usize) {
                self.apply_vehicle(vid, v);
            }
        }
        self.run_law(state, now);
    }

    fn run_law(&mut self, state: &SimState, now: Instant) {
        let own = self.own;
        let Some(a) = self.adb.as_mut() else {
            return;
        };
        let now_s = now.saturating_duration_since(a.epoch).as_secs_f64();
        let speed_kmh = state
            .own
            .pose
            .map_or(a.fallback_speed_kmh, |p| p.speed_mps.abs() * 3.6);
        let detections = match &state.detections {
            None => super::adb::traffic_detections(self.live.scene(), own, now_s),
            Some(list) if a.detections_seen == Some(list.generation) => Vec::new(),
            Some(list) => {
                a.detections_seen = Some(list.generation);
                let world_from_ego = self.live.scene().vehicles[own].world_from_vehicle;
                detections_of(list, world_from_ego, a.epoch)
            }
        };
        a.driver
            .update(&mut self.live, now_s, speed_kmh, &detections);
        self.counts.law_updates += 1;
    }

    fn apply_vehicle(&mut self, vid: VehicleId, v: &VehicleState) {
        let lamps = self.live.scene().vehicles[vid].lamps.clone();
        for (index, &lamp) in lamps.iter().enumerate() {
            let base = self.base_aim[lamp];
            let (on, dim, aim) = match v.lamps.get(&(index as u16)) {
                Some(s) => (
                    s.on,
                    self.base_dim[lamp] * s.dim,
                    Euler::new(
                        base.yaw_rad + s.aim_yaw_deg.to_radians(),
                        base.pitch_rad + s.aim_pitch_deg.to_radians(),
                        base.roll_rad,
                    ),
                ),
                None => (self.base_on[lamp], self.base_dim[lamp], base),
            };
            self.live.set_lamp_on(lamp, on);
            self.live.set_lamp_dim(lamp, dim);
            self.live.set_lamp_aim(lamp, aim);
            if let Some(s) = v.adaptive.get(&(index as u16))
                && s.generation > self.adaptive_applied[lamp]
            {
                self.adaptive_applied[lamp] = s.generation;
                let state = adaptive_state(&self.live.scene().lamps[lamp], &s.command);
                match state.map(|st| self.live.set_lamp_adaptive_state(lamp, st)) {
                    Some(Ok(())) => self.counts.adaptive_applied += 1,
                    _ => self.counts.adaptive_refused += 1,
                }
            }
        }
        let pose = match &v.pose {
            Some(p) => scene_pose(p),
            None => self.base_pose[vid],
        };
        self.live.set_vehicle_pose(vid, pose);
    }
}

/// A detection list as the law's detections: one per road-user id, its points in the own
/// vehicle's frame (`world_from_ego` maps world points), seen at `list.seen_at` on the law's
/// clock (seconds since `epoch`).
fn detections_of(
    list: &DetectionList,
    world_from_ego: glam::DMat4,
    epoch: Instant,
) -> Vec<Detection> {
    let ego_from_world = world_from_ego.inverse();
    let time_s = match list.seen_at.checked_duration_since(epoch) {
        Some(d) => d.as_secs_f64(),
        None => -epoch.duration_since(list.seen_at).as_secs_f64(),
    };
    let mut by_id: BTreeMap<u32, Vec<DVec3>> = BTreeMap::new();
    for p in &list.points {
        let q = DVec3::from_array(p.position_m);
        let q = match list.frame {
            EyeFrame::World => ego_from_world.transform_point3(q),
            _ => q,
        };
        by_id.entry(p.id).or_default().push(q);
    }
    by_id
        .into_iter()
        .map(|(id, points_m)| Detection {
            id,
            time_s,
            points_m,
        })
        .collect()
}
