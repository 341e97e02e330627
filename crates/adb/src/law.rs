//! The glare-free high beam: from the points of other road users to protect, the region of each
//! adaptive lamp to dim and the segment levels or pixel mask that dim it.
//!
//! One update ([`Law::update`]) does, in order:
//!
//! 1. **Speed gate** (FMVSS 108 S9.4.1.6.4.6: lower beams only below 32 km/h): below
//!    `speed_gate_kmh` every adaptive lamp is commanded to 0; it opens again at
//!    `speed_gate_kmh + speed_gate_hysteresis_kmh`.
//! 2. **Tracks**: each [`Detection`] (points in the ego vehicle frame, at the time they were seen)
//!    updates the track of its id. A track that receives no new detection for `hold_s` is dropped. With `predict`, the
//!    points are carried to the present at the velocity of the last two detections (in the vehicle
//!    frame, so the ego's own motion is included): `p(now) = p₁ + (p₁ − p₀)·(now − t₁)/(t₁ − t₀)`.
//!    That is how the law makes up for the detection latency; without it a point is where it was
//!    seen.
//! 3. **Regions**: per lamp and track, the H-V box of the track's points seen from the lamp's
//!    photometric centre (`H = atan2(−y, x)`, `V = atan2(z, √(x² + y²))` in the photometric
//!    frame, `docs/conventions.md` §4), widened by `margin_deg` on every side. Points behind the
//!    lamp (|H| > 90°) are left out.
//! 4. **Levels**: a cell (a segment's H-V footprint or a pixel's) at H-V distance `δ` from a
//!    region (`δ = max(δH, δV)`, 0 when they overlap) gets the ramp `clamp(δ / transition_deg, 0,
//!    1)` (with `transition_deg = 0`: 0 when they overlap, else 1); several regions, the smallest
//!    level. Hysteresis: with `L_off` from regions widened by `margin_deg` and `L_on` from regions
//!    widened by `margin_deg + hysteresis_deg`, the new target is `min(L_off, max(L_prev, L_on))`:
//!    a cell dims as soon as a region reaches it but comes back only once the region is
//!    `hysteresis_deg` further away.
//! 5. **Slew**: each level moves toward its target by at most `Δt / fall_s` down and `Δt / rise_s`
//!    up (0 s: at once), modelling the rise and fall times of the LEDs or pixels.
//!
//! The law is deterministic: the same detections at the same times give the same commands.

use std::collections::BTreeMap;
use std::sync::Arc;

use glam::{DMat4, DVec3};
use photometry::adaptive::{AdaptiveModel, AdaptiveState, HvWindow, PixelGrid};
use photometry::frame::hv_deg_from_direction;

/// Why a law's settings are refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LawError {
    #[error("{name} = {value}: expected a number from {lo} to {hi}")]
    Setting {
        name: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
    },
}

/// The law's settings (angles in degrees, times in seconds, speeds in km/h). Read from a TOML
/// table with these names (every key optional, unknown keys refused).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LawConfig {
    /// Added on every side of the H-V box of a road user's points.
    pub margin_deg: f64,
    /// Width of the ramp from dimmed (0) to full (1) beside a region; 0: hard on/off.
    pub transition_deg: f64,
    /// How much farther a region must move away before a dimmed cell comes back on.
    pub hysteresis_deg: f64,
    /// From what a camera sees to the detection the law receives (the track test delays its
    /// detections by this much).
    pub latency_s: f64,
    /// Carry each track to the present at its last velocity (makes up for the latency).
    pub predict: bool,
    /// How long a road user stays protected after its last detection.
    pub hold_s: f64,
    /// Lower beams only below this speed (FMVSS 108 S9.4.1.6.4.6: 32 km/h).
    pub speed_gate_kmh: f64,
    /// The gate opens again only at `speed_gate_kmh` plus this.
    pub speed_gate_hysteresis_kmh: f64,
    /// Time for a level to rise from 0 to 1.
    pub rise_s: f64,
    /// Time for a level to fall from 1 to 0.
    pub fall_s: f64,
    /// Time between two updates (a camera frame).
    pub update_period_s: f64,
}

