//! The file store: write-once objects addressed by the SHA-256 of their bytes.
//!
//! Everything goes through the [`BlobStore`] trait so an object store can replace the local
//! disk without touching handlers. Uploads are always *staged* in a local temporary file first
//! ([`StagingWriter`], memory bounded by two batches; the SHA-256 is computed on the way by the
//! thread that reads the bytes, `crate::upload::Tee`), validated there, and only then committed;
//! a rejected upload never becomes an object.
//!
//! Local layout: `<data>/blobs/ab/cd/abcd…` (read-only files), `<data>/tmp/` for staging.

use async_trait::async_trait;
use bytes::Bytes;
use sha2::{Digest, Sha256};
use std::io;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Bytes buffered by the staging writer before they go to the file.
pub const STAGING_BUFFER_BYTES: usize = 1024 * 1024;

/// Bytes written to the staging file between two background `fdatasync` calls.
///
/// Why: the kernel starts writing dirty pages back only when they are 30 s old or fill 10 % of
/// memory, so without this a whole 290 MB upload sat in the page cache until the final
/// `fsync`, which then waited for all of it (~0.17 s of a ~0.6 s upload on this machine's disk,
/// with the CPU idle). Syncing what has been written so far on another thread, while the
/// next batches arrive, overlaps the disk with the transfer; the final `fsync` only waits for
/// the tail. (`sync_file_range` would start the writeback without waiting, but has no safe
/// wrapper in the crates used here, and the workspace forbids `unsafe`.)
pub const BACKGROUND_SYNC_BYTES: u64 = 16 * 1024 * 1024;

/// A committed object.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Committed {
    /// The object's key (= SHA-256 hex).
    pub key: String,
    /// False when an identical object already existed (nothing was written).
    pub created: bool,
}

/// A staging file, deleted when dropped unless committed — on the blocking pool when dropped
/// inside the runtime: deleting a 290 MB file took 0.16 s on this machine's `discard`-mounted
/// disk (`time rm`), and a duplicate or refused upload must not stall an async worker that long.
#[derive(Debug)]
pub struct StagingFile(Option<tempfile::TempPath>);

impl StagingFile {
    /// Keeps the file (it was moved into the store): nothing is deleted.
    fn keep(mut self) {
        if let Some(p) = self.0.take() {
            let _ = p.keep();
        }
    }
}

impl std::ops::Deref for StagingFile {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0
            .as_deref()
            .expect("a staging file is only emptied by keep or drop")
    }
}

impl AsRef<Path> for StagingFile {
    fn as_ref(&self) -> &Path {
        self
    }
}

impl Drop for StagingFile {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            match tokio::runtime::Handle::try_current() {
                // Dropping the path deletes the file (also if the runtime drops the task unrun).
                Ok(rt) => drop(rt.spawn_blocking(move || drop(p))),
                Err(_) => drop(p),
            }
        }
    }
}

/// Bytes received and written to a local temporary file, not yet hashed ([`StagingWriter::finish`]).
#[derive(Debug)]
pub struct Written {
    pub size: u64,
    /// Deleted when dropped unless it becomes a [`Staged`] and is committed.
    pub file: StagingFile,
}

impl Written {
    /// The staged upload, once the SHA-256 of exactly these bytes is known.
    pub fn hashed(self, sha256: String) -> Staged {
        Staged {
            sha256,
            size: self.size,
            file: self.file,
        }
    }
}

/// Bytes received and hashed, waiting in a local temporary file.
#[derive(Debug)]
pub struct Staged {
    pub sha256: String,
    pub size: u64,
    /// Deleted when dropped unless committed.
    pub file: StagingFile,
}

impl Staged {
    pub fn path(&self) -> &Path {
        &self.file
    }
}

