//! Access control on every route: missing/invalid tokens get 401, a token of study A gets 404
//! for every object of study B (as if it did not exist), and a role too low gets 403. All
//! errors are problem+json with a detail.

use rotometer_e2e::*;
use serde_json::json;
use std::time::Duration;

/// Every route that takes an object of a study, with `{study}`, `{cohort}`, `{participant}`,
/// `{device}`, `{recording}`, `{job}`, `{calibration}`, `{reference_path}`, `{validation}`
/// placeholders, and the minimum role.
const ROUTES: &[(&str, &str, &str)] = &[
    ("GET", "/api/v1/studies/{study}", "viewer"),
    ("PATCH", "/api/v1/studies/{study}", "admin"),
    ("GET", "/api/v1/studies/{study}/audit", "admin"),
    ("GET", "/api/v1/studies/{study}/tokens", "admin"),
    ("POST", "/api/v1/studies/{study}/tokens", "admin"),
    ("GET", "/api/v1/studies/{study}/cohorts", "viewer"),
    ("POST", "/api/v1/studies/{study}/cohorts", "admin"),
    ("GET", "/api/v1/studies/{study}/cohorts/{cohort}", "viewer"),
    ("PATCH", "/api/v1/studies/{study}/cohorts/{cohort}", "admin"),
    ("DELETE", "/api/v1/studies/{study}/cohorts/{cohort}", "admin"),
    ("GET", "/api/v1/studies/{study}/participants", "viewer"),
    ("POST", "/api/v1/studies/{study}/participants", "uploader"),
    ("GET", "/api/v1/studies/{study}/participants/{participant}", "viewer"),
    (
        "PATCH",
        "/api/v1/studies/{study}/participants/{participant}",
        "uploader",
    ),
    ("DELETE", "/api/v1/studies/{study}/participants/{participant}", "admin"),
    ("GET", "/api/v1/studies/{study}/devices", "viewer"),
    ("POST", "/api/v1/studies/{study}/devices", "uploader"),
    ("GET", "/api/v1/studies/{study}/devices/{device}", "viewer"),
    ("PATCH", "/api/v1/studies/{study}/devices/{device}", "uploader"),
    ("DELETE", "/api/v1/studies/{study}/devices/{device}", "admin"),
    ("GET", "/api/v1/studies/{study}/recordings", "viewer"),
    ("GET", "/api/v1/studies/{study}/jobs", "viewer"),
    (
        "PUT",
        "/api/v1/studies/{study}/participants/{participant}/recordings",
        "uploader",
    ),
    (
        "POST",
        "/api/v1/studies/{study}/participants/{participant}/recordings",
        "uploader",
    ),
    ("GET", "/api/v1/devices/{device}/calibrations", "viewer"),
    ("POST", "/api/v1/devices/{device}/calibrations", "uploader"),
    ("GET", "/api/v1/devices/{device}/calibrations/{calibration}", "viewer"),
    ("GET", "/api/v1/recordings/{recording}", "viewer"),
    ("DELETE", "/api/v1/recordings/{recording}", "admin"),
    ("GET", "/api/v1/recordings/{recording}/jobs", "viewer"),
    ("POST", "/api/v1/recordings/{recording}/analyses", "uploader"),
    ("GET", "/api/v1/recordings/{recording}/result", "viewer"),
    ("GET", "/api/v1/recordings/{recording}/results", "viewer"),
    ("GET", "/api/v1/recordings/{recording}/heading", "viewer"),
    ("GET", "/api/v1/jobs/{job}", "viewer"),
    (
        "GET",
        "/api/v1/studies/{study}/participants/{participant}/summary",
        "viewer",
    ),
    ("GET", "/api/v1/studies/{study}/cohorts/{cohort}/summary", "viewer"),
    ("GET", "/api/v1/studies/{study}/compare?a={cohort}&b={cohort}", "viewer"),
    ("GET", "/api/v1/studies/{study}/export/turns.csv", "viewer"),
    ("GET", "/api/v1/studies/{study}/export/summary.csv", "viewer"),
    ("GET", "/api/v1/studies/{study}/reference-paths", "viewer"),
    ("POST", "/api/v1/studies/{study}/reference-paths", "uploader"),
    (
        "GET",
        "/api/v1/studies/{study}/reference-paths/{reference_path}",
        "viewer",
    ),
    ("GET", "/api/v1/studies/{study}/validations", "viewer"),
    ("POST", "/api/v1/studies/{study}/validations", "uploader"),
    ("GET", "/api/v1/validations/{validation}", "viewer"),
];

