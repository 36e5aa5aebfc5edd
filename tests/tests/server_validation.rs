//! Validation on a known path through the server (docs/validation.md §5, docs/server.md): a
//! reduced paper-path walked by two simulated subjects, the map's reference path stored, a
//! `validate` job over both uploaded recordings with the device's calibration profile — and the
//! stored report is exactly `rotometer validate --json` on the same files and options. Plus the
//! refusals: a bad reference path (422 naming the field), recordings and reference paths of
//! another study (404), a viewer starting a validation (403), bad parameters (400), and a
//! recording the job cannot analyse (the job fails with the reason).

use rotometer_core::sim::{PathElement, Scenario, SimOptions, preset, write_recording};
use rotometer_core::validation::campaign::reference_from_map;
use rotometer_e2e::*;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

const JOB_TIMEOUT: Duration = Duration::from_secs(180);
/// Turns of the paper path kept in the reduced path: a left run of four corners (a 360° left),
/// a right, a left, two rights (a 180° right) — about 2 min of walking.
const TURNS_KEPT: usize = 8;
/// Standing at the end, s: DTW fixes both ends, so recording and path end together.
const END_PAUSE_S: f64 = 5.0;

/// The paper-path preset cut after [`TURNS_KEPT`] turns, ending with a short walk and a pause.
fn reduced_paper_path(seed: u64) -> Scenario {
    let mut sc = preset("paper-path").expect("the paper-path preset exists");
    let mut turns = 0;
    let mut path = Vec::new();
    for e in sc.path {
        if turns == TURNS_KEPT {
            break;
        }
        if matches!(e, PathElement::Turn { .. }) {
            turns += 1;
        }
        path.push(e);
    }
    path.push(PathElement::Walk {
        duration_s: None,
        distance_m: Some(8.0),
    });
    path.push(PathElement::Pause {
        duration_s: END_PAUSE_S,
        posture: Default::default(),
    });
    sc.path = path;
    sc.name = "valpath".into();
    sc.seed = seed;
    sc
}

