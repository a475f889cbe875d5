//! Figs. 3.8–3.9: task-space feedback against a plant with model error.

use super::COMMAND;
use crate::plot::{Panel, line_panels};
use crate::reproduce::report::{self, Options, Result, Section};
use cc_ik::{DlsSettings, IkTarget, SimulatedPlant, TaskSpaceFeedback, solve_dls};
use cc_kinematics::math::pose_distance;
use cc_kinematics::nalgebra::{Rotation3, Translation3, Vector3};
use cc_kinematics::{Pose, Real, Robot};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;

/// The experiment of [`feedback`]: plant, path, loop and motion-capture noise.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackSettings {
    /// Factors on the model's tendon radius, per module, that the plant really has
    /// (fabrication variation; default: `[1.08, 0.95, 1.04]`).
    pub radius_factors: Vec<Real>,
    /// Added by the plant to every commanded tendon length, m (an error in the minimum
    /// length `L₀` of eq. 2.1; default: `0.003`).
    pub tendon_offset: Real,
    /// Waypoints of the straight line (default: `60`).
    pub waypoints: usize,
    /// Start and end of the line, world frame, m (default: `(−0.06, 0.04, 0.38)` to
    /// `(0.08, 0.04, 0.38)`), tip plate level throughout.
    pub line: ([Real; 3], [Real; 3]),
    /// Control ticks per waypoint (default: `8`).
    pub ticks_per_waypoint: usize,
    /// Feedback gain `K` (default: `0.5`).
    pub gain: Real,
    /// Standard deviation of the motion capture's position noise per axis, m (default:
    /// `1e-4`).
    pub position_noise: Real,
    /// Standard deviation of its rotation noise per axis (rotation vector), rad (default:
    /// `1e-3`).
    pub rotation_noise: Real,
    /// Seed of the noise; both loops see the same sequence (default: `42`).
    pub seed: u64,
}

impl Default for FeedbackSettings {
    fn default() -> Self {
        Self {
            radius_factors: vec![1.08, 0.95, 1.04],
            tendon_offset: 0.003,
            waypoints: 60,
            line: ([-0.06, 0.04, 0.38], [0.08, 0.04, 0.38]),
            ticks_per_waypoint: 8,
            gain: 0.5,
            position_noise: 1e-4,
            rotation_noise: 1e-3,
            seed: 42,
        }
    }
}

/// One loop of [`feedback`]: the true tip errors at every control tick.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopRun {
    /// Tip position error at every tick, m.
    pub position_errors: Vec<Real>,
    /// Tip orientation error at every tick, rad.
    pub orientation_errors: Vec<Real>,
    /// Ticks of the first waypoint, left out of the RMS (the closed loop settles there).
    pub settling_ticks: usize,
}

impl LoopRun {
    fn rms(v: &[Real], skip: usize) -> Real {
        let tail = &v[skip.min(v.len())..];
        (tail.iter().map(|e| e * e).sum::<Real>() / tail.len().max(1) as Real).sqrt()
    }

    /// RMS position error after the first waypoint's ticks, m.
    pub fn rms_position(&self) -> Real {
        Self::rms(&self.position_errors, self.settling_ticks)
    }

    /// RMS orientation error after the first waypoint's ticks, rad.
    pub fn rms_orientation(&self) -> Real {
        Self::rms(&self.orientation_errors, self.settling_ticks)
    }
}

/// What [`feedback`] measured: the same path open and closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackStudy {
    /// Feed-forward only.
    pub open: LoopRun,
    /// Feed-forward plus `K J⁺ e` from the measured pose.
    pub closed: LoopRun,
}

impl FeedbackStudy {
    /// Open-loop over closed-loop RMS position error.
    pub fn position_reduction(&self) -> Real {
        self.open.rms_position() / self.closed.rms_position()
    }

    /// Open-loop over closed-loop RMS orientation error.
    pub fn orientation_reduction(&self) -> Real {
        self.open.rms_orientation() / self.closed.rms_orientation()
    }
}

/// The dissertation's reductions with feedback on the real robot (section 3.4: "about 5-fold
/// for the position and 2.5-fold for orientation").
pub const DISSERTATION_REDUCTION: (Real, Real) = (5.0, 2.5);

