//! One module per subcommand: its clap `Args` and its `run`.

pub mod adb_test;
pub mod bench;
pub mod check;
pub mod color;
pub mod convert;
pub mod drive_replay;
pub mod grid;
pub mod info;
pub mod isolux;
pub mod lux;
pub mod plot;
pub mod progress;
pub mod render;
pub mod report;
pub mod sample;
pub mod scene;
pub mod screen;
pub mod serve;
pub mod synth;
pub mod util;
pub mod validate;
pub mod view;
