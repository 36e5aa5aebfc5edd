//! `rotometer backup --data-dir DIR --out FILE`: a consistent copy of the database, taken while
//! the server runs.
//!
//! The copy is made by SQLite itself (`VACUUM INTO`, through the server's own database code and
//! connection settings), so it honours the locks of the running server; `cp` of a live WAL
//! database can copy a torn state, and an outside tool is only safe if nothing in the server
//! process breaks SQLite's POSIX locks. It is written under a temporary name beside `FILE`,
//! synced, checked with `PRAGMA integrity_check`, and only then renamed to `FILE`: a backup
//! that exists is complete. An existing `FILE` is never overwritten.

use anyhow::{Context, bail};
use rotometer_server::config::StoreArgs;
use rotometer_server::db;
use std::path::{Path, PathBuf};

/// Arguments of `rotometer backup`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub store: StoreArgs,
    /// The backup file to create (must not exist).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let url = args.store.database_url();
    if args.store.database_url.is_none() {
        let db_file = args.store.data_dir.join("rotometer.db");
        if !db_file.is_file() {
            bail!(
                "{} has no database ({} does not exist): nothing to back up",
                args.store.data_dir.display(),
                db_file.display()
            );
        }
    }
    let out = args.out;
    if out.exists() || out.is_symlink() {
        bail!("{} exists: a backup never overwrites a file", out.display());
    }
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        bail!("the directory of --out, {}, does not exist", dir.display());
    }
    let name = out
        .file_name()
        .with_context(|| format!("--out {} names no file", out.display()))?;
    let partial = dir.join(format!(".{}.partial-{}", name.to_string_lossy(), std::process::id()));

    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build()?;
    let result = rt.block_on(async {
        let pool = db::open_existing(&url).await?;
        let copied = db::vacuum_into(&pool, &partial).await;
        pool.close().await;
        copied?;
        sync_file(&partial)?;
        let copy = db::open_existing(&format!("sqlite://{}", partial.display())).await?;
        let checked = db::integrity_check(&copy).await;
        copy.close().await;
        checked.with_context(|| format!("the copy {} of {url}", partial.display()))
    });
    if let Err(e) = result {
        let _ = std::fs::remove_file(&partial);
        return Err(e);
    }
    // Hard link + unlink instead of rename: rename would replace a file created at `out` since
    // the check above, and a backup never overwrites.
    std::fs::hard_link(&partial, &out)
        .with_context(|| format!("naming the backup {} (from {})", out.display(), partial.display()))?;
    std::fs::remove_file(&partial).with_context(|| format!("removing {}", partial.display()))?;
    std::fs::File::open(&dir)
        .and_then(|d| d.sync_all())
        .with_context(|| format!("syncing the directory {}", dir.display()))?;
    let bytes = std::fs::metadata(&out)?.len();
    println!("backup {} ({bytes} bytes, integrity ok)", out.display());
    Ok(())
}

/// Makes the file's bytes durable before it gets its final name.
fn sync_file(path: &Path) -> anyhow::Result<()> {
    std::fs::File::open(path)
        .and_then(|f| f.sync_all())
        .with_context(|| format!("syncing {}", path.display()))
}