/// Receives an upload chunk by chunk into a staging file.
///
/// Chunks are kept as they arrived (reference-counted [`Bytes`], no copy) until
/// [`STAGING_BUFFER_BYTES`] have gathered, then written by a blocking task with `std::fs` while
/// the next batch is received; at most one batch is in flight. (`tokio::fs::File` behind a
/// `BufWriter` copied every byte twice in user space — into the `BufWriter`, then into the
/// file's own buffer — a few per cent of the server's CPU on a 24-hour upload, which is
/// CPU-bound on two cores.) The writer does not hash: the SHA-256 is computed by the thread that
/// reads the bytes anyway (`crate::upload::Tee`).
#[derive(Debug)]
pub struct StagingWriter {
    /// The file while no batch is in flight.
    file: Option<std::fs::File>,
    /// The batch being written; gives the file back.
    in_flight: Option<tokio::task::JoinHandle<io::Result<std::fs::File>>>,
    /// The background `fdatasync` of what was written before it started ([`BACKGROUND_SYNC_BYTES`]).
    syncing: Option<tokio::task::JoinHandle<io::Result<()>>>,
    /// Bytes in the file when the last background sync started.
    synced_up_to: u64,
    batch: Vec<Bytes>,
    batch_bytes: usize,
    /// Deleted (off the async workers) if the upload fails before [`Self::finish`].
    path: StagingFile,
    size: u64,
}

impl StagingWriter {
    /// A new staging file in `dir`.
    pub async fn new(dir: &Path) -> io::Result<Self> {
        let dir = dir.to_path_buf();
        let tmp = tokio::task::spawn_blocking(move || tempfile::Builder::new().prefix("upload-").tempfile_in(dir))
            .await
            .map_err(io::Error::other)??;
        let (std_file, path) = tmp.into_parts();
        Ok(Self {
            file: Some(std_file),
            in_flight: None,
            syncing: None,
            synced_up_to: 0,
            batch: Vec::new(),
            batch_bytes: 0,
            path: StagingFile(Some(path)),
            size: 0,
        })
    }

    pub async fn write(&mut self, chunk: Bytes) -> io::Result<()> {
        self.size += chunk.len() as u64;
        self.batch_bytes += chunk.len();
        self.batch.push(chunk);
        if self.batch_bytes >= STAGING_BUFFER_BYTES {
            self.send_batch().await?;
        }
        Ok(())
    }

    /// Bytes received so far.
    pub fn size(&self) -> u64 {
        self.size
    }

    /// The file back from the batch in flight (or the idle one).
    async fn take_file(&mut self) -> io::Result<std::fs::File> {
        match self.in_flight.take() {
            Some(task) => task.await.map_err(io::Error::other)?,
            None => self
                .file
                .take()
                .ok_or_else(|| io::Error::other("staging file lost after a failed write")),
        }
    }

    /// Waits for the batch in flight, then starts writing the gathered one (and, every
    /// [`BACKGROUND_SYNC_BYTES`], a background sync of what is written so far).
    async fn send_batch(&mut self) -> io::Result<()> {
        let mut file = self.take_file().await?;
        // Everything received before the gathered batch is in the file now (the batch in
        // flight is done).
        let written = self.size - self.batch_bytes as u64;
        self.start_background_sync(&file, written).await?;
        let batch = std::mem::take(&mut self.batch);
        self.batch_bytes = 0;
        self.in_flight = Some(tokio::task::spawn_blocking(move || {
            for chunk in &batch {
                file.write_all(chunk)?;
            }
            Ok(file)
        }));
        Ok(())
    }

    /// Starts an `fdatasync` of `file` on the blocking pool once [`BACKGROUND_SYNC_BYTES`]
    /// more have been written, unless the previous one is still running. A failed background
    /// sync fails the upload (at the next batch or at [`Self::finish`]).
    async fn start_background_sync(&mut self, file: &std::fs::File, written: u64) -> io::Result<()> {
        if written - self.synced_up_to < BACKGROUND_SYNC_BYTES {
            return Ok(());
        }
        if let Some(task) = &self.syncing {
            if !task.is_finished() {
                return Ok(());
            }
            self.wait_background_sync().await?;
        }
        let dup = file.try_clone()?;
        self.synced_up_to = written;
        self.syncing = Some(tokio::task::spawn_blocking(move || dup.sync_data()));
        Ok(())
    }

