//! The simulator adapter: a received state applied to the scene, and the frame sinks.

use glam::DVec3;
use live_scene::sim::{GpuSink, ProbeSink, SimRig, SinkOptions, scene_pose, wall_mapping};
use sim_link::cave::Cave;
use std::sync::Arc;

use sim_link::receiver::{AdaptiveCommand, AdaptiveStatus, Pose, SimState, VehicleState};
use sim_link::server::{FrameInput, FrameSink};

use crate::example;

fn rig() -> SimRig {
    SimRig::new(
        scene::load(&example("scenes/country-road.toml")).unwrap(),
        None,
    )
    .unwrap()
}

/// The scene adapter moves lamps as commanded: dimming by ½ halves each lamp's share of the
/// probe illuminance, an aim offset moves the lamp's world axis by that angle, and a pose moves
/// every lamp by exactly its translation.
#[test]
fn rig_applies_lamp_commands_and_poses() {
    let mut sink = ProbeSink::new(rig());
    let own = sink.rig().own();
    let lamps = sink.rig().live().scene().vehicles[own].lamps.clone();
    assert!(!lamps.is_empty());
    let base = sink.illuminance();
    let mut state = SimState::default();
    sink.rig_mut().apply(&state);
    assert_eq!(
        sink.illuminance(),
        base,
        "no commands: the scene's own state"
    );
    let n_probes = sink.probe_count();
    // Dim every lamp of the own vehicle to ½ (the ones that are on stay on).
    for (i, &lid) in lamps.iter().enumerate() {
        let on = sink.rig().scene_lamp_on(lid);
        state.own.lamps.insert(
            i as u16,
            sim_link::receiver::LampStatus {
                on,
                dim: 0.5,
                ..Default::default()
            },
        );
    }
    sink.rig_mut().apply(&state);
    let dimmed = sink.illuminance();
    let mut lit = 0;
    for &lid in &lamps {
        for k in 0..n_probes {
            let (a, b) = (base[lid * n_probes + k], dimmed[lid * n_probes + k]);
            lit += (a > 0.0) as usize;
            assert!(
                (b - 0.5 * a).abs() <= 1e-12 * a.max(1.0),
                "lamp {lid} probe {k}: {a} → {b}"
            );
        }
    }
    assert!(lit > 0, "some probe is lit, so the halving is checked");
    // 2° of extra pitch turns the lamp axis down by 2° (in the vehicle's vertical plane).
    let axis0 = sink.rig().live().scene().lamps[lamps[0]].world_axis();
    state.own.lamps.insert(
        0,
        sim_link::receiver::LampStatus {
            aim_pitch_deg: 2.0,
            ..Default::default()
        },
    );
    sink.rig_mut().apply(&state);
    let axis1 = sink.rig().live().scene().lamps[lamps[0]].world_axis();
    assert!((axis0.angle_between(axis1).to_degrees() - 2.0).abs() < 1e-9);
    assert!(axis1.z < axis0.z);
    // A pose 100 m further east moves every lamp by exactly that.
    let p0 = sink.rig().live().scene().lamps[lamps[0]].world_position_m();
    let bp = sink.rig().scene_pose_of(own);
    state.own.pose = Some(Pose {
        position_m: bp.position_m + DVec3::new(100.0, 0.0, 0.0),
        yaw_deg: bp.attitude.yaw_rad.to_degrees(),
        pitch_deg: bp.attitude.pitch_rad.to_degrees(),
        roll_deg: bp.attitude.roll_rad.to_degrees(),
        ..Default::default()
    });
    sink.rig_mut().apply(&state);
    let p1 = sink.rig().live().scene().lamps[lamps[0]].world_position_m();
    assert!((p1 - p0 - DVec3::new(100.0, 0.0, 0.0)).length() < 1e-9);
}

