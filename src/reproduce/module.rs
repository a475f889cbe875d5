//! Chapter 2's single-module results on the simulated module: the Fig. 2.10 step and the
//! Table 2.4 circle, open and closed loop (Fig. 2.9), the scalability limits of Table 2.3, and
//! section 2.4.4's motion-capture formulas as printed.
//!
//! The experiments run a [`cc_hw::SimModule`] behind the simulated bus and the I2C driver, so
//! the same driver code as on hardware carries every command, and close the loop with
//! [`cc_hw::control::CableController`] on the plate poses a simulated motion-capture system
//! sees ([`Rig`], [`Tracker`]). The step and circle figures are of the true arc and tip (the
//! simulation's ground truth); the closed loop sees only the noisy plates.
//!
//! | study | dissertation | typed result |
//! | --- | --- | --- |
//! | [`step`] | Fig. 2.10: rise 0.5 s, no overshoot | [`step_study`] → [`StepStudy`] |
//! | [`circle`] | Table 2.4 ([`TABLE_2_4`]) | [`circle_study`] → [`CircleStudy`] |
//! | [`scalability`] | Table 2.3 ([`dissertation_table_2_3`]), eqs. 2.5–2.6 ([`printed_equations`]) | [`scalability_report`] → [`ScalabilityReport`] |
//!
//! [`printed_plate_estimate`] is section 2.4.4's estimator as the dissertation prints it, with
//! `φ` read from the tip offset in the world (camera) frame; the library's estimator,
//! [`cc_sensing::mocap::from_plates`], reads the bending plane from the plate normals in the
//! base plate's frame. Both share `θ` from the normals and the cosine rule for `s`
//! ([`cc_sensing::mocap::arc_length_from_chord`]); the mocap study of `reproduce::sensing`
//! measures what the printed `φ` costs.
//!
//! # Why the simulated figures differ from the dissertation's
//! The step rises in 0.30–0.45 s (to the 10 ms control tick), set by the motor's no-load
//! speed on the 38.6 mm travel of tendon 1 (`ω₀ r` = 79 mm/s), with no overshoot, like
//! Fig. 2.10's 0.5 s. The simulated plant's error is almost a constant: open loop the body
//! ends between 0.5 and 1.7 mm longer than commanded (at least the 0.5 mm zero offset, at
//! most that plus the cable stretch under the spring's 5 N per cable, 1.0 mm, and half the
//! 0.3 mm slack, over `sinc(θ/2)`). Feedback removes it, so the closed-loop circle errors are
//! several times below Table 2.4's, and the open-loop errors are of the same millimetre order
//! but mostly vertical (the length error). The
//! dissertation's module kept most of its error under feedback ("no significant improvement",
//! section 2.5), which points at friction, fold hysteresis and disturbances the model does not
//! have. The largest horizontal error in both loops is the lag at the start of the sweep.

mod printed_scalability;
mod rig;

pub use printed_scalability::{
    ScalabilityReport, dissertation_table_2_3, printed_equations, scalability_report,
};
pub use rig::{
    CircleErrors, Rig, Sample, StepMetrics, StepResponse, Tracker, fig_2_10_target, step_metrics,
};

use super::report::{self, Options, Section};
use cc_hw::control::LoopKind;
use cc_hw::scalability::ScalabilityTable;
use cc_hw::{HwError, ModuleHardware};
use cc_kinematics::{ArcParams, Pose, Real};
use cc_sensing::SensingError;
use cc_sensing::mocap::{MocapEstimate, arc_length_from_chord, bend_angle};
use serde::Serialize;

/// The command that reruns this module's studies.
const RERUN: &str = "cargo run --release --example reproduce -- module";

/// Section 2.4.4 as printed: `θ = atan(‖t_n × b_n‖ / t_n · b_n)`, `l = ‖p_b − p_t‖`,
/// `ρ = √(l² / 2(1 − cos θ))`, `κ = 1/ρ`, `φ = atan((p_ty − p_by)/(p_tx − p_bx))` with world
/// (camera) coordinates, and a dead zone of `dead_zone_m` (m) on the world horizontal offset
/// ("even a slight difference in tip and base positions will result in a non-zero φ
/// reading"; the dissertation gives no value, [`PRINTED_DEAD_ZONE_M`] is the one used here).
/// Equal to the library's [`cc_sensing::mocap::from_plates`] outside both dead zones when the
/// base plate is level with its `x` axis along the camera's; biased by the base's heading
/// otherwise.
///
/// The torsion is reported as 0 (the printed formulas cannot see it); the position residual
/// is the distance from the measured tip to the fitted arc's tip placed on the base plate.
///
/// # Errors
/// [`SensingError::Invalid`] for non-finite poses or a negative or non-finite dead zone.
pub fn printed_plate_estimate(
    base: &Pose,
    tip: &Pose,
    dead_zone_m: Real,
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
    cc_kinematics::param::non_negative("printed dead zone [m]", dead_zone_m)?;
    let theta = bend_angle(base, tip);
    let d = tip.translation.vector - base.translation.vector;
    let s = arc_length_from_chord(d.norm(), theta);
    let kappa = if theta == 0.0 || s == 0.0 {
        0.0
    } else {
        theta / s
    };
    let phi = if d.x.hypot(d.y) < dead_zone_m {
        0.0
    } else {
        d.y.atan2(d.x)
    };
    let arc = ArcParams::new(s, kappa, phi);
    let fitted = base * arc.to_exp().transform();
    Ok(MocapEstimate {
        arc,
        torsion: 0.0,
        position_residual: (fitted.translation.vector - tip.translation.vector).norm(),
    })
}

