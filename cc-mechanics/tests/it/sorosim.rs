//! Validation against SoRoSim: 500 static equilibria of opencr-mujoco's spring-steel rod
//! (`tests/fixtures/`, MIT, see the README there).
//!
//! The first tests confirm the file's conventions from the data alone (no model): which Euler
//! order makes the frames' `x` axis the tangent of the positions, and in which frame the
//! wrench columns hold moments, from the curvature the positions imply. The last one solves
//! all 500 shapes and checks the error table the crate documents.

use cc_kinematics::nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use cc_kinematics::{Real, Vec3};
use cc_mechanics::{CosseratSettings, MechanicsError, solve_cosserat, sorosim};
use std::time::Instant;

const DATA: &str = include_str!("../fixtures/SpringSteelRod_statics.csv");

fn data() -> sorosim::SorosimData {
    sorosim::parse(DATA).expect("the fixture parses")
}

/// Derivative at `x` of the Lagrange polynomial through `(xs, ys)`.
fn lagrange_derivative(xs: &[Real], ys: &[Real], x: Real) -> Real {
    let n = xs.len();
    let mut d = 0.0;
    for j in 0..n {
        let mut s = 0.0;
        for m in (0..n).filter(|&m| m != j) {
            let mut p = 1.0 / (xs[j] - xs[m]);
            for l in (0..n).filter(|&l| l != j && l != m) {
                p *= (x - xs[l]) / (xs[j] - xs[l]);
            }
            s += p;
        }
        d += ys[j] * s;
    }
    d
}

fn axis_rotation(axis: usize, a: Real) -> Rotation3<Real> {
    let v = [Vector3::x(), Vector3::y(), Vector3::z()][axis];
    Rotation3::from_axis_angle(&Unit::new_unchecked(v), a)
}

/// The rotation of an Euler triple `(x, y, z)` composed in `order` (e.g. `[0, 1, 2]` = Rx Ry Rz).
fn euler(e: &Vec3, order: [usize; 3]) -> Rotation3<Real> {
    axis_rotation(order[0], e[order[0]])
        * axis_rotation(order[1], e[order[1]])
        * axis_rotation(order[2], e[order[2]])
}

/// For every station, the angle (rad) between the tangent of the positions (degree-6
/// interpolation through the 7 Gauss–Lobatto stations of its half) and the rotation's `x` axis.
fn tangent_mismatch(d: &sorosim::SorosimData, order: [usize; 3]) -> Vec<Real> {
    let mut out = Vec::new();
    for sh in &d.shapes {
        for half in 0..2 {
            let st = &sh.stations[7 * half..7 * half + 7];
            let xs: Vec<Real> = st.iter().map(|s| s.s).collect();
            for k in 0..7 {
                let t = Vec3::from_fn(|c, _| {
                    let ys: Vec<Real> = st.iter().map(|s| s.position[c]).collect();
                    lagrange_derivative(&xs, &ys, xs[k])
                })
                .normalize();
                let x = euler(&st[k].euler, order).matrix().column(0).into_owned();
                out.push(t.dot(&x).clamp(-1.0, 1.0).acos());
            }
        }
    }
    out.sort_by(Real::total_cmp);
    out
}

#[test]
fn euler_angles_are_rx_ry_rz_with_x_along_the_rod() {
    let d = data();
    // The tangent from positions rounded to 0.1 mm over stations 14–80 mm apart is good to a
    // few mrad; a wrong order misplaces the x axis by the product of two angles (up to 1 rad
    // here), tens of mrad in the median.
    let right = tangent_mismatch(&d, [0, 1, 2]);
    let median = right[right.len() / 2];
    assert!(median < 3e-3, "Rx Ry Rz: median {median}");
    for order in [[2, 1, 0], [2, 0, 1], [1, 0, 2], [1, 2, 0], [0, 2, 1]] {
        let wrong = tangent_mismatch(&d, order);
        let m = wrong[wrong.len() / 2];
        assert!(m > 2.0 * median, "{order:?}: median {m} vs {median}");
    }
}

