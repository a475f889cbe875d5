//! Wrapping, the contact model, the descriptor and the classifier.

use cc_kinematics::nalgebra::{Matrix3, Rotation3, Translation3, Vector3};
use cc_kinematics::{ArcParams, Pose, Robot, SectionShape};
use cc_planning::classify::{
    ClassifyError, Confusion, Perturbation, ShapeClassifier, SvmSettings, WrapDatasetSettings,
    simulate_dataset,
};
use cc_planning::collision::{ObstacleShape, Scene, robot_capsules_with};
use cc_planning::descriptor::{ChordHistogram, DescriptorSettings};
use cc_planning::objects::ObjectFamilies;
use cc_planning::wrap::extrapolate;
use cc_planning::{
    ObjectClass, ObjectSpec, PlanError, WrapMode, WrapObject, WrapProblem, WrapSettings, WrapStop,
};
use proptest::prelude::*;
use rand::SeedableRng;

fn rng(seed: u64) -> rand::rngs::StdRng {
    rand::rngs::StdRng::seed_from_u64(seed)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The refitted arc ends exactly where the tip was pushed: `p + d t`.
    #[test]
    fn extrapolation_lands_on_the_tangent(s in 0.05..0.2f64, th in 0.0..1.5f64, d in 0.0..0.02f64) {
        let (s1, th1) = extrapolate(s, th, d);
        let old = ArcParams::from_bend_angle(s, th, 0.0).transform();
        let new = ArcParams::from_bend_angle(s1, th1, 0.0).transform();
        let want = old.translation.vector + d * old.rotation.matrix().column(2);
        prop_assert!((new.translation.vector - want).norm() < 1e-12 * (1.0 + s));
        prop_assert!(s1 >= s - 1e-12);
    }

    /// The descriptor describes the shape, not where the arm is: moving the base leaves it.
    #[test]
    fn descriptor_is_rigid_motion_invariant(
        angles in prop::array::uniform3(-3.0..3.0f64),
        t in prop::array::uniform3(-1.0..1.0f64),
        bends in prop::array::uniform3(0.0..1.5f64),
    ) {
        let robot = Robot::wrap_arm();
        let q: Vec<ArcParams> = bends.iter().map(|&b| ArcParams::from_bend_angle(0.12, b, 0.4)).collect();
        let mut d = robot.description().clone();
        d.base = Pose::from_parts(
            Translation3::from(Vector3::from(t)),
            Rotation3::from_euler_angles(angles[0], angles[1], angles[2]),
        );
        let moved = Robot::new(d).unwrap();
        let mut a = ChordHistogram::for_robot(DescriptorSettings::default(), &robot, 0).unwrap();
        let mut b = ChordHistogram::for_robot(DescriptorSettings::default(), &moved, 0).unwrap();
        a.add_shape(&robot, &q, 0).unwrap();
        b.add_shape(&moved, &q, 0).unwrap();
        for (x, y) in a.descriptor().iter().zip(b.descriptor()) {
            // Angles from acos of unit dot products: about 1e-8 rad of round-off near 0 and π.
            prop_assert!((x - y).abs() < 1e-6);
        }
        let sum: f64 = a.descriptor().iter().sum();
        prop_assert!((sum - 1.0).abs() < 1e-12);
    }
}

#[test]
fn straight_arm_descriptor_sits_in_the_zero_angle_bins() {
    let robot = Robot::wrap_arm();
    let q = vec![ArcParams::straight(0.1); 3];
    let s = DescriptorSettings::default();
    let mut h = ChordHistogram::for_robot(s, &robot, 0).unwrap();
    h.add_shape(&robot, &q, 0).unwrap();
    let d = h.descriptor();
    // Bin (l, a, b) = (l·na + a)·na + b: all mass at a = b = 0.
    let na = s.angle_bins;
    let off: f64 = d
        .iter()
        .enumerate()
        .filter(|(i, _)| i % (na * na) != 0)
        .map(|(_, v)| v)
        .sum();
    assert!(off < 1e-12, "{off}");
    // 11 samples per section, ends of consecutive sections distinct (10 mm connectors).
    assert_eq!(h.chords(), 33 * 32 / 2);
}

