//! Section 2.4.4: shape from motion capture, the printed plate formulas against the
//! library's estimator.

use super::{COMMAND, paragraph};
use crate::reproduce::report::{Options, Result, Section, ensure};
use cc_kinematics::math::pose;
use cc_kinematics::{ArcParams, Pose, Real, Section as KinematicSection, Vec3};
use cc_sensing::SensingError;
use cc_sensing::eval::{Rms, angle_difference};
use nalgebra::Rotation3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;

/// Section 2.4.4's formulas as printed: `θ` from the plate normals, `s` from the chord by the
/// cosine rule, `φ` from the tip offset in **world** coordinates, 0 inside a 0.5 mm dead zone.
fn printed_estimate(base: &Pose, tip: &Pose) -> std::result::Result<ArcParams, SensingError> {
    use crate::reproduce::module::{PRINTED_DEAD_ZONE_M, printed_plate_estimate};
    Ok(printed_plate_estimate(base, tip, PRINTED_DEAD_ZONE_M)?.arc)
}

/// The library's estimator of the arc from plate poses, and its name in the table.
fn library_estimate(base: &Pose, tip: &Pose) -> std::result::Result<ArcParams, SensingError> {
    let settings = cc_sensing::mocap::MocapSettings::default();
    Ok(cc_sensing::mocap::from_plates(base, tip, &settings)?.arc)
}

/// The alternative issue 11 rejected: the printed formulas with the tip offset rotated into
/// the measured base frame (`θ` from the normals, `s` by the cosine rule, no dead zone).
fn offset_estimate(base: &Pose, tip: &Pose) -> std::result::Result<ArcParams, SensingError> {
    use cc_sensing::mocap::{arc_length_from_chord, bend_angle};
    let theta = bend_angle(base, tip);
    let d = base.rotation.inverse() * (tip.translation.vector - base.translation.vector);
    let s = arc_length_from_chord(d.norm(), theta);
    Ok(ArcParams::from_bend_angle(s, theta, d.y.atan2(d.x)))
}

/// How [`library_estimate`] is called in the text.
const LIBRARY_ESTIMATOR: &str = "`cc_sensing::mocap::from_plates`";

/// Pose pairs per row of the motion-capture study.
pub const MOCAP_PAIRS: usize = 2000;

/// Tracker noise of the motion-capture study: 0.2 mm per axis on plate positions, and
/// 0.2 mm / 50 mm = 4 mrad (0.23°) per axis on plate orientations, i.e. marker rigid bodies
/// about 50 mm across.
pub const MOCAP_NOISE: (Real, Real) = (2e-4, 2e-4 / 0.05);

/// How much worse than the printed formulas the library's `φ` may be, on a level base:
/// `s_max σ_R / (2 σ_p)`.
///
/// On a level base the printed formulas read the world frame, which is the base frame without
/// noise: their tip offset `s θ / 2` carries the noise of two plate positions, `√2 σ_p` per
/// axis, so `σ_φ ≈ 2√2 σ_p / (s θ)`. The library reads `φ` from the plate normals, each
/// tilted by `σ_R` per axis: `σ_φ ≈ √2 σ_R / θ`. The ratio is `s σ_R / (2 σ_p)`, largest at
/// origami-gen2's longest `s = 0.18 m`: 1.8.
pub fn mocap_level_phi_bound() -> Real {
    let (sp, sr) = MOCAP_NOISE;
    let s_max = KinematicSection::origami_gen2().length_max;
    s_max * sr / (2.0 * sp)
}

/// How much better the library's `φ` is than the tip offset read in the measured base frame,
/// at least: `√2`.
///
/// Rotating the offset into the measured base frame removes the heading bias but adds the
/// base's orientation noise to the offset's: `σ_φ ≈ 2 √(2σ_p²/s² + σ_R²) / θ` against the
/// normals' `√2 σ_R / θ`, a ratio `√2 √(1 + 2σ_p² / (s σ_R)²) ≥ √2` at every `s`.
pub const MOCAP_OFFSET_RATIO: Real = std::f64::consts::SQRT_2;

