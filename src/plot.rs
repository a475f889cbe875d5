//! SVG pictures of robot backbones: three orthographic views side by side.
//!
//! Drawn with `plotters`' SVG backend only (no font or bitmap dependencies): front (x–z),
//! side (y–z) and top (x–y) views in metres, equal scales, one colour per configuration.
//! Sections are drawn as their sampled backbone curves, connectors as straight segments,
//! and section ends as dots.

use cc_kinematics::{ArcParams, KinematicsError, Real, Robot};
use plotters::prelude::*;
use std::path::Path;

/// Errors of the picture writer.
#[derive(Debug)]
#[non_exhaustive]
pub enum PlotError {
    /// A configuration is not valid for the robot.
    Kinematics(KinematicsError),
    /// Drawing or writing the file failed.
    Draw(String),
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Kinematics(e) => write!(f, "{e}"),
            Self::Draw(e) => write!(f, "cannot draw the picture: {e}"),
        }
    }
}

impl std::error::Error for PlotError {}

impl From<KinematicsError> for PlotError {
    fn from(e: KinematicsError) -> Self {
        Self::Kinematics(e)
    }
}

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// Writes an SVG (`width` × `height` pixels) with the front, side and top views of the
/// backbones of `configs`, each a configuration of `robot`.
pub fn backbone_views(
    robot: &Robot,
    configs: &[Vec<ArcParams>],
    path: &Path,
    size: (u32, u32),
) -> Result<(), PlotError> {
    // Polylines per configuration, and section-end points.
    let mut lines: Vec<Vec<[Real; 3]>> = Vec::new();
    let mut ends: Vec<Vec<[Real; 3]>> = Vec::new();
    for q in configs {
        let samples = robot.backbone(q, 24)?;
        let mut pts = vec![{
            let b = robot.base().translation.vector;
            [b.x, b.y, b.z]
        }];
        pts.extend(samples.iter().map(|s| {
            let p = s.point();
            [p.x, p.y, p.z]
        }));
        let fwd = robot.forward(q)?;
        let mut e: Vec<[Real; 3]> = fwd
            .tip_plates
            .iter()
            .map(|p| p.translation.vector.into())
            .collect();
        let t = fwd.tip.translation.vector;
        pts.push([t.x, t.y, t.z]);
        e.push([t.x, t.y, t.z]);
        lines.push(pts);
        ends.push(e);
    }
    // A common cube around everything keeps the three views at one scale.
    let all = lines.iter().flatten();
    let (mut lo, mut hi) = ([Real::INFINITY; 3], [Real::NEG_INFINITY; 3]);
    for p in all {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let half = (0..3).map(|k| hi[k] - lo[k]).fold(0.02, Real::max) * 0.55;
    let centre: Vec<Real> = (0..3).map(|k| 0.5 * (lo[k] + hi[k])).collect();
    let range = |k: usize| (centre[k] - half)..(centre[k] + half);

    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let panels = root.split_evenly((1, 3));
    let views = [
        ("front (x-z)", 0usize, 2usize),
        ("side (y-z)", 1, 2),
        ("top (x-y)", 0, 1),
    ];
    for (panel, (title, a, b)) in panels.iter().zip(views) {
        let mut chart = ChartBuilder::on(panel)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(45)
            .build_cartesian_2d(range(a), range(b))
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(["x [m]", "y [m]", "z [m]"][a])
            .y_desc(["x [m]", "y [m]", "z [m]"][b])
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(draw_err)?;
        for (i, (pts, e)) in lines.iter().zip(&ends).enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p[a], p[b])),
                    colour.stroke_width(2),
                ))
                .map_err(draw_err)?;
            chart
                .draw_series(
                    e.iter()
                        .map(|p| Circle::new((p[a], p[b]), 3, colour.filled())),
                )
                .map_err(draw_err)?;
        }
    }
    root.present().map_err(draw_err)?;
    Ok(())
}
