//! Ground side of the MAVLink mission and parameter protocols: send a plan whole (its
//! parameters with PARAM_SET, its target as the home, its waypoints), read each back, compare.
//!
//! Timeouts adapt to the link: the round-trip time of every answered request feeds a
//! smoothed estimate (as TCP does), the timeout is `srtt + 4·rttvar`, and the retry budget
//! grows with the loss seen so far, so a poor radio link gets patience and a good cable
//! link fails fast.

use std::time::{Duration, Instant};

use homeward_firmware::mavlink::msg::*;
use homeward_firmware::mavlink::{FrameWriter, Message, RxFrame, SYSTEM_ID};
use homeward_firmware::params::Param;
use homeward_firmware::storage::MAX_WAYPOINTS;
use homeward_wire::MissionRequest as UploadRequest;
use homeward_wire::{ParamReadBack, ParamSetting, Waypoint};
use thiserror::Error;
use tokio::sync::broadcast;

use crate::links::autopilot::Uplink;
use crate::signing::Signer;

/// Our MAVLink identity on the link: a ground control station.
pub const GCS_SYSTEM_ID: u8 = 255;
pub const GCS_COMPONENT_ID: u8 = 190;
const VEHICLE_COMPONENT_ID: u8 = 1;

const TIMEOUT_MIN: Duration = Duration::from_millis(150);
const TIMEOUT_MAX: Duration = Duration::from_millis(3000);
/// Before any measurement: the MAVLink protocol's customary 1.5 s would make a first loss
/// expensive, so start moderate and let measurements widen it.
const TIMEOUT_INITIAL: Duration = Duration::from_millis(800);
const RETRIES_MIN: u32 = 8;
const RETRIES_MAX: u32 = 20;

#[derive(Debug, Error, PartialEq)]
pub enum MissionError {
    #[error("waypoint {index}: {reason}")]
    InvalidWaypoint { index: usize, reason: String },
    #[error("a mission needs 1 to {MAX_WAYPOINTS} waypoints, got {0}")]
    BadCount(usize),
    #[error("the autopilot did not answer {what} after {retries} retries")]
    Timeout { what: String, retries: u32 },
    #[error("the autopilot refused the mission (MAV_MISSION_RESULT {0})")]
    Refused(u8),
    #[error("the read-back mission differs from the one sent: {0}")]
    Mismatch(String),
    #[error("the autopilot link is gone")]
    LinkGone,
    #[error("parameter {name}: {reason}")]
    InvalidParam { name: String, reason: String },
    #[error("target: {0}")]
    InvalidTarget(String),
    #[error("the autopilot refused the target as its home (MAV_RESULT {0})")]
    HomeRefused(u8),
}

/// Checks a position as MAVLink can carry it.
fn check_point(w: &Waypoint) -> Result<(), String> {
    if !w.lat_deg.is_finite() || !(-90.0..=90.0).contains(&w.lat_deg) {
        return Err(format!("lat_deg {} is outside -90..90", w.lat_deg));
    }
    if !w.lon_deg.is_finite() || !(-180.0..=180.0).contains(&w.lon_deg) {
        return Err(format!("lon_deg {} is outside -180..180", w.lon_deg));
    }
    if !w.alt_m.is_finite() || !(-500.0..=50_000.0).contains(&w.alt_m) {
        return Err(format!("alt_m {} is outside -500..50000", w.alt_m));
    }
    Ok(())
}

/// Checks a whole request (waypoints, target, parameters) before anything is sent.
/// Parameters are looked up by name in the firmware's table (`params::DEFS`), so one added
/// there later is accepted as soon as the firmware has it, and checked against its limits.
pub fn validate_request(req: &UploadRequest) -> Result<(), MissionError> {
    validate(&req.waypoints)?;
    if let Some(t) = &req.target {
        check_point(t).map_err(MissionError::InvalidTarget)?;
    }
    for (i, p) in req.params.iter().enumerate() {
        let bad = |reason: String| {
            Err(MissionError::InvalidParam {
                name: p.name.clone(),
                reason,
            })
        };
        let Some(id) = Param::from_name(p.name.as_bytes()).filter(|_| p.name.len() <= 16) else {
            return bad("the firmware has no parameter of that name".into());
        };
        let d = id.def();
        let v = p.value as f32;
        if !(v >= d.min && v <= d.max) {
            return bad(format!(
                "{} is outside {}..{} {}",
                p.value, d.min, d.max, d.unit
            ));
        }
        if req.params[..i].iter().any(|q| q.name == p.name) {
            return bad("given twice".into());
        }
    }
    Ok(())
}

