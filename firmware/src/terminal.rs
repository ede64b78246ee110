//! Terminal guidance on the target leg (GUIDE_MODE 1), in a flat metre frame about the
//! target (north, east), flown on the wind, airspeed and sink estimates of `air`:
//! - HOMING, PATTERN: a racetrack upwind of the target, legs along the wind, sized from the
//!   turn radius (airspeed / TURN_DPS): height to spare is lost where the wind can only
//!   carry the vehicle toward the target, not away from it. Each lap's legs are resized as it
//!   starts so that whole laps use up the spare: the pattern is left with little to lose, and
//!   the approach stays short (a long downwind leg is where a stronger wind lower down
//!   cannot be made up);
//! - APPROACH: once the height left matches the shortest approach (a leg downwind past the
//!   target, a half turn, 30 s into the wind), fly down that leg to the turn point, placed
//!   anew every other fix so that the whole approach uses exactly the height left; from here
//!   on the course loop runs LOOP_GAIN_X faster, so that the leg and the half turn end where
//!   they were planned;
//! - FINAL: into the wind, steering the predicted touchdown point (position + ground
//!   velocity × time to the ground) onto the target, not the bearing; height to spare is
//!   flown off in S-turns across the final course, before the straight run in.
//!
//! Approach and final plan on the mean wind over the rest of the descent: the wind now less
//! the shear (its change with height, measured by the wind fit in the pattern's turns) over
//! half the height left.
//!
//! The output is a ground course for the course loop. Each fix costs one atan2, a square
//! root or two and a few divisions (soft-float on the AVR): no other trigonometry.

use crate::mathf::{atan2, sqrt};
use crate::params::{Param, Params};
use core::f32::consts::PI;

/// A horizontal vector, (north, east).
pub type V2 = (f32, f32);

fn add(a: V2, b: V2) -> V2 {
    (a.0 + b.0, a.1 + b.1)
}
fn sub(a: V2, b: V2) -> V2 {
    (a.0 - b.0, a.1 - b.1)
}
fn scale(a: V2, k: f32) -> V2 {
    (a.0 * k, a.1 * k)
}
fn dot(a: V2, b: V2) -> f32 {
    a.0 * b.0 + a.1 * b.1
}
fn norm(a: V2) -> f32 {
    sqrt(dot(a, a))
}
/// 90° clockwise: to the right when looking along `a`.
fn right(a: V2) -> V2 {
    (-a.1, a.0)
}

/// Below this the wind has no usable direction: the final course keeps the last one.
const CALM_MPS: f32 = 0.5;
/// Shortest final leg into the wind, s: the pattern is left early enough to fly it.
const FINAL_S: f32 = 30.0;
/// The last seconds of the final are flown straight at the target: the course loop is too
/// slow (≈ 8 s to halve a course error at the default gains) to end an S-turn there.
const END_S: f32 = 12.0;
/// Height to spare is planned off by a gate this fraction of END_S before the target: all of
/// END_S would leave the run in no margin for the turn back onto the course, none would
/// spread the spare over the run in, where it cannot be flown off (it ends long).
const END_GATE_X: f32 = 0.5;
/// Sink in the half turn to final as a multiple of the straight-flight sink (the thesis
/// parafoil at full servo travel banks ~12°; its sink grows as 1 + 3.1 tan² bank).
const TURN_SINK_X: f32 = 1.15;
/// The course loop (proportional, saturating at STEER_MAX) takes this much longer over a half
/// turn than the full-rate turn: its tail is slower.
const HALF_TURN_X: f32 = 1.4;
/// Pattern turns are flown this much wider than the tightest turn (the course loop lags).
const PATTERN_RADIUS_X: f32 = 1.5;
/// The approach's downwind leg runs this many turn radii beside the final course: the half
/// turn onto final, flown by the course loop, ends about this far across (2 at the full
/// rate throughout; the loop's slower tail widens it).
const LEG_OFFSET_X: f32 = 2.4;
/// From the approach on, the course loop runs at this multiple of STEER_KP: the downwind
/// leg and the half turn end where they were planned, and the run in holds its line (at
/// STEER_KP alone a course error halves in about 8 s).
const LOOP_GAIN_X: f32 = 1.5;
/// The racetrack's legs, in pattern radii: their usual length, and the longest a lap sized
/// to use up the height to spare may have (a lap of legs 0 is a circle).
const LAP_LEGS_X: f32 = 2.0;
const LAP_LEGS_MAX_X: f32 = 4.0;
/// The approach is planned to reach the final with this fraction of its time to spare:
/// spare height is flown off in S-turns, missing height cannot be made up, so sink and wind
/// errors of this size leave the vehicle long-then-corrected instead of short.
const SPARE_FRAC: f32 = 0.09;
/// S-turns stay within this fraction of the along-course distance left (and within a turn
/// radius) of the final course, so that the last straight run to the target is a small
/// correction, not a turn.
const WEAVE_FRAC: f32 = 0.4;

