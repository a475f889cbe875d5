//! Model 1 against closed forms: the linear cantilever and its compliance, the large-deflection
//! elastica, the exact arc of a pure tendon moment, and the equilibrium of returned shapes.

use crate::common::{elastica_stiffness, elastica_tip, one_section};
use cc_kinematics::{ArcParams, Real, SectionShape, Vec3};
use cc_mechanics::{
    CosseratSettings, ElasticRobot, LoadCase, Location, PointMass, PointWrench, Stiffness,
    TendonRoute, solve_cosserat,
};

/// Tight settings: the integration error (checked by step doubling) and the solver residual
/// are both far below the tolerances the tests assert.
fn tight() -> CosseratSettings {
    CosseratSettings {
        integration_tolerance: 1e-11,
        tolerance: 1e-12,
        ..CosseratSettings::default()
    }
}

fn stiffness() -> Stiffness {
    // A 1 m rod with distinct stiffnesses, so that every entry of the compliance is tested.
    Stiffness {
        shear_x: 3.0e4,
        shear_y: 2.0e4,
        axial: 8.0e4,
        bending_x: 2.0,
        bending_y: 3.0,
        torsion: 1.5,
    }
}

#[test]
fn small_deflection_cantilever_is_p_l3_over_3ei() {
    let (l, k) = (1.0, stiffness());
    let robot = one_section(l, k, vec![]);
    // P L²/EI_y = 1e-4: the elastica's nonlinear correction is O(1e-12) L, below what we assert.
    let p = 1e-4 * k.bending_y / (l * l);
    let loads =
        LoadCase::default().with_wrench(PointWrench::at_tip(Vec3::new(p, 0.0, 0.0), Vec3::zeros()));
    let sol = solve_cosserat(&robot, &loads, &tight(), None).expect("valid");
    assert!(sol.converged());
    // Bending about y (EI_y) plus shear along x (GA_x).
    let expected = p * l.powi(3) / (3.0 * k.bending_y) + p * l / k.shear_x;
    let got = sol.tip.translation.vector.x;
    assert!(
        (got - expected).abs() < 1e-8 * expected,
        "{got} vs {expected}"
    );
}

#[test]
fn compliance_of_the_straight_rod_is_the_linear_one() {
    let (l, k) = (1.0, stiffness());
    let robot = one_section(l, k, vec![]);
    let loads = LoadCase::default();
    let sol = solve_cosserat(&robot, &loads, &CosseratSettings::default(), None).expect("valid");
    let c = sol.compliance(&robot, &loads).expect("valid");
    // Timoshenko cantilever: δx/Fx = L³/3EI_y + L/GA_x, δθy/Fx = L²/2EI_y, δθy/My = L/EI_y, …
    let mut want = cc_kinematics::nalgebra::Matrix6::<Real>::zeros();
    want[(0, 0)] = l.powi(3) / (3.0 * k.bending_y) + l / k.shear_x;
    want[(1, 1)] = l.powi(3) / (3.0 * k.bending_x) + l / k.shear_y;
    want[(2, 2)] = l / k.axial;
    want[(3, 3)] = l / k.bending_x;
    want[(4, 4)] = l / k.bending_y;
    want[(5, 5)] = l / k.torsion;
    want[(0, 4)] = l * l / (2.0 * k.bending_y);
    want[(4, 0)] = want[(0, 4)];
    want[(1, 3)] = -l * l / (2.0 * k.bending_x);
    want[(3, 1)] = want[(1, 3)];
    // The variational equations about the straight rod have polynomial solutions of degree
    // ≤ 3 in s, which RK4 integrates exactly: equal to rounding.
    let err = (c - want).amax();
    assert!(err < 1e-13 * want.amax(), "{c}\n{want}");
}

