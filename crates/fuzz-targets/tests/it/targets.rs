//! One fuzz run, one regression replay and one seed check per target. The default budget keeps
//! the whole binary to a few seconds on two cores; `NIGHTDRIVE_FUZZ_ITERATIONS`,
//! `NIGHTDRIVE_FUZZ_SECONDS` and `NIGHTDRIVE_FUZZ_SEED` make longer or different runs.

use fuzz_targets::driver::{self, Budget};
use fuzz_targets::{Target, regressions};

/// Seconds any one target's run may take by default, whatever its input count.
const SECONDS: f64 = 5.0;

fn target(name: &str) -> &'static Target {
    fuzz_targets::target(name).unwrap_or_else(|| panic!("no target {name}"))
}

fn fuzz(name: &str, inputs: u64) {
    assert!(
        fuzz_targets::alloc::installed(),
        "the counting allocator is not installed"
    );
    let budget = Budget {
        known_panics: crate::known::panics(name),
        ..Budget::from_env(inputs, SECONDS)
    };
    let report = driver::fuzz(target(name), &budget).unwrap_or_else(|f| panic!("{f}"));
    eprintln!("{report}");
    assert!(report.inputs > report.seeds as u64, "{report}");
}

fn replay(name: &str) {
    let (files, _known) = regressions::files(name);
    let n = driver::replay(target(name), &files, &Budget::from_env(0, SECONDS))
        .unwrap_or_else(|f| panic!("{f}"));
    eprintln!("replay {name}: {n} saved inputs");
}

/// The seeds must reach the reader's end (a seed it refuses starts every mutation shallow).
fn seeds_are_accepted(name: &str) {
    let t = target(name);
    let seeds = (t.seeds)();
    assert!(!seeds.is_empty(), "{name}: no seeds");
    for (i, s) in seeds.iter().enumerate() {
        if let Err(e) = (t.parse)(s) {
            panic!(
                "{name}: seed {i} is refused: {e}\n{}",
                String::from_utf8_lossy(&s[..s.len().min(400)])
            );
        }
    }
}

macro_rules! target_tests {
    ($($name:ident: $inputs:expr,)*) => {
        mod fuzz { $( #[test] fn $name() { super::fuzz(stringify!($name), $inputs) } )* }
        mod replay { $( #[test] fn $name() { super::replay(stringify!($name)) } )* }
        mod seeds { $( #[test] fn $name() { super::seeds_are_accepted(stringify!($name)) } )* }
        #[test]
        fn every_target_is_tested() {
            let tested = [$(stringify!($name)),*];
            for t in fuzz_targets::TARGETS {
                assert!(tested.contains(&t.name), "{} has no tests", t.name);
            }
        }
    };
}

// Inputs per run by default (seeds included), sized so that the whole binary takes seconds (the
// commit that set them says what they measured).
target_tests! {
    ies: 20000,
    ldt: 6000,
    scene: 600,
    gltf: 1500,
    opendrive: 4000,
    trajectory: 20000,
    recording: 50000,
    protocol_binary: 50000,
    protocol_json: 40000,
    osi: 20000,
}
