//! `nightdrive.check`: a lamp file (or a left + right pair) against a regulation's test table,
//! as `nightdrive check --json` reports it (the same `analysis::check::CheckReport`, serialised
//! by the same serde derive).

use std::path::PathBuf;

use analysis::check::{AimMode, run_check_aimed_by};
use analysis::regulation;
use analysis::source::HvSource;
use pyo3::prelude::*;

use crate::{NightdriveError, py_err};

/// `aim` as the CLI's `--aim` names it ("as-is" is "as-installed").
pub fn aim_mode(aim: &str) -> PyResult<AimMode> {
    match aim {
        "as-is" | "as-installed" => Ok(AimMode::AsIs),
        "regulation" => Ok(AimMode::Regulation),
        other => Err(NightdriveError::new_err(format!(
            "aim: expected \"as-is\", \"as-installed\" or \"regulation\", found {other:?}"
        ))),
    }
}

/// The JSON of `nightdrive check LAMP [LAMP2] --regulation NAME --json`, with `aim` "as-is"
/// (also "as-installed") or "regulation", `lht` for a left-hand-traffic lamp, `conditions` the
/// table's stated conditions and `aim_from` the lamp files whose aim is kept.
#[pyfunction]
#[pyo3(signature = (lamps, regulation, aim, lht, conditions, aim_from))]
pub fn check_json(
    py: Python<'_>,
    lamps: Vec<PathBuf>,
    regulation: &str,
    aim: &str,
    lht: bool,
    conditions: Vec<String>,
    aim_from: Vec<PathBuf>,
) -> PyResult<String> {
    if lamps.is_empty() || lamps.len() > 2 {
        return Err(NightdriveError::new_err(format!(
            "expected one lamp file or a left/right pair, found {}",
            lamps.len()
        )));
    }
    let mode = aim_mode(aim)?;
    if !aim_from.is_empty() && (mode != AimMode::Regulation || aim_from.len() != lamps.len()) {
        return Err(NightdriveError::new_err(
            "aim_from needs aim=\"regulation\" and one lamp file per lamp checked",
        ));
    }
    py.detach(|| {
        let mut reg = regulation::lookup(regulation)
            .and_then(|r| r.with_conditions(conditions.as_slice()))
            .map_err(py_err)?;
        if lht {
            reg = reg.mirrored_for_lht();
        }
        let load = |paths: &[PathBuf]| -> PyResult<Vec<photometry::sample::Sampler>> {
            paths
                .iter()
                .map(|p| {
                    photometry::load_file(p)
                        .map(|l| l.distribution.sampler())
                        .map_err(py_err)
                })
                .collect()
        };
        let samplers = load(&lamps)?;
        let aim_samplers = load(&aim_from)?;
        let refs: Vec<&dyn HvSource> = samplers.iter().map(|s| s as &dyn HvSource).collect();
        let aim_refs: Vec<&dyn HvSource> =
            aim_samplers.iter().map(|s| s as &dyn HvSource).collect();
        let report = run_check_aimed_by(&reg, &refs, mode, &aim_refs);
        serde_json::to_string(&report).map_err(py_err)
    })
}

/// "passing" or "driving": the beam a regulation's table is for.
#[pyfunction]
pub fn regulation_beam(regulation: &str) -> PyResult<&'static str> {
    let reg = regulation::lookup(regulation).map_err(py_err)?;
    Ok(match reg.beam {
        regulation::Beam::Passing => "passing",
        regulation::Beam::Driving => "driving",
    })
}