    async fn wait_background_sync(&mut self) -> io::Result<()> {
        match self.syncing.take() {
            Some(task) => task.await.map_err(io::Error::other)?,
            None => Ok(()),
        }
    }

    /// Writes what is left, syncs the file; returns what was received.
    pub async fn finish(mut self) -> io::Result<Written> {
        self.send_batch().await?;
        let file = self.take_file().await?;
        self.wait_background_sync().await?;
        tokio::task::spawn_blocking(move || file.sync_all())
            .await
            .map_err(io::Error::other)??;
        Ok(Written {
            size: self.size,
            file: self.path,
        })
    }
}

/// Where objects live. Keys are SHA-256 hex strings.
#[async_trait]
pub trait BlobStore: Send + Sync + std::fmt::Debug {
    /// Directory for staging files (always local: uploads are validated there).
    fn staging_dir(&self) -> &Path;
    /// Makes a staged file an object (no-op if an identical one exists). Write-once.
    async fn commit(&self, staged: Staged) -> io::Result<Committed>;
    /// Stores small bytes (result heading series).
    async fn put_bytes(&self, bytes: Vec<u8>) -> io::Result<Committed>;
    /// A local file with the object's bytes (readers and the analysis need a file).
    async fn local_path(&self, key: &str) -> io::Result<PathBuf>;
    async fn read(&self, key: &str) -> io::Result<Vec<u8>>;
    async fn exists(&self, key: &str) -> io::Result<bool>;
    async fn delete(&self, key: &str) -> io::Result<()>;
    /// Every key (start-up check for objects no row refers to). Names that are no key (a
    /// `.DS_Store`, a restore tool's temp file) are skipped with a warning.
    async fn list_keys(&self) -> io::Result<Vec<String>>;
    /// Moves an object no row refers to out of the store, where an operator can look at it
    /// and move it back; returns where it went. Never deletes: a wrong database (a typo in
    /// its URL, a restored backup) must not cost the uploads it does not know.
    /// `None` when the object is not there (any more).
    async fn set_aside(&self, key: &str) -> io::Result<Option<String>>;
    /// Bytes still free for the store's files (`None` where the store cannot tell): uploads are
    /// refused with 507 before they would eat the reserve the database needs, and `/healthz`
    /// reports it.
    fn free_bytes(&self) -> io::Result<Option<u64>>;
    /// Objects set aside earlier that a row refers to again (a database restored from a backup
    /// knows them) go back into the store; returns the keys restored. Runs at start-up.
    async fn restore_referenced(&self, referenced: &std::collections::HashSet<String>) -> io::Result<Vec<String>>;
}

/// The local-disk store.
#[derive(Debug)]
pub struct LocalStore {
    root: PathBuf,
    staging: PathBuf,
    /// Where objects no row refers to are moved at start-up (`set_aside`).
    unreferenced: PathBuf,
    /// Held for the store's lifetime: one server per data directory.
    _lock: std::fs::File,
    /// Whether the lock is really held (false on a file system without locks).
    locked: bool,
}

/// File in the data directory a running server holds locked.
pub const LOCK_FILE: &str = "LOCK";
/// Directory in the data directory for objects no database row refers to.
pub const UNREFERENCED_DIR: &str = "unreferenced";

