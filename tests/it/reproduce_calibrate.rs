//! The calibration area of the reproduction (`cc_toolkit::reproduce::calibrate`): the real
//! ftdcr robot calibrated from its nominal geometry, against the figures it prints.

use cc_sensing::calibrate::FitStatus;
use cc_toolkit::reproduce::calibrate::{OPENCR, OPENCR_BEST_VAL, ftdcr_study, sections};
use cc_toolkit::reproduce::{AREAS, Options};

#[test]
fn ftdcr_validation_beats_opencr_mujoco_by_a_third() {
    let s = ftdcr_study().unwrap();
    assert_eq!(s.calibration.status, FitStatus::Converged);
    let v = &s.val_eval;
    // The goal: at most 6 mm on validation, a third below opencr-mujoco's best.
    assert!(
        v.rmse_aligned_m <= 0.006,
        "val aligned {}",
        v.rmse_aligned_m
    );
    assert!(
        v.rmse_aligned_m <= OPENCR_BEST_VAL * (1.0 - 0.3),
        "{}",
        v.rmse_aligned_m
    );
    assert!(OPENCR.iter().all(|f| f.val >= OPENCR_BEST_VAL));
    // Without the alignment too (the base position is fitted, the mean offset is small).
    assert!(v.rmse_m <= 0.006, "val raw {}", v.rmse_m);
    // The fit helps on data it never saw: below the nominal model by a third at least.
    assert!(v.rmse_aligned_m < s.nominal.1.rmse_aligned_m * (2.0 / 3.0));
    // The metric is opencr-mujoco's: a constant prediction's aligned RMSE is the recordings'
    // spread about their mean, which they report as 71 / 78 mm (two digits: ±0.5 mm).
    assert!(
        (s.constant.0.rmse_aligned_m - 0.071).abs() < 5e-4,
        "{}",
        s.constant.0.rmse_aligned_m
    );
    assert!(
        (s.constant.1.rmse_aligned_m - 0.078).abs() < 5e-4,
        "{}",
        s.constant.1.rmse_aligned_m
    );
    // Every validation sample is predicted, in the data's frame.
    assert_eq!(v.predictions.len(), s.val.len());
}

#[test]
fn calibrate_area_is_registered_and_prints_its_table() {
    assert!(AREAS.iter().any(|(name, _)| *name == "calibrate"));
    let secs = sections(&Options::default()).unwrap();
    assert_eq!(secs.len(), 1);
    let body = &secs[0].body;
    assert!(body.contains("| this model, calibrated |"), "{body}");
    assert!(body.contains("opencr-mujoco: MuJoCo, geometry step alone | 8.23 |  | 8.60 |"));
    assert_eq!(
        secs[0].plots,
        vec!["calibrate_ftdcr_val_paths.svg".to_owned()]
    );
}
