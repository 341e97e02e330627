//! Hostile numbers in every numeric option of every command: not a number, infinities, negative
//! zero, the extreme and a subnormal double, integers past 16, 32 and 64 bits, nothing at all,
//! the wrong count of comma-separated values, and image sizes past any GPU. Each run must end
//! within [`TIMEOUT`] with exit 0, 1 or 2 and no panic message: never 70 (a panic), a signal
//! (such as an abort at the [`MEMORY_KIB`] address-space limit) or a hang. The runs see no GPU
//! and no display, so a value that is accepted cannot start long rendering, and every other
//! option keeps the work small.

use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use sim_link::protocol::{FrameAck, Header, Message, decode_datagram, encode};

/// Longest a run may take: far more than any of these small runs needs.
const TIMEOUT: Duration = Duration::from_secs(20);
/// Address space of a run (KiB), so that a runaway allocation aborts instead of filling memory.
const MEMORY_KIB: u64 = 4 << 20;

const FLOATS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-0",
    "1e308",
    "-1e308",
    "1e-320",
    "18446744073709551616",
    "",
];
const INTEGERS: &[&str] = &[
    "nan",
    "inf",
    "-0",
    "-1",
    "0",
    "1e308",
    "65535",
    "65536",
    "4294967295",
    "4294967296",
    "18446744073709551615",
    "18446744073709551616",
    "",
];
const SIZES: &[&str] = &[
    "0x0",
    "1x0",
    "16385x16385",
    "16384x4294967296",
    "4294967296x1",
    "18446744073709551616x1",
    "nanxnan",
    "infx1",
    "-0x-0",
    "1e308x1",
    "1,2",
    "x",
    "",
];
/// Command lines that fail today, each with its issue (listed in
/// `crates/fuzz-targets/regressions/KNOWN.md`): a case holding every argument of an entry is left
/// out of the main run and run by [`known_failures`], an ignored test.
const KNOWN: &[&[&str]] = &[];
const LAMP: &str = "examples/lamps/low-beam.ies";
const SCENE: &str = "examples/scenes/test-plane.toml";
/// `serve` needs a vehicle to drive.
const DRIVEN_SCENE: &str = "examples/scenes/country-road.toml";

/// `base` with each hostile float in turn at one position (the position moving on each time),
/// then with one value too few and one too many, comma-separated.
fn lists(base: &[&str]) -> Vec<String> {
    let mut out: Vec<String> = FLOATS
        .iter()
        .enumerate()
        .map(|(i, h)| {
            let mut v = base.to_vec();
            v[i % base.len()] = h;
            v.join(",")
        })
        .collect();
    out.push(base[..base.len() - 1].join(","));
    out.push([base, &["1"]].concat().join(","));
    out
}

/// `--plane "ox,oy,oz;ux,uy,uz;vx,vy,vz;nu,nv"` with a hostile number at each place in turn,
/// hostile node counts, and the wrong number of groups.
fn planes() -> Vec<String> {
    let plane = ["0", "-5", "0", "20", "0", "0", "0", "10", "0", "3", "3"];
    let mut out: Vec<String> = FLOATS
        .iter()
        .chain(INTEGERS)
        .enumerate()
        .map(|(k, h)| {
            let mut v = plane;
            v[k % plane.len()] = h;
            format!(
                "{};{};{};{}",
                v[..3].join(","),
                v[3..6].join(","),
                v[6..9].join(","),
                v[9..].join(",")
            )
        })
        .collect();
    out.extend(
        INTEGERS
            .iter()
            .map(|h| format!("0,-5,0;20,0,0;0,10,0;{h},{h}")),
    );
    out.extend(args(&["0,0,0;1,0,0;0,1,0", "0,0,0;1,0,0;0,1,0;2,2;1", ""]));
    out
}

fn args(parts: &[&str]) -> Vec<String> {
    parts.iter().map(|s| s.to_string()).collect()
}

/// A command with options that keep its work small, and the hostile values of each numeric
/// option; one command line per value, the option's default replaced (or added).
struct Cases<'a> {
    head: Vec<&'a str>,
    defaults: Vec<(&'a str, &'a str)>,
    hostile: Vec<(&'a str, Vec<String>)>,
}

