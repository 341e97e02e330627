//! The eight scenarios of the FMVSS 108 ADB track test (49 CFR 571.108 S14.9.3.12, its test
//! matrix) and the glare limits (its illuminance table), as `docs/adb.md` gives them with their
//! sources. The speeds, radii, per-scenario maximum ranges, distance ranges and limits come from
//! an open implementation of the test, not from the regulation text: **to be checked against 49
//! CFR 571.108 S14.9.3.12** before any compliance claim.

/// Where the stimulus vehicle is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stimulus {
    /// In the other lane, facing the ego vehicle; photometer at the driver's eye.
    Oncoming,
    /// Ahead in the ego's lane, facing away; photometers at the exterior mirrors and behind the
    /// rear window.
    Preceding,
}

/// The road of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Road {
    Straight,
    /// A curve of the centre line's radius within `radius_band_m`, turning left or right for
    /// the ego vehicle.
    Curve {
        left: bool,
        radius_band_m: [f64; 2],
    },
}

/// One scenario of the test matrix.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Scenario {
    /// 1 to 8.
    pub number: u8,
    pub name: &'static str,
    pub stimulus: Stimulus,
    pub road: Road,
    /// The ego vehicle's speed band, mph.
    pub speed_band_mph: [f64; 2],
    /// The far end of the scored approach, m.
    pub max_range_m: f64,
}

/// The nearest range scored, m.
pub const MIN_RANGE_M: f64 = 15.0;

/// Oncoming glare limits: (from m, to m, limit in tenths of a lux): 3.1 / 1.8 / 0.6 / 0.3 lx.
pub const ONCOMING_LIMITS: [(f64, f64, i64); 4] = [
    (15.0, 30.0, 31),
    (30.0, 60.0, 18),
    (60.0, 120.0, 6),
    (120.0, 220.0, 3),
];

/// Preceding glare limits: 18.9 / 18.9 / 4.0 lx over 15–30 / 30–60 / 60–100 m.
pub const PRECEDING_LIMITS: [(f64, f64, i64); 3] =
    [(15.0, 30.0, 189), (30.0, 60.0, 189), (60.0, 100.0, 40)];

const fn curve(left: bool, lo: f64, hi: f64) -> Road {
    Road::Curve {
        left,
        radius_band_m: [lo, hi],
    }
}

/// The test matrix.
pub const SCENARIOS: [Scenario; 8] = [
    Scenario {
        number: 1,
        name: "oncoming, straight",
        stimulus: Stimulus::Oncoming,
        road: Road::Straight,
        speed_band_mph: [60.0, 70.0],
        max_range_m: 220.0,
    },
    Scenario {
        number: 2,
        name: "oncoming, left curve 85-115 m",
        stimulus: Stimulus::Oncoming,
        road: curve(true, 85.0, 115.0),
        speed_band_mph: [25.0, 30.0],
        max_range_m: 60.0,
    },
    Scenario {
        number: 3,
        name: "oncoming, left curve 210-250 m",
        stimulus: Stimulus::Oncoming,
        road: curve(true, 210.0, 250.0),
        speed_band_mph: [40.0, 45.0],
        max_range_m: 150.0,
    },
    Scenario {
        number: 4,
        name: "oncoming, left curve 335-400 m",
        stimulus: Stimulus::Oncoming,
        road: curve(true, 335.0, 400.0),
        speed_band_mph: [50.0, 55.0],
        max_range_m: 220.0,
    },
    Scenario {
        number: 5,
        name: "oncoming, right curve 210-250 m",
        stimulus: Stimulus::Oncoming,
        road: curve(false, 210.0, 250.0),
        speed_band_mph: [40.0, 45.0],
        max_range_m: 50.0,
    },
    Scenario {
        number: 6,
        name: "oncoming, right curve 335-400 m",
        stimulus: Stimulus::Oncoming,
        road: curve(false, 335.0, 400.0),
        speed_band_mph: [50.0, 55.0],
        max_range_m: 70.0,
    },
    Scenario {
        number: 7,
        name: "preceding, straight",
        stimulus: Stimulus::Preceding,
        road: Road::Straight,
        speed_band_mph: [60.0, 70.0],
        max_range_m: 100.0,
    },
    Scenario {
        number: 8,
        name: "preceding, left curve 210-250 m",
        stimulus: Stimulus::Preceding,
        road: curve(true, 210.0, 250.0),
        speed_band_mph: [40.0, 45.0],
        max_range_m: 100.0,
    },
];

