//! Snake locomotion (section 5.1): the parameter searches of Figs. 5.2 and 5.3 on the
//! simulated OriSnake.
//!
//! The body, the friction model, the motors and the quasi-static simulation are
//! `cc_planning`'s ([`cc_planning::locomotion`]). This module holds the dissertation's numbers
//! ([`SERPENTINE_BEST`], [`SIDEWINDING_BEST`]), the grids of the searches and the choices the
//! dissertation leaves open: the bending rate `γ` of the serpentine gait ([`GAMMA`], why in its
//! docs), the step rate and duration of a run, and the variants that test the dissertation's
//! explanations (wheels with less anisotropy, a fabrication twist of the modules).
//!
//! Rerun: `cargo run --release --example reproduce -- locomotion`.

use super::report::{Options, Result, Section, ensure};
use crate::plot;
use crate::plot::locomotion::{PathPanel, SnapshotPanel, aligned_com_path};
use cc_kinematics::Real;
use cc_planning::GaitParams;
use cc_planning::locomotion::{
    FrictionParams, Locomotion, LocomotionSettings, SnakeBody, simulate,
};

/// The command that reruns these studies.
pub const COMMAND: &str = "cargo run --release --example reproduce -- locomotion";

/// A best gait the dissertation reports: `β` (rad), `α` or `ω` (rad, rad/s) and speed (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reported {
    /// Maximum bending angle `β`, rad.
    pub beta: Real,
    /// Offset `α` (serpentine, rad) or bending-plane rate `ω` (sidewinding, rad/s).
    pub parameter: Real,
    /// Speed of the centre of mass, m/s.
    pub speed: Real,
}

/// Fig. 5.2: the best serpentine gait, `β = 45°`, `α = 50°`, 40.5 mm/s (0.1 body lengths/s).
pub const SERPENTINE_BEST: Reported = Reported {
    beta: 45.0 * std::f64::consts::PI / 180.0,
    parameter: 50.0 * std::f64::consts::PI / 180.0,
    speed: 0.0405,
};

/// Fig. 5.3: the best sidewinding gait, `β = 45°`, `ω = 276°/s`, 35 mm/s (0.09 body lengths/s).
pub const SIDEWINDING_BEST: Reported = Reported {
    beta: 45.0 * std::f64::consts::PI / 180.0,
    parameter: 276.0 * std::f64::consts::PI / 180.0,
    speed: 0.035,
};

/// The serpentine bending rate `γ` taken here, rad/s: 90°/s (a 4 s period).
///
/// The dissertation does not give `γ`. The serpentine gait asks a tendon for up to
/// `r β γ` (tendons `r = 4 cm` off the axis); Table 2.1's motors on their 7 mm spools reel at
/// most 0.0793 m/s, so at `β = 60°`, the largest bend of the search, they follow the schedule
/// up to `γ ≈ 108°/s`. 90°/s is the round rate below that: every run of the search follows
/// its schedule exactly, so the search measures the gait and not the motors (a study claim).
/// The speeds scale about linearly with `γ` in the quasi-static model (no inertia, a
/// rate-independent friction law), so the choice sets the speeds' scale but not where the
/// optimum over `α` lies.
pub const GAMMA: Real = 90.0 * std::f64::consts::PI / 180.0;

/// Simulated time of every run, s (three serpentine periods).
pub const DURATION: Real = 12.0;

/// Steps per second of the searches, Hz (a test checks that 100 Hz changes the best
/// serpentine speed by less than 1 %; the sidewinding section measures its gait at
/// [`SIDE_RATES_HZ`] and checks them against the midpoint rule's `(ω Δt)²`).
pub const RATE_HZ: Real = 50.0;

/// Step rates at which the sidewinding section measures the dissertation's gait, Hz.
pub const SIDE_RATES_HZ: [Real; 4] = [25.0, 50.0, 100.0, 200.0];

/// Offsets `α` of the serpentine search at `β = 45°`, degrees (Fig. 5.2b–d: 5° steps).
pub const ALPHAS_FINE_DEG: [Real; 17] = [
    10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0,
    90.0,
];

