//! Groups that studies compare besides cohorts: participants carry diagnosis, affected side and
//! free attributes (validated on write, 422 naming the field); the cohort summary filters on
//! them and `/compare` splits a cohort by one of them (left- against right-handed controls).

use rotometer_e2e::*;
use serde_json::json;
use std::time::Duration;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn summaries_filter_and_compare_by_participant_fields() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "groups").await;
    let participants = format!("/api/v1/studies/{}/participants", fx.study);
    let controls = fx.cohort_b.clone();

    // Wrong values are refused, naming the field.
    for (body, field) in [
        (json!({"code": "X1", "affected_side": "up"}), "affected_side"),
        (
            json!({"code": "X1", "attributes": {"onset": {"side": "left"}}}),
            "attributes.onset",
        ),
        (json!({"code": "X1", "attributes": {"1st": true}}), "attributes"),
        (json!({"code": "X1", "attributes": [1, 2]}), "attributes"),
        (json!({"code": "X1", "diagnosis": "PD\u{200B}"}), "diagnosis"),
    ] {
        let r = c.post(&participants, body.clone()).await;
        assert!(r.problem(422).starts_with(field), "{body}: {}", r.text);
    }

    // Two left- and two right-handed controls; the left-handers turn left, the others right.
    let mut jobs = Vec::new();
    for (seed, (code, hand, yaw, attrs)) in [
        ("L1", "left", 40.0, json!({"onset": "left", "years": 3})),
        ("L2", "left", 40.0, json!({"onset": "right", "years": 5})),
        ("R1", "right", -40.0, json!({"onset": "left", "medicated": true})),
        ("R2", "right", -40.0, json!({})),
    ]
    .into_iter()
    .enumerate()
    {
        let p = c
            .create(
                &participants,
                json!({"code": code, "cohort_id": controls, "handedness": hand, "diagnosis": "control",
                       "affected_side": "none", "attributes": attrs}),
            )
            .await;
        assert_eq!(p["attributes"], attrs);
        let id = p["id"].as_str().unwrap().to_string();
        let up = c
            .put_bytes(
                &format!("{}?ambulation=off", fx.upload_path(&id)),
                canonical_csv(60.0, 50.0, yaw, seed as u32),
            )
            .await;
        assert_eq!(up.status, 201, "{}", up.text);
        jobs.push(up.json["job"]["id"].as_str().unwrap().to_string());
    }
    for j in &jobs {
        let done = c.wait_job(j, Duration::from_secs(120)).await;
        assert_eq!(done["state"], "succeeded", "{done}");
    }

    let summary = |q: &str| format!("/api/v1/studies/{}/cohorts/{controls}/summary{q}", fx.study);
    let all = c.get(&summary("")).await;
    assert_eq!(all.json["participants"], 4, "{}", all.text);
    let left = c.get(&summary("?handedness=left")).await;
    assert_eq!(left.json["participants"], 2, "{}", left.text);
    assert_eq!(left.json["filter"]["handedness"], "left");
    assert!(
        left.json["levels"][0]["mean_li"].as_f64().unwrap() < -0.9,
        "{}",
        left.text
    );
    let onset = c.get(&summary("?attribute=onset:left")).await;
    assert_eq!(onset.json["participants"], 2, "{}", onset.text);
    let years = c.get(&summary("?attribute=years:5&diagnosis=control")).await;
    assert_eq!(years.json["participants"], 1, "{}", years.text);
    c.get(&summary("?attribute=nokey")).await.problem(400);

    let compare = format!(
        "/api/v1/studies/{}/compare?a={controls}&b={controls}&by=handedness&a_value=left&b_value=right",
        fx.study
    );
    let r = c.get(&compare).await;
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(
        (r.json["participants_a"].as_u64(), r.json["participants_b"].as_u64()),
        (Some(2), Some(2))
    );
    assert_eq!(r.json["group_a"]["value"], "left");
    let level = &r.json["levels"][0];
    assert!(
        level["mean_li_a"].as_f64().unwrap() < -0.9 && level["mean_li_b"].as_f64().unwrap() > 0.9,
        "{}",
        r.text
    );
    assert!(level["mann_whitney"].is_object(), "{}", r.text);
    // Without cohorts: every participant of the study, split by an attribute.
    let r = c
        .get(&format!(
            "/api/v1/studies/{}/compare?by=attr.onset&a_value=left&b_value=right",
            fx.study
        ))
        .await;
    assert_eq!(
        (r.json["participants_a"].as_u64(), r.json["participants_b"].as_u64()),
        (Some(2), Some(1)),
        "{}",
        r.text
    );
    assert_eq!(r.json["cohort_a"], "all");
    for bad in ["by=shoe&a_value=1&b_value=2", "by=handedness&a_value=left", ""] {
        c.get(&format!("/api/v1/studies/{}/compare?{bad}", fx.study))
            .await
            .problem(400);
    }
}
