//! OSI messages onto the state sim-link's receiver holds ([`sim_link::SimState`]): vehicle ids,
//! poses, lamp switches and the extension's lamp commands.
//!
//! **Ids.** The host vehicle (`GroundTruth.host_vehicle_id`, or `SensorView.host_vehicle_id`
//! when set; [`MapperConfig::host_id`] overrides both) is nightdrive's own vehicle, id 0. The
//! other moving objects map onto the scene's other vehicles (ids 1, 2, … in scene-file order,
//! as `docs/sim-protocol.md` numbers them) by [`IdMapping`]: by the order in which their OSI ids
//! first appear among the ground truth's vehicles (`type = TYPE_VEHICLE`), or by a table (OSI id
//! → vehicle id) from the command line or the scene. An OSI id keeps its vehicle for as long as
//! `serve` runs, as OSI keeps an id for an object's lifetime (`osi_common.proto`,
//! `Identifier`).
//!
//! **Objects the scene has no vehicle for are ignored**, and counted
//! ([`OsiCounters::objects_unmapped`]). A default vehicle would put light into the scene that
//! nobody measured or asked for: a light simulation's numbers (illuminance at the photometers,
//! glare at the oncoming driver's eye) must come from the lamps the scene file names, so the
//! traffic a simulator adds far away, its pedestrians and its parked cars change nothing unless
//! the scene gives them a vehicle. The count tells the user that objects were left out.
//!
//! A moving object a message leaves out keeps its last pose and lamps (sim-link's held state);
//! an object whose pose is not finite or farther than 10⁶ m is skipped (counted in
//! [`OsiCounters::objects_invalid`]) and the rest of the message applies.

use std::collections::BTreeMap;
use std::time::Instant;

use prost::Message as _;
use std::sync::Arc;

use sim_link::receiver::{
    AdaptiveCommand, AdaptiveStatus, LampStatus, Pose, SimState, VehicleState,
};

use crate::ext::{self, LampCommands};
use crate::frames::{self, VehicleGeometryDefaults};
use crate::lights;
use crate::messages::{GroundTruth, MovingObject, MovingObjectType, SensorView, Timestamp};

/// nightdrive's own vehicle.
pub const OWN_VEHICLE: u32 = 0;
/// Largest position component accepted, m (as the own protocol's `vehicle_pose`).
pub const MAX_POSITION_M: f64 = 1e6;
/// Most OSI ids [`IdMapping::ByOrder`] assigns, whatever `others` says. It remembers only the ids
/// it assigned (not those it ignored), so its table is bounded by the scene's vehicles and this.
pub const MAX_TABLE_IDS: usize = 4096;

/// Which OSI message the ground-truth stream carries (protobuf does not say which message a
/// byte string is; the extension names itself, field 15000).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OsiMessageKind {
    /// `osi3.GroundTruth`, as esmini sends it.
    GroundTruth,
    /// `osi3.SensorView` (its `global_ground_truth`), as OSMP sensor models receive it.
    SensorView,
}

/// How OSI ids of moving objects other than the host map onto nightdrive vehicle ids.
#[derive(Clone, Debug, PartialEq)]
pub enum IdMapping {
    /// The first `others` vehicles to appear get ids 1 … `others`, in order of first appearance
    /// (within a message, in its `moving_object` order); later ones are ignored.
    ByOrder { others: u32 },
    /// OSI id → nightdrive vehicle id (≥ 1); ids not listed are ignored.
    Table(BTreeMap<u64, u32>),
}

/// The lamps of the scene's vehicles: index in the vehicle's lamp list and switching group.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LampGroups {
    by_vehicle: BTreeMap<u32, Vec<(u16, String)>>,
}

impl LampGroups {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds lamp `index` of vehicle `vehicle` (0 = own) in group `group`.
    pub fn add(&mut self, vehicle: u32, index: u16, group: &str) {
        self.by_vehicle
            .entry(vehicle)
            .or_default()
            .push((index, group.to_string()));
    }

    /// The lamps of `vehicle` whose group `name` switches ([`lights::group_matches`]).
    pub fn lamps<'a>(&'a self, vehicle: u32, name: &'a str) -> impl Iterator<Item = u16> + 'a {
        self.by_vehicle
            .get(&vehicle)
            .into_iter()
            .flatten()
            .filter(move |(_, g)| lights::group_matches(g, name))
            .map(|(i, _)| *i)
    }
}

/// What the mapping needs to know of the scene and the user.
#[derive(Clone, Debug)]
pub struct MapperConfig {
    pub message: OsiMessageKind,
    pub ids: IdMapping,
    /// Overrides the message's host vehicle id.
    pub host_id: Option<u64>,
    pub geometry: VehicleGeometryDefaults,
    pub groups: LampGroups,
}

