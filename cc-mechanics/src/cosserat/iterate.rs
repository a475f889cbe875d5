//! The iterations of [`super::solve_cosserat`]: Newton's method in a dogleg trust region
//! with exact Jacobians, Broyden's method for warm steps, continuation in load, and the
//! step-doubling estimate of the integration error.

use super::*;

/// Result of one Newton attempt.
pub(super) struct Outcome {
    pub(super) status: SolveStatus,
    pub(super) y: Vec3,
    pub(super) residual: Real,
    pub(super) iterations: usize,
    pub(super) shot: Option<Shot<0>>,
    /// True when the shooter's recordings belong to `y`.
    pub(super) last_is_best: bool,
    /// `∂m(L⁺)/∂m(0)` at or near `y` (the last one computed), for the next warm start.
    pub(super) jacobian: Option<Matrix3<Real>>,
}

/// Scaled residual `|r| L / EI_min` and the rounding floor it is compared with.
pub(super) fn scaled(problem: &Problem, r: &Vec3) -> Real {
    r.norm() * problem.length / problem.bending_min
}

pub(super) fn floor(problem: &Problem, y: &Vec3) -> Real {
    let l = problem.length;
    64.0 * Real::EPSILON * (problem.total_force.norm() * l * l + y.norm() * l) / problem.bending_min
}

pub(super) fn seeds() -> ([Vec3; 3], [Vec3; 3]) {
    ([Vec3::x(), Vec3::y(), Vec3::z()], [Vec3::zeros(); 3])
}

/// A shot with variational columns: the tip moment residual, its 3 × 3 Jacobian
/// `∂m(L⁺)/∂m(0)`, and the shot.
pub(super) type Shot3 = (Vec3, Matrix3<Real>, Shot<3>);

/// One shot with the 3 × 3 Jacobian `∂m(L⁺)/∂m(0)`.
pub(super) fn shot3(shooter: &mut Shooter<'_>, y: &Vec3) -> Option<Shot3> {
    let (sm, sn) = seeds();
    let shot = shooter.shoot::<3>(y, &sm, &sn, &[], &mut Vec::new()).ok()?;
    let r = shot.end.m;
    let j = Matrix3::from_columns(&[
        shot.end.cols[0].dm,
        shot.end.cols[1].dm,
        shot.end.cols[2].dm,
    ]);
    if !j.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some((r, j, shot))
}

pub(super) fn strip(s: &Shot<3>) -> Shot<0> {
    Shot {
        end: crate::shoot::State {
            p: s.end.p,
            r: s.end.r,
            m: s.end.m,
            cols: [],
        },
        n_end: s.n_end,
    }
}

/// Sets the step counts to what the last shot's curvature asks for: up whenever the rule
/// asks for more, down when it asks for less than half (a far iterate of a cold start must
/// not leave a fine grid behind). Returns true when the counts grew.
pub(super) fn adapt_steps(shooter: &mut Shooter<'_>, settings: &CosseratSettings) -> bool {
    if settings.fixed_steps.is_some() {
        return false;
    }
    let mut grew = false;
    for (i, sec) in shooter.problem.sections.iter().enumerate() {
        let need = refined(
            step_rule(sec.length * shooter.max_u[i], settings),
            shooter.refinement,
            settings,
        );
        if need > shooter.steps[i] {
            shooter.steps[i] = need;
            grew = true;
        } else if 2 * need < shooter.steps[i] {
            shooter.steps[i] = need;
        }
    }
    grew
}

/// True when the last shot's curvature asks for more steps than it had.
pub(super) fn needs_more_steps(shooter: &Shooter<'_>, settings: &CosseratSettings) -> bool {
    settings.fixed_steps.is_none()
        && shooter.problem.sections.iter().enumerate().any(|(i, sec)| {
            refined(
                step_rule(sec.length * shooter.max_u[i], settings),
                shooter.refinement,
                settings,
            ) > shooter.steps[i]
        })
}

/// Initial trust radius, rad-equivalent (a change of base moment `Δm` turns the tip by about
/// `|Δm| L / EI`).
const TRUST_INITIAL: Real = 2.0;
const TRUST_MAX: Real = 100.0;

