//! Crash safety: SIGKILL the server while a job runs, restart it on the same data directory:
//! the job is picked up again (its lease expired), completes, exactly one result exists, and the
//! uploaded recording and its file are still there.

use rotometer_e2e::*;
use std::time::Duration;

/// Short lease so the restarted server reclaims the killed job quickly — but not so short that
/// a heartbeat (every lease/3, each an fsynced UPDATE) delayed on a loaded machine lets the
/// re-run job's lease lapse, which would run it a third time (`attempts` 3).
const LEASE: (&str, &str) = ("ROTOMETER_JOB_LEASE_S", "5");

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
    c.wait_running(
        &job,
        Duration::from_secs(60),
        "the job finished before it could be interrupted; make the input longer",
    )
    .await;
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
            .args(["healthcheck", "--timeout-s", "10"])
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

/// The data directory is never emptied by a wrong database, one stray file does not stop the
/// server, and two servers cannot share a data directory.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_wrong_database_sets_files_aside_and_a_second_server_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let mut server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "data-dir").await;
    let up = c
        .put_bytes(&fx.upload_path(&fx.participant_a), canonical_csv(30.0, 50.0, 10.0, 3))
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    c.wait_job(up.json["job"]["id"].as_str().unwrap(), Duration::from_secs(120))
        .await;
    let stored = count_files(&dir.path().join("blobs"));
    assert_eq!(stored, 2, "recording and heading file");

    // A second server on the same data directory is refused and touches nothing: not even the
    // database it was given is created.
    let elsewhere = tempfile::tempdir().unwrap();
    let second_db = elsewhere.path().join("second.db");
    let second = std::process::Command::new(binary())
        .args(["serve", "--bind", "127.0.0.1:0", "--data-dir"])
        .arg(dir.path())
        .env("ROTOMETER_WEB_DIR", dir.path().join("no-web"))
        .env("ROTOMETER_DATABASE_URL", format!("sqlite://{}", second_db.display()))
        .output()
        .unwrap();
    assert!(!second.status.success());
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(
        err.contains("another rotometer server uses the data directory"),
        "{err}"
    );
    assert_eq!(count_files(&dir.path().join("blobs")), stored);
    assert!(!second_db.exists(), "the refused server created its database");
    assert!(server.terminate(Duration::from_secs(20)));

    // A stray file among the objects, and a database URL with a typo (a new, empty database):
    // the server starts, and the files it does not know are set aside, not deleted.
    let stray = std::fs::read_dir(dir.path().join("blobs"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let stray = std::fs::read_dir(stray)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path()
        .join(".DS_Store");
    std::fs::write(&stray, b"finder").unwrap();
    // A key-named file outside its fan-out directory is no object either.
    let misplaced = dir.path().join("blobs/00/00").join("a".repeat(64));
    std::fs::create_dir_all(misplaced.parent().unwrap()).unwrap();
    std::fs::write(&misplaced, b"not here").unwrap();
    let other = tempfile::tempdir().unwrap();
    let url = format!("sqlite://{}", other.path().join("typo.db").display());
    let mut wrong = Server::start(dir.path(), &[("ROTOMETER_DATABASE_URL", &url)]);
    assert_eq!(wrong.client("").get("/healthz").await.status, 200);
    assert!(wrong.terminate(Duration::from_secs(20)));
    assert!(stray.exists(), "the stray file is left alone");
    assert!(misplaced.exists(), "the misplaced file is left alone");
    assert_eq!(count_files(&dir.path().join("blobs")), 2, "only the stray files stay");
    assert_eq!(count_files(&dir.path().join("unreferenced")), stored, "nothing deleted");

    // Moved back, the right database serves the recording again.
    let from = dir.path().join("unreferenced");
    for a in std::fs::read_dir(&from).unwrap() {
        for b in std::fs::read_dir(a.unwrap().path()).unwrap() {
            let b = b.unwrap().path();
            for f in std::fs::read_dir(&b).unwrap() {
                let f = f.unwrap().path();
                let rel = f.strip_prefix(&from).unwrap();
                let to = dir.path().join("blobs").join(rel);
                std::fs::create_dir_all(to.parent().unwrap()).unwrap();
                std::fs::rename(&f, &to).unwrap();
            }
        }
    }
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let rec = up.json["recording"]["id"].as_str().unwrap();
    let result = c.get(&format!("/api/v1/recordings/{rec}/result")).await;
    assert_eq!(result.status, 200, "{}", result.text);
    assert_eq!(c.get(&format!("/api/v1/recordings/{rec}/heading")).await.status, 200);
}

/// After a crash the restarted server holds the data directory's lock, so a job still marked
/// running belongs to no live worker: it is picked up at once, not after its 30 s lease.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_left_running_by_a_crash_is_picked_up_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let mut server = Server::start(dir.path(), &[("ROTOMETER_JOB_LEASE_S", "30")]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "reclaim").await;
    let bytes = canonical_csv(8.0 * 3600.0, 50.0, 5.0, 12);
    let up = c.put_bytes(&fx.upload_path(&fx.participant_a), bytes).await;
    assert_eq!(up.status, 201, "{}", up.text);
    let job = up.json["job"]["id"].as_str().unwrap().to_string();
    c.wait_running(
        &job,
        Duration::from_secs(60),
        "the job finished before it could be interrupted",
    )
    .await;
    server.kill();

    let restarted = std::time::Instant::now();
    let server = Server::start(dir.path(), &[("ROTOMETER_JOB_LEASE_S", "30")]);
    let c = server.client(&admin);
    loop {
        let j = c.get(&format!("/api/v1/jobs/{job}")).await;
        if j.json["attempts"] == 2 {
            break;
        }
        assert!(
            restarted.elapsed() < Duration::from_secs(15),
            "not picked up again within 15 s of the restart (lease 30 s): {}",
            j.text
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let done = c.wait_job(&job, Duration::from_secs(120)).await;
    assert_eq!(done["state"], "succeeded", "{done}");
}

/// The object path of `key` under `root` (`ab/cd/<key>`).
fn object(root: &std::path::Path, key: &str) -> std::path::PathBuf {
    root.join(&key[0..2]).join(&key[2..4]).join(key)
}

/// A kill between storing an upload's file and registering it leaves the file without a row:
/// the next start sets it aside, and uploading the same bytes again keeps one copy, not two.
/// A set-aside file that the database refers to again (a restored database) is moved back.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_file_left_by_a_killed_upload_is_kept_once_and_referenced_files_come_back() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let bytes = canonical_csv(20.0, 50.0, 5.0, 13);
    let key = sha256_hex(&bytes);
    let blobs = dir.path().join("blobs");
    let aside = dir.path().join("unreferenced");
    // What the killed upload left: its file in the store, no row.
    {
        let server = Server::start(dir.path(), &[]);
        drop(server);
    }
    std::fs::create_dir_all(object(&blobs, &key).parent().unwrap()).unwrap();
    std::fs::write(object(&blobs, &key), &bytes).unwrap();

    let mut server = Server::start(dir.path(), &[]);
    assert!(
        object(&aside, &key).exists(),
        "the file without a row was not set aside"
    );
    assert!(!object(&blobs, &key).exists());
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "orphans").await;
    let up = c.put_bytes(&fx.upload_path(&fx.participant_a), bytes.clone()).await;
    assert_eq!(up.status, 201, "{}", up.text);
    assert!(object(&blobs, &key).exists());
    assert!(!object(&aside, &key).exists(), "two copies of the same bytes");
    let done = c
        .wait_job(up.json["job"]["id"].as_str().unwrap(), Duration::from_secs(120))
        .await;
    assert_eq!(done["state"], "succeeded", "{done}");

    // The recording's file set aside (as an older start of a wrong database would have): the
    // next start, whose database refers to it, moves it back.
    assert!(server.terminate(Duration::from_secs(20)));
    std::fs::create_dir_all(object(&aside, &key).parent().unwrap()).unwrap();
    std::fs::rename(object(&blobs, &key), object(&aside, &key)).unwrap();
    let server = Server::start(dir.path(), &[]);
    assert!(object(&blobs, &key).exists(), "a referenced file stayed set aside");
    assert!(!object(&aside, &key).exists());
    let c = server.client(&admin);
    let rec = up.json["recording"]["id"].as_str().unwrap();
    let again = c
        .post(&format!("/api/v1/recordings/{rec}/analyses"), serde_json::json!({}))
        .await;
    assert!(again.status == 201 || again.status == 202, "{}", again.text);
    let done = c
        .wait_job(
            again.json["id"].as_str().or(again.json["job"]["id"].as_str()).unwrap(),
            Duration::from_secs(120),
        )
        .await;
    assert_eq!(done["state"], "succeeded", "{done}");
}