impl Default for LawConfig {
    fn default() -> Self {
        Self {
            margin_deg: 1.0,
            transition_deg: 0.0,
            hysteresis_deg: 0.5,
            latency_s: 0.1,
            predict: true,
            hold_s: 0.3,
            speed_gate_kmh: 32.0,
            speed_gate_hysteresis_kmh: 3.0,
            rise_s: 0.2,
            fall_s: 0.02,
            update_period_s: 1.0 / 60.0,
        }
    }
}

impl LawConfig {
    /// Checks every setting: finite, within its range (angles 0–10°, times 0–10 s, speeds 0–300
    /// km/h, the update period 1 ms – 1 s).
    pub fn validate(&self) -> Result<(), LawError> {
        let checks: [(&'static str, f64, f64, f64); 10] = [
            ("margin_deg", self.margin_deg, 0.0, 10.0),
            ("transition_deg", self.transition_deg, 0.0, 10.0),
            ("hysteresis_deg", self.hysteresis_deg, 0.0, 10.0),
            ("latency_s", self.latency_s, 0.0, 10.0),
            ("hold_s", self.hold_s, 0.0, 10.0),
            ("speed_gate_kmh", self.speed_gate_kmh, 0.0, 300.0),
            (
                "speed_gate_hysteresis_kmh",
                self.speed_gate_hysteresis_kmh,
                0.0,
                100.0,
            ),
            ("rise_s", self.rise_s, 0.0, 10.0),
            ("fall_s", self.fall_s, 0.0, 10.0),
            ("update_period_s", self.update_period_s, 0.001, 1.0),
        ];
        for (name, value, lo, hi) in checks {
            if !(value.is_finite() && value >= lo && value <= hi) {
                return Err(LawError::Setting {
                    name,
                    value,
                    lo,
                    hi,
                });
            }
        }
        Ok(())
    }
}

/// A road user to protect, as a detector reports it.
#[derive(Clone, Debug, PartialEq)]
pub struct Detection {
    /// Stable across updates for the same road user.
    pub id: u32,
    /// When the points were seen (s, the law's clock).
    pub time_s: f64,
    /// Points to keep out of the beam (eyes, mirrors, lamps), in the ego VEHICLE frame (m).
    pub points_m: Vec<DVec3>,
}

/// What the law drives in one lamp: cells with their H-V footprints.
#[derive(Clone, Debug)]
pub enum Cells {
    /// One footprint per segment, in the model's order.
    Segments(Vec<HvWindow>),
    /// Every pixel of the grid.
    Pixels(PixelGrid),
}

/// One adaptive lamp as the law sees it.
#[derive(Clone, Debug)]
pub struct ControlledLamp {
    /// The lamp's name (for reports).
    pub name: String,
    /// Maps ego-vehicle points into the lamp's photometric frame (origin at its photometric
    /// centre), in which its segments and pixels are defined.
    pub photometric_from_vehicle: DMat4,
    pub cells: Cells,
}

/// A segment's footprint when it has no window: the H-V box of the directions where its
/// distribution gives at least this fraction of its peak.
pub const FOOTPRINT_FRACTION: f64 = 0.01;

impl ControlledLamp {
    /// The lamp mounted by `vehicle_from_lamp` (a scene lamp's `parent_from_lamp`) with
    /// `lamp_from_photometric` (its frame override), made of `model`.
    pub fn new(
        name: &str,
        vehicle_from_lamp: DMat4,
        lamp_from_photometric: DMat4,
        model: &AdaptiveModel,
    ) -> Self {
        let cells = match model {
            AdaptiveModel::Segmented(segments) => Cells::Segments(
                segments
                    .iter()
                    .map(|s| s.window.unwrap_or_else(|| footprint(&s.distribution)))
                    .collect(),
            ),
            AdaptiveModel::Pixel { grid, .. } => Cells::Pixels(*grid),
        };
        Self {
            name: name.to_string(),
            photometric_from_vehicle: (vehicle_from_lamp * lamp_from_photometric).inverse(),
            cells,
        }
    }

    /// A vehicle lamp of a scene, when it is adaptive.
    pub fn from_scene_lamp(lamp: &scene::LampInstance) -> Option<Self> {
        let a = lamp.adaptive()?;
        Some(Self::new(
            &lamp.name,
            lamp.parent_from_lamp(),
            lamp.lamp_from_photometric(),
            a.sampler.model(),
        ))
    }