/// The dead zone of [`printed_plate_estimate`] in the studies, m: 0.5 mm, of the order of the
/// tracker's sub-millimetre noise (the dissertation gives none).
pub const PRINTED_DEAD_ZONE_M: Real = 5e-4;

/// Table 2.4 as printed, m: (max horizontal, RMS horizontal, max vertical, RMS vertical),
/// open loop then closed loop.
pub const TABLE_2_4: [[Real; 4]; 2] = [
    [1.237e-3, 0.734e-3, 0.970e-3, 0.579e-3],
    [1.097e-3, 0.681e-3, 0.820e-3, 0.373e-3],
];

/// Fig. 2.10 as stated in the text: rise time 0.5 s for both loops, no overshoot; the
/// steady state is reached within about 1 s.
pub const FIG_2_10: StepFigures = StepFigures {
    rise_time_s: 0.5,
    overshoot: 0.0,
    settling_time_s: 1.0,
};

/// The step figures the dissertation states (Fig. 2.10's text).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepFigures {
    /// Rise time, s.
    pub rise_time_s: Real,
    /// Overshoot, fraction of the step.
    pub overshoot: Real,
    /// Time to steady state, s.
    pub settling_time_s: Real,
}

/// The Fig. 2.10 step on [`Rig::origami_gen1`], both loops, 3 s.
#[derive(Clone, Debug, PartialEq)]
pub struct StepStudy {
    /// The commanded arc.
    pub target: ArcParams,
    /// Open loop.
    pub open: StepResponse,
    /// Closed loop.
    pub closed: StepResponse,
}

/// Runs the step of [`StepStudy`].
///
/// # Errors
/// As [`Rig::step_response`].
pub fn step_study() -> Result<StepStudy, HwError> {
    let rig = Rig::origami_gen1();
    Ok(StepStudy {
        target: fig_2_10_target(&rig.section),
        open: rig.step_response(LoopKind::Open, 3.0)?,
        closed: rig.step_response(LoopKind::Closed, 3.0)?,
    })
}

/// The Table 2.4 circle on [`Rig::origami_gen1`], both loops: φ once round in 10 s after a
/// 2 s lead-in.
#[derive(Clone, Debug, PartialEq)]
pub struct CircleStudy {
    /// Open loop.
    pub open: CircleErrors,
    /// Closed loop.
    pub closed: CircleErrors,
}

/// Runs the circle of [`CircleStudy`].
///
/// # Errors
/// As [`Rig::circle_tracking`].
pub fn circle_study() -> Result<CircleStudy, HwError> {
    let rig = Rig::origami_gen1();
    Ok(CircleStudy {
        open: rig.circle_tracking(LoopKind::Open, 10.0, 2.0)?,
        closed: rig.circle_tracking(LoopKind::Closed, 10.0, 2.0)?,
    })
}