/// The upload of a planner's plan: route, target and parameters as the API carries them.
pub fn request_for(plan: &homeward_planner::mission::VehiclePlan) -> UploadRequest {
    let wp = |lat_deg, lon_deg, alt_m| Waypoint {
        lat_deg,
        lon_deg,
        alt_m,
    };
    UploadRequest {
        waypoints: plan
            .waypoints
            .iter()
            .map(|m| wp(m.lat_deg, m.lon_deg, m.alt_m))
            .collect(),
        target: Some(wp(
            plan.target.lat_deg,
            plan.target.lon_deg,
            plan.target.alt_m,
        )),
        params: plan
            .params
            .iter()
            .map(|&(name, value)| ParamSetting {
                name: name.into(),
                value,
            })
            .collect(),
        release_alt_m: Some(plan.release_alt_m),
    }
}

/// What the vehicle holds after a plan was sent: each parameter's read-back, the target it
/// acknowledged as its home, and its mission as read back.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanReadBack {
    pub params: Vec<ParamReadBack>,
    pub target: Option<Waypoint>,
    pub mission: Vec<Waypoint>,
    /// The vehicle's CUT_ALT_M when it is below the plan's release: it would let go early.
    pub early_cut_m: Option<(f64, f64)>,
}

impl PlanReadBack {
    /// The parameters whose read-back differs from what was sent, one phrase each.
    pub fn differences(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .params
            .iter()
            .filter(|p| !p.matches)
            .map(|p| match p.read_back {
                Some(v) => format!("{} sent {}, read back {v}", p.name, p.sent),
                None => format!("{} sent {}, not read back", p.name, p.sent),
            })
            .collect();
        if let Some((cut, release)) = self.early_cut_m {
            out.push(format!(
                "the vehicle cuts down at {cut:.0} m (CUT_ALT_M), below the plan's release at {release:.0} m"
            ));
        }
        out
    }
}

/// A MAVLink param_id: the name NUL-padded to 16 bytes (names are checked to fit).
fn param_id(name: &str) -> [u8; 16] {
    let mut id = [0u8; 16];
    let n = name.len().min(16);
    id[..n].copy_from_slice(&name.as_bytes()[..n]);
    id
}

/// Checks a mission before anything is sent.
pub fn validate(waypoints: &[Waypoint]) -> Result<(), MissionError> {
    if waypoints.is_empty() || waypoints.len() > MAX_WAYPOINTS {
        return Err(MissionError::BadCount(waypoints.len()));
    }
    for (index, w) in waypoints.iter().enumerate() {
        check_point(w).map_err(|reason| MissionError::InvalidWaypoint { index, reason })?;
    }
    Ok(())
}

/// Smoothed round-trip time and loss, which set the timeout and retry budget.
#[derive(Debug, Clone)]
pub struct LinkQuality {
    srtt: Option<Duration>,
    rttvar: Duration,
    pub sent: u32,
    pub retries: u32,
}

impl Default for LinkQuality {
    fn default() -> Self {
        Self {
            srtt: None,
            rttvar: Duration::ZERO,
            sent: 0,
            retries: 0,
        }
    }
}

impl LinkQuality {
    pub fn observe_rtt(&mut self, rtt: Duration) {
        match self.srtt {
            None => {
                self.srtt = Some(rtt);
                self.rttvar = rtt / 2;
            }
            Some(s) => {
                let diff = rtt.abs_diff(s);
                self.rttvar = (self.rttvar * 3 + diff) / 4;
                self.srtt = Some((s * 7 + rtt) / 8);
            }
        }
    }

    pub fn timeout(&self) -> Duration {
        match self.srtt {
            None => TIMEOUT_INITIAL,
            Some(s) => (s + self.rttvar * 4).clamp(TIMEOUT_MIN, TIMEOUT_MAX),
        }
    }

