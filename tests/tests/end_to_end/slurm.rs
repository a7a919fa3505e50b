//! A single-node Slurm (tests/services.sh) runs deploy/slurm/worker.sbatch as a job array
//! against PostgreSQL: the array drains a population, every job done exactly once, by the
//! Slurm tasks. One task is sent SIGTERM through Slurm (`scancel --signal=TERM --batch`)
//! mid-job, which must release its job for the others to finish.

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use e2e::*;

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn squeue_ids(job: &str) -> Vec<String> {
    let o = Command::new("squeue")
        .args(["-h", "-j", job, "-o", "%i %T"])
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn slurm_array_drains_population_exactly_once() {
    // One single-node cluster: the arrays of the tests here must not share it.
    let _g = serial();
    assert_eq!(
        std::env::var("POPSYNTH_SLURM").as_deref(),
        Ok("1"),
        "single-node Slurm must be running (source tests/services.sh)"
    );
    let dir = scratch("slurm");
    let db = pg_database("slurm");
    // 40 small scenes plus one long one that the TERM'd task will be holding.
    let mut scenes: Vec<String> = (0..40).map(small_scene).collect();
    scenes.insert(0, outer_solar_system(sized_t_end(&dir, 6.0)));
    let spec = write_population(&dir, "slurm", &scenes);
    ok(popsynth().arg("submit").arg(&spec).args(["--db", &db]));
    let script = repo_root().join("deploy/slurm/worker.sbatch");
    let out = ok(Command::new("sbatch")
        .args(["--parsable", "--array=1-3"])
        .arg(format!("--output={}/task-%A_%a.out", dir.display()))
        .arg(&script)
        .current_dir(&dir)
        .env("POPSYNTH_DB", &db)
        .env("POPSYNTH_WORKER", bin_dir().join("popsynth-worker"))
        .env("POPSYNTH_IDLE_EXIT", "3s")
        .env("POPSYNTH_LEASE", "4s")
        .env("POPSYNTH_CHECKPOINT_EVERY", "500ms"));
    let job = out.trim().split(';').next().unwrap().to_string();
    // Wait until the long job runs, then TERM the task holding it, through Slurm.
    let owner = wait_for("long job running", Duration::from_secs(60), || {
        let rows = query(
            &db,
            "SELECT lease_owner FROM jobs WHERE id = 1 AND state = 'running'",
        );
        rows.first()
            .and_then(|r| r["lease_owner"].as_str().map(str::to_string))
    });
    std::thread::sleep(Duration::from_millis(700));
    // worker id is slurm-<array job>_<task>-<host>
    let task = owner
        .trim_start_matches("slurm-")
        .split('-')
        .next()
        .unwrap()
        .to_string();
    ok(Command::new("scancel").args(["--signal=TERM", "--batch", &task]));
    wait_for("array finished", Duration::from_secs(150), || {
        squeue_ids(&job).is_empty().then_some(())
    });
    let mut logs = String::new();
    for e in std::fs::read_dir(&dir).unwrap().flatten() {
        if e.file_name().to_string_lossy().starts_with("task-") {
            logs.push_str(&std::fs::read_to_string(e.path()).unwrap_or_default());
        }
    }
    assert!(logs.contains("SIGTERM"), "TERM reached the worker:\n{logs}");
    assert!(!logs.contains("ERROR"), "{logs}");
    assert!(
        logs.matches("worker exiting").count() >= 3,
        "all tasks exited cleanly:\n{logs}"
    );
    assert_eq!(
        scalar(&db, "SELECT COUNT(*) AS n FROM jobs WHERE state = 'done'"),
        41,
        "{logs}"
    );
    assert_eq!(
        scalar(
            &db,
            "SELECT COUNT(*) AS n FROM job_events WHERE event = 'done'"
        ),
        41
    );
    assert_eq!(
        scalar(
            &db,
            "SELECT COUNT(*) AS n FROM provenance WHERE worker_id LIKE 'slurm-%'"
        ),
        41
    );
    assert_eq!(
        scalar(
            &db,
            "SELECT COUNT(*) AS n FROM job_events WHERE job_id = 1 AND event = 'released'"
        ),
        1,
        "the TERM'd task released its job"
    );
    let stored = query(&db, "SELECT result FROM systems WHERE idx = 0")[0]["result"]
        .as_str()
        .unwrap()
        .to_string();
    assert_eq!(stored, reference_result(&dir.join("scenes/s0000.toml")));
}

/// The SPH array: a resolve-mode formation system waits on its giant impact; the formation
/// array (`--kinds formation`) and `deploy/slurm/sph-worker.sbatch` finish it
/// between them, the SPH job on the SPH task.
#[test]
fn slurm_sph_array_runs_the_impacts_of_a_formation_array() {
    let _g = serial();
    assert_eq!(
        std::env::var("POPSYNTH_SLURM").as_deref(),
        Ok("1"),
        "single-node Slurm must be running (source tests/services.sh)"
    );
    let dir = scratch("slurm-sph");
    let db = pg_database("slurm_sph");
    let scene = std::fs::read_to_string(repo_root().join("tests/scenes/crossing-embryos.toml"))
        .unwrap()
        + "[sph]\nmode = \"resolve\"\nparticles = 600\nduration = 0.5\n";
    let spec = write_population(&dir, "slurm-sph", &[scene]);
    ok(popsynth().arg("submit").arg(&spec).args(["--db", &db]));
    let submit = |script: &str, extra: &[&str], args: &str, idle: &str| {
        let out = ok(Command::new("sbatch")
            .args(["--parsable", "--array=1-1"])
            .args(extra)
            .arg(format!("--output={}/task-%A_%a.out", dir.display()))
            .arg(repo_root().join(script))
            .current_dir(&dir)
            .env("POPSYNTH_DB", &db)
            .env("POPSYNTH_WORKER", bin_dir().join("popsynth-worker"))
            .env("POPSYNTH_IDLE_EXIT", idle)
            .env("POPSYNTH_WORKER_ARGS", args)
            .env("POPSYNTH_LEASE", "4s"));
        out.trim().split(';').next().unwrap().to_string()
    };
    // The node has 2 CPUs: one task each, side by side. The formation task outlives the
    // SPH run, so it is there to take its re-queued job.
    let formation = submit(
        "deploy/slurm/worker.sbatch",
        &[],
        "--kinds formation",
        "20s",
    );
    let sph = submit(
        "deploy/slurm/sph-worker.sbatch",
        &["--cpus-per-task=1"],
        "",
        "5s",
    );
    wait_for("both arrays finished", Duration::from_secs(180), || {
        (squeue_ids(&formation).is_empty() && squeue_ids(&sph).is_empty()).then_some(())
    });
    let state = |kind: &str| {
        query(
            &db,
            &format!("SELECT state, lease_owner FROM jobs WHERE kind = '{kind}'"),
        )[0]
        .clone()
    };
    let logs: String = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("task-"))
        .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
        .collect();
    assert_eq!(state("formation")["state"], "done", "{logs}");
    assert_eq!(state("sph")["state"], "done", "{logs}");
    assert!(
        state("sph")["lease_owner"]
            .as_str()
            .unwrap()
            .starts_with("slurm-sph-"),
        "the SPH task ran the SPH job"
    );
    assert_eq!(
        query(&db, "SELECT applied FROM impacts")[0]["applied"],
        "sph"
    );
}
