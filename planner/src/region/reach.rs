//! Forward, backward and corridor regions at every stage boundary, nominal and robust
//! (thesis 3.3–3.4 steps 1–5, in 3D with the wind direction varying with altitude).
//!
//! Forward (step 1): the points reachable at boundary k from the start — the start,
//! shifted by the wind drift `D_k = Σ w_j·T_j`, grown by `R_k = Σ V_j·T_j`.
//! Backward (step 2): the points from which the target is still reachable — the target
//! shifted back by the drift still to come, grown by the airspeed still to come.
//! Corridor (steps 3–4): their intersection. Robust (step 5): each region intersected
//! over every scenario of the uncertainty set; the robust corridor is then eroded by the
//! safety margin. Invariants: robust ⊆ nominal, corridor ⊆ forward ∩ backward.

use super::convex::{directions, Convex, DIRECTIONS};
use super::stages::DescentStage;
use super::uncertainty::{AirCase, Uncertainty};

/// Regions at every stage boundary (index 0 is the start altitude, the last is the target's).
#[derive(Debug, Clone)]
pub struct RegionSet {
    pub forward: Vec<Convex>,
    pub backward: Vec<Convex>,
    pub corridor: Vec<Convex>,
}

/// Nominal and robust regions of one planning problem, in the local frame of the start.
#[derive(Debug, Clone)]
pub struct Regions {
    /// Altitude of each boundary, m.
    pub boundary_alts_m: Vec<f64>,
    pub nominal: RegionSet,
    pub robust: RegionSet,
    /// Nominal wind drift from the start to each boundary, local metres.
    pub drift_m: Vec<(f64, f64)>,
    /// Nominal airspeed reach from the start to each boundary, m.
    pub reach_m: Vec<f64>,
    /// Nominal time from the start to each boundary, s.
    pub time_s: Vec<f64>,
    pub scenario_count: usize,
}

impl Regions {
    /// Landing region: the forward region at the last boundary.
    pub fn landing(&self, robust: bool) -> &Convex {
        let set = if robust { &self.robust } else { &self.nominal };
        set.forward.last().unwrap_or(&set.forward[0])
    }
}

/// Cumulative drift and reach of one air case at every boundary.
struct Cumulative {
    drift: Vec<(f64, f64)>,
    reach: Vec<f64>,
}

fn cumulative(stages: &[DescentStage], case: &AirCase) -> Cumulative {
    let mut drift = Vec::with_capacity(stages.len() + 1);
    let mut reach = Vec::with_capacity(stages.len() + 1);
    let (mut dx, mut dy, mut r) = (0.0, 0.0, 0.0);
    drift.push((dx, dy));
    reach.push(r);
    for s in stages {
        let w = case.apply(s.wind);
        dx += w.east_mps * s.duration_s;
        dy += w.north_mps * s.duration_s;
        r += (s.airspeed_mps + case.airspeed_delta_mps).max(0.0) * s.duration_s;
        drift.push((dx, dy));
        reach.push(r);
    }
    Cumulative { drift, reach }
}

/// Support values of a disk.
fn disk_support(cx: f64, cy: f64, r: f64) -> [f64; DIRECTIONS] {
    let mut h = [0.0; DIRECTIONS];
    for (hi, (c, s)) in h.iter_mut().zip(directions()) {
        *hi = cx * c + cy * s + r;
    }
    h
}

/// Computes all regions for a start point `start` and a target `target` (local metres).
pub fn regions(
    stages: &[DescentStage],
    start: (f64, f64),
    target: (f64, f64),
    uncertainty: &Uncertainty,
) -> Regions {
    let n = stages.len();
    let cases = uncertainty.air_cases();
    let offsets = uncertainty.start_offsets();
    let dirs = directions();
    // min over start offsets of o·u in each direction: the start-error part of the
    // robust forward region (the same for every air case).
    let mut offset_min = [f64::INFINITY; DIRECTIONS];
    for (i, (c, s)) in dirs.iter().enumerate() {
        for &(ox, oy) in &offsets {
            offset_min[i] = offset_min[i].min(ox * c + oy * s);
        }
    }
    let cums: Vec<Cumulative> = cases.iter().map(|c| cumulative(stages, c)).collect();
    let nominal = &cums[0];

    let mut nom = RegionSet {
        forward: Vec::with_capacity(n + 1),
        backward: Vec::with_capacity(n + 1),
        corridor: Vec::with_capacity(n + 1),
    };
    let mut rob = RegionSet {
        forward: Vec::with_capacity(n + 1),
        backward: Vec::with_capacity(n + 1),
        corridor: Vec::with_capacity(n + 1),
    };
    for k in 0..=n {
        // Nominal.
        let (dx, dy) = nominal.drift[k];
        let f = Convex::from_support(disk_support(start.0 + dx, start.1 + dy, nominal.reach[k]));
        let (tx, ty) = nominal.drift[n];
        let b = Convex::from_support(disk_support(
            target.0 - (tx - dx),
            target.1 - (ty - dy),
            nominal.reach[n] - nominal.reach[k],
        ));
        let c = f.intersection(&b);
        // Robust: minimum support over all scenarios.
        let mut hf = [f64::INFINITY; DIRECTIONS];
        let mut hb = [f64::INFINITY; DIRECTIONS];
        for cum in &cums {
            let (dx, dy) = cum.drift[k];
            let (ex, ey) = cum.drift[n];
            let (bx, by) = (target.0 - (ex - dx), target.1 - (ey - dy));
            let (rf, rb) = (cum.reach[k], cum.reach[n] - cum.reach[k]);
            for (i, (cs, sn)) in dirs.iter().enumerate() {
                let f_i = (start.0 + dx) * cs + (start.1 + dy) * sn + rf + offset_min[i];
                let b_i = bx * cs + by * sn + rb;
                hf[i] = hf[i].min(f_i);
                hb[i] = hb[i].min(b_i);
            }
        }
        let mut rf = Convex::from_support(hf);
        rf.tighten();
        let mut rb = Convex::from_support(hb);
        rb.tighten();
        let rc = rf.intersection(&rb).eroded(uncertainty.margin_m);
        nom.forward.push(f);
        nom.backward.push(b);
        nom.corridor.push(c);
        rob.forward.push(rf);
        rob.backward.push(rb);
        rob.corridor.push(rc);
    }
    let mut boundary_alts_m: Vec<f64> = stages.iter().map(|s| s.top_alt_m).collect();
    boundary_alts_m.push(stages.last().map_or(0.0, |s| s.bottom_alt_m));
    let mut time_s = vec![0.0];
    for s in stages {
        time_s.push(time_s.last().copied().unwrap_or(0.0) + s.duration_s);
    }
    Regions {
        boundary_alts_m,
        nominal: nom,
        robust: rob,
        drift_m: nominal.drift.clone(),
        reach_m: nominal.reach.clone(),
        time_s,
        scenario_count: cases.len() * offsets.len(),
    }
}
