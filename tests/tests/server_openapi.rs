//! The served OpenAPI document against real responses (the summaries, the
//! result and the heading were declared as bare objects, `/healthz` had no body schema). The
//! real server answers for a real and a synthetic recording; every key of each answer — at the
//! top level and below — must be declared in that operation's 200 schema in
//! `/api/openapi.json`, every required key must be there, and each value must have a declared
//! JSON type (`$ref`, `allOf`, `oneOf` followed).

use rotometer_e2e::openapi_check::{declared_keys, mismatches, ok_schema};
use rotometer_e2e::*;
use serde_json::Value;
use std::time::Duration;

const JOB_TIMEOUT: Duration = Duration::from_secs(120);

/// Asserts that a real 200 answer of `GET path` (the document's template) is what the document
/// declares: first every top-level key, then everything below.
fn assert_declared(doc: &Value, template: &str, reply: &Reply) {
    assert_eq!(reply.status, 200, "GET {template}: {}", reply.text);
    let schema = ok_schema(doc, "get", template);
    let declared = declared_keys(doc, schema);
    let real = reply
        .json
        .as_object()
        .unwrap_or_else(|| panic!("{template}: not an object"));
    let undeclared: Vec<&String> = real.keys().filter(|k| !declared.contains(k)).collect();
    assert!(
        undeclared.is_empty(),
        "GET {template}: keys {undeclared:?} are not declared (declared: {declared:?})"
    );
    let mut out = Vec::new();
    mismatches(doc, schema, &reply.json, "$", &mut out);
    assert!(out.is_empty(), "GET {template}:\n{}", out.join("\n"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn openapi_schemas_declare_the_real_responses() {
    let dir = tempfile::tempdir().unwrap();
    let token = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&token);
    let doc = c.with_token("").get("/api/openapi.json").await;
    assert_eq!(doc.status, 200, "{}", doc.text);
    let doc = doc.json;

    assert_declared(&doc, "/healthz", &c.with_token("").get("/healthz").await);

    let fx = Fixture::create(&c, "openapi").await;
    // A real walking trial (segments with steps, rates per walking hour) to participant A, sent
    // with the digest header the document declares; a synthetic one standing still (no walking:
    // null rates) to participant B.
    let real = std::fs::read(shared_data("mobilised-lab-ha001/HA_001_Test11_Trial1.csv")).unwrap();
    let put = c
        .http
        .put(c.url(&format!("{}?file_name=trial.csv", fx.upload_path(&fx.participant_a))))
        .header("X-Content-SHA256", sha256_hex(&real))
        .body(real);
    let up_a = c.send(put).await;
    assert_eq!(up_a.status, 201, "{}", up_a.text);
    let up_b = c
        .put_bytes(&fx.upload_path(&fx.participant_b), canonical_csv(60.0, 50.0, 30.0, 3))
        .await;
    assert_eq!(up_b.status, 201, "{}", up_b.text);
    let mut recordings = Vec::new();
    for up in [&up_a, &up_b] {
        let done = c.wait_job(up.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT).await;
        assert_eq!(done["state"], "succeeded", "{done}");
        recordings.push(up.json["recording"]["id"].as_str().unwrap().to_string());
    }

    for rec in &recordings {
        let result = c.get(&format!("/api/v1/recordings/{rec}/result")).await;
        assert_declared(&doc, "/api/v1/recordings/{recording}/result", &result);
        assert!(result.json["provenance"].is_object(), "{}", result.text);
        let heading = c.get(&format!("/api/v1/recordings/{rec}/heading")).await;
        assert_declared(&doc, "/api/v1/recordings/{recording}/heading", &heading);
    }
    let walked = c.get(&format!("/api/v1/recordings/{}/result", recordings[0])).await;
    assert!(
        walked.json["segments"].as_array().is_some_and(|s| !s.is_empty()),
        "the real trial has walking segments"
    );

    for p in [&fx.participant_a, &fx.participant_b] {
        let s = c
            .get(&format!("/api/v1/studies/{}/participants/{p}/summary", fx.study))
            .await;
        assert_declared(&doc, "/api/v1/studies/{study}/participants/{participant}/summary", &s);
        assert_eq!(s.json["recordings"], 1, "{}", s.text);
    }
    for cohort in [&fx.cohort_a, &fx.cohort_b] {
        let s = c
            .get(&format!("/api/v1/studies/{}/cohorts/{cohort}/summary", fx.study))
            .await;
        assert_declared(&doc, "/api/v1/studies/{study}/cohorts/{cohort}/summary", &s);
        assert_eq!(s.json["participants"], 1, "{}", s.text);
    }
    let cmp = c
        .get(&format!(
            "/api/v1/studies/{}/compare?a={}&b={}",
            fx.study, fx.cohort_a, fx.cohort_b
        ))
        .await;
    assert_declared(&doc, "/api/v1/studies/{study}/compare", &cmp);
    assert!(
        cmp.json["levels"].as_array().is_some_and(|l| !l.is_empty()),
        "{}",
        cmp.text
    );
}
