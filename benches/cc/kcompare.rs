//! The `k` crate's rigid-chain IK on our exported URDF, shared by the benches and the
//! `ik_cold` example (which includes this file by path).

use cc_toolkit::kinematics::{Pose, Robot};

/// The rigid-link model a user would reach for: our URDF with K = 4 chords per section and
/// its `<mimic>` tags removed (33 independent joints), solved by k's `JacobianIkSolver` to the
/// same accuracy as ours (1e-6 m, 1e-5 rad), one attempt from the zero (straight) posture.
pub(crate) fn k_chain(robot: &Robot) -> k::Chain<f64> {
    let text = robot.to_urdf(4).expect("export");
    let no_mimic: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("<mimic"))
        .collect::<Vec<_>>()
        .join("\n");
    let path = std::env::temp_dir().join(format!("cc-bench-k-{}.urdf", std::process::id()));
    std::fs::write(&path, no_mimic).expect("temp file");
    let chain = k::Chain::<f64>::from_urdf_file(&path).expect("k loads the URDF");
    std::fs::remove_file(&path).expect("remove the temporary URDF");
    chain
}

/// Converts our pose to k's (nalgebra 0.30) isometry.
pub(crate) fn to_k(p: &Pose) -> k::Isometry3<f64> {
    let t = p.translation.vector;
    let m = p.rotation.matrix();
    let r = k::nalgebra::Matrix3::from_fn(|i, j| m[(i, j)]);
    k::Isometry3::from_parts(
        k::Translation3::new(t.x, t.y, t.z),
        k::UnitQuaternion::from_rotation_matrix(&k::nalgebra::Rotation3::from_matrix_unchecked(r)),
    )
}

/// The straight posture at mid length of the 4-chord model: every chord at 0.13 m / 4.
pub(crate) fn straight_posture(arm: &k::SerialChain<f64>) -> Vec<f64> {
    arm.iter_joints()
        .map(|j| {
            if j.name.contains("chord") {
                0.13 / 4.0
            } else {
                0.0
            }
        })
        .collect()
}
