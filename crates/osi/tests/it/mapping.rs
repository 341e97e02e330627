//! A GroundTruth with two moving vehicles, built here, maps onto the poses and lamp states
//! worked out by hand, in sim-link's own state types.

use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, PI};
use std::time::Instant;

use glam::DVec3;
use osi::ext::{LampCommand, LampCommands, VehicleLamps};
use osi::frames::VehicleGeometryDefaults;
use osi::messages::*;
use osi::{IdMapping, LampGroups, Mapper, MapperConfig, OsiDropReason, OsiMessageKind};
use prost::Message as _;
use sim_link::SimState;

fn v3(x: f64, y: f64, z: f64) -> Option<Vector3d> {
    Some(Vector3d::from_dvec3(DVec3::new(x, y, z)))
}

/// A 4.6 × 1.8 × 1.4 m car whose front axle is 1.4 m ahead of the box centre.
pub fn car(
    id: u64,
    centre: DVec3,
    yaw_rad: f64,
    speed_mps: f64,
    lights: LightState,
) -> MovingObject {
    let forward = DVec3::new(yaw_rad.cos(), yaw_rad.sin(), 0.0);
    MovingObject {
        id: Some(Identifier { value: Some(id) }),
        base: Some(BaseMoving {
            dimension: Some(Dimension3d {
                length: Some(4.6),
                width: Some(1.8),
                height: Some(1.4),
            }),
            position: Some(Vector3d::from_dvec3(centre)),
            orientation: Some(Orientation3d {
                roll: Some(0.0),
                pitch: Some(0.0),
                yaw: Some(yaw_rad),
            }),
            velocity: Some(Vector3d::from_dvec3(forward * speed_mps)),
        }),
        r#type: Some(MovingObjectType::Vehicle as i32),
        vehicle_attributes: Some(VehicleAttributes {
            bbcenter_to_rear: v3(-1.3, 0.0, -0.4),
            bbcenter_to_front: v3(1.4, 0.0, -0.4),
            ..Default::default()
        }),
        vehicle_classification: Some(VehicleClassification {
            r#type: Some(4),
            light_state: Some(lights),
        }),
    }
}

fn on() -> Option<i32> {
    Some(GenericLightState::On as i32)
}
fn off() -> Option<i32> {
    Some(GenericLightState::Off as i32)
}

/// The lamps of `country-road.toml`: the ego's low beams 0, 1 and high beams 2, 3; the
/// oncoming car's `oncoming-low-beam` pair 0, 1.
pub fn groups() -> LampGroups {
    let mut g = LampGroups::new();
    for (i, name) in ["low-beam", "low-beam", "high-beam", "high-beam"]
        .iter()
        .enumerate()
    {
        g.add(0, i as u16, name);
    }
    g.add(1, 0, "oncoming-low-beam");
    g.add(1, 1, "oncoming-low-beam");
    g
}

pub fn config(ids: IdMapping) -> MapperConfig {
    MapperConfig {
        message: OsiMessageKind::GroundTruth,
        ids,
        host_id: None,
        geometry: VehicleGeometryDefaults::default(),
        groups: groups(),
    }
}

/// The ground truth of the test: host 17 at (20 − 1.4, −1.75) facing east at 25 m/s, low beam
/// on and high beam off; 42 at (120 + 1.4, 1.75) facing west (yaw π), low beam off.
pub fn two_vehicles() -> GroundTruth {
    GroundTruth {
        version: Some(InterfaceVersion::current()),
        timestamp: Some(Timestamp {
            seconds: Some(1),
            nanos: Some(0),
        }),
        host_vehicle_id: Some(Identifier { value: Some(17) }),
        moving_object: vec![
            car(
                17,
                DVec3::new(18.6, -1.75, 0.7),
                0.0,
                25.0,
                LightState {
                    head_light: on(),
                    high_beam: off(),
                    ..Default::default()
                },
            ),
            car(
                42,
                DVec3::new(121.4, 1.75, 0.7),
                PI,
                20.0,
                LightState {
                    head_light: off(),
                    ..Default::default()
                },
            ),
        ],
    }
}

