//! Section 4.4: a KNN trained on one module, tested on another fabrication draw.

use super::{COMMAND, TABLE_4_2_WORST, module_data, paragraph, rms_cells, table_4_1_knn};
use crate::reproduce::report::{Options, Result, Section, ensure};
use cc_sensing::Knn;
use cc_sensing::dataset::FeatureSet;
use cc_sensing::eval::{Rms, evaluate};

/// One feature set of the cross-module study.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossModuleRow {
    /// Features.
    pub features: FeatureSet,
    /// RMS on module 0's own test sweep.
    pub same_module: Rms,
    /// RMS on module 1's test sweep.
    pub other_module: Rms,
}

/// The figures of [`cross_module`]: Table 4.1's KNN trained on module 0's training sweep,
/// tested on module 0's and on module 1's test sweeps.
///
/// # Errors
/// A dataset or a KNN cannot be built (never for the presets).
pub fn cross_module_results() -> Result<Vec<CrossModuleRow>> {
    let (zero, one) = (module_data(0)?, module_data(1)?);
    FeatureSet::ALL
        .into_iter()
        .map(|features| {
            let knn = Knn::train(&zero.train, features, table_4_1_knn())?;
            Ok(CrossModuleRow {
                features,
                same_module: evaluate(&knn, &zero.test.samples),
                other_module: evaluate(&knn, &one.test.samples),
            })
        })
        .collect()
}

/// Fabrication variation: a KNN trained on one module and tested on another (the
/// dissertation's Fig. 4.9 covers two modules; section 4.4 attributes part of the error to
/// "small variability in origami modules' stiffness due to fabrication process").
///
/// # Errors
/// A claim of the section does not hold, or a KNN cannot be built.
pub fn cross_module(_opts: &Options) -> Result<Section> {
    let rows = cross_module_results()?;
    let mut sec = Section::new("KNN across modules (fabrication variation)", COMMAND);
    let f = cc_sensing::dataset::FabricationSpread::default();
    paragraph(
        &mut sec,
        format!(
            "Table 4.1's KNN trained on module 0's training sweep, tested on module 0's and on \
         module 1's test sweeps. The two modules are two fabrication draws: tendon radius \
         ±{:.1} mm, spool diameter ±{:.0} %, magnet offset ±{:.1} mm and tilt ±{:.1}° per axis, \
         remanence ±{:.0} % (1 σ).",
            f.tendon_radius * 1e3,
            f.spool_diameter * 100.0,
            f.magnet_offset * 1e3,
            f.magnet_tilt.to_degrees(),
            f.remanence * 100.0
        ),
    );
    let mut table = Vec::new();
    for r in &rows {
        for (to, e) in [("0 → 0", &r.same_module), ("0 → 1", &r.other_module)] {
            let mut row = vec![format!("KNN / {} / {to}", r.features.name())];
            row.extend(rms_cells(e));
            table.push(row);
        }
    }
    sec.table(
        &["model / features / modules", "s (mm)", "θ (°)", "φ (°)"],
        &table,
    );
    paragraph(
        &mut sec,
        format!(
            "The dissertation's worst cases, for comparison: {} {} mm, {} {}°, {} {}°.",
            TABLE_4_2_WORST[0].0,
            TABLE_4_2_WORST[0].1,
            TABLE_4_2_WORST[1].0,
            TABLE_4_2_WORST[1].1,
            TABLE_4_2_WORST[2].0,
            TABLE_4_2_WORST[2].1
        ),
    );
    paragraph(
        &mut sec,
        "Checked: the encoder KNN transfers (sub-millimetre, below 2° in θ and φ on module 1); \
         the magnet features do not (on module 1 the magnet KNN's s and φ errors are more than \
         ten times the encoder KNN's).",
    );
    let get = |f: FeatureSet| rows.iter().find(|r| r.features == f);
    if let (Some(e), Some(m)) = (get(FeatureSet::Encoder), get(FeatureSet::Magnet)) {
        let (e, m) = (&e.other_module, &m.other_module);
        ensure(
            e.s_m < 1e-3 && e.theta_rad < 2f64.to_radians() && e.phi_rad < 2f64.to_radians(),
            || format!("the encoder KNN does not transfer: {e:?}"),
        )?;
        ensure(m.s_m > 10.0 * e.s_m && m.phi_rad > 10.0 * e.phi_rad, || {
            format!("the magnet KNN transfers: {m:?} vs encoder {e:?}")
        })?;
    }
    Ok(sec)
}
