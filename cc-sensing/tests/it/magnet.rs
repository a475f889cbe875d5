//! The cylinder field against magpylib, and the dipole's error.

use cc_sensing::CylinderMagnet;
use cc_sensing::kinematics::{Real, Vec3};
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    generator: String,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    diameter: Real,
    thickness: Real,
    remanence: Real,
    points: Vec<[Real; 3]>,
    field: Vec<[Real; 3]>,
}

/// Every fixture point, to `1e-12 |B| + 32 ε B_r`: both implementations evaluate Derby &
/// Olbert's closed form with Bulirsch's quadratically convergent `cel` (error ~ε after its
/// last step), so they may differ only by rounding: relative ~1e-15 where the field is
/// large, and a few ε·B_r absolute where the two O(B_r) terms of each bracket cancel
/// (far field). The 1e-12 leaves room for different operation orders near the edge circle,
/// where `k_c` is small and the integrals are large.
#[test]
fn cylinder_field_matches_magpylib() {
    let text = include_str!("../fixtures/magpylib_cylinder.json");
    let fx: Fixture = serde_json::from_str(text).unwrap();
    assert!(fx.generator.starts_with("magpylib "));
    let mut worst: Real = 0.0;
    let mut count = 0;
    for case in &fx.cases {
        let m = CylinderMagnet {
            diameter: case.diameter,
            thickness: case.thickness,
            remanence: case.remanence,
        };
        m.validate().unwrap();
        for (p, want) in case.points.iter().zip(&case.field) {
            let got = m.field(&Vec3::from(*p)).unwrap();
            let want = Vec3::from(*want);
            let err = (got - want).norm();
            let tol = 1e-12 * want.norm() + 32.0 * Real::EPSILON * case.remanence;
            assert!(
                err <= tol,
                "{} at {p:?}: {got} vs {want} (err {err:e})",
                case.name
            );
            worst = worst.max(err / want.norm().max(1e-12));
            count += 1;
        }
    }
    assert!(count >= 90, "{count}");
    eprintln!("magpylib fixture: {count} points, worst relative difference {worst:.2e}");
}

/// The dipole's error on the axis and off it at the sensor distance of section 4.2.1
/// (15 mm air gap above the face, i.e. 15.79 mm from the centre).
#[test]
fn dipole_error_at_sensor_gap() {
    let m = CylinderMagnet::dissertation();
    let r = 0.015 + m.thickness / 2.0;
    let mut worst: Real = 0.0;
    for i in 0..=18 {
        let polar = (i as Real) * 5.0_f64.to_radians();
        let p = Vec3::new(r * polar.sin(), 0.0, r * polar.cos());
        let exact = m.field(&p).unwrap();
        let dip = m.dipole_field(&p).unwrap();
        worst = worst.max((exact - dip).norm() / exact.norm());
    }
    let p = Vec3::new(0.0, 0.0, r);
    let axial = m.dipole_field(&p).unwrap().z / m.field(&p).unwrap().z - 1.0;
    eprintln!(
        "dipole at 15 mm gap: on-axis {:.3} %, worst over polar angles 0..90 deg {:.3} %",
        100.0 * axial,
        100.0 * worst
    );
    // On the axis the exact field is B_r/2 [..] and the dipole B_r a² b / z³: their ratio
    // expands as 1 + (3/2)(a/z)² − (b/z)² + …, i.e. +17 % here; bound both sides of it.
    let (a, b) = (m.diameter / 2.0, m.thickness / 2.0);
    let leading = 1.5 * (a / r).powi(2) - (b / r).powi(2);
    assert!(
        (axial - leading).abs() < 0.5 * leading,
        "{axial} vs {leading}"
    );
    // and it vanishes far away.
    let far = Vec3::new(0.0, 0.0, 1.0);
    assert!((m.dipole_field(&far).unwrap().z / m.field(&far).unwrap().z - 1.0).abs() < 1e-4);
}
