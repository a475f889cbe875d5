//! Fig. 2.9 controllers on the simulated module: step (Fig. 2.10) and circle (Table 2.4).

use cc_hw::control::*;
use cc_hw::{ModuleHardware, SimSettings};
use cc_kinematics::{ArcParams, Section};

fn run(lk: LoopKind) -> StepResponse {
    step_response(
        &Section::origami_gen1(),
        &ModuleHardware::origami_gen1(),
        &SimSettings::default(),
        &ControlSettings::default(),
        lk,
        3.0,
    )
    .unwrap()
}

#[test]
fn fig_2_10_target_is_the_dissertations() {
    let t = fig_2_10_target(&Section::origami_gen1());
    approx::assert_relative_eq!(t.length, 0.045, epsilon = 1e-12);
    // κ = 30° / 4.5 cm = 11.64 1/m as printed (to its two decimals).
    assert!((t.curvature - 11.64).abs() < 0.005);
}

#[test]
fn step_response_rises_in_about_half_a_second_without_overshoot() {
    for lk in [LoopKind::Open, LoopKind::Closed] {
        let r = run(lk);
        for (name, m) in [("s", r.s), ("kappa", r.kappa), ("theta", r.theta)] {
            let rise = m.rise_time_s.unwrap();
            // Slew-limited: tendon 1 travels 38.6 mm at most ω₀ r = 79 mm/s, so 10→90 %
            // takes at least 0.8 × 0.49 s × (share of the move) ≳ 0.2 s, and the motor
            // under load is not 3× slower than free.
            assert!((0.2..0.7).contains(&rise), "{lk:?} {name}: rise {rise}");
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
    let open = run(LoopKind::Open);
    let closed = run(LoopKind::Closed);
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
}

#[test]
fn circle_tracking_closed_loop_beats_open_loop() {
    let e = |lk| {
        circle_tracking(
            &Section::origami_gen1(),
            &ModuleHardware::origami_gen1(),
            &SimSettings::default(),
            &ControlSettings::default(),
            lk,
            10.0,
            2.0,
        )
        .unwrap()
    };
    let open = e(LoopKind::Open);
    let closed = e(LoopKind::Closed);
    assert!(closed.rms_vertical_m < open.rms_vertical_m);
    assert!(closed.rms_horizontal_m < open.rms_horizontal_m);
    // Millimetre scale, as Table 2.4.
    for v in [open.max_horizontal_m, open.max_vertical_m] {
        assert!(v > 1e-5 && v < 5e-3, "{v}");
    }
}

#[test]
fn an_ideal_plant_needs_no_feedback() {
    let sim = SimSettings::ideal();
    let ctl = ControlSettings {
        position_noise: 0.0,
        orientation_noise: 0.0,
        ..ControlSettings::default()
    };
    let r = step_response(
        &Section::origami_gen1(),
        &ModuleHardware::origami_gen1(),
        &sim,
        &ctl,
        LoopKind::Open,
        3.0,
    )
    .unwrap();
    // Only the encoder quantization (12.2 µm of cable) and the PID's residual remain.
    assert!(r.s.steady_state_error.abs() < 1e-4, "{:?}", r.s);
}

#[test]
fn bad_settings_are_refused() {
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    let bad = ControlSettings {
        rate: 0.0,
        ..ControlSettings::default()
    };
    assert!(
        step_response(
            &sec,
            &hw,
            &SimSettings::default(),
            &bad,
            LoopKind::Open,
            1.0
        )
        .is_err()
    );
    assert!(
        circle_tracking(
            &sec,
            &hw,
            &SimSettings::default(),
            &ControlSettings::default(),
            LoopKind::Open,
            f64::NAN,
            1.0
        )
        .is_err()
    );
}

#[test]
fn task_space_feedback_through_the_arm_reduces_the_error() {
    use cc_hw::task::{TaskSpaceSettings, task_space_tracking};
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

#[test]
fn the_controller_refuses_out_of_limit_arcs_before_the_module() {
    use cc_hw::{Error, ErrorKind, SimModule};
    let sec = Section::origami_gen1();
    let mut module = SimModule::new(
        0x10,
        &sec,
        &ModuleHardware::origami_gen1(),
        &SimSettings::default(),
    )
    .unwrap();
    let mut ctl =
        CableController::new(&sec, LoopKind::Closed, &ControlSettings::default()).unwrap();
    for bad in [
        ArcParams::new(0.07, 0.0, 0.0),             // longer than 6.5 cm
        ArcParams::from_bend_angle(0.05, 1.0, 0.0), // beyond 38.2°
        ArcParams::new(f64::NAN, 0.0, 0.0),
    ] {
        let e = ctl.tick(&mut module, &bad, None).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::OutOfRange);
    }
    assert!(module.executed().is_empty());
    // Closed loop with a measurement equal to the desired arc adds no correction.
    let d = ArcParams::from_bend_angle(0.05, 0.3, 0.5);
    let m = ArcParams::from_bend_angle(0.05, 0.3, 0.5);
    let l = ctl.command(&d, Some(&m)).unwrap();
    let ff = cc_kinematics::TendonMap::new(&sec).lengths(&d);
    for i in 0..3 {
        assert!((l[i] - ff[i]).abs() < 1e-12);
    }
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