#[test]
fn circle_chords_make_equal_angles() {
    // On one circular arc every chord makes the same angle with both end tangents.
    let robot = Robot::new(cc_kinematics::RobotDescription {
        name: None,
        base: Pose::identity(),
        sections: vec![cc_kinematics::Section {
            connector: Pose::identity(),
            ..cc_kinematics::Section::wrap_arm_section()
        }],
        actuation: None,
    })
    .unwrap();
    let s = DescriptorSettings {
        angle_bins: 12,
        ..DescriptorSettings::default()
    };
    let mut h = ChordHistogram::for_robot(s, &robot, 0).unwrap();
    h.add_shape(&robot, &[ArcParams::from_bend_angle(0.14, 1.4, 0.0)], 0)
        .unwrap();
    let d = h.descriptor();
    let na = s.angle_bins;
    // Soft binning spreads a vote over neighbouring bins, at most one bin off the diagonal.
    let off: f64 = d
        .iter()
        .enumerate()
        .filter(|(i, _)| {
            let (a, b) = ((i / na) % na, i % na);
            a.abs_diff(b) > 1
        })
        .map(|(_, v)| v)
        .sum();
    assert!(off < 1e-12, "{off}");
}

#[test]
fn objects_fit_their_bounding_boxes_and_refuse_bad_sizes() {
    let mut r = rng(5);
    let fam = ObjectFamilies::default();
    for class in ObjectClass::ALL {
        for _ in 0..10 {
            let spec = fam.sample(class, &mut r);
            let [x, y, z] = spec.size();
            let scene = Scene::new(vec![
                WrapObject::new(spec.clone())
                    .obstacle_at(Pose::identity())
                    .unwrap(),
            ])
            .unwrap();
            // Points just outside the bounding box are outside the object...
            for p in [
                [x / 2.0 + 1e-3, 0.0, z / 2.0],
                [0.0, y / 2.0 + 1e-3, z / 2.0],
                [0.0, 0.0, z + 1e-3],
                [0.0, 0.0, -1e-3],
            ] {
                assert!(!scene.contains(&p.into()), "{spec:?} reaches {p:?}");
            }
            // ...and its centre line at mid height is inside.
            let inside = if class == ObjectClass::Teapot {
                [-0.025 * x, 0.0, 0.4 * z]
            } else {
                [0.0, 0.0, z / 2.0]
            };
            assert!(scene.contains(&inside.into()), "{spec:?}");
        }
    }
    let bad = ObjectSpec::Bottle {
        diameter: -0.08,
        height: 0.2,
        neck: None,
    };
    assert!(matches!(bad.shape(), Err(PlanError::Obstacle { .. })));
    let nan = ObjectSpec::Box {
        size: [0.1, f64::NAN, 0.1],
    };
    assert!(nan.validate().is_err());
    let json = serde_json::json!({"kind": "teapot", "size": [0.24, 0.18, 0.21], "pose": null});
    let o: WrapObject = serde_json::from_value(json).unwrap();
    assert_eq!(
        o.spec,
        ObjectSpec::Teapot {
            size: [0.24, 0.18, 0.21]
        }
    );
    assert!(
        serde_json::from_value::<WrapObject>(
            serde_json::json!({"kind": "vase", "size": [1, 1, 1]})
        )
        .is_err()
    );
}

