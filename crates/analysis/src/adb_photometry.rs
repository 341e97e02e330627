//! Adaptive driving beam photometry (FMVSS 108 S9.4.1.6.4.3–.5; to be checked against
//! 49 CFR 571.108 S9.4.1.6.4, the text was not read here): the beam as commanded meets the
//! upper-beam table in its areas of unreduced intensity and the lower-beam table's maxima in its
//! areas of reduced intensity; inside the transition zone neither table's test points apply,
//! but the upper-beam table's maximum at H-V may not be exceeded.
//!
//! [`evaluate`] takes the two tables, the beam as commanded (an [`HvSource`]) and a
//! classification of directions into [`Area`]s, and builds from each table the sub-table of the
//! items that apply, evaluated by the regulation check engine ([`check_source`]), so no table
//! logic is repeated here:
//!
//! - an item applies to an area when every direction it is sampled at (a point: every
//!   direction within the table's re-aim tolerance, where the check may take its value; a
//!   segment's or zone's samples; a sum's points) lies in that area. A point whose tolerance
//!   disc spans areas lies on their boundary and is judged as in the transition zone; an
//!   extended item spanning areas is reported as not evaluated ([`Skipped`]);
//! - unreduced: the upper-beam item as it is (minima and maxima);
//! - dimmed: the lower-beam item with its maxima only (minima, minimum ratios and the cut-off
//!   band dropped: the beam is not a lower beam, only capped like one);
//! - transition: the item of either table with no bound of its own and the upper-beam H-V
//!   maximum as its maximum.
//!
//! The beam is evaluated as commanded: no re-aim (the tables' `[aim]` is not applied), the
//! tables' per-point tolerance is kept.

use serde::Serialize;

use crate::check::{AimReport, ItemResult, check_source, segment_samples, zone_samples};
use crate::regulation::{Geometry, Item, Regulation};
use crate::source::HvSource;

/// Where a direction lies relative to the commanded dimming.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Area {
    /// Intensity unreduced: the upper-beam table applies.
    Unreduced,
    /// Intensity reduced: the lower-beam table's maxima apply.
    Dimmed,
    /// Between the two: only the upper-beam H-V maximum applies.
    Transition,
}

impl Area {
    pub fn name(self) -> &'static str {
        match self {
            Area::Unreduced => "unreduced",
            Area::Dimmed => "dimmed",
            Area::Transition => "transition",
        }
    }
}

/// One evaluated test item.
#[derive(Clone, Debug, Serialize)]
pub struct PointResult {
    /// The table it comes from.
    pub table: String,
    pub area: Area,
    #[serde(flatten)]
    pub result: ItemResult,
}

/// An item of a table that was not evaluated, and why.
#[derive(Clone, Debug, Serialize)]
pub struct Skipped {
    pub table: String,
    pub name: String,
    /// "spans areas", or "not in its table's area" (an upper-beam item in a dimmed area, a
    /// lower-beam item in an unreduced one), or "no maximum" (a lower-beam item with minima
    /// only, in a dimmed area).
    pub reason: &'static str,
}

/// The verdict on one beam as commanded.
#[derive(Clone, Debug, Serialize)]
pub struct AdbPhotometry {
    pub pass: bool,
    pub upper_table: String,
    pub lower_table: String,
    /// The upper-beam table's maximum at H-V, cd (None: the table has none).
    pub hv_max_cd: Option<f64>,
    pub points: Vec<PointResult>,
    pub skipped: Vec<Skipped>,
}

/// The upper-beam table's H-V maximum: the item named "H-V", else a point item at (0, 0).
pub fn hv_max_cd(upper: &Regulation) -> Option<f64> {
    let at_hv = |i: &&Item| matches!(i.geometry, Geometry::Point { h_deg, v_deg } if h_deg == 0.0 && v_deg == 0.0);
    upper
        .items
        .iter()
        .find(|i| i.name == "H-V")
        .or_else(|| upper.items.iter().find(at_hv))
        .and_then(|i| i.max_cd)
}

