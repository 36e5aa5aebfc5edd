//! Bad input: malformed and truncated files, wrong ids, oversized bodies, digest mismatch,
//! malformed JSON. Each gets the right 4xx with a problem+json detail, nothing is half-written
//! (no recording row, no stored file, no staging file), and the server keeps serving.

use rotometer_e2e::*;
use serde_json::json;

const LIMIT: usize = 200_000;

async fn no_files_left(dir: &std::path::Path) {
    assert_eq!(count_files(&dir.join("blobs")), 0, "a stored file was left behind");
    assert_staging_empties(dir).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_input_is_refused_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[("ROTOMETER_MAX_UPLOAD_BYTES", &LIMIT.to_string())]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "bad").await;
    let up = fx.upload_path(&fx.participant_a);
    let recordings = || async {
        c.get(&format!("/api/v1/studies/{}/recordings", fx.study)).await.json["items"]
            .as_array()
            .unwrap()
            .len()
    };

    // Malformed: not the canonical header.
    let r = c.put_bytes(&up, b"time,ax,ay\n0,1,2\n".to_vec()).await;
    let d = r.problem(422);
    assert!(d.contains("upload"), "detail names the file: {d}");
    assert!(
        !r.json["issues"].as_array().unwrap().is_empty(),
        "issues listed: {}",
        r.text
    );
    // Malformed values: a bad number on line 5, named with its line and field.
    let mut bad = canonical_csv(2.0, 50.0, 0.0, 1);
    let text = String::from_utf8(bad.clone()).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[4] = lines[4].replacen("0.0000", "zero", 1);
    bad = (lines.join("\n") + "\n").into_bytes();
    let r = c.put_bytes(&up, bad).await;
    r.problem(422);
    let issue = &r.json["issues"][0];
    assert_eq!(issue["line"], 5, "{}", r.text);
    assert!(issue["field"].is_string(), "{}", r.text);
    // Truncated: the last line cut in the middle of a row.
    let mut cut = canonical_csv(2.0, 50.0, 0.0, 2);
    cut.truncate(cut.len() - 30);
    c.put_bytes(&up, cut).await.problem(422);
    // A corrupt timestamp 10¹² s ahead: refused before it is registered (its analysis would
    // refuse it, and it once made the job's heading series exhaust the server's memory).
    let text = String::from_utf8(canonical_csv(2.0, 50.0, 0.0, 5)).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let last = lines.len() - 1;
    let (t, rest) = lines[last].split_once(',').unwrap();
    lines[last] = format!("{},{rest}", t.parse::<f64>().unwrap() + 1e12);
    let r = c
        .put_bytes(
            &up,
            (lines.join(
                "
",
            ) + "
")
            .into_bytes(),
        )
        .await;
    let detail = r.problem(422);
    assert!(r.text.contains("31 days"), "{detail} {}", r.text);
    // Empty body.
    c.put_bytes(&up, Vec::new()).await.problem(400);
    assert_eq!(recordings().await, 0);
    no_files_left(&server.data_dir).await;

    // Wrong ids and options.
    let good = canonical_csv(2.0, 50.0, 0.0, 3);
    c.put_bytes(&fx.upload_path("pa_doesnotexist"), good.clone())
        .await
        .problem(404);
    c.put_bytes(
        &format!("/api/v1/studies/st_nope/participants/{}/recordings", fx.participant_a),
        good.clone(),
    )
    .await
    .problem(404);
    c.put_bytes(&format!("{up}?device=de_nope"), good.clone())
        .await
        .problem(400);
    c.put_bytes(&format!("{up}?method=sideways"), good.clone())
        .await
        .problem(400);
    c.put_bytes(&format!("{up}?mounting=x,x,x"), good.clone())
        .await
        .problem(400);
    c.get("/api/v1/jobs/jo_nope").await.problem(404);
    c.get("/api/v1/recordings/re_nope/result").await.problem(404);
    c.get("/api/v1/no/such/route").await.problem(404);

    // Oversized: declared length and a chunked body without a length.
    c.put_bytes(&up, vec![b'0'; LIMIT + 1]).await.problem(413);
    let chunks: Vec<Result<Vec<u8>, std::io::Error>> = (0..10).map(|_| Ok(vec![b'1'; LIMIT / 5])).collect();
    let body = reqwest::Body::wrap_stream(futures_util::stream::iter(chunks));
    c.send(c.http.put(c.url(&up)).body(body)).await.problem(413);
    no_files_left(&server.data_dir).await;

    // Digest mismatch.
    let r = c
        .send(
            c.http
                .put(c.url(&up))
                .header("x-content-sha256", "0".repeat(64))
                .body(good.clone()),
        )
        .await;
    r.problem(422);
    c.send(
        c.http
            .put(c.url(&up))
            .header("x-content-sha256", "xyz")
            .body(good.clone()),
    )
    .await
    .problem(400);
    no_files_left(&server.data_dir).await;
    assert_eq!(recordings().await, 0);

    // Malformed JSON, unknown fields, blank and duplicate names.
    let studies = format!("/api/v1/studies/{}/participants", fx.study);
    c.send(
        c.http
            .post(c.url(&studies))
            .header("content-type", "application/json")
            .body("{not json"),
    )
    .await
    .problem(400);
    c.post(&studies, json!({"code": "Z1", "name": "Jane Doe"}))
        .await
        .problem(400);
    c.post(&studies, json!({"code": "  "})).await.problem(400);
    c.post(&studies, json!({"code": "P001"})).await.problem(409);
    c.post(&studies, json!({"code": "Z2", "cohort_id": "co_nope"}))
        .await
        .problem(400);
    c.post(
        &format!("/api/v1/studies/{}/cohorts", fx.study),
        json!({"name": "patients"}),
    )
    .await
    .problem(409);
    c.get(&format!("/api/v1/studies/{}/recordings?limit=0", fx.study))
        .await
        .problem(400);
    c.get(&format!("/api/v1/studies/{}/recordings?from=yesterday", fx.study))
        .await
        .problem(400);
    // A bad profile JSON.
    let cal = format!("/api/v1/devices/{}/calibrations", fx.device);
    c.post(&cal, json!({"schema_version": 99})).await.problem(422);
    let singular = json!({"schema_version": 1,
        "accelerometer": {"k": [[0.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]], "b": [0.0,0.0,0.0]},
        "gyroscope": {"k": [[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]], "b": [0.0,0.0,0.0]}});
    c.post(&cal, singular).await.problem(422);
    // A mirroring gyroscope K (−I) would swap every left turn for a right one: refused, named.
    let mirror = json!({"schema_version": 1,
        "accelerometer": {"k": [[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]], "b": [0.0,0.0,0.0]},
        "gyroscope": {"k": [[-1.0,0.0,0.0],[0.0,-1.0,0.0],[0.0,0.0,-1.0]], "b": [0.0,0.0,0.0]}});
    let detail = c.post(&cal, mirror).await.problem(422);
    assert!(detail.contains("gyroscope.k"), "{detail}");
    // Values that cannot be what they claim: a calibration time that is no time (was dropped
    // and the profile dated now), a gain of 1e308, a handedness no group reads.
    let dated = json!({"schema_version": 1, "calibrated_at": "yesterday",
        "accelerometer": {"k": [[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]], "b": [0.0,0.0,0.0]},
        "gyroscope": {"k": [[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]], "b": [0.0,0.0,0.0]}});
    let detail = c.post(&cal, dated).await.problem(422);
    assert!(
        detail.contains("calibrated_at") && detail.contains("yesterday"),
        "{detail}"
    );
    let detail = c
        .put_bytes(&format!("{up}?beta=1e308"), good.clone())
        .await
        .problem(400);
    assert!(detail.contains("beta"), "{detail}");
    let r = c.post(&studies, json!({"code": "Z3", "handedness": "yes"})).await;
    assert!(r.problem(422).contains("handedness"), "{}", r.text);
    assert_eq!(recordings().await, 0);

    // The dashboard's multipart form gets the same full-file check (run while the part streams
    // in): a bad value is refused with its line, nothing is left behind.
    let form = |bytes: Vec<u8>| {
        reqwest::multipart::Form::new().part("file", reqwest::multipart::Part::bytes(bytes).file_name("form.csv"))
    };
    let text = String::from_utf8(canonical_csv(2.0, 50.0, 0.0, 4)).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[7] = lines[7].replacen("0.0000", "1e999", 1);
    let r = c
        .send(
            c.http
                .post(c.url(&up))
                .multipart(form((lines.join("\n") + "\n").into_bytes())),
        )
        .await;
    r.problem(422);
    assert_eq!(r.json["issues"][0]["line"], 8, "{}", r.text);
    assert_eq!(recordings().await, 0);
    no_files_left(&server.data_dir).await;

    // Still serving, and a good upload still works — by form, then the same bytes by PUT are
    // the same recording.
    assert_eq!(c.get("/healthz").await.status, 200);
    let r = c.send(c.http.post(c.url(&up)).multipart(form(good.clone()))).await;
    assert_eq!(r.status, 201, "{}", r.text);
    let by_form = r.json["recording"]["id"].clone();
    let r = c.put_bytes(&up, good.clone()).await;
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(r.json["recording"]["id"], by_form);
    assert_eq!(recordings().await, 1);
    // A bad device id is refused for bytes already stored too (was: 200 with the existing
    // recording, as a duplicate, without looking at the id).
    c.put_bytes(&format!("{up}?device=de_nope"), good).await.problem(400);
    assert_eq!(recordings().await, 1);
}