    /// Fraction of sends that had to be repeated.
    pub fn loss(&self) -> f64 {
        if self.sent == 0 {
            0.0
        } else {
            f64::from(self.retries) / f64::from(self.sent)
        }
    }

    /// Retries allowed for one step: more on a lossy link.
    pub fn retry_budget(&self) -> u32 {
        (RETRIES_MIN + (self.loss() * 40.0).round() as u32).min(RETRIES_MAX)
    }
}

/// One mission conversation with the vehicle.
pub struct MissionClient<'a> {
    uplink: &'a Uplink,
    signer: &'a Signer,
    frames: broadcast::Receiver<RxFrame>,
    writer: FrameWriter,
    pub quality: LinkQuality,
}

impl<'a> MissionClient<'a> {
    /// Every frame of the conversation is signed: the vehicle refuses unsigned uploads.
    pub fn new(uplink: &'a Uplink, signer: &'a Signer) -> Self {
        Self {
            uplink,
            signer,
            frames: uplink.frames.subscribe(),
            writer: FrameWriter::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID),
            quality: LinkQuality::default(),
        }
    }

    async fn send<M: Message>(&mut self, m: &M) -> Result<(), MissionError> {
        let frame = self.signer.frame(&mut self.writer, m);
        self.quality.sent += 1;
        self.uplink
            .tx
            .send(frame)
            .await
            .map_err(|_| MissionError::LinkGone)
    }

    /// Waits up to the current timeout for a frame that `pick` accepts.
    async fn wait<T>(
        &mut self,
        pick: &impl Fn(&RxFrame) -> Option<T>,
    ) -> Result<Option<T>, MissionError> {
        let deadline = tokio::time::Instant::now() + self.quality.timeout();
        loop {
            match tokio::time::timeout_at(deadline, self.frames.recv()).await {
                Err(_) => return Ok(None),
                Ok(Ok(f)) if f.sysid == SYSTEM_ID => {
                    if let Some(v) = pick(&f) {
                        return Ok(Some(v));
                    }
                }
                Ok(Ok(_)) => {}
                Ok(Err(broadcast::error::RecvError::Lagged(_))) => {}
                Ok(Err(broadcast::error::RecvError::Closed)) => return Err(MissionError::LinkGone),
            }
        }
    }

    /// Sends `m` and waits for an answer, resending on timeout within the retry budget.
    async fn exchange<M: Message, T>(
        &mut self,
        m: &M,
        what: &str,
        pick: impl Fn(&RxFrame) -> Option<T>,
    ) -> Result<T, MissionError> {
        let mut retries = 0;
        loop {
            let sent_at = Instant::now();
            self.send(m).await?;
            if let Some(v) = self.wait(&pick).await? {
                // Karn's rule: only unambiguous (first-try) answers measure the round trip.
                if retries == 0 {
                    self.quality.observe_rtt(sent_at.elapsed());
                }
                return Ok(v);
            }
            retries += 1;
            self.quality.retries += 1;
            if retries > self.quality.retry_budget() {
                return Err(MissionError::Timeout {
                    what: what.into(),
                    retries: retries - 1,
                });
            }
        }
    }

    /// Uploads: COUNT, then each item the vehicle requests, until its ACK. `progress(done, of)`
    /// is called as items are taken.
    pub async fn upload(
        &mut self,
        waypoints: &[Waypoint],
        progress: &impl Fn(usize, usize),
    ) -> Result<(), MissionError> {
        validate(waypoints)?;
        let count = MissionCount {
            count: waypoints.len() as u16,
            target_system: SYSTEM_ID,
            target_component: VEHICLE_COMPONENT_ID,
            mission_type: MAV_MISSION_TYPE_MISSION,
        };
        let n = waypoints.len() as u16;
        // The vehicle drives the upload by requesting items; what it asks for next (or its
        // final ACK) answers whatever we sent last.
        let answer = |f: &RxFrame| -> Option<Result<u16, u8>> {
            if let Some(r) = f.decode::<MissionRequestInt>() {
                return Some(Ok(r.seq));
            }
            if let Some(r) = f.decode::<MissionRequest>() {
                return Some(Ok(r.seq));
            }
            f.decode::<MissionAck>().map(|a| Err(a.result))
        };
        let mut next = self.exchange(&count, "MISSION_COUNT", answer).await?;
        loop {
            match next {
                Ok(seq) if seq < n => {
                    progress(usize::from(seq), waypoints.len());
                    let item = item_for(seq, &waypoints[usize::from(seq)]);
                    // The answer to item k is the request for k+1 (or a repeat of k, or the ACK).
                    next = self
                        .exchange(&item, &format!("MISSION_ITEM_INT {seq}"), answer)
                        .await?;
                }
                Ok(seq) => {
                    return Err(MissionError::Mismatch(format!(
                        "vehicle asked for item {seq} of {n}"
                    )))
                }
                Err(MAV_MISSION_ACCEPTED) => {
                    progress(waypoints.len(), waypoints.len());
                    return Ok(());
                }
                Err(code) => return Err(MissionError::Refused(code)),
            }
        }
    }

    /// Sends a plan whole: each parameter (set, then read back on its own), the target as the
    /// home, then the waypoints (uploaded, read back, compared). Parameters go first so the
    /// mission never becomes active under the old deployment altitude. A parameter the vehicle
    /// refused is not an error here: its read-back says so (`PlanReadBack::differences`).
    pub async fn send_plan(
        &mut self,
        req: &UploadRequest,
        progress: &impl Fn(usize, usize),
    ) -> Result<PlanReadBack, MissionError> {
        let mut params = Vec::with_capacity(req.params.len());
        for p in &req.params {
            params.push(self.set_param(p).await?);
        }
        // The vehicle releases at its CUT_ALT_M whatever the plan says: one below the
        // plan's release would make the flight another than the one planned.
        let mut early_cut_m = None;
        if let Some(release) = req.release_alt_m {
            let cut = f64::from(self.read_param(Param::CutAltM.def().name).await?);
            if cut < release - 1.0 {
                early_cut_m = Some((cut, release));
            }
        }
        if let Some(t) = &req.target {
            self.set_home(t).await?;
        }
        self.upload(&req.waypoints, progress).await?;
        let mission = self.download().await?;
        compare(&req.waypoints, &mission)?;
        Ok(PlanReadBack {
            params,
            target: req.target,
            mission,
            early_cut_m,
        })
    }

    /// PARAM_REQUEST_READ by name: the value the vehicle holds.
    pub async fn read_param(&mut self, name: &str) -> Result<f32, MissionError> {
        let id = param_id(name);
        let read = ParamRequestRead {
            param_index: -1,
            target_system: SYSTEM_ID,
            target_component: VEHICLE_COMPONENT_ID,
            param_id: id,
        };
        self.exchange(&read, &format!("PARAM_REQUEST_READ {name}"), move |f| {
            f.decode::<ParamValue>()
                .filter(|v| v.param_id == id)
                .map(|v| v.param_value)
        })
        .await
    }

    /// PARAM_SET (answered by the vehicle's PARAM_VALUE echo, resent until it comes), then
    /// PARAM_REQUEST_READ: the value read back is what the vehicle holds, whether it took the
    /// write or kept its old value.
    pub async fn set_param(&mut self, s: &ParamSetting) -> Result<ParamReadBack, MissionError> {
        let id = param_id(&s.name);
        let value_of = move |f: &RxFrame| {
            f.decode::<ParamValue>()
                .filter(|v| v.param_id == id)
                .map(|v| v.param_value)
        };
        let set = ParamSet {
            param_value: s.value as f32,
            target_system: SYSTEM_ID,
            target_component: VEHICLE_COMPONENT_ID,
            param_id: id,
            param_type: MAV_PARAM_TYPE_REAL32,
        };
        self.exchange(&set, &format!("PARAM_SET {}", s.name), value_of)
            .await?;
        let back = self.read_param(&s.name).await?;
        Ok(ParamReadBack {
            name: s.name.clone(),
            sent: s.value,
            read_back: Some(f64::from(back)),
            matches: back == s.value as f32,
        })
    }

    /// MAV_CMD_DO_SET_HOME with the target's coordinates (COMMAND_LONG carries them as f32:
    /// about 0.4 m at mid latitudes), resent until acknowledged.
    pub async fn set_home(&mut self, t: &Waypoint) -> Result<(), MissionError> {
        let cmd = CommandLong {
            param: [
                0.0,
                0.0,
                0.0,
                0.0,
                t.lat_deg as f32,
                t.lon_deg as f32,
                t.alt_m as f32,
            ],
            command: MAV_CMD_DO_SET_HOME,
            target_system: SYSTEM_ID,
            target_component: VEHICLE_COMPONENT_ID,
            confirmation: 0,
        };
        let result = self
            .exchange(&cmd, "MAV_CMD_DO_SET_HOME", |f| {
                f.decode::<CommandAck>()
                    .filter(|a| a.command == MAV_CMD_DO_SET_HOME)
                    .map(|a| a.result)
            })
            .await?;
        if result == MAV_RESULT_ACCEPTED {
            Ok(())
        } else {
            Err(MissionError::HomeRefused(result))
        }
    }

    /// Downloads the vehicle's active mission.
    pub async fn download(&mut self) -> Result<Vec<Waypoint>, MissionError> {
        let list = MissionRequestList {
            target_system: SYSTEM_ID,
            target_component: VEHICLE_COMPONENT_ID,
            mission_type: MAV_MISSION_TYPE_MISSION,
        };
        let count = self
            .exchange(&list, "MISSION_REQUEST_LIST", |f| {
                f.decode::<MissionCount>().map(|c| c.count)
            })
            .await?;
        let mut items = Vec::with_capacity(usize::from(count));
        for seq in 0..count {
            let req = MissionRequestInt {
                seq,
                target_system: SYSTEM_ID,
                target_component: VEHICLE_COMPONENT_ID,
                mission_type: MAV_MISSION_TYPE_MISSION,
            };
            let item = self
                .exchange(&req, &format!("MISSION_REQUEST_INT {seq}"), |f| {
                    f.decode::<MissionItemInt>().filter(|i| i.seq == seq)
                })
                .await?;
            items.push(Waypoint {
                lat_deg: f64::from(item.x) * 1e-7,
                lon_deg: f64::from(item.y) * 1e-7,
                alt_m: f64::from(item.z),
            });
        }
        // Tell the vehicle the download is complete so it stops resending.
        self.send(&MissionAck {
            target_system: SYSTEM_ID,
            target_component: VEHICLE_COMPONENT_ID,
            result: MAV_MISSION_ACCEPTED,
            mission_type: MAV_MISSION_TYPE_MISSION,
        })
        .await?;
        Ok(items)
    }
}