/// Protocol ids and lamp indices map onto the scene as documented: id 0 is the own vehicle
/// ("ego"), id 1 the next scene vehicle; a pair takes two indices, the declared side first; a
/// lamp never commanded keeps the scene's state (the high beams stay off), and ids or indices the
/// scene lacks change nothing.
#[test]
fn ids_and_lamp_indices_map_as_documented() {
    let mut rig = rig();
    let scene = rig.live().scene();
    let own = rig.own();
    assert_eq!(scene.vehicles[own].name, "ego");
    assert_eq!(rig.vehicle_of_id(0), Some(own));
    let other = rig.vehicle_of_id(1).expect("id 1");
    assert_eq!(scene.vehicles[other].name, "oncoming");
    assert_eq!(rig.vehicle_of_id(scene.vehicles.len()), None);
    let lamps = scene.vehicles[own].lamps.clone();
    let names: Vec<&str> = lamps
        .iter()
        .map(|&l| scene.lamps[l].name.as_str())
        .collect();
    // parts/ego-car.toml declares "low-beam" then "high-beam", each a pair at y > 0 (left).
    assert_eq!(
        names,
        [
            "ego/low-beam-left",
            "ego/low-beam-right",
            "ego/high-beam-left",
            "ego/high-beam-right"
        ]
    );
    let scene_on: Vec<bool> = lamps.iter().map(|&l| rig.scene_lamp_on(l)).collect();
    assert_eq!(scene_on, [true, true, false, false], "the scene dips");
    let on = |rig: &SimRig| -> Vec<bool> {
        lamps
            .iter()
            .map(|&l| rig.live().scene().lamps[l].on)
            .collect()
    };
    let poses = |rig: &SimRig| -> Vec<glam::DMat4> {
        rig.live()
            .scene()
            .vehicles
            .iter()
            .map(|v| v.world_from_vehicle)
            .collect()
    };
    let before = poses(&rig);
    let command = |on: bool| sim_link::receiver::LampStatus {
        on,
        ..Default::default()
    };
    let mut state = SimState::default();
    state.own.lamps.insert(0, command(false));
    state.own.lamps.insert(1, command(false));
    state.own.lamps.insert(200, command(true));
    let far = Pose {
        position_m: DVec3::new(5000.0, 0.0, 0.0),
        ..Default::default()
    };
    let stranger = VehicleState {
        pose: Some(far),
        lamps: [(0, command(false))].into(),
        ..Default::default()
    };
    state.others.insert(99, stranger);
    rig.apply(&state);
    assert_eq!(on(&rig), [false, false, false, false]);
    assert_eq!(poses(&rig), before, "id 99 has no scene vehicle");
    assert!(
        rig.live().scene().lamps.iter().any(|l| l.on),
        "the oncoming car's lamps"
    );
    state.own.lamps.insert(2, command(true));
    rig.apply(&state);
    assert_eq!(on(&rig), [false, false, true, false]);
    rig.apply(&SimState::default());
    assert_eq!(
        on(&rig),
        scene_on,
        "without commands, the scene's own state again"
    );
}

