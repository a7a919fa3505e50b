//! Golden outputs: the bytes every shipped scene and a small population produce, so that a
//! change meant to keep results (a restructure, a speed-up that must be exact) is checked
//! against what the code gave before it.
//!
//! Compared, with wall-clock fields removed:
//! - `popsynth scene run FILE --json` of every scene in `deploy/scenes/` and `tests/scenes/`;
//! - the golden population (`tests/golden/population.toml`, 20 sampled systems) and a population
//!   of the `tests/scenes/` files, submitted to SQLite and worked by a real worker: the rows of
//!   `systems`, `bodies`, `events`, `planets`, `collisions` and `outputs`, and the CSV tables of
//!   `popsynth report`.
//!
//! The expected bytes live in `tests/golden/expected/`. A change that alters results on purpose
//! re-blesses them, and says why in its commit:
//!
//! ```sh
//! POPSYNTH_BLESS=1 cargo test --workspace --bins --test end_to_end golden -- --include-ignored
//! ```
//!
//! The two scenes that take minutes (the compact embryo ensemble, 1e4 yr, and the SPH impact)
//! are `#[ignore]`d in the default suite; `-- --include-ignored` runs them too.

use std::path::{Path, PathBuf};

use serde_json::Value;

use e2e::*;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn expected_dir() -> PathBuf {
    repo().join("tests/golden/expected")
}

fn blessing() -> bool {
    std::env::var("POPSYNTH_BLESS").is_ok_and(|v| v == "1")
}

/// Compare `actual` with the stored golden file `name`, or store it when blessing.
fn golden(name: &str, actual: &str) {
    let path = expected_dir().join(name);
    if blessing() {
        std::fs::create_dir_all(expected_dir()).unwrap();
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (bless with POPSYNTH_BLESS=1, see tests/tests/end_to_end/golden.rs)",
            path.display()
        )
    });
    if expected != actual {
        let line = expected
            .lines()
            .zip(actual.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| expected.lines().count().min(actual.lines().count()));
        panic!(
            "{name} differs from {} at line {}:\n  expected: {}\n  actual:   {}",
            path.display(),
            line + 1,
            expected.lines().nth(line).unwrap_or("<end>"),
            actual.lines().nth(line).unwrap_or("<end>")
        );
    }
}

/// `scene run --json` of `scene` (run in a scratch directory, so that files a scene writes
/// relative to the working directory land there), without its wall-clock fields and the paths
/// of the files written under `--out`.
fn scene_result(scene: &Path) -> String {
    let dir = scratch("golden-scene");
    let out = ok(popsynth()
        .current_dir(&dir)
        .args(["scene", "run"])
        .arg(scene)
        .args(["--json", "--out", "out"]));
    let mut v: Value = serde_json::from_str(out.trim()).unwrap();
    let obj = v.as_object_mut().unwrap();
    obj.remove("wall_seconds");
    obj.retain(|k, _| !k.ends_with("_file"));
    if let Some(stats) = obj.get_mut("stats").and_then(Value::as_object_mut) {
        // SPH run statistics: wall time and the rate derived from it.
        stats.remove("wall_s");
        stats.remove("particle_updates_per_s");
    }
    let _ = std::fs::remove_dir_all(&dir);
    format!("{}\n", serde_json::to_string(&v).unwrap())
}

fn scene_golden(dir: &str, stem: &str) {
    let file = repo().join(dir).join(format!("{stem}.toml"));
    golden(
        &format!("scene-{}-{stem}.json", dir.replace('/', "-")),
        &scene_result(&file),
    );
}

#[test]
fn scenes_fast() {
    let _g = shared();
    for (dir, stem) in [
        ("deploy/scenes", "disc"),
        ("deploy/scenes", "formation"),
        ("deploy/scenes", "outer-solar-system"),
        ("deploy/scenes", "planet"),
        ("tests/scenes", "crossing-embryos"),
        ("tests/scenes", "outer-solar-system"),
    ] {
        scene_golden(dir, stem);
    }
}

#[test]
#[ignore = "minutes: run with -- --include-ignored"]
fn scenes_slow() {
    let _g = shared();
    for (dir, stem) in [
        ("deploy/scenes", "compact-embryos"),
        ("deploy/scenes", "impact"),
        ("tests/scenes", "compact-embryos"),
    ] {
        scene_golden(dir, stem);
    }
}

