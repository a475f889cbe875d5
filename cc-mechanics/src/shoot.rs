//! One shot of the Cosserat model: fixed-step RK4 from the clamped base to the tool frame,
//! with the variational equations of the same scheme.
//!
//! # State and equations (world frame)
//! `p` position, `R` rotation (its nine entries are integrated), `m` the total internal
//! moment about `p`. The total internal force `n(s)` needs no integration: every load is
//! dead, so `n(s)` is the sum of the forces distal to `s` (a linear function of `s` between
//! point loads), exactly. With the strains `(v, u)` from [`crate::constitutive`],
//!
//! ```text
//! p' = R v,   R' = R [u]×,   m' = −p' × n            (Rucker & Webster 2011, eqs. 3–6)
//! ```
//!
//! and at a point load `(F, M)` applied at `p + R d`: `m ← m − (R d) × F − M`, `n ← n − F`; at a
//! connector `(R_c, p_c)`: `p ← p + R p_c`, `R ← R R_c`, `m ← m − (R p_c) × n`.
//!
//! # Variational equations
//! Each column carries `(δp, δR, δm, δn)` (`δR` as a full 3 × 3 matrix, `δn` constant): the
//! linearisation of the equations above *in the integrated coordinates*,
//!
//! ```text
//! δz = (∂F/∂z)⁻¹ [δRᵀn + Rᵀδn ; δRᵀm + Rᵀδm]
//! δp' = δR v + R δv,   δR' = δR [u]× + R [δu]×,   δm' = −δp' × n − p' × δn,
//! ```
//!
//! integrated by the same RK4 stages. Runge–Kutta methods commute with linearisation, so the
//! columns are the exact derivatives of the *discrete* map (to rounding and to the strain
//! solve's convergence, 1e-9 relative, or 1e-6 inside Newton's iterations), which is what
//! Newton's method needs for quadratic convergence: no finite differences anywhere.

use cc_kinematics::nalgebra::{Matrix3, Vector6};
use cc_kinematics::{Pose, Real, Vec3};

use crate::constitutive::{Factor, Need, StrainFailure, TendonAt, solve_strains};
use crate::problem::{Jump, Problem, SectionProblem};

/// One variational column.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Col {
    pub(crate) dp: Vec3,
    pub(crate) dr: Matrix3<Real>,
    pub(crate) dm: Vec3,
    pub(crate) dn: Vec3,
}

impl Col {
    const ZERO: Self = Self {
        dp: Vec3::new(0.0, 0.0, 0.0),
        dr: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        dm: Vec3::new(0.0, 0.0, 0.0),
        dn: Vec3::new(0.0, 0.0, 0.0),
    };
}

/// Nominal state plus `C` variational columns.
#[derive(Clone, Copy, Debug)]
pub(crate) struct State<const C: usize> {
    pub(crate) p: Vec3,
    pub(crate) r: Matrix3<Real>,
    pub(crate) m: Vec3,
    pub(crate) cols: [Col; C],
}

impl<const C: usize> State<C> {
    #[inline]
    fn add(&self, d: &Self, h: Real) -> Self {
        let mut out = *self;
        out.p += d.p * h;
        out.r += d.r * h;
        out.m += d.m * h;
        for (o, dc) in out.cols.iter_mut().zip(&d.cols) {
            o.dp += dc.dp * h;
            o.dr += dc.dr * h;
            o.dm += dc.dm * h;
        }
        out
    }

    /// The nominal part only.
    #[inline]
    fn nominal(&self) -> State<0> {
        State {
            p: self.p,
            r: self.r,
            m: self.m,
            cols: [],
        }
    }

    fn zero() -> Self {
        Self {
            p: Vec3::zeros(),
            r: Matrix3::zeros(),
            m: Vec3::zeros(),
            cols: [Col::ZERO; C],
        }
    }
}

