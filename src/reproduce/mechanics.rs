//! Statics under load (`cc-mechanics`): the Cosserat model against SoRoSim's 500 equilibria
//! of a spring-steel rod and against closed forms; where the constant-curvature (reduced)
//! model departs from it; and solve times beside tdcr-modeling's.
//!
//! Not a dissertation result (the dissertation has no mechanics model); the area records the
//! validation the crate docs quote, so that the figures there are produced, not typed.

use cc_kinematics::nalgebra::Rotation3;
use cc_kinematics::{ArcParams, Pose, Real, SectionShape, Vec3};
use cc_mechanics::closed_form::{cantilever_deflection, elastica_tip};
use cc_mechanics::{
    ArcSettings, CosseratSettings, CosseratSolution, ElasticRobot, ElasticSection, LoadCase,
    PointMass, PointWrench, Stiffness, TendonRoute, solve_arcs, solve_cosserat, sorosim,
};
use std::time::{Duration, Instant};

use super::report::{Options, Result, Section, ensure, timing};

/// The SoRoSim fixture (opencr-mujoco, MIT; see `cc-mechanics/tests/fixtures/README.md`).
const SOROSIM: &str = include_str!("../../cc-mechanics/tests/fixtures/SpringSteelRod_statics.csv");

/// opencr-mujoco's MuJoCo discretisation (50 links) on the same 500 shapes, measured with
/// their code (issue 14): tip error mean and max, % of length, and the time for the set, s.
const MUJOCO_TIP_MEAN: Real = 0.187;
const MUJOCO_TIP_MAX: Real = 1.07;
const MUJOCO_SECONDS: Real = 308.0;

/// tdcr-modeling's C++ Cosserat model on its benchmark robot (Rao et al. 2021, as measured for
/// issue 14 on this kind of machine): from straight, warm-started, and its pseudo-rigid-body
/// model, s.
const TDCR_COLD: Real = 52e-3;
const TDCR_WARM: Real = 6.8e-3;
const TDCR_PRBM: Real = 0.3;

/// Errors against SoRoSim, % of the rod's length, and the time for the set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SorosimErrors {
    /// Tip position error, mean.
    pub tip_mean: Real,
    /// Tip position error, max.
    pub tip_max: Real,
    /// Position error at the 14 stations, mean.
    pub backbone_mean: Real,
    /// Position error at the 14 stations, max.
    pub backbone_max: Real,
    /// Shapes that converged (of 500).
    pub converged: usize,
    /// Wall-clock time of the 500 cold solves (not compared).
    pub elapsed: Duration,
}

/// Solves all 500 SoRoSim shapes cold with default settings.
///
/// # Errors
/// The fixture does not parse, or a solve refuses its input.
pub fn sorosim_errors() -> Result<SorosimErrors> {
    let data = sorosim::parse(SOROSIM)?;
    let robot = sorosim::robot();
    let settings = CosseratSettings::default();
    let length = sorosim::ROD_LENGTH;
    let (mut tip, mut backbone, mut converged) = (Vec::new(), Vec::new(), 0);
    let mut elapsed = Duration::ZERO;
    for sh in &data.shapes {
        let loads = sh.load_case();
        let start = Instant::now();
        let sol = solve_cosserat(&robot, &loads, &settings, None)?;
        elapsed += start.elapsed();
        converged += usize::from(sol.converged());
        let stations: Vec<(usize, Real)> = sh.stations.iter().map(|s| (0, s.s)).collect();
        for (p, st) in sol
            .backbone(&robot, &loads, &stations)?
            .iter()
            .zip(&sh.stations)
        {
            backbone.push((p.position() - st.position).norm() / length * 100.0);
        }
        tip.push((sol.tip.translation.vector - sh.tip().position).norm() / length * 100.0);
    }
    Ok(SorosimErrors {
        tip_mean: mean(&tip),
        tip_max: max(&tip),
        backbone_mean: mean(&backbone),
        backbone_max: max(&backbone),
        converged,
        elapsed,
    })
}

fn mean(v: &[Real]) -> Real {
    v.iter().sum::<Real>() / v.len() as Real
}

fn max(v: &[Real]) -> Real {
    v.iter().copied().fold(0.0, Real::max)
}

/// One closed-form check: what, the model's tip error against the closed form (m), and the
/// length it is relative to.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedForm {
    /// The case and its closed form.
    pub case: String,
    /// Tip distance from the closed form, m.
    pub error: Real,
    /// The rod's length, m.
    pub length: Real,
}

/// Tight settings: integration and residual far below the errors printed.
fn tight() -> CosseratSettings {
    CosseratSettings {
        integration_tolerance: 1e-11,
        tolerance: 1e-12,
        ..CosseratSettings::default()
    }
}