/// Unknown routes (404) and methods a route does not have (405) are problem documents like
/// every other error (were: axum's empty bodies), with or without the dashboard's files served.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unknown_routes_and_methods_are_problems() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let web = dir.path().join("web");
    std::fs::create_dir_all(&web).unwrap();
    std::fs::write(web.join("index.html"), "<!doctype html><title>dashboard</title>").unwrap();
    let web_env = web.to_str().unwrap().to_string();
    for with_web in [false, true] {
        let env: &[(&str, &str)] = if with_web {
            &[("ROTOMETER_WEB_DIR", &web_env)]
        } else {
            &[]
        };
        let server = Server::start(dir.path(), env);
        let c = server.client(&admin);
        let study = c
            .create("/api/v1/studies", json!({"name": format!("routes {with_web}")}))
            .await;
        let study = study["id"].as_str().unwrap();

        let r = c.get("/api/v1/nonexistent-route").await;
        let d = r.problem(404);
        assert!(d.contains("/api/v1/nonexistent-route"), "{with_web}: {d}");
        assert_eq!(r.json["type"], "/problems/not-found", "{}", r.text);
        c.post("/api/v1/nonexistent-route", json!({})).await.problem(404);
        c.get(&format!("/api/v1/studies/{study}/nonexistent"))
            .await
            .problem(404);
        // Without a token too: nothing about the route depends on the caller.
        c.with_token("").get("/api/v1/nonexistent-route").await.problem(404);

        let r = c.send(c.http.delete(c.url(&format!("/api/v1/studies/{study}")))).await;
        let d = r.problem(405);
        assert!(d.contains("DELETE"), "{with_web}: {d}");
        assert_eq!(r.json["type"], "/problems/method-not-allowed", "{}", r.text);
        let resp = c
            .http
            .delete(c.url(&format!("/api/v1/studies/{study}")))
            .bearer_auth(&admin)
            .send()
            .await
            .unwrap();
        let allow = resp
            .headers()
            .get("allow")
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default();
        assert!(allow.contains("GET") && allow.contains("PATCH"), "Allow: {allow:?}");
        c.send(c.http.put(c.url("/api/v1/studies"))).await.problem(405);
        c.send(c.http.post(c.url("/healthz"))).await.problem(405);
        // The route still answers its own methods.
        assert_eq!(c.get(&format!("/api/v1/studies/{study}")).await.status, 200);

        if with_web {
            let r = c.get("/").await;
            assert_eq!(r.status, 200, "{}", r.text);
            assert!(r.text.contains("dashboard"), "{}", r.text);
            c.get("/no-such-file.js").await.problem(404);
        } else {
            c.get("/").await.problem(404);
        }
    }
}

