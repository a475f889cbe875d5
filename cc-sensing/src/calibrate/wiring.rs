//! Servo wiring and hole angles from a recording that pulls one tendon at a time.

use super::data::{Recording, pattern};
use crate::error::SensingError;
use cc_kinematics::{Real, Robot};
use serde::Serialize;
use std::f64::consts::PI;

/// What the single-tendon pulls say about the robot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Wiring {
    /// Data channel (column index of the pull recording) of each tendon, actuator order.
    pub channel_of_tendon: Vec<usize>,
    /// The channels' names, actuator order.
    pub channels: Vec<String>,
    /// Direction (rad, tracker frame, from `+x` about `+z`) in which pulling each tendon moves
    /// the tip: the direction of its hole.
    pub tendon_direction: Vec<Real>,
    /// Tip travel per metre of pull (m/m) in that direction.
    pub tendon_gain: Vec<Real>,
    /// Per section: `+1` when hole `h` sits at `φ + β_h` (the nominal pattern), `−1` when the
    /// holes are numbered the other way (`φ − β_h`).
    pub numbering: Vec<i8>,
    /// Per section: the angle of hole 0 (rad), the circular mean over the three holes.
    pub hole_angle: Vec<Real>,
    /// Per section and hole: the measured direction's deviation from the pattern, rad.
    pub deviation: Vec<[Real; 3]>,
}

/// Parses `tendon<X>_id<Y>_pull` (a pattern, without `rep<k>_`).
fn parse_pull(p: &str) -> Option<(usize, String)> {
    let rest = p.strip_prefix("tendon")?;
    let (x, rest) = rest.split_once("_id")?;
    let y = rest.strip_suffix("_pull")?;
    Some((x.parse().ok()?, y.to_owned()))
}