/// One row of the motion-capture study: a base pose and a band of bend angles.
#[derive(Clone, Debug, PartialEq)]
pub struct MocapRow {
    /// The base plate: `level` (the world frame) or `tilted 20°, turned 30°`.
    pub base: &'static str,
    /// The band of bend angles, degrees.
    pub theta_deg: (Real, Real),
    /// RMS errors of the printed formulas (`kappa_per_m` too).
    pub printed: Rms,
    /// RMS errors of the rejected alternative: the tip offset in the measured base frame.
    pub offset: Rms,
    /// RMS errors of the library's estimator.
    pub library: Rms,
}

/// The figures of [`mocap`]: for each base and bend band, both estimators' RMS errors on
/// [`MOCAP_PAIRS`] noisy pose pairs (seeded).
///
/// # Errors
/// An estimator refuses a pose pair (never for these poses).
pub fn mocap_results() -> Result<Vec<MocapRow>> {
    let mut rng = StdRng::seed_from_u64(7);
    let section = KinematicSection::origami_gen2();
    let np = Normal::new(0.0, MOCAP_NOISE.0)?;
    let nr = Normal::new(0.0, MOCAP_NOISE.1)?;
    let noisy = |p: &Pose, rng: &mut StdRng| {
        let dp = Vec3::new(np.sample(rng), np.sample(rng), np.sample(rng));
        let dr = Vec3::new(nr.sample(rng), nr.sample(rng), nr.sample(rng));
        pose(p.translation.vector + dp, Rotation3::new(dr) * p.rotation)
    };
    let tilted = pose(
        Vec3::new(0.1, -0.2, 0.3),
        Rotation3::from_axis_angle(&Vec3::z_axis(), 30f64.to_radians())
            * Rotation3::from_axis_angle(&Vec3::x_axis(), 20f64.to_radians()),
    );
    let mut rows = Vec::new();
    for (base_name, base) in [
        ("level", Pose::identity()),
        ("tilted 20°, turned 30°", tilted),
    ] {
        for (lo, hi) in [(1.0, 5.0), (20.0, 45.0), (45.0, 90.0)] {
            let mut sums = [[0.0; 4]; 3];
            for _ in 0..MOCAP_PAIRS {
                let s = rng.random_range(section.length_min..section.length_max);
                let theta = rng.random_range(lo..hi as Real).to_radians();
                let phi = rng.random_range(-PI..PI);
                let truth = ArcParams::from_bend_angle(s, theta, phi);
                let tip = base * truth.to_exp().transform();
                let (b, t) = (noisy(&base, &mut rng), noisy(&tip, &mut rng));
                for (sum, e) in sums.iter_mut().zip([
                    printed_estimate(&b, &t)?,
                    offset_estimate(&b, &t)?,
                    library_estimate(&b, &t)?,
                ]) {
                    sum[0] += (e.length - s).powi(2);
                    sum[1] += (e.bend_angle() - theta).powi(2);
                    sum[2] += angle_difference(e.bend_direction, phi).powi(2);
                    sum[3] += (e.curvature - truth.curvature).powi(2);
                }
            }
            let rms = |sum: [Real; 4]| {
                let r = sum.map(|v| (v / MOCAP_PAIRS as Real).sqrt());
                Rms {
                    s_m: r[0],
                    theta_rad: r[1],
                    phi_rad: r[2],
                    kappa_per_m: r[3],
                    samples: MOCAP_PAIRS,
                }
            };
            rows.push(MocapRow {
                base: base_name,
                theta_deg: (lo, hi),
                printed: rms(sums[0]),
                offset: rms(sums[1]),
                library: rms(sums[2]),
            });
        }
    }
    Ok(rows)
}

