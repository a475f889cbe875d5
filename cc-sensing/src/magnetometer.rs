//! A 3-axis Hall magnetometer like the Melexis MLX90393, and the moving-average filter the
//! robot applies to its readings (section 4.2.2).
//!
//! # Values chosen
//! The dissertation only says "±5–50 mT, 3 axes" (section 4.2.1). The defaults of
//! [`Magnetometer::mlx90393`] are this crate's reading of the MLX90393 datasheet for
//! `GAIN_SEL = 0` (the widest range) and `RES_XYZ = 1`:
//!
//! | quantity | x, y | z | note |
//! | --- | --- | --- | --- |
//! | resolution (1 LSB) | 1.502 µT | 2.420 µT | datasheet sensitivity table, gain 0, res 1 |
//! | saturation | ±50 mT | ±50 mT | the datasheet's (and section 4.2.1's) linear range |
//! | noise (1 σ) | 3 µT | 5 µT | an assumption of the order of the datasheet's RMS noise at moderate oversampling, not a quote |
//!
//! A reading is `clamp(B + n, ±range)` rounded to the LSB grid; the sensor's own offset
//! (and the Earth's field) can be added with [`Magnetometer::offset`].

use crate::error::SensingError;
use cc_kinematics::param::{finite, non_negative, positive};
use cc_kinematics::{Real, Vec3};
use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// A 3-axis magnetometer model. All fields in tesla.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Magnetometer {
    /// Saturation of the x and y axes, ±T (default: 0.05).
    pub range_xy: Real,
    /// Saturation of the z axis, ±T (default: 0.05).
    pub range_z: Real,
    /// One LSB of the x and y axes, T (default: 1.502e-6).
    pub resolution_xy: Real,
    /// One LSB of the z axis, T (default: 2.420e-6).
    pub resolution_z: Real,
    /// Standard deviation of the white noise on x and y, T (default: 3e-6).
    pub noise_xy: Real,
    /// Standard deviation of the white noise on z, T (default: 5e-6).
    pub noise_z: Real,
    /// Constant field added to every reading (sensor offset, Earth's field), T (default: 0).
    pub offset: [Real; 3],
}

impl Default for Magnetometer {
    fn default() -> Self {
        Self::mlx90393()
    }
}

impl Magnetometer {
    /// The MLX90393-like defaults of the module docs.
    pub fn mlx90393() -> Self {
        Self {
            range_xy: 0.05,
            range_z: 0.05,
            resolution_xy: 1.502e-6,
            resolution_z: 2.420e-6,
            noise_xy: 3e-6,
            noise_z: 5e-6,
            offset: [0.0; 3],
        }
    }

    /// An ideal sensor: no noise, no quantization, no saturation within ±1 T.
    pub fn ideal() -> Self {
        Self {
            range_xy: 1.0,
            range_z: 1.0,
            resolution_xy: 0.0,
            resolution_z: 0.0,
            noise_xy: 0.0,
            noise_z: 0.0,
            offset: [0.0; 3],
        }
    }

    /// Checks every field (ranges positive, resolutions and noise non-negative, finite).
    pub fn validate(&self) -> Result<(), SensingError> {
        positive("magnetometer.range_xy [T]", self.range_xy)?;
        positive("magnetometer.range_z [T]", self.range_z)?;
        non_negative("magnetometer.resolution_xy [T]", self.resolution_xy)?;
        non_negative("magnetometer.resolution_z [T]", self.resolution_z)?;
        non_negative("magnetometer.noise_xy [T]", self.noise_xy)?;
        non_negative("magnetometer.noise_z [T]", self.noise_z)?;
        for o in self.offset {
            finite("magnetometer.offset [T]", o)?;
        }
        Ok(())
    }

    /// The same sensor with its noise scaled by `factor` (0 = noiseless).
    pub fn with_noise_scale(mut self, factor: Real) -> Self {
        self.noise_xy *= factor;
        self.noise_z *= factor;
        self
    }

    /// True when the true field `b` (T, sensor frame) saturates some axis.
    pub fn saturates(&self, b: &Vec3) -> bool {
        b.x.abs() > self.range_xy || b.y.abs() > self.range_xy || b.z.abs() > self.range_z
    }

