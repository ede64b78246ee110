//! The embedded demo: with no tracker configured, a generated flight is written as NMEA
//! into a pseudo-terminal, and the normal tracker path reads the other end. Nothing in the
//! ingest path knows it is a demo. The server plans it with the demo's forecast and uploads
//! the plan like any other (`plan.rs`).

use std::io::Write;
use std::os::fd::OwnedFd;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use homeward_planner::units::MPS_PER_KNOT;
use nix::fcntl::{fcntl, FcntlArg, FdFlag};
use nix::pty::openpty;
use nix::sys::termios::{cfmakeraw, tcgetattr, tcsetattr, SetArg};

use crate::decode::nmea::with_checksum;

mod flight;
mod plan;

pub use flight::{
    DemoFlight, DemoWind, LANDED_TAIL_S, LAUNCH_ALT_M, LAUNCH_LAT_DEG, LAUNCH_LON_DEG, PAD_S,
};
pub use plan::{
    demo_plan, demo_scenario, forecast_offer, plan_offer, run as upload_plan, TrueWind,
};

/// One position of the demo flight, as the tracker reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemoPoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: f64,
    pub course_deg: f64,
    pub speed_mps: f64,
}

/// The GGA and RMC sentences (with checksums and CR LF) for one point at a UTC time.
pub fn sentences(p: &DemoPoint, time: chrono::DateTime<chrono::Utc>) -> [String; 2] {
    let hms = time.format("%H%M%S%.3f");
    let date = time.format("%d%m%y");
    let (lat, ns) = nmea_angle(p.lat_deg, 2, 'N', 'S');
    let (lon, ew) = nmea_angle(p.lon_deg, 3, 'E', 'W');
    let knots = p.speed_mps / MPS_PER_KNOT;
    [
        with_checksum(&format!(
            "$GPGGA,{hms},{lat},{ns},{lon},{ew},1,09,0.9,{:.1},M,-21.0,M,,",
            p.alt_m
        )),
        with_checksum(&format!(
            "$GPRMC,{hms},A,{lat},{ns},{lon},{ew},{knots:.2},{:.1},{date},,,A",
            p.course_deg
        )),
    ]
}

/// `ddmm.mmmm` (or `dddmm.mmmm`) and hemisphere letter.
fn nmea_angle(deg: f64, deg_digits: usize, pos: char, neg: char) -> (String, char) {
    let a = deg.abs();
    let whole = a.trunc();
    let minutes = (a - whole) * 60.0;
    (
        format!("{:0w$}{:07.4}", whole as u32, minutes, w = deg_digits),
        if deg >= 0.0 { pos } else { neg },
    )
}

/// A pseudo-terminal pair: we write to `master`, the tracker link opens `slave_path`.
pub struct Pty {
    pub master: OwnedFd,
    /// Held open so the master never sees a hang-up while the reader reconnects.
    pub slave: OwnedFd,
    pub slave_path: PathBuf,
}

/// Opens a PTY pair in raw mode (no echo, no line editing), like a serial cable.
pub fn open_pty() -> anyhow::Result<Pty> {
    let pair = openpty(None, None).context("cannot open a pseudo-terminal")?;
    // openpty does not set close-on-exec: without it every child process would hold the
    // master open, and the reader would never see the cable "unplugged".
    for fd in [&pair.master, &pair.slave] {
        fcntl(fd, FcntlArg::F_SETFD(FdFlag::FD_CLOEXEC))
            .context("cannot set close-on-exec on the PTY")?;
    }
    let mut tio = tcgetattr(&pair.slave)?;
    cfmakeraw(&mut tio);
    tcsetattr(&pair.slave, SetArg::TCSANOW, &tio)?;
    let slave_path = nix::unistd::ttyname(&pair.slave).context("pseudo-terminal has no name")?;
    Ok(Pty {
        master: pair.master,
        slave: pair.slave,
        slave_path,
    })
}

