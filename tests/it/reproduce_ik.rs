//! The reproduction of chapters 2.3 and 3.3–3.4 (`cc_toolkit::reproduce::{kinematics, ik}`):
//! the printed formulas it keeps, and the figures its studies print in `RESULTS.md`.

use cc_toolkit::kinematics::{ArcParams, DEFAULT_TENDON_ANGLES, TendonMap};
use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::ik::{
    COLD_REQUIRED_SUCCESS, ColdStartSettings, DISSERTATION_REDUCTION, FeedbackSettings,
    SAME_PATH_JERKINESS, cold_start_section, cold_start_targets, feedback_section,
    pick_and_place_section, pick_and_place_targets, run_cold_start, run_feedback,
    run_pick_and_place,
};
use cc_toolkit::reproduce::kinematics::{
    arc_from_tendons_eq_2_1, measure_tendon_inverse, study_section, tendon_inverse_near_straight,
};

#[test]
fn eq_2_1_to_2_3_agree_but_lose_digits_near_straight() {
    let sec = study_section();
    assert_eq!(sec.tendon_angles, DEFAULT_TENDON_ANGLES);
    let map = TendonMap::new(&sec);
    // Far from straight both are exact to rounding.
    let arc = ArcParams::new(0.14, 6.0, 2.0);
    let l = map.lengths(&arc);
    let diss = arc_from_tendons_eq_2_1(l, sec.tendon_radius);
    let ours = map.arc(l).unwrap().to_arc();
    assert!((diss.curvature - arc.curvature).abs() < 1e-12);
    assert!((diss.bend_direction - arc.bend_direction).abs() < 1e-12);
    assert!((ours.curvature - arc.curvature).abs() < 1e-12);
    // At θ = 1e-9 the square root of the cancelling sum of squares loses about half the
    // digits: its θ error is of order √ε · l / r ≈ 1e-8 · 0.14 / 0.04, ours stays at ε l / r.
    let tiny = ArcParams::from_bend_angle(0.14, 1e-9, 0.5);
    let l = map.lengths(&tiny);
    let diss = arc_from_tendons_eq_2_1(l, sec.tendon_radius);
    let ours = map.arc(l).unwrap();
    let ours_err = (ours.bend_angle() - 1e-9).abs();
    let diss_err = (diss.bend_angle() - 1e-9).abs();
    assert!(ours_err < 1e-14, "ours {ours_err:e}");
    assert!(diss_err > 1e-11, "eq. 2.2 {diss_err:e}");
}

#[test]
fn the_printed_inverse_loses_twice_the_digits_near_straight() {
    let study = measure_tendon_inverse().unwrap();
    let r = study.tendon_radius;
    assert_eq!(study.rows.len(), 13);
    for row in &study.rows {
        // The closed form keeps every digit the lengths hold: its error bound, 64 ε s / r,
        // costs at most log10(64) < 2 digits against ε s / r.
        assert!(row.closed_form_error <= study.closed_form_bound());
        assert!(row.printed_error <= study.printed_bound());
        assert!(
            row.closed_form_digits() >= row.held_digits(r) - 2.0,
            "θ = {:e}: {:.1} of {:.1}",
            row.bend,
            row.closed_form_digits(),
            row.held_digits(r)
        );
        // The printed one has relative error k ε (s / r θ)², k of order the rounding of its
        // sum of squares (0.1): keeping more than 2 × held − 13 digits would need k < 2e-3.
        let held = row.held_digits(r);
        if (8.0..=14.5).contains(&held) {
            assert!(
                row.printed_digits() <= 2.0 * held - 13.0,
                "θ = {:e}: {:.2} digits, {held:.2} held",
                row.bend,
                row.printed_digits()
            );
        }
        // Far from straight (θ ≥ 0.1, the lengths hold 14+ digits) both agree to 1e-12.
        if row.bend >= 0.1 {
            assert!(row.printed_error < 1e-12 && row.closed_form_error < 1e-12);
        }
    }
    // Below θ ≈ √ε s / r ≈ 5e-8 rad the printed form returns rounding noise: no digit left.
    for row in study.rows.iter().filter(|row| row.bend <= 1e-9) {
        assert!(row.printed_digits() < 1.0, "θ = {:e}", row.bend);
    }
    // The section renders, with its claims checked.
    let section = tendon_inverse_near_straight(&Options::default()).unwrap();
    assert!(section.body.contains("| 1e-9 |"), "{}", section.body);
    assert!(section.plots.is_empty());
    assert_eq!(
        section.command,
        "cargo run --release --example reproduce -- kinematics"
    );
}

