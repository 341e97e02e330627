//! Whole runs of the track test on the synthetic ADB vehicle.

use super::*;
use crate::synthetic::ego_scene;

fn ego() -> Ego {
    Ego::from_scene(&ego_scene(), None).unwrap()
}

fn summary(r: &ScenarioResult) -> String {
    let bins: Vec<String> = r
        .bins
        .iter()
        .map(|b| {
            format!(
                "{}-{} m: {:?} lx (raw {:?} at {:?} m) limit {} {}",
                b.bin.from_m,
                b.bin.to_m,
                b.max_lx(),
                b.max_raw_lx,
                b.at_range_m,
                b.bin.limit_lx(),
                if b.pass { "pass" } else { "FAIL" }
            )
        })
        .collect();
    format!(
        "scenario {} ({}): {}; transition {:?}",
        r.scenario.number,
        r.scenario.name,
        bins.join("; "),
        r.transition
    )
}

/// The default law on the synthetic vehicle passes every scenario, with light measured in every
/// bin (the low beams always reach the photometers, so a bin maximum of 0 would mean the
/// photometers were never lit at all) and transition edges found in every scenario.
#[test]
fn a_working_law_passes_all_eight() {
    let e = ego();
    for s in &SCENARIOS {
        let r = run_scenario(&e, &LawConfig::default(), &TrackConfig::default(), s).unwrap();
        assert!(r.pass, "{}", summary(&r));
        assert_eq!(r.bins.len(), s.bins().len());
        assert!(
            r.bins
                .iter()
                .all(|b| b.max_raw_lx.is_some_and(|m| m > 0.001)),
            "{}",
            summary(&r)
        );
        assert!(r.transition.edges > 0, "{}", summary(&r));
        assert!(r.samples > 500 && r.excluded == 0, "{}", summary(&r));
    }
}

/// The matrix beams left fully on: scenario 1 fails in every bin (the synthetic high beam gives
/// ~50 000 cd near H-V: 220 lx at 15 m, 1 lx at 220 m, above every limit).
#[test]
fn a_lamp_that_never_dims_fails_scenario_1() {
    let track = TrackConfig {
        dimming: false,
        ..TrackConfig::default()
    };
    let r = run_scenario(&ego(), &LawConfig::default(), &track, &SCENARIOS[0]).unwrap();
    assert!(!r.pass);
    assert!(r.bins.iter().all(|b| !b.pass), "{}", summary(&r));
}

/// With 0.5 s latency and no prediction, the law dims where the stimulus was half a second ago.
/// The lag is the change of the stimulus's H seen from a lamp over that time (plus one update
/// period of waiting for the next frame). Where it stays below the margin the dimmed region
/// still covers the photometer, so the bin must pass; where it exceeds margin + hysteresis + one
/// 1° column for longer than the rise time, the photometer's column is lit, so the bin must
/// fail. The lag is computed here from the geometry alone, independently of the law.
#[test]
fn a_law_with_half_a_second_of_latency_fails_where_it_should() {
    let law = LawConfig {
        latency_s: 0.5,
        predict: false,
        ..LawConfig::default()
    };
    let track = TrackConfig::default();
    let e = ego();
    let (mut must_pass, mut must_fail) = (0, 0);
    for s in &SCENARIOS {
        let r = run_scenario(&e, &law, &track, s).unwrap();
        let lags = lag_by_bin(&e, &law, &track, s);
        for (b, (max_lag, sustained_lag)) in r.bins.iter().zip(lags) {
            if max_lag < law.margin_deg {
                must_pass += 1;
                assert!(b.pass, "lag ≤ {max_lag:.2}°: {}", summary(&r));
            }
            if sustained_lag > law.margin_deg + law.hysteresis_deg + 1.0 {
                must_fail += 1;
                assert!(!b.pass, "lag ≥ {sustained_lag:.2}°: {}", summary(&r));
            }
        }
    }
    // Both kinds occur: measured 6 bins that must pass (scenario 1 from 60 m, 3 from 30 to 60 m,
    // 4 from 60 m, 7 from 60 m) and 3 that must fail (15–30 m of scenarios 1, 5 and 6).
    assert!(must_pass >= 5 && must_fail >= 3, "{must_pass} {must_fail}");
    // And the default law, which predicts, makes up for the same latency.
    let predicting = LawConfig {
        latency_s: 0.5,
        ..LawConfig::default()
    };
    let r = run_scenario(&e, &predicting, &track, &SCENARIOS[0]).unwrap();
    assert!(r.pass, "{}", summary(&r));
}