impl LocalStore {
    /// Opens (creating) the store under `data_dir`, deleting staging files left by a crash.
    /// Refuses when another process holds the data directory: a second server would delete the
    /// first one's uploads in progress (staging files) and its newest objects (not yet in the
    /// database it reads).
    pub fn open(data_dir: &Path) -> io::Result<Self> {
        let root = data_dir.join("blobs");
        let staging = data_dir.join("tmp");
        std::fs::create_dir_all(&root)?;
        std::fs::create_dir_all(&staging)?;
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(data_dir.join(LOCK_FILE))?;
        let mut locked = true;
        match lock.try_lock() {
            Ok(()) => {}
            // A file system without locks (some NFS or SMB mounts): served as before, unguarded.
            Err(std::fs::TryLockError::Error(e))
                if e.kind() == io::ErrorKind::Unsupported || e.raw_os_error() == Some(libc_enolck()) =>
            {
                locked = false;
                tracing::warn!(
                    error = %e,
                    "the data directory's file system cannot lock {}: nothing stops a second server on it",
                    data_dir.join(LOCK_FILE).display()
                );
            }
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(io::Error::new(
                    io::ErrorKind::WouldBlock,
                    format!(
                        "another rotometer server uses the data directory {} (it holds {}); one data directory serves one server",
                        data_dir.display(),
                        data_dir.join(LOCK_FILE).display()
                    ),
                ));
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(e),
        }
        for entry in std::fs::read_dir(&staging)? {
            let entry = entry?;
            if entry.file_type()?.is_file() {
                let _ = std::fs::remove_file(entry.path());
            }
        }
        Ok(Self {
            root,
            staging,
            unreferenced: data_dir.join(UNREFERENCED_DIR),
            _lock: lock,
            locked,
        })
    }

    /// Whether this process holds the data directory's lock: then no other server uses it.
    pub fn holds_lock(&self) -> bool {
        self.locked
    }

    fn path_of(&self, key: &str) -> io::Result<PathBuf> {
        if !is_key(key) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("bad object key '{key}'"),
            ));
        }
        Ok(self.root.join(&key[0..2]).join(&key[2..4]).join(key))
    }

    /// Where [`BlobStore::set_aside`] puts object `key`.
    fn aside_path_of(&self, key: &str) -> io::Result<PathBuf> {
        self.path_of(key)?;
        Ok(self.unreferenced.join(&key[0..2]).join(&key[2..4]).join(key))
    }
}

/// Syncs each of `dirs`, which makes the entries just added to or removed from them durable: a
/// directory entry (a rename's, a new subdirectory's) is on disk only once its parent is synced.
fn sync_dirs<'a>(dirs: impl IntoIterator<Item = &'a Path>) -> io::Result<()> {
    for d in dirs {
        std::fs::File::open(d)?.sync_all()?;
    }
    Ok(())
}

/// Moves a synced staging file into place, read-only; keeps an existing identical object.
/// A copy of the same bytes set aside in `unreferenced/` (an upload killed between storing its
/// file and registering it) is removed once the new one is in place: the same key is the same
/// bytes, and a re-upload must not leave two copies.
fn place(src: &Path, dst: &Path, set_aside: &Path) -> io::Result<bool> {
    if dst.exists() {
        return Ok(false);
    }
    let dir = dst.parent().expect("object paths have a parent");
    std::fs::create_dir_all(dir)?;
    std::fs::rename(src, dst)?;
    let mut perms = std::fs::metadata(dst)?.permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(dst, perms)?;
    // The rename, and the two fan-out directories it may have created (`blobs/ab/cd/<key>`).
    sync_dirs(dir.ancestors().take(3))?;
    if set_aside.exists() {
        std::fs::remove_file(set_aside)?;
        if let Some(d) = set_aside.parent() {
            sync_dirs([d])?;
        }
        tracing::info!(object = %dst.display(), "the same bytes had been set aside unreferenced: that copy is removed");
    }
    Ok(true)
}

#[async_trait]
impl BlobStore for LocalStore {
    fn staging_dir(&self) -> &Path {
        &self.staging
    }

    async fn commit(&self, staged: Staged) -> io::Result<Committed> {
        let dst = self.path_of(&staged.sha256)?;
        let aside = self.aside_path_of(&staged.sha256)?;
        let key = staged.sha256.clone();
        let created = tokio::task::spawn_blocking(move || {
            let created = place(&staged.file, &dst, &aside)?;
            if created {
                // The file was moved: forget the temp path without deleting.
                staged.file.keep();
            }
            Ok::<_, io::Error>(created)
        })
        .await
        .map_err(io::Error::other)??;
        Ok(Committed { key, created })
    }

