//! The loop that owns one link: open (a serial device, a TCP connection, a UDP port), read,
//! store, publish; reopen with backoff.

use std::time::Duration;

use homeward_wire::LiveMessage;
use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt};
use tokio::sync::mpsc;
use tracing::{info, warn};

use super::health::Health;
use super::spool::Spool;
use super::transport::{Opened, Transport};
use super::CurrentFlight;
use crate::decode::{Codec, Ingested};
use crate::live::Hub;
use crate::store::{now_ms, Store, Stored};

const BACKOFF_MIN: Duration = Duration::from_millis(200);
const BACKOFF_MAX: Duration = Duration::from_secs(5);
/// Longest wait for more bytes before a read is stored.
const COALESCE: Duration = Duration::from_millis(2);
/// How often a link whose store refused records tries again while nothing arrives.
const RETRY: Duration = Duration::from_secs(1);
/// Longest a link stops reading to store its spool; the rest waits for the next turn, so a
/// long backlog never lets a device's buffer overflow.
const DRAIN_BUDGET: Duration = Duration::from_millis(250);

fn closed() -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::UnexpectedEof, "device closed")
}

/// What every link shares.
#[derive(Clone)]
pub struct LinkContext {
    pub store: Store,
    pub hub: Hub,
    pub health: Health,
    pub flight: CurrentFlight,
    /// Where the autopilot link keeps the vehicle's latest status.
    pub latest_status: super::autopilot::LatestStatus,
    /// The data folder, where each link's spool keeps what the store refused.
    pub data_dir: std::path::PathBuf,
}

/// Runs one link forever. Bytes from `outgoing` are written to the device (the autopilot
/// uplink); they are dropped with a warning while the device is away.
pub async fn run<C: Codec>(
    link: &'static str,
    spec: Transport,
    mut codec: C,
    ctx: LinkContext,
    mut outgoing: Option<mpsc::Receiver<Vec<u8>>>,
) {
    let mut backoff = BACKOFF_MIN;
    let mut lost_at_ms: Option<i64> = None;
    // A restart mid-flight leaves a gap too: from this link's last record in the flight that
    // its first data will resume.
    let mut restarted_after_ms = ctx
        .store
        .resumed_link_last_ms(link, now_ms())
        .await
        .unwrap_or_else(|e| {
            warn!(link, error = %e, "cannot read when the link last delivered");
            None
        });
    let mut spool = Spool::open(&ctx.data_dir, link);
    ctx.health.update(&ctx.hub, link, |h| {
        h.device = spec.to_string();
        spool.report(h);
    });
    loop {
        match spec.open().await {
            Ok(port) => {
                backoff = BACKOFF_MIN;
                info!(link, device = %spec, "link open");
                ctx.health.update(&ctx.hub, link, |h| {
                    h.connected = true;
                    if lost_at_ms.is_some() {
                        h.reconnects += 1;
                    }
                });
                if let Some(lost) = lost_at_ms.take() {
                    record_gap(&ctx, link, lost, false).await;
                } else if let Some(last) = restarted_after_ms.take() {
                    record_gap(&ctx, link, last, true).await;
                }
                let err = match port {
                    Opened::Stream(s) => {
                        let idle = spec.idle_timeout();
                        let out = outgoing.as_mut();
                        pump(link, s, idle, &mut codec, &ctx, &mut spool, out).await
                    }
                    Opened::Datagrams(sock) => {
                        pump_datagrams(link, sock, &mut codec, &ctx, &mut spool).await
                    }
                };
                warn!(link, device = %spec, error = %err, "link lost");
                let now = now_ms();
                let mut rest = Vec::new();
                codec.flush(now, &mut rest);
                store_and_publish(link, &ctx, &mut spool, rest).await;
                lost_at_ms = Some(now);
                ctx.health.update(&ctx.hub, link, |h| h.connected = false);
            }
            Err(e) => {
                if lost_at_ms.is_none() {
                    lost_at_ms = Some(now_ms());
                }
                warn!(link, device = %spec, error = %e, "cannot open device");
            }
        }
        // Outgoing bytes cannot reach a device that is away: drop them rather than queue stale commands.
        if let Some(rx) = outgoing.as_mut() {
            while rx.try_recv().is_ok() {}
        }
        tokio::time::sleep(backoff).await;
        backoff = (backoff * 2).min(BACKOFF_MAX);
    }
}

/// Link health after a read.
fn update_health<C: Codec>(ctx: &LinkContext, link: &str, codec: &C, now: i64) {
    let c = codec.counters();
    let rejected = codec.rejected();
    ctx.health.update(&ctx.hub, link, |h| {
        h.last_rx_ms = Some(now);
        h.records = c.records;
        h.bad_checksum = c.bad_checksum;
        h.malformed = c.malformed;
        h.rejected = rejected
            .0
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect();
    });
}