/// The directions an item is sampled at; a point with the table's re-aim tolerance: a
/// 0.05° grid over the disc of that radius (the check may take its value anywhere there).
fn samples(item: &Item, tolerance_deg: f64) -> Vec<[f64; 2]> {
    match &item.geometry {
        Geometry::Point { h_deg, v_deg } => {
            let n = (tolerance_deg / 0.05).ceil() as i32;
            let step = if n > 0 {
                tolerance_deg / f64::from(n)
            } else {
                0.0
            };
            let mut s = Vec::new();
            for i in -n..=n {
                for j in -n..=n {
                    let (dh, dv) = (f64::from(i) * step, f64::from(j) * step);
                    if dh.hypot(dv) <= tolerance_deg + 1e-12 {
                        s.push([h_deg + dh, v_deg + dv]);
                    }
                }
            }
            s
        }
        Geometry::Segment { from, to } => segment_samples(*from, *to, item.step_deg),
        Geometry::Zone { vertices } => {
            let mut s = zone_samples(vertices, item.step_deg);
            s.extend(vertices.iter().copied());
            s
        }
        Geometry::Sum { points } => points.clone(),
    }
}

/// The area every sample of `item` lies in; a point whose tolerance disc spans areas lies on
/// their boundary and counts as in the transition zone; None: an extended item spanning areas.
fn area_of(item: &Item, tolerance_deg: f64, classify: &dyn Fn(f64, f64) -> Area) -> Option<Area> {
    let point = matches!(item.geometry, Geometry::Point { .. });
    let mut area = None;
    for [h, v] in samples(item, tolerance_deg) {
        let a = classify(h, v);
        match area {
            None => area = Some(a),
            Some(b) if b != a => return point.then_some(Area::Transition),
            Some(_) => {}
        }
    }
    area
}

/// A sub-table of `reg` with `items`, evaluated as commanded (no aim, no cut-off band).
fn sub_table(reg: &Regulation, items: Vec<Item>) -> Regulation {
    Regulation {
        aim: None,
        aim_from: None,
        cutoff: None,
        items,
        ..reg.clone()
    }
}