/// Every recorded actual shape is free of the object (contact stops, never penetrates),
/// contact never carries a bend past its command, lengths are realised (or stopped short by
/// the object), and every command is within the section limits.
fn check_wrap_physics(p: &WrapProblem, w: &cc_planning::Wrap) {
    let scene = Scene::new(vec![p.obstacle().clone()]).unwrap();
    let robot = p.robot();
    for (k, st) in w.steps.iter().enumerate() {
        let caps = robot_capsules_with(
            robot,
            &st.actual,
            &Pose::identity(),
            p.settings().capsules_per_module,
        )
        .unwrap();
        assert!(
            scene.first_collision(&caps).is_none(),
            "step {k} penetrates"
        );
        robot.check_limits(&st.commanded).unwrap();
        robot.check_limits(&st.actual).unwrap();
        for (i, (c, a)) in st.commanded.iter().zip(&st.actual).enumerate() {
            // The length is realised, unless the object is in the way of the length change
            // itself: then the section stopped between its previous and commanded lengths.
            if (c.length - a.length).abs() > 1e-12 {
                let before = w.steps[k.saturating_sub(1)].actual[i].length;
                let (lo, hi) = (before.min(c.length), before.max(c.length));
                assert!(
                    k > 0 && (lo - 1e-12..=hi + 1e-12).contains(&a.length),
                    "step {k} section {i}: length {} outside [{lo}, {hi}]",
                    a.length
                );
            }
            // Contact only holds a bend back (between the previous and the commanded bend)
            // or pushes it back (beyond the previous, away from the command, possibly
            // through straight to the other side); it never carries it past the command.
            // In bend vectors θ(cos φ, sin φ), all on the section's wrap-plane line:
            // (a − c)·(p − c) ≥ 0.
            if k > 0 {
                let bend = |q: &ArcParams| {
                    let e = q.to_exp();
                    Vector3::new(e.u, e.v, 0.0)
                };
                let prev = &w.steps[k - 1].actual[i];
                let (a_, c_, p_) = (bend(a), bend(c), bend(prev));
                assert!(
                    (a_ - c_).dot(&(p_ - c_)) >= -1e-12,
                    "step {k} section {i}: {a:?} carried past {c:?} from {prev:?}"
                );
            }
        }
    }
}

/// Three objects of each family, drawn (seeded) from the default families' size ranges.
fn sampled_objects() -> Vec<(String, ObjectSpec)> {
    let mut r = rng(9);
    let families = ObjectFamilies::default();
    let mut out = Vec::new();
    for class in ObjectClass::ALL {
        for k in 0..3 {
            out.push((
                format!("{}{k}", class.name()),
                families.sample(class, &mut r),
            ));
        }
    }
    out
}

#[test]
fn wraps_of_every_family_are_physical() {
    for mode in [WrapMode::Planar, WrapMode::Spatial] {
        let robot = if mode == WrapMode::Planar {
            Robot::wrap_arm()
        } else {
            Robot::wrap_arm_4()
        };
        for (name, spec) in sampled_objects() {
            let p = WrapProblem::new(
                robot.clone(),
                &WrapObject::new(spec),
                mode,
                WrapSettings::default(),
            )
            .unwrap();
            let wraps = p
                .wraps(if mode == WrapMode::Planar { 1 } else { 2 }, &mut rng(1))
                .unwrap();
            for w in &wraps {
                assert_ne!(w.stop, WrapStop::StepLimit, "{name}");
                assert!(
                    w.steps.iter().any(|s| s.contacts.iter().any(|&c| c)),
                    "{name} never touched"
                );
                check_wrap_physics(&p, w);
            }
        }
    }
}

