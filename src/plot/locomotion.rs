//! SVG pictures of snake locomotion ([`cc_planning::locomotion`]): centre-of-mass paths
//! coloured by time, and top views of body snapshots. Speed curves use [`super::line_panels`].

use super::{PlotError, draw_err, grid, render, save};
use cc_kinematics::Real;
use cc_planning::locomotion::{Locomotion, Snapshot};
use plotters::prelude::*;
use std::path::Path;

/// A colour for `u ∈ [0, 1]` on a dark-blue → green → yellow ramp (time).
pub fn time_colour(u: Real) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let x = u.clamp(0.0, 1.0) * (STOPS.len() - 1) as Real;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as Real;
    let mix = |a: u8, b: u8| (Real::from(a) + (Real::from(b) - Real::from(a)) * f).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A run's centre-of-mass path `(t, x, y)` (s, m), moved to start at the origin and turned so
/// that its net displacement points along `+x` (as the dissertation draws its paths).
pub fn aligned_com_path(run: &Locomotion) -> TimedPath {
    let Some(first) = run.samples.first() else {
        return Vec::new();
    };
    let last = run.samples[run.samples.len() - 1];
    let (dx, dy) = (last.com[0] - first.com[0], last.com[1] - first.com[1]);
    let a = if dx.hypot(dy) > 0.0 {
        dy.atan2(dx)
    } else {
        0.0
    };
    let (s, c) = a.sin_cos();
    run.samples
        .iter()
        .map(|p| {
            let (x, y) = (p.com[0] - first.com[0], p.com[1] - first.com[1]);
            (p.t, c * x + s * y, -s * x + c * y)
        })
        .collect()
}

/// Points `(t, x, y)` of a path (s, m).
pub type TimedPath = Vec<(Real, Real, Real)>;

/// One panel of [`com_paths_svg`]: labelled paths `(t, x, y)` drawn one above the other.
#[derive(Clone, Debug, Default)]
pub struct PathPanel {
    /// Caption above the panel.
    pub title: String,
    /// Label and points `(t, x, y)` (s, m) of each path, drawn bottom to top.
    pub paths: Vec<(String, TimedPath)>,
}

/// Writes an SVG with `panels` in a grid of `columns` columns: each panel's paths stacked
/// bottom to top with a gap of `spacing` metres between one path's lateral extent and the
/// next's, in cm, coloured by time from `0` to `t_max` seconds, each labelled at its start.
///
/// # Errors
/// When the SVG cannot be written.
pub fn com_paths_svg(
    path: &Path,
    size: (u32, u32),
    columns: usize,
    panels: &[PathPanel],
    spacing: Real,
    t_max: Real,
) -> Result<(), PlotError> {
    let svg = render(size, |root| {
        for (area, panel) in grid(root, columns, panels.len()).iter().zip(panels) {
            let (mut x0, mut x1) = (0.0 as Real, 0.0 as Real);
            for (_, p) in &panel.paths {
                for &(_, x, _) in p {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                }
            }
            // Shift of each path: its lowest point a gap above the previous path's highest.
            let mut shifts = Vec::with_capacity(panel.paths.len());
            let mut top = 0.0;
            for (k, (_, p)) in panel.paths.iter().enumerate() {
                let lo = p.iter().map(|q| q.2).fold(Real::INFINITY, Real::min);
                let hi = p.iter().map(|q| q.2).fold(Real::NEG_INFINITY, Real::max);
                let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 0.0) };
                let shift = if k == 0 { -lo } else { top + spacing - lo };
                top = hi + shift;
                shifts.push(shift);
            }
            let cm = 100.0;
            let left = x0 * cm - 0.25 * (x1 - x0).max(0.01) * cm;
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(
                    left..(x1 * cm + 1.0),
                    (-0.5 * spacing * cm)..((top + 0.5 * spacing) * cm),
                )
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .x_desc("along the net motion [cm]")
                .y_desc("lateral [cm], paths stacked")
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(draw_err)?;
            for (k, (label, p)) in panel.paths.iter().enumerate() {
                let shift = shifts[k];
                let step = (p.len() / 300).max(1);
                let pts: Vec<(Real, Real, Real)> = p.iter().step_by(step).copied().collect();
                chart
                    .draw_series(pts.windows(2).map(|w| {
                        PathElement::new(
                            vec![
                                (w[0].1 * cm, (w[0].2 + shift) * cm),
                                (w[1].1 * cm, (w[1].2 + shift) * cm),
                            ],
                            time_colour(w[0].0 / t_max).stroke_width(2),
                        )
                    }))
                    .map_err(draw_err)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        label.clone(),
                        (left, (shift + p.first().map_or(0.0, |q| q.2)) * cm),
                        ("sans-serif", 11),
                    )))
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    })?;
    save(path, &svg)
}

/// One panel of [`snapshots_svg`]: body snapshots seen from above.
#[derive(Clone, Debug, Default)]
pub struct SnapshotPanel {
    /// Caption above the panel.
    pub title: String,
    /// The snapshots, oldest first.
    pub snapshots: Vec<Snapshot>,
}

/// Writes an SVG of body snapshots from above (world `x`–`y`, cm, equal scales): backbones
/// coloured by time, loaded contacts as dots.
///
/// # Errors
/// When the SVG cannot be written.
pub fn snapshots_svg(
    path: &Path,
    size: (u32, u32),
    columns: usize,
    panels: &[SnapshotPanel],
) -> Result<(), PlotError> {
    let svg = render(size, |root| {
        for (area, panel) in grid(root, columns, panels.len()).iter().zip(panels) {
            let pts = panel
                .snapshots
                .iter()
                .flat_map(|s| s.backbone.iter().map(|p| (p[0], p[1])));
            let (mut x0, mut x1, mut y0, mut y1) = (
                Real::INFINITY,
                Real::NEG_INFINITY,
                Real::INFINITY,
                Real::NEG_INFINITY,
            );
            for (x, y) in pts {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
            if !x0.is_finite() {
                continue;
            }
            // Equal scales: widen the shorter range to the panel's aspect ratio.
            let (w, h) = area.dim_in_pixel();
            let aspect = Real::from(w.max(1)) / Real::from(h.max(1));
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            let half_w = (0.5 * (x1 - x0)).max(0.5 * (y1 - y0) * aspect) * 1.1 + 0.01;
            let half_h = half_w / aspect;
            let cm = 100.0;
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(
                    ((cx - half_w) * cm)..((cx + half_w) * cm),
                    ((cy - half_h) * cm)..((cy + half_h) * cm),
                )
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .x_desc("x [cm]")
                .y_desc("y [cm]")
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(draw_err)?;
            let t_max = panel.snapshots.last().map_or(1.0, |s| s.t.max(1e-9));
            for s in &panel.snapshots {
                let colour = time_colour(s.t / t_max);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        s.backbone
                            .iter()
                            .map(|p| (p[0] * cm, p[1] * cm))
                            .collect::<Vec<_>>(),
                        colour.stroke_width(2),
                    )))
                    .map_err(draw_err)?;
                chart
                    .draw_series(
                        s.contacts
                            .iter()
                            .map(|c| Circle::new((c[0] * cm, c[1] * cm), 2, colour.filled())),
                    )
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    })?;
    save(path, &svg)
}