/// A change to one lamp; `None` leaves that part as it is.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LampChange {
    pub on: Option<bool>,
    pub dim: Option<f64>,
    pub aim_yaw_deg: Option<f64>,
    pub aim_pitch_deg: Option<f64>,
}

impl LampChange {
    fn merge(&mut self, later: LampChange) {
        self.on = later.on.or(self.on);
        self.dim = later.dim.or(self.dim);
        self.aim_yaw_deg = later.aim_yaw_deg.or(self.aim_yaw_deg);
        self.aim_pitch_deg = later.aim_pitch_deg.or(self.aim_pitch_deg);
    }

    /// `status` with this change applied.
    pub fn applied_to(&self, mut status: LampStatus) -> LampStatus {
        if let Some(on) = self.on {
            status.on = on;
        }
        if let Some(d) = self.dim {
            status.dim = d;
        }
        if let Some(a) = self.aim_yaw_deg {
            status.aim_yaw_deg = a;
        }
        if let Some(a) = self.aim_pitch_deg {
            status.aim_pitch_deg = a;
        }
        status
    }
}

/// What one message changes for one nightdrive vehicle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VehicleUpdate {
    pub pose: Option<Pose>,
    pub lamps: BTreeMap<u16, LampChange>,
    /// A matrix lamp's segment levels (the extension), by lamp index.
    pub segment_levels: BTreeMap<u16, Vec<f32>>,
}

/// What one OSI or extension message changes, by nightdrive vehicle id.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Update {
    pub timestamp: Option<Timestamp>,
    pub vehicles: BTreeMap<u32, VehicleUpdate>,
}

impl Update {
    /// Applies poses and lamp changes to `state` as sim-link's receiver applies `vehicle_pose`
    /// and `lamp_state` packets received at `now`: a pose replaces the vehicle's pose (and
    /// its receipt time, for extrapolation); a lamp change modifies the lamp's held status (or
    /// the default status, "as the scene has it", for a lamp never commanded). Segment levels
    /// need the receiver's generation counter: [`Update::apply_segment_levels`].
    pub fn apply(&self, state: &mut SimState, now: Instant) {
        for (&id, u) in &self.vehicles {
            let v: &mut VehicleState = if id == OWN_VEHICLE {
                &mut state.own
            } else {
                state.others.entry(id).or_default()
            };
            if let Some(p) = u.pose {
                v.pose = Some(p);
                v.pose_received_at = Some(now);
            }
            for (&index, change) in &u.lamps {
                let status = v.lamp(index);
                v.lamps.insert(index, change.applied_to(status));
            }
        }
    }

    /// Sets the segment levels the message carries as sim-link's receiver sets a
    /// `segment_levels` packet's: each an [`AdaptiveCommand::Levels`] with the next
    /// `generation` (the receiver's counter, which must grow with every adaptive command).
    pub fn apply_segment_levels(&self, state: &mut SimState, generation: &mut u64) {
        for (id, lamp, levels) in self.segment_levels() {
            *generation += 1;
            let v = if id == OWN_VEHICLE {
                &mut state.own
            } else {
                state.others.entry(id).or_default()
            };
            v.adaptive.insert(
                lamp,
                AdaptiveStatus {
                    command: AdaptiveCommand::Levels(Arc::from(levels)),
                    generation: *generation,
                },
            );
        }
    }

    /// Every (vehicle, lamp, levels) the message set.
    pub fn segment_levels(&self) -> impl Iterator<Item = (u32, u16, &[f32])> + '_ {
        self.vehicles.iter().flat_map(|(&v, u)| {
            u.segment_levels
                .iter()
                .map(move |(&l, levels)| (v, l, levels.as_slice()))
        })
    }
}

/// Why a message was dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OsiDropReason {
    /// Not a protobuf message of the expected kind (`dropped.osi_decode`).
    Decode,
    /// An extension message with a value out of range, or of an unknown major version.
    InvalidValue,
    /// Framing: an esmini chunk out of sequence, a size field that disagrees with the
    /// datagram, a length prefix past the bound, a message abandoned unfinished.
    Framing,
}

impl OsiDropReason {
    pub fn name(self) -> &'static str {
        match self {
            OsiDropReason::Decode => "osi_decode",
            OsiDropReason::InvalidValue => "osi_invalid_value",
            OsiDropReason::Framing => "osi_framing",
        }
    }
}

/// What was applied, by message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OsiAppliedKind {
    GroundTruth,
    SensorView,
    LampCommands,
}

