//! `popsynth report` and the README's results SQL, as real processes against a SQLite
//! database migrated by `jobs::Store::open` and filled by SQL inserts.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use jobs::{OpenMode, Store};
use serde_json::Value;

fn popsynth() -> Command {
    Command::new(env!("CARGO_BIN_EXE_popsynth"))
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("popsynth-report-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(out: &Output) -> &Output {
    assert!(
        out.status.success(),
        "stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// One planet row: (name, m_core, m_env, a, fate).
type P = (&'static str, f64, f64, f64, &'static str);
/// One collision row: (m_target, m_impactor, regime).
type C = (f64, f64, &'static str);
/// One system: (status, planets, collisions).
type S = (&'static str, &'static [P], &'static [C]);

/// Populations `demo` (two finished systems, one failed), `quiet` (one finished system, no
/// collisions) and `fresh` (nothing finished). Masses M⊕, a AU, t yr.
const DEMO: &[S] = &[
    (
        "done",
        &[
            ("e0", 20.0, 298.0, 5.2, "survived"), // giant beyond 1 AU
            ("e1", 2.0, 0.0, 0.5, "survived"),    // four super-Earths inside 1 AU
            ("e2", 2.9, 0.1, 0.8, "survived"),
            ("e3", 5.0, 0.0, 0.9, "survived"),
            ("e4", 1.5, 0.0, 0.3, "survived"),
            ("e5", 140.0, 10.0, 0.05, "survived"), // giant inside 1 AU
            ("e6", 0.0123, 0.0, 2.0, "merged"),
            ("e7", 0.02, 0.0, 30.0, "ejected"),
            ("e8", 0.5, 0.0, 12.0, "survived"),
        ],
        &[
            (0.05, 0.0123, "perfect_merge"),
            (2.0, 0.5, "hit_and_run"),
            (150.0, 3.0, "disruption"),
        ],
    ),
    (
        "done",
        &[
            ("e0", 15.0, 271.0, 12.0, "survived"), // giant beyond 1 AU
            ("e1", 3.0, 0.0, 0.4, "survived"),     // only two super-Earths inside 1 AU
            ("e2", 8.0, 1.0, 0.7, "survived"),
            ("e3", 0.3, 0.0, 3.0, "survived"),
            ("e4", 12.0, 30.0, 0.6, "survived"), // 10–100 M⊕
            ("e5", 0.0123, 0.0, 0.9, "collided_with_star"),
        ],
        &[
            (0.02, 0.0123, "perfect_merge"),
            (1.5, 0.02, "perfect_merge"),
        ],
    ),
    ("failed", &[], &[]),
];

async fn fill(url: &str) {
    let store = Store::open(url, OpenMode::Create, 1).await.unwrap();
    let pool = store.pool();
    let exec = |sql: String| async move {
        sqlx::query(sqlx::AssertSqlSafe(sql))
            .execute(pool)
            .await
            .unwrap();
    };
    let pops: [(&str, &[S]); 3] = [
        ("demo", DEMO),
        (
            "quiet",
            &[("done", &[("e0", 0.4, 0.0, 1.3, "survived")], &[])],
        ),
        ("fresh", &[("pending", &[], &[])]),
    ];
    let mut sid = 0;
    for (pk, (name, systems)) in pops.iter().enumerate() {
        let pid = pk + 1;
        exec(format!(
            "INSERT INTO populations (id, name, spec, spec_hash, seed, created_at) \
             VALUES ({pid}, '{name}', 'name = \"{name}\"', 'h{pid}', 7, 0)"
        ))
        .await;
        for (i, (status, planets, collisions)) in systems.iter().enumerate() {
            sid += 1;
            let done = *status == "done";
            let t_end = if done { "1e5" } else { "NULL" };
            let n = |v: usize| if done { v.to_string() } else { "NULL".into() };
            let survivors = planets.iter().filter(|p| p.4 == "survived").count();
            exec(format!(
                "INSERT INTO systems (id, population_id, idx, kind, scene, initial, status, \
                 feh, dust_to_gas, disc_row, disc_name, disc_mass, sigma0, r_cutoff, beta, \
                 lifetime_target, wind_rate, lifetime_expected, wind_clamp, n_embryos, t_end, \
                 end_reason, disc_lifetime, n_planets, n_collisions, n_ejections, n_star, \
                 budget_error, wall_seconds, skips) VALUES ({sid}, {pid}, {i}, 'formation', '', \
                 '{{}}', '{status}', 0.1, 0.0188, 3, 'AS 209', 0.028, 120.5, 126.0, 0.4, 2.1e6, \
                 3.4e-8, 2.0e6, 'none', 10, {t_end}, {reason}, NULL, {}, {}, {}, {}, 1e-13, 12.5, \
                 '{{}}')",
                n(survivors),
                n(collisions.len()),
                n(planets.iter().filter(|p| p.4 == "ejected").count()),
                n(planets
                    .iter()
                    .filter(|p| p.4 == "collided_with_star")
                    .count()),
                reason = if done { "'t_end'" } else { "NULL" },
            ))
            .await;
            for (k, (pname, core, env, a, fate)) in planets.iter().enumerate() {
                exec(format!(
                    "INSERT INTO planets (system_id, idx, name, t_formed, t_last, m_core, m_env, \
                     m_total, a, e, inc, radius, phase, fate) VALUES ({sid}, {k}, '{pname}', 0, \
                     1e5, {core}, {env}, {}, {a}, 0.01, 0.2, 9000.0, '{}', '{fate}')",
                    core + env,
                    if *env > 0.0 { "attached" } else { "solid" }
                ))
                .await;
            }
            for (k, (mt, mi, regime)) in collisions.iter().enumerate() {
                exec(format!(
                    "INSERT INTO collisions (system_id, idx, t, target, impactor, m_target, \
                     m_impactor, v_ratio, angle, gamma, regime, m_largest, m_second, remnants, \
                     debris, envelope_lost, model) VALUES ({sid}, {k}, {}, 'e{k}', 'x{k}', {mt}, \
                     {mi}, 1.2, 45.0, {}, '{regime}', {mt}, NULL, '[{mt}]', 0.0, 0.0, 'ls2012')",
                    1000.0 * (k + 1) as f64,
                    mi / mt
                ))
                .await;
            }
        }
    }
    store.close().await;
}

fn fixture(tag: &str) -> (PathBuf, String) {
    let dir = scratch(tag);
    let url = format!("sqlite:{}", dir.join("pop.db").display());
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap()
        .block_on(fill(&url));
    (dir, url)
}

fn report(url: &str, population: &str, out: &Path, json: bool) -> Output {
    let mut c = popsynth();
    c.args(["report", "--db", url, "--population", population, "--out"])
        .arg(out);
    if json {
        c.arg("--json");
    }
    c.output().unwrap()
}

fn csv(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn png(path: &Path) -> Vec<u8> {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{} is a PNG", path.display());
    // Width and height from the IHDR chunk.
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    assert_eq!((w, h), (960, 640));
    b
}

#[test]
fn report_writes_plots_tables_and_summary() {
    let (dir, url) = fixture("full");
    let out = dir.join("out");
    let o = report(&url, "demo", &out, true);
    let v: Value = serde_json::from_slice(&ok(&o).stdout).unwrap();
    assert_eq!(v["population"], "demo");
    assert_eq!(v["systems"]["done"], 2);
    assert_eq!(v["systems"]["failed"], 1);
    assert_eq!(v["t_max"], 1e5);
    assert_eq!(v["survivors"], 12);
    assert_eq!(v["classes"]["giants"], 3);
    assert_eq!(v["classes"]["intermediate"], 1);
    assert_eq!(v["classes"]["super_earths"], 6);
    assert_eq!(v["classes"]["sub_earths"], 2);
    assert_eq!(v["fates"]["merged"], 1);
    assert_eq!(v["fates"]["ejected"], 1);
    assert_eq!(v["fates"]["collided_with_star"], 1);
    assert_eq!(v["collisions"], 5);
    assert_eq!(v["regimes"]["perfect_merge"], 3);
    assert_eq!(v["regimes"]["hit_and_run"], 1);
    assert_eq!(v["regimes"]["disruption"], 1);
    assert_eq!(v["wall_seconds"], 37.5);

    let systems = csv(&out.join("systems.csv"));
    assert_eq!(systems.len(), 1 + 3);
    assert_eq!(systems[0][..3], ["id", "idx", "status"]);
    assert!(systems[0].contains(&"feh".to_string()) && systems[0].contains(&"t_end".to_string()));
    let planets = csv(&out.join("planets.csv"));
    assert_eq!(planets.len(), 1 + 12, "survivors only");
    let fate = planets[0].iter().position(|c| c == "fate").unwrap();
    assert!(planets[1..].iter().all(|r| r[fate] == "survived"));
    let m_total = planets[0].iter().position(|c| c == "m_total").unwrap();
    assert_eq!(planets[1][m_total], "318.0");
    assert_eq!(csv(&out.join("collisions.csv")).len(), 1 + 5);
    let summary = csv(&out.join("summary.csv"));
    let get = |k: &str| {
        summary
            .iter()
            .find(|r| r[0] == k)
            .map(|r| r[1].clone())
            .unwrap_or_else(|| panic!("summary.csv has no {k}"))
    };
    assert_eq!(get("systems"), "3");
    assert_eq!(get("planets_giants"), "3");
    assert_eq!(get("planets_super_earths"), "6");
    assert_eq!(get("collisions_perfect_merge"), "3");
    // Bins of the regime plot: decades of target mass, every collision counted once.
    let bins = csv(&out.join("collision_regimes.csv"));
    assert_eq!(
        bins[0],
        [
            "target_mass_m_earth",
            "perfect_merge",
            "hit_and_run",
            "disruption"
        ]
    );
    let firsts: Vec<&str> = bins[1..].iter().map(|r| r[0].as_str()).collect();
    assert_eq!(firsts, ["0.01-0.1", "0.1-1", "1-10", "10-100", "100-1000"]);
    assert_eq!(bins[1][1..], ["2", "0", "0"]);
    assert_eq!(bins[3][1..], ["1", "1", "0"]);
    assert_eq!(bins[5][1..], ["0", "0", "1"]);

    let a = png(&out.join("mass_a.png"));
    let b = png(&out.join("collision_regimes.png"));
    // A plot with data is far from a blank image (PNG compresses blank areas to little).
    assert!(
        a.len() > 20_000 && b.len() > 15_000,
        "{} {}",
        a.len(),
        b.len()
    );

    // The human form carries the same counts.
    let o = report(&url, "demo", &out, false);
    let text = String::from_utf8(ok(&o).stdout.clone()).unwrap();
    assert!(text.contains("surviving planets 12"), "{text}");
    assert!(text.contains("collisions 5"), "{text}");
}

#[test]
fn empty_plots_say_so() {
    let (dir, url) = fixture("empty");
    let quiet = dir.join("quiet");
    let v: Value =
        serde_json::from_slice(&ok(&report(&url, "quiet", &quiet, true)).stdout).unwrap();
    assert_eq!(
        (v["survivors"].as_u64(), v["collisions"].as_u64()),
        (Some(1), Some(0))
    );
    let with_text = png(&quiet.join("collision_regimes.png")).len();
    assert_eq!(csv(&quiet.join("collision_regimes.csv")).len(), 1);
    png(&quiet.join("mass_a.png"));
    let fresh = dir.join("fresh");
    let v: Value =
        serde_json::from_slice(&ok(&report(&url, "fresh", &fresh, true)).stdout).unwrap();
    assert_eq!(v["systems"]["pending"], 1);
    assert_eq!(v["survivors"], 0);
    png(&fresh.join("mass_a.png"));
    png(&fresh.join("collision_regimes.png"));
    assert_eq!(csv(&fresh.join("planets.csv")).len(), 1, "header only");
    // The empty plot is not blank: it carries its title and message.
    assert!(with_text > 3_000, "{with_text} bytes");
}

#[test]
fn bad_input_writes_nothing() {
    let (dir, url) = fixture("bad");
    let out = dir.join("never");
    let o = report(&url, "nope", &out, false);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("unknown population \"nope\"") && err.contains("demo, fresh, quiet"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written for an unknown population");

    let missing = format!("sqlite:{}", dir.join("missing.db").display());
    let o = report(&missing, "demo", &out, false);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("does not exist"));
    assert!(!dir.join("missing.db").exists() && !out.exists());

    // Nothing listens on port 1.
    let o = report("postgres://nobody@127.0.0.1:1/pop", "demo", &out, false);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("cannot open database"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!out.exists());
}

/// The ```sql blocks of README.md's "Results schema" section, each with the paragraph that
/// introduces it (the question it answers).
fn readme_sql() -> Vec<(String, String)> {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md")).unwrap();
    let start = readme
        .find("\n## Results schema")
        .expect("README has a Results schema section");
    let section = &readme[start + 1..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |e| e + 3)];
    let parts: Vec<&str> = section.split("```sql\n").collect();
    parts
        .windows(2)
        .map(|w| {
            let question = w[0].trim_end().rsplit("\n\n").next().unwrap_or("");
            let sql = w[1].split("```").next().unwrap();
            (question.to_string(), sql.to_string())
        })
        .collect()
}

#[test]
fn readme_sql_examples_answer_their_questions() {
    let (_dir, url) = fixture("readme");
    let blocks = readme_sql();
    assert!(blocks.len() >= 3, "{} SQL blocks", blocks.len());
    let mut answered = 0;
    for (question, sql) in &blocks {
        let o = popsynth()
            .args(["query", "--json", "--db", &url])
            .arg(sql)
            .output()
            .unwrap();
        let rows: Value = serde_json::from_slice(&ok(&o).stdout).unwrap();
        let rows = rows.as_array().unwrap();
        assert!(!rows.is_empty(), "no rows from README SQL:\n{sql}");
        assert!(
            !sql.trim_start().starts_with('-'),
            "starts like a flag:\n{sql}"
        );
        let first = question.to_lowercase();
        if first.contains("giant planets beyond 1 au") {
            let m: Vec<f64> = rows
                .iter()
                .map(|r| r["m_total"].as_f64().unwrap())
                .collect();
            assert_eq!(m, [318.0, 286.0], "{sql}");
            answered += 1;
        } else if first.contains("more than 3 super-earths") && first.contains("inside 1 au") {
            assert_eq!(rows.len(), 1);
            assert_eq!(rows[0]["systems"], 1, "{sql}");
            answered += 1;
        } else if first.contains("collision regimes by target mass") {
            let got: Vec<(i64, String, i64)> = rows
                .iter()
                .map(|r| {
                    (
                        r["m_target_above"].as_i64().unwrap(),
                        r["regime"].as_str().unwrap().to_string(),
                        r["n"].as_i64().unwrap(),
                    )
                })
                .collect();
            let want: Vec<(i64, String, i64)> = [
                (0, "perfect_merge", 2),
                (1, "hit_and_run", 1),
                (1, "perfect_merge", 1),
                (100, "disruption", 1),
            ]
            .iter()
            .map(|(a, b, n)| (*a, b.to_string(), *n))
            .collect();
            assert_eq!(got, want, "{sql}");
            answered += 1;
        }
    }
    assert_eq!(answered, 3, "the three example questions are in the README");
}
