//! The vocabularies of the API as enums: where a fix came from, the autopilot's phase, a
//! job's kind and state, a planned region's kind. Serde spells each exactly as the
//! strings that travelled before (`"tracker"`, `"PRELAUNCH"`, `"mission_upload"`, ...), so
//! the JSON is unchanged; code compares variants instead of strings.

use std::fmt;
use std::str::FromStr;

use homeward_firmware::phase::Phase as FirmwarePhase;
use serde::{Deserialize, Serialize};

/// A word that is not one of a vocabulary's, with the words it could have been.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownWord {
    /// What was being named (`source`, `job kind`, ...).
    pub what: &'static str,
    pub word: String,
    pub expected: &'static [&'static str],
}

impl fmt::Display for UnknownWord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {:?} is not one of {}",
            self.what,
            self.word,
            self.expected.join(", ")
        )
    }
}

impl std::error::Error for UnknownWord {}

/// An enum of unit variants spelled as words: `as_str`, `ALL`, `Display` and `FromStr` from
/// one table, so the spelling is written once (serde's `rename_all` agrees, checked by test).
macro_rules! words {
    ($(#[$meta:meta])* $name:ident, $what:literal { $($(#[$vmeta:meta])* $variant:ident = $word:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        #[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
        #[serde(rename_all = "snake_case")]
        pub enum $name {
            $($(#[$vmeta])* $variant),+
        }

        impl $name {
            pub const ALL: &'static [$name] = &[$($name::$variant),+];
            const WORDS: &'static [&'static str] = &[$($word),+];

            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $word),+
                }
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl FromStr for $name {
            type Err = UnknownWord;

            fn from_str(s: &str) -> Result<Self, UnknownWord> {
                $name::ALL
                    .iter()
                    .copied()
                    .find(|v| v.as_str() == s)
                    .ok_or_else(|| UnknownWord {
                        what: $what,
                        word: s.into(),
                        expected: $name::WORDS,
                    })
            }
        }
    };
}

/// Where a fix came from: a link's own position source, or one of the payloads a shared
/// link hears (APRS, UKHAS, payload summaries), each its own track.
///
/// On the wire a plain string: `"tracker"` (the tracker's NMEA GPS), `"autopilot"`
/// (MAVLink), `"chase"` (the chase car's GPS), or else the payload's name as heard: an APRS
/// callsign with its SSID (`"W3EAX-11"`), a UKHAS payload ID (`"LetFik2"`), a radiosonde
/// serial. A name is 1 to 64 characters, none of them whitespace or control characters.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum Source {
    Tracker,
    Autopilot,
    Chase,
    /// A payload by its name as heard (never one of the words above).
    Payload(String),
}

impl Source {
    /// The link's own sources, in the order consoles list them.
    pub const OWN: &'static [Source] = &[Source::Tracker, Source::Autopilot, Source::Chase];
    const WORDS: &'static [&'static str] = &[
        "tracker",
        "autopilot",
        "chase",
        "a payload's name (1-64 characters, no spaces)",
    ];
    /// Longest payload name kept.
    pub const MAX_NAME_CHARS: usize = 64;

    pub fn as_str(&self) -> &str {
        match self {
            Source::Tracker => "tracker",
            Source::Autopilot => "autopilot",
            Source::Chase => "chase",
            Source::Payload(name) => name,
        }
    }

    /// A payload heard by `name`, when the name can travel as a source (see the type) and
    /// is not one of the words of the link's own sources.
    pub fn payload(name: &str) -> Option<Source> {
        name.parse().ok().filter(Source::is_payload)
    }

    /// True for a payload's track, false for the tracker, autopilot and chase car.
    pub fn is_payload(&self) -> bool {
        matches!(self, Source::Payload(_))
    }
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Source {
    type Err = UnknownWord;

    fn from_str(s: &str) -> Result<Self, UnknownWord> {
        if let Some(own) = Source::OWN.iter().find(|v| v.as_str() == s) {
            return Ok(own.clone());
        }
        let fits = !s.is_empty()
            && s.chars().count() <= Source::MAX_NAME_CHARS
            && !s.chars().any(|c| c.is_whitespace() || c.is_control());
        if fits {
            Ok(Source::Payload(s.into()))
        } else {
            Err(UnknownWord {
                what: "source",
                word: s.into(),
                expected: Source::WORDS,
            })
        }
    }
}

impl From<Source> for String {
    fn from(s: Source) -> String {
        match s {
            Source::Payload(name) => name,
            own => own.as_str().into(),
        }
    }
}

impl TryFrom<String> for Source {
    type Error = UnknownWord;

    fn try_from(s: String) -> Result<Self, UnknownWord> {
        s.parse()
    }
}

#[cfg(feature = "openapi")]
impl utoipa::PartialSchema for Source {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        utoipa::openapi::ObjectBuilder::new()
            .schema_type(utoipa::openapi::schema::Type::String)
            .min_length(Some(1))
            .max_length(Some(Source::MAX_NAME_CHARS))
            .description(Some(
                "`tracker`, `autopilot`, `chase`, or a payload's name as heard (APRS callsign \
                 with SSID, UKHAS payload ID, radiosonde serial)",
            ))
            .examples(["tracker", "W3EAX-11"])
            .into()
    }
}

