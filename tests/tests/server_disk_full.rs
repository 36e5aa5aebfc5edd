//! A full disk answers 507 (problem+json, naming what ran out), never 500; `/healthz` says so;
//! nothing half-written stays behind; and the server serves again once space is freed.
//!
//! The server runs on a small tmpfs of its own: `unshare -rm` gives it a private mount (and
//! user) namespace, so no root is needed and nothing is left mounted. The test fills that
//! file system through `/proc/PID/root`, the server's view of the file tree.

use rotometer_e2e::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Size of the server's file system.
const TMPFS_SIZE: &str = "12m";
/// The server's reserve (`ROTOMETER_MIN_FREE_BYTES`).
const RESERVE_BYTES: u64 = 2 * 1024 * 1024;

/// Starts `rotometer serve` on a fresh tmpfs mounted at `dir` in a namespace of its own; the
/// admin token is created in there too and written to `token_file`.
fn start_on_tmpfs(dir: &Path, token_file: &Path, reserve: u64) -> Server {
    let script = r#"mount -t tmpfs -o size="$1" tmpfs "$2" && "$3" token create --admin --data-dir "$2" > "$4" && exec "$3" serve --bind 127.0.0.1:0 --data-dir "$2""#;
    let mut cmd = Command::new("unshare");
    cmd.args(["-rm", "sh", "-c", script, "sh", TMPFS_SIZE])
        .arg(dir)
        .arg(binary())
        .arg(token_file)
        .env("ROTOMETER_WEB_DIR", dir.join("no-web"))
        .env("ROTOMETER_MIN_FREE_BYTES", reserve.to_string())
        .env("RUST_LOG", "warn");
    Server::spawn(cmd, dir)
}

/// The server's data directory as this process can reach it.
fn seen_from_here(server: &Server, dir: &Path) -> PathBuf {
    PathBuf::from(format!("/proc/{}/root", server.pid())).join(dir.strip_prefix("/").unwrap())
}

/// Writes zeros into `path` until the file system is full.
fn fill(path: &Path) {
    use std::io::Write;
    let mut f = std::fs::File::create(path).unwrap();
    let block = vec![0u8; 256 * 1024];
    loop {
        if let Err(e) = f.write_all(&block) {
            assert_eq!(e.raw_os_error(), Some(28), "filling: {e}");
            break;
        }
    }
    // The last partial block, byte by byte.
    while f.write_all(&[0]).is_ok() {}
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_disk_answers_507_and_the_server_recovers() {
    let outer = tempfile::tempdir().unwrap();
    let dir = outer.path().join("data");
    std::fs::create_dir(&dir).unwrap();
    let token_file = outer.path().join("token");
    let server = start_on_tmpfs(&dir, &token_file, RESERVE_BYTES);
    let token = std::fs::read_to_string(&token_file)
        .unwrap()
        .lines()
        .last()
        .unwrap()
        .trim()
        .to_string();
    let c = server.client(&token);
    let data = seen_from_here(&server, &dir);
    assert!(
        data.join("rotometer.db").exists(),
        "{} is not the server's view",
        data.display()
    );

    let f = Fixture::create(&c, "disk").await;
    let rec = shared_data("mobilised-lab-ha001/HA_001_Test5_Trial1.csv");
    let first = c
        .put_bytes(&f.upload_path(&f.participant_a), std::fs::read(&rec).unwrap())
        .await;
    assert_eq!(first.status, 201, "{}", first.text);
    let job = c
        .wait_job(
            first.json["job"]["id"].as_str().unwrap(),
            std::time::Duration::from_secs(120),
        )
        .await;
    assert_eq!(job["state"], "succeeded", "{job}");
    let h = c.get("/healthz").await;
    assert_eq!(h.status, 200, "{}", h.text);
    assert_eq!(h.json["disk_full"], false);

    // An upload larger than the free space is refused before it starts.
    let free = h.json["free_bytes"].as_u64().unwrap();
    let big = canonical_csv((free / 60) as f64 / 100.0 + 60.0, 100.0, 0.0, 7);
    assert!(big.len() as u64 > free, "{} bytes for {free} free", big.len());
    let r = c.put_bytes(&f.upload_path(&f.participant_a), big).await;
    let detail = r.problem(507);
    assert!(
        detail.contains("disk is full") && detail.contains("nothing was stored"),
        "{detail}"
    );

    fill(&data.join("filler"));
    let h = c.get("/healthz").await;
    assert_eq!(h.status, 503, "{}", h.text);
    assert_eq!(h.json["disk_full"], true, "{}", h.text);
    // The health check's own write fails too: it is a real durable write, not a read.
    assert!(h.json["database"].as_str().unwrap().contains("does not take a write"), "{}", h.text);
    assert!(h.json["error"].as_str().unwrap().contains("full"), "{}", h.text);

    // Uploads and small writes: 507, never 500.
    let small = canonical_csv(30.0, 100.0, 0.0, 8);
    let r = c.put_bytes(&f.upload_path(&f.participant_a), small.clone()).await;
    assert!(r.problem(507).contains("full"), "{}", r.text);
    let r = c
        .post(
            &format!("/api/v1/studies/{}/participants", f.study),
            serde_json::json!({"code": "P-FULL"}),
        )
        .await;
    assert!(r.problem(507).contains("full"), "{}", r.text);
    let r = c.get(&format!("/api/v1/studies/{}/recordings", f.study)).await;
    assert_eq!(r.status, 200, "reads go on: {}", r.text);
    assert_staging_empties(&data).await;

    // Space freed: everything works again, and what was refused was not registered.
    std::fs::remove_file(data.join("filler")).unwrap();
    let h = c.get("/healthz").await;
    assert_eq!(h.status, 200, "{}", h.text);
    let r = c.put_bytes(&f.upload_path(&f.participant_a), small).await;
    assert_eq!(r.status, 201, "{}", r.text);
    let p = c
        .post(
            &format!("/api/v1/studies/{}/participants", f.study),
            serde_json::json!({"code": "P-FULL"}),
        )
        .await;
    assert_eq!(p.status, 201, "{}", p.text);
    let list = c.get(&format!("/api/v1/studies/{}/recordings", f.study)).await;
    assert_eq!(list.json["items"].as_array().unwrap().len(), 2, "{}", list.text);
}
