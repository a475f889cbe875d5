//! Tip Jacobians (6 × 3n) with respect to arc parameters, exponential coordinates or tendon
//! lengths: exact and singularity-free, or Taylor-expanded.
//!
//! # Frame and layout
//! Rows 0–2 are the linear velocity of the robot tip's origin, rows 3–5 its angular velocity,
//! both in **world axes** (the geometric Jacobian of the tool frame): `[ṗ; ω] = J q̇`, with
//! `ω` defined by `Ṙ Rᵀ = [ω]×` (the dissertation's `(Θ_{,q} Θᵀ)^∨`, eq. 3.3). Columns come
//! in blocks of three per section, base first: `(s, κ, φ)`, `(s, u, v)` or `(l₁, l₂, l₃)`.
//! Units: m/m and rad/m for length columns, m/rad and rad/rad for angle columns, m/(1/m) for κ.
//!
//! # Derivation (exponential coordinates)
//! With `x = θ² = u² + v²`, the section rotation is `R = exp([ω]×)` with `ω = (−v, u, 0)`, so
//! `∂R/∂q · Rᵀ = [J_l(ω) ∂ω/∂q]×`, where `J_l = I + b K + c K²` is the left Jacobian of SO(3)
//! (`K = [ω]×`, `b = (1 − cos θ)/θ²`, `c = (θ − sin θ)/θ³`). In the section base frame:
//!
//! ```text
//! Ω_s = 0,   Ω_u = J_l e_y = (−c u v, 1 − c v², −b v),   Ω_v = −J_l e_x = (c u² − 1, c u v, b u)
//! ∂p/∂s = (b u, b v, a)
//! ∂p/∂u = s (b + 2u² b', 2uv b', 2u a'),   ∂p/∂v = s (2uv b', b + 2v² b', 2v a')
//! ```
//!
//! with `a' = da/dx`, `b' = db/dx`. Every coefficient is an entire function of `x`
//! ([`crate::math::Coefficients`]), so these columns are smooth and full rank at the straight
//! configuration. Moved to world axes by the section's base rotation `A`, a section column
//! is `[A ∂p/∂q + (A Ω) × (p_tip − e_i); A Ω]`, `e_i` the section's tip-plate origin.
//!
//! In `(s, κ, φ)` the chain rule through `u = κ s cos φ`, `v = κ s sin φ` gives a `φ` column
//! `−v J_u + u J_v` that vanishes at straight: the arc-parameter Jacobian loses rank there, the
//! exponential and tendon forms do not. In tendon space, `J_l = J_q · ∂q/∂l` with the closed-form
//! `∂q/∂l` of [`crate::TendonMap::exp_jacobian`].
//!
//! One true singularity remains in every parameterisation: when *all* sections are straight
//! and coaxial, no twist-free section can rotate the tip about that common axis, so the
//! Jacobian has rank 5 at most. The exponential and tendon forms reach 5 there; the arc form
//! drops to 3.

use crate::arc::{SectionShape, arc_transform};
use crate::error::KinematicsError;
use crate::math::{Coefficients, Real, Vec3};
use crate::robot::Robot;
use crate::taylor::TaylorModel;
use nalgebra::{Matrix3, Matrix6xX, Vector3};

/// The coordinates whose derivatives the Jacobian columns are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Coordinates {
    /// `(s, κ, φ)` per section. Rank-deficient at straight sections (the `φ` column is zero).
    Arc,
    /// `(s, u, v)` per section. Full rank everywhere.
    Exponential,
    /// `(l₁, l₂, l₃)` per section. Full rank inside the limits.
    Tendon,
}

/// How the trigonometric coefficients are evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Expansion {
    /// Exact to rounding (series near zero, closed forms elsewhere).
    #[default]
    Exact,
    /// Maclaurin polynomials of the given degree in `θ` (see [`TaylorModel`]).
    Taylor {
        /// Degree of the truncated sine and cosine series, 2 to 19 (the dissertation: 10).
        degree: u32,
    },
}