/// A requested output point: section and reference arc length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct StationRequest {
    pub(crate) section: usize,
    pub(crate) s: Real,
}

/// What the integration records at a station.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct StationState {
    pub(crate) p: Vec3,
    pub(crate) r: Matrix3<Real>,
    /// Total internal force and moment (proximal side of any point load there).
    pub(crate) n: Vec3,
    pub(crate) m: Vec3,
    /// Strains `(v, u)`.
    pub(crate) z: Vector6<Real>,
}

/// Everything a shot returns besides the optional recordings.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shot<const C: usize> {
    /// State at the tool frame after the tip loads: `m` and the columns' `dm` are the
    /// moment residual and its derivatives; `p`, `r` the tool pose before the tip loads
    /// (loads do not move the frame).
    pub(crate) end: State<C>,
    /// Force after the tip loads (zero to rounding: the force balance is exact).
    pub(crate) n_end: Vec3,
}

/// Reusable buffers and the per-solve step counts.
#[derive(Clone, Debug)]
pub(crate) struct Shooter<'a> {
    pub(crate) problem: &'a Problem,
    /// RK4 steps per section.
    pub(crate) steps: Vec<usize>,
    /// Factor over the a-priori step rule set by the integration check.
    pub(crate) refinement: Real,
    /// Shots taken and RK4 steps integrated (all columns), for cost accounting.
    pub(crate) shots: usize,
    pub(crate) rk_steps: usize,
    /// Largest `|u|` seen per section in the last shot, 1/m.
    pub(crate) max_u: Vec<Real>,
    /// Tendon lengths of the last shot when recording (`record_lengths`), m.
    pub(crate) lengths: Vec<Real>,
    pub(crate) record_lengths: bool,
    /// Tip-plate poses of the last shot when recording.
    pub(crate) plates: Vec<Pose>,
    pub(crate) record_plates: bool,
    tendon_buf: Vec<TendonAt>,
    speeds: Vec<Real>,
    hint: Vector6<Real>,
    slope: Vector6<Real>,
    /// Strains at every RK4 stage of the last shot, and the grid they belong to: the next
    /// shot on the same grid starts each strain solve from them (Newton iterates and
    /// verification shots move the shape a little, so they are far better hints).
    pub(crate) memory: Vec<Vector6<Real>>,
    pub(crate) memory_grid: Vec<usize>,
    /// The strain factors at the same stages (chord steps start from them).
    pub(crate) factors: Vec<Factor>,
    cursor: usize,
    reuse: bool,
    /// For each variational column, the tendon whose tension it differentiates, if any
    /// (empty: none). Such a column starts from zero seeds and picks up `∂F/∂τ_i`.
    pub(crate) tension_columns: Vec<Option<usize>>,
    /// Factorise the strain Jacobian to within 1e-9 of the exact one when there are columns
    /// (default: the columns are the discrete map's derivatives to that accuracy); off, to
    /// within 1e-6, enough for Newton's method (its convergence factor is the Jacobian's
    /// relative error) and often one strain iteration fewer.
    pub(crate) exact_columns: bool,
}

/// RK4 derivative, strains, factor and tendon speeds at one point.
struct Eval<const C: usize> {
    d: State<C>,
    z: Vector6<Real>,
}

/// The factor slot of a stage: the remembered one of a main step, else the scratch slot.
#[inline]
fn slot<'b>(
    factors: &'b mut [Factor],
    scratch: &'b mut Factor,
    main: bool,
    i: usize,
) -> &'b mut Factor {
    if main { &mut factors[i] } else { scratch }
}