/// Vehicle bodies follow their received poses on the GPU path: the oncoming car (protocol
/// id 1) sent to 8 m ahead of the own car, facing it, is hit by the driver view's pixels
/// there (rendered surface points inside its body's bounding box in the new pose), and no
/// pixel sees it at its old place 100 m ahead any more.
#[test]
fn vehicle_bodies_follow_received_poses() {
    let Some(ctx) = render_gpu::test_context() else {
        return;
    };
    let rig = rig();
    let other = rig.vehicle_of_id(1).unwrap();
    // The body's bounds in its vehicle frame (2 cm slack for f32 positions).
    let v = &rig.live().scene().vehicles[other];
    let (lo, hi) = v.body_bounds_m().expect("the oncoming car has a body");
    let (lo, hi) = (lo - 0.02, hi + 0.02);
    assert!(hi.x - lo.x > 2.0, "a car-sized body");
    let old_vehicle_from_world = v.world_from_vehicle.inverse();
    let own = rig.scene_pose_of(rig.own()).position_m;
    let options = SinkOptions {
        size: [128, 72],
        view: None,
        save_frames: false,
    };
    let mut sink = GpuSink::new(&ctx, rig, &options, None).unwrap();
    sink.keep_images = true;
    sink.full_readback = true;
    let count_in = |sink: &GpuSink, vehicle_from_world: glam::DMat4| {
        let img = &sink.last_images()[0];
        img.position_m
            .iter()
            .filter(|p| p.iter().all(|c| c.is_finite()))
            .map(|p| vehicle_from_world.transform_point3(DVec3::from_array(p.map(f64::from))))
            .filter(|q| q.cmpge(lo).all() && q.cmple(hi).all())
            .count()
    };
    let mut state = SimState::default();
    let render = |sink: &mut GpuSink, state: &SimState| {
        sink.render(&FrameInput {
            frame_index: 0,
            state,
            views: &[],
        })
        .unwrap();
    };
    render(&mut sink, &state);
    let before_old = count_in(&sink, old_vehicle_from_world);
    assert!(before_old > 0, "the oncoming car is seen 100 m ahead");
    let pose = Pose {
        position_m: own + DVec3::new(8.0, 0.0, 0.0),
        yaw_deg: 180.0,
        ..Default::default()
    };
    state.others.insert(
        1,
        VehicleState {
            pose: Some(pose),
            ..Default::default()
        },
    );
    render(&mut sink, &state);
    let new_vehicle_from_world = scene_pose(&pose).world_from_vehicle().inverse();
    let (after_new, after_old) = (
        count_in(&sink, new_vehicle_from_world),
        count_in(&sink, old_vehicle_from_world),
    );
    eprintln!(
        "pixels on the oncoming car: {before_old} at 100 m before; {after_new} at 8 m, {after_old} at 100 m after"
    );
    assert!(after_new > 50, "only {after_new} pixels see the moved body");
    assert_eq!(after_old, 0, "the body left its old place");
}

/// A three-wall CAVE renders one scene from one eye (GPU; lavapipe in CI): every pixel's
/// rendered surface point lies on the world ray from the eye through that pixel's physical
/// place on its wall, and across the left/front edge neighbouring pixels see neighbouring
/// directions (within the pixel pitch), so the walls join.
#[test]
fn three_wall_cave_renders_one_scene_from_one_eye() {
    let Some(ctx) = render_gpu::test_context() else {
        return;
    };
    let rig = rig();
    let pose = rig.own_scene_pose();
    let mut cave = Cave::load(&example("cave/three-wall.toml")).unwrap();
    for w in &mut cave.walls {
        w.resolution = w.resolution.map(|n| n / 30); // 64×48 front, 96×48 sides
    }
    let options = SinkOptions {
        size: [64, 36],
        view: None,
        save_frames: false,
    };
    let mut sink = GpuSink::new(&ctx, rig, &options, Some(&cave)).unwrap();
    sink.keep_images = true;
    sink.full_readback = true;
    let state = SimState {
        eye: Some(sim_link::receiver::Eye {
            frame: sim_link::protocol::EyeFrame::Vehicle,
            position_m: DVec3::new(-1.4, 0.2, 1.3),
        }),
        ..Default::default()
    };
    let views = cave.views(&pose, state.eye.as_ref());
    sink.render(&FrameInput {
        frame_index: 0,
        state: &state,
        views: &views,
    })
    .unwrap();
    assert_eq!(sink.last_images().len(), 3);
    let eye = views[0].eye_m;
    let mut worst_px = 0.0f64;
    for (v, img) in views.iter().zip(sink.last_images()) {
        let (w, h) = (img.width as usize, img.height as usize);
        let mut hits = 0;
        for y in 0..h {
            for x in 0..w {
                let p = img.position_m[y * w + x].map(f64::from);
                if !p.iter().all(|c| c.is_finite()) {
                    continue;
                }
                hits += 1;
                let on_wall = v.wall_point(glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5));
                let err = (DVec3::from_array(p) - eye).angle_between(on_wall - eye);
                worst_px = worst_px.max(err / v.pixel_angle_rad());
            }
        }
        assert!(
            hits > w * h / 5,
            "only {hits} of {} pixels hit the scene",
            w * h
        );
    }
    eprintln!("CAVE render: worst ray error {worst_px:.4} px");
    // f32 G-buffer positions a few hundred metres out: allow a tenth of a pixel.
    assert!(
        worst_px < 0.1,
        "rendered points are {worst_px} px off their pixels' rays"
    );
    // Across the shared left/front edge, row by row.
    let (left, front) = (&sink.last_images()[1], &sink.last_images()[0]);
    let mut rows = 0;
    for y in 0..front.height as usize {
        let a = left.position_m[y * left.width as usize + left.width as usize - 1].map(f64::from);
        let b = front.position_m[y * front.width as usize].map(f64::from);
        if !(a.iter().chain(&b).all(|c| c.is_finite())) {
            continue;
        }
        let gap = (DVec3::from_array(a) - eye).angle_between(DVec3::from_array(b) - eye);
        assert!(
            gap < 2.0 * views[0].pixel_angle_rad().max(views[1].pixel_angle_rad()),
            "row {y}: {gap} rad"
        );
        rows += 1;
    }
    assert!(
        rows > 5,
        "{rows} rows hit the scene on both sides of the edge"
    );
}

