//! SIGTERM is answered within the grace period even while a client trickles an upload: the
//! stop must fit in the container's `stop_grace_period`, or the process is killed mid-write.
//! The cut-off upload registers nothing and leaves no staging file after the next start.

use rotometer_e2e::*;
use std::io::Write;
use std::time::{Duration, Instant};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_trickled_upload_does_not_hold_the_stop_past_the_grace_period() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let grace_s = 2.0;
    let mut server = Server::start(dir.path(), &[("ROTOMETER_SHUTDOWN_GRACE_S", "2")]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "shutdown").await;
    let addr = server.base.trim_start_matches("http://").to_string();
    let path = fx.upload_path(&fx.participant_a);

    let body = canonical_csv(600.0, 100.0, 0.0, 1);
    let trickle = std::thread::spawn(move || {
        let mut tcp = std::net::TcpStream::connect(&addr).unwrap();
        write!(
            tcp,
            "PUT {path} HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {admin}\r\nContent-Length: {}\r\n\r\n",
            body.len()
        )
        .unwrap();
        // 1 KiB every 100 ms: alive (far inside the idle timeout) but nowhere near done.
        for chunk in body.chunks(1024) {
            if tcp.write_all(chunk).is_err() {
                return true;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        false
    });
    tokio::time::sleep(Duration::from_millis(1500)).await;
    let asked = Instant::now();
    assert!(
        server.terminate(Duration::from_secs(30)),
        "the server did not exit cleanly"
    );
    let took = asked.elapsed().as_secs_f64();
    assert!(
        took < grace_s + 3.0,
        "the stop took {took:.1} s with a {grace_s} s grace period"
    );
    assert!(trickle.join().unwrap(), "the trickling client was never cut off");

    let server = Server::start(dir.path(), &[]);
    let c = server.client(&c.token);
    let list = c.get(&format!("/api/v1/studies/{}/recordings", fx.study)).await;
    assert_eq!(list.json["items"].as_array().unwrap().len(), 0, "{}", list.text);
    assert_staging_empties(dir.path()).await;
}
