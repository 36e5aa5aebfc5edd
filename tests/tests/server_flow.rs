//! The whole flow as a user does it, against the real binary: token, study, cohorts,
//! participants, device, profile JSON, uploads (real shared sample and a synthetic file),
//! duplicate upload, jobs, results equal to the offline `rotometer analyze --json`, summaries,
//! comparison, exports, OpenAPI, health.

use rotometer_e2e::*;
use serde_json::json;
use std::time::Duration;

const JOB_TIMEOUT: Duration = Duration::from_secs(120);

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn full_flow_matches_offline_analysis() {
    let dir = tempfile::tempdir().unwrap();
    let token = create_admin_token(dir.path());
    assert!(token.starts_with("rtm_"), "token: {token}");
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&token);

    let h = c.get("/healthz").await;
    assert_eq!(h.status, 200);
    assert_eq!(h.json["status"], "ok");
    let doc = c.with_token("").get("/api/openapi.json").await;
    assert_eq!(doc.status, 200);
    for p in [
        "/api/v1/studies",
        "/api/v1/studies/{study}/participants/{participant}/recordings",
        "/api/v1/jobs/{job}",
        "/api/v1/recordings/{recording}/result",
        "/api/v1/studies/{study}/cohorts/{cohort}/summary",
        "/api/v1/studies/{study}/compare",
        "/api/v1/studies/{study}/export/turns.csv",
    ] {
        assert!(doc.json["paths"].get(p).is_some(), "OpenAPI lacks {p}");
    }

    let fx = Fixture::create(&c, "flow").await;

    // An identity profile JSON for the device, valid from before the recordings.
    let profile = json!({
        "schema_version": 1, "device_id": "DEV-1",
        "accelerometer": {"k": [[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]], "b": [0.0,0.0,0.0]},
        "gyroscope": {"k": [[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]], "b": [0.0,0.0,0.0]}
    });
    let r = c
        .send(
            c.http
                .post(c.url(&format!(
                    "/api/v1/devices/{}/calibrations?valid_from=2024-04-20",
                    fx.device
                )))
                .json(&profile),
        )
        .await;
    assert_eq!(r.status, 201, "{}", r.text);
    let profile_id = r.json["profile"]["id"].as_str().unwrap().to_string();
    assert_eq!(r.json["profile"]["version"], 1);

    // The real shared sample, to participant A.
    let real = shared_data("mobilised-lab-ha001/HA_001_Test11_Trial1.csv");
    let bytes = std::fs::read(&real).unwrap();
    let path = format!(
        "{}?method=imu&file_name=HA_001_Test11_Trial1.csv",
        fx.upload_path(&fx.participant_a)
    );
    let up = c
        .send(
            c.http
                .put(c.url(&path))
                .header("x-content-sha256", sha256_hex(&bytes))
                .body(bytes.clone()),
        )
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    assert_eq!(up.json["duplicate"], false);
    assert_eq!(up.json["recording"]["sha256"], sha256_hex(&bytes));
    assert_eq!(up.json["recording"]["size_bytes"], bytes.len());
    let rec = up.json["recording"]["id"].as_str().unwrap().to_string();
    let job = up.json["job"]["id"].as_str().unwrap().to_string();

    // The same bytes again: 200 with the existing recording, no new job.
    let dup = c.put_bytes(&path, bytes.clone()).await;
    assert_eq!(dup.status, 200, "{}", dup.text);
    assert_eq!(dup.json["duplicate"], true);
    assert_eq!(dup.json["recording"]["id"], rec.as_str());
    assert_eq!(dup.json["job"]["id"], job.as_str());
    // The same bytes for another participant, or with another device: a mix-up, 409 naming the
    // recording that has them and its owner; nothing registered for the second one.
    let other = c.put_bytes(&fx.upload_path(&fx.participant_b), bytes.clone()).await;
    let detail = other.problem(409);
    assert!(detail.contains("'P001'") && detail.contains(&rec), "{detail}");
    let dev2 = c
        .create(
            &format!("/api/v1/studies/{}/devices", fx.study),
            json!({"serial": "DEV-2", "model": "sim"}),
        )
        .await;
    let other = c
        .put_bytes(
            &format!("{path}&device={}", dev2["id"].as_str().unwrap()),
            bytes.clone(),
        )
        .await;
    let detail = other.problem(409);
    assert!(detail.contains("'DEV-2'") && detail.contains(&rec), "{detail}");
    let listed = c
        .get(&format!(
            "/api/v1/studies/{}/recordings?participant={}",
            fx.study, fx.participant_b
        ))
        .await;
    assert_eq!(
        listed.json["items"].as_array().map(Vec::len),
        Some(0),
        "{}",
        listed.text
    );

    let done = c.wait_job(&job, JOB_TIMEOUT).await;
    assert_eq!(done["state"], "succeeded", "{done}");
    assert_eq!(done["progress"], 1.0);
    assert!(
        done["result"]["url"]
            .as_str()
            .unwrap()
            .starts_with(&format!("/api/v1/recordings/{rec}/result")),
        "{done}"
    );

    let res = c.get(&format!("/api/v1/recordings/{rec}/result")).await;
    assert_eq!(res.status, 200, "{}", res.text);
    let offline = offline_analyze(&real, &["--method", "imu"]);
    // The whole document, exactly (only provenance, the file label and the server's
    // calibration warning differ by design).
    assert_same_report(&res.json, &offline);
    assert!(
        offline["ambulation"].is_object(),
        "ambulation is on by default: {}",
        offline["ambulation"]
    );
    assert_eq!(res.json["input"]["source"], "HA_001_Test11_Trial1.csv");
    assert_eq!(up.json["recording"]["format"], "canonical_csv");
    // Provenance: the file, the job, the algorithm, and no profile (the recording has no device
    // serial in the file and none was given), with a warning saying so.
    let prov = &res.json["provenance"];
    assert_eq!(prov["job_id"], job.as_str());
    assert_eq!(prov["sha256"], sha256_hex(&bytes));
    assert_eq!(prov["algorithm_version"], offline["method"]["algorithm_version"]);
    assert!(prov["calibration_profile_id"].is_null());
    assert!(prov["calibration_warning"].as_str().unwrap().contains("no device"));

    // A synthetic file naming DEV-1 in its header, to participant B: the device is matched by
    // serial and the profile valid at its start is used.
    let synth = canonical_csv(60.0, 50.0, 30.0, 7);
    let up2 = c
        .put_bytes(
            &format!("{}?method=imu", fx.upload_path(&fx.participant_b)),
            synth.clone(),
        )
        .await;
    assert_eq!(up2.status, 201, "{}", up2.text);
    assert_eq!(up2.json["recording"]["device_id"], fx.device.as_str());
    assert_eq!(up2.json["recording"]["start_time"], "2024-05-01T10:00:00Z");
    let rec2 = up2.json["recording"]["id"].as_str().unwrap().to_string();
    let done2 = c.wait_job(up2.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT).await;
    assert_eq!(done2["state"], "succeeded", "{done2}");
    assert_eq!(done2["calibration_profile_id"], profile_id.as_str());
    let res2 = c.get(&format!("/api/v1/recordings/{rec2}/result")).await;
    assert_eq!(res2.json["provenance"]["calibration_profile_id"], profile_id.as_str());
    assert!(res2.json["provenance"]["calibration_warning"].is_null());

    // Re-analysis with other parameters: a new job and a second result, both kept.
    let re = c
        .post(&format!("/api/v1/recordings/{rec}/analyses"), json!({"method": "raw"}))
        .await;
    assert_eq!(re.status, 201, "{}", re.text);
    let done3 = c.wait_job(re.json["id"].as_str().unwrap(), JOB_TIMEOUT).await;
    assert_eq!(done3["state"], "succeeded", "{done3}");
    let all = c.get(&format!("/api/v1/recordings/{rec}/results")).await;
    assert_eq!(all.json.as_array().unwrap().len(), 2);
    let latest = c.get(&format!("/api/v1/recordings/{rec}/result")).await;
    assert_eq!(latest.json["method"]["name"], "raw");
    let first_id = prov["result_id"].as_str().unwrap();
    let first = c
        .get(&format!("/api/v1/recordings/{rec}/result?result={first_id}"))
        .await;
    assert_eq!(first.json["method"]["name"], "imu");

    // Summaries from the stored results (newest result per recording).
    let ps = c
        .get(&format!(
            "/api/v1/studies/{}/participants/{}/summary",
            fx.study, fx.participant_a
        ))
        .await;
    assert_eq!(ps.status, 200, "{}", ps.text);
    assert_eq!(ps.json["recordings"], 1);
    let levels = ps.json["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 4);
    for l in levels {
        let key = l["level_deg"].to_string();
        assert_eq!(l["left"], latest.json["counts"][&key]["left"], "level {key}");
        assert_eq!(l["right"], latest.json["counts"][&key]["right"], "level {key}");
    }
    let cs = c
        .get(&format!("/api/v1/studies/{}/cohorts/{}/summary", fx.study, fx.cohort_a))
        .await;
    assert_eq!(cs.status, 200, "{}", cs.text);
    assert_eq!(cs.json["participants"], 1);
    assert_eq!(cs.json["levels"].as_array().unwrap().len(), 4);
    let cmp = c
        .get(&format!(
            "/api/v1/studies/{}/compare?a={}&b={}",
            fx.study, fx.cohort_a, fx.cohort_b
        ))
        .await;
    assert_eq!(cmp.status, 200, "{}", cmp.text);
    assert_eq!(cmp.json["participants_a"], 1);
    assert_eq!(cmp.json["participants_b"], 1);

    // Exports.
    let turns = c.get(&format!("/api/v1/studies/{}/export/turns.csv", fx.study)).await;
    assert_eq!(turns.status, 200);
    assert!(turns.content_type.starts_with("text/csv"));
    let n_turns = latest.json["turns"].as_array().unwrap().len() + res2.json["turns"].as_array().unwrap().len();
    assert_eq!(turns.text.lines().count(), n_turns + 1, "{}", turns.text);
    // Each counter event carries the whole turn it belongs to; the turn list has one row per
    // whole turn of the results.
    assert!(turns.text.lines().next().unwrap().ends_with(",turn_start_s,turn_end_s,turn_angle_deg,turn_duration_s,turn_peak_rate_dps,turn_mean_rate_dps,turn_steps,turn_level_deg"));
    let whole = latest.json["turn_list"].as_array().unwrap().len() + res2.json["turn_list"].as_array().unwrap().len();
    assert!(whole > 0, "the real walk has whole turns");
    let with_turn = turns.text.lines().skip(1).filter(|l| !l.ends_with(",,,,,,,")).count();
    assert!(with_turn > 0 && with_turn <= n_turns, "{}", turns.text);
    let list = c
        .get(&format!("/api/v1/studies/{}/export/turn_list.csv", fx.study))
        .await;
    assert_eq!(list.status, 200, "{}", list.text);
    assert_eq!(list.text.lines().count(), whole + 1, "{}", list.text);
    let summary = c.get(&format!("/api/v1/studies/{}/export/summary.csv", fx.study)).await;
    assert_eq!(summary.status, 200);
    assert!(
        summary
            .text
            .starts_with("participant_code,cohort,recordings,walking_hours,level_deg")
    );
    assert_eq!(summary.text.lines().count(), 1 + 2 * 4, "{}", summary.text);

    // Lists with pagination and filters.
    let list = c.get(&format!("/api/v1/studies/{}/recordings?limit=1", fx.study)).await;
    assert_eq!(list.json["items"].as_array().unwrap().len(), 1);
    assert_eq!(list.json["next_offset"], 1);
    let only_b = c
        .get(&format!(
            "/api/v1/studies/{}/recordings?cohort={}",
            fx.study, fx.cohort_b
        ))
        .await;
    assert_eq!(only_b.json["items"].as_array().unwrap().len(), 1);
    assert_eq!(only_b.json["items"][0]["id"], rec2.as_str());
    let dated = c
        .get(&format!(
            "/api/v1/studies/{}/recordings?from=2024-05-01&to=2024-05-02",
            fx.study
        ))
        .await;
    assert_eq!(dated.json["items"].as_array().unwrap().len(), 1);

    // The audit log recorded the uploads with request ids.
    let audit = c.audit(&fx.study).await;
    let uploads: Vec<_> = audit.iter().filter(|e| e["action"] == "recording.upload").collect();
    assert_eq!(uploads.len(), 2);
    assert!(
        uploads
            .iter()
            .all(|e| e["request_id"].as_str().is_some_and(|s| !s.is_empty()))
    );

    // Deleting a recording is an admin action, audited, and removes its stored file.
    let blobs_before = count_files(&dir.path().join("blobs"));
    assert_eq!(c.delete(&format!("/api/v1/recordings/{rec2}")).await.status, 204);
    assert_eq!(c.get(&format!("/api/v1/recordings/{rec2}")).await.status, 404);
    assert_eq!(
        count_files(&dir.path().join("blobs")),
        blobs_before - 2,
        "recording file and heading file removed"
    );
    assert!(
        c.audit(&fx.study)
            .await
            .iter()
            .any(|e| e["action"] == "recording.delete" && e["target"] == rec2.as_str())
    );

    // Graceful shutdown on SIGTERM.
    let mut server = server;
    assert!(
        server.terminate(Duration::from_secs(30)),
        "server did not stop cleanly on SIGTERM"
    );
}
