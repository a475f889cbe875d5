//! The reproduction of chapter 2's single-module results and section 3.4's arm
//! (`cc_toolkit::reproduce::module` and `::arm`).

use cc_hw::FaultSettings;
use cc_hw::control::LoopKind;
use cc_hw::hardware::GRAVITY;
use cc_hw::{ModuleHardware, SimSettings};
use cc_kinematics::Robot;
use cc_kinematics::math::pose;
use cc_kinematics::{ArcParams, Pose, Real, Section, Vec3};
use cc_sensing::mocap::{MocapSettings, from_plates};
use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::arm::{
    self, SoakReport, SoakSettings, TaskSpaceSettings, soak, task_space_tracking,
};
use cc_toolkit::reproduce::module::{
    self, PRINTED_DEAD_ZONE_M, Rig, Tracker, fig_2_10_target, printed_equations,
    printed_plate_estimate, step_metrics, step_study,
};
use nalgebra::Rotation3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn wrap(a: Real) -> Real {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// With a level, unrotated base the printed formulas are exact too (outside the dead zone):
/// the world frame is then the base frame. Rounding of unit-scale poses is ≈ 1e-16, so 1e-12
/// on `s` and `θ` (and 1e-9 on `φ` where the offset exceeds 1 mm) leaves orders of margin.
#[test]
fn printed_formulas_are_exact_with_a_world_aligned_base() {
    let sec = Section::origami_gen2();
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..500 {
        let s = rng.random_range(sec.length_min..sec.length_max);
        let theta = rng.random_range(0.0..sec.bend_limit_at(s));
        let a = ArcParams::from_bend_angle(
            s,
            theta,
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
        );
        let tip = a.to_exp().transform();
        let e = printed_plate_estimate(&Pose::identity(), &tip, PRINTED_DEAD_ZONE_M).unwrap();
        let want = a.canonical();
        assert!((e.arc.length - want.length).abs() < 1e-12);
        assert!((e.arc.bend_angle() - want.bend_angle()).abs() < 1e-12);
        let offset = tip.translation.vector.xy().norm();
        if offset > 1e-3 {
            assert!(wrap(e.arc.bend_direction - want.bend_direction).abs() < 1e-9);
        } else if offset < 4.9e-4 {
            assert_eq!(e.arc.bend_direction, 0.0);
        }
    }
}

/// A base rotated about the world z by 0.7 rad biases the printed φ by exactly 0.7 rad; the
/// library's estimator reads the base frame and is unbiased; θ and s do not depend on the frame.
#[test]
fn printed_phi_is_world_frame() {
    let a = ArcParams::new(0.14, 4.0, 0.3);
    let base = pose(
        Vec3::zeros(),
        Rotation3::from_axis_angle(&Vec3::z_axis(), 0.7),
    );
    let tip = base * a.to_exp().transform();
    let d = printed_plate_estimate(&base, &tip, PRINTED_DEAD_ZONE_M).unwrap();
    let x = from_plates(&base, &tip, &MocapSettings::default()).unwrap();
    assert!((wrap(d.arc.bend_direction - 1.0)).abs() < 1e-12);
    assert!((x.arc.bend_direction - 0.3).abs() < 1e-12);
    assert!((d.arc.bend_angle() - 0.56).abs() < 1e-12);
    assert!((d.arc.length - 0.14).abs() < 1e-12);
    // The biased arc, placed on the base, misses the measured tip; the library's does not.
    assert!(d.position_residual > 1e-3 && x.position_residual < 1e-12);
}

#[test]
fn printed_estimate_refuses_bad_input() {
    let mut p = Pose::identity();
    p.translation.vector.x = Real::NAN;
    assert!(printed_plate_estimate(&Pose::identity(), &p, PRINTED_DEAD_ZONE_M).is_err());
    let behind = pose(Vec3::new(0.0, 0.0, -0.1), Rotation3::identity());
    assert!(printed_plate_estimate(&Pose::identity(), &behind, -1.0).is_err());
    assert!(printed_plate_estimate(&Pose::identity(), &behind, Real::NAN).is_err());
}

#[test]
fn the_step_target_is_the_dissertations() {
    let t = fig_2_10_target(&Section::origami_gen1());
    approx::assert_relative_eq!(t.length, 0.045, epsilon = 1e-12);
    // κ = 30° / 4.5 cm = 11.64 1/m as printed (to its two decimals).
    assert!((t.curvature - 11.64).abs() < 0.005);
}

#[test]
fn step_response_rises_in_about_half_a_second_without_overshoot() {
    let r = step_study().unwrap();
    for (lk, resp) in [(LoopKind::Open, &r.open), (LoopKind::Closed, &r.closed)] {
        for (name, m) in [("s", resp.s), ("kappa", resp.kappa), ("theta", resp.theta)] {
            let rise = m.rise_time_s.unwrap();
            // Slew-limited: tendon 1 travels 38.6 mm at most ω₀ r = 79 mm/s, so 10→90 %
            // takes at least 0.8 × 0.49 s × (share of the move) ≳ 0.2 s, and the motor
            // under load is not 3× slower than free.
            assert!((0.2..0.7).contains(&rise), "{lk:?} {name}: rise {rise}");
            // The module docs' 0.30–0.45 s, to the 10 ms tick the metrics are sampled at.
            assert!((0.29..=0.46).contains(&rise), "{lk:?} {name}: rise {rise}");
            // Simulated truth has no noise: a 2 % excursion would be real overshoot.
            assert!(
                m.overshoot < 0.02,
                "{lk:?} {name}: overshoot {}",
                m.overshoot
            );
            assert!(m.settling_time_s.unwrap() < 1.0, "{lk:?} {name}");
        }
    }
}

#[test]
fn closed_loop_removes_the_steady_state_error_open_loop_leaves() {
    let r = step_study().unwrap();
    let (open, closed) = (&r.open, &r.closed);
    // The plant differs from the model (3 % tendon radius, 0.5 mm zero offset, cable
    // stretch and slack): open loop misses κ by several percent.
    assert!(open.kappa.steady_state_error.abs() > 0.03 * 11.64);
    // PI on cable length with 0.1 mm / 1 mrad motion-capture noise: within 1 %.
    assert!(
        closed.kappa.steady_state_error.abs() < 0.01 * 11.64,
        "{:?}",
        closed.kappa
    );
    assert!(closed.s.steady_state_error.abs() < 2e-4, "{:?}", closed.s);
    // Open loop the body ends longer than commanded by at least the 0.5 mm zero offset and at
    // most that plus the stretch at the spring's largest tension (748.2 N/m × 2 cm / 3 on a
    // 5000 N/m cable: 1.0 mm) and half the 0.3 mm slack, over sinc(θ/2) = 0.989: 1.67 mm.
    let e = open.s.steady_state_error;
    assert!((0.5e-3..1.7e-3).contains(&e), "{e}");
}

#[test]
fn circle_tracking_closed_loop_beats_open_loop() {
    let r = module::circle_study().unwrap();
    let (open, closed) = (&r.open, &r.closed);
    assert!(closed.rms_vertical_m < open.rms_vertical_m);
    assert!(closed.rms_horizontal_m < open.rms_horizontal_m);
    // Millimetre scale, as Table 2.4.
    for v in [open.max_horizontal_m, open.max_vertical_m] {
        assert!(v > 1e-5 && v < 5e-3, "{v}");
    }
    // The module docs' claims: open loop mostly vertical (the length error) and of the
    // millimetre order; closed loop several (here: at least four) times below Table 2.4's.
    assert!(
        open.rms_vertical_m > 3.0 * open.rms_horizontal_m,
        "{open:?}"
    );
    assert!((3e-4..3e-3).contains(&open.rms_vertical_m), "{open:?}");
    let printed = module::TABLE_2_4[1];
    assert!(closed.rms_horizontal_m < 0.25 * printed[1], "{closed:?}");
    assert!(closed.rms_vertical_m < 0.25 * printed[3], "{closed:?}");
    // The largest horizontal error is the lag at the start of the sweep (its first second).
    for e in [open, closed] {
        let worst = e
            .samples
            .iter()
            .filter(|s| s.t >= e.lead_in_s)
            .map(|s| {
                let h = (s.tip[0] - s.desired_tip[0]).hypot(s.tip[1] - s.desired_tip[1]);
                (h, s.t)
            })
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
        assert!((worst.0 - e.max_horizontal_m).abs() < 1e-15);
        assert!(worst.1 < e.lead_in_s + 1.0, "worst at {} s", worst.1);
    }
}

#[test]
fn an_ideal_plant_needs_no_feedback() {
    let rig = Rig {
        tracker: Tracker {
            position_noise: 0.0,
            orientation_noise: 0.0,
            ..Tracker::default()
        },
        ..Rig::new(
            &Section::origami_gen1(),
            &ModuleHardware::origami_gen1(),
            &SimSettings::ideal(),
        )
    };
    let r = rig.step_response(LoopKind::Open, 3.0).unwrap();
    // Only the encoder quantization (12.2 µm of cable) and the PID's residual remain.
    assert!(r.s.steady_state_error.abs() < 1e-4, "{:?}", r.s);
}

#[test]
fn bad_settings_are_refused() {
    let mut rig = Rig::origami_gen1();
    rig.control.rate = 0.0;
    assert!(rig.step_response(LoopKind::Open, 1.0).is_err());
    let rig = Rig::origami_gen1();
    assert!(rig.circle_tracking(LoopKind::Open, f64::NAN, 1.0).is_err());
    let mut rig = Rig::origami_gen1();
    rig.tracker.position_noise = -1.0;
    assert!(rig.step_response(LoopKind::Closed, 1.0).is_err());
}

#[test]
fn step_metrics_match_textbook_responses() {
    let dt = 1e-3;
    // First order, τ = 0.2 s: 10→90 % rise = τ ln 9, no overshoot, 5 % settling = τ ln 20.
    let tau = 0.2;
    let first: Vec<(f64, f64)> = (0..6000)
        .map(|k| {
            let t = k as f64 * dt;
            (t, 2.0 * (1.0 - (-t / tau).exp()))
        })
        .collect();
    let m = step_metrics(&first, 2.0);
    assert!(
        (m.rise_time_s.unwrap() - tau * 9f64.ln()).abs() <= 2.0 * dt,
        "{m:?}"
    );
    assert!(m.overshoot < 1e-9, "{m:?}");
    assert!(
        (m.settling_time_s.unwrap() - tau * 20f64.ln()).abs() <= 2.0 * dt,
        "{m:?}"
    );
    // Second order, ζ = 0.5, ω_n = 10: overshoot exp(−ζπ/√(1−ζ²)) = 16.3 %.
    let (z, w) = (0.5f64, 10.0f64);
    let wd = w * (1.0 - z * z).sqrt();
    let second: Vec<(f64, f64)> = (0..6000)
        .map(|k| {
            let t = k as f64 * dt;
            let y = 1.0
                - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin());
            (t, y)
        })
        .collect();
    let m = step_metrics(&second, 1.0);
    let expect = (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
    assert!(
        (m.overshoot - expect).abs() < 1e-4,
        "{} vs {expect}",
        m.overshoot
    );
    // A falling step is measured the same way.
    let down: Vec<(f64, f64)> = first.iter().map(|&(t, y)| (t, 5.0 - y)).collect();
    let md = step_metrics(&down, 3.0);
    assert!((md.rise_time_s.unwrap() - tau * 9f64.ln()).abs() <= 2.0 * dt);
    assert!(md.steady_state_error.abs() < 1e-6);
}

#[test]
fn printed_equations_reproduce_the_printed_table_to_its_digits() {
    // Each printed figure is matched to half a unit of its last printed digit.
    let (sec, hw) = (Section::origami_gen1(), ModuleHardware::origami_gen1());
    let p = printed_equations(&sec, &hw).unwrap();
    assert!(
        (p.axial.displacement_m * 100.0 - 1.0).abs() < 0.05,
        "{}",
        p.axial.displacement_m
    );
    assert!((p.transverse_passive.base_torque_nm - 0.5261).abs() < 0.00005);
    assert!((p.transverse_actuated.extra_payload_kg - 0.252).abs() < 0.0005);
    assert!(
        (p.torsion.twist_deg - 16.3).abs() < 0.05,
        "{}",
        p.torsion.twist_deg
    );
    assert!(
        (p.torsion.bend_arm_m - 0.0413).abs() < 0.00005 + 1e-4,
        "{}",
        p.torsion.bend_arm_m
    );
    assert!((p.motor_torque.payload_kg - 7.71).abs() < 0.005);
    assert_eq!(p.motor_torque.modules, 70);
    assert_eq!(p.bus_addresses.modules, 128);
    assert_eq!(p.interconnect_current.modules, 9);
    assert!((p.battery_minutes - 42.5).abs() < 0.05);
    // The 2.4178 kg on a 4.75 cm arm is the printed 1.1266 N·m.
    assert!((2.4178 * GRAVITY * 0.0475 - 1.1266).abs() < 0.00005);
}

/// The module's studies render their tables, hold their claims and draw their pictures.
#[test]
fn module_studies_render_and_plot() {
    let dir = std::env::temp_dir().join(format!("cc-reproduce-module-{}", std::process::id()));
    let opts = Options {
        plots: Some(dir.clone()),
    };
    let sections = module::sections(&opts).unwrap();
    let titles: Vec<&str> = sections.iter().map(|s| s.title.as_str()).collect();
    assert_eq!(
        titles,
        [
            "Step response (Fig. 2.10)",
            "Circle tracking (Table 2.4)",
            "Scalability (Table 2.3)"
        ]
    );
    for s in &sections {
        assert_eq!(
            s.command,
            "cargo run --release --example reproduce -- module"
        );
        assert!(s.body.contains("| --- |"), "{}", s.body);
        for p in &s.plots {
            let svg = std::fs::read_to_string(dir.join(p)).unwrap();
            assert!(svg.starts_with("<svg"), "{p}");
        }
    }
    assert_eq!(sections[0].plots, ["module_step.svg"]);
    assert!(sections[1].body.contains("| max horizontal |"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A soak of gen-2 modules with the default simulation.
fn soak_gen2(robot: &Robot, s: &SoakSettings) -> SoakReport {
    soak(
        robot,
        &ModuleHardware::origami_gen2(),
        &SimSettings::default(),
        s,
    )
    .unwrap()
}

#[test]
fn soak_without_faults_acknowledges_everything_but_the_refusals() {
    let robot = Robot::origami_arm();
    let s = SoakSettings {
        commands: 300,
        ..SoakSettings::default()
    };
    let r = soak_gen2(&robot, &s);
    assert_eq!(r.refused_before_bus, 3); // commands 96, 193, 290
    assert_eq!(r.acknowledged, 297);
    assert_eq!((r.lost, r.duplicated, r.retries), (0, 0, 0));
    assert!(r.safe_state && r.safe_state_verified);
    // Without faults the trajectory stays inside the limits, and so does every body.
    assert_eq!(r.body_limit_steps, 0);
}

#[test]
fn soak_with_random_faults_accounts_for_every_command() {
    let robot = Robot::origami_arm();
    for seed in [1, 2, 3] {
        let s = SoakSettings {
            commands: 1500,
            faults: FaultSettings::at_rate(0.05, seed),
            ..SoakSettings::default()
        };
        let r = soak_gen2(&robot, &s);
        assert_eq!(
            r.acknowledged + r.failed_reported,
            r.commands,
            "seed {seed}"
        );
        assert_eq!((r.lost, r.duplicated), (0, 0), "seed {seed}: {r:?}");
        assert!(r.safe_state && r.safe_state_verified, "seed {seed}: {r:?}");
        // Faults did happen and were handled by retries and duplicate acknowledgements.
        let t = r.injected;
        assert!(
            t.nack + t.timeout + t.corrupted_request + t.corrupted_response > 50,
            "{t:?}"
        );
        assert!(r.retries > 50 && r.duplicate_acks > 5, "{r:?}");
    }
}

#[test]
fn soak_with_a_hostile_bus_still_ends_safe() {
    // 30 % of transfers faulty, frequent drop-offs and motor faults: many commands fail,
    // all are reported, none is lost or executed twice, and the arm ends holding.
    let robot = Robot::origami_arm();
    let s = SoakSettings {
        commands: 800,
        faults: FaultSettings {
            drop_rate: 0.5,
            motor_fault_rate: 0.5,
            ..FaultSettings::at_rate(0.3, 9)
        },
        ..SoakSettings::default()
    };
    let r = soak_gen2(&robot, &s);
    assert!(r.failed_reported > 10);
    assert_eq!(r.acknowledged + r.failed_reported, r.commands);
    assert_eq!((r.lost, r.duplicated), (0, 0), "{r:?}");
    assert!(r.safe_state_verified, "{r:?}");
}

#[test]
fn task_space_feedback_through_the_arm_reduces_the_error() {
    let r = task_space_tracking(
        &cc_kinematics::Robot::origami_arm(),
        &ModuleHardware::origami_gen2(),
        &SimSettings::default(),
        &TaskSpaceSettings::default(),
    )
    .unwrap();
    // Model error (3 % tendon radius, 0.5 mm zero offset, stretch, slack) leaves about a
    // centimetre open loop; the loop must at least halve position and orientation errors.
    assert!(
        r.closed_loop.rms_position_m < 0.5 * r.open_loop.rms_position_m,
        "{r:?}"
    );
    assert!(
        r.closed_loop.rms_orientation_rad < 0.5 * r.open_loop.rms_orientation_rad,
        "{r:?}"
    );
    assert_eq!(r.closed_loop.refused, 0);
}

/// The arm's studies render their tables and hold their claims.
#[test]
fn arm_studies_render() {
    let sections = arm::sections(&Options::default()).unwrap();
    assert_eq!(sections.len(), 2);
    for s in &sections {
        assert_eq!(s.command, "cargo run --release --example reproduce -- arm");
        assert!(s.body.contains("| --- |"), "{}", s.body);
        assert!(s.plots.is_empty());
    }
    assert!(
        sections[1].body.contains("| lost | 0 |"),
        "{}",
        sections[1].body
    );
}
