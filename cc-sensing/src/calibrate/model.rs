//! The calibration model: constant-curvature sections bent by tendons that only pull
//! (a linear complementarity problem per sample), a play operator per tendon in recording
//! order, and the analytic Jacobian of the tip with respect to every parameter.

// Small dense linear algebra written out over indices (rows, columns, active sets).
#![allow(clippy::needless_range_loop)]

use cc_kinematics::nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use cc_kinematics::{Pose, Real};

/// Where each parameter group sits in the full parameter vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    /// Base position (3), m.
    BasePosition,
    /// Base tilt about x then y (2), rad.
    BaseTilt,
    /// Marker offset in the tool frame (3), m.
    Marker,
    /// Hole angle of each section's hole 0 (n), rad.
    HoleAngle,
    /// Tendon radius of each section (n), m.
    Radius,
    /// Bending compliance of each section relative to the first (n).
    Bending,
    /// Tendon compliance (1), m².
    TendonCompliance,
    /// Axial compliance (1), m².
    AxialCompliance,
    /// Gain of each actuator (3n).
    Gain,
    /// Zero offset of each actuator (3n), m.
    Offset,
    /// Play half-width of each actuator (3n), m.
    Backlash,
}

impl Group {
    /// Every group, in the order of the parameter vector.
    pub const ALL: [Self; 11] = [
        Self::BasePosition,
        Self::BaseTilt,
        Self::Marker,
        Self::HoleAngle,
        Self::Radius,
        Self::Bending,
        Self::TendonCompliance,
        Self::AxialCompliance,
        Self::Gain,
        Self::Offset,
        Self::Backlash,
    ];

    /// The name used in reports and in `--fix` (`hole_angle`, `offset`, …).
    pub const fn name(self) -> &'static str {
        match self {
            Self::BasePosition => "base_position",
            Self::BaseTilt => "base_tilt",
            Self::Marker => "marker",
            Self::HoleAngle => "hole_angle",
            Self::Radius => "radius",
            Self::Bending => "bending",
            Self::TendonCompliance => "tendon_compliance",
            Self::AxialCompliance => "axial_compliance",
            Self::Gain => "gain",
            Self::Offset => "offset",
            Self::Backlash => "backlash",
        }
    }

    /// The group called `name`, or `None`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|g| g.name() == name)
    }

    /// Number of entries for a robot of `n` sections.
    pub const fn len(self, n: usize) -> usize {
        match self {
            Self::BasePosition | Self::Marker => 3,
            Self::BaseTilt => 2,
            Self::HoleAngle | Self::Radius | Self::Bending => n,
            Self::TendonCompliance | Self::AxialCompliance => 1,
            Self::Gain | Self::Offset | Self::Backlash => 3 * n,
        }
    }

    /// True for angles (reported in degrees beside radians).
    pub const fn is_angle(self) -> bool {
        matches!(self, Self::BaseTilt | Self::HoleAngle)
    }
}

/// Offsets of the groups in the full parameter vector of a robot of `n` sections.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Layout {
    pub(crate) n: usize,
    start: [usize; 11],
    pub(crate) total: usize,
}

impl Layout {
    pub(crate) fn new(n: usize) -> Self {
        let mut start = [0; 11];
        let mut at = 0;
        for (s, g) in start.iter_mut().zip(Group::ALL) {
            *s = at;
            at += g.len(n);
        }
        Self {
            n,
            start,
            total: at,
        }
    }

    pub(crate) fn at(&self, g: Group) -> usize {
        self.start[g as usize]
    }

    /// The group and index of full-vector entry `i`.
    pub(crate) fn locate(&self, i: usize) -> (Group, usize) {
        let mut found = (Group::BasePosition, 0);
        for g in Group::ALL {
            if i >= self.at(g) {
                found = (g, i - self.at(g));
            }
        }
        found
    }
}

