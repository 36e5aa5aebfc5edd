//! The OpenAPI document against the real server, by schemathesis (PyPI; the version is pinned
//! in `tests/schemathesis/requirements.txt`, installed into `tests/schemathesis/.venv` by
//! `scripts/install-test-deps.sh`). It generates requests from `/api/openapi.json` — valid ones
//! and ones just outside what the document allows (a `limit` of 1001, a missing body, a wrong
//! type, an undeclared method, no token) — and fails on any answer the document does not
//! declare: a 5xx, a status an operation does not list, a media type it does not list (every
//! error is `application/problem+json`), a body that does not fit the declared schema, a
//! declared header that is missing (`WWW-Authenticate` on 401), a request outside the schema
//! that is accepted, an operation declared as needing a token that answers without one, a 405
//! without `Allow` (see [`CHECKS`]).
//!
//! The server is started with a study holding every kind of object (cohorts, participants, a
//! device with a calibration profile, an analysed recording, a reference path and a
//! validation); their ids are given to schemathesis as dictionaries for the path and query
//! parameters of those names, drawn for most of the generated values (the rest are generated
//! strings: unknown ids → 404). Two runs: one with a viewer token of the study (every write is
//! 403, every read of the study's objects 200), then one with the admin token (every
//! operation reaches its handler; deletes are fine, the data directory is thrown away).
//! Deterministic: a fixed seed, one worker, no example database, a bounded number of cases.

use rotometer_e2e::*;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The seed of every run: the same requests, in the same order, each time.
const SEED: u64 = 20_261_224;
/// Cases per operation and phase (`--max-examples`): ~2 000 requests per run, ~15 s each here.
const MAX_EXAMPLES: u32 = 25;
/// What the answers are checked for: every check of this schemathesis version but two.
/// `positive_data_acceptance` (a request the schema allows must not be refused with 400/422)
/// cannot hold here: an upload's body is any bytes by its schema, but only a readable
/// recording is taken (422 otherwise), and ids in bodies must name existing objects (400).
/// `object_level_authorization` needs a second identity's resources configured; tokens of
/// another study are `server_access.rs`'s subject. `ensure_resource_availability` takes any 404
/// after a create for the created object's absence, but a 404 also names an object the *body*
/// refers to that the token cannot see (a validation's `reference_path_id` of another study:
/// deliberately the same answer as for one that does not exist, so ids cannot be probed); with
/// this seed it reported that 404 after creating a study. `use_after_free` (a deleted object
/// stays gone) is kept.
const CHECKS: &str = "not_a_server_error,status_code_conformance,content_type_conformance,\
                      response_schema_conformance,response_headers_conformance,negative_data_rejection,\
                      missing_required_header,unsupported_method,allow_header_conformance,\
                      ignored_auth,use_after_free";
/// Share of generated path and query ids drawn from the study's real objects.
const REAL_ID_PROBABILITY: f64 = 0.8;

/// The schemathesis executable: `ROTOMETER_SCHEMATHESIS`, else the one the install script puts
/// into the workspace's venv.
fn schemathesis() -> PathBuf {
    let path = std::env::var_os("ROTOMETER_SCHEMATHESIS")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("tests/schemathesis/.venv/bin/schemathesis"));
    assert!(
        path.is_file(),
        "schemathesis is not installed at {}: run ./scripts/install-test-deps.sh (or set ROTOMETER_SCHEMATHESIS)",
        path.display()
    );
    path
}

/// The ids schemathesis draws its path and query parameters from.
#[derive(Debug)]
struct Ids {
    study: String,
    cohorts: Vec<String>,
    participants: Vec<String>,
    device: String,
    calibration: String,
    recording: String,
    job: String,
    result: String,
    reference_path: String,
    validation: String,
    /// A token schemathesis may revoke (never the ones it runs with).
    spare_token: String,
}

async fn make_study(c: &Client) -> Ids {
    let fx = Fixture::create(c, "schemathesis").await;
    let profile = json!({
        "schema_version": 1,
        "accelerometer": {"k": [[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]], "b": [0.0,0.0,0.0]},
        "gyroscope": {"k": [[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]], "b": [0.0,0.0,0.0]}
    });
    let cal = c
        .create(&format!("/api/v1/devices/{}/calibrations", fx.device), profile)
        .await;
    let up = c
        .put_bytes(
            &format!("{}?device={}", fx.upload_path(&fx.participant_a), fx.device),
            canonical_csv(20.0, 50.0, 20.0, 7),
        )
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    let job = up.json["job"]["id"].as_str().unwrap().to_string();
    let done = c.wait_job(&job, Duration::from_secs(120)).await;
    assert_eq!(done["state"], "succeeded", "{done}");
    let recording = up.json["recording"]["id"].as_str().unwrap().to_string();
    let path = c
        .create(
            &format!("/api/v1/studies/{}/reference-paths", fx.study),
            json!({"name": "stand", "elements": [{"kind": "leg", "duration_s": 20}]}),
        )
        .await;
    let validation = c
        .create(
            &format!("/api/v1/studies/{}/validations", fx.study),
            json!({"reference_path_id": path["id"], "recordings": [recording]}),
        )
        .await;
    let spare = c
        .create(
            &format!("/api/v1/studies/{}/tokens", fx.study),
            json!({"role": "viewer", "label": "spare"}),
        )
        .await;
    let id = |v: &serde_json::Value| v.as_str().unwrap().to_string();
    Ids {
        cohorts: vec![fx.cohort_a.clone(), fx.cohort_b.clone()],
        participants: vec![fx.participant_a.clone(), fx.participant_b.clone()],
        device: fx.device.clone(),
        calibration: id(&cal["profile"]["id"]),
        result: id(&done["result_id"]),
        recording,
        job,
        reference_path: id(&path["id"]),
        validation: id(&validation["validation"]["id"]),
        spare_token: id(&spare["id"]),
        study: fx.study,
    }
}

