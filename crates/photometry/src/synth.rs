//! Synthetic automotive lamps: realistic Type A (H-V) distributions built from a closed-form model.
//!
//! These are the project's bundled example lamps (`examples/lamps/*.ies`, written by
//! `nightdrive synth`) and the inputs of synthetic tests. They are designed to pass the UN R149
//! 00-series Class B tables (Table 8 passing beam, Table 5 driving beam; values from the Cutline
//! project's secondary transcription, as in `crates/analysis/regulations/r149-00-*.toml`) with
//! margin; `tests/synth_r149.rs` checks every number from
//! [`IntensityDistribution::intensity_at_hv`].
//!
//! Angles: automotive H-V in degrees, H positive to the RIGHT, V positive up (right-hand traffic;
//! [`mirror_h`] gives the left-hand-traffic variant).
//!
//! ## Low beam model (right-hand traffic)
//! `I(H, V) = I_main(H, V) · S(V − V_cut(H)) + I_floor(H, V)` in cd, where
//! - `V_cut(H)` is the cut-off line: flat at −0.57° (line B, atan(0.5/50)) left of V-V, rising
//!   from the kink at H = 0 along a 15° shoulder (V_cut = −0.57° + H·tan 15°) to a plateau at +1.0°
//!   (reached at H ≈ 5.86°R);
//! - `S(δ)` is the fall-off across the cut-off, written in decades: log10 S(δ) =
//!   −s·[sp(δ − δa) − sp(δ − δb)] − D·(1 + tanh(δ/w))/2 with the soft ramp
//!   sp(x) = k·ln(1 + e^{x/k}): a log-linear edge of s = 2.2 decades/° from δa = −0.2° to
//!   δb = +0.7° plus a short tanh step (D = 0.2 decades, w = 0.08°) that puts the steepest point,
//!   the inflection, exactly on the cut-off line. The 0.1° gradient G = log E(β) − log E(β + 0.1°)
//!   is ≈ 0.33 there and ≈ 0.22 elsewhere on the edge (R149 01 / R112: 0.13 ≤ G ≤ 0.40);
//! - `I_main` is a sum of three Gaussian lobes (hot spot right of V-V below the cut-off, a spread
//!   lobe, a wide lobe reaching ±90°), `I_floor` a low (≈ 170 cd) glow above the cut-off that
//!   feeds the overhead-sign points B1–B8.
//!
//! The grid is 0.1° in both H and V around the cut-off (H −12…12°, V −5…3°), coarser outside,
//! covering H ±90°, V ±90°.

use crate::{IntensityDistribution, PhotometricType, Symmetry};

pub mod matrix;

/// tan 15°, the slope of the rising shoulder.
const TAN_15: f64 = 0.267_949_192_431_122_7;

/// Builds a sorted, duplicate-free axis from `(from, to, step)` pieces (degrees).
fn axis(pieces: &[(f64, f64, f64)]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for &(from, to, step) in pieces {
        let n = ((to - from) / step).round() as i64;
        for k in 0..=n {
            // Round to 1e-9° so that pieces meet on the same decimal value.
            let x = ((from + k as f64 * step) * 1e9).round() / 1e9;
            if out.last().is_none_or(|&l| x > l + 1e-9) {
                out.push(x);
            }
        }
    }
    out
}

/// Gaussian lobe factor exp(−x²/2σ²).
fn g(x: f64, sigma: f64) -> f64 {
    (-(x * x) / (2.0 * sigma * sigma)).exp()
}

/// Soft ramp k·ln(1 + e^{x/k}) (→ max(x, 0) as k → 0), overflow-safe.
fn soft_ramp(x: f64, k: f64) -> f64 {
    let z = x / k;
    if z > 30.0 { x } else { k * z.exp().ln_1p() }
}

/// Fall-off factor S(δ) across a cut-off, δ = V − V_cut in degrees (module doc).
fn cutoff_factor(delta_deg: f64, slope_dec_per_deg: f64) -> f64 {
    const DELTA_A: f64 = -0.2;
    const DELTA_B: f64 = 0.7;
    const K: f64 = 0.06;
    const STEP_DEC: f64 = 0.2;
    const STEP_W: f64 = 0.08;
    let ramp =
        slope_dec_per_deg * (soft_ramp(delta_deg - DELTA_A, K) - soft_ramp(delta_deg - DELTA_B, K));
    let step = STEP_DEC * (1.0 + (delta_deg / STEP_W).tanh()) / 2.0;
    10f64.powf(-(ramp + step))
}

/// Evaluates the model on the grid, rounded to 0.1 cd (so the written files stay compact and
/// parse back to exactly these values; the rounding is below any photometric relevance).
fn build(h: Vec<f64>, v: Vec<f64>, f: impl Fn(f64, f64) -> f64) -> IntensityDistribution {
    let mut cd = Vec::with_capacity(h.len() * v.len());
    for &hh in &h {
        for &vv in &v {
            cd.push((f(hh, vv) * 10.0).round() / 10.0);
        }
    }
    IntensityDistribution::new(PhotometricType::A, h, v, cd, Symmetry::None)
        .expect("the synthetic grids are strictly increasing and the model is finite")
}