/// The fixed geometry of the model (what the fit does not change).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Geometry {
    /// Section lengths `L_i` (`length_max`), m.
    pub(crate) lengths: Vec<Real>,
    /// Per actuator: `(section, β)` for every section it passes; its angle there is
    /// `φ_{j(k)} + β`.
    pub(crate) routes: Vec<Vec<(usize, Real)>>,
    /// Connector of every section but the last (rotation, translation).
    pub(crate) connectors: Vec<(Matrix3<Real>, Vector3<Real>)>,
    /// Rotation of the last connector (its translation is the marker parameter).
    pub(crate) tool_rotation: Matrix3<Real>,
    /// Base rotation before the fitted tilt: `R_b = R_nominal Rx(ρx) Ry(ρy)`.
    pub(crate) base_rotation: Matrix3<Real>,
}

impl Geometry {
    pub(crate) fn sections(&self) -> usize {
        self.lengths.len()
    }
}

/// Per-evaluation constants built from the parameters.
struct Built {
    n: usize,
    nt: usize,
    /// A (nt × 3n): rows tendons, columns (u0, v0, u1, v1, …, δ0, …).
    a: DMatrix<Real>,
    hi: DVector<Real>,
    q: DMatrix<Real>,
    /// Per actuator and passed section: (section, cos α, sin α).
    trig: Vec<Vec<(usize, Real, Real)>>,
    lambda_len: Vec<Real>,
}

fn build(geo: &Geometry, p: &[Real], lay: &Layout) -> Built {
    let n = geo.sections();
    let nt = 3 * n;
    let phi = &p[lay.at(Group::HoleAngle)..][..n];
    let r = &p[lay.at(Group::Radius)..][..n];
    let kb = &p[lay.at(Group::Bending)..][..n];
    let ct = p[lay.at(Group::TendonCompliance)];
    let ca = p[lay.at(Group::AxialCompliance)];
    let mut a = DMatrix::zeros(nt, 3 * n);
    let mut trig = Vec::with_capacity(nt);
    let mut lambda_len = vec![0.0; nt];
    for (k, route) in geo.routes.iter().enumerate() {
        let j = k / 3;
        let mut t = Vec::with_capacity(route.len());
        for &(i, beta) in route {
            let (s, c) = (phi[j] + beta).sin_cos();
            a[(k, 2 * i)] = r[i] * c;
            a[(k, 2 * i + 1)] = r[i] * s;
            a[(k, 2 * n + i)] = 1.0;
            lambda_len[k] += geo.lengths[i];
            t.push((i, c, s));
        }
        trig.push(t);
    }
    let mut hi = DVector::zeros(3 * n);
    for i in 0..n {
        hi[2 * i] = kb[i] * geo.lengths[i];
        hi[2 * i + 1] = kb[i] * geo.lengths[i];
        hi[2 * n + i] = ca * geo.lengths[i];
    }
    let ah = DMatrix::from_fn(nt, 3 * n, |k, col| a[(k, col)] * hi[col]);
    let mut q = &ah * a.transpose();
    for k in 0..nt {
        q[(k, k)] += ct * lambda_len[k];
    }
    Built {
        n,
        nt,
        a,
        hi,
        q,
        trig,
        lambda_len,
    }
}

/// `Q = A H⁻¹ Aᵀ + ct diag(Λ)`: the displacement `z = Q λ` of every tendon under tensions
/// `λ` when all are taut.
pub(crate) fn compliance(geo: &Geometry, lay: &Layout, p: &[Real]) -> DMatrix<Real> {
    build(geo, p, lay).q
}

/// Arc of length `s` and bending `(u, v)`: rotation, position and their derivatives
/// (`R = I + a K + b K²`, `K = [(−v, u, 0)]×`, `p = s (b u, b v, a)`).
struct Arc {
    r: Matrix3<Real>,
    p: Vector3<Real>,
    dr_u: Matrix3<Real>,
    dr_v: Matrix3<Real>,
    dp_u: Vector3<Real>,
    dp_v: Vector3<Real>,
    dp_s: Vector3<Real>,
}

