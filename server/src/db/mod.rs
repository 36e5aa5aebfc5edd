//! All SQL lives in this module, one file per aggregate, as small named functions.
//!
//! Handlers and workers never write SQL; they call these functions with a pool or a
//! transaction. That keeps the SQLite dialect in one place, so PostgreSQL can replace it later.
//!
//! SQLite under concurrency (ENGINEERING-NOTES): WAL journal, `synchronous = NORMAL`, a busy
//! timeout, foreign keys on, and every write transaction starts with `BEGIN IMMEDIATE` — a
//! deferred transaction that later upgrades to a write lock fails with SQLITE_BUSY without
//! waiting for the busy timeout.

pub mod audit;
pub mod blobs;
pub mod calibrations;
pub mod cohorts;
pub mod devices;
pub mod jobs;
pub mod participants;
pub mod recordings;
pub mod reference_paths;
pub mod results;
pub mod studies;
pub mod summaries;
pub mod tokens;
pub mod validations;

#[cfg(test)]
mod migration_tests;

use anyhow::Context;
use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use std::str::FromStr;
use std::time::Duration;

/// The database handle used everywhere.
pub type Pool = sqlx::SqlitePool;
/// A write transaction (started with `BEGIN IMMEDIATE`).
pub type Tx = sqlx::Transaction<'static, sqlx::Sqlite>;
/// Anything a read can run on: the pool or an open transaction.
pub use sqlx::SqliteConnection as Conn;

/// How long a connection waits for the write lock before giving up (SQLite `busy_timeout`).
pub const BUSY_TIMEOUT: Duration = Duration::from_secs(30);
/// Connections in the pool. WAL allows many readers and one writer at a time.
pub const MAX_CONNECTIONS: u32 = 16;

/// Opens (creating if missing) the database and applies the embedded migrations.
pub async fn connect(url: &str) -> anyhow::Result<Pool> {
    let opts = SqliteConnectOptions::from_str(url)
        .with_context(|| format!("database URL '{url}'"))?
        .create_if_missing(true)
        .journal_mode(SqliteJournalMode::Wal)
        .synchronous(SqliteSynchronous::Normal)
        .busy_timeout(BUSY_TIMEOUT)
        .foreign_keys(true);
    let pool = SqlitePoolOptions::new()
        .max_connections(MAX_CONNECTIONS)
        .connect_with(opts)
        .await
        .with_context(|| format!("opening database '{url}'"))?;
    sqlx::migrate!("../migrations")
        .run(&pool)
        .await
        .context("applying database migrations")?;
    Ok(pool)
}

/// Starts a write transaction that holds the write lock from its first statement.
pub async fn begin_write(pool: &Pool) -> Result<Tx, sqlx::Error> {
    pool.begin_with("BEGIN IMMEDIATE").await
}

/// Now as RFC 3339 UTC text with fixed microsecond precision, so text order is time order.
pub fn now_text() -> String {
    format_ts(jiff::Timestamp::now())
}

/// A timestamp in the database's text form.
pub fn format_ts(ts: jiff::Timestamp) -> String {
    ts.strftime("%Y-%m-%dT%H:%M:%S%.6fZ").to_string()
}

/// Now in Unix milliseconds (job scheduling).
pub fn now_ms() -> i64 {
    jiff::Timestamp::now().as_millisecond()
}

/// A new opaque id: a short type prefix and 128 random bits (`st_5f0c…`).
pub fn new_id(prefix: &str) -> String {
    format!("{prefix}_{}", uuid::Uuid::new_v4().simple())
}

/// True when the error is a uniqueness violation (→ 409).
pub fn is_unique_violation(e: &sqlx::Error) -> bool {
    matches!(e, sqlx::Error::Database(d) if d.is_unique_violation())
}

/// True when the error is a foreign-key violation (→ 409/400).
pub fn is_foreign_key_violation(e: &sqlx::Error) -> bool {
    matches!(e, sqlx::Error::Database(d) if d.is_foreign_key_violation())
}

/// Page of a list: `limit` (default 100, at most 1000) and `offset`.
#[derive(Debug, Clone, Copy)]
pub struct Page {
    pub limit: i64,
    pub offset: i64,
}

/// A trivial query: does the database answer?
pub async fn ping(pool: &Pool) -> sqlx::Result<()> {
    sqlx::query_scalar::<_, i64>("SELECT 1")
        .fetch_one(pool)
        .await
        .map(|_| ())
}
