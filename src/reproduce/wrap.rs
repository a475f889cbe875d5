//! Touch-based wrapping and shape classification (section 5.2): the wraps of Figs. 5.5 and 5.7
//! and the classification of Tables 5.1 and 5.2, in simulation.
//!
//! The planner, the contact model, the object families, the chord-histogram descriptor and
//! the classifier are `cc_planning`'s ([`cc_planning::wrap`], [`cc_planning::objects`],
//! [`cc_planning::descriptor`], [`cc_planning::classify`]). This module holds the real
//! objects of Tables 5.1 and 5.2 ([`dissertation_objects`]), the numbers those tables print
//! ([`TABLE_5_1`], [`TABLE_5_2`]) and the experiments: wraps of every real object by the
//! 3-section arm (planar, Fig. 5.5) and the 4-section arm (spatial, Fig. 5.7), and a linear
//! SVM trained on simulated wraps as the dissertation's was (10 bottles, 10 boxes, 6 teapots)
//! and tested on held-out objects and on the real objects' sizes.
//!
//! Rerun: `cargo run --release --example reproduce -- wrap`.

mod classification;
mod wraps;

pub use classification::{
    Classification, ClassificationSettings, ClassifierRun, RealObject, classification,
};
pub use wraps::{ObjectWraps, SPATIAL_PICTURE, Wraps, wraps};

use super::report::{Options, Result, Section};
use cc_kinematics::{Real, Robot};
use cc_planning::classify::WrapDatasetSettings;
use cc_planning::{ObjectClass, ObjectSpec, WrapMode};

/// The command that reruns these studies.
pub const COMMAND: &str = "cargo run --release --example reproduce -- wrap";

/// The real objects of Tables 5.1 and 5.2 (dimensions in the tables' order `x × y × z`),
/// with their names: `bottle1..3`, `box1..3`, `teapot1..3`. Table 5.1's bottle, box and
/// teapot are `bottle1`, `box1` and `teapot1`.
pub fn dissertation_objects() -> Vec<(&'static str, ObjectSpec)> {
    let bottle = |d: Real, h: Real| ObjectSpec::Bottle {
        diameter: d,
        height: h,
        neck: None,
    };
    let cuboid = |size: [Real; 3]| ObjectSpec::Box { size };
    let teapot = |size: [Real; 3]| ObjectSpec::Teapot { size };
    vec![
        ("bottle1", bottle(0.08, 0.24)),
        ("bottle2", bottle(0.09, 0.21)),
        ("bottle3", bottle(0.08, 0.21)),
        ("box1", cuboid([0.27, 0.16, 0.26])),
        ("box2", cuboid([0.25, 0.21, 0.17])),
        ("box3", cuboid([0.27, 0.10, 0.18])),
        ("teapot1", teapot([0.24, 0.18, 0.21])),
        ("teapot2", teapot([0.21, 0.15, 0.21])),
        ("teapot3", teapot([0.22, 0.16, 0.16])),
    ]
}

/// A row of Table 5.1 or 5.2: a real object's wraps and the SVM's answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrintedRow {
    /// The object (a name of [`dissertation_objects`]).
    pub object: &'static str,
    /// Intermediate configurations of its wrap (Table 5.2: average over its three wraps).
    pub configurations: Real,
    /// The SVM's prediction.
    pub prediction: ObjectClass,
    /// Its probability.
    pub probability: Real,
}

const fn row(
    object: &'static str,
    configurations: Real,
    prediction: ObjectClass,
    probability: Real,
) -> PrintedRow {
    PrintedRow {
        object,
        configurations,
        prediction,
        probability,
    }
}

/// Table 5.1: one planar wrap of each object by the 3-section arm.
pub const TABLE_5_1: [PrintedRow; 3] = [
    row("bottle1", 59.0, ObjectClass::Bottle, 0.81),
    row("box1", 61.0, ObjectClass::Bottle, 0.83),
    row("teapot1", 42.0, ObjectClass::Teapot, 0.71),
];

/// Table 5.2: three spatial wraps of each object by the 4-section arm.
pub const TABLE_5_2: [PrintedRow; 9] = [
    row("bottle1", 45.0, ObjectClass::Bottle, 0.52),
    row("bottle2", 43.0, ObjectClass::Teapot, 0.56),
    row("bottle3", 40.0, ObjectClass::Bottle, 0.51),
    row("box1", 12.0, ObjectClass::Box, 0.74),
    row("box2", 10.0, ObjectClass::Box, 0.71),
    row("box3", 15.0, ObjectClass::Box, 0.78),
    row("teapot1", 36.0, ObjectClass::Teapot, 0.46),
    row("teapot2", 40.0, ObjectClass::Teapot, 0.51),
    row("teapot3", 38.0, ObjectClass::Bottle, 0.51),
];

/// The true class of a [`dissertation_objects`] name.
fn class_of(name: &str) -> Option<ObjectClass> {
    ObjectClass::ALL
        .into_iter()
        .find(|c| name.starts_with(c.name()))
}

/// How many rows of a table name the object's true class.
fn right(rows: &[PrintedRow]) -> usize {
    rows.iter()
        .filter(|r| class_of(r.object) == Some(r.prediction))
        .count()
}

/// Fewest and most configurations in Tables 5.1 and 5.2.
fn printed_range() -> (Real, Real) {
    let all = TABLE_5_1.iter().chain(&TABLE_5_2).map(|r| r.configurations);
    (
        all.clone().fold(Real::INFINITY, Real::min),
        all.fold(Real::NEG_INFINITY, Real::max),
    )
}

/// An object's size in cm, as the tables print it.
fn dimension(spec: &ObjectSpec) -> String {
    let [x, y, z] = spec.size();
    format!("{:.0} × {:.0} × {:.0}", x * 100.0, y * 100.0, z * 100.0)
}

/// The planar and spatial robots, settings and wrap counts of section 5.2: the 3-section arm
/// with mid-section sensors and one wrap, the 4-section arm with distal sensors and three
/// wraps (lifts −0.35, 0, 0.35 rad).
fn arm(mode: WrapMode) -> (Robot, WrapDatasetSettings) {
    match mode {
        WrapMode::Planar => (Robot::wrap_arm(), WrapDatasetSettings::default()),
        WrapMode::Spatial => (Robot::wrap_arm_4(), WrapDatasetSettings::spatial()),
    }
}

/// Every study of this module, in order: [`wraps`], [`classification`].
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> Result<Vec<Section>> {
    Ok(vec![wraps(opts)?, classification(opts)?])
}
