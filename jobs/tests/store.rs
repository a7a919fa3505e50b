//! Store behaviour on both back-ends. SQLite always; PostgreSQL when `POPSYNTH_PG_URL`
//! (server URL without database, as exported by tests/services.sh) is set — required under CI.

use std::sync::atomic::{AtomicU32, Ordering};

use jobs::*;
use sqlx::Row;

static N: AtomicU32 = AtomicU32::new(0);

fn unique(tag: &str) -> String {
    format!(
        "{tag}_{}_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .subsec_nanos()
    )
}

/// URLs of fresh, empty databases on every available back-end.
async fn fresh_urls() -> Vec<String> {
    let dir = std::env::temp_dir().join(unique("popsynth_store"));
    std::fs::create_dir_all(&dir).unwrap();
    let mut urls = vec![format!("sqlite:{}", dir.join("t.db").display())];
    match std::env::var("POPSYNTH_PG_URL") {
        Ok(server) => {
            sqlx::any::install_default_drivers();
            let name = unique("t").to_lowercase();
            let mut c =
                <sqlx::AnyConnection as sqlx::Connection>::connect(&format!("{server}/postgres"))
                    .await
                    .expect("connect to PostgreSQL admin database");
            sqlx::query(sqlx::AssertSqlSafe(format!("CREATE DATABASE {name}")))
                .execute(&mut c)
                .await
                .unwrap();
            urls.push(format!("{server}/{name}"));
        }
        Err(_) => {
            assert!(
                std::env::var("CI").is_err(),
                "CI must provide POPSYNTH_PG_URL (source tests/services.sh)"
            );
        }
    }
    urls
}

fn pop(name: &str, hash: &str) -> NewPopulation {
    NewPopulation {
        name: name.into(),
        spec: format!("name = {name:?}"),
        spec_hash: hash.into(),
        seed: 1,
        max_attempts: 2,
        extend: false,
    }
}

fn systems(n: usize) -> Vec<NewSystem> {
    (0..n)
        .map(|i| NewSystem {
            kind: "nbody".into(),
            scene: format!("kind = \"nbody\"\nt_end = {i}.0\n"),
            initial: format!("{{\"kind\":\"nbody\",\"t_end\":{i}.0}}"),
            sampled: None,
        })
        .collect()
}

fn completion(result: &str) -> Completion {
    Completion {
        result: result.into(),
        summary: "{}".into(),
        bodies: vec![BodyRow {
            name: "b".into(),
            mass: Some(1e-3),
            x: [Some(1.0), Some(0.0), Some(0.0)],
            ..Default::default()
        }],
        events: vec![EventRow {
            t: Some(1.0),
            kind: "merge".into(),
            bodies: "[\"a\",\"b\"]".into(),
        }],
        code_version: "test".into(),
        host: "h".into(),
        worker_id: "w".into(),
        wall_seconds: 0.5,
        cpu_seconds: 0.4,
        outputs: vec![],
        formation: None,
    }
}

async fn count(store: &Store, sql: &'static str) -> i64 {
    sqlx::query(sql)
        .fetch_one(store.pool())
        .await
        .unwrap()
        .try_get(0)
        .unwrap()
}

#[tokio::test]
async fn submit_is_idempotent_and_refuses_a_changed_spec() {
    for url in fresh_urls().await {
        let s = Store::open(&url, OpenMode::Create, 2).await.unwrap();
        let out = s.submit(&pop("p", "h1"), &systems(450)).await.unwrap();
        assert!(
            matches!(out, SubmitOutcome::Created { systems: 450, .. }),
            "{url}"
        );
        assert_eq!(count(&s, "SELECT COUNT(*) FROM jobs").await, 450);
        let again = s.submit(&pop("p", "h1"), &systems(450)).await.unwrap();
        assert!(matches!(again, SubmitOutcome::AlreadyPresent { .. }));
        let err = s.submit(&pop("p", "h2"), &systems(3)).await.unwrap_err();
        assert!(
            matches!(err, StoreError::PopulationConflict { .. }),
            "{err}"
        );
        assert!(err.to_string().contains("h1") && err.to_string().contains("h2"));
        assert_eq!(count(&s, "SELECT COUNT(*) FROM systems").await, 450);
        // Indices are 0..n in order and jobs point at their systems.
        assert_eq!(
            count(&s, "SELECT COUNT(*) FROM jobs j JOIN systems s ON s.id = j.system_id WHERE s.kind = j.kind").await,
            450
        );
        assert_eq!(count(&s, "SELECT MAX(idx) FROM systems").await, 449);
    }
}

