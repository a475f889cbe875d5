//! The reproduction of chapter 4 and section 2.4.4 (`cc_toolkit::reproduce::sensing`): the
//! dissertation's presets, and the figures of its studies at the level `RESULTS.md` claims.
//! Each study also checks its own printed claims (`report::ensure`), so running it is a test.

use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::sensing::{
    self, FIG_4_10_EVERY_NTH, MOCAP_NOISE, Method, SensingStudy, cross_module_results,
    density_results, fig_4_5_load_cases, mocap_level_phi_bound, mocap_results, regressor_results,
    table_4_1_knn, table_4_1_mlp, test_sweep,
};
use cc_toolkit::sensing::dataset::{DatasetSettings, FeatureSet, SpiralSweep};
use cc_toolkit::sensing::{Distance, Mlp, MlpSettings};
use std::f64::consts::{FRAC_PI_4, PI};

/// Table 4.1 as printed: one Euclidean neighbour; hidden layers [30, 15], [30, 30] and
/// [36, 18, 9]. The networks' sizes follow by hand: `Σ (inputs + 1) · outputs` over the layers
/// `features → hidden → 3`.
#[test]
fn table_4_1_presets_have_the_printed_sizes() {
    let knn = table_4_1_knn();
    assert_eq!((knn.k, knn.distance), (1, Distance::Euclidean));
    let data = DatasetSettings {
        sweep: SpiralSweep {
            s_levels: 2,
            turns_per_level: 1,
            points_per_turn: 20,
            passes: 1,
            ..SpiralSweep::default()
        },
        ..DatasetSettings::default()
    }
    .generate()
    .unwrap();
    for (features, hidden, parameters) in [
        (FeatureSet::Encoder, vec![30, 15], 4 * 30 + 31 * 15 + 16 * 3),
        (FeatureSet::Magnet, vec![30, 30], 4 * 30 + 31 * 30 + 31 * 3),
        (
            FeatureSet::Both,
            vec![36, 18, 9],
            7 * 36 + 37 * 18 + 19 * 9 + 10 * 3,
        ),
    ] {
        let settings = table_4_1_mlp(features);
        assert_eq!(settings.hidden, hidden);
        // Only the layers come from the table; the rest is the library's default.
        assert_eq!(
            MlpSettings {
                hidden: MlpSettings::default().hidden,
                ..settings.clone()
            },
            MlpSettings::default()
        );
        let untrained = MlpSettings {
            epochs: 0,
            ..settings
        };
        let net = Mlp::train(&data, features, &untrained).unwrap();
        assert_eq!(net.parameters(), parameters, "{features:?}");
    }
}

/// Section 4.2.4's test sweep: coarser than the training sweep, inside its range, one pass of
/// 4 levels × 2 turns × 72 points, its lengths on the training levels.
#[test]
fn test_sweep_is_coarser_and_inside_the_training_range() {
    let training = SpiralSweep::default().points().unwrap();
    let test = test_sweep().points().unwrap();
    assert_eq!(test.len(), 4 * 2 * 72);
    assert!(test.len() * 20 < training.len());
    let levels: Vec<f64> = training.iter().map(|p| p.arc.length).collect();
    for p in &test {
        // The same level formula on the same bounds: the lengths are equal to the bit.
        assert!(levels.contains(&p.arc.length), "{}", p.arc.length);
        let theta = p.arc.bend_angle();
        assert!((PI / 9.0 - 1e-12..=FRAC_PI_4 + 1e-12).contains(&theta));
    }
}

/// Fig. 4.5's templates: κ from 3.74 to 11.22 1/m at s = 0.14 m (printed to two decimals, so
/// within 0.005), five templates read three times each, starting from (0.14 m, π/9, 0).
#[test]
fn load_templates_span_the_printed_curvatures() {
    let load = fig_4_5_load_cases();
    let kappa = load.template_curvatures();
    assert_eq!(kappa.len(), 5);
    assert!((kappa[0] - 3.74).abs() < 0.005, "{kappa:?}");
    assert!((kappa[4] - 11.22).abs() < 0.005, "{kappa:?}");
    assert!(kappa.windows(2).all(|w| w[1] > w[0]));
    assert_eq!(load.repeats, 3);
    let c = load.commanded;
    assert!((c.length - 0.14).abs() < 1e-15 && (c.bend_angle() - PI / 9.0).abs() < 1e-15);
    assert_eq!(c.bend_direction, 0.0);
}

