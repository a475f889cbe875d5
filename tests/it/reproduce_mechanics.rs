//! The mechanics area of the reproduction (`cc_toolkit::reproduce::mechanics`): the figures
//! RESULTS.md prints, pinned at the level the text claims.

use cc_toolkit::reproduce::mechanics::{closed_forms, reduced_gaps, sorosim_errors};

/// The SoRoSim table: every shape converges; the errors are the measured ones (tip 0.0263 /
/// 0.1006 %, backbone 0.0173 / 0.1006 % of L) within this crate's own error budget, 0.001 %
/// (integration 1e-5 L; the data's 0.1 mm rounding and SoRoSim's discretisation are the rest
/// and do not move), and within the goals.
#[test]
fn sorosim_errors_are_the_documented_ones() {
    let e = sorosim_errors().expect("runs");
    assert_eq!(e.converged, 500);
    let ours = 0.001 + 1e-7;
    assert!(
        e.tip_mean <= 0.0264 + ours && e.tip_mean >= 0.0262 - ours,
        "{e:?}"
    );
    assert!(e.tip_max <= 0.1006 + ours, "{e:?}");
    assert!(
        e.backbone_mean <= 0.0174 + ours && e.backbone_max <= 0.1006 + ours,
        "{e:?}"
    );
    assert!(e.tip_mean <= 0.05 && e.tip_max <= 0.2);
}

/// Closed forms: with tight settings (integration 1e-11 L, residual 1e-12) every tip is within
/// 1e-8 of the length of its closed form (inextensibility 1e-12 and the integration estimate,
/// true error within a few times it, are the budget).
#[test]
fn closed_forms_hold_to_the_integration_tolerance() {
    let cases = closed_forms().expect("runs");
    assert_eq!(cases.len(), 6);
    for c in &cases {
        assert!(c.error / c.length < 1e-8, "{c:?}");
    }
}

/// Where the reduced model breaks down: exact without external load (0.001 % is the Cosserat
/// integration error), growing with the tip force (0.3 % at 0.01 N, 1–4 % at 0.1 N, below 6 %
/// at 0.5 N), and 1–5 % on the horizontal origami arm, more with payload.
#[test]
fn reduced_model_gaps_are_the_documented_ones() {
    let g = reduced_gaps().expect("runs");
    let lat: Vec<f64> = g.lateral.iter().map(|x| x.2).collect();
    assert!(lat[0] < 3e-3, "{lat:?}");
    assert!(lat.windows(2).all(|w| w[1] > w[0]));
    assert!(
        lat[1] < 0.5 && (1.0..4.0).contains(&lat[3]) && lat[5] < 6.0,
        "{lat:?}"
    );
    let pay: Vec<f64> = g.payload.iter().map(|x| x.1).collect();
    assert!(pay[0] > 1.0 && pay[3] > pay[0] && pay[3] < 5.0, "{pay:?}");
}