/// Fig. 2.10: the step table, ours beside the dissertation's figures; `module_step.svg`.
///
/// # Errors
/// A failed run or picture, or a claim that does not hold: every rise of `s`, `κ`, `θ` in
/// 0.2–0.7 s, overshoot below 2 %, settled within 1 s, and the closed loop's curvature error
/// below 1 % where the open loop's exceeds 3 %.
pub fn step(opts: &Options) -> report::Result<Section> {
    let r = step_study()?;
    let mut sec = Section::new("Step response (Fig. 2.10)", RERUN);
    let t = r.target;
    sec.line(format!(
        "Simulated first-generation module, from straight at 6.5 cm to s = {:.1} cm, θ = {:.0}°, \
         φ = {:.0}° (κ = {:.2} 1/m), through the I2C driver; true arc, open and closed loop \
         (Fig. 2.9). The dissertation: rise {} s for both loops, no overshoot.",
        t.length * 100.0,
        t.bend_angle().to_degrees(),
        t.bend_direction.to_degrees(),
        t.curvature,
        FIG_2_10.rise_time_s
    ));
    let cell = |x: Option<Real>| x.map_or_else(|| "–".to_owned(), |v| format!("{v:.2}"));
    // Three decimals with a sign; a value that rounds to zero prints as +0.000 (no "−0").
    let signed = |v: Real, unit: &str| {
        let v = if (v * 1e3).round() == 0.0 { 0.0 } else { v };
        let space = if unit == "°" { "" } else { " " };
        format!("{v:+.3}{space}{unit}")
    };
    let mut rows = Vec::new();
    for (name, resp) in [("open", &r.open), ("closed", &r.closed)] {
        for (p, m, unit, scale) in [
            ("s", resp.s, "mm", 1e3),
            ("φ", resp.phi, "°", Real::to_degrees(1.0)),
            ("κ", resp.kappa, "1/m", 1.0),
            ("θ", resp.theta, "°", Real::to_degrees(1.0)),
        ] {
            rows.push(vec![
                name.to_owned(),
                p.to_owned(),
                cell(m.rise_time_s),
                format!("{:.1}", 100.0 * m.overshoot),
                cell(m.settling_time_s),
                signed(m.steady_state_error * scale, unit),
            ]);
        }
    }
    rows.push(vec![
        "dissertation".into(),
        "all".into(),
        format!("{:.1}", FIG_2_10.rise_time_s),
        format!("{:.0}", 100.0 * FIG_2_10.overshoot),
        format!("≈ {:.0}", FIG_2_10.settling_time_s),
        "–".into(),
    ]);
    sec.table(
        &[
            "loop",
            "parameter",
            "rise 10–90 % (s)",
            "overshoot (%)",
            "settling 5 % (s)",
            "final − target",
        ],
        &rows,
    );
    sec.line(
        "φ reads 0 until the bend leaves the estimator's dead zone, then jumps to 90°: a step \
         from straight has no φ rise to speak of.",
    );
    for (name, resp) in [("open", &r.open), ("closed", &r.closed)] {
        for (p, m) in [("s", resp.s), ("κ", resp.kappa), ("θ", resp.theta)] {
            let rise = m.rise_time_s.unwrap_or(Real::NAN);
            report::ensure((0.2..0.7).contains(&rise), || {
                format!("{name} loop {p}: rise {rise} s is not in 0.2–0.7 s")
            })?;
            report::ensure(m.overshoot < 0.02, || {
                format!("{name} loop {p}: overshoot {} ≥ 2 %", m.overshoot)
            })?;
            let settle = m.settling_time_s.unwrap_or(Real::INFINITY);
            report::ensure(settle < 1.0, || {
                format!("{name} loop {p}: settles at {settle} s, not within 1 s")
            })?;
        }
    }
    let (ko, kc) = (
        r.open.kappa.steady_state_error.abs(),
        r.closed.kappa.steady_state_error.abs(),
    );
    report::ensure(ko > 0.03 * t.curvature && kc < 0.01 * t.curvature, || {
        format!("curvature error open {ko} (must exceed 3 %), closed {kc} (must stay below 1 %)")
    })?;
    if let Some(path) = opts.plot_path("module_step.svg")? {
        crate::plot::hw::step_response_svg(&path, &r.open, &r.closed)?;
        sec.plot("module_step.svg");
    }
    Ok(sec)
}

/// Table 2.4: the circle's tip errors, ours beside the printed ones; `module_circle.svg`.
///
/// # Errors
/// A failed run or picture, or a claim that does not hold: closed loop below open loop in
/// both RMS errors, and the open loop's errors of the millimetre order (10 µm to 5 mm).
pub fn circle(opts: &Options) -> report::Result<Section> {
    let r = circle_study()?;
    let mut sec = Section::new("Circle tracking (Table 2.4)", RERUN);
    sec.line(
        "The step's s and κ with φ swept once round in 10 s (after 2 s at φ = 0, not scored); \
         true tip-plate position against the desired one, mm, ours | dissertation.",
    );
    let (o, c) = (&r.open, &r.closed);
    let rows: Vec<Vec<String>> = [
        ("max horizontal", o.max_horizontal_m, c.max_horizontal_m),
        ("RMS horizontal", o.rms_horizontal_m, c.rms_horizontal_m),
        ("max vertical", o.max_vertical_m, c.max_vertical_m),
        ("RMS vertical", o.rms_vertical_m, c.rms_vertical_m),
    ]
    .iter()
    .enumerate()
    .map(|(k, (name, open, closed))| {
        vec![
            (*name).to_owned(),
            format!("{:.3} | {:.3}", open * 1e3, TABLE_2_4[0][k] * 1e3),
            format!("{:.3} | {:.3}", closed * 1e3, TABLE_2_4[1][k] * 1e3),
        ]
    })
    .collect();
    sec.table(&["", "open loop", "closed loop"], &rows);
    report::ensure(
        c.rms_vertical_m < o.rms_vertical_m && c.rms_horizontal_m < o.rms_horizontal_m,
        || format!("closed loop does not beat open loop: {c:?} vs {o:?}"),
    )?;
    for v in [o.max_horizontal_m, o.max_vertical_m] {
        report::ensure(v > 1e-5 && v < 5e-3, || {
            format!("open-loop error {v} m is not of the millimetre order")
        })?;
    }
    if let Some(path) = opts.plot_path("module_circle.svg")? {
        crate::plot::hw::circle_svg(&path, o, c)?;
        sec.plot("module_circle.svg");
    }
    Ok(sec)
}

