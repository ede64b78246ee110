//! The tunable parameter table: one place for every gain, limit and altitude, with units and
//! limits. The MAVLink PARAM_* protocol, the EEPROM image and the planner's simulator all use it.
//! Defaults come from the thesis (App. F `head_P`, `roll_max`, `roll_Integrator_max`; App. B
//! altitudes; B.1 capture radius 50 ft) unless the comment says otherwise.
//!
//! The position in the table is the MAVLink param_index and the EEPROM slot: new parameters
//! go at the end, so stored values of older firmware keep their meaning.

use thiserror::Error;

macro_rules! param_table {
    ($( $(#[$doc:meta])* $id:ident = $name:literal, $default:expr, $min:expr, $max:expr, $unit:literal; )+) => {
        /// A parameter, by position in the table (the MAVLink param_index).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(u8)]
        pub enum Param { $( $(#[$doc])* $id, )+ }

        /// Definitions in index order.
        pub const DEFS: &[ParamDef] = &[ $( ParamDef {
            name: $name,
            default: $default,
            min: $min,
            max: $max,
            #[cfg(not(target_arch = "avr"))]
            unit: $unit,
        }, )+ ];

        const ALL: &[Param] = &[ $( Param::$id, )+ ];
    };
}

param_table! {
    /// Steering degrees per degree of heading error (App. F head_P; the ground tests chose 0.3).
    SteerKp = "STEER_KP", 0.35, 0.0, 2.0, "deg/deg";
    /// Integral gain (App. F head_I = 0: the thesis kept the integral very small).
    SteerKi = "STEER_KI", 0.0, 0.0, 0.5, "1/s";
    /// Integrator clamp (App. F roll_Integrator_max).
    SteerIMax = "STEER_IMAX", 10.0, 0.0, 45.0, "deg";
    /// Steering output limit (App. F roll_max / roll_min).
    SteerMax = "STEER_MAX", 25.0, 1.0, 45.0, "deg";
    /// Servo pulse at zero steering.
    ServoTrim = "SERVO_TRIM", 1500.0, 1000.0, 2000.0, "us";
    /// Servo travel from trim at full steering.
    ServoThrow = "SERVO_THROW", 500.0, 0.0, 500.0, "us";
    /// 1 reverses the servo (App. F REVERSE_ROLL).
    ServoRev = "SERVO_REV", 0.0, 0.0, 1.0, "bool";
    ServoMin = "SERVO_MIN", 1000.0, 800.0, 1500.0, "us";
    ServoMax = "SERVO_MAX", 2000.0, 1500.0, 2200.0, "us";
    /// Spiral / safe-turn direction: +1 right, −1 left.
    SpiralDir = "SPIRAL_DIR", 1.0, -1.0, 1.0, "sign";
    /// Gentle turn held while the GPS is faulty (ours: a slow circle drifts less than a straight line).
    SafeSteer = "SAFE_STEER", 5.0, 0.0, 45.0, "deg";
    /// Capture radius of waypoints and of the target (B.1: 50 ft).
    CaptureM = "CAPTURE_M", 15.24, 1.0, 1000.0, "m";
    /// Auto cut-down altitude, GPS (App. B: release about 100 000 ft).
    CutAltM = "CUT_ALT_M", 30480.0, 500.0, 40000.0, "m";
    /// Parafoil deployment altitude D-Alt (App. B sample profile: equal point near 50 000 ft).
    DeployAltM = "DEPLOY_ALT_M", 15240.0, 100.0, 30000.0, "m";
    /// Time from the deploy relay to steering: the canopy opens and the drogue settles (ours).
    DeploySettleS = "DEPLOY_SETTLE_S", 5.0, 0.0, 60.0, "s";
    /// Final approach height above the home (target ground) altitude (App. B C: 1000 ft).
    FinalAglM = "FINAL_AGL_M", 304.8, 0.0, 3000.0, "m";
    /// Climb above the launch altitude that means the balloon has left (ours).
    LaunchClimbM = "LAUNCH_CLIMB_M", 50.0, 5.0, 1000.0, "m";
    /// Sink rate that, held for BURST_S, means burst or release (ours).
    BurstVzMps = "BURST_VZ", 5.0, 1.0, 100.0, "m/s";
    BurstS = "BURST_S", 5.0, 1.0, 60.0, "s";
    /// Sink rate below which, held for LAND_S near the ground, we have landed (ours).
    LandVzMps = "LAND_VZ", 0.5, 0.1, 5.0, "m/s";
    LandS = "LAND_S", 10.0, 2.0, 120.0, "s";
    /// How long a relay stays energised (hot wire / deploy release) (ours).
    RelayS = "RELAY_S", 8.0, 1.0, 60.0, "s";
    /// A fix older than this is stale: hold the safe command (ours).
    GpsStaleS = "GPS_STALE_S", 3.0, 1.0, 30.0, "s";
    /// Identical altitude this long while moving means a frozen receiver (EM-406A: ~23.7 km).
    GpsFrozenS = "GPS_FROZEN_S", 10.0, 2.0, 120.0, "s";
    GpsAltMinM = "GPS_ALT_MIN", -500.0, -1000.0, 0.0, "m";
    GpsAltMaxM = "GPS_ALT_MAX", 45000.0, 10000.0, 60000.0, "m";
    /// Altitude change rate no payload can reach: a jump beyond it is a bad fix (ours).
    GpsVzMaxMps = "GPS_VZ_MAX", 300.0, 20.0, 1000.0, "m/s";
    /// Below this ground speed the GPS course means nothing: steer neutral (ours).
    MinGsMps = "MIN_GS", 1.0, 0.0, 10.0, "m/s";
    /// GPS serial speed, applied at boot: 4800 (Garmin GPS 18, thesis §5.4) or 9600.
    GpsBaud = "GPS_BAUD", 4800.0, 4800.0, 9600.0, "baud";
    /// Prior horizontal airspeed in straight flight at sea level, until the wind fit measures
    /// it: what the fit measures, so SINK_MPS × fitted / prior is the sink (the thesis
    /// parafoil's trim, eq. 2.8: 12.74 m/s along a 18.4° glide path, 12.09 horizontal).
    AirspeedMps = "AIRSPEED_MPS", 12.1, 1.0, 40.0, "m/s";
    /// Memory of the wind fit: fixes this old weigh e⁻¹ (the wind changes with height).
    WindTauS = "WIND_TAU_S", 120.0, 5.0, 600.0, "s";
    /// Guidance on the target leg: 0 = the thesis (seek, then spiral over the target and below
    /// FINAL_AGL_M), 1 = terminal guidance (upwind pattern, approach, final into the wind).
    GuideMode = "GUIDE_MODE", 1.0, 0.0, 1.0, "mode";
    /// Sink rate in straight flight (terminal guidance's time to the ground; the thesis
    /// parafoil: glide ratio 3).
    SinkMps = "SINK_MPS", 4.0, 0.3, 20.0, "m/s";
    /// Turn rate at STEER_MAX: the pattern's and the final turn's radius is airspeed / rate
    /// (the thesis parafoil at the simulator's full servo travel, 15 % deflection).
    TurnDps = "TURN_DPS", 9.0, 1.0, 90.0, "deg/s";
}

/// Number of parameters.
pub const COUNT: usize = DEFS.len();

/// Name, default, limits and unit of one parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamDef {
    /// MAVLink param_id (≤ 16 ASCII bytes).
    pub name: &'static str,
    pub default: f32,
    pub min: f32,
    pub max: f32,
    /// For the README and the ground only: the AVR build leaves it out (its static data
    /// lives in SRAM).
    #[cfg(not(target_arch = "avr"))]
    pub unit: &'static str,
}

/// Why a parameter write was refused (the value stays as it was).
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum ParamError {
    #[error("no parameter with that name or index")]
    Unknown,
    #[error("value {value} outside [{min}, {max}]")]
    OutOfRange { value: f32, min: f32, max: f32 },
}

impl Param {
    pub fn from_index(i: usize) -> Option<Param> {
        ALL.get(i).copied()
    }

    /// Looks a parameter up by its MAVLink id (NUL-padded or not).
    pub fn from_name(id: &[u8]) -> Option<Param> {
        let n = id.iter().position(|&c| c == 0).unwrap_or(id.len());
        let id = &id[..n];
        DEFS.iter()
            .position(|d| d.name.as_bytes() == id)
            .and_then(Param::from_index)
    }

    pub fn def(self) -> &'static ParamDef {
        &DEFS[self as usize]
    }
}

/// Current values of all parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    values: [f32; COUNT],
}

impl Default for Params {
    fn default() -> Self {
        Self::defaults()
    }
}

impl Params {
    /// The GPS baud rate to configure: 9600 if GPS_BAUD is nearer 9600, else 4800.
    pub fn gps_baud(&self) -> u32 {
        if self.get(Param::GpsBaud) >= 7200.0 {
            9600
        } else {
            4800
        }
    }

    pub fn defaults() -> Self {
        let mut values = [0.0; COUNT];
        for (v, d) in values.iter_mut().zip(DEFS) {
            *v = d.default;
        }
        Params { values }
    }

    pub fn get(&self, p: Param) -> f32 {
        self.values[p as usize]
    }

    /// Sets a value inside its limits; NaN and out-of-range values are refused, not clamped,
    /// so a ground station sees its write fail instead of a silently different value.
    pub fn set(&mut self, p: Param, value: f32) -> Result<(), ParamError> {
        let d = p.def();
        if !(value >= d.min && value <= d.max) {
            return Err(ParamError::OutOfRange {
                value,
                min: d.min,
                max: d.max,
            });
        }
        self.values[p as usize] = value;
        Ok(())
    }

    pub fn values(&self) -> &[f32; COUNT] {
        &self.values
    }

    /// Loads stored values, keeping the default for any that is out of its limits.
    pub fn from_values(values: &[f32; COUNT]) -> Self {
        let mut p = Params::defaults();
        for (i, &v) in values.iter().enumerate() {
            if let Some(id) = Param::from_index(i) {
                let _ = p.set(id, v);
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_thesis_gains_and_inside_their_own_limits() {
        let p = Params::defaults();
        assert_eq!(p.get(Param::SteerKp), 0.35);
        assert_eq!(p.get(Param::SteerMax), 25.0);
        assert_eq!(p.get(Param::SteerIMax), 10.0);
        assert!((p.get(Param::CaptureM) - 50.0 * 0.3048).abs() < 1e-4);
        for d in DEFS {
            assert!(d.min <= d.default && d.default <= d.max, "{}", d.name);
        }
    }

    #[test]
    fn names_fit_mavlink_param_ids_and_are_unique() {
        for (i, d) in DEFS.iter().enumerate() {
            assert!(d.name.len() <= 16 && d.name.is_ascii(), "{}", d.name);
            assert_eq!(
                Param::from_name(d.name.as_bytes()).map(|p| p as usize),
                Some(i)
            );
        }
    }

    #[test]
    fn finds_a_parameter_by_nul_padded_name() {
        let mut id = [0u8; 16];
        id[..8].copy_from_slice(b"STEER_KP");
        assert_eq!(Param::from_name(&id), Some(Param::SteerKp));
        assert_eq!(Param::from_name(b"NOPE"), None);
    }

    #[test]
    fn gps_baud_snaps_to_the_two_supported_rates() {
        let mut p = Params::defaults();
        assert_eq!(p.gps_baud(), 4800);
        p.set(Param::GpsBaud, 9600.0).unwrap();
        assert_eq!(p.gps_baud(), 9600);
        p.set(Param::GpsBaud, 5000.0).unwrap();
        assert_eq!(p.gps_baud(), 4800);
    }

    #[test]
    fn refuses_out_of_range_and_nan_values_and_keeps_the_old_one() {
        let mut p = Params::defaults();
        assert!(p.set(Param::SteerKp, 5.0).is_err());
        assert!(p.set(Param::SteerKp, f32::NAN).is_err());
        assert_eq!(p.get(Param::SteerKp), 0.35);
        assert_eq!(p.set(Param::SteerKp, 0.3), Ok(()));
        assert_eq!(p.get(Param::SteerKp), 0.3);
    }
}
