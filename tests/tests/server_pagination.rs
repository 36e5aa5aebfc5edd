//! Pagination on every list (issue 6): the three lists that answer bare JSON arrays — a study's
//! tokens, a recording's results and a recording's jobs — take the same `limit`/`offset` as the
//! `{items, …}` lists, with the same defaults, bounds and 400 for bad values, and keep their
//! array shape (the dashboard reads them as arrays).

use rotometer_e2e::*;
use serde_json::{Value, json};
use std::time::Duration;

const JOB_TIMEOUT: Duration = Duration::from_secs(120);

fn ids(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x["id"].as_str().unwrap().to_string())
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn array_lists_take_limit_and_offset() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "pages").await;

    // Four tokens of the study (the creating token is its admin, and three more); a recording with two jobs and two results.
    for role in ["viewer", "uploader", "admin"] {
        c.create(&format!("/api/v1/studies/{}/tokens", fx.study), json!({"role": role}))
            .await;
    }
    let up = c
        .put_bytes(&fx.upload_path(&fx.participant_a), canonical_csv(2.0, 50.0, 30.0, 1))
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    let rec = up.json["recording"]["id"].as_str().unwrap().to_string();
    c.wait_job(up.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT).await;
    let re = c
        .post(&format!("/api/v1/recordings/{rec}/analyses"), json!({"method": "raw"}))
        .await;
    assert_eq!(re.status, 201, "{}", re.text);
    c.wait_job(re.json["id"].as_str().unwrap(), JOB_TIMEOUT).await;

    let lists = [
        (format!("/api/v1/studies/{}/tokens", fx.study), 4),
        (format!("/api/v1/recordings/{rec}/results"), 2),
        (format!("/api/v1/recordings/{rec}/jobs"), 2),
    ];
    for (path, n) in &lists {
        // Without parameters: everything (default limit 100), as an array.
        let all = c.get(path).await;
        assert_eq!(all.status, 200, "{path}: {}", all.text);
        let all = ids(&all.json);
        assert_eq!(all.len(), *n, "{path}: {all:?}");
        // limit=1: the first item only, still an array.
        let r = c.get(&format!("{path}?limit=1")).await;
        assert_eq!(r.status, 200, "{path}: {}", r.text);
        assert_eq!(ids(&r.json), all[..1], "{path}?limit=1");
        // offset skips, alone and with a limit; past the end is an empty array.
        assert_eq!(
            ids(&c.get(&format!("{path}?offset=1")).await.json),
            all[1..],
            "{path}?offset=1"
        );
        assert_eq!(
            ids(&c.get(&format!("{path}?limit=1&offset=1")).await.json),
            all[1..2],
            "{path}?limit=1&offset=1"
        );
        let end = all.len();
        assert!(
            ids(&c.get(&format!("{path}?offset={end}")).await.json).is_empty(),
            "{path}"
        );
        assert_eq!(ids(&c.get(&format!("{path}?limit=1000")).await.json), all, "{path}");
    }

    // Bad values are the same 400 as on the `{items, …}` lists.
    let paged = format!("/api/v1/studies/{}/participants", fx.study);
    for (path, _) in lists.iter().chain([(paged, 0)].iter()) {
        for bad in [
            "limit=0",
            "limit=1001",
            "limit=-1",
            "offset=-1",
            "limit=abc",
            "offset=x",
        ] {
            c.get(&format!("{path}?{bad}")).await.problem(400);
        }
    }
    // The study's jobs by state: a known state filters, an unknown one is a 400, not an
    // empty list.
    let jobs = format!("/api/v1/studies/{}/jobs", fx.study);
    let done = c.get(&format!("{jobs}?state=succeeded")).await;
    assert_eq!(done.status, 200, "{}", done.text);
    assert_eq!(done.json["items"].as_array().unwrap().len(), 2, "{}", done.text);
    for bad in ["state=bogus", "state="] {
        let detail = c.get(&format!("{jobs}?{bad}")).await.problem(400);
        assert!(detail.contains("queued, running, succeeded, failed, dead"), "{detail}");
    }
}
