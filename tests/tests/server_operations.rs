//! Operations: unusable settings stop `serve` before it starts, every request is logged with
//! its request id, and `/healthz` fails when the database cannot be read.

use rotometer_e2e::*;
use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};

#[test]
fn unusable_settings_stop_serve_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    for (var, value) in [
        ("ROTOMETER_JOB_LEASE_S", "0"),
        ("ROTOMETER_SHUTDOWN_GRACE_S", "inf"),
        ("ROTOMETER_WORKERS", "5000"),
    ] {
        let out = Command::new(binary())
            .args(["serve", "--bind", "127.0.0.1:0", "--data-dir"])
            .arg(dir.path())
            .env(var, value)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{var}={value} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(var), "{var}: {err}");
        assert!(
            String::from_utf8_lossy(&out.stdout).is_empty(),
            "{var}: it started listening"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn requests_are_logged_with_their_ids_and_healthz_reads_the_database() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(binary())
        .args(["serve", "--bind", "127.0.0.1:0", "--data-dir"])
        .arg(dir.path())
        .env("ROTOMETER_WEB_DIR", dir.path().join("no-web"))
        .env("ROTOMETER_LOG_FORMAT", "json")
        .env("RUST_LOG", "info")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    let base = line.trim().strip_prefix("listening on ").expect(&line).to_string();
    let http = reqwest::Client::new();
    let r = http
        .get(format!("{base}/healthz"))
        .header("x-request-id", "ops-test-42")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.headers()["x-request-id"], "ops-test-42");

    // The database file emptied under the running server: every query fails, and so does
    // the health check.
    for f in ["rotometer.db", "rotometer.db-wal"] {
        std::fs::write(dir.path().join(f), b"").unwrap();
    }
    let r = http.get(format!("{base}/healthz")).send().await.unwrap();
    assert_eq!(r.status(), 503, "{}", r.text().await.unwrap());

    let _ = child.kill();
    let _ = child.wait();
    let mut log = String::new();
    child.stderr.take().unwrap().read_to_string(&mut log).unwrap();
    let request_line = log
        .lines()
        .find(|l| l.contains("ops-test-42") && l.contains("\"status\":200"))
        .unwrap_or_else(|| panic!("no line for the request in the log:\n{log}"));
    assert!(request_line.contains("/healthz"), "{request_line}");
}
