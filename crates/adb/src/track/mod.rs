//! The FMVSS 108 ADB virtual track test (49 CFR 571.108 S14.9.3.12, glare limits of
//! S9.4.1.6.4.2) and the transition-zone check (S9.4.1.6.4.5).
//!
//! A run of one scenario ([`run_scenario`]):
//!
//! 1. The road and the stimulus vehicle are laid out ([`geometry`]); the stimulus stands still at
//!    station 0 and the ego vehicle drives its lane toward it at the top of the scenario's speed
//!    band, from a range of `max_range + v · (run_up_s + latency_s)` until the nearest photometer
//!    is 12 m away (or the ego has passed it).
//! 2. Every `sample_period_s` the ego is posed (road heading, the scene's static attitude, and
//!    the pitch model's dynamic pitch, [`PitchModel`]) and the illuminance at each photometer is
//!    summed over the ego's lamps with the one point-source law,
//!    `photometry::illuminance::point_illuminance_lx` (`E = I·cos α / r²`, I from
//!    `LampInstance::intensity_cd`, the lamp as commanded; α between the aperture's normal and
//!    the light). The range of a photometer is its distance from the centroid of the ego's lamps.
//! 3. Every `update_period_s` the law ([`crate::law`]) is updated with the detection the camera
//!    made `latency_s` earlier: the stimulus's protected points in the ego vehicle frame as the
//!    ego was then; its commands are applied to the ego's adaptive lamps at once.
//! 4. Pitch exclusion: the mean of the ego's pitch over the samples scored (a photometer
//!    between 15 m and the maximum range); samples more than `pitch_exclusion_deg` (0.3°) from
//!    it are dropped.
//! 5. Per distance bin ([`Scenario::bins`]), the largest illuminance of any photometer, rounded to
//!    0.1 lx by decimal rounding ([`crate::round`]) and compared with the limit: pass when
//!    rounded ≤ limit.
//!
//! The transition zone ([`transition`]) is checked with the ego standing at ranges inside the
//! scenario, after the law has settled.

pub mod commanded;
pub mod geometry;
pub mod scenario;
pub mod transition;

use glam::{DMat4, DVec3};
use photometry::illuminance::point_illuminance_lx;
use scene::{Euler, LampId, Scene, VehiclePose};

use crate::law::{ControlledLamp, Detection, Law, LawConfig, LawError};
use geometry::{Layout, Photometer};
pub use scenario::{Bin, MIN_RANGE_M, Road, SCENARIOS, Scenario, Stimulus};
pub use transition::TransitionResult;

/// Why a track test cannot run.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    #[error("the scene has no vehicle")]
    NoVehicle,
    #[error("the scene has no vehicle named `{name}` (vehicles: {known})")]
    UnknownVehicle { name: String, known: String },
    #[error("vehicle `{0}` has no lamp switched on")]
    NoLamps(String),
    #[error("law settings: {0}")]
    Law(#[from] LawError),
    #[error("{name} = {value}: expected {expected}")]
    Setting {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
}

/// The ego vehicle's dynamic pitch (positive nose down, as `VehiclePose::dynamic_pitch_rad`):
/// `amplitude · sin(2π f t)` (the body's pitch mode on a smooth road) plus raised-cosine bumps.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PitchModel {
    pub amplitude_deg: f64,
    pub frequency_hz: f64,
    pub bumps: Vec<PitchBump>,
}

/// One bump: `peak · (1 − cos(2π (t − start) / duration)) / 2` for `start ≤ t ≤ start + duration`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PitchBump {
    pub start_s: f64,
    pub duration_s: f64,
    pub peak_deg: f64,
}

impl Default for PitchModel {
    /// 0.1° at 1.2 Hz: a smooth test surface keeps the pitch well inside the ±0.3° exclusion.
    fn default() -> Self {
        Self {
            amplitude_deg: 0.1,
            frequency_hz: 1.2,
            bumps: Vec::new(),
        }
    }
}