/// Reads datagrams until the socket fails: each is one delivery, fed and flushed whole.
async fn pump_datagrams<C: Codec>(
    link: &'static str,
    sock: tokio::net::UdpSocket,
    codec: &mut C,
    ctx: &LinkContext,
    spool: &mut Spool,
) -> std::io::Error {
    let mut buf = vec![0u8; 64 * 1024];
    loop {
        let waiting = !spool.is_empty();
        let n = tokio::select! {
            got = sock.recv_from(&mut buf) => match got {
                Ok((n, _)) => n,
                Err(e) => return e,
            },
            _ = tokio::time::sleep(RETRY), if waiting => {
                drain(link, ctx, spool).await;
                continue;
            }
        };
        let now = now_ms();
        let mut batch = Vec::new();
        codec.feed(&buf[..n], now, &mut batch);
        codec.flush(now, &mut batch);
        update_health(ctx, link, codec, now);
        store_and_publish(link, ctx, spool, batch).await;
    }
}

/// Reads and writes until the device fails; returns why.
async fn pump<C: Codec, S: AsyncRead + AsyncWrite>(
    link: &'static str,
    port: S,
    idle: Option<Duration>,
    codec: &mut C,
    ctx: &LinkContext,
    spool: &mut Spool,
    mut outgoing: Option<&mut mpsc::Receiver<Vec<u8>>>,
) -> std::io::Error {
    let (mut rd, mut wr) = tokio::io::split(port);
    let mut buf = vec![0u8; 16 * 1024];
    loop {
        let out = async {
            match outgoing.as_mut() {
                Some(rx) => rx.recv().await,
                None => std::future::pending().await,
            }
        };
        let read = async {
            match idle {
                Some(limit) => tokio::time::timeout(limit, rd.read(&mut buf))
                    .await
                    .unwrap_or_else(|_| {
                        Err(std::io::Error::new(
                            std::io::ErrorKind::TimedOut,
                            "silent for too long",
                        ))
                    }),
                None => rd.read(&mut buf).await,
            }
        };
        let waiting = !spool.is_empty();
        tokio::select! {
            _ = tokio::time::sleep(RETRY), if waiting => drain(link, ctx, spool).await,
            n = read => {
                let mut n = match n {
                    Ok(0) => return closed(),
                    Ok(n) => n,
                    Err(e) => return e,
                };
                // Gather a burst of small reads into one transaction: a device that delivers
                // a line per read would otherwise pay a commit per line. Costs at most
                // COALESCE of latency; `read` is cancel-safe, so the timeout loses nothing.
                let mut failure = None;
                while n < buf.len() {
                    match tokio::time::timeout(COALESCE, rd.read(&mut buf[n..])).await {
                        Ok(Ok(0)) => {
                            failure = Some(closed());
                            break;
                        }
                        Ok(Ok(m)) => n += m,
                        Ok(Err(e)) => {
                            failure = Some(e);
                            break;
                        }
                        Err(_) => break,
                    }
                }
                let now = now_ms();
                let mut batch = Vec::new();
                codec.feed(&buf[..n], now, &mut batch);
                update_health(ctx, link, codec, now);
                store_and_publish(link, ctx, spool, batch).await;
                if let Some(e) = failure {
                    return e;
                }
            }
            bytes = out => {
                if let Some(bytes) = bytes {
                    if let Err(e) = wr.write_all(&bytes).await {
                        return e;
                    }
                }
            }
        }
    }
}

/// Stores a batch (raw first) and publishes what it held. A batch the store refuses (or any
/// batch while earlier ones wait) goes to the link's spool: its fixes and statuses are
/// published at once all the same, and the spool is stored first when the store takes
/// writes again (issue 16 item 3).
async fn store_and_publish(
    link: &'static str,
    ctx: &LinkContext,
    spool: &mut Spool,
    batch: Vec<Ingested>,
) {
    if batch.is_empty() {
        return;
    }
    if !spool.is_empty() {
        drain(link, ctx, spool).await;
    }
    let error = if spool.is_empty() {
        match store_batch(link, ctx, batch.clone()).await {
            Ok((flight_id, stored)) => {
                if let Some(last) = stored.statuses.last() {
                    ctx.latest_status.set(last.clone());
                }
                publish(&ctx.hub, flight_id, stored);
                return;
            }
            Err(e) => {
                tracing::error!(link, error = %e, "the flight store refused records: spooling them");
                format!("{e:#}")
            }
        }
    } else {
        spool.health().store_error.unwrap_or_default()
    };
    publish_unstored(link, ctx, &batch).await;
    spool.push(batch, error, now_ms());
    ctx.health.update(&ctx.hub, link, |h| spool.report(h));
}