impl<'a> Shooter<'a> {
    pub(crate) fn new(problem: &'a Problem, steps: Vec<usize>, tendon_count: usize) -> Self {
        let max_t = problem
            .sections
            .iter()
            .map(|s| s.tendons.len())
            .max()
            .unwrap_or(0);
        Self {
            problem,
            max_u: vec![0.0; steps.len()],
            steps,
            refinement: 1.0,
            shots: 0,
            rk_steps: 0,
            lengths: vec![0.0; tendon_count],
            record_lengths: false,
            plates: Vec::new(),
            record_plates: false,
            tendon_buf: Vec::with_capacity(max_t),
            speeds: vec![0.0; max_t],
            hint: Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
            slope: Vector6::zeros(),
            memory: Vec::new(),
            memory_grid: Vec::new(),
            factors: Vec::new(),
            cursor: 0,
            reuse: false,
            tension_columns: Vec::new(),
            exact_columns: true,
        }
    }

    /// Integrates from the base with base moment `m0` and force perturbation seeds: column `c`
    /// starts with `δm = seeds_m[c]`, `δn = seeds_n[c]`. Stations (sorted by section, then
    /// `s`) are recorded into `out`.
    pub(crate) fn shoot<const C: usize>(
        &mut self,
        m0: &Vec3,
        seeds_m: &[Vec3; C],
        seeds_n: &[Vec3; C],
        stations: &[StationRequest],
        out: &mut Vec<StationState>,
    ) -> Result<Shot<C>, StrainFailure> {
        let pb = self.problem;
        self.shots += 1;
        self.rk_steps += self.steps.iter().sum::<usize>();
        let mut x = State::<C>::zero();
        x.p = pb.base.translation.vector;
        x.r = *pb.base.rotation.matrix();
        x.m = *m0;
        for c in 0..C {
            x.cols[c].dm = seeds_m[c];
            x.cols[c].dn = seeds_n[c];
        }
        let mut n = pb.total_force;
        for l in self.lengths.iter_mut() {
            *l = 0.0;
        }
        self.plates.clear();
        self.hint = Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
        self.reuse = self.memory_grid == self.steps && !self.memory.is_empty();
        if !self.reuse {
            self.memory.clear();
            self.factors.clear();
        }
        self.cursor = 0;
        let mut next_station = 0;
        for (i, sec) in pb.sections.iter().enumerate() {
            self.max_u[i] = 0.0;
            self.slope = Vector6::zeros();
            if i > 0 {
                connector(&mut x, &n, &pb.sections[i - 1].connector);
            }
            let total_steps = self.steps[i].max(1);
            let mut a = 0.0;
            let mut j = 0;
            loop {
                // Stations exactly at `a` see the proximal side of the loads there.
                while next_station < stations.len()
                    && stations[next_station].section == i
                    && stations[next_station].s <= a
                {
                    let hint = self.hint;
                    let z = self
                        .eval::<0>(
                            sec,
                            a,
                            &x.nominal(),
                            &n,
                            &hint,
                            &mut Factor::Diagonal,
                            false,
                        )
                        .z;
                    out.push(StationState {
                        p: x.p,
                        r: x.r,
                        n,
                        m: x.m,
                        z,
                    });
                    next_station += 1;
                }
                while j < sec.jumps.len() && sec.jumps[j].s <= a {
                    apply_jump(&mut x, &mut n, &sec.jumps[j]);
                    j += 1;
                }
                if a >= sec.length {
                    break;
                }
                let b = if j < sec.jumps.len() {
                    sec.jumps[j].s.min(sec.length)
                } else {
                    sec.length
                };
                let share = ((b - a) / sec.length * total_steps as Real).round() as usize;
                let k = share.max(1);
                let h = (b - a) / k as Real;
                let n_a = n;
                for step in 0..k {
                    let s0 = a + h * step as Real;
                    let s1 = if step + 1 == k { b } else { s0 + h };
                    // Stations strictly inside this step: a partial step from s0.
                    while next_station < stations.len()
                        && stations[next_station].section == i
                        && stations[next_station].s < s1
                    {
                        let st = stations[next_station];
                        let y0 = x.nominal();
                        let dh = st.s - s0;
                        let (y1, _) = self.rk4::<0>(sec, s0, dh, &y0, &n_a, a, false, false);
                        let n_s = n_a - sec.weight_density * (st.s - a);
                        let hint = self.hint;
                        let z = self
                            .eval::<0>(sec, st.s, &y1, &n_s, &hint, &mut Factor::Diagonal, false)
                            .z;
                        out.push(StationState {
                            p: y1.p,
                            r: y1.r,
                            n: n_s,
                            m: y1.m,
                            z,
                        });
                        next_station += 1;
                    }
                    let (x1, umax) =
                        self.rk4::<C>(sec, s0, s1 - s0, &x, &n_a, a, self.record_lengths, true);
                    self.max_u[i] = self.max_u[i].max(umax);
                    x = x1;
                }
                n = n_a - sec.weight_density * (b - a);
                a = b;
            }
            if self.record_plates {
                self.plates.push(Pose::from_parts(
                    x.p.into(),
                    cc_kinematics::nalgebra::Rotation3::from_matrix_unchecked(x.r),
                ));
            }
        }
        self.memory.truncate(self.cursor);
        self.factors.truncate(self.cursor);
        self.memory_grid.clone_from(&self.steps);
        let last = pb.sections.len() - 1;
        connector(&mut x, &n, &pb.sections[last].connector);
        let tool = x;
        let mut end = x;
        for jmp in &pb.tip_jumps {
            apply_jump(&mut end, &mut n, jmp);
        }
        end.p = tool.p;
        end.r = tool.r;
        if !(end.m.iter().all(|v| v.is_finite()) && end.p.iter().all(|v| v.is_finite())) {
            return Err(StrainFailure);
        }
        Ok(Shot { end, n_end: n })
    }

