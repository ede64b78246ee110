//! Track bodies shared between readers (issue 16 item 4). Many consoles opening the same
//! flight ask for the same track at once; the first read of a query at a version (its
//! number of fixes and newest row) builds the JSON, every concurrent and later read of the
//! same query and version is given those bytes. A new fix makes a new version, so nothing
//! served is older than the store.

use std::collections::HashMap;
use std::future::Future;
use std::sync::{Arc, Mutex};

use axum::body::Bytes;
use tokio::sync::OnceCell;

use crate::store::{TrackQuery, TrackVersion};

/// Queries kept: a few flights × sources × the console's few query shapes. A long live
/// flight's track is ~150 B a fix, so this holds some tens of MB at most.
const ENTRIES: usize = 32;

type Key = (i64, TrackQuery);

struct Entry {
    version: TrackVersion,
    body: Arc<OnceCell<Bytes>>,
    used: u64,
}

#[derive(Clone, Default)]
pub struct TrackCache(Arc<Mutex<Inner>>);

#[derive(Default)]
struct Inner {
    entries: HashMap<Key, Entry>,
    tick: u64,
}

impl TrackCache {
    /// The body of `query` on `flight_id` at `version`: the one built already, the one being
    /// built by a concurrent read (awaited), or built now by `build`.
    pub async fn body<E, F, Fut>(
        &self,
        flight_id: i64,
        query: &TrackQuery,
        version: TrackVersion,
        build: F,
    ) -> Result<Bytes, E>
    where
        F: FnOnce() -> Fut,
        Fut: Future<Output = Result<Bytes, E>>,
    {
        let cell = self.cell(flight_id, query, version);
        cell.get_or_try_init(build).await.cloned()
    }

    fn cell(
        &self,
        flight_id: i64,
        query: &TrackQuery,
        version: TrackVersion,
    ) -> Arc<OnceCell<Bytes>> {
        let mut inner = self.0.lock().unwrap_or_else(|p| p.into_inner());
        inner.tick += 1;
        let tick = inner.tick;
        let key = (flight_id, query.clone());
        if let Some(e) = inner.entries.get_mut(&key) {
            if e.version == version {
                e.used = tick;
                return e.body.clone();
            }
            if e.version.last_id > version.last_id {
                // A read that started before the newest version: built for it alone.
                return Arc::default();
            }
        } else if inner.entries.len() >= ENTRIES {
            if let Some(oldest) = inner
                .entries
                .iter()
                .min_by_key(|(_, e)| e.used)
                .map(|(k, _)| k.clone())
            {
                inner.entries.remove(&oldest);
            }
        }
        let body: Arc<OnceCell<Bytes>> = Arc::default();
        inner.entries.insert(
            key,
            Entry {
                version,
                body: body.clone(),
                used: tick,
            },
        );
        body
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn v(fixes: i64, last_id: i64) -> TrackVersion {
        TrackVersion { fixes, last_id }
    }

    #[tokio::test]
    async fn concurrent_reads_of_one_version_build_once_and_a_new_version_builds_again() {
        let cache = TrackCache::default();
        let builds = Arc::new(AtomicUsize::new(0));
        let q = TrackQuery::default();
        let read = |version: TrackVersion, text: &'static str| {
            let (cache, builds, q) = (cache.clone(), builds.clone(), q.clone());
            async move {
                cache
                    .body(1, &q, version, || async {
                        builds.fetch_add(1, Ordering::SeqCst);
                        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
                        Ok::<_, ()>(Bytes::from_static(text.as_bytes()))
                    })
                    .await
                    .unwrap()
            }
        };
        let bodies = futures_util::future::join_all((0..50).map(|_| read(v(10, 10), "ten"))).await;
        assert!(bodies.iter().all(|b| b == "ten"));
        assert_eq!(builds.load(Ordering::SeqCst), 1);
        assert_eq!(read(v(11, 12), "eleven").await, "eleven");
        assert_eq!(builds.load(Ordering::SeqCst), 2);
        // An older version is never served from (nor put in place of) the newer one.
        assert_eq!(read(v(10, 10), "ten again").await, "ten again");
        assert_eq!(read(v(11, 12), "not built").await, "eleven");
        // Another query of the same flight is its own entry.
        let thin = TrackQuery {
            max_points: Some(5),
            ..TrackQuery::default()
        };
        let b = cache
            .body(1, &thin, v(11, 12), || async {
                Ok::<_, ()>(Bytes::from_static(b"five"))
            })
            .await
            .unwrap();
        assert_eq!(b, "five");
    }

    #[tokio::test]
    async fn a_failed_build_is_not_kept() {
        let cache = TrackCache::default();
        let q = TrackQuery::default();
        let failed = cache.body(1, &q, v(1, 1), || async { Err("store") }).await;
        assert_eq!(failed, Err("store"));
        let ok = cache
            .body(1, &q, v(1, 1), || async {
                Ok::<_, &str>(Bytes::from_static(b"ok"))
            })
            .await;
        assert_eq!(ok, Ok(Bytes::from_static(b"ok")));
    }
}
