//! Fig. 4.10 and Table 4.3: the KNN against the density of its training set.

use super::{
    COMMAND, FIG_4_10_EVERY_NTH, TABLE_4_3_PERCENT, module_data, paragraph, rms_cells,
    table_4_1_knn,
};
use crate::reproduce::report::{Options, Result, Section, ensure};
use cc_kinematics::Real;
use cc_sensing::Knn;
use cc_sensing::dataset::{FeatureSet, SpiralSweep};
use cc_sensing::eval::{Rms, evaluate};

/// One KNN of the density study.
#[derive(Clone, Debug, PartialEq)]
pub struct DensityRow {
    /// Features.
    pub features: FeatureSet,
    /// Every `n`-th training sample was kept.
    pub every_nth: usize,
    /// Training samples kept.
    pub samples: usize,
    /// RMS on the test sweep.
    pub test: Rms,
}

/// The figures of [`density`].
#[derive(Clone, Debug, PartialEq)]
pub struct DensityResults {
    /// Per feature set, per [`FIG_4_10_EVERY_NTH`].
    pub rows: Vec<DensityRow>,
    /// Percent change of the RMS from the densest to the sparsest set: rows `s`, `θ`, `φ`,
    /// columns encoder, magnet, both (Table 4.3's layout).
    pub percent_change: [[Real; 3]; 3],
}

/// The figures of [`density`]: Table 4.1's KNN on every `n`-th sample of module 0's training
/// sweep, tested on its test sweep.
///
/// # Errors
/// A dataset or a KNN cannot be built (never for the presets).
pub fn density_results() -> Result<DensityResults> {
    let data = module_data(0)?;
    let mut rows = Vec::new();
    let mut percent_change = [[0.0; 3]; 3];
    for (j, features) in FeatureSet::ALL.into_iter().enumerate() {
        for n in FIG_4_10_EVERY_NTH {
            let sub = data.train.every_nth(n);
            let knn = Knn::train(&sub, features, table_4_1_knn())?;
            rows.push(DensityRow {
                features,
                every_nth: n,
                samples: sub.len(),
                test: evaluate(&knn, &data.test.samples),
            });
        }
        let mine = &rows[rows.len() - FIG_4_10_EVERY_NTH.len()..];
        let (first, last) = (&mine[0].test, &mine[mine.len() - 1].test);
        let pct = |a: Real, b: Real| 100.0 * (b - a) / a;
        percent_change[0][j] = pct(first.s_m, last.s_m);
        percent_change[1][j] = pct(first.theta_rad, last.theta_rad);
        percent_change[2][j] = pct(first.phi_rad, last.phi_rad);
    }
    Ok(DensityResults {
        rows,
        percent_change,
    })
}

/// Fig. 4.10 and Table 4.3: the KNN's test RMS against the density of its training set.
///
/// # Errors
/// A claim of the section does not hold, or a KNN cannot be built.
pub fn density(_opts: &Options) -> Result<Section> {
    let d = density_results()?;
    let mut sec = Section::new(
        "KNN against training density (Fig. 4.10, Table 4.3)",
        COMMAND,
    );
    paragraph(
        &mut sec,
        "Table 4.1's KNN trained on every n-th sample of module 0's training sweep, tested on \
         its test sweep.",
    );
    let rows: Vec<Vec<String>> = d
        .rows
        .iter()
        .map(|r| {
            let mut row = vec![
                r.every_nth.to_string(),
                r.features.name().to_owned(),
                r.samples.to_string(),
            ];
            row.extend(rms_cells(&r.test));
            row
        })
        .collect();
    sec.table(
        &[
            "every n-th sample",
            "features",
            "samples",
            "s (mm)",
            "θ (°)",
            "φ (°)",
        ],
        &rows,
    );
    let step = 360.0 / SpiralSweep::default().points_per_turn as Real;
    paragraph(
        &mut sec,
        format!(
            "Along a length level consecutive samples advance φ by 360°/239 = {step:.3}°: every 40th \
         sample by {:.2}°, which clusters a level's samples near six directions, every 50th by \
         {:.2}°, which spreads them over the circle; hence φ's error drops from every 40th to \
         every 50th sample.",
            40.0 * step,
            50.0 * step
        ),
    );
    paragraph(
        &mut sec,
        "Percent change of the RMS, densest → every 50th sample (Table 4.3's in brackets):",
    );
    let rows: Vec<Vec<String>> = ["s", "θ", "φ"]
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut row = vec![(*p).to_owned()];
            for (ours, printed) in d.percent_change[i].iter().zip(TABLE_4_3_PERCENT[i]) {
                row.push(format!("{ours:.1} ({printed})"));
            }
            row
        })
        .collect();
    sec.table(&["parameter", "encoder", "magnet", "both"], &rows);
    paragraph(
        &mut sec,
        "Checked: every error grows from the densest to the sparsest set, and φ's error is \
         lower at every 50th sample than at every 40th for each feature set.",
    );
    for (i, row) in d.percent_change.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            ensure(*v > 0.0, || {
                format!(
                    "parameter {i}, {}: the error does not grow ({v:.1} %)",
                    FeatureSet::ALL[j].name()
                )
            })?;
        }
    }
    for f in FeatureSet::ALL {
        let at = |n| {
            d.rows
                .iter()
                .find(|r| r.features == f && r.every_nth == n)
                .map_or(Real::NAN, |r| r.test.phi_rad)
        };
        ensure(at(50) < at(40), || {
            format!("{}: φ at every 50th is not below every 40th", f.name())
        })?;
    }
    Ok(sec)
}