/// Counters: `received == applied + Σ dropped` after every call.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OsiCounters {
    pub received: u64,
    pub applied: BTreeMap<OsiAppliedKind, u64>,
    pub dropped: BTreeMap<OsiDropReason, u64>,
    /// Moving objects (or extension vehicles) with no scene vehicle, summed over messages.
    pub objects_unmapped: u64,
    /// Moving objects skipped for a pose that is not finite or too far.
    pub objects_invalid: u64,
    /// Extension lamps that name an index or group the vehicle lacks (held, changing nothing,
    /// as the own protocol holds them).
    pub lamps_unknown: u64,
}

impl OsiCounters {
    pub fn applied_total(&self) -> u64 {
        self.applied.values().sum()
    }
    pub fn dropped_total(&self) -> u64 {
        self.dropped.values().sum()
    }
    pub fn dropped(&self, r: OsiDropReason) -> u64 {
        self.dropped.get(&r).copied().unwrap_or(0)
    }
    pub fn balanced(&self) -> bool {
        self.received == self.applied_total() + self.dropped_total()
    }
}

/// Maps decoded messages onto [`Update`]s and counts them.
#[derive(Clone, Debug)]
pub struct Mapper {
    config: MapperConfig,
    /// [`IdMapping::ByOrder`]'s assignments so far.
    by_order: BTreeMap<u64, u32>,
    /// The host id of the last ground truth, for extension messages.
    last_host: Option<u64>,
    counters: OsiCounters,
}

impl Mapper {
    pub fn new(config: MapperConfig) -> Self {
        Self {
            config,
            by_order: BTreeMap::new(),
            last_host: None,
            counters: OsiCounters::default(),
        }
    }

    pub fn counters(&self) -> &OsiCounters {
        &self.counters
    }

    pub fn config(&self) -> &MapperConfig {
        &self.config
    }

    /// Counts a message lost before it could be decoded (framing), as received and dropped.
    pub fn count_dropped(&mut self, reason: OsiDropReason) {
        self.counters.received += 1;
        *self.counters.dropped.entry(reason).or_insert(0) += 1;
    }

    /// One whole message (after framing): a `LampCommands` extension message when field 15000
    /// names it, else the configured OSI message.
    pub fn handle(&mut self, bytes: &[u8]) -> Result<Update, OsiDropReason> {
        self.counters.received += 1;
        let result = self.decode_and_map(bytes);
        match &result {
            Ok((kind, _)) => *self.counters.applied.entry(*kind).or_insert(0) += 1,
            Err(r) => *self.counters.dropped.entry(*r).or_insert(0) += 1,
        }
        result.map(|(_, u)| u)
    }

    fn decode_and_map(&mut self, bytes: &[u8]) -> Result<(OsiAppliedKind, Update), OsiDropReason> {
        if ext::extension_name(bytes).as_deref() == Some(ext::LAMP_COMMANDS_NAME) {
            let m = LampCommands::decode_checked(bytes).map_err(|e| match e {
                ext::ExtensionError::Decode(_) | ext::ExtensionError::WrongName { .. } => {
                    OsiDropReason::Decode
                }
                _ => OsiDropReason::InvalidValue,
            })?;
            return Ok((OsiAppliedKind::LampCommands, self.map_lamp_commands(&m)));
        }
        match self.config.message {
            OsiMessageKind::GroundTruth => {
                let gt = GroundTruth::decode(bytes).map_err(|_| OsiDropReason::Decode)?;
                Ok((
                    OsiAppliedKind::GroundTruth,
                    self.map_ground_truth(&gt, None),
                ))
            }
            OsiMessageKind::SensorView => {
                let sv = SensorView::decode(bytes).map_err(|_| OsiDropReason::Decode)?;
                let host = sv.host_vehicle_id.as_ref().and_then(|i| i.value);
                let u = match &sv.global_ground_truth {
                    Some(gt) => self.map_ground_truth(gt, host),
                    None => Update {
                        timestamp: sv.timestamp.clone(),
                        ..Default::default()
                    },
                };
                Ok((OsiAppliedKind::SensorView, u))
            }
        }
    }

    /// The nightdrive vehicle of an OSI id, assigning one by order if the mapping does that.
    fn vehicle_of(&mut self, osi_id: u64, host: Option<u64>, is_vehicle: bool) -> Option<u32> {
        if Some(osi_id) == host {
            return Some(OWN_VEHICLE);
        }
        match &self.config.ids {
            IdMapping::Table(t) => t.get(&osi_id).copied().filter(|&v| v != OWN_VEHICLE),
            IdMapping::ByOrder { others } => {
                if let Some(&v) = self.by_order.get(&osi_id) {
                    return Some(v);
                }
                let next = self.by_order.len() as u32 + 1;
                if !is_vehicle || next > *others || self.by_order.len() >= MAX_TABLE_IDS {
                    return None;
                }
                self.by_order.insert(osi_id, next);
                Some(next)
            }
        }
    }

