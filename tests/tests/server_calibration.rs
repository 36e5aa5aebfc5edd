//! Calibration from a session through the server: a simulated session (the core's session
//! simulator, with known sensor errors) uploaded to `POST /devices/{device}/calibrations` runs a
//! `calibrate` job whose success adds a profile version with its quality report — the same
//! profile `rotometer calibrate` computes offline from the same file — and the next recording
//! of the device is analysed with it. A session missing a face fails its job with the reason
//! and adds no version; a session of another device and a malformed file are refused at once.

use rotometer_core::calibration::sim_session::{SessionConfig, Step, protocol, simulate_session};
use rotometer_core::calibration::{Axis, Face};
use rotometer_core::formats::canonical_writer::CanonicalCsvWriter;
use rotometer_e2e::*;
use std::time::Duration;

const JOB_TIMEOUT: Duration = Duration::from_secs(120);
/// When the simulated session was recorded (written as the file's `# start_time`).
const SESSION_START: &str = "2024-04-25T09:00:00Z";

/// A simulated session as canonical CSV (with magnetometer), naming device `serial`.
fn session_csv(cfg: &SessionConfig, serial: &str) -> Vec<u8> {
    let sim = simulate_session(cfg);
    let mut meta = sim.meta.clone();
    meta.device_id = Some(serial.to_string());
    meta.start_time = Some(SESSION_START.to_string());
    let mut w = CanonicalCsvWriter::new(Vec::new(), &meta, true).unwrap();
    w.write(&sim.samples).unwrap();
    w.finish().unwrap()
}

