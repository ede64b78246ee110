//! Replay: a stored flight's raw records played again through the link codecs and onto the
//! live stream, paced by their arrival times at 1×–100×, with pause and seek. Nothing is
//! stored again: the flight's records are already on disk, and a replay only re-decodes them.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use homeward_wire::{FlightEvent, LiveMessage, ReplayControl, ReplayState, Source};
use tokio::sync::Notify;
use tokio::time::Instant;

use crate::decode::codec::{for_link, link, DecodeConfig, Payloads};
use crate::decode::{Codec, Ingested, Observation};
use crate::import::ExportCodec;
use crate::links::runner::publish;
use crate::live::Hub;
use crate::store::{Store, Stored};

pub const MIN_SPEED: f64 = 1.0;
pub const MAX_SPEED: f64 = 100.0;
/// How often a playing replay reports its position to consoles.
const STATE_EVERY: Duration = Duration::from_secs(1);

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("speed {0} is outside {MIN_SPEED}..{MAX_SPEED}")]
    BadSpeed(f64),
    #[error("position_ms {position_ms} is outside 0..{duration_ms} (the flight's length)")]
    BadPosition { position_ms: i64, duration_ms: i64 },
    #[error("flight {0} has no raw records to replay")]
    NoRecords(i64),
    #[error("no replay of flight {0} is running")]
    NotRunning(i64),
    #[error(transparent)]
    Store(#[from] anyhow::Error),
}

/// One raw record of the flight, in replay order.
struct Record {
    /// Milliseconds after the flight's first record.
    position_ms: i64,
    received_at_ms: i64,
    /// A link's name, or a payload's for records imported from an export naming it.
    link: Arc<str>,
    data: Vec<u8>,
}

/// What the control requests have asked for; the player task follows it.
#[derive(Debug)]
struct Controls {
    playing: bool,
    speed: f64,
    /// Position of the last record played (or sought to).
    position_ms: i64,
    duration_ms: i64,
    seek_to: Option<i64>,
    stopped: bool,
}

struct Player {
    flight_id: i64,
    controls: Mutex<Controls>,
    wake: Notify,
}

