//! `cctk statics`: equilibrium shapes under tendon tensions, gravity and wrenches
//! (cc-mechanics), for a robot (`--robot`, default `origami-arm`) or for a passive rod given
//! in the request; `--inverse` finds the tensions that put the tip at a target under a load.
//!
//! Robots come from `cc_mechanics::ElasticRobot::preset` names (origami-gen1, origami-gen2,
//! origami-arm, spring-steel-rod, tdcr-benchmark) or a JSON file of an
//! `ElasticRobotDescription`. Every number printed is finite: a solve that produced NaN is
//! refused (exit 1) with the field named, never printed as `null`.

use anyhow::{Context, Result, bail};
use cc_kinematics::pose_serde::PoseJson;
use cc_kinematics::{ArcParams, ExpCoords, Real, Vec3};
use cc_mechanics::{
    ArcSettings, ArcSolution, CosseratSettings, ElasticRobot, InverseSettings, InverseTarget,
    LoadCase, Material, PointWrench, Shear, SolveStatus, solve_arcs, solve_cosserat,
    solve_tensions,
};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The robot when neither `--robot` nor a `"rod"` is given.
pub(crate) const DEFAULT_ROBOT: &str = "origami-arm";

/// Backbone points per section in the output (`BACKBONE_PER_SECTION + 1` with both ends).
const BACKBONE_PER_SECTION: usize = 10;

/// Model choice on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum StaticsModel {
    /// Cosserat rod with tendons (bending, torsion, shear, extension).
    Cosserat,
    /// One constant-curvature arc per section minimising the energy (fast; see the crate docs
    /// for where it departs from the Cosserat model).
    Arc,
}

/// `cctk statics` options.
#[derive(Debug, clap::Args)]
pub(crate) struct StaticsArgs {
    /// Mechanical model.
    #[arg(long, value_enum, default_value = "cosserat")]
    pub(crate) model: StaticsModel,
    /// Find tensions that put the tip at a target under the load instead, with the chosen
    /// model (`cc_mechanics::solve_tensions`).
    #[arg(long)]
    pub(crate) inverse: bool,
}

/// A wrench in the base (world) frame, N and N m; missing parts are zero.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct WrenchJson {
    force: [Real; 3],
    moment: [Real; 3],
}

/// A wrench at the end (tip plate) of a section.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SectionWrenchJson {
    section: usize,
    #[serde(default)]
    force: [Real; 3],
    #[serde(default)]
    moment: [Real; 3],
}