#[tokio::test]
async fn an_extensible_population_grows_and_leaves_existing_systems_untouched() {
    for url in fresh_urls().await {
        let s = Store::open(&url, OpenMode::Create, 2).await.unwrap();
        let p = NewPopulation {
            extend: true,
            ..pop("grow", "h")
        };
        s.submit(&p, &systems(5)).await.unwrap();
        let lease = s
            .claim("w", "l1", 60_000, &[])
            .await
            .unwrap()
            .unwrap()
            .lease;
        s.complete(&lease, &completion("{\"t\":1.0}"))
            .await
            .unwrap();
        let before = count(&s, "SELECT MAX(id) FROM systems").await;
        let out = s.submit(&p, &systems(8)).await.unwrap();
        assert!(
            matches!(
                out,
                SubmitOutcome::Extended {
                    added: 3,
                    systems: 8,
                    ..
                }
            ),
            "{url}: {out:?}"
        );
        assert_eq!(count(&s, "SELECT COUNT(*) FROM jobs").await, 8);
        assert_eq!(count(&s, "SELECT MAX(idx) FROM systems").await, 7);
        assert_eq!(
            count(&s, "SELECT COUNT(*) FROM systems WHERE status = 'done'").await,
            1
        );
        assert_eq!(
            count(&s, "SELECT COUNT(*) FROM jobs WHERE state = 'queued'").await,
            7,
            "the done job stays done; only the new ones are queued besides the old"
        );
        assert!(count(&s, "SELECT MIN(id) FROM systems WHERE idx >= 5").await > before);
        for n in [8, 4] {
            let again = s.submit(&p, &systems(n)).await.unwrap();
            assert!(matches!(again, SubmitOutcome::AlreadyPresent { .. }), "{n}");
        }
        assert_eq!(count(&s, "SELECT COUNT(*) FROM systems").await, 8);
    }
}

#[tokio::test]
async fn claim_complete_and_stale_lease_is_rejected() {
    for url in fresh_urls().await {
        let s = Store::open(&url, OpenMode::Create, 2).await.unwrap();
        s.submit(&pop("p", "h"), &systems(1)).await.unwrap();
        let c = s
            .claim("w1", "L1", 1000, &[])
            .await
            .unwrap()
            .expect("a job");
        assert_eq!(c.attempts, 1);
        assert!(c.scene.as_deref().unwrap().contains("t_end"));
        assert!(
            s.claim("w2", "L2", 1000, &[]).await.unwrap().is_none(),
            "one job, one lease"
        );
        // Let the lease expire; another worker reclaims it.
        tokio::time::sleep(std::time::Duration::from_millis(1300)).await;
        let c2 = s
            .claim("w2", "L2", 60_000, &[])
            .await
            .unwrap()
            .expect("reclaimed");
        assert_eq!(c2.lease.job_id, c.lease.job_id);
        assert_eq!(c2.attempts, 2, "the expired attempt is counted");
        // The presumed-dead worker comes back: every write under L1 is rejected.
        let e = s
            .complete(&c.lease, &completion("{\"late\":1}"))
            .await
            .unwrap_err();
        assert!(matches!(e, StoreError::LeaseLost { .. }), "{e}");
        assert!(matches!(
            s.heartbeat(&c.lease, 0.5).await,
            Err(StoreError::LeaseLost { .. })
        ));
        assert!(matches!(
            s.save_checkpoint(&c.lease, 1.0, b"x", 0.0, 0.0, 0.1).await,
            Err(StoreError::LeaseLost { .. })
        ));
        assert_eq!(
            count(&s, "SELECT COUNT(*) FROM systems WHERE result IS NOT NULL").await,
            0
        );
        s.complete(&c2.lease, &completion("{\"ok\":1}"))
            .await
            .unwrap();
        // A retried completion under the same lease (lost acknowledgement) is accepted, once.
        s.complete(&c2.lease, &completion("{\"ok\":1}"))
            .await
            .unwrap();
        let r: String = sqlx::query("SELECT result FROM systems")
            .fetch_one(s.pool())
            .await
            .unwrap()
            .try_get(0)
            .unwrap();
        assert_eq!(r, "{\"ok\":1}");
        assert_eq!(count(&s, "SELECT COUNT(*) FROM bodies").await, 1);
        assert_eq!(count(&s, "SELECT COUNT(*) FROM events").await, 1);
        assert_eq!(count(&s, "SELECT attempts FROM provenance").await, 2);
        assert_eq!(
            count(&s, "SELECT COUNT(*) FROM jobs WHERE state = 'done'").await,
            1
        );
    }
}

