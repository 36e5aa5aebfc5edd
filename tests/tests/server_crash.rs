//! Crash safety: SIGKILL the server while a job runs, restart it on the same data directory:
//! the job is picked up again (its lease expired), completes, exactly one result exists, and the
//! uploaded recording and its file are still there.

use rotometer_e2e::*;
use std::time::{Duration, Instant};

/// Short lease so the restarted server reclaims the killed job quickly.
const LEASE: (&str, &str) = ("ROTOMETER_JOB_LEASE_S", "1");

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_during_a_job_loses_nothing_and_yields_one_result() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let mut server = Server::start(dir.path(), &[LEASE]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "crash").await;
    // Long enough that the analysis is still running when we look (8 h at 50 Hz).
    let bytes = canonical_csv(8.0 * 3600.0, 50.0, 5.0, 11);
    let up = c.put_bytes(&fx.upload_path(&fx.participant_a), bytes.clone()).await;
    assert_eq!(up.status, 201, "{}", up.text);
    let rec = up.json["recording"]["id"].as_str().unwrap().to_string();
    let job = up.json["job"]["id"].as_str().unwrap().to_string();

    // Wait until the job runs, then kill the process outright.
    let start = Instant::now();
    loop {
        let j = c.get(&format!("/api/v1/jobs/{job}")).await;
        let state = j.json["state"].as_str().unwrap().to_string();
        assert_ne!(
            state, "succeeded",
            "the job finished before it could be interrupted; make the input longer"
        );
        if state == "running" {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "job never started");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    server.kill();

    let server = Server::start(dir.path(), &[LEASE]);
    let c = server.client(&admin);
    let done = c.wait_job(&job, Duration::from_secs(120)).await;
    assert_eq!(done["state"], "succeeded", "{done}");
    assert_eq!(done["attempts"], 2, "the job ran again after the crash: {done}");
    let results = c.get(&format!("/api/v1/recordings/{rec}/results")).await;
    assert_eq!(
        results.json.as_array().unwrap().len(),
        1,
        "exactly one result: {}",
        results.text
    );
    let r = c.get(&format!("/api/v1/recordings/{rec}")).await;
    assert_eq!(r.status, 200);
    assert_eq!(r.json["sha256"], sha256_hex(&bytes));
    // The stored file is intact.
    let key = r.json["storage_key"].as_str().unwrap();
    let stored = std::fs::read(dir.path().join("blobs").join(&key[0..2]).join(&key[2..4]).join(key)).unwrap();
    assert_eq!(sha256_hex(&stored), sha256_hex(&bytes));
    // Uploading the same bytes again is still a duplicate.
    let again = c.put_bytes(&fx.upload_path(&fx.participant_a), bytes).await;
    assert_eq!(again.status, 200);
    assert_eq!(again.json["recording"]["id"], rec.as_str());
}

/// `rotometer healthcheck` (the container's health check in docker-compose.yml) exits 0 while
/// the server answers `/healthz` and fails once it is gone; an unspecified bind address such as
/// the container's `0.0.0.0` is checked on the loopback.
#[test]
fn healthcheck_subcommand_follows_the_server() {
    let dir = tempfile::tempdir().unwrap();
    let mut server = Server::start(dir.path(), &[]);
    let port = server
        .base
        .rsplit(':')
        .next()
        .unwrap()
        .trim_end_matches('/')
        .to_string();
    let check = |bind: &str| {
        std::process::Command::new(binary())
            .args(["healthcheck", "--timeout-s", "2"])
            .env("ROTOMETER_BIND", bind)
            .output()
            .unwrap()
    };
    let up = check(&format!("0.0.0.0:{port}"));
    assert!(up.status.success(), "{}", String::from_utf8_lossy(&up.stderr));
    server.kill();
    let down = check(&format!("127.0.0.1:{port}"));
    assert!(!down.status.success());
    assert!(String::from_utf8_lossy(&down.stderr).contains("/healthz"));

    let compose = std::fs::read_to_string(workspace_root().join("docker-compose.yml")).unwrap();
    assert!(
        compose.contains(r#"test: ["CMD", "rotometer", "healthcheck"]"#),
        "compose health check"
    );
}