impl PitchModel {
    /// Dynamic pitch at `t_s`, degrees.
    pub fn pitch_deg(&self, t_s: f64) -> f64 {
        let base = self.amplitude_deg * (std::f64::consts::TAU * self.frequency_hz * t_s).sin();
        base + self
            .bumps
            .iter()
            .filter(|b| b.duration_s > 0.0 && t_s >= b.start_s && t_s <= b.start_s + b.duration_s)
            .map(|b| {
                let x = (t_s - b.start_s) / b.duration_s;
                b.peak_deg * 0.5 * (1.0 - (std::f64::consts::TAU * x).cos())
            })
            .sum::<f64>()
    }
}

/// How the track is driven and scored.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TrackConfig {
    /// Time between two illuminance samples, s.
    pub sample_period_s: f64,
    /// Lane width, m (the NPRM's 10–12 ft).
    pub lane_width_m: f64,
    /// Driving before the scored range begins, so the law has seen the stimulus, s.
    pub run_up_s: f64,
    pub pitch: PitchModel,
    /// Samples whose pitch is farther than this from the run's mean are dropped, degrees.
    pub pitch_exclusion_deg: f64,
    /// false: the adaptive lamps stay fully on (a lamp that never dims; the baseline).
    pub dimming: bool,
}

impl Default for TrackConfig {
    fn default() -> Self {
        Self {
            sample_period_s: 0.002,
            lane_width_m: 3.6,
            run_up_s: 1.0,
            pitch: PitchModel::default(),
            pitch_exclusion_deg: 0.3,
            dimming: true,
        }
    }
}