/// Runs the feedback experiment: the model's IK along the line (warm-started damped least
/// squares) as feed-forward, then the plant driven open loop and closed loop for
/// `ticks_per_waypoint` ticks per waypoint, the closed loop fed the noisy measured pose.
///
/// # Errors
/// Settings that do not fit the arm, an IK or plant failure.
pub fn run_feedback(settings: &FeedbackSettings) -> Result<FeedbackStudy> {
    let model = Robot::origami_arm();
    let mut truth = model.description().clone();
    report::ensure(
        settings.radius_factors.len() == truth.sections.len(),
        || {
            format!(
                "{} radius factors for {} modules",
                settings.radius_factors.len(),
                truth.sections.len()
            )
        },
    )?;
    report::ensure(
        settings.waypoints >= 2 && settings.ticks_per_waypoint >= 1,
        || "at least two waypoints and one tick per waypoint".into(),
    )?;
    for (s, f) in truth.sections.iter_mut().zip(&settings.radius_factors) {
        s.tendon_radius *= f;
    }
    let plant = SimulatedPlant {
        robot: Robot::new(truth)?,
        tendon_offset: settings.tendon_offset,
    };
    let (a, b) = settings.line;
    let targets: Vec<IkTarget> = (0..settings.waypoints)
        .map(|k| {
            let t = k as Real / (settings.waypoints - 1) as Real;
            let p = |i: usize| a[i] + t * (b[i] - a[i]);
            IkTarget::pose(Pose::from_parts(
                Translation3::new(p(0), p(1), p(2)),
                Rotation3::identity(),
            ))
        })
        .collect();
    // Feed-forward: the model's IK along the line, warm-started from the straight arm as in
    // the dissertation (`Seeding::Initial`: the first waypoint is solved from straight, not
    // from the nearest seed-table pose, so the arm moves off straight to the nearest branch).
    let mut q = model.mid_straight();
    let mut ff = Vec::with_capacity(targets.len());
    let ik = DlsSettings {
        seeding: cc_ik::Seeding::Initial,
        ..DlsSettings::default()
    };
    for t in &targets {
        let sol = solve_dls(&model, t, &q, &ik)?;
        report::ensure(sol.converged(), || "feed-forward IK failed".into())?;
        q = sol.config.iter().map(|a| a.to_exp()).collect();
        ff.push((q.clone(), sol.tendon_lengths));
    }
    let run = |closed: bool| -> Result<LoopRun> {
        let mut rng = StdRng::seed_from_u64(settings.seed);
        let mut noise = |sigma: Real| {
            let mut n = || rng.sample::<Real, _>(StandardNormal) * sigma;
            Vector3::new(n(), n(), n())
        };
        let mut fb = TaskSpaceFeedback::new(settings.gain);
        let (mut pos, mut rot) = (Vec::new(), Vec::new());
        let mut measured = plant.measure(&ff[0].1)?;
        for (t, (qk, lk)) in targets.iter().zip(&ff) {
            for _ in 0..settings.ticks_per_waypoint {
                let cmd = if closed {
                    fb.command(&model, qk, &measured, t)?
                } else {
                    lk.clone()
                };
                let actual = plant.measure(&cmd)?;
                let (ep, er) = pose_distance(&actual, &t.pose);
                pos.push(ep);
                rot.push(er);
                // What the motion capture reports.
                let n_p = noise(settings.position_noise);
                let n_r = noise(settings.rotation_noise);
                measured = Pose::from_parts(
                    (actual.translation.vector + n_p).into(),
                    Rotation3::new(n_r) * actual.rotation,
                );
            }
        }
        Ok(LoopRun {
            position_errors: pos,
            orientation_errors: rot,
            settling_ticks: settings.ticks_per_waypoint,
        })
    };
    Ok(FeedbackStudy {
        open: run(false)?,
        closed: run(true)?,
    })
}

/// Fig. 3.9: task-space feedback on the default arm against a plant with model error
/// ([`FeedbackSettings::default`]); see [`feedback_section`].
///
/// # Errors
/// The experiment fails, a claim does not hold, or the picture cannot be written.
pub fn feedback(opts: &Options) -> Result<Section> {
    let settings = FeedbackSettings::default();
    feedback_section(&run_feedback(&settings)?, &settings, opts)
}