#[test]
fn compliance_matches_finite_differences_of_loaded_equilibria() {
    let robot = ElasticRobot::tdcr_benchmark();
    let base = LoadCase::tensions(&[2.0, 0.0, 1.0, 0.0, 1.5, 0.0]);
    let f0 = Vec3::new(0.05, -0.02, 0.03);
    let m0 = Vec3::new(0.002, 0.0, -0.001);
    let loads = |df: Vec3, dm: Vec3| {
        base.clone()
            .with_wrench(PointWrench::at_tip(f0 + df, m0 + dm))
    };
    let s = tight();
    let sol =
        solve_cosserat(&robot, &loads(Vec3::zeros(), Vec3::zeros()), &s, None).expect("valid");
    let c = sol
        .compliance(&robot, &loads(Vec3::zeros(), Vec3::zeros()))
        .expect("valid");
    // Central differences of re-solved equilibria: truncation ~ C (h / F)² with F = EI/L² ≈
    // 0.06 N the load scale (2.8e-6 C for h = 1e-4 N; moments: h = 1e-5 N m against EI/L ≈
    // 0.025 N m), rounding from the tip rotation's orthonormalisation and the solver residual
    // (~1e-12 rad) over h: 1e-8. A tolerance of 3e-5 of the column allows C ≤ 10.
    for j in 0..6 {
        let h = if j < 3 { 1e-4 } else { 1e-5 };
        let mut d = [Vec3::zeros(), Vec3::zeros()];
        d[j / 3][j % 3] = h;
        let plus = solve_cosserat(&robot, &loads(d[0], d[1]), &s, Some(&sol)).expect("valid");
        let minus = solve_cosserat(&robot, &loads(-d[0], -d[1]), &s, Some(&sol)).expect("valid");
        let dp = (plus.tip.translation.vector - minus.tip.translation.vector) / (2.0 * h);
        let dr = plus.tip.rotation * minus.tip.rotation.inverse();
        let dth = dr.scaled_axis() / (2.0 * h);
        for i in 0..3 {
            let scale = c.column(j).amax();
            assert!(
                (dp[i] - c[(i, j)]).abs() < 3e-5 * scale,
                "({i},{j}): {} vs {}",
                dp[i],
                c[(i, j)]
            );
            assert!(
                (dth[i] - c[(i + 3, j)]).abs() < 3e-5 * scale,
                "({},{j}): {} vs {}",
                i + 3,
                dth[i],
                c[(i + 3, j)]
            );
        }
    }
}

#[test]
fn tension_sensitivity_matches_finite_differences_of_equilibria() {
    // Helical tendons on the benchmark robot, one at zero tension (outside the strain
    // Jacobian, still differentiable), a tip force.
    let mut d = ElasticRobot::tdcr_benchmark().description().clone();
    for t in &mut d.tendons {
        t.angle_rate = 2.0;
    }
    let robot = ElasticRobot::new(d).expect("valid");
    let tau = [2.0, 0.0, 1.0, 0.5, 1.5, 0.3];
    let force = PointWrench::at_tip(Vec3::new(0.05, -0.03, 0.02), Vec3::zeros());
    let loads = |t: &[Real]| LoadCase::tensions(t).with_wrench(force);
    let s = tight();
    let sol = solve_cosserat(&robot, &loads(&tau), &s, None).expect("valid");
    let sens = sol
        .tension_sensitivity(&robot, &loads(&tau))
        .expect("valid");
    // Central differences, h = 1e-4 N against the tension scale EI/(r L) ≈ 2.5 N: truncation
    // ~ C (h/2.5)² ≈ 2e-9 C, rounding ~1e-12 rad / h = 1e-8; 1e-5 of the column.
    let h = 1e-4;
    for i in 0..6 {
        let (mut up, mut dn) = (tau, tau);
        up[i] += h;
        dn[i] -= h;
        if dn[i] < 0.0 {
            dn[i] = 0.0;
            up[i] = 2.0 * h;
        }
        let width = up[i] - dn[i];
        let plus = solve_cosserat(&robot, &loads(&up), &s, Some(&sol)).expect("valid");
        let minus = solve_cosserat(&robot, &loads(&dn), &s, Some(&sol)).expect("valid");
        // One-sided at τ = 0 (the first-order difference then errs by h/2 · second derivative).
        let dp = (plus.tip.translation.vector - minus.tip.translation.vector) / width;
        let dth = (plus.tip.rotation * minus.tip.rotation.inverse()).scaled_axis() / width;
        let scale = sens.column(i).amax();
        let tol = if tau[i] == 0.0 { 1e-3 } else { 1e-5 } * scale;
        for r in 0..3 {
            assert!(
                (dp[r] - sens[(r, i)]).abs() < tol,
                "({r},{i}): {} vs {}",
                dp[r],
                sens[(r, i)]
            );
            assert!(
                (dth[r] - sens[(r + 3, i)]).abs() < tol,
                "({},{i}): {} vs {}",
                r + 3,
                dth[r],
                sens[(r + 3, i)]
            );
        }
    }
}