/// Runs `rotometer validate --json ARGS` in `dir` (so recordings named relatively are labelled
/// as the server labels them: by file name) and returns its document.
fn offline_validate(dir: &Path, args: &[&str]) -> serde_json::Value {
    let out = Command::new(binary())
        .current_dir(dir)
        .arg("validate")
        .arg("--json")
        .args(args)
        .output()
        .expect("running rotometer validate");
    assert!(
        out.status.success(),
        "offline validate failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("validate --json prints JSON")
}

/// Total error rate and counts of one method at one level of a recording's report.
fn level_total<'a>(rec: &'a serde_json::Value, method: &str, level: &str) -> &'a serde_json::Value {
    let m = rec["methods"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["method"] == method)
        .unwrap_or_else(|| panic!("no method {method} in {rec}"));
    &m["classification"]["levels"][level]["total"]
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stored_validation_equals_offline_validate_and_bad_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path().join("work");
    std::fs::create_dir_all(&work).unwrap();
    let data = dir.path().join("data");
    let token = create_admin_token(&data);
    let server = Server::start(&data, &[]);
    let c = server.client(&token);
    let fx = Fixture::create(&c, "validation").await;

    // Two subjects walk the reduced path with the same device; its calibration profile is the
    // one a calibration session of that device gives (the simulator's estimate).
    let mut profile = None;
    let mut files = Vec::new();
    for seed in [1u64, 2] {
        let sc = reduced_paper_path(seed);
        let name = format!("subject{seed}.csv");
        let file = std::fs::File::create(work.join(&name)).unwrap();
        let (truth, _) = write_recording(&sc, SimOptions::default(), std::io::BufWriter::new(file)).unwrap();
        profile.get_or_insert(truth.estimated_calibration_profile);
        files.push(name);
    }
    let mut profile = profile.unwrap();
    profile.device_id = Some("DEV-1".into()); // the fixture's device serial
    let profile_json = serde_json::to_string_pretty(&profile).unwrap();
    std::fs::write(work.join("cal.json"), &profile_json).unwrap();
    let reference = reference_from_map(&reduced_paper_path(1));
    let reference_json = reference.to_json();
    std::fs::write(work.join("path.json"), &reference_json).unwrap();

    let cal = c
        .send(
            c.http
                .post(c.url(&format!(
                    "/api/v1/devices/{}/calibrations?valid_from=2000-01-01T00:00:00Z",
                    fx.device
                )))
                .header("content-type", "application/json")
                .body(profile_json.clone()),
        )
        .await;
    assert_eq!(cal.status, 201, "{}", cal.text);
    assert_eq!(
        cal.json["profile"]["magnetometer_passed"], true,
        "the simulated device's magnetometer calibration passes: {}",
        cal.text
    );
    let mut rec_ids = Vec::new();
    for name in &files {
        let bytes = std::fs::read(work.join(name)).unwrap();
        let up = c
            .put_bytes(
                &format!(
                    "{}?device={}&file_name={name}",
                    fx.upload_path(&fx.participant_a),
                    fx.device
                ),
                bytes,
            )
            .await;
        assert_eq!(up.status, 201, "{}", up.text);
        rec_ids.push(up.json["recording"]["id"].as_str().unwrap().to_string());
    }

    // The reference path: stored, summarised, listed, read back.
    let paths_url = format!("/api/v1/studies/{}/reference-paths", fx.study);
    let created = c
        .send(
            c.http
                .post(c.url(&paths_url))
                .header("content-type", "application/json")
                .body(reference_json.clone()),
        )
        .await;
    assert_eq!(created.status, 201, "{}", created.text);
    let rp = created.json.clone();
    let rp_id = rp["id"].as_str().unwrap().to_string();
    assert_eq!(rp["study_id"], fx.study.as_str());
    assert_eq!(rp["name"], "valpath");
    assert_eq!(rp["turns"], TURNS_KEPT as u64);
    assert!(rp["legs"].as_u64().unwrap() > TURNS_KEPT as u64, "{rp}");
    assert!(rp["path"].is_null(), "the create answer has no path body: {rp}");
    let listed = c.get(&paths_url).await;
    assert_eq!(listed.status, 200, "{}", listed.text);
    assert_eq!(listed.json["items"][0]["id"], rp_id.as_str());
    let one = c.get(&format!("{paths_url}/{rp_id}")).await;
    assert_eq!(one.status, 200, "{}", one.text);
    let stored: serde_json::Value = serde_json::from_str(&reference_json).unwrap();
    assert_eq!(one.json["path"], stored, "the stored path is the uploaded one");

    // The validation job, with the options passed through.
    let vals_url = format!("/api/v1/studies/{}/validations", fx.study);
    let started = c
        .post(
            &vals_url,
            serde_json::json!({
                "reference_path_id": rp_id,
                "recordings": rec_ids,
                "methods": ["marg", "imu", "raw"],
                "tolerance_s": 2.5,
                "band_fraction": 0.2,
            }),
        )
        .await;
    assert_eq!(started.status, 201, "{}", started.text);
    let val_id = started.json["validation"]["id"].as_str().unwrap().to_string();
    assert_eq!(started.json["job"]["kind"], "validate");
    assert!(started.json["validation"]["report"].is_null());
    assert_eq!(started.json["validation"]["recordings"], serde_json::json!(rec_ids));
    let job_id = started.json["job"]["id"].as_str().unwrap();
    let done = c.wait_job(job_id, JOB_TIMEOUT).await;
    assert_eq!(done["state"], "succeeded", "{done}");
    assert_eq!(
        done["validation"]["id"],
        val_id.as_str(),
        "the job links its validation"
    );
    assert_eq!(
        done["validation"]["url"],
        format!("/api/v1/validations/{val_id}").as_str()
    );
    let got = c.get(&format!("/api/v1/validations/{val_id}")).await;
    assert_eq!(got.status, 200, "{}", got.text);
    assert_eq!(got.json["state"], "succeeded");
    assert_eq!(got.json["reference_path_id"], rp_id.as_str());
    assert_eq!(got.json["params"]["tolerance_s"], 2.5);
    assert_eq!(got.json["params"]["methods"], serde_json::json!(["marg", "imu", "raw"]));
    let report = &got.json["report"];

    // Exactly what the command prints for the same files and options.
    let offline = offline_validate(
        &work,
        &[
            "--path",
            "path.json",
            "--calibration",
            "cal.json",
            "--method",
            "marg,imu,raw",
            "--tolerance-s",
            "2.5",
            "--band-fraction",
            "0.2",
            &files[0],
            &files[1],
        ],
    );
    for key in ["reference", "params", "recordings", "table"] {
        assert_eq!(report[key], offline[key], "server and offline '{key}' differ");
    }
    assert_eq!(report, &offline, "server and offline reports differ");
    // The parts that matter, spelled out (so a change of both to nonsense still fails here).
    assert_eq!(report["recordings"].as_array().unwrap().len(), 2);
    assert_eq!(report["recordings"][0]["source"], "subject1.csv");
    assert_eq!(report["recordings"][0]["alignment_method"], "marg");
    for (i, rec) in report["recordings"].as_array().unwrap().iter().enumerate() {
        for method in ["marg", "imu", "raw"] {
            for level in ["90", "180", "270", "360"] {
                let s = level_total(rec, method, level);
                let o = level_total(&offline["recordings"][i], method, level);
                assert_eq!(s, o, "recording {i} {method} {level}°");
                assert!(s["error_rate_pct"].is_number() || s["error_rate_pct"].is_null());
            }
        }
    }
    let ref_counts = &report["reference"]["counts"];
    assert_eq!(
        ref_counts["360"]["left"], 1,
        "four left corners make one 360° left: {ref_counts}"
    );
    assert!(ref_counts["90"]["right"].as_u64().unwrap() >= 1, "{ref_counts}");
    // MARG on a simulated walk with a calibrated device finds most quarter turns.
    let marg_90 = level_total(&report["recordings"][0], "marg", "90");
    assert!(
        marg_90["true"].as_u64().unwrap() >= 5,
        "MARG matched few 90° turns: {marg_90}"
    );
    let table_marg = report["table"]["levels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["level_deg"] == 90)
        .map(|l| l["methods"].clone());
    assert!(table_marg.is_some(), "the table has a 90° column: {}", report["table"]);
    assert_eq!(got.json["params"]["align_on"], "turn_rate");
    assert_eq!(report["params"]["align"]["feature"], "turn_rate");

    // Aligning on heading values instead (`--align-on heading`), one recording, MARG only.
    let started = c
        .post(
            &vals_url,
            serde_json::json!({
                "reference_path_id": rp_id,
                "recordings": [rec_ids[1]],
                "methods": ["marg"],
                "align_on": "heading",
            }),
        )
        .await;
    assert_eq!(started.status, 201, "{}", started.text);
    let done = c
        .wait_job(started.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT)
        .await;
    assert_eq!(done["state"], "succeeded", "{done}");
    let heading_val = c.get(done["validation"]["url"].as_str().unwrap()).await;
    let offline_heading = offline_validate(
        &work,
        &[
            "--path",
            "path.json",
            "--calibration",
            "cal.json",
            "--method",
            "marg",
            "--align-on",
            "heading",
            &files[1],
        ],
    );
    assert_eq!(heading_val.json["report"], offline_heading);
    assert_eq!(heading_val.json["report"]["params"]["align"]["feature"], "heading");

    let listed = c.get(&vals_url).await;
    assert_eq!(listed.status, 200, "{}", listed.text);
    assert_eq!(listed.json["items"][0]["id"], val_id.as_str());
    assert_eq!(&listed.json["items"][0]["report"], report);
    assert_eq!(listed.json["items"].as_array().unwrap().len(), 2);

    // A recording the job cannot analyse with the asked method fails the job (not retried),
    // with the reason on the validation and no report.
    let mut no_mag = String::from("t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n");
    for i in 0..500 {
        no_mag.push_str(&format!("{:.2},0,0,1,0,0,0.5\n", i as f64 * 0.02));
    }
    let up = c
        .put_bytes(
            &format!("{}?file_name=nomag.csv", fx.upload_path(&fx.participant_b)),
            no_mag.into_bytes(),
        )
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    let started = c
        .post(
            &vals_url,
            serde_json::json!({
                "reference_path_id": rp_id,
                "recordings": [up.json["recording"]["id"]],
                "methods": ["marg"],
            }),
        )
        .await;
    assert_eq!(started.status, 201, "{}", started.text);
    let done = c
        .wait_job(started.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT)
        .await;
    assert_eq!(done["state"], "failed", "{done}");
    assert_eq!(done["attempts"], 1, "bad input is not retried: {done}");
    let failed = c.get(done["validation"]["url"].as_str().unwrap()).await;
    assert_eq!(failed.json["state"], "failed");
    assert!(failed.json["report"].is_null());
    let error = failed.json["error"].as_str().unwrap_or_default();
    assert!(error.contains("nomag.csv") && error.contains("magnetometer"), "{error}");

    // A bad reference path: 422 naming the field, nothing stored.
    let mut bad: serde_json::Value = serde_json::from_str(&reference_json).unwrap();
    let turn_index = bad["elements"]
        .as_array()
        .unwrap()
        .iter()
        .position(|e| e["kind"] == "turn")
        .unwrap();
    bad["elements"][turn_index]["angle_deg"] = serde_json::json!(0.0);
    let refused = c.post(&paths_url, bad).await;
    let detail = refused.problem(422);
    let field = format!("elements[{turn_index}].angle_deg");
    assert!(detail.contains(&field), "{detail}");
    assert_eq!(refused.json["issues"][0]["field"], field.as_str(), "{}", refused.text);
    let misspelt = c
        .post(
            &paths_url,
            serde_json::json!({"name": "x", "elements": [{"kind": "leg", "duration": 5}]}),
        )
        .await;
    assert!(misspelt.problem(422).contains("duration"), "{}", misspelt.text);
    let listed = c.get(&paths_url).await;
    assert_eq!(
        listed.json["items"].as_array().unwrap().len(),
        1,
        "refused paths are not stored"
    );

    // Another study's recording and reference path are refused as ids that do not exist.
    let other = Fixture::create(&c, "other").await;
    let up = c
        .put_bytes(
            &other.upload_path(&other.participant_a),
            canonical_csv(5.0, 50.0, 0.0, 7),
        )
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    let foreign_rec = up.json["recording"]["id"].as_str().unwrap();
    let r = c
        .post(
            &vals_url,
            serde_json::json!({"reference_path_id": rp_id, "recordings": [rec_ids[0], foreign_rec]}),
        )
        .await;
    assert!(r.problem(404).contains(foreign_rec), "{}", r.text);
    let r = c
        .post(
            &format!("/api/v1/studies/{}/validations", other.study),
            serde_json::json!({"reference_path_id": rp_id, "recordings": [foreign_rec]}),
        )
        .await;
    assert!(r.problem(404).contains(&rp_id), "{}", r.text);
    let r = c
        .get(&format!("/api/v1/studies/{}/reference-paths/{rp_id}", other.study))
        .await;
    r.problem(404);

    // Parameters are checked like the command's flags.
    for (body, field) in [
        (
            serde_json::json!({"reference_path_id": rp_id, "recordings": [rec_ids[0]], "tolerance_s": -1}),
            "tolerance_s",
        ),
        (
            serde_json::json!({"reference_path_id": rp_id, "recordings": []}),
            "recordings",
        ),
        (
            serde_json::json!({"reference_path_id": rp_id, "recordings": [rec_ids[0]], "methods": ["gyro"]}),
            "methods",
        ),
        (
            serde_json::json!({"reference_path_id": rp_id, "recordings": [rec_ids[0]], "speed": 1}),
            "speed",
        ),
        (
            serde_json::json!({"reference_path_id": rp_id, "recordings": [rec_ids[0]], "methods": ["imu", "imu"]}),
            "methods",
        ),
        (
            serde_json::json!({"reference_path_id": rp_id, "recordings": [rec_ids[0], rec_ids[0]]}),
            "recordings",
        ),
        (serde_json::json!({"recordings": [rec_ids[0]]}), "reference_path_id"),
    ] {
        let r = c.post(&vals_url, body).await;
        assert!(r.problem(400).contains(field), "{field}: {}", r.text);
    }

    // Roles: a viewer reads validations but cannot start one; another study's token sees none.
    let viewer = c
        .create(
            &format!("/api/v1/studies/{}/tokens", fx.study),
            serde_json::json!({"role": "viewer"}),
        )
        .await;
    let viewer = c.with_token(viewer["token"].as_str().unwrap());
    assert_eq!(viewer.get(&format!("/api/v1/validations/{val_id}")).await.status, 200);
    viewer
        .post(
            &vals_url,
            serde_json::json!({"reference_path_id": rp_id, "recordings": [rec_ids[0]]}),
        )
        .await
        .problem(403);
    viewer
        .send(
            viewer
                .http
                .post(viewer.url(&paths_url))
                .header("content-type", "application/json")
                .body(reference_json.clone()),
        )
        .await
        .problem(403);
    let outsider = c
        .create(
            &format!("/api/v1/studies/{}/tokens", other.study),
            serde_json::json!({"role": "admin"}),
        )
        .await;
    let outsider = c.with_token(outsider["token"].as_str().unwrap());
    outsider
        .get(&format!("/api/v1/validations/{val_id}"))
        .await
        .problem(404);
    outsider.get(&paths_url).await.problem(404);

    // The OpenAPI document lists the routes.
    let doc = c.with_token("").get("/api/openapi.json").await;
    for p in [
        "/api/v1/studies/{study}/reference-paths",
        "/api/v1/studies/{study}/reference-paths/{reference_path}",
        "/api/v1/studies/{study}/validations",
        "/api/v1/validations/{validation}",
    ] {
        assert!(doc.json["paths"].get(p).is_some(), "OpenAPI lacks {p}");
    }

    // Audit entries for the writes.
    let audit = c.audit(&fx.study).await;
    let actions: Vec<&str> = audit.iter().filter_map(|e| e["action"].as_str()).collect();
    assert!(actions.contains(&"reference_path.create"), "{actions:?}");
    assert!(actions.contains(&"validation.create"), "{actions:?}");
}