/// Where the demo's two links can be opened.
pub struct DemoLinks {
    pub tracker: PathBuf,
    pub autopilot: PathBuf,
}

/// Starts the demo flight on its own thread at `speed` × real time; the tracker NMEA and
/// the vehicle's MAVLink go into two pseudo-terminals, and what the ground station sends
/// on the autopilot one reaches the vehicle.
pub fn start(speed: f64, pad_s: f64, key: &[u8; 32]) -> anyhow::Result<DemoLinks> {
    let tracker = open_pty()?;
    let autopilot = open_pty()?;
    let links = DemoLinks {
        tracker: tracker.slave_path.clone(),
        autopilot: autopilot.slave_path.clone(),
    };
    nix::fcntl::fcntl(
        &autopilot.master,
        nix::fcntl::FcntlArg::F_SETFL(nix::fcntl::OFlag::O_NONBLOCK | nix::fcntl::OFlag::O_RDWR),
    )
    .context("cannot make the demo autopilot PTY non-blocking")?;
    let mut flight = DemoFlight::new(key, pad_s)?;
    std::thread::Builder::new()
        .name("demo-flight".into())
        .spawn(move || {
            let (_ts, _as) = (tracker.slave, autopilot.slave);
            let mut gps_out = std::fs::File::from(tracker.master);
            let mut ap_io = std::fs::File::from(autopilot.master);
            let epoch_ms = chrono::Utc::now().timestamp_millis();
            let mut last = std::time::Instant::now();
            let mut due_s = 0.0;
            let mut buf = [0u8; 1024];
            let mut announced = false;
            loop {
                // Keep simulated time `speed` times ahead of the wall clock (on the pad at
                // most PAD_SPEED_MAX, so the vehicle's mission-protocol timeouts, in its own
                // time, stay longer than a round trip to the ground station).
                let now = std::time::Instant::now();
                due_s += now.duration_since(last).as_secs_f64() * flight.speed(speed);
                last = now;
                // After the landing's tail the demo is over: the links stay open, silent.
                while flight.time_s() < due_s && !flight.ended() {
                    let out = flight.step(epoch_ms);
                    if let Some(nmea) = out.nmea {
                        let _ = gps_out.write_all(nmea.as_bytes());
                    }
                    let mut answer = crate::vehicle::ByteSink(out.mavlink);
                    while let Ok(n) = std::io::Read::read(&mut ap_io, &mut buf) {
                        if n == 0 {
                            break;
                        }
                        flight.uplink(&buf[..n], &mut answer);
                    }
                    // A full PTY buffer (nobody reading) drops telemetry rather than stalling the flight.
                    let _ = ap_io.write_all(&answer.0);
                }
                if !announced
                    && flight.landed()
                    && flight.phase() == homeward_firmware::phase::Phase::Landed
                {
                    announced = true;
                    tracing::info!(sim_s = flight.time_s(), "demo flight landed");
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        })?;
    Ok(links)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decode::nmea::NmeaDecoder;

    #[test]
    fn demo_sentences_decode_back_to_the_generated_point() {
        let p = DemoPoint {
            lat_deg: 39.63,
            lon_deg: -103.91,
            alt_m: 2580.0,
            course_deg: 81.0,
            speed_mps: 12.5,
        };
        let t = chrono::DateTime::from_timestamp(1_700_000_000, 0).unwrap();
        let mut d = NmeaDecoder::new();
        let mut fixes = Vec::new();
        for s in sentences(&p, t) {
            d.push_line(&s, 0, &mut fixes);
        }
        assert_eq!(fixes.len(), 1);
        let f = &fixes[0];
        assert_eq!(f.time_ms, 1_700_000_000_000);
        assert!((f.lat_deg - p.lat_deg).abs() < 1e-6 && (f.lon_deg - p.lon_deg).abs() < 1e-6);
        assert!((f.alt_m.unwrap() - p.alt_m).abs() < 0.1);
        assert!((f.speed_mps.unwrap() - p.speed_mps).abs() < 0.01);
    }
}