    async fn put_bytes(&self, bytes: Vec<u8>) -> io::Result<Committed> {
        let bytes = Bytes::from(bytes);
        let for_hash = bytes.clone();
        let sha256 = tokio::task::spawn_blocking(move || hex::encode(Sha256::digest(&for_hash)))
            .await
            .map_err(io::Error::other)?;
        let mut w = StagingWriter::new(&self.staging).await?;
        w.write(bytes).await?;
        let staged = w.finish().await?.hashed(sha256);
        self.commit(staged).await
    }

    async fn local_path(&self, key: &str) -> io::Result<PathBuf> {
        let p = self.path_of(key)?;
        if tokio::fs::try_exists(&p).await? {
            Ok(p)
        } else {
            Err(io::Error::new(
                io::ErrorKind::NotFound,
                format!("object {key} is missing"),
            ))
        }
    }

    async fn read(&self, key: &str) -> io::Result<Vec<u8>> {
        tokio::fs::read(self.path_of(key)?).await
    }

    async fn exists(&self, key: &str) -> io::Result<bool> {
        tokio::fs::try_exists(self.path_of(key)?).await
    }

    async fn delete(&self, key: &str) -> io::Result<()> {
        match tokio::fs::remove_file(self.path_of(key)?).await {
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
            r => r,
        }
    }

    async fn list_keys(&self) -> io::Result<Vec<String>> {
        let root = self.root.clone();
        tokio::task::spawn_blocking(move || keys_under(&root))
            .await
            .map_err(io::Error::other)?
    }

    fn free_bytes(&self) -> io::Result<Option<u64>> {
        let st = rustix::fs::statvfs(&self.root).map_err(io::Error::from)?;
        Ok(Some(st.f_bavail.saturating_mul(st.f_frsize)))
    }

    async fn restore_referenced(&self, referenced: &std::collections::HashSet<String>) -> io::Result<Vec<String>> {
        let aside = self.unreferenced.clone();
        let root = self.root.clone();
        let referenced = referenced.clone();
        tokio::task::spawn_blocking(move || {
            let mut restored = Vec::new();
            if !aside.is_dir() {
                return Ok(restored);
            }
            for key in keys_under(&aside)? {
                if !referenced.contains(&key) {
                    continue;
                }
                let src = aside.join(&key[0..2]).join(&key[2..4]).join(&key);
                let dst = root.join(&key[0..2]).join(&key[2..4]).join(&key);
                if dst.exists() {
                    std::fs::remove_file(&src)?;
                } else {
                    let dir = dst.parent().expect("object paths have a parent");
                    std::fs::create_dir_all(dir)?;
                    std::fs::rename(&src, &dst)?;
                    sync_dirs(dir.ancestors().take(3))?;
                }
                if let Some(d) = src.parent() {
                    sync_dirs([d])?;
                }
                restored.push(key);
            }
            Ok(restored)
        })
        .await
        .map_err(io::Error::other)?
    }

    async fn set_aside(&self, key: &str) -> io::Result<Option<String>> {
        let src = self.path_of(key)?;
        let dst = self.aside_path_of(key)?;
        tokio::task::spawn_blocking(move || {
            let named = |e: io::Error| io::Error::new(e.kind(), format!("setting {} aside: {e}", src.display()));
            if !src.exists() {
                return Ok(None);
            }
            let dir = dst.parent().expect("object paths have a parent");
            std::fs::create_dir_all(dir).map_err(named)?;
            if dst.exists() {
                // The same key is the same bytes: one copy set aside is enough.
                std::fs::remove_file(&src).map_err(named)?;
            } else if let Err(e) = std::fs::rename(&src, &dst) {
                if e.kind() != io::ErrorKind::CrossesDevices {
                    return Err(named(e));
                }
                // `blobs/` and the data directory on different file systems: copy, sync, delete.
                let tmp = dst.with_extension("partial");
                std::fs::copy(&src, &tmp).map_err(named)?;
                std::fs::File::open(&tmp).and_then(|f| f.sync_all()).map_err(named)?;
                std::fs::rename(&tmp, &dst).map_err(named)?;
                std::fs::remove_file(&src).map_err(named)?;
            }
            // Both directory entries durable: the new one (up to the data directory, where
            // `unreferenced/` may just have been made) and the removed one.
            sync_dirs(dir.ancestors().take(4).chain(src.parent())).map_err(named)?;
            Ok(Some(dst.display().to_string()))
        })
        .await
        .map_err(io::Error::other)?
    }
}