/// The low-beam cut-off line V_cut(H) in degrees (right-hand traffic).
pub fn low_beam_cutoff_v_deg(h_deg: f64) -> f64 {
    const LINE_B: f64 = -0.57;
    const PLATEAU: f64 = 1.0;
    (LINE_B + h_deg.max(0.0) * TAN_15).min(PLATEAU)
}

/// Low-beam intensity model I(H, V) in cd (right-hand traffic; module doc).
pub fn low_beam_model_cd(h: f64, v: f64) -> f64 {
    let main = 30_000.0 * g(h - 1.5, 2.5) * g(v + 1.3, 0.9)
        + 6_000.0 * g(h, 12.0) * g(v + 2.0, 2.5)
        + 2_500.0 * g(h, 35.0) * g(v + 3.0, 6.0);
    let above = if v > 4.0 { g(v - 4.0, 3.0) } else { 1.0 };
    let floor = 170.0 * g(h, 15.0) * above;
    main * cutoff_factor(v - low_beam_cutoff_v_deg(h), 2.2) + floor
}

/// ECE-style passing beam (right-hand traffic), Type A: asymmetric cut-off flat on the left at
/// 0.57° below H-H with a 15° shoulder rising to the right; passes UN R149 00 Class B.
pub fn low_beam() -> IntensityDistribution {
    let h = axis(&[
        (-90.0, -45.0, 2.5),
        (-45.0, -30.0, 1.0),
        (-30.0, -12.0, 0.5),
        (-12.0, 12.0, 0.1),
        (12.0, 30.0, 0.5),
        (30.0, 45.0, 1.0),
        (45.0, 90.0, 2.5),
    ]);
    let v = axis(&[
        (-90.0, -30.0, 5.0),
        (-30.0, -10.0, 1.0),
        (-10.0, -5.0, 0.25),
        (-5.0, 3.0, 0.1),
        (3.0, 6.0, 0.25),
        (6.0, 20.0, 1.0),
        (20.0, 90.0, 5.0),
    ]);
    build(h, v, low_beam_model_cd)
}

/// High-beam intensity model I(H, V) in cd: a peak on HV with two wider lobes.
pub fn high_beam_model_cd(h: f64, v: f64) -> f64 {
    50_000.0 * g(h, 3.0) * g(v, 1.5)
        + 10_000.0 * g(h, 10.0) * g(v, 3.0)
        + 800.0 * g(h, 30.0) * g(v + 2.0, 8.0)
}

/// Driving beam, Type A, peak on HV; passes UN R149 00 Class B (Imax ≥ 40 500 cd, I(HV) ≥ 0.8
/// Imax, H-2.5L/R ≥ 20 300 cd, H-5L/R ≥ 5 100 cd).
pub fn high_beam() -> IntensityDistribution {
    let h = axis(&[
        (-90.0, -45.0, 5.0),
        (-45.0, -10.0, 1.0),
        (-10.0, 10.0, 0.2),
        (10.0, 45.0, 1.0),
        (45.0, 90.0, 5.0),
    ]);
    let v = axis(&[
        (-90.0, -20.0, 5.0),
        (-20.0, -5.0, 1.0),
        (-5.0, 5.0, 0.2),
        (5.0, 20.0, 1.0),
        (20.0, 90.0, 5.0),
    ]);
    build(h, v, high_beam_model_cd)
}

/// The fog lamp's flat cut-off, degrees (below H-H).
pub const FOG_CUTOFF_V_DEG: f64 = -1.0;

/// Fog-lamp intensity model I(H, V) in cd: a wide flat-topped band below a flat cut-off.
pub fn fog_model_cd(h: f64, v: f64) -> f64 {
    let flat = 1.0 / (1.0 + (h / 30.0).powi(6));
    let main = 6_000.0 * flat * g(v + 3.0, 2.5);
    let above = if v > 3.0 { g(v - 3.0, 3.0) } else { 1.0 };
    main * cutoff_factor(v - FOG_CUTOFF_V_DEG, 2.0) + 40.0 * g(h, 25.0) * above
}

/// Front fog lamp, Type A: wide (flat ±25°) and low, with a sharp flat cut-off 1° below H-H.
/// Shaped like a UN R19 beam, not checked against R19 values (no R19 table was available to us).
pub fn fog() -> IntensityDistribution {
    let h = axis(&[(-90.0, -60.0, 2.5), (-60.0, 60.0, 0.5), (60.0, 90.0, 2.5)]);
    let v = axis(&[
        (-90.0, -20.0, 5.0),
        (-20.0, -10.0, 1.0),
        (-10.0, -4.0, 0.5),
        (-4.0, 1.0, 0.1),
        (1.0, 5.0, 0.5),
        (5.0, 20.0, 1.0),
        (20.0, 90.0, 5.0),
    ]);
    build(h, v, fog_model_cd)
}

