//! The physical module behind the simulated firmware: three geared motors with their
//! encoders and the low-level PID, the cables (slack, stretch, tension), the origami body with
//! its mechanical stops, and the magnet and magnetometer it carries (the model is listed in
//! [`crate::sim`]).

use super::SimSettings;
use crate::error::HwError;
use crate::hardware::ModuleHardware;
use cc_kinematics::{ArcParams, ExpCoords, Real, Section, TendonMap, Vec3};
use cc_sensing::SensorPlacement;
use rand::SeedableRng;
use rand::rngs::StdRng;

#[derive(Clone, Debug)]
struct Motor {
    theta: Real,
    omega: Real,
    target: i32,
    integral: Real,
    dfilt: Real,
    last_counts: i32,
    duty: Real,
    current: Real,
    /// Tendon-side end of the cable relative to the spool side (backlash state), m.
    slack_pos: Real,
    tension: Real,
    stuck_counts: Option<i32>,
    blocked: bool,
}

/// Motors, PID, cables and body of one module, in true (plant) geometry.
#[derive(Debug)]
pub(super) struct Plant {
    hw: ModuleHardware,
    settings: SimSettings,
    section: Section,
    stops: Stops,
    map: TendonMap,
    true_zero: [Real; 3],
    motors: [Motor; 3],
    config: ExpCoords,
    excess: Real,
    limit_steps: u64,
    placement: SensorPlacement,
    rng: StdRng,
}

impl Plant {
    /// The plant of a module whose host model is `model`: the tendon radius scaled by
    /// `settings.plant_radius_scale`, straight at its longest (homed), noise seeded by `seed`.
    /// `settings` and `hw` must be valid.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] when the magnet and sensor do not fit in the module
    /// ([`SimSettings::placement_for`] fails [`SensorPlacement::validate`]).
    pub(super) fn new(
        model: &Section,
        hw: &ModuleHardware,
        settings: &SimSettings,
        seed: u64,
    ) -> Result<Self, HwError> {
        let placement = settings.placement_for(model);
        placement.validate()?;
        let mut section = model.clone();
        section.tendon_radius *= settings.plant_radius_scale;
        let home = ArcParams::straight(model.length_max);
        let stops = Stops {
            length: settings.stop_margin,
            bend: settings.stop_margin / section.tendon_radius,
        };
        let map = TendonMap::new(&section);
        let true_zero = map.lengths(&home).map(|l| l + settings.zero_offset);
        let motor = Motor {
            theta: 0.0,
            omega: 0.0,
            target: 0,
            integral: 0.0,
            dfilt: 0.0,
            last_counts: 0,
            duty: 0.0,
            current: 0.0,
            slack_pos: 0.0,
            tension: 0.0,
            stuck_counts: None,
            blocked: false,
        };
        let mut p = Self {
            hw: hw.clone(),
            settings: settings.clone(),
            section,
            stops,
            map,
            true_zero,
            motors: [motor.clone(), motor.clone(), motor],
            config: home.to_exp(),
            excess: 0.0,
            limit_steps: 0,
            placement,
            rng: StdRng::seed_from_u64(seed),
        };
        p.update(true);
        Ok(p)
    }

    pub(super) fn hardware(&self) -> &ModuleHardware {
        &self.hw
    }

    pub(super) fn section(&self) -> &Section {
        &self.section
    }

    pub(super) fn config(&self) -> ExpCoords {
        self.config
    }

    pub(super) fn true_tendons(&self) -> [Real; 3] {
        self.map.lengths(&self.config)
    }

    pub(super) fn duty(&self, i: usize) -> Real {
        self.motors[i].duty
    }

    pub(super) fn current(&self, i: usize) -> Real {
        self.motors[i].current
    }

    pub(super) fn speed(&self, i: usize) -> Real {
        self.motors[i].omega
    }

    pub(super) fn limit_steps(&self) -> u64 {
        self.limit_steps
    }

    /// Encoder travel of the longest tendon, counts: targets beyond it are refused.
    pub(super) fn travel_counts(&self) -> i32 {
        let c = self.section.length_max / self.hw.metres_per_count();
        c.min(1.0e9) as i32
    }

