//! `nightdrive synth KIND -o FILE.ies [--lht]`: write a synthetic automotive lamp;
//! `nightdrive synth matrix [--segments N] [--rows R] -o MODULE.toml`: a matrix high-beam module.
//!
//! KIND is `low-beam`, `high-beam` or `fog` (models in `photometry::synth`); the file is IES
//! LM-63-2019, Type A (automotive H-V), absolute candela. `--lht` mirrors H for left-hand traffic.
//! `matrix` writes the module description MODULE.toml (docs/scene-format.md, adaptive lamps) and
//! beside it the module's photometry, MODULE.ies (model in `photometry::synth::matrix`).
//! The bundled `examples/lamps/{low-beam,low-beam-lht,high-beam,fog}.ies` and
//! `examples/lamps/matrix-84.{toml,ies}` are this command's output.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use photometry::synth::Kind;
use photometry::synth::matrix;

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum KindArg {
    LowBeam,
    HighBeam,
    Fog,
    /// A matrix (segmented) high-beam module: MODULE.toml and MODULE.ies
    Matrix,
}

impl KindArg {
    /// The single-file lamp, None for `matrix`.
    fn lamp(self) -> Option<Kind> {
        match self {
            KindArg::LowBeam => Some(Kind::LowBeam),
            KindArg::HighBeam => Some(Kind::HighBeam),
            KindArg::Fog => Some(Kind::Fog),
            KindArg::Matrix => None,
        }
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// Which lamp
    #[arg(value_enum)]
    pub kind: KindArg,
    /// Output IES file (matrix: the module's .toml; its .ies is written beside it)
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: PathBuf,
    /// Mirror for left-hand traffic (H -> -H)
    #[arg(long)]
    pub lht: bool,
    /// matrix: number of segments, 8 to 256 [default: 84]
    #[arg(long, value_name = "N")]
    pub segments: Option<usize>,
    /// matrix: rows of segments, 1 to 3 [default: 3 for 48 or more segments divisible by 3, else 1]
    #[arg(long, value_name = "R")]
    pub rows: Option<usize>,
}

/// Default segments of `synth matrix`.
pub const DEFAULT_SEGMENTS: usize = 84;

/// The module description `nightdrive synth matrix` writes for `segments` in `rows`, naming its
/// photometry file `ies_name` (beside it).
pub fn matrix_module_text(segments: usize, rows: usize, ies_name: &str) -> Result<String, String> {
    let windows = matrix::matrix_segments(segments, rows)?;
    let columns = segments / rows;
    let mut out = format!(
        "# Synthetic {segments}-segment matrix high-beam module ({rows} × {columns}), written by\n\
         # `nightdrive synth matrix --segments {segments} --rows {rows}`; model and layout in\n\
         # crates/photometry/src/synth/matrix.rs. Each segment is an H-V window (degrees, from ≤ H <\n\
         # to) of the one file; the windows tile it, so the module fully on is that file.\n\n\
         [adaptive]\n\
         kind = \"segmented\"\n\
         description = \"synthetic {segments}-segment matrix high beam, {rows} × {columns}\"\n\
         file = {ies_name:?}\n"
    );
    for w in windows {
        out.push_str(&format!(
            "\n[[segment]]\nname = {:?}\nh_deg = [{:?}, {:?}]\nv_deg = [{:?}, {:?}]\n",
            w.name, w.h_deg[0], w.h_deg[1], w.v_deg[0], w.v_deg[1]
        ));
    }
    Ok(out)
}

/// The exact text of the module's photometry file.
pub fn matrix_ies_text() -> String {
    photometry::ies::write_lm63_2019(&matrix::matrix_beam(), &matrix::matrix_keywords())
}

fn run_matrix(args: &Args) -> anyhow::Result<ExitCode> {
    if args.lht {
        bail!("--lht: the matrix module is symmetric about V-V (nothing to mirror)");
    }
    if args
        .output
        .extension()
        .is_none_or(|e| !e.eq_ignore_ascii_case("toml"))
    {
        bail!(
            "{}: a matrix module is written as MODULE.toml (its photometry as MODULE.ies beside it)",
            args.output.display()
        );
    }
    let segments = args.segments.unwrap_or(DEFAULT_SEGMENTS);
    let rows = args.rows.unwrap_or_else(|| matrix::default_rows(segments));
    let ies_path = args.output.with_extension("ies");
    let ies_name = ies_path
        .file_name()
        .and_then(|n| n.to_str())
        .context("the output's file name is not UTF-8")?
        .to_string();
    let toml = matrix_module_text(segments, rows, &ies_name).map_err(anyhow::Error::msg)?;
    let ies = matrix_ies_text();
    crate::cmd::util::write_outputs(
        &[
            (args.output.as_path(), toml.as_bytes()),
            (ies_path.as_path(), ies.as_bytes()),
        ],
        &[],
    )?;
    let d = matrix::matrix_beam();
    eprintln!(
        "wrote {} and {} ({segments} segments in {rows} rows, {} x {} angles, {:.0} lm, peak {:.0} cd)",
        args.output.display(),
        ies_path.display(),
        d.horizontal_deg.len(),
        d.vertical_deg.len(),
        d.flux_lm(),
        d.peak().candela
    );
    Ok(ExitCode::SUCCESS)
}

/// The exact text `nightdrive synth` writes for `kind`.
pub fn synth_text(kind: Kind, lht: bool) -> String {
    photometry::ies::write_lm63_2019(&kind.build(lht), &kind.keywords(lht))
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Some(kind) = args.kind.lamp() else {
        return run_matrix(&args);
    };
    if args.segments.is_some() || args.rows.is_some() {
        bail!("--segments and --rows are for `synth matrix`");
    }
    let text = synth_text(kind, args.lht);
    crate::cmd::util::write_outputs(&[(&args.output, text.as_bytes())], &[])?;
    let d = kind.build(args.lht);
    eprintln!(
        "wrote {} ({}{}, {} x {} angles, {:.0} lm, peak {:.0} cd)",
        args.output.display(),
        kind.name(),
        if args.lht { ", left-hand traffic" } else { "" },
        d.horizontal_deg.len(),
        d.vertical_deg.len(),
        d.flux_lm(),
        d.peak().candela
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bundled lamps are exactly this command's output (byte for byte), so `examples/lamps`
    /// is reproducible with `nightdrive synth`.
    #[test]
    fn bundled_lamps_are_synth_output() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/lamps");
        for (name, kind, lht) in [
            ("low-beam.ies", Kind::LowBeam, false),
            ("low-beam-lht.ies", Kind::LowBeam, true),
            ("high-beam.ies", Kind::HighBeam, false),
            ("fog.ies", Kind::Fog, false),
        ] {
            let shipped = std::fs::read_to_string(dir.join(name)).unwrap();
            assert!(
                shipped == synth_text(kind, lht),
                "{name} differs from `nightdrive synth {}{}`: regenerate it",
                kind.name(),
                if lht { " --lht" } else { "" }
            );
        }
        let toml = std::fs::read_to_string(dir.join("matrix-84.toml")).unwrap();
        assert!(
            toml == matrix_module_text(84, 3, "matrix-84.ies").unwrap(),
            "matrix-84.toml differs from `nightdrive synth matrix --segments 84 -o \
             examples/lamps/matrix-84.toml`: regenerate it"
        );
        let ies = std::fs::read_to_string(dir.join("matrix-84.ies")).unwrap();
        assert!(
            ies == matrix_ies_text(),
            "matrix-84.ies differs from `nightdrive synth matrix`: regenerate it"
        );
    }
}
