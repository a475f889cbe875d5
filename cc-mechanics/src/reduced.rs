//! Model 2: every section stays a constant-curvature arc; its `(s, κ, φ)` make the generalised
//! forces balance.
//!
//! # The model
//! Section `k` is the twist-free arc of [`cc_kinematics::arc`] in exponential coordinates
//! `q_k = (s, u, v)` (actual length, bending vector `θ (cos φ, sin φ)`), carrying the uniform
//! strains of a Cosserat rod of reference length `L`: `v_z = s / L`, body curvature
//! `(−v, u, 0) / L`. Its elastic energy and the tendons' potential are
//!
//! ```text
//! E_k = L/2 [ EA (s/L − 1)² + EI_x (−v/L − u*_x)² + EI_y (u/L − u*_y)² ],
//! V_t = Σ_i τ_i Σ_{k ∈ span i} (s_k − r_i (u_k cos α_i + v_k sin α_i))     (tendon lengths)
//! ```
//!
//! and every dead external load `(F, M)` at a point `x(q)` riding on the robot does the virtual
//! work `F · δx + M · δω`. Equilibrium is `∇E + ∇V_t = Q(q)`, `Q` the generalised external
//! forces. Gravity of a section acts at its arc's centroid (exact for a uniform arc).
//!
//! # Solution
//! Newton's method with the *exact* Jacobian: `∇²E` is diagonal, `V_t` is linear, and `∂Q/∂q`
//! is assembled from each arc's first and second derivatives (`src/arcdiff.rs`) and the
//! chain's spatial twists `ξ_a = (ω_a, v_a)`: for a load distal to the section of `a`,
//! `Q_a = ω_a · (x × F + M) + v_a · F`, and `∂ξ_a/∂q_b = [ξ_b, ξ_a]` for `b` proximal to `a`. A
//! dead moment has no potential, so the Jacobian need not be symmetric; the merit function is
//! the residual scaled by the elastic stiffness, with a backtracking line search and
//! Levenberg–Marquardt damping when a step fails, and continuation in load as the last resort.
//!
//! # What it cannot represent
//! Shear, varying curvature along a section (a tip force bends a cantilever more at its base)
//! and twist. The twist is reported instead: the torsional moment `t · m(σ)` of the loads
//! distal to each point, integrated as `ψ_k = ∫ t·m / GJ dσ` per section
//! ([`ArcSolution::twist`]).

use cc_kinematics::nalgebra::{DMatrix, DVector, Matrix3};
use cc_kinematics::{ArcParams, ExpCoords, Pose, Real, Vec3};
use serde::{Deserialize, Serialize};

use crate::arcdiff::{ArcDerivs, centroid, vee};
use crate::cosserat::SolveStatus;
use crate::error::MechanicsError;
use crate::load::{LoadCase, Location};
use crate::predict::{HISTORY, predict};
use crate::robot::ElasticRobot;

/// Settings of [`solve_arcs`]. Every field states its unit and default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArcSettings {
    /// Newton iterations (default: `50`).
    pub max_iterations: usize,
    /// Converged when every residual, divided by its elastic stiffness (`r_s / (EA/L) / L`,
    /// `r_u / (EI/L)`, …), is below this: a rotation (rad) or relative length (default: `1e-10`).
    pub tolerance: Real,
    /// Fall back to continuation in load when Newton fails (default: `true`).
    pub continuation: bool,
}

impl Default for ArcSettings {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            tolerance: 1e-10,
            continuation: true,
        }
    }
}

/// An equilibrium of the constant-curvature model.
///
/// Frames: world. Units: m, rad, N m.
#[derive(Clone, Debug, PartialEq)]
#[must_use]
pub struct ArcSolution {
    /// How the solve ended.
    pub status: SolveStatus,
    /// Newton iterations (continuation included).
    pub iterations: usize,
    /// Largest scaled residual (see [`ArcSettings::tolerance`]).
    pub residual: Real,
    /// The arcs, base first, in exponential coordinates (actual lengths).
    pub config: Vec<ExpCoords>,
    /// Tool frame, world frame.
    pub tip: Pose,
    /// Tip plate of every section, world frame.
    pub tip_plates: Vec<Pose>,
    /// Tendon lengths along their spans, m.
    pub tendon_lengths: Vec<Real>,
    /// The twist each section would take and the arcs cannot: `∫ t · m / GJ dσ`, rad.
    pub twist: Vec<Real>,
    /// The largest torsional moment `|t · m|` along each section, N m.
    pub torsion_max: Vec<Real>,
    /// What the next warm start reuses (private).
    warm: ArcWarm,
}

/// The Jacobian at the solution (exact from Newton, or Broyden-updated) and the last
/// configurations, latest first, for the next warm start.
#[derive(Clone, Debug, Default, PartialEq)]
struct ArcWarm {
    jacobian: Option<DMatrix<Real>>,
    history: Vec<Vec<Real>>,
}

impl ArcSolution {
    /// True when the solve converged.
    pub fn converged(&self) -> bool {
        self.status.is_converged()
    }

    /// The arcs as `(s, κ, φ)` (κ ≥ 0).
    pub fn arcs(&self) -> Vec<ArcParams> {
        self.config.iter().map(ExpCoords::to_arc).collect()
    }

