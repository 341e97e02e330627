//! A synthetic matrix (segmented) high-beam module: one Type A file and N rectangular H-V
//! windows of it (`photometry::adaptive`), written by `nightdrive synth matrix`.
//!
//! ## Model
//! - **Light**: the module fully on is the driving beam of [`super::high_beam_model_cd`]
//!   (50 000 cd peak on HV plus two wider lobes), measured over H −30…30°, V −10…10° only (a
//!   matrix module lights the field ahead; the low beam lights the foreground and the sides).
//!   Grid: 0.2° within H ±10°, V ±5°, 0.5° outside; values rounded to 0.1 cd as the other
//!   synthetic lamps.
//! - **Columns**: C columns whose edges are uniform in `u = asinh(H / H0)`, H0 = 5°:
//!   `H_k = H0 · sinh(u_max · (2k/C − 1))`, `u_max = asinh(30° / H0)`, k = 0…C, rounded to
//!   0.001° and mirrored so that the layout is symmetric about V-V. Columns are narrowest on V-V
//!   (0.89° for 28 columns, 1.05° for 24) and widest at the sides (4.97° and 5.71°), as in
//!   production modules, whose segments are finest where other road users appear.
//! - **Rows**: 1 row covers V −10…10°; 2 rows split it at V = −1°; 3 rows at −1° and +1° (the
//!   middle row is the band around H-H where eyes and mirrors of other vehicles lie, so a dimmed
//!   column can keep its lower part lit).
//! - The right and top edges of the last column and row lie 1° beyond the file (31°, 11°):
//!   windows are half-open, and this keeps the file's own closing edge inside them. The windows
//!   then tile the file's range exactly once, so the module at full equals the file.
//! - Segments are ordered row by row from the top, each row left to right; named `cNN` for one
//!   row and `rRcNN` (r1 at the top) for several.

use super::{axis, build, high_beam_model_cd};
use crate::IntensityDistribution;

/// Half-width of the module's field in H, degrees.
pub const H_HALF_DEG: f64 = 30.0;
/// Half-height of the module's field in V, degrees.
pub const V_HALF_DEG: f64 = 10.0;
/// H0 of the column spacing, degrees.
pub const COLUMN_H0_DEG: f64 = 5.0;
/// How far the last column and the top row reach beyond the file, degrees.
pub const OUTER_MARGIN_DEG: f64 = 1.0;
/// Fewest and most segments `nightdrive synth matrix` writes.
pub const SEGMENTS: std::ops::RangeInclusive<usize> = 8..=256;

/// One segment: its name and its H-V window (degrees, half-open).
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixSegment {
    pub name: String,
    pub h_deg: [f64; 2],
    pub v_deg: [f64; 2],
}

/// The module's light fully on (Type A, H ±30°, V ±10°).
pub fn matrix_beam() -> IntensityDistribution {
    let h = axis(&[
        (-H_HALF_DEG, -10.0, 0.5),
        (-10.0, 10.0, 0.2),
        (10.0, H_HALF_DEG, 0.5),
    ]);
    let v = axis(&[
        (-V_HALF_DEG, -5.0, 0.5),
        (-5.0, 5.0, 0.2),
        (5.0, V_HALF_DEG, 0.5),
    ]);
    build(h, v, high_beam_model_cd)
}

fn round_mdeg(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0 + 0.0
}

/// Column edges H_0 … H_C (degrees, left to right; module doc), before the outer margin.
pub fn column_edges_deg(columns: usize) -> Vec<f64> {
    let u_max = (H_HALF_DEG / COLUMN_H0_DEG).asinh();
    let edge = |k: usize| {
        let u = u_max * (2.0 * k as f64 / columns as f64 - 1.0);
        round_mdeg(COLUMN_H0_DEG * u.sinh())
    };
    (0..=columns)
        .map(|k| {
            if 2 * k < columns {
                edge(k)
            } else if 2 * k == columns {
                0.0
            } else {
                -edge(columns - k)
            }
        })
        .collect()
}

/// Row edges, top to bottom (degrees), before the outer margin; None for other than 1–3 rows.
pub fn row_edges_deg(rows: usize) -> Option<Vec<f64>> {
    match rows {
        1 => Some(vec![V_HALF_DEG, -V_HALF_DEG]),
        2 => Some(vec![V_HALF_DEG, -1.0, -V_HALF_DEG]),
        3 => Some(vec![V_HALF_DEG, 1.0, -1.0, -V_HALF_DEG]),
        _ => None,
    }
}