/// Section 2.4.4: the printed plate formulas against the library's estimator, on plate poses
/// with tracker noise, from a level base and from a tilted, turned one.
///
/// # Errors
/// A claim of the section does not hold, or an estimator fails.
pub fn mocap(_opts: &Options) -> Result<Section> {
    let rows = mocap_results()?;
    let mut sec = Section::new("Shape from motion capture (section 2.4.4)", COMMAND);
    let (sp, sr) = MOCAP_NOISE;
    paragraph(
        &mut sec,
        format!(
            "{MOCAP_PAIRS} noisy plate-pose pairs per row: {:.1} mm per axis on plate positions, \
         {:.2}° per axis on plate orientations (marker rigid bodies about 50 mm across); \
         s uniform over origami-gen2's range, φ uniform. The printed formulas read φ from the \
         tip offset in world coordinates; the library's estimator, {LIBRARY_ESTIMATOR}, reads \
         the bending plane from the plate normals in the base frame; the third row of each \
         band is the alternative it was chosen over, the tip offset rotated into the measured \
         base frame.",
            sp * 1e3,
            sr.to_degrees()
        ),
    );
    let mut table = Vec::new();
    for r in &rows {
        for (name, e) in [
            ("section 2.4.4 as printed", &r.printed),
            ("library", &r.library),
            ("offset in the base frame (not kept)", &r.offset),
        ] {
            table.push(vec![
                r.base.to_owned(),
                format!("{}–{}°", r.theta_deg.0, r.theta_deg.1),
                name.to_owned(),
                format!("{:.3}", 1e3 * e.s_m),
                format!("{:.3}", e.theta_rad.to_degrees()),
                format!("{:.2}", e.phi_rad.to_degrees()),
            ]);
        }
    }
    sec.table(
        &[
            "base",
            "θ range",
            "estimator",
            "s RMS (mm)",
            "θ RMS (°)",
            "φ RMS (°)",
        ],
        &table,
    );
    // The noise of the chord is that of two plate positions, √2 σ_p per axis; at small bends
    // the chord is the arc and its length error is that component. The bend angle is the angle
    // between two normals each tilted by σ_R per axis: √2 σ_R in the bending plane.
    let (chord, tilt) = (2f64.sqrt() * sp, 2f64.sqrt() * sr);
    let level_bound = mocap_level_phi_bound();
    paragraph(
        &mut sec,
        format!(
            "Checked: both estimators' s error at small bends is the chord's noise √2 σ_p = {:.3} mm \
         and their θ error the normals' √2 σ_R = {:.3}°, within 10 % (the RMS of {MOCAP_PAIRS} \
         samples is good to 2 %), and they agree on s and θ within 5 %; from a level base the \
         library's φ error is below {level_bound:.2} times the printed one (the normals carry the \
         orientation noise, the printed offset only the position noise: a ratio s σ_R / 2σ_p); \
         in every band the offset read in the measured base frame is at least √2 × 0.95 times \
         worse than the library's φ (it carries both); from the tilted base the printed φ error \
         is more than three times the library's in every band (it reads the base's heading as \
         bending direction).",
            chord * 1e3,
            tilt.to_degrees()
        ),
    );
    for r in &rows {
        let band = format!("{} {}–{}°", r.base, r.theta_deg.0, r.theta_deg.1);
        for (name, e) in [
            ("printed", &r.printed),
            ("offset", &r.offset),
            ("library", &r.library),
        ] {
            ensure((e.theta_rad / tilt - 1.0).abs() < 0.1, || {
                format!(
                    "{band}: {name} θ RMS {:.3}° is not √2 σ_R",
                    e.theta_rad.to_degrees()
                )
            })?;
            if r.theta_deg.1 <= 5.0 {
                ensure((e.s_m / chord - 1.0).abs() < 0.1, || {
                    format!("{band}: {name} s RMS {:.3} mm is not √2 σ_p", e.s_m * 1e3)
                })?;
            }
        }
        ensure(
            (r.library.s_m / r.printed.s_m - 1.0).abs() < 0.05
                && (r.library.theta_rad / r.printed.theta_rad - 1.0).abs() < 0.05,
            || format!("{band}: the estimators disagree on s or θ: {r:?}"),
        )?;
        ensure(
            r.offset.phi_rad > 0.95 * MOCAP_OFFSET_RATIO * r.library.phi_rad,
            || format!("{band}: the base-frame offset's φ is not worse than the normals': {r:?}"),
        )?;
        if r.base == "level" {
            ensure(r.library.phi_rad < level_bound * r.printed.phi_rad, || {
                format!("{band}: the library's φ is far worse than the printed one: {r:?}")
            })?;
        } else {
            ensure(r.printed.phi_rad > 3.0 * r.library.phi_rad, || {
                format!("{band}: the printed φ is not biased by the base: {r:?}")
            })?;
        }
    }
    Ok(sec)
}
