//! A scene kind added in one file plus one registration line (`kind = "toy"`, feature
//! `toy-scene`, on in this test build only) runs as a job of a real `popsynth-worker` process
//! against a real SQLite database, and its typed result is stored like any shipped kind's.

use std::process::{Command, Stdio};
use std::time::Duration;

use jobs::store::{NewPopulation, NewSystem, OpenMode, Store};

#[tokio::test(flavor = "multi_thread")]
async fn toy_kind_runs_as_a_worker_job() {
    let dir = std::env::temp_dir().join(format!("popsynth-toy-job-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let url = format!("sqlite:{}", dir.join("toy.db").display());
    let scene = "kind = \"toy\"\nt_end = 10.0\nrate = 0.1\nx0 = 2.0\ndt = 0.5\n";
    let store = Store::open(&url, OpenMode::Create, 1).await.unwrap();
    store
        .submit(
            &NewPopulation {
                name: "toy".into(),
                spec: "toy".into(),
                spec_hash: "toy".into(),
                seed: 0,
                max_attempts: 1,
                extend: false,
            },
            &[NewSystem {
                kind: "toy".into(),
                scene: scene.into(),
                initial: "{}".into(),
                sampled: None,
            }],
        )
        .await
        .unwrap();
    store.close().await;
    let status = Command::new(env!("CARGO_BIN_EXE_popsynth-worker"))
        .args([
            "--db",
            &url,
            "--idle-exit",
            "1s",
            "--poll",
            "50ms",
            "--data-dir",
        ])
        .arg(dir.join("data"))
        .stdin(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let out = jobs::query::run(
        &url,
        "SELECT s.status, s.result, j.state FROM systems s JOIN jobs j ON j.system_id = s.id",
        Duration::from_secs(10),
    )
    .await
    .unwrap();
    assert_eq!(out.rows.len(), 1);
    let row = &out.rows[0];
    assert_eq!(row[0], "done");
    assert_eq!(row[2], "done");
    let result: serde_json::Value = serde_json::from_str(row[1].as_str().unwrap()).unwrap();
    assert_eq!(result["kind"], "toy");
    assert_eq!(result["steps"].as_u64(), Some(20));
    let x = result["x"].as_f64().unwrap();
    assert!((x - 2.0 * (-1.0f64).exp()).abs() < 1e-14, "{x}");
}
