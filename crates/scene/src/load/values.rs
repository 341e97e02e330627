//! A check of every value of a scene file before it is read into the format's types: numbers are
//! finite and within ±[`MAX_ABS`], and the fixed-length arrays (positions, colours, image sizes)
//! have exactly their length. Each problem is an error at the value's own line and column (serde
//! would truncate a longer array and let NaN through to the first check that looks, often far
//! from the value).

use toml::de::{DeTable, DeValue};

use crate::error::{Location, SceneError};

/// Largest magnitude of any number in a scene file (beyond any coordinate, luminance, flux or
/// temperature a scene has; larger values are mistakes and overflow later arithmetic).
pub const MAX_ABS: f64 = 1e12;

/// Arrays of a fixed length, by key (`object.size_m` has 1 to 3 elements by kind; the loader
/// checks the count each kind needs).
fn expected_len(path: &[String], key: &str) -> Option<(usize, usize)> {
    let in_object = path.first().is_some_and(|t| t == "object");
    match key {
        "size_m" if in_object => Some((1, 3)),
        "position_m" | "look_at_m" | "origin_m" | "offset_m" | "eye_m" | "rotate_deg"
        | "face_toward_m" | "tint_rgb" | "emission_rgb" | "size_m" => Some((3, 3)),
        "xy" | "image" | "h_deg" | "v_deg" | "pixels" => Some((2, 2)),
        _ => None,
    }
}

/// Checks every value of `text` (file `path`); a TOML syntax error is left to the full parse.
pub(crate) fn check(text: &str, path: &std::path::Path) -> Result<(), SceneError> {
    let Ok(doc) = DeTable::parse(text) else {
        return Ok(());
    };
    let mut keys = Vec::new();
    check_table(doc.get_ref(), &mut keys, text, path)
}

fn check_table(
    table: &DeTable<'_>,
    keys: &mut Vec<String>,
    text: &str,
    path: &std::path::Path,
) -> Result<(), SceneError> {
    for (k, v) in table.iter() {
        keys.push(k.get_ref().to_string());
        check_value(v, keys, text, path)?;
        keys.pop();
    }
    Ok(())
}

fn check_value(
    v: &toml::Spanned<DeValue<'_>>,
    keys: &mut Vec<String>,
    text: &str,
    path: &std::path::Path,
) -> Result<(), SceneError> {
    let invalid = |message: String| SceneError::Invalid {
        at: Location::at_offset(path, text, v.span().start, Some(keys.join("."))),
        message,
        suggestion: None,
    };
    match v.get_ref() {
        DeValue::Float(f) => {
            let x: f64 = f.as_str().replace('_', "").parse().unwrap_or(f64::NAN);
            if !x.is_finite() {
                return Err(invalid(format!(
                    "expected a finite number, found {}",
                    f.as_str()
                )));
            }
            if x.abs() > MAX_ABS {
                return Err(invalid(format!(
                    "{} is beyond ±{MAX_ABS:e}, the largest number a scene file may hold",
                    f.as_str()
                )));
            }
        }
        DeValue::Integer(i) => {
            let x: f64 = i.as_str().replace('_', "").parse().unwrap_or(0.0);
            if x.abs() > MAX_ABS {
                return Err(invalid(format!(
                    "{} is beyond ±{MAX_ABS:e}, the largest number a scene file may hold",
                    i.as_str()
                )));
            }
        }
        DeValue::Array(items) => {
            let key = keys.last().cloned().unwrap_or_default();
            if let Some((lo, hi)) = expected_len(&keys[..keys.len() - 1], &key)
                && !(lo..=hi).contains(&items.len())
            {
                let want = if lo == hi {
                    format!("{lo}")
                } else {
                    format!("{lo} to {hi}")
                };
                return Err(invalid(format!(
                    "expected {want} numbers, found {}",
                    items.len()
                )));
            }
            for item in items.iter() {
                check_value(item, keys, text, path)?;
            }
        }
        DeValue::Table(t) => check_table(t, keys, text, path)?,
        _ => {}
    }
    Ok(())
}
