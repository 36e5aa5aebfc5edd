-- One row the health check rewrites on every `/healthz`: the check must prove that the
-- database still takes a durable write (a full disk, a read-only file, a lost lock all fail
-- it), and a read alone can be answered from a connection's page cache.
CREATE TABLE health_probe (
    id INTEGER PRIMARY KEY CHECK (id = 1),
    checked_at TEXT NOT NULL
);