/// The display mapping handed to the GPU for a wall is the wall's calibration: colorimetry's
/// tone-mapped luminance equals `DisplayCalibration::drive_level` (linear black → white, clipped).
#[test]
fn wall_display_mapping_is_the_calibration() {
    for (white, black) in [(120.0, 0.08), (80.0, 0.0)] {
        let cal = sim_link::cave::DisplayCalibration {
            white_luminance_cd_m2: white,
            black_luminance_cd_m2: black,
        };
        let m = wall_mapping(&cal).unwrap();
        for l in [0.01, 0.5, 3.0, 40.0, 79.0, 500.0] {
            let t = m.tone_luminance(l as f32) as f64;
            assert!(
                (t - cal.drive_level(l)).abs() < 1e-5,
                "L = {l}: {t} vs {}",
                cal.drive_level(l)
            );
        }
    }
}

fn adb_rig() -> SimRig {
    SimRig::new(
        scene::load(&example("scenes/adb-oncoming.toml")).unwrap(),
        None,
    )
    .unwrap()
}

/// The own vehicle's lamps of adb-oncoming.toml: 0, 1 the low beams, 2, 3 the matrix pair.
fn matrix_lamps(rig: &SimRig) -> Vec<usize> {
    let s = rig.live().scene();
    let own = &s.vehicles[rig.own()];
    let m: Vec<usize> = own
        .lamps
        .iter()
        .copied()
        .filter(|&l| s.lamps[l].adaptive().is_some())
        .collect();
    assert_eq!(m, own.lamps[2..4].to_vec());
    m
}

fn status(command: AdaptiveCommand, generation: u64) -> AdaptiveStatus {
    AdaptiveStatus {
        command,
        generation,
    }
}