/// Every scene file of `tests/scenes/` must be in one of the lists above, and so must every
/// one of `deploy/scenes/`: a new scene gets a golden file.
#[test]
fn every_shipped_scene_has_a_golden_file() {
    for dir in ["deploy/scenes", "tests/scenes"] {
        for e in std::fs::read_dir(repo().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                let stem = p.file_stem().unwrap().to_str().unwrap();
                let name = format!("scene-{}-{stem}.json", dir.replace('/', "-"));
                assert!(
                    blessing() || expected_dir().join(&name).is_file(),
                    "{} has no golden file {name}",
                    p.display()
                );
            }
        }
    }
}

/// The rows of a finished population, one JSON object per line, wall-clock columns removed.
fn population_rows(db: &str) -> String {
    let mut lines = Vec::new();
    for (table, order) in [
        ("systems", "idx"),
        ("bodies", "system_id, idx"),
        ("events", "system_id, idx"),
        ("planets", "system_id, idx"),
        ("collisions", "system_id, idx"),
        ("outputs", "system_id, name"),
    ] {
        lines.push(format!("# {table}"));
        for mut row in query(db, &format!("SELECT * FROM {table} ORDER BY {order}")) {
            let o = row.as_object_mut().unwrap();
            o.remove("wall_seconds");
            lines.push(row.to_string());
        }
    }
    lines.join("\n") + "\n"
}

/// A CSV table of the report with the named columns, and the rows whose first cell is one of
/// them (summary.csv is a quantity,value table), removed.
fn csv_without(path: &Path, drop: &[&str]) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let text: String = text
        .lines()
        .filter(|l| !drop.contains(&l.split(',').next().unwrap_or("")))
        .map(|l| format!("{l}\n"))
        .collect();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let keep: Vec<bool> = header.iter().map(|c| !drop.contains(c)).collect();
    text.lines()
        .map(|l| {
            l.split(',')
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(c, _)| c)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// Submit `spec`, work it with one real worker (two job slots) until the queue is empty, write
/// the report, and compare rows and tables with the golden files `population-NAME-*`.
fn population_golden(name: &str, dir: &Path, spec: &Path) {
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    ok(popsynth().arg("submit").arg(spec).args(["--db", &db]));
    let data = dir.join("data");
    let mut w = Worker::spawn(
        dir,
        &db,
        &[
            "--concurrency",
            "2",
            "--idle-exit",
            "1s",
            "--data-dir",
            data.to_str().unwrap(),
        ],
    );
    let code = w
        .wait_timeout(std::time::Duration::from_secs(1800))
        .expect("worker still running after 30 min");
    assert_eq!(code, Some(0), "worker: {}", w.log_text());
    assert_eq!(
        scalar(&db, "SELECT COUNT(*) FROM jobs WHERE state <> 'done'"),
        0,
        "unfinished jobs: {}",
        w.log_text()
    );
    golden(
        &format!("population-{name}-rows.jsonl"),
        &population_rows(&db),
    );
    let report = dir.join("report");
    ok(popsynth()
        .args(["report", "--db", &db, "--population", name, "--out"])
        .arg(&report));
    for table in [
        "systems",
        "planets",
        "collisions",
        "summary",
        "collision_regimes",
        "impacts",
    ] {
        let f = report.join(format!("{table}.csv"));
        if f.is_file() || !blessing() {
            golden(
                &format!("population-{name}-{table}.csv"),
                &csv_without(&f, &["wall_seconds"]),
            );
        }
    }
}

#[test]
fn sampled_population() {
    let _g = shared();
    let dir = scratch("golden-pop");
    population_golden("golden", &dir, &repo().join("tests/golden/population.toml"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scene_list_population() {
    let _g = shared();
    let dir = scratch("golden-scenes-pop");
    let scenes: Vec<String> = ["crossing-embryos", "outer-solar-system"]
        .iter()
        .map(|s| std::fs::read_to_string(repo().join(format!("tests/scenes/{s}.toml"))).unwrap())
        .collect();
    let spec = write_population(&dir, "golden-scenes", &scenes);
    population_golden("golden-scenes", &dir, &spec);
    let _ = std::fs::remove_dir_all(&dir);
}
