//! The planning studies of `cc_toolkit::reproduce` (`grow`, `wrap`): the claims their
//! sections make, checked on their typed results.

use cc_toolkit::kinematics::{Pose, Robot};
use cc_toolkit::planning::collision::{Scene, robot_capsules_with};
use cc_toolkit::planning::{
    ObjectClass, PlanError, Planner, WrapMode, WrapObject, WrapProblem, WrapStop,
};
use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::grow::{
    self, FIG_3_12_FULL_TIP_ERROR, FIG_3_12B_DECREASE, InvertedS, MinLengthSweep, SOLVER_PRECISION,
    SegmentSweep, Walls,
};
use cc_toolkit::reproduce::wrap::{
    Classification, ClassificationSettings, TABLE_5_1, TABLE_5_2, Wraps, dissertation_objects,
};
use std::path::{Path, PathBuf};

/// A directory under the system's temporary directory, removed when dropped (also when the
/// test fails); a failed removal is reported.
pub(crate) struct TempDir(PathBuf);

impl TempDir {
    pub(crate) fn new(name: &str) -> Self {
        let path = std::env::temp_dir().join(format!("cctk-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&path).unwrap();
        Self(path)
    }

    pub(crate) fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if let Err(e) = std::fs::remove_dir_all(&self.0) {
            eprintln!("cannot remove {}: {e}", self.0.display());
        }
    }
}

#[test]
fn inverted_s_full_optimisation_is_exact_and_selective_beats_the_heuristic() {
    let study = InvertedS::run().unwrap();
    let (full, heur, sel) = (
        study.of(Planner::Full),
        study.of(Planner::Heuristic),
        study.of(Planner::Selective),
    );
    // The exact tip penalty: the tip on the path to solver precision, far below the
    // dissertation's 0.0041 mm.
    assert!(
        full.max_tip_error < SOLVER_PRECISION,
        "{}",
        full.max_tip_error
    );
    const { assert!(SOLVER_PRECISION < FIG_3_12_FULL_TIP_ERROR) };
    // Fig. 3.12c's ordering, and selective at least 50 % below the heuristic.
    assert!(full.max_tip_error < sel.max_tip_error && sel.max_tip_error < heur.max_tip_error);
    assert!(full.max_path_error < sel.max_path_error && sel.max_path_error < heur.max_path_error);
    assert!(sel.max_tip_error <= 0.5 * heur.max_tip_error);
    // Pictures are listed in the section whether drawn or not, and drawn when asked.
    let dir = TempDir::new("reproduce-grow");
    let section = study
        .section(&Options {
            plots: Some(dir.path().to_owned()),
        })
        .unwrap();
    assert_eq!(section.plots, ["grow_inverted_s.svg"]);
    assert!(dir.path().join("grow_inverted_s.svg").is_file());
    assert_eq!(
        study.section(&Options::default()).unwrap().plots,
        section.plots
    );
    assert_eq!(section.command, grow::COMMAND);
    assert!(section.body.contains("< 1e-6 mm"), "{}", section.body);
}

#[test]
fn heuristic_tip_error_falls_as_the_square_of_the_minimum_length() {
    let sweep = MinLengthSweep::run().unwrap();
    assert_eq!(sweep.points.len(), grow::MIN_LENGTHS.len());
    for w in sweep.points.windows(2) {
        assert!(w[1].heuristic < w[0].heuristic, "{w:?}");
        // Error ∝ l²: the length ratio squared, within 25 %.
        let want = (w[0].length_min / w[1].length_min).powi(2);
        let got = w[0].heuristic / w[1].heuristic;
        assert!((got / want - 1.0).abs() < 0.25, "{w:?}: {got} vs {want}");
    }
    assert!(sweep.points.iter().all(|p| p.full < SOLVER_PRECISION));
    sweep.section(&Options::default()).unwrap();
}

#[test]
fn longer_segments_do_not_lower_the_heuristic_tip_error() {
    let sweep = SegmentSweep::run().unwrap();
    assert_eq!(sweep.points.len(), grow::SEGMENT_LENGTHS.len());
    // Flat to within half the dissertation's reported decrease.
    assert!(sweep.heuristic_spread() < 0.5 * FIG_3_12B_DECREASE);
    assert!(sweep.selective_spread() < 0.5 * FIG_3_12B_DECREASE);
    for p in &sweep.points {
        assert!(p.full < p.selective && p.selective < p.heuristic, "{p:?}");
    }
    sweep.section(&Options::default()).unwrap();
}

#[test]
fn scenes_are_traversed_with_clearance_and_a_misplaced_wall_is_refused() {
    let study = Walls::run().unwrap();
    assert_eq!(study.runs.len(), 6);
    for r in &study.runs {
        assert!(r.min_clearance > 0.0, "{r:?}");
        if r.planner == Planner::Full {
            assert!(r.max_tip_error < SOLVER_PRECISION, "{r:?}");
        }
    }
    match &study.misplaced {
        PlanError::Collision { name, .. } => assert_eq!(name, "wall"),
        other => panic!("{other}"),
    }
    let section = study.section(&Options::default()).unwrap();
    assert!(
        section.body.contains("collides with obstacle"),
        "{}",
        section.body
    );
}

#[test]
fn printed_tables_are_the_dissertations() {
    // Section 5.2.5: the box was taken for a bottle, the bottle and the teapot were right.
    // Section 5.2.8: "correctly recognize 2 bottles, 3 boxes, and 2 teapots".
    let names: Vec<&str> = dissertation_objects().iter().map(|o| o.0).collect();
    let right = |rows: &[cc_toolkit::reproduce::wrap::PrintedRow], class: ObjectClass| {
        rows.iter()
            .filter(|r| r.object.starts_with(class.name()) && r.prediction == class)
            .count()
    };
    assert_eq!(
        ObjectClass::ALL.map(|c| right(&TABLE_5_1, c)),
        [1, 0, 1],
        "Table 5.1"
    );
    assert_eq!(
        ObjectClass::ALL.map(|c| right(&TABLE_5_2, c)),
        [2, 3, 2],
        "Table 5.2"
    );
    for r in TABLE_5_1.iter().chain(&TABLE_5_2) {
        assert!(names.contains(&r.object), "{}", r.object);
    }
}

#[test]
fn wraps_of_the_real_objects_touch_and_end_like_the_real_wraps() {
    let study = Wraps::run().unwrap();
    assert_eq!(study.objects.len(), 9);
    // The tables' fewest and most configurations: box2's 10 (Table 5.2) and box's 61
    // (Table 5.1).
    let (fewest, most) = (10, 61);
    let (planar_arm, spatial_arm) = (Robot::wrap_arm(), Robot::wrap_arm_4());
    for o in &study.objects {
        assert_eq!(o.spatial.len(), 3, "{}", o.name);
        let lifts: Vec<f64> = o.spatial.iter().map(|w| w.lift.unwrap()).collect();
        assert_eq!(lifts, [-0.35, 0.0, 0.35], "{}", o.name);
        for (mode, robot, w) in std::iter::once((WrapMode::Planar, &planar_arm, &o.planar)).chain(
            o.spatial
                .iter()
                .map(|w| (WrapMode::Spatial, &spatial_arm, w)),
        ) {
            assert!(
                w.steps.iter().any(|s| s.contacts.iter().any(|&c| c)),
                "{}: never touched",
                o.name
            );
            assert_ne!(w.stop, WrapStop::StepLimit, "{}", o.name);
            assert!((fewest..=most).contains(&w.steps.len()), "{}", o.name);
            // The final shape the arm reached is free of the object (contact stops motion).
            let p = WrapProblem::new(
                robot.clone(),
                &WrapObject::new(o.spec.clone()),
                mode,
                cc_toolkit::planning::WrapSettings::default(),
            )
            .unwrap();
            let scene = Scene::new(vec![p.obstacle().clone()]).unwrap();
            let caps = robot_capsules_with(
                robot,
                &w.last().actual,
                &Pose::identity(),
                p.settings().capsules_per_module,
            )
            .unwrap();
            assert!(scene.first_collision(&caps).is_none(), "{}", o.name);
        }
    }
    let dir = TempDir::new("reproduce-wrap");
    let section = study
        .section(&Options {
            plots: Some(dir.path().to_owned()),
        })
        .unwrap();
    assert_eq!(section.plots, ["wraps_planar.svg", "wraps_spatial.svg"]);
    for p in &section.plots {
        assert!(dir.path().join(p).is_file(), "{p}");
    }
}

#[test]
fn classification_meets_the_levels_results_claims() {
    let c = Classification::run(ClassificationSettings::default()).unwrap();
    let draws = ClassificationSettings::default().draws;
    assert_eq!(c.runs.len(), 4);
    for r in &c.runs {
        assert_eq!(r.accuracies.len(), draws);
        let total: usize = r.confusion.counts.iter().flatten().sum();
        assert_eq!(total, 150);
        assert_eq!(r.accuracies[0], r.confusion.accuracy());
        // More than twice a random guess (1/3), the dissertation's yardstick.
        assert!(r.mean() > 2.0 / 3.0, "{r:?}");
    }
    let mean = |mode, any| c.run_of(mode, any).unwrap().mean();
    let (planar, spatial) = (
        mean(WrapMode::Planar, false),
        mean(WrapMode::Spatial, false),
    );
    assert!(planar >= 0.8, "planar, default orientation: {planar}");
    assert!(spatial >= 0.9, "spatial, default orientation: {spatial}");
    assert!(spatial > planar && mean(WrapMode::Spatial, true) > mean(WrapMode::Planar, true));
    assert!(planar > mean(WrapMode::Planar, true) && spatial > mean(WrapMode::Spatial, true));
    // The real objects: at least as many right as the dissertation (2 of Table 5.1's 3,
    // 7 of Table 5.2's 9), with the most probable of three classes' probabilities.
    assert_eq!(c.planar_objects.len(), 9);
    assert_eq!(c.spatial_objects.len(), 9);
    let table_5_1 = ["bottle1", "box1", "teapot1"];
    let planar_right = c
        .planar_objects
        .iter()
        .filter(|o| table_5_1.contains(&o.name) && o.right())
        .count();
    assert!(planar_right >= 2, "{:?}", c.planar_objects);
    assert!(c.spatial_objects.iter().filter(|o| o.right()).count() >= 7);
    for o in c.planar_objects.iter().chain(&c.spatial_objects) {
        assert!((1.0 / 3.0..=1.0).contains(&o.probability), "{o:?}");
    }
    let section = c.section().unwrap();
    assert!(section.body.contains("Table 5.1"));
    // Nothing to count is refused, not run.
    let none = ClassificationSettings {
        draws: 0,
        ..ClassificationSettings::default()
    };
    assert!(Classification::run(none).is_err());
}
