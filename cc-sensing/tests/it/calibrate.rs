//! Calibration: the analytic Jacobian against finite differences, the fit on the real ftdcr
//! recordings (fixtures of the repository root), a synthetic second robot whose parameters must
//! come back, and bad input.

use cc_kinematics::Real;
use cc_kinematics::nalgebra::Vector3;
use cc_sensing::SensingError;
use cc_sensing::calibrate::{
    self, CalibrationSettings, FitStatus, Group, Loss, Model, Recording, Wiring,
};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/ftdcr_v4")
        .join(name)
}

/// The nominal geometry the data's README states: 60, 62.5, 64 mm, tendons 4.5 mm out, the
/// marker 8 mm beyond the tip.
fn ftdcr_nominal() -> cc_kinematics::Robot {
    calibrate::nominal_robot(&[0.060, 0.0625, 0.064], 0.0045, 0.008).unwrap()
}

fn ftdcr() -> (Recording, Recording, Wiring) {
    let train = Recording::read_ftdcr(fixture("train.csv")).unwrap();
    let val = Recording::read_ftdcr(fixture("val.csv")).unwrap();
    let pulls = Recording::read_ftdcr(fixture("tendon_pull.csv")).unwrap();
    let w = calibrate::derive_wiring(&pulls, &ftdcr_nominal()).unwrap();
    (train, val, w)
}

/// Scale of each parameter for the finite-difference step (m for lengths and offsets, rad
/// for angles, the value itself for compliances).
fn scale(model: &Model, i: usize) -> Real {
    let name = model.parameter_name(i);
    let v = model.parameters()[i].abs();
    if name.starts_with("tendon_compliance") || name.starts_with("axial_compliance") {
        v.max(1e-7)
    } else if name.starts_with("base_tilt")
        || name.starts_with("hole_angle")
        || name.starts_with("bending")
        || name.starts_with("gain")
    {
        1.0
    } else {
        1e-3
    }
}

#[test]
fn jacobian_matches_central_differences_on_real_commands() {
    let (train, _, w) = ftdcr();
    // The pulls (released tendons slack), then the first pair patterns: every active-set
    // size and both play branches occur.
    let rec = train.filter({
        let mut i = 0;
        move |_| {
            i += 1;
            i <= 260
        }
    });
    let mut m = Model::with_wiring(&ftdcr_nominal(), &w).unwrap();
    m.place_base(train.tips[0]);
    // Away from the defaults so that no column is trivially zero.
    m.set_parameter(Group::BaseTilt, 0, 0.03);
    m.set_parameter(Group::BaseTilt, 1, -0.02);
    m.set_parameter(Group::Marker, 0, 0.001);
    m.set_parameter(Group::Bending, 1, 1.4);
    m.set_parameter(Group::Bending, 2, 2.1);
    m.set_parameter(Group::TendonCompliance, 0, 3.6e-6);
    m.set_parameter(Group::AxialCompliance, 0, 7.6e-7);
    for k in 0..9 {
        m.set_parameter(Group::Offset, k, -1e-4 * k as Real);
        m.set_parameter(Group::Gain, k, 1.0 + 0.01 * k as Real);
        m.set_parameter(Group::Backlash, k, 4e-5 + 2e-6 * k as Real);
    }
    let j = m.jacobian(&rec).unwrap();
    let p0 = m.parameters().to_vec();
    assert_eq!(j.ncols(), p0.len());
    let mut worst: (Real, String) = (0.0, String::new());
    for i in 0..p0.len() {
        // Central differences: truncation h² f'''/6 and rounding ε|tip|/h; with h = 1e-6 of
        // the parameter's scale both stay below ~1e-7 of the column (tips ~0.2 m, columns
        // ≳ 1e-3 m per unit); an active set or play clamp that switches within ±h in some
        // sample would show as an error of order one in that sample's rows.
        let h = 1e-6 * scale(&m, i);
        let mut mp = m.clone();
        let mut p = p0.clone();
        p[i] += h;
        mp.set_parameters(&p).unwrap();
        let tp = mp.predict(&rec).unwrap();
        p[i] -= 2.0 * h;
        mp.set_parameters(&p).unwrap();
        let tm = mp.predict(&rec).unwrap();
        let mut err = 0.0;
        let mut norm = 0.0;
        for s in 0..rec.len() {
            let fd = (tp[s] - tm[s]) / (2.0 * h);
            for c in 0..3 {
                err += (fd[c] - j[(3 * s + c, i)]).powi(2);
                norm += fd[c].powi(2);
            }
        }
        let name = m.parameter_name(i);
        assert!(norm > 0.0, "{name}: the column is zero");
        let rel = (err / norm).sqrt();
        if rel > worst.0 {
            worst = (rel, name);
        }
    }
    // 1e-5: two orders of magnitude above the differencing error estimated above.
    assert!(
        worst.0 < 1e-5,
        "worst column {} relative error {:.2e}",
        worst.1,
        worst.0
    );
}