    /// `∂(tip)/∂τ` at this equilibrium of `loads`: 6 × tendons, rows the tool frame's
    /// position (m/N) and its world rotation vector (rad/N), as
    /// [`crate::CosseratSolution::tension_sensitivity`] gives for the Cosserat model.
    ///
    /// By implicit differentiation of the equilibrium `r(q, τ) = 0` ([`arc_residual`]):
    /// `∂q/∂τ = −(∂r/∂q)⁻¹ ∂r/∂τ`. The residual is affine in the tensions at a fixed
    /// configuration (the tendons' potential is `Σ τ_i l_i(q)`), so `∂r/∂τ_i` is the
    /// difference of two residuals with tension `i` at 1 N and at 0, exact but for rounding;
    /// and the tip's rows of `∂(tip)/∂q` are the generalised forces of a unit tip force
    /// (position rows) and of a unit tip moment (rotation rows), by virtual work. No finite
    /// differences.
    ///
    /// # Errors
    /// As [`arc_residual`]. A singular equilibrium Jacobian (a buckling point) gives
    /// infinite entries rather than an error.
    pub fn tension_sensitivity(
        &self,
        robot: &ElasticRobot,
        loads: &LoadCase,
    ) -> Result<DMatrix<Real>, MechanicsError> {
        let nt = robot.tendon_count();
        let at = arc_residual(robot, loads, &self.config)?;
        let n = at.residual.len();
        let unloaded = LoadCase::tensions(&vec![0.0; nt]);
        let r0 = arc_residual(robot, &unloaded, &self.config)?.residual;
        let mut dr_dtau = DMatrix::zeros(n, nt);
        for i in 0..nt {
            let mut t = vec![0.0; nt];
            t[i] = 1.0;
            let ri = arc_residual(robot, &LoadCase::tensions(&t), &self.config)?.residual;
            dr_dtau.set_column(i, &(ri - &r0));
        }
        let mut tip_jacobian = DMatrix::zeros(6, n);
        for row in 0..6 {
            let mut e = Vec3::zeros();
            e[row % 3] = 1.0;
            let (force, moment) = if row < 3 {
                (e, Vec3::zeros())
            } else {
                (Vec3::zeros(), e)
            };
            let unit = unloaded
                .clone()
                .with_wrench(crate::load::PointWrench::at_tip(force, moment));
            let q = arc_residual(robot, &unit, &self.config)?.generalized_forces;
            tip_jacobian.set_row(row, &q.transpose());
        }
        let Some(dq) = at.jacobian.lu().solve(&dr_dtau) else {
            return Ok(DMatrix::from_element(6, nt, Real::INFINITY));
        };
        Ok(-(tip_jacobian * dq))
    }
}

/// How a load rides on the chain.
#[derive(Clone, Copy, Debug)]
enum Attach {
    /// At `offset` in the tip-plate frame of the section.
    Plate(Vec3),
    /// At reference fraction `f` of the section, `offset` in the body frame there.
    Along(Real, Vec3),
    /// At the arc's centroid (the section's distributed weight).
    Centroid,
}

#[derive(Clone, Copy, Debug)]
struct Load {
    section: usize,
    attach: Attach,
    force: Vec3,
    moment: Vec3,
}

/// The compiled problem: per-section stiffness diagonal and unloaded coordinates, tendon
/// gradients, and the loads.
#[derive(Clone, Debug)]
struct Model {
    n: usize,
    lengths: Vec<Real>,
    /// `∇²E` diagonal, per variable.
    k: Vec<Real>,
    /// Unloaded coordinates `(L, L u*_y, −L u*_x)`.
    q0: Vec<Real>,
    /// `∇V_t`, constant.
    tendon_gradient: Vec<Real>,
    loads: Vec<Load>,
    torsion: Vec<Real>,
    connectors: Vec<Pose>,
    base: Pose,
}

