//! SVG plots of the simulated-module experiments of [`crate::reproduce::module`]: the step
//! response (Fig. 2.10) and circle tracking (Fig. 2.11 / Table 2.4), built on [`line_panels`](super::line_panels).

use super::{Panel, PlotError, line_panels_svg, save};
use crate::reproduce::module::{CircleErrors, StepResponse};
use cc_kinematics::{ArcParams, Real};
use std::path::Path;

fn series(r: &StepResponse, f: fn(&ArcParams) -> Real, truth: bool) -> Vec<(Real, Real)> {
    r.samples
        .iter()
        .map(|s| (s.t, f(if truth { &s.truth.arc } else { &s.desired })))
        .collect()
}

/// Fig. 2.10: the four parameters over time, desired, open loop and closed loop (true arc).
///
/// # Errors
/// When the SVG cannot be written.
pub fn step_response_svg(
    path: &Path,
    open: &StepResponse,
    closed: &StepResponse,
) -> Result<(), PlotError> {
    save(path, &step_response_svg_string(open, closed)?)
}

/// The SVG text of [`step_response_svg`].
///
/// # Errors
/// When the picture cannot be drawn.
pub fn step_response_svg_string(
    open: &StepResponse,
    closed: &StepResponse,
) -> Result<String, PlotError> {
    type Get = fn(&ArcParams) -> Real;
    let params: [(&str, &str, Get); 4] = [
        ("(a) arc length s", "s [cm]", |m| m.length * 100.0),
        ("(b) bending direction φ", "φ [deg]", |m| {
            m.bend_direction.to_degrees()
        }),
        ("(c) curvature κ", "κ [1/m]", |m| m.curvature),
        ("(d) bending angle θ", "θ [deg]", |m| {
            m.bend_angle().to_degrees()
        }),
    ];
    let panels: Vec<Panel> = params
        .iter()
        .map(|(title, y, f)| Panel {
            title: (*title).into(),
            x_label: "t [s]".into(),
            y_label: (*y).into(),
            series: vec![
                ("desired".into(), series(open, *f, false)),
                ("open loop".into(), series(open, *f, true)),
                ("closed loop".into(), series(closed, *f, true)),
            ],
        })
        .collect();
    line_panels_svg((1000, 700), 2, &panels)
}

/// Fig. 2.11 / Table 2.4: tip paths seen from above and the horizontal and vertical errors,
/// from the start of the circle (after the lead-in).
///
/// # Errors
/// When the SVG cannot be written.
pub fn circle_svg(
    path: &Path,
    open: &CircleErrors,
    closed: &CircleErrors,
) -> Result<(), PlotError> {
    save(path, &circle_svg_string(open, closed)?)
}

/// The SVG text of [`circle_svg`].
///
/// # Errors
/// When the picture cannot be drawn.
pub fn circle_svg_string(open: &CircleErrors, closed: &CircleErrors) -> Result<String, PlotError> {
    let xy = |e: &CircleErrors, desired: bool| -> Vec<(Real, Real)> {
        e.samples
            .iter()
            .filter(|s| s.t >= e.lead_in_s)
            .map(|s| {
                let p = if desired { s.desired_tip } else { s.tip };
                (p[0] * 1e3, p[1] * 1e3)
            })
            .collect()
    };
    let err = |e: &CircleErrors, k: usize| -> Vec<(Real, Real)> {
        e.samples
            .iter()
            .filter(|s| s.t >= e.lead_in_s)
            .map(|s| {
                let v = if k == 2 {
                    (s.tip[2] - s.desired_tip[2]).abs()
                } else {
                    (s.tip[0] - s.desired_tip[0]).hypot(s.tip[1] - s.desired_tip[1])
                };
                (s.t, v * 1e3)
            })
            .collect()
    };
    let panels = vec![
        Panel {
            title: "tip path, top view".into(),
            x_label: "x [mm]".into(),
            y_label: "y [mm]".into(),
            series: vec![
                ("desired".into(), xy(open, true)),
                ("open loop".into(), xy(open, false)),
                ("closed loop".into(), xy(closed, false)),
            ],
        },
        Panel {
            title: "horizontal error".into(),
            x_label: "t [s]".into(),
            y_label: "error [mm]".into(),
            series: vec![
                ("open loop".into(), err(open, 0)),
                ("closed loop".into(), err(closed, 0)),
            ],
        },
        Panel {
            title: "vertical error".into(),
            x_label: "t [s]".into(),
            y_label: "error [mm]".into(),
            series: vec![
                ("open loop".into(), err(open, 2)),
                ("closed loop".into(), err(closed, 2)),
            ],
        },
    ];
    line_panels_svg((1200, 420), 3, &panels)
}
