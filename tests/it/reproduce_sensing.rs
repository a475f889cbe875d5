//! The reproduction of chapter 4 and section 2.4.4 (`cc_toolkit::reproduce::sensing`): the
//! dissertation's presets.

use cc_toolkit::reproduce::sensing::{
    fig_4_5_load_cases, table_4_1_knn, table_4_1_mlp, test_sweep,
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
