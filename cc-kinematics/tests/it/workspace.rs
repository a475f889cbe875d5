//! The workspace sampler: every sample is a forward-kinematics tip of an in-limit
//! configuration, the summaries agree with the point cloud, and the result does not depend on
//! the thread count.

use cc_kinematics::workspace::{
    DIRECTION_BINS, Plane, Sampling, Workspace, WorkspaceSettings, direction_bin,
};
use cc_kinematics::{KinematicsError, Real, Robot, Vec3};
use proptest::prelude::*;

fn settings(samples: usize, sampling: Sampling, seed: u64, voxel: Real) -> WorkspaceSettings {
    WorkspaceSettings {
        samples,
        sampling,
        seed,
        voxel,
    }
}

fn sampling() -> impl Strategy<Value = Sampling> {
    prop_oneof![
        Just(Sampling::Arc),
        Just(Sampling::Tendon),
        Just(Sampling::Grid)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn summaries_agree_with_the_point_cloud(
        samples in 1usize..6000,
        sampling in sampling(),
        seed in any::<u64>(),
        voxel in 0.005..0.08f64,
    ) {
        let robot = Robot::origami_arm();
        let ws = Workspace::sample(&robot, &settings(samples, sampling, seed, voxel)).unwrap();
        let n = ws.points.len();
        prop_assert_eq!(n, ws.settings.samples);
        prop_assert_eq!(ws.directions.len(), n);
        if sampling == Sampling::Grid {
            // k^9 with k >= 2, at most the request unless that is below 2^9.
            prop_assert!(n == 512 || n <= samples);
        } else {
            prop_assert_eq!(n, samples);
        }
        // The box is the tightest one: every point inside, every face touched by a point.
        for p in &ws.points {
            prop_assert!(ws.bounds.contains(p));
        }
        for k in 0..3 {
            prop_assert!(ws.points.iter().any(|p| p[k] == ws.bounds.min[k]));
            prop_assert!(ws.points.iter().any(|p| p[k] == ws.bounds.max[k]));
        }
        // Every sample is counted in exactly the voxel that holds it.
        prop_assert_eq!(ws.voxels.iter().map(|v| v.count).sum::<usize>(), n);
        for (i, p) in ws.points.iter().enumerate().step_by(7) {
            let v = ws.voxel_at(p).expect("a sample's voxel is occupied");
            for (x, c) in p.iter().zip(&v.center) {
                // Half an edge from the centre, to the rounding of the centre's coordinate.
                prop_assert!((x - c).abs() <= 0.5 * voxel * (1.0 + 1e-12));
            }
            prop_assert!(v.dexterity >= 1.0 / DIRECTION_BINS as Real);
            prop_assert!(ws.directions[i] < DIRECTION_BINS as u8);
        }
        for w in ws.voxels.windows(2) {
            prop_assert!(w[0].index < w[1].index);
        }
        for v in &ws.voxels {
            // A voxel of c samples sees at most c direction cells.
            prop_assert!(v.dexterity * DIRECTION_BINS as Real <= v.count as Real + 1e-9);
            prop_assert!(v.dexterity <= 1.0);
        }
        prop_assert!((ws.volume() - ws.voxels.len() as Real * voxel.powi(3)).abs() < 1e-15);
    }

    #[test]
    fn a_cross_section_holds_exactly_the_voxels_the_plane_meets(
        point in prop::array::uniform3(-0.3..0.3f64),
        normal in prop::array::uniform3(-1.0..1.0f64),
    ) {
        prop_assume!(Vec3::from(normal).norm() > 1e-3);
        let robot = Robot::origami_arm();
        let ws = Workspace::sample(&robot, &settings(3000, Sampling::Arc, 3, 0.03)).unwrap();
        let plane = Plane { point, normal };
        let cut = ws.cross_section(&plane).unwrap();
        let n = Vec3::from(normal).normalize();
        let (u, v) = (Vec3::from(cut.axes[0]), Vec3::from(cut.axes[1]));
        // Orthonormal in-plane axes.
        prop_assert!(u.dot(&n).abs() < 1e-12 && v.dot(&n).abs() < 1e-12);
        prop_assert!((u.norm() - 1.0).abs() < 1e-12 && (v.norm() - 1.0).abs() < 1e-12);
        prop_assert!(u.dot(&v).abs() < 1e-12);
        // A voxel is in the section iff its cube has corners on both sides of the plane.
        let o = Vec3::from(point);
        let h = 0.5 * ws.settings.voxel;
        for vx in &ws.voxels {
            let c = Vec3::from(vx.center);
            let side: Vec<Real> = (0..8)
                .map(|k| {
                    let corner = c + Vec3::new(
                        if k & 1 == 0 { -h } else { h },
                        if k & 2 == 0 { -h } else { h },
                        if k & 4 == 0 { -h } else { h },
                    );
                    n.dot(&(corner - o))
                })
                .collect();
            let meets = side.iter().any(|s| *s <= 0.0) && side.iter().any(|s| *s >= 0.0);
            let listed = cut.cells.iter().find(|(_, x)| x.index == vx.index);
            prop_assert_eq!(meets, listed.is_some(), "{:?}", vx.index);
            if let Some((uv, _)) = listed {
                prop_assert!((uv[0] - u.dot(&(c - o))).abs() < 1e-12);
                prop_assert!((uv[1] - v.dot(&(c - o))).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn direction_cells_have_equal_areas(seed in any::<u64>()) {
        // Uniform directions on the sphere (normalised Gaussians) fill the 128 cells evenly:
        // each count is binomial(20000, 1/128), mean 156 and sd 12.4; 5.5 sd is a failure
        // rate of about 1e-6 per cell.
        use rand::{SeedableRng, rngs::StdRng};
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = StdRng::seed_from_u64(seed);
        let mut counts = [0usize; DIRECTION_BINS];
        for _ in 0..20000 {
            let g: [f64; 3] = [0; 3].map(|_| StandardNormal.sample(&mut rng));
            counts[direction_bin(&Vec3::from(g).normalize()) as usize] += 1;
        }
        let mean = 20000.0 / DIRECTION_BINS as Real;
        let sd = (20000.0 * (1.0 / 128.0) * (127.0 / 128.0) as Real).sqrt();
        for c in counts {
            prop_assert!((c as Real - mean).abs() < 5.5 * sd, "{c}");
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_workspace_on_every_thread_count() {
    let robot = Robot::origami_arm();
    for sampling in [Sampling::Arc, Sampling::Tendon, Sampling::Grid] {
        let s = settings(20_000, sampling, 7, 0.01);
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| Workspace::sample(&robot, &s).unwrap())
        };
        let one = run(1);
        assert_eq!(one, run(2), "{sampling:?}");
        assert_eq!(one, run(5), "{sampling:?}");
        if sampling != Sampling::Grid {
            let other = Workspace::sample(&robot, &WorkspaceSettings { seed: 8, ..s }).unwrap();
            assert_ne!(one.points, other.points);
        }
    }
}

#[test]
fn every_sample_is_an_in_limit_tip_and_dexterity_is_highest_inside() {
    let robot = Robot::origami_arm();
    let ws = Workspace::sample(&robot, &settings(50_000, Sampling::Arc, 1, 0.02)).unwrap();
    // The tip of a 3-section arm reaches at most the sum of its longest section lengths and
    // connectors from the base (chord ≤ arc length).
    let reach: Real = robot
        .sections()
        .iter()
        .map(|s| s.length_max + s.connector.translation.vector.norm())
        .sum();
    let base = robot.base().translation.vector;
    for p in &ws.points {
        assert!((Vec3::from(*p) - base).norm() <= reach + 1e-12);
    }
    // Straight up is reached only pointing up: the top voxel sees few directions, while the
    // best-covered voxels see many.
    let best = ws.voxels.iter().map(|v| v.dexterity).fold(0.0, Real::max);
    let top = ws
        .voxels
        .iter()
        .max_by(|a, b| a.center[2].total_cmp(&b.center[2]))
        .unwrap();
    assert!(top.dexterity < best, "{} {best}", top.dexterity);
}

#[test]
fn bad_settings_and_planes_are_named() {
    let robot = Robot::origami_arm();
    let blamed = |r: Result<Workspace, KinematicsError>| match r {
        Err(KinematicsError::InvalidSetting { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    assert_eq!(
        blamed(Workspace::sample(
            &robot,
            &settings(0, Sampling::Arc, 1, 0.01)
        )),
        "samples"
    );
    assert_eq!(
        blamed(Workspace::sample(
            &robot,
            &settings(10, Sampling::Arc, 1, Real::NAN)
        )),
        "voxel"
    );
    assert_eq!(
        blamed(Workspace::sample(
            &robot,
            &settings(10, Sampling::Arc, 1, -1.0)
        )),
        "voxel"
    );
    let ws = Workspace::sample(&robot, &settings(100, Sampling::Arc, 1, 0.01)).unwrap();
    let zero = Plane {
        point: [0.0; 3],
        normal: [0.0; 3],
    };
    assert!(matches!(
        ws.cross_section(&zero),
        Err(KinematicsError::InvalidSetting {
            name: "plane.normal",
            ..
        })
    ));
    let nan = Plane {
        point: [Real::NAN, 0.0, 0.0],
        ..Plane::XZ
    };
    assert!(matches!(
        ws.cross_section(&nan),
        Err(KinematicsError::InvalidSetting {
            name: "plane.point",
            ..
        })
    ));
}
