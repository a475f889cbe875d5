//! Settings: every field is checked before a solve, and serialized settings may leave out
//! any field.

use cc_ik::{
    Cost, DlsSettings, IkError, IkTarget, ReachSettings, Seeding, Space, SqpSettings, Tolerances,
    Weights, solve_constrained, solve_dls,
};
use cc_kinematics::Robot;

/// The name of the setting an error blames, or `None` for any other outcome.
fn blamed<T>(r: Result<T, IkError>) -> Option<&'static str> {
    match r {
        Err(IkError::Setting { name, .. }) => Some(name),
        _ => None,
    }
}

#[test]
fn every_sqp_field_is_checked_before_solving() {
    let robot = Robot::origami_arm();
    let target = IkTarget::position([0.05, 0.0, 0.4]);
    let d = SqpSettings::default();
    let r = ReachSettings::default();
    let cases: Vec<(&str, SqpSettings)> = vec![
        (
            "trust_length",
            SqpSettings {
                trust_length: f64::NAN,
                ..d
            },
        ),
        (
            "trust_length",
            SqpSettings {
                trust_length: 0.0,
                ..d
            },
        ),
        (
            "trust_angle",
            SqpSettings {
                trust_angle: f64::INFINITY,
                ..d
            },
        ),
        (
            "trust_angle",
            SqpSettings {
                trust_angle: -0.1,
                ..d
            },
        ),
        (
            "step_tolerance",
            SqpSettings {
                step_tolerance: f64::NAN,
                ..d
            },
        ),
        (
            "step_tolerance",
            SqpSettings {
                step_tolerance: -1e-6,
                ..d
            },
        ),
        // Larger than the trust region: every capped step would look stationary.
        (
            "step_tolerance",
            SqpSettings {
                step_tolerance: 0.1,
                ..d
            },
        ),
        (
            "max_iterations",
            SqpSettings {
                max_iterations: 0,
                ..d
            },
        ),
        (
            "tolerances.position",
            SqpSettings {
                tolerances: Tolerances {
                    position: f64::NAN,
                    ..d.tolerances
                },
                ..d
            },
        ),
        (
            "tolerances.orientation",
            SqpSettings {
                tolerances: Tolerances {
                    orientation: 0.0,
                    ..d.tolerances
                },
                ..d
            },
        ),
        (
            "weights.position",
            SqpSettings {
                weights: Weights {
                    position: -1.0,
                    ..d.weights
                },
                ..d
            },
        ),
        (
            "weights.orientation",
            SqpSettings {
                weights: Weights {
                    orientation: f64::NAN,
                    ..d.weights
                },
                ..d
            },
        ),
        (
            "reach.singular_region",
            SqpSettings {
                reach: ReachSettings {
                    singular_region: 0.0,
                    ..r
                },
                ..d
            },
        ),
        (
            "reach.damping_max",
            SqpSettings {
                reach: ReachSettings {
                    damping_max: f64::NAN,
                    ..r
                },
                ..d
            },
        ),
        (
            "reach.damping_error_scale",
            SqpSettings {
                reach: ReachSettings {
                    damping_error_scale: f64::INFINITY,
                    ..r
                },
                ..d
            },
        ),
        (
            "reach.max_iterations",
            SqpSettings {
                reach: ReachSettings {
                    max_iterations: 0,
                    ..r
                },
                ..d
            },
        ),
        (
            "reach.max_length_step",
            SqpSettings {
                reach: ReachSettings {
                    max_length_step: f64::INFINITY,
                    ..r
                },
                ..d
            },
        ),
        (
            "reach.max_angle_step",
            SqpSettings {
                reach: ReachSettings {
                    max_angle_step: -0.4,
                    ..r
                },
                ..d
            },
        ),
    ];
    for (name, s) in cases {
        for cost in [Cost::PoseError, Cost::MinCurvature, Cost::MinStep] {
            let s = SqpSettings { cost, ..s };
            assert_eq!(blamed(s.validate()), Some(name), "{s:?}");
            let solved = solve_constrained(&robot, &target, &robot.mid_straight(), None, &s);
            assert_eq!(blamed(solved), Some(name), "{cost:?}");
        }
    }
    // Edges that are allowed: a zero step tolerance (never stop on the step size) and a step
    // tolerance equal to the trust region.
    for s in [
        SqpSettings {
            step_tolerance: 0.0,
            ..d
        },
        SqpSettings {
            step_tolerance: 0.03,
            ..d
        },
    ] {
        s.validate().unwrap();
    }
    d.validate().unwrap();
}