fn arc(s: Real, u: Real, v: Real) -> Arc {
    let x = u * u + v * v;
    let c = cc_kinematics::math::Coefficients::new(x);
    // a1 = a'(θ)/θ = 2 da/dx, b1 = 2 db/dx (da/du = a1 u).
    let (a, b, a1, b1) = (c.a, c.b, 2.0 * c.da, 2.0 * c.db);
    let k = Matrix3::new(0.0, 0.0, u, 0.0, 0.0, v, -u, -v, 0.0);
    let ku = Matrix3::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0);
    let kv = Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0);
    let k2 = k * k;
    let r = Matrix3::identity() + k * a + k2 * b;
    let dr_u = k * (a1 * u) + ku * a + k2 * (b1 * u) + (ku * k + k * ku) * b;
    let dr_v = k * (a1 * v) + kv * a + k2 * (b1 * v) + (kv * k + k * kv) * b;
    Arc {
        r,
        p: Vector3::new(b * u, b * v, a) * s,
        dr_u,
        dr_v,
        dp_u: Vector3::new(b + b1 * u * u, b1 * u * v, a1 * u) * s,
        dp_v: Vector3::new(b1 * u * v, b + b1 * v * v, a1 * v) * s,
        dp_s: Vector3::new(b * u, b * v, a),
    }
}

fn rx(t: Real) -> (Matrix3<Real>, Matrix3<Real>) {
    let (s, c) = t.sin_cos();
    (
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        Matrix3::new(0.0, 0.0, 0.0, 0.0, -s, -c, 0.0, c, -s),
    )
}

fn ry(t: Real) -> (Matrix3<Real>, Matrix3<Real>) {
    let (s, c) = t.sin_cos();
    (
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        Matrix3::new(-s, 0.0, c, 0.0, 0.0, 0.0, -c, 0.0, -s),
    )
}

/// The shape of one sample: tensions, the active set, bending and shortening.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Shape {
    /// Tension of each tendon, units of `EI₀`, 1/m².
    pub(crate) tension: Vec<Real>,
    /// Exponential coordinates `(s, u, v)` of every section.
    pub(crate) arcs: Vec<cc_kinematics::ExpCoords>,
}

/// Active-set statistics of one evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct SolveStats {
    /// Largest number of active-set iterations one sample needed.
    pub(crate) max_iterations: usize,
    /// Samples that needed the exhaustive fallback.
    pub(crate) fallbacks: usize,
}

/// Solves the LCP `λ ≥ 0, Qλ − z ≥ 0, λ·(Qλ − z) = 0` by a primal-dual active set from
/// `active`; returns λ and updates `active`. Falls back to trying every active set (at most
/// `2^nt`) if the iteration cycles.
fn solve_lcp(
    q: &DMatrix<Real>,
    z: &[Real],
    active: &mut [bool],
    stats: &mut SolveStats,
) -> Vec<Real> {
    let nt = z.len();
    let mut lambda = vec![0.0; nt];
    for it in 0..50 {
        solve_active(q, z, active, &mut lambda);
        let mut changed = false;
        for k in 0..nt {
            let now = if active[k] {
                lambda[k] > 0.0
            } else {
                let s: Real = (0..nt).map(|l| q[(k, l)] * lambda[l]).sum::<Real>() - z[k];
                s < -1e-15
            };
            if now != active[k] {
                active[k] = now;
                changed = true;
            }
        }
        if !changed {
            stats.max_iterations = stats.max_iterations.max(it + 1);
            for l in lambda.iter_mut() {
                *l = l.max(0.0);
            }
            return lambda;
        }
    }
    stats.fallbacks += 1;
    // Exhaustive: the LCP with Q symmetric positive definite has exactly one solution.
    let mut best = (Real::INFINITY, 0usize);
    for mask in 0..(1usize << nt) {
        for (k, a) in active.iter_mut().enumerate() {
            *a = mask & (1 << k) != 0;
        }
        solve_active(q, z, active, &mut lambda);
        let mut viol: Real = 0.0;
        for k in 0..nt {
            if active[k] {
                viol = viol.max(-lambda[k]);
            } else {
                let s: Real = (0..nt).map(|l| q[(k, l)] * lambda[l]).sum::<Real>() - z[k];
                viol = viol.max(-s);
            }
        }
        if viol < best.0 {
            best = (viol, mask);
        }
    }
    for (k, a) in active.iter_mut().enumerate() {
        *a = best.1 & (1 << k) != 0;
    }
    solve_active(q, z, active, &mut lambda);
    for l in lambda.iter_mut() {
        *l = l.max(0.0);
    }
    lambda
}

