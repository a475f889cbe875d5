//! The planning studies of `cc_toolkit::reproduce` (`grow`, `wrap`): the claims their
//! sections make, checked on their typed results.

use cc_toolkit::planning::{PlanError, Planner};
use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::grow::{
    self, FIG_3_12_FULL_TIP_ERROR, FIG_3_12B_DECREASE, InvertedS, MinLengthSweep, SOLVER_PRECISION,
    SegmentSweep, Walls,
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