    /// One reading of the true field `b` (T, sensor frame): offset, noise, saturation, LSB.
    pub fn read<R: Rng + ?Sized>(&self, b: &Vec3, rng: &mut R) -> Vec3 {
        let axis = |v: Real, off: Real, sigma: Real, range: Real, lsb: Real, rng: &mut R| {
            let noise = if sigma > 0.0 {
                // σ > 0 and finite (validated), so `Normal::new` cannot fail.
                Normal::new(0.0, sigma).map_or(0.0, |n| n.sample(rng))
            } else {
                0.0
            };
            let x = (v + off + noise).clamp(-range, range);
            if lsb > 0.0 {
                (x / lsb).round() * lsb
            } else {
                x
            }
        };
        Vec3::new(
            axis(
                b.x,
                self.offset[0],
                self.noise_xy,
                self.range_xy,
                self.resolution_xy,
                rng,
            ),
            axis(
                b.y,
                self.offset[1],
                self.noise_xy,
                self.range_xy,
                self.resolution_xy,
                rng,
            ),
            axis(
                b.z,
                self.offset[2],
                self.noise_z,
                self.range_z,
                self.resolution_z,
                rng,
            ),
        )
    }
}

/// A causal moving average over the last `window` readings (section 4.2.2).
///
/// Until `window` readings have arrived it averages those it has. Along a sweep this filter
/// lags the true field by `(window − 1)/2` samples; the dataset generator keeps that lag,
/// as the robot's filter had it.
#[derive(Clone, Debug)]
pub struct MovingAverage {
    window: usize,
    buffer: VecDeque<Vec3>,
}

impl MovingAverage {
    /// A filter over `window ≥ 1` samples.
    pub fn new(window: usize) -> Result<Self, SensingError> {
        if window == 0 {
            return Err(SensingError::Invalid {
                field: "moving-average window",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        Ok(Self {
            window,
            buffer: VecDeque::with_capacity(window),
        })
    }

    /// Adds a reading and returns the current average.
    pub fn push(&mut self, x: Vec3) -> Vec3 {
        if self.buffer.len() == self.window {
            self.buffer.pop_front();
        }
        self.buffer.push_back(x);
        // Summed afresh (the window is a handful of samples), so no rounding accumulates.
        self.buffer.iter().sum::<Vec3>() / self.buffer.len() as Real
    }

    /// Forgets all readings.
    pub fn reset(&mut self) {
        self.buffer.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn reading_saturates_and_quantizes() {
        let m = Magnetometer {
            noise_xy: 0.0,
            noise_z: 0.0,
            ..Magnetometer::mlx90393()
        };
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let r = m.read(&Vec3::new(0.2, -0.2, 1e-5), &mut rng);
        assert_eq!(r.x, (0.05 / 1.502e-6_f64).round() * 1.502e-6);
        assert_eq!(r.y, -r.x);
        // 1e-5 T is 4.13 LSB of z: rounds to 4 LSB.
        assert!((r.z - 4.0 * 2.420e-6).abs() < 1e-18);
        assert!(m.saturates(&Vec3::new(0.0, 0.0, 0.06)));
        assert!(Magnetometer { range_z: -1.0, ..m }.validate().is_err());
    }

    #[test]
    fn noise_has_the_stated_spread() {
        let m = Magnetometer::mlx90393();
        let mut rng = rand::rngs::StdRng::seed_from_u64(2);
        let n = 20_000;
        let mut ss = 0.0;
        for _ in 0..n {
            ss += (m.read(&Vec3::zeros(), &mut rng).x).powi(2);
        }
        let sd = (ss / n as Real).sqrt();
        // σ² + LSB²/12 (quantization), estimated to ±3 % (standard error of an SD, 20 000 samples, is 0.5 %).
        let want = (m.noise_xy.powi(2) + m.resolution_xy.powi(2) / 12.0).sqrt();
        assert!((sd / want - 1.0).abs() < 0.03, "{sd} vs {want}");
    }

    #[test]
    fn moving_average() {
        let mut f = MovingAverage::new(3).unwrap();
        assert_eq!(f.push(Vec3::new(3.0, 0.0, 0.0)).x, 3.0);
        assert_eq!(f.push(Vec3::new(6.0, 0.0, 0.0)).x, 4.5);
        assert_eq!(f.push(Vec3::new(9.0, 0.0, 0.0)).x, 6.0);
        assert_eq!(f.push(Vec3::new(0.0, 0.0, 0.0)).x, 5.0);
        assert!(MovingAverage::new(0).is_err());
    }
}