#[test]
fn large_deflection_elastica_matches_elliptic_integrals() {
    let robot = one_section(1.0, elastica_stiffness(), vec![]);
    // λ L² = 10 takes the continuation path (load parameter above the direct threshold).
    for lambda in [0.5, 2.0, 5.0, 10.0] {
        let loads = LoadCase::default().with_wrench(PointWrench::at_tip(
            Vec3::new(lambda, 0.0, 0.0),
            Vec3::zeros(),
        ));
        let sol = solve_cosserat(&robot, &loads, &tight(), None).expect("valid");
        assert!(sol.converged(), "λ = {lambda}: {:?}", sol.status);
        let (along, across) = elastica_tip(lambda, 1.0);
        let tip = sol.tip.translation.vector;
        // Integration ≤ 1e-11 L (estimate, true error within a few times), inextensibility
        // P/EA ≤ 1e-11, elliptic integrals and bisection to rounding: 1e-9 L leaves margin.
        assert!(
            (tip.z - along).abs() < 1e-9 && (tip.x - across).abs() < 1e-9,
            "λ = {lambda}: {tip} vs ({across}, {along})"
        );
        assert!(tip.y.abs() < 1e-12);
    }
}

#[test]
fn a_pure_tendon_moment_bends_an_exact_arc() {
    let k = stiffness();
    let (l, r, alpha, tau) = (0.3, 0.01, 2.1, 40.0);
    let robot = one_section(
        l,
        Stiffness {
            bending_x: 2.5,
            bending_y: 2.5,
            ..k
        },
        vec![TendonRoute::straight(r, alpha, 0, 0)],
    );
    let loads = LoadCase::tensions(&[tau]);
    let sol = solve_cosserat(&robot, &loads, &tight(), None).expect("valid");
    assert!(sol.converged());
    // The total wrench is zero everywhere (the tendon is internal), so the strains are
    // constant: u = τ r / EI toward the tendon, v_z = 1 − τ/EA, no shear, no twist. The arc
    // has actual length s = L v_z, curvature κ = u / v_z and bends toward α.
    let u = tau * r / 2.5;
    let vz = 1.0 - tau / k.axial;
    let arc = ArcParams::new(l * vz, u / vz, alpha);
    let want = arc.transform();
    let (dp, dr) = cc_kinematics::math::pose_distance(&sol.tip, &want);
    // RK4 on a constant-curvature arc, integration-checked to 1e-11 L.
    assert!(dp < 1e-10 * l && dr < 1e-9, "{dp} m, {dr} rad");
    // The tendon length is the arc's offset curve: L v_z − r θ... = s (1 − κ r).
    let tendon = arc.length * (1.0 - arc.curvature * r);
    assert!(
        (sol.tendon_lengths[0] - tendon).abs() < 1e-10 * l,
        "{} vs {tendon}",
        sol.tendon_lengths[0]
    );
}