/// Newton's method on the base moment in a dogleg trust region, in the rotation-scaled
/// variables `ỹ = y L / EI_min` and `r̃ = r L / EI_min` (both rad-equivalent).
pub(super) fn newton(shooter: &mut Shooter<'_>, y0: Vec3, settings: &CosseratSettings) -> Outcome {
    let problem = shooter.problem;
    let sigma = problem.length / problem.bending_min;
    let mut y = y0;
    let mut iterations = 0;
    let fail = |y: Vec3, status, iterations| Outcome {
        status,
        y,
        residual: Real::INFINITY,
        iterations,
        shot: None,
        last_is_best: false,
        jacobian: None,
    };
    let Some(mut cur) = settled_shot(shooter, &y, settings) else {
        return fail(y, SolveStatus::NonFinite, iterations);
    };
    let mut res = scaled(problem, &cur.0);
    let mut radius = TRUST_INITIAL;
    let mut best = Outcome {
        status: SolveStatus::IterationLimit,
        y,
        residual: res,
        iterations,
        shot: Some(strip(&cur.2)),
        last_is_best: true,
        jacobian: Some(cur.1),
    };
    loop {
        let tol = settings.tolerance.max(floor(problem, &y));
        if res <= tol {
            best.status = SolveStatus::Converged;
            best.iterations = iterations;
            return best;
        }
        if iterations >= settings.max_iterations {
            best.status = SolveStatus::IterationLimit;
            best.iterations = iterations;
            return best;
        }
        iterations += 1;
        let r = cur.0 * sigma;
        let j = cur.1;
        let step = dogleg(&j, &r, radius);
        let predicted = 0.5 * r.norm_squared() - 0.5 * (r + j * step).norm_squared();
        let trial = y + step / sigma;
        // Close to the solution a full Newton step lands within the tolerance (quadratic
        // convergence): check that with a shot without variational columns first.
        if res < 1e-5
            && step.norm() < radius
            && let Some(mut done) = value_shot_converged(shooter, &y, &trial, settings)
        {
            done.iterations = iterations;
            done.jacobian = Some(cur.1);
            return done;
        }
        let evaluated = shot3(shooter, &trial);
        let actual = evaluated
            .as_ref()
            .map(|c| 0.5 * r.norm_squared() - 0.5 * (c.0 * sigma).norm_squared());
        let ratio = match actual {
            Some(a) if predicted > 0.0 => a / predicted,
            _ => Real::NEG_INFINITY,
        };
        radius = trust_radius(radius, ratio, step.norm());
        if ratio > 1e-4
            && let Some(c) = evaluated
        {
            y = trial;
            let Some(next) = accept(shooter, settings, y, c, iterations) else {
                best.status = SolveStatus::NonFinite;
                best.iterations = iterations;
                best.last_is_best = false;
                return best;
            };
            (cur, best) = next;
            res = best.residual;
            continue;
        }
        // Rejected: the shooter's recordings are the trial's; the best iterate is `y`.
        best.last_is_best = false;
        if radius <= 1e-14 * (1.0 + (y * sigma).norm()) {
            best.status = if evaluated.is_none() {
                SolveStatus::NonFinite
            } else {
                SolveStatus::Stalled
            };
            best.iterations = iterations;
            return best;
        }
        // Re-shoot the accepted point only when needed: its Jacobian is still `cur`.
    }
}

/// The trust radius after a step of `length` whose actual over predicted decrease was
/// `ratio`: a quarter of the step when the model was poor (< 0.25), doubled (up to
/// `TRUST_MAX`) when it was good (> 0.75) and the step reached the radius.
fn trust_radius(radius: Real, ratio: Real, length: Real) -> Real {
    if ratio < 0.25 {
        0.25 * length
    } else if ratio > 0.75 && length > 0.99 * radius {
        (2.0 * radius).min(TRUST_MAX)
    } else {
        radius
    }
}

/// Accepts the step to `y` whose shot is `c`: re-shoots there when the grid must follow the
/// shape, and returns the current shot with the new best outcome; `None` when that shot is
/// not finite.
fn accept(
    shooter: &mut Shooter<'_>,
    settings: &CosseratSettings,
    y: Vec3,
    c: Shot3,
    iterations: usize,
) -> Option<(Shot3, Outcome)> {
    let cur = if adapt_steps(shooter, settings) {
        shot3(shooter, &y)?
    } else {
        c
    };
    let best = Outcome {
        status: SolveStatus::IterationLimit,
        y,
        residual: scaled(shooter.problem, &cur.0),
        iterations,
        shot: Some(strip(&cur.2)),
        last_is_best: true,
        jacobian: Some(cur.1),
    };
    Some((cur, best))
}

/// The shot with variational columns at `y` after letting the step counts follow the shape
/// (at most 8 refinements); `None` when a shot is not finite.
fn settled_shot(shooter: &mut Shooter<'_>, y: &Vec3, settings: &CosseratSettings) -> Option<Shot3> {
    let mut cur = shot3(shooter, y)?;
    for _ in 0..8 {
        if !adapt_steps(shooter, settings) {
            break;
        }
        cur = shot3(shooter, y)?;
    }
    Some(cur)
}