/// λ_S = Q_SS⁻¹ z_S, λ = 0 off the active set.
fn solve_active(q: &DMatrix<Real>, z: &[Real], active: &[bool], lambda: &mut [Real]) {
    let idx: Vec<usize> = (0..z.len()).filter(|&k| active[k]).collect();
    lambda.iter_mut().for_each(|l| *l = 0.0);
    if idx.is_empty() {
        return;
    }
    let m = idx.len();
    let qs = DMatrix::from_fn(m, m, |a, b| q[(idx[a], idx[b])]);
    let zs = DVector::from_iterator(m, idx.iter().map(|&k| z[k]));
    if let Some(ch) = qs.cholesky() {
        let x = ch.solve(&zs);
        for (a, &k) in idx.iter().enumerate() {
            lambda[k] = x[a];
        }
    }
}

/// `Q_SS⁻¹` (row-major, `|S| × |S|`) of the rows and columns `idx` of `q`, by Cholesky
/// (`chol` is scratch); zeros where the factorisation fails.
fn invert_spd(q: &DMatrix<Real>, idx: &[usize], out: &mut [Real], chol: &mut [Real]) {
    let m = idx.len();
    // Lower factor L (row-major).
    for a in 0..m {
        for b in 0..=a {
            let mut s = q[(idx[a], idx[b])];
            for c in 0..b {
                s -= chol[a * m + c] * chol[b * m + c];
            }
            if a == b {
                if s <= 0.0 {
                    out[..m * m].iter_mut().for_each(|v| *v = 0.0);
                    return;
                }
                chol[a * m + a] = s.sqrt();
            } else {
                chol[a * m + b] = s / chol[b * m + b];
            }
        }
    }
    // Columns of the inverse: solve L Lᵀ x = e_b.
    for b in 0..m {
        let mut y = [0.0; 64];
        for a in 0..m {
            let mut s = if a == b { 1.0 } else { 0.0 };
            for c in 0..a {
                s -= chol[a * m + c] * y[c];
            }
            y[a] = s / chol[a * m + a];
        }
        for a in (0..m).rev() {
            let mut s = y[a];
            for c in a + 1..m {
                s -= chol[c * m + a] * y[c];
            }
            y[a] = s / chol[a * m + a];
        }
        for a in 0..m {
            out[a * m + b] = y[a];
        }
    }
}

/// The model's prediction of a recording: tips, and optionally the Jacobian with respect to the
/// full parameter vector (3N × P, rows x, y, z per sample).
pub(crate) struct Prediction {
    pub(crate) tips: Vec<Vector3<Real>>,
    pub(crate) jacobian: Option<DMatrix<Real>>,
    pub(crate) shapes: Vec<Shape>,
    /// Active-set statistics (reported by tests).
    #[allow(dead_code)]
    pub(crate) stats: SolveStats,
}