impl Player {
    fn state(&self) -> ReplayState {
        let c = self.lock();
        ReplayState {
            flight_id: self.flight_id,
            playing: c.playing,
            speed: c.speed,
            position_ms: c.position_ms,
            duration_ms: c.duration_ms,
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Controls> {
        // A poisoned lock only means a panic elsewhere; the controls are still coherent.
        self.controls.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// The replays in progress, at most one per flight.
#[derive(Clone, Default)]
pub struct Replays {
    players: Arc<tokio::sync::Mutex<HashMap<i64, Arc<Player>>>>,
}

impl Replays {
    /// Applies one control request, starting a (paused) replay of the flight if there is none,
    /// and returns the resulting state, which is also pushed to consoles.
    pub async fn control(
        &self,
        store: &Store,
        hub: &Hub,
        flight_id: i64,
        control: ReplayControl,
    ) -> Result<ReplayState, ReplayError> {
        if let ReplayControl::Play { speed } = control {
            if !(MIN_SPEED..=MAX_SPEED).contains(&speed) {
                return Err(ReplayError::BadSpeed(speed));
            }
        }
        let mut players = self.players.lock().await;
        if let ReplayControl::Stop = control {
            let player = players
                .remove(&flight_id)
                .ok_or(ReplayError::NotRunning(flight_id))?;
            {
                let mut c = player.lock();
                c.stopped = true;
                c.playing = false;
            }
            player.wake.notify_one();
            let state = player.state();
            push_state(hub, &state, "cancelled");
            return Ok(state);
        }
        let player = match players.get(&flight_id) {
            Some(p) => p.clone(),
            None => {
                let records = load(store, flight_id).await?;
                let duration_ms = records.last().map_or(0, |r| r.position_ms);
                let player = Arc::new(Player {
                    flight_id,
                    controls: Mutex::new(Controls {
                        playing: false,
                        speed: MIN_SPEED,
                        position_ms: 0,
                        duration_ms,
                        seek_to: None,
                        stopped: false,
                    }),
                    wake: Notify::new(),
                });
                tokio::spawn(play(player.clone(), records, hub.clone()));
                players.insert(flight_id, player.clone());
                player
            }
        };
        {
            let mut c = player.lock();
            match control {
                ReplayControl::Play { speed } => {
                    if c.position_ms >= c.duration_ms && c.seek_to.is_none() {
                        // Played to the end: play again from the start.
                        c.seek_to = Some(0);
                        c.position_ms = 0;
                    }
                    c.playing = true;
                    c.speed = speed;
                }
                ReplayControl::Pause => c.playing = false,
                ReplayControl::Seek { position_ms } => {
                    if !(0..=c.duration_ms).contains(&position_ms) {
                        return Err(ReplayError::BadPosition {
                            position_ms,
                            duration_ms: c.duration_ms,
                        });
                    }
                    c.seek_to = Some(position_ms);
                    c.position_ms = position_ms;
                }
                ReplayControl::Stop => {}
            }
        }
        player.wake.notify_one();
        let state = player.state();
        push_state(
            hub,
            &state,
            if state.playing { "running" } else { "paused" },
        );
        Ok(state)
    }
}

/// The flight's raw records from every link, merged by arrival time. An imported export
/// keeps each source's rows under the source's name: a payload's too.
async fn load(store: &Store, flight_id: i64) -> Result<Vec<Record>, ReplayError> {
    let payloads: Vec<String> = store
        .sources(flight_id)
        .await?
        .into_iter()
        .filter(|(s, _)| s.is_payload())
        .map(|(s, _)| s.to_string())
        .collect();
    let mut records = Vec::new();
    for name in link::ALL
        .into_iter()
        .chain(payloads.iter().map(String::as_str))
    {
        let link: Arc<str> = name.into();
        for (received_at_ms, data) in store.raw_records(flight_id, name).await? {
            records.push(Record {
                position_ms: 0,
                received_at_ms,
                link: link.clone(),
                data,
            });
        }
    }
    // Stable: records of one link keep their stored order among equal times.
    records.sort_by_key(|r| r.received_at_ms);
    let first = records
        .first()
        .ok_or(ReplayError::NoRecords(flight_id))?
        .received_at_ms;
    for r in &mut records {
        r.position_ms = r.received_at_ms - first;
    }
    Ok(records)
}

/// Tells every console where the replay is.
fn push_state(hub: &Hub, state: &ReplayState, replay_state: &str) {
    hub.publish(&LiveMessage::Replay {
        state: replay_state.into(),
        replay: state.clone(),
    });
}

/// One decoder per link, fresh at the start and after every seek, chosen as the records
/// were written: our own export rows, or the link's own protocol. Every payload heard on a
/// shared link is replayed (the configuration that filtered them live is not recorded).
struct Decoders(HashMap<Arc<str>, Box<dyn Codec>>);

impl Decoders {
    fn new(records: &[Record]) -> Self {
        let cfg = DecodeConfig {
            payloads: Payloads::all(),
            ..DecodeConfig::default()
        };
        let mut codecs = HashMap::new();
        for r in records {
            if codecs.contains_key(&r.link) {
                continue;
            }
            // Imports of our exports name their links after the sources (`tracker`, ...,
            // a payload); the JSON links' own datagrams start like a GeoJSON feature.
            let exported = Source::OWN.iter().any(|s| s.as_str() == &*r.link)
                || !link::ALL.contains(&&*r.link);
            let codec: Option<Box<dyn Codec>> = if exported && ExportCodec::recognises(&r.data) {
                Some(Box::new(ExportCodec::default()))
            } else {
                // Replayed MAVLink frames reach nobody: the mission protocol talks to the real link.
                for_link(&r.link, &cfg)
            };
            if let Some(c) = codec {
                codecs.insert(r.link.clone(), c);
            }
        }
        Self(codecs)
    }

    fn decode(&mut self, r: &Record, out: &mut Vec<Ingested>) {
        if let Some(codec) = self.0.get_mut(&r.link) {
            codec.feed(&r.data, r.received_at_ms, out);
        }
    }
}

/// Plays the records as the controls say until stopped.
async fn play(player: Arc<Player>, records: Vec<Record>, hub: Hub) {
    let mut decoders = Decoders::new(&records);
    let mut next = 0;
    // Wall-clock instant at which the replay stood at a position; redrawn on every control.
    let mut anchor: Option<(Instant, i64)> = None;
    let mut last_report = Instant::now();
    loop {
        let (playing, speed, position_ms) = {
            let mut c = player.lock();
            if c.stopped {
                return;
            }
            if let Some(p) = c.seek_to.take() {
                next = records.partition_point(|r| r.position_ms < p);
                decoders = Decoders::new(&records);
                anchor = None;
            }
            if c.playing && next >= records.len() {
                c.playing = false;
                c.position_ms = c.duration_ms;
                drop(c);
                push_state(&hub, &player.state(), "done");
                continue;
            }
            (c.playing, c.speed, c.position_ms)
        };
        if !playing {
            anchor = None;
            player.wake.notified().await;
            continue;
        }
        let (t0, p0) = *anchor.get_or_insert((Instant::now(), position_ms));
        let wall = |position: i64| {
            t0 + Duration::from_secs_f64((position - p0).max(0) as f64 / 1000.0 / speed)
        };
        tokio::select! {
            _ = tokio::time::sleep_until(wall(records[next].position_ms)) => {
                let now_position = p0 + (t0.elapsed().as_secs_f64() * 1000.0 * speed) as i64;
                // The record slept for is due (whatever the rounding of `now_position`), and so
                // is every later one the clock has passed.
                let mut batch = Batch::default();
                batch.add(&mut decoders, &records[next]);
                next += 1;
                while next < records.len() && records[next].position_ms <= now_position {
                    batch.add(&mut decoders, &records[next]);
                    next += 1;
                }
                batch.publish(&hub, player.flight_id);
                player.lock().position_ms = records[next - 1].position_ms;
                if last_report.elapsed() >= STATE_EVERY {
                    last_report = Instant::now();
                    push_state(&hub, &player.state(), "running");
                }
            }
            _ = player.wake.notified() => anchor = None,
        }
    }
}

/// What the records played at one instant decoded to, per link.
#[derive(Default)]
struct Batch(Vec<(Arc<str>, Ingested)>);

impl Batch {
    fn add(&mut self, decoders: &mut Decoders, r: &Record) {
        let mut out = Vec::new();
        decoders.decode(r, &mut out);
        self.0.extend(out.into_iter().map(|i| (r.link.clone(), i)));
    }

    fn publish(self, hub: &Hub, flight_id: i64) {
        if !self.0.is_empty() {
            publish(hub, flight_id, replayed(flight_id, self.0));
        }
    }
}

/// Decoded records shaped as the store returns them after an ingest, without storing them.
/// Replayed events carry id 0: they are re-decoded, not new rows.
fn replayed(flight_id: i64, records: Vec<(Arc<str>, Ingested)>) -> Stored {
    let mut stored = Stored::default();
    for (link, r) in records {
        for o in r.observations {
            match o {
                // A link's own fixes are of the source it is named after.
                Observation::Fix(f) => {
                    if let Ok(source) = link.parse() {
                        stored.fixes.push((source, f));
                    }
                }
                Observation::PayloadFix { source, fix } => stored.fixes.push((source, fix)),
                Observation::Status(s) => stored.statuses.push(s),
                Observation::Event { kind, message } => stored.events.push(FlightEvent {
                    id: 0,
                    flight_id,
                    time_ms: r.received_at_ms,
                    kind,
                    message,
                }),
            }
        }
    }
    stored
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(link: &str, data: &str) -> Record {
        Record {
            position_ms: 0,
            received_at_ms: 1_700_000_000_000,
            link: link.into(),
            data: data.as_bytes().to_vec(),
        }
    }

    #[test]
    fn json_links_replay_through_their_own_codecs_and_a_payloads_export_through_ours() {
        let row = crate::export::csv(
            "W3EAX-11",
            &[homeward_wire::Fix {
                time_ms: 1_604_760_000_000,
                lat_deg: 39.65,
                lon_deg: -77.31,
                alt_m: Some(10_000.0),
                course_deg: None,
                speed_mps: None,
            }],
        );
        let records = [
            record(
                link::PAYLOAD_SUMMARY,
                r#"{"type": "PAYLOAD_SUMMARY", "callsign": "HORUS-V2", "latitude": -34.9, "longitude": 138.5, "altitude": 10231}"#,
            ),
            record(
                link::CHASE_GPSD,
                "{\"class\":\"TPV\",\"mode\":3,\"lat\":39.70,\"lon\":-77.31,\"altMSL\":250.0}\n",
            ),
            record("W3EAX-11", row.lines().nth(1).unwrap()),
        ];
        let mut decoders = Decoders::new(&records);
        let mut batch = Batch::default();
        for r in &records {
            batch.add(&mut decoders, r);
        }
        let stored = replayed(1, batch.0);
        let sources: Vec<&str> = stored.fixes.iter().map(|(s, _)| s.as_str()).collect();
        assert_eq!(sources, ["HORUS-V2", "chase", "W3EAX-11"]);
        assert!((stored.fixes[2].1.lat_deg - 39.65).abs() < 1e-9);
    }
}