/// A random object of `class` with evaluation noise and any yaw, wrapped by a trial
/// (planar on the 3-section arm, or spatial on the 4-section arm), and the problem of the
/// placed object, to check the trial's wraps against.
fn random_trial(
    seed: u64,
    class: ObjectClass,
    spatial: bool,
) -> (
    WrapProblem,
    cc_planning::classify::Trial,
    WrapDatasetSettings,
) {
    let (robot, settings) = if spatial {
        (Robot::wrap_arm_4(), WrapDatasetSettings::spatial())
    } else {
        (Robot::wrap_arm(), WrapDatasetSettings::default())
    };
    let noise = Perturbation {
        yaw_spread: std::f64::consts::PI,
        ..Perturbation::evaluation()
    };
    let mut r = rng(seed);
    let spec = ObjectFamilies::default().sample(class, &mut r);
    let object = WrapObject::new(spec.clone());
    let t = cc_planning::classify::trial(&robot, &object, &settings, &noise, &mut r).unwrap();
    let placed = WrapObject {
        spec,
        pose: Some(t.pose),
    };
    let p = WrapProblem::new(robot, &placed, settings.mode, settings.wrap).unwrap();
    (p, t, settings)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Random objects of every family, perturbed poses and sensor misses: the contact model
    /// still never lets the arm into the object, and the planner always ends.
    #[test]
    fn random_wraps_are_physical(seed in 0u64..1000, class in 0usize..3, spatial in any::<bool>()) {
        let (p, t, settings) = random_trial(seed, ObjectClass::ALL[class], spatial);
        prop_assert_eq!(t.wraps.len(), settings.wraps);
        for w in &t.wraps {
            prop_assert!(w.stop != WrapStop::StepLimit);
            prop_assert!(w.steps.len() >= 2);
            check_wrap_physics(&p, w);
        }
        let sum: f64 = t.descriptor.iter().sum();
        prop_assert!((sum - 1.0).abs() < 1e-9);
    }
}

#[test]
fn missed_touches_make_commands_run_ahead_of_the_arm() {
    let spec = ObjectSpec::Bottle {
        diameter: 0.08,
        height: 0.24,
        neck: None,
    };
    let mut s = WrapSettings::default();
    s.touch.miss_probability = 1.0;
    let p = WrapProblem::new(
        Robot::wrap_arm(),
        &WrapObject::new(spec),
        WrapMode::Planar,
        s,
    )
    .unwrap();
    let w = p.wrap(None, &mut rng(2)).unwrap();
    check_wrap_physics(&p, &w);
    assert!(w.steps.iter().all(|st| st.sensed.iter().all(|&x| !x)));
    assert!(w.steps.iter().any(|st| st.contacts.iter().any(|&x| x)));
    assert_ne!(w.stop, WrapStop::StepLimit);
    // Blind, the planner commands every section to its limits; the object stops the arm.
    let last = w.last();
    for (c, sec) in last.commanded.iter().zip(p.robot().sections()) {
        assert!((c.length - sec.length_max).abs() < 1e-12);
        assert!((c.bend_angle() - sec.bend_limit_at(sec.length_max)).abs() < 1e-9);
    }
    let gap: f64 = last
        .commanded
        .iter()
        .zip(&last.actual)
        .map(|(c, a)| c.bend_angle() - a.bend_angle())
        .sum();
    assert!(gap > 0.1, "{gap}");
}

#[test]
fn bad_wrap_input_is_refused() {
    let spec = ObjectSpec::Box {
        size: [0.2, 0.2, 0.2],
    };
    // An object on top of the arm.
    let on_arm = WrapObject {
        spec: spec.clone(),
        pose: Some(Pose::identity()),
    };
    assert!(matches!(
        WrapProblem::new(
            Robot::wrap_arm(),
            &on_arm,
            WrapMode::Planar,
            WrapSettings::default()
        ),
        Err(PlanError::StartCollision { .. })
    ));
    let s = WrapSettings {
        bend_step: f64::NAN,
        ..WrapSettings::default()
    };
    assert!(matches!(
        WrapProblem::new(
            Robot::wrap_arm(),
            &WrapObject::new(spec.clone()),
            WrapMode::Planar,
            s
        ),
        Err(PlanError::Setting {
            name: "bend_step",
            ..
        })
    ));
    let mut s = WrapSettings::default();
    s.touch.miss_probability = 1.5;
    assert!(
        WrapProblem::new(
            Robot::wrap_arm(),
            &WrapObject::new(spec.clone()),
            WrapMode::Planar,
            s
        )
        .is_err()
    );
    assert!(
        WrapProblem::new(
            Robot::origami_gen2(),
            &WrapObject::new(spec),
            WrapMode::Spatial,
            WrapSettings::default()
        )
        .is_err()
    );
    let shape = ObstacleShape::Convex {
        points: vec![[0.0; 3]; 3],
    };
    assert!(
        Scene::new(vec![cc_planning::collision::Obstacle {
            name: "flat".into(),
            pose: Pose::identity(),
            shape
        }])
        .is_err()
    );
}