impl Model {
    fn new(robot: &ElasticRobot, loads: &LoadCase) -> Result<Self, MechanicsError> {
        if robot.tendons().iter().any(|t| t.angle_rate != 0.0) {
            return Err(MechanicsError::Unsupported {
                model: "constant-curvature",
                what: "helical tendons (angle_rate ≠ 0)",
            });
        }
        let secs = robot.sections();
        let n = secs.len();
        let mut k = Vec::with_capacity(3 * n);
        let mut q0 = Vec::with_capacity(3 * n);
        for s in secs {
            let l = s.length;
            k.extend([
                s.stiffness.axial / l,
                s.stiffness.bending_y / l,
                s.stiffness.bending_x / l,
            ]);
            q0.extend([l, l * s.precurvature[1], -l * s.precurvature[0]]);
        }
        let mut tendon_gradient = vec![0.0; 3 * n];
        for (t, route) in robot.tendons().iter().enumerate() {
            let tau = loads.tensions[t];
            let (sin, cos) = route.angle.sin_cos();
            for sec in route.first_section..=route.last_section {
                tendon_gradient[3 * sec] += tau;
                tendon_gradient[3 * sec + 1] -= tau * route.radius * cos;
                tendon_gradient[3 * sec + 2] -= tau * route.radius * sin;
            }
        }
        let g = loads.gravity;
        let mut list = Vec::new();
        let connector_of = |i: usize| secs[i].connector;
        let mut at = |loc: &Location, force: Vec3, moment: Vec3, offset: Vec3| match *loc {
            Location::Tip => {
                let c = connector_of(n - 1);
                list.push(Load {
                    section: n - 1,
                    attach: Attach::Plate(c.translation.vector + c.rotation * offset),
                    force,
                    moment,
                });
            }
            Location::SectionEnd { section } => list.push(Load {
                section,
                attach: Attach::Plate(offset),
                force,
                moment,
            }),
            Location::Along { section, s } => list.push(Load {
                section,
                attach: Attach::Along(s / secs[section].length, offset),
                force,
                moment,
            }),
        };
        for w in &loads.wrenches {
            at(&w.location, w.force, w.moment, w.offset);
        }
        for m in &loads.masses {
            at(&m.location, g * m.mass, Vec3::zeros(), m.offset);
        }
        for (i, s) in secs.iter().enumerate() {
            if s.mass_per_length > 0.0 {
                list.push(Load {
                    section: i,
                    attach: Attach::Centroid,
                    force: g * (s.mass_per_length * s.length),
                    moment: Vec3::zeros(),
                });
            }
            // A section's base mass sits on the previous connector's far end.
            if i > 0 && s.base_mass > 0.0 {
                let c = connector_of(i - 1);
                list.push(Load {
                    section: i - 1,
                    attach: Attach::Plate(c.translation.vector),
                    force: g * s.base_mass,
                    moment: Vec3::zeros(),
                });
            }
        }
        Ok(Self {
            n,
            lengths: secs.iter().map(|s| s.length).collect(),
            k,
            q0,
            tendon_gradient,
            loads: list,
            torsion: secs.iter().map(|s| s.stiffness.torsion).collect(),
            connectors: secs.iter().map(|s| s.connector).collect(),
            base: *robot.base(),
        })
    }

    /// Loads scaled by `lambda` (continuation): tensions through the tendon gradient.
    fn scaled(&self, lambda: Real) -> Self {
        let mut m = self.clone();
        for g in &mut m.tendon_gradient {
            *g *= lambda;
        }
        for l in &mut m.loads {
            l.force *= lambda;
            l.moment *= lambda;
        }
        m
    }
}

/// Forward kinematics with everything the residual and its Jacobian need.
struct Chain {
    /// Section base frames (R, p), world.
    bases: Vec<(Matrix3<Real>, Vec3)>,
    arcs: Vec<ArcDerivs>,
    /// World spatial twists of each variable `(ω, v)` and their same-section derivatives.
    omega: Vec<Vec3>,
    vel: Vec<Vec3>,
    domega: Vec<[Vec3; 3]>,
    dvel: Vec<[Vec3; 3]>,
    plates: Vec<Pose>,
    tip: Pose,
}

fn chain(model: &Model, q: &[Real], second: bool) -> Chain {
    let n = model.n;
    let mut bases = Vec::with_capacity(n);
    let mut arcs = Vec::with_capacity(n);
    let mut omega = Vec::with_capacity(3 * n);
    let mut vel = Vec::with_capacity(3 * n);
    let mut domega = Vec::with_capacity(3 * n);
    let mut dvel = Vec::with_capacity(3 * n);
    let mut plates = Vec::with_capacity(n);
    let mut rb = *model.base.rotation.matrix();
    let mut pb = model.base.translation.vector;
    for k in 0..n {
        let d = ArcDerivs::with_order(q[3 * k], q[3 * k + 1], q[3 * k + 2], second);
        let rt = d.r.transpose();
        for a in 0..3 {
            // R does not depend on s: ω_s = 0 and every rotation derivative with s vanishes.
            let wl = if a == 0 {
                Vec3::zeros()
            } else {
                vee(&(d.dr[a] * rt))
            };
            let vl = d.dp[a] - wl.cross(&d.p);
            let w = rb * wl;
            omega.push(w);
            vel.push(rb * vl + pb.cross(&w));
            let mut dw = [Vec3::zeros(); 3];
            let mut dv = [Vec3::zeros(); 3];
            for b in (0..3).filter(|_| second) {
                let dwl = if a == 0 || b == 0 {
                    Vec3::zeros()
                } else {
                    vee(&(d.ddr[a][b] * rt + d.dr[a] * d.dr[b].transpose()))
                };
                let dvl = d.ddp[a][b] - dwl.cross(&d.p) - wl.cross(&d.dp[b]);
                dw[b] = rb * dwl;
                dv[b] = rb * dvl + pb.cross(&dw[b]);
            }
            domega.push(dw);
            dvel.push(dv);
        }
        bases.push((rb, pb));
        let re = rb * d.r;
        let pe = pb + rb * d.p;
        plates.push(Pose::from_parts(
            pe.into(),
            cc_kinematics::nalgebra::Rotation3::from_matrix_unchecked(re),
        ));
        let c = &model.connectors[k];
        pb = pe + re * c.translation.vector;
        rb = re * c.rotation.matrix();
        arcs.push(d);
    }
    let tip = Pose::from_parts(
        pb.into(),
        cc_kinematics::nalgebra::Rotation3::from_matrix_unchecked(rb),
    );
    Chain {
        bases,
        arcs,
        omega,
        vel,
        domega,
        dvel,
        plates,
        tip,
    }
}

