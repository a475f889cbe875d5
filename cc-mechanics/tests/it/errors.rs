//! Bad input is an `Err` naming what to fix, never a panic; descriptions round-trip as JSON.

use cc_kinematics::{ExpCoords, Real, Vec3};
use cc_mechanics::{
    ArcSettings, CosseratSettings, ElasticRobot, LoadCase, MechanicsError, PointWrench,
    TendonRoute, arc_residual, shooting_residual, solve_arcs, solve_cosserat, unloaded_tensions,
};

fn field(e: MechanicsError) -> String {
    match e {
        MechanicsError::Parameter { name, .. } => name,
        other => panic!("not a parameter error: {other:?}"),
    }
}

#[test]
fn bad_robots_name_the_field() {
    let good = ElasticRobot::tdcr_benchmark().description().clone();
    let mut d = good.clone();
    d.sections[1].length = -0.2;
    assert_eq!(
        field(ElasticRobot::new(d).unwrap_err()),
        "sections[1].length [m]"
    );
    let mut d = good.clone();
    d.sections[0].stiffness.bending_x = 0.0;
    assert_eq!(
        field(ElasticRobot::new(d).unwrap_err()),
        "sections[0].stiffness.bending_x [N m^2]"
    );
    let mut d = good.clone();
    d.sections[0].mass_per_length = Real::NAN;
    assert_eq!(
        field(ElasticRobot::new(d).unwrap_err()),
        "sections[0].mass_per_length [kg/m]"
    );
    let mut d = good.clone();
    d.tendons[4].radius = 0.02;
    assert!(matches!(
        ElasticRobot::new(d).unwrap_err(),
        MechanicsError::TendonOutsideBody {
            tendon: 4,
            section: 0,
            ..
        }
    ));
    let mut d = good.clone();
    d.tendons.push(TendonRoute::straight(0.005, 0.0, 1, 2));
    assert!(matches!(
        ElasticRobot::new(d).unwrap_err(),
        MechanicsError::TendonSpan { tendon: 6, .. }
    ));
    let mut d = good.clone();
    d.sections.clear();
    assert_eq!(
        ElasticRobot::new(d).unwrap_err(),
        MechanicsError::NoSections
    );
    let mut d = good;
    d.base = cc_kinematics::Pose::from_parts(
        Vec3::zeros().into(),
        cc_kinematics::nalgebra::Rotation3::from_matrix_unchecked(
            cc_kinematics::nalgebra::Matrix3::identity() * 2.0,
        ),
    );
    assert_eq!(field(ElasticRobot::new(d).unwrap_err()), "base.rotation");
}

