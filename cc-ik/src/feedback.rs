//! Task-space feedback (Fig. 3.8): IK feed-forward plus `K J⁺ e` from a measured pose, and a
//! simulated plant with model error to show what it buys.

use crate::error::IkError;
use crate::problem::{IkTarget, pose_error};
use cc_kinematics::nalgebra::{DVector, Matrix6};
use cc_kinematics::{Coordinates, ExpCoords, Pose, Real, Robot};

/// The feedback law of Fig. 3.8 in incremental form: every call adds `K J⁺ e` (tendon space,
/// model Jacobian at the feed-forward configuration) to a running correction, so that a
/// constant model error is integrated out; the command is feed-forward plus correction.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSpaceFeedback {
    /// Gain `K` (dimensionless, 0 < K ≤ 1; 1 is a full Gauss–Newton correction per tick).
    pub gain: Real,
    /// Damping `δ` of the pseudo-inverse, `J⁺ = Jᵀ (J Jᵀ + δ² I)⁻¹` (finite, `≥ 0`;
    /// [`Self::new`] sets `1e-3`).
    pub damping: Real,
    correction: Vec<Real>,
}

impl TaskSpaceFeedback {
    /// A controller with gain `K` and no correction yet.
    pub fn new(gain: Real) -> Self {
        Self {
            gain,
            damping: 1e-3,
            correction: Vec::new(),
        }
    }

    /// Clears the accumulated correction.
    pub fn reset(&mut self) {
        self.correction.clear();
    }

    /// Tendon command (m per tendon, per section) for a feed-forward solution `ff` (of the
    /// model robot) and a measured tool pose.
    ///
    /// # Errors
    /// [`IkError::Setting`] for a gain that is not positive and finite or a damping that is
    /// negative or not finite; [`IkError::Initial`] when `ff` does not fit the model.
    pub fn command(
        &mut self,
        model: &Robot,
        ff: &[ExpCoords],
        measured: &Pose,
        target: &IkTarget,
    ) -> Result<Vec<[Real; 3]>, IkError> {
        cc_kinematics::param::positive("gain", self.gain)?;
        cc_kinematics::param::non_negative("damping", self.damping)?;
        let j = model
            .jacobian(ff, Coordinates::Tendon)
            .map_err(IkError::Initial)?;
        let mut e = pose_error(&target.pose, measured);
        if target.position_only {
            e.fixed_rows_mut::<3>(3).fill(0.0);
        }
        let mut jj: Matrix6<Real> = &j * j.transpose();
        for k in 0..6 {
            jj[(k, k)] += self.damping * self.damping
                + if target.position_only && k >= 3 {
                    1.0
                } else {
                    0.0
                };
        }
        let Some(chol) = jj.cholesky() else {
            return Err(IkError::Setting {
                name: "damping",
                value: self.damping,
                reason: "J Jᵀ + δ² I must be positive definite",
            });
        };
        let dl: DVector<Real> = j.transpose() * chol.solve(&e) * self.gain;
        if self.correction.len() != dl.len() {
            self.correction = vec![0.0; dl.len()];
        }
        for (c, d) in self.correction.iter_mut().zip(dl.iter()) {
            *c += d;
        }
        let base = model.tendon_lengths(ff).map_err(IkError::Initial)?;
        Ok(base
            .iter()
            .enumerate()
            .map(|(i, l)| {
                [
                    l[0] + self.correction[3 * i],
                    l[1] + self.correction[3 * i + 1],
                    l[2] + self.correction[3 * i + 2],
                ]
            })
            .collect())
    }
}

/// A simulated robot whose true geometry differs from the model: commanded tendon lengths
/// plus `tendon_offset` (an error in the minimum length `L₀` of eq. 2.1) are realised by the
/// true robot, clamped to its limits, and its tool pose is the measurement.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulatedPlant {
    /// The true robot.
    pub robot: Robot,
    /// Added to every commanded tendon length, m.
    pub tendon_offset: Real,
}

impl SimulatedPlant {
    /// The measured tool pose for a tendon command.
    pub fn measure(&self, tendons: &[[Real; 3]]) -> Result<Pose, IkError> {
        let actual: Vec<[Real; 3]> = tendons
            .iter()
            .map(|l| {
                [
                    l[0] + self.tendon_offset,
                    l[1] + self.tendon_offset,
                    l[2] + self.tendon_offset,
                ]
            })
            .collect();
        let mut q = self
            .robot
            .config_from_tendons(&actual)
            .map_err(IkError::Initial)?;
        crate::project_to_limits(&self.robot, &mut q);
        self.robot.tip_pose(&q).map_err(IkError::Initial)
    }
}