    /// H-V (degrees) at which the lamp sees a vehicle-frame point.
    pub fn hv_deg_of_vehicle_point(&self, p_vehicle_m: DVec3) -> (f64, f64) {
        hv_deg_from_direction(self.photometric_from_vehicle.transform_point3(p_vehicle_m))
    }

    fn cell_count(&self) -> usize {
        match &self.cells {
            Cells::Segments(s) => s.len(),
            Cells::Pixels(g) => g.len(),
        }
    }
}

/// The H-V box of the directions where `d` reaches [`FOOTPRINT_FRACTION`] of its peak, sampled
/// every 0.25° over H ±90°, V ±45° (the whole sphere's front half where a headlamp shines).
fn footprint(d: &photometry::IntensityDistribution) -> HvWindow {
    const STEP_DEG: f64 = 0.25;
    let s = d.sampler();
    let floor = FOOTPRINT_FRACTION * d.max_candela();
    let (mut h0, mut h1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for i in 0..=720 {
        let h = -90.0 + STEP_DEG * i as f64;
        for j in 0..=360 {
            let v = -45.0 + STEP_DEG * j as f64;
            if s.intensity_at_hv(h, v) >= floor && floor > 0.0 {
                (h0, h1, v0, v1) = (h0.min(h), h1.max(h), v0.min(v), v1.max(v));
            }
        }
    }
    if h0 > h1 {
        // A dark segment: a footprint nothing reaches.
        return HvWindow::new([179.0, 180.0], [89.0, 90.0]).expect("a valid window");
    }
    HvWindow::new(
        [(h0 - STEP_DEG).max(-180.0), (h1 + STEP_DEG).min(180.0)],
        [(v0 - STEP_DEG).max(-90.0), (v1 + STEP_DEG).min(90.0)],
    )
    .expect("a non-empty box on the sphere")
}

/// A rectangle of H-V directions to dim (degrees, margin included), for one road user.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DimRegion {
    /// The detection id it protects.
    pub id: u32,
    pub h_deg: [f64; 2],
    pub v_deg: [f64; 2],
}

impl DimRegion {
    /// H-V distance `max(δH, δV)` from this region to the box `h × v` (0 when they overlap).
    fn distance_deg(&self, h: [f64; 2], v: [f64; 2]) -> f64 {
        gap(self.h_deg, h).max(gap(self.v_deg, v))
    }

    fn widened(&self, by_deg: f64) -> Self {
        Self {
            id: self.id,
            h_deg: [self.h_deg[0] - by_deg, self.h_deg[1] + by_deg],
            v_deg: [self.v_deg[0] - by_deg, self.v_deg[1] + by_deg],
        }
    }
}

/// Distance between two intervals (0 when they overlap).
fn gap(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[1]).max(a[0] - b[1]).max(0.0)
}

/// One lamp's command after an update.
#[derive(Clone, Debug)]
pub struct LampCommand {
    /// The regions dimmed (margin included), one per road user the lamp sees.
    pub regions: Vec<DimRegion>,
    /// The state to command (segment levels or the pixel mask), after the slew.
    pub state: AdaptiveState,
}

#[derive(Clone, Debug)]
struct Track {
    /// When the last detection arrived (the hold counts from here, not from when it was seen).
    received_s: f64,
    last: (f64, Vec<DVec3>),
    previous: Option<(f64, Vec<DVec3>)>,
}

impl Track {
    /// The points carried to `now_s` (module docs, step 2).
    fn points_at(&self, now_s: f64, predict: bool) -> Vec<DVec3> {
        let (t1, p1) = &self.last;
        match &self.previous {
            Some((t0, p0)) if predict && t1 > t0 && p0.len() == p1.len() => {
                let k = (now_s - t1) / (t1 - t0);
                p1.iter().zip(p0).map(|(&a, &b)| a + (a - b) * k).collect()
            }
            _ => p1.clone(),
        }
    }
}

/// The control law's state between updates.
#[derive(Clone, Debug)]
pub struct Law {
    config: LawConfig,
    lamps: Vec<ControlledLamp>,
    tracks: BTreeMap<u32, Track>,
    /// Per lamp, the targets before the slew (the hysteresis compares with these) ...
    targets: Vec<Vec<f32>>,
    /// ... and the levels commanded.
    levels: Vec<Vec<f32>>,
    gate_open: Option<bool>,
    last_update_s: Option<f64>,
}