/// Per bin of `s`: the largest lag (degrees of H, either lamp) and the largest lag held for the
/// whole rise time before a moment in the bin.
fn lag_by_bin(e: &Ego, law: &LawConfig, track: &TrackConfig, s: &Scenario) -> Vec<(f64, f64)> {
    let mut e = e.clone();
    let layout = Layout::new(s, track.lane_width_m);
    let w = layout.world_from_stimulus(s.stimulus);
    let photometers = match s.stimulus {
        Stimulus::Oncoming => geometry::oncoming_photometers(),
        Stimulus::Preceding => geometry::preceding_photometers(),
    };
    let v = s.speed_kmh() / 3.6;
    let start = s.max_range_m + v * (track.run_up_s + law.latency_s);
    let first = w.transform_point3(photometers[0].position_m);
    let s0 = start_station(&mut e, &layout, first, start);
    let ds = v * layout.station_per_lane_m(layout.ego_offset_m());
    let lamps = e.controlled_lamps();
    // H of every photometer from every lamp at time t, and the ranges.
    let mut at = |t: f64| -> (Vec<f64>, Vec<f64>) {
        e.set_pose(e.pose_at(&layout, s0 + ds * t, 0.0));
        let vehicle_from_world = e.world_from_vehicle().inverse();
        let centre = e.lamp_centroid_m();
        let mut h = Vec::new();
        let mut r = Vec::new();
        for p in &photometers {
            let pw = w.transform_point3(p.position_m);
            r.push((pw - centre).length());
            for l in &lamps {
                h.push(
                    l.hv_deg_of_vehicle_point(vehicle_from_world.transform_point3(pw))
                        .0,
                );
            }
        }
        (h, r)
    };
    let bins = s.bins();
    let mut out = vec![(0.0f64, 0.0f64); bins.len()];
    let dt = 0.01;
    let delay = law.latency_s + law.update_period_s;
    let mut history: Vec<f64> = Vec::new();
    let mut k = 0;
    loop {
        let t = k as f64 * dt;
        k += 1;
        let (h_now, r_now) = at(t);
        let (h_then, _) = at(t - delay);
        let (h_seen, _) = at(t - law.latency_s);
        // Largest lag of any lamp and photometer against the longest delay, and the smallest
        // against the shortest (what is sure to be lit).
        let lag_max = h_now
            .iter()
            .zip(&h_then)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let lag_min = h_now
            .iter()
            .zip(&h_seen)
            .map(|(a, b)| (a - b).abs())
            .fold(f64::INFINITY, f64::min);
        history.push(lag_min);
        let held = (law.rise_s / dt).ceil() as usize;
        let sustained = if history.len() > held {
            history[history.len() - held - 1..]
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        } else {
            0.0
        };
        let nearest = r_now.iter().copied().fold(f64::INFINITY, f64::min);
        for &r in &r_now {
            if let Some(b) = Scenario::bin_index(&bins, r) {
                out[b].0 = out[b].0.max(lag_max);
                out[b].1 = out[b].1.max(sustained);
            }
        }
        if nearest < MIN_RANGE_M - 1.0 || t > 60.0 {
            break;
        }
    }
    out
}

/// A 2° nose-up bump (0.3 s) while the oncoming driver is 150 m away raises the low beams'
/// cut-off above the driver's eye (0.2° up at 150 m), so the 120–220 m bin fails unless the
/// bump's samples are dropped; the ±0.3° exclusion drops them.
#[test]
fn the_pitch_exclusion_drops_a_bump() {
    let s = &SCENARIOS[0];
    let v = s.speed_kmh() / 3.6;
    let start = s.max_range_m + v * (1.0 + LawConfig::default().latency_s);
    let bump_s = (start - 150.0) / v;
    let pitch = PitchModel {
        bumps: vec![PitchBump {
            start_s: bump_s,
            duration_s: 0.3,
            peak_deg: -2.0,
        }],
        ..PitchModel::default()
    };
    let with_exclusion = TrackConfig {
        pitch: pitch.clone(),
        ..TrackConfig::default()
    };
    let without = TrackConfig {
        pitch,
        pitch_exclusion_deg: 10.0,
        ..TrackConfig::default()
    };
    let law = LawConfig::default();
    let r = run_scenario(&ego(), &law, &with_exclusion, s).unwrap();
    assert!(
        r.pass && r.excluded > 50,
        "{} excluded {}",
        summary(&r),
        r.excluded
    );
    let r = run_scenario(&ego(), &law, &without, s).unwrap();
    assert_eq!(r.excluded, 0);
    assert!(!r.bins[3].pass, "{}", summary(&r));
}