/// Chooses the flight and stores one batch.
async fn store_batch(
    link: &str,
    ctx: &LinkContext,
    batch: Vec<Ingested>,
) -> anyhow::Result<(i64, Stored)> {
    let flight_id = ctx
        .flight
        .get_or_start(&ctx.store, batch[0].received_at_ms)
        .await?;
    Ok((flight_id, ctx.store.ingest(flight_id, link, batch).await?))
}

/// Stores what the spool holds, oldest first, until it is empty or the store refuses again;
/// publishes the events stored (fixes and statuses went out when they arrived) and, when the
/// spool empties, records the outage as a flight event.
async fn drain(link: &'static str, ctx: &LinkContext, spool: &mut Spool) {
    let since_ms = spool.outage_since_ms;
    let started = std::time::Instant::now();
    while started.elapsed() < DRAIN_BUDGET {
        let Some(batch) = spool.front() else { break };
        let batch = batch.clone();
        match store_batch(link, ctx, batch).await {
            Ok((_, stored)) => {
                spool.pop_front();
                for event in stored.events {
                    ctx.hub.publish(&LiveMessage::Event { event });
                }
            }
            Err(e) => {
                spool.still_failing(format!("{e:#}"));
                break;
            }
        }
    }
    if spool.is_empty() {
        let dropped = spool.health().dropped_records;
        info!(
            link,
            dropped, "the flight store takes writes again; spool stored"
        );
        let outage = match since_ms {
            Some(t) => format!(
                "the flight store refused writes for {:.0} s",
                (now_ms() - t) as f64 / 1000.0
            ),
            None => "an earlier run could not store everything".into(),
        };
        let msg = format!(
            "{link}: {outage}; the spool kept the records and they are stored ({} lost in all)",
            dropped
        );
        if let Some(flight_id) = ctx.flight.get().await {
            match ctx
                .store
                .add_event(flight_id, now_ms(), "store_recovered", &msg)
                .await
            {
                Ok(event) => ctx.hub.publish(&LiveMessage::Event { event }),
                Err(e) => warn!(error = %e, "cannot record the store's recovery"),
            }
        }
    }
    ctx.health.update(&ctx.hub, link, |h| spool.report(h));
}

/// Publishes the fixes and statuses of a batch the store did not take yet, for the flight
/// in progress (none yet: nothing to show them on).
async fn publish_unstored(link: &str, ctx: &LinkContext, batch: &[Ingested]) {
    let Some(flight_id) = ctx.flight.get().await else {
        return;
    };
    let own = link.parse::<homeward_wire::Source>().ok();
    let mut stored = Stored::default();
    for obs in batch.iter().flat_map(|r| r.observations.iter()) {
        match obs {
            crate::decode::Observation::Fix(fix) => {
                if let Some(source) = &own {
                    stored.fixes.push((source.clone(), fix.clone()));
                }
            }
            crate::decode::Observation::PayloadFix { source, fix } => {
                stored.fixes.push((source.clone(), fix.clone()))
            }
            crate::decode::Observation::Status(s) => stored.statuses.push(s.clone()),
            crate::decode::Observation::Event { .. } => {}
        }
    }
    if let Some(last) = stored.statuses.last() {
        ctx.latest_status.set(last.clone());
    }
    publish(&ctx.hub, flight_id, stored);
}

/// Sends what was stored to every console.
pub fn publish(hub: &Hub, flight_id: i64, stored: Stored) {
    for (source, fix) in stored.fixes {
        hub.publish(&LiveMessage::Fix {
            flight_id,
            source,
            fix,
        });
    }
    for s in stored.statuses {
        let status = homeward_wire::AutopilotStatus {
            time_ms: s.time_ms,
            phase: s.phase,
            servo_us: s.servo_us,
            mission_current: s.mission_current,
            error_counts: Vec::new(),
            wind_east_mps: s.wind_east_mps,
            wind_north_mps: s.wind_north_mps,
        };
        hub.publish(&LiveMessage::Status { flight_id, status });
    }
    for event in stored.events {
        hub.publish(&LiveMessage::Event { event });
    }
}

/// Records a link's gap as a flight event: after a reconnect in the current flight, or after
/// a restart (`resumed`) in the flight the restart resumes.
async fn record_gap(ctx: &LinkContext, link: &str, lost_at_ms: i64, resumed: bool) {
    let now = now_ms();
    let flight = if resumed {
        ctx.flight.get_or_start(&ctx.store, now).await.ok()
    } else {
        ctx.flight.get().await
    };
    let Some(flight_id) = flight else {
        return;
    };
    let msg = format!(
        "{link} link back after {:.1} s without data",
        (now - lost_at_ms) as f64 / 1000.0
    );
    match ctx.store.add_event(flight_id, now, "link_gap", &msg).await {
        Ok(event) => ctx.hub.publish(&LiveMessage::Event { event }),
        Err(e) => warn!(error = %e, "cannot record link gap"),
    }
}
