//! Server configuration: command-line flags and environment variables (via clap) over an
//! optional TOML file over built-in defaults.

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::Deserialize;

use crate::decode::codec::{DecodeConfig, Payloads};
use crate::links::serial::SerialSpec;
use crate::links::sources::{AprsIsSpec, ChaseSpec, TrackerSpec};
use crate::live_planning::LivePlanConfig;

/// The position sources, as flags and environment variables; each also a config-file key.
#[derive(Debug, Default, Clone, clap::Args)]
pub struct SourceArgs {
    /// Tracker source, repeatable: PATH[:BAUD] (NMEA, default baud 4800), tnc2:PATH[:BAUD] or
    /// kiss:PATH[:BAUD] (APRS TNC), kiss-tcp:HOST[:PORT] (Direwolf, port 8001),
    /// ukhas:PATH[:BAUD] or ukhas-udp:ADDR:PORT (UKHAS gateway), payload-summary:ADDR:PORT
    /// (auto_rx / horusdemodlib, port 55672). Without any source, a demo flight is generated.
    #[arg(long, env = "HOMEWARD_TRACKER", value_delimiter = ',')]
    pub tracker: Vec<TrackerSpec>,
    /// APRS-IS server, HOST[:PORT] (port 14580), filtered to the payload callsigns.
    #[arg(long, env = "HOMEWARD_APRS_IS")]
    pub aprs_is: Option<String>,
    /// Callsign to log in to APRS-IS with (receive only) [default: N0CALL].
    #[arg(long, env = "HOMEWARD_APRS_IS_LOGIN")]
    pub aprs_is_login: Option<String>,
    /// Payload callsign, repeatable: only these become fixes on APRS (and, when given, on
    /// UKHAS and payload summaries); every other packet is stored and ignored.
    #[arg(long = "callsign", env = "HOMEWARD_CALLSIGNS", value_delimiter = ',')]
    pub callsigns: Vec<String>,
    /// Chase car GPS: gpsd:HOST[:PORT] (port 2947) or an NMEA receiver PATH[:BAUD].
    #[arg(long, env = "HOMEWARD_CHASE")]
    pub chase: Option<ChaseSpec>,
    /// Field layout of a UKHAS payload's sentences after the callsign, CALL=FIELDS, e.g.
    /// LetFik2=time,lat,lon,alt,sats (repeatable) [default: told from the sentence].
    #[arg(long = "ukhas-layout", value_name = "CALL=FIELDS")]
    pub ukhas_layouts: Vec<String>,
    /// The source live planning follows [default: the first payload callsign, else tracker].
    #[arg(long, env = "HOMEWARD_PRIMARY")]
    pub primary: Option<String>,
}

/// A config-file value that may be one string or a list.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

impl OneOrMany {
    fn into_vec(self) -> Vec<String> {
        match self {
            OneOrMany::One(s) => vec![s],
            OneOrMany::Many(v) => v,
        }
    }
}

/// What a TOML config file may hold; every key is optional.
///
/// ```toml
/// tracker = "/dev/ttyUSB0:4800"          # or a list: ["kiss-tcp:localhost:8001", "ukhas-udp:0.0.0.0:7373"]
/// aprs_is = "rotate.aprs2.net:14580"
/// callsigns = ["W3EAX-10", "W3EAX-11"]
/// chase = "gpsd:localhost:2947"
/// primary = "W3EAX-11"
/// autopilot = "/dev/ttyUSB1:57600"
/// bind = "127.0.0.1:8080"
/// data_dir = "data"
/// tile_url = "https://tile.example.org/{z}/{x}/{y}.png"
/// tile_attribution = "© example"
///
/// [live_planning]   # what live predictions assume (see `LivePlanConfig`)
/// burst_alt_m = 30000.0
/// descent_rate_mps = 5.0
/// ground_alt_m = 1450.0
///
/// [ukhas_layouts]
/// LetFik2 = "time,lat,lon,alt,sats"
/// ```
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileConfig {
    pub tracker: Option<OneOrMany>,
    pub aprs_is: Option<String>,
    pub aprs_is_login: Option<String>,
    pub callsigns: Option<Vec<String>>,
    pub chase: Option<String>,
    pub ukhas_layouts: Option<BTreeMap<String, String>>,
    pub primary: Option<String>,
    pub autopilot: Option<String>,
    pub bind: Option<SocketAddr>,
    pub data_dir: Option<PathBuf>,
    pub static_dir: Option<PathBuf>,
    pub tile_url: Option<String>,
    pub tile_attribution: Option<String>,
    pub wind: Option<PathBuf>,
    pub mbtiles: Option<PathBuf>,
    pub live_planning: Option<LivePlanConfig>,
}