/// Rounding at the limits is decimal: 3.15 lx is 3.2 lx and fails 3.1 lx; 3.149 lx passes;
/// 18.95 lx fails 18.9 lx; a bin without samples fails.
#[test]
fn bins_round_to_tenths_at_the_limits() {
    assert_eq!(bin_verdict(Some(3.15), 31), (Some(32), false));
    assert_eq!(bin_verdict(Some(3.149), 31), (Some(31), true));
    assert_eq!(bin_verdict(Some(3.1), 31), (Some(31), true));
    assert_eq!(bin_verdict(Some(18.95), 189), (Some(190), false));
    assert_eq!(bin_verdict(Some(0.349_999), 3), (Some(3), true));
    assert_eq!(bin_verdict(Some(0.35), 3), (Some(4), false));
    assert_eq!(bin_verdict(None, 31), (None, false));
}

#[test]
fn an_ego_needs_a_lit_vehicle() {
    let mut scene = ego_scene();
    assert!(matches!(
        Ego::from_scene(&scene, Some("other")),
        Err(TrackError::UnknownVehicle { .. })
    ));
    for l in &mut scene.lamps {
        l.on = false;
    }
    assert!(matches!(
        Ego::from_scene(&scene, None),
        Err(TrackError::NoLamps(_))
    ));
    assert!(matches!(
        Ego::from_scene(&Scene::default(), None),
        Err(TrackError::NoVehicle)
    ));
}

/// The synthetic vehicle with its matrix beams replaced by pixel beams: 400 × 200 pixels of
/// 0.035° over H −7…7°, V −3.5…3.5°, a uniform 50 000 cd (a DMD module's field and peak).
fn pixel_ego() -> Ego {
    use photometry::adaptive::{AdaptiveModel, HvWindow, PixelBase, PixelFilter, PixelGrid};
    let grid = PixelGrid::new(
        HvWindow::new([-7.0, 7.0], [-3.5, 3.5]).unwrap(),
        400,
        200,
        PixelFilter::Nearest,
    )
    .unwrap();
    let model = AdaptiveModel::pixel(PixelBase::UniformCd(50_000.0), grid).unwrap();
    let mut scene = ego_scene();
    for l in &mut scene.lamps {
        if l.adaptive().is_some() {
            *l = l.clone().with_adaptive(model.clone());
        }
    }
    Ego::from_scene(&scene, None).unwrap()
}

/// Pixel beams pass scenarios 1 and 7 with the default law; with a 0.5° ramp the measured
/// transition zone is the ramp less the pixels it quantises away (0.035° pixels: between 0.43°
/// and 0.5°; measured 0.42–0.455°), and a 1.5° ramp (measured 1.365°) fails the 1.0° limit
/// (S9.4.1.6.4.5) though the glare bins pass.
#[test]
fn pixel_beams_and_the_transition_zone_limit() {
    let e = pixel_ego();
    let track = TrackConfig::default();
    for s in [&SCENARIOS[0], &SCENARIOS[6]] {
        let r = run_scenario(&e, &LawConfig::default(), &track, s).unwrap();
        assert!(r.pass, "{}", summary(&r));
        let soft = LawConfig {
            transition_deg: 0.5,
            ..LawConfig::default()
        };
        let r = run_scenario(&e, &soft, &track, s).unwrap();
        assert!(r.pass, "{}", summary(&r));
        let t = r.transition.max_deg;
        assert!(t > 0.43 && t <= 0.5 + 1e-6, "{}", summary(&r));
        let wide = LawConfig {
            transition_deg: 1.5,
            ..LawConfig::default()
        };
        let r = run_scenario(&e, &wide, &track, s).unwrap();
        assert!(r.bins.iter().all(|b| b.pass), "{}", summary(&r));
        assert!(
            !r.transition.pass && r.transition.max_deg > 1.3,
            "{}",
            summary(&r)
        );
        assert!(!r.pass);
    }
}