    fn host(&self, gt: &GroundTruth, sensor_view_host: Option<u64>) -> Option<u64> {
        self.config
            .host_id
            .or(sensor_view_host)
            .or(gt.host_vehicle_id.as_ref().and_then(|i| i.value))
    }

    /// Poses and light states of a ground truth; `sensor_view_host` is a SensorView's own host
    /// id, which takes precedence over the ground truth's.
    pub fn map_ground_truth(&mut self, gt: &GroundTruth, sensor_view_host: Option<u64>) -> Update {
        let host = self.host(gt, sensor_view_host);
        self.last_host = host;
        let mut update = Update {
            timestamp: gt.timestamp.clone(),
            vehicles: BTreeMap::new(),
        };
        for object in &gt.moving_object {
            let Some(osi_id) = object
                .id
                .as_ref()
                .and_then(|i| i.value)
                .filter(|&v| v != u64::MAX)
            else {
                self.counters.objects_unmapped += 1;
                continue;
            };
            let is_vehicle = object.r#type == Some(MovingObjectType::Vehicle as i32);
            let Some(vehicle) = self.vehicle_of(osi_id, host, is_vehicle) else {
                self.counters.objects_unmapped += 1;
                continue;
            };
            let Some(pose) = valid_pose(object, &self.config.geometry) else {
                self.counters.objects_invalid += 1;
                continue;
            };
            let u = update.vehicles.entry(vehicle).or_default();
            u.pose = Some(pose);
            let ls = object
                .vehicle_classification
                .as_ref()
                .and_then(|c| c.light_state.as_ref());
            if let Some(ls) = ls {
                for (function, on) in lights::switches(ls) {
                    for name in function.groups() {
                        for index in self.config.groups.lamps(vehicle, name) {
                            u.lamps.entry(index).or_default().merge(LampChange {
                                on: Some(on),
                                ..Default::default()
                            });
                        }
                    }
                }
            }
        }
        update
    }

    /// The extension's lamp commands. Vehicles are named by OSI id and mapped as ground truth
    /// maps them (by order: only ids the ground truth already assigned, and the host).
    fn map_lamp_commands(&mut self, m: &LampCommands) -> Update {
        let host = self.config.host_id.or(self.last_host);
        let mut update = Update {
            timestamp: m.timestamp.clone(),
            vehicles: BTreeMap::new(),
        };
        for v in &m.vehicle {
            let Some(osi_id) = v.id.as_ref().and_then(|i| i.value) else {
                continue;
            };
            let mapped = if Some(osi_id) == host {
                Some(OWN_VEHICLE)
            } else {
                match &self.config.ids {
                    IdMapping::Table(t) => t.get(&osi_id).copied().filter(|&v| v != OWN_VEHICLE),
                    IdMapping::ByOrder { .. } => self.by_order.get(&osi_id).copied(),
                }
            };
            let Some(vehicle) = mapped else {
                self.counters.objects_unmapped += 1;
                continue;
            };
            let u = update.vehicles.entry(vehicle).or_default();
            for l in &v.lamp {
                let change = LampChange {
                    on: l.on,
                    dim: l.intensity_scale,
                    aim_yaw_deg: l.aim_yaw_rad.map(f64::to_degrees),
                    aim_pitch_deg: l.aim_pitch_rad.map(f64::to_degrees),
                };
                let indices: Vec<u16> = match (&l.index, &l.group) {
                    (Some(i), _) => vec![*i as u16],
                    (None, Some(g)) => self.config.groups.lamps(vehicle, g).collect(),
                    (None, None) => Vec::new(),
                };
                if indices.is_empty() {
                    self.counters.lamps_unknown += 1;
                }
                for i in indices {
                    u.lamps.entry(i).or_default().merge(change);
                    if !l.segment_level.is_empty() {
                        u.segment_levels.insert(i, l.segment_level.clone());
                    }
                }
            }
        }
        update
    }
}

fn valid_pose(object: &MovingObject, defaults: &VehicleGeometryDefaults) -> Option<Pose> {
    let p = frames::pose(object, defaults);
    let finite = p.position_m.is_finite()
        && [p.yaw_deg, p.pitch_deg, p.roll_deg, p.speed_mps]
            .iter()
            .all(|x| x.is_finite());
    (finite && p.position_m.abs().max_element() <= MAX_POSITION_M).then_some(p)
}