#[tokio::test]
async fn checkpoints_keep_two_release_does_not_count_and_failures_end_in_failed() {
    for url in fresh_urls().await {
        let s = Store::open(&url, OpenMode::Create, 2).await.unwrap();
        s.submit(&pop("p", "h"), &systems(1)).await.unwrap();
        let c = s.claim("w", "A", 60_000, &[]).await.unwrap().unwrap();
        for i in 1..=4 {
            let seq = s
                .save_checkpoint(
                    &c.lease,
                    i as f64,
                    format!("state{i}").as_bytes(),
                    i as f64,
                    0.0,
                    0.2,
                )
                .await
                .unwrap();
            assert_eq!(seq, i);
        }
        let cps = s.checkpoints(c.lease.job_id).await.unwrap();
        assert_eq!(cps.iter().map(|c| c.seq).collect::<Vec<_>>(), vec![4, 3]);
        assert_eq!(cps[0].bytes, b"state4");
        assert_eq!(cps[0].checksum, checksum::crc32_hex(b"state4"));
        s.release(&c.lease, "SIGTERM").await.unwrap();
        let c = s.claim("w", "B", 60_000, &[]).await.unwrap().unwrap();
        assert_eq!(c.attempts, 1, "a release is not an attempt");
        assert_eq!(
            s.fail(&c.lease, "boom 1").await.unwrap(),
            AfterFailure::Requeued
        );
        let c = s.claim("w", "C", 60_000, &[]).await.unwrap().unwrap();
        assert_eq!(c.attempts, 2);
        assert_eq!(
            s.fail(&c.lease, "boom 2").await.unwrap(),
            AfterFailure::Failed
        );
        assert!(s.claim("w", "D", 60_000, &[]).await.unwrap().is_none());
        let (state, err): (String, String) = {
            let r = sqlx::query("SELECT state, last_error FROM jobs")
                .fetch_one(s.pool())
                .await
                .unwrap();
            (r.try_get(0).unwrap(), r.try_get(1).unwrap())
        };
        assert_eq!((state.as_str(), err.as_str()), ("failed", "boom 2"));
        let st = s.status(None).await.unwrap();
        assert_eq!((st.failed, st.total()), (1, 1));
        // requeue brings it back with fresh attempts.
        let n = s
            .requeue(&RequeueFilter {
                failed: true,
                ..Default::default()
            })
            .await
            .unwrap();
        assert_eq!(n, 1);
        let c = s.claim("w", "E", 60_000, &[]).await.unwrap().unwrap();
        assert_eq!(c.attempts, 1);
    }
}

#[tokio::test]
async fn kinds_filter_and_cancel_cascades_to_children() {
    for url in fresh_urls().await {
        let s = Store::open(&url, OpenMode::Create, 2).await.unwrap();
        s.submit(&pop("p", "h"), &systems(2)).await.unwrap();
        assert!(s
            .claim("w", "K", 60_000, &["sph".into()])
            .await
            .unwrap()
            .is_none());
        // A child and grandchild of job 1 (as the SPH issue will create them).
        let parent: i64 = count(&s, "SELECT MIN(id) FROM jobs").await;
        let mut up = parent;
        for _ in 0..2 {
            let id: i64 = sqlx::query(
                "INSERT INTO jobs (kind, parent_id, state, created_at) VALUES ('sph', $1, 'queued', 0) RETURNING id",
            )
            .bind(up)
            .fetch_one(s.pool())
            .await
            .unwrap()
            .try_get(0)
            .unwrap();
            up = id;
        }
        assert_eq!(
            s.cancel_job(parent).await.unwrap(),
            3,
            "job, child and grandchild"
        );
        assert_eq!(
            count(&s, "SELECT COUNT(*) FROM jobs WHERE state = 'queued'").await,
            1
        );
        assert!(matches!(
            s.cancel_job(999_999).await,
            Err(StoreError::NotFound { .. })
        ));
        assert_eq!(s.cancel_population("p").await.unwrap(), 1);
        assert_eq!(s.status(Some("p")).await.unwrap().cancelled, 2);
    }
}

#[tokio::test]
async fn newer_schema_and_bad_urls_are_refused() {
    for url in fresh_urls().await {
        let s = Store::open(&url, OpenMode::Create, 1).await.unwrap();
        sqlx::query(
            "INSERT INTO schema_migrations (version, name, applied_at) VALUES (999, 'future', 0)",
        )
        .execute(s.pool())
        .await
        .unwrap();
        s.close().await;
        for mode in [OpenMode::Migrate, OpenMode::ReadOnly] {
            let e = Store::open(&url, mode, 1).await.unwrap_err();
            assert!(
                matches!(e, StoreError::SchemaTooNew { db: 999, binary } if binary == jobs::migrate::latest()),
                "{e}"
            );
            assert!(e.to_string().contains("newer than this binary"));
        }
    }
    for bad in [
        "mysql://x/y",
        "pop.db",
        "sqlite:",
        "sqlite:/nonexistent-dir/x.db",
    ] {
        let e = Store::open(bad, OpenMode::Migrate, 1).await.unwrap_err();
        assert!(matches!(e, StoreError::BadUrl { .. }), "{bad}: {e}");
    }
    let e = Store::open("sqlite:/nonexistent-dir/x.db", OpenMode::Create, 1)
        .await
        .unwrap_err();
    assert!(matches!(e, StoreError::Connect { .. }), "{e}");
    assert!(!std::path::Path::new("/nonexistent-dir").exists());
}