/// Offsets `α` of the serpentine search at `β = 60°` and of the variants, degrees.
pub const ALPHAS_DEG: [Real; 9] = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0];

/// Bends `β` of the sidewinding search, degrees.
pub const SIDE_BETAS_DEG: [Real; 3] = [30.0, 45.0, 60.0];

/// Bending-plane rates `ω` of the sidewinding search, degrees per second (the dissertation's
/// 276°/s and multiples of a third of it).
pub const SIDE_OMEGAS_DEG: [Real; 4] = [92.0, 184.0, 276.0, 368.0];

/// Wheels with less anisotropy than [`FrictionParams::default`]'s 10:1, for the sensitivity
/// variant: rolling 0.1, lateral 0.3 (3:1, as worn or loosely mounted passive wheels).
pub const LOW_ANISOTROPY: FrictionParams = FrictionParams {
    wheel_rolling: 0.1,
    wheel_lateral: 0.3,
    shell: 0.3,
};

/// The fabrication twist of the twist variant, rad (2° per module).
pub const TWIST: Real = 2.0 * std::f64::consts::PI / 180.0;

/// One run of a search.
#[derive(Clone, Debug)]
pub struct GaitRun {
    /// The gait.
    pub gait: GaitParams,
    /// The run.
    pub run: Locomotion,
}

fn settings() -> LocomotionSettings {
    LocomotionSettings {
        duration: DURATION,
        rate_hz: RATE_HZ,
        snapshot_interval: 1.0,
        ..LocomotionSettings::default()
    }
}

/// The serpentine gait of the search at `β`, `α` (degrees) and [`GAMMA`].
pub fn serpentine(beta_deg: Real, alpha_deg: Real) -> GaitParams {
    GaitParams {
        bend: beta_deg.to_radians(),
        offset: alpha_deg.to_radians(),
        rate: GAMMA,
        ..GaitParams::serpentine()
    }
}

/// The sidewinding gait of the search at `β` (degrees) and `ω` (degrees per second).
pub fn sidewinding(beta_deg: Real, omega_deg: Real) -> GaitParams {
    GaitParams {
        bend: beta_deg.to_radians(),
        rate: omega_deg.to_radians(),
        ..GaitParams::sidewinding()
    }
}

fn runs(body: &SnakeBody, gaits: impl IntoIterator<Item = GaitParams>) -> Result<Vec<GaitRun>> {
    let s = settings();
    gaits
        .into_iter()
        .map(|gait| {
            Ok(GaitRun {
                gait,
                run: simulate(body, &gait, &s)?,
            })
        })
        .collect()
}

/// The fastest run of a list.
pub fn fastest(runs: &[GaitRun]) -> Option<&GaitRun> {
    runs.iter()
        .max_by(|a, b| a.run.speed.total_cmp(&b.run.speed))
}

/// The run at offset `alpha_deg` (degrees) of a serpentine list.
pub fn at_alpha(runs: &[GaitRun], alpha_deg: Real) -> Option<&GaitRun> {
    runs.iter()
        .find(|r| (r.gait.offset.to_degrees() - alpha_deg).abs() < 1e-9)
}

/// Mean number of loaded contacts over a run.
pub fn mean_contacts(run: &Locomotion) -> Real {
    run.samples.iter().map(|s| s.contacts as Real).sum::<Real>() / run.samples.len().max(1) as Real
}

/// An angle in degrees with two decimals, without a sign on a rounded zero.
fn degrees2(rad: Real) -> String {
    let d = rad.to_degrees();
    if d.abs() < 0.005 {
        "0.00".to_owned()
    } else {
        format!("{d:.2}")
    }
}

fn mm_s(v: Real) -> String {
    format!("{:.1}", v * 1e3)
}