/// A load's local point `y` (section base frame) with derivatives, and the rotation rate of
/// the body it rides on (`ω^y_a`, local) with its derivatives.
struct LocalPoint {
    y: Vec3,
    dy: [Vec3; 3],
    ddy: [[Vec3; 3]; 3],
    w: [Vec3; 3],
    dw: [[Vec3; 3]; 3],
}

fn local_point(load: &Load, q: &[Real], arc: &ArcDerivs, second: bool) -> LocalPoint {
    let k = load.section;
    let from = |d: &ArcDerivs, f: Real, off: &Vec3| {
        let rt = d.r.transpose();
        let y = d.p + d.r * off;
        let dy = [0, 1, 2].map(|a| (d.dp[a] + d.dr[a] * off) * f);
        let w = [0, 1, 2].map(|a| vee(&(d.dr[a] * rt)) * f);
        if !second {
            let zero = [[Vec3::zeros(); 3]; 3];
            return LocalPoint {
                y,
                dy,
                ddy: zero,
                w,
                dw: zero,
            };
        }
        let ddy = [0, 1, 2].map(|a| [0, 1, 2].map(|b| (d.ddp[a][b] + d.ddr[a][b] * off) * (f * f)));
        let dw = [0, 1, 2].map(|a| {
            [0, 1, 2].map(|b| vee(&(d.ddr[a][b] * rt + d.dr[a] * d.dr[b].transpose())) * (f * f))
        });
        LocalPoint { y, dy, ddy, w, dw }
    };
    match load.attach {
        Attach::Plate(off) => from(arc, 1.0, &off),
        Attach::Along(f, off) => {
            let d = ArcDerivs::with_order(f * q[3 * k], f * q[3 * k + 1], f * q[3 * k + 2], second);
            from(&d, f, &off)
        }
        Attach::Centroid => LocalPoint {
            y: arc.centroid,
            dy: arc.dcentroid,
            ddy: arc.ddcentroid,
            w: [Vec3::zeros(); 3],
            dw: [[Vec3::zeros(); 3]; 3],
        },
    }
}

/// Generalised external forces `Q` and their Jacobian `∂Q/∂q` (see the module docs).
fn external(
    model: &Model,
    q: &[Real],
    ch: &Chain,
    with_jacobian: bool,
) -> (DVector<Real>, DMatrix<Real>) {
    let nv = 3 * model.n;
    let mut qf = DVector::zeros(nv);
    let mut h = if with_jacobian {
        DMatrix::zeros(nv, nv)
    } else {
        DMatrix::zeros(0, 0)
    };
    for load in &model.loads {
        let k = load.section;
        let (rb, pb) = ch.bases[k];
        let lp = local_point(load, q, &ch.arcs[k], with_jacobian);
        let x = pb + rb * lp.y;
        let (f, m) = (load.force, load.moment);
        let wm = x.cross(&f) + m;
        let prox = 3 * k; // variables of sections proximal to the load
        for a in 0..prox {
            qf[a] += ch.omega[a].dot(&wm) + ch.vel[a].dot(&f);
        }
        let dyw: [Vec3; 3] = lp.dy.map(|d| rb * d);
        let ww: [Vec3; 3] = lp.w.map(|w| rb * w);
        for a in 0..3 {
            qf[prox + a] += f.dot(&dyw[a]) + m.dot(&ww[a]);
        }
        if !with_jacobian {
            continue;
        }
        for a in 0..prox {
            let (wa, va) = (ch.omega[a], ch.vel[a]);
            for b in 0..prox {
                let (wb, vb) = (ch.omega[b], ch.vel[b]);
                let sec_a = a / 3;
                let sec_b = b / 3;
                let mut t = 0.0;
                if sec_b < sec_a {
                    t += wb.cross(&wa).dot(&wm) + (wb.cross(&va) - wa.cross(&vb)).dot(&f);
                } else if sec_b == sec_a {
                    t += ch.domega[a][b % 3].dot(&wm) + ch.dvel[a][b % 3].dot(&f);
                }
                t += wa.dot(&(vb + wb.cross(&x)).cross(&f));
                h[(a, b)] += t;
            }
            for b in 0..3 {
                h[(a, prox + b)] += wa.dot(&dyw[b].cross(&f));
            }
        }
        for a in 0..3 {
            for b in 0..prox {
                let wb = ch.omega[b];
                h[(prox + a, b)] += f.dot(&wb.cross(&dyw[a])) + m.dot(&wb.cross(&ww[a]));
            }
            for b in 0..3 {
                h[(prox + a, prox + b)] += f.dot(&(rb * lp.ddy[a][b])) + m.dot(&(rb * lp.dw[a][b]));
            }
        }
    }
    (qf, h)
}