/// A child job of `parent` with an `impacts` row holding its scene (as `queue_impact` writes
/// it, minus the request), so the child layer's hook has a row to keep.
async fn child_of(s: &Store, parent: i64, key: i64) -> i64 {
    let id: i64 = sqlx::query(
        "INSERT INTO jobs (kind, parent_id, state, max_attempts, created_at) \
         VALUES ('sph', $1, 'queued', 1, 0) RETURNING id",
    )
    .bind(parent)
    .fetch_one(s.pool())
    .await
    .unwrap()
    .try_get(0)
    .unwrap();
    sqlx::query(
        "INSERT INTO impacts (job_id, parent_job_id, system_id, collision_key, mode, t, target, \
         impactor, m_target, m_impactor, env_target, env_impactor, gamma, v_ratio, angle, \
         core_fraction, materials, particles, duration_h, scene, request, pred_regime, \
         pred_m_largest, pred_m_second, pred_debris) \
         SELECT $1, id, system_id, $2, 'resolve', 1.0, 'a', 'b', 1.0, 0.1, 0.0, 0.0, 0.1, 1.0, \
         45.0, 0.3, 'iron/basalt', 100, 1.0, 'child scene', '{}', 'merge', 1.0, 0.0, 0.0 \
         FROM jobs WHERE id = $3",
    )
    .bind(id)
    .bind(key)
    .bind(parent)
    .execute(s.pool())
    .await
    .unwrap();
    id
}

async fn text(store: &Store, sql: &'static str, id: i64) -> String {
    sqlx::query(sql)
        .bind(id)
        .fetch_one(store.pool())
        .await
        .unwrap()
        .try_get(0)
        .unwrap()
}

#[tokio::test]
async fn a_child_ending_failed_or_cancelled_wakes_its_waiting_parent_and_marks_its_row() {
    for url in fresh_urls().await {
        let s = Store::open(&url, OpenMode::Create, 2).await.unwrap();
        s.submit(&pop("p", "h"), &systems(1)).await.unwrap();
        let parent = s.claim("w", "P", 60_000, &[]).await.unwrap().unwrap();
        let pid = parent.lease.job_id;
        let park = "UPDATE jobs SET state = 'waiting', lease_id = NULL WHERE id = $1";
        let state = "SELECT state FROM jobs WHERE id = $1";
        let woken = "SELECT detail FROM job_events WHERE job_id = $1 AND event = 'requeued' \
                     ORDER BY id DESC LIMIT 1";
        let impact = "SELECT status || ':' || COALESCE(error, '') FROM impacts WHERE job_id = $1";

        // Failed on its last attempt.
        let child = child_of(&s, pid, 1).await;
        sqlx::query(park).bind(pid).execute(s.pool()).await.unwrap();
        let c = s
            .claim("w", "C", 60_000, &["sph".into()])
            .await
            .unwrap()
            .unwrap();
        assert_eq!(c.lease.job_id, child);
        assert_eq!(
            c.scene.as_deref(),
            Some("child scene"),
            "scene from the impacts row"
        );
        assert_eq!(
            s.fail(&c.lease, "boom").await.unwrap(),
            AfterFailure::Failed
        );
        assert_eq!(text(&s, impact, child).await, "failed:boom");
        assert_eq!(text(&s, state, pid).await, "queued");
        assert_eq!(text(&s, woken, pid).await, format!("sph job {child} ended"));

        // Cancelled.
        let child = child_of(&s, pid, 2).await;
        sqlx::query(park).bind(pid).execute(s.pool()).await.unwrap();
        assert_eq!(s.cancel_job(child).await.unwrap(), 1);
        assert_eq!(text(&s, impact, child).await, "cancelled:");
        assert_eq!(text(&s, state, pid).await, "queued");
        assert_eq!(text(&s, woken, pid).await, format!("sph job {child} ended"));

        // Done: the parent wakes with the generic completion too.
        let child = child_of(&s, pid, 3).await;
        sqlx::query(park).bind(pid).execute(s.pool()).await.unwrap();
        let c = s
            .claim("w", "D", 60_000, &["sph".into()])
            .await
            .unwrap()
            .unwrap();
        s.complete(&c.lease, &completion("{}")).await.unwrap();
        assert_eq!(text(&s, state, child).await, "done");
        assert_eq!(text(&s, state, pid).await, "queued");
        assert_eq!(text(&s, woken, pid).await, format!("sph job {child} ended"));
    }
}