/// Fig. 5.2: the serpentine search over `α` at `β = 60°` and `45°`, and two variants at
/// `β = 45°` that test the dissertation's explanations.
#[derive(Clone, Debug)]
pub struct SerpentineSearch {
    /// `β = 60°`, [`ALPHAS_DEG`].
    pub beta60: Vec<GaitRun>,
    /// `β = 45°`, [`ALPHAS_FINE_DEG`].
    pub beta45: Vec<GaitRun>,
    /// `β = 45°`, [`ALPHAS_DEG`], wheels [`LOW_ANISOTROPY`].
    pub low_anisotropy: Vec<GaitRun>,
    /// `β = 45°`, [`ALPHAS_DEG`], every module twisted by [`TWIST`].
    pub twisted: Vec<GaitRun>,
}

impl SerpentineSearch {
    /// Runs the search ([`DURATION`] s at [`RATE_HZ`] per run).
    ///
    /// # Errors
    /// A run is refused (a bug: every parameter is valid).
    pub fn run() -> Result<Self> {
        let body = SnakeBody::orisnake();
        let low = SnakeBody {
            friction: LOW_ANISOTROPY,
            ..SnakeBody::orisnake()
        };
        let twisted = SnakeBody {
            module_twist: TWIST,
            ..SnakeBody::orisnake()
        };
        Ok(Self {
            beta60: runs(&body, ALPHAS_DEG.map(|a| serpentine(60.0, a)))?,
            beta45: runs(&body, ALPHAS_FINE_DEG.map(|a| serpentine(45.0, a)))?,
            low_anisotropy: runs(&low, ALPHAS_DEG.map(|a| serpentine(45.0, a)))?,
            twisted: runs(&twisted, ALPHAS_DEG.map(|a| serpentine(45.0, a)))?,
        })
    }

    fn all(&self) -> impl Iterator<Item = &GaitRun> {
        self.beta60
            .iter()
            .chain(&self.beta45)
            .chain(&self.low_anisotropy)
            .chain(&self.twisted)
    }

