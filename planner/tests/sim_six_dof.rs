//! The 6-DOF model's checks (issue 4, item 4) and the Navion validation.

use homeward_planner::atmosphere::{density_clamped_kg_m3, G0_MPS2};
use homeward_planner::sim::airframe::AeroModel;
use homeward_planner::sim::trim::{default_frame, reference_trim_state};
use homeward_planner::sim::vec3::{Quat, Vec3};
use homeward_planner::sim::{glide_trim, Airframe, BodyState, Controls, SixDof, SixDofOptions};
use homeward_planner::wind::{ConstantWind, Wind};

const CALM: ConstantWind = ConstantWind(Wind {
    east_mps: 0.0,
    north_mps: 0.0,
});

fn parafoil_at(state: BodyState) -> SixDof {
    SixDof::new(
        Airframe::thesis_parafoil(),
        SixDofOptions::default(),
        default_frame(),
        state,
    )
}

fn run_for(sim: &mut SixDof, seconds: f64) {
    let n = (seconds / sim.options.step_s).round() as usize;
    for _ in 0..n {
        sim.step(&CALM);
    }
}

/// Velocity in NED, m/s.
fn ned_velocity(s: &BodyState) -> Vec3 {
    s.attitude.rotate(s.vel_body_mps)
}

#[test]
fn steady_glide_settles_on_the_trim_speed_and_glide_angle_of_eq_2_8_and_2_9() {
    let af = Airframe::thesis_parafoil();
    let trim0 = glide_trim(&af, 1500.0).unwrap();
    // Start off-trim: 20 % fast and 5° nose-up, and let the glide settle.
    let mut start = trim0.state(1500.0, 0.0);
    start.vel_body_mps = start.vel_body_mps * 1.2;
    start.attitude = Quat::from_euler(0.0, trim0.pitch_rad() + 5f64.to_radians(), 0.0);
    let mut sim = parafoil_at(start);
    run_for(&mut sim, 60.0);

    let trim = glide_trim(&af, sim.state.alt_m()).unwrap();
    let v = ned_velocity(&sim.state);
    let airspeed = v.norm();
    let glide_angle = v.z.atan2((v.x * v.x + v.y * v.y).sqrt());
    println!(
        "alt {:.0} m: V {airspeed:.3} vs {:.3} m/s, γ {:.3}° vs {:.3}°",
        sim.state.alt_m(),
        trim.airspeed_mps,
        glide_angle.to_degrees(),
        trim.gamma_rad.to_degrees()
    );
    assert!((airspeed / trim.airspeed_mps - 1.0).abs() < 0.02);
    assert!((glide_angle / trim.gamma_rad - 1.0).abs() < 0.02);
}

