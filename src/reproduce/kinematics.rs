//! Chapter 2.3's kinematics as printed: the tendon-length inverse of eqs. 2.1–2.3, beside the
//! closed form of [`cc_kinematics::TendonMap::arc`].
//!
//! Eqs. 2.1–2.3 give the arc of a continuously routed section from its tendon lengths through
//! `√(l₁² + l₂² + l₃² − l₁l₂ − l₁l₃ − l₂l₃)`. The sum under the root is
//! `½ Σ (l_i − l_j)²`, about `(9/4) r² θ²`, but it is evaluated from squares of the lengths,
//! about `s²` each, so its rounding error is of order `ε s²` whatever `θ` is. Near straight the
//! root amplifies that: the bend angle's relative error grows like `ε (s / r θ)²`, twice the
//! digits that the tendon lengths themselves hold about `θ` (their conditioning is
//! `s / r θ`), and below `θ ≈ √ε s / r` the formula returns rounding noise. `TendonMap::arc`
//! forms the tendon-length *differences* first (exact in floating point for nearby lengths)
//! and loses only what the lengths hold. [`tendon_inverse_near_straight`] measures both.
//!
//! Rerun with `cargo run --release --example reproduce -- kinematics`.

use super::report::{self, Options, Result, Section};
use crate::plot::{Panel, line_panels};
use cc_kinematics::{ArcParams, Real, Routing, TendonMap};

/// The rerun command of this module's sections.
const COMMAND: &str = "cargo run --release --example reproduce -- kinematics";

/// The dissertation's eqs. 2.1–2.3 for continuous routing with tendons at 90°, 210°, 330°,
/// with `φ` corrected by the π/2 frame offset (the printed eq. 2.3 measures `φ` from tendon 1
/// at 0°) and a quadrant-correct `atan2`: `s = (l₁ + l₂ + l₃)/3`,
/// `θ = 2 √(l₁² + l₂² + l₃² − l₁l₂ − l₁l₃ − l₂l₃) / 3r`, `φ = atan2(l₂ + l₃ − 2l₁, √3 (l₂ − l₃))`.
///
/// Kept to measure what it loses ([`tendon_inverse_near_straight`]): it agrees with
/// [`TendonMap::arc`] but loses about half the digits of `θ` near straight, where the square
/// root of a cancelling sum of squares amplifies rounding from `ε l²` to `√ε l`. Lengths in
/// metres, `tendon_radius` in metres.
pub fn arc_from_tendons_eq_2_1(lengths: [Real; 3], tendon_radius: Real) -> ArcParams {
    let [l1, l2, l3] = lengths;
    let s = (l1 + l2 + l3) / 3.0;
    let q = l1 * l1 + l2 * l2 + l3 * l3 - l1 * l2 - l1 * l3 - l2 * l3;
    let theta = 2.0 * q.max(0.0).sqrt() / (3.0 * tendon_radius);
    let phi = (l2 + l3 - 2.0 * l1).atan2(3f64.sqrt() * (l2 - l3));
    ArcParams::from_bend_angle(s, theta, phi)
}

/// The section of the study: a second-generation module (r = 40 mm) with continuous routing,
/// which eqs. 2.1–2.3 invert exactly.
pub fn study_section() -> cc_kinematics::Section {
    let mut sec = cc_kinematics::Section::origami_gen2();
    sec.routing = Routing::Continuous;
    sec
}

/// Arc length (m) and bending direction (rad) of the study's arcs.
pub const STUDY_LENGTH: Real = 0.14;
/// Bending direction of the study's arcs, rad.
pub const STUDY_DIRECTION: Real = 0.5;

/// One bend angle of [`tendon_inverse_near_straight`]: the bend recovered from the tendon
/// lengths of the arc `(STUDY_LENGTH, θ, STUDY_DIRECTION)` by both inverses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InverseAtBend {
    /// The bend angle `θ` of the arc, rad.
    pub bend: Real,
    /// `|θ − θ̂|` of eqs. 2.1–2.3 as printed, rad.
    pub printed_error: Real,
    /// `|θ − θ̂|` of [`TendonMap::arc`], rad.
    pub closed_form_error: Real,
}

