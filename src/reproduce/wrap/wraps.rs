//! The wraps of every real object of Tables 5.1 and 5.2 (Figs. 5.5 and 5.7).

use super::{
    COMMAND, PrintedRow, TABLE_5_1, TABLE_5_2, arm, dimension, dissertation_objects, printed_range,
};
use crate::plot;
use crate::reproduce::report::{Options, Result, Section, ensure, timing};
use cc_kinematics::Real;
use cc_planning::{ObjectSpec, Wrap, WrapMode, WrapObject, WrapProblem, WrapStop};
use rand::SeedableRng;
use std::time::{Duration, Instant};

/// The wraps of one real object.
#[derive(Clone, Debug)]
pub struct ObjectWraps {
    /// Its name in [`dissertation_objects`].
    pub name: &'static str,
    /// Its shape and size.
    pub spec: ObjectSpec,
    /// One planar wrap by the 3-section arm.
    pub planar: Wrap,
    /// Planning time of the planar wrap (machine-dependent).
    pub planar_time: Duration,
    /// Three spatial wraps by the 4-section arm.
    pub spatial: Vec<Wrap>,
}

impl ObjectWraps {
    /// Average number of configurations of the spatial wraps.
    pub fn spatial_configurations(&self) -> Real {
        self.spatial.iter().map(|w| w.steps.len()).sum::<usize>() as Real
            / self.spatial.len().max(1) as Real
    }
}

/// Figs. 5.5 and 5.7: wraps of every real object, in the default placement, without missed
/// touches.
#[derive(Clone, Debug)]
pub struct Wraps {
    /// One entry per object of [`dissertation_objects`].
    pub objects: Vec<ObjectWraps>,
}

/// The objects drawn in the spatial picture (one per family, as Fig. 5.7).
pub const SPATIAL_PICTURE: [&str; 3] = ["bottle1", "box1", "teapot1"];

impl Wraps {
    /// Wraps every object: once planar by the 3-section arm, three times spatially by the
    /// 4-section arm.
    ///
    /// # Errors
    /// A wrap is refused (an object overlapping the start).
    pub fn run() -> Result<Self> {
        let (planar_arm, planar) = arm(WrapMode::Planar);
        let (spatial_arm, spatial) = arm(WrapMode::Spatial);
        let mut objects = Vec::new();
        for (name, spec) in dissertation_objects() {
            let object = WrapObject::new(spec.clone());
            let p = WrapProblem::new(planar_arm.clone(), &object, WrapMode::Planar, planar.wrap)?;
            let mut rng = rand::rngs::StdRng::seed_from_u64(1);
            let t = Instant::now();
            let planar_wrap = p.wrap(None, &mut rng)?;
            let planar_time = t.elapsed();
            let q = WrapProblem::new(
                spatial_arm.clone(),
                &object,
                WrapMode::Spatial,
                spatial.wrap,
            )?;
            let spatial_wraps =
                q.wraps(spatial.wraps, &mut rand::rngs::StdRng::seed_from_u64(1))?;
            objects.push(ObjectWraps {
                name,
                spec,
                planar: planar_wrap,
                planar_time,
                spatial: spatial_wraps,
            });
        }
        Ok(Self { objects })
    }

