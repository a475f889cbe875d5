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

mod maxwell {
    use super::*;
    use proptest::prelude::*;

    /// Central-difference Jacobian of B at p, step h (m).
    fn grad(m: &CylinderMagnet, p: Vec3, h: Real) -> [[Real; 3]; 3] {
        let mut g = [[0.0; 3]; 3];
        for j in 0..3 {
            let mut e = Vec3::zeros();
            e[j] = h;
            let d = (m.field(&(p + e)).unwrap() - m.field(&(p - e)).unwrap()) / (2.0 * h);
            for i in 0..3 {
                g[i][j] = d[i];
            }
        }
        g
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Outside the magnet B is divergence- and curl-free (no currents, no poles): an
        /// independent check of all three components and of their derivatives. The
        /// central-difference error is truncation, O((h/d)²) of |∇B| ~ |B|/r with d ≥ r/2.7
        /// the distance to the magnet's edge, plus roundoff, O(ε B_r / h): the field's
        /// absolute error is of order ε B_r, not ε |B| (module docs), and |B| falls to
        /// 1e-4 B_r at 5 cm. h = 1e-4 r keeps both near 1e-7 of |∇B|. (h = 1e-6 r, as first
        /// written, made the roundoff term 1e-6 of |∇B| at 5 cm, and one point in 7000 failed.)
        #[test]
        fn field_is_divergence_and_curl_free_outside(
            dir in prop::array::uniform3(-1.0..1.0f64),
            r in 0.009..0.05f64,
            tall in any::<bool>(),
        ) {
            let m = if tall {
                CylinderMagnet { diameter: 0.005, thickness: 0.010, remanence: 1.2 }
            } else {
                CylinderMagnet::dissertation()
            };
            let d = Vec3::from(dir);
            prop_assume!(d.norm() > 0.1);
            let p = d.normalize() * r; // r ≥ 9 mm: outside both magnets' circumscribed spheres
            let h = 1e-4 * r;
            let g = grad(&m, p, h);
            let scale = m.field(&p).unwrap().norm() / r;
            let div = g[0][0] + g[1][1] + g[2][2];
            let curl = Vec3::new(g[2][1] - g[1][2], g[0][2] - g[2][0], g[1][0] - g[0][1]);
            prop_assert!(div.abs() < 1e-6 * scale, "div {div:e} vs {scale:e}");
            prop_assert!(curl.norm() < 1e-6 * scale, "curl {curl} vs {scale:e}");
        }

        /// Rotating the point about the axis rotates the field with it (axial symmetry), and
        /// mirroring z flips B_x, B_y (B_z is even in z for an axially magnetized cylinder).
        #[test]
        fn field_symmetries(p in prop::array::uniform3(-0.03..0.03f64), a in -3.0..3.0f64) {
            let m = CylinderMagnet::dissertation();
            let p = Vec3::from(p);
            let b = match m.field(&p) { Ok(b) => b, Err(_) => return Ok(()) };
            let rot = nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), a);
            let br = m.field(&(rot * p)).unwrap();
            prop_assert!((br - rot * b).norm() <= 1e-12 * b.norm() + 1e-15);
            let bm = m.field(&Vec3::new(p.x, p.y, -p.z)).unwrap();
            prop_assert!((bm - Vec3::new(-b.x, -b.y, b.z)).norm() <= 1e-12 * b.norm() + 1e-15);
        }
    }
}

/// In the module, the sensor's transverse field turns with the bending direction and keeps
/// its magnitude (nominal placement: axisymmetric magnet, no mounting error).
#[test]
fn sensor_field_turns_with_the_bending_direction() {
    use cc_sensing::SensorPlacement;
    use cc_sensing::kinematics::ArcParams;
    let p = SensorPlacement::origami_gen2();
    let b0 = p
        .field(&ArcParams::from_bend_angle(0.14, 0.6, 0.0))
        .unwrap();
    for k in 1..12 {
        let phi = k as Real * 0.5;
        let b = p
            .field(&ArcParams::from_bend_angle(0.14, 0.6, phi))
            .unwrap();
        assert!((b.xy().norm() - b0.xy().norm()).abs() < 1e-12 * b0.norm());
        assert!((b.z - b0.z).abs() < 1e-12 * b0.norm());
        // The sensor frame is flipped about x: its (x, −y) turns by +φ.
        let ang0 = (-b0.y).atan2(b0.x);
        let ang = (-b.y).atan2(b.x);
        let d = (ang - ang0 - phi).rem_euclid(std::f64::consts::TAU);
        assert!(d.min(std::f64::consts::TAU - d) < 1e-9, "{phi}: {d}");
    }
}
