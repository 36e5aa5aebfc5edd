//! Keeps "a stored object gains a reference" and "an unreferenced object is deleted" apart.
//!
//! Objects are content-addressed and shared: the same bytes uploaded to two studies, or two
//! identical heading series, are one file. Between an upload committing its bytes to the store
//! and the commit of the row that refers to them, the database does not show the reference yet;
//! a delete that counted references in that moment removed a file that was about to be
//! registered (an upload to study B racing the deletion of study A's
//! recording of the same bytes answered 201, and B's recording had no file).
//!
//! One async mutex serialises the two. Whoever adds a reference holds it ([`ObjectRefs::adding`])
//! from the store commit until the row's transaction has committed — or failed and cleaned up
//! with [`AddingGuard::drop_if_orphan`]. Whoever deletes holds it from counting references until
//! the file is gone ([`ObjectRefs::drop_if_orphan`]). The sections are short (a rename and one
//! write transaction, which SQLite serialises anyway); the long part of an upload, receiving and
//! checking the bytes, happens before. Lock order: this mutex, then the database's write lock;
//! nobody takes this mutex while holding a write transaction.
//!
//! Process-local: with several server processes on one database (PostgreSQL later) this becomes
//! an advisory lock in the database.

use crate::db::{self, Pool};
use crate::storage::BlobStore;
use tokio::sync::{Mutex, MutexGuard};

/// The lock itself (one per server, in `AppState`).
#[derive(Debug, Default)]
pub struct ObjectRefs {
    lock: Mutex<()>,
}

/// Held while an object is committed and the row referring to it is written.
#[derive(Debug)]
pub struct AddingGuard<'a> {
    _held: MutexGuard<'a, ()>,
}

impl ObjectRefs {
    /// Waits until no delete is counting references, and keeps deletes out until dropped.
    pub async fn adding(&self) -> AddingGuard<'_> {
        AddingGuard {
            _held: self.lock.lock().await,
        }
    }

    /// Deletes object `key` when no row refers to it (after a row was deleted).
    pub async fn drop_if_orphan(&self, pool: &Pool, store: &dyn BlobStore, key: &str) {
        let _held = self.lock.lock().await;
        drop_unreferenced(pool, store, key).await;
    }
}

impl AddingGuard<'_> {
    /// Deletes a just-committed object when no row refers to it (the registration failed after
    /// the commit), under the lock already held.
    pub async fn drop_if_orphan(&self, pool: &Pool, store: &dyn BlobStore, key: &str) {
        drop_unreferenced(pool, store, key).await;
    }
}

async fn drop_unreferenced(pool: &Pool, store: &dyn BlobStore, key: &str) {
    match db::blobs::reference_count(pool, key).await {
        Ok(0) => {
            if let Err(e) = store.delete(key).await {
                tracing::warn!(key, error = %e, "removing an orphan object failed");
            }
        }
        Ok(_) => {}
        Err(e) => tracing::warn!(key, error = %e, "checking an object's references failed"),
    }
}