fn rod(length: Real, k: Stiffness, tendons: Vec<TendonRoute>) -> Result<ElasticRobot> {
    Ok(ElasticRobot::from_parts(
        vec![ElasticSection {
            length,
            stiffness: k,
            mass_per_length: 0.0,
            base_mass: 0.0,
            precurvature: [0.0; 3],
            body_radius: 0.05,
            connector: Pose::identity(),
        }],
        tendons,
    )?)
}

/// The linear cantilever (with shear), the elastica at four loads and the pure tendon arc.
///
/// # Errors
/// A solve refuses its input or does not converge.
pub fn closed_forms() -> Result<Vec<ClosedForm>> {
    let mut out = Vec::new();
    let k = Stiffness {
        shear_x: 3.0e4,
        shear_y: 2.0e4,
        axial: 8.0e4,
        bending_x: 2.0,
        bending_y: 3.0,
        torsion: 1.5,
    };
    let unit = rod(1.0, k, vec![])?;
    let p = 1e-4 * k.bending_y;
    let loads =
        LoadCase::default().with_wrench(PointWrench::at_tip(Vec3::new(p, 0.0, 0.0), Vec3::zeros()));
    let sol = converged(solve_cosserat(&unit, &loads, &tight(), None)?)?;
    let want = cantilever_deflection(p, 1.0, k.bending_y) + p / k.shear_x;
    out.push(ClosedForm {
        case: "linear cantilever, P L²/EI = 1e-4: P L³/3EI + P L/GA".into(),
        error: (sol.tip.translation.vector.x - want).abs(),
        length: 1.0,
    });
    let elastica = Stiffness {
        shear_x: 1e12,
        shear_y: 1e12,
        axial: 1e12,
        bending_x: 1.0,
        bending_y: 1.0,
        torsion: 1.0,
    };
    let unit = rod(1.0, elastica, vec![])?;
    for lambda in [0.5, 2.0, 5.0, 10.0] {
        let loads = LoadCase::default().with_wrench(PointWrench::at_tip(
            Vec3::new(lambda, 0.0, 0.0),
            Vec3::zeros(),
        ));
        let sol = converged(solve_cosserat(&unit, &loads, &tight(), None)?)?;
        let (along, across) = elastica_tip(lambda, 1.0);
        let tip = sol.tip.translation.vector;
        out.push(ClosedForm {
            case: format!("elastica, P L²/EI = {lambda} (elliptic integrals)"),
            error: (tip - Vec3::new(across, 0.0, along)).norm(),
            length: 1.0,
        });
    }
    let (l, r, alpha, tau) = (0.3, 0.01, 2.1, 40.0);
    let bend = Stiffness {
        bending_x: 2.5,
        bending_y: 2.5,
        ..k
    };
    let robot = rod(l, bend, vec![TendonRoute::straight(r, alpha, 0, 0)])?;
    let sol = converged(solve_cosserat(
        &robot,
        &LoadCase::tensions(&[tau]),
        &tight(),
        None,
    )?)?;
    let vz = 1.0 - tau / k.axial;
    let arc = ArcParams::new(l * vz, tau * r / 2.5 / vz, alpha);
    let (dp, _) = cc_kinematics::math::pose_distance(&sol.tip, &arc.transform());
    out.push(ClosedForm {
        case: "pure tendon moment: the arc u = τ r / EI, v_z = 1 − τ/EA".into(),
        error: dp,
        length: l,
    });
    Ok(out)
}

fn converged(sol: CosseratSolution) -> Result<CosseratSolution> {
    ensure(sol.converged(), || {
        format!("a closed-form case ended {:?}", sol.status)
    })?;
    Ok(sol)
}

/// Model 2 − model 1 tip distance (% of length) on the benchmark robot under lateral tip
/// forces, and on the horizontal origami arm under its weight with payloads.
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedGaps {
    /// `(tip force N, P L²/EI, gap %)`.
    pub lateral: Vec<(Real, Real, Real)>,
    /// `(payload kg, gap %)`.
    pub payload: Vec<(Real, Real)>,
}

fn gap(robot: &ElasticRobot, loads: &LoadCase) -> Result<Real> {
    let c = solve_cosserat(robot, loads, &CosseratSettings::default(), None)?;
    let a = solve_arcs(robot, loads, &ArcSettings::default(), None)?;
    ensure(c.converged() && a.converged(), || {
        format!("gap: {:?} / {:?}", c.status, a.status)
    })?;
    Ok((c.tip.translation.vector - a.tip.translation.vector).norm() / robot.length() * 100.0)
}

