//! The workspace study of RESULTS.md: its figures at the precision printed.

use cc_toolkit::kinematics::workspace::Sampling;
use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::workspace::{SAMPLES, run_workspace, workspace_section};

#[test]
fn workspace_figures() {
    let study = run_workspace().unwrap();
    let schemes: Vec<Sampling> = study.runs.iter().map(|r| r.sampling).collect();
    assert_eq!(schemes, [Sampling::Arc, Sampling::Tendon, Sampling::Grid]);
    // What RESULTS.md prints: the voxel counts exactly, volumes to 1e-4 m³, dexterity to
    // 1e-3, the arc cloud's z range to the millimetre.
    let printed = [
        (129_293, 0.1293, 0.015, 0.102),
        (135_794, 0.1358, 0.015, 0.086),
        (100_936, 0.1009, 0.015, 0.109),
    ];
    for (run, (voxels, volume, mean, max)) in study.runs.iter().zip(printed) {
        let ws = &run.workspace;
        assert_eq!(ws.points.len(), SAMPLES);
        assert_eq!(ws.voxels.len(), voxels, "{:?}", run.sampling);
        assert!((ws.volume() - volume).abs() <= 0.5e-4, "{:?}", run.sampling);
        assert!((run.mean_dexterity() - mean).abs() <= 0.5e-3);
        assert!((run.max_dexterity() - max).abs() <= 0.5e-3);
    }
    let arc = &study.runs[0].workspace;
    assert!((arc.bounds.min[2] - -0.235).abs() <= 0.5e-3);
    assert!((arc.bounds.max[2] - 0.555).abs() <= 0.5e-3);
    // The section checks its own claims (counts, reach, volume, the grid's box).
    let s = workspace_section(&study, &Options::default()).unwrap();
    assert!(s.body.contains("fill 18 %"), "{}", s.body);
    assert_eq!(s.plots, ["workspace_sections.svg"]);
}