/// A converged outcome at `trial` when a value-only shot there meets the tolerance (of `y`'s
/// floor or `trial`'s) and the grid needs no more steps; its iteration count and Jacobian
/// are the caller's to fill in.
fn value_shot_converged(
    shooter: &mut Shooter<'_>,
    y: &Vec3,
    trial: &Vec3,
    settings: &CosseratSettings,
) -> Option<Outcome> {
    let problem = shooter.problem;
    let tol = settings.tolerance.max(floor(problem, y));
    let s0 = shooter
        .shoot::<0>(trial, &[], &[], &[], &mut Vec::new())
        .ok()?;
    let residual = scaled(problem, &s0.end.m);
    if residual > tol.max(floor(problem, trial)) || needs_more_steps(shooter, settings) {
        return None;
    }
    Some(Outcome {
        status: SolveStatus::Converged,
        y: *trial,
        residual,
        iterations: 0,
        shot: Some(s0),
        last_is_best: true,
        jacobian: None,
    })
}

/// Most quasi-Newton iterations of a warm step before it hands over to Newton's method.
const BROYDEN_ITERATIONS: usize = 6;

/// A warm step by Broyden's method: value-only shots (no variational columns) from the
/// previous solution's Jacobian `j`, updated by Broyden's rank-one ("good") formula after
/// every step. Along a slowly changing trajectory the Jacobian moves little, so each step
/// cuts the residual by about the Jacobian's relative change; a shot without columns costs
/// about a third of one with them. Returns `None` (and the caller runs Newton's method with
/// exact Jacobians) when a step fails to halve the residual, a shot fails, the step counts
/// no longer fit the shape, or [`BROYDEN_ITERATIONS`] do not converge.
pub(super) fn broyden(
    shooter: &mut Shooter<'_>,
    y0: Vec3,
    j0: Matrix3<Real>,
    settings: &CosseratSettings,
) -> Option<Outcome> {
    let problem = shooter.problem;
    let shoot = |sh: &mut Shooter<'_>, y: &Vec3| {
        sh.shoot::<0>(y, &[], &[], &[], &mut Vec::new())
            .ok()
            .filter(|s| s.end.m.iter().all(|v| v.is_finite()))
    };
    let (mut y, mut j) = (y0, j0);
    let mut shot = shoot(shooter, &y)?;
    let mut res = scaled(problem, &shot.end.m);
    for iterations in 0..=BROYDEN_ITERATIONS {
        let tol = settings.tolerance.max(floor(problem, &y));
        if res <= tol {
            if needs_more_steps(shooter, settings) {
                return None;
            }
            return Some(Outcome {
                status: SolveStatus::Converged,
                y,
                residual: res,
                iterations,
                shot: Some(shot),
                last_is_best: true,
                jacobian: Some(j),
            });
        }
        if iterations == BROYDEN_ITERATIONS {
            break;
        }
        let d = j.lu().solve(&(-shot.end.m))?;
        if !d.iter().all(|v| v.is_finite()) || d.norm_squared() == 0.0 {
            return None;
        }
        let trial = y + d;
        let next = shoot(shooter, &trial)?;
        let r = scaled(problem, &next.end.m);
        if !(r < 0.5 * res || r <= settings.tolerance.max(floor(problem, &trial))) {
            return None;
        }
        // Broyden's update: the secant condition J d = Δr, least change in the Frobenius norm.
        let dr = next.end.m - shot.end.m;
        j += (dr - j * d) * (d.transpose() / d.norm_squared());
        y = trial;
        shot = next;
        res = r;
    }
    None
}

/// The dogleg step of the model `|r + J d|²` within `|d| ≤ radius` (scaled variables).
pub(super) fn dogleg(j: &Matrix3<Real>, r: &Vec3, radius: Real) -> Vec3 {
    let newton = j.lu().solve(&(-r));
    if let Some(n) = newton
        && n.norm() <= radius
        && n.iter().all(|v| v.is_finite())
    {
        return n;
    }
    let g = j.transpose() * r;
    let jg = j * g;
    let gg = g.norm_squared();
    if gg == 0.0 || jg.norm_squared() == 0.0 {
        return Vec3::zeros();
    }
    let cauchy = -g * (gg / jg.norm_squared());
    if cauchy.norm() >= radius {
        return -g * (radius / gg.sqrt());
    }
    match newton {
        Some(n) if n.iter().all(|v| v.is_finite()) => {
            // d = c + τ (n − c) with |d| = radius, τ ∈ [0, 1].
            let dn = n - cauchy;
            let (a, b, c) = (
                dn.norm_squared(),
                2.0 * cauchy.dot(&dn),
                cauchy.norm_squared() - radius * radius,
            );
            let tau = (-b + (b * b - 4.0 * a * c).max(0.0).sqrt()) / (2.0 * a);
            cauchy + dn * tau.clamp(0.0, 1.0)
        }
        _ => cauchy,
    }
}