/// What [`two_vehicles`] must become, worked by hand.
pub fn check_two_vehicles(state: &SimState) {
    let own = state.own.pose.expect("the host's pose");
    assert!(
        (own.position_m - DVec3::new(20.0, -1.75, 0.0)).length() < 1e-9,
        "{own:?}"
    );
    assert!(
        own.yaw_deg.abs() < 1e-9 && (own.speed_mps - 25.0).abs() < 1e-9,
        "{own:?}"
    );
    let other = state.others[&1].pose.expect("vehicle 1's pose");
    assert!(
        (other.position_m - DVec3::new(120.0, 1.75, 0.0)).length() < 1e-9,
        "{other:?}"
    );
    assert!((other.yaw_deg - 180.0).abs() < 1e-9 && (other.speed_mps - 20.0).abs() < 1e-9);
    let lamps = |v: &sim_link::receiver::VehicleState| {
        v.lamps
            .iter()
            .map(|(i, s)| (*i, s.on))
            .collect::<BTreeMap<_, _>>()
    };
    assert_eq!(
        lamps(&state.own),
        BTreeMap::from([(0, true), (1, true), (2, false), (3, false)])
    );
    assert_eq!(
        lamps(&state.others[&1]),
        BTreeMap::from([(0, false), (1, false)])
    );
    assert_eq!(
        state.own.lamps[&0].dim, 1.0,
        "OSI switches, the scene's dim stays"
    );
    assert_eq!(state.others.len(), 1);
}

#[test]
fn two_moving_vehicles_map_to_poses_and_lamps() {
    let mut m = Mapper::new(config(IdMapping::ByOrder { others: 1 }));
    let u = m.handle(&two_vehicles().encode_to_vec()).unwrap();
    let mut state = SimState::default();
    u.apply(&mut state, Instant::now());
    check_two_vehicles(&state);
    assert!(m.counters().balanced() && m.counters().applied_total() == 1);
}

#[test]
fn table_mapping_and_ignored_objects() {
    let mut gt = two_vehicles();
    gt.moving_object.push(car(
        99,
        DVec3::new(500.0, 0.0, 0.7),
        FRAC_PI_2,
        0.0,
        LightState::default(),
    ));
    let mut m = Mapper::new(config(IdMapping::Table(BTreeMap::from([(42, 1)]))));
    let mut state = SimState::default();
    m.handle(&gt.encode_to_vec())
        .unwrap()
        .apply(&mut state, Instant::now());
    check_two_vehicles(&state);
    assert_eq!(m.counters().objects_unmapped, 1, "99 has no scene vehicle");
    // By order with one other vehicle: the third object is ignored, and stays so when it
    // comes first in a later message.
    let mut m = Mapper::new(config(IdMapping::ByOrder { others: 1 }));
    m.handle(&gt.encode_to_vec()).unwrap();
    gt.moving_object.reverse();
    let u = m.handle(&gt.encode_to_vec()).unwrap();
    assert_eq!(u.vehicles.keys().copied().collect::<Vec<_>>(), vec![0, 1]);
    let p = u.vehicles[&1].pose.unwrap();
    assert!(
        (p.position_m.x - 120.0).abs() < 1e-9,
        "42 kept vehicle 1: {p:?}"
    );
    assert_eq!(m.counters().objects_unmapped, 2);
}

#[test]
fn sensor_view_carries_the_same_ground_truth() {
    let mut c = config(IdMapping::ByOrder { others: 1 });
    c.message = OsiMessageKind::SensorView;
    let mut m = Mapper::new(c);
    let sv = SensorView {
        version: Some(InterfaceVersion::current()),
        global_ground_truth: Some(two_vehicles()),
        host_vehicle_id: Some(Identifier { value: Some(17) }),
        ..Default::default()
    };
    let mut state = SimState::default();
    m.handle(&sv.encode_to_vec())
        .unwrap()
        .apply(&mut state, Instant::now());
    check_two_vehicles(&state);
}