/// Residual `∇E + ∇V_t − Q` and, optionally, its Jacobian.
fn residual(
    model: &Model,
    q: &[Real],
    with_jacobian: bool,
) -> (DVector<Real>, Option<DMatrix<Real>>, Chain) {
    let ch = chain(model, q, with_jacobian);
    let (qf, hq) = external(model, q, &ch, with_jacobian);
    let nv = 3 * model.n;
    let r = DVector::from_fn(nv, |i, _| {
        model.k[i] * (q[i] - model.q0[i]) + model.tendon_gradient[i] - qf[i]
    });
    let j = with_jacobian.then(|| {
        let mut j = -hq;
        for i in 0..nv {
            j[(i, i)] += model.k[i];
        }
        j
    });
    (r, j, ch)
}

/// Residual divided by the elastic stiffness (and by L for lengths): dimensionless.
fn scaled(model: &Model, r: &DVector<Real>) -> DVector<Real> {
    DVector::from_fn(r.len(), |i, _| {
        let l = if i % 3 == 0 {
            model.lengths[i / 3]
        } else {
            1.0
        };
        r[i] / (model.k[i] * l)
    })
}

struct Attempt {
    status: SolveStatus,
    q: Vec<Real>,
    residual: Real,
    iterations: usize,
    /// The Jacobian at `q` when converged (for the next warm start).
    jacobian: Option<DMatrix<Real>>,
}

fn newton(model: &Model, q0: &[Real], settings: &ArcSettings) -> Attempt {
    let mut q = q0.to_vec();
    let (mut r, mut j, _) = residual(model, &q, true);
    let mut res = scaled(model, &r).amax();
    let nv = q.len();
    for it in 0..settings.max_iterations {
        if !res.is_finite() {
            return Attempt {
                status: SolveStatus::NonFinite,
                q,
                residual: res,
                iterations: it,
                jacobian: None,
            };
        }
        if res <= settings.tolerance {
            return Attempt {
                status: SolveStatus::Converged,
                q,
                residual: res,
                iterations: it,
                jacobian: j,
            };
        }
        let jac = j.take().unwrap_or_else(|| DMatrix::zeros(nv, nv));
        let merit = 0.5 * scaled(model, &r).norm_squared();
        let mut accepted = None;
        // Newton first, then Levenberg–Marquardt with the elastic diagonal as the metric; each
        // trial is evaluated with its Jacobian, which the next iteration needs when it is taken.
        'damping: for mu in [0.0, 1e-4, 1e-2, 1.0, 1e2, 1e4] {
            let mut a = jac.clone();
            for i in 0..nv {
                a[(i, i)] += mu * model.k[i];
            }
            let Some(step) = a.lu().solve(&(-&r)) else {
                continue;
            };
            if !step.iter().all(|v| v.is_finite()) {
                continue;
            }
            let mut alpha = 1.0;
            for _ in 0..20 {
                let trial: Vec<Real> = q
                    .iter()
                    .zip(step.iter())
                    .map(|(a, b)| a + alpha * b)
                    .collect();
                let (rt, jt, _) = residual(model, &trial, true);
                let mt = 0.5 * scaled(model, &rt).norm_squared();
                if mt.is_finite() && mt <= (1.0 - 1e-4 * alpha) * merit {
                    accepted = Some((trial, rt, jt));
                    break 'damping;
                }
                alpha *= 0.5;
            }
        }
        let Some((nq, nr, nj)) = accepted else {
            return Attempt {
                status: SolveStatus::Stalled,
                q,
                residual: res,
                iterations: it,
                jacobian: None,
            };
        };
        q = nq;
        r = nr;
        j = nj;
        res = scaled(model, &r).amax();
    }
    let status = if res <= settings.tolerance {
        SolveStatus::Converged
    } else {
        SolveStatus::IterationLimit
    };
    Attempt {
        status,
        q,
        residual: res,
        iterations: settings.max_iterations,
        jacobian: j,
    }
}

/// Most quasi-Newton iterations of a warm solve before it hands over to Newton's method.
const BROYDEN_ITERATIONS: usize = 6;

/// A warm solve by Broyden's method from the previous solution's Jacobian `j`: residuals
/// without their Jacobian (first derivatives of the arcs only), the Jacobian updated by the
/// rank-one secant formula. `None` (Newton's method takes over) when a step fails to halve
/// the residual or [`BROYDEN_ITERATIONS`] do not converge. Returns the attempt and the chain
/// of its last evaluation.
fn broyden(
    model: &Model,
    q0: DVector<Real>,
    mut j: DMatrix<Real>,
    settings: &ArcSettings,
) -> Option<(Attempt, Chain)> {
    let mut q = q0;
    let (mut r, _, mut ch) = residual(model, q.as_slice(), false);
    let mut res = scaled(model, &r).amax();
    for iterations in 0..=BROYDEN_ITERATIONS {
        if !res.is_finite() {
            return None;
        }
        if res <= settings.tolerance {
            let att = Attempt {
                status: SolveStatus::Converged,
                q: q.iter().copied().collect(),
                residual: res,
                iterations,
                jacobian: Some(j),
            };
            return Some((att, ch));
        }
        if iterations == BROYDEN_ITERATIONS {
            break;
        }
        let d = j.clone().lu().solve(&(-&r))?;
        let dd = d.norm_squared();
        if !d.iter().all(|v| v.is_finite()) || dd == 0.0 {
            return None;
        }
        let trial = &q + &d;
        let (rt, _, cht) = residual(model, trial.as_slice(), false);
        let rest = scaled(model, &rt).amax();
        if !(rest < 0.5 * res || rest <= settings.tolerance) {
            return None;
        }
        let dr = &rt - &r;
        let jd = &j * &d;
        j += (dr - jd) * (d.transpose() / dd);
        q = trial;
        r = rt;
        ch = cht;
        res = rest;
    }
    None
}

