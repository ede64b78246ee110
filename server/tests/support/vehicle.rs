//! The firmware's autopilot (host build, `homeward_server::vehicle::VirtualVehicle`) on the
//! far end of a pseudo-terminal, behind a relay that drops a set share of the MAVLink frames
//! in each direction — a poor radio link between ground station and vehicle.

use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use homeward_server::demo::open_pty;
use homeward_server::vehicle::{ByteSink, FrameSplitter, VirtualVehicle};
use nix::fcntl::{fcntl, FcntlArg, OFlag};

pub struct LossyVehicle {
    /// Device path to give the server as `--autopilot`.
    pub path: String,
    pub vehicle: Arc<Mutex<VirtualVehicle>>,
    pub dropped: Arc<AtomicU64>,
    pub passed: Arc<AtomicU64>,
    /// NMEA the vehicle's GPS receives next (drained by the vehicle loop).
    pub gps: Arc<Mutex<Vec<u8>>>,
    stop: Arc<AtomicBool>,
}

/// Deterministic drop decisions (xorshift), so a failing run can be repeated exactly.
pub struct Dice(pub u64);

impl Dice {
    pub fn drop(&mut self, share: f64) -> bool {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % 10_000) as f64 / 10_000.0 < share
    }
}

impl LossyVehicle {
    /// A vehicle holding `SIGNING_KEY`.
    pub fn start(drop_share: f64, seed: u64) -> LossyVehicle {
        Self::start_with(
            VirtualVehicle::with_key(&super::SIGNING_KEY),
            drop_share,
            seed,
        )
    }

    /// `vehicle` on the far end of the link.
    pub fn start_with(vehicle: VirtualVehicle, drop_share: f64, seed: u64) -> LossyVehicle {
        let pty = open_pty().expect("openpty");
        let path = pty.slave_path.to_string_lossy().into_owned();
        // Non-blocking reads so one loop serves both directions.
        fcntl(
            &pty.master,
            FcntlArg::F_SETFL(OFlag::O_NONBLOCK | OFlag::O_RDWR),
        )
        .expect("O_NONBLOCK");
        let vehicle = Arc::new(Mutex::new(vehicle));
        let (dropped, passed) = (Arc::new(AtomicU64::new(0)), Arc::new(AtomicU64::new(0)));
        let stop = Arc::new(AtomicBool::new(false));
        let gps = Arc::new(Mutex::new(Vec::new()));
        let lv = LossyVehicle {
            path,
            vehicle: vehicle.clone(),
            dropped: dropped.clone(),
            passed: passed.clone(),
            gps: gps.clone(),
            stop: stop.clone(),
        };
        std::thread::spawn(move || {
            let _slave = pty.slave;
            let mut master = std::fs::File::from(pty.master);
            let t0 = Instant::now();
            let (mut up, mut down) = (FrameSplitter::default(), FrameSplitter::default());
            let mut dice = Dice(seed.max(1));
            let mut buf = [0u8; 4096];
            while !stop.load(Ordering::Relaxed) {
                let now = t0.elapsed().as_millis() as u32;
                let mut out = ByteSink::default();
                {
                    let mut v = vehicle.lock().unwrap();
                    let nmea = std::mem::take(&mut *gps.lock().unwrap());
                    v.gps_bytes(&nmea, now);
                    while let Ok(n) = master.read(&mut buf) {
                        if n == 0 {
                            break;
                        }
                        for frame in up.push(&buf[..n]) {
                            if dice.drop(drop_share) {
                                dropped.fetch_add(1, Ordering::Relaxed);
                            } else {
                                passed.fetch_add(1, Ordering::Relaxed);
                                v.uplink_bytes(&frame, now, &mut out);
                            }
                        }
                    }
                    v.tick(now, &mut out);
                }
                for frame in down.push(&out.0) {
                    if dice.drop(drop_share) {
                        dropped.fetch_add(1, Ordering::Relaxed);
                    } else {
                        passed.fetch_add(1, Ordering::Relaxed);
                        write_fully(&mut master, &frame);
                    }
                }
                std::thread::sleep(Duration::from_millis(2));
            }
        });
        lv
    }
}

impl Drop for LossyVehicle {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// Writes a whole frame to a non-blocking file, waiting out a full buffer: a relay drops
/// frames on purpose, never halves of them.
pub fn write_fully(w: &mut impl Write, mut frame: &[u8]) {
    while !frame.is_empty() {
        match w.write(frame) {
            Ok(n) => frame = &frame[n..],
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_micros(200))
            }
            Err(_) => return,
        }
    }
}
