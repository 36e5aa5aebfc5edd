//! Recordings across studies and in time: deleting a recording while the same bytes are being
//! uploaded to another study loses nothing, deleting one while its analysis runs leaves nothing
//! behind, and date filters and ordering use the recording's start as an instant (UTC), not the
//! file's text.

use rotometer_e2e::*;
use std::time::Duration;

const JOB_TIMEOUT: Duration = Duration::from_secs(120);
/// Rounds of the race: with the delete side unguarded, 40 rounds caught it in 1 of 3 runs.
const ROUNDS: u32 = 120;

/// Study A holds a file; the same bytes are uploaded to study B while A's recording is deleted.
/// The file is one object in the store: the delete must not remove it from under B's upload
/// (which answered 201 for a recording without a file before the store and its references were
/// kept apart, `server/src/object_refs.rs`: 2 of 40 rounds in review). Every round's B recording
/// must be analysable, i.e. its file must exist.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn deleting_while_the_same_bytes_are_uploaded_elsewhere_loses_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let a = Fixture::create(&c, "study A").await;
    let b = Fixture::create(&c, "study B").await;
    let mut b_jobs = Vec::new();
    for round in 0..ROUNDS {
        let bytes = canonical_csv(6.0, 50.0, 5.0, 10_000 + round);
        let up_a = c.put_bytes(&a.upload_path(&a.participant_a), bytes.clone()).await;
        assert_eq!(up_a.status, 201, "{}", up_a.text);
        let rec_a = up_a.json["recording"]["id"].as_str().unwrap().to_string();
        let (c1, c2) = (c.clone(), c.clone());
        let path_b = b.upload_path(&b.participant_a);
        let upload_b = tokio::spawn(async move { c1.put_bytes(&path_b, bytes).await });
        let delete_a = tokio::spawn(async move { c2.delete(&format!("/api/v1/recordings/{rec_a}")).await });
        let (up_b, del_a) = (upload_b.await.unwrap(), delete_a.await.unwrap());
        assert_eq!(del_a.status, 204, "round {round}: {}", del_a.text);
        assert_eq!(up_b.status, 201, "round {round}: {}", up_b.text);
        let rec_b = up_b.json["recording"]["id"].as_str().unwrap().to_string();
        let got = c.get(&format!("/api/v1/recordings/{rec_b}")).await;
        assert_eq!(got.status, 200, "round {round}: {}", got.text);
        b_jobs.push((round, rec_b, up_b.json["job"]["id"].as_str().unwrap().to_string()));
    }
    let mut heading_keys = std::collections::HashSet::new();
    for (round, rec, job) in b_jobs {
        let done = c.wait_job(&job, JOB_TIMEOUT).await;
        assert_eq!(
            done["state"], "succeeded",
            "round {round}: study B's file is gone: {done}"
        );
        let results = c.get(&format!("/api/v1/recordings/{rec}/results")).await;
        heading_keys.insert(results.json[0]["heading_key"].as_str().unwrap().to_string());
    }
    // A's recordings are deleted, but their bytes are B's: B's files and the distinct
    // heading series are stored, nothing else.
    assert_eq!(
        count_files(&dir.path().join("blobs")),
        ROUNDS as usize + heading_keys.len()
    );
    assert_staging_empties(dir.path()).await;
}