    fn raw_counts(&self, i: usize) -> i32 {
        let c = (self.motors[i].theta * self.hw.motor.counts_per_output_rev()
            / std::f64::consts::TAU)
            .floor();
        // Bounded by the travel check on targets; saturate rather than wrap regardless.
        c.clamp(i32::MIN as Real, i32::MAX as Real) as i32
    }

    /// Encoder counts of motor `i` as the module reads them (frozen while stuck).
    pub(super) fn counts(&self, i: usize) -> i32 {
        self.motors[i]
            .stuck_counts
            .unwrap_or_else(|| self.raw_counts(i))
    }

    /// Sets the PID targets, counts.
    pub(super) fn set_targets(&mut self, targets: [i32; 3]) {
        for (m, c) in self.motors.iter_mut().zip(targets) {
            m.target = c;
        }
    }

    /// Holds the present position: targets at the present counts, integrators cleared.
    pub(super) fn hold(&mut self) {
        for i in 0..3 {
            let c = self.counts(i);
            let m = &mut self.motors[i];
            m.target = c;
            m.integral = 0.0;
        }
    }

    /// Freezes encoder `i` at its present count.
    pub(super) fn stick_encoder(&mut self, i: usize) {
        self.motors[i].stuck_counts = Some(self.counts(i));
    }

    /// The encoder resumes, counting from where the shaft now is.
    pub(super) fn release_encoder(&mut self, i: usize) {
        self.motors[i].stuck_counts = None;
    }

    /// Blocks (or frees) motor `i`, as a snagged cable does.
    pub(super) fn set_blocked(&mut self, i: usize, blocked: bool) {
        self.motors[i].blocked = blocked;
    }

    /// Every motor slower than 1 rad/s and within `band` counts of its target.
    pub(super) fn motors_at_rest(&self, band: i32) -> bool {
        (0..3).all(|i| {
            let m = &self.motors[i];
            (self.raw_counts(i) - m.target).abs() <= band && m.omega.abs() < 1.0
        })
    }

    /// The body within `band` counts of tendon travel of the section's limits.
    pub(super) fn inside_limits(&self, band: i32) -> bool {
        let band = Real::from(band) * self.hw.metres_per_count();
        let rest_band = Stops {
            length: band,
            bend: band / self.section.tendon_radius,
        };
        self.config.is_finite() && compression_excess(&self.section, rest_band, &self.config) == 0.0
    }

    /// One step of `dt` s: the PID on every motor (duty 0 unless `energized`), the motors,
    /// then cable and body; a motion that would push the body further past its stops is
    /// blocked, and the motors reeling in stall there.
    pub(super) fn step(&mut self, energized: bool) {
        let dt = self.settings.dt;
        let mp = self.hw.motor.clone();
        let r = self.hw.spool_radius();
        let j = mp.output_inertia();
        let cpr = mp.counts_per_output_rev();
        let rad_per_count = std::f64::consts::TAU / cpr;
        let old_theta: [Real; 3] = std::array::from_fn(|i| self.motors[i].theta);
        for i in 0..3 {
            let counts = self.counts(i);
            let s = &self.settings;
            let m = &mut self.motors[i];
            let e = Real::from(m.target - counts) * rad_per_count;
            // Filtered speed estimate from the encoder (derivative on measurement).
            let raw_speed = Real::from(counts - m.last_counts) * rad_per_count / dt;
            let a = dt / (s.derivative_filter + dt);
            m.dfilt += a * (raw_speed - m.dfilt);
            m.last_counts = counts;
            let u_free = s.kp * e + s.ki * m.integral - s.kd * m.dfilt;
            let u = if energized {
                u_free.clamp(-1.0, 1.0)
            } else {
                0.0
            };
            if energized && (u_free.abs() < 1.0 || e * m.integral < 0.0) {
                m.integral += e * dt;
            }
            m.duty = u;
            let load = m.tension * r;
            let tau_drive = mp.stall_torque() * u;
            if m.blocked {
                m.omega = 0.0;
                m.current = mp.current(tau_drive);
            } else {
                let inv_tm = mp.stall_torque() / (mp.no_load_speed() * j);
                m.omega = (m.omega + dt * (tau_drive - load) / j) / (1.0 + dt * inv_tm);
                m.theta += dt * m.omega;
                m.current = mp.current(mp.torque(u, m.omega));
            }
        }
        if !self.update(false) {
            self.limit_steps += 1;
            // The body is at a limit: the motors reeling in stall there.
            for (m, old) in self.motors.iter_mut().zip(old_theta) {
                if m.theta > old {
                    m.theta = old;
                    m.omega = 0.0;
                    m.current = mp.current(mp.stall_torque() * m.duty);
                }
            }
            self.update(true);
        }
    }