#[cfg(feature = "openapi")]
impl utoipa::ToSchema for Source {}

words! {
    /// What a background job does.
    JobKind, "job kind" {
        /// A 6-DOF time history.
        Simulate = "simulate",
        /// A Monte Carlo ensemble of closed-loop descents.
        Montecarlo = "montecarlo",
        MissionUpload = "mission_upload",
        /// Every launch time of a window planned on the forecast.
        Window = "window",
    }
}

words! {
    /// Where a background job is.
    JobState, "job state" { Running = "running", Done = "done", Failed = "failed", Cancelled = "cancelled" }
}

impl JobState {
    /// True once the job will report nothing more.
    pub fn is_finished(self) -> bool {
        self != JobState::Running
    }
}

words! {
    /// A planned region: where the payload can land, or a corridor it must pass through.
    RegionKind, "region kind" { Landing = "landing", Corridor = "corridor" }
}

/// The autopilot's flight phase as its heartbeat reports it, named as the firmware names it
/// (`PRELAUNCH`, `ASCENT`, ..., `LANDED`); a mode number the firmware does not define is
/// kept as `UNKNOWN(n)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum Phase {
    Known(FirmwarePhase),
    Unknown(u32),
}

impl Phase {
    pub const PRELAUNCH: Phase = Phase::Known(FirmwarePhase::Prelaunch);

    /// The phase of a heartbeat's custom mode.
    /// From HEARTBEAT's custom_mode: the phase is its low byte (the next holds the terminal
    /// guidance stage).
    pub fn from_custom_mode(mode: u32) -> Phase {
        u8::try_from(mode & 0xFF)
            .ok()
            .and_then(FirmwarePhase::from_u8)
            .filter(|_| mode >> 16 == 0)
            .map_or(Phase::Unknown(mode), Phase::Known)
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Phase::Known(p) => f.write_str(p.name()),
            Phase::Unknown(mode) => write!(f, "UNKNOWN({mode})"),
        }
    }
}

impl FromStr for Phase {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        if let Some(p) = (0..=u8::MAX)
            .map_while(FirmwarePhase::from_u8)
            .find(|p| p.name() == s)
        {
            return Ok(Phase::Known(p));
        }
        s.strip_prefix("UNKNOWN(")
            .and_then(|rest| rest.strip_suffix(')'))
            .and_then(|n| n.parse().ok())
            .map(Phase::Unknown)
            .ok_or_else(|| format!("phase {s:?} is not a flight phase"))
    }
}

impl From<Phase> for String {
    fn from(p: Phase) -> String {
        p.to_string()
    }
}

impl TryFrom<String> for Phase {
    type Error = String;

    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn json<T: Serialize>(v: T) -> String {
        serde_json::to_value(v)
            .unwrap()
            .as_str()
            .unwrap()
            .to_string()
    }

    #[test]
    fn serde_spells_every_word_as_the_table_does() {
        for v in Source::OWN {
            assert_eq!(json(v), v.as_str());
        }
        for v in JobKind::ALL {
            assert_eq!(json(v), v.as_str());
        }
        for v in JobState::ALL {
            assert_eq!(json(v), v.as_str());
        }
        for v in RegionKind::ALL {
            assert_eq!(json(v), v.as_str());
        }
    }

    #[test]
    fn an_unknown_word_names_the_ones_expected() {
        let e = "radio".parse::<JobKind>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "job kind \"radio\" is not one of simulate, montecarlo, mission_upload, window"
        );
        let e = "two words".parse::<Source>().unwrap_err();
        assert!(
            e.to_string().starts_with(
                "source \"two words\" is not one of tracker, autopilot, chase, a payload's name"
            ),
            "{e}"
        );
    }

    #[test]
    fn sources_travel_as_their_words_or_the_payload_name_heard() {
        for (word, source) in [
            ("tracker", Source::Tracker),
            ("autopilot", Source::Autopilot),
            ("chase", Source::Chase),
            ("W3EAX-11", Source::Payload("W3EAX-11".into())),
            ("LetFik2", Source::Payload("LetFik2".into())),
        ] {
            assert_eq!(json(source.clone()), word);
            let back: Source = serde_json::from_value(serde_json::json!(word)).unwrap();
            assert_eq!(back, source);
        }
        assert_eq!(Source::payload(""), None);
        assert_eq!(Source::payload("chase"), None);
        assert_eq!(Source::payload(&"X".repeat(65)), None);
        assert!(serde_json::from_value::<Source>(serde_json::json!("a\nb")).is_err());
    }

    #[test]
    fn phases_travel_as_the_firmware_names_them() {
        assert_eq!(json(Phase::from_custom_mode(0)), "PRELAUNCH");
        assert_eq!(json(Phase::from_custom_mode(3)), "FREE_FALL");
        assert_eq!(json(Phase::from_custom_mode(77)), "UNKNOWN(77)");
        // The terminal stage in the next byte leaves the phase as it is.
        assert_eq!(json(Phase::from_custom_mode(5 | 2 << 8)), "CONTROL");
        for s in ["LANDED", "UNKNOWN(77)"] {
            let p: Phase = serde_json::from_value(serde_json::json!(s)).unwrap();
            assert_eq!(p.to_string(), s);
        }
        assert!(serde_json::from_value::<Phase>(serde_json::json!("FLYING")).is_err());
    }
}