/// Steady turn rate (rad/s, + = right) and bank (deg) after 40 s at deflection `da`,
/// from the rotation of the ground-velocity vector over the last 10 s.
fn steady_turn(da: f64) -> (f64, f64) {
    let af = Airframe::thesis_parafoil();
    let trim = glide_trim(&af, 1000.0).unwrap();
    let mut sim = parafoil_at(trim.state(1000.0, 0.0));
    sim.set_controls(Controls {
        da,
        ..Controls::default()
    });
    run_for(&mut sim, 40.0);
    let track = |s: &BodyState| {
        let v = ned_velocity(s);
        v.y.atan2(v.x)
    };
    let mut turned = 0.0;
    let mut last = track(&sim.state);
    for _ in 0..(10.0 / sim.options.step_s) as usize {
        sim.step(&CALM);
        let now = track(&sim.state);
        turned += (now - last + 3.0 * std::f64::consts::PI) % (2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        last = now;
    }
    (turned / 10.0, sim.state.euler_deg().0)
}

#[test]
fn small_asymmetric_deflections_turn_in_proportion_and_to_the_deflected_side() {
    let (r1, bank1) = steady_turn(0.05);
    let (r2, _) = steady_turn(0.1);
    let (rl, bankl) = steady_turn(-0.1);
    println!("turn rates {r1:.4} {r2:.4} {rl:.4} rad/s, banks {bank1:.1} {bankl:.1}°");
    assert!(
        r1 > 0.0 && bank1 > 0.0,
        "right deflection turns and banks right"
    );
    assert!(
        (r2 / r1 / 2.0 - 1.0).abs() < 0.1,
        "linear in the deflection"
    );
    assert!(
        (rl + r2).abs() < 1e-3 * r2,
        "left and right are mirror images"
    );
}

#[test]
fn small_deflections_turn_at_the_rate_of_the_eq_2_11_moment_balance() {
    // Eq. 2.11: Cn_da·δa = |Cn_r|·b·r/2V, so r = 2V·Cn_da·δa / (b·|Cn_r|) at the trim α.
    let af = Airframe::thesis_parafoil();
    let trim = glide_trim(&af, 1000.0).unwrap();
    let AeroModel::Tables(t) = &af.aero else {
        panic!("the thesis parafoil is tabulated");
    };
    let a = trim.alpha_rad.to_degrees();
    let i = t.alpha_deg.partition_point(|&x| x <= a) - 1;
    let f = (a - t.alpha_deg[i]) / (t.alpha_deg[i + 1] - t.alpha_deg[i]);
    let cn_r = t.Cn_r[i] + f * (t.Cn_r[i + 1] - t.Cn_r[i]);
    let da = 0.1;
    let balance = 2.0 * trim.airspeed_mps * t.Cn_da * da / (af.geometry.span_m * cn_r.abs());
    let (rate, _) = steady_turn(da);
    println!("turn rate {rate:.4} rad/s, eq. 2.11 balance {balance:.4} rad/s");
    assert!((rate / balance - 1.0).abs() < 0.2);
}

#[test]
fn a_small_deflection_turn_is_steady_at_the_3_km_deployment_altitude() {
    let af = Airframe::thesis_parafoil();
    let trim = glide_trim(&af, 3000.0).unwrap();
    let mut sim = parafoil_at(trim.state(3000.0, 0.0));
    sim.set_controls(Controls {
        da: 0.1,
        ..Controls::default()
    });
    run_for(&mut sim, 60.0);
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for _ in 0..(60.0 / sim.options.step_s) as usize {
        sim.step(&CALM);
        let bank = sim.state.euler_deg().0;
        lo = lo.min(bank);
        hi = hi.max(bank);
    }
    println!("bank {lo:.2}…{hi:.2}°");
    assert!(lo > 0.0 && hi - lo < 2.0, "no lateral oscillation");
}

/// The thesis's 0.6 rad/s at 50 % deflection comes from its moment balance (eq. 2.11),
/// which this file's Cn_da is built from. The full model turns faster: past ~22 %
/// deflection the pitch damping Cm_q·q̂ of the banked turn lowers α, and the canopy
/// drops into a steep spiral dive (see `Cn_da` in thesis-parafoil.toml).
#[test]
fn half_asymmetric_deflection_spirals_faster_than_the_thesis_0_6_rad_per_s() {
    let (rate, bank_deg) = steady_turn(0.5);
    println!("turn rate {rate:.3} rad/s, bank {bank_deg:.1}°");
    assert!(rate > 0.6, "turn rate {rate}");
    assert!(
        bank_deg > 30.0,
        "a spiral, not a flat turn: bank {bank_deg}"
    );
}

#[test]
fn quaternion_stays_unit_through_an_hour_of_tumbling_and_angular_momentum_is_kept() {
    // Torque-free (aerodynamics off) tumble about all three axes of the parafoil,
    // whose Ixz couples roll and yaw: the inertial angular momentum must not drift.
    let af = Airframe::thesis_parafoil();
    let m = af.mass.clone();
    let start = BodyState {
        pos_ned_m: Vec3::new(0.0, 0.0, -3000.0),
        attitude: Quat::from_euler(0.1, 0.2, 0.3),
        vel_body_mps: Vec3::ZERO,
        rates_body_rps: Vec3::new(0.3, -0.2, 0.5),
    };
    let momentum = |s: &BodyState| {
        let w = s.rates_body_rps;
        s.attitude.rotate(Vec3::new(
            m.ixx_kg_m2 * w.x - m.ixz_kg_m2 * w.z,
            m.iyy_kg_m2 * w.y,
            m.izz_kg_m2 * w.z - m.ixz_kg_m2 * w.x,
        ))
    };
    let h0 = momentum(&start);
    let options = SixDofOptions {
        aerodynamics: false,
        ..SixDofOptions::default()
    };
    let mut sim = SixDof::new(af, options, default_frame(), start);
    run_for(&mut sim, 3600.0);
    let norm_err = (sim.state.attitude.norm() - 1.0).abs();
    let h_err = (momentum(&sim.state) - h0).norm() / h0.norm();
    println!("after 1 h: |q|−1 = {norm_err:e}, |ΔH|/|H| = {h_err:e}");
    assert!(norm_err < 1e-9);
    assert!(h_err < 1e-6);
}

#[test]
fn quaternion_stays_unit_through_a_descent_from_30_km() {
    let af = Airframe::thesis_parafoil();
    let trim = glide_trim(&af, 30_000.0).unwrap();
    let mut sim = parafoil_at(trim.state(30_000.0, 0.3));
    sim.set_controls(Controls {
        da: 0.1,
        ..Controls::default()
    });
    while sim.state.alt_m() > 0.0 {
        sim.step(&CALM);
    }
    let err = (sim.state.attitude.norm() - 1.0).abs();
    println!("landed after {:.0} s, |q|−1 = {err:e}", sim.t_s);
    assert!(err < 1e-9);
}

#[test]
fn constant_spin_about_a_principal_axis_follows_the_analytic_rotation() {
    let af = Airframe::navion(); // Ixz = 0: y is a principal axis
    let q_rps = 0.2;
    let start = BodyState {
        pos_ned_m: Vec3::new(0.0, 0.0, -5000.0),
        attitude: Quat::IDENTITY,
        vel_body_mps: Vec3::ZERO,
        rates_body_rps: Vec3::new(0.0, q_rps, 0.0),
    };
    let options = SixDofOptions {
        aerodynamics: false,
        ..SixDofOptions::default()
    };
    let mut sim = SixDof::new(af, options, default_frame(), start);
    run_for(&mut sim, 3600.0);
    let half = 0.5 * q_rps * sim.t_s;
    let q = sim.state.attitude;
    let expected = Quat {
        w: half.cos(),
        x: 0.0,
        y: half.sin(),
        z: 0.0,
    };
    let err = (q.w - expected.w).abs().max((q.y - expected.y).abs());
    println!("spin error after 1 h: {err:e}");
    assert!(err < 1e-8);
}

#[test]
fn without_aerodynamics_a_tumbling_body_falls_like_the_analytic_solution() {
    let start = BodyState {
        pos_ned_m: Vec3::new(0.0, 0.0, -3000.0),
        attitude: Quat::from_euler(0.2, -0.1, 1.0),
        vel_body_mps: Vec3::new(10.0, 0.0, 0.0),
        rates_body_rps: Vec3::new(0.3, 0.0, 0.0),
    };
    let v0 = start.attitude.rotate(start.vel_body_mps);
    let options = SixDofOptions {
        aerodynamics: false,
        ..SixDofOptions::default()
    };
    let mut sim = SixDof::new(Airframe::thesis_parafoil(), options, default_frame(), start);
    run_for(&mut sim, 10.0);
    let t = sim.t_s;
    let p = sim.state.pos_ned_m;
    let expected = Vec3::new(
        v0.x * t,
        v0.y * t,
        -3000.0 + v0.z * t + 0.5 * G0_MPS2 * t * t,
    );
    let err = (p - expected).norm();
    println!("free-fall position error {err:e} m");
    assert!(err < 1e-6);
}

#[test]
fn apparent_mass_slows_free_fall_to_g_times_m_over_m_plus_added_mass() {
    let af = Airframe::thesis_parafoil();
    let shape = af.apparent_mass.clone().unwrap();
    let start = BodyState {
        pos_ned_m: Vec3::new(0.0, 0.0, -1000.0),
        attitude: Quat::IDENTITY,
        vel_body_mps: Vec3::ZERO,
        rates_body_rps: Vec3::ZERO,
    };
    let options = SixDofOptions {
        aerodynamics: false,
        apparent_mass: true,
        ..SixDofOptions::default()
    };
    let mut sim = SixDof::new(af.clone(), options, default_frame(), start);
    run_for(&mut sim, 0.5);
    let added = homeward_planner::sim::apparent_mass::ApparentMass::estimate(
        &shape,
        af.geometry.span_m,
        af.geometry.chord_m,
        density_clamped_kg_m3(1000.0),
    );
    let m = af.mass.mass_kg;
    let expected = G0_MPS2 * m / (m + added.mass_kg.z) * sim.t_s;
    let w = sim.state.vel_body_mps.z;
    println!(
        "added mass {:.3} kg: w {w:.5} vs {expected:.5}",
        added.mass_kg.z
    );
    assert!(added.mass_kg.z > 0.1);
    assert!((w / expected - 1.0).abs() < 1e-3);
}

#[test]
fn with_apparent_mass_the_body_and_its_entrained_air_gain_momentum_only_from_gravity() {
    // Aerodynamics off, still air, canopy mass 1.18 m above the CG, tumbling: the
    // momentum m·v + P (P = A·u of the air at the canopy) changes by m·g·t alone.
    let af = Airframe::thesis_parafoil();
    let shape = af.apparent_mass.clone().unwrap();
    let m = af.mass.mass_kg;
    let start = BodyState {
        pos_ned_m: Vec3::new(0.0, 0.0, -1000.0),
        attitude: Quat::from_euler(0.3, -0.2, 0.5),
        vel_body_mps: Vec3::new(4.0, 1.0, 2.0),
        rates_body_rps: Vec3::new(0.4, -0.3, 0.6),
    };
    let options = SixDofOptions {
        aerodynamics: false,
        apparent_mass: true,
        step_s: 0.001,
    };
    let momentum = |s: &BodyState| {
        let am = homeward_planner::sim::apparent_mass::ApparentMass::estimate(
            &shape,
            af.geometry.span_m,
            af.geometry.chord_m,
            density_clamped_kg_m3(s.alt_m()),
        );
        let r = Vec3::new(shape.offset_m[0], shape.offset_m[1], shape.offset_m[2]);
        let u = s.vel_body_mps + s.rates_body_rps.cross(r);
        let p = Vec3::new(am.mass_kg.x * u.x, am.mass_kg.y * u.y, am.mass_kg.z * u.z);
        s.attitude.rotate(s.vel_body_mps * m + p)
    };
    let l0 = momentum(&start);
    let mut sim = SixDof::new(af.clone(), options, default_frame(), start);
    run_for(&mut sim, 1.0);
    let gained = momentum(&sim.state) - l0;
    let expected = Vec3::new(0.0, 0.0, m * G0_MPS2 * sim.t_s);
    let err = (gained - expected).norm() / expected.norm();
    println!("momentum error {err:e}");
    // The added mass follows the density, which changes by ~0.1 % over the fall.
    assert!(err < 1e-3, "{err}");
    assert!(sim.state.rates_body_rps.norm() > 0.1, "still tumbling");
}

#[test]
fn with_apparent_mass_angular_momentum_changes_only_by_the_gravity_torque() {
    // About the start point O: L = x × m·v + R·I·ω + x_c × P + R·J·ω (x, x_c the CG and
    // the canopy from O), and gravity at the CG is the only torque: dL/dt = x × m·g.
    let af = Airframe::thesis_parafoil();
    let shape = af.apparent_mass.clone().unwrap();
    let m = af.mass.mass_kg;
    let mp = af.mass.clone();
    let r = Vec3::new(shape.offset_m[0], shape.offset_m[1], shape.offset_m[2]);
    let start = BodyState {
        pos_ned_m: Vec3::new(3.0, -2.0, -1000.0),
        attitude: Quat::from_euler(0.3, -0.2, 0.5),
        vel_body_mps: Vec3::new(4.0, 1.0, 2.0),
        rates_body_rps: Vec3::new(0.4, -0.3, 0.6),
    };
    let options = SixDofOptions {
        aerodynamics: false,
        apparent_mass: true,
        step_s: 0.001,
    };
    let angular = |s: &BodyState| {
        let am = homeward_planner::sim::apparent_mass::ApparentMass::estimate(
            &shape,
            af.geometry.span_m,
            af.geometry.chord_m,
            density_clamped_kg_m3(s.alt_m()),
        );
        let w = s.rates_body_rps;
        let iw = Vec3::new(
            mp.ixx_kg_m2 * w.x - mp.ixz_kg_m2 * w.z,
            mp.iyy_kg_m2 * w.y,
            mp.izz_kg_m2 * w.z - mp.ixz_kg_m2 * w.x,
        );
        let jw = Vec3::new(
            am.inertia_kg_m2.x * w.x,
            am.inertia_kg_m2.y * w.y,
            am.inertia_kg_m2.z * w.z,
        );
        let u = s.vel_body_mps + w.cross(r);
        let p = Vec3::new(am.mass_kg.x * u.x, am.mass_kg.y * u.y, am.mass_kg.z * u.z);
        let x = s.pos_ned_m - Vec3::new(3.0, -2.0, -1000.0);
        let xc = x + s.attitude.rotate(r);
        x.cross(s.attitude.rotate(s.vel_body_mps) * m)
            + s.attitude.rotate(iw + jw)
            + xc.cross(s.attitude.rotate(p))
    };
    let torque = |s: &BodyState| {
        (s.pos_ned_m - Vec3::new(3.0, -2.0, -1000.0)).cross(Vec3::new(0.0, 0.0, m * G0_MPS2))
    };
    let l0 = angular(&start);
    let mut sim = SixDof::new(af.clone(), options, default_frame(), start);
    let mut impulse = Vec3::ZERO;
    for _ in 0..1000 {
        let before = torque(&sim.state);
        sim.step(&CALM);
        impulse = impulse + (before + torque(&sim.state)) * (0.5 * sim.options.step_s);
    }
    let change = angular(&sim.state) - l0;
    let err = (change - impulse).norm() / l0.norm().max(impulse.norm());
    println!(
        "angular momentum error {err:e} (|L0| {:.3}, impulse {:.3})",
        l0.norm(),
        impulse.norm()
    );
    assert!(err < 1e-3, "{err}");
}

#[test]
fn navion_reference_condition_is_a_steady_level_trim() {
    let af = Airframe::navion();
    let start = reference_trim_state(&af).unwrap();
    let mut sim = SixDof::new(af, SixDofOptions::default(), default_frame(), start);
    run_for(&mut sim, 20.0);
    let v = ned_velocity(&sim.state);
    println!(
        "after 20 s: alt {:.3} m, speed {:.4}",
        sim.state.alt_m(),
        v.norm()
    );
    assert!(sim.state.alt_m().abs() < 0.5);
    assert!((v.norm() - 53.645).abs() < 0.05);
}

/// Phugoid period and time to half amplitude from the speed's peaks after a pulse.
fn navion_phugoid(pulse_rad: f64) -> (f64, f64) {
    let af = Airframe::navion();
    let start = reference_trim_state(&af).unwrap();
    let mut sim = SixDof::new(af, SixDofOptions::default(), default_frame(), start);
    let mut series = Vec::new();
    while sim.t_s < 200.0 {
        let de = if (1.0..2.0).contains(&sim.t_s) {
            pulse_rad
        } else {
            0.0
        };
        sim.set_controls(Controls {
            de_rad: de,
            ..Controls::default()
        });
        sim.step(&CALM);
        series.push((sim.t_s, ned_velocity(&sim.state).norm() - 53.645));
    }
    // Local maxima of the speed deviation after the short-period transient.
    let peaks: Vec<(f64, f64)> = series
        .windows(3)
        .filter(|w| w[1].0 > 10.0 && w[1].1 > w[0].1 && w[1].1 >= w[2].1)
        .map(|w| w[1])
        .collect();
    let periods: Vec<f64> = peaks.windows(2).map(|p| p[1].0 - p[0].0).collect();
    let period = periods.iter().sum::<f64>() / periods.len() as f64;
    let (t0, a0) = peaks[0];
    let (t1, a1) = *peaks.last().unwrap();
    let sigma = (a0 / a1).ln() / (t1 - t0);
    println!("peaks {peaks:?}");
    (period, std::f64::consts::LN_2 / sigma)
}

#[test]
fn navion_phugoid_matches_nelsons_period_and_damping() {
    let (period, t_half) = navion_phugoid(0.01);
    println!("phugoid period {period:.2} s (29.3), t½ {t_half:.2} s (40.3)");
    assert!((period / 29.3 - 1.0).abs() < 0.05);
    assert!((t_half / 40.3 - 1.0).abs() < 0.10);
}