impl FileConfig {
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read config file {}", path.display()))?;
        toml::from_str(&text)
            .with_context(|| format!("config file {} is not valid", path.display()))
    }
}

/// The resolved configuration the server runs with.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// Tracker sources; with none (and no autopilot), the demo flight is generated.
    pub trackers: Vec<TrackerSpec>,
    pub aprs_is: Option<AprsIsSpec>,
    pub chase: Option<ChaseSpec>,
    /// Payload callsigns (also the APRS-IS filter).
    pub callsigns: Vec<String>,
    /// Which payloads become fixes and how UKHAS sentences are laid out.
    pub decode: DecodeConfig,
    /// The source live planning follows.
    pub primary: homeward_wire::Source,
    pub autopilot: Option<SerialSpec>,
    pub data_dir: PathBuf,
    pub bind: SocketAddr,
    /// None: the console embedded in the binary.
    pub static_dir: Option<PathBuf>,
    pub tile_url: Option<String>,
    pub tile_attribution: Option<String>,
    /// GFS GRIB2 dataset for predictions.
    pub wind: Option<PathBuf>,
    /// Offline tiles served at /tiles.
    pub mbtiles: Option<PathBuf>,
    /// Simulated seconds per real second of the demo flight (used when no device is given).
    pub demo_speed: f64,
    /// Least simulated time the demo vehicle waits on the pad, s (the user's time to upload).
    pub demo_pad_s: f64,
    /// What live planning assumes where the flight cannot show it.
    pub live_planning: LivePlanConfig,
}

/// The demo flight runs this many times faster than real time: a full flight in minutes.
pub const DEFAULT_DEMO_SPEED: f64 = 20.0;

pub const DEFAULT_BIND: &str = "127.0.0.1:8080";

/// The default APRS-IS login: receive-only, no callsign of one's own needed.
pub const DEFAULT_APRS_IS_LOGIN: &str = "N0CALL";

/// Flag/env values (None when not given) over the file over defaults.
/// `--primary` as the sources spell it: callsigns and our own source words are matched
/// without regard to case (APRS callsigns are case-insensitive; `w3eax-11` is `W3EAX-11`).
fn primary_spelling(given: &str, callsigns: &[String]) -> String {
    callsigns
        .iter()
        .map(String::as_str)
        .chain(["tracker", "autopilot", "chase"])
        .find(|c| c.eq_ignore_ascii_case(given))
        .unwrap_or(given)
        .to_string()
}

