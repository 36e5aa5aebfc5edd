-- Each result's whole turns (report.turn_list): one row per turn of at least 45 degrees made
-- while walking, beside the counter events of turn_events. Results analysed before turns were
-- listed have none (re-analyse them to get them).
CREATE TABLE whole_turns (
    result_id     TEXT NOT NULL REFERENCES results(id) ON DELETE CASCADE,
    seq           INTEGER NOT NULL,
    start_s       REAL NOT NULL,
    end_s         REAL NOT NULL,
    angle_deg     REAL NOT NULL,
    direction     TEXT NOT NULL CHECK (direction IN ('left', 'right')),
    duration_s    REAL NOT NULL,
    peak_rate_dps REAL NOT NULL,
    mean_rate_dps REAL NOT NULL,
    steps         INTEGER,
    level_deg     INTEGER,
    PRIMARY KEY (result_id, seq)
);
