//! Recordings of every format through the server: the real AX6 `.cwa` from the shared data, a
//! gzip-compressed canonical CSV and a zstd-compressed CWA. Each is recognised by content (the
//! file name says nothing), its format is stored on the recording, the job succeeds, and the
//! result is exactly `rotometer analyze --json` on the same file — with the pipeline's
//! defaults, and with analysis options passed through as query parameters.

use rotometer_e2e::*;
use std::io::Write;
use std::time::Duration;

const JOB_TIMEOUT: Duration = Duration::from_secs(120);

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(bytes).unwrap();
    e.finish().unwrap()
}

/// Uploads `bytes` under the name `upload.bin` with the query `query`, waits for the job and
/// returns (recording, result document).
async fn upload_and_wait(
    c: &Client,
    fx: &Fixture,
    bytes: Vec<u8>,
    query: &str,
) -> (serde_json::Value, serde_json::Value) {
    let path = format!("{}?file_name=upload.bin{query}", fx.upload_path(&fx.participant_a));
    let up = c.put_bytes(&path, bytes).await;
    assert_eq!(up.status, 201, "{}", up.text);
    let job = up.json["job"]["id"].as_str().unwrap();
    let done = c.wait_job(job, JOB_TIMEOUT).await;
    assert_eq!(done["state"], "succeeded", "{done}");
    let rec = up.json["recording"]["id"].as_str().unwrap();
    let res = c.get(&format!("/api/v1/recordings/{rec}/result")).await;
    assert_eq!(res.status, 200, "{}", res.text);
    (up.json["recording"].clone(), res.json)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cwa_and_compressed_uploads_match_offline_analysis() {
    let dir = tempfile::tempdir().unwrap();
    let token = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&token);
    let fx = Fixture::create(&c, "formats").await;

    // The real AX6 file, pipeline defaults (no options).
    let cwa_path = shared_data("axivity/HA_001_Test11_Trial1.ax6.cwa");
    let cwa = std::fs::read(&cwa_path).unwrap();
    let (rec, res) = upload_and_wait(&c, &fx, cwa.clone(), "").await;
    assert_eq!(rec["format"], "cwa");
    assert!(rec["samples"].as_u64().unwrap() > 1000, "{rec}");
    assert!(
        rec["start_time"].is_string(),
        "a CWA file carries its start time: {rec}"
    );
    let offline = offline_analyze(&cwa_path, &[]);
    assert_same_report(&res, &offline);
    assert_eq!(res["input"]["source"], "upload.bin");
    assert_eq!(res["input"]["format"], "cwa");
    assert!(res["ambulation"].is_object(), "ambulation on by default");
    assert!(
        res["turns"].as_array().is_some_and(|t| !t.is_empty()),
        "the real trial has turns"
    );

    // The same recording as the canonical CSV, gzip-compressed, with options passed through.
    let csv_path = shared_data("mobilised-lab-ha001/HA_001_Test11_Trial1.csv");
    let gz = gzip(&std::fs::read(&csv_path).unwrap());
    let gz_file = dir.path().join("trial.csv.gz");
    std::fs::write(&gz_file, &gz).unwrap();
    let (rec, res) = upload_and_wait(&c, &fx, gz, "&method=imu&gyro_bias=track&mounting=auto").await;
    assert_eq!(rec["format"], "canonical_csv+gzip");
    let offline = offline_analyze(
        &gz_file,
        &["--method", "imu", "--gyro-bias", "track", "--mounting", "auto"],
    );
    assert_same_report(&res, &offline);
    assert_eq!(
        res["method"]["gyro_bias"]["mode"],
        offline["method"]["gyro_bias"]["mode"]
    );

    // The CWA again, zstd-compressed (different bytes: a new recording), ambulation off.
    let zst = zstd::encode_all(&cwa[..], 3).unwrap();
    let zst_file = dir.path().join("trial.cwa.zst");
    std::fs::write(&zst_file, &zst).unwrap();
    let (rec, res) = upload_and_wait(&c, &fx, zst, "&ambulation=off").await;
    assert_eq!(rec["format"], "cwa+zstd");
    let offline = offline_analyze(&zst_file, &["--ambulation", "off"]);
    assert_same_report(&res, &offline);
    assert!(res["ambulation"].is_null(), "ambulation off: no walking summary");

    // A wrong option value is refused before the body is read (a small body, so that the early
    // answer cannot race the client's writing into a broken pipe).
    let bad = c
        .put_bytes(
            &format!("{}?gyro_bias=sometimes", fx.upload_path(&fx.participant_a)),
            cwa[..4096].to_vec(),
        )
        .await;
    assert!(bad.problem(400).contains("gyro_bias"));
}
