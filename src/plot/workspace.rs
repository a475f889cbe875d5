//! SVG pictures of a sampled workspace ([`cc_kinematics::workspace`]): cross-sections side by
//! side, every cut voxel a square coloured by its dexterity (light: few approach directions,
//! dark: many), equal scales on both axes.

use super::{PlotError, draw_err, grid, render, save};
use cc_kinematics::KinematicsError;
use cc_kinematics::Real;
use cc_kinematics::workspace::{CrossSection, Plane, Workspace};
use plotters::prelude::*;
use std::path::Path;

/// One panel: a title, the in-plane axis labels and the section.
#[derive(Clone, Debug)]
pub struct SectionPanel {
    /// Caption above the panel.
    pub title: String,
    /// Labels of the section's `u` and `v` axes (with unit).
    pub axes: [String; 2],
    /// The voxels the plane cuts.
    pub section: CrossSection,
    /// Voxel edge, m (the size of the squares).
    pub voxel: Real,
}

/// The two panels the `workspace` example and `cctk workspace --plot` draw: the x–z
/// cross-section through `y = 0` and the x–y cross-section at the middle height of the
/// bounds, with voxels of edge `voxel` (m).
///
/// # Errors
/// As [`Workspace::cross_section`].
pub fn standard_panels(ws: &Workspace, voxel: Real) -> Result<[SectionPanel; 2], KinematicsError> {
    let mid = 0.5 * (ws.bounds.min[2] + ws.bounds.max[2]);
    Ok([
        SectionPanel {
            title: "x–z cross-section (y = 0)".into(),
            axes: ["x [m]".into(), "z [m]".into()],
            section: ws.cross_section(&Plane::XZ)?,
            voxel,
        },
        SectionPanel {
            title: format!("x–y cross-section (z = {mid:.3} m)"),
            axes: ["x [m]".into(), "y [m]".into()],
            section: ws.cross_section(&Plane::xy(mid))?,
            voxel,
        },
    ])
}

/// Writes an SVG (`size` pixels) with the panels in a row ([`cross_sections_svg_string`]).
///
/// # Errors
/// When the SVG cannot be drawn or written.
pub fn cross_sections_svg(
    path: &Path,
    size: (u32, u32),
    panels: &[SectionPanel],
) -> Result<(), PlotError> {
    save(path, &cross_sections_svg_string(size, panels)?)
}

/// The SVG text of [`cross_sections_svg`].
///
/// # Errors
/// When the SVG cannot be drawn.
pub fn cross_sections_svg_string(
    size: (u32, u32),
    panels: &[SectionPanel],
) -> Result<String, PlotError> {
    render(size, |root| {
        let areas = grid(root, panels.len(), panels.len());
        let top = panels
            .iter()
            .flat_map(|p| p.section.cells.iter().map(|(_, v)| v.dexterity))
            .fold(0.0, Real::max)
            .max(Real::MIN_POSITIVE);
        for (area, panel) in areas.iter().zip(panels) {
            let h = 0.5 * panel.voxel;
            let cells = &panel.section.cells;
            let (mut x0, mut x1, mut y0, mut y1) = (-h, h, -h, h);
            for (uv, _) in cells {
                x0 = x0.min(uv[0] - h);
                x1 = x1.max(uv[0] + h);
                y0 = y0.min(uv[1] - h);
                y1 = y1.max(uv[1] + h);
            }
            // Equal scales: widen the shorter range about its middle.
            let (w, ht) = (x1 - x0, y1 - y0);
            let (dim_w, dim_h) = area.dim_in_pixel();
            let aspect = Real::from(dim_w.max(1)) / Real::from(dim_h.max(1));
            if w / ht < aspect {
                let extra = 0.5 * (ht * aspect - w);
                (x0, x1) = (x0 - extra, x1 + extra);
            } else {
                let extra = 0.5 * (w / aspect - ht);
                (y0, y1) = (y0 - extra, y1 + extra);
            }
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .x_desc(panel.axes[0].as_str())
                .y_desc(panel.axes[1].as_str())
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(draw_err)?;
            chart
                .draw_series(cells.iter().map(|(uv, v)| {
                    // White-blue ramp by dexterity, relative to the largest shown.
                    let t = (v.dexterity / top).clamp(0.0, 1.0);
                    let c = RGBColor(
                        (230.0 - 200.0 * t) as u8,
                        (240.0 - 160.0 * t) as u8,
                        (255.0 - 75.0 * t) as u8,
                    );
                    Rectangle::new([(uv[0] - h, uv[1] - h), (uv[0] + h, uv[1] + h)], c.filled())
                }))
                .map_err(draw_err)?;
        }
        Ok(())
    })
}