#[allow(clippy::too_many_arguments)]
pub fn resolve(
    file: FileConfig,
    sources: SourceArgs,
    autopilot: Option<SerialSpec>,
    data_dir: Option<PathBuf>,
    bind: Option<SocketAddr>,
    static_dir: Option<PathBuf>,
    tile_url: Option<String>,
) -> anyhow::Result<ServeConfig> {
    let parse = |s: Option<String>, key: &str| -> anyhow::Result<Option<SerialSpec>> {
        s.map(|s| {
            s.parse()
                .with_context(|| format!("config key {key} = {s:?}"))
        })
        .transpose()
    };
    let trackers = if sources.tracker.is_empty() {
        file.tracker
            .map(OneOrMany::into_vec)
            .unwrap_or_default()
            .iter()
            .map(|s| {
                s.parse::<TrackerSpec>()
                    .with_context(|| format!("config key tracker = {s:?}"))
            })
            .collect::<anyhow::Result<Vec<_>>>()?
    } else {
        sources.tracker
    };
    let callsigns = if sources.callsigns.is_empty() {
        file.callsigns.unwrap_or_default()
    } else {
        sources.callsigns
    };
    let login = sources
        .aprs_is_login
        .or(file.aprs_is_login)
        .unwrap_or_else(|| DEFAULT_APRS_IS_LOGIN.into());
    let aprs_is = sources
        .aprs_is
        .or(file.aprs_is)
        .map(|a| AprsIsSpec::new(&a, &login).with_context(|| format!("aprs_is = {a:?}")))
        .transpose()?;
    let chase = match sources.chase {
        Some(c) => Some(c),
        None => file
            .chase
            .map(|c| {
                c.parse()
                    .with_context(|| format!("config key chase = {c:?}"))
            })
            .transpose()?,
    };
    let mut ukhas_layouts = BTreeMap::new();
    let pairs = file.ukhas_layouts.unwrap_or_default().into_iter().chain(
        sources
            .ukhas_layouts
            .iter()
            .map(|kv| match kv.split_once('=') {
                Some((k, v)) => Ok((k.to_string(), v.to_string())),
                None => Err(anyhow::anyhow!("--ukhas-layout {kv:?} is not CALL=FIELDS")),
            })
            .collect::<anyhow::Result<Vec<_>>>()?,
    );
    for (call, fields) in pairs {
        let layout = fields
            .parse()
            .map_err(|e: String| anyhow::anyhow!("UKHAS layout of {call}: {e}"))?;
        ukhas_layouts.insert(call, layout);
    }
    let hears_others = aprs_is.is_some() || trackers.iter().any(TrackerSpec::is_aprs);
    anyhow::ensure!(
        !hears_others || !callsigns.is_empty(),
        "an APRS source hears every station around: name the payloads with --callsign (config key callsigns)"
    );
    let primary = sources
        .primary
        .or(file.primary)
        .or_else(|| callsigns.first().cloned())
        .map_or(Ok(homeward_wire::Source::Tracker), |p| {
            primary_spelling(&p, &callsigns)
                .parse()
                .with_context(|| format!("primary source {p:?}"))
        })?;
    Ok(ServeConfig {
        trackers,
        aprs_is,
        chase,
        decode: DecodeConfig {
            payloads: if callsigns.is_empty() {
                Payloads::all()
            } else {
                Payloads::only(&callsigns)
            },
            ukhas_layouts,
        },
        callsigns,
        primary,
        autopilot: autopilot.or(parse(file.autopilot, "autopilot")?),
        data_dir: data_dir
            .or(file.data_dir)
            .unwrap_or_else(|| PathBuf::from("data")),
        bind: match bind.or(file.bind) {
            Some(b) => b,
            None => DEFAULT_BIND.parse()?,
        },
        static_dir: static_dir.or(file.static_dir),
        tile_url: tile_url.or(file.tile_url),
        tile_attribution: file.tile_attribution,
        wind: file.wind,
        mbtiles: file.mbtiles,
        demo_speed: DEFAULT_DEMO_SPEED,
        demo_pad_s: crate::demo::PAD_S,
        live_planning: {
            let lp = file.live_planning.unwrap_or_default();
            lp.validate()?;
            lp
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The configuration a file gives with no flags.
    fn from_file(file: FileConfig) -> anyhow::Result<ServeConfig> {
        resolve(file, SourceArgs::default(), None, None, None, None, None)
    }

    #[test]
    fn flags_override_the_file_which_overrides_defaults() {
        let file: FileConfig =
            toml::from_str("tracker = \"/dev/ttyS1:9600\"\nbind = \"0.0.0.0:9000\"").unwrap();
        let cfg = resolve(
            file,
            SourceArgs::default(),
            None,
            None,
            Some("127.0.0.1:1".parse().unwrap()),
            None,
            None,
        )
        .unwrap();
        assert_eq!(
            cfg.trackers,
            [TrackerSpec::Nmea("/dev/ttyS1:9600".parse().unwrap())]
        );
        assert_eq!(cfg.bind.port(), 1);
        assert_eq!(cfg.data_dir, PathBuf::from("data"));
    }

    #[test]
    fn an_unknown_key_is_refused_by_name() {
        let err = toml::from_str::<FileConfig>("trackr = \"x\"")
            .unwrap_err()
            .to_string();
        assert!(err.contains("trackr"), "{err}");
    }

    /// The file alone, no flags.
    #[test]
    fn live_planning_assumptions_come_from_the_file() {
        let file: FileConfig = toml::from_str(
            "[live_planning]\nburst_alt_m = 27000.0\ndescent_rate_mps = 4.5\nground_alt_m = 1450.0",
        )
        .unwrap();
        let cfg = from_file(file).unwrap();
        let lp = &cfg.live_planning;
        assert_eq!(lp.burst_alt_m, 27_000.0);
        assert_eq!(lp.descent_rate_mps, Some(4.5));
        assert_eq!(lp.ground_alt_m, Some(1450.0));
        let err = toml::from_str::<FileConfig>("[live_planning]\nburst_alt = 1.0")
            .unwrap_err()
            .to_string();
        assert!(err.contains("burst_alt"), "{err}");
        let file: FileConfig = toml::from_str("[live_planning]\ndescent_rate_mps = -4.0").unwrap();
        let err = from_file(file).unwrap_err();
        assert!(err.to_string().contains("descent_rate_mps"), "{err}");
    }

    #[test]
    fn a_bad_device_in_the_file_names_the_key() {
        let file: FileConfig = toml::from_str("autopilot = \"/dev/x:abc\"").unwrap();
        let err = from_file(file).unwrap_err();
        assert!(format!("{err:#}").contains("autopilot"), "{err:#}");
    }

    #[test]
    fn an_aprs_source_needs_payload_callsigns_and_the_first_is_primary() {
        let file: FileConfig = toml::from_str("tracker = [\"kiss-tcp:localhost\"]").unwrap();
        let err = from_file(file).unwrap_err();
        assert!(format!("{err:#}").contains("--callsign"), "{err:#}");
        let file: FileConfig = toml::from_str(
            "tracker = [\"kiss-tcp:localhost\", \"ukhas-udp:127.0.0.1:7373\"]\ncallsigns = [\"W3EAX-11\", \"W3EAX-10\"]\n[ukhas_layouts]\nLetFik2 = \"time,lat,lon,alt\"",
        )
        .unwrap();
        let cfg = from_file(file).unwrap();
        assert_eq!(cfg.trackers.len(), 2);
        assert_eq!(cfg.primary.as_str(), "W3EAX-11");
        // The primary is found whatever its case, as a callsign is.
        let file: FileConfig = toml::from_str(
            "tracker = [\"kiss-tcp:localhost\"]\ncallsigns = [\"W3EAX-11\", \"W3EAX-10\"]\nprimary = \"w3eax-10\"",
        )
        .unwrap();
        assert_eq!(from_file(file).unwrap().primary.as_str(), "W3EAX-10");
        let file: FileConfig = toml::from_str("primary = \"Tracker\"").unwrap();
        assert_eq!(
            from_file(file).unwrap().primary,
            homeward_wire::Source::Tracker
        );
        assert!(cfg.decode.payloads.contains("w3eax-10"));
        assert!(!cfg.decode.payloads.contains("N0CALL"));
        assert!(cfg.decode.ukhas_layouts.contains_key("LetFik2"));
    }
}
