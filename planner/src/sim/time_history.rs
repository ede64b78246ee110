//! Open-loop runs for `homeward simulate`: an initial condition, scripted control
//! pulses, and the time history as CSV text (the caller writes it somewhere).

use super::aero::Controls;
use super::airframe::Airframe;
use super::six_dof::{BodyState, SixDof, SixDofOptions};
use super::trim::{default_frame, glide_trim, reference_trim_state, TrimError};
use super::vec3::{Quat, Vec3};
use crate::wind::WindField;
use std::fmt::Write;
use std::str::FromStr;
use thiserror::Error;

/// Which control a pulse moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// Asymmetric deflection / aileron.
    Da,
    /// Elevator, rad.
    De,
    /// Rudder, rad.
    Dr,
}

/// `value` added to a channel for `start_s ≤ t < end_s` (the thesis's 0.1 rad input
/// between the 1st and 2nd second is `de:0.1:1:2`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlPulse {
    pub channel: Channel,
    pub value: f64,
    pub start_s: f64,
    pub end_s: f64,
}

#[derive(Debug, Error, PartialEq)]
pub enum PulseParseError {
    #[error("control pulse `{0}`: expected CHANNEL:VALUE:START_S:END_S with CHANNEL da, de or dr")]
    Shape(String),
    #[error("control pulse `{0}`: `{1}` is not a number")]
    Number(String, String),
}

impl FromStr for ControlPulse {
    type Err = PulseParseError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = s.split(':').collect();
        let [ch, v, a, b] = parts[..] else {
            return Err(PulseParseError::Shape(s.to_string()));
        };
        let channel = match ch.trim() {
            "da" => Channel::Da,
            "de" => Channel::De,
            "dr" => Channel::Dr,
            _ => return Err(PulseParseError::Shape(s.to_string())),
        };
        let num = |x: &str| {
            x.trim()
                .parse::<f64>()
                .map_err(|_| PulseParseError::Number(s.to_string(), x.to_string()))
        };
        Ok(ControlPulse {
            channel,
            value: num(v)?,
            start_s: num(a)?,
            end_s: num(b)?,
        })
    }
}

/// How the run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialCondition {
    /// The airframe's `[trim]` reference if it has one, else the eq. 2.8/2.9 glide at `alt_m`.
    Trim { alt_m: f64, heading_deg: f64 },
    /// Wings level, nose on the horizon, flying `speed_mps` along body x.
    Level {
        alt_m: f64,
        heading_deg: f64,
        speed_mps: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct SimulateRequest {
    pub initial: InitialCondition,
    pub pulses: Vec<ControlPulse>,
    pub duration_s: f64,
    pub options: SixDofOptions,
    /// Write every n-th step (1: all).
    pub every: usize,
}

/// The state the run starts from, and the trim controls to hold.
pub fn initial_state(
    airframe: &Airframe,
    ic: &InitialCondition,
) -> Result<(BodyState, Controls), TrimError> {
    match *ic {
        InitialCondition::Trim { alt_m, heading_deg } => {
            if let Some(t) = &airframe.trim {
                let mut s = reference_trim_state(airframe)?;
                let (r, p, _) = s.attitude.to_euler();
                s.attitude = Quat::from_euler(r, p, heading_deg.to_radians());
                let controls = Controls {
                    de_rad: t.de_rad,
                    ..Controls::default()
                };
                Ok((s, controls))
            } else {
                let g = glide_trim(airframe, alt_m)?;
                Ok((
                    g.state(alt_m, heading_deg.to_radians()),
                    Controls::default(),
                ))
            }
        }
        InitialCondition::Level {
            alt_m,
            heading_deg,
            speed_mps,
        } => Ok((
            BodyState {
                pos_ned_m: Vec3::new(0.0, 0.0, -alt_m),
                attitude: Quat::from_euler(0.0, 0.0, heading_deg.to_radians()),
                vel_body_mps: Vec3::new(speed_mps, 0.0, 0.0),
                rates_body_rps: Vec3::ZERO,
            },
            Controls::default(),
        )),
    }
}

/// CSV header of [`simulate_csv`].
pub const CSV_HEADER: &str = "t_s,north_m,east_m,alt_m,roll_deg,pitch_deg,yaw_deg,u_mps,v_mps,w_mps,p_dps,q_dps,r_dps,airspeed_mps,alpha_deg,beta_deg,da,de_rad,dr_rad";

/// Run the request and return the time history as CSV (header + one row per sample).
pub fn simulate_csv<W: WindField + ?Sized>(
    airframe: &Airframe,
    req: &SimulateRequest,
    wind: &W,
) -> Result<String, TrimError> {
    let (state, trim_controls) = initial_state(airframe, &req.initial)?;
    let mut sim = SixDof::new(airframe.clone(), req.options, default_frame(), state);
    let mut out = String::with_capacity(64 * 1024);
    out.push_str(CSV_HEADER);
    out.push('\n');
    let n = (req.duration_s / req.options.step_s).round() as usize;
    let every = req.every.max(1);
    for k in 0..=n {
        let mut c = trim_controls;
        for p in &req.pulses {
            if sim.t_s >= p.start_s - 1e-9 && sim.t_s < p.end_s - 1e-9 {
                match p.channel {
                    Channel::Da => c.da += p.value,
                    Channel::De => c.de_rad += p.value,
                    Channel::Dr => c.dr_rad += p.value,
                }
            }
        }
        sim.set_controls(c);
        if k % every == 0 {
            write_row(&mut out, &sim, wind);
        }
        if k < n {
            sim.step(wind);
        }
    }
    Ok(out)
}

fn write_row<W: WindField + ?Sized>(out: &mut String, sim: &SixDof, wind: &W) {
    let s = &sim.state;
    let (roll, pitch, yaw) = s.euler_deg();
    let f = sim.flow(wind);
    let (v, w, c) = (s.vel_body_mps, s.rates_body_rps, sim.controls);
    // Writing to a String cannot fail.
    let _ = writeln!(
        out,
        "{:.3},{:.3},{:.3},{:.3},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4}",
        sim.t_s,
        s.pos_ned_m.x,
        s.pos_ned_m.y,
        s.alt_m(),
        roll,
        pitch,
        yaw,
        v.x,
        v.y,
        v.z,
        w.x.to_degrees(),
        w.y.to_degrees(),
        w.z.to_degrees(),
        f.airspeed_mps,
        f.alpha_rad.to_degrees(),
        f.beta_rad.to_degrees(),
        c.da,
        c.de_rad,
        c.dr_rad
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_thesis_elevator_pulse() {
        let p: ControlPulse = "de:0.1:1:2".parse().unwrap();
        assert_eq!(
            p,
            ControlPulse {
                channel: Channel::De,
                value: 0.1,
                start_s: 1.0,
                end_s: 2.0
            }
        );
    }

    #[test]
    fn rejects_a_pulse_with_an_unknown_channel_or_a_bad_number() {
        assert!(matches!(
            "xx:0.1:1:2".parse::<ControlPulse>(),
            Err(PulseParseError::Shape(_))
        ));
        assert_eq!(
            "da:abc:1:2".parse::<ControlPulse>(),
            Err(PulseParseError::Number("da:abc:1:2".into(), "abc".into()))
        );
        assert!(matches!(
            "da:0.1:1".parse::<ControlPulse>(),
            Err(PulseParseError::Shape(_))
        ));
    }
}
