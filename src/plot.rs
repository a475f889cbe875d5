//! SVG pictures of robot backbones: three orthographic views side by side.
//!
//! Drawn with `plotters`' SVG backend only (no font or bitmap dependencies): front (x–z),
//! side (y–z) and top (x–y) views in metres, equal scales, one colour per configuration.
//! Sections are drawn as their sampled backbone curves, connectors as straight segments,
//! and section ends as dots.

pub mod hw;
pub mod locomotion;
pub mod workspace;

use cc_kinematics::{ArcParams, KinematicsError, Real, Robot};
use plotters::prelude::*;
use std::path::Path;

/// Errors of the picture writer.
#[derive(Debug)]
#[non_exhaustive]
pub enum PlotError {
    /// A configuration is not valid for the robot.
    Kinematics(KinematicsError),
    /// Drawing failed (the backend's reason).
    Draw(String),
    /// Writing the file failed.
    Write {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Kinematics(e) => write!(f, "{e}"),
            Self::Draw(e) => write!(f, "cannot draw the picture: {e}"),
            Self::Write { path, source } => write!(f, "cannot write {path}: {source}"),
        }
    }
}

impl std::error::Error for PlotError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Kinematics(e) => Some(e),
            Self::Draw(_) => None,
            Self::Write { source, .. } => Some(source),
        }
    }
}

impl From<KinematicsError> for PlotError {
    fn from(e: KinematicsError) -> Self {
        Self::Kinematics(e)
    }
}

fn draw_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Writes a rendered picture to `path` (the text is complete before the file is touched).
pub(crate) fn save(path: &Path, svg: &str) -> Result<(), PlotError> {
    std::fs::write(path, svg).map_err(|source| PlotError::Write {
        path: path.display().to_string(),
        source,
    })
}

/// Largest coordinate an axis shows, in the data's unit: 1e300. Data beyond (or not
/// finite) is left out of the axis ranges, so that a range, its span and its tick spacing
/// stay finite (plotters' tick search never ends on an infinite span).
const AXIS_LIMIT: Real = 1e300;

/// True for a value an axis can show ([`AXIS_LIMIT`]).
fn shown(v: Real) -> bool {
    v.is_finite() && v.abs() <= AXIS_LIMIT
}

/// `lo..hi` if it is a usable axis range: finite ends, a finite span, and a span not lost
/// in rounding at that magnitude; otherwise a range of the same centre whose half-width is
/// at least a millionth of its magnitude (and at least `min_half`), within [`AXIS_LIMIT`].
fn axis(lo: Real, hi: Real, min_half: Real) -> std::ops::Range<Real> {
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if lo.is_finite() && hi.is_finite() && span.is_finite() && span > scale * 1e-9 {
        return lo..hi;
    }
    let (lo, hi) = (
        lo.clamp(-AXIS_LIMIT, AXIS_LIMIT),
        hi.clamp(-AXIS_LIMIT, AXIS_LIMIT),
    );
    let (lo, hi) = if lo.is_nan() || hi.is_nan() || lo > hi {
        (0.0, 0.0)
    } else {
        (lo, hi)
    };
    let centre = 0.5 * lo + 0.5 * hi;
    let half = (0.5 * hi - 0.5 * lo).max(centre.abs() * 1e-6).max(min_half);
    (centre - half)..(centre + half)
}

const COLOURS: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// A drawing area of an SVG picture.
type Canvas<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// Renders an SVG of `size` pixels by `draw` on a white canvas; returns its text.
fn render(
    size: (u32, u32),
    draw: impl FnOnce(&Canvas<'_>) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok(text)
}

/// `root` split into `n` areas, `columns` per row.
fn grid<'a>(root: &Canvas<'a>, columns: usize, n: usize) -> Vec<Canvas<'a>> {
    let columns = columns.max(1);
    let rows = n.div_ceil(columns).max(1);
    root.split_evenly((rows, columns))
}