/// Evaluates the model on commands `d` (N × 3n, actuator order, m, recording order; `starts`
/// marks the first sample of each recording, where the play state resets).
pub(crate) fn predict(
    geo: &Geometry,
    lay: &Layout,
    p: &[Real],
    d: &[Vec<Real>],
    starts: &[bool],
    with_jacobian: bool,
) -> Prediction {
    let bt = build(geo, p, lay);
    let (n, nt) = (bt.n, bt.nt);
    let g = &p[lay.at(Group::Gain)..][..nt];
    let o = &p[lay.at(Group::Offset)..][..nt];
    let b = &p[lay.at(Group::Backlash)..][..nt];
    let pb = Vector3::new(
        p[lay.at(Group::BasePosition)],
        p[lay.at(Group::BasePosition) + 1],
        p[lay.at(Group::BasePosition) + 2],
    );
    let (rx0, drx) = rx(p[lay.at(Group::BaseTilt)]);
    let (ry0, dry) = ry(p[lay.at(Group::BaseTilt) + 1]);
    let rb = geo.base_rotation * rx0 * ry0;
    let marker = Vector3::new(
        p[lay.at(Group::Marker)],
        p[lay.at(Group::Marker) + 1],
        p[lay.at(Group::Marker) + 2],
    );
    let total = lay.total;
    let samples = d.len();
    let mut jac = with_jacobian.then(|| DMatrix::<Real>::zeros(3 * samples, total));
    let mut tips = Vec::with_capacity(samples);
    let mut shapes = Vec::with_capacity(samples);
    let mut stats = SolveStats::default();
    let mut zc = vec![0.0; nt];
    // Play derivatives carried from the last clamp: dz/dg, dz/do, dz/db.
    let (mut cg, mut co, mut cb) = (vec![0.0; nt], vec![0.0; nt], vec![0.0; nt]);
    let mut active = vec![false; nt];
    let mut z = vec![0.0; nt];
    // Buffers of the Jacobian.
    let nx = 3 * n;
    let (mut jx, mut jxh) = (vec![0.0; 3 * nx], vec![0.0; 3 * nx]);
    let (mut qinv, mut chol) = (vec![0.0; nt * nt], vec![0.0; nt * nt]);
    let (mut tmp, mut zmat) = (vec![0.0; nt], vec![0.0; 3 * nt]);
    let (mut w, mut dql) = (vec![0.0; nx], vec![0.0; nt]);
    let mut idx: Vec<usize> = Vec::with_capacity(nt);
    let mut da: Vec<(usize, usize, Real)> = Vec::with_capacity(2 * nt * n);
    let dhi_axial: Vec<(usize, Real)> = (0..n).map(|i| (2 * n + i, geo.lengths[i])).collect();
    let dc_tendon: Vec<(usize, Real)> = bt.lambda_len.iter().copied().enumerate().collect();
    for (sample, dn) in d.iter().enumerate() {
        // ---- play operator in recording order
        for k in 0..nt {
            let y = g[k] * (dn[k] - o[k]);
            if starts[sample] {
                zc[k] = y;
                cg[k] = dn[k] - o[k];
                co[k] = -g[k];
                cb[k] = 0.0;
                active[k] = y > 0.0;
            } else if zc[k] > y + b[k] {
                zc[k] = y + b[k];
                (cg[k], co[k], cb[k]) = (dn[k] - o[k], -g[k], 1.0);
            } else if zc[k] < y - b[k] {
                zc[k] = y - b[k];
                (cg[k], co[k], cb[k]) = (dn[k] - o[k], -g[k], -1.0);
            }
            z[k] = zc[k];
        }
        // ---- statics
        let lambda = solve_lcp(&bt.q, &z, &mut active, &mut stats);
        let lam = DVector::from_column_slice(&lambda);
        let f = bt.a.transpose() * &lam;
        let x = f.component_mul(&bt.hi);
        // ---- kinematics
        let arcs: Vec<Arc> = (0..n)
            .map(|i| arc(geo.lengths[i] - x[2 * n + i], x[2 * i], x[2 * i + 1]))
            .collect();
        let mut rots = Vec::with_capacity(n + 1);
        rots.push(rb);
        for i in 0..n {
            let next = rots[i] * arcs[i].r;
            rots.push(if i + 1 < n {
                next * geo.connectors[i].0
            } else {
                next
            });
        }
        // t_i: the point after arc i in arc i's tip frame; q_i = p_i + R_i t_i.
        let mut t = vec![Vector3::zeros(); n];
        let mut qv = vec![Vector3::zeros(); n];
        for i in (0..n).rev() {
            t[i] = if i + 1 == n {
                marker
            } else {
                geo.connectors[i].1 + geo.connectors[i].0 * qv[i + 1]
            };
            qv[i] = arcs[i].p + arcs[i].r * t[i];
        }
        let tip = pb + rb * qv[0];
        tips.push(tip);
        if !with_jacobian {
            shapes.push(Shape {
                tension: lambda.clone(),
                arcs: (0..n)
                    .map(|i| {
                        cc_kinematics::ExpCoords::new(
                            geo.lengths[i] - x[2 * n + i],
                            x[2 * i],
                            x[2 * i + 1],
                        )
                    })
                    .collect(),
            });
        }
        let Some(jac) = jac.as_mut() else { continue };
        let nx = 3 * n;
        // ---- d tip / d x (3 × 3n), and J_x ∘ hi
        for i in 0..n {
            let a = &arcs[i];
            let gi = &rots[i];
            let su = gi * (a.dp_u + a.dr_u * t[i]);
            let sv = gi * (a.dp_v + a.dr_v * t[i]);
            let sd = -(gi * a.dp_s);
            for r in 0..3 {
                jx[r * nx + 2 * i] = su[r];
                jx[r * nx + 2 * i + 1] = sv[r];
                jx[r * nx + 2 * n + i] = sd[r];
            }
        }
        for r in 0..3 {
            for c in 0..nx {
                jxh[r * nx + c] = jx[r * nx + c] * bt.hi[c];
            }
        }
        let row = 3 * sample;
        let mut set = |col: usize, v: [Real; 3]| {
            for (r, x) in v.iter().enumerate() {
                jac[(row + r, col)] = *x;
            }
        };
        for c in 0..3 {
            let mut e = [0.0; 3];
            e[c] = 1.0;
            set(lay.at(Group::BasePosition) + c, e);
        }
        let q0 = qv[0];
        let v3 = |v: Vector3<Real>| [v.x, v.y, v.z];
        set(
            lay.at(Group::BaseTilt),
            v3(geo.base_rotation * drx * ry0 * q0),
        );
        set(
            lay.at(Group::BaseTilt) + 1,
            v3(geo.base_rotation * rx0 * dry * q0),
        );
        let tool = rots[n];
        for c in 0..3 {
            set(lay.at(Group::Marker) + c, v3(tool.column(c).into_owned()));
        }
        // Active set and Q_SS⁻¹ (row-major m × m).
        idx.clear();
        idx.extend((0..nt).filter(|&k| active[k]));
        let m = idx.len();
        invert_spd(&bt.q, &idx, &mut qinv, &mut chol);
        // Z = d tip / d z_S = (J_x ∘ hi) Aᵀ[:, S] Q_SS⁻¹  (3 × m)
        for r in 0..3 {
            for a in 0..m {
                let k = idx[a];
                let mut acc = 0.0;
                for c in 0..nx {
                    acc += jxh[r * nx + c] * bt.a[(k, c)];
                }
                tmp[a] = acc;
            }
            for b in 0..m {
                let mut acc = 0.0;
                for a in 0..m {
                    acc += tmp[a] * qinv[a * m + b];
                }
                zmat[r * m + b] = acc;
            }
        }
        for (a, &k) in idx.iter().enumerate() {
            for (grp, dz) in [
                (Group::Gain, cg[k]),
                (Group::Offset, co[k]),
                (Group::Backlash, cb[k]),
            ] {
                set(
                    lay.at(grp) + k,
                    [zmat[a] * dz, zmat[m + a] * dz, zmat[2 * m + a] * dz],
                );
            }
        }
        // Geometry and compliance: with w = hi ∘ (dAᵀλ) + dhi ∘ (Aᵀλ),
        // (dQ λ)_S = (dA x + A w + dC ∘ λ)_S and d tip = J_x w − Z (dQ λ)_S.
        // `da` lists the nonzero entries (tendon, column, value) of dA.
        let mut geo_column =
            |da: &[(usize, usize, Real)], dhi: &[(usize, Real)], dc: &[(usize, Real)]| {
                w.iter_mut().for_each(|v| *v = 0.0);
                dql.iter_mut().for_each(|v| *v = 0.0);
                for &(k, c, v) in da {
                    w[c] += bt.hi[c] * v * lambda[k];
                    dql[k] += v * x[c];
                }
                for &(c, v) in dhi {
                    w[c] += v * f[c];
                }
                for &(k, v) in dc {
                    dql[k] += v * lambda[k];
                }
                let mut out = [0.0; 3];
                for (r, o) in out.iter_mut().enumerate() {
                    for c in 0..nx {
                        *o += jx[r * nx + c] * w[c];
                    }
                }
                for (a, &k) in idx.iter().enumerate() {
                    let mut dq = dql[k];
                    for c in 0..nx {
                        dq += bt.a[(k, c)] * w[c];
                    }
                    for (r, o) in out.iter_mut().enumerate() {
                        *o -= zmat[r * m + a] * dq;
                    }
                }
                out
            };
        let r = &p[lay.at(Group::Radius)..][..n];
        for j in 0..n {
            da.clear();
            for k in 3 * j..3 * j + 3 {
                for &(i, c, s) in &bt.trig[k] {
                    da.push((k, 2 * i, -r[i] * s));
                    da.push((k, 2 * i + 1, r[i] * c));
                }
            }
            let col = geo_column(&da, &[], &[]);
            set(lay.at(Group::HoleAngle) + j, col);
        }
        for i in 0..n {
            da.clear();
            for k in 0..nt {
                for &(ii, c, s) in &bt.trig[k] {
                    if ii == i {
                        da.push((k, 2 * i, c));
                        da.push((k, 2 * i + 1, s));
                    }
                }
            }
            let col = geo_column(&da, &[], &[]);
            set(lay.at(Group::Radius) + i, col);
        }
        for i in 0..n {
            let l = geo.lengths[i];
            let col = geo_column(&[], &[(2 * i, l), (2 * i + 1, l)], &[]);
            set(lay.at(Group::Bending) + i, col);
        }
        let col = geo_column(&[], &dhi_axial, &[]);
        set(lay.at(Group::AxialCompliance), col);
        let col = geo_column(&[], &[], &dc_tendon);
        set(lay.at(Group::TendonCompliance), col);
    }
    Prediction {
        tips,
        jacobian: jac,
        shapes,
        stats,
    }
}

/// The base pose `(R_nominal Rx(ρx) Ry(ρy), p_b)` of parameters `p`.
pub(crate) fn base_pose(geo: &Geometry, lay: &Layout, p: &[Real]) -> Pose {
    let (rx0, _) = rx(p[lay.at(Group::BaseTilt)]);
    let (ry0, _) = ry(p[lay.at(Group::BaseTilt) + 1]);
    let rot = geo.base_rotation * rx0 * ry0;
    let t = Vector3::new(
        p[lay.at(Group::BasePosition)],
        p[lay.at(Group::BasePosition) + 1],
        p[lay.at(Group::BasePosition) + 2],
    );
    cc_kinematics::math::pose(
        t,
        cc_kinematics::nalgebra::Rotation3::from_matrix_unchecked(rot),
    )
}