/// Segment levels reach the scene lamp once per command (by generation); a command that does not
/// fit its lamp (another count, a pixel frame for a matrix lamp, a plain lamp) changes nothing
/// and is counted as refused; the probe illuminance of a matrix lamp set to 0 is 0.
#[test]
fn rig_applies_segment_levels_once_and_refuses_what_does_not_fit() {
    let mut sink = ProbeSink::new(adb_rig());
    let m = matrix_lamps(sink.rig());
    let n_probes = sink.probe_count();
    let before = sink.illuminance();
    let lit: f64 = (0..n_probes).map(|k| before[m[0] * n_probes + k]).sum();
    assert!(lit > 0.0, "the matrix lamp lights the probes");
    let mut state = SimState::default();
    state.own.adaptive.insert(
        2,
        status(AdaptiveCommand::Levels(Arc::from(vec![0.0f32; 84])), 1),
    );
    sink.rig_mut().apply(&state);
    sink.rig_mut().apply(&state);
    let after = sink.illuminance();
    for k in 0..n_probes {
        assert_eq!(after[m[0] * n_probes + k], 0.0, "probe {k}");
        assert_eq!(after[m[1] * n_probes + k], before[m[1] * n_probes + k]);
    }
    let c = sink.rig().counts();
    assert_eq!((c.adaptive_applied, c.adaptive_refused), (1, 0));
    let pixels = AdaptiveCommand::Pixels {
        frame_id: 0,
        width: 84,
        height: 1,
        transmission: Arc::from(vec![0u8; 84]),
    };
    state.own.adaptive.insert(
        2,
        status(AdaptiveCommand::Levels(Arc::from(vec![1.0f32; 83])), 2),
    );
    state.own.adaptive.insert(3, status(pixels, 3));
    state.own.adaptive.insert(
        0,
        status(AdaptiveCommand::Levels(Arc::from(vec![1.0f32])), 4),
    );
    sink.rig_mut().apply(&state);
    let c = sink.rig().counts();
    assert_eq!((c.adaptive_applied, c.adaptive_refused), (1, 3));
    assert_eq!(sink.illuminance(), after, "refused commands change nothing");
}

/// A pixel frame (one byte a pixel) becomes the lamp's transmission value / 255, checked on a
/// scene with the bundled 1600 × 800 DMD module as a luminaire.
#[test]
fn rig_applies_a_pixel_frame_as_transmission() {
    let dir = tempfile::tempdir().unwrap();
    let lamp = example("lamps/pixel-dmd.toml");
    let path = dir.path().join("pixel.toml");
    std::fs::write(
        &path,
        format!(
            "[scene]\nname = \"pixel\"\n[[vehicle]]\nname = \"ego\"\n[[vehicle.lamp]]\nname = \"dmd\"\nfile = {:?}\nposition_m = [0.7, 0.0, 0.7]\n",
            lamp.display().to_string()
        ),
    )
    .unwrap();
    let mut rig = SimRig::new(scene::load(&path).unwrap(), None).unwrap();
    let mut bytes = vec![255u8; 1600 * 800];
    // Column 800 (H 0 … 0.00875°), row 399 (V 0.00875 … 0): the pixel just up-right of H-V.
    bytes[399 * 1600 + 800] = 51;
    let mut state = SimState::default();
    state.own.adaptive.insert(
        0,
        status(
            AdaptiveCommand::Pixels {
                frame_id: 1,
                width: 1600,
                height: 800,
                transmission: Arc::from(bytes),
            },
            1,
        ),
    );
    rig.apply(&state);
    assert_eq!(rig.counts().adaptive_applied, 1);
    let l = &rig.live().scene().lamps[0];
    let Some(photometry::adaptive::AdaptiveState::Pixels(px)) =
        l.adaptive().map(|a| a.state.clone())
    else {
        panic!("a pixel state")
    };
    assert_eq!(px[399 * 1600 + 800], 0.2);
    assert_eq!(px[0], 1.0);
    // A frame of another size: refused.
    state.own.adaptive.insert(
        0,
        status(
            AdaptiveCommand::Pixels {
                frame_id: 2,
                width: 800,
                height: 1600,
                transmission: Arc::from(vec![0u8; 1600 * 800]),
            },
            2,
        ),
    );
    rig.apply(&state);
    assert_eq!(rig.counts().adaptive_refused, 1);
}

