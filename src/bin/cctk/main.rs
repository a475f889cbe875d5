//! `cctk`: the cc-toolkit command line. JSON on stdin and stdout, errors on stderr.
//!
//! # Layout
//! - `main.rs` (this file): the global options ([`Globals`]: `--robot`, `--pretty`), the
//!   [`Command`] list, one dispatch line per subcommand, the JSON `CONTRACT` of `--help`, and
//!   the error report (exit status 1; clap exits with 2 for usage errors).
//! - `io.rs`: everything read or written — stdin as exactly one JSON document with
//!   field-path errors, stdout with every number checked finite (a closed pipe or a full disk
//!   is an error), output files written whole or not at all and never over an input.
//! - `common.rs`: the few domain helpers more than one subcommand needs (configurations read
//!   and checked against the robot, the module hardware of `--hardware`).
//! - `progress.rs`: an indicatif bar on a terminal only.
//! - One file per subcommand. It owns its clap `Args`, its output types and its limits, and
//!   imports nothing from another subcommand file (only from `io`, `common`, `progress` and
//!   this file's [`Globals`]).
//!
//! # Adding a subcommand
//! 1. Create `src/bin/cctk/<name>.rs` with a module doc, `#[derive(Debug, clap::Args)]
//!    pub(crate) struct <Name>Args { … }` (document every option; put limits in the help
//!    text: "at most 10⁴ (…why…)"), and `pub(crate) fn run(g: &Globals, a: &<Name>Args) ->
//!    anyhow::Result<Out>` where `Out: Serialize` is the output value. Serialize library
//!    types directly where they derive `Serialize`; for enum options use the library enum
//!    itself (the library crates derive `clap::ValueEnum` under their `clap` feature, which
//!    this package enables).
//! 2. Read stdin with `io::stdin_json::<Request>("a … request {…}")` (a struct with
//!    `#[serde(deny_unknown_fields)]`), input files with `io::read_file`/`io::json_file`, or
//!    register a file a library reads itself with `io::input_file(path, "--option")`.
//!    Validate the inputs (library `validate()`, bounded counts) before long work.
//! 3. Write output files only after everything is computed, with `io::write_file` or
//!    `io::write_json_file` (checks finiteness, refuses an input as output, atomic).
//! 4. Add `mod <name>;`, a `Command` variant `<Name>(<name>::<Name>Args)` with a doc comment
//!    (its one-line help), and one dispatch line in [`dispatch`]:
//!    `Command::<Name>(a) => io::print_json(&<name>::run(g, a)?, g.pretty)` (or
//!    `io::print_json_seq` for an iterator of results, streamed).
//! 5. Document the JSON in `CONTRACT` below and add the subcommand's rows to the hostile
//!    table of `tests/it/hostile.rs`.

mod calibrate;
mod classify;
mod common;
mod config;
mod export_urdf;
mod fk;
mod gait;
mod grow;
mod hw;
mod ik;
mod io;
mod jacobian;
mod locomote;
mod magnet_field;
mod progress;
mod robot;
mod scalability;
mod sense;
mod statics;
mod urdf_joints;
mod workspace;
mod wrap;

use anyhow::Result;
use cc_kinematics::Robot;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