impl TrackConfig {
    fn validate(&self) -> Result<(), TrackError> {
        let checks: [(&'static str, f64, f64, f64); 6] = [
            ("sample_period_s", self.sample_period_s, 1e-4, 0.1),
            ("lane_width_m", self.lane_width_m, 2.0, 6.0),
            ("run_up_s", self.run_up_s, 0.0, 10.0),
            ("pitch_exclusion_deg", self.pitch_exclusion_deg, 0.0, 10.0),
            ("pitch amplitude_deg", self.pitch.amplitude_deg, 0.0, 5.0),
            ("pitch frequency_hz", self.pitch.frequency_hz, 0.0, 50.0),
        ];
        for (name, value, lo, hi) in checks {
            if !(value.is_finite() && value >= lo && value <= hi) {
                return Err(TrackError::Setting {
                    name,
                    value,
                    expected: "a finite number within its documented range",
                });
            }
        }
        Ok(())
    }
}

/// The ego vehicle: a scene of its own with just that vehicle and its lamps that are on.
#[derive(Clone, Debug)]
pub struct Ego {
    pub name: String,
    scene: Scene,
    /// The scene vehicle's own attitude and dynamic pitch (load state), kept on the track.
    static_pose: VehiclePose,
    /// Lamps of `scene` that are adaptive, in the order of the law's lamps.
    adaptive: Vec<LampId>,
}

impl Ego {
    /// The vehicle `name` of `scene` (default: the first with an adaptive lamp, else the first).
    pub fn from_scene(scene: &Scene, name: Option<&str>) -> Result<Self, TrackError> {
        let index = match name {
            Some(n) => scene
                .vehicles
                .iter()
                .position(|v| v.name == n)
                .ok_or_else(|| TrackError::UnknownVehicle {
                    name: n.to_string(),
                    known: scene
                        .vehicles
                        .iter()
                        .map(|v| v.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                })?,
            None => scene
                .vehicles
                .iter()
                .position(|v| v.lamps.iter().any(|&l| scene.lamps[l].adaptive().is_some()))
                .or((!scene.vehicles.is_empty()).then_some(0))
                .ok_or(TrackError::NoVehicle)?,
        };
        let v = &scene.vehicles[index];
        let lamps: Vec<scene::LampInstance> = v
            .lamps
            .iter()
            .map(|&l| scene.lamps[l].clone())
            .filter(|l| l.on && l.intensity_scale() > 0.0)
            .map(|mut l| {
                l.vehicle = Some(0);
                l
            })
            .collect();
        if lamps.is_empty() {
            return Err(TrackError::NoLamps(v.name.clone()));
        }
        let adaptive = (0..lamps.len())
            .filter(|&i| lamps[i].adaptive().is_some())
            .collect();
        let mut vehicle = v.clone();
        vehicle.lamps = (0..lamps.len()).collect();
        vehicle.body_meshes.clear();
        vehicle.body_local.clear();
        let own = Scene {
            name: scene.name.clone(),
            lamps,
            vehicles: vec![vehicle],
            ..Scene::default()
        };
        Ok(Self {
            name: v.name.clone(),
            static_pose: v.pose,
            scene: own,
            adaptive,
        })
    }

    /// The ego's lamps (all on).
    pub fn lamps(&self) -> &[scene::LampInstance] {
        &self.scene.lamps
    }

    /// How many of them the law drives.
    pub fn adaptive_count(&self) -> usize {
        self.adaptive.len()
    }

    /// The law's view of the adaptive lamps.
    pub fn controlled_lamps(&self) -> Vec<ControlledLamp> {
        self.adaptive
            .iter()
            .filter_map(|&l| ControlledLamp::from_scene_lamp(&self.scene.lamps[l]))
            .collect()
    }

    /// Poses the ego at centre-line station `s_m` of `layout` with dynamic pitch `pitch_deg`.
    fn pose_at(&self, layout: &Layout, s_m: f64, pitch_deg: f64) -> VehiclePose {
        let (p, heading) = layout.pose(s_m, layout.ego_offset_m());
        let a = self.static_pose.attitude;
        VehiclePose {
            position_m: p.extend(0.0),
            attitude: Euler::new(heading + a.yaw_rad, a.pitch_rad, a.roll_rad),
            dynamic_pitch_rad: self.static_pose.dynamic_pitch_rad + pitch_deg.to_radians(),
        }
    }

    fn set_pose(&mut self, pose: VehiclePose) {
        self.scene.set_vehicle_pose(0, pose);
    }

    /// Centroid of the lamps' photometric centres, world, m.
    fn lamp_centroid_m(&self) -> DVec3 {
        let n = self.scene.lamps.len() as f64;
        self.scene
            .lamps
            .iter()
            .map(|l| l.world_position_m())
            .sum::<DVec3>()
            / n
    }

    /// Illuminance (lx) at a world point on an aperture with world normal `normal`, summed over
    /// the lamps as commanded.
    pub fn illuminance_lx(&self, p_m: DVec3, normal: DVec3) -> f64 {
        self.scene
            .lamps
            .iter()
            .map(|l| {
                point_illuminance_lx(p_m - l.world_position_m(), normal, |d| l.intensity_cd(d))
            })
            .sum()
    }

    /// Commands the adaptive lamps (in the law's order).
    fn command(&mut self, states: impl IntoIterator<Item = photometry::adaptive::AdaptiveState>) {
        for (&l, s) in self.adaptive.iter().zip(states) {
            // The law builds states from the same models, so they always fit.
            self.scene
                .set_lamp_adaptive_state(l, s)
                .expect("the law's state fits its lamp");
        }
    }

    fn world_from_vehicle(&self) -> DMat4 {
        self.scene.vehicles[0].world_from_vehicle
    }
}

/// Every sample of one photometer that was scored.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    pub photometer: &'static str,
    /// (range m, illuminance lx) of the samples kept after the pitch exclusion.
    pub points: Vec<(f64, f64)>,
}

/// One bin's verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct BinResult {
    pub bin: Bin,
    /// The largest illuminance in the bin, as computed (None: no sample fell in it).
    pub max_raw_lx: Option<f64>,
    /// It rounded to tenths of a lux (decimal rounding).
    pub max_tenths: Option<i64>,
    /// Which photometer and at what range.
    pub photometer: Option<&'static str>,
    pub at_range_m: Option<f64>,
    pub pass: bool,
}

impl BinResult {
    /// The rounded maximum in lux.
    pub fn max_lx(&self) -> Option<f64> {
        self.max_tenths.map(crate::round::lx_from_tenths)
    }
}

