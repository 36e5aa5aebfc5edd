-- One row the health check rewrites on every `/healthz` and reads back through a new
-- connection: the check must prove that the database still takes a durable write (a full disk
-- or a read-only file fail it) and that what it wrote is in the file (a read alone can be
-- answered from a connection's page cache, also while the file has been emptied).
CREATE TABLE health_probe (
    id INTEGER PRIMARY KEY CHECK (id = 1),
    checked_at TEXT NOT NULL,
    nonce TEXT NOT NULL
);