/// Solves the constant-curvature model for a robot under a load case.
///
/// `warm` is a previous solution of the same robot: its arcs, extrapolated along the
/// trajectory of the solutions before it, and its Jacobian start Broyden's method on
/// residuals without Jacobians (Newton's method takes over if a step fails to halve the
/// residual). Without it the start is the exact tendon-only equilibrium (the energy is
/// quadratic without external loads).
///
/// # Errors
/// The load case ([`LoadCase::validate`]), [`MechanicsError::Unsupported`] for helical tendons,
/// [`MechanicsError::WarmStart`] for a warm start of another robot, and
/// [`MechanicsError::Parameter`] for bad settings.
///
/// # Example
/// ```
/// use cc_mechanics::{ArcSettings, ElasticRobot, LoadCase, solve_arcs};
///
/// let robot = ElasticRobot::origami_gen2();
/// // 5 N on tendon 1 (90°): the module shortens and bends toward +y.
/// let sol = solve_arcs(&robot, &LoadCase::tensions(&[5.0, 0.0, 0.0]), &ArcSettings::default(), None)?;
/// assert!(sol.converged());
/// let arc = sol.arcs()[0];
/// assert!(arc.length < 0.18 && (arc.bend_direction - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
/// # Ok::<(), cc_mechanics::MechanicsError>(())
/// ```
pub fn solve_arcs(
    robot: &ElasticRobot,
    loads: &LoadCase,
    settings: &ArcSettings,
    warm: Option<&ArcSolution>,
) -> Result<ArcSolution, MechanicsError> {
    loads.validate(robot)?;
    if settings.max_iterations == 0 {
        return Err(MechanicsError::parameter(
            "max_iterations",
            0.0,
            "must be at least 1",
        ));
    }
    cc_kinematics::param::positive("tolerance", settings.tolerance)?;
    if let Some(w) = warm
        && w.config.len() != robot.section_count()
    {
        return Err(MechanicsError::WarmStart {
            expected: robot.section_count(),
            got: w.config.len(),
        });
    }
    let model = Model::new(robot, loads)?;
    let start: Vec<Real> = match warm {
        Some(w) => w.config.iter().flat_map(|e| [e.length, e.u, e.v]).collect(),
        None => tendon_only(&model),
    };
    let quasi = warm.and_then(|w| {
        let j = w.warm.jacobian.clone()?;
        let h: Vec<&[Real]> = w.warm.history.iter().map(|v| v.as_slice()).collect();
        let q0 = DVector::from_vec(predict(&h)?);
        broyden(&model, q0, j, settings)
    });
    let (mut att, mut last_chain) = match quasi {
        Some((a, ch)) => (a, Some(ch)),
        None => (newton(&model, &start, settings), None),
    };
    let mut iterations = att.iterations;
    if !att.status.is_converged() && settings.continuation {
        let (fin, used) = continuation(&model, settings);
        iterations += used;
        if let Some(fin) = fin.filter(|f| f.status.is_converged() || f.residual < att.residual) {
            att = fin;
            last_chain = None;
        }
    }
    let ch = match last_chain {
        Some(ch) => ch,
        None => residual(&model, &att.q, false).2,
    };
    let config: Vec<ExpCoords> = att
        .q
        .chunks(3)
        .map(|c| ExpCoords::new(c[0], c[1], c[2]))
        .collect();
    let tendon_lengths = tendon_lengths(robot, &config);
    let (twist, torsion_max) = torsion(&model, &att.q, &ch);
    let mut history = Vec::with_capacity(HISTORY);
    history.push(att.q.clone());
    if let Some(w) = warm {
        history.extend(w.warm.history.iter().take(HISTORY - 1).cloned());
    }
    Ok(ArcSolution {
        warm: ArcWarm {
            jacobian: att.jacobian.take().filter(|_| att.status.is_converged()),
            history,
        },
        status: att.status,
        iterations,
        residual: att.residual,
        tip: ch.tip,
        tip_plates: ch.plates,
        config,
        tendon_lengths,
        twist,
        torsion_max,
    })
}

/// Continuation in load from the tendon-only arcs: Newton on the load scaled by `λ`, `λ`
/// raised from 0 to 1 in steps that double after a success and halve after a failure (down
/// to 1e-4), then Newton on the full load. Returns that last attempt (if `λ` reached 1) and
/// the iterations used.
fn continuation(model: &Model, settings: &ArcSettings) -> (Option<Attempt>, usize) {
    let mut q = tendon_only(model);
    let mut iterations = 0;
    let mut lambda: Real = 0.0;
    let mut delta: Real = 0.25;
    while lambda < 1.0 && delta > 1e-4 {
        let target = (lambda + delta).min(1.0);
        let sub = newton(&model.scaled(target), &q, settings);
        iterations += sub.iterations;
        if sub.status.is_converged() {
            q = sub.q;
            lambda = target;
            delta = (2.0 * delta).min(1.0);
        } else {
            delta *= 0.5;
        }
    }
    if lambda < 1.0 {
        return (None, iterations);
    }
    let fin = newton(model, &q, settings);
    iterations += fin.iterations;
    (Some(fin), iterations)
}