#[derive(Debug, Clone)]
struct Objects {
    fx: Fixture,
    recording: String,
    job: String,
    calibration: String,
    reference_path: String,
    validation: String,
}

impl Objects {
    fn fill(&self, t: &str) -> String {
        t.replace("{study}", &self.fx.study)
            .replace("{cohort}", &self.fx.cohort_a)
            .replace("{participant}", &self.fx.participant_a)
            .replace("{device}", &self.fx.device)
            .replace("{recording}", &self.recording)
            .replace("{job}", &self.job)
            .replace("{calibration}", &self.calibration)
            .replace("{reference_path}", &self.reference_path)
            .replace("{validation}", &self.validation)
    }
}

async fn make_study(c: &Client, name: &str) -> Objects {
    let fx = Fixture::create(c, name).await;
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
            &fx.upload_path(&fx.participant_a),
            canonical_csv(20.0, 50.0, 20.0, name.len() as u32),
        )
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    let job = up.json["job"]["id"].as_str().unwrap().to_string();
    c.wait_job(&job, Duration::from_secs(120)).await;
    let recording = up.json["recording"]["id"].as_str().unwrap().to_string();
    let path = c
        .create(
            &format!("/api/v1/studies/{}/reference-paths", fx.study),
            json!({"name": "stand", "elements": [{"kind": "leg", "duration_s": 20}]}),
        )
        .await;
    let reference_path = path["id"].as_str().unwrap().to_string();
    let validation = c
        .create(
            &format!("/api/v1/studies/{}/validations", fx.study),
            json!({"reference_path_id": reference_path, "recordings": [recording]}),
        )
        .await;
    Objects {
        reference_path,
        validation: validation["validation"]["id"].as_str().unwrap().to_string(),
        recording,
        job,
        calibration: cal["profile"]["id"].as_str().unwrap().to_string(),
        fx,
    }
}