/// Evaluates the beam `src` as commanded (module docs). `classify(h_deg, v_deg)` says in which
/// area a direction of the beam lies.
pub fn evaluate(
    upper: &Regulation,
    lower: &Regulation,
    src: &dyn HvSource,
    classify: &dyn Fn(f64, f64) -> Area,
) -> AdbPhotometry {
    let hv_max = hv_max_cd(upper);
    let mut skipped = Vec::new();
    let mut unreduced = Vec::new();
    let mut dimmed = Vec::new();
    let mut transition = Vec::new();
    for (table, is_upper) in [(upper, true), (lower, false)] {
        for item in &table.items {
            let skip = |reason| Skipped {
                table: table.name.clone(),
                name: item.name.clone(),
                reason,
            };
            match (area_of(item, table.tolerance_deg, classify), is_upper) {
                (None, _) => skipped.push(skip("spans areas")),
                (Some(Area::Unreduced), true) => unreduced.push(item.clone()),
                (Some(Area::Dimmed), false) => {
                    let capped = Item {
                        min_cd: None,
                        min_ratio: None,
                        variants: Vec::new(),
                        ..item.clone()
                    };
                    if capped.max_cd.is_some() || capped.max_ratio.is_some() {
                        dimmed.push(capped);
                    } else {
                        skipped.push(skip("no maximum"));
                    }
                }
                (Some(Area::Transition), _) => match hv_max {
                    Some(max) => transition.push((
                        table.name.clone(),
                        Item {
                            min_cd: None,
                            max_cd: Some(max),
                            min_ratio: None,
                            max_ratio: None,
                            variants: Vec::new(),
                            ..item.clone()
                        },
                    )),
                    None => skipped.push(skip("no H-V maximum")),
                },
                (Some(_), _) => skipped.push(skip("not in its table's area")),
            }
        }
    }
    let mut points = Vec::new();
    let mut run = |reg: &Regulation, items: Vec<Item>, area: Area| {
        if items.is_empty() {
            return;
        }
        let report = check_source(&sub_table(reg, items), src, AimReport::default());
        points.extend(report.items.into_iter().map(|result| PointResult {
            table: reg.name.clone(),
            area,
            result,
        }));
    };
    run(upper, unreduced, Area::Unreduced);
    run(lower, dimmed, Area::Dimmed);
    for (name, item) in transition {
        let reg = if name == upper.name { upper } else { lower };
        run(reg, vec![item], Area::Transition);
    }
    AdbPhotometry {
        pass: points.iter().all(|p| p.result.pass),
        upper_table: upper.name.clone(),
        lower_table: lower.name.clone(),
        hv_max_cd: hv_max,
        points,
        skipped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::regulation::lookup;
    use crate::source::FnSource;

    /// A dimmed box H 1…5°, V −3…3°, with a transition column H 0.5…1° beside it.
    fn classify(h: f64, v: f64) -> Area {
        if (1.0..=5.0).contains(&h) && v.abs() <= 3.0 {
            Area::Dimmed
        } else if (0.5..1.0).contains(&h) && v.abs() <= 3.0 {
            Area::Transition
        } else {
            Area::Unreduced
        }
    }

    fn tables() -> (Regulation, Regulation) {
        (
            lookup("fmvss108-ub1").unwrap(),
            lookup("fmvss108-lb1v").unwrap(),
        )
    }

    fn find<'a>(r: &'a AdbPhotometry, table: &str, name: &str) -> &'a PointResult {
        r.points
            .iter()
            .find(|p| p.table == table && p.result.name == name)
            .unwrap_or_else(|| panic!("{table} {name} not evaluated: {r:#?}"))
    }

    /// A lower-beam point inside a dimmed area over its maximum fails; the same area dimmed
    /// below it passes.
    #[test]
    fn a_dimmed_area_over_a_lower_beam_maximum_fails() {
        let (ub, lb) = tables();
        let dimmed_at = |dimmed_cd: f64| {
            move |h: f64, v: f64| {
                if classify(h, v) == Area::Dimmed {
                    dimmed_cd
                } else {
                    50_000.0
                }
            }
        };
        let item = lb
            .items
            .iter()
            .find(|i| {
                i.max_cd.is_some() && area_of(i, lb.tolerance_deg, &classify) == Some(Area::Dimmed)
            })
            .expect("a lower-beam maximum in the dimmed box");
        let max = item.max_cd.unwrap();
        let hot = evaluate(&ub, &lb, &FnSource(dimmed_at(max * 2.0)), &classify);
        let p = find(&hot, &lb.name, &item.name);
        assert_eq!(p.area, Area::Dimmed);
        assert!(!p.result.pass, "{p:#?}");
        assert!(!hot.pass);
        let cool = evaluate(&ub, &lb, &FnSource(dimmed_at(max * 0.5)), &classify);
        assert!(find(&cool, &lb.name, &item.name).result.pass);
        // No upper-beam item is judged in the dimmed box.
        assert!(
            cool.points
                .iter()
                .all(|p| p.table != ub.name || p.area != Area::Dimmed)
        );
    }

    /// A transition-zone point is exempt from its minimum, not from the H-V maximum.
    #[test]
    fn a_transition_point_is_capped_by_the_hv_maximum_only() {
        let (ub, lb) = tables();
        let hv_max = hv_max_cd(&ub).expect("UB1 has an H-V maximum");
        // H-V itself in the zone.
        let classify = |h: f64, v: f64| {
            if (-0.6..=0.6).contains(&h) && v.abs() <= 0.6 {
                Area::Transition
            } else {
                Area::Unreduced
            }
        };
        let dark = evaluate(&ub, &lb, &FnSource(|_, _| 10.0), &classify);
        let p = find(&dark, &ub.name, "H-V");
        assert_eq!(p.area, Area::Transition);
        assert_eq!(p.result.required_min, None);
        assert!(
            p.result.pass,
            "10 cd is below no minimum in the zone: {p:#?}"
        );
        let hot = evaluate(&ub, &lb, &FnSource(|_, _| hv_max * 1.5), &classify);
        let p = find(&hot, &ub.name, "H-V");
        assert_eq!(p.result.required_max, Some(hv_max));
        assert!(!p.result.pass, "{p:#?}");
        // Outside the zone the same 10 cd beam fails the upper-beam minima.
        assert!(
            dark.points
                .iter()
                .any(|p| p.area == Area::Unreduced && !p.result.pass)
        );
    }
}