impl Cases<'_> {
    fn lines(&self) -> Vec<Vec<String>> {
        let mut out = Vec::new();
        for (opt, values) in &self.hostile {
            for v in values {
                let mut line = args(&self.head);
                for (o, d) in &self.defaults {
                    if o != opt {
                        line.extend(args(&[o, d]));
                    }
                }
                line.extend(args(&[opt, v]));
                out.push(line);
            }
        }
        out
    }
}

/// Every numeric option with every hostile value; `traj` is a two-row trajectory, `to` the
/// address of [`ack_every_request`]. `OUT` stands for a folder of the run's own.
fn cases(traj: &str, to: &str) -> Vec<Vec<String>> {
    let (f, i, s) = (args(FLOATS), args(INTEGERS), args(SIZES));
    let ports: Vec<String> = INTEGERS.iter().map(|p| format!("127.0.0.1:{p}")).collect();
    let small_screen = [("--extent", "-10,10,-5,5"), ("--step", "1")];
    let small_road = [("--extent", "0,20,-5,5"), ("--step", "1")];
    let small_plot = [("--extent", "-30,30,-10,10"), ("--step", "1")];
    // The probe stand-in for a third of a second, on a port of its own.
    let serve = |extra: &[&'static str]| {
        [
            &[
                "serve",
                DRIVEN_SCENE,
                "--headless",
                "--renderer",
                "probe",
                "--quiet",
            ],
            extra,
        ]
        .concat()
    };
    let serving = [("--listen", "127.0.0.1:0"), ("--duration-s", "0.3")];
    let commands = [
        Cases {
            head: vec!["sample", LAMP],
            defaults: vec![],
            hostile: vec![("--at", lists(&["0", "0"]))],
        },
        Cases {
            head: vec!["lux", LAMP],
            defaults: vec![
                ("--lamp-pos", "0,0,0.65"),
                ("--lamp-rot", "0,1,0"),
                ("--at", "10,0,0"),
                ("--normal", "0,0,1"),
            ],
            hostile: vec![
                ("--lamp-pos", lists(&["0", "0", "0.65"])),
                ("--lamp-rot", lists(&["0", "1", "0"])),
                ("--at", lists(&["10", "0", "0"])),
                ("--normal", lists(&["0", "0", "1"])),
            ],
        },
        Cases {
            head: vec!["synth", "matrix", "-o", "OUT/m.toml"],
            defaults: vec![],
            hostile: vec![("--segments", i.clone()), ("--rows", i.clone())],
        },
        Cases {
            head: vec!["color"],
            defaults: vec![],
            hostile: vec![("--cct", f.clone()), ("--xy", lists(&["0.31", "0.33"]))],
        },
        // The CPU renderer at 16 × 9.
        Cases {
            head: vec!["render", SCENE, "--backend", "cpu", "-o", "OUT/r.png"],
            defaults: vec![("--width", "16"), ("--height", "9")],
            hostile: vec![
                ("--width", i.clone()),
                ("--height", i.clone()),
                ("--range", lists(&["0", "10"])),
            ],
        },
        Cases {
            head: vec![
                "render",
                "examples/scenes/adb-oncoming.toml",
                "--backend",
                "cpu",
                "--adb",
                "-o",
                "OUT/a.png",
            ],
            defaults: vec![("--width", "16"), ("--height", "9")],
            hostile: vec![("--adb-speed-kmh", f.clone())],
        },
        Cases {
            head: vec!["grid", SCENE],
            defaults: vec![],
            hostile: vec![("--plane", planes())],
        },
        Cases {
            head: vec!["screen", LAMP, "-o", "OUT/s.png", "--quantity", "lx"],
            defaults: small_screen.to_vec(),
            hostile: vec![
                ("--distance", f.clone()),
                ("--step", f.clone()),
                ("--extent", lists(&["-10", "10", "-5", "5"])),
                ("--levels", lists(&["1", "10", "100"])),
            ],
        },
        Cases {
            head: vec!["isolux", LAMP, "-o", "OUT/i.png"],
            defaults: small_road.to_vec(),
            hostile: vec![
                ("--mount-height", f.clone()),
                ("--lateral", f.clone()),
                ("--track", f.clone()),
                ("--pitch", f.clone()),
                ("--step", f.clone()),
                ("--height", f.clone()),
                ("--extent", lists(&["0", "20", "-5", "5"])),
                ("--levels", lists(&["1", "3"])),
                ("--lanes", lists(&["-1.75", "1.75"])),
            ],
        },
        Cases {
            head: vec!["plot", LAMP, "-o", "OUT/p.png"],
            defaults: small_plot.to_vec(),
            hostile: vec![
                ("--step", f.clone()),
                ("--extent", lists(&["-30", "30", "-10", "10"])),
            ],
        },
        // bench and view need a GPU, which the runs do not see: their numbers are checked
        // first, or the command stops at the missing adapter.
        Cases {
            head: vec!["bench"],
            defaults: vec![
                ("--frames", "100"),
                ("--warmup", "0"),
                ("--size", "16x16"),
                ("--lamps", "1"),
                ("--profiles", "1"),
            ],
            hostile: vec![
                ("--frames", i.clone()),
                ("--warmup", i.clone()),
                ("--lamps", i.clone()),
                ("--lamps", lists(&["1", "2"])),
                ("--profiles", i.clone()),
                ("--size", s.clone()),
                ("--shadow-cluster-m", f.clone()),
            ],
        },
        Cases {
            head: vec!["view", SCENE, "--offscreen", "--screenshot", "OUT/v.png"],
            defaults: vec![("--frames", "1"), ("--size", "16x16")],
            hostile: vec![("--frames", i.clone()), ("--size", s.clone())],
        },
        Cases {
            head: serve(&[]),
            defaults: serving.to_vec(),
            hostile: vec![
                ("--fps", f.clone()),
                ("--stale-ms", i.clone()),
                ("--size", s.clone()),
                ("--max-frames", i.clone()),
                ("--duration-s", f.clone()),
                ("--listen", ports.clone()),
            ],
        },
        Cases {
            head: serve(&["--adb"]),
            defaults: serving.to_vec(),
            hostile: vec![("--adb-speed-kmh", f.clone())],
        },
        Cases {
            head: serve(&["--record", "OUT/rec.ndrec"]),
            defaults: serving.to_vec(),
            hostile: vec![("--record-max-mb", f.clone())],
        },
        Cases {
            head: serve(&["--walls", "examples/cave/single-screen.toml"]),
            defaults: serving.to_vec(),
            hostile: vec![("--wall-scale", f.clone())],
        },
        // To a socket that acknowledges every frame request.
        Cases {
            head: vec!["drive-replay", traj],
            defaults: vec![("--to", to)],
            hostile: vec![
                ("--speed", f.clone()),
                ("--lamps", i.clone()),
                ("--to", ports),
            ],
        },
        Cases {
            head: vec!["drive-replay", traj, "--lockstep"],
            defaults: vec![("--to", to)],
            hostile: vec![("--ack-timeout-ms", i)],
        },
    ];
    commands.iter().flat_map(Cases::lines).collect()
}