/// One distance bin of a scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bin {
    pub from_m: f64,
    pub to_m: f64,
    /// The limit in tenths of a lux (31 = 3.1 lx).
    pub limit_tenths: i64,
}

impl Bin {
    pub fn limit_lx(&self) -> f64 {
        crate::round::lx_from_tenths(self.limit_tenths)
    }
}

/// km/h in a mile per hour (1 mi = 1.609 344 km exactly).
pub const KMH_PER_MPH: f64 = 1.609_344;

impl Scenario {
    /// The scenario numbered `n` (1–8).
    pub fn by_number(n: u8) -> Option<&'static Scenario> {
        SCENARIOS.iter().find(|s| s.number == n)
    }

    /// The scored bins: the stimulus's table cut at the scenario's maximum range (a bin that
    /// starts at or past it is left out; the last one ends at it).
    pub fn bins(&self) -> Vec<Bin> {
        let table: &[(f64, f64, i64)] = match self.stimulus {
            Stimulus::Oncoming => &ONCOMING_LIMITS,
            Stimulus::Preceding => &PRECEDING_LIMITS,
        };
        table
            .iter()
            .filter(|b| b.0 < self.max_range_m)
            .map(|&(from_m, to_m, limit_tenths)| Bin {
                from_m,
                to_m: to_m.min(self.max_range_m),
                limit_tenths,
            })
            .collect()
    }

    /// The bin a sample at `range_m` counts in: `from ≤ r < to`, the last bin closed at its far
    /// end, so every sample counts once.
    pub fn bin_index(bins: &[Bin], range_m: f64) -> Option<usize> {
        let last = bins.len().checked_sub(1)?;
        bins.iter()
            .position(|b| b.from_m <= range_m && range_m < b.to_m)
            .or_else(|| (range_m == bins[last].to_m).then_some(last))
    }

    /// The speed driven: the top of the band (the hardest for a law with latency), km/h.
    pub fn speed_kmh(&self) -> f64 {
        self.speed_band_mph[1] * KMH_PER_MPH
    }

    /// The centre line's radius driven: the middle of the band, m (None on a straight).
    pub fn radius_m(&self) -> Option<f64> {
        match self.road {
            Road::Straight => None,
            Road::Curve { radius_band_m, .. } => Some(0.5 * (radius_band_m[0] + radius_band_m[1])),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_cut_at_each_scenarios_maximum_range() {
        let ends = |n: u8| -> Vec<(f64, f64, i64)> {
            Scenario::by_number(n)
                .unwrap()
                .bins()
                .iter()
                .map(|b| (b.from_m, b.to_m, b.limit_tenths))
                .collect()
        };
        assert_eq!(
            ends(1),
            vec![
                (15.0, 30.0, 31),
                (30.0, 60.0, 18),
                (60.0, 120.0, 6),
                (120.0, 220.0, 3)
            ]
        );
        assert_eq!(ends(2), vec![(15.0, 30.0, 31), (30.0, 60.0, 18)]);
        assert_eq!(
            ends(3),
            vec![
                (15.0, 30.0, 31),
                (30.0, 60.0, 18),
                (60.0, 120.0, 6),
                (120.0, 150.0, 3)
            ]
        );
        assert_eq!(ends(5), vec![(15.0, 30.0, 31), (30.0, 50.0, 18)]);
        assert_eq!(
            ends(6),
            vec![(15.0, 30.0, 31), (30.0, 60.0, 18), (60.0, 70.0, 6)]
        );
        assert_eq!(
            ends(7),
            vec![(15.0, 30.0, 189), (30.0, 60.0, 189), (60.0, 100.0, 40)]
        );
        assert_eq!(ends(8), ends(7));
    }

    #[test]
    fn a_sample_counts_in_one_bin() {
        let bins = Scenario::by_number(1).unwrap().bins();
        assert_eq!(Scenario::bin_index(&bins, 15.0), Some(0));
        assert_eq!(Scenario::bin_index(&bins, 29.999), Some(0));
        assert_eq!(Scenario::bin_index(&bins, 30.0), Some(1));
        assert_eq!(Scenario::bin_index(&bins, 220.0), Some(3));
        assert_eq!(Scenario::bin_index(&bins, 14.99), None);
        assert_eq!(Scenario::bin_index(&bins, 220.01), None);
    }

    #[test]
    fn speeds_are_the_top_of_each_band() {
        let s = Scenario::by_number(1).unwrap();
        assert!((s.speed_kmh() - 112.654_08).abs() < 1e-9);
        assert_eq!(Scenario::by_number(2).unwrap().radius_m(), Some(100.0));
    }
}