#[test]
fn extension_commands_lamps_after_ground_truth() {
    let mut m = Mapper::new(config(IdMapping::ByOrder { others: 1 }));
    let mut state = SimState::default();
    let t = Instant::now();
    m.handle(&two_vehicles().encode_to_vec())
        .unwrap()
        .apply(&mut state, t);
    let mut cmd = LampCommands::new();
    cmd.vehicle.push(VehicleLamps {
        id: Some(Identifier { value: Some(17) }),
        lamp: vec![
            LampCommand {
                group: Some("high-beam".into()),
                on: Some(true),
                intensity_scale: Some(0.5),
                ..Default::default()
            },
            LampCommand {
                index: Some(0),
                aim_pitch_rad: Some(0.01),
                segment_level: vec![0.0, 1.0],
                ..Default::default()
            },
        ],
    });
    cmd.vehicle.push(VehicleLamps {
        id: Some(Identifier { value: Some(4242) }),
        lamp: vec![LampCommand {
            index: Some(0),
            on: Some(true),
            ..Default::default()
        }],
    });
    let u = m.handle(&cmd.encode()).unwrap();
    u.apply(&mut state, t);
    let own = &state.own;
    assert!(own.lamps[&2].on && own.lamps[&3].on && own.lamps[&2].dim == 0.5);
    assert!(own.lamps[&0].on, "ground truth's low beam stays on");
    assert!((own.lamps[&0].aim_pitch_deg - 0.01f64.to_degrees()).abs() < 1e-12);
    assert_eq!(
        u.segment_levels().collect::<Vec<_>>(),
        vec![(0, 0, &[0.0f32, 1.0][..])]
    );
    let mut generation = 41;
    u.apply_segment_levels(&mut state, &mut generation);
    let a = &state.own.adaptive[&0];
    assert_eq!((generation, a.generation), (42, 42));
    assert_eq!(
        a.command,
        sim_link::receiver::AdaptiveCommand::Levels(vec![0.0f32, 1.0].into())
    );
    assert_eq!(
        m.counters().objects_unmapped,
        1,
        "4242 is in no ground truth"
    );
    // A second ground truth switches the high beam off again; the dim stays.
    m.handle(&two_vehicles().encode_to_vec())
        .unwrap()
        .apply(&mut state, t);
    assert!(!state.own.lamps[&2].on && state.own.lamps[&2].dim == 0.5);
}

#[test]
fn bad_bytes_are_counted_never_applied() {
    let mut m = Mapper::new(config(IdMapping::ByOrder { others: 1 }));
    assert!(matches!(
        m.handle(&[0x0a, 0xff]),
        Err(OsiDropReason::Decode)
    ));
    let mut bad = LampCommands::new();
    bad.vehicle.push(VehicleLamps {
        id: Some(Identifier { value: Some(17) }),
        lamp: vec![LampCommand {
            index: Some(0),
            intensity_scale: Some(3.0),
            ..Default::default()
        }],
    });
    assert!(matches!(
        m.handle(&bad.encode()),
        Err(OsiDropReason::InvalidValue)
    ));
    // A non-finite position skips that object only.
    let mut gt = two_vehicles();
    gt.moving_object[1].base.as_mut().unwrap().position = v3(f64::NAN, 0.0, 0.0);
    let u = m.handle(&gt.encode_to_vec()).unwrap();
    assert_eq!(u.vehicles.keys().copied().collect::<Vec<_>>(), vec![0]);
    let c = m.counters();
    assert_eq!(
        (c.received, c.dropped_total(), c.objects_invalid),
        (3, 2, 1)
    );
    assert!(c.balanced());
}