/// The rows of Table 2.3 as text: the limit, then first principles, the printed table and the
/// printed equations at the printed counts, each as "modules (the quantity at the limit)".
/// `cctk scalability --table` prints the same rows.
pub fn scalability_rows(r: &ScalabilityReport) -> Vec<[String; 4]> {
    let cells = |t: &ScalabilityTable| -> [String; 8] {
        [
            format!(
                "{} ({:.2} cm)",
                t.axial.modules,
                t.axial.displacement_m * 100.0
            ),
            format!(
                "{} ({:.4} N·m)",
                t.transverse_passive.modules, t.transverse_passive.base_torque_nm
            ),
            format!(
                "{} (+{:.0} g)",
                t.transverse_actuated.modules,
                t.transverse_actuated.extra_payload_kg * 1e3
            ),
            format!("{} ({:.1}°)", t.torsion.modules, t.torsion.twist_deg),
            format!(
                "{} ({:.2} kg)",
                t.motor_torque.modules, t.motor_torque.payload_kg
            ),
            format!("{}", t.bus_addresses.modules),
            format!("{}", t.interconnect_current.modules),
            format!("{:.1} min", t.battery_minutes),
        ]
    };
    let names = [
        "axial loading",
        "transverse, un-actuated base",
        "transverse, actuated base",
        "torsional loading",
        "maximum motor torque",
        "I2C addresses",
        "interconnect current",
        "battery life (3 modules)",
    ];
    let (a, b, c) = (
        cells(&r.ours),
        cells(&r.dissertation),
        cells(&r.printed_equations),
    );
    (0..names.len())
        .map(|i| {
            [
                names[i].to_owned(),
                a[i].clone(),
                b[i].clone(),
                c[i].clone(),
            ]
        })
        .collect()
}

/// Table 2.3 and the battery life: first principles beside the printed table and the printed
/// equations at the printed counts, for the first-generation module.
///
/// # Errors
/// A claim that does not hold: the printed equations reproduce every printed figure to half
/// a unit of its last digit, and first principles give 70 modules by motor torque, 9 by
/// interconnect current and 42.5 minutes of battery.
pub fn scalability(_opts: &Options) -> report::Result<Section> {
    let sec_g1 = cc_kinematics::Section::origami_gen1();
    let r = scalability_report(&sec_g1, &ModuleHardware::origami_gen1())?;
    let mut sec = Section::new("Scalability (Table 2.3)", RERUN);
    sec.line(
        "First-generation module. First principles sum the modules' moments (triangular \
         numbers) where eqs. 2.5 and 2.6 print factorials; the printed equations at the printed \
         counts reproduce every printed figure.",
    );
    let rows: Vec<Vec<String>> = scalability_rows(&r).into_iter().map(Vec::from).collect();
    sec.table(
        &[
            "limit",
            "first principles",
            "dissertation",
            "printed eqs. at printed counts",
        ],
        &rows,
    );
    let (p, d) = (&r.printed_equations, &r.dissertation);
    let close = |x: Real, y: Real, half_digit: Real| (x - y).abs() < half_digit;
    report::ensure(
        close(p.axial.displacement_m * 100.0, 1.0, 0.05)
            && close(
                p.transverse_passive.base_torque_nm,
                d.transverse_passive.base_torque_nm,
                0.00005,
            )
            && close(
                p.transverse_actuated.extra_payload_kg,
                d.transverse_actuated.extra_payload_kg,
                0.0005,
            )
            && close(p.torsion.twist_deg, d.torsion.twist_deg, 0.05)
            && close(p.motor_torque.payload_kg, d.motor_torque.payload_kg, 0.005)
            && close(p.battery_minutes, d.battery_minutes, 0.05),
        || format!("the printed equations do not reproduce the printed table: {p:?}"),
    )?;
    let o = &r.ours;
    report::ensure(
        o.motor_torque.modules == 70
            && o.interconnect_current.modules == 9
            && close(o.battery_minutes, 42.5, 0.05),
        || format!("first principles: {o:?}"),
    )?;
    Ok(sec)
}

/// Every study of this module, in order: [`step`], [`circle`], [`scalability`].
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> report::Result<Vec<Section>> {
    Ok(vec![step(opts)?, circle(opts)?, scalability(opts)?])
}