#[test]
fn wiring_and_hole_angles_come_from_the_pulls() {
    let (_, _, w) = ftdcr();
    // The labels rep<k>_tendon<X>_id<Y>_pull name servo Y for tendon X; derive_wiring also
    // checks that the labelled servo is the one that moves.
    let ids: Vec<&str> = w
        .channels
        .iter()
        .map(|c| c.trim_start_matches("servo_").trim_end_matches("_mm"))
        .collect();
    assert_eq!(ids, ["4", "3", "9", "5", "2", "8", "6", "1", "7"]);
    assert_eq!(w.numbering, vec![1, 1, 1]);
    // The holes rotate from section to section by about 29° (−173.6°, −144.2°, −115.3°
    // measured); every hole within 10° of its section's 120° pattern.
    let phi: Vec<Real> = w.hole_angle.iter().map(|a| a.to_degrees()).collect();
    for (a, b) in phi.iter().zip(&phi[1..]) {
        assert!((b - a - 29.0).abs() < 3.0, "hole angles {phi:?}");
    }
    for d in w.deviation.iter().flatten() {
        assert!(d.abs() < 10f64.to_radians(), "deviation {d}");
    }
}

#[test]
fn wiring_follows_relabelled_servos_and_a_rotated_tracker() {
    let pulls = Recording::read_ftdcr(fixture("tendon_pull.csv")).unwrap();
    let w0 = calibrate::derive_wiring(&pulls, &ftdcr_nominal()).unwrap();
    // Rename servo i to servo 10+i in the columns and labels, and turn the tracker frame 50°
    // about z: the same tendons, every direction 50° further.
    let mut r = pulls.clone();
    r.channels = r
        .channels
        .iter()
        .map(|c| c.replace("servo_", "servo_1"))
        .collect();
    r.labels = r.labels.iter().map(|l| l.replace("_id", "_id1")).collect();
    let rot =
        cc_kinematics::nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 50f64.to_radians());
    r.tips = r.tips.iter().map(|t| rot * t).collect();
    let w1 = calibrate::derive_wiring(&r, &ftdcr_nominal()).unwrap();
    assert_eq!(w1.channel_of_tendon, w0.channel_of_tendon);
    for (a, b) in w0.hole_angle.iter().zip(&w1.hole_angle) {
        let d = (b - a - 50f64.to_radians() + std::f64::consts::PI)
            .rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        // A rotation of the data rotates the regression slopes exactly: rounding only.
        assert!(d.abs() < 1e-9, "{a} → {b}");
    }
    // A pull whose labelled servo is not the one that moves is refused.
    let mut bad = pulls.clone();
    bad.labels = bad
        .labels
        .iter()
        .map(|l| l.replace("tendon0_id4", "tendon0_id3"))
        .collect();
    let e = calibrate::derive_wiring(&bad, &ftdcr_nominal()).unwrap_err();
    assert!(e.to_string().contains("moves most"), "{e}");
}