    /// One RK4 step of size `h` from `s0`; `n_a` is the force at the interval start `a`.
    /// Returns the new state and the largest `|u|` of the four stages.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn rk4<const C: usize>(
        &mut self,
        sec: &SectionProblem,
        s0: Real,
        h: Real,
        x: &State<C>,
        n_a: &Vec3,
        a: Real,
        lengths: bool,
        main: bool,
    ) -> (State<C>, Real) {
        let nf = |s: Real| n_a - sec.weight_density * (s - a);
        let sh = s0 + 0.5 * h;
        let w = h / 6.0;
        // Strain hints for the inner Newton solve: the last point's strains, extrapolated
        // along the previous step's slope (halves the iterations; the answer does not depend
        // on them).
        let remembered = main && self.reuse && self.cursor + 4 <= self.memory.len();
        let with_factors = remembered && self.factors.len() >= self.cursor + 4;
        let at = self.cursor;
        // The stage factors live in `factors` (moved out of `self` for the step): a main step
        // solves in place over the remembered ones, a partial step uses a scratch slot.
        let mut factors = std::mem::take(&mut self.factors);
        if main && !with_factors {
            factors.truncate(at);
            factors.resize(at + 4, Factor::Diagonal);
        }
        let mut scratch = Factor::Diagonal;
        let h1 = if remembered {
            self.memory[at]
        } else {
            self.hint
        };
        let f = slot(&mut factors, &mut scratch, main, at);
        let k1 = self.eval(sec, s0, x, &nf(s0), &h1, f, with_factors);
        self.add_lengths(sec, lengths, w);
        let h2 = if remembered {
            self.memory[at + 1]
        } else {
            k1.z + self.slope * (0.5 * h)
        };
        let f = slot(&mut factors, &mut scratch, main, at + 1);
        let k2 = self.eval(
            sec,
            sh,
            &x.add(&k1.d, 0.5 * h),
            &nf(sh),
            &h2,
            f,
            with_factors,
        );
        self.add_lengths(sec, lengths, 2.0 * w);
        let h3 = if remembered {
            self.memory[at + 2]
        } else {
            k2.z
        };
        let f = slot(&mut factors, &mut scratch, main, at + 2);
        let k3 = self.eval(
            sec,
            sh,
            &x.add(&k2.d, 0.5 * h),
            &nf(sh),
            &h3,
            f,
            with_factors,
        );
        self.add_lengths(sec, lengths, 2.0 * w);
        let h4 = if remembered {
            self.memory[at + 3]
        } else {
            k3.z * 2.0 - k1.z
        };
        let f = slot(&mut factors, &mut scratch, main, at + 3);
        let k4 = self.eval(
            sec,
            s0 + h,
            &x.add(&k3.d, h),
            &nf(s0 + h),
            &h4,
            f,
            with_factors,
        );
        self.add_lengths(sec, lengths, w);
        self.factors = factors;
        if h != 0.0 {
            self.slope = (k4.z - k1.z) / h;
        }
        if main {
            let zs = [k1.z, k2.z, k3.z, k4.z];
            if remembered {
                self.memory[at..at + 4].copy_from_slice(&zs);
            } else {
                self.memory.truncate(at);
                self.memory.extend_from_slice(&zs);
            }
            self.cursor = at + 4;
        }
        self.hint = k4.z;
        let umax = [&k1, &k2, &k3, &k4]
            .iter()
            .map(|k| Vec3::new(k.z[3], k.z[4], k.z[5]).norm())
            .fold(0.0, Real::max);
        let mut out = *x;
        out.p += (k1.d.p + (k2.d.p + k3.d.p) * 2.0 + k4.d.p) * w;
        out.r += (k1.d.r + (k2.d.r + k3.d.r) * 2.0 + k4.d.r) * w;
        out.m += (k1.d.m + (k2.d.m + k3.d.m) * 2.0 + k4.d.m) * w;
        for c in 0..C {
            let (a1, a2, a3, a4) = (&k1.d.cols[c], &k2.d.cols[c], &k3.d.cols[c], &k4.d.cols[c]);
            let o = &mut out.cols[c];
            o.dp += (a1.dp + (a2.dp + a3.dp) * 2.0 + a4.dp) * w;
            o.dr += (a1.dr + (a2.dr + a3.dr) * 2.0 + a4.dr) * w;
            o.dm += (a1.dm + (a2.dm + a3.dm) * 2.0 + a4.dm) * w;
        }
        (out, umax)
    }

    /// Adds `weight · |w_i|` of the last evaluation to the tendon lengths when recording.
    #[inline]
    fn add_lengths(&mut self, sec: &SectionProblem, on: bool, weight: Real) {
        if on {
            for (t, tendon) in sec.tendons.iter().enumerate() {
                self.lengths[tendon.index] += weight * self.speeds[t];
            }
        }
    }

    /// The right-hand side at `(s, x)` with internal force `n`.
    #[inline]
    fn eval<const C: usize>(
        &mut self,
        sec: &SectionProblem,
        s: Real,
        x: &State<C>,
        n: &Vec3,
        hint: &Vector6<Real>,
        factor: &mut Factor,
        prior: bool,
    ) -> Eval<C> {
        let tendons: &[TendonAt] = match &sec.straight {
            Some(t) => t,
            None => {
                self.tendon_buf.clear();
                for t in &sec.tendons {
                    let (r, dr) = t.at(s);
                    self.tendon_buf.push(TendonAt {
                        r,
                        dr,
                        tension: t.tension,
                    });
                }
                &self.tendon_buf
            }
        };
        let rt = x.r.transpose();
        let nb = rt * n;
        let mb = rt * x.m;
        let y = Vector6::new(nb.x, nb.y, nb.z, mb.x, mb.y, mb.z);
        let mut z = *hint;
        let need = match (C > 0, self.exact_columns) {
            (false, _) => Need::Value,
            (true, false) => Need::Newton,
            (true, true) => Need::Exact,
        };
        if solve_strains(
            need,
            &sec.k,
            &sec.zstar,
            tendons,
            &y,
            &mut z,
            &mut self.speeds,
            factor,
            prior,
        )
        .is_err()
        {
            // Non-finite strains propagate and are caught at the end of the shot.
            z = Vector6::repeat(Real::NAN);
            *factor = Factor::Diagonal;
        }
        let factor = &*factor;
        let v = Vec3::new(z[0], z[1], z[2]);
        let u = Vec3::new(z[3], z[4], z[5]);
        let dp = x.r * v;
        let mut d = State::<C>::zero();
        d.p = dp;
        d.r = mul_skew(&x.r, &u);
        d.m = -dp.cross(n);
        // Force seeds only in the compliance shot (C = 6); the solve's columns have δn = 0.
        let force_seeds = C > 3;
        for c in 0..C {
            let col = &x.cols[c];
            let drt = col.dr.transpose();
            let mut dnb = drt * n;
            let dmb = drt * x.m + rt * col.dm;
            if force_seeds {
                dnb += rt * col.dn;
            }
            let mut rhs = Vector6::new(dnb.x, dnb.y, dnb.z, dmb.x, dmb.y, dmb.z);
            // A tension column: F depends on τ_i through τ_i [t_i; r_i × t_i].
            if let Some(Some(i)) = self.tension_columns.get(c)
                && let Some(j) = sec.tendons.iter().position(|t| t.index == *i)
            {
                let t = &tendons[j];
                let w = v + u.cross(&t.r) + t.dr;
                let tan = w / w.norm();
                let m = t.r.cross(&tan);
                rhs -= Vector6::new(tan.x, tan.y, tan.z, m.x, m.y, m.z);
            }
            let dz = factor.solve(&sec.k, &rhs);
            let dv = Vec3::new(dz[0], dz[1], dz[2]);
            let du = Vec3::new(dz[3], dz[4], dz[5]);
            let ddp = col.dr * v + x.r * dv;
            let dc = &mut d.cols[c];
            dc.dp = ddp;
            dc.dr = mul_skew(&col.dr, &u) + mul_skew(&x.r, &du);
            dc.dm = -ddp.cross(n);
            if force_seeds {
                dc.dm -= dp.cross(&col.dn);
            }
        }
        Eval { d, z }
    }
}