/// The loads of a robot request (forward and inverse).
#[derive(Debug, Default)]
struct LoadsJson {
    gravity: [Real; 3],
    tip_wrench: WrenchJson,
    section_wrenches: Vec<SectionWrenchJson>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotRequest {
    tensions: Vec<Vec<Real>>,
    #[serde(default)]
    gravity: [Real; 3],
    #[serde(default)]
    tip_wrench: WrenchJson,
    #[serde(default)]
    section_wrenches: Vec<SectionWrenchJson>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RodJson {
    length: Real,
    radius: Real,
    youngs_modulus: Real,
    poisson_ratio: Real,
    #[serde(default)]
    density: Real,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PointWrenchJson {
    s: Real,
    #[serde(default)]
    force: [Real; 3],
    #[serde(default)]
    moment: [Real; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RodRequest {
    rod: RodJson,
    #[serde(default)]
    gravity: [Real; 3],
    #[serde(default)]
    point_wrenches: Vec<PointWrenchJson>,
    #[serde(default)]
    stations: Vec<Real>,
}

/// A target: the position, and the orientation unless absent (position only).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetJson {
    translation: [Real; 3],
    #[serde(default)]
    rotation: Option<[[Real; 3]; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InverseRequest {
    target: TargetJson,
    #[serde(default)]
    initial_tensions: Option<Vec<Vec<Real>>>,
    #[serde(default)]
    gravity: [Real; 3],
    #[serde(default)]
    tip_wrench: WrenchJson,
    #[serde(default)]
    section_wrenches: Vec<SectionWrenchJson>,
}

/// The output of a robot solve.
#[derive(Debug, Serialize)]
pub(crate) struct StaticsOut {
    model: &'static str,
    status: SolveStatus,
    tip: PoseJson,
    /// Backbone positions, base first, `BACKBONE_PER_SECTION + 1` per section, m.
    backbone: Vec<[Real; 3]>,
    /// The best-fit arc of every section (actual lengths).
    config: Vec<ArcParams>,
    /// Tendon lengths along their spans at equilibrium, m (robot order).
    tendon_lengths: Vec<Real>,
    /// Scaled residual (rad-equivalent for cosserat, stiffness-scaled for arc).
    residual: Real,
    iterations: usize,
    solve_time_us: Real,
    /// 6 × 6 tip compliance (twist per unit wrench at the tool frame, world frame), cosserat only.
    #[serde(skip_serializing_if = "Option::is_none")]
    compliance: Option<Vec<[Real; 6]>>,
    /// Twist the arcs cannot take, per section, rad (arc model only).
    #[serde(skip_serializing_if = "Option::is_none")]
    twist: Option<Vec<Real>>,
}

/// A station of the passive rod.
#[derive(Debug, Serialize)]
struct StationOut {
    s: Real,
    position: [Real; 3],
    rotation: [[Real; 3]; 3],
}

/// The output of a passive-rod solve.
#[derive(Debug, Serialize)]
pub(crate) struct RodOut {
    model: &'static str,
    status: SolveStatus,
    tip: PoseJson,
    stations: Vec<StationOut>,
    backbone: Vec<[Real; 3]>,
    residual: Real,
    iterations: usize,
    solve_time_us: Real,
    compliance: Vec<[Real; 6]>,
}

/// The output of `--inverse`.
#[derive(Debug, Serialize)]
pub(crate) struct InverseOut {
    /// `converged`, `iteration_limit`, `infeasible` (the target needs a tendon to push, or
    /// the nearest reachable pose was found with tensions at zero) or `stalled`.
    status: &'static str,
    /// `cosserat` or `arc`.
    model: &'static str,
    tensions: Vec<Vec<Real>>,
    tip: PoseJson,
    position_error: Real,
    orientation_error: Real,
    tendon_lengths: Vec<Real>,
    config: Vec<ArcParams>,
    iterations: usize,
    /// Forward equilibrium solves, trial steps included.
    forward_solves: usize,
    solve_time_us: Real,
}

/// What `run` prints.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub(crate) enum Output {
    Robot(Box<StaticsOut>),
    Rod(Box<RodOut>),
    Inverse(Box<InverseOut>),
}

/// Runs `cctk statics` on the request text; `robot` is `--robot`.
pub(crate) fn run(args: &StaticsArgs, robot: Option<&str>, request: &str) -> Result<Output> {
    let value: serde_json::Value =
        serde_json::from_str(request).context("stdin is not a JSON document")?;
    let is_rod = value.get("rod").is_some();
    let out = if is_rod {
        if robot.is_some() {
            bail!("a request with \"rod\" describes its own robot: drop --robot");
        }
        if args.inverse {
            bail!("--inverse needs a robot with tendons, not a passive \"rod\"");
        }
        if args.model == StaticsModel::Arc {
            bail!(
                "a passive \"rod\" is solved by --model cosserat (the arc model needs tendons to be exact anywhere)"
            );
        }
        Output::Rod(Box::new(rod(parse(request, ROD_SHAPE)?)?))
    } else {
        let name = robot.unwrap_or(DEFAULT_ROBOT);
        let robot = load_robot(name)?;
        if args.inverse {
            Output::Inverse(Box::new(inverse(
                &robot,
                args.model,
                parse(request, INVERSE_SHAPE)?,
            )?))
        } else {
            Output::Robot(Box::new(forward(
                &robot,
                args.model,
                parse(request, ROBOT_SHAPE)?,
            )?))
        }
    };
    Ok(out)
}

const ROBOT_SHAPE: &str = "a statics request {\"tensions\":[[N,..],..],\"gravity\":[x,y,z]?,\"tip_wrench\":{\"force\",\"moment\"}?,\"section_wrenches\":[{\"section\",\"force\",\"moment\"}]?}";
const ROD_SHAPE: &str = "a passive-rod request {\"rod\":{\"length\",\"radius\",\"youngs_modulus\",\"poisson_ratio\",\"density\"},\"gravity\"?,\"point_wrenches\":[{\"s\",\"force\",\"moment\"}]?,\"stations\":[s,..]?}";
const INVERSE_SHAPE: &str = "an inverse-statics request {\"target\":{\"translation\",\"rotation\"?},\"initial_tensions\"?,\"gravity\"?,\"tip_wrench\"?,\"section_wrenches\"?}";

/// The typed request (the text is already known to be one JSON document).
fn parse<T: DeserializeOwned>(text: &str, what: &str) -> Result<T> {
    crate::io::parse_json(text.as_bytes(), "stdin", what)
}

/// A preset name or a JSON file of an `ElasticRobotDescription`.
fn load_robot(name: &str) -> Result<ElasticRobot> {
    if let Some(r) = ElasticRobot::preset(name) {
        return Ok(r);
    }
    let path = std::path::Path::new(name);
    if !path.exists() {
        bail!(
            "--robot {name}: not a mechanics preset ({}) nor a file",
            cc_mechanics::PRESET_NAMES.join(", ")
        );
    }
    crate::io::json_file(path, "--robot", "an elastic robot description")
}

/// The tensions grouped by the section where each tendon ends, flattened in robot order.
fn flatten_tensions(robot: &ElasticRobot, groups: &[Vec<Real>]) -> Result<Vec<Real>> {
    let n = robot.section_count();
    if groups.len() != n {
        bail!(
            "`tensions` has {} groups; the robot has {n} sections (one group per section: \
             the tendons ending there, in robot order)",
            groups.len()
        );
    }
    let mut flat = vec![0.0; robot.tendon_count()];
    for (i, g) in groups.iter().enumerate() {
        let ending: Vec<usize> = (0..robot.tendon_count())
            .filter(|&t| robot.tendons()[t].last_section == i)
            .collect();
        if g.len() != ending.len() {
            bail!(
                "`tensions[{i}]` has {} entries; {} tendons end in section {i}",
                g.len(),
                ending.len()
            );
        }
        for (k, &t) in ending.iter().enumerate() {
            flat[t] = g[k];
        }
    }
    Ok(flat)
}

/// The inverse of [`flatten_tensions`].
fn group_tensions(robot: &ElasticRobot, flat: &[Real]) -> Vec<Vec<Real>> {
    (0..robot.section_count())
        .map(|i| {
            (0..robot.tendon_count())
                .filter(|&t| robot.tendons()[t].last_section == i)
                .map(|t| flat[t])
                .collect()
        })
        .collect()
}

fn load_case(robot: &ElasticRobot, tensions: &[Real], loads: &LoadsJson) -> Result<LoadCase> {
    let mut case = LoadCase::tensions(tensions)
        .with_gravity(Vec3::from(loads.gravity))
        .with_wrench(PointWrench::at_tip(
            Vec3::from(loads.tip_wrench.force),
            Vec3::from(loads.tip_wrench.moment),
        ));
    for (k, w) in loads.section_wrenches.iter().enumerate() {
        if w.section >= robot.section_count() {
            bail!(
                "`section_wrenches[{k}].section` = {}: the robot has {} sections",
                w.section,
                robot.section_count()
            );
        }
        case = case.with_wrench(PointWrench::at_section_end(
            w.section,
            Vec3::from(w.force),
            Vec3::from(w.moment),
        ));
    }
    case.validate(robot).context("the request")?;
    Ok(case)
}

fn forward(robot: &ElasticRobot, model: StaticsModel, req: RobotRequest) -> Result<StaticsOut> {
    let tensions = flatten_tensions(robot, &req.tensions)?;
    let loads = LoadsJson {
        gravity: req.gravity,
        tip_wrench: req.tip_wrench,
        section_wrenches: req.section_wrenches,
    };
    let case = load_case(robot, &tensions, &loads)?;
    let start = Instant::now();
    match model {
        StaticsModel::Cosserat => {
            let sol = solve_cosserat(robot, &case, &CosseratSettings::default(), None)?;
            let solve_time_us = start.elapsed().as_secs_f64() * 1e6;
            let backbone = sol
                .sample(robot, &case, BACKBONE_PER_SECTION)?
                .iter()
                .map(|p| p.position().into())
                .collect();
            let compliance = sol.compliance(robot, &case)?;
            Ok(StaticsOut {
                model: "cosserat",
                status: sol.status,
                tip: PoseJson::from(&sol.tip),
                backbone,
                config: sol.fit_arcs(robot),
                tendon_lengths: sol.tendon_lengths.clone(),
                residual: sol.residual,
                iterations: sol.iterations,
                solve_time_us,
                compliance: Some(rows6(&compliance)),
                twist: None,
            })
        }
        StaticsModel::Arc => {
            let sol = solve_arcs(robot, &case, &ArcSettings::default(), None)?;
            let solve_time_us = start.elapsed().as_secs_f64() * 1e6;
            Ok(StaticsOut {
                model: "arc",
                status: sol.status,
                tip: PoseJson::from(&sol.tip),
                backbone: arc_backbone(robot, &sol),
                config: sol.arcs(),
                tendon_lengths: sol.tendon_lengths.clone(),
                residual: sol.residual,
                iterations: sol.iterations,
                solve_time_us,
                compliance: None,
                twist: Some(sol.twist.clone()),
            })
        }
    }
}

fn rows6(m: &cc_kinematics::nalgebra::Matrix6<Real>) -> Vec<[Real; 6]> {
    (0..6).map(|r| std::array::from_fn(|c| m[(r, c)])).collect()
}

/// Points along the arcs of a reduced-model solution, as for the Cosserat backbone.
fn arc_backbone(robot: &ElasticRobot, sol: &ArcSolution) -> Vec<[Real; 3]> {
    let mut base = *robot.base();
    let mut out = Vec::new();
    for (q, sec) in sol.config.iter().zip(robot.sections()) {
        for k in 0..=BACKBONE_PER_SECTION {
            let f = k as Real / BACKBONE_PER_SECTION as Real;
            let sub = ExpCoords::new(f * q.length, f * q.u, f * q.v).transform();
            out.push((base * sub).translation.vector.into());
        }
        base = base * q.transform() * sec.connector;
    }
    out
}

fn rod(req: RodRequest) -> Result<RodOut> {
    // The same bound on lengths as robot descriptions: beyond it arc lengths lose their
    // millimetres and station sums overflow.
    let max = cc_kinematics::description::MAX_LENGTH;
    for (name, v) in [
        ("rod.length", req.rod.length),
        ("rod.radius", req.rod.radius),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= max) {
            bail!(
                "`{name}` = {} m: must be positive and at most {max} m",
                cc_kinematics::param::Shown(v)
            );
        }
    }
    let material = Material {
        youngs_modulus: req.rod.youngs_modulus,
        shear: Shear::PoissonRatio(req.rod.poisson_ratio),
        density: req.rod.density,
    };
    let robot = ElasticRobot::passive_rod(req.rod.length, req.rod.radius, &material)
        .map_err(|e| anyhow::anyhow!("`rod`: {e}"))?;
    let mut case = LoadCase::tensions(&[]).with_gravity(Vec3::from(req.gravity));
    for (k, w) in req.point_wrenches.iter().enumerate() {
        if !(w.s.is_finite() && (0.0..=req.rod.length).contains(&w.s)) {
            bail!(
                "`point_wrenches[{k}].s` = {}: must be within the rod, 0 ..= {} m",
                w.s,
                req.rod.length
            );
        }
        case = case.with_wrench(PointWrench::along(
            0,
            w.s,
            Vec3::from(w.force),
            Vec3::from(w.moment),
        ));
    }
    for (k, &s) in req.stations.iter().enumerate() {
        if !(s.is_finite() && (0.0..=req.rod.length).contains(&s)) {
            bail!(
                "`stations[{k}]` = {s}: must be within the rod, 0 ..= {} m",
                req.rod.length
            );
        }
    }
    case.validate(&robot).context("the request")?;
    let start = Instant::now();
    let sol = solve_cosserat(&robot, &case, &CosseratSettings::default(), None)?;
    let solve_time_us = start.elapsed().as_secs_f64() * 1e6;
    let at: Vec<(usize, Real)> = req.stations.iter().map(|&s| (0, s)).collect();
    let points = sol.backbone(&robot, &case, &at)?;
    let stations = req
        .stations
        .iter()
        .zip(&points)
        .map(|(&s, p)| {
            let pj = PoseJson::from(&p.pose);
            StationOut {
                s,
                position: pj.translation,
                rotation: pj.rotation,
            }
        })
        .collect();
    let backbone = sol
        .sample(&robot, &case, BACKBONE_PER_SECTION)?
        .iter()
        .map(|p| p.position().into())
        .collect();
    Ok(RodOut {
        model: "cosserat",
        status: sol.status,
        tip: PoseJson::from(&sol.tip),
        stations,
        backbone,
        residual: sol.residual,
        iterations: sol.iterations,
        solve_time_us,
        compliance: rows6(&sol.compliance(&robot, &case)?),
    })
}

/// Tensions for a target tip pose under the load: [`cc_mechanics::solve_tensions`] with
/// the chosen model's exact tension sensitivities.
fn inverse(robot: &ElasticRobot, model: StaticsModel, req: InverseRequest) -> Result<InverseOut> {
    let with_rotation = req.target.rotation.is_some();
    let pose = PoseJson {
        translation: req.target.translation,
        rotation: req.target.rotation.unwrap_or([
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ]),
    }
    .to_pose()
    .map_err(|e| anyhow::anyhow!("`target`: {e}"))?;
    let target = InverseTarget {
        pose,
        orientation: with_rotation,
    };
    let start_tensions = match &req.initial_tensions {
        Some(g) => flatten_tensions(robot, g).context("`initial_tensions`")?,
        None => vec![0.0; robot.tendon_count()],
    };
    if start_tensions.iter().any(|t| !(t.is_finite() && *t >= 0.0)) {
        bail!("`initial_tensions` must be finite and not negative (N)");
    }
    let loads = LoadsJson {
        gravity: req.gravity,
        tip_wrench: req.tip_wrench,
        section_wrenches: req.section_wrenches,
    };
    let case = load_case(robot, &start_tensions, &loads)?;
    let settings = InverseSettings {
        model: match model {
            StaticsModel::Cosserat => cc_mechanics::StaticsModel::Cosserat,
            StaticsModel::Arc => cc_mechanics::StaticsModel::Arc,
        },
        ..InverseSettings::default()
    };
    let start = Instant::now();
    let sol = solve_tensions(robot, &target, &case, &settings)?;
    let solve_time_us = start.elapsed().as_secs_f64() * 1e6;
    Ok(InverseOut {
        status: sol.status.as_str(),
        model: match model {
            StaticsModel::Cosserat => "cosserat",
            StaticsModel::Arc => "arc",
        },
        tensions: group_tensions(robot, &sol.tensions),
        tip: PoseJson::from(&sol.tip),
        position_error: sol.position_error,
        orientation_error: sol.orientation_error,
        tendon_lengths: sol.tendon_lengths,
        config: sol.config,
        iterations: sol.iterations,
        forward_solves: sol.forward_solves,
        solve_time_us,
    })
}