    /// Checks the claims, renders the section and draws both pictures.
    ///
    /// # Errors
    /// A claim does not hold, or a picture cannot be written.
    pub fn section(&self, opts: &Options) -> Result<Section> {
        let (fewest, most) = printed_range();
        for o in &self.objects {
            for w in std::iter::once(&o.planar).chain(&o.spatial) {
                ensure(
                    w.steps.iter().any(|s| s.contacts.iter().any(|&c| c)),
                    || format!("{}: a wrap never touches the object", o.name),
                )?;
                ensure(w.stop != WrapStop::StepLimit, || {
                    format!("{}: a wrap ran out of steps", o.name)
                })?;
                let n = w.steps.len() as Real;
                ensure((fewest..=most).contains(&n), || {
                    format!(
                        "{}: a wrap of {n} configurations, outside the tables' {fewest}–{most}",
                        o.name
                    )
                })?;
            }
        }
        let mut s = Section::new(
            "Touch-based wraps of the real objects (Figs. 5.5, 5.7; Tables 5.1–5.2)",
            COMMAND,
        );
        s.line(
            "Each object of Tables 5.1 and 5.2 at its default placement next to the arm \
             (`cc_planning::objects`), wrapped in simulation without missed touches: once in \
             the plane by the 3-section arm (mid-section sensors, section 5.2.5), three times \
             spatially by the 4-section arm (distal sensors, lifts −0.35, 0 and 0.35 rad, \
             section 5.2.6). The dissertation's counts are those of its real wraps.",
        );
        let printed = |table: &[PrintedRow], name: &str| {
            table
                .iter()
                .find(|r| r.object == name)
                .map_or_else(|| "—".into(), |r| format!("{:.0}", r.configurations))
        };
        let rows: Vec<Vec<String>> = self
            .objects
            .iter()
            .map(|o| {
                vec![
                    o.name.into(),
                    dimension(&o.spec),
                    o.planar.steps.len().to_string(),
                    o.planar.stop.name().into(),
                    timing(o.planar_time),
                    printed(&TABLE_5_1, o.name),
                    format!("{:.0}", o.spatial_configurations()),
                    printed(&TABLE_5_2, o.name),
                ]
            })
            .collect();
        s.table(
            &[
                "object",
                "dimension (cm)",
                "planar: configurations",
                "planar: stop",
                "planar: planning time",
                "Table 5.1",
                "spatial: avg. configurations",
                "Table 5.2",
            ],
            &rows,
        );
        s.line(format!(
            "Every wrap touches its object and ends before the step limit, in {fewest:.0} to \
             {most:.0} configurations, the range of the real wraps. Planar wraps of boxes end \
             soonest: the arm meets a flat side and can only conform to it locally \
             (\"no_feasible_motion\"), as the dissertation says of its box wraps. Speed: \
             `cargo bench --bench cc -- wrap/`."
        ));
        let name = "wraps_planar.svg";
        if let Some(path) = opts.plot_path(name)? {
            let all = self
                .objects
                .iter()
                .map(|o| (o, std::slice::from_ref(&o.planar)));
            draw_wraps(&path, (1200, 1200), WrapMode::Planar, all)?;
        }
        s.plot(name);
        let name = "wraps_spatial.svg";
        if let Some(path) = opts.plot_path(name)? {
            let some = self
                .objects
                .iter()
                .filter(|o| SPATIAL_PICTURE.contains(&o.name))
                .map(|o| (o, o.spatial.as_slice()));
            draw_wraps(&path, (1200, 420), WrapMode::Spatial, some)?;
        }
        s.plot(name);
        Ok(s)
    }
}

/// Draws one panel per object and its wraps by the arm of `mode`, three panels per row.
fn draw_wraps<'a>(
    path: &std::path::Path,
    size: (u32, u32),
    mode: WrapMode,
    objects: impl Iterator<Item = (&'a ObjectWraps, &'a [Wrap])>,
) -> Result<()> {
    let (robot, dataset) = arm(mode);
    let panels = objects
        .map(|(o, wraps)| {
            let object = WrapObject::new(o.spec.clone());
            let p = WrapProblem::new(robot.clone(), &object, mode, dataset.wrap)?;
            Ok(plot::wrap_panel(&p, wraps, o.name)?)
        })
        .collect::<Result<Vec<_>>>()?;
    plot::wrap_panels(path, size, 3, &panels)?;
    Ok(())
}

/// Figs. 5.5 and 5.7: [`Wraps`].
///
/// # Errors
/// A wrap is refused or a claim does not hold.
pub fn wraps(opts: &Options) -> Result<Section> {
    Wraps::run()?.section(opts)
}