/// The goal on the real robot: validation RMSE (mean offset removed) at most 6 mm,
/// a third below opencr-mujoco's best (8.60 mm), from the nominal geometry and the pulls.
#[test]
fn ftdcr_calibration_beats_the_physics_engine_on_validation() {
    let (train, val, w) = ftdcr();
    let m0 = Model::with_wiring(&ftdcr_nominal(), &w).unwrap();
    let c = calibrate::calibrate(&m0, &train, &CalibrationSettings::default()).unwrap();
    assert_eq!(c.status, FitStatus::Converged);
    let v = c.model.evaluate(&val).unwrap();
    assert!(v.rmse_aligned_m <= 6e-3, "val aligned {}", v.rmse_aligned_m);
    assert!(v.rmse_m <= 6e-3, "val raw {}", v.rmse_m);
    assert!(c.train.rmse_aligned_m < v.rmse_aligned_m);
    assert_eq!(v.samples, val.len());
    // Per pattern: every sample counted once.
    assert_eq!(
        v.per_pattern.values().map(|p| p.samples).sum::<usize>(),
        val.len()
    );
    assert!(
        v.per_pattern
            .values()
            .all(|p| p.max_aligned_m >= p.rmse_aligned_m)
    );
    // Uncertainties: finite and positive for the free parameters, zero for the fixed ones;
    // the pattern-cluster sd is not below the Gauss–Newton one for the geometry (the
    // residuals within a pattern are correlated).
    for p in &c.parameters {
        if p.fixed {
            assert_eq!(p.sd_gauss_newton, 0.0, "{}", p.name);
        } else {
            assert!(
                p.sd_gauss_newton > 0.0 && p.sd_gauss_newton.is_finite(),
                "{}",
                p.name
            );
            assert!(p.sd_cluster.is_finite(), "{}", p.name);
        }
    }
    let r0 = c.parameters.iter().find(|p| p.name == "radius[0]").unwrap();
    assert!(r0.sd_cluster > r0.sd_gauss_newton);
    // The radii stay physical (within 20 % of the stated 4.5 mm) and the hole angles within
    // 5° of the pulls' estimate: the fit refines the geometry, it does not run away.
    for i in 0..3 {
        let r = c.model.parameter(Group::Radius, i);
        assert!((r / 4.5e-3 - 1.0).abs() < 0.2, "radius {i} {r}");
        let d = c.model.parameter(Group::HoleAngle, i) - w.hole_angle[i];
        assert!(d.abs() < 5f64.to_radians(), "hole angle {i} moved {d}");
    }
    assert_eq!(c.correlations.len(), 10);
    assert!(
        c.correlations
            .windows(2)
            .all(|p| p[0].value.abs() >= p[1].value.abs())
    );
    assert!(c.condition_number.is_finite() && c.condition_number > 1.0);
    // The calibrated description reads back into the same model.
    let robot = c.model.robot().unwrap();
    let json = serde_json::to_string(robot.description()).unwrap();
    let back: cc_kinematics::RobotDescription = serde_json::from_str(&json).unwrap();
    let m1 = Model::new(&cc_kinematics::Robot::new(back).unwrap()).unwrap();
    let t0 = c.model.predict(&val).unwrap();
    let t1 = m1.predict(&val).unwrap();
    let diff = t0
        .iter()
        .zip(&t1)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, Real::max);
    // JSON keeps f64 exactly (shortest round-trip printing): rounding of the rebuilt matrices.
    assert!(diff < 1e-12, "round trip moved a tip by {diff} m");
}

#[test]
fn released_tendons_go_slack_in_the_pulls() {
    // The nominal model with the pulls' hole angles: in every single-tendon pull the other
    // servos release by about 10 mm; those tendons must carry no tension, the pulled one must.
    let (train, _, w) = ftdcr();
    let pulls = train.filter(|l| l.contains("_pull"));
    let mut m = Model::with_wiring(&ftdcr_nominal(), &w).unwrap();
    m.place_base(train.tips[0]);
    let shapes = m.shapes(&pulls).unwrap();
    let (mut slack, mut taut) = (0, 0);
    for (s, sh) in shapes.iter().enumerate() {
        for (k, t) in sh.tensions.iter().enumerate() {
            assert!(*t >= 0.0, "sample {s} tendon {k}: tension {t}");
            let d = pulls.commands[s][w.channel_of_tendon[k]];
            if d < -5e-3 {
                // z = d − o + play < 0 while Qλ − z ≥ 0 holds with λ_k = 0: slack.
                assert_eq!(*t, 0.0, "sample {s} tendon {k} released by {d} m");
                slack += 1;
            } else if d > 1e-3 && sh.tensions.iter().filter(|&&x| x > 0.0).count() == 1 {
                assert!(*t > 0.0);
                taut += 1;
            }
        }
    }
    assert!(slack > 500 && taut > 30, "slack {slack} taut {taut}");
    let e = m.evaluate(&pulls).unwrap();
    eprintln!(
        "nominal on the pulls: aligned rms {} max {}",
        e.rmse_aligned_m, e.max_aligned_m
    );
}