#[test]
fn bad_loads_and_settings_are_errors_in_every_solver() {
    let robot = ElasticRobot::tdcr_benchmark();
    let cases = [
        LoadCase::tensions(&[1.0; 5]),
        LoadCase::tensions(&[1.0, -1.0, 0.0, 0.0, 0.0, 0.0]),
        LoadCase::tensions(&[0.0; 6]).with_gravity(Vec3::new(0.0, Real::NAN, 0.0)),
        LoadCase::tensions(&[0.0; 6]).with_wrench(PointWrench::at_tip(
            Vec3::new(Real::INFINITY, 0.0, 0.0),
            Vec3::zeros(),
        )),
        LoadCase::tensions(&[0.0; 6]).with_wrench(PointWrench::along(
            0,
            0.25,
            Vec3::x(),
            Vec3::zeros(),
        )),
        LoadCase::tensions(&[0.0; 6]).with_wrench(PointWrench::at_section_end(
            2,
            Vec3::x(),
            Vec3::zeros(),
        )),
    ];
    let q = [ExpCoords::new(0.2, 0.0, 0.0); 2];
    for loads in &cases {
        assert!(
            solve_cosserat(&robot, loads, &CosseratSettings::default(), None).is_err(),
            "{loads:?}"
        );
        assert!(solve_arcs(&robot, loads, &ArcSettings::default(), None).is_err());
        assert!(shooting_residual(&robot, loads, &[4, 4], &Vec3::zeros()).is_err());
        assert!(arc_residual(&robot, loads, &q).is_err());
    }
    let ok = LoadCase::tensions(&[0.0; 6]);
    let bad = CosseratSettings {
        integration_tolerance: 0.0,
        ..CosseratSettings::default()
    };
    assert_eq!(
        field(solve_cosserat(&robot, &ok, &bad, None).unwrap_err()),
        "integration_tolerance"
    );
    let bad = CosseratSettings {
        fixed_steps: Some(0),
        ..CosseratSettings::default()
    };
    assert!(solve_cosserat(&robot, &ok, &bad, None).is_err());
    // A warm start of another robot, a configuration of the wrong length.
    let other = solve_cosserat(
        &ElasticRobot::spring_steel_rod(),
        &LoadCase::default(),
        &CosseratSettings::default(),
        None,
    )
    .unwrap();
    assert!(matches!(
        solve_cosserat(&robot, &ok, &CosseratSettings::default(), Some(&other)).unwrap_err(),
        MechanicsError::WarmStart {
            expected: 2,
            got: 1
        }
    ));
    assert!(unloaded_tensions(&robot, &q[..1]).is_err());
    // Helical tendons are the Cosserat model's only.
    let mut d = robot.description().clone();
    d.tendons[0].angle_rate = 1.0;
    let helical = ElasticRobot::new(d).unwrap();
    assert!(matches!(
        solve_arcs(&helical, &ok, &ArcSettings::default(), None).unwrap_err(),
        MechanicsError::Unsupported { .. }
    ));
    assert!(
        solve_cosserat(&helical, &ok, &CosseratSettings::default(), None)
            .unwrap()
            .converged()
    );
}

#[test]
fn absurd_loads_end_in_a_status_not_a_panic() {
    // 1000 N at the tip of a 0.7 mm nitinol rod: far beyond anything physical. The solver may or
    // may not find an equilibrium; it must return one of its statuses with a finite best iterate.
    let robot = ElasticRobot::tdcr_benchmark();
    let loads = LoadCase::tensions(&[0.0; 6]).with_wrench(PointWrench::at_tip(
        Vec3::new(1000.0, 0.0, -1000.0),
        Vec3::zeros(),
    ));
    let settings = CosseratSettings {
        max_continuation_steps: 8,
        max_iterations: 10,
        ..CosseratSettings::default()
    };
    let sol = solve_cosserat(&robot, &loads, &settings, None).expect("valid input");
    assert!(sol.base_moment.iter().all(|v| v.is_finite()));
}

#[test]
fn descriptions_and_load_cases_round_trip_as_json() {
    for name in cc_mechanics::PRESET_NAMES {
        let robot = ElasticRobot::preset(name).unwrap();
        let text = serde_json::to_string(&robot).unwrap();
        let back: ElasticRobot = serde_json::from_str(&text).unwrap();
        assert_eq!(back, robot, "{name}");
    }
    let loads = LoadCase::tensions(&[1.0, 2.0])
        .with_gravity(LoadCase::earth_gravity())
        .with_wrench(PointWrench::along(0, 0.1, Vec3::x(), Vec3::y()).with_offset(Vec3::z()));
    let text = serde_json::to_string(&loads).unwrap();
    assert_eq!(serde_json::from_str::<LoadCase>(&text).unwrap(), loads);
    // An invalid description is refused when read, with the field named.
    let mut v: serde_json::Value =
        serde_json::from_str(&serde_json::to_string(&ElasticRobot::origami_gen2()).unwrap())
            .unwrap();
    v["sections"][0]["length"] = serde_json::json!(-1.0);
    let err = serde_json::from_value::<ElasticRobot>(v)
        .unwrap_err()
        .to_string();
    assert!(err.contains("sections[0].length"), "{err}");
}