/// Section 2.4.4 with tracker noise: both estimators' `s` and `θ` errors follow from the noise
/// alone (√2 σ_p along the chord, √2 σ_R between the normals), and only the printed `φ`
/// depends on the base's pose.
#[test]
fn mocap_study_measures_the_printed_formulas() {
    let section = sensing::mocap(&Options::default()).unwrap();
    assert!(section.body.contains("section 2.4.4 as printed"));
    let rows = mocap_results().unwrap();
    assert_eq!(rows.len(), 6);
    let tilt = 2f64.sqrt() * MOCAP_NOISE.1;
    for r in &rows {
        for e in [&r.printed, &r.offset, &r.library] {
            // An RMS of 2000 samples has a relative standard error of 1/√4000 = 1.6 %.
            assert!((e.theta_rad / tilt - 1.0).abs() < 0.1, "{r:?}");
        }
        if r.base == "level" {
            // The normals carry the orientation noise, the printed offset only the position
            // noise: the library's φ may be up to 0.18 m · σ_R / 2σ_p = 0.18 · 4e-3 / 4e-4 = 1.8
            // times the printed one.
            let bound = 0.18 * 4e-3 / 4e-4;
            assert!((mocap_level_phi_bound() - bound).abs() < 1e-12);
            assert!(r.library.phi_rad < bound * r.printed.phi_rad, "{r:?}");
            // The offset read in the measured base frame carries both noises: at least √2
            // worse than the normals (5 % below for the sampling error of the RMS).
            assert!(
                r.offset.phi_rad > 0.95 * 2f64.sqrt() * r.library.phi_rad,
                "{r:?}"
            );
        } else {
            // The base is turned 30° and tilted 20°: the printed φ reads tens of degrees of
            // the heading, far above the ≤ 10° the noise gives the library's estimator.
            assert!(r.printed.phi_rad > 30f64.to_radians(), "{r:?}");
            assert!(r.library.phi_rad < 10f64.to_radians(), "{r:?}");
        }
    }
    assert_eq!(mocap_results().unwrap(), rows, "seeded: the figures repeat");
}

/// Fig. 4.10: the sparser sets keep `⌈17 208 / n⌉` samples, and every error grows from the
/// densest to the sparsest (the study checks its other claims itself).
#[test]
fn density_study_thins_the_training_set() {
    sensing::density(&Options::default()).unwrap();
    let d = density_results().unwrap();
    assert_eq!(d.rows.len(), 3 * FIG_4_10_EVERY_NTH.len());
    for r in &d.rows {
        assert_eq!(r.samples, 17_208usize.div_ceil(r.every_nth), "{r:?}");
        assert_eq!(r.test.samples, 576);
    }
    assert!(
        d.percent_change.iter().flatten().all(|v| *v > 0.0),
        "{:?}",
        d.percent_change
    );
}

/// Across modules: the encoder KNN transfers to another fabrication draw at the level the
/// docs claim (sub-millimetre, below 2°), the magnet KNN does not (errors of the order of the
/// dissertation's worst, 15.48 mm and 110.2°: here above 5 mm and 45°). On its own module the
/// KNN is the density study's densest KNN: the same figures.
#[test]
fn cross_module_study_separates_encoders_from_the_magnet() {
    sensing::cross_module(&Options::default()).unwrap();
    let rows = cross_module_results().unwrap();
    let density = density_results().unwrap();
    for r in &rows {
        let densest = density
            .rows
            .iter()
            .find(|d| d.features == r.features && d.every_nth == 1)
            .unwrap();
        assert_eq!(r.same_module, densest.test);
    }
    let e = &rows[0].other_module;
    assert!(e.s_m < 1e-3 && e.theta_rad < 2f64.to_radians() && e.phi_rad < 2f64.to_radians());
    let m = &rows[1].other_module;
    assert!(m.s_m > 5e-3 && m.phi_rad > 45f64.to_radians(), "{m:?}");
}

/// Table 4.2 and Figs. 4.8, 4.9, 4.11 at the configuration of `RESULTS.md` (about 100 s of
/// MLP training at release speed; computed once per test process, the results are cached).
#[test]
fn regressor_study_holds_its_claims() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("reproduce-sensing");
    let opts = Options {
        plots: Some(dir.clone()),
    };
    let section = sensing::regressors(&opts).unwrap();
    assert_eq!(section.plots, ["fig_4_8.svg"]);
    assert!(
        std::fs::read_to_string(dir.join("fig_4_8.svg"))
            .unwrap()
            .contains("<svg")
    );
    let r = regressor_results(&SensingStudy::default()).unwrap();
    assert_eq!(r.runs.len(), 6);
    assert_eq!(r.sizes, [17_208, 576, 15]);
    for run in &r.runs {
        let t = run.training;
        assert_eq!(t.is_some(), run.method == Method::Mlp);
        if let Some(t) = t {
            assert!(t.epochs <= 40 && t.samples == 1000, "{t:?}");
        }
        // Every model, in its own module, stays well inside the dissertation's worst case
        // (15.48 mm, 13.37°, 110.2°): below 1 mm, 1° and 10°.
        let e = &run.test;
        assert!(
            e.s_m < 1e-3 && e.theta_rad < 1f64.to_radians(),
            "{}: {e:?}",
            run.label()
        );
        assert!(e.phi_rad < 10f64.to_radians(), "{}: {e:?}", run.label());
    }
    let p = r.predictions.as_ref().unwrap();
    assert_eq!((p.samples.len(), p.knn.len(), p.mlp.len()), (576, 576, 576));
}
