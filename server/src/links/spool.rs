//! A link's spool (issue 16 item 3): batches the flight store refused (a full disk, a failed
//! file) wait here in arrival order, in memory and then in a side file, and go to the store
//! again when it takes them. Nothing is dropped unsaid: what does not fit is counted.
//!
//! The side file (`spool/<link>.jsonl` in the data folder, one JSON batch a line) has room
//! reserved at start, so a disk that fills up still leaves the spool that much; it survives a
//! restart and is stored first by the next run. A crash while it is being stored may store
//! some of its records twice: raw bytes twice, never none.

use std::collections::VecDeque;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use homeward_wire::{LinkHealth, StoreState};
use tracing::warn;

use crate::decode::Ingested;

/// Memory the spool holds before it writes to its side file (about half an hour of a 1 Hz
/// tracker).
pub const MEMORY_BYTES: usize = 1 << 20;
/// Largest side file: beyond it records are dropped (and counted).
pub const FILE_BYTES: u64 = 256 << 20;
/// Side-file space reserved at start (where the file system can), for when the disk is full.
const RESERVE_BYTES: i64 = 16 << 20;
/// Folder of the side files inside the data folder.
pub const SPOOL_DIR: &str = "spool";

/// What one batch costs in memory, roughly: its bytes and its decoded observations.
fn cost(batch: &[Ingested]) -> usize {
    batch
        .iter()
        .map(|r| r.data.len() + 64 + 96 * r.observations.len())
        .sum()
}

/// One link's spool.
pub struct Spool {
    link: &'static str,
    path: PathBuf,
    memory: VecDeque<Vec<Ingested>>,
    memory_bytes: usize,
    memory_records: u64,
    /// Records in the side file not yet read back.
    file_records: u64,
    /// Where the unread part of the side file starts, and where it ends.
    file_read_at: u64,
    file_len: u64,
    dropped: u64,
    /// Dropped since the store last took everything.
    dropping: bool,
    last_error: Option<String>,
    /// When the store first refused a batch of this outage (Unix ms).
    pub outage_since_ms: Option<i64>,
}

impl Spool {
    /// The spool of `link` with its side file in `data_dir/spool/`: a file left by an earlier
    /// run is read back first.
    pub fn open(data_dir: &Path, link: &'static str) -> Spool {
        let path = data_dir.join(SPOOL_DIR).join(format!("{link}.jsonl"));
        let mut spool = Spool {
            link,
            path,
            memory: VecDeque::new(),
            memory_bytes: 0,
            memory_records: 0,
            file_records: 0,
            file_read_at: 0,
            file_len: 0,
            dropped: 0,
            dropping: false,
            last_error: None,
            outage_since_ms: None,
        };
        if let Err(e) = spool.prepare() {
            warn!(link, file = %spool.path.display(), error = %e, "spool side file unavailable; the spool keeps to memory");
        }
        spool
    }

    /// Creates the side file's folder, counts what an earlier run left, reserves room.
    fn prepare(&mut self) -> std::io::Result<()> {
        if let Some(dir) = self.path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .read(true)
            .open(&self.path)?;
        self.file_len = file.metadata()?.len();
        if self.file_len > 0 {
            self.file_records = BufReader::new(&file)
                .split(b'\n')
                .map(|line| {
                    line.ok()
                        .and_then(|l| serde_json::from_slice::<Vec<serde::de::IgnoredAny>>(&l).ok())
                        .map_or(1, |b| b.len() as u64)
                })
                .sum();
            warn!(link = self.link, file = %self.path.display(), bytes = self.file_len,
                "records an earlier run could not store: storing them first");
        }
        reserve(&file);
        Ok(())
    }

    pub fn is_empty(&self) -> bool {
        self.memory.is_empty() && !self.file_unread()
    }

    /// Whether the side file holds batches not yet read back.
    fn file_unread(&self) -> bool {
        self.file_read_at < self.file_len
    }