    /// Checks the claims, renders the section and draws the pictures.
    ///
    /// # Errors
    /// A claim does not hold, or a picture cannot be written.
    #[allow(clippy::too_many_lines)]
    pub fn section(&self, opts: &Options) -> Result<Section> {
        let name = |r: &GaitRun| {
            format!(
                "β = {:.0}°, α = {:.0}°",
                r.gait.bend.to_degrees(),
                r.gait.offset.to_degrees()
            )
        };
        for r in self.all() {
            ensure(!r.run.follow.limited_by_motors, || {
                format!("{}: the motors could not follow γ = 90°/s", name(r))
            })?;
            ensure(
                r.run.failed_steps == 0 && r.run.unsettled_steps == 0,
                || {
                    format!(
                        "{}: {} failed and {} unsettled steps",
                        name(r),
                        r.run.failed_steps,
                        r.run.unsettled_steps
                    )
                },
            )?;
        }
        let missing = || "a grid point is missing".to_owned();
        let best45 = fastest(&self.beta45).ok_or_else(missing)?;
        let best60 = fastest(&self.beta60).ok_or_else(missing)?;
        let best_low = fastest(&self.low_anisotropy).ok_or_else(missing)?;
        let best_twisted = fastest(&self.twisted).ok_or_else(missing)?;
        // Claims: β = 45° beats β = 60° at every α of the coarse grid (as the dissertation
        // found); with the default wheels the speed falls with α from 20° on; with 3:1 wheels
        // the optimum is inside the range, within a factor of 1.5 of the dissertation's
        // speed; the twist turns the body and costs speed at α = 50°.
        for r60 in &self.beta60 {
            let a = r60.gait.offset.to_degrees();
            let r45 = at_alpha(&self.beta45, a).ok_or_else(missing)?;
            ensure(r45.run.speed > r60.run.speed, || {
                format!("α = {a}°: β = 45° is not faster than β = 60°")
            })?;
        }
        let tail: Vec<&GaitRun> = self
            .beta45
            .iter()
            .filter(|r| r.gait.offset.to_degrees() >= 20.0 - 1e-9)
            .collect();
        ensure(
            tail.windows(2).all(|w| w[1].run.speed < w[0].run.speed),
            || "β = 45°, default wheels: the speed does not fall with α from 20° on".to_owned(),
        )?;
        let low_alpha = best_low.gait.offset.to_degrees();
        ensure((25.0..=65.0).contains(&low_alpha), || {
            format!("3:1 wheels: the optimum α = {low_alpha}° is not inside the range")
        })?;
        ensure(
            best_low.run.speed < 1.5 * SERPENTINE_BEST.speed
                && best_low.run.speed > SERPENTINE_BEST.speed / 1.5,
            || format!("3:1 wheels: best speed {} m/s", best_low.run.speed),
        )?;
        let straight50 = at_alpha(&self.beta45, 50.0).ok_or_else(missing)?;
        let twisted50 = at_alpha(&self.twisted, 50.0).ok_or_else(missing)?;
        ensure(twisted50.run.speed < straight50.run.speed, || {
            "the twist does not slow the gait at α = 50°".to_owned()
        })?;
        ensure(twisted50.run.rotation_per_period.abs() > 1e-3, || {
            "the twisted body does not turn".to_owned()
        })?;
        let (straight_contacts, twisted_contacts) = (
            mean_contacts(&straight50.run),
            mean_contacts(&twisted50.run),
        );
        ensure(twisted_contacts < straight_contacts, || {
            format!(
                "the twisted body rests on {twisted_contacts} contacts on average, the straight \
                 one on {straight_contacts}"
            )
        })?;

        let body = SnakeBody::orisnake();
        let mut s = Section::new("Serpentine parameter search (Fig. 5.2)", COMMAND);
        s.line(format!(
            "The simulated OriSnake (four modules at 8 cm with 1 cm rigid bases and a 4 cm head \
             board, {:.2} m, {:.0} g; wheels rolling {} / lateral {}, shell {}) on the ground, \
             quasi-static, {DURATION:.0} s per run at {RATE_HZ:.0} Hz, speed of the centre of \
             mass over the whole periods of the run. The dissertation does not give the bending \
             rate γ; γ = {:.0}°/s is taken: the fastest round rate at which Table 2.1's motors \
             (0.0793 m/s of tendon) follow every schedule of the search, β = 60° included \
             (they would up to about 108°/s), so that the search measures the gait, not the \
             motors. In the quasi-static model the speeds scale with γ; where the optimum lies \
             does not depend on it.",
            body.length(),
            body.mass() * 1e3,
            body.friction.wheel_rolling,
            body.friction.wheel_lateral,
            body.friction.shell,
            GAMMA.to_degrees()
        ));
        let rows: Vec<Vec<String>> = ALPHAS_FINE_DEG
            .iter()
            .map(|&a| {
                let cell = |runs: &[GaitRun]| {
                    at_alpha(runs, a).map_or(String::new(), |r| mm_s(r.run.speed))
                };
                vec![
                    format!("{a:.0}°"),
                    cell(&self.beta60),
                    cell(&self.beta45),
                    cell(&self.low_anisotropy),
                    cell(&self.twisted),
                ]
            })
            .collect();
        s.table(
            &[
                "α",
                "β = 60° [mm/s]",
                "β = 45° [mm/s]",
                "β = 45°, 3:1 wheels [mm/s]",
                "β = 45°, 2° twist [mm/s]",
            ],
            &rows,
        );
        let best_row = |label: &str, r: &GaitRun| {
            vec![
                label.to_owned(),
                format!("{:.0}°", r.gait.bend.to_degrees()),
                format!("{:.0}°", r.gait.offset.to_degrees()),
                mm_s(r.run.speed),
                format!("{:.3}", r.run.body_lengths_per_s),
                format!("{}°", degrees2(r.run.rotation_per_period)),
            ]
        };
        s.table(
            &[
                "",
                "β",
                "best α",
                "speed [mm/s]",
                "body lengths/s",
                "turn per period",
            ],
            &[
                vec![
                    "dissertation".into(),
                    format!("{:.0}°", SERPENTINE_BEST.beta.to_degrees()),
                    format!("{:.0}°", SERPENTINE_BEST.parameter.to_degrees()),
                    mm_s(SERPENTINE_BEST.speed),
                    "0.1".into(),
                    String::new(),
                ],
                best_row("simulated, β = 45°", best45),
                best_row("simulated, β = 60°", best60),
                best_row("β = 45°, 3:1 wheels", best_low),
                best_row("β = 45°, 2° twist", best_twisted),
            ],
        );
        s.line(format!(
            "Where it agrees: β = 45° is faster than β = 60° at every α, as the dissertation \
             found. Where it does not: with the default 10:1 wheels, every one touching the \
             ground, the body follows its own track closely and the speed is close to the wave's \
             (γ times the module pitch over α), so it is fastest at a small offset \
             (α = {:.0}°) and falls with α from 20° on; at α = 50° it is {} mm/s, {:.1} times \
             the dissertation's {} mm/s. \
             With wheels that slip more (3:1) the dissertation's picture appears: an optimum \
             inside the range, at α = {:.0}° with {} mm/s (small offsets make a standing wave \
             that goes nowhere, large ones a short wave), close to its α = 50° and 40.5 mm/s. \
             The dissertation blames fabrication twists, held by the modules' torsional \
             stiffness, for wheels that did not touch the ground: twisting every module by 2° \
             tilts the axles: at α = 50° the body rests on {:.1} loaded contacts on average \
             instead of {:.1}, turns by {:.2}° per period and slows to {} mm/s. Friction coefficients and the real wheels' slip are \
             not measured in the dissertation; the 3:1 variant shows that they, more than γ, \
             decide where the optimum lies.",
            best45.gait.offset.to_degrees(),
            mm_s(straight50.run.speed),
            straight50.run.speed / SERPENTINE_BEST.speed,
            mm_s(SERPENTINE_BEST.speed),
            low_alpha,
            mm_s(best_low.run.speed),
            twisted_contacts,
            straight_contacts,
            twisted50.run.rotation_per_period.to_degrees(),
            mm_s(twisted50.run.speed),
        ));
        let paths = "locomotion_serpentine_paths.svg";
        if let Some(path) = opts.plot_path(paths)? {
            let panel = |title: &str, runs: &[GaitRun]| PathPanel {
                title: title.to_owned(),
                paths: ALPHAS_DEG
                    .iter()
                    .filter_map(|&a| at_alpha(runs, a))
                    .map(|r| {
                        (
                            format!("α = {:.0}°", r.gait.offset.to_degrees()),
                            aligned_com_path(&r.run),
                        )
                    })
                    .collect(),
            };
            plot::locomotion::com_paths_svg(
                &path,
                (1100, 800),
                2,
                &[
                    panel(
                        "(a) β = 60°: centre of mass, coloured by time",
                        &self.beta60,
                    ),
                    panel("(b) β = 45°", &self.beta45),
                ],
                0.02,
                DURATION,
            )?;
        }
        s.plot(paths);
        let speed = "locomotion_serpentine_speed.svg";
        if let Some(path) = opts.plot_path(speed)? {
            let series = |label: &str, runs: &[GaitRun]| {
                (
                    label.to_owned(),
                    runs.iter()
                        .map(|r| (r.gait.offset.to_degrees(), r.run.speed * 1e3))
                        .collect(),
                )
            };
            plot::line_panels(
                &path,
                (700, 420),
                1,
                &[plot::Panel {
                    title: format!("Serpentine speed over α, γ = {:.0}°/s", GAMMA.to_degrees()),
                    x_label: "offset α [deg]".into(),
                    y_label: "speed [mm/s]".into(),
                    series: vec![
                        series("β = 45°", &self.beta45),
                        series("β = 60°", &self.beta60),
                        series("β = 45°, 3:1 wheels", &self.low_anisotropy),
                        series("β = 45°, 2° twist", &self.twisted),
                        (
                            "dissertation, β = 45°, α = 50°".into(),
                            vec![(45.0, 40.5), (50.0, 40.5), (55.0, 40.5)],
                        ),
                    ],
                }],
            )?;
        }
        s.plot(speed);
        Ok(s)
    }
}