    /// Recomputes cable, tension and body from the spool angles. Returns false (and changes
    /// nothing) when the motion would compress or bend the body further past its limits,
    /// unless `force`. Extension past the longest length slackens the cables instead.
    fn update(&mut self, force: bool) -> bool {
        let r = self.hw.spool_radius();
        let kc = self.settings.cable_stiffness;
        let half = 0.5 * self.settings.slack;
        let mut lengths = [0.0; 3];
        let mut slack = [0.0; 3];
        for (i, l) in lengths.iter_mut().enumerate() {
            let m = &self.motors[i];
            let spool = self.true_zero[i] - r * m.theta;
            // Backlash band: the tendon end stays put until the spool side moves `half` past it.
            let rel = spool - m.slack_pos;
            slack[i] = if rel > half {
                spool - half
            } else if rel < -half {
                spool + half
            } else {
                m.slack_pos
            };
            let stretch = if kc.is_finite() { m.tension / kc } else { 0.0 };
            *l = slack[i] + stretch;
        }
        let q = self.map.arc(lengths).unwrap_or(self.config);
        let excess = compression_excess(&self.section, self.stops, &q);
        if !force && excess > self.excess + 1e-12 {
            return false;
        }
        self.excess = excess;
        for (m, sp) in self.motors.iter_mut().zip(slack) {
            m.slack_pos = sp;
        }
        self.config = clamp_to(&self.section, self.stops, q);
        let s = self.config.length;
        let total = (self.hw.axial_stiffness * (self.section.length_max - s)).max(0.0);
        for m in &mut self.motors {
            m.tension = total / 3.0;
        }
        true
    }

    /// One magnetometer reading, T, in the sensor's frame: the exact field of the magnet at
    /// the sensor for the true arc, read with the sensor's noise, range and LSB.
    ///
    /// The exact field is undefined only on the magnet's own surface, which the sensor cannot
    /// reach: both sit on the backbone, their centres at least the air gap times `length_min /
    /// full_length` apart (7 mm on the first-generation module), and a bend within the stops turns that chord by far less than would
    /// bring the sensor beside the magnet. Were it to happen, the reading saturates on every
    /// axis, as a sensor pressed against a magnet does.
    pub(super) fn field(&mut self) -> [Real; 3] {
        let b = self
            .placement
            .field(&self.config)
            .unwrap_or_else(|_| Vec3::repeat(Real::INFINITY));
        let r = self.settings.magnetometer.read(&b, &mut self.rng);
        [r.x, r.y, r.z]
    }
}

/// Where the body's mechanical stops lie beyond the section's limits
/// ([`SimSettings::stop_margin`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Stops {
    /// Below `length_min`, m.
    length: Real,
    /// Beyond the bend limit, rad.
    bend: Real,
}

impl Stops {
    fn length_min(self, sec: &Section) -> Real {
        sec.length_min - self.length
    }

    fn bend_limit_at(self, sec: &Section, s: Real) -> Real {
        sec.bend_limit_at(s.max(sec.length_min)) + self.bend
    }
}

/// How far `q` is past the stops: length short of the shortest plus bend beyond the
/// largest (times `s`, so both are lengths); 0 inside.
fn compression_excess(sec: &Section, stops: Stops, q: &ExpCoords) -> Real {
    let s = q.length;
    let short = (stops.length_min(sec) - s).max(0.0);
    let bend = (q.bend_angle() - stops.bend_limit_at(sec, s)).max(0.0);
    short + bend * s.max(0.0)
}

/// The nearest arc inside the stops: length clamped, bend scaled down to the stop at that
/// length.
fn clamp_to(sec: &Section, stops: Stops, q: ExpCoords) -> ExpCoords {
    let s = q.length.clamp(stops.length_min(sec), sec.length_max);
    let theta = q.bend_angle();
    let limit = stops.bend_limit_at(sec, s);
    let k = if theta > limit { limit / theta } else { 1.0 };
    ExpCoords::new(s, q.u * k, q.v * k)
}