fn wrap(a: Real) -> Real {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

/// Derives the wiring from a recording whose pattern labels read `rep<k>_tendon<X>_id<Y>_pull`
/// (channel `Y` pulls tendon `X = 3·section + hole`, section 0 at the base, the other tendons
/// released), for a robot with the nominal hole pattern of `nominal` (its `tendon_angles`
/// relative to hole 0).
///
/// 1. Channel `Y` is the column whose [`Recording::channel_id`] is `Y`; it must move the most
///    in its pattern (checked).
/// 2. The tip's `x, y` regressed on the pulled displacement over the samples where it is
///    positive gives the direction the tendon pulls toward: its hole's angle.
/// 3. Per section the numbering (`±1`) that fits the nominal pattern best, and the angle of
///    hole 0 as the circular mean of `α_h ∓ β_h`.
///
/// # Errors
/// [`SensingError::Csv`] when a tendon has no pull pattern, a channel id is unknown, the
/// labelled channel is not the one that moves most, or a pull has too few samples to regress.
pub fn derive_wiring(pulls: &Recording, nominal: &Robot) -> Result<Wiring, SensingError> {
    let nt = nominal.actuator_count();
    let mut channel = vec![None; nt];
    let mut slope = vec![[0.0; 2]; nt];
    let patterns: Vec<String> = pulls.labels.iter().map(|l| pattern(l)).collect();
    let mut seen: Vec<String> = Vec::new();
    for p in &patterns {
        if !seen.contains(p) {
            seen.push(p.clone());
        }
    }
    for p in &seen {
        let Some((x, y)) = parse_pull(p) else {
            continue;
        };
        if x >= nt {
            return Err(SensingError::Csv(format!(
                "pull pattern {p}: tendon {x}, the robot has {nt}"
            )));
        }
        let c = (0..pulls.channels.len())
            .find(|&c| pulls.channel_id(c) == y)
            .ok_or_else(|| {
                SensingError::Csv(format!("pull pattern {p}: no channel with id {y}"))
            })?;
        let rows: Vec<usize> = (0..pulls.len()).filter(|&i| &patterns[i] == p).collect();
        let most = (0..pulls.channels.len())
            .max_by(|&a, &b| {
                let ma = rows
                    .iter()
                    .map(|&i| pulls.commands[i][a])
                    .fold(Real::MIN, Real::max);
                let mb = rows
                    .iter()
                    .map(|&i| pulls.commands[i][b])
                    .fold(Real::MIN, Real::max);
                ma.total_cmp(&mb)
            })
            .unwrap_or(c);
        if most != c {
            return Err(SensingError::Csv(format!(
                "pull pattern {p}: channel {} moves most, not the labelled {}",
                pulls.channels[most], pulls.channels[c]
            )));
        }
        // Least squares of (x, y) on (d, 1) over the pulled samples.
        let on: Vec<usize> = rows
            .iter()
            .copied()
            .filter(|&i| pulls.commands[i][c] > 0.0)
            .collect();
        if on.len() < 3 {
            return Err(SensingError::Csv(format!(
                "pull pattern {p}: {} samples with the tendon pulled, at least 3 needed",
                on.len()
            )));
        }
        let m = on.len() as Real;
        let (mut sd, mut sdd) = (0.0, 0.0);
        let (mut sx, mut sy, mut sdx, mut sdy) = (0.0, 0.0, 0.0, 0.0);
        for &i in &on {
            let d = pulls.commands[i][c];
            let t = pulls.tips[i];
            sd += d;
            sdd += d * d;
            sx += t.x;
            sy += t.y;
            sdx += d * t.x;
            sdy += d * t.y;
        }
        let det = m * sdd - sd * sd;
        slope[x] = [(m * sdx - sd * sx) / det, (m * sdy - sd * sy) / det];
        channel[x] = Some(c);
    }
    let channel_of_tendon = channel
        .iter()
        .enumerate()
        .map(|(k, c)| c.ok_or_else(|| SensingError::Csv(format!("no pull pattern for tendon {k}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let direction: Vec<Real> = slope.iter().map(|s| s[1].atan2(s[0])).collect();
    let gain: Vec<Real> = slope.iter().map(|s| s[0].hypot(s[1])).collect();
    let n = nominal.section_count();
    let (mut numbering, mut hole_angle, mut deviation) = (Vec::new(), Vec::new(), Vec::new());
    for (j, sec) in nominal.sections().iter().enumerate() {
        let beta: Vec<Real> = (0..3)
            .map(|h| sec.tendon_angles[h] - sec.tendon_angles[0])
            .collect();
        let mut best: Option<(Real, i8, Real, [Real; 3])> = None;
        for sg in [1i8, -1] {
            let (mut cx, mut cy) = (0.0, 0.0);
            for h in 0..3 {
                let a = direction[3 * j + h] - Real::from(sg) * beta[h];
                cx += a.cos();
                cy += a.sin();
            }
            let phi = cy.atan2(cx);
            let dev: [Real; 3] = std::array::from_fn(|h| {
                wrap(direction[3 * j + h] - Real::from(sg) * beta[h] - phi)
            });
            let cost: Real = dev.iter().map(|d| d * d).sum();
            if best.as_ref().is_none_or(|b| cost < b.0) {
                best = Some((cost, sg, phi, dev));
            }
        }
        let (_, sg, phi, dev) = best.unwrap_or((0.0, 1, 0.0, [0.0; 3]));
        numbering.push(sg);
        hole_angle.push(phi);
        deviation.push(dev);
    }
    debug_assert_eq!(numbering.len(), n);
    Ok(Wiring {
        channels: channel_of_tendon
            .iter()
            .map(|&c| pulls.channels[c].clone())
            .collect(),
        channel_of_tendon,
        tendon_direction: direction,
        tendon_gain: gain,
        numbering,
        hole_angle,
        deviation,
    })
}

impl Wiring {
    /// `nominal` with the hole angles and numbering of this wiring: hole `h` of section `j` at
    /// `hole_angle_j ± β_h` in its own section and in every section it passes (proximal hole
    /// rotations of the nominal robot are kept, mirrored with the numbering).
    pub fn apply(&self, nominal: &Robot) -> Result<Robot, SensingError> {
        let mut d = nominal.description().clone();
        for (j, sec) in d.sections.iter_mut().enumerate() {
            let sg = Real::from(self.numbering[j]);
            let a0 = sec.tendon_angles[0];
            let phi = self.hole_angle[j];
            sec.tendon_angles = sec.tendon_angles.map(|a| phi + sg * (a - a0));
            if let Some(p) = sec.proximal_angles.as_mut() {
                for row in p.iter_mut() {
                    *row = row.map(|a| phi + sg * (a - a0));
                }
            }
        }
        Ok(Robot::new(d)?)
    }
}
