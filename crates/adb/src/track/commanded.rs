//! The ego's lamps as the law commands them at chosen moments of a track run: standing at the
//! middle of each of the scenario's bins, the law updated with the same detection until its
//! levels have settled (the slews, the hold and 0.5 s more). The transition-zone check
//! ([`super::transition`]) and the ADB photometry (`analysis::adb_photometry`, run by
//! `nightdrive adb-test`) are judged on these, because both are photometric requirements on a
//! beam, not on the beam in motion.

use photometry::frame::direction_from_hv_deg;

use super::geometry::{self, Layout};
use super::scenario::{Bin, Scenario, Stimulus};
use super::transition::{DARK_CD, DIMMED_RATIO, UNREDUCED_RATIO};
use super::{Ego, TrackConfig, TrackError};
use crate::law::{Detection, LampCommand, Law, LawConfig};

/// The ego at the middle of one bin, its adaptive lamps commanded as the law settled.
#[derive(Clone, Debug)]
pub struct SettledBin {
    pub bin: Bin,
    /// Range from the ego's lamps to the stimulus's first photometer, m.
    pub range_m: f64,
    /// The ego posed there with its adaptive lamps commanded.
    pub ego: Ego,
    /// The law's commands, in the order of the ego's adaptive lamps.
    pub commands: Vec<LampCommand>,
}

/// What a direction of an adaptive lamp is, from the ratio `r = I_commanded / I_full` of the
/// module (the same thresholds as the transition zone).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dimming {
    /// r ≤ [`DIMMED_RATIO`].
    Dimmed,
    /// r ≥ [`UNREDUCED_RATIO`], or the module fully on gives less than [`DARK_CD`] there
    /// (nothing to reduce).
    Unreduced,
    /// In between.
    Partial,
}

/// The settled commands at the middle of every bin of `scenario` (module docs). Empty when the
/// ego has no adaptive lamp; with `track.dimming` off, every lamp fully on and no region.
pub fn settled(
    ego: &Ego,
    law_config: &LawConfig,
    track: &TrackConfig,
    scenario: &Scenario,
) -> Result<Vec<SettledBin>, TrackError> {
    let mut out = Vec::new();
    if ego.adaptive_count() == 0 {
        return Ok(out);
    }
    let layout = Layout::new(scenario, track.lane_width_m);
    let world_from_stim = layout.world_from_stimulus(scenario.stimulus);
    let photometer = match scenario.stimulus {
        Stimulus::Oncoming => geometry::oncoming_photometers(),
        Stimulus::Preceding => geometry::preceding_photometers(),
    }[0]
    .position_m;
    let target = world_from_stim.transform_point3(photometer);
    let protected = geometry::protected_points(scenario.stimulus);
    for bin in scenario.bins() {
        let mut ego = ego.clone();
        let range = 0.5 * (bin.from_m + bin.to_m);
        let s = super::start_station(&mut ego, &layout, target, range);
        ego.set_pose(ego.pose_at(&layout, s, 0.0));
        let vehicle_from_stim = ego.world_from_vehicle().inverse() * world_from_stim;
        let points: Vec<_> = protected
            .iter()
            .map(|&p| vehicle_from_stim.transform_point3(p))
            .collect();
        if !track.dimming {
            let commands: Vec<LampCommand> = (0..ego.adaptive_count())
                .map(|i| LampCommand {
                    regions: Vec::new(),
                    state: ego
                        .adaptive_lamp(i)
                        .adaptive()
                        .expect("adaptive")
                        .sampler
                        .model()
                        .full_state(),
                })
                .collect();
            ego.command(commands.iter().map(|c| c.state.clone()));
            out.push(SettledBin {
                bin,
                range_m: range,
                ego,
                commands,
            });
            continue;
        }
        let mut law = Law::new(*law_config, ego.controlled_lamps())?;
        let c = law_config;
        let settle_s = c.rise_s + c.fall_s + c.hold_s + 0.5;
        let steps = (settle_s / c.update_period_s).ceil() as usize + 1;
        let mut commands = Vec::new();
        for k in 0..steps {
            let t = k as f64 * c.update_period_s;
            let det = Detection {
                id: 1,
                time_s: t,
                points_m: points.clone(),
            };
            commands = law.update(t, scenario.speed_kmh(), &[det]);
        }
        ego.command(commands.iter().map(|c| c.state.clone()));
        out.push(SettledBin {
            bin,
            range_m: range,
            ego,
            commands,
        });
    }
    Ok(out)
}

