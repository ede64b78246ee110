//! Admission to the store's readers (issue 16 item 4): at most [`store::READERS`] read
//! requests run at once (one per read connection), at most [`READ_QUEUE`] wait, none waits
//! longer than [`store::READ_WAIT`]. Past either bound the answer is a JSON 503 with
//! Retry-After at once, never a 500 after a pool timeout; ingest has its own connection and
//! never waits here.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use axum::extract::{Request, State};
use axum::http::StatusCode;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use super::ApiError;
use crate::store;

/// Read requests that may wait for a turn: twice the 500 concurrent reads the store is
/// tested with; each waiting request costs a few hundred bytes.
pub const READ_QUEUE: usize = 1024;

#[derive(Clone)]
pub struct ReadGate {
    running: Arc<Semaphore>,
    waiting: Arc<AtomicUsize>,
    queue: usize,
    wait: Duration,
}

/// Why a read was not admitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Refused {
    #[error("{0} reads are already waiting for the flight store; try again in a second")]
    QueueFull(usize),
    #[error("no read of the flight store became free within {0} s; try again in a second")]
    TimedOut(u64),
}

impl Default for ReadGate {
    fn default() -> Self {
        Self::new(store::READERS as usize, READ_QUEUE, store::READ_WAIT)
    }
}

/// Counts a waiting request for as long as it lives (also when its client hangs up).
struct Waiting<'a>(&'a AtomicUsize);

impl Drop for Waiting<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::Relaxed);
    }
}

impl ReadGate {
    pub fn new(running: usize, queue: usize, wait: Duration) -> Self {
        Self {
            running: Arc::new(Semaphore::new(running)),
            waiting: Arc::default(),
            queue,
            wait,
        }
    }

    /// A turn to read, held until the permit is dropped.
    pub async fn enter(&self) -> Result<OwnedSemaphorePermit, Refused> {
        if let Ok(permit) = self.running.clone().try_acquire_owned() {
            return Ok(permit);
        }
        let waiting = self.waiting.fetch_add(1, Ordering::Relaxed);
        let _counted = Waiting(&self.waiting);
        if waiting >= self.queue {
            return Err(Refused::QueueFull(waiting));
        }
        match tokio::time::timeout(self.wait, self.running.clone().acquire_owned()).await {
            Ok(Ok(permit)) => Ok(permit),
            // The semaphore is never closed; a timeout is the only way here.
            _ => Err(Refused::TimedOut(self.wait.as_secs())),
        }
    }
}

/// Middleware on the routes that read the store: the handler runs once admitted.
pub async fn admit(State(gate): State<ReadGate>, req: Request, next: Next) -> Response {
    match gate.enter().await {
        Ok(_turn) => next.run(req).await,
        Err(refused) => ApiError {
            status: StatusCode::SERVICE_UNAVAILABLE,
            message: refused.to_string(),
        }
        .into_response(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn past_its_bounds_a_read_is_refused_at_once_or_after_the_wait() {
        let gate = ReadGate::new(2, 1, Duration::from_millis(200));
        let a = gate.enter().await.unwrap();
        let _b = gate.enter().await.unwrap();
        // One may wait: it gets the first turn given back.
        let waiter = {
            let gate = gate.clone();
            tokio::spawn(async move { gate.enter().await.map(drop) })
        };
        tokio::time::sleep(Duration::from_millis(20)).await;
        let start = std::time::Instant::now();
        assert_eq!(gate.enter().await.unwrap_err(), Refused::QueueFull(1));
        assert!(
            start.elapsed() < Duration::from_millis(50),
            "refused at once"
        );
        drop(a);
        assert_eq!(waiter.await.unwrap(), Ok(()));
        // Nobody gives a turn back: the waiter is refused after the wait, and the queue
        // counts it no longer.
        let _c = gate.enter().await.unwrap();
        let start = std::time::Instant::now();
        assert_eq!(gate.enter().await.unwrap_err(), Refused::TimedOut(0));
        assert!(start.elapsed() >= Duration::from_millis(200));
        assert_eq!(gate.waiting.load(Ordering::Relaxed), 0);
    }
}