/// One scenario's result.
#[derive(Clone, Debug)]
pub struct ScenarioResult {
    pub scenario: Scenario,
    pub speed_kmh: f64,
    pub radius_m: Option<f64>,
    pub bins: Vec<BinResult>,
    pub transition: TransitionResult,
    /// Every bin and the transition zone pass.
    pub pass: bool,
    /// Samples scored and dropped by the pitch exclusion.
    pub samples: usize,
    pub excluded: usize,
    pub mean_pitch_deg: f64,
    pub traces: Vec<Trace>,
}

/// A bin's maximum rounded to tenths of a lux (decimal rounding) and whether it is within
/// `limit_tenths`; a bin with no sample fails.
pub fn bin_verdict(max_raw_lx: Option<f64>, limit_tenths: i64) -> (Option<i64>, bool) {
    let tenths = max_raw_lx.and_then(crate::round::tenths_decimal);
    (tenths, tenths.is_some_and(|m| m <= limit_tenths))
}

/// Runs scenario `scenario` for `ego` under `law_config` (module docs).
pub fn run_scenario(
    ego: &Ego,
    law_config: &LawConfig,
    track: &TrackConfig,
    scenario: &Scenario,
) -> Result<ScenarioResult, TrackError> {
    law_config.validate()?;
    track.validate()?;
    let mut ego = ego.clone();
    let layout = Layout::new(scenario, track.lane_width_m);
    let world_from_stim = layout.world_from_stimulus(scenario.stimulus);
    let photometers: Vec<Photometer> = match scenario.stimulus {
        Stimulus::Oncoming => geometry::oncoming_photometers(),
        Stimulus::Preceding => geometry::preceding_photometers(),
    };
    let photo_world: Vec<(DVec3, DVec3)> = photometers
        .iter()
        .map(|p| {
            (
                world_from_stim.transform_point3(p.position_m),
                world_from_stim.transform_vector3(p.normal),
            )
        })
        .collect();
    let protected_world: Vec<DVec3> = geometry::protected_points(scenario.stimulus)
        .iter()
        .map(|&p| world_from_stim.transform_point3(p))
        .collect();

    let v_mps = scenario.speed_kmh() / 3.6;
    let ds_dt = v_mps * layout.station_per_lane_m(layout.ego_offset_m());
    let start_range = scenario.max_range_m + v_mps * (track.run_up_s + law_config.latency_s);
    let s0 = start_station(&mut ego, &layout, photo_world[0].0, start_range);
    let station = |t: f64| s0 + ds_dt * t;

    let mut law = Law::new(*law_config, ego.controlled_lamps())?;
    let bins = scenario.bins();
    // Per sample: pitch and, per photometer, (range, lx).
    let mut samples: Vec<(f64, Vec<(f64, f64)>)> = Vec::new();
    let mut next_update_s = 0.0;
    let mut previous_nearest = f64::INFINITY;
    let t_max = 2.0 * (start_range + 50.0) / v_mps + 5.0;
    let mut i: u64 = 0;
    loop {
        let t = i as f64 * track.sample_period_s;
        i += 1;
        if t > t_max {
            break;
        }
        if track.dimming && t + 1e-12 >= next_update_s {
            next_update_s += law_config.update_period_s;
            let seen_s = t - law_config.latency_s;
            ego.set_pose(ego.pose_at(&layout, station(seen_s), track.pitch.pitch_deg(seen_s)));
            let vehicle_from_world = ego.world_from_vehicle().inverse();
            let det = Detection {
                id: 1,
                time_s: seen_s,
                points_m: protected_world
                    .iter()
                    .map(|&p| vehicle_from_world.transform_point3(p))
                    .collect(),
            };
            let commands = law.update(t, scenario.speed_kmh(), &[det]);
            ego.command(commands.into_iter().map(|c| c.state));
        }
        let pitch = track.pitch.pitch_deg(t);
        ego.set_pose(ego.pose_at(&layout, station(t), pitch));
        let centre = ego.lamp_centroid_m();
        let per: Vec<(f64, f64)> = photo_world
            .iter()
            .map(|&(p, n)| ((p - centre).length(), ego.illuminance_lx(p, n)))
            .collect();
        let nearest = per.iter().map(|x| x.0).fold(f64::INFINITY, f64::min);
        samples.push((pitch, per));
        if nearest < MIN_RANGE_M - 3.0 || nearest > previous_nearest + 1e-9 {
            break;
        }
        previous_nearest = nearest;
    }

    // Pitch exclusion over the scored samples.
    let scored = |per: &[(f64, f64)]| {
        per.iter()
            .any(|&(r, _)| (MIN_RANGE_M..=scenario.max_range_m).contains(&r))
    };
    let in_window: Vec<&(f64, Vec<(f64, f64)>)> = samples.iter().filter(|s| scored(&s.1)).collect();
    let mean_pitch_deg = if in_window.is_empty() {
        0.0
    } else {
        in_window.iter().map(|s| s.0).sum::<f64>() / in_window.len() as f64
    };
    let mut excluded = 0;
    let mut results: Vec<BinResult> = bins
        .iter()
        .map(|&bin| BinResult {
            bin,
            max_raw_lx: None,
            max_tenths: None,
            photometer: None,
            at_range_m: None,
            pass: false,
        })
        .collect();
    let mut traces: Vec<Trace> = photometers
        .iter()
        .map(|p| Trace {
            photometer: p.name,
            points: Vec::new(),
        })
        .collect();
    for (pitch, per) in &in_window {
        if (pitch - mean_pitch_deg).abs() > track.pitch_exclusion_deg {
            excluded += 1;
            continue;
        }
        for (k, &(r, lx)) in per.iter().enumerate() {
            let Some(b) = Scenario::bin_index(&bins, r) else {
                continue;
            };
            traces[k].points.push((r, lx));
            let res = &mut results[b];
            if res.max_raw_lx.is_none_or(|m| lx > m) {
                res.max_raw_lx = Some(lx);
                res.photometer = Some(photometers[k].name);
                res.at_range_m = Some(r);
            }
        }
    }
    for r in &mut results {
        (r.max_tenths, r.pass) = bin_verdict(r.max_raw_lx, r.bin.limit_tenths);
    }
    let transition = transition::check_scenario(&ego, law_config, track, scenario)?;
    let pass = results.iter().all(|r| r.pass) && transition.pass;
    Ok(ScenarioResult {
        scenario: *scenario,
        speed_kmh: scenario.speed_kmh(),
        radius_m: scenario.radius_m(),
        bins: results,
        transition,
        pass,
        samples: in_window.len(),
        excluded,
        mean_pitch_deg,
        traces,
    })
}