async fn post_session(c: &Client, device: &str, bytes: Vec<u8>, query: &str) -> Reply {
    c.send(
        c.http
            .post(c.url(&format!("/api/v1/devices/{device}/calibrations?{query}")))
            .header("content-type", "text/csv")
            .body(bytes),
    )
    .await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_session_becomes_a_profile_version_and_a_broken_one_fails_with_its_reason() {
    let dir = tempfile::tempdir().unwrap();
    let token = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&token);
    let fx = Fixture::create(&c, "calibration").await;
    let cal_path = format!("/api/v1/devices/{}/calibrations", fx.device);

    // A good session of DEV-1.
    let good = session_csv(&SessionConfig::default(), "DEV-1");
    let good_file = dir.path().join("session.csv");
    std::fs::write(&good_file, &good).unwrap();
    let r = post_session(&c, &fx.device, good.clone(), "file_name=session.csv").await;
    assert_eq!(r.status, 201, "{}", r.text);
    assert!(r.json["profile"].is_null());
    assert_eq!(r.json["job"]["kind"], "calibrate");
    let job = c.wait_job(r.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT).await;
    assert_eq!(job["state"], "succeeded", "{job}");
    let profile_id = job["calibration_profile_id"]
        .as_str()
        .expect("the job names its profile")
        .to_string();

    let list = c.get(&cal_path).await;
    assert_eq!(list.status, 200, "{}", list.text);
    let items = list.json["items"].as_array().unwrap();
    assert_eq!(items.len(), 1, "{}", list.text);
    assert_eq!(items[0]["id"], profile_id.as_str());
    assert_eq!(items[0]["version"], 1);
    assert_eq!(items[0]["source"], "session");
    assert_eq!(items[0]["session_sha256"], sha256_hex(&good));
    let from = items[0]["valid_from"].as_str().unwrap();
    assert!(
        from.starts_with(&SESSION_START[..19]) && from.ends_with('Z'),
        "valid from the session's start: {from}"
    );
    assert_eq!(items[0]["magnetometer_passed"], true);

    let view = c.get(&format!("{cal_path}/{profile_id}")).await;
    assert_eq!(view.status, 200, "{}", view.text);
    let q = &view.json["quality"];
    assert_eq!(q["verdict"]["passed"], true, "{q}");
    assert!(q["blocks"].as_array().is_some_and(|b| b.len() >= 6 + 6), "{q}");
    // The blocks on a time line with their verdicts, as the dashboard's device page shows them.
    let timeline = q["timeline"].as_array().expect("a time line");
    assert_eq!(timeline.len(), q["blocks"].as_array().unwrap().len());
    let rotations: Vec<_> = timeline.iter().filter(|e| e["kind"] == "rotation").collect();
    assert_eq!(rotations.len(), 6, "{q}");
    assert!(rotations.iter().all(|e| e["verdict"] == "ok"), "{timeline:?}");
    assert!(q["repeat"].as_array().is_none_or(|r| r.is_empty()), "{q}");
    let p = &view.json["profile"];
    assert_eq!(p["device_id"], "DEV-1");
    assert!(p["created_at"].as_str().is_some_and(|t| t.ends_with('Z')), "{p}");
    assert!(
        p["tool_version"].as_str().is_some_and(|t| t.starts_with("rotometer ")),
        "{p}"
    );
    // The fit found the simulated errors (gyroscope z scale within 0.1 %)…
    let truth = SessionConfig::default().errors;
    let kzz = p["gyroscope"]["k"][2][2].as_f64().unwrap();
    assert!((kzz / truth.gyr_k[2][2] - 1.0).abs() < 0.001, "K_zz = {kzz}");
    // …and is exactly what `rotometer calibrate` computes offline from the same file.
    let out = std::process::Command::new(binary())
        .arg("calibrate")
        .arg(&good_file)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let offline: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "accelerometer",
        "gyroscope",
        "magnetometer",
        "device_id",
        "calibrated_at",
    ] {
        assert_eq!(p[key], offline[key], "server and offline profile '{key}' differ");
    }
    assert_eq!(*q, offline["quality"], "quality reports differ");

    // A recording of DEV-1 after the session is analysed with the new profile, MARG by default
    // (its magnetometer passed).
    let rec = c
        .put_bytes(&fx.upload_path(&fx.participant_a), canonical_csv(30.0, 50.0, 20.0, 3))
        .await;
    assert_eq!(rec.status, 201, "{}", rec.text);
    let done = c.wait_job(rec.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT).await;
    assert_eq!(done["state"], "succeeded", "{done}");
    assert_eq!(done["calibration_profile_id"], profile_id.as_str());
    assert_eq!(done["method"], "marg", "the job says which method ran: {done}");
    let res = c
        .get(&format!(
            "/api/v1/recordings/{}/result",
            rec.json["recording"]["id"].as_str().unwrap()
        ))
        .await;
    assert_eq!(res.json["method"]["name"], "marg", "{}", res.json["method"]);
    assert_eq!(res.json["method"]["calibration"]["device_id"], "DEV-1");

    // A session missing a face (the cube never put down with −z up): the job fails, naming the
    // reason, and no profile version is added.
    let steps: Vec<Step> = protocol(10.0)
        .into_iter()
        .filter(|s| *s != Step::Place(Face::new(Axis::Z, false)))
        .collect();
    let broken = session_csv(
        &SessionConfig {
            steps,
            seed: 2,
            ..SessionConfig::default()
        },
        "DEV-1",
    );
    let r = post_session(&c, &fx.device, broken, "file_name=broken.csv").await;
    assert_eq!(r.status, 201, "{}", r.text);
    let job = c.wait_job(r.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT).await;
    assert_eq!(job["state"], "failed", "{job}");
    let error = job["error"].as_str().unwrap();
    assert!(
        error.contains("broken.csv") && error.contains("missing_face") && error.contains("-z"),
        "{error}"
    );
    // … and which protocol step to repeat.
    assert!(error.contains("repeat step 1, the six faces"), "{error}");
    assert_eq!(job["attempts"], 1, "bad input is not retried");
    assert_eq!(c.get(&cal_path).await.json["items"].as_array().unwrap().len(), 1);

    // A session of another device is refused before a job is queued.
    let other = session_csv(&SessionConfig::default(), "OTHER-7");
    let r = post_session(&c, &fx.device, other, "").await;
    assert!(r.problem(422).contains("OTHER-7"));
    // A malformed session file: 422 with the line and field.
    let text = String::from_utf8(good.clone()).unwrap();
    let line = text.lines().position(|l| l.starts_with("1.")).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[line] = "1.000000,0.1,zero,1.0,0,0,0,20,0,-40";
    let bad = (lines.join("\n") + "\n").into_bytes();
    let r = post_session(&c, &fx.device, bad, "file_name=bad.csv").await;
    let detail = r.problem(422);
    assert!(detail.contains("bad.csv"), "{detail}");
    assert_eq!(r.json["issues"][0]["line"], line + 1, "{}", r.text);
    // Bad options are refused before the body is read. (A small body: the server answers
    // without reading it and closes, so a client still writing megabytes may see a broken pipe
    // instead of the answer — that race made this test flaky with the whole session.)
    let head = good[..good.len().min(4096)].to_vec();
    assert!(
        post_session(&c, &fx.device, head, "turns=0")
            .await
            .problem(400)
            .contains("turns")
    );
    assert_eq!(c.get(&cal_path).await.json["items"].as_array().unwrap().len(), 1);
}