/// The length of every tendon along its span for arcs `config` (the default routing's
/// length `s − r (u cos α + v sin α)` per section), m.
fn tendon_lengths(robot: &ElasticRobot, config: &[ExpCoords]) -> Vec<Real> {
    robot
        .tendons()
        .iter()
        .map(|t| {
            let (sin, cos) = t.angle.sin_cos();
            (t.first_section..=t.last_section)
                .map(|k| {
                    let e = &config[k];
                    e.length - t.radius * (e.u * cos + e.v * sin)
                })
                .sum()
        })
        .collect()
}

/// The tendon tensions (N) that hold the given arcs in equilibrium without any external load:
/// the exact inverse of the reduced model's tendon-only equilibrium, `∇V_t(τ) = −∇E(q)`, a
/// linear system with one equation per section variable and one unknown per tendon, solved
/// in the least-squares sense (exactly when it is square and regular, as for the origami
/// modules and the benchmark robot). How a tension-controlled robot realises a kinematic
/// (constant-curvature) configuration when it ignores its load.
///
/// Tensions come out negative where the arcs need a tendon to push (too little compression
/// for the bend asked); the caller decides (clamp, or refuse the configuration). Returns
/// `None` when the system is rank-deficient (no tendons, or fewer independent directions
/// than the arcs need).
///
/// # Errors
/// [`MechanicsError::WarmStart`] for a configuration of the wrong length,
/// [`MechanicsError::Unsupported`] for helical tendons.
///
/// # Example
/// ```
/// use cc_mechanics::{ArcSettings, ElasticRobot, LoadCase, solve_arcs, unloaded_tensions};
/// use cc_kinematics::ArcParams;
///
/// let robot = ElasticRobot::origami_gen2();
/// let arc = ArcParams::new(0.14, 1.0, 0.7);
/// let t = unloaded_tensions(&robot, &[arc.to_exp()])?.expect("three independent tendons");
/// assert!(t.iter().all(|&x| x >= 0.0));
/// let back = solve_arcs(&robot, &LoadCase::tensions(&t), &ArcSettings::default(), None)?;
/// let got = back.arcs()[0];
/// assert!((got.length - 0.14).abs() < 1e-12 && (got.curvature - 1.0).abs() < 1e-10);
/// // More bend at that length would need a tendon to push (the module's bending stiffness,
/// // see `presets`, is that of Fig. 2.7):
/// let t = unloaded_tensions(&robot, &[ArcParams::new(0.14, 3.0, 0.7).to_exp()])?.expect("square");
/// assert!(t.iter().any(|&x| x < 0.0));
/// # Ok::<(), cc_mechanics::MechanicsError>(())
/// ```
pub fn unloaded_tensions(
    robot: &ElasticRobot,
    config: &[ExpCoords],
) -> Result<Option<Vec<Real>>, MechanicsError> {
    if config.len() != robot.section_count() {
        return Err(MechanicsError::WarmStart {
            expected: robot.section_count(),
            got: config.len(),
        });
    }
    let zero = LoadCase::tensions(&vec![0.0; robot.tendon_count()]);
    let model = Model::new(robot, &zero)?;
    let nv = 3 * model.n;
    let nt = robot.tendon_count();
    if nt == 0 {
        return Ok(None);
    }
    // Column t: ∂V_t/∂q per unit tension of tendon t.
    let mut a = DMatrix::zeros(nv, nt);
    for (t, route) in robot.tendons().iter().enumerate() {
        let (sin, cos) = route.angle.sin_cos();
        for sec in route.first_section..=route.last_section {
            a[(3 * sec, t)] = 1.0;
            a[(3 * sec + 1, t)] = -route.radius * cos;
            a[(3 * sec + 2, t)] = -route.radius * sin;
        }
    }
    let q: Vec<Real> = config.iter().flat_map(|e| [e.length, e.u, e.v]).collect();
    let rhs = DVector::from_fn(nv, |i, _| -model.k[i] * (q[i] - model.q0[i]));
    let svd = a.svd(true, true);
    let smax = svd.singular_values.max();
    if svd.rank(1e-12 * smax) < nt.min(nv) {
        return Ok(None);
    }
    Ok(svd
        .solve(&rhs, 1e-12 * smax)
        .ok()
        .map(|x| x.iter().copied().collect()))
}

/// The tendon-only equilibrium: `K (q − q0) + ∇V_t = 0`.
fn tendon_only(model: &Model) -> Vec<Real> {
    (0..3 * model.n)
        .map(|i| model.q0[i] - model.tendon_gradient[i] / model.k[i])
        .collect()
}