/// Measures [`ReducedGaps`].
///
/// # Errors
/// A solve refuses its input or does not converge.
pub fn reduced_gaps() -> Result<ReducedGaps> {
    let tdcr = ElasticRobot::tdcr_benchmark();
    let ei = tdcr.sections()[0].stiffness.bending_min();
    let length = tdcr.length();
    let tensions = [2.0, 0.0, 1.0, 0.0, 1.5, 0.0];
    let mut lateral = Vec::new();
    for f in [0.0, 0.01, 0.03, 0.1, 0.3, 0.5] {
        let loads = LoadCase::tensions(&tensions)
            .with_wrench(PointWrench::at_tip(Vec3::new(f, 0.0, 0.0), Vec3::zeros()));
        lateral.push((f, f * length * length / ei, gap(&tdcr, &loads)?));
    }
    let arm = ElasticRobot::origami_arm().with_base(Pose::from_parts(
        Vec3::zeros().into(),
        Rotation3::from_axis_angle(&Vec3::y_axis(), std::f64::consts::FRAC_PI_2),
    ))?;
    let t = [6.0, 3.0, 3.0, 4.0, 2.0, 2.0, 2.0, 1.0, 1.0];
    let mut payload = Vec::new();
    for m in [0.0, 0.1, 0.2, 0.5] {
        let loads = LoadCase::tensions(&t)
            .with_gravity(LoadCase::earth_gravity())
            .with_mass(PointMass::at_tip(m));
        payload.push((m, gap(&arm, &loads)?));
    }
    Ok(ReducedGaps { lateral, payload })
}

/// Median wall-clock time per call of `f` over `batches` batches of `per` calls.
fn median_time(batches: usize, per: usize, mut f: impl FnMut()) -> Duration {
    let mut t: Vec<Duration> = (0..batches)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..per {
                f();
            }
            start.elapsed() / per as u32
        })
        .collect();
    t.sort_unstable();
    t[t.len() / 2]
}

/// Step `k` of the tension trajectory of the warm-start study and the `mechanics/` benches:
/// [`cc_mechanics::presets::benchmark_trajectory`].
pub use cc_mechanics::presets::benchmark_trajectory as trajectory;

fn ratio(theirs: Real, ours: Duration) -> String {
    format!("{:.0} x†", theirs / ours.as_secs_f64())
}

/// The sections of the area.
///
/// # Errors
/// A study fails or a claim it prints does not hold.
pub fn sections(_opts: &Options) -> Result<Vec<Section>> {
    Ok(vec![
        sorosim_section()?,
        closed_form_section()?,
        reduced_section()?,
        timing_section()?,
    ])
}

const COMMAND: &str = "cargo run --release --example reproduce -- mechanics";

fn sorosim_section() -> Result<Section> {
    let e = sorosim_errors()?;
    let mut s = Section::new(
        "Cosserat model against SoRoSim: 500 equilibria of a spring-steel rod",
        COMMAND,
    );
    s.line(
        "SoRoSim (geometric-variable-strain Cosserat, via opencr-mujoco, MIT) equilibria of a \
         0.6 m spring-steel rod (radius 0.8 mm, E = 200 GPa, ν = 0.33, 7870 kg/m³), each with its \
         own gravity and wrenches at mid-length and tip, positions at 14 Gauss–Lobatto stations \
         rounded to 0.1 mm (0.0144 % of the length per station at worst). Errors in % of the \
         length; this crate solves every shape cold with default settings (integration \
         tolerance 1e-5 of the length). The MuJoCo row is opencr-mujoco's 50-link model, \
         measured with their code.",
    );
    let f = |v: Real| format!("{v:.4} %");
    s.table(
        &[
            "model",
            "tip mean",
            "tip max",
            "backbone mean",
            "backbone max",
            "500 shapes",
        ],
        &[
            vec![
                "cc-mechanics Cosserat".into(),
                f(e.tip_mean),
                f(e.tip_max),
                f(e.backbone_mean),
                f(e.backbone_max),
                timing(e.elapsed),
            ],
            vec![
                "opencr-mujoco MuJoCo (50 links)".into(),
                f(MUJOCO_TIP_MEAN),
                f(MUJOCO_TIP_MAX),
                "—".into(),
                "—".into(),
                format!("{MUJOCO_SECONDS} s"),
            ],
        ],
    );
    s.line(format!("{} of 500 shapes converged.", e.converged));
    ensure(e.converged == 500, || format!("{} converged", e.converged))?;
    ensure(e.tip_mean <= 0.05 && e.tip_max <= 0.2, || {
        format!("tip {} / {} % above the goal", e.tip_mean, e.tip_max)
    })?;
    Ok(s)
}