/// Continuation along the load path: every load and tension scaled by `λ` from 0 (the
/// unloaded rod, base moment exactly zero) to 1, in steps of about one unit of load
/// parameter, each started from the secant prediction of the last two; a failed step is
/// halved. The last step runs on the full problem's `shooter`, so that its recordings are the
/// answer's. Returns the outcome, the Newton iterations and the continuation steps used.
pub(super) fn continuation(
    robot: &ElasticRobot,
    loads: &LoadCase,
    settings: &CosseratSettings,
    shooter: &mut Shooter<'_>,
    alpha: Real,
    cost: &mut (usize, usize),
) -> (Outcome, usize, usize) {
    let mut lambda: Real = 0.0;
    // About DIRECT_COMPRESSIVE units of load parameter per step to begin with.
    let mut delta: Real = (DIRECT_COMPRESSIVE / alpha.max(1.0)).min(1.0);
    let mut y = Vec3::zeros();
    let mut secant: Option<(Vec3, Real)> = None;
    let mut steps = vec![settings.fixed_steps.unwrap_or(settings.min_steps); robot.section_count()];
    // Intermediate equilibria only have to keep the iteration on the branch: solve them to
    // 1e-6 (rad-equivalent) with at most 12 iterations; the last one gets the full treatment.
    let loose = CosseratSettings {
        tolerance: settings.tolerance.max(1e-6),
        max_iterations: settings.max_iterations.min(12),
        ..settings.clone()
    };
    let mut its = 0;
    let mut k = 0;
    while k < settings.max_continuation_steps && delta >= 1e-4 {
        k += 1;
        let target = (lambda + delta).min(1.0);
        let guess = match secant {
            Some((dy, dl)) if dl > 0.0 => y + dy * ((target - lambda) / dl),
            _ => y,
        };
        if target >= 1.0 {
            shooter.steps.clone_from(&steps);
            let o = newton(shooter, guess, settings);
            its += o.iterations;
            if o.status.is_converged() {
                return (o, its, k);
            }
        } else {
            let scaled_loads = loads.scaled(target);
            let problem = Problem::new(robot, &scaled_loads);
            let mut sub = Shooter::new(&problem, steps.clone(), robot.tendon_count());
            sub.exact_columns = false;
            let o = newton(&mut sub, guess, &loose);
            its += o.iterations;
            cost.0 += sub.shots;
            cost.1 += sub.rk_steps;
            if o.status.is_converged() {
                secant = Some((o.y - y, target - lambda));
                lambda = target;
                y = o.y;
                steps.clone_from(&sub.steps);
                if o.iterations <= 4 {
                    delta = (delta * 2.0).min(1.0);
                }
                continue;
            }
        }
        delta *= 0.5;
    }
    shooter.steps.clone_from(&steps);
    let o = newton(shooter, y, settings);
    its += o.iterations;
    (o, its, k)
}

/// Step doubling: `|p_N − p_2N| · 16/15`, the error of the `N`-step tip position, m.
pub(super) fn estimate_error(
    problem: &Problem,
    steps: &[usize],
    y: &Vec3,
    tendons: usize,
    tip: Option<Vec3>,
    cost: &mut (usize, usize),
) -> Real {
    let doubled: Vec<usize> = steps.iter().map(|n| 2 * n).collect();
    cost.0 += 1;
    cost.1 += 2 * steps.iter().sum::<usize>();
    let coarse = match tip {
        Some(p) => Some(p),
        None => {
            cost.0 += 1;
            cost.1 += steps.iter().sum::<usize>();
            let mut a = Shooter::new(problem, steps.to_vec(), tendons);
            a.shoot::<0>(y, &[], &[], &[], &mut Vec::new())
                .ok()
                .map(|s| s.end.p)
        }
    };
    let mut b = Shooter::new(problem, doubled, tendons);
    match (coarse, b.shoot::<0>(y, &[], &[], &[], &mut Vec::new())) {
        (Some(pa), Ok(sb)) => (pa - sb.end.p).norm() * 16.0 / 15.0,
        _ => Real::NAN,
    }
}