/// The centre-line station (≤ 0) at which the ego's lamps are `range_m` from `target_m`
/// (bisection; the range falls as the ego comes nearer).
pub(crate) fn start_station(ego: &mut Ego, layout: &Layout, target_m: DVec3, range_m: f64) -> f64 {
    let range_at = |ego: &mut Ego, s: f64| {
        ego.set_pose(ego.pose_at(layout, s, 0.0));
        (ego.lamp_centroid_m() - target_m).length()
    };
    // A left-curve ego lane is the outer one; search at most 0.9 of a half turn back.
    let far = match layout.radius_m {
        None => -(range_m + 50.0),
        Some(r) => -(range_m * 2.0).min(0.9 * std::f64::consts::PI * r),
    };
    let (mut lo, mut hi) = (far, 0.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if range_at(ego, mid) > range_m {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Runs `scenarios` in order, calling `progress` before each.
pub fn run_all(
    ego: &Ego,
    law_config: &LawConfig,
    track: &TrackConfig,
    scenarios: &[&Scenario],
    mut progress: impl FnMut(&Scenario),
) -> Result<Vec<ScenarioResult>, TrackError> {
    scenarios
        .iter()
        .map(|s| {
            progress(s);
            run_scenario(ego, law_config, track, s)
        })
        .collect()
}

#[cfg(test)]
mod tests;