/// Correct decimal digits of an estimate with relative error `rel`: `−log₁₀ rel`, between 0
/// and 16 (an exact answer keeps all of them).
pub fn digits(rel: Real) -> Real {
    let d = -rel.log10();
    if d >= 16.0 {
        16.0
    } else if d > 0.0 {
        d
    } else {
        // Also turns −0 (an estimate of 0 for a non-zero θ) into 0.
        0.0
    }
}

impl InverseAtBend {
    /// Correct digits of the printed formula's `θ`.
    pub fn printed_digits(&self) -> Real {
        digits(self.printed_error / self.bend)
    }

    /// Correct digits of [`TendonMap::arc`]'s `θ`.
    pub fn closed_form_digits(&self) -> Real {
        digits(self.closed_form_error / self.bend)
    }

    /// The digits the tendon lengths hold about `θ`: their rounding, `ε s` per length, moves
    /// `θ` by about `ε s / r` (the conditioning `s / r θ` of the inverse).
    pub fn held_digits(&self, tendon_radius: Real) -> Real {
        digits(Real::EPSILON * STUDY_LENGTH / (tendon_radius * self.bend))
    }
}

/// What [`tendon_inverse_near_straight`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct TendonInverseStudy {
    /// Tendon radius of the section, m.
    pub tendon_radius: Real,
    /// One entry per bend angle, from 1 rad down to 1e-12 rad by decades.
    pub rows: Vec<InverseAtBend>,
}

impl TendonInverseStudy {
    /// Bound on the closed form's error from the rounding of the tendon lengths:
    /// `64 ε s / r` rad (a few ulps of the lengths, divided by `r`).
    pub fn closed_form_bound(&self) -> Real {
        64.0 * Real::EPSILON * STUDY_LENGTH / self.tendon_radius
    }

    /// Bound on the printed formula's error: the sum under its root, six products and five
    /// sums of terms up to `3 s²`, carries a rounding error `δ ≤ 12 ε s²`, and
    /// `√(Q + δ) − √Q ≤ √δ`, so `|Δθ| ≤ (2 / 3r) √(12 ε) s` rad, plus the closed form's bound
    /// for the rounding of the lengths themselves.
    pub fn printed_bound(&self) -> Real {
        2.0 / (3.0 * self.tendon_radius) * (12.0 * Real::EPSILON).sqrt() * STUDY_LENGTH
            + self.closed_form_bound()
    }
}