/// Body-frame curvature `vee(Rᵀ R')` at station `k` of a half, by differentiating the rotations.
fn curvature(st: &[sorosim::SorosimStation], k: usize) -> Vec3 {
    let xs: Vec<Real> = st.iter().map(|s| s.s).collect();
    let rs: Vec<Matrix3<Real>> = st.iter().map(|s| *s.rotation().matrix()).collect();
    let dr = Matrix3::from_fn(|r, c| {
        let ys: Vec<Real> = rs.iter().map(|m| m[(r, c)]).collect();
        lagrange_derivative(&xs, &ys, xs[k])
    });
    let w = rs[k].transpose() * dr;
    Vec3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    ) * 0.5
}

/// Least-squares factor `a` of `measured ≈ a · predicted` over all shapes.
fn fit(pairs: &[(Vec3, Vec3)]) -> Real {
    let num: Real = pairs.iter().map(|(m, p)| m.dot(p)).sum();
    let den: Real = pairs.iter().map(|(_, p)| p.norm_squared()).sum();
    num / den
}

#[test]
fn wrench_columns_hold_world_frame_moments_in_the_euler_rows() {
    let d = data();
    let robot = sorosim::robot();
    let k = robot.sections()[0].stiffness;
    // Body frame of the file: x tangent (torsion GJ), y and z bending (EI).
    let compliance = Vec3::new(1.0 / k.torsion, 1.0 / k.bending_x, 1.0 / k.bending_y);
    let mut world = Vec::new();
    let mut body = Vec::new();
    let mut p_rows = Vec::new();
    let mut mid = Vec::new();
    for sh in &d.shapes {
        let st = &sh.stations;
        let tip_r = st[13].rotation();
        let u_tip = curvature(&st[7..14], 6);
        world.push((
            u_tip,
            (tip_r.inverse() * sh.tip_moment).component_mul(&compliance),
        ));
        body.push((u_tip, sh.tip_moment.component_mul(&compliance)));
        p_rows.push((
            u_tip,
            (tip_r.inverse() * sh.tip_force).component_mul(&compliance),
        ));
        // The moment jumps by the mid-length moment: u(0.3⁺) − u(0.3⁻) = −Rᵀ M_mid / EI.
        let jump = curvature(&st[7..14], 0) - curvature(&st[0..7], 6);
        mid.push((
            jump,
            -(st[6].rotation().inverse() * sh.mid_moment).component_mul(&compliance),
        ));
    }
    // Differentiated rotations rounded to 1e-4 rad carry a few per cent of noise; the right
    // reading fits to within 1 %, the others are off by more than 10 %.
    let (fw, fb, fp, fm) = (fit(&world), fit(&body), fit(&p_rows), fit(&mid));
    assert!((fw - 1.0).abs() < 0.01, "world-frame tip moment: {fw}");
    assert!((fm - 1.0).abs() < 0.01, "world-frame mid moment: {fm}");
    assert!((fb - 1.0).abs() > 0.1, "body-frame reading fits too: {fb}");
    assert!(fp.abs() < 0.1, "P rows as moments fit: {fp}");
}

#[test]
fn parse_reports_the_line_of_a_bad_number() {
    let mut text: Vec<String> = DATA.lines().take(8).map(str::to_owned).collect();
    assert!(text[3].contains("0.0724"));
    text[3] = text[3].replacen("0.0724", "0.07x4", 1);
    match sorosim::parse(&text.join("\n")) {
        Err(MechanicsError::Format { line, .. }) => assert_eq!(line, 4),
        other => panic!("{other:?}"),
    }
}

