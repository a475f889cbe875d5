//! `solve_many`: the same results, in input order, for every thread count.

use cc_ik::{Cost, DlsSettings, IkTarget, Method, SqpSettings, solve_many};
use cc_kinematics::{Pose, Real, Robot};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn targets(robot: &Robot, count: usize) -> Vec<IkTarget> {
    let mut rng = StdRng::seed_from_u64(5);
    let mut out: Vec<IkTarget> = (0..count)
        .map(|_| {
            let unit: Vec<[Real; 3]> = (0..robot.section_count()).map(|_| rng.random()).collect();
            let q = robot.configuration_from_unit(&unit).unwrap();
            IkTarget::pose(robot.tip_pose(&q).unwrap())
        })
        .collect();
    // An unreachable target (non-converged result) and a refused one (an error) among them.
    out.push(IkTarget::pose(Pose::translation(0.0, 0.0, 3.0)));
    let mut bad = out[0];
    bad.pose.translation.vector.x = Real::NAN;
    out.push(bad);
    out
}

#[test]
fn solve_many_is_the_sequential_solve_for_every_thread_count() {
    let robot = Robot::origami_arm();
    let targets = targets(&robot, 40);
    let start = robot.mid_straight();
    for method in [
        Method::Dls(DlsSettings::default()),
        Method::Constrained(SqpSettings::with_cost(Cost::MinStep)),
    ] {
        let sequential: Vec<_> = targets
            .iter()
            .map(|t| method.solve(&robot, t, &start, None))
            .collect();
        assert!(sequential.last().unwrap().is_err());
        assert!(
            sequential[..40]
                .iter()
                .all(|s| s.as_ref().unwrap().converged())
        );
        for threads in [1, 2, 3, 8] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let parallel = pool.install(|| solve_many(&robot, &targets, &start, None, &method));
            // Bit for bit: IkSolution's PartialEq compares every f64 exactly.
            assert_eq!(parallel, sequential, "{threads} threads");
        }
    }
}