/// A second robot the data never saw: two sections of other lengths, another radius, other
/// servo names and wiring, rotated holes. Simulated by the model itself with mocap noise; the
/// same calls (nominal geometry, pulls, calibrate) must recover its parameters within their
/// uncertainty.
#[test]
fn a_synthetic_second_robot_calibrates_from_its_nominal_geometry() {
    let lengths = [0.05, 0.075];
    let r_nom = 0.005;
    let nominal = calibrate::nominal_robot(&lengths, r_nom, 0.006).unwrap();
    // The truth: holes at other angles (section 1 numbered the other way), radii off by
    // +6 % / −4 %, offsets, play, compliances, a tilted base.
    let mut truth_desc = nominal.description().clone();
    let phi = [0.7, -1.9];
    for (j, sec) in truth_desc.sections.iter_mut().enumerate() {
        let sg = if j == 1 { -1.0 } else { 1.0 };
        let a0 = sec.tendon_angles[0];
        sec.tendon_angles = sec.tendon_angles.map(|a| phi[j] + sg * (a - a0));
    }
    // Channels: servo ids in a shuffled order.
    let ids = ["7", "2", "5", "1", "6", "3"];
    truth_desc.actuation = Some(cc_kinematics::actuator::Actuation {
        channels: ids.iter().map(|i| format!("motor_{i}_m")).collect(),
        ..Default::default()
    });
    let truth_robot = cc_kinematics::Robot::new(truth_desc).unwrap();
    let mut truth = Model::new(&truth_robot).unwrap();
    truth.set_parameter(Group::Radius, 0, r_nom * 1.06);
    truth.set_parameter(Group::Radius, 1, r_nom * 0.96);
    truth.set_parameter(Group::Bending, 1, 1.6);
    truth.set_parameter(Group::TendonCompliance, 0, 0.15 * r_nom * r_nom);
    truth.set_parameter(Group::AxialCompliance, 0, 0.03 * r_nom * r_nom);
    truth.set_parameter(Group::BaseTilt, 0, 0.02);
    truth.set_parameter(Group::BaseTilt, 1, -0.015);
    for k in 0..6 {
        truth.set_parameter(Group::Offset, k, 2e-4 * (k as Real - 2.5));
        truth.set_parameter(Group::Backlash, k, 8e-5);
    }
    for c in 0..3 {
        truth.set_parameter(Group::BasePosition, c, [0.01, -0.02, 0.005][c]);
    }
    // Commands: pulls of one tendon at a time (others released by 5 mm), then random smooth
    // motions of the taut tendons (two per step, others at small pretension).
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    let mut cmd: Vec<(String, [Real; 6])> = Vec::new();
    for rep in 0..2 {
        for (x, id) in ids.iter().enumerate() {
            // Column order of the file: motor_1..motor_7 sorted by id below.
            for step in (0..=8).chain((0..8).rev()) {
                let mut d = [-0.005; 6];
                d[x] = 0.001 * step as Real;
                cmd.push((format!("rep{rep}_tendon{x}_id{id}_pull"), d));
            }
        }
    }
    let mut d = [0.0005; 6];
    for s in 0..600 {
        for v in d.iter_mut() {
            *v = (*v + rng.random_range(-0.0006..0.0006_f64)).clamp(-0.002, 0.006);
        }
        cmd.push((format!("rep0_walk{}", s / 50), d));
    }
    // The recording, columns in id order (the wiring is not the column order).
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by_key(|&k| ids[k]);
    let make = |rows: &[(String, [Real; 6])]| Recording {
        source: "synthetic".into(),
        timestamps: (0..rows.len()).map(|i| i as Real * 0.1).collect(),
        labels: rows.iter().map(|r| r.0.clone()).collect(),
        channels: order
            .iter()
            .map(|&k| format!("motor_{}_m", ids[k]))
            .collect(),
        commands: rows
            .iter()
            .map(|r| order.iter().map(|&k| r.1[k]).collect())
            .collect(),
        tips: vec![Vector3::zeros(); rows.len()],
        orientations: None,
    };
    let mut rec = make(&cmd);
    let noise = Normal::new(0.0, 2e-4).unwrap();
    rec.tips = truth
        .predict(&rec)
        .unwrap()
        .into_iter()
        .map(|t| {
            t + Vector3::new(
                noise.sample(&mut rng),
                noise.sample(&mut rng),
                noise.sample(&mut rng),
            )
        })
        .collect();
    let pulls = rec.filter(|l| l.contains("_pull"));
    let w = calibrate::derive_wiring(&pulls, &nominal).unwrap();
    // The wiring: tendon x is the column of motor ids[x].
    for (x, id) in ids.iter().enumerate() {
        assert_eq!(w.channels[x], format!("motor_{id}_m"));
    }
    assert_eq!(w.numbering, vec![1, -1]);
    let m0 = Model::with_wiring(&nominal, &w).unwrap();
    let c = calibrate::calibrate(&m0, &rec, &CalibrationSettings::default()).unwrap();
    assert_eq!(c.status, FitStatus::Converged);
    // Residual at the noise floor: √3 · 0.2 mm = 0.35 mm for the 3D error; 10 % margin for
    // the fitted parameters' share and sample variation.
    assert!(c.train.rmse_m < 0.35e-3 * 1.1, "train {}", c.train.rmse_m);
    // Every fitted parameter within 4 Gauss–Newton sd of the truth (the noise is independent,
    // so the GN covariance is the right one here; 4 sd over ~25 parameters fails by chance
    // with probability < 0.2 %).
    let truth_p = truth.parameters();
    let full_names: Vec<String> = (0..truth_p.len())
        .map(|i| truth.parameter_name(i))
        .collect();
    for p in c.parameters.iter().filter(|p| !p.fixed) {
        let lookup = if p.name == "backlash" {
            "backlash[0]"
        } else {
            &p.name
        };
        let i = full_names.iter().position(|n| n == lookup).unwrap();
        let mut err = p.value - truth_p[i];
        if p.group == Group::HoleAngle {
            err = (err + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
        }
        assert!(
            err.abs() <= 4.0 * p.sd_gauss_newton,
            "{}: {} vs truth {} (sd {})",
            p.name,
            p.value,
            truth_p[i],
            p.sd_gauss_newton
        );
    }
}

#[test]
fn bad_input_is_refused_with_the_field_named() {
    let (train, _, w) = ftdcr();
    let m0 = Model::with_wiring(&ftdcr_nominal(), &w).unwrap();
    let both = CalibrationSettings {
        fixed: vec![Group::Marker],
        ..Default::default()
    };
    let e = calibrate::calibrate(&m0, &train, &both).unwrap_err();
    assert!(e.to_string().contains("fixed"), "{e}");
    let nan = CalibrationSettings {
        tolerance: Real::NAN,
        ..Default::default()
    };
    let e = calibrate::calibrate(&m0, &train, &nan).unwrap_err();
    assert!(e.to_string().contains("tolerance"), "{e}");
    let neg = CalibrationSettings {
        loss: Loss::Cauchy { scale: -1.0 },
        ..Default::default()
    };
    let e = calibrate::calibrate(&m0, &train, &neg).unwrap_err();
    assert!(e.to_string().contains("loss.scale"), "{e}");
    let zero = CalibrationSettings {
        max_iterations: 0,
        ..Default::default()
    };
    assert!(matches!(
        calibrate::calibrate(&m0, &train, &zero),
        Err(SensingError::Invalid {
            field: "max_iterations",
            ..
        })
    ));
    // A recording without one of the model's channels.
    let mut other = train.clone();
    other.channels[3] = "servo_42_mm".into();
    let e = m0.predict(&other).unwrap_err();
    assert!(e.to_string().contains("servo_5"), "{e}");
    let empty = train.filter(|_| false);
    assert!(matches!(
        calibrate::calibrate(&m0, &empty, &CalibrationSettings::default()),
        Err(SensingError::Empty { .. })
    ));
    // A malformed file names the row and the column.
    let text = std::fs::read_to_string(fixture("val.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    lines[5] = lines[5].replacen(',', ",x", 3);
    let e = Recording::parse(&lines.join("\n"), "val.csv", calibrate::Format::Ftdcr).unwrap_err();
    assert!(e.to_string().contains("row 6"), "{e}");
    // The parameter vector has its length checked.
    let mut m = m0.clone();
    assert!(matches!(
        m.set_parameters(&[0.0; 3]),
        Err(SensingError::DimensionMismatch { .. })
    ));
}

#[test]
fn cauchy_loss_fits_and_keeps_the_validation_figure() {
    let (train, val, w) = ftdcr();
    let m0 = Model::with_wiring(&ftdcr_nominal(), &w).unwrap();
    let s = CalibrationSettings {
        loss: Loss::Cauchy { scale: 3e-3 },
        ..Default::default()
    };
    let c = calibrate::calibrate(&m0, &train, &s).unwrap();
    assert_eq!(c.status, FitStatus::Converged);
    let v = c.model.evaluate(&val).unwrap();
    // The exploration found robust losses no better here; the fit must still be sound.
    assert!(
        v.rmse_aligned_m <= 6.5e-3,
        "val aligned {}",
        v.rmse_aligned_m
    );
}

#[test]
fn generic_csv_written_and_read_back_gives_the_same_recording() {
    let val = Recording::read_ftdcr(fixture("val.csv")).unwrap();
    let dir = std::env::temp_dir().join(format!("cc-sensing-cal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("val_generic.csv");
    val.write_csv(&path).unwrap();
    let back = Recording::read_csv(&path).unwrap();
    let any = Recording::read_any(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(back.len(), val.len());
    assert_eq!(back.labels, val.labels);
    assert_eq!(back, any);
    for (a, b) in back
        .commands
        .iter()
        .flatten()
        .zip(val.commands.iter().flatten())
    {
        assert_eq!(a, b);
    }
    for (a, b) in back.tips.iter().zip(&val.tips) {
        assert_eq!(a, b);
    }
}

#[test]
fn commands_for_a_tip_in_the_calibrated_model_reach_it() {
    let (train, _, w) = ftdcr();
    let mut m = Model::with_wiring(&ftdcr_nominal(), &w).unwrap();
    m.place_base(train.tips[0]);
    m.set_parameter(Group::Bending, 1, 1.5);
    m.set_parameter(Group::TendonCompliance, 0, 3.6e-6);
    m.set_parameter(Group::AxialCompliance, 0, 7.6e-7);
    // Targets the model itself reaches: the tips of recorded commands (a pair pattern and an
    // all-three-section pose, commands in actuator order).
    for s in [300, 900, 1500] {
        let one = train.filter({
            let mut i = 0;
            move |_| {
                i += 1;
                i == s + 1
            }
        });
        let target = m.predict(&one).unwrap()[0];
        let sol = m.solve_commands(target, 5e-5).unwrap();
        assert_eq!(
            sol.status,
            calibrate::CommandStatus::Converged,
            "sample {s}: {sol:?}"
        );
        assert!(sol.position_error < 1e-9);
        assert!(sol.tensions.iter().all(|&t| t > 0.0), "every tendon taut");
        // The answer, fed back through the model as a recording, lands on the target.
        let mut back = one.clone();
        for (k, &c) in w.channel_of_tendon.iter().enumerate() {
            back.commands[0][c] = sol.commands[k];
        }
        // No play in a one-sample recording: it is the same map.
        let tip = m.predict(&back).unwrap()[0];
        assert!((tip - target).norm() < 1e-9, "sample {s}");
    }
    // Out of reach: stalled, best commands returned, refusals for bad input.
    let far = m.solve_commands(Vector3::new(1.0, 0.0, 0.0), 5e-5).unwrap();
    assert_ne!(far.status, calibrate::CommandStatus::Converged);
    assert!(far.position_error.is_finite());
    assert!(
        m.solve_commands(Vector3::new(Real::NAN, 0.0, 0.0), 5e-4)
            .is_err()
    );
    assert!(m.solve_commands(Vector3::zeros(), -1e-3).is_err());
}

mod properties {
    use super::*;
    use proptest::prelude::{ProptestConfig, prop_assert, prop_assert_eq, prop_assume, proptest};

    /// A random two-section robot and recording: parameters drawn around the nominal values,
    /// commands a random walk with tendons going slack and taut.
    fn setup(seed: u64) -> (Model, Recording) {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let l = [rng.random_range(0.04..0.08), rng.random_range(0.04..0.08)];
        let nominal = calibrate::nominal_robot(&l, rng.random_range(0.003..0.006), 0.005).unwrap();
        let mut m = Model::new(&nominal).unwrap();
        let r = nominal.sections()[0].tendon_radius;
        m.set_parameter(Group::HoleAngle, 0, rng.random_range(-3.0..3.0));
        m.set_parameter(Group::HoleAngle, 1, rng.random_range(-3.0..3.0));
        m.set_parameter(Group::Bending, 1, rng.random_range(0.5..2.0));
        m.set_parameter(
            Group::TendonCompliance,
            0,
            rng.random_range(0.05..0.3) * r * r,
        );
        m.set_parameter(
            Group::AxialCompliance,
            0,
            rng.random_range(0.01..0.1) * r * r,
        );
        m.set_parameter(Group::BaseTilt, 0, rng.random_range(-0.05..0.05));
        m.set_parameter(Group::BaseTilt, 1, rng.random_range(-0.05..0.05));
        for k in 0..6 {
            m.set_parameter(Group::Offset, k, rng.random_range(-5e-4..5e-4));
            m.set_parameter(Group::Gain, k, rng.random_range(0.9..1.1));
            m.set_parameter(Group::Backlash, k, rng.random_range(1e-5..1e-4));
        }
        let mut d = [0.0; 6];
        let commands: Vec<Vec<Real>> = (0..40)
            .map(|_| {
                for v in d.iter_mut() {
                    *v = (*v + rng.random_range(-0.001..0.001_f64)).clamp(-0.002, 0.005);
                }
                d.to_vec()
            })
            .collect();
        let rec = Recording {
            source: "random".into(),
            timestamps: (0..40).map(|i| i as Real).collect(),
            labels: vec![String::new(); 40],
            channels: (0..6).map(|k| format!("a{k}_m")).collect(),
            commands,
            tips: vec![Vector3::zeros(); 40],
            orientations: None,
        };
        (m, rec)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// The analytic Jacobian against central differences at random parameters and
        /// commands (the tolerance as in the real-data test: 1e-5 of each column).
        #[test]
        fn jacobian_matches_differences_at_random_points(seed in 0u64..1_000_000) {
            let (m, rec) = setup(seed);
            let j = m.jacobian(&rec).unwrap();
            let p0 = m.parameters().to_vec();
            for i in 0..p0.len() {
                let h = 1e-6 * scale(&m, i);
                let mut mp = m.clone();
                let mut p = p0.clone();
                p[i] += h;
                mp.set_parameters(&p).unwrap();
                let tp = mp.predict(&rec).unwrap();
                p[i] -= 2.0 * h;
                mp.set_parameters(&p).unwrap();
                let tm = mp.predict(&rec).unwrap();
                let (mut err, mut norm) = (0.0, 0.0);
                for s in 0..rec.len() {
                    let fd = (tp[s] - tm[s]) / (2.0 * h);
                    for c in 0..3 {
                        err += (fd[c] - j[(3 * s + c, i)]).powi(2);
                        norm += fd[c].powi(2);
                    }
                }
                if norm > 0.0 {
                    let rel = (err / norm).sqrt();
                    prop_assert!(rel < 1e-5, "{}: {rel:.2e}", m.parameter_name(i));
                }
            }
        }

        /// solve_commands inverts the model on tips it reaches with every tendon taut: commands
        /// pulled 1–4 mm past their offsets. (A pose with a slack tendon needs that tension
        /// below the solve's minimum, whose common pull compresses the backbone a little: it is
        /// reached only to within that compression, tens of micrometres.)
        #[test]
        fn commands_reach_tips_the_model_produced(seed in 0u64..1_000_000) {
            let (m, mut rec) = setup(seed);
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed ^ 0x5eed);
            for row in rec.commands.iter_mut() {
                for (k, v) in row.iter_mut().enumerate() {
                    *v = m.parameter(Group::Offset, k) + rng.random_range(0.001..0.004);
                }
            }
            let tips = m.predict(&rec).unwrap();
            let shapes = m.shapes(&rec).unwrap();
            for s in [10, 25, 39] {
                prop_assume!(shapes[s].tensions.iter().all(|&t| t > 0.0));
                let sol = m.solve_commands(tips[s], 5e-5).unwrap();
                prop_assert_eq!(sol.status, calibrate::CommandStatus::Converged, "sample {}: {:?}", s, sol);
            }
        }
    }
}