/// A recording deleted while its analysis job runs: the delete answers 204 at once, and the job,
/// which finishes its analysis afterwards, stores nothing — no result row, no heading file left
/// in the store (`jobs/analyze.rs`: the completion is fenced by the job's lease, and a heading
/// file it wrote is dropped again) — while the server goes on analysing other uploads.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn deleting_a_recording_while_its_job_runs_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    // One worker: the next upload's job starts only once the deleted recording's job is done.
    let server = Server::start(dir.path(), &[("ROTOMETER_WORKERS", "1")]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "delete while running").await;
    // Long enough that the analysis is still running when it is deleted (8 h at 50 Hz).
    let up = c
        .put_bytes(
            &fx.upload_path(&fx.participant_a),
            canonical_csv(8.0 * 3600.0, 50.0, 5.0, 21),
        )
        .await;
    assert_eq!(up.status, 201, "{}", up.text);
    let rec = up.json["recording"]["id"].as_str().unwrap().to_string();
    let job = up.json["job"]["id"].as_str().unwrap().to_string();
    c.wait_running(
        &job,
        JOB_TIMEOUT,
        "the job finished before the delete; make the input longer",
    )
    .await;
    let del = c.delete(&format!("/api/v1/recordings/{rec}")).await;
    assert_eq!(del.status, 204, "{}", del.text);
    assert_eq!(
        c.get(&format!("/api/v1/jobs/{job}")).await.status,
        404,
        "the job went with it"
    );

    // The next upload's job runs after the deleted one's worker is done with it.
    let next = c
        .put_bytes(&fx.upload_path(&fx.participant_b), canonical_csv(10.0, 50.0, 5.0, 22))
        .await;
    assert_eq!(next.status, 201, "{}", next.text);
    let done = c.wait_job(next.json["job"]["id"].as_str().unwrap(), JOB_TIMEOUT).await;
    assert_eq!(done["state"], "succeeded", "{done}");

    assert_eq!(c.get(&format!("/api/v1/recordings/{rec}")).await.status, 404);
    assert_eq!(c.get(&format!("/api/v1/recordings/{rec}/results")).await.status, 404);
    let recs = c.get(&format!("/api/v1/studies/{}/recordings", fx.study)).await;
    assert_eq!(recs.json["items"].as_array().unwrap().len(), 1, "{}", recs.text);
    // In the store: the other recording's file and its heading series, nothing of the deleted one.
    assert_eq!(count_files(&dir.path().join("blobs")), 2);
    assert_staging_empties(dir.path()).await;
    let audit = c.audit(&fx.study).await;
    assert!(
        audit
            .iter()
            .any(|e| e["action"] == "recording.delete" && e["target"] == rec.as_str()),
        "the delete is audited: {audit:?}"
    );
}

/// A small canonical CSV that starts at `start_time` (as the file writes it).
fn starting_at(start_time: &str, seed: u32) -> Vec<u8> {
    let text = String::from_utf8(canonical_csv(4.0, 50.0, 0.0, seed)).unwrap();
    text.replacen("2024-05-01T10:00:00Z", start_time, 1).into_bytes()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn date_filters_and_order_compare_instants() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "dates").await;
    // 29 February 23:30 UTC, written with an offset (its text says 1 March).
    let late_feb = ("2024-03-01T00:30:00+01:00", "2024-02-29T23:30:00.000000Z");
    // 1 March 10:00 without a zone (taken as UTC; its text sorts before any `…T…` of that day).
    let march = ("2024-03-01 10:00:00", "2024-03-01T10:00:00.000000Z");
    // 1 March 08:00 UTC.
    let march_early = ("2024-03-01T08:00:00Z", "2024-03-01T08:00:00.000000Z");
    let mut ids = std::collections::HashMap::new();
    for (i, (text, utc)) in [late_feb, march, march_early].into_iter().enumerate() {
        let up = c
            .put_bytes(&fx.upload_path(&fx.participant_a), starting_at(text, i as u32))
            .await;
        assert_eq!(up.status, 201, "{}", up.text);
        assert_eq!(up.json["recording"]["start_time"], text, "the file's text is kept");
        assert_eq!(up.json["recording"]["start_utc"], utc);
        ids.insert(text, up.json["recording"]["id"].as_str().unwrap().to_string());
    }
    let listed = |q: &'static str| {
        let c = c.clone();
        let study = fx.study.clone();
        async move {
            let r = c.get(&format!("/api/v1/studies/{study}/recordings?{q}")).await;
            assert_eq!(r.status, 200, "{}", r.text);
            r.json["items"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x["id"].as_str().unwrap().to_string())
                .collect::<Vec<_>>()
        }
    };
    assert_eq!(
        listed("from=2024-03-01&to=2024-03-02").await,
        [ids[march_early.0].clone(), ids[march.0].clone()],
        "1 March, in time order"
    );
    assert_eq!(listed("from=2024-02-29&to=2024-03-01").await, [ids[late_feb.0].clone()]);
    assert_eq!(
        listed("from=2024-03-01T10:00:00Z").await,
        [ids[march.0].clone()],
        "a recording starting exactly at `from` is in"
    );
    assert_eq!(
        listed("limit=10").await,
        [
            ids[late_feb.0].clone(),
            ids[march_early.0].clone(),
            ids[march.0].clone()
        ],
        "the whole list in time order"
    );
}