/// Intensity of the own vehicle's matrix lamps toward a world point, cd.
fn matrix_cd_toward(rig: &SimRig, p_world: DVec3) -> f64 {
    let s = rig.live().scene();
    matrix_lamps(rig)
        .iter()
        .map(|&l| {
            let lamp = &s.lamps[l];
            lamp.intensity_cd(p_world - lamp.world_position_m())
        })
        .sum()
}

/// `--adb` on the scene's traffic: the oncoming driver's eye (100 m ahead, one lane left) goes
/// dark in the matrix lamps while a point as far to the right stays lit; once a detection list
/// arrives it replaces the traffic: the detected point is dimmed and the eye is lit again after
/// the law's hold and rise times. Below the speed gate every matrix lamp is off.
#[test]
fn the_law_dims_the_oncoming_drivers_eye_or_the_detected_points() {
    let mut rig = adb_rig();
    let s = rig.live().scene();
    let own = rig.own();
    let oncoming = (0..s.vehicles.len()).find(|&v| v != own).unwrap();
    let eye = s.vehicles[oncoming]
        .world_from_vehicle
        .transform_point3(s.vehicles[oncoming].eye_m);
    let ego = s.vehicles[own].world_from_vehicle;
    let ego_from_world = ego.inverse();
    let eye_ego = ego_from_world.transform_point3(eye);
    // The mirror image of the eye about the ego's axis: as far right.
    let right = ego.transform_point3(DVec3::new(eye_ego.x, -eye_ego.y, eye_ego.z));
    let (eye_cd0, right_cd0) = (matrix_cd_toward(&rig, eye), matrix_cd_toward(&rig, right));
    assert!(
        eye_cd0 > 1000.0 && right_cd0 > 1000.0,
        "{eye_cd0} {right_cd0}"
    );

    let t0 = std::time::Instant::now();
    let n = rig
        .enable_adb(live_scene::sim::adb::LawConfig::default(), 80.0, t0)
        .unwrap();
    assert_eq!(n, 2);
    let mut state = SimState::default();
    rig.apply_at(&state, t0);
    let (eye_cd, right_cd) = (matrix_cd_toward(&rig, eye), matrix_cd_toward(&rig, right));
    assert_eq!(eye_cd, 0.0, "the eye is in a dimmed segment of both lamps");
    assert!(
        (right_cd - right_cd0).abs() <= 1e-9 * right_cd0,
        "{right_cd} vs {right_cd0}"
    );
    let regions = &rig.adb().unwrap().regions()[0];
    assert_eq!(regions.len(), 1);
    assert_eq!(rig.counts().law_updates, 1);

    // A detection list (world frame) at the right-hand point: from now on traffic is ignored.
    state.detections = Some(sim_link::receiver::DetectionList {
        frame: sim_link::protocol::EyeFrame::World,
        seen_at: t0,
        points: vec![sim_link::protocol::DetectedPoint {
            id: 9,
            position_m: right.to_array(),
        }],
        generation: 1,
    });
    let t1 = t0 + std::time::Duration::from_millis(100);
    rig.apply_at(&state, t1);
    assert_eq!(matrix_cd_toward(&rig, right), 0.0);
    // The traffic track is held 0.3 s, then the level rises in 0.2 s.
    rig.apply_at(&state, t0 + std::time::Duration::from_secs(1));
    rig.apply_at(&state, t0 + std::time::Duration::from_secs(2));
    assert!((matrix_cd_toward(&rig, eye) - eye_cd0).abs() <= 1e-9 * eye_cd0);
    // Below the gate (a pose at 20 km/h): lower beams only.
    state.own.pose = Some(Pose {
        speed_mps: 20.0 / 3.6,
        ..rig.own_scene_pose()
    });
    rig.apply_at(&state, t0 + std::time::Duration::from_secs(3));
    assert_eq!(matrix_cd_toward(&rig, eye), 0.0);
    assert_eq!(
        matrix_cd_toward(&rig, right + DVec3::new(0.0, 0.0, 0.0)),
        0.0
    );
}