/// Answers every frame request that reaches `socket` with an ack, so `--lockstep` never waits.
fn ack_every_request(socket: UdpSocket) {
    let mut buf = [0u8; 2048];
    while let Ok((n, from)) = socket.recv_from(&mut buf) {
        if let Ok(p) = decode_datagram(&buf[..n])
            && let Message::FrameRequest(r) = p.message
        {
            let ack = Message::FrameAck(FrameAck {
                request_id: r.request_id,
                applied_count: 0,
                frame_index: 0,
                checksum: 0,
                latency_us: 0,
                dropped_count: 0,
            });
            if let Ok(bytes) = encode(&Header::default(), &ack) {
                let _ = socket.send_to(&bytes, from);
            }
        }
    }
}

/// Runs `nightdrive ARGS...` under the limits; Err says what went wrong.
fn run(args: &[String]) -> Result<(), String> {
    run_with(env!("CARGO_BIN_EXE_nightdrive"), args, TIMEOUT)
}

fn run_with(program: &str, args: &[String], timeout: Duration) -> Result<(), String> {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB} && exec \"$0\" \"$@\""))
        .arg(program)
        .args(args)
        .current_dir(crate::root())
        // No GPU adapter and no display: nothing accepted can render for long.
        .env("VK_ICD_FILENAMES", "/nonexistent/nightdrive-no-gpu.json")
        .env("VK_DRIVER_FILES", "/nonexistent/nightdrive-no-gpu.json")
        .env_remove("WGPU_BACKEND")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start: {e}"))?;
    let mut pipe = child.stderr.take().ok_or("no stderr")?;
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut pipe, &mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!(
                "still running after {:.1} s",
                timeout.as_secs_f64()
            ));
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let err = reader.join().unwrap_or_default();
    let tail: String = err.lines().take(3).collect::<Vec<_>>().join(" | ");
    // An option named twice, or one the command does not have, is a mistake of the table above:
    // clap refuses the line before the value is looked at.
    if err.contains("cannot be used multiple times") || err.contains("unexpected argument '--") {
        return Err(format!("the command line itself is wrong: {tail}"));
    }
    match status.code() {
        Some(0..=2) if !err.contains("panicked") && !err.contains("internal error") => Ok(()),
        Some(code) => Err(format!("exit {code}: {tail}")),
        None => Err(format!(
            "killed by a signal ({status}; an abort is memory past {} GiB): {tail}",
            MEMORY_KIB >> 20
        )),
    }
}