const CONTRACT: &str = "\
JSON CONTRACT (stable: fields may be added, never renamed or removed)
  Units are SI: metres, radians, 1/m. Input is read from stdin, output written to stdout.
  POSE    {\"translation\":[x,y,z],\"rotation\":[[r00,r01,r02],[r10,r11,r12],[r20,r21,r22]]}
          (rotation matrix row-major, orthonormal to 1e-6)
  SECTION {\"s\":m,\"kappa\":1/m,\"phi\":rad}     CONFIG  [SECTION, ...]  (base first)
  TENDONS [l1,l2,l3] per section, metres

  robot        prints the robot description (accepted back by --robot FILE.json)
  fk           [CONFIG,..]  -> [{\"tip\":POSE,\"frames\":[POSE,..],\"tendon_lengths\":[TENDONS,..]},..]
               frames[i] is section i's tip plate before its connector, world frame;
               tip = base * prod(T_i * connector_i)
  config       [[TENDONS,..],..] -> [CONFIG,..]   (kappa >= 0, phi in (-pi, pi], phi = 0 if straight)
               or [[d0,..,d(3n-1)],..]: actuator displacements (m, positive pulls, k = 3*section+hole;
               for robots with tendons from the base, through every proximal section)
               fk and ik add \"actuator_displacements\":[d,..] for robots with tendons from the base;
               ik adds \"motor_commands\":{\"model\":\"statics\"|\"kinematic\",\"commands\":[m,..],
               \"channels\":[..],\"status\":..,\"position_error\":m} for robots with an actuation
               block (a calibrated robot: commands solved in its statics model for the tip position)
  jacobian     [CONFIG,..]  -> [{\"wrt\":..,\"rows\":6,\"cols\":3n,\"matrix\":[[row],..]}]
               rows vx,vy,vz,wx,wy,wz of the tip in world axes
  export-urdf  writes the K-links-per-section URDF (-o FILE, or stdout), prints a summary
  urdf-joints  [CONFIG,..]  -> [{joint_name: value},..]  (rad or m; mimic joints included)
  ik           {\"targets\":[POSE,..],\"initial\":CONFIG (optional),\"position_only\":false}
               -> [{\"status\":\"converged\"|\"iteration_limit\"|\"infeasible\"|\"stalled\",\"config\":CONFIG,
                    \"tendon_lengths\":[TENDONS,..],\"position_error\":m,\"orientation_error\":rad,
                    \"iterations\":n,\"restarts\":n,\"solve_time_us\":t},..]
               --method dls|pose-error|min-curvature|min-step, --space tendon|arc, --trajectory,
               --threads N (independent targets in parallel, 0 = all cores; same results).
               Unreachable targets come back non-converged with the closest pose found;
               \"stalled\": an SQP method found no step that lowers the error (best iterate returned).

  grow         {\"segments\":[{\"length\":m,\"curvature\":1/m,\"direction\":rad},..],\"steps\":N,
                \"obstacles\":[OBSTACLE,..] (optional),\"insertion\":m (optional),\"insertion_steps\":n}
               -> {\"steps\":[{\"config\":CONFIG,\"tendon_lengths\":[..],\"path_error\":m,\"tip_error\":m,..}],
                   \"max_path_error\":m,\"max_tip_error\":m,\"solve_time_us_per_step\":t,\"min_clearance\":m}
               --method full|heuristic|selective. OBSTACLE = {\"name\":..,\"pose\":POSE,\"shape\":
               {\"kind\":\"box\",\"half_extents\":[..]}|{\"kind\":\"cylinder\",\"radius\":..,\"half_height\":..}|
               {\"kind\":\"compound\",\"parts\":[{\"pose\":POSE,\"shape\":..}]}|{\"kind\":\"mesh\",..}}.
               A colliding plan is refused with the step and obstacle named.
  gait         --kind serpentine|sidewinding --modules N --duration T --rate HZ
               -> [{\"t\":s,\"config\":CONFIG,\"tendon_lengths\":[..]},..]
  locomote     --gait serpentine|sidewinding [--beta RAD --alpha RAD --omega RAD/S --duration T
               --rate-hz HZ --body FILE.json] -> {\"com\":[[t,x,y],..],\"heading\":[rad,..],\"speed_m_s\":..,
               \"body_lengths_per_s\":..,\"limited_by_motors\":bool,\"solve_time_us_per_step\":..,
               \"gait\":{\"kind\":..,\"beta\":..,\"alpha\":..,\"omega\":..},\"required_tendon_speed_m_s\":..,
               \"tendon_speed_max_m_s\":..,\"rotation_per_period_rad\":..,\"failed_steps\":n}
               The OriSnake on the ground (quasi-static friction locomotion, world frame, z up);
               omega is the serpentine bending rate gamma or the sidewinding rate omega.
               --sweep: serpentine beta in {45,60} deg x alpha 10..90 deg (at --omega), sidewinding
               beta in {30,45,60} deg x omega in {92,184,276,368} deg/s -> {\"rows\":[{\"beta\":..,
               \"alpha\":..,\"omega\":..,\"speed_m_s\":..,\"body_lengths_per_s\":..,\"limited_by_motors\":bool,
               \"rotation_per_period_rad\":..},..],\"best\":{same}}

  workspace    --samples N [--voxel M] [--sampling arc|tendon|grid] [--seed S] [--threads N]
               [--plot FILE.svg]  (no stdin; --robot as everywhere)
               -> {\"samples\":n,\"bounds\":{\"min\":[x,y,z],\"max\":[x,y,z]},\"volume_m3\":v,
                   \"voxels\":[{\"center\":[x,y,z],\"count\":n,\"dexterity\":d},..],\"voxel_m\":m,
                   \"sampling\":\"arc\"|\"tendon\"|\"grid\",\"seed\":s,\"direction_bins\":128}
               volume_m3 = occupied voxels x voxel_m^3; dexterity = fraction of the 128 equal-area
               cells of tip approach directions (tip z axis) seen in the voxel. --plot draws the
               x-z (y = 0) and x-y (middle height) cross-sections. Same output for every --threads.

  wrap         {\"object\":OBJECT,\"mode\":\"planar\"|\"spatial\",\"wraps\":N}   (--robot default wrap-arm)
               OBJECT = {\"kind\":\"bottle\",\"diameter\":m,\"height\":m,\"neck\":{\"diameter\":m,\"length\":m}(optional)}
                      | {\"kind\":\"box\",\"size\":[x,y,z]} | {\"kind\":\"teapot\",\"size\":[x,y,z]},
                        each with an optional \"pose\":POSE (base <- object bottom centre, z up)
               -> {\"wraps\":[{\"lift\":rad(spatial),\"stop\":\"wrapped\"|\"no_feasible_motion\"|\"step_limit\",
                    \"configurations\":n,\"final_commanded\":CONFIG,\"final_actual\":CONFIG,\"contacts\":[bool,..],
                    \"steps\":[{\"commanded\":CONFIG,\"actual\":CONFIG,\"contacts\":[..],\"sensed\":[..]},..]}],
                   \"plan_time_us\":t}
               Spatial wraps lift with the first section; use --robot wrap-arm-4 for the
               4-section arm of section 5.2.6 (wrap-arm leaves two sections to wrap).
  calibrate    --data FILE.csv [--format auto|ftdcr|generic] [--robot INITIAL | --lengths L1,L2,..
               --tendon-distance D [--marker M]] [--pulls PULLS.csv] [--fix G,..] [--free G,..]
               [--per-tendon-backlash] [--loss linear|cauchy --loss-scale M] -o CALIBRATED.json
               -> {\"train_rmse_m\":m,\"train_rmse_aligned_m\":m,\"parameters\":{NAME:value,..},
                   \"uncertainty\":{NAME:{\"sd_gauss_newton\":..,\"sd_cluster\":..},..},\"iterations\":n,
                   \"fit_time_s\":t,\"status\":\"converged\"|\"iteration_limit\"|\"no_progress\",
                   \"evaluations\":n,\"samples\":n,\"train_max_m\":m,\"fixed\":[G,..],
                   \"correlations\":[{\"a\":NAME,\"b\":NAME,\"value\":r},..],\"condition_number\":x,
                   \"per_pattern\":{PATTERN:{\"rmse_aligned_m\",\"max_aligned_m\",\"samples\"},..},
                   \"wiring\":{..} (with --pulls),\"output\":path}
               NAME = group[index] (SI: m, rad, m^2), G = base_position, base_tilt, marker, hole_angle,
               radius, bending, tendon_compliance, axial_compliance, gain, offset, backlash
               (default fixed: marker, gain). Recordings: ftdcr (servo_<id>_mm, tip_x/y/z in mm) or
               generic (timestamp, pattern_label, <name>_m actuator columns, tip_x_m, tip_y_m,
               tip_z_m, optional qw,qx,qy,qz). CALIBRATED.json is a robot description for --robot.
  calibrate eval --robot CALIBRATED.json --data FILE.csv [--predictions PRED.csv]
               -> {\"rmse_m\":m,\"rmse_aligned_m\":m,\"max_m\":m,\"samples\":n,\"per_pattern\":{..},
                   \"max_aligned_m\":m,\"mean_offset_m\":[x,y,z],\"per_family\":{..},\"predictions\":path (with --predictions)}
               PRED.csv: timestamp,pattern_label,tip_x,tip_y,tip_z (predicted, m, the data's frame)
  classify train --out MODEL [--mode planar|spatial --bottles N --boxes N --teapots N --seed S]
               writes the model (JSON), prints {\"model\":path,\"examples\":[..],..}
  classify predict --model MODEL   reads the wrap request, wraps in simulation, then
               -> {\"class\":\"bottle\"|\"box\"|\"teapot\",\"probabilities\":{\"bottle\":p,\"box\":p,\"teapot\":p},..}
  hw sim-step  --duration T [--plot FILE.svg] -> {\"target\":SECTION+theta,\"open_loop\":{P:STEP,..},
               \"closed_loop\":{P:STEP,..},\"dissertation\":{..}}  for P in s, phi, kappa, theta;
               STEP = {\"rise_time_s\":s,\"overshoot\":fraction,\"settling_time_s\":s,\"initial\":..,
               \"target\":..,\"final_value\":..,\"steady_state_error\":..} (first section of --robot)
  hw circle    --period T [--plot FILE.svg] -> {\"open_loop\":ERR,\"closed_loop\":ERR,\"dissertation\":
               {\"open_loop\":ERR,\"closed_loop\":ERR}}, ERR = {\"max_horizontal_m\",\"rms_horizontal_m\",
               \"max_vertical_m\",\"rms_vertical_m\"} (metres, Table 2.4)
  hw soak      --faults RATE --seed S --commands N [--rate HZ] -> {\"commands\":N,\"acknowledged\":a,
               \"failed_reported\":f,\"refused_before_bus\":r,\"lost\":0,\"duplicated\":0,\"safe_state\":true,
               \"safe_state_verified\":true,\"injected\":{..},\"stop\":{..},..}
  hw scan      [--device /dev/i2c-N] -> {\"bus\":..,\"modules\":[{\"address\":n,\"protocol_version\":n,
               \"tendons\":3,\"generation\":g},..],\"failed\":[[address,reason],..]}
               (by default the simulated bus, one module per section of --robot)
  scalability  [--table] -> {\"axial\":{\"modules\":n,..},\"transverse_passive\":{\"modules\":n,..},
               \"transverse_actuated\":{\"modules\":n,\"extra_payload_kg\":x,..},\"torsion\":{\"modules\":n,..},
               \"motor_torque\":{\"modules\":n,..},\"bus_addresses\":{\"modules\":n,..},
               \"interconnect_current\":{\"modules\":n,..},\"battery_minutes\":x,
               \"dissertation\":{same},\"printed_equations\":{same},\"hardware\":{..}}
               --hardware origami-gen1|origami-gen2|FILE.json chooses the module parameters
               (cc_hw::ModuleHardware); default: origami-gen1 for --robot origami-gen1,
               origami-gen2 for the other presets and for robots read from files;
               hw subcommands also take --sim FILE.json (cc_hw::SimSettings: gains, slack,
               cable stiffness, plant mismatch, noise; missing fields keep their defaults).
  sense dataset  -o FILE.csv [--seed N] [--noise X] [--load] [--test-sweep] [--module M] [--nominal]
               [--section I]: simulates section 4.2.2's spiral sweep on section I of --robot (default 0;
               the default origami-arm is three origami-gen2 modules, so the defaults reproduce the
               dissertation's sweep on origami-gen2) -> {\"file\":..,\"samples\":n,\"sweep_samples\":n,
               \"load_samples\":n,\"duration_s\":t,\"section\":i,\"module\":m}
               CSV columns: module,kind,time_s,s_m,theta_rad,phi_rad,enc1,enc2,enc3,bx_t,by_t,bz_t
  sense train  --model knn|mlp --features encoder|magnet|both --data FILE.csv -o MODEL.json
               -> {\"file\":..,\"model\":..,\"features\":..,\"samples\":n,\"training\":{..} (mlp)}
  sense eval   --model MODEL.json --data FILE.csv [--samples sweep|load|all] [--plot FILE.svg]
               -> {\"rms\":{\"s_m\":m,\"theta_rad\":rad,\"phi_rad\":rad,\"kappa_per_m\":1/m},
                   \"samples\":n,\"model\":..,\"features\":..}   (phi errors wrapped to (-pi, pi])
  magnet-field {\"magnet\":{\"diameter\":m,\"thickness\":m,\"remanence\":T},\"points\":[[x,y,z],..]}
               -> {\"field\":[[bx,by,bz],..]} in tesla; magnet centred at the origin, magnetized +z;
               exact (Derby & Olbert) unless --dipole. Points on the edge circle or side wall are refused.

  statics      {\"tensions\":[[N,..],..],\"gravity\":[x,y,z],\"tip_wrench\":{\"force\":[..],\"moment\":[..]},
                \"section_wrenches\":[{\"section\":i,\"force\":[..],\"moment\":[..]},..] (optional)}
               -> {\"model\":..,\"status\":\"converged\"|\"iteration_limit\"|\"stalled\"|\"non_finite\",\"tip\":POSE,
                   \"backbone\":[[x,y,z],..],\"config\":CONFIG,\"tendon_lengths\":[m,..],\"residual\":r,
                   \"iterations\":n,\"solve_time_us\":t,\"compliance\":[[6],..6] (cosserat),\"twist\":[rad,..] (arc)}
               --model cosserat|arc. --robot: a cc-mechanics preset (origami-gen1, origami-gen2,
               origami-arm, spring-steel-rod, tdcr-benchmark) or an ElasticRobotDescription JSON file
               [default origami-arm]. tensions: one group per section, the tendons ending there in
               robot order (N); loads in the world frame (N, N m, m/s^2), dead; wrenches at section
               ends act on the tip plates. config: the arc from each section's base through its tip
               plate; backbone: 11 points per section; compliance: tip twist (m, rad) per unit tip
               wrench (N, N m), world frame. The same command solves a passive rod (no --robot):
               {\"rod\":{\"length\":m,\"radius\":m,\"youngs_modulus\":Pa,\"poisson_ratio\":..,\"density\":kg/m3},
                \"gravity\":[x,y,z],\"point_wrenches\":[{\"s\":m,\"force\":[..],\"moment\":[..]},..],\"stations\":[s,..]}
               -> {\"model\",\"status\",\"tip\":POSE,\"stations\":[{\"s\":m,\"position\":[..],\"rotation\":[[..],..]},..],
                   \"backbone\",\"residual\",\"iterations\",\"solve_time_us\",\"compliance\"}
               (clamped at the origin, straight along +z unloaded; forces and moments in that frame).
  statics --inverse  {\"target\":{\"translation\":[..],\"rotation\":[[..]] (optional: position only)},
                \"initial_tensions\":[[N,..],..] (optional),\"gravity\",\"tip_wrench\",\"section_wrenches\" (optional)}
               -> {\"status\":\"converged\"|\"iteration_limit\"|\"infeasible\"|\"stalled\",\"model\",
                   \"tensions\":[[N,..],..],\"tip\":POSE,\"position_error\":m,\"orientation_error\":rad,
                   \"tendon_lengths\":[m,..],\"config\":CONFIG,\"iterations\":n,\"forward_solves\":n,
                   \"solve_time_us\":t}   (--model cosserat or arc; tensions >= 0; module lengths follow
               from the tensions; \"infeasible\": the target needs a tendon to push under this load,
               closest tip returned)

  A NaN, a missing field or an out-of-limits value is refused with a message naming it,
  on stderr, with exit status 1 (2 for command-line usage errors). No output number is ever
  null: a result that would not be finite is refused (exit 1) and an unset optional field is
  left out. A closed stdout or a full disk is exit 1. Files (-o, --out, --plot) are written
  whole or not at all (temporary file, then rename) and never over an input (--robot, --data,
  --model, --sim, --hardware or stdin, also through links).

LIMITS (each refusal names the option or field; why in parentheses)
  stdin, input files   one JSON document, at most 256 MiB (bounded memory for any input)
  --robot              at most 112 sections (the modules one I2C bus addresses, 0x08..0x77);
                       lengths, radii and translations at most 1000 m (no continuum robot is a
                       kilometre long; far beyond, the kinematics overflows)
  export-urdf, urdf-joints  --links-per-section 1 to 100 (chords then within 10 um of the arc)
  ik                   targets within 1000 m of the world origin
  grow                 steps, insertion_steps at most 10000 each; (steps + insertion_steps) x
                       sections^1.5 at most 5e4 for full/selective, 5e6 for heuristic (a minute
                       or two of planning: the cost per step grows as sections^1.5)
  gait                 --modules 1 to 112, --duration at most 86400 s (a day), --rate at most
                       1000 Hz, duration x rate x modules at most 1e8 samples (streamed)
  wrap, classify       wraps 1 to 100; objects at most 5 m; classify train at most 1000
                       objects per class
  hw                   sim-step --duration 0.5 to 60 s; circle --period at most 600 s; soak
                       --commands 1 to 1e6, --rate 1 to 1000 Hz, at most an hour simulated;
                       at most 1e8 simulated module steps; --sim dt 1e-5 to 0.01 s,
                       plant_radius_scale 0.5 to 2, fault_window at least 2 dt;
                       --hardware mass at most 100 kg
  sense                --noise 0 to 100; --epochs at most 10000; MLP at most 5000 weights and
                       biases; CSV cells s_m in (0, 1000] m, theta_rad in [0, 1000],
                       |phi_rad| <= 1000, fields at most 10 T, |time_s| <= 1e9 s
  magnet-field         point coordinates at most 1000 m";

/// Most sections a robot may have: 112, the modules one I2C bus can address (7-bit
/// addresses 0x08..=0x77). Every module of the robot is a bus target, so a longer robot
/// cannot be built; the limit also bounds the work of IK, wrapping and planning, whose cost
/// grows faster than linearly with the number of sections.
pub(crate) const MAX_SECTIONS: usize = cc_hw::protocol::USABLE_ADDRESSES;

/// The options every subcommand takes.
#[derive(Debug, clap::Args)]
pub(crate) struct Globals {
    /// Robot: a preset (origami-gen1, origami-gen2, origami-arm, wrap-arm, wrap-arm-4) or a
    /// TOML/JSON file, at most 112 sections (one I2C bus) [default: origami-arm; wrap-arm
    /// for wrap and classify].
    #[arg(long, global = true)]
    pub(crate) robot: Option<String>,

    /// Pretty-print JSON output.
    #[arg(long, global = true)]
    pub(crate) pretty: bool,
}

impl Globals {
    /// The `--robot`, or the preset `default` when it is absent; at most [`MAX_SECTIONS`].
    pub(crate) fn robot(&self, default: &str) -> Result<Robot> {
        let name = self.robot.as_deref().unwrap_or(default);
        let path = std::path::Path::new(name);
        let robot = if cc_kinematics::PRESET_NAMES.contains(&name) || !path.exists() {
            Robot::from_preset_or_file(name)
        } else {
            io::input_file(path, "--robot")?;
            Robot::from_preset_or_file(name)
        }
        .map_err(|e| anyhow::anyhow!("--robot {name}: {e}"))?;
        let n = robot.sections().len();
        if n > MAX_SECTIONS {
            anyhow::bail!(
                "--robot {name} has {n} sections: at most {MAX_SECTIONS} (the modules one I2C bus can address)"
            );
        }
        Ok(robot)
    }
}

/// cc-toolkit command line: continuum-robot kinematics as JSON in, JSON out.
#[derive(Debug, Parser)]
#[command(name = "cctk", version, about, after_long_help = CONTRACT)]
struct Cli {
    #[command(flatten)]
    globals: Globals,

    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the robot description as JSON.
    Robot(robot::RobotArgs),
    /// Forward kinematics of configurations read from stdin.
    Fk(fk::FkArgs),
    /// Configurations from tendon lengths read from stdin.
    Config(config::ConfigArgs),
    /// Tip Jacobians of configurations read from stdin.
    Jacobian(jacobian::JacobianArgs),
    /// Write the rigid-link URDF approximation.
    ExportUrdf(export_urdf::ExportUrdfArgs),
    /// URDF joint values of configurations read from stdin.
    UrdfJoints(urdf_joints::UrdfJointsArgs),
    /// Grow-to-shape plan for a path read from stdin.
    Grow(grow::GrowArgs),
    /// Snake-gait schedule.
    Gait(gait::GaitArgs),
    /// The OriSnake on the ground: one gait, or the parameter search (--sweep).
    Locomote(locomote::LocomoteArgs),
    /// Shape sensing: simulate datasets, train and evaluate regressors (chapter 4).
    Sense(sense::SenseArgs),
    /// Field of a cylinder magnet at points read from stdin.
    MagnetField(magnet_field::MagnetFieldArgs),
    /// Inverse kinematics of targets read from stdin.
    Ik(ik::IkArgs),
    /// Simulated module experiments, soak test and bus scan (cc-hw).
    Hw(hw::HwArgs),
    /// Scalability limits of Table 2.3 and the battery life, from the module parameters.
    Scalability(scalability::ScalabilityArgs),
    /// The sampled workspace: bounds, volume, voxel counts and dexterity (no stdin).
    Workspace(workspace::WorkspaceArgs),
    /// Calibrate a robot from recorded motion (actuator commands, measured tip), or evaluate one.
    Calibrate(calibrate::CalibrateArgs),
    /// Touch-based wraps of an object read from stdin (section 5.2).
    Wrap(wrap::WrapArgs),
    /// Equilibrium shapes under tendon tensions, gravity and wrenches (cc-mechanics).
    Statics(statics::StaticsArgs),
    /// Shape-based classification from wraps: train a model, or wrap and classify an object.
    Classify(classify::ClassifyArgs),
}

/// Runs the subcommand and prints its output: one line each.
fn dispatch(g: &Globals, command: &Command) -> Result<()> {
    match command {
        Command::Robot(a) => io::print_json(&robot::run(g, a)?, g.pretty),
        Command::Fk(a) => io::print_json_seq(fk::run(g, a)?, g.pretty),
        Command::Config(a) => io::print_json_seq(config::run(g, a)?, g.pretty),
        Command::Jacobian(a) => io::print_json_seq(jacobian::run(g, a)?, g.pretty),
        Command::ExportUrdf(a) => export_urdf::run(g, a)?.print(g.pretty),
        Command::UrdfJoints(a) => io::print_json_seq(urdf_joints::run(g, a)?, g.pretty),
        Command::Grow(a) => io::print_json(&grow::run(g, a)?, g.pretty),
        Command::Gait(a) => io::print_json_seq(gait::run(g, a)?, g.pretty),
        Command::Sense(a) => io::print_json(&sense::run(g, a)?, g.pretty),
        Command::MagnetField(a) => io::print_json(&magnet_field::run(g, a)?, g.pretty),
        Command::Ik(a) => io::print_json(&ik::run(g, a)?, g.pretty),
        Command::Hw(a) => io::print_json(&hw::run(g, a)?, g.pretty),
        Command::Scalability(a) => scalability::run(g, a)?.print(g.pretty),
        Command::Wrap(a) => io::print_json(&wrap::run(g, a)?, g.pretty),
        Command::Classify(a) => io::print_json(&classify::run(g, a)?, g.pretty),
        Command::Locomote(a) => io::print_json(&locomote::run(a)?, g.pretty),
        Command::Workspace(a) => io::print_json(&workspace::run(g, a)?, g.pretty),
        Command::Statics(a) => io::print_json(
            &statics::run(a, g.robot.as_deref(), &io::stdin_text("stdin")?)?,
            g.pretty,
        ),
        Command::Calibrate(a) => io::print_json(&calibrate::run(a, g.robot.as_deref())?, g.pretty),
    }
}

/// The error and its causes, each said once: a cause whose text the message before it
/// already contains (a library error that prints its OS error, then returns it as its
/// source) is left out.
fn report(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if text.is_empty() || out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    io::register_stdin();
    match dispatch(&cli.globals, &cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cctk: error: {}", report(&e));
            ExitCode::FAILURE
        }
    }
}
