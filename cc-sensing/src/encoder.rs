//! Motor encoders: cable length ↔ encoder counts, with quantization, and cable slack.
//!
//! Each tendon is wound on a spool of diameter `d` (7 mm) on a geared motor (150:1) with a
//! magnetic quadrature encoder of 12 counts per motor revolution (Pololu's figure, which
//! already counts **both edges of both channels**, i.e. ×4 decoding of 3 pulses per
//! revolution). One spool revolution is `12 × 150 = 1800` counts and pays out `π d` of cable,
//! so one count is `π · 7 mm / 1800 ≈ 12.22 µm` of cable.
//!
//! Counts are measured from a reference cable length `l₀` (the length at which the counter
//! was zeroed, by default the straight fully extended module), positive when cable is reeled
//! in: `n = ⌊(l₀ − l) / Δ⌋`. An ideal quadrature counter changes at fixed edge positions
//! whichever way the shaft turns, so `⌊·⌋` is right in both directions; the inverse
//! returns the centre of the count's cell, `l = l₀ − (n + ½) Δ`, which makes the rounding
//! error uniform on `±Δ/2` (RMS `Δ/√12 ≈ 3.5 µm`).
//!
//! # Slack
//! Encoders measure the cable the motor has wound, not the cable's path. When an external
//! load bends the body further than commanded, a tendon whose path got shorter goes slack
//! and the encoder does not see the change ([`cable_slack`]); a tendon whose path would
//! need to get longer is held by the motor, so the body cannot do that without compressing.
//! The dataset generator uses the commanded lengths for the encoder features under load
//! (section 4.4: "the actuation cable untaut/slacked, thus this change was not being
//! recorded by the encoders").

use crate::error::SensingError;
use cc_kinematics::Real;
use cc_kinematics::param::{finite, positive};
use serde::{Deserialize, Serialize};

/// One motor's encoder and spool.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Encoder {
    /// Encoder counts per motor-shaft revolution, both edges of both channels (default: 12).
    pub counts_per_motor_rev: Real,
    /// Gearbox reduction, motor revolutions per output revolution (default: 150).
    pub gear_ratio: Real,
    /// Spool diameter on which the cable winds, m (default: 0.007).
    pub spool_diameter: Real,
}

impl Default for Encoder {
    fn default() -> Self {
        Self::pololu_150()
    }
}

impl Encoder {
    /// The module's motors: 12 CPR, 150:1, 7 mm spool (NOTES.md, Table 3.1 context).
    pub fn pololu_150() -> Self {
        Self {
            counts_per_motor_rev: 12.0,
            gear_ratio: 150.0,
            spool_diameter: 0.007,
        }
    }

    /// Checks that all fields are finite and positive.
    pub fn validate(&self) -> Result<(), SensingError> {
        positive("encoder.counts_per_motor_rev", self.counts_per_motor_rev)?;
        positive("encoder.gear_ratio", self.gear_ratio)?;
        positive("encoder.spool_diameter [m]", self.spool_diameter)?;
        Ok(())
    }

    /// Counts per spool revolution (1800 by default).
    pub fn counts_per_spool_rev(&self) -> Real {
        self.counts_per_motor_rev * self.gear_ratio
    }

    /// Cable length per count `Δ = π d / (CPR · ratio)`, m (≈ 12.22 µm by default).
    pub fn metres_per_count(&self) -> Real {
        std::f64::consts::PI * self.spool_diameter / self.counts_per_spool_rev()
    }

    /// Count reading `⌊(l₀ − l)/Δ⌋` for cable length `length` (m) against the zero-count
    /// reference length `reference` (m).
    pub fn counts(&self, length: Real, reference: Real) -> Result<i64, SensingError> {
        finite("cable length [m]", length)?;
        finite("reference cable length [m]", reference)?;
        let n = ((reference - length) / self.metres_per_count()).floor();
        if n.abs() > 9.0e15 {
            return Err(SensingError::Invalid {
                field: "cable length [m]",
                value: length,
                reason: "count outside the exactly representable range",
            });
        }
        Ok(n as i64)
    }

    /// The cable length (m) at the centre of count `counts`' cell.
    pub fn length(&self, counts: i64, reference: Real) -> Real {
        reference - (counts as Real + 0.5) * self.metres_per_count()
    }

    /// Ideal continuous counts `(l₀ − l)/Δ` (no quantization), for features and plots.
    pub fn counts_continuous(&self, length: Real, reference: Real) -> Real {
        (reference - length) / self.metres_per_count()
    }
}

/// Slack (m, ≥ 0) of each tendon: how much cable the commanded lengths pay out beyond what the
/// actual path needs. Zero for a taut tendon.
pub fn cable_slack(commanded: [Real; 3], actual: [Real; 3]) -> [Real; 3] {
    [0, 1, 2].map(|i| (commanded[i] - actual[i]).max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn default_resolution() {
        let e = Encoder::default();
        assert_eq!(e.counts_per_spool_rev(), 1800.0);
        let d = e.metres_per_count();
        assert!((d - std::f64::consts::PI * 0.007 / 1800.0).abs() < 1e-18);
        assert!((d - 12.217e-6).abs() < 1e-9);
        assert!(e.counts(Real::NAN, 0.2).is_err());
    }

    proptest! {
        /// length(counts(l)) is within half a count of l, and counts(length(n)) = n.
        #[test]
        fn counts_round_trip(l in 0.05..0.25f64, n in -20_000i64..20_000) {
            let e = Encoder::default();
            let l0 = 0.18;
            let c = e.counts(l, l0).unwrap();
            prop_assert!((e.length(c, l0) - l).abs() <= 0.5 * e.metres_per_count() * (1.0 + 1e-9));
            prop_assert_eq!(e.counts(e.length(n, l0), l0).unwrap(), n);
        }
    }

    #[test]
    fn slack_is_one_sided() {
        assert_eq!(
            cable_slack([0.1, 0.2, 0.3], [0.09, 0.21, 0.3]),
            [0.1 - 0.09, 0.0, 0.0]
        );
    }
}