#[test]
fn wrap_settings_read_missing_fields_as_defaults_and_validate() {
    let s: WrapSettings =
        serde_json::from_str(r#"{"bend_step": 0.1, "touch": {"placement": "distal"}}"#).unwrap();
    let mut want = WrapSettings {
        bend_step: 0.1,
        ..WrapSettings::default()
    };
    want.touch.placement = cc_planning::TouchPlacement::Distal;
    assert_eq!(s, want);
    assert!(s.validate().is_ok());
    // Every rule names its field.
    let mut bad = WrapSettings::default();
    bad.touch.placement = cc_planning::TouchPlacement::Fraction(1.5);
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("touch.placement") && e.contains("1.5"), "{e}");
    let e = WrapSettings {
        max_steps: 0,
        ..WrapSettings::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("max_steps"), "{e}");
    let e = WrapSettings {
        lift_angle: f64::INFINITY,
        ..WrapSettings::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("lift_angle"), "{e}");
}

#[test]
fn classifier_learns_saves_and_refuses() {
    let robot = Robot::wrap_arm();
    let settings = WrapDatasetSettings::default();
    let train = simulate_dataset(
        &robot,
        &ObjectFamilies::default(),
        [6, 6, 4],
        &settings,
        &Perturbation::none(),
        11,
        |_, _| {},
    )
    .unwrap();
    let model = ShapeClassifier::train_on(
        &train,
        settings,
        Some(robot.description().clone()),
        SvmSettings::default(),
    )
    .unwrap();
    let test = simulate_dataset(
        &robot,
        &ObjectFamilies::default(),
        [6, 6, 6],
        &settings,
        &Perturbation::none(),
        12,
        |_, _| {},
    )
    .unwrap();
    let mut confusion = Confusion::default();
    for t in &test {
        let p = model.predict(&t.descriptor).unwrap();
        let sum: f64 = p.probabilities.values().sum();
        assert!((sum - 1.0).abs() < 1e-12);
        assert!(p.probabilities.values().all(|&v| (0.0..=1.0).contains(&v)));
        confusion.add(t.class, p.class);
    }
    // Regression guard on a small, noise-free set, well above chance (1/3); the figures of
    // the dissertation's configuration are cc_toolkit::reproduce::wrap's, pinned there.
    assert!(confusion.accuracy() >= 0.6, "{confusion:?}");
    // Save and load: the same predictions, bit for bit.
    let back = ShapeClassifier::from_json(&model.to_json()).unwrap();
    for t in &test {
        assert_eq!(
            back.predict(&t.descriptor).unwrap(),
            model.predict(&t.descriptor).unwrap()
        );
    }
    assert!(matches!(
        model.predict(&[0.0; 3]),
        Err(ClassifyError::Descriptor { .. })
    ));
    assert!(matches!(
        ShapeClassifier::from_json("{\"mean\":[]}"),
        Err(ClassifyError::Model(_))
    ));
    let few: Vec<_> = train
        .iter()
        .filter(|t| t.class != ObjectClass::Teapot)
        .cloned()
        .collect();
    assert!(matches!(
        ShapeClassifier::train_on(&few, settings, None, SvmSettings::default()),
        Err(ClassifyError::TooFewExamples {
            class: "teapot",
            ..
        })
    ));
}

