//! The embedded demo: with no tracker configured, a generated flight is written as NMEA
//! into a pseudo-terminal, and the normal tracker path reads the other end. Nothing in the
//! ingest path knows it is a demo.

use std::io::Write;
use std::os::fd::OwnedFd;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use nix::pty::openpty;
use nix::sys::termios::{cfmakeraw, tcgetattr, tcsetattr, SetArg};

use crate::decode::nmea::with_checksum;

/// Launch site of the demo: Deer Trail, Colorado, where the EOSS flights start.
const LAUNCH_LAT_DEG: f64 = 39.62;
const LAUNCH_LON_DEG: f64 = -104.04;
const LAUNCH_ALT_M: f64 = 1580.0;
const ASCENT_RATE_MPS: f64 = 5.0;
const DESCENT_RATE_MPS: f64 = 8.0;
/// The demo is short: it turns round 3 km above the site.
const CEILING_ABOVE_SITE_M: f64 = 3000.0;
const METRES_PER_DEG_LAT: f64 = 111_320.0;

/// One generated position of the demo flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemoPoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: f64,
    pub course_deg: f64,
    pub speed_mps: f64,
}

/// Wind that grows with height (east 6 m/s + 4 m/s per km, north 2 m/s).
fn wind_mps(height_m: f64) -> (f64, f64) {
    (6.0 + 4.0 * height_m / 1000.0, 2.0)
}

/// Height above the site `t_s` seconds after launch, or `None` once landed.
fn height_at(t_s: f64) -> Option<f64> {
    let t_top = CEILING_ABOVE_SITE_M / ASCENT_RATE_MPS;
    let t_land = t_top + CEILING_ABOVE_SITE_M / DESCENT_RATE_MPS;
    if t_s <= t_top {
        Some(ASCENT_RATE_MPS * t_s)
    } else if t_s <= t_land {
        Some(CEILING_ABOVE_SITE_M - DESCENT_RATE_MPS * (t_s - t_top))
    } else {
        None
    }
}

/// The demo flight, one point per second from launch to landing: a balloon drifting with a
/// wind that strengthens with height (integrated one second at a time).
pub fn flight() -> Vec<DemoPoint> {
    let (mut east_m, mut north_m) = (0.0, 0.0);
    let mut points = Vec::new();
    let mut t = 0.0;
    while let Some(h) = height_at(t) {
        let (we, wn) = wind_mps(h);
        let lat_deg = LAUNCH_LAT_DEG + north_m / METRES_PER_DEG_LAT;
        let lon_deg =
            LAUNCH_LON_DEG + east_m / (METRES_PER_DEG_LAT * LAUNCH_LAT_DEG.to_radians().cos());
        points.push(DemoPoint {
            lat_deg,
            lon_deg,
            alt_m: LAUNCH_ALT_M + h,
            course_deg: we.atan2(wn).to_degrees().rem_euclid(360.0),
            speed_mps: we.hypot(wn),
        });
        east_m += we;
        north_m += wn;
        t += 1.0;
    }
    points
}

/// The GGA and RMC sentences (with checksums and CR LF) for one point at a UTC time.
pub fn sentences(p: &DemoPoint, time: chrono::DateTime<chrono::Utc>) -> [String; 2] {
    let hms = time.format("%H%M%S%.3f");
    let date = time.format("%d%m%y");
    let (lat, ns) = nmea_angle(p.lat_deg, 2, 'N', 'S');
    let (lon, ew) = nmea_angle(p.lon_deg, 3, 'E', 'W');
    let knots = p.speed_mps * 3600.0 / 1852.0;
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

/// Starts the demo writer on its own thread; returns the device path for the tracker link.
pub fn start() -> anyhow::Result<PathBuf> {
    let pty = open_pty()?;
    let path = pty.slave_path.clone();
    std::thread::Builder::new()
        .name("demo-flight".into())
        .spawn(move || {
            let mut out = std::fs::File::from(pty.master);
            let _slave = pty.slave;
            for p in flight() {
                for s in sentences(&p, chrono::Utc::now()) {
                    if out.write_all(s.as_bytes()).is_err() {
                        return;
                    }
                }
                std::thread::sleep(Duration::from_secs(1));
            }
            tracing::info!("demo flight landed");
            // Keep the PTY open so the tracker link stays connected and idle.
            loop {
                std::thread::sleep(Duration::from_secs(3600));
            }
        })?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decode::nmea::NmeaDecoder;

    #[test]
    fn demo_flight_rises_drifts_downwind_and_lands() {
        let f = flight();
        let top = f.iter().map(|p| p.alt_m).fold(f64::MIN, f64::max);
        assert!((top - (LAUNCH_ALT_M + CEILING_ABOVE_SITE_M)).abs() < 1.0);
        let last = f.last().unwrap();
        assert!(
            last.lon_deg > LAUNCH_LON_DEG + 0.1,
            "drifts east with a westerly wind"
        );
        assert!(last.alt_m < LAUNCH_ALT_M + DESCENT_RATE_MPS + 1.0);
    }

    #[test]
    fn demo_sentences_decode_back_to_the_generated_point() {
        let p = flight()[200];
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