/// Where in the terminal guidance the vehicle is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    Homing,
    Pattern,
    Approach,
    Final,
}

impl Stage {
    /// The stage from its HEARTBEAT code (custom_mode bits 8–15: 1 HOMING … 4 FINAL LEG; 0
    /// is no terminal guidance).
    pub fn from_code(code: u8) -> Option<Stage> {
        use Stage::*;
        [Homing, Pattern, Approach, Final]
            .get(usize::from(code).wrapping_sub(1))
            .copied()
    }

    /// Its HEARTBEAT code (see `from_code`).
    pub fn code(stage: Option<Stage>) -> u8 {
        stage.map_or(0, |s| s as u8 + 1)
    }

    pub fn name(self) -> &'static str {
        match self {
            Stage::Homing => "HOMING",
            Stage::Pattern => "PATTERN",
            Stage::Approach => "APPROACH",
            Stage::Final => "FINAL LEG",
        }
    }
}

/// What the terminal law knows of the air at this fix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirNow {
    /// Wind toward (north, east), m/s.
    pub wind: V2,
    /// Ground velocity (north, east) of the last fix under canopy, m/s.
    pub ground: V2,
    pub airspeed_mps: f32,
    pub sink_mps: f32,
    /// The wind's change with height (north, east), 1/s (see `AirData::shear`).
    pub shear: V2,
}

