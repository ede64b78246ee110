//! Background jobs (Monte Carlo ensembles, 6-DOF runs, mission uploads): an id, progress
//! pushed to every console as `LiveMessage::Job`, the latest state kept for
//! `GET /api/jobs/{id}`, and a cancel flag the job checks between chunks of work.
//!
//! Bounded (issue 16): at most [`MAX_RUNNING`] computing jobs at once, a finished job is
//! forgotten after [`KEEP_FINISHED`] (and only the newest [`MAX_FINISHED`] are kept), and a
//! result larger than [`MAX_LIVE_RESULT_BYTES`] is not pushed to every console: it is read
//! with `GET /api/jobs/{id}`.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicI64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use homeward_wire::{JobKind, JobProgress, JobState, LiveMessage};

use crate::live::Hub;

/// Computing jobs (simulate, Monte Carlo) running at once: the machine's cores, not more.
pub const MAX_RUNNING: usize = 2;
/// How long a finished job stays readable.
pub const KEEP_FINISHED: Duration = Duration::from_secs(10 * 60);
/// Finished jobs kept at most, newest first.
pub const MAX_FINISHED: usize = 32;
/// Largest result pushed over the live stream, as JSON bytes.
pub const MAX_LIVE_RESULT_BYTES: usize = 256 * 1024;

struct Entry {
    progress: JobProgress,
    cancel: Arc<AtomicBool>,
    /// When the job finished; `None` while it runs.
    finished_at: Option<Instant>,
}

/// Why a job was not started.
#[derive(Debug, thiserror::Error)]
#[error("{running} jobs are already running (at most {MAX_RUNNING}): wait for one or cancel it")]
pub struct Busy {
    pub running: usize,
}

#[derive(Clone)]
pub struct Jobs {
    next: Arc<AtomicI64>,
    table: Arc<Mutex<HashMap<i64, Entry>>>,
    hub: Hub,
}

/// One job's handle: report progress, see whether it was cancelled.
pub struct Job {
    pub id: i64,
    kind: JobKind,
    cancel: Arc<AtomicBool>,
    jobs: Jobs,
}

impl Jobs {
    /// An empty job table whose progress goes to `hub`.
    pub fn new(hub: Hub) -> Self {
        Self {
            next: Default::default(),
            table: Default::default(),
            hub,
        }
    }

    /// Starts a job and reports it running; refused when [`MAX_RUNNING`] computing jobs
    /// already run (a mission upload is not computing and is gated by its own lock).
    pub fn start(&self, kind: JobKind) -> Result<Job, Busy> {
        let cancel = Arc::new(AtomicBool::new(false));
        let id = {
            let Ok(mut t) = self.table.lock() else {
                return Err(Busy { running: 0 });
            };
            expire(&mut t, Instant::now());
            let running = t
                .values()
                .filter(|e| e.finished_at.is_none() && e.progress.kind != JobKind::MissionUpload)
                .count();
            if kind != JobKind::MissionUpload && running >= MAX_RUNNING {
                return Err(Busy { running });
            }
            let id = self.next.fetch_add(1, Ordering::Relaxed) + 1;
            // Counted as running from here on, before the lock is let go.
            t.insert(
                id,
                Entry {
                    progress: JobProgress {
                        job_id: id,
                        kind,
                        state: JobState::Running,
                        progress: 0.0,
                        message: "started".into(),
                        result: None,
                    },
                    cancel: cancel.clone(),
                    finished_at: None,
                },
            );
            id
        };
        let job = Job {
            id,
            kind,
            cancel,
            jobs: self.clone(),
        };
        job.report(JobState::Running, 0.0, "started".into(), None);
        Ok(job)
    }

    pub fn get(&self, id: i64) -> Option<JobProgress> {
        let mut t = self.table.lock().ok()?;
        expire(&mut t, Instant::now());
        t.get(&id).map(|e| e.progress.clone())
    }

    /// Asks a job to stop; `false` when there is no such job or it already ended.
    pub fn cancel(&self, id: i64) -> bool {
        let Ok(t) = self.table.lock() else {
            return false;
        };
        match t.get(&id) {
            Some(e) if e.finished_at.is_none() => {
                e.cancel.store(true, Ordering::Relaxed);
                true
            }
            _ => false,
        }
    }
}

/// Forgets finished jobs older than [`KEEP_FINISHED`], and all but the newest
/// [`MAX_FINISHED`].
fn expire(t: &mut HashMap<i64, Entry>, now: Instant) {
    t.retain(|_, e| e.finished_at.is_none_or(|f| now - f < KEEP_FINISHED));
    let mut finished: Vec<i64> = t
        .iter()
        .filter(|(_, e)| e.finished_at.is_some())
        .map(|(id, _)| *id)
        .collect();
    if finished.len() > MAX_FINISHED {
        finished.sort_unstable();
        for id in &finished[..finished.len() - MAX_FINISHED] {
            t.remove(id);
        }
    }
}

/// The unwind that ends a cancelled job from inside a computation it does not own (see
/// [`Job::stop_if_cancelled`]).
struct Cancelled;

impl Job {
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Ends the computation [`Job::run_cancellable`] runs, at once, when the job was
    /// cancelled: for a library loop that has no cancel check of its own (the 6-DOF run),
    /// called from a callback it makes each step.
    pub fn stop_if_cancelled(&self) {
        if self.cancelled() {
            std::panic::resume_unwind(Box::new(Cancelled));
        }
    }

    /// Runs `f`; `None` when [`Job::stop_if_cancelled`] stopped it. Any other panic goes on.
    /// (`resume_unwind` skips the panic hook: a cancel prints nothing.)
    pub fn run_cancellable<T>(&self, f: impl FnOnce() -> T) -> Option<T> {
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
            Ok(v) => Some(v),
            Err(payload) if payload.is::<Cancelled>() => None,
            Err(payload) => std::panic::resume_unwind(payload),
        }
    }

    pub fn report(
        &self,
        state: JobState,
        progress: f64,
        message: String,
        result: Option<serde_json::Value>,
    ) {
        let p = JobProgress {
            job_id: self.id,
            kind: self.kind,
            state,
            progress,
            message,
            result,
        };
        let live = live_copy(&p);
        if let Ok(mut t) = self.jobs.table.lock() {
            t.insert(
                self.id,
                Entry {
                    progress: p,
                    cancel: self.cancel.clone(),
                    finished_at: state.is_finished().then(Instant::now),
                },
            );
        }
        self.jobs.hub.publish(&LiveMessage::Job { job: live });
    }
}

/// The progress as pushed to every console: a large result stays behind, named in the
/// message, for the one console that asks for it.
fn live_copy(p: &JobProgress) -> JobProgress {
    let size = p
        .result
        .as_ref()
        .map_or(0, |r| serde_json::to_vec(r).map_or(usize::MAX, |v| v.len()));
    if size <= MAX_LIVE_RESULT_BYTES {
        return p.clone();
    }
    JobProgress {
        result: None,
        message: format!(
            "{} (result of {size} bytes: GET /api/jobs/{})",
            p.message, p.job_id
        ),
        ..p.clone()
    }
}
