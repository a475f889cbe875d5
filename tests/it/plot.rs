//! The backbone picture.

use cc_toolkit::kinematics::{ArcParams, Robot};

#[test]
fn backbone_views_write_an_svg_with_three_panels() {
    let robot = Robot::origami_arm();
    let path = std::env::temp_dir().join(format!("cc-plot-{}.svg", std::process::id()));
    let q = vec![ArcParams::new(0.15, 5.0, 0.5); 3];
    cc_toolkit::plot::backbone_views(&robot, &[q], &path, (900, 300)).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg"));
    for title in ["front (x-z)", "side (y-z)", "top (x-y)"] {
        assert!(svg.contains(title), "no {title}");
    }
    assert!(svg.contains("<polyline"));
    std::fs::remove_file(&path).unwrap();
    // Invalid configurations are errors, not panics.
    let bad = vec![ArcParams::new(0.15, f64::NAN, 0.5); 3];
    assert!(cc_toolkit::plot::backbone_views(&robot, &[bad], &path, (900, 300)).is_err());
}
