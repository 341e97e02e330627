//! OSI's `LightState` onto nightdrive's lamp switching groups.
//!
//! A scene lamp has a switching group (`group`, docs/scene-format.md: `low-beam`,
//! `high-beam`, …). Each light of `osi3.MovingObject.VehicleClassification.LightState`
//! (`osi_object.proto`) switches the lamps of one group name, matched as the scene's dipped-beam
//! rule matches: the group is the name, or ends in `-` and the name (`oncoming-low-beam`):
//!
//! | OSI field (number) | group |
//! |---|---|
//! | `head_light` (4) | `low-beam` |
//! | `high_beam` (5) | `high-beam` |
//! | `front_fog_light` (2) | `front-fog`, `fog` |
//! | `rear_fog_light` (3) | `rear-fog` |
//! | `brake_light_state` (7) | `brake` |
//! | `tail_light` (11) | `tail` |
//! | `reversing_light` (6) | `reversing` |
//! | `indicator_state` (1) | `indicator-left`, `indicator-right` |
//! | `license_plate_illumination_rear` (8) | `licence-plate` |
//!
//! `GENERIC_LIGHT_STATE_OFF` switches the group off; `ON` and the three `FLASHING_*` states
//! switch it on; `UNKNOWN`, `OTHER`, a number this version does not know, or a field not set
//! leave the lamps as they are (the scene's state until something commands them). Brake: `OFF`
//! off, `NORMAL` and `STRONG` on. Indicator: `OFF` both off, `LEFT` left on and right off,
//! `RIGHT` the reverse, `WARNING` both on. Flashing (indicators, beacons) is the sender's:
//! nightdrive lights a flashing lamp steadily while the state says so, and a sender that wants
//! the blink in the light sends the off phases as `OFF`. Emergency and service beacons have no
//! group here.

use crate::messages::{BrakeLightState, GenericLightState, IndicatorState, LightState};

/// A lamp function that OSI switches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LampFunction {
    LowBeam,
    HighBeam,
    FrontFog,
    RearFog,
    Brake,
    Tail,
    Reversing,
    IndicatorLeft,
    IndicatorRight,
    LicencePlate,
}

impl LampFunction {
    /// The switching-group names the function switches: for the front fog lamps `front-fog`
    /// and `fog` (the scene format's own name for them), one name for the others.
    pub fn groups(self) -> &'static [&'static str] {
        match self {
            LampFunction::LowBeam => &["low-beam"],
            LampFunction::HighBeam => &["high-beam"],
            LampFunction::FrontFog => &["front-fog", "fog"],
            LampFunction::RearFog => &["rear-fog"],
            LampFunction::Brake => &["brake"],
            LampFunction::Tail => &["tail"],
            LampFunction::Reversing => &["reversing"],
            LampFunction::IndicatorLeft => &["indicator-left"],
            LampFunction::IndicatorRight => &["indicator-right"],
            LampFunction::LicencePlate => &["licence-plate"],
        }
    }

    /// The first of [`LampFunction::groups`].
    pub fn group(self) -> &'static str {
        self.groups()[0]
    }
}

/// Whether a lamp's group `group` is switched by `name`: equal, or ending in `-name`.
pub fn group_matches(group: &str, name: &str) -> bool {
    group == name
        || group
            .strip_suffix(name)
            .is_some_and(|head| head.ends_with('-'))
}

fn generic(v: Option<i32>) -> Option<bool> {
    match v.and_then(|v| GenericLightState::try_from(v).ok())? {
        GenericLightState::Off => Some(false),
        GenericLightState::On
        | GenericLightState::FlashingBlue
        | GenericLightState::FlashingBlueAndRed
        | GenericLightState::FlashingAmber => Some(true),
        GenericLightState::Unknown | GenericLightState::Other => None,
    }
}

/// The switches a light state commands, in the table's order; lights it leaves alone are
/// absent.
pub fn switches(ls: &LightState) -> Vec<(LampFunction, bool)> {
    let mut out = Vec::new();
    let mut put = |f, on: Option<bool>| {
        if let Some(on) = on {
            out.push((f, on));
        }
    };
    put(LampFunction::LowBeam, generic(ls.head_light));
    put(LampFunction::HighBeam, generic(ls.high_beam));
    put(LampFunction::FrontFog, generic(ls.front_fog_light));
    put(LampFunction::RearFog, generic(ls.rear_fog_light));
    let brake = match ls
        .brake_light_state
        .and_then(|v| BrakeLightState::try_from(v).ok())
    {
        Some(BrakeLightState::Off) => Some(false),
        Some(BrakeLightState::Normal | BrakeLightState::Strong) => Some(true),
        _ => None,
    };
    put(LampFunction::Brake, brake);
    put(LampFunction::Tail, generic(ls.tail_light));
    put(LampFunction::Reversing, generic(ls.reversing_light));
    let indicators = match ls
        .indicator_state
        .and_then(|v| IndicatorState::try_from(v).ok())
    {
        Some(IndicatorState::Off) => Some((false, false)),
        Some(IndicatorState::Left) => Some((true, false)),
        Some(IndicatorState::Right) => Some((false, true)),
        Some(IndicatorState::Warning) => Some((true, true)),
        _ => None,
    };
    if let Some((l, r)) = indicators {
        put(LampFunction::IndicatorLeft, Some(l));
        put(LampFunction::IndicatorRight, Some(r));
    }
    put(
        LampFunction::LicencePlate,
        generic(ls.license_plate_illumination_rear),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_names_match_whole_words_at_the_end() {
        assert!(group_matches("low-beam", "low-beam"));
        assert!(group_matches("oncoming-low-beam", "low-beam"));
        assert!(!group_matches("xlow-beam", "low-beam"));
        assert!(!group_matches("low-beam-left", "low-beam"));
        assert!(!group_matches("beam", "low-beam"));
        assert_eq!(LampFunction::FrontFog.groups(), &["front-fog", "fog"]);
        assert_eq!(LampFunction::Tail.groups(), &["tail"]);
    }

    #[test]
    fn states_switch_as_the_table_says() {
        let ls = LightState {
            head_light: Some(GenericLightState::On as i32),
            high_beam: Some(GenericLightState::Off as i32),
            front_fog_light: Some(GenericLightState::Unknown as i32),
            rear_fog_light: Some(99),
            brake_light_state: Some(BrakeLightState::Strong as i32),
            indicator_state: Some(IndicatorState::Left as i32),
            tail_light: Some(GenericLightState::FlashingAmber as i32),
            ..Default::default()
        };
        assert_eq!(
            switches(&ls),
            vec![
                (LampFunction::LowBeam, true),
                (LampFunction::HighBeam, false),
                (LampFunction::Brake, true),
                (LampFunction::Tail, true),
                (LampFunction::IndicatorLeft, true),
                (LampFunction::IndicatorRight, false),
            ]
        );
        assert!(switches(&LightState::default()).is_empty());
        let warn = LightState {
            indicator_state: Some(IndicatorState::Warning as i32),
            brake_light_state: Some(BrakeLightState::Off as i32),
            ..Default::default()
        };
        assert_eq!(
            switches(&warn),
            vec![
                (LampFunction::Brake, false),
                (LampFunction::IndicatorLeft, true),
                (LampFunction::IndicatorRight, true),
            ]
        );
    }
}