impl Law {
    /// A law for `lamps` (every level starts at 1) after checking `config`.
    pub fn new(config: LawConfig, lamps: Vec<ControlledLamp>) -> Result<Self, LawError> {
        config.validate()?;
        let full: Vec<Vec<f32>> = lamps.iter().map(|l| vec![1.0; l.cell_count()]).collect();
        Ok(Self {
            config,
            targets: full.clone(),
            levels: full,
            lamps,
            tracks: BTreeMap::new(),
            gate_open: None,
            last_update_s: None,
        })
    }

    pub fn config(&self) -> &LawConfig {
        &self.config
    }

    pub fn lamps(&self) -> &[ControlledLamp] {
        &self.lamps
    }

    /// Whether the speed gate lets the adaptive beam on (after the last update).
    pub fn gate_open(&self) -> bool {
        self.gate_open.unwrap_or(false)
    }

    /// One update at `now_s` with the ego at `speed_kmh` and the detections received since the
    /// last one (a detection later than `now_s` is ignored): a command per lamp, in order.
    pub fn update(
        &mut self,
        now_s: f64,
        speed_kmh: f64,
        detections: &[Detection],
    ) -> Vec<LampCommand> {
        let c = self.config;
        // 1. Speed gate.
        let open = match self.gate_open {
            None => speed_kmh >= c.speed_gate_kmh,
            Some(true) => speed_kmh >= c.speed_gate_kmh,
            Some(false) => speed_kmh >= c.speed_gate_kmh + c.speed_gate_hysteresis_kmh,
        };
        self.gate_open = Some(open);
        // 2. Tracks.
        for d in detections.iter().filter(|d| d.time_s <= now_s) {
            match self.tracks.get_mut(&d.id) {
                Some(t) if d.time_s > t.last.0 => {
                    let last = std::mem::replace(&mut t.last, (d.time_s, d.points_m.clone()));
                    t.previous = Some(last);
                    t.received_s = now_s;
                }
                Some(_) => {}
                None => {
                    self.tracks.insert(
                        d.id,
                        Track {
                            received_s: now_s,
                            last: (d.time_s, d.points_m.clone()),
                            previous: None,
                        },
                    );
                }
            }
        }
        self.tracks.retain(|_, t| now_s - t.received_s <= c.hold_s);
        let predicted: Vec<(u32, Vec<DVec3>)> = self
            .tracks
            .iter()
            .map(|(&id, t)| (id, t.points_at(now_s, c.predict)))
            .collect();
        let dt = self.last_update_s.map(|t| (now_s - t).max(0.0));
        self.last_update_s = Some(now_s);

        let mut out = Vec::with_capacity(self.lamps.len());
        for (k, lamp) in self.lamps.iter().enumerate() {
            // 3. Regions.
            let regions: Vec<DimRegion> = predicted
                .iter()
                .filter_map(|(id, points)| region(lamp, *id, points, c.margin_deg))
                .collect();
            // 4. Targets with hysteresis (closed gate: everything off).
            let on_regions: Vec<DimRegion> = regions
                .iter()
                .map(|r| r.widened(c.hysteresis_deg))
                .collect();
            let off = cell_levels(lamp, &regions, c.transition_deg);
            let on = cell_levels(lamp, &on_regions, c.transition_deg);
            let targets = &mut self.targets[k];
            for ((t, off), on) in targets.iter_mut().zip(off).zip(on) {
                *t = if open { off.min(t.max(on)) } else { 0.0 };
            }
            // 5. Slew.
            let levels = &mut self.levels[k];
            for (l, &t) in levels.iter_mut().zip(targets.iter()) {
                *l = match dt {
                    None => t,
                    Some(dt) => slew(*l, t, dt, c.rise_s, c.fall_s),
                };
            }
            let state = match lamp.cells {
                Cells::Segments(_) => AdaptiveState::Levels(levels.clone()),
                Cells::Pixels(_) => AdaptiveState::Pixels(Arc::from(&levels[..])),
            };
            out.push(LampCommand { regions, state });
        }
        out
    }
}

