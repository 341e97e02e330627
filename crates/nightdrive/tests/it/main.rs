//! The `nightdrive` command line, run as a program: every subcommand's output and errors on the
//! bundled examples (no sockets, windows or browsers; those are the `system` binary's).

mod cli_adb;
mod cli_bench;
mod cli_check;
mod cli_gpu_startup;
mod cli_limits;
mod cli_numbers;
mod cli_photometry;
mod cli_plots;
mod cli_scene;

/// A file of the repository's `examples/` folder.
pub fn example(rel: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(rel)
}

/// The repository root (commands run there, so example paths are relative to it).
pub fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `nightdrive ARGS...` in the repository root: (exit code, stdout, stderr).
pub fn nightdrive(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_nightdrive"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("run nightdrive");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