/// Σ (x_j − p0) × F_j + M_j over the solution's own load points (no distributed load).
#[test]
fn returned_shapes_balance_their_point_loads() {
    let robot = ElasticRobot::tdcr_benchmark();
    let w = [
        PointWrench::along(
            0,
            0.1,
            Vec3::new(0.1, -0.05, 0.02),
            Vec3::new(0.0, 0.003, 0.0),
        )
        .with_offset(Vec3::new(0.01, 0.0, 0.0)),
        PointWrench::at_section_end(0, Vec3::new(-0.04, 0.08, 0.0), Vec3::zeros()),
        PointWrench::at_tip(Vec3::new(0.05, 0.05, -0.1), Vec3::new(0.0, 0.0, 0.002))
            .with_offset(Vec3::new(0.0, 0.02, 0.0)),
    ];
    let mut loads = LoadCase::tensions(&[1.0, 3.0, 0.0, 0.5, 0.0, 2.0]);
    loads.wrenches = w.to_vec();
    let settings = tight();
    let sol = solve_cosserat(&robot, &loads, &settings, None).expect("valid");
    assert!(sol.converged());
    let pts = sol
        .backbone(&robot, &loads, &[(0, 0.0), (0, 0.1), (0, 0.2), (1, 0.1)])
        .expect("on the rod");
    let at = |loc: &Location| match loc {
        Location::Along { s, .. } if (*s - 0.1).abs() < 1e-15 => pts[1].pose,
        Location::SectionEnd { .. } => pts[2].pose,
        _ => sol.tip,
    };
    let p0 = pts[0].position();
    let (mut force, mut moment, mut moment_mid) = (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
    for wr in &loads.wrenches {
        let x = at(&wr.location) * cc_kinematics::Point::from(wr.offset);
        force += wr.force;
        moment += (x.coords - p0).cross(&wr.force) + wr.moment;
        if matches!(wr.location, Location::Tip) {
            moment_mid += (x.coords - pts[3].position()).cross(&wr.force) + wr.moment;
        }
    }
    assert!((sol.base_force - force).amax() < 1e-15);
    // RK4 keeps m + p × n linear along each interval exactly (same stages), so the balance
    // holds to the tip residual, |m(L⁺)| ≤ tolerance · EI / L, plus the offsets' lever arms
    // seen through the returned (orthonormalised) frames instead of the integrated ones,
    // which drift from orthonormality by the integration error (≤ 1e-11 here, 100× allowed):
    // Σ |d| |F| · 1e-9.
    let levers: Real = w.iter().map(|x| x.offset.norm() * x.force.norm()).sum();
    let bound = settings.tolerance * 0.010_18 / 0.4 + levers * 1e-9 + 1e-15;
    assert!(
        (sol.base_moment - moment).norm() < bound,
        "{}",
        (sol.base_moment - moment).norm()
    );
    assert!((pts[3].moment - moment_mid).norm() < bound);
    assert!((pts[3].force - w[2].force).norm() < 1e-15);
}

#[test]
fn returned_shapes_balance_their_weight() {
    let robot = ElasticRobot::origami_arm();
    let loads = LoadCase::tensions(&[6.0, 2.0, 2.0, 1.0, 5.0, 1.0, 0.5, 0.5, 3.0])
        .with_gravity(Vec3::new(0.0, -9.81, 0.0))
        .with_mass(PointMass::at_tip(0.2));
    let settings = tight();
    let sol = solve_cosserat(&robot, &loads, &settings, None).expect("valid");
    assert!(sol.converged(), "{:?}", sol.status);
    // ∫ (p − p0) × ρ g dσ by 8-point Gauss–Legendre on 16 panels per section (exact to
    // rounding for the smooth shape), plus the lumped masses at the section bases and the tip.
    let (nodes, weights) = gauss_legendre_8();
    let mut stations = Vec::new();
    for (i, sec) in robot.sections().iter().enumerate() {
        let h = sec.length / 16.0;
        for panel in 0..16 {
            for x in nodes {
                stations.push((i, h * (panel as Real + 0.5 + 0.5 * x)));
            }
        }
        stations.push((i, 0.0));
    }
    let pts = sol.backbone(&robot, &loads, &stations).expect("on the rod");
    let p0 = robot.base().translation.vector;
    let g = loads.gravity;
    let mut moment = Vec3::zeros();
    let mut k = 0;
    for sec in robot.sections() {
        let h = sec.length / 16.0;
        for _ in 0..16 {
            for w in weights {
                moment += (pts[k].position() - p0).cross(&(g * sec.mass_per_length * 0.5 * h * w));
                k += 1;
            }
        }
        moment += (pts[k].position() - p0).cross(&(g * sec.base_mass));
        k += 1;
    }
    moment += (sol.tip.translation.vector - p0).cross(&(g * 0.2));
    let weight = (robot.mass() + 0.2) * 9.81;
    assert!((sol.base_force - g * (robot.mass() + 0.2)).norm() < 1e-14 * weight);
    // The RK4 moment carries the integration error of the shape (checked ≤ 1e-11 L) times
    // the weight, and the tip residual (1e-12 EI/L).
    let bound = 1e-10 * weight * robot.length();
    assert!(
        (sol.base_moment - moment).norm() < bound,
        "{} vs {bound}",
        (sol.base_moment - moment).norm()
    );
}

fn gauss_legendre_8() -> ([Real; 8], [Real; 8]) {
    let x = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    let w = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    (
        [-x[3], -x[2], -x[1], -x[0], x[0], x[1], x[2], x[3]],
        [w[3], w[2], w[1], w[0], w[0], w[1], w[2], w[3]],
    )
}
