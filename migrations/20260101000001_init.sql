-- rotometer study server: initial schema (SQLite dialect kept close to standard SQL so that a
-- PostgreSQL port only needs this file rewritten, not the queries' shapes).
-- Times are RFC 3339 UTC text with microseconds ("2026-01-02T03:04:05.000006Z") so that text
-- order is time order; job scheduling times are integer Unix milliseconds.

CREATE TABLE studies (
    id          TEXT PRIMARY KEY,
    name        TEXT NOT NULL,
    description TEXT,
    created_at  TEXT NOT NULL
);

CREATE TABLE cohorts (
    id          TEXT PRIMARY KEY,
    study_id    TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
    name        TEXT NOT NULL,
    description TEXT,
    created_at  TEXT NOT NULL,
    UNIQUE (study_id, name)
);

CREATE TABLE participants (
    id          TEXT PRIMARY KEY,
    study_id    TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
    -- Pseudonymous code, never a name.
    code        TEXT NOT NULL,
    cohort_id   TEXT REFERENCES cohorts(id) ON DELETE SET NULL,
    handedness  TEXT,
    sex         TEXT,
    age_band    TEXT,
    notes       TEXT,
    created_at  TEXT NOT NULL,
    UNIQUE (study_id, code)
);
CREATE INDEX participants_cohort ON participants(cohort_id);

CREATE TABLE devices (
    id          TEXT PRIMARY KEY,
    study_id    TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
    -- Serial / device id exactly as the logger reports it.
    serial      TEXT NOT NULL,
    model       TEXT,
    -- "auto" or three signed sensor axes for body x,y,z ("-z,y,x").
    mounting    TEXT NOT NULL DEFAULT 'auto',
    created_at  TEXT NOT NULL,
    UNIQUE (study_id, serial)
);

-- Immutable profile versions. A session-based profile points at the blob of its session.
CREATE TABLE calibration_profiles (
    id            TEXT PRIMARY KEY,
    device_id     TEXT NOT NULL REFERENCES devices(id) ON DELETE CASCADE,
    version       INTEGER NOT NULL,
    valid_from    TEXT NOT NULL,
    valid_to      TEXT,
    source        TEXT NOT NULL CHECK (source IN ('json', 'session')),
    session_sha256 TEXT,
    profile_json  TEXT NOT NULL,
    quality_json  TEXT,
    magnetometer_passed INTEGER NOT NULL DEFAULT 0,
    created_at    TEXT NOT NULL,
    UNIQUE (device_id, version)
);

CREATE TABLE recordings (
    id             TEXT PRIMARY KEY,
    study_id       TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
    participant_id TEXT NOT NULL REFERENCES participants(id),
    device_id      TEXT REFERENCES devices(id),
    sha256         TEXT NOT NULL,
    size_bytes     INTEGER NOT NULL,
    -- Key in the file store (content address).
    storage_key    TEXT NOT NULL,
    format         TEXT,
    file_name      TEXT,
    start_time     TEXT,
    samples        INTEGER,
    duration_s     REAL,
    device_serial  TEXT,
    uploaded_at    TEXT NOT NULL,
    uploaded_by    TEXT,
    UNIQUE (study_id, sha256)
);
CREATE INDEX recordings_participant ON recordings(participant_id);

CREATE TABLE jobs (
    id               TEXT PRIMARY KEY,
    kind             TEXT NOT NULL CHECK (kind IN ('analyze', 'calibrate')),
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
    -- What decides the result: the AnalysisConfig JSON (without the profile), method, version.
    params_json      TEXT NOT NULL,
    method           TEXT,
    algorithm_version TEXT NOT NULL,
    calibration_profile_id TEXT,
    result_id        TEXT,
    created_at       TEXT NOT NULL,
    started_at       TEXT,
    finished_at      TEXT
);
CREATE INDEX jobs_due ON jobs(state, run_after_ms);
CREATE INDEX jobs_recording ON jobs(recording_id);

CREATE TABLE results (
    id               TEXT PRIMARY KEY,
    job_id           TEXT NOT NULL UNIQUE REFERENCES jobs(id) ON DELETE CASCADE,
    recording_id     TEXT NOT NULL REFERENCES recordings(id) ON DELETE CASCADE,
    study_id         TEXT NOT NULL,
    participant_id   TEXT NOT NULL,
    algorithm_version TEXT NOT NULL,
    method           TEXT NOT NULL,
    params_json      TEXT NOT NULL,
    calibration_profile_id TEXT,
    calibration_warning TEXT,
    -- The analyze document without the heading samples (those are in the heading file).
    report_json      TEXT NOT NULL,
    heading_key      TEXT NOT NULL,
    samples          INTEGER NOT NULL,
    duration_s       REAL NOT NULL,
    walking_s        REAL NOT NULL,
    created_at       TEXT NOT NULL
);
CREATE INDEX results_recording ON results(recording_id, created_at);
CREATE INDEX results_participant ON results(participant_id);

CREATE TABLE result_counts (
    result_id  TEXT NOT NULL REFERENCES results(id) ON DELETE CASCADE,
    level_deg  INTEGER NOT NULL,
    left_count  INTEGER NOT NULL,
    right_count INTEGER NOT NULL,
    PRIMARY KEY (result_id, level_deg)
);

CREATE TABLE turn_events (
    result_id  TEXT NOT NULL REFERENCES results(id) ON DELETE CASCADE,
    seq        INTEGER NOT NULL,
    level_deg  INTEGER NOT NULL,
    direction  TEXT NOT NULL CHECK (direction IN ('left', 'right')),
    start_s    REAL NOT NULL,
    end_s      REAL NOT NULL,
    angle_deg  REAL NOT NULL,
    PRIMARY KEY (result_id, seq)
);

CREATE TABLE segments (
    result_id  TEXT NOT NULL REFERENCES results(id) ON DELETE CASCADE,
    seq        INTEGER NOT NULL,
    start_s    REAL NOT NULL,
    end_s      REAL NOT NULL,
    steps      INTEGER,
    PRIMARY KEY (result_id, seq)
);

CREATE TABLE tokens (
    id           TEXT PRIMARY KEY,
    -- SHA-256 of the secret, hex. The secret itself is shown once and never stored.
    secret_sha256 TEXT NOT NULL UNIQUE,
    label        TEXT,
    server_admin INTEGER NOT NULL DEFAULT 0,
    created_at   TEXT NOT NULL,
    created_by   TEXT,
    revoked_at   TEXT
);

CREATE TABLE token_roles (
    token_id  TEXT NOT NULL REFERENCES tokens(id) ON DELETE CASCADE,
    study_id  TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
    role      TEXT NOT NULL CHECK (role IN ('admin', 'uploader', 'viewer')),
    PRIMARY KEY (token_id, study_id)
);

-- Append-only: the triggers refuse updates and deletes.
CREATE TABLE audit_log (
    seq        INTEGER PRIMARY KEY AUTOINCREMENT,
    at         TEXT NOT NULL,
    token_id   TEXT,
    action     TEXT NOT NULL,
    study_id   TEXT,
    target     TEXT,
    request_id TEXT,
    detail     TEXT
);
CREATE TRIGGER audit_log_no_update BEFORE UPDATE ON audit_log
BEGIN SELECT RAISE(ABORT, 'audit_log is append-only'); END;
CREATE TRIGGER audit_log_no_delete BEFORE DELETE ON audit_log
BEGIN SELECT RAISE(ABORT, 'audit_log is append-only'); END;
