-- The recording's start as a normalised UTC instant (`YYYY-MM-DDTHH:MM:SS.ffffffZ`, the
-- database's timestamp form), so that date filters and ordering compare instants and not the
-- file's own text: compared as text, `2024-03-01T00:30:00+01:00` (29 February, 23:30 UTC) fell
-- on 1 March and `2024-03-01 10:00:00` sorted before `2024-03-01T…`. Written by the server on
-- insert and, for rows from before this migration, at start-up (the parsing is the server's,
-- `timeutil::normalize`). NULL where the file has no start time or one that does not parse.
ALTER TABLE recordings ADD COLUMN start_utc TEXT;
CREATE INDEX recordings_study_start ON recordings(study_id, start_utc);
