//! Chapter 2's single-module results: section 2.4.4's motion-capture formulas as printed.
//!
//! [`printed_plate_estimate`] is section 2.4.4's estimator as the dissertation prints it, with
//! `φ` read from the world (camera) frame; the library's estimator,
//! [`cc_sensing::mocap::from_plates`], reads it in the base plate's frame. Both share the
//! cosine rule and the dead zone ([`cc_sensing::mocap::arc_from_chord`]): they differ only in
//! the frame of the tip offset, which is what a study of the printed formula measures.

use cc_kinematics::{Pose, Real};
use cc_sensing::SensingError;
use cc_sensing::mocap::{MocapEstimate, MocapSettings, arc_from_chord, bend_angle};

/// Section 2.4.4 as printed: `θ = atan(‖t_n × b_n‖ / t_n · b_n)`, `l = ‖p_b − p_t‖`,
/// `ρ = √(l² / 2(1 − cos θ))`, `κ = 1/ρ`, `φ = atan((p_ty − p_by)/(p_tx − p_bx))` with world
/// (camera) coordinates, and the dead zone on the world horizontal offset. Equal to the
/// library's [`cc_sensing::mocap::from_plates`] when the base plate is level with its `x`
/// axis along the camera's; biased by the base's heading otherwise.
///
/// The torsion is reported as 0 (the printed formulas cannot see it); the position residual
/// is the distance from the measured tip to the fitted arc's tip placed on the base plate.
///
/// # Errors
/// [`SensingError::Invalid`] for non-finite poses or a negative dead zone.
pub fn printed_plate_estimate(
    base: &Pose,
    tip: &Pose,
    settings: &MocapSettings,
) -> Result<MocapEstimate, SensingError> {
    let finite = |p: &Pose| {
        p.translation.vector.iter().all(|x| x.is_finite())
            && p.rotation.matrix().iter().all(|x| x.is_finite())
    };
    if !(finite(base) && finite(tip)) {
        return Err(SensingError::Invalid {
            field: "plate pose",
            value: Real::NAN,
            reason: "pose must be finite",
        });
    }
    let world_chord = tip.translation.vector - base.translation.vector;
    let arc = arc_from_chord(bend_angle(base, tip), &world_chord, settings)?;
    let fitted = base * arc.to_exp().transform();
    Ok(MocapEstimate {
        arc,
        torsion: 0.0,
        position_residual: (fitted.translation.vector - tip.translation.vector).norm(),
    })
}