/// The object keys stored under `root` in its fan-out layout (`ab/cd/abcd…`). Names that are
/// no key, or a key outside its own fan-out directory, are skipped with a warning.
fn keys_under(root: &Path) -> io::Result<Vec<String>> {
    let mut keys = Vec::new();
    for a in std::fs::read_dir(root)? {
        let a = a?;
        if !a.file_type()?.is_dir() {
            continue;
        }
        for b in std::fs::read_dir(a.path())? {
            let b = b?;
            if !b.file_type()?.is_dir() {
                continue;
            }
            let fan_out = format!("{}{}", a.file_name().to_string_lossy(), b.file_name().to_string_lossy());
            for f in std::fs::read_dir(b.path())? {
                let f = f?;
                match f.file_name().to_str() {
                    // In its own fan-out directory only: a key elsewhere is no object.
                    Some(name) if is_key(name) && name[0..4] == fan_out => keys.push(name.to_string()),
                    _ => {
                        tracing::warn!(path = %f.path().display(), "not a stored object (no SHA-256 key, or not in its fan-out directory): left alone")
                    }
                }
            }
        }
    }
    Ok(keys)
}

/// `ENOLCK` (Linux): the file system does not support locks. The standard library has no
/// `ErrorKind` for it, and the `libc` crate is not worth a dependency for one constant.
fn libc_enolck() -> i32 {
    37
}