#[test]
fn coarse_steps_near_the_length_limit_do_not_panic() {
    // With 5 cm steps an advancing section lands within a quarter step of its maximum length
    // (0.085 → about 0.135 of 0.145 m); the next step must stop at the maximum.
    let s = WrapSettings {
        extend_step: 0.05,
        bend_step: 0.3,
        ..WrapSettings::default()
    };
    let robot = Robot::wrap_arm();
    let mut near_the_limit = 0;
    for (name, spec) in sampled_objects() {
        let p =
            WrapProblem::new(robot.clone(), &WrapObject::new(spec), WrapMode::Planar, s).unwrap();
        let w = p.wrap(None, &mut rng(4)).unwrap();
        assert_ne!(w.stop, WrapStop::StepLimit, "{name}");
        check_wrap_physics(&p, &w);
        // The case of the regression: a section sensing the object with a command within a
        // quarter step short of its maximum advances to the maximum (or holds, when a more
        // proximal section's contact has frozen it).
        for pair in w.steps.windows(2) {
            for (i, sec) in robot.sections().iter().enumerate() {
                let (a, b) = (&pair[0].commanded[i], &pair[1].commanded[i]);
                let short = sec.length_max - a.length;
                if pair[0].sensed[i] && short > 1e-12 && short < 0.25 * s.extend_step {
                    let at_max = (b.length - sec.length_max).abs() < 1e-12;
                    assert!(at_max || b.length == a.length, "{name}: {a:?} -> {b:?}");
                    near_the_limit += usize::from(at_max);
                }
            }
        }
    }
    assert!(
        near_the_limit > 0,
        "no command came within a quarter step of the maximum: the case is gone"
    );
}

/// A spatial wrap of a teapot in which the object is in the way of an extending section: the
/// length stops at first contact instead of being realised. The object is the one of the
/// case proptest found (`random_wraps_are_physical`, seed 431: its size and its perturbed
/// pose, to 0.1 mm and 0.1°), written out so that the case does not depend on the noise
/// draws; the wrap with the upper lift meets it, without missed touches.
#[test]
fn an_extension_into_the_object_stops_at_first_contact() {
    let spec = ObjectSpec::Teapot {
        size: [0.2088, 0.1393, 0.1757],
    };
    // Object z along base y, object x along base z, turned by −41.3° about its vertical.
    let upright = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0);
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), (-41.3f64).to_radians());
    let pose = Pose::from_parts(
        Translation3::new(0.1568, -0.0878, 0.1867),
        Rotation3::from_matrix_unchecked(upright * turn.into_inner()),
    );
    let settings = WrapDatasetSettings::spatial();
    let p = WrapProblem::new(
        Robot::wrap_arm_4(),
        &WrapObject {
            spec,
            pose: Some(pose),
        },
        WrapMode::Spatial,
        settings.wrap,
    )
    .unwrap();
    let wrap = p.wrap(Some(p.settings().lift_angle), &mut rng(0)).unwrap();
    let scene = Scene::new(vec![p.obstacle().clone()]).unwrap();
    let k = p.settings().capsules_per_module;
    let mut blocked = 0;
    check_wrap_physics(&p, &wrap);
    for st in &wrap.steps {
        for (i, (c, a)) in st.commanded.iter().zip(&st.actual).enumerate() {
            if a.length >= c.length - 1e-9 {
                continue;
            }
            blocked += 1;
            // At first contact: a little longer at the same bend meets the object (the
            // bisection stops within contact_resolution · length_max).
            let tol = p.settings().contact_resolution * p.robot().sections()[i].length_max;
            let mut q = st.actual.clone();
            q[i] = ArcParams::from_bend_angle(
                (a.length + 2.0 * tol).min(c.length),
                a.bend_angle(),
                a.bend_direction,
            );
            let caps = robot_capsules_with(p.robot(), &q, &Pose::identity(), k).unwrap();
            assert!(
                scene.first_collision(&caps).is_some(),
                "section {i} stopped at {} short of contact",
                a.length
            );
        }
    }
    assert!(
        blocked > 0,
        "no blocked extension: the case this test is for is gone"
    );
}
