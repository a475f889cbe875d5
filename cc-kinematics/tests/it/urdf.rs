//! URDF export: exact section-end frames for every K, checked by two independent consumers
//! (the `k` crate and urdfdom's `check_urdf`), and the sagitta bound.

use cc_kinematics::nalgebra::{Matrix3, Rotation3, Vector3};
use cc_kinematics::proptest::any_robot_and_config;
use cc_kinematics::urdf::sagitta;
use cc_kinematics::{ArcParams, Pose, Real, Robot, SectionShape, UrdfError};
use proptest::prelude::*;
use std::path::PathBuf;

fn temp_file(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cc-kin-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Loads the URDF in `k`, sets the independent joints (k propagates `<mimic>`), and returns
/// the world poses of the named links.
fn k_link_poses(
    urdf_path: &std::path::Path,
    values: &std::collections::BTreeMap<String, Real>,
    links: &[String],
) -> Vec<Pose> {
    let chain = k::Chain::<f64>::from_urdf_file(urdf_path).expect("k loads the URDF");
    for (name, v) in values {
        let node = chain
            .find(name)
            .unwrap_or_else(|| panic!("k has no joint {name}"));
        // Mimic joints are ignored by k's setter; independent ones are limit-checked.
        node.set_joint_position(*v)
            .unwrap_or_else(|e| panic!("{name} = {v}: {e}"));
    }
    chain.update_transforms();
    links
        .iter()
        .map(|l| {
            let node = chain
                .find_link(l)
                .unwrap_or_else(|| panic!("k has no link {l}"));
            let m = node.world_transform().unwrap().to_homogeneous();
            let r = Matrix3::from_fn(|i, j| m[(i, j)]);
            let t = Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]);
            Pose::from_parts(t.into(), Rotation3::from_matrix_unchecked(r))
        })
        .collect()
}

fn check_against_k(
    robot: &Robot,
    q: &[ArcParams],
    k: usize,
    file: &str,
) -> Result<(), TestCaseError> {
    let path = temp_file(file);
    std::fs::write(&path, robot.to_urdf(k).unwrap()).unwrap();
    let values = robot.urdf_joint_values(q, k).unwrap();
    let mut links: Vec<String> = (0..q.len()).map(|i| format!("s{i}_plate")).collect();
    links.push("tool".into());
    let poses = k_link_poses(&path, &values, &links);
    let fwd = robot.forward(q).unwrap();
    for (i, p) in poses.iter().enumerate() {
        let ours = if i < q.len() {
            fwd.tip_plates[i]
        } else {
            fwd.tip
        };
        let (dp, dr) = cc_kinematics::math::pose_distance(p, &ours);
        // URDF stores rpy angles; k rebuilds quaternions and chains about 4K + 5 joints per
        // section: rounding stays below 1e-12.
        prop_assert!(
            dp < 1e-12 && dr < 1e-12,
            "K = {k}, {}: {dp:e} m {dr:e} rad",
            links[i]
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn k_reproduces_our_section_frames_for_every_k((robot, q) in any_robot_and_config(3), k in 1usize..=6) {
        check_against_k(&robot, &q, k, &format!("random-{k}.urdf"))?;
    }
}

#[test]
fn presets_load_in_k_at_their_limits() {
    for robot in [
        Robot::origami_gen1(),
        Robot::origami_arm(),
        Robot::wrap_arm(),
    ] {
        for q in crate::common::limit_corners(&robot) {
            for k in [1, 4] {
                check_against_k(&robot, &q, k, "preset.urdf").unwrap();
            }
        }
    }
}

#[test]
fn mimic_structure_leaves_three_dof_per_section() {
    let robot = Robot::origami_arm();
    let text = robot.to_urdf(5).unwrap();
    let parsed = urdf_rs::read_from_string(&text).unwrap();
    let movable: Vec<_> = parsed
        .joints
        .iter()
        .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
        .collect();
    let independent = movable.iter().filter(|j| j.mimic.is_none()).count();
    assert_eq!(independent, 3 * robot.section_count());
    // Per section: phi, unphi, K + 1 bends, K chords.
    assert_eq!(movable.len(), robot.section_count() * (2 + 6 + 5));
    let values = robot
        .urdf_joint_values(&[ArcParams::straight(0.1); 3], 5)
        .unwrap();
    assert_eq!(values.len(), movable.len());
    assert!(matches!(
        robot.to_urdf(0),
        Err(UrdfError::LinksPerSection(0))
    ));
}

/// `check_urdf` from Debian's `liburdfdom-tools`. CI installs it and sets
/// `CC_REQUIRE_CHECK_URDF=1`, so there the test cannot pass by skipping.
#[test]
fn exported_files_pass_check_urdf() {
    let required = std::env::var_os("CC_REQUIRE_CHECK_URDF").is_some();
    let probe = std::process::Command::new("check_urdf")
        .arg("--help")
        .output();
    if probe.is_err() {
        assert!(
            !required,
            "check_urdf is not installed but CC_REQUIRE_CHECK_URDF is set"
        );
        eprintln!("check_urdf not found: skipped (apt-get install liburdfdom-tools)");
        return;
    }
    for name in cc_kinematics::PRESET_NAMES {
        for k in [1, 3, 10] {
            let path = temp_file(&format!("{name}-{k}.urdf"));
            std::fs::write(&path, Robot::preset(name).unwrap().to_urdf(k).unwrap()).unwrap();
            let out = std::process::Command::new("check_urdf")
                .arg(&path)
                .output()
                .unwrap();
            let text = String::from_utf8_lossy(&out.stdout).to_string()
                + &String::from_utf8_lossy(&out.stderr);
            assert!(
                out.status.success() && text.contains("Successfully Parsed"),
                "{name}, K = {k}:\n{text}"
            );
        }
    }
}

/// Distance from point `p` to segment `[a, b]`.
fn segment_distance(p: &Vector3<Real>, a: &Vector3<Real>, b: &Vector3<Real>) -> Real {
    let d = b - a;
    let t = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (p - (a + d * t)).norm()
}

#[test]
fn backbone_deviation_is_the_sagitta() {
    let robot = Robot::origami_gen2();
    let sec = &robot.sections()[0];
    for k in [1usize, 2, 5, 12] {
        let q = [ArcParams::from_bend_angle(
            sec.length_max,
            sec.bend_max,
            0.8,
        )];
        let e = q[0].exp_coords();
        // Polygon vertices: the arc at t = j s / K.
        let verts: Vec<_> = (0..=k)
            .map(|j| {
                e.sub_arc(e.length * j as Real / k as Real)
                    .transform()
                    .translation
                    .vector
            })
            .collect();
        let mut worst: Real = 0.0;
        for i in 0..=2000 {
            let p = e
                .sub_arc(e.length * i as Real / 2000.0)
                .transform()
                .translation
                .vector;
            let d = verts
                .windows(2)
                .map(|w| segment_distance(&p, &w[0], &w[1]))
                .fold(Real::INFINITY, Real::min);
            worst = worst.max(d);
        }
        let bound = robot.urdf_sagitta_bounds(k)[0];
        assert!((bound - sagitta(sec.length_max, sec.bend_max, k)).abs() < 1e-18);
        // The farthest arc point is a chord's midpoint; the 2000-sample grid hits it within
        // (s/2000)² / ρ of the maximum.
        assert!(
            worst <= bound * (1.0 + 1e-12) && worst > bound * 0.999,
            "K = {k}: {worst:e} vs {bound:e}"
        );
    }
    // Exact at straight: no deviation.
    assert_eq!(sagitta(0.1, 0.0, 3), 0.0);
}