/// Fig. 5.3: the sidewinding search over `β` and `ω`.
#[derive(Clone, Debug)]
pub struct SidewindingSearch {
    /// [`SIDE_BETAS_DEG`] × [`SIDE_OMEGAS_DEG`], `β` first.
    pub runs: Vec<GaitRun>,
    /// `β = 45°`, `ω = 276°/s` at each of [`SIDE_RATES_HZ`]: (rate, run).
    pub rates: Vec<(Real, Locomotion)>,
}

impl SidewindingSearch {
    /// Runs the search ([`DURATION`] s at [`RATE_HZ`] per run).
    ///
    /// # Errors
    /// A run is refused (a bug: every parameter is valid).
    pub fn run() -> Result<Self> {
        let gaits = SIDE_BETAS_DEG
            .iter()
            .flat_map(|&b| SIDE_OMEGAS_DEG.iter().map(move |&w| sidewinding(b, w)));
        let reported = sidewinding(45.0, 276.0);
        let rates = SIDE_RATES_HZ
            .iter()
            .map(|&rate_hz| {
                let s = LocomotionSettings {
                    rate_hz,
                    snapshot_interval: 0.0,
                    ..settings()
                };
                Ok((rate_hz, simulate(&SnakeBody::orisnake(), &reported, &s)?))
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            runs: runs(&SnakeBody::orisnake(), gaits)?,
            rates,
        })
    }