/// The section of [`feedback`] for a run: RMS position and orientation errors open and closed
/// loop and their ratio beside the dissertation's, and both loops' errors over the ticks
/// (`ik_feedback_errors.svg`). Checks that feedback cuts both errors at least as much as on
/// the dissertation's robot.
///
/// # Errors
/// A claim does not hold, or the picture cannot be written.
pub fn feedback_section(
    study: &FeedbackStudy,
    settings: &FeedbackSettings,
    opts: &Options,
) -> Result<Section> {
    let (diss_p, diss_r) = DISSERTATION_REDUCTION;
    let (red_p, red_r) = (study.position_reduction(), study.orientation_reduction());
    report::ensure(red_p >= diss_p && red_r >= diss_r, || {
        format!("feedback cuts the errors {red_p:.1}x and {red_r:.1}x, below {diss_p}x / {diss_r}x")
    })?;
    let mut section = Section::new("Task-space feedback (Fig. 3.9)", COMMAND);
    let percent = |f: &[Real]| {
        f.iter()
            .map(|x| format!("{:+.0}", 100.0 * (x - 1.0)))
            .collect::<Vec<_>>()
            .join("/")
    };
    section.line(format!(
        "Default arm, the tip along a straight line with its plate level ({} waypoints × {} \
         control ticks). The plant's tendon radii are {} % off the model's per module and every \
         tendon is {} mm longer than commanded; the motion capture adds Gaussian noise of {} mm \
         and {} mrad per axis (seed {}). Closed loop: IK feed-forward plus the incremental `K J⁺ \
         e` of Fig. 3.8, K = {}. RMS over the ticks after the first waypoint.",
        settings.waypoints,
        settings.ticks_per_waypoint,
        percent(&settings.radius_factors),
        settings.tendon_offset * 1e3,
        settings.position_noise * 1e3,
        settings.rotation_noise * 1e3,
        settings.seed,
        settings.gain,
    ));
    section.table(
        &[
            "loop",
            "RMS position error [mm]",
            "RMS orientation error [deg]",
        ],
        &[
            vec![
                "open (feed-forward only)".into(),
                format!("{:.3}", study.open.rms_position() * 1e3),
                format!("{:.3}", study.open.rms_orientation().to_degrees()),
            ],
            vec![
                format!("closed (K = {})", settings.gain),
                format!("{:.3}", study.closed.rms_position() * 1e3),
                format!("{:.3}", study.closed.rms_orientation().to_degrees()),
            ],
            vec![
                "reduction".into(),
                format!("{red_p:.1}×"),
                format!("{red_r:.1}×"),
            ],
            vec![
                "reduction, dissertation (real robot)".into(),
                format!("about {diss_p}×"),
                format!("about {diss_r}×"),
            ],
        ],
    );
    section.line(format!(
        "Feedback cuts the errors at least as much as on the dissertation's robot: {red_p:.1}× \
         and {red_r:.1}× here, in simulation."
    ));
    if let Some(path) = opts.plot_path("ik_feedback_errors.svg")? {
        let series = |run: &LoopRun, name: &str, orientation: bool| {
            let v = if orientation {
                &run.orientation_errors
            } else {
                &run.position_errors
            };
            let scale = if orientation {
                Real::to_degrees(1.0)
            } else {
                1e3
            };
            (
                name.to_string(),
                v.iter()
                    .enumerate()
                    .map(|(k, e)| (k as Real, e * scale))
                    .collect::<Vec<_>>(),
            )
        };
        let panel = |title: &str, unit: &str, orientation: bool| Panel {
            title: title.into(),
            x_label: "control tick".into(),
            y_label: unit.into(),
            series: vec![
                series(&study.open, "open loop", orientation),
                series(&study.closed, "closed loop", orientation),
            ],
        };
        line_panels(
            &path,
            (1200, 420),
            2,
            &[
                panel("tip position error", "error [mm]", false),
                panel("tip orientation error", "error [deg]", true),
            ],
        )?;
        section.plot("ik_feedback_errors.svg");
    }
    Ok(section)
}