impl Ego {
    /// The `i`-th adaptive lamp (in the law's order).
    pub fn adaptive_lamp(&self, i: usize) -> &scene::LampInstance {
        &self.scene.lamps[self.adaptive[i]]
    }

    /// The headlamp of the `i`-th adaptive lamp as commanded, cd toward (h_deg, v_deg) of that
    /// lamp's photometric frame: the sum of every lamp of the ego on the same side of the
    /// vehicle's centre line (the sign of its lateral position; the adaptive module and the
    /// lower beam beside it), each as commanded, in the far field (all from one point).
    pub fn headlamp_cd(&self, i: usize, h_deg: f64, v_deg: f64) -> f64 {
        let own = self.adaptive_lamp(i);
        let side = |l: &scene::LampInstance| l.position_m().y >= 0.0;
        let d_world = own
            .photometric_from_world()
            .inverse()
            .transform_vector3(direction_from_hv_deg(h_deg, v_deg));
        self.scene
            .lamps
            .iter()
            .filter(|l| side(l) == side(own))
            .map(|l| l.intensity_cd(d_world))
            .sum()
    }

    /// Whether the `i`-th adaptive lamp dims the direction (h_deg, v_deg) of its photometric
    /// frame as commanded ([`Dimming`]).
    pub fn dimming(&self, i: usize, h_deg: f64, v_deg: f64) -> Dimming {
        let a = self.adaptive_lamp(i).adaptive().expect("an adaptive lamp");
        let full = a
            .sampler
            .intensity_at_hv(&a.sampler.model().full_state(), h_deg, v_deg);
        if full < DARK_CD {
            return Dimming::Unreduced;
        }
        let r = a.sampler.intensity_at_hv(&a.state, h_deg, v_deg) / full;
        if r <= DIMMED_RATIO {
            Dimming::Dimmed
        } else if r >= UNREDUCED_RATIO {
            Dimming::Unreduced
        } else {
            Dimming::Partial
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::Scenario;

    /// On the synthetic vehicle in scenario 1, the direction of the oncoming driver is dimmed
    /// on both modules at every bin, straight ahead far to the right is not, and each headlamp
    /// as commanded is its module plus the lower beam on its side.
    #[test]
    fn the_settled_commands_dim_the_stimulus_and_the_headlamp_sums_its_side() {
        let ego = Ego::from_scene(&crate::synthetic::ego_scene(), None).unwrap();
        let scenario = Scenario::by_number(1).unwrap();
        let law = LawConfig::default();
        let track = TrackConfig::default();
        let bins = settled(&ego, &law, &track, scenario).unwrap();
        assert_eq!(bins.len(), scenario.bins().len());
        for s in &bins {
            for (i, cmd) in s.commands.iter().enumerate() {
                let r = cmd.regions.first().expect("the stimulus is seen");
                let (h, v) = (
                    0.5 * (r.h_deg[0] + r.h_deg[1]),
                    0.5 * (r.v_deg[0] + r.v_deg[1]),
                );
                assert_eq!(s.ego.dimming(i, h, v), Dimming::Dimmed, "{} m", s.range_m);
                assert_eq!(s.ego.dimming(i, 12.0, 0.0), Dimming::Unreduced);
                // The module alone at 12R, plus what the other lamps on its side add.
                let lamp = s.ego.adaptive_lamp(i);
                let d = lamp
                    .photometric_from_world()
                    .inverse()
                    .transform_vector3(direction_from_hv_deg(12.0, 0.0));
                let module = lamp.intensity_cd(d);
                let total = s.ego.headlamp_cd(i, 12.0, 0.0);
                assert!(module > 0.0 && total > module, "{module} {total}");
            }
        }
        // Dimming off: every module fully on, nothing dimmed.
        let off = TrackConfig {
            dimming: false,
            ..TrackConfig::default()
        };
        for s in settled(&ego, &law, &off, scenario).unwrap() {
            assert!(s.commands.iter().all(|c| c.regions.is_empty()));
            assert_eq!(s.ego.dimming(0, -2.0, 0.0), Dimming::Unreduced);
        }
    }
}
