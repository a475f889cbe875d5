//! `cctk`: the cc-toolkit command line. JSON on stdin and stdout, errors on stderr.

mod calibrate;
mod hw;
mod ik;
mod kinematics;
mod planning;
mod progress;
mod sensing;
mod wrap;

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
               --method dls|pose-error|min-curvature|min-step, --space tendon|arc, --trajectory.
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

  A NaN, a missing field or an out-of-limits value is refused with a message naming it,
  on stderr, with exit status 1 (2 for command-line usage errors).";

/// cc-toolkit command line: continuum-robot kinematics as JSON in, JSON out.
#[derive(Debug, Parser)]
#[command(name = "cctk", version, about, after_long_help = CONTRACT)]
struct Cli {
    /// Robot: a preset (origami-gen1, origami-gen2, origami-arm, wrap-arm, wrap-arm-4) or a
    /// TOML/JSON file [default: origami-arm; wrap-arm for wrap and classify].
    #[arg(long, global = true)]
    robot: Option<String>,

    /// Pretty-print JSON output.
    #[arg(long, global = true)]
    pretty: bool,

    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the robot description as JSON.
    Robot,
    /// Forward kinematics of configurations read from stdin.
    Fk,
    /// Configurations from tendon lengths read from stdin.
    Config,
    /// Tip Jacobians of configurations read from stdin.
    Jacobian {
        /// Coordinates of the columns: arc (s, kappa, phi), exponential (s, u, v), tendon (l1, l2, l3).
        #[arg(long, value_enum, default_value = "tendon")]
        wrt: kinematics::Wrt,
        /// Use the Taylor-expanded model of this degree (2 to 19) instead of the exact one.
        #[arg(long)]
        taylor: Option<u32>,
    },
    /// Write the rigid-link URDF approximation.
    ExportUrdf {
        /// Chord links per section (K >= 1); section-end frames are exact for every K.
        #[arg(long, default_value_t = 4)]
        links_per_section: usize,
        /// Output file; the URDF goes to stdout when absent.
        #[arg(short, long)]
        output: Option<std::path::PathBuf>,
    },
    /// URDF joint values of configurations read from stdin.
    UrdfJoints {
        /// Chord links per section, as for export-urdf.
        #[arg(long, default_value_t = 4)]
        links_per_section: usize,
    },
    /// Grow-to-shape plan for a path read from stdin.
    Grow {
        /// Planner.
        #[arg(long, value_enum, default_value = "full")]
        method: planning::GrowMethod,
    },
    /// Snake-gait schedule.
    Gait {
        /// Gait.
        #[arg(long, value_enum)]
        kind: planning::Gait,
        /// Number of modules.
        #[arg(long, default_value_t = 4)]
        modules: usize,
        /// Duration, s.
        #[arg(long, default_value_t = 4.0)]
        duration: f64,
        /// Samples per second.
        #[arg(long, default_value_t = 20.0)]
        rate: f64,
    },
    /// Shape sensing: simulate datasets, train and evaluate regressors (chapter 4).
    Sense {
        /// What to do.
        #[command(subcommand)]
        command: sensing::SenseCommand,
    },
    /// Field of a cylinder magnet at points read from stdin.
    MagnetField {
        /// Point-dipole approximation instead of the exact field.
        #[arg(long)]
        dipole: bool,
    },
    /// Inverse kinematics of targets read from stdin.
    Ik {
        /// Solver.
        #[arg(long, value_enum, default_value = "dls")]
        method: ik::IkMethod,
        /// Iteration space.
        #[arg(long, value_enum, default_value = "tendon")]
        space: ik::IkSpace,
        /// Solve the targets as a trajectory, each warm-started from the previous solution
        /// (otherwise each from `initial`, by default every section straight at mid length).
        #[arg(long)]
        trajectory: bool,
    },
    /// Simulated module experiments, soak test and bus scan (cc-hw).
    Hw {
        /// Module hardware: origami-gen1, origami-gen2 or a JSON file of cc_hw::ModuleHardware
        /// [default: the --robot preset's; origami-gen2 for a robot read from a file].
        #[arg(long, global = true)]
        hardware: Option<String>,
        /// Simulation settings (JSON of cc_hw::SimSettings); default: cc_hw::SimSettings::default().
        #[arg(long, global = true)]
        sim: Option<std::path::PathBuf>,
        #[command(subcommand)]
        command: hw::HwCommand,
    },
    /// Scalability limits of Table 2.3 and the battery life, from the module parameters.
    Scalability {
        /// Print a readable table instead of JSON.
        #[arg(long)]
        table: bool,
        /// Module hardware: origami-gen1, origami-gen2 or a JSON file of cc_hw::ModuleHardware
        /// [default: the --robot preset's; origami-gen2 for a robot read from a file].
        #[arg(long)]
        hardware: Option<String>,
    },
    /// Touch-based wraps of an object read from stdin (section 5.2).
    Wrap {
        #[command(flatten)]
        options: wrap::WrapOptions,
        /// Also write an SVG of the wraps (top view of the base x-z plane).
        #[arg(long)]
        plot: Option<std::path::PathBuf>,
    },
    /// Calibrate a robot from recorded motion (actuator commands, measured tip), or evaluate one.
    Calibrate(calibrate::CalibrateArgs),
    /// Shape-based classification from wraps: train a model, or wrap and classify an object.
    Classify {
        #[command(subcommand)]
        action: ClassifyAction,
    },
}

#[derive(Debug, Subcommand)]
enum ClassifyAction {
    /// Simulate wraps of random bottles, boxes and teapots and train a linear SVM on them.
    Train(wrap::TrainOptions),
    /// Wrap the object read from stdin in simulation and classify it.
    Predict {
        /// Model written by `classify train`.
        #[arg(long)]
        model: std::path::PathBuf,
        #[command(flatten)]
        options: wrap::WrapOptions,
    },
}

fn dispatch(cli: &Cli) -> anyhow::Result<()> {
    use anyhow::Context;
    let robot_or = |default: &str| {
        cc_kinematics::Robot::from_preset_or_file(cli.robot.as_deref().unwrap_or(default))
            .context("--robot")
    };
    match &cli.command {
        Command::Wrap { options, plot } => wrap::wrap(
            &robot_or(wrap::DEFAULT_ROBOT)?,
            options,
            plot.as_deref(),
            cli.pretty,
        ),
        Command::Classify {
            action: ClassifyAction::Train(o),
        } => wrap::train(&robot_or(wrap::DEFAULT_ROBOT)?, o, cli.pretty),
        Command::Classify {
            action: ClassifyAction::Predict { model, options },
        } => {
            let robot = match &cli.robot {
                Some(_) => Some(robot_or(wrap::DEFAULT_ROBOT)?),
                None => None,
            };
            wrap::predict(robot.as_ref(), model, options, cli.pretty)
        }
        Command::Calibrate(args) => {
            kinematics::write(&calibrate::run(args, cli.robot.as_deref())?, cli.pretty)
        }
        // The module hardware defaults from the --robot preset, so these read --robot here.
        Command::Hw { .. } | Command::Scalability { .. } => hw::dispatch(cli),
        _ => kinematics::run(cli),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cctk: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
