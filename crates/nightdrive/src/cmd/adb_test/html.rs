//! The HTML report of `adb-test -o`: one self-contained page, a table and an inline SVG plot per
//! scenario (illuminance at each photometer against range, log scale, with the limits and the
//! bin maxima).

use std::fmt::Write;

use adb::law::LawConfig;
use adb::track::{Ego, ScenarioResult};
use analysis::regulation::Regulation;

use super::photometry::ScenarioPhotometry;

const WIDTH: f64 = 760.0;
const HEIGHT: f64 = 380.0;
const LEFT: f64 = 72.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 34.0;
const BOTTOM: f64 = 52.0;
const COLOURS: [&str; 4] = ["#1f77b4", "#2ca02c", "#9467bd", "#8c564b"];

/// Text safe inside HTML and SVG.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn verdict(pass: bool) -> &'static str {
    if pass { "pass" } else { "FAIL" }
}

/// The whole page.
pub fn report(
    source: &str,
    ego: &Ego,
    law: &LawConfig,
    results: &[ScenarioResult],
    photometries: &[ScenarioPhotometry],
    (upper, lower): (&Regulation, &Regulation),
) -> String {
    let glare = results.iter().all(|r| r.pass);
    let phot = photometries.iter().all(|p| p.pass);
    let pass = glare && phot;
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>ADB track test: {src}</title><style>\
         body{{font-family:sans-serif;margin:2em;max-width:60em}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:2px 8px;text-align:right}}\
         .pass{{color:#1a7f37}}.fail{{color:#c62828;font-weight:bold}}</style></head><body>\n\
         <h1>FMVSS 108 ADB virtual track test</h1>\n\
         <p>Ego: <b>{veh}</b> from {src} ({n} lamps, {na} adaptive). Overall: \
         <span class=\"{cls}\">{v}</span> (glare {gv}, photometry {pv}).</p>\n\
         <p>Law: margin {m} deg, transition {t} deg, hysteresis {hy} deg, latency {lat} s \
         (prediction {pred}), rise {rise} s, fall {fall} s, update every {up:.4} s; lower beams \
         only below {gate} km/h.</p>\n\
         <p>Scenarios, speeds, ranges and limits: 49 CFR 571.108 S14.9.3.12 as an open \
         implementation of the test encodes them, to be checked against the regulation text \
         (docs/adb.md). Maxima are rounded to 0.1 lx (decimal rounding) before comparison.</p>\n",
        src = esc(source),
        veh = esc(&ego.name),
        n = ego.lamps().len(),
        na = ego.adaptive_count(),
        cls = if pass { "pass" } else { "fail" },
        v = verdict(pass),
        gv = verdict(glare),
        pv = verdict(phot),
        m = law.margin_deg,
        t = law.transition_deg,
        hy = law.hysteresis_deg,
        lat = law.latency_s,
        pred = if law.predict { "on" } else { "off" },
        rise = law.rise_s,
        fall = law.fall_s,
        up = law.update_period_s,
        gate = law.speed_gate_kmh,
    );
    let _ = writeln!(
        h,
        "<p>Photometry (S9.4.1.6.4.3&ndash;.5, to be checked against 49 CFR 571.108 \
         S9.4.1.6.4): each adaptive headlamp as commanded at the middle of each bin, unreduced \
         light against {}, dimmed light against the maxima of {}, transition-zone points \
         against the upper-beam H-V maximum only (docs/adb.md).</p>",
        esc(&upper.name),
        esc(&lower.name)
    );
    for (r, p) in results.iter().zip(photometries) {
        let road = match r.radius_m {
            Some(radius) => format!("radius {radius:.1} m"),
            None => "straight".into(),
        };
        let _ = write!(
            h,
            "<h2>Scenario {}: {} &mdash; <span class=\"{}\">{}</span></h2>\n\
             <p>{:.1} km/h, {road}; {} samples scored, {} dropped by the pitch exclusion; \
             transition zone {:.3} deg (limit {:.1} deg, {} edges): {}.</p>\n",
            r.scenario.number,
            esc(r.scenario.name),
            if r.pass && p.pass { "pass" } else { "fail" },
            verdict(r.pass && p.pass),
            r.speed_kmh,
            r.samples,
            r.excluded,
            r.transition.max_deg,
            r.transition.limit_deg,
            r.transition.edges,
            verdict(r.transition.pass),
        );
        h.push_str("<table><tr><th>range (m)</th><th>max (lx)</th><th>limit (lx)</th><th>verdict</th><th>where</th></tr>\n");
        for b in &r.bins {
            let max = b.max_lx().map_or("-".into(), |m| format!("{m:.1}"));
            let at = match (b.photometer, b.at_range_m) {
                (Some(p), Some(at)) => format!("{} at {at:.1} m", esc(p)),
                _ => "no sample".into(),
            };
            let _ = writeln!(
                h,
                "<tr><td>{:.0}&ndash;{:.0}</td><td>{max}</td><td>{:.1}</td><td class=\"{}\">{}</td><td>{at}</td></tr>",
                b.bin.from_m,
                b.bin.to_m,
                b.bin.limit_lx(),
                if b.pass { "pass" } else { "fail" },
                verdict(b.pass)
            );
        }
        h.push_str("</table>\n");
        h.push_str(&photometry_table(p));
        h.push_str(&plot(r));
    }
    h.push_str("</body></html>\n");
    h
}

