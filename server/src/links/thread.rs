//! The links' own execution (issue 16 item 4): a current-thread runtime on an OS thread of
//! its own. Device reads, decoding, the store's writes (each a round trip to the writer's
//! SQLite thread) and the live publish all wake this thread, never a turn on the HTTP
//! runtime's workers: with 500 reads in flight a fix waited there for each of those wakes
//! (PTY read, coalescing timer, every statement of its transaction), 37 ms at the median.

use std::future::Future;
use std::time::Duration;

use tokio::runtime::{Builder, Handle};
use tokio::sync::oneshot;

/// How long the links get at shutdown to reach an await point; a commit in flight finishes
/// on the writer's own thread either way (and is atomic if the process dies first).
const SHUTDOWN: Duration = Duration::from_secs(2);

/// The ingest thread; dropping it stops the links and joins the thread.
pub struct IngestThread {
    handle: Handle,
    stop: Option<oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl IngestThread {
    pub fn start() -> std::io::Result<Self> {
        let runtime = Builder::new_current_thread().enable_all().build()?;
        let handle = runtime.handle().clone();
        let (stop, stopped) = oneshot::channel::<()>();
        let thread = std::thread::Builder::new()
            .name("homeward-ingest".into())
            .spawn(move || {
                // Spawned tasks run while this thread waits for the stop.
                runtime.block_on(async {
                    let _ = stopped.await;
                });
                runtime.shutdown_timeout(SHUTDOWN);
            })?;
        Ok(Self {
            handle,
            stop: Some(stop),
            thread: Some(thread),
        })
    }

    /// For tasks started elsewhere (each console's live stream).
    pub fn handle(&self) -> Handle {
        self.handle.clone()
    }

    /// Runs `task` on the ingest thread.
    pub fn spawn<F: Future<Output = ()> + Send + 'static>(&self, task: F) {
        drop(self.handle.spawn(task));
    }
}

impl Drop for IngestThread {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(thread) = self.thread.take() {
            if thread.join().is_err() {
                tracing::error!("the ingest thread panicked");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn tasks_run_on_the_ingest_thread_and_stop_with_it() {
        let ingest = IngestThread::start().unwrap();
        let (tx, rx) = oneshot::channel();
        ingest.spawn(async move {
            let _ = tx.send(std::thread::current().name().map(String::from));
        });
        assert_eq!(rx.await.unwrap().as_deref(), Some("homeward-ingest"));
        // A task that never ends is stopped (dropped at its await) when the thread stops.
        let (tx, rx) = oneshot::channel::<()>();
        ingest.spawn(async move {
            let _held = tx;
            std::future::pending::<()>().await;
        });
        drop(ingest);
        assert!(rx.await.is_err(), "the pending task was dropped");
    }
}
