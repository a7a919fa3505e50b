//! `popsynth demo` end to end, as a user runs it: the shipped demo spec (with fewer systems
//! and a shorter end time, to fit CI), two real local workers, the report in the output
//! directory. An interrupted demo (SIGINT to its process group, as Ctrl-C sends) resumes when
//! rerun and stores the same planets and collisions as an uninterrupted one.

use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use e2e::*;

const N: &str = "4";
const T_END: &str = "2e4";

fn demo(out: &Path) -> Command {
    let mut c = popsynth();
    c.args(["demo", "--n-systems", N, "--t-end", T_END, "--out"])
        .arg(out);
    c
}

fn db(out: &Path) -> String {
    format!("sqlite:{}", out.join("popsynth.db").display())
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// systems.csv without the run-time column (wall time differs between runs).
fn systems_without_wall_time(out: &Path) -> Vec<String> {
    let text = read(&out.join("systems.csv"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let w = header.iter().position(|c| *c == "wall_seconds").unwrap();
    text.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != w)
                .map(|(_, c)| c)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

#[test]
fn demo_forms_a_population_and_reports_it_and_resumes_after_an_interrupt() {
    let _g = serial();
    let full = scratch("demo-full");
    let t0 = Instant::now();
    let stdout = ok(&mut demo(&full));
    let uninterrupted = t0.elapsed();
    assert!(
        stdout.contains("4 systems × 10 embryos worked by 2 workers"),
        "{stdout}"
    );
    assert!(stdout.contains("surviving planets"), "{stdout}");
    for f in [
        "demo.toml",
        "popsynth.db",
        "mass_a.png",
        "collision_regimes.png",
        "collision_regimes.csv",
        "systems.csv",
        "planets.csv",
        "collisions.csv",
        "summary.csv",
        "worker-0.log",
        "worker-1.log",
    ] {
        assert!(full.join(f).is_file(), "{f} missing in {}", full.display());
    }
    let url = db(&full);
    assert_eq!(
        scalar(&url, "SELECT COUNT(*) FROM systems WHERE status = 'done'"),
        4
    );
    assert_eq!(
        scalar(
            &url,
            "SELECT COUNT(*) FROM systems WHERE t_end = 2e4 AND n_embryos = 10"
        ),
        4
    );
    // Every embryo has a planets row; the bodies still present (survived, close_in) are what
    // planets.csv lists.
    assert!(scalar(&url, "SELECT COUNT(*) FROM planets") >= 40);
    let survivors = scalar(
        &url,
        "SELECT COUNT(*) FROM planets WHERE fate IN ('survived', 'close_in')",
    );
    assert_eq!(
        read(&full.join("planets.csv")).lines().count() as i64,
        1 + survivors
    );
    assert_eq!(
        read(&full.join("collisions.csv")).lines().count() as i64,
        1 + scalar(&url, "SELECT COUNT(*) FROM collisions")
    );
    // The report command gives the same tables from the same database.
    let again = scratch("demo-report");
    let json = ok(popsynth()
        .args([
            "report",
            "--json",
            "--population",
            "demo",
            "--db",
            &url,
            "--out",
        ])
        .arg(&again));
    let v: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    assert_eq!(v["survivors"].as_i64(), Some(survivors));
    assert_eq!(v["systems"]["done"], 4);
    for f in [
        "planets.csv",
        "collisions.csv",
        "summary.csv",
        "collision_regimes.csv",
    ] {
        assert_eq!(read(&full.join(f)), read(&again.join(f)), "{f}");
    }

    // Interrupt a second demo once a system is done, then rerun it in the same directory.
    let cut = scratch("demo-cut");
    let mut child = demo(&cut)
        .process_group(0)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + uninterrupted * 3 + Duration::from_secs(60);
    let mut interrupted = false;
    while Instant::now() < deadline {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if cut.join("popsynth.db").exists() {
            // The file exists a moment before its schema is committed: a failed query is
            // "not yet", not an error.
            let out = run(popsynth().args([
                "query",
                "SELECT COUNT(*) AS n FROM jobs WHERE state = 'done'",
                "--db",
                &db(&cut),
                "--json",
            ]));
            let done = if out.status.success() {
                serde_json::from_slice::<serde_json::Value>(&out.stdout)
                    .ok()
                    .and_then(|v| v[0]["n"].as_i64())
                    .unwrap_or(0)
            } else {
                0
            };
            if done >= 1 {
                let pg = format!("-{}", child.id());
                let kill = |sig: &str| {
                    assert!(Command::new("kill")
                        .args([sig, "--", &pg])
                        .status()
                        .unwrap()
                        .success())
                };
                // Frozen first, so the work left now is the work the interrupt leaves: a
                // short job cannot finish between this look and the signal.
                kill("-STOP");
                let left = scalar(&db(&cut), "SELECT COUNT(*) FROM jobs WHERE state <> 'done'");
                kill("-INT");
                kill("-CONT");
                interrupted = left > 0;
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    assert!(
        interrupted,
        "the demo finished before it could be interrupted"
    );
    let _ = child.wait();
    // The workers checkpoint, release and exit on SIGINT; give them their time.
    std::thread::sleep(Duration::from_secs(3));
    let unfinished = scalar(&db(&cut), "SELECT COUNT(*) FROM jobs WHERE state <> 'done'");
    assert!(unfinished > 0, "the interrupt left work to resume");
    let stdout = ok(&mut demo(&cut));
    assert!(stdout.contains("already present"), "{stdout}");
    for f in ["planets.csv", "collisions.csv", "summary.csv"] {
        if f == "summary.csv" {
            // Compute time differs; every count is the same.
            let strip = |p: &Path| {
                read(p)
                    .lines()
                    .filter(|l| !l.starts_with("wall_seconds"))
                    .map(str::to_string)
                    .collect::<Vec<_>>()
            };
            assert_eq!(strip(&full.join(f)), strip(&cut.join(f)));
        } else {
            assert_eq!(read(&full.join(f)), read(&cut.join(f)), "{f}");
        }
    }
    assert_eq!(
        systems_without_wall_time(&full),
        systems_without_wall_time(&cut)
    );
}