    /// The run at `β`, `ω` (degrees, degrees per second).
    pub fn at(&self, beta_deg: Real, omega_deg: Real) -> Option<&GaitRun> {
        self.runs.iter().find(|r| {
            (r.gait.bend.to_degrees() - beta_deg).abs() < 1e-9
                && (r.gait.rate.to_degrees() - omega_deg).abs() < 1e-9
        })
    }

    /// Checks the claims, renders the section and draws the pictures.
    ///
    /// # Errors
    /// A claim does not hold, or a picture cannot be written.
    #[allow(clippy::too_many_lines)]
    pub fn section(&self, opts: &Options) -> Result<Section> {
        let missing = || "a grid point is missing".to_owned();
        for r in &self.runs {
            ensure(r.run.failed_steps == 0, || {
                format!(
                    "β = {:.0}°, ω = {:.0}°/s: {} failed steps",
                    r.gait.bend.to_degrees(),
                    r.gait.rate.to_degrees(),
                    r.run.failed_steps
                )
            })?;
        }
        let reported = self.at(45.0, 276.0).ok_or_else(missing)?;
        let best = fastest(&self.runs).ok_or_else(missing)?;
        let v_max = LocomotionSettings::default().motors.tendon_speed_max;
        // Claims: the dissertation's best gait asks more tendon speed than the motors have;
        // at β = 30° and 45° the speed grows with ω while the motors keep up better and falls
        // past 276°/s, where they shrink the bend most.
        ensure(
            reported.run.follow.limited_by_motors
                && reported.run.follow.required_tendon_speed > v_max,
            || "β = 45°, ω = 276°/s: the motors follow the schedule".to_owned(),
        )?;
        for b in [30.0, 45.0] {
            let v: Vec<Real> = SIDE_OMEGAS_DEG
                .iter()
                .map(|&w| self.at(b, w).map(|r| r.run.speed))
                .collect::<Option<_>>()
                .ok_or_else(missing)?;
            ensure(v[0] < v[1] && v[1] < v[2] && v[3] < v[2], || {
                format!("β = {b}°: speeds over ω {v:?} do not peak at 276°/s")
            })?;
        }
        let mut s = Section::new("Sidewinding parameter search (Fig. 5.3)", COMMAND);
        s.line(format!(
            "The same body and friction, α = 90°, {DURATION:.0} s per run at {RATE_HZ:.0} Hz. \
             Contacts come from the 3D shape: the body rests on the points of its wheels and \
             shell that touch the ground plane (tipping to a stable support), the lifted parts \
             carry nothing. `*`: the motors could not follow the schedule (a rotating bend asks \
             a tendon for about r β ω; the motors reel at most {:.4} m/s).",
            v_max
        ));
        let rows: Vec<Vec<String>> = SIDE_BETAS_DEG
            .iter()
            .map(|&b| {
                let mut row = vec![format!("{b:.0}°")];
                for &w in &SIDE_OMEGAS_DEG {
                    row.push(self.at(b, w).map_or(String::new(), |r| {
                        format!(
                            "{}{}",
                            mm_s(r.run.speed),
                            if r.run.follow.limited_by_motors {
                                "*"
                            } else {
                                ""
                            }
                        )
                    }));
                }
                row
            })
            .collect();
        let header: Vec<String> = std::iter::once("β \\ ω".to_owned())
            .chain(SIDE_OMEGAS_DEG.iter().map(|w| format!("{w:.0}°/s [mm/s]")))
            .collect();
        s.table(&header, &rows);
        s.table(
            &["", "β", "ω", "speed [mm/s]", "body lengths/s"],
            &[
                vec![
                    "dissertation".into(),
                    format!("{:.0}°", SIDEWINDING_BEST.beta.to_degrees()),
                    format!("{:.0}°/s", SIDEWINDING_BEST.parameter.to_degrees()),
                    mm_s(SIDEWINDING_BEST.speed),
                    "0.09".into(),
                ],
                vec![
                    "simulated, same gait".into(),
                    "45°".into(),
                    "276°/s".into(),
                    mm_s(reported.run.speed),
                    format!("{:.3}", reported.run.body_lengths_per_s),
                ],
                vec![
                    "simulated, best of the grid".into(),
                    format!("{:.0}°", best.gait.bend.to_degrees()),
                    format!("{:.0}°/s", best.gait.rate.to_degrees()),
                    mm_s(best.run.speed),
                    format!("{:.3}", best.run.body_lengths_per_s),
                ],
            ],
        );
        // Claim: the step rate does not move the speed beyond the midpoint rule's (ω Δt)²
        // between neighbouring rates from 50 Hz on (module docs of cc_planning::locomotion,
        // «Step rate»).
        let omega = SIDEWINDING_BEST.parameter;
        for w in self.rates.windows(2).filter(|w| w[0].0 >= RATE_HZ) {
            let ((r0, a), (r1, b)) = (&w[0], &w[1]);
            let bound = (omega / r0).powi(2);
            ensure((a.speed - b.speed).abs() <= bound * b.speed, || {
                format!(
                    "β = 45°, ω = 276°/s: {} mm/s at {r0} Hz against {} mm/s at {r1} Hz",
                    mm_s(a.speed),
                    mm_s(b.speed)
                )
            })?;
        }
        s.line(
            "The step rate: the dissertation's gait at several rates (steps that tip are redone \
             in 5 ms parts and the motors are stepped in 1 ms parts whatever the rate, so the \
             rates differ only in the steps without events, a midpoint rule of relative error \
             (ω Δt)²).",
        );
        let rate_rows: Vec<Vec<String>> = self
            .rates
            .iter()
            .map(|(r, run)| {
                vec![
                    format!("{r:.0} Hz"),
                    mm_s(run.speed),
                    format!("{}°", degrees2(run.rotation_per_period)),
                    format!("{:.2} %", 100.0 * (omega / r).powi(2)),
                ]
            })
            .collect();
        s.table(
            &["step rate", "speed [mm/s]", "turn per period", "(ω Δt)²"],
            &rate_rows,
        );
        s.line(format!(
            "Where it agrees: at β = 30° and 45° the speed peaks at the dissertation's \
             ω = 276°/s. The reason is the motors: the schedule at β = 45°, ω = 276°/s asks a \
             tendon for {:.3} m/s, {:.1} times what Table 2.1's motors reel, so the modules \
             follow a smaller bend that turns at the commanded rate; faster ω shrinks the bend \
             further and the speed falls. The dissertation's best gait was therefore \
             motor-limited too, which it suggests in its discussion (the gear motors are slow). \
             Where it does not: the simulated speed is {} mm/s against 35 mm/s. The model's \
             body rolls on a rigid 12-sided shell and ideal wheels with no torsion and no \
             slip beyond Coulomb friction; the real one, light and torsionally stiff, lost \
             ground contact (the dissertation's discussion), and its friction was not measured. \
             At β = 60° the speed collapses ({} mm/s at 276°/s); this model's account of that \
             case has not been analysed further.",
            reported.run.follow.required_tendon_speed,
            reported.run.follow.required_tendon_speed / v_max,
            mm_s(reported.run.speed),
            mm_s(self.at(60.0, 276.0).ok_or_else(missing)?.run.speed),
        ));
        let speed = "locomotion_sidewinding_speed.svg";
        if let Some(path) = opts.plot_path(speed)? {
            let series = SIDE_BETAS_DEG
                .iter()
                .map(|&b| {
                    (
                        format!("β = {b:.0}°"),
                        SIDE_OMEGAS_DEG
                            .iter()
                            .filter_map(|&w| self.at(b, w))
                            .map(|r| (r.gait.rate.to_degrees(), r.run.speed * 1e3))
                            .collect(),
                    )
                })
                .chain(std::iter::once((
                    "dissertation, β = 45°".into(),
                    vec![(266.0, 35.0), (276.0, 35.0), (286.0, 35.0)],
                )))
                .collect();
            plot::line_panels(
                &path,
                (700, 420),
                1,
                &[plot::Panel {
                    title: "Sidewinding speed over ω".into(),
                    x_label: "ω [deg/s]".into(),
                    y_label: "speed [mm/s]".into(),
                    series,
                }],
            )?;
        }
        s.plot(speed);
        let paths = "locomotion_sidewinding_paths.svg";
        if let Some(path) = opts.plot_path(paths)? {
            let panels: Vec<PathPanel> = SIDE_BETAS_DEG
                .iter()
                .map(|&b| PathPanel {
                    title: format!("β = {b:.0}°: centre of mass, coloured by time"),
                    paths: SIDE_OMEGAS_DEG
                        .iter()
                        .filter_map(|&w| self.at(b, w))
                        .map(|r| {
                            (
                                format!("ω = {:.0}°/s", r.gait.rate.to_degrees()),
                                aligned_com_path(&r.run),
                            )
                        })
                        .collect(),
                })
                .collect();
            plot::locomotion::com_paths_svg(&path, (1500, 500), 3, &panels, 0.02, DURATION)?;
        }
        s.plot(paths);
        Ok(s)
    }
}