/// Whether `name` is an object key: 64 lowercase hex digits.
fn is_key(name: &str) -> bool {
    name.len() == 64 && name.bytes().all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn identical_bytes_are_one_object_and_objects_are_read_only() {
        let dir = tempfile::tempdir().unwrap();
        let store = LocalStore::open(dir.path()).unwrap();
        let a = store.put_bytes(b"hello".to_vec()).await.unwrap();
        let b = store.put_bytes(b"hello".to_vec()).await.unwrap();
        assert_eq!(
            a.key,
            "2cf24dba5fb0a30e26e83b2ac5b9e29e1b161e5c1fa7425e73043362938b9824"
        );
        assert!(a.created);
        assert!(!b.created);
        assert_eq!(store.list_keys().await.unwrap(), vec![a.key.clone()]);
        let p = store.local_path(&a.key).await.unwrap();
        assert!(std::fs::metadata(&p).unwrap().permissions().readonly());
        // The second staging file was removed, not left behind.
        assert_eq!(std::fs::read_dir(store.staging_dir()).unwrap().count(), 0);
        assert_eq!(store.read(&a.key).await.unwrap(), b"hello");
    }

    /// Several batches (chunks of uneven sizes, more than `STAGING_BUFFER_BYTES` in all, one
    /// batch in flight while the next gathers): the file holds exactly the bytes, in order,
    /// and the size is theirs.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn staging_writes_every_batch_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let mut w = StagingWriter::new(dir.path()).await.unwrap();
        let mut all = Vec::new();
        let mut k = 0u32;
        while all.len() < 3 * STAGING_BUFFER_BYTES + 12_345 {
            let len = 1 + (k as usize * 7919) % 70_000;
            let chunk: Vec<u8> = (0..len)
                .map(|i| (i as u32 ^ k.wrapping_mul(2_654_435_761)) as u8)
                .collect();
            all.extend_from_slice(&chunk);
            w.write(Bytes::from(chunk)).await.unwrap();
            k += 1;
        }
        assert_eq!(w.size(), all.len() as u64);
        let staged = w.finish().await.unwrap();
        assert_eq!(staged.size, all.len() as u64);
        assert_eq!(std::fs::read(&staged.file).unwrap(), all);
    }

    /// An upload long enough for background syncs: they start while batches are still being
    /// written, and the staged bytes are exactly what was sent.
    #[tokio::test]
    async fn background_syncs_run_during_a_long_upload() {
        use sha2::Digest;
        let dir = tempfile::tempdir().unwrap();
        let mut w = StagingWriter::new(dir.path()).await.unwrap();
        let total = 2 * BACKGROUND_SYNC_BYTES as usize + 3 * STAGING_BUFFER_BYTES + 777;
        let mut hasher = sha2::Sha256::new();
        let mut sent = 0usize;
        let mut k = 0u64;
        let mut first_sync_at = None;
        while sent < total {
            let len = (64 * 1024 + (k as usize * 4099) % 9000).min(total - sent);
            let chunk: Vec<u8> = (0..len)
                .map(|i| (i as u64 ^ k.wrapping_mul(0x9e37_79b9)) as u8)
                .collect();
            hasher.update(&chunk);
            sent += len;
            w.write(Bytes::from(chunk)).await.unwrap();
            if first_sync_at.is_none() && w.synced_up_to > 0 {
                first_sync_at = Some(sent);
            }
            k += 1;
        }
        let first = first_sync_at.expect("a background sync started");
        assert!(
            first < total - STAGING_BUFFER_BYTES,
            "first sync only at {first} of {total} bytes"
        );
        let staged = w.finish().await.unwrap();
        assert_eq!(staged.size, total as u64);
        let on_disk = std::fs::read(&staged.file).unwrap();
        assert_eq!(on_disk.len(), total);
        assert_eq!(
            hex::encode(sha2::Sha256::digest(&on_disk)),
            hex::encode(hasher.finalize())
        );
    }

    /// A staging file dropped inside the runtime is deleted on the blocking pool, one dropped
    /// outside at once; one that was kept is not deleted.
    #[test]
    fn staging_files_are_deleted_when_dropped_and_kept_when_committed() {
        let dir = tempfile::tempdir().unwrap();
        let new_file = |name: &str| {
            let p = dir.path().join(name);
            std::fs::write(&p, b"bytes").unwrap();
            (StagingFile(Some(tempfile::TempPath::try_from_path(&p).unwrap())), p)
        };
        let (outside, p_outside) = new_file("outside");
        drop(outside);
        assert!(!p_outside.exists(), "deleted at once outside a runtime");

        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_time()
            .build()
            .unwrap();
        let (inside, p_inside) = new_file("inside");
        let (kept, p_kept) = new_file("kept");
        rt.block_on(async move {
            drop(inside);
            kept.keep();
            for _ in 0..500 {
                if !p_inside.exists() {
                    break;
                }
                tokio::time::sleep(std::time::Duration::from_millis(10)).await;
            }
            assert!(!p_inside.exists(), "deleted on the blocking pool");
        });
        assert!(p_kept.exists(), "a kept file stays");
    }

    /// An upload that fails before it is finished (too large, idle, a broken body) leaves no
    /// staging file behind.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn an_unfinished_staging_file_is_deleted() {
        let dir = tempfile::tempdir().unwrap();
        let mut w = StagingWriter::new(dir.path()).await.unwrap();
        w.write(Bytes::from(vec![7u8; 3 * STAGING_BUFFER_BYTES])).await.unwrap();
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        drop(w);
        for _ in 0..500 {
            if std::fs::read_dir(dir.path()).unwrap().count() == 0 {
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(10)).await;
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[tokio::test]
    async fn bad_keys_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let store = LocalStore::open(dir.path()).unwrap();
        assert!(store.read("../../etc/passwd").await.is_err());
    }
}