    /// Keeps a batch the store refused, after everything already waiting.
    pub fn push(&mut self, batch: Vec<Ingested>, error: String, now_ms: i64) {
        self.outage_since_ms.get_or_insert(now_ms);
        self.last_error = Some(error);
        let n = batch.len() as u64;
        let bytes = cost(&batch);
        if !self.file_unread() && self.memory_bytes + bytes <= MEMORY_BYTES {
            self.memory_bytes += bytes;
            self.memory_records += n;
            self.memory.push_back(batch);
            return;
        }
        if let Err(e) = self.append(&batch) {
            self.dropped += n;
            self.dropping = true;
            tracing::error!(link = self.link, records = n, error = %e,
                "records lost: the store refuses them and the spool is full");
        }
    }

    /// Appends one batch as a line of the side file; a failed write is undone.
    fn append(&mut self, batch: &[Ingested]) -> anyhow::Result<()> {
        let mut line = serde_json::to_vec(batch)?;
        line.push(b'\n');
        anyhow::ensure!(
            self.file_len + line.len() as u64 <= FILE_BYTES,
            "the side file {} holds {FILE_BYTES} bytes already",
            self.path.display()
        );
        let mut file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)?;
        if let Err(e) = file.write_all(&line).and_then(|()| file.flush()) {
            // A torn line would hide the ones after it.
            let _ = file.set_len(self.file_len);
            return Err(
                anyhow::Error::new(e).context(format!("cannot write {}", self.path.display()))
            );
        }
        self.file_len += line.len() as u64;
        self.file_records += batch.len() as u64;
        Ok(())
    }

    /// The oldest batch waiting, reading the side file back when memory is empty.
    pub fn front(&mut self) -> Option<&Vec<Ingested>> {
        if self.memory.is_empty() && self.file_unread() {
            if let Err(e) = self.read_back() {
                warn!(link = self.link, error = %e, "cannot read the spool side file");
            }
        }
        self.memory.front()
    }

    /// The front batch was stored.
    pub fn pop_front(&mut self) {
        if let Some(batch) = self.memory.pop_front() {
            self.memory_bytes -= cost(&batch);
            self.memory_records -= batch.len() as u64;
        }
        if self.is_empty() {
            self.dropping = false;
            self.last_error = None;
            self.outage_since_ms = None;
            if self.file_len > 0 {
                self.empty_file();
            }
        }
    }

    /// The store refused the front batch again.
    pub fn still_failing(&mut self, error: String) {
        self.last_error = Some(error);
    }

    /// Moves up to half the memory budget of batches from the side file into memory. A line
    /// that does not parse (torn by a crash) is counted as dropped.
    fn read_back(&mut self) -> anyhow::Result<()> {
        let mut file = File::open(&self.path)?;
        file.seek(SeekFrom::Start(self.file_read_at))?;
        let mut reader = BufReader::new(file);
        let mut line = Vec::new();
        while self.memory_bytes < MEMORY_BYTES / 2 && self.file_unread() {
            line.clear();
            let n = reader.read_until(b'\n', &mut line)?;
            if n == 0 {
                break;
            }
            self.file_read_at += n as u64;
            match serde_json::from_slice::<Vec<Ingested>>(&line) {
                Ok(batch) => {
                    self.file_records = self.file_records.saturating_sub(batch.len() as u64);
                    self.memory_bytes += cost(&batch);
                    self.memory_records += batch.len() as u64;
                    self.memory.push_back(batch);
                }
                Err(e) => {
                    self.file_records = self.file_records.saturating_sub(1);
                    self.dropped += 1;
                    warn!(link = self.link, error = %e, "a torn line in the spool side file: lost");
                }
            }
        }
        if !self.file_unread() {
            self.file_records = 0;
        }
        Ok(())
    }

    /// Everything the side file held is stored: empty it and reserve its room again.
    fn empty_file(&mut self) {
        match OpenOptions::new().write(true).open(&self.path) {
            Ok(file) => {
                if let Err(e) = file.set_len(0) {
                    warn!(link = self.link, error = %e, "cannot empty the spool side file");
                    return;
                }
                reserve(&file);
                self.file_len = 0;
                self.file_read_at = 0;
            }
            Err(e) => warn!(link = self.link, error = %e, "cannot empty the spool side file"),
        }
    }

    /// Records waiting, in memory and in the side file.
    pub fn records(&self) -> u64 {
        self.memory_records + self.file_records
    }

    pub fn state(&self) -> StoreState {
        if self.dropping {
            StoreState::Dropping
        } else if self.is_empty() {
            StoreState::Ok
        } else {
            StoreState::Spooling
        }
    }

    /// Writes the spool's figures into a link's health.
    pub fn report(&self, h: &mut LinkHealth) {
        h.store = self.state();
        h.spooled_records = self.records();
        h.spool_file_bytes = self.file_len;
        h.dropped_records = self.dropped;
        h.store_error = self.last_error.clone();
    }

    /// The spool's figures alone, as a link's health carries them.
    pub fn health(&self) -> LinkHealth {
        let mut h = LinkHealth::default();
        self.report(&mut h);
        h
    }
}