/// Body snapshots of the dissertation's two best gaits (Figs. 5.2e and 5.3b).
fn snapshots(opts: &Options, serp: &SerpentineSearch, side: &SidewindingSearch) -> Result<Section> {
    let missing = || "a grid point is missing".to_owned();
    let a = at_alpha(&serp.beta45, 50.0).ok_or_else(missing)?;
    let b = side.at(45.0, 276.0).ok_or_else(missing)?;
    let mut s = Section::new("Snake gaits seen from above (Figs. 5.2e, 5.3b)", COMMAND);
    s.line(format!(
        "The body once a second, coloured by time, loaded contacts as dots: serpentine at \
         β = 45°, α = 50° ({} snapshots) and sidewinding at β = 45°, ω = 276°/s ({}).",
        a.run.snapshots.len(),
        b.run.snapshots.len()
    ));
    let name = "locomotion_snapshots.svg";
    if let Some(path) = opts.plot_path(name)? {
        plot::locomotion::snapshots_svg(
            &path,
            (1200, 500),
            2,
            &[
                SnapshotPanel {
                    title: "serpentine, β = 45°, α = 50°".into(),
                    snapshots: a.run.snapshots.clone(),
                },
                SnapshotPanel {
                    title: "sidewinding, β = 45°, ω = 276°/s".into(),
                    snapshots: b.run.snapshots.clone(),
                },
            ],
        )?;
    }
    s.plot(name);
    Ok(s)
}

/// Every study of this area.
///
/// # Errors
/// The first study that failed.
pub fn sections(opts: &Options) -> Result<Vec<Section>> {
    let serp = SerpentineSearch::run()?;
    let side = SidewindingSearch::run()?;
    Ok(vec![
        serp.section(opts)?,
        side.section(opts)?,
        snapshots(opts, &serp, &side)?,
    ])
}
