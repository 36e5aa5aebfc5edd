//! All SQL lives in this module, one file per aggregate, as small named functions.
//!
//! Handlers and workers never write SQL; they call these functions with a pool or a
//! transaction. That keeps the SQLite dialect in one place, so PostgreSQL can replace it later.
//!
//! SQLite under concurrency (ENGINEERING-NOTES): WAL journal, a busy timeout, foreign keys on, and every write transaction starts with `BEGIN IMMEDIATE` — a
//! deferred transaction that later upgrades to a write lock fails with SQLITE_BUSY without
//! waiting for the busy timeout. Unlike the notes' `synchronous = NORMAL`, commits use `FULL`:
//! an answered upload must survive a power cut (NORMAL may roll back the last WAL commits).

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
mod job_state_tests;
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
        // FULL: a commit is on disk before it is answered. With NORMAL a WAL commit can be
        // rolled back by a power cut; an upload answered 201 would lose its row, and its file
        // would then be unreferenced.
        .synchronous(SqliteSynchronous::Full)
        .busy_timeout(BUSY_TIMEOUT)
        .foreign_keys(true);
    let pool = SqlitePoolOptions::new()
        .max_connections(MAX_CONNECTIONS)
        .connect_with(opts)
        .await
        .with_context(|| format!("opening database '{url}'"))?;
    let migrator = sqlx::migrate!("../migrations");
    record_committed_validation_migration(&pool, &migrator).await?;
    migrator.run(&pool).await.context("applying database migrations")?;
    Ok(pool)
}