/// Measures both inverses on the arcs `(s = 0.14 m, θ, φ = 0.5)` of [`study_section`], for
/// `θ = 1, 0.1, …, 1e-12` rad. Deterministic: no randomness.
pub fn measure_tendon_inverse() -> Result<TendonInverseStudy> {
    let sec = study_section();
    let map = TendonMap::new(&sec);
    let rows = (0..=12)
        .map(|k| {
            let bend = 10f64.powi(-k);
            let arc = ArcParams::from_bend_angle(STUDY_LENGTH, bend, STUDY_DIRECTION);
            let l = map.lengths(&arc);
            let printed = arc_from_tendons_eq_2_1(l, sec.tendon_radius);
            let ours = map.arc(l)?;
            Ok(InverseAtBend {
                bend,
                printed_error: (printed.bend_angle() - bend).abs(),
                closed_form_error: (ours.bend_angle() - bend).abs(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(TendonInverseStudy {
        tendon_radius: sec.tendon_radius,
        rows,
    })
}

/// Eqs. 2.1–2.3 against [`TendonMap::arc`] near straight: the error and correct digits of `θ`
/// from the tendon lengths of arcs from 1 rad down to 1e-12 rad, with the digits the lengths
/// hold. Checks the claims it prints: both errors within their rounding bounds at every `θ`;
/// where the lengths hold 8 to 14.5 digits, the printed form keeps at most `2 × held − 13`
/// (its relative error, about `k ε (s / r θ)²`, would need `k < 2e-3` to keep more; the
/// rounding of its sum of squares makes `k` of order 0.1); at `θ ≤ 1e-9` rad, below its
/// floor `√ε s / r`, not one digit.
///
/// # Errors
/// A tendon inverse fails, a claim does not hold, or the picture cannot be written.
pub fn tendon_inverse_near_straight(opts: &Options) -> Result<Section> {
    let study = measure_tendon_inverse()?;
    let r = study.tendon_radius;
    for row in &study.rows {
        report::ensure(row.closed_form_error <= study.closed_form_bound(), || {
            format!(
                "TendonMap::arc at θ = {:e}: error {:e} above {:e}",
                row.bend,
                row.closed_form_error,
                study.closed_form_bound()
            )
        })?;
        report::ensure(row.printed_error <= study.printed_bound(), || {
            format!(
                "eqs. 2.1–2.3 at θ = {:e}: error {:e} above {:e}",
                row.bend,
                row.printed_error,
                study.printed_bound()
            )
        })?;
        let held = row.held_digits(r);
        if (8.0..=14.5).contains(&held) {
            report::ensure(row.printed_digits() <= 2.0 * held - 13.0, || {
                format!(
                    "eqs. 2.1–2.3 at θ = {:e} keep {:.1} digits of the {held:.1} held",
                    row.bend,
                    row.printed_digits(),
                )
            })?;
        }
        if row.bend <= 1e-9 {
            report::ensure(row.printed_digits() < 1.0, || {
                format!(
                    "eqs. 2.1–2.3 at θ = {:e} keep {:.1} digits below their floor",
                    row.bend,
                    row.printed_digits(),
                )
            })?;
        }
    }
    let mut section = Section::new(
        "Tendon-length inverse near straight (eqs. 2.1–2.3)",
        COMMAND,
    );
    section.line(format!(
        "Bend angle recovered from the tendon lengths of arcs s = {STUDY_LENGTH} m, φ = \
         {STUDY_DIRECTION} rad on a continuously routed second-generation module (r = {} mm). \
         The printed form squares the lengths before it subtracts; the closed form \
         (`TendonMap::arc`) subtracts first. Digits are correct decimal digits of θ; \"held\" \
         is what the rounded lengths determine (ε s / r θ).",
        r * 1e3
    ));
    let rows: Vec<Vec<String>> = study
        .rows
        .iter()
        .map(|row| {
            vec![
                format!("{:.0e}", row.bend),
                format!("{:.1e}", row.printed_error),
                format!("{:.1}", row.printed_digits()),
                format!("{:.1e}", row.closed_form_error),
                format!("{:.1}", row.closed_form_digits()),
                format!("{:.1}", row.held_digits(r)),
            ]
        })
        .collect();
    section.table(
        &[
            "θ [rad]",
            "eqs. 2.1–2.3 error [rad]",
            "digits",
            "closed form error [rad]",
            "digits",
            "held",
        ],
        &rows,
    );
    section.line(format!(
        "The printed form loses about twice the digits the lengths lose (its relative error \
         grows as ε (s / r θ)²) and keeps none below θ ≈ √ε s / r = {:.0e} rad; the closed \
         form keeps what the lengths hold. Bounds from the rounding model, which hold at every \
         θ above: closed form ≤ 64 ε s / r = {:.1e} rad, printed form ≤ (2 / 3r) √(12 ε) s + \
         that = {:.1e} rad.",
        Real::EPSILON.sqrt() * STUDY_LENGTH / r,
        study.closed_form_bound(),
        study.printed_bound()
    ));
    if let Some(path) = opts.plot_path("kinematics_tendon_inverse.svg")? {
        let series = |name: &str, f: &dyn Fn(&InverseAtBend) -> Real| {
            (
                name.to_string(),
                study
                    .rows
                    .iter()
                    .map(|row| (row.bend.log10(), f(row)))
                    .collect(),
            )
        };
        line_panels(
            &path,
            (700, 420),
            1,
            &[Panel {
                title: "correct digits of θ from the tendon lengths".into(),
                x_label: "log10 θ [rad]".into(),
                y_label: "digits".into(),
                series: vec![
                    series("eqs. 2.1–2.3 as printed", &|row| row.printed_digits()),
                    series("TendonMap::arc", &|row| row.closed_form_digits()),
                    series("held by the lengths", &|row| row.held_digits(r)),
                ],
            }],
        )?;
        section.plot("kinematics_tendon_inverse.svg");
    }
    Ok(section)
}

/// Every study of this module, in order.
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> Result<Vec<Section>> {
    Ok(vec![tendon_inverse_near_straight(opts)?])
}