/// One scenario's photometry: the verdict and the failed test items.
fn photometry_table(p: &ScenarioPhotometry) -> String {
    let failed: Vec<_> = p.failed().collect();
    let mut h = format!(
        "<p>Photometry: <span class=\"{}\">{}</span>, {} of {} test items failed.</p>\n",
        if p.pass { "pass" } else { "fail" },
        verdict(p.pass),
        failed.len(),
        p.evaluated()
    );
    if failed.is_empty() {
        return h;
    }
    h.push_str(
        "<table><tr><th>bin (m)</th><th>lamp</th><th>table</th><th>item</th><th>area</th>\
         <th>measured (cd)</th><th>min</th><th>max</th></tr>\n",
    );
    let cd = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.0}"));
    for (c, pt) in failed {
        let _ = writeln!(
            h,
            "<tr><td>{:.0}&ndash;{:.0}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td class=\"fail\">{:.0}</td><td>{}</td><td>{}</td></tr>",
            c.from_m,
            c.to_m,
            esc(&c.lamp),
            esc(&pt.table),
            esc(&pt.result.name),
            pt.area.name(),
            pt.result.measured,
            cd(pt.result.required_min),
            cd(pt.result.required_max)
        );
    }
    h.push_str("</table>\n");
    h
}

/// The largest value of each 0.25 m of range, so a plot has a few hundred points, not
/// thousands, and keeps every peak.
fn decimate(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut buckets: std::collections::BTreeMap<i64, (f64, f64)> = Default::default();
    for &(r, lx) in points {
        let k = (r / 0.25).floor() as i64;
        let e = buckets.entry(k).or_insert((r, lx));
        if lx > e.1 {
            *e = (r, lx);
        }
    }
    buckets.into_values().collect()
}