/// `M [u]×`, using the zeros of the skew matrix (18 products instead of 27).
#[inline]
fn mul_skew(m: &Matrix3<Real>, u: &Vec3) -> Matrix3<Real> {
    let (c0, c1, c2) = (m.column(0), m.column(1), m.column(2));
    Matrix3::from_columns(&[
        c1 * u.z - c2 * u.y,
        c2 * u.x - c0 * u.z,
        c0 * u.y - c1 * u.x,
    ])
}

/// The rigid connector `(R_c, p_c)`: `p ← p + R p_c`, `R ← R R_c`, `m ← m − (R p_c) × n`.
#[inline]
fn connector<const C: usize>(x: &mut State<C>, n: &Vec3, c: &Pose) {
    let pc = c.translation.vector;
    let rc = c.rotation.matrix();
    let arm = x.r * pc;
    x.p += arm;
    x.m -= arm.cross(n);
    for col in x.cols.iter_mut() {
        let darm = col.dr * pc;
        col.dp += darm;
        col.dm -= darm.cross(n) + arm.cross(&col.dn);
        col.dr *= rc;
    }
    x.r *= rc;
}

/// A point load at `p + R d`: `m ← m − (R d) × F − M`, `n ← n − F`.
#[inline]
fn apply_jump<const C: usize>(x: &mut State<C>, n: &mut Vec3, j: &Jump) {
    let arm = x.r * j.offset;
    x.m -= arm.cross(&j.force) + j.moment;
    for col in x.cols.iter_mut() {
        col.dm -= (col.dr * j.offset).cross(&j.force);
    }
    *n -= j.force;
}