async fn call(c: &Client, method: &str, path: &str) -> Reply {
    let url = c.url(path);
    let req = match method {
        "GET" => c.http.get(url),
        "DELETE" => c.http.delete(url),
        "PUT" => c.http.put(url).body(canonical_csv(2.0, 50.0, 0.0, 99)),
        "POST" if path.ends_with("/recordings") => c.http.post(url).multipart(reqwest::multipart::Form::new().part(
            "file",
            reqwest::multipart::Part::bytes(canonical_csv(2.0, 50.0, 0.0, 98)).file_name("x.csv"),
        )),
        "POST" => c
            .http
            .post(url)
            .json(&json!({"name": "x", "code": "X9", "serial": "S9", "role": "viewer"})),
        "PATCH" => c.http.patch(url).json(&json!({})),
        _ => unreachable!(),
    };
    c.send(req).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_route_checks_tokens_studies_and_roles() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let root = server.client(&admin);
    let a = make_study(&root, "study-a").await;
    let b = make_study(&root, "study-b").await;

    // Tokens of study A with each role.
    let mut tokens = std::collections::HashMap::new();
    for role in ["admin", "uploader", "viewer"] {
        let t = root
            .create(&format!("/api/v1/studies/{}/tokens", a.fx.study), json!({"role": role}))
            .await;
        assert!(t["token"].as_str().unwrap().starts_with("rtm_"));
        tokens.insert(role, root.with_token(t["token"].as_str().unwrap()));
    }

    for (method, template, _) in ROUTES {
        let path_b = b.fill(template);
        // No token and a wrong token: 401.
        let r = call(&root.with_token(""), method, &path_b).await;
        r.problem(401);
        let r = call(&root.with_token("rtm_00000000"), method, &path_b).await;
        r.problem(401);
        // Study A's tokens cannot see study B's objects: 404, whatever their role.
        for (role, c) in &tokens {
            let r = call(c, method, &path_b).await;
            assert_eq!(r.status, 404, "{role} token of A on {method} {path_b}: {}", r.text);
            r.problem(404);
        }
    }
    // Within study A, a role below the route's minimum gets 403; at or above, not 401/403/404.
    let rank = |r: &str| ["viewer", "uploader", "admin"].iter().position(|x| *x == r).unwrap();
    for (method, template, min) in ROUTES {
        if *method == "DELETE" {
            continue; // destructive: checked below once
        }
        let path_a = a.fill(template);
        for (role, c) in &tokens {
            let r = call(c, method, &path_a).await;
            if rank(role) < rank(min) {
                assert_eq!(r.status, 403, "{role} on {method} {path_a}: {}", r.text);
                r.problem(403);
            } else {
                assert!(
                    ![401, 403, 404].contains(&r.status),
                    "{role} on {method} {path_a}: {} {}",
                    r.status,
                    r.text
                );
            }
        }
    }
    // Deleting a recording: uploader 403, admin 204.
    let path = format!("/api/v1/recordings/{}", a.recording);
    tokens["uploader"].delete(&path).await.problem(403);
    assert_eq!(tokens["admin"].delete(&path).await.status, 204);
    // Creating studies and server tokens needs a server admin.
    tokens["admin"]
        .post("/api/v1/studies", json!({"name": "x"}))
        .await
        .problem(403);
    tokens["admin"]
        .post("/api/v1/tokens", json!({"server_admin": true}))
        .await
        .problem(403);
    // A study token lists only its own study.
    let list = tokens["viewer"].get("/api/v1/studies").await;
    let ids: Vec<_> = list.json["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["id"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(ids, vec![a.fx.study.clone()]);
    // A revoked token stops working.
    let t = root
        .create(
            &format!("/api/v1/studies/{}/tokens", a.fx.study),
            json!({"role": "viewer"}),
        )
        .await;
    let c = root.with_token(t["token"].as_str().unwrap());
    assert_eq!(c.get(&format!("/api/v1/studies/{}", a.fx.study)).await.status, 200);
    assert_eq!(
        root.delete(&format!("/api/v1/tokens/{}", t["id"].as_str().unwrap()))
            .await
            .status,
        204
    );
    c.get(&format!("/api/v1/studies/{}", a.fx.study)).await.problem(401);
    // The server kept serving throughout.
    assert_eq!(root.get("/healthz").await.status, 200);
}

/// Token lists and revocations say nothing of other studies; refusals that axum or tower would
/// answer on their own (a body that is no form, a JSON body too large, a request too slow) are
/// problem documents too, and who may ask is checked before what is wrong with the request.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tokens_and_refusals_stay_within_the_contract() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(
        dir.path(),
        &[
            // 5 s, not 1: every request of this test must finish within it, and a write commits with
            // an fsync that a loaded CI machine can hold up for a second; the stalled request
            // below still gets its 408 well within its 20 s.
            ("ROTOMETER_REQUEST_TIMEOUT_S", "5"),
            ("ROTOMETER_MAX_JSON_BYTES", "4096"),
        ],
    );
    let root = server.client(&admin);
    let a = Fixture::create(&root, "study-a").await;
    let b = Fixture::create(&root, "study-b").await;
    let a_admin = root.with_token(
        root.create(&format!("/api/v1/studies/{}/tokens", a.study), json!({"role": "admin"}))
            .await["token"]
            .as_str()
            .unwrap(),
    );
    let a_viewer = root.with_token(
        root.create(
            &format!("/api/v1/studies/{}/tokens", a.study),
            json!({"role": "viewer"}),
        )
        .await["token"]
            .as_str()
            .unwrap(),
    );

    // A token with roles in both studies: A's admin sees only its role in A.
    let both = root
        .create(
            "/api/v1/tokens",
            json!({"roles": [{"study_id": a.study, "role": "viewer"}, {"study_id": b.study, "role": "viewer"}]}),
        )
        .await;
    let both_id = both["id"].as_str().unwrap();
    let list = a_admin.get(&format!("/api/v1/studies/{}/tokens", a.study)).await;
    assert_eq!(list.status, 200, "{}", list.text);
    assert!(
        !list.text.contains(&b.study),
        "study B leaks into A's token list: {}",
        list.text
    );
    let listed = list
        .json
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"] == both_id)
        .unwrap();
    assert_eq!(listed["roles"].as_array().unwrap().len(), 1, "{listed}");

    // Revoking is audited once, in every study the token had a role in.
    assert_eq!(root.delete(&format!("/api/v1/tokens/{both_id}")).await.status, 204);
    assert_eq!(root.delete(&format!("/api/v1/tokens/{both_id}")).await.status, 204);
    for study in [&a.study, &b.study] {
        let audit = root.audit(study).await;
        let revokes = audit
            .iter()
            .filter(|e| e["action"] == "token.revoke" && e["target"] == both_id)
            .count();
        assert_eq!(revokes, 1, "study {study}: {audit:?}");
    }

    // 401s name the scheme; the scheme's case does not matter.
    let anonymous = reqwest::Client::new();
    let r = anonymous.get(root.url("/api/v1/studies")).send().await.unwrap();
    assert_eq!(r.status(), 401);
    assert_eq!(r.headers()["www-authenticate"], "Bearer");
    let r = anonymous
        .get(root.url("/api/v1/studies"))
        .header("authorization", format!("bearer {admin}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);

    // A multipart upload that is no form: 404 for a token of another study, 403 for a viewer,
    // 400 problem for an uploader.
    let form_path = |fx: &Fixture| {
        format!(
            "/api/v1/studies/{}/participants/{}/recordings",
            fx.study, fx.participant_a
        )
    };
    a_viewer.post(&form_path(&b), json!({})).await.problem(404);
    a_viewer.post(&form_path(&a), json!({})).await.problem(403);
    let detail = root.post(&form_path(&a), json!({})).await.problem(400);
    assert!(detail.contains("multipart"), "{detail}");
    // The same order for a malformed query on either upload.
    let bad_query = |fx: &Fixture| format!("{}?beta=abc", form_path(fx));
    a_viewer.post(&bad_query(&b), json!({})).await.problem(404);
    a_viewer.post(&bad_query(&a), json!({})).await.problem(403);
    a_viewer.put_bytes(&bad_query(&a), b"t_s\n".to_vec()).await.problem(403);
    root.put_bytes(&bad_query(&a), b"t_s\n".to_vec()).await.problem(400);

    // A JSON body over the limit: 413.
    let long = "x".repeat(8192);
    root.patch(&format!("/api/v1/studies/{}", a.study), json!({"description": long}))
        .await
        .problem(413);

    // A request that does not complete in time: 408 problem.
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let addr = root.base.trim_start_matches("http://").to_string();
    let mut tcp = tokio::net::TcpStream::connect(&addr).await.unwrap();
    let head = format!(
        "PATCH /api/v1/studies/{} HTTP/1.1\r\nhost: {addr}\r\nauthorization: Bearer {admin}\r\ncontent-type: application/json\r\ncontent-length: 15\r\nconnection: close\r\n\r\n{{\"n",
        a.study
    );
    tcp.write_all(head.as_bytes()).await.unwrap();
    let mut answer = String::new();
    tokio::time::timeout(Duration::from_secs(20), tcp.read_to_string(&mut answer))
        .await
        .expect("no answer to a stalled request")
        .unwrap();
    assert!(answer.starts_with("HTTP/1.1 408"), "{answer}");
    assert!(
        answer
            .to_ascii_lowercase()
            .contains("content-type: application/problem+json"),
        "{answer}"
    );
    assert!(answer.contains("ROTOMETER_REQUEST_TIMEOUT_S"), "{answer}");

    assert_eq!(root.get("/healthz").await.status, 200);
}