/// Writes an SVG (`width` × `height` pixels) with the front, side and top views of the
/// backbones of `configs`, each a configuration of `robot` ([`backbone_views_svg`]).
pub fn backbone_views(
    robot: &Robot,
    configs: &[Vec<ArcParams>],
    path: &Path,
    size: (u32, u32),
) -> Result<(), PlotError> {
    save(path, &backbone_views_svg(robot, configs, size)?)
}

/// The SVG text of [`backbone_views`].
pub fn backbone_views_svg(
    robot: &Robot,
    configs: &[Vec<ArcParams>],
    size: (u32, u32),
) -> Result<String, PlotError> {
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
    let all = lines
        .iter()
        .flatten()
        .filter(|p| p.iter().all(|&v| shown(v)));
    let (mut lo, mut hi) = ([Real::INFINITY; 3], [Real::NEG_INFINITY; 3]);
    for p in all {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let half = (0..3)
        .map(|k| hi[k] - lo[k])
        .filter(|d| d.is_finite())
        .fold(0.02, Real::max)
        * 0.55;
    let centre: Vec<Real> = (0..3)
        .map(|k| {
            let c = 0.5 * (lo[k] + hi[k]);
            if c.is_finite() {
                c
            } else {
                0.5 * lo[k] + 0.5 * hi[k]
            }
        })
        .map(|c| if c.is_finite() { c } else { 0.0 })
        .collect();
    let range = |k: usize| axis(centre[k] - half, centre[k] + half, 0.01);

    render(size, |root| {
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
                        pts.iter()
                            .filter(|p| shown(p[a]) && shown(p[b]))
                            .map(|p| (p[a], p[b])),
                        colour.stroke_width(2),
                    ))
                    .map_err(draw_err)?;
                chart
                    .draw_series(
                        e.iter()
                            .filter(|p| shown(p[a]) && shown(p[b]))
                            .map(|p| Circle::new((p[a], p[b]), 3, colour.filled())),
                    )
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    })
}

/// One panel of [`line_panels`]: a title, axis labels and named `(x, y)` series.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Caption above the panel.
    pub title: String,
    /// X-axis label (with unit).
    pub x_label: String,
    /// Y-axis label (with unit).
    pub y_label: String,
    /// Named series of points.
    pub series: Vec<(String, Vec<(Real, Real)>)>,
}

/// Writes an SVG with `panels` laid out in a grid of `columns` columns ([`line_panels_svg`]).
pub fn line_panels(
    path: &Path,
    size: (u32, u32),
    columns: usize,
    panels: &[Panel],
) -> Result<(), PlotError> {
    save(path, &line_panels_svg(size, columns, panels)?)
}

/// The SVG text of `panels` laid out in a grid of `columns` columns, each a line chart
/// with its own axes. Series colours cycle through a fixed palette and are listed in a
/// legend when there are at most nine of them. Points that are not finite or beyond
/// ±1e300 are left out (a line breaks there); a panel with no other point is left empty.
pub fn line_panels_svg(
    size: (u32, u32),
    columns: usize,
    panels: &[Panel],
) -> Result<String, PlotError> {
    render(size, |root| {
        let areas = grid(root, columns, panels.len());
        for (area, panel) in areas.iter().zip(panels) {
            let pts = panel
                .series
                .iter()
                .flat_map(|s| s.1.iter())
                .filter(|p| shown(p.0) && shown(p.1));
            let (mut x0, mut x1, mut y0, mut y1) = (
                Real::INFINITY,
                Real::NEG_INFINITY,
                Real::INFINITY,
                Real::NEG_INFINITY,
            );
            for &(x, y) in pts {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
            if !x0.is_finite() {
                continue;
            }
            let pad = ((y1 - y0) * 0.05).max(1e-9);
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(55)
                .build_cartesian_2d(
                    axis(x0, x1.max(x0 + 1e-9), 1e-9),
                    axis(y0 - pad, y1 + pad, 1e-9),
                )
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(draw_err)?;
            for (i, (name, s)) in panel.series.iter().enumerate() {
                let colour = COLOURS[i % COLOURS.len()];
                // One line per run of drawable points.
                let runs = s.split(|p| !(shown(p.0) && shown(p.1)));
                let mut first = true;
                for run in runs.filter(|r| !r.is_empty()) {
                    let drawn = chart
                        .draw_series(LineSeries::new(run.iter().copied(), colour.stroke_width(2)))
                        .map_err(draw_err)?;
                    if first && panel.series.len() <= 9 {
                        drawn.label(name.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 14, y)], colour.stroke_width(2))
                        });
                    }
                    first = false;
                }
            }
            if panel.series.len() <= 9 {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK.mix(0.3))
                    .label_font(("sans-serif", 10))
                    .draw()
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    })
}