impl Robot {
    /// The exact tip Jacobian (see the [module docs](crate::jacobian) for frame and layout).
    pub fn jacobian<S: SectionShape>(
        &self,
        q: &[S],
        wrt: Coordinates,
    ) -> Result<Matrix6xX<Real>, KinematicsError> {
        let mut out = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, wrt, Expansion::Exact, &mut out)?;
        Ok(out)
    }

    /// Writes the tip Jacobian into `out` (6 × 3n) without allocating, and returns nothing
    /// else. `expansion` selects exact or Taylor-expanded coefficients.
    pub fn jacobian_into<S: SectionShape>(
        &self,
        q: &[S],
        wrt: Coordinates,
        expansion: Expansion,
        out: &mut Matrix6xX<Real>,
    ) -> Result<(), KinematicsError> {
        self.check_input(q)?;
        if out.ncols() != self.dof() {
            return Err(KinematicsError::BufferSize {
                expected: self.dof(),
                got: out.ncols(),
            });
        }
        match expansion {
            Expansion::Exact => self.fill_jacobian(q, wrt, out, Coefficients::new),
            Expansion::Taylor { degree } => {
                let model = TaylorModel::new(degree)?;
                self.fill_jacobian(q, wrt, out, |x| model.coefficients(x))
            }
        }
        Ok(())
    }

    fn fill_jacobian<S: SectionShape>(
        &self,
        q: &[S],
        wrt: Coordinates,
        out: &mut Matrix6xX<Real>,
        coefficients: impl Fn(Real) -> Coefficients,
    ) {
        let mut acc = *self.base();
        for (i, shape) in q.iter().enumerate() {
            let e = shape.exp_coords();
            let (s, u, v) = (e.length, e.u, e.v);
            let x = u * u + v * v;
            let c = coefficients(x);
            let plate = acc * arc_transform(s, u, v, x, c.a, c.b);
            let rot = acc.rotation.matrix();
            let tip_i = plate.translation.vector;

            let dp_s = Vec3::new(c.b * u, c.b * v, c.a);
            let dp_u = s * Vec3::new(c.b + 2.0 * u * u * c.db, 2.0 * u * v * c.db, 2.0 * u * c.da);
            let dp_v = s * Vec3::new(2.0 * u * v * c.db, c.b + 2.0 * v * v * c.db, 2.0 * v * c.da);
            let om_u = rot * Vec3::new(-c.c * u * v, 1.0 - c.c * v * v, -c.b * v);
            let om_v = rot * Vec3::new(c.c * u * u - 1.0, c.c * u * v, c.b * u);

            let k = 3 * i;
            set_column(out, k, rot * dp_s, Vec3::zeros());
            set_column(out, k + 1, rot * dp_u - om_u.cross(&tip_i), om_u);
            set_column(out, k + 2, rot * dp_v - om_v.cross(&tip_i), om_v);
            acc = self.then_connector(i, plate);
        }
        // Add ω × p_tip to every linear part: lin = A ∂p + ω × (p_tip − e_i).
        let p_tip = acc.translation.vector;
        for mut col in out.column_iter_mut() {
            let w = Vector3::new(col[3], col[4], col[5]);
            let add = w.cross(&p_tip);
            col[0] += add.x;
            col[1] += add.y;
            col[2] += add.z;
        }
        match wrt {
            Coordinates::Exponential => {}
            Coordinates::Arc => {
                for (i, shape) in q.iter().enumerate() {
                    let a = shape.arc_params();
                    let e = shape.exp_coords();
                    let (sin, cos) = a.bend_direction.sin_cos();
                    let k = 3 * i;
                    let (js, ju, jv) = (
                        out.column(k).into_owned(),
                        out.column(k + 1).into_owned(),
                        out.column(k + 2).into_owned(),
                    );
                    let kappa = a.curvature;
                    out.set_column(k, &(js + (kappa * cos) * ju + (kappa * sin) * jv));
                    out.set_column(k + 1, &((a.length * cos) * ju + (a.length * sin) * jv));
                    out.set_column(k + 2, &(-e.v * ju + e.u * jv));
                }
            }
            Coordinates::Tendon => {
                for (i, shape) in q.iter().enumerate() {
                    let e = shape.exp_coords();
                    let dq_dl: Matrix3<Real> = self.maps_at(i).exp_jacobian(&e);
                    let mut block = out.fixed_columns_mut::<3>(3 * i);
                    let product = block.clone_owned() * dq_dl;
                    block.copy_from(&product);
                }
            }
        }
    }
}

#[inline]
fn set_column(out: &mut Matrix6xX<Real>, k: usize, lin: Vec3, ang: Vec3) {
    let mut col = out.column_mut(k);
    col[0] = lin.x;
    col[1] = lin.y;
    col[2] = lin.z;
    col[3] = ang.x;
    col[4] = ang.y;
    col[5] = ang.z;
}
