-- no-transaction
-- Validation on a known path (docs/validation.md): stored reference paths, validations, and the
-- job kind 'validate'.
--
-- SQLite cannot change a CHECK constraint in place, so `jobs` is rebuilt with the procedure of
-- https://www.sqlite.org/lang_altertable.html#otheralter: foreign keys off (otherwise dropping
-- the old table would cascade into `results`), new table, copy, drop, rename, all in one
-- transaction, then foreign keys back on. The directive on the first line tells sqlx not to wrap
-- the file in its own transaction, because `PRAGMA foreign_keys` is a no-op inside one.
PRAGMA foreign_keys = OFF;
BEGIN IMMEDIATE;

CREATE TABLE jobs_new (
    id               TEXT PRIMARY KEY,
    kind             TEXT NOT NULL CHECK (kind IN ('analyze', 'calibrate', 'validate')),
    study_id         TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
    recording_id     TEXT REFERENCES recordings(id) ON DELETE CASCADE,
    device_id        TEXT REFERENCES devices(id) ON DELETE CASCADE,
    -- For calibrate jobs: the session file in the store.
    input_key        TEXT,
    state            TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'dead')),
    attempts         INTEGER NOT NULL DEFAULT 0,
    max_attempts     INTEGER NOT NULL,
    run_after_ms     INTEGER NOT NULL,
    lease_owner      TEXT,
    lease_expires_ms INTEGER,
    heartbeat_ms     INTEGER,
    progress         REAL NOT NULL DEFAULT 0,
    error            TEXT,
    -- What decides the result: the AnalysisConfig JSON (without the profile), method, version;
    -- for validate jobs the validation's parameters.
    params_json      TEXT NOT NULL,
    method           TEXT,
    algorithm_version TEXT NOT NULL,
    calibration_profile_id TEXT,
    result_id        TEXT,
    created_at       TEXT NOT NULL,
    started_at       TEXT,
    finished_at      TEXT
);
INSERT INTO jobs_new SELECT id, kind, study_id, recording_id, device_id, input_key, state, attempts,
    max_attempts, run_after_ms, lease_owner, lease_expires_ms, heartbeat_ms, progress, error,
    params_json, method, algorithm_version, calibration_profile_id, result_id, created_at,
    started_at, finished_at FROM jobs;
DROP TABLE jobs;
ALTER TABLE jobs_new RENAME TO jobs;
CREATE INDEX jobs_due ON jobs(state, run_after_ms);
CREATE INDEX jobs_recording ON jobs(recording_id);

-- A reference path (legs and turns from a map), as uploaded; immutable.
CREATE TABLE reference_paths (
    id          TEXT PRIMARY KEY,
    study_id    TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
    -- The path's own `name`.
    name        TEXT NOT NULL,
    -- The reference path JSON exactly as uploaded (checked by ReferencePath::from_json).
    json        TEXT NOT NULL,
    created_at  TEXT NOT NULL,
    -- Id of the token that stored it.
    created_by  TEXT
);
CREATE INDEX reference_paths_study ON reference_paths(study_id, created_at);

-- One validation: recordings of the study compared with a reference path by a 'validate' job.
-- The recordings are a JSON array of ids (their order is the report's order); a recording
-- deleted later leaves the stored report as it was.
CREATE TABLE validations (
    id                TEXT PRIMARY KEY,
    study_id          TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
    reference_path_id TEXT NOT NULL REFERENCES reference_paths(id) ON DELETE CASCADE,
    job_id            TEXT NOT NULL UNIQUE REFERENCES jobs(id) ON DELETE CASCADE,
    recording_ids_json TEXT NOT NULL,
    params_json       TEXT NOT NULL,
    -- The ValidationReport JSON (`rotometer validate --json`), once the job succeeded.
    report_json       TEXT,
    created_at        TEXT NOT NULL,
    created_by        TEXT
);
CREATE INDEX validations_study ON validations(study_id, created_at);

COMMIT;
PRAGMA foreign_keys = ON;