/// Reserves side-file room beyond its end without changing its size (Linux; elsewhere the
/// spool has what the disk has).
fn reserve(file: &File) {
    #[cfg(target_os = "linux")]
    {
        use nix::fcntl::{fallocate, FallocateFlags};
        if let Err(e) = fallocate(file, FallocateFlags::FALLOC_FL_KEEP_SIZE, 0, RESERVE_BYTES) {
            warn!(error = %e, "cannot reserve room for the spool side file");
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = file;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn batch(i: usize, len: usize) -> Vec<Ingested> {
        vec![Ingested {
            received_at_ms: i as i64,
            data: vec![b'x'; len],
            observations: Vec::new(),
        }]
    }

    #[test]
    fn batches_come_back_in_order_from_memory_then_the_side_file_and_across_a_restart() {
        let dir = tempfile::tempdir().unwrap();
        let mut spool = Spool::open(dir.path(), "tracker");
        // Enough to overflow memory into the side file.
        let n = 2 * MEMORY_BYTES / 1000;
        for i in 0..n {
            spool.push(batch(i, 1000), "disk full".into(), 0);
        }
        let h = spool.health();
        assert_eq!(h.store, StoreState::Spooling);
        assert_eq!(h.spooled_records, n as u64);
        assert!(h.spool_file_bytes > 0, "{h:?}");
        assert_eq!(h.store_error.as_deref(), Some("disk full"));
        // Take half, then "restart": memory is lost, the side file is not.
        for i in 0..n / 4 {
            assert_eq!(spool.front().unwrap()[0].received_at_ms, i as i64);
            spool.pop_front();
        }
        drop(spool);
        let mut spool = Spool::open(dir.path(), "tracker");
        assert!(!spool.is_empty());
        let first = spool.front().unwrap()[0].received_at_ms as usize;
        assert!(
            first >= n / 4,
            "the file holds what did not fit in memory: {first}"
        );
        let mut next = first;
        while let Some(b) = spool.front() {
            assert_eq!(b[0].received_at_ms as usize, next);
            next += 1;
            spool.pop_front();
        }
        assert_eq!(next, n);
        assert_eq!(spool.health(), LinkHealth::default());
        assert_eq!(std::fs::metadata(&spool.path).unwrap().len(), 0);
    }

    #[test]
    fn a_full_spool_counts_what_it_drops_and_says_so_until_the_store_takes_everything() {
        let dir = tempfile::tempdir().unwrap();
        let mut spool = Spool::open(dir.path(), "tracker");
        std::fs::remove_dir_all(dir.path().join(SPOOL_DIR)).unwrap();
        // No side file possible: its folder is now a file.
        std::fs::write(dir.path().join(SPOOL_DIR), b"").unwrap();
        let n = MEMORY_BYTES / 1000 + 10;
        for i in 0..n {
            spool.push(batch(i, 1000), "disk full".into(), 0);
        }
        let h = spool.health();
        assert_eq!(h.store, StoreState::Dropping);
        assert!(
            h.dropped_records > 0 && h.dropped_records < n as u64,
            "{h:?}"
        );
        assert_eq!(h.spooled_records + h.dropped_records, n as u64);
        while spool.front().is_some() {
            spool.pop_front();
        }
        let h = spool.health();
        assert_eq!(h.store, StoreState::Ok);
        assert!(h.dropped_records > 0, "the count stays: {h:?}");
    }
}
