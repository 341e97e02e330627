//! System tests, one binary: what starts other programs or servers — Xvfb windows (`view`,
//! `serve --window`), headless Chromium (the HTML report), Python (the protocol client), UDP
//! servers on loopback and signals. Every skip goes through [`skip`], which fails instead under
//! `NIGHTDRIVE_REQUIRE_ALL=1` (set by `.ci/run`).

mod cli_report;
mod loopback;
mod osi_python;
mod python_client;
mod serve_signals;
mod serve_window_xvfb;
mod view_xvfb;
mod xvfb;

/// Whether every skip must fail instead: `.ci/run` sets `NIGHTDRIVE_REQUIRE_ALL=1` after installing
/// what the tests need (Xvfb, a software Vulkan driver, Chromium, Python, xdotool).
pub fn require_all() -> bool {
    std::env::var("NIGHTDRIVE_REQUIRE_ALL").as_deref() == Ok("1")
}

/// The one way a system test skips: a loud notice, or a failure under `NIGHTDRIVE_REQUIRE_ALL=1`.
pub fn skip(test: &str, why: &str) {
    if require_all() {
        panic!("NIGHTDRIVE_REQUIRE_ALL=1 but {test} cannot run: {why}");
    }
    eprintln!(
        "\n!!!!!!!! SKIPPING {test}: {why}.\n!!!!!!!! Install it (see .ci/run) and set \
         NIGHTDRIVE_REQUIRE_ALL=1 to make this a failure.\n"
    );
}

/// A file of the repository's `examples/` folder.
pub fn example(rel: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(rel)
}