#[test]
fn every_dls_field_is_checked_before_solving() {
    let robot = Robot::origami_arm();
    let target = IkTarget::position([0.05, 0.0, 0.4]);
    let d = DlsSettings::default();
    let cases: Vec<(&str, DlsSettings)> = vec![
        (
            "singular_region",
            DlsSettings {
                singular_region: f64::NAN,
                ..d
            },
        ),
        (
            "damping_max",
            DlsSettings {
                damping_max: 0.0,
                ..d
            },
        ),
        (
            "damping_error_scale",
            DlsSettings {
                damping_error_scale: -1.0,
                ..d
            },
        ),
        (
            "max_iterations",
            DlsSettings {
                max_iterations: 0,
                ..d
            },
        ),
        (
            "max_length_step",
            DlsSettings {
                max_length_step: -0.02,
                ..d
            },
        ),
        (
            "max_angle_step",
            DlsSettings {
                max_angle_step: f64::INFINITY,
                ..d
            },
        ),
        (
            "seed_iterations",
            DlsSettings {
                seed_iterations: 0,
                ..d
            },
        ),
        (
            "tolerances.position",
            DlsSettings {
                tolerances: Tolerances {
                    position: 0.0,
                    ..d.tolerances
                },
                ..d
            },
        ),
        (
            "weights.orientation",
            DlsSettings {
                weights: Weights {
                    orientation: f64::NAN,
                    ..d.weights
                },
                ..d
            },
        ),
    ];
    for (name, s) in cases {
        assert_eq!(blamed(s.validate()), Some(name));
        assert_eq!(
            blamed(solve_dls(&robot, &target, &robot.mid_straight(), &s)),
            Some(name)
        );
    }
    // Zero restarts is a valid choice.
    DlsSettings { restarts: 0, ..d }.validate().unwrap();
}

#[test]
fn the_reach_phase_has_the_dls_defaults_and_no_tolerances_of_its_own() {
    let d = DlsSettings::default();
    assert_eq!(ReachSettings::default(), ReachSettings::from(d));
    let custom = DlsSettings {
        space: Space::Arc,
        singular_region: 0.02,
        damping_max: 0.07,
        damping_error_scale: 0.03,
        max_iterations: 30,
        restarts: 3,
        seeding: Seeding::Initial,
        seed_iterations: 7,
        tolerances: Tolerances {
            position: 1e-6,
            orientation: 1e-5,
        },
        weights: Weights {
            position: 2.0,
            orientation: 0.5,
        },
        max_length_step: 0.01,
        max_angle_step: 0.2,
    };
    assert_eq!(
        ReachSettings::from(custom).dls(custom.tolerances, custom.weights),
        custom
    );
}

#[test]
fn serialized_settings_may_leave_out_any_field() {
    assert_eq!(
        serde_json::from_str::<SqpSettings>("{}").unwrap(),
        SqpSettings::default()
    );
    assert_eq!(
        serde_json::from_str::<DlsSettings>("{}").unwrap(),
        DlsSettings::default()
    );
    let s: SqpSettings = serde_json::from_str(
        r#"{"cost":"pose-error","trust_angle":0.3,"tolerances":{"position":1e-6},"reach":{"space":"arc"}}"#,
    )
    .unwrap();
    let d = SqpSettings::default();
    assert_eq!(
        s,
        SqpSettings {
            cost: Cost::PoseError,
            trust_angle: 0.3,
            tolerances: Tolerances {
                position: 1e-6,
                ..d.tolerances
            },
            reach: ReachSettings {
                space: Space::Arc,
                ..d.reach
            },
            ..d
        }
    );
    let back: SqpSettings = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
    assert_eq!(back, s);
    let w: DlsSettings = serde_json::from_str(r#"{"weights":{"orientation":0.5}}"#).unwrap();
    assert_eq!(
        w.weights,
        Weights {
            orientation: 0.5,
            ..Weights::default()
        }
    );
}