/// A device can be deleted only while nothing refers to it (one registered by mistake): one
/// with recordings is 409 and stays, with its calibration history; deleting is a study admin's.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_device_in_use_cannot_be_deleted() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "devices").await;
    let up = c
        .put_bytes(
            &format!("{}?device={}", fx.upload_path(&fx.participant_a), fx.device),
            canonical_csv(2.0, 50.0, 0.0, 9),
        )
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    let used = format!("/api/v1/studies/{}/devices/{}", fx.study, fx.device);
    let r = c.delete(&used).await;
    r.problem(409);
    assert!(r.json["detail"].as_str().unwrap().contains("1 recording"), "{}", r.text);
    assert_eq!(c.get(&used).await.status, 200, "still there");

    let spare = c
        .create(
            &format!("/api/v1/studies/{}/devices", fx.study),
            json!({"serial": "TYPO-1"}),
        )
        .await;
    let spare = format!("/api/v1/studies/{}/devices/{}", fx.study, spare["id"].as_str().unwrap());
    let token = c
        .create(
            &format!("/api/v1/studies/{}/tokens", fx.study),
            json!({"role": "uploader"}),
        )
        .await;
    let uploader = c.with_token(token["token"].as_str().unwrap());
    uploader.delete(&spare).await.problem(403);
    assert_eq!(c.delete(&spare).await.status, 204);
    c.get(&spare).await.problem(404);
    c.delete(&spare).await.problem(404);
    let audit = c.audit(&fx.study).await;
    assert!(audit.iter().any(|e| e["action"] == "device.delete"), "{audit:?}");
}
