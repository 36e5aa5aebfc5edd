//! An answered write is never lost: health checks, outside SQLite clients and a backup while
//! writes go on, then SIGKILL and a restart — every write that was answered is there, and the
//! database passes `PRAGMA integrity_check`.
//!
//! What this guards against: closing any descriptor of the database file releases every POSIX
//! lock the process holds on it. A health check that opened `rotometer.db` with `std::fs` did
//! that; the next outside client to close took itself for the last user, checkpointed and
//! deleted the WAL the server kept writing into, and studies answered 201 were gone after a
//! crash.

use rotometer_e2e::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// An outside client: opens the database, reads, runs SQLite's online backup into a scratch
/// file (what `sqlite3 rotometer.db ".backup …"` does) and closes.
const OUTSIDE_CLIENT: &str = r#"
import sqlite3, sys
src = sqlite3.connect(sys.argv[1], timeout=30)
n = src.execute("SELECT COUNT(*) FROM studies").fetchone()[0]
dst = sqlite3.connect(sys.argv[2])
src.backup(dst)
dst.close()
src.close()
print(n)
"#;

const INTEGRITY: &str = r#"
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
print(c.execute("PRAGMA integrity_check").fetchone()[0], c.execute("SELECT COUNT(*) FROM studies").fetchone()[0])
c.close()
"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn answered_writes_survive_health_checks_outside_clients_a_backup_and_a_kill() {
    let dir = tempfile::tempdir().unwrap();
    let scratch = tempfile::tempdir().unwrap();
    let token = create_admin_token(dir.path());
    let mut server = Server::start(dir.path(), &[]);
    let c = server.client(&token);
    let db = dir.path().join("rotometer.db");
    let stop = Arc::new(AtomicBool::new(false));

    let checks = Arc::new(AtomicUsize::new(0));
    let health = tokio::spawn({
        let (c, stop, checks) = (c.clone(), stop.clone(), checks.clone());
        async move {
            while !stop.load(Ordering::Relaxed) {
                let h = c.with_token("").get("/healthz").await;
                assert_eq!(h.status, 200, "health check failed during writes: {}", h.text);
                assert_eq!(h.json["database"], "ok", "{}", h.text);
                checks.fetch_add(1, Ordering::Relaxed);
                tokio::time::sleep(Duration::from_millis(15)).await;
            }
        }
    });
    let outside = std::thread::spawn({
        let (stop, db, scratch) = (stop.clone(), db.clone(), scratch.path().to_path_buf());
        move || {
            let mut runs = 0;
            while !stop.load(Ordering::Relaxed) || runs < 3 {
                let copy = scratch.join(format!("outside-{runs}.db"));
                python(OUTSIDE_CLIENT, &[db.to_str().unwrap(), copy.to_str().unwrap()]);
                runs += 1;
            }
            runs
        }
    });

    let mut answered = Vec::new();
    let mut before_backup = 0;
    let backup = scratch.path().join("backup.db");
    for i in 0..60 {
        let r = c
            .post("/api/v1/studies", serde_json::json!({"name": format!("study {i}")}))
            .await;
        assert_eq!(r.status, 201, "{}", r.text);
        answered.push(r.json["id"].as_str().unwrap().to_string());
        if i == 30 {
            before_backup = answered.len();
            let (data_dir, out) = (dir.path().to_path_buf(), backup.clone());
            let st = tokio::task::spawn_blocking(move || {
                std::process::Command::new(binary())
                    .args(["backup", "--data-dir"])
                    .arg(&data_dir)
                    .arg("--out")
                    .arg(&out)
                    .output()
                    .unwrap()
            })
            .await
            .unwrap();
            assert!(st.status.success(), "backup: {}", String::from_utf8_lossy(&st.stderr));
            assert!(String::from_utf8_lossy(&st.stdout).contains("integrity ok"));
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    stop.store(true, Ordering::Relaxed);
    health.await.unwrap();
    let runs = outside.join().unwrap();
    assert!(runs >= 3 && checks.load(Ordering::Relaxed) >= 10, "{runs} outside runs");
    // The outside clients closed while the server still had the database open: a client that
    // took itself for the last user would have deleted the WAL.
    assert!(
        dir.path().join("rotometer.db-wal").exists(),
        "the WAL of the running server is gone"
    );
    // The backup never overwrites, and holds what was answered before it started.
    let again = std::process::Command::new(binary())
        .args(["backup", "--data-dir"])
        .arg(dir.path())
        .arg("--out")
        .arg(&backup)
        .output()
        .unwrap();
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("never overwrites"));

    server.kill();
    let stopped = python(INTEGRITY, &[db.to_str().unwrap()]);
    assert_eq!(stopped.split_whitespace().next(), Some("ok"), "{stopped}");
    let in_backup = python(INTEGRITY, &[backup.to_str().unwrap()]);
    let mut words = in_backup.split_whitespace();
    assert_eq!(words.next(), Some("ok"), "{in_backup}");
    let n: usize = words.next().unwrap().parse().unwrap();
    assert!(
        n >= before_backup,
        "the backup holds {n} studies, {before_backup} were answered before it"
    );

    let server = Server::start(dir.path(), &[]);
    let c = server.client(&token);
    for id in &answered {
        let r = c.get(&format!("/api/v1/studies/{id}")).await;
        assert_eq!(
            r.status, 200,
            "study {id}, answered 201, is gone after the restart: {}",
            r.text
        );
    }
}