/// The validation migration is `-- no-transaction` (it rebuilds `jobs` with foreign keys off)
/// and commits its own work; sqlx records it as applied only afterwards, in a statement of its
/// own. A crash between the two leaves its tables in place and the migration unrecorded, and
/// every later start would fail re-running it ("table reference_paths already exists"). Its
/// last statement creates the index `validations_study`, inside the one transaction: when that
/// index exists the migration's work is all there, and it is recorded as applied.
async fn record_committed_validation_migration(pool: &Pool, migrator: &sqlx::migrate::Migrator) -> anyhow::Result<()> {
    const VERSION: i64 = 20260301000001;
    let exists = |kind: &'static str, name: &'static str| async move {
        sqlx::query_scalar::<_, i64>("SELECT COUNT(*) FROM sqlite_master WHERE type = ? AND name = ?")
            .bind(kind)
            .bind(name)
            .fetch_one(pool)
            .await
            .map(|n| n > 0)
    };
    if !exists("table", "_sqlx_migrations").await? || !exists("index", "validations_study").await? {
        return Ok(());
    }
    let recorded: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM _sqlx_migrations WHERE version = ?")
        .bind(VERSION)
        .fetch_one(pool)
        .await?;
    if recorded > 0 {
        return Ok(());
    }
    let m = migrator
        .iter()
        .find(|m| m.version == VERSION)
        .context("the validation migration is missing from the build")?;
    sqlx::query(
        "INSERT INTO _sqlx_migrations (version, description, success, checksum, execution_time) VALUES (?, ?, TRUE, ?, 0)",
    )
    .bind(VERSION)
    .bind(m.description.as_ref())
    .bind(m.checksum.as_ref())
    .execute(pool)
    .await?;
    tracing::warn!(
        version = VERSION,
        "the validation migration had committed but was not recorded (interrupted upgrade): recorded now"
    );
    Ok(())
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

/// How long the health check's write may wait for the write lock. A write transaction of the
/// server takes milliseconds; one held longer than this means the database is not serving.
pub const HEALTH_WRITE_TIMEOUT: Duration = Duration::from_secs(5);

/// Does the database take a durable write, and is it in the file? The health check rewrites
/// the one row of `health_probe` with a fresh nonce in a write transaction (`synchronous =
/// FULL`: on disk when the commit returns), then reads it back through a connection of its own,
/// opened for this check: a new connection starts with an empty page cache, so it reads the
/// file. A read on a pooled connection proves little — it was answered from the page cache
/// while the file had been emptied — and a read alone succeeds on a full disk.
///
/// Only SQLite touches the database file. Opening it with `std::fs` to read its header and
/// closing that descriptor released every POSIX lock the process held on it, so that the next
/// outside client (a `sqlite3 .backup`) took itself for the last user and deleted the WAL the
/// server kept writing into (SQLite's "How To Corrupt An SQLite Database File", §2.2). SQLite's
/// own connections share one lock table per file within the process and defer closing a
/// descriptor while another connection holds locks, so opening and closing one is safe.
pub async fn ping(pool: &Pool) -> Result<(), HealthError> {
    let nonce = new_id("hp");
    let probe = async {
        let mut tx = begin_write(pool).await.map_err(HealthError::Database)?;
        sqlx::query(
            "INSERT INTO health_probe (id, checked_at, nonce) VALUES (1, ?, ?) \
             ON CONFLICT (id) DO UPDATE SET checked_at = excluded.checked_at, nonce = excluded.nonce",
        )
        .bind(now_text())
        .bind(&nonce)
        .execute(&mut *tx)
        .await
        .map_err(HealthError::Database)?;
        tx.commit().await.map_err(HealthError::Database)?;
        let opts = (*pool.connect_options()).clone().create_if_missing(false);
        let mut fresh = sqlx::ConnectOptions::connect(&opts)
            .await
            .map_err(HealthError::Reread)?;
        let read: Result<Option<String>, _> = sqlx::query_scalar("SELECT nonce FROM health_probe WHERE id = 1")
            .fetch_optional(&mut fresh)
            .await;
        let _ = sqlx::Connection::close(fresh).await;
        match read.map_err(HealthError::Reread)? {
            Some(n) if n == nonce => Ok(()),
            _ => Err(HealthError::NotInFile),
        }
    };
    match tokio::time::timeout(HEALTH_WRITE_TIMEOUT, probe).await {
        Ok(r) => r,
        Err(_) => Err(HealthError::WriteTimeout),
    }
}

/// Why the database failed its health check.
#[derive(Debug, thiserror::Error)]
pub enum HealthError {
    #[error("the database does not take a write: {0}")]
    Database(#[source] sqlx::Error),
    #[error("what the database took cannot be read back from its file: {0}")]
    Reread(#[source] sqlx::Error),
    #[error("the database file does not hold what was just committed (was it replaced or emptied?)")]
    NotInFile,
    #[error("the database did not take a write within {} s", HEALTH_WRITE_TIMEOUT.as_secs())]
    WriteTimeout,
}

/// Opens an existing database for an outside tool (`rotometer backup`): never creates it,
/// never migrates it (a tool must not upgrade the schema under an older running server).
pub async fn open_existing(url: &str) -> anyhow::Result<Pool> {
    let opts = SqliteConnectOptions::from_str(url)
        .with_context(|| format!("database URL '{url}'"))?
        .create_if_missing(false)
        .busy_timeout(BUSY_TIMEOUT)
        .foreign_keys(true);
    SqlitePoolOptions::new()
        .max_connections(1)
        .connect_with(opts)
        .await
        .with_context(|| format!("opening database '{url}'"))
}

/// Copies the database, consistent as of one moment, into the new file `out` with SQLite's
/// `VACUUM INTO`: SQLite reads its own file under its own locks, so the copy is safe while a
/// server writes (a `cp` of a WAL database is not, and an outside `sqlite3` process is only as
/// safe as every other opener of the file). The copy is compacted and has no WAL.
pub async fn vacuum_into(pool: &Pool, out: &std::path::Path) -> anyhow::Result<()> {
    let target = out
        .to_str()
        .with_context(|| format!("backup path {} is not valid UTF-8", out.display()))?;
    sqlx::query("VACUUM INTO ?")
        .bind(target)
        .execute(pool)
        .await
        .with_context(|| format!("writing the backup {}", out.display()))?;
    Ok(())
}

/// `PRAGMA integrity_check` of a database: `Ok` when SQLite answers `ok`, else its findings.
pub async fn integrity_check(pool: &Pool) -> anyhow::Result<()> {
    let rows: Vec<String> = sqlx::query_scalar("PRAGMA integrity_check").fetch_all(pool).await?;
    if rows.len() == 1 && rows[0] == "ok" {
        Ok(())
    } else {
        anyhow::bail!("integrity check failed: {}", rows.join("; "))
    }
}
