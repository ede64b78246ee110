//! Background jobs (Monte Carlo ensembles, mission uploads): an id, progress pushed to every
//! console as `LiveMessage::Job`, the latest state kept for `GET /api/jobs/{id}`, and a
//! cancel flag the job checks between chunks of work.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicI64, Ordering};
use std::sync::{Arc, Mutex};

use homeward_wire::{JobProgress, LiveMessage};

use crate::live::Hub;

/// Latest progress and cancel flag of every job, by id.
type Table = HashMap<i64, (JobProgress, Arc<AtomicBool>)>;

#[derive(Clone, Default)]
pub struct Jobs {
    next: Arc<AtomicI64>,
    table: Arc<Mutex<Table>>,
}

/// One job's handle: report progress, see whether it was cancelled.
pub struct Job {
    pub id: i64,
    kind: String,
    cancel: Arc<AtomicBool>,
    jobs: Jobs,
    hub: Hub,
}

impl Jobs {
    pub fn start(&self, kind: &str, hub: &Hub) -> Job {
        let id = self.next.fetch_add(1, Ordering::Relaxed) + 1;
        let cancel = Arc::new(AtomicBool::new(false));
        let job = Job {
            id,
            kind: kind.into(),
            cancel: cancel.clone(),
            jobs: self.clone(),
            hub: hub.clone(),
        };
        job.report("running", 0.0, "started".into(), None);
        job
    }

    pub fn get(&self, id: i64) -> Option<JobProgress> {
        self.table.lock().ok()?.get(&id).map(|(p, _)| p.clone())
    }

    /// Asks a job to stop; `false` when there is no such job or it already ended.
    pub fn cancel(&self, id: i64) -> bool {
        let Ok(t) = self.table.lock() else {
            return false;
        };
        match t.get(&id) {
            Some((p, flag)) if p.state == "running" => {
                flag.store(true, Ordering::Relaxed);
                true
            }
            _ => false,
        }
    }
}

impl Job {
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    pub fn report(
        &self,
        state: &str,
        progress: f64,
        message: String,
        result: Option<serde_json::Value>,
    ) {
        let p = JobProgress {
            job_id: self.id,
            kind: self.kind.clone(),
            state: state.into(),
            progress,
            message,
            result,
        };
        if let Ok(mut t) = self.jobs.table.lock() {
            t.insert(self.id, (p.clone(), self.cancel.clone()));
        }
        self.hub.publish(&LiveMessage::Job { job: p });
    }
}