/// Twist per section, `∫ t · m / GJ dσ`, and the largest `|t · m|`, by 5-point Gauss–Legendre
/// on every stretch between point loads.
fn torsion(model: &Model, q: &[Real], ch: &Chain) -> (Vec<Real>, Vec<Real>) {
    let gauss: [(Real, Real); 5] = [
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.0, 0.568_888_888_888_888_9),
        (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    // World point and force/moment of every load.
    let placed: Vec<(usize, Real, Vec3, Vec3, Vec3, bool)> = model
        .loads
        .iter()
        .map(|l| {
            let (rb, pb) = ch.bases[l.section];
            let lp = local_point(l, q, &ch.arcs[l.section], false);
            let f = match l.attach {
                Attach::Along(f, _) => f,
                _ => 1.0,
            };
            (
                l.section,
                f,
                pb + rb * lp.y,
                l.force,
                l.moment,
                matches!(l.attach, Attach::Centroid),
            )
        })
        .collect();
    let mut twist = vec![0.0; model.n];
    let mut tmax = vec![0.0; model.n];
    for k in 0..model.n {
        let l = model.lengths[k];
        let (rb, pb) = ch.bases[k];
        let mut cuts: Vec<Real> = vec![0.0, 1.0];
        cuts.extend(
            placed
                .iter()
                .filter(|p| p.0 == k && !p.5 && p.1 < 1.0)
                .map(|p| p.1),
        );
        cuts.sort_by(Real::total_cmp);
        for w in cuts.windows(2) {
            let (f0, f1) = (w[0], w[1]);
            if f1 <= f0 {
                continue;
            }
            for (x, wt) in gauss {
                let f = 0.5 * (f0 + f1) + 0.5 * (f1 - f0) * x;
                let sub =
                    ExpCoords::new(f * q[3 * k], f * q[3 * k + 1], f * q[3 * k + 2]).transform();
                let point = pb + rb * sub.translation.vector;
                let tangent = rb * sub.rotation.matrix().column(2);
                let mut m = Vec3::zeros();
                for &(sec, fl, x_l, force, moment, is_weight) in &placed {
                    if is_weight && sec == k {
                        // The weight of the section's distal part [f, 1] at its centroid.
                        let prox = centroid(f * q[3 * k], f * q[3 * k + 1], f * q[3 * k + 2]);
                        let distal = (ch.arcs[k].centroid - prox * f) / (1.0 - f).max(1e-300);
                        let at = pb + rb * distal;
                        m += (at - point).cross(&(force * (1.0 - f)));
                    } else if sec > k || (sec == k && fl > f) {
                        m += (x_l - point).cross(&force) + moment;
                    }
                }
                let t = tangent.dot(&m);
                tmax[k] = Real::max(tmax[k], t.abs());
                twist[k] += 0.5 * (f1 - f0) * l * wt * t / model.torsion[k];
            }
        }
    }
    (twist, tmax)
}

/// The reduced model's equilibrium equations at a configuration: the raw map [`solve_arcs`]
/// iterates on, for tests and for callers who drive their own solver.
#[derive(Clone, Debug, PartialEq)]
pub struct ArcResidual {
    /// `∇E + ∇V_t − Q`, per variable `(s, u, v)` of each section: N for `s`, N m for `u`, `v`.
    pub residual: DVector<Real>,
    /// Its exact Jacobian (not symmetric when point moments load the robot).
    pub jacobian: DMatrix<Real>,
    /// The generalised external forces `Q` (virtual work of every dead load per variable).
    pub generalized_forces: DVector<Real>,
    /// Elastic energy plus tendon potential minus the work of the dead *forces* (moments have
    /// no potential), J: its gradient is the residual when no point moment acts.
    pub potential: Real,
}

/// Evaluates [`ArcResidual`] at a configuration (exponential coordinates, one per section).
///
/// # Errors
/// As [`solve_arcs`]; [`MechanicsError::WarmStart`] if `config` has the wrong length.
pub fn arc_residual(
    robot: &ElasticRobot,
    loads: &LoadCase,
    config: &[ExpCoords],
) -> Result<ArcResidual, MechanicsError> {
    loads.validate(robot)?;
    if config.len() != robot.section_count() {
        return Err(MechanicsError::WarmStart {
            expected: robot.section_count(),
            got: config.len(),
        });
    }
    let model = Model::new(robot, loads)?;
    let q: Vec<Real> = config.iter().flat_map(|e| [e.length, e.u, e.v]).collect();
    let (r, j, ch) = residual(&model, &q, true);
    let (qf, _) = external(&model, &q, &ch, false);
    let mut v: Real = q
        .iter()
        .enumerate()
        .map(|(i, qi)| {
            0.5 * model.k[i] * (qi - model.q0[i]).powi(2) + model.tendon_gradient[i] * qi
        })
        .sum();
    for load in &model.loads {
        let (rb, pb) = ch.bases[load.section];
        let lp = local_point(load, &q, &ch.arcs[load.section], false);
        v -= load.force.dot(&(pb + rb * lp.y));
    }
    Ok(ArcResidual {
        residual: r,
        jacobian: j.unwrap_or_else(|| DMatrix::zeros(0, 0)),
        generalized_forces: qf,
        potential: v,
    })
}