#[test]
fn the_kinematics_study_draws_its_picture() {
    let dir = std::env::temp_dir().join(format!("cc-reproduce-kin-{}", std::process::id()));
    let opts = Options {
        plots: Some(dir.clone()),
    };
    let sections = cc_toolkit::reproduce::kinematics::sections(&opts).unwrap();
    assert_eq!(sections.len(), 1);
    for name in &sections[0].plots {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("TendonMap::arc"),
            "{name}"
        );
    }
    assert_eq!(sections[0].plots, ["kinematics_tendon_inverse.svg"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A fresh directory for a study's pictures.
fn plot_dir(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("cc-reproduce-{name}-{}", std::process::id()))
}

#[test]
fn pick_and_place_figures() {
    let targets = pick_and_place_targets();
    assert_eq!(targets.len(), 6 * 25 + 1);
    let study = run_pick_and_place(1).unwrap();
    assert_eq!(study.runs.len(), 5);
    let tol = cc_toolkit::ik::Tolerances::default();
    for run in &study.runs {
        // Every method converges at every step (bad damping too), inside the limits, to the
        // solvers' tolerances.
        assert_eq!(run.converged(), targets.len(), "{}", run.method);
        assert!(run.max_position_error() < tol.position, "{}", run.method);
        assert!(
            run.max_orientation_error() < tol.orientation,
            "{}",
            run.method
        );
        for s in &run.trajectory.steps {
            study.robot.check_limits(&s.config).unwrap();
        }
    }
    let jerk = |i: usize| study.runs[i].trajectory.jerkiness;
    // Both DLS, Cost 1 and Cost 3 (runs 0, 1, 2, 4) follow one tendon path; Cost 2 (run 3)
    // trades smoothness for curvature.
    for i in [1, 2, 4] {
        assert!((jerk(i) - jerk(0)).abs() <= SAME_PATH_JERKINESS, "{i}");
    }
    assert!(jerk(3) > 1.5 * jerk(0), "{} vs {}", jerk(3), jerk(0));
    // Bad damping is costly, not unstable.
    assert!(study.runs[1].mean_iterations() > 10.0 * study.runs[0].mean_iterations());
    // The section checks the same claims and draws Fig. 3.6's panels.
    let dir = plot_dir("pick");
    let opts = Options {
        plots: Some(dir.clone()),
    };
    let section = pick_and_place_section(&study, &opts).unwrap();
    assert_eq!(section.plots, ["ik_pick_and_place_tendons.svg"]);
    let svg = std::fs::read_to_string(dir.join(&section.plots[0])).unwrap();
    assert!(svg.contains("Cost 3: min step") && svg.contains("module 3 l3"));
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(
        section.body.contains("| Cost 2: min curvature | 151/151 |"),
        "{}",
        section.body
    );
    assert_eq!(
        section.command,
        "cargo run --release --example reproduce -- ik"
    );
}

#[test]
fn feedback_figures() {
    let settings = FeedbackSettings::default();
    let study = run_feedback(&settings).unwrap();
    let ticks = settings.waypoints * settings.ticks_per_waypoint;
    assert_eq!(study.open.position_errors.len(), ticks);
    assert_eq!(study.closed.orientation_errors.len(), ticks);
    // The model error is large enough to matter open loop (millimetres), and feedback cuts
    // both errors at least as much as on the dissertation's robot.
    assert!(
        study.open.rms_position() > 1e-3,
        "{}",
        study.open.rms_position()
    );
    let (p, r) = DISSERTATION_REDUCTION;
    assert!(
        study.position_reduction() >= p,
        "{}",
        study.position_reduction()
    );
    assert!(
        study.orientation_reduction() >= r,
        "{}",
        study.orientation_reduction()
    );
    // Seeded: the same run again gives the same errors.
    assert_eq!(run_feedback(&settings).unwrap(), study);
    let dir = plot_dir("feedback");
    let opts = Options {
        plots: Some(dir.clone()),
    };
    let section = feedback_section(&study, &settings, &opts).unwrap();
    assert_eq!(section.plots, ["ik_feedback_errors.svg"]);
    let svg = std::fs::read_to_string(dir.join(&section.plots[0])).unwrap();
    assert!(svg.contains("closed loop") && svg.contains("tip orientation error"));
    std::fs::remove_dir_all(&dir).unwrap();
    // Settings that do not fit the arm are errors, not panics.
    let bad = FeedbackSettings {
        radius_factors: vec![1.0; 2],
        ..FeedbackSettings::default()
    };
    assert!(run_feedback(&bad).is_err());
    let bad = FeedbackSettings {
        waypoints: 1,
        ..FeedbackSettings::default()
    };
    assert!(run_feedback(&bad).is_err());
}

#[test]
fn cold_start_figures() {
    // The RESULTS.md configuration: 1000 targets, seed 1, eight methods, 3 solves per target.
    // The heaviest test here (24000 solves).
    let study = run_cold_start(&ColdStartSettings::default()).unwrap();
    assert_eq!(study.targets.len(), 1000);
    assert_eq!(study.runs.len(), 8);
    assert_eq!(COLD_REQUIRED_SUCCESS, 1.0);
    for run in &study.runs {
        // The success rate RESULTS.md prints: every target, every method and space.
        assert_eq!(
            run.successes, 1000,
            "{} {:?}: {:?}",
            run.method, run.space, run.misses
        );
        assert!(run.misses.is_empty());
        // The deterministic side of the tail (timings are not asserted): at most 1 % of the
        // targets need a restart (the DLS used 109–135 restarts over these targets),
        // and no solve takes more iterations than three attempts from table entries
        // (`seed_iterations` = 12 each) and a full SQP phase (`max_iterations` = 40).
        assert!(
            run.restarts <= 10,
            "{} {:?}: {}",
            run.method,
            run.space,
            run.restarts
        );
        assert!(
            run.max_iterations() <= 3 * 12 + 40,
            "{} {:?}: {}",
            run.method,
            run.space,
            run.max_iterations()
        );
        assert_eq!(run.target_iterations.iter().sum::<usize>(), run.iterations);
    }
    // The section checks its claims on this run.
    let section = cold_start_section(&study, &Options::default()).unwrap();
    assert!(
        section.body.contains("| dls | tendon | 100.0 % | – |"),
        "{}",
        section.body
    );
    assert!(section.body.contains("fastest of 3 identical solves"));
    // The targets are the seeded forward kinematics of in-limit configurations.
    let again = cold_start_targets(&study.robot, 3, 1).unwrap();
    assert_eq!(again[..], study.targets[..3]);
}