/// An arm drawn in a [`WrapPanel`]: `(z, x)` points per section, m, and whether it is bold.
pub type ArmCurve = (Vec<Vec<(Real, Real)>>, bool);

/// One panel of [`wrap_panels`]: an object's silhouette and arm backbones, projected on the
/// base `z`–`x` plane (the plane of planar wraps; horizontal `z` along the straight arm).
#[derive(Clone, Debug, Default)]
pub struct WrapPanel {
    /// Caption above the panel.
    pub title: String,
    /// Grid points inside the object's silhouette, `(z, x)`, m.
    pub object: Vec<(Real, Real)>,
    /// Grid spacing of `object`, m.
    pub object_step: Real,
    /// Backbones to draw: points `(z, x)` per section, and whether to draw them bold (the
    /// final shapes) or light (intermediate steps and commands).
    pub arms: Vec<ArmCurve>,
}

/// Most grid points per side of a [`wrap_panel`] silhouette: 2000 (6 m at 3 mm). A larger
/// picture samples the silhouette more coarsely.
const MAX_GRID: usize = 2000;

/// Builds the panel of a few wraps of one object: the silhouette sampled at 3 mm (coarser
/// for pictures wider than 6 m), every fifth intermediate actual shape light, the final
/// actual shapes bold and the final commanded shapes light.
pub fn wrap_panel(
    problem: &cc_planning::WrapProblem,
    wraps: &[cc_planning::Wrap],
    title: &str,
) -> Result<WrapPanel, PlotError> {
    let robot = problem.robot();
    let scene = cc_planning::collision::Scene::new(vec![problem.obstacle().clone()])
        .map_err(|e| PlotError::Draw(e.to_string()))?;
    let curve = |q: &[ArcParams]| -> Result<Vec<Vec<(Real, Real)>>, PlotError> {
        let samples = robot.backbone(q, 16)?;
        let mut out: Vec<Vec<(Real, Real)>> = vec![Vec::new(); q.len()];
        for s in &samples {
            let p = s.point();
            out[s.section].push((p.z, p.x));
        }
        Ok(out)
    };
    let mut arms = Vec::new();
    let (mut lo, mut hi) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
    for w in wraps {
        for (k, st) in w.steps.iter().enumerate() {
            if k % 5 == 0 && k + 1 < w.steps.len() {
                arms.push((curve(&st.actual)?, false));
            }
        }
        arms.push((curve(&w.last().commanded)?, false));
        arms.push((curve(&w.last().actual)?, true));
    }
    for (c, _) in &arms {
        for &(z, x) in c.iter().flatten().filter(|p| shown(p.0) && shown(p.1)) {
            lo = [lo[0].min(z), lo[1].min(x)];
            hi = [hi[0].max(z), hi[1].max(x)];
        }
    }
    let mut step: Real = 0.003;
    let mut object = Vec::new();
    // Only grid points within the object's bounding box can be inside it: the others are
    // skipped without a query (the grid itself is the same).
    if let (Some((bmin, bmax)), true) = (scene.bounds(), lo[0].is_finite()) {
        let ys: Vec<Real> = (-40..=40)
            .map(|k| k as Real * 0.005)
            .filter(|y| (bmin.y..=bmax.y).contains(y))
            .collect();
        let (z0, z1, x0, x1) = (lo[0] - 0.3, hi[0] + 0.3, lo[1] - 0.3, hi[1] + 0.3);
        let widest = (z1 - z0).max(x1 - x0);
        if widest / step > MAX_GRID as Real {
            step = widest / MAX_GRID as Real;
        }
        // At most MAX_GRID + 1 points per side: adding `step` to a huge coordinate would
        // not move it.
        let (mut z, mut iz) = (z0, 0);
        while z <= z1 && iz <= MAX_GRID {
            let (mut x, mut ix) = (x0, 0);
            while x <= x1 && ix <= MAX_GRID {
                let inside = (bmin.z..=bmax.z).contains(&z)
                    && (bmin.x..=bmax.x).contains(&x)
                    && ys
                        .iter()
                        .any(|&y| scene.contains(&cc_kinematics::Point::new(x, y, z)));
                if inside {
                    object.push((z, x));
                }
                x += step;
                ix += 1;
            }
            z += step;
            iz += 1;
        }
    }
    Ok(WrapPanel {
        title: title.to_owned(),
        object,
        object_step: step,
        arms,
    })
}

