//! Walking-detector parameters through the server: given on an upload (JSON text in the
//! query) and on a re-analysis (a JSON object in the body), they reach the job, and the
//! stored result is the offline `rotometer analyze --json --ambulation-params` document; a bad
//! parameter is a 400 naming the field.

use rotometer_e2e::*;
use serde_json::json;
use std::time::Duration;

const JOB_TIMEOUT: Duration = Duration::from_secs(120);

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ambulation_params_reach_upload_and_reanalysis() {
    let dir = tempfile::tempdir().unwrap();
    let token = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&token);
    let fx = Fixture::create(&c, "ambparams").await;

    let real = shared_data("mobilised-lab-ha001/HA_001_Test11_Trial1.csv");
    let bytes = std::fs::read(&real).unwrap();
    let params = json!({"weak_step_min_g": 0.08, "merge_gap_s": 8.0});
    let params_file = dir.path().join("params.json");
    std::fs::write(&params_file, params.to_string()).unwrap();

    // Upload with the parameters in the query.
    let query: String = params.to_string().bytes().map(|b| format!("%{b:02X}")).collect();
    let up = c
        .put_bytes(
            &format!(
                "{}?method=imu&ambulation_params={query}",
                fx.upload_path(&fx.participant_a)
            ),
            bytes.clone(),
        )
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    let rec = up.json["recording"]["id"].as_str().unwrap().to_string();
    let done = c.wait_job(up.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT).await;
    assert_eq!(done["state"], "succeeded", "{done}");
    let res = c.get(&format!("/api/v1/recordings/{rec}/result")).await;
    let offline = offline_analyze(
        &real,
        &["--method", "imu", "--ambulation-params", params_file.to_str().unwrap()],
    );
    assert_same_report(&res.json, &offline);
    assert_eq!(res.json["ambulation"]["params"]["merge_gap_s"], 8.0);

    // Re-analysis with the defaults, then with the parameters as an object.
    let re = c
        .post(&format!("/api/v1/recordings/{rec}/analyses"), json!({"method": "imu"}))
        .await;
    assert_eq!(re.status, 201, "{}", re.text);
    assert_eq!(
        c.wait_job(re.json["id"].as_str().unwrap(), JOB_TIMEOUT).await["state"],
        "succeeded"
    );
    let plain = c.get(&format!("/api/v1/recordings/{rec}/result")).await;
    assert_eq!(plain.json["ambulation"]["params"]["merge_gap_s"], 3.0);
    assert_same_report(&plain.json, &offline_analyze(&real, &["--method", "imu"]));

    let re = c
        .post(
            &format!("/api/v1/recordings/{rec}/analyses"),
            json!({"method": "imu", "ambulation_params": params}),
        )
        .await;
    assert_eq!(re.status, 201, "{}", re.text);
    assert_eq!(
        c.wait_job(re.json["id"].as_str().unwrap(), JOB_TIMEOUT).await["state"],
        "succeeded"
    );
    let again = c.get(&format!("/api/v1/recordings/{rec}/result")).await;
    assert_same_report(&again.json, &offline);

    let bad = c
        .post(
            &format!("/api/v1/recordings/{rec}/analyses"),
            json!({"ambulation_params": {"merge_gapp_s": 1}}),
        )
        .await;
    assert_eq!(bad.status, 400, "{}", bad.text);
    assert!(bad.text.contains("merge_gapp_s"), "{}", bad.text);

    // A bad parameter on an upload is refused before the body is read, naming the field (a
    // small body, so that the early answer cannot race the client's writing into a broken
    // pipe; and last, as the server closes that connection).
    let bad = c
        .put_bytes(
            &format!(
                "{}?method=imu&ambulation_params=%7B%22merge_gap_s%22%3A-1%7D",
                fx.upload_path(&fx.participant_b)
            ),
            bytes[..4096].to_vec(),
        )
        .await;
    assert!(bad.problem(400).contains("merge_gap_s"), "{}", bad.text);
}
