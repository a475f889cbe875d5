//! The seed table: entries in the limits, lookups nearest first, and seeded solves against
//! the forward model.

use cc_ik::{
    DlsSettings, IkError, IkTarget, SeedTable, SeedTableSettings, Seeding, solve_dls,
    solve_dls_seeded,
};
use cc_kinematics::proptest::configuration;
use cc_kinematics::{Real, Robot};
use proptest::prelude::*;
use std::sync::LazyLock;

static ROBOT: LazyLock<Robot> = LazyLock::new(Robot::origami_arm);
static TABLE: LazyLock<SeedTable> = LazyLock::new(|| {
    SeedTable::new(
        &ROBOT,
        &SeedTableSettings {
            entries: 4096,
            ..SeedTableSettings::default()
        },
    )
    .unwrap()
});

#[test]
fn every_entry_is_in_the_limits_and_the_table_is_deterministic() {
    for i in 0..TABLE.len() {
        ROBOT.check_limits(TABLE.entry(i).unwrap()).unwrap();
    }
    assert_eq!(TABLE.len(), 4096);
    assert!(TABLE.entry(4096).is_none());
    let again = SeedTable::new(&ROBOT, TABLE.settings()).unwrap();
    for i in (0..TABLE.len()).step_by(97) {
        assert_eq!(again.entry(i), TABLE.entry(i));
    }
    assert!(TABLE.spacing() > 0.0 && TABLE.spacing().is_finite());
}

#[test]
fn bad_table_settings_are_named() {
    let bad = SeedTableSettings {
        orientation_scale: Real::NAN,
        ..SeedTableSettings::default()
    };
    assert!(matches!(
        SeedTable::new(&ROBOT, &bad),
        Err(IkError::Setting {
            name: "orientation_scale",
            ..
        })
    ));
}

#[test]
fn a_table_of_another_robot_is_refused() {
    let other = Robot::wrap_arm();
    let q = ROBOT.mid_straight();
    let target = IkTarget::pose(ROBOT.tip_pose(&q).unwrap());
    let table = SeedTable::new(
        &other,
        &SeedTableSettings {
            entries: 16,
            ..SeedTableSettings::default()
        },
    )
    .unwrap();
    assert_eq!(
        solve_dls_seeded(&ROBOT, &target, &q, &DlsSettings::default(), &table),
        Err(IkError::SeedTableRobot)
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn lookups_come_nearest_first_and_the_entry_of_a_table_pose_finds_itself(
        i in 0usize..4096,
        q in configuration(&ROBOT),
    ) {
        // An entry's own pose: distance 0 to itself, so it is the first found.
        let own = IkTarget::pose(ROBOT.tip_pose(TABLE.entry(i).unwrap()).unwrap());
        let (seed, d) = TABLE.nearest(&own).unwrap();
        prop_assert!(d < 1e-12, "{d}");
        prop_assert_eq!(seed, TABLE.entry(i).unwrap());
        // Any target: the list is sorted, and every distance is the table's metric of the
        // entry's pose (recomputed from the forward model).
        let target = IkTarget::pose(ROBOT.tip_pose(&q).unwrap());
        let found = TABLE.nearest_n(&target, 4);
        prop_assert_eq!(found.len(), 4);
        for w in found.windows(2) {
            prop_assert!(w[0].1 <= w[1].1);
        }
        for (cfg, dist) in &found {
            ROBOT.check_limits(cfg).unwrap();
            let pose = ROBOT.tip_pose(cfg).unwrap();
            prop_assert!((TABLE.distance(&target, &pose) - dist).abs() < 1e-12);
        }
        // The nearest entry is not farther than the first of the list (both are lookups in
        // the same search space; the list re-ranks by the exact metric).
        prop_assert!(found[0].1 <= TABLE.nearest(&target).unwrap().1 + 1e-12);
    }

    #[test]
    fn seeded_and_unseeded_dls_reach_the_forward_model_of_any_configuration(
        q in configuration(&ROBOT),
    ) {
        let target = IkTarget::pose(ROBOT.tip_pose(&q).unwrap());
        let start = ROBOT.mid_straight();
        for seeding in [Seeding::Nearest, Seeding::Initial] {
            let s = DlsSettings { seeding, ..DlsSettings::default() };
            let sol = solve_dls(&ROBOT, &target, &start, &s).unwrap();
            ROBOT.check_limits(&sol.config).unwrap();
            // The residuals reported are the forward model's at the returned configuration.
            let (p, o) = cc_kinematics::math::pose_distance(
                &ROBOT.tip_pose(&sol.config).unwrap(),
                &target.pose,
            );
            prop_assert!((p - sol.position_error).abs() < 1e-12);
            prop_assert!((o - sol.orientation_error).abs() < 1e-12);
            if seeding == Seeding::Nearest {
                // A reachable target: reached within the cold-solve success tolerances of
                // RESULTS.md (1e-6 m, 1e-5 rad). Not always to the default 1e-7 m / 1e-6 rad
                // with status Converged: at degenerate shapes (the regression file's case:
                // two sections exactly straight, one at its minimum length) every start
                // crawls to about 4e-6 rad and stops at the iteration limit.
                prop_assert!(p < 1e-6 && o < 1e-5, "{:?} {p:.2e} {o:.2e}", sol.status);
            }
        }
    }
}
