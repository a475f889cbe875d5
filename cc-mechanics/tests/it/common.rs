//! Shared helpers: test robots, and the closed forms of `cc_mechanics::closed_form` tested here.

use cc_kinematics::{Pose, Real};
use cc_mechanics::{ElasticRobot, ElasticSection, Stiffness, TendonRoute};

pub(crate) use cc_mechanics::closed_form::{elastica_tip, elliptic_e, elliptic_f};

/// A single massless section of length `length` with the given stiffness and tendons.
pub(crate) fn one_section(
    length: Real,
    stiffness: Stiffness,
    tendons: Vec<TendonRoute>,
) -> ElasticRobot {
    ElasticRobot::from_parts(
        vec![ElasticSection {
            length,
            stiffness,
            mass_per_length: 0.0,
            base_mass: 0.0,
            precurvature: [0.0; 3],
            body_radius: 0.05,
            connector: Pose::identity(),
        }],
        tendons,
    )
    .expect("valid test robot")
}

/// `EI = GJ = 1`, `EA = GA = 1e12` (N, N m²): the inextensible, unshearable elastica.
pub(crate) fn elastica_stiffness() -> Stiffness {
    Stiffness {
        shear_x: 1e12,
        shear_y: 1e12,
        axial: 1e12,
        bending_x: 1.0,
        bending_y: 1.0,
        torsion: 1.0,
    }
}

#[test]
fn elliptic_integrals_match_reference_values() {
    // K(1/2) and E(1/2) (Abramowitz & Stegun, table 17.1); F and E at φ = π/3, m = 0.8
    // against the composite midpoint rule with 2·10⁵ panels on the smooth integrands
    // (error h² |f''| φ / 24 ≈ 1e-11).
    let half_pi = std::f64::consts::FRAC_PI_2;
    assert!((elliptic_f(half_pi, 0.5) - 1.854_074_677_301_372).abs() < 1e-14);
    assert!((elliptic_e(half_pi, 0.5) - 1.350_643_881_047_675_5).abs() < 1e-14);
    let (phi, m) = (std::f64::consts::FRAC_PI_3, 0.8);
    let n = 200_000;
    let h = phi / n as Real;
    let (mut f, mut e) = (0.0, 0.0);
    for i in 0..n {
        let t = (i as Real + 0.5) * h;
        let q = 1.0 - m * t.sin().powi(2);
        f += h / q.sqrt();
        e += h * q.sqrt();
    }
    assert!(
        (elliptic_f(phi, m) - f).abs() < 1e-10,
        "{} {f}",
        elliptic_f(phi, m)
    );
    assert!(
        (elliptic_e(phi, m) - e).abs() < 1e-10,
        "{} {e}",
        elliptic_e(phi, m)
    );
}

#[test]
fn elastica_reduces_to_the_linear_cantilever() {
    // The nonlinear correction to δ = P L³/3EI is O((λL²)³) L: ~1e-10 L at λL² = 1e-3; the
    // axial shortening is O((λL²)²) L, ~1e-7 L.
    let (along, across) = elastica_tip(1e-3, 1.0);
    assert!((across - 1e-3 / 3.0).abs() < 1e-9, "{across}");
    assert!((along - 1.0).abs() < 1e-6, "{along}");
}
