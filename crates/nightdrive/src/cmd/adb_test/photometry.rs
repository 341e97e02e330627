//! The ADB photometry of `adb-test` (S9.4.1.6.4.3–.5; to be checked against 49 CFR 571.108
//! S9.4.1.6.4, `docs/adb.md`): each adaptive lamp's headlamp as the law commanded it at the
//! middle of each bin ([`adb::track::commanded::settled`]), its test points classified by the
//! module's dimming and judged by `analysis::adb_photometry`.

use adb::law::LawConfig;
use adb::track::commanded::{self, Dimming};
use adb::track::{Ego, Scenario, TrackConfig};
use analysis::adb_photometry::{self, AdbPhotometry, Area};
use analysis::regulation::{Beam, Regulation};
use analysis::source::FnSource;
use anyhow::{Context, bail};
use serde_json::{Value, json};

/// The default upper-beam table (FMVSS 108 Table XVIII, column UB1).
pub const DEFAULT_UPPER: &str = "fmvss108-ub1";
/// The default lower-beam table: LB1V (Table XIX, the lower beam of the same headlamp system
/// as UB1, visually/optically aimed as a cut-off beam is).
pub const DEFAULT_LOWER: &str = "fmvss108-lb1v";

/// The two tables, checked to be an upper-beam and a lower-beam table.
pub fn tables(upper: &str, lower: &str) -> anyhow::Result<(Regulation, Regulation)> {
    let u =
        analysis::regulation::lookup(upper).with_context(|| format!("--upper-table {upper}"))?;
    let l =
        analysis::regulation::lookup(lower).with_context(|| format!("--lower-table {lower}"))?;
    if u.beam != Beam::Driving {
        bail!("--upper-table {upper}: not an upper-beam (driving-beam) table");
    }
    if l.beam != Beam::Passing {
        bail!("--lower-table {lower}: not a lower-beam (passing-beam) table");
    }
    Ok((u, l))
}

/// One headlamp at one bin.
pub struct Check {
    pub from_m: f64,
    pub to_m: f64,
    pub lamp: String,
    pub result: AdbPhotometry,
}

/// The photometry of one scenario.
pub struct ScenarioPhotometry {
    pub pass: bool,
    pub checks: Vec<Check>,
}

impl ScenarioPhotometry {
    pub fn evaluated(&self) -> usize {
        self.checks.iter().map(|c| c.result.points.len()).sum()
    }

    pub fn failed(&self) -> impl Iterator<Item = (&Check, &adb_photometry::PointResult)> {
        self.checks
            .iter()
            .flat_map(|c| c.result.points.iter().map(move |p| (c, p)))
            .filter(|(_, p)| !p.result.pass)
    }
}

/// Evaluates one scenario.
pub fn check(
    ego: &Ego,
    law: &LawConfig,
    track: &TrackConfig,
    scenario: &Scenario,
    (upper, lower): (&Regulation, &Regulation),
) -> anyhow::Result<ScenarioPhotometry> {
    let mut checks = Vec::new();
    for s in commanded::settled(ego, law, track, scenario)? {
        for i in 0..s.ego.adaptive_count() {
            let src = FnSource(|h, v| s.ego.headlamp_cd(i, h, v));
            let classify = |h, v| match s.ego.dimming(i, h, v) {
                Dimming::Dimmed => Area::Dimmed,
                Dimming::Unreduced => Area::Unreduced,
                Dimming::Partial => Area::Transition,
            };
            checks.push(Check {
                from_m: s.bin.from_m,
                to_m: s.bin.to_m,
                lamp: s.ego.adaptive_lamp(i).name.clone(),
                result: adb_photometry::evaluate(upper, lower, &src, &classify),
            });
        }
    }
    Ok(ScenarioPhotometry {
        pass: checks.iter().all(|c| c.result.pass),
        checks,
    })
}

/// The scenario's `photometry` JSON entry.
pub fn json(p: &ScenarioPhotometry, (upper, lower): (&Regulation, &Regulation)) -> Value {
    let mut points = Vec::new();
    let mut skipped = Vec::new();
    for c in &p.checks {
        for pt in &c.result.points {
            let mut v = serde_json::to_value(pt).unwrap_or(Value::Null);
            if let Value::Object(m) = &mut v {
                m.insert("bin_from_m".into(), json!(c.from_m));
                m.insert("bin_to_m".into(), json!(c.to_m));
                m.insert("lamp".into(), json!(c.lamp));
            }
            points.push(v);
        }
        for s in &c.result.skipped {
            skipped.push(json!({
                "bin_from_m": c.from_m,
                "lamp": c.lamp,
                "table": s.table,
                "name": s.name,
                "reason": s.reason,
            }));
        }
    }
    json!({
        "pass": p.pass,
        "upper_table": upper.name,
        "lower_table": lower.name,
        "hv_max_cd": adb_photometry::hv_max_cd(upper),
        "evaluated": points.len(),
        "failed": points.iter().filter(|v| v["pass"] == false).count(),
        "points": points,
        "skipped": skipped,
    })
}