/// The default number of rows for `segments`: 3 from 48 segments on when they divide evenly
/// (84 = 3 × 28, the layout of a three-row module), else 1.
pub fn default_rows(segments: usize) -> usize {
    if segments >= 48 && segments.is_multiple_of(3) {
        3
    } else {
        1
    }
}

/// The windows of a module of `segments` in `rows` rows (module doc), or why not.
pub fn matrix_segments(segments: usize, rows: usize) -> Result<Vec<MatrixSegment>, String> {
    if !SEGMENTS.contains(&segments) {
        return Err(format!(
            "{segments} segments: a synthetic module has {} to {}",
            SEGMENTS.start(),
            SEGMENTS.end()
        ));
    }
    let Some(v_edges) = row_edges_deg(rows) else {
        return Err(format!("{rows} rows: a synthetic module has 1, 2 or 3"));
    };
    if !segments.is_multiple_of(rows) {
        return Err(format!(
            "{segments} segments do not divide into {rows} rows of equal columns"
        ));
    }
    let columns = segments / rows;
    let h_edges = column_edges_deg(columns);
    let mut out = Vec::with_capacity(segments);
    for r in 0..rows {
        let top = if r == 0 {
            v_edges[0] + OUTER_MARGIN_DEG
        } else {
            v_edges[r]
        };
        for c in 0..columns {
            let right = if c + 1 == columns {
                h_edges[c + 1] + OUTER_MARGIN_DEG
            } else {
                h_edges[c + 1]
            };
            let name = if rows == 1 {
                format!("c{:02}", c + 1)
            } else {
                format!("r{}c{:02}", r + 1, c + 1)
            };
            out.push(MatrixSegment {
                name,
                h_deg: [h_edges[c], right],
                v_deg: [v_edges[r + 1], top],
            });
        }
    }
    Ok(out)
}

/// IES keywords of the module's file (fixed text: the file is the same for every layout).
pub fn matrix_keywords() -> Vec<(String, String)> {
    [
        ("TEST", "synthetic: closed-form model, not a measurement"),
        ("TESTLAB", "none (nightdrive photometry::synth::matrix)"),
        ("ISSUEDATE", "2026-12-18"),
        ("MANUFAC", "nightdrive (synthetic)"),
        ("LUMCAT", "nightdrive-synth-matrix-high-beam"),
        (
            "LUMINAIRE",
            "matrix high-beam module fully on: the synthetic driving beam over H +-30 deg, V +-10 deg",
        ),
        (
            "OTHER",
            "Type A (automotive H-V: H plan-view positive right, V elevation positive up); absolute \
             candela; the segments are H-V windows of this file, listed in the module's .toml; \
             model in crates/photometry/src/synth/matrix.rs",
        ),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_follow_the_asinh_spacing_symmetrically() {
        let e = column_edges_deg(28);
        assert_eq!(e.len(), 29);
        assert_eq!((e[0], e[14], e[28]), (-30.0, 0.0, 30.0));
        for k in 0..=28 {
            assert_eq!(e[k], -e[28 - k], "edge {k}");
        }
        // Width on V-V: H0 · sinh(u_max / 14) with u_max = asinh(6).
        let centre = 5.0 * (6f64.asinh() / 14.0).sinh();
        assert!((e[15] - centre).abs() <= 5e-4, "{} vs {centre}", e[15]);
        let widths: Vec<f64> = e.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(widths[14] < widths[20] && widths[20] < widths[27]);
    }

    #[test]
    fn windows_tile_the_field_once() {
        for (n, rows) in [(24, 1), (84, 3), (40, 2)] {
            let s = matrix_segments(n, rows).unwrap();
            assert_eq!(s.len(), n);
            // Every point of a fine lattice over the file's closed range is in exactly one window.
            for i in 0..=120 {
                for j in 0..=40 {
                    let (h, v) = (-30.0 + 0.5 * i as f64, -10.0 + 0.5 * j as f64);
                    let inside = s
                        .iter()
                        .filter(|w| {
                            h >= w.h_deg[0] && h < w.h_deg[1] && v >= w.v_deg[0] && v < w.v_deg[1]
                        })
                        .count();
                    assert_eq!(inside, 1, "{n} segments: H {h} V {v}");
                }
            }
        }
        assert_eq!(matrix_segments(84, 3).unwrap()[0].name, "r1c01");
        assert_eq!(matrix_segments(24, 1).unwrap()[23].name, "c24");
        assert!(matrix_segments(85, 3).is_err());
        assert!(matrix_segments(4, 1).is_err());
        assert!(matrix_segments(84, 4).is_err());
    }
}