/// One scenario's plot as inline SVG.
fn plot(r: &ScenarioResult) -> String {
    let x0 = 10.0;
    let x1 = r.scenario.max_range_m;
    let peak = r
        .traces
        .iter()
        .flat_map(|t| t.points.iter().map(|p| p.1))
        .chain(r.bins.iter().map(|b| b.bin.limit_lx()))
        .fold(0.1f64, f64::max);
    let (d0, d1) = (-3i32, (peak * 2.0).log10().ceil().max(0.0) as i32);
    let px = |range: f64| LEFT + (range - x0) / (x1 - x0) * (WIDTH - LEFT - RIGHT);
    let py = |lx: f64| {
        let l = lx.max(10f64.powi(d0)).log10();
        TOP + (f64::from(d1) - l) / f64::from(d1 - d0) * (HEIGHT - TOP - BOTTOM)
    };
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" \
         viewBox=\"0 0 {WIDTH} {HEIGHT}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <title>Scenario {n}: illuminance against range</title>\n\
         <text x=\"{cx}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">Scenario {n}: {name}</text>\n\
         <rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"#333\"/>\n",
        n = r.scenario.number,
        name = esc(r.scenario.name),
        cx = WIDTH / 2.0,
        pw = WIDTH - LEFT - RIGHT,
        ph = HEIGHT - TOP - BOTTOM,
    );
    // Axes: decades of lux, every 10 or 20 m of range.
    for d in d0..=d1 {
        let y = py(10f64.powi(d));
        let label = if d < 0 {
            format!("{}", 10f64.powi(d))
        } else {
            format!("{}", 10i64.pow(d as u32))
        };
        let _ = writeln!(
            s,
            "<line x1=\"{LEFT}\" x2=\"{x2}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/>\
             <text x=\"{tx}\" y=\"{ty:.1}\" text-anchor=\"end\">{label}</text>",
            x2 = WIDTH - RIGHT,
            tx = LEFT - 6.0,
            ty = y + 4.0
        );
    }
    let step = if x1 - x0 > 120.0 { 20.0 } else { 10.0 };
    let mut tick = (x0 / step).ceil() * step;
    while tick <= x1 + 1e-9 {
        let x = px(tick);
        let _ = writeln!(
            s,
            "<line x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{TOP}\" y2=\"{y2}\" stroke=\"#eee\"/>\
             <text x=\"{x:.1}\" y=\"{ty}\" text-anchor=\"middle\">{tick}</text>",
            y2 = HEIGHT - BOTTOM,
            ty = HEIGHT - BOTTOM + 16.0
        );
        tick += step;
    }
    let _ = writeln!(
        s,
        "<text x=\"{cx}\" y=\"{y}\" text-anchor=\"middle\">range from the ego's lamps to the photometer (m)</text>\
         <text transform=\"translate(16 {cy}) rotate(-90)\" text-anchor=\"middle\">illuminance (lx, log scale)</text>",
        cx = LEFT + (WIDTH - LEFT - RIGHT) / 2.0,
        y = HEIGHT - 12.0,
        cy = TOP + (HEIGHT - TOP - BOTTOM) / 2.0
    );
    // The photometers' traces.
    for (k, t) in r.traces.iter().enumerate() {
        let pts: Vec<String> = decimate(&t.points)
            .iter()
            .map(|&(range, lx)| format!("{:.1},{:.1}", px(range), py(lx)))
            .collect();
        let _ = writeln!(
            s,
            "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.2\" points=\"{}\"/>",
            COLOURS[k % COLOURS.len()],
            pts.join(" ")
        );
    }
    // The limits and the bin maxima.
    for b in &r.bins {
        let y = py(b.bin.limit_lx());
        let _ = writeln!(
            s,
            "<line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#c62828\" \
             stroke-width=\"2\" stroke-dasharray=\"6 3\"/>",
            px(b.bin.from_m),
            px(b.bin.to_m)
        );
        if let (Some(m), Some(at)) = (b.max_raw_lx, b.at_range_m) {
            let _ = writeln!(
                s,
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"{}\" stroke=\"#000\"/>",
                px(at),
                py(m),
                if b.pass { "#1a7f37" } else { "#c62828" }
            );
        }
    }
    // Legend.
    let lx = WIDTH - RIGHT - 190.0;
    let mut ly = TOP + 14.0;
    for (k, t) in r.traces.iter().enumerate() {
        let _ = writeln!(
            s,
            "<line x1=\"{lx}\" x2=\"{x2}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"{c}\" stroke-width=\"2\"/>\
             <text x=\"{tx}\" y=\"{ty:.1}\">{name}</text>",
            x2 = lx + 24.0,
            y = ly - 4.0,
            c = COLOURS[k % COLOURS.len()],
            tx = lx + 30.0,
            ty = ly,
            name = esc(t.photometer)
        );
        ly += 16.0;
    }
    let _ = writeln!(
        s,
        "<line x1=\"{lx}\" x2=\"{x2}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#c62828\" stroke-width=\"2\" stroke-dasharray=\"6 3\"/>\
         <text x=\"{tx}\" y=\"{ly:.1}\">limit</text>\
         <circle cx=\"{cx}\" cy=\"{cy:.1}\" r=\"4\" fill=\"#1a7f37\" stroke=\"#000\"/>\
         <text x=\"{tx}\" y=\"{ly2:.1}\">bin maximum</text>",
        x2 = lx + 24.0,
        y = ly - 4.0,
        tx = lx + 30.0,
        cx = lx + 12.0,
        cy = ly + 12.0,
        ly2 = ly + 16.0
    );
    s.push_str("</svg>\n");
    s
}