fn is_known(case: &[String]) -> bool {
    KNOWN
        .iter()
        .any(|k| k.iter().all(|part| case.iter().any(|a| a == part)))
}

#[test]
fn hostile_numbers_in_every_option_end_cleanly() {
    run_all(|case| !is_known(case));
}

#[test]
#[ignore = "runs the cases of KNOWN, which lists none today"]
fn known_failures() {
    run_all(is_known);
}

/// Runs the [`cases`] that `pick` keeps, on a few threads; fails listing every run that failed.
fn run_all(pick: impl Fn(&[String]) -> bool) {
    let dir = tempfile::tempdir().unwrap();
    let traj = dir.path().join("two-rows.csv");
    std::fs::write(&traj, "t_s,x_m,y_m,yaw_deg\n0,0,0,0\n0.001,0.01,0,0\n").unwrap();
    let sink = UdpSocket::bind("127.0.0.1:0").unwrap();
    let to = sink.local_addr().unwrap().to_string();
    std::thread::spawn(move || ack_every_request(sink));
    let all: Vec<Vec<String>> = cases(traj.to_str().unwrap(), &to)
        .into_iter()
        .filter(|c| pick(c))
        .collect();
    assert!(!all.is_empty());
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let start = Instant::now();
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get().min(4));
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = all.get(k) else { break };
                    let out = dir.path().join(format!("case-{k}"));
                    let out = out.to_str().unwrap();
                    let case: Vec<String> = case.iter().map(|a| a.replace("OUT", out)).collect();
                    if let Err(e) = run(&case) {
                        failures
                            .lock()
                            .unwrap()
                            .push(format!("nightdrive {}: {e}", quoted(&case)));
                    }
                }
            });
        }
    });
    eprintln!(
        "{} command lines in {:.1} s",
        all.len(),
        start.elapsed().as_secs_f64()
    );
    let failures = failures.into_inner().unwrap();
    assert!(
        failures.is_empty(),
        "{} of {} runs failed:\n{}",
        failures.len(),
        all.len(),
        failures.join("\n")
    );
}

fn quoted(args: &[String]) -> String {
    args.iter()
        .map(|a| {
            if a.is_empty() || a.contains([' ', ';', ',']) {
                format!("'{a}'")
            } else {
                a.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The runner tells a clean refusal from a panic, an exit code of its own, a signal and a hang.
#[test]
fn the_runner_sees_what_it_must() {
    assert_eq!(run(&args(&["color", "--cct", "nan"])), Ok(()));
    let sh = |script: &str, timeout_ms| {
        run_with(
            "sh",
            &args(&["-c", script]),
            Duration::from_millis(timeout_ms),
        )
    };
    assert_eq!(sh("exit 1", 5000), Ok(()));
    let e = sh("exit 70", 5000).unwrap_err();
    assert!(e.starts_with("exit 70"), "{e}");
    let e = sh(
        "echo \"thread 'main' panicked at x.rs:1:1\" >&2; exit 2",
        5000,
    )
    .unwrap_err();
    assert!(e.contains("panicked"), "{e}");
    let e = sh("kill -ABRT $$", 5000).unwrap_err();
    assert!(e.starts_with("killed by a signal"), "{e}");
    let e = sh("sleep 5", 200).unwrap_err();
    assert!(e.starts_with("still running after 0.2 s"), "{e}");
}
