//! 20 uploads at once — 10 different files and 10 copies of one file (for one participant) — to
//! one study: every file is stored once, the copies are one recording (one 201, the rest 200), no request fails
//! (no "database is locked"), and every job completes.

use rotometer_e2e::*;
use std::collections::HashSet;
use std::time::Duration;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn twenty_concurrent_uploads_store_each_file_once() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "concurrent").await;
    let same = canonical_csv(30.0, 50.0, 10.0, 777);
    let mut files: Vec<Vec<u8>> = (0..10).map(|i| canonical_csv(30.0, 50.0, 10.0, i)).collect();
    files.extend(std::iter::repeat_n(same.clone(), 10));

    let mut tasks = Vec::new();
    for (i, f) in files.into_iter().enumerate() {
        let c = c.clone();
        // The copies go to one participant: the same bytes for another one are a mix-up (409).
        let p = if i % 2 == 0 || i >= 10 {
            fx.participant_a.clone()
        } else {
            fx.participant_b.clone()
        };
        let path = fx.upload_path(&p);
        tasks.push(tokio::spawn(async move { c.put_bytes(&path, f).await }));
    }
    let mut replies = Vec::new();
    for t in tasks {
        replies.push(t.await.unwrap());
    }
    for r in &replies {
        assert!(r.status == 201 || r.status == 200, "{} {}", r.status, r.text);
    }
    let same_sha = sha256_hex(&same);
    let same_replies: Vec<_> = replies
        .iter()
        .filter(|r| r.json["recording"]["sha256"] == same_sha.as_str())
        .collect();
    assert_eq!(same_replies.len(), 10);
    assert_eq!(
        same_replies.iter().filter(|r| r.status == 201).count(),
        1,
        "one copy created the recording"
    );
    let ids: HashSet<_> = same_replies
        .iter()
        .map(|r| r.json["recording"]["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids.len(), 1, "all copies answer with the same recording");
    assert_eq!(replies.iter().filter(|r| r.status == 201).count(), 11);

    let list = c.get(&format!("/api/v1/studies/{}/recordings", fx.study)).await;
    let recs = list.json["items"].as_array().unwrap();
    assert_eq!(recs.len(), 11);
    // Jobs: one per recording, all succeed.
    let mut heading_keys = HashSet::new();
    for r in recs {
        let id = r["id"].as_str().unwrap();
        let jobs = c.get(&format!("/api/v1/recordings/{id}/jobs")).await;
        let jobs = jobs.json.as_array().unwrap();
        assert_eq!(jobs.len(), 1);
        let done = c
            .wait_job(jobs[0]["id"].as_str().unwrap(), Duration::from_secs(120))
            .await;
        assert_eq!(done["state"], "succeeded", "{done}");
        let results = c.get(&format!("/api/v1/recordings/{id}/results")).await;
        heading_keys.insert(results.json[0]["heading_key"].as_str().unwrap().to_string());
    }
    // Stored files: the 11 recordings plus the distinct heading series, nothing else.
    assert_eq!(count_files(&dir.path().join("blobs")), 11 + heading_keys.len());
    assert_staging_empties(dir.path()).await;
}