/// The bundled synthetic lamps, by the names the CLI and `examples/lamps/` use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    LowBeam,
    HighBeam,
    Fog,
}

impl Kind {
    /// Every kind, in CLI order.
    pub const ALL: [Kind; 3] = [Kind::LowBeam, Kind::HighBeam, Kind::Fog];

    /// CLI name: `low-beam`, `high-beam`, `fog`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::LowBeam => "low-beam",
            Kind::HighBeam => "high-beam",
            Kind::Fog => "fog",
        }
    }

    /// The distribution, right-hand traffic unless `lht` (then [`mirror_h`]).
    pub fn build(self, lht: bool) -> IntensityDistribution {
        let d = match self {
            Kind::LowBeam => low_beam(),
            Kind::HighBeam => high_beam(),
            Kind::Fog => fog(),
        };
        if lht { mirror_h(&d) } else { d }
    }

    /// IES keywords describing the synthetic lamp (fixed text, so written files are reproducible).
    pub fn keywords(self, lht: bool) -> Vec<(String, String)> {
        let traffic = if lht {
            "left-hand traffic"
        } else {
            "right-hand traffic"
        };
        let what = match self {
            Kind::LowBeam => {
                format!("ECE-style passing beam, {traffic}, designed to pass UN R149-00 Class B")
            }
            Kind::HighBeam => "driving beam, designed to pass UN R149-00 Class B".to_string(),
            Kind::Fog => format!(
                "front fog lamp, wide flat beam with a flat cut-off 1 deg below H-H, {traffic}"
            ),
        };
        let lumcat = format!(
            "nightdrive-synth-{}{}",
            self.name(),
            if lht { "-lht" } else { "" }
        );
        [
            ("TEST", "synthetic: closed-form model, not a measurement"),
            ("TESTLAB", "none (nightdrive photometry::synth)"),
            ("ISSUEDATE", "2026-12-12"),
            ("MANUFAC", "nightdrive (synthetic)"),
            ("LUMCAT", lumcat.as_str()),
            ("LUMINAIRE", what.as_str()),
            (
                "OTHER",
                "Type A (automotive H-V: H plan-view positive right, V elevation positive up); absolute \
                 candela; model and grid documented in crates/photometry/src/synth.rs",
            ),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
    }
}

/// Mirrors a distribution left ↔ right (lamp y → −y), e.g. a right-hand-traffic beam into its
/// left-hand-traffic variant (R149 Table 8 note: mirror h, exchange L and R).
/// Types A/B: H → −H. Type C: C → 360 − C (planes stored 0..=360 map onto themselves).
pub fn mirror_h(dist: &IntensityDistribution) -> IntensityDistribution {
    let nv = dist.vertical_deg.len();
    let nh = dist.horizontal_deg.len();
    if dist.photometric_type == PhotometricType::C && nh == 1 {
        return dist.clone();
    }
    let flip = |a: f64| match dist.photometric_type {
        PhotometricType::C => 360.0 - a,
        _ => -a,
    };
    let horizontal: Vec<f64> = dist
        .horizontal_deg
        .iter()
        .rev()
        .map(|&a| flip(a) + 0.0)
        .collect();
    let mut cd = Vec::with_capacity(dist.candela_cd.len());
    for ih in (0..nh).rev() {
        cd.extend_from_slice(&dist.candela_cd[ih * nv..(ih + 1) * nv]);
    }
    // Every declared symmetry (rotational, quadrant, about C0–C180, about C90–C270, lateral) is
    // invariant under y → −y, so the declaration carries over.
    IntensityDistribution::new(
        dist.photometric_type,
        horizontal,
        dist.vertical_deg.clone(),
        cd,
        dist.source_symmetry,
    )
    .expect("mirroring keeps a valid grid valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_pieces_join_without_duplicates() {
        let a = axis(&[(-1.0, 0.0, 0.5), (0.0, 0.3, 0.1)]);
        assert_eq!(a, vec![-1.0, -0.5, 0.0, 0.1, 0.2, 0.3]);
    }

    #[test]
    fn cutoff_line_has_kink_at_v_v_and_plateau() {
        assert_eq!(low_beam_cutoff_v_deg(-5.0), -0.57);
        assert_eq!(low_beam_cutoff_v_deg(0.0), -0.57);
        // The 15° shoulder rises tan 15° = 2 − √3 (exact) per degree of H.
        assert!((low_beam_cutoff_v_deg(2.0) - (-0.57 + 2.0 * (2.0 - 3f64.sqrt()))).abs() < 1e-12);
        assert_eq!(low_beam_cutoff_v_deg(20.0), 1.0);
    }
}