fn item_for(seq: u16, w: &Waypoint) -> MissionItemInt {
    MissionItemInt {
        param: [0.0; 4],
        x: e7(w.lat_deg),
        y: e7(w.lon_deg),
        z: w.alt_m as f32,
        seq,
        command: MAV_CMD_NAV_WAYPOINT,
        target_system: SYSTEM_ID,
        target_component: VEHICLE_COMPONENT_ID,
        frame: MAV_FRAME_GLOBAL_INT,
        current: u8::from(seq == 0),
        autocontinue: 1,
        mission_type: MAV_MISSION_TYPE_MISSION,
    }
}

fn e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

/// Compares what was sent with what was read back, at the precision MAVLink carries
/// (1e-7° positions, f32 altitudes).
pub fn compare(sent: &[Waypoint], read_back: &[Waypoint]) -> Result<(), MissionError> {
    if sent.len() != read_back.len() {
        return Err(MissionError::Mismatch(format!(
            "{} items sent, {} read back",
            sent.len(),
            read_back.len()
        )));
    }
    for (i, (a, b)) in sent.iter().zip(read_back).enumerate() {
        let pos_same = e7(a.lat_deg) == e7(b.lat_deg) && e7(a.lon_deg) == e7(b.lon_deg);
        if !pos_same || (f64::from(a.alt_m as f32) - b.alt_m).abs() > 1e-3 {
            return Err(MissionError::Mismatch(format!(
                "item {i}: sent {a:?}, read back {b:?}"
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timeout_follows_the_measured_round_trip() {
        let mut q = LinkQuality::default();
        assert_eq!(q.timeout(), TIMEOUT_INITIAL);
        for _ in 0..20 {
            q.observe_rtt(Duration::from_millis(40));
        }
        assert!(
            q.timeout() <= Duration::from_millis(160),
            "{:?}",
            q.timeout()
        );
        for _ in 0..20 {
            q.observe_rtt(Duration::from_millis(900));
        }
        assert!(
            q.timeout() >= Duration::from_millis(900),
            "{:?}",
            q.timeout()
        );
    }

    #[test]
    fn a_lossy_link_gets_a_larger_retry_budget() {
        let mut q = LinkQuality {
            sent: 100,
            ..Default::default()
        };
        assert_eq!(q.retry_budget(), RETRIES_MIN);
        q.retries = 25;
        assert!(q.retry_budget() >= 17);
    }

    #[test]
    fn invalid_waypoints_are_refused_by_index_and_field() {
        let ok = Waypoint {
            lat_deg: 39.6,
            lon_deg: -104.0,
            alt_m: 1000.0,
        };
        assert_eq!(validate(&[ok]), Ok(()));
        let err = validate(&[
            ok,
            Waypoint {
                lat_deg: 91.0,
                ..ok
            },
        ])
        .unwrap_err();
        assert_eq!(err.to_string(), "waypoint 1: lat_deg 91 is outside -90..90");
        assert!(matches!(validate(&[]), Err(MissionError::BadCount(0))));
        assert!(validate(&[Waypoint {
            alt_m: f64::NAN,
            ..ok
        }])
        .is_err());
    }

    #[test]
    fn read_back_compares_at_mavlink_precision() {
        let a = [Waypoint {
            lat_deg: 39.612_345_67,
            lon_deg: -104.0,
            alt_m: 1234.5,
        }];
        let b = [Waypoint {
            lat_deg: 39.612_345_7,
            lon_deg: -104.0,
            alt_m: 1234.5,
        }];
        assert!(compare(&a, &b).is_ok());
        let c = [Waypoint {
            lat_deg: 39.612_346,
            lon_deg: -104.0,
            alt_m: 1234.5,
        }];
        assert!(compare(&a, &c).is_err());
    }

    #[test]
    fn parameters_are_checked_by_name_and_limits_before_anything_is_sent() {
        let req = |name: &str, value: f64| UploadRequest {
            waypoints: vec![Waypoint {
                lat_deg: 39.6,
                lon_deg: -104.0,
                alt_m: 1800.0,
            }],
            target: None,
            params: vec![ParamSetting {
                name: name.into(),
                value,
            }],
            release_alt_m: None,
        };
        assert_eq!(validate_request(&req("DEPLOY_ALT_M", 4000.0)), Ok(()));
        assert_eq!(
            validate_request(&req("DEPLOY_ALT", 4000.0))
                .unwrap_err()
                .to_string(),
            "parameter DEPLOY_ALT: the firmware has no parameter of that name"
        );
        assert_eq!(
            validate_request(&req("CAPTURE_M", 0.5))
                .unwrap_err()
                .to_string(),
            "parameter CAPTURE_M: 0.5 is outside 1..1000 m"
        );
        let mut twice = req("CAPTURE_M", 20.0);
        twice.params.push(twice.params[0].clone());
        assert!(validate_request(&twice).is_err());
        let mut far = req("CAPTURE_M", 20.0);
        far.target = Some(Waypoint {
            lat_deg: 95.0,
            ..far.waypoints[0]
        });
        assert_eq!(
            validate_request(&far).unwrap_err().to_string(),
            "target: lat_deg 95 is outside -90..90"
        );
    }

    #[test]
    fn a_parameter_read_back_different_is_named_with_both_values() {
        let back = PlanReadBack {
            params: vec![
                ParamReadBack {
                    name: "CAPTURE_M".into(),
                    sent: 20.0,
                    read_back: Some(20.0),
                    matches: true,
                },
                ParamReadBack {
                    name: "DEPLOY_ALT_M".into(),
                    sent: 4000.0,
                    read_back: Some(15240.0),
                    matches: false,
                },
            ],
            target: None,
            mission: Vec::new(),
            early_cut_m: Some((12_000.0, 28_000.0)),
        };
        assert_eq!(
            back.differences(),
            [
                "DEPLOY_ALT_M sent 4000, read back 15240",
                "the vehicle cuts down at 12000 m (CUT_ALT_M), below the plan's release at 28000 m"
            ]
        );
    }
}
