-- Each result's turns per walking bout, per UTC day and per odd/even half, at every level it
-- counts (rotometer_core::stats::bouts::BoutTable): the participant summary's bootstrap CI and
-- overdispersion come from the bouts, the day LIs and the cohort's test-retest ICC from the
-- days, the split-half reliability from the halves. Written with the result; results stored
-- before this table existed are filled at start-up from their report.
CREATE TABLE result_bouts (
    result_id   TEXT NOT NULL REFERENCES results(id) ON DELETE CASCADE,
    seq         INTEGER NOT NULL,
    day         TEXT NOT NULL,
    start_s     REAL NOT NULL,
    end_s       REAL NOT NULL,
    level_deg   INTEGER NOT NULL,
    left_count  INTEGER NOT NULL,
    right_count INTEGER NOT NULL,
    PRIMARY KEY (result_id, seq, level_deg)
);
CREATE TABLE result_days (
    result_id   TEXT NOT NULL REFERENCES results(id) ON DELETE CASCADE,
    day         TEXT NOT NULL,
    walking_s   REAL NOT NULL,
    level_deg   INTEGER NOT NULL,
    left_count  INTEGER NOT NULL,
    right_count INTEGER NOT NULL,
    PRIMARY KEY (result_id, day, level_deg)
);
CREATE TABLE result_halves (
    result_id   TEXT NOT NULL REFERENCES results(id) ON DELETE CASCADE,
    odd         INTEGER NOT NULL CHECK (odd IN (0, 1)),
    level_deg   INTEGER NOT NULL,
    left_count  INTEGER NOT NULL,
    right_count INTEGER NOT NULL,
    PRIMARY KEY (result_id, odd, level_deg)
);