/// Writes an SVG of wrap panels in a grid of `columns` columns ([`wrap_panels_svg`]).
pub fn wrap_panels(
    path: &Path,
    size: (u32, u32),
    columns: usize,
    panels: &[WrapPanel],
) -> Result<(), PlotError> {
    save(path, &wrap_panels_svg(size, columns, panels)?)
}

/// The SVG text of wrap panels in a grid of `columns` columns, at equal scales: object
/// silhouettes grey, sections alternately blue and green (Fig. 5.5 alternates white and
/// green), final shapes bold.
pub fn wrap_panels_svg(
    size: (u32, u32),
    columns: usize,
    panels: &[WrapPanel],
) -> Result<String, PlotError> {
    // One scale for all panels: the largest extent of any.
    let extent = |p: &WrapPanel| {
        let pts = p
            .arms
            .iter()
            .flat_map(|a| a.0.iter().flatten())
            .chain(&p.object)
            .filter(|p| shown(p.0) && shown(p.1));
        let (mut lo, mut hi) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
        for &(a, b) in pts {
            lo = [lo[0].min(a), lo[1].min(b)];
            hi = [hi[0].max(a), hi[1].max(b)];
        }
        (lo, hi)
    };
    let half = panels
        .iter()
        .map(|p| {
            let (lo, hi) = extent(p);
            (hi[0] - lo[0]).max(hi[1] - lo[1])
        })
        .filter(|v| v.is_finite())
        .fold(0.05, Real::max)
        * 0.55;
    let section_colours = [RGBColor(31, 119, 180), RGBColor(44, 160, 44)];
    render(size, |root| {
        let areas = grid(root, columns, panels.len());
        for (area, panel) in areas.iter().zip(panels) {
            let (lo, hi) = extent(panel);
            if !lo[0].is_finite() {
                continue;
            }
            let c = [0.5 * lo[0] + 0.5 * hi[0], 0.5 * lo[1] + 0.5 * hi[1]];
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(45)
                .build_cartesian_2d(
                    axis(c[0] - half, c[0] + half, 0.01),
                    axis(c[1] - half, c[1] + half, 0.01),
                )
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .x_desc("z [m]")
                .y_desc("x [m]")
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(draw_err)?;
            let d = panel.object_step / 2.0;
            chart
                .draw_series(panel.object.iter().map(|&(a, b)| {
                    Rectangle::new(
                        [(a - d, b - d), (a + d, b + d)],
                        RGBColor(200, 200, 200).filled(),
                    )
                }))
                .map_err(draw_err)?;
            for (sections, bold) in &panel.arms {
                for (i, pts) in sections.iter().enumerate() {
                    let colour = section_colours[i % 2];
                    let style = if *bold {
                        colour.stroke_width(3)
                    } else {
                        colour.mix(0.25).stroke_width(1)
                    };
                    chart
                        .draw_series(LineSeries::new(
                            pts.iter().copied().filter(|p| shown(p.0) && shown(p.1)),
                            style,
                        ))
                        .map_err(draw_err)?;
                }
            }
        }
        Ok(())
    })
}
