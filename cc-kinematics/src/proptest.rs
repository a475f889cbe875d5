//! Proptest strategies for configurations (feature `proptest-support`).
//!
//! Every strategy deliberately over-samples the straight configuration and the band just
//! around it, where closed-form constant-curvature expressions lose digits.

use crate::arc::{ArcParams, ExpCoords};
use crate::robot::Robot;
use crate::section::Section;
use ::proptest::prelude::*;
use std::f64::consts::PI;

/// Bending angles in `[−max, max]` rad, with exact zeros and `|θ| < 1e-8` included.
pub fn bend_angle(max: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        2 => -1e-8..1e-8,
        1 => -1e-4..1e-4,
        6 => -max..=max,
    ]
}

/// An in-limit arc of one section (bend within `bend_max` and `curvature_max`).
pub fn section_arc(section: &Section) -> impl Strategy<Value = ArcParams> + use<> {
    let s = section.clone();
    (0.0..=1.0f64, bend_angle(1.0), -PI..PI).prop_map(move |(f, t, phi)| {
        let len = s.length_min + f * (s.length_max - s.length_min);
        ArcParams::from_bend_angle(len, t * s.bend_limit_at(len), phi)
    })
}

/// An in-limit configuration of a robot, as arc parameters.
pub fn configuration(robot: &Robot) -> impl Strategy<Value = Vec<ArcParams>> + use<> {
    robot.sections().iter().map(section_arc).collect::<Vec<_>>()
}

/// An in-limit configuration of a robot, as exponential coordinates.
pub fn exp_configuration(robot: &Robot) -> impl Strategy<Value = Vec<ExpCoords>> + use<> {
    configuration(robot).prop_map(|q| q.iter().map(ArcParams::to_exp).collect())
}

/// One of the presets.
pub fn preset() -> impl Strategy<Value = Robot> {
    prop_oneof![
        Just(Robot::origami_gen1()),
        Just(Robot::origami_gen2()),
        Just(Robot::origami_arm()),
        Just(Robot::wrap_arm()),
    ]
}

/// A preset together with an in-limit configuration of it.
pub fn robot_and_config() -> impl Strategy<Value = (Robot, Vec<ArcParams>)> {
    preset().prop_flat_map(|r| {
        let q = configuration(&r);
        (Just(r), q)
    })
}

/// Any routing: continuous, or 1 to 4 chords.
pub fn routing() -> impl Strategy<Value = crate::Routing> {
    prop_oneof![
        Just(crate::Routing::Continuous),
        (1u32..=4).prop_map(|count| crate::Routing::Disks { count }),
    ]
}

/// A small rigid transform: up to 2 cm translation, up to 0.3 rad rotation.
pub fn small_pose() -> impl Strategy<Value = crate::Pose> {
    (
        ::proptest::array::uniform3(-0.02..0.02f64),
        ::proptest::array::uniform3(-0.17..0.17f64),
    )
        .prop_map(|(t, w)| {
            crate::math::pose(
                nalgebra::Vector3::from(t),
                nalgebra::Rotation3::new(nalgebra::Vector3::from(w)),
            )
        })
}

/// A valid section with random geometry: any routing, arbitrary distinct tendon angles,
/// a random connector.
pub fn section() -> impl Strategy<Value = Section> {
    (
        0.01..0.05f64,
        0.05..0.15f64,
        0.0..0.1f64,
        0.2..0.95f64,
        routing(),
        (0.0..2.0 * PI, 0.6..2.4f64, 0.6..2.4f64),
        small_pose(),
        ::proptest::option::of(5.0..40.0f64),
    )
        .prop_map(
            |(r, lmin, extra, frac, routing, (a0, g1, g2), connector, kmax)| {
                let chord_cap = match routing {
                    crate::Routing::Continuous => f64::INFINITY,
                    crate::Routing::Disks { count } => 0.95 * PI * f64::from(count),
                };
                let bend_max = frac * (lmin / r).min(chord_cap).min(2.5);
                Section {
                    tendon_radius: r,
                    tendon_angles: [a0, a0 + g1, a0 + g1 + g2],
                    routing,
                    length_min: lmin,
                    length_max: lmin + extra,
                    bend_max,
                    curvature_max: kmax,
                    body_radius: None,
                    connector,
                    motors: crate::Motors::Module,
                    proximal_angles: None,
                }
            },
        )
}

/// A random valid robot of 1 to `max_sections` sections on a random base pose.
pub fn robot(max_sections: usize) -> impl Strategy<Value = Robot> {
    (
        ::proptest::collection::vec(section(), 1..=max_sections),
        small_pose(),
    )
        .prop_map(|(sections, base)| {
            Robot::new(crate::RobotDescription {
                name: None,
                base,
                sections,
                actuation: None,
            })
            .unwrap_or_else(|e| panic!("strategy produced an invalid robot: {e}"))
        })
}

/// A random robot (see [`robot`]) or a preset, with an in-limit configuration.
pub fn any_robot_and_config(max_sections: usize) -> impl Strategy<Value = (Robot, Vec<ArcParams>)> {
    prop_oneof![preset(), robot(max_sections)].prop_flat_map(|r| {
        let q = configuration(&r);
        (Just(r), q)
    })
}

/// A random robot of 1 to `max_sections` sections whose tendons may run from the base: each
/// section [`crate::Motors::Base`] or [`crate::Motors::Module`] at random, base-routed ones with
/// random hole angles in each proximal section (or straight routing), and some of fixed length
/// (`length_min == length_max`).
pub fn routed_robot(max_sections: usize) -> impl Strategy<Value = Robot> {
    (
        ::proptest::collection::vec(
            (
                section(),
                ::proptest::bool::weighted(0.8),
                ::proptest::bool::weighted(0.4),
                ::proptest::option::of(0.0..2.0 * PI),
            ),
            1..=max_sections,
        ),
        small_pose(),
    )
        .prop_map(|(specs, base)| {
            let sections = specs
                .into_iter()
                .enumerate()
                .map(|(j, (mut sec, from_base, fixed, twist))| {
                    if from_base {
                        sec.motors = crate::Motors::Base;
                        // Holes rotated by a constant twist per proximal section.
                        sec.proximal_angles = twist.map(|t| {
                            (0..j)
                                .map(|i| {
                                    let rot = t * (j - i) as f64;
                                    sec.tendon_angles.map(|a| a + rot)
                                })
                                .collect()
                        });
                    }
                    if fixed {
                        sec.length_min = sec.length_max;
                    }
                    sec
                })
                .collect();
            Robot::new(crate::RobotDescription {
                name: None,
                base,
                sections,
                actuation: None,
            })
            .unwrap_or_else(|e| panic!("strategy produced an invalid robot: {e}"))
        })
}

/// A [`routed_robot`] with an in-limit configuration.
pub fn routed_robot_and_config(
    max_sections: usize,
) -> impl Strategy<Value = (Robot, Vec<ArcParams>)> {
    routed_robot(max_sections).prop_flat_map(|r| {
        let q = configuration(&r);
        (Just(r), q)
    })
}