impl AirNow {
    /// The mean wind over the rest of a descent from `h_m` above the target: the wind here
    /// less the shear over half that height (winds weaken toward the ground, or turn).
    fn wind_below(&self, h_m: f32) -> V2 {
        sub(self.wind, scale(self.shear, 0.5 * h_m.max(0.0)))
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Terminal {
    pub stage: Stage,
    /// Downwind unit vector: follows the wind estimate until the approach starts (north
    /// while the air seems calm).
    axis: V2,
    /// Along-wind distance downwind of the target where the half turn to final starts, m.
    turn_at_m: f32,
    /// Side (±1 along right(axis)) the S-turns on final are heading to.
    weave: f32,
    /// The half turn to final is done (the vehicle heads upwind): from then on every turn
    /// goes the short way, so that an S-turn reversal is not flown as a 240° loop.
    settled: bool,
    /// The racetrack's leg length in pattern radii: each lap is sized, as the vehicle turns
    /// onto its upwind leg, so that whole laps use up the height to spare.
    legs_x: f32,
    /// The vehicle is on the upwind half of the racetrack (a lap starts when it gets there).
    upwind_half: bool,
}

impl Default for Terminal {
    fn default() -> Self {
        Self::new()
    }
}

impl Terminal {
    pub const fn new() -> Self {
        Terminal {
            stage: Stage::Homing,
            axis: (1.0, 0.0),
            turn_at_m: 0.0,
            weave: 1.0,
            settled: false,
            legs_x: LAP_LEGS_X,
            upwind_half: false,
        }
    }

    /// The ground course (degrees) for a fix at `p` (north, east of the target, m), `h_m`
    /// above the target, on the current plan (`plan` revises it after the step).
    #[inline(never)]
    pub fn step(&mut self, p: V2, h_m: f32, air: &AirNow, par: &Params) -> f32 {
        let va = air.airspeed_mps.max(1.0);
        let (u, n, dir, r) = self.frame(va, par);
        let rp = PATTERN_RADIUS_X * r;
        let x = dot(p, u);
        let off = dot(p, n) + LEG_OFFSET_X * r * dir;
        if self.stage == Stage::Approach && x >= self.turn_at_m {
            self.stage = Stage::Final;
            self.weave = -dir;
        }
        let want = match self.stage {
            Stage::Homing | Stage::Pattern => {
                // Racetrack: its downwind end's centre r + rp upwind of the target, legs 2rp.
                let c1 = add(
                    scale(u, -(r + rp)),
                    scale(n, -dir * (LEG_OFFSET_X * r - rp)),
                );
                let mut v = (0.0, 0.0);
                let track = Racetrack {
                    c1,
                    u,
                    len: self.legs_x * rp,
                    rp,
                    dir,
                };
                let d = track.steer(p, &mut v);
                if self.stage == Stage::Homing && d < 2.0 * rp {
                    self.stage = Stage::Pattern;
                }
                v
            }
            // Down the approach leg, turned toward it in proportion to the offset.
            Stage::Approach => sub(u, scale(n, (off / r).clamp(-1.5, 1.5))),
            Stage::Final => {
                let mut v = (0.0, 0.0);
                self.final_ground_velocity(&p, h_m, air, r, &mut v);
                v
            }
        };
        atan2(want.1, want.0) * (180.0 / PI)
    }

    /// The way to turn onto the course when far off it: +1 right, −1 left, 0 the short way.
    /// On final it is the SPIRAL_DIR side the half turn to final was planned on.
    pub fn turn(&self, par: &Params) -> f32 {
        if self.stage != Stage::Final || self.settled {
            0.0
        } else if par.get(Param::SpiralDir) < 0.0 {
            -1.0
        } else {
            1.0
        }
    }

    /// Downwind unit vector, its right normal, the turn side (+1 right) and the turn radius.
    #[inline(always)]
    fn frame(&self, va: f32, par: &Params) -> (V2, V2, f32, f32) {
        let dir = if par.get(Param::SpiralDir) < 0.0 {
            -1.0
        } else {
            1.0
        };
        let r = va / (par.get(Param::TurnDps) * (PI / 180.0));
        (self.axis, right(self.axis), dir, r)
    }

    /// Revises the plan after a step (the AVR runs it in the main-loop pass after the servo
    /// is set): the wind axis while in the pattern, when to leave it, where to turn to final.
    /// The downwind leg of the approach runs LEG_OFFSET_X·r to the left of the final course (a
    /// right half turn from downwind ends that far to the right; mirrored for left turns), on
    /// the racetrack's downwind leg.
    #[inline(never)]
    pub fn plan(&mut self, p: V2, h_m: f32, air: &AirNow, par: &Params) {
        let w = air.wind_below(h_m);
        if self.stage >= Stage::Final {
            self.settled |= dot(sub(air.ground, w), self.axis) < 0.0;
            return;
        }
        if self.stage < Stage::Approach {
            let wind_mps = norm(w);
            if wind_mps > CALM_MPS {
                self.axis = scale(w, 1.0 / wind_mps);
            }
        }
        let va = air.airspeed_mps.max(1.0);
        let (u, n, dir, r) = self.frame(va, par);
        let off = dot(p, n) + LEG_OFFSET_X * r * dir;
        let omega = va / r;
        self.replan(
            dot(p, u),
            off * dir,
            h_m,
            va,
            air.sink_mps.max(0.1),
            w,
            omega,
        );
    }

    /// Where the half turn to final starts (`turn_at_m`, along the wind from the target) so
    /// that the approach from along-wind position `x` uses exactly the height left: the
    /// downwind leg at airspeed + wind, the half turn (TURN_SINK_X), the final at the upwind
    /// progress; linear in the turn point. In the pattern, leave on its downwind leg
    /// (`side` < 0) when one more lap would leave too little, or anywhere once it is too
    /// little already.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn replan(&mut self, x: f32, side: f32, h_m: f32, va: f32, s: f32, w: V2, omega: f32) {
        let u = self.axis;
        let half_turn_s = HALF_TURN_X * PI / omega;
        let w_along = dot(w, u);
        // Upwind progress on final; too slow to plan with below 1 m/s.
        let v_final = upwind_progress(va, w_along, dot(w, right(u))).max(1.0);
        let (iv_down, iv_final) = (1.0 / (va + w_along).max(1.0), 1.0 / v_final);
        let turn_min_m = v_final * FINAL_S - w_along * half_turn_s;
        let t_left_s = (1.0 - SPARE_FRAC) * h_m / s - TURN_SINK_X * half_turn_s;
        let k = 1.0 / (iv_down + iv_final);
        let turn_m = (t_left_s + x * iv_down - w_along * half_turn_s * iv_final) * k;
        if self.stage < Stage::Approach {
            // A lap's time: legs and turns at airspeed, stretched by the wind (a leg down and
            // back takes va²/(va² − w²) as long as in calm air).
            let w2 = dot(w, w).min(0.8 * va * va);
            let unit_s = PATTERN_RADIUS_X / omega * (va * va / (va * va - w2));
            let lap_s = |legs_x: f32| (2.0 * legs_x + 2.0 * PI) * unit_s;
            // Flight time beyond the shortest approach, were the vehicle to leave now.
            let spare_s = (turn_m - turn_min_m) / k;
            let rp = PATTERN_RADIUS_X * va / omega;
            let upwind_half = side > rp;
            // The exit: the end of the downwind leg, a quarter turn before the lap starts.
            let quarter_s = 0.5 * PI * unit_s;
            if self.stage == Stage::Pattern && upwind_half && !self.upwind_half {
                // A lap starts: as many whole laps as the spare needs, this one sized to an
                // equal share of it (at least a circle).
                let to_use_s = spare_s + quarter_s;
                let laps = (to_use_s / lap_s(LAP_LEGS_MAX_X) + 0.999).max(1.0) as u8;
                let share = to_use_s / f32::from(laps);
                self.legs_x = (0.5 * (share / unit_s) - PI).clamp(0.0, LAP_LEGS_MAX_X);
            }
            self.upwind_half = upwind_half;
            // Leave at the exit when another lap would use too much, or anywhere once there
            // is no spare left.
            let at_exit = !upwind_half && x >= -(va / omega + rp);
            if (at_exit && spare_s < 0.5 * lap_s(0.0)) || spare_s < 0.0 {
                self.stage = Stage::Approach;
            }
        }
        self.turn_at_m = turn_m.max(0.5 * turn_min_m);
    }

    /// The ground velocity that puts the touchdown point on the target: the air velocity
    /// that gets there flying straight for the time left, `−p / t_go − W`; with height to
    /// spare (that air velocity slower than the airspeed) its along-wind part is kept and the
    /// rest of the airspeed goes across, the side swapped each time the vehicle is `r`/2 off
    /// the final course (S-turns).
    /// Inlined into `step`, its only caller: out of line, LLVM passes `p` as two floats and
    /// the arguments overflow the 18 argument registers onto the stack, which the AVR back end
    /// misreads on the ATmega2560 (see firmware/README.md).
    #[inline(always)]
    fn final_ground_velocity(&mut self, p: &V2, h_m: f32, air: &AirNow, r: f32, out: &mut V2) {
        let p = *p;
        let (s, va, w) = (
            air.sink_mps.max(0.1),
            air.airspeed_mps.max(1.0),
            air.wind_below(h_m),
        );
        let t_go = h_m.max(2.0) / s;
        let a = sub(scale(p, -1.0 / t_go), w);
        let q2 = dot(a, a);
        let air_v = if q2 >= va * va || t_go < END_S {
            scale(a, va / sqrt(q2))
        } else {
            let u = self.axis;
            let n = right(u);
            // Spare height is flown off before the straight run in (END_S), not spread over
            // it: the along-wind air speed that reaches a gate END_GATE_X·END_S of full-speed
            // flight before the target with that much time left.
            let w_along = dot(w, u);
            let v_full = upwind_progress(va, w_along, dot(w, n));
            let t_gate = END_GATE_X * END_S;
            let gate_m = dot(p, u) - v_full * t_gate;
            let a_along = dot(a, u);
            let along = if a_along < 0.0 {
                (-gate_m / (t_go - t_gate) - w_along).max(a_along).min(0.0)
            } else {
                a_along
            };
            let across = sqrt((va * va - along * along).max(0.0));
            if self.weave * dot(p, n) > (WEAVE_FRAC * dot(p, u).abs()).min(r) {
                self.weave = -self.weave;
            }
            add(scale(u, along), scale(n, self.weave * across))
        };
        *out = add(air_v, w);
    }

    /// The course loop's gain as a multiple of STEER_KP (see LOOP_GAIN_X).
    pub fn loop_gain_x(&self) -> f32 {
        if self.stage >= Stage::Approach {
            LOOP_GAIN_X
        } else {
            1.0
        }
    }

    /// The downwind unit vector the approach is planned on.
    pub fn axis(&self) -> V2 {
        self.axis
    }
}

/// Ground speed into a wind of `w_along` (downwind) and `w_cross` at airspeed `va`,
/// crabbing against the cross wind (negative when the wind is the faster).
#[inline(never)]
fn upwind_progress(va: f32, w_along: f32, w_cross: f32) -> f32 {
    sqrt((va * va - w_cross * w_cross).max(0.0)) - w_along
}

/// A racetrack: the segment from `c1` upwind (−`u`) by `len`, at distance `rp`, circled
/// clockwise for `dir` +1.
struct Racetrack {
    c1: V2,
    u: V2,
    len: f32,
    rp: f32,
    dir: f32,
}

impl Racetrack {
    /// Its vector field at `p`: sets `want` to the wanted ground direction (the tangent,
    /// turned toward the track in proportion to the distance off it) and returns the
    /// distance from the segment. (12 bytes of arguments, all in registers: see
    /// firmware/README.md on arguments passed on the stack and the ATmega2560.)
    #[inline(never)]
    fn steer(&self, p: V2, want: &mut V2) -> f32 {
        let t = (-dot(sub(p, self.c1), self.u)).max(0.0).min(self.len);
        let c = sub(self.c1, scale(self.u, t));
        let rv = sub(p, c);
        let d = norm(rv);
        let rh = if d > 1e-3 {
            scale(rv, 1.0 / d)
        } else {
            right(self.u)
        };
        let tangent = (-self.dir * rh.1, self.dir * rh.0);
        let k = ((d - self.rp) / self.rp).clamp(-1.5, 1.5);
        *want = sub(tangent, scale(rh, k));
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn air(wind: V2) -> AirNow {
        AirNow {
            wind,
            ground: (0.0, 0.0),
            airspeed_mps: 10.0,
            sink_mps: 3.0,
            shear: (0.0, 0.0),
        }
    }

    #[test]
    fn high_over_the_target_it_flies_the_pattern_upwind() {
        let p = Params::defaults();
        let mut t = Terminal::new();
        // Wind toward the east: upwind is west, the pattern lies there.
        t.plan((0.0, 300.0), 1500.0, &air((0.0, 4.0)), &p);
        let course = t.step((0.0, 300.0), 1500.0, &air((0.0, 4.0)), &p);
        assert_eq!(t.stage, Stage::Homing);
        let c = (course + 360.0) % 360.0;
        assert!(c > 180.0 && c < 360.0, "heads west-ish: {c}");
        t.step((0.0, -60.0), 1490.0, &air((0.0, 4.0)), &p);
        assert_eq!(t.stage, Stage::Pattern);
    }

    #[test]
    fn a_lap_is_sized_to_the_height_to_spare_as_it_starts() {
        let p = Params::defaults();
        let a = air((0.0, 4.0));
        // Wind toward the east; the racetrack lies west (upwind) of the target, its
        // downwind leg on the approach line LEG_OFFSET_X·r north (left of the wind: a right-hand
        // pattern), the upwind leg two pattern radii south of that.
        let r = a.airspeed_mps / (p.get(Param::TurnDps) * (PI / 180.0));
        let rp = PATTERN_RADIUS_X * r;
        let leg = LEG_OFFSET_X * r;
        let (exit_leg, upwind_leg) = ((leg, -400.0), (leg - 2.0 * rp, -400.0));
        let lap_legs = |h_m: f32| {
            let mut t = Terminal::new();
            t.stage = Stage::Pattern;
            t.plan(exit_leg, h_m, &a, &p);
            t.plan(upwind_leg, h_m, &a, &p);
            (t.stage, t.legs_x)
        };
        // Much height: whole laps of equal share, none longer than the longest.
        let (stage, high) = lap_legs(2500.0);
        assert_eq!(stage, Stage::Pattern);
        assert!((0.0..=LAP_LEGS_MAX_X).contains(&high), "{high}");
        // Heights a lap's worth apart give laps of other lengths, not the usual one.
        let (_, lower) = lap_legs(2200.0);
        assert!((lower - high).abs() > 0.1, "{high} {lower}");
        // Too little for another lap: leave at the downwind end of the exit leg.
        let mut t = Terminal::new();
        t.stage = Stage::Pattern;
        t.plan((leg, -(r + rp) + 1.0), 300.0, &a, &p);
        assert_eq!(t.stage, Stage::Approach);
    }

    #[test]
    fn low_with_no_height_to_spare_it_approaches_and_ends_into_the_wind() {
        let p = Params::defaults();
        let mut t = Terminal::new();
        t.plan((0.0, -100.0), 150.0, &air((0.0, 4.0)), &p);
        assert_eq!(t.stage, Stage::Approach);
        // Downwind of the target near the ground: final, flying west (into the wind).
        let course = t.step((50.0, 350.0), 40.0, &air((0.0, 4.0)), &p);
        assert_eq!(t.stage, Stage::Final);
        assert_eq!(t.turn(&p), 1.0);
        let c = (course + 360.0) % 360.0;
        assert!(c > 225.0 && c < 315.0, "{c}");
    }
}