fn closed_form_section() -> Result<Section> {
    let cases = closed_forms()?;
    let mut s = Section::new("Cosserat model against closed forms", COMMAND);
    s.line(
        "Tip error against the closed form, relative to the rod's length, with tight settings \
         (integration 1e-11 of the length, residual 1e-12). The elastica is inextensible and \
         unshearable (EA = GA = 1e12 N); the linear cantilever includes shear.",
    );
    let rows: Vec<Vec<String>> = cases
        .iter()
        .map(|c| vec![c.case.clone(), format!("{:.1e}", c.error / c.length)])
        .collect();
    s.table(&["case", "tip error / L"], &rows);
    for c in &cases {
        ensure(c.error / c.length < 1e-8, || {
            format!("{}: {:e}", c.case, c.error / c.length)
        })?;
    }
    Ok(s)
}

fn reduced_section() -> Result<Section> {
    let g = reduced_gaps()?;
    let mut s = Section::new(
        "Where the reduced (constant-curvature) model breaks down",
        COMMAND,
    );
    s.line(
        "Tip distance between the reduced model (one energy-minimising arc per section) and the \
         Cosserat model, % of the robot's length. Without external loads both are arcs and \
         agree to the Cosserat integration error; a tip force bends a section more at its base \
         than at its tip, which one arc cannot follow.",
    );
    let rows: Vec<Vec<String>> = g
        .lateral
        .iter()
        .map(|(f, p, d)| vec![format!("{f} N"), format!("{p:.2}"), format!("{d:.3} %")])
        .collect();
    s.line("");
    s.line("`tdcr-benchmark`, tensions (2, 0, 1 | 0, 1.5, 0) N, lateral tip force:");
    s.table(&["tip force", "P L²/EI", "reduced − Cosserat"], &rows);
    let rows: Vec<Vec<String>> = g
        .payload
        .iter()
        .map(|(m, d)| vec![format!("{m} kg"), format!("{d:.2} %")])
        .collect();
    s.line("`origami-arm` held horizontal under its own weight and a tip payload:");
    s.table(&["payload", "reduced − Cosserat"], &rows);
    s.line(
        "So the reduced model is within about 1 % of the length while P L²/EI ≲ 0.5 and for \
         tendon-dominated shapes; payloads, external forces and anything that twists need the \
         Cosserat model.",
    );
    ensure(g.lateral[0].2 < 3e-3, || format!("{:?}", g.lateral[0]))?;
    ensure(g.lateral.windows(2).all(|w| w[1].2 > w[0].2), || {
        "the gap grows with the load".into()
    })?;
    Ok(s)
}

fn timing_section() -> Result<Section> {
    let robot = ElasticRobot::tdcr_benchmark();
    let settings = CosseratSettings::default();
    let mid = LoadCase::tensions(&[2.0, 0.0, 1.0, 0.0, 1.5, 0.0]).with_wrench(PointWrench::at_tip(
        Vec3::new(0.1, 0.1, -0.1),
        Vec3::zeros(),
    ));
    let cold = median_time(7, 20, || {
        let _ = std::hint::black_box(solve_cosserat(&robot, &mid, &settings, None));
    });
    let mut prev = solve_cosserat(&robot, &trajectory(0), &settings, None)?;
    for k in 1..100 {
        prev = solve_cosserat(&robot, &trajectory(k), &settings, Some(&prev))?;
    }
    let mut k = 100;
    let warm = median_time(7, 100, || {
        k += 1;
        if let Ok(next) = solve_cosserat(&robot, &trajectory(k), &settings, Some(&prev)) {
            prev = next;
        }
    });
    let arc = ArcSettings::default();
    let mut aprev = solve_arcs(&robot, &trajectory(0), &arc, None)?;
    let mut k = 0;
    let reduced = median_time(7, 200, || {
        k += 1;
        if let Ok(next) = solve_arcs(&robot, &trajectory(k), &arc, Some(&aprev)) {
            aprev = next;
        }
    });
    let mut s = Section::new("Solve times beside tdcr-modeling", COMMAND);
    s.line(
        "Median wall-clock times of the run that wrote this file (†, one thread, release build) \
         on tdcr-modeling's benchmark robot (`tdcr-benchmark`); the benches \
         (`cargo bench --bench cc -- mechanics/`) measure the same cases. tdcr-modeling's \
         figures are its C++ models on this kind of machine.",
    );
    s.table(
        &["solve", "cc-mechanics", "tdcr-modeling", "ratio"],
        &[
            vec![
                "Cosserat, cold from straight (1–2 N, 0.17 N at the tip)".into(),
                timing(cold),
                "52 ms".into(),
                ratio(TDCR_COLD, cold),
            ],
            vec![
                "Cosserat, one warm step of a tension trajectory".into(),
                timing(warm),
                "6.8 ms".into(),
                ratio(TDCR_WARM, warm),
            ],
            vec![
                "reduced model, one warm step (tdcr-modeling: pseudo-rigid body)".into(),
                timing(reduced),
                "0.3 s".into(),
                ratio(TDCR_PRBM, reduced),
            ],
        ],
    );
    Ok(s)
}
