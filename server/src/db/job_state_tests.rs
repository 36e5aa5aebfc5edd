//! The job table's state machine on a real (migrated) database: a transient failure re-queues
//! the job behind its back-off and the last allowed attempt buries it as `dead`; a lease that
//! expires goes to another worker, whose result alone counts (the old owner is fenced off).

use super::jobs::{self, NewJob};
use super::{Pool, begin_write, now_ms};

async fn database(dir: &std::path::Path) -> Pool {
    super::connect(&format!("sqlite://{}", dir.join("jobs.db").display()))
        .await
        .unwrap()
}

/// A queued calibrate job (no recording row needed) allowing `max_attempts` attempts.
async fn queued_job(pool: &Pool, max_attempts: i64) -> String {
    let study = super::studies::insert(pool, "jobs", None).await.unwrap();
    let job = jobs::insert(
        pool,
        &NewJob {
            kind: jobs::KIND_CALIBRATE,
            study_id: &study.id,
            recording_id: None,
            device_id: None,
            input_key: None,
            params_json: "{}",
            method: None,
            algorithm_version: "test",
            max_attempts,
        },
    )
    .await
    .unwrap();
    assert_eq!((job.state.as_str(), job.attempts), ("queued", 0));
    job.id
}

async fn claim(pool: &Pool, owner: &str, lease_ms: i64) -> Option<jobs::Job> {
    let mut tx = begin_write(pool).await.unwrap();
    let job = jobs::claim_next(&mut tx, owner, lease_ms).await.unwrap();
    tx.commit().await.unwrap();
    job
}

/// `owner` claims the next job with a 1 ms lease and stops beating (its process died): once
/// this returns, the lease has expired.
async fn claimed_by_a_worker_that_dies(pool: &Pool, owner: &str) {
    assert!(claim(pool, owner, 1).await.is_some());
    tokio::time::sleep(std::time::Duration::from_millis(20)).await;
}

async fn get(pool: &Pool, id: &str) -> jobs::Job {
    jobs::get(pool, id).await.unwrap().unwrap()
}

#[tokio::test]
async fn transient_failures_back_off_then_the_last_attempt_is_dead() {
    let dir = tempfile::tempdir().unwrap();
    let pool = database(dir.path()).await;
    let id = queued_job(&pool, 2).await;

    let first = claim(&pool, "w1", 60_000).await.expect("a queued job is due");
    assert_eq!(
        (first.id.as_str(), first.state.as_str(), first.attempts),
        (id.as_str(), "running", 1)
    );
    // Attempt 1 fails transiently: back in the queue, not due before its back-off.
    let before = now_ms();
    assert!(
        jobs::retry_or_bury(&pool, &id, "w1", "disk full", 60_000)
            .await
            .unwrap()
    );
    let j = get(&pool, &id).await;
    assert_eq!(
        (j.state.as_str(), j.attempts, j.error.as_deref()),
        ("queued", 1, Some("disk full"))
    );
    assert!(
        j.run_after_ms >= before + 60_000,
        "{} < {}",
        j.run_after_ms,
        before + 60_000
    );
    assert!(j.finished_at.is_none());
    assert!(
        claim(&pool, "w2", 60_000).await.is_none(),
        "not due during its back-off"
    );

    // Once due (a back-off of 0 here), attempt 2 runs; its failure is the last allowed.
    sqlx::query("UPDATE jobs SET run_after_ms = ? WHERE id = ?")
        .bind(now_ms())
        .bind(&id)
        .execute(&pool)
        .await
        .unwrap();
    let second = claim(&pool, "w2", 60_000).await.expect("due after its back-off");
    assert_eq!(second.attempts, 2);
    assert!(
        !jobs::retry_or_bury(&pool, &id, "w1", "stale owner", 0).await.unwrap(),
        "fenced"
    );
    let before = now_ms();
    assert!(
        jobs::retry_or_bury(&pool, &id, "w2", "disk still full", 60_000)
            .await
            .unwrap()
    );
    let dead = get(&pool, &id).await;
    assert_eq!((dead.state.as_str(), dead.attempts), ("dead", 2));
    assert_eq!(dead.error.as_deref(), Some("disk still full"));
    assert!(dead.finished_at.is_some());
    // A dead job is never run again, so it announces no next attempt.
    assert!(
        dead.run_after_ms <= before,
        "dead job's run_after_ms {} is in the future",
        dead.run_after_ms
    );
    assert!(claim(&pool, "w3", 60_000).await.is_none());
}

#[tokio::test]
async fn an_expired_lease_goes_to_another_worker_and_only_its_result_counts() {
    let dir = tempfile::tempdir().unwrap();
    let pool = database(dir.path()).await;
    let id = queued_job(&pool, 3).await;

    claimed_by_a_worker_that_dies(&pool, "w1").await;
    // The job is due again, for w2.
    let taken = claim(&pool, "w2", 60_000)
        .await
        .expect("an expired lease is taken over");
    assert_eq!((taken.id.as_str(), taken.attempts), (id.as_str(), 2));
    assert!(!jobs::holds_lease(&pool, &id, "w1").await.unwrap());
    assert!(
        !jobs::heartbeat(&pool, &id, "w1", 60_000, 0.5).await.unwrap(),
        "w1 learns it lost the lease"
    );
    assert!(
        !jobs::complete(&pool, &id, "w1", None, None, None).await.unwrap(),
        "w1's result is refused"
    );
    assert!(jobs::heartbeat(&pool, &id, "w2", 60_000, 0.5).await.unwrap());
    assert!(jobs::complete(&pool, &id, "w2", None, None, Some("imu")).await.unwrap());
    let done = get(&pool, &id).await;
    assert_eq!(
        (done.state.as_str(), done.progress, done.method.as_deref()),
        ("succeeded", 1.0, Some("imu"))
    );
    assert!(
        !jobs::fail(&pool, &id, "w2", "late").await.unwrap(),
        "a finished job stays finished"
    );
}

#[tokio::test]
async fn a_lease_that_expires_after_the_last_attempt_buries_the_job() {
    let dir = tempfile::tempdir().unwrap();
    let pool = database(dir.path()).await;
    let id = queued_job(&pool, 1).await;
    claimed_by_a_worker_that_dies(&pool, "w1").await;
    assert!(claim(&pool, "w2", 60_000).await.is_none(), "no attempt left");
    let dead = get(&pool, &id).await;
    assert_eq!((dead.state.as_str(), dead.attempts), ("dead", 1));
    assert!(dead.error.unwrap().contains("lease expired"));
}