/// The region lamp `lamp` dims for a road user at `points` (vehicle frame), None when no point is
/// in front of the lamp.
fn region(lamp: &ControlledLamp, id: u32, points: &[DVec3], margin_deg: f64) -> Option<DimRegion> {
    let (mut h0, mut h1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &p in points {
        let (h, v) = lamp.hv_deg_of_vehicle_point(p);
        if h.abs() <= 90.0 && h.is_finite() && v.is_finite() {
            (h0, h1, v0, v1) = (h0.min(h), h1.max(h), v0.min(v), v1.max(v));
        }
    }
    (h0 <= h1).then_some(DimRegion {
        id,
        h_deg: [h0 - margin_deg, h1 + margin_deg],
        v_deg: [v0 - margin_deg, v1 + margin_deg],
    })
}

/// The ramp of the module docs, step 4.
fn ramp(distance_deg: f64, transition_deg: f64) -> f32 {
    if transition_deg > 0.0 {
        (distance_deg / transition_deg).clamp(0.0, 1.0) as f32
    } else if distance_deg > 0.0 {
        1.0
    } else {
        0.0
    }
}

/// The level of every cell of `lamp` under `regions` (no region: 1).
fn cell_levels(lamp: &ControlledLamp, regions: &[DimRegion], transition_deg: f64) -> Vec<f32> {
    match &lamp.cells {
        Cells::Segments(windows) => windows
            .iter()
            .map(|w| {
                regions
                    .iter()
                    .map(|r| {
                        ramp(
                            r.distance_deg([w.h_min_deg, w.h_max_deg], [w.v_min_deg, w.v_max_deg]),
                            transition_deg,
                        )
                    })
                    .fold(1.0, f32::min)
            })
            .collect(),
        Cells::Pixels(grid) => {
            let (w, h) = (grid.width as usize, grid.height as usize);
            let win = grid.window;
            let dh = win.width_deg() / w as f64;
            let dv = win.height_deg() / h as f64;
            let mut out = vec![1.0f32; w * h];
            // δ = max(δH, δV) and the ramp is monotonic, so a region's level at pixel (i, j) is
            // max(ramp(δH_i), ramp(δV_j)): one pass per column and per row.
            for r in regions {
                let cols: Vec<f32> = (0..w)
                    .map(|i| {
                        let a = win.h_min_deg + dh * i as f64;
                        ramp(gap(r.h_deg, [a, a + dh]), transition_deg)
                    })
                    .collect();
                for j in 0..h {
                    let top = win.v_max_deg - dv * j as f64;
                    let row = ramp(gap(r.v_deg, [top - dv, top]), transition_deg);
                    if row >= 1.0 {
                        continue;
                    }
                    for (o, &col) in out[j * w..(j + 1) * w].iter_mut().zip(&cols) {
                        *o = o.min(col.max(row));
                    }
                }
            }
            out
        }
    }
}

/// `level` moved toward `target` over `dt_s` at 1/`rise_s` per second up and 1/`fall_s` down.
fn slew(level: f32, target: f32, dt_s: f64, rise_s: f64, fall_s: f64) -> f32 {
    let (time_s, up) = if target > level {
        (rise_s, true)
    } else {
        (fall_s, false)
    };
    if time_s <= 0.0 {
        return target;
    }
    let step = (dt_s / time_s) as f32;
    if up {
        (level + step).min(target)
    } else {
        (level - step).max(target)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use photometry::adaptive::{PixelFilter, Segment};
    use photometry::synth;

    /// A matrix high beam: the synthetic high beam cut into 1° columns from H −30° to 30°, plus
    /// one segment on each side (60 + 2), each column the full height.
    fn matrix() -> AdaptiveModel {
        crate::synthetic::matrix_high_beam()
    }

    fn lamp_at(y_m: f64, z_m: f64, model: &AdaptiveModel) -> ControlledLamp {
        ControlledLamp::new(
            "test",
            DMat4::from_translation(DVec3::new(0.0, y_m, z_m)),
            DMat4::IDENTITY,
            model,
        )
    }

    /// Index of the 1° column [a, a+1) of [`matrix`]: column 0 is [−90, −30), 1 is [−30, −29) …
    fn col(a_deg: i32) -> usize {
        (a_deg + 31) as usize
    }

    fn no_slew() -> LawConfig {
        LawConfig {
            rise_s: 0.0,
            fall_s: 0.0,
            hysteresis_deg: 0.0,
            ..LawConfig::default()
        }
    }

    fn levels(c: &LampCommand) -> &[f32] {
        match &c.state {
            AdaptiveState::Levels(l) => l,
            AdaptiveState::Pixels(_) => panic!("segments expected"),
        }
    }

    /// The hand-worked case: a car at 50 m, its centre 1.75 m to the left (the next lane), its
    /// two rear lamps 0.75 m either side of that centre (1.0 m and 2.5 m left) at 0.8 m, seen by
    /// a lamp on the ego's centre line at the same height as the lamps (0.8 m).
    ///
    /// H = −atan(y / x) (left is negative H): atan(1.0/50) = 1.1458°, atan(2.5/50) = 2.8624°
    /// (the centre: atan(1.75/50) = 2.0045°). With a margin of 0.5° the region is
    /// H −3.3624° … −0.6458°. A 1° column [a, a+1) is off when it overlaps that: [−4, −3),
    /// [−3, −2), [−2, −1), [−1, 0). Its neighbours are 0.6376° ([−5, −4): −4 vs −3.3624) and
    /// 0.6458° ([0, 1): 0 vs −0.6458) away, more than the 0.5° ramp, so fully on. Everything else
    /// is on.
    ///
    /// The left lamp of a pair, 0.7 m left of the centre line, sees the lamps at 0.3 m and 1.8 m
    /// left: H −0.3438° and −2.0618°, region −2.5618° … +0.1562°. Off: [−3, −2) … [0, 1). [1, 2)
    /// is 0.8438° away: on. [−4, −3) is 0.4382° away: level 0.4382 / 0.5 = 0.876.
    #[test]
    fn a_car_at_50_m_in_the_next_lane_left() {
        let model = matrix();
        let points = vec![DVec3::new(50.0, 1.0, 0.8), DVec3::new(50.0, 2.5, 0.8)];
        let config = LawConfig {
            margin_deg: 0.5,
            transition_deg: 0.5,
            ..no_slew()
        };
        let mut law = Law::new(
            config,
            vec![lamp_at(0.0, 0.8, &model), lamp_at(0.7, 0.8, &model)],
        )
        .unwrap();
        let det = Detection {
            id: 7,
            time_s: 0.0,
            points_m: points,
        };
        let out = law.update(0.0, 80.0, &[det]);

        let centre = levels(&out[0]);
        let r = out[0].regions[0];
        assert!(
            (r.h_deg[0] + 3.3624).abs() < 1e-4 && (r.h_deg[1] + 0.6458).abs() < 1e-4,
            "{r:?}"
        );
        let off: Vec<usize> = (0..centre.len()).filter(|&i| centre[i] == 0.0).collect();
        assert_eq!(off, vec![col(-4), col(-3), col(-2), col(-1)], "{centre:?}");
        assert!(
            centre
                .iter()
                .enumerate()
                .all(|(i, &l)| off.contains(&i) || l == 1.0)
        );

        let left = levels(&out[1]);
        let off: Vec<usize> = (0..left.len()).filter(|&i| left[i] == 0.0).collect();
        assert_eq!(off, vec![col(-3), col(-2), col(-1), col(0)], "{left:?}");
        let partial = left[col(-4)];
        assert!((partial - 0.876).abs() < 1e-3, "{partial}");
        assert_eq!(left[col(1)], 1.0);
    }

    /// The same car seen by a 0.1° pixel lamp over H −5…5°, V −2…2° (100 × 40), margin 0.55°
    /// (so that no region edge falls on a pixel edge), hard edge. The region is H
    /// −2.8624 − 0.55 = −3.4124° … −1.1458 + 0.55 = −0.5958°, V ±0.55°. Pixel column i spans H
    /// −5 + 0.1 i … −4.9 + 0.1 i: it overlaps the region for i = 15 (−3.5 … −3.4) to i = 44
    /// (−0.6 … −0.5), 30 columns. Row j spans V 1.9 − 0.1 j … 2 − 0.1 j: j = 14 (0.5 … 0.6) to
    /// j = 25 (−0.6 … −0.5), 12 rows.
    #[test]
    fn the_same_car_on_a_pixel_lamp() {
        let grid = PixelGrid::new(
            HvWindow::new([-5.0, 5.0], [-2.0, 2.0]).unwrap(),
            100,
            40,
            PixelFilter::Nearest,
        )
        .unwrap();
        let model =
            AdaptiveModel::pixel(photometry::adaptive::PixelBase::UniformCd(1.0), grid).unwrap();
        let mut law = Law::new(
            LawConfig {
                margin_deg: 0.55,
                ..no_slew()
            },
            vec![lamp_at(0.0, 0.8, &model)],
        )
        .unwrap();
        let det = Detection {
            id: 1,
            time_s: 0.0,
            points_m: vec![DVec3::new(50.0, 1.0, 0.8), DVec3::new(50.0, 2.5, 0.8)],
        };
        let out = law.update(0.0, 80.0, &[det]);
        let AdaptiveState::Pixels(p) = &out[0].state else {
            panic!("pixels expected")
        };
        let dark: Vec<(usize, usize)> = (0..40)
            .flat_map(|j| (0..100).map(move |i| (i, j)))
            .filter(|&(i, j)| p[j * 100 + i] == 0.0)
            .collect();
        assert!(p.iter().all(|&x| x == 0.0 || x == 1.0));
        assert_eq!(dark.len(), 30 * 12);
        let (i0, i1) = (
            dark.iter().map(|d| d.0).min(),
            dark.iter().map(|d| d.0).max(),
        );
        assert_eq!((i0, i1), (Some(15), Some(44)));
        let (j0, j1) = (
            dark.iter().map(|d| d.1).min(),
            dark.iter().map(|d| d.1).max(),
        );
        assert_eq!((j0, j1), (Some(14), Some(25)));
    }

    #[test]
    fn below_32_kmh_lower_beams_only_and_the_gate_has_hysteresis() {
        let model = matrix();
        let mut law = Law::new(no_slew(), vec![lamp_at(0.0, 0.8, &model)]).unwrap();
        let all = |c: &LampCommand, v: f32| levels(c).iter().all(|&l| l == v);
        assert!(all(&law.update(0.0, 31.9, &[])[0], 0.0));
        // Closed: opens only at 32 + 3 km/h.
        assert!(all(&law.update(0.1, 33.0, &[])[0], 0.0));
        assert!(all(&law.update(0.2, 35.0, &[])[0], 1.0));
        // Open: stays open down to 32 km/h, closes below it.
        assert!(all(&law.update(0.3, 32.0, &[])[0], 1.0));
        assert!(all(&law.update(0.4, 31.99, &[])[0], 0.0));
    }

    /// A point straight ahead at 100 m moves right by 0.6°: with 0.5° hysteresis the column it
    /// left ([−1, 0), 1° margin) stays off until the region is 0.5° past it.
    #[test]
    fn hysteresis_holds_a_dimmed_cell() {
        let model = matrix();
        let config = LawConfig {
            hysteresis_deg: 0.5,
            ..no_slew()
        };
        let mut law = Law::new(config, vec![lamp_at(0.0, 0.8, &model)]).unwrap();
        let at = |t: f64, h_deg: f64| Detection {
            id: 1,
            time_s: t,
            points_m: vec![DVec3::new(100.0, -100.0 * h_deg.to_radians().tan(), 0.8)],
        };
        // H = −0.5°: region −1.5 … 0.5: columns [−2, −1), [−1, 0), [0, 1) off.
        let c = law.update(0.0, 80.0, &[at(0.0, -0.5)]);
        assert_eq!(levels(&c[0])[col(-2)], 0.0);
        // H = +0.1°: region −0.9 … 1.1. [−2, −1) is 0.1° away: without hysteresis it would be on;
        // it needs 0.5°, so it stays off.
        let c = law.update(0.1, 80.0, &[at(0.1, 0.1)]);
        assert_eq!(levels(&c[0])[col(-2)], 0.0);
        // H = +0.6°: region −0.4 … 1.6, 0.6° away: on again.
        let c = law.update(0.2, 80.0, &[at(0.2, 0.6)]);
        assert_eq!(levels(&c[0])[col(-2)], 1.0);
        assert_eq!(levels(&c[0])[col(-1)], 0.0);
    }

    /// Rise 0.2 s, fall 0.02 s: after 10 ms a falling level is at 0.5, after 20 ms at 0; a
    /// rising one gains 0.05 per 10 ms.
    #[test]
    fn levels_slew_at_the_rise_and_fall_times() {
        let model = matrix();
        let config = LawConfig {
            rise_s: 0.2,
            fall_s: 0.02,
            hold_s: 0.0,
            ..no_slew()
        };
        let mut law = Law::new(config, vec![lamp_at(0.0, 0.8, &model)]).unwrap();
        let ahead = |t: f64| Detection {
            id: 1,
            time_s: t,
            points_m: vec![DVec3::new(100.0, 0.0, 0.8)],
        };
        law.update(0.0, 80.0, &[]);
        let c = law.update(0.01, 80.0, &[ahead(0.01)]);
        assert!((levels(&c[0])[col(0)] - 0.5).abs() < 1e-6);
        let c = law.update(0.02, 80.0, &[ahead(0.02)]);
        assert_eq!(levels(&c[0])[col(0)], 0.0);
        // The track is dropped (hold 0 s) once no longer seen: the level rises.
        let c = law.update(0.03, 80.0, &[]);
        assert!((levels(&c[0])[col(0)] - 0.05).abs() < 1e-6);
    }

    /// Prediction: a point seen at 0 s and 0.1 s, moving 1 m/s to the left, is carried to where it
    /// is at 0.2 s. A point 50 m ahead and 0.2 m left at 0.2 s is at H −0.229°.
    #[test]
    fn prediction_carries_a_track_to_the_present() {
        let model = matrix();
        let config = LawConfig {
            margin_deg: 0.0,
            ..no_slew()
        };
        let mut law = Law::new(config, vec![lamp_at(0.0, 0.8, &model)]).unwrap();
        let seen = |t: f64| Detection {
            id: 3,
            time_s: t,
            points_m: vec![DVec3::new(50.0, t, 0.8)],
        };
        law.update(0.0, 80.0, &[seen(0.0)]);
        let c = law.update(0.2, 80.0, &[seen(0.1)]);
        let want = -(0.2f64 / 50.0).atan().to_degrees();
        assert!(
            (c[0].regions[0].h_deg[0] - want).abs() < 1e-9,
            "{:?}",
            c[0].regions
        );
        let mut law = Law::new(
            LawConfig {
                predict: false,
                ..config
            },
            vec![lamp_at(0.0, 0.8, &model)],
        )
        .unwrap();
        law.update(0.0, 80.0, &[seen(0.0)]);
        let c = law.update(0.2, 80.0, &[seen(0.1)]);
        let seen_at = -(0.1f64 / 50.0).atan().to_degrees();
        assert!((c[0].regions[0].h_deg[0] - seen_at).abs() < 1e-9);
    }

    #[test]
    fn bad_settings_are_refused() {
        for bad in [
            LawConfig {
                margin_deg: -0.1,
                ..LawConfig::default()
            },
            LawConfig {
                latency_s: f64::NAN,
                ..LawConfig::default()
            },
            LawConfig {
                update_period_s: 0.0,
                ..LawConfig::default()
            },
        ] {
            assert!(Law::new(bad, Vec::new()).is_err(), "{bad:?}");
        }
    }

    /// A segment with its own file and no window gets the box where its light is.
    #[test]
    fn a_segment_without_a_window_gets_its_lights_footprint() {
        let hb = Arc::new(synth::high_beam());
        let model = AdaptiveModel::segmented(vec![Segment {
            name: "all".into(),
            distribution: hb,
            window: None,
        }])
        .unwrap();
        let lamp = lamp_at(0.0, 0.0, &model);
        let Cells::Segments(w) = &lamp.cells else {
            panic!()
        };
        // Its 10 000 cd lobe (σ 10° in H) and 800 cd lobe (σ 30°) together stay above 1 % of
        // the ~60 800 cd peak (608 cd) out to about H ±29.9° (at 25°: 439 + 566 cd; at 30°:
        // 111 + 485 cd); the footprint is symmetric about V-V and one 0.25° step wider.
        assert!(
            w[0].h_min_deg < -29.0 && w[0].h_min_deg > -31.0,
            "{:?}",
            w[0]
        );
        assert!((w[0].h_min_deg + w[0].h_max_deg).abs() < 1e-9, "{:?}", w[0]);
    }
}
