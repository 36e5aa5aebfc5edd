-- What studies compare besides cohorts: a diagnosis, the affected (onset) side, and free
-- attributes (a JSON object of strings, numbers and booleans). Validated by the server on
-- write (server/src/handlers/participants.rs); the cohort summary and /compare filter on them.
ALTER TABLE participants ADD COLUMN diagnosis TEXT;
ALTER TABLE participants ADD COLUMN affected_side TEXT CHECK (affected_side IN ('left', 'right', 'none'));
ALTER TABLE participants ADD COLUMN attributes TEXT CHECK (attributes IS NULL OR json_type(attributes) = 'object');