/// `schemathesis.toml`: a dictionary per kind of id, bound to the parameters that take it.
fn config(ids: &Ids) -> String {
    let dict = |name: &str, values: &[&String]| {
        let quoted: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
        format!("[dictionaries.{name}]\nvalues = [{}]\n", quoted.join(", "))
    };
    let mut out = String::new();
    out += &dict("study", &[&ids.study]);
    out += &dict("cohort", &ids.cohorts.iter().collect::<Vec<_>>());
    out += &dict("participant", &ids.participants.iter().collect::<Vec<_>>());
    out += &dict("device", &[&ids.device]);
    out += &dict("calibration", &[&ids.calibration]);
    out += &dict("recording", &[&ids.recording]);
    out += &dict("job", &[&ids.job]);
    out += &dict("result", &[&ids.result]);
    out += &dict("reference_path", &[&ids.reference_path]);
    out += &dict("validation", &[&ids.validation]);
    out += &dict("token", &[&ids.spare_token]);
    out += "\n[parameters]\n";
    let p = REAL_ID_PROBABILITY;
    for (key, dictionary) in [
        ("path.study", "study"),
        ("path.cohort", "cohort"),
        ("path.participant", "participant"),
        ("path.device", "device"),
        ("path.calibration", "calibration"),
        ("path.recording", "recording"),
        ("path.job", "job"),
        ("path.reference_path", "reference_path"),
        ("path.validation", "validation"),
        ("path.token_id", "token"),
        ("query.device", "device"),
        ("query.participant", "participant"),
        ("query.cohort", "cohort"),
        ("query.result", "result"),
        ("query.a", "cohort"),
        ("query.b", "cohort"),
    ] {
        out += &format!("{key:?} = {{ dictionary = {dictionary:?}, probability = {p} }}\n");
    }
    out
}

/// Runs schemathesis against the server with `token`; fails with its report unless it passed.
fn run(dir: &Path, base: &str, token: &str, label: &str) {
    let started = Instant::now();
    let out = Command::new(schemathesis())
        .arg("--config-file")
        .arg(dir.join("schemathesis.toml"))
        .arg("run")
        .arg(format!("{base}/api/openapi.json"))
        .args(["--checks", CHECKS])
        .args(["--seed", &SEED.to_string()])
        .args(["--max-examples", &MAX_EXAMPLES.to_string()])
        .args(["--workers", "1"])
        .args(["--generation-database", "none"])
        .args(["--request-timeout", "30"])
        .args(["--no-color"])
        .args(["--header", &format!("Authorization: Bearer {token}")])
        .arg("--report-dir")
        .arg(dir.join(format!("report-{label}")))
        .current_dir(dir)
        .output()
        .expect("running schemathesis");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Its warnings (operations that only ever got 404, bodies mostly refused) and summary,
    // shown with --nocapture.
    let summary = stdout
        .find("=== WARNINGS")
        .or_else(|| stdout.find("=== SUMMARY"))
        .map_or(&stdout[..], |at| &stdout[at..]);
    eprintln!(
        "schemathesis ({label} token) in {:.1} s:\n{summary}",
        started.elapsed().as_secs_f64()
    );
    assert!(
        out.status.success(),
        "schemathesis with the {label} token found answers the OpenAPI document does not declare \
         (exit {:?}):\n{stdout}\n{stderr}",
        out.status.code()
    );
    assert!(
        stdout.contains("generated") && stdout.contains("passed"),
        "schemathesis ran no case:\n{stdout}\n{stderr}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_openapi_document_declares_every_answer_of_the_server() {
    let tool = schemathesis();
    let version = Command::new(&tool)
        .arg("--version")
        .output()
        .expect("schemathesis --version");
    let pinned = std::fs::read_to_string(workspace_root().join("tests/schemathesis/requirements.txt")).unwrap();
    let version = String::from_utf8_lossy(&version.stdout).trim().to_string();
    let number = version.rsplit(' ').next().unwrap_or_default();
    assert!(
        pinned.lines().any(|l| l.trim() == format!("schemathesis=={number}")),
        "installed {version}, not the pinned one: run ./scripts/install-test-deps.sh"
    );

    let dir = tempfile::tempdir().unwrap();
    let token = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&token);
    let ids = make_study(&c).await;
    let viewer = c
        .create(
            &format!("/api/v1/studies/{}/tokens", ids.study),
            json!({"role": "viewer", "label": "schemathesis viewer"}),
        )
        .await["token"]
        .as_str()
        .unwrap()
        .to_string();
    std::fs::write(dir.path().join("schemathesis.toml"), config(&ids)).unwrap();

    run(dir.path(), &server.base, &viewer, "viewer");
    run(dir.path(), &server.base, &token, "admin");

    // The server is still serving and the admin token still valid afterwards.
    let me = c.get("/api/v1/me").await;
    assert_eq!(me.status, 200, "{}", me.text);
}