#[test]
fn all_500_shapes_agree_with_sorosim() {
    let d = data();
    assert_eq!(d.shapes.len(), 500);
    let robot = sorosim::robot();
    let settings = CosseratSettings::default();
    let stations: Vec<(usize, Real)> = d.shapes[0].stations.iter().map(|s| (0, s.s)).collect();
    let length = sorosim::ROD_LENGTH;
    let start = Instant::now();
    let (mut tip, mut backbone, mut rotation) = (Vec::new(), Vec::new(), Vec::new());
    for sh in &d.shapes {
        let loads = sh.load_case();
        let sol = solve_cosserat(&robot, &loads, &settings, None).expect("valid input");
        assert!(
            sol.converged(),
            "shape {}: {:?}, residual {}",
            sh.number,
            sol.status,
            sol.residual
        );
        // Our own error: the step-doubling estimate, held below the default tolerance.
        let integration = sol.integration_error.expect("checked by default");
        assert!(
            integration <= settings.integration_tolerance * length,
            "shape {}: {integration} m",
            sh.number
        );
        for (p, st) in sol
            .backbone(&robot, &loads, &stations)
            .expect("stations on the rod")
            .iter()
            .zip(&sh.stations)
        {
            backbone.push((p.position() - st.position).norm() / length * 100.0);
        }
        tip.push((sol.tip.translation.vector - sh.tip().position).norm() / length * 100.0);
        let ours = sorosim::file_rotation(&sol.tip.rotation);
        rotation.push(cc_kinematics::math::rotation_angle(
            &(ours.inverse() * sh.tip().rotation()),
        ));
    }
    let elapsed = start.elapsed();
    let mean = |v: &[Real]| v.iter().sum::<Real>() / v.len() as Real;
    let max = |v: &[Real]| v.iter().copied().fold(0.0, Real::max);
    let (tm, tx, bm, bx) = (mean(&tip), max(&tip), mean(&backbone), max(&backbone));
    eprintln!(
        "SoRoSim, 500 shapes: tip mean {tm:.4} % max {tx:.4} %, backbone mean {bm:.4} % max {bx:.4} % of L; \
         tip rotation mean {:.2} mrad max {:.2} mrad; {elapsed:?}",
        mean(&rotation) * 1e3,
        max(&rotation) * 1e3
    );
    // What the figures are made of, per station, in % of L = 0.6 m:
    // * the data's rounding to 0.1 mm per coordinate: |e| ≤ √3 · 0.05 mm = 0.0144 % (fixed);
    // * our integration error, ≤ 1e-5 L = 0.001 % (asserted above for every shape);
    // * our solver residual, 1e-9 rad-equivalent: ≤ 1e-7 % (negligible);
    // * SoRoSim's own discretisation error: the rest, which nothing here can reduce.
    // The claims are the measured figures (tip 0.0263 / 0.1006 %, backbone 0.0173 / 0.1006 %)
    // plus our own error budget, 0.001 %: a correct change of this crate can move them by no
    // more, and any larger increase is a regression.
    const OURS: Real = 0.001 + 1e-7;
    assert!(tm <= 0.0264 + OURS, "tip mean {tm} %");
    assert!(tx <= 0.1006 + OURS, "tip max {tx} %");
    assert!(bm <= 0.0174 + OURS, "backbone mean {bm} %");
    assert!(bx <= 0.1006 + OURS, "backbone max {bx} %");
    // The goals, for the record.
    assert!(tm <= 0.05 && tx <= 0.2 && bm <= 0.05 && bx <= 0.2);
    // Orientation, the evidence for the Euler convention including the twist about the
    // tangent: angles are rounded to 1e-4 rad (0.17 mrad for three of them); measured mean
    // 0.6 mrad, max 1.5 mrad, the same size as the position discrepancy (0.1 % ≈ 1 mrad
    // over the rod).
    assert!(max(&rotation) < 2e-3 && mean(&rotation) < 1e-3);
    // One core, optimised build: the goal is 1 s for the set (debug builds only report).
    if !cfg!(debug_assertions) {
        assert!(elapsed.as_secs_f64() < 1.0, "{elapsed:?}");
    }
}
