//! Snake locomotion on the ground (section 5.1): the OriSnake's body, its wheels and shell on
//! a plane with Coulomb friction, following the gaits of [`crate::gait`] through the module
//! limits and the motors' speed, moved by the quasi-static balance of friction.
//!
//! | item | what it is |
//! | --- | --- |
//! | [`SnakeBody`], [`FrictionParams`] | the OriSnake: modules, rigid bases, head board, wheels, masses, friction |
//! | [`ShapeModel`], [`BodyShape`] | the body's contact candidates and centre of mass for module configurations |
//! | [`settle`], [`Rest`] | how the body rests on the ground: tipping to a stable support, loads on a suspension |
//! | [`Contact`], [`quasi_static_step`], [`PlanarStep`] | the minimum-dissipation planar motion of a step (SOCP, clarabel) |
//! | [`MotorRate`], [`GaitFollower`], [`FollowReport`] | the schedule through the module limits and the motors' tendon speed |
//! | [`simulate`], [`LocomotionSettings`], [`Locomotion`], [`TIP_RESOLUTION`] | a gait on the ground: centre-of-mass path, heading, speed |
//! | [`sweep`], [`SweepRow`], [`fastest`] | parameter searches |
//!
//! # The model
//! 1. **Schedule.** Each module's arc at time `t` is [`GaitParams::module_at`](crate::GaitParams::module_at)
//!    at the held length [`SnakeBody::module_length`], its bend clamped to the module's limit.
//! 2. **Motors.** [`GaitFollower`] moves the tendons towards that command no faster than
//!    [`MotorRate::tendon_speed_max`] (Table 2.1's motor on the module's spool); when it cannot
//!    keep up, [`FollowReport::limited_by_motors`] says so.
//! 3. **Shape.** Forward kinematics of the body ([`SnakeBody::robot`]) gives the contact
//!    candidates (wheels, shell rings) and the centre of mass from the modules' masses.
//! 4. **Rest.** [`settle`] tips the body from its previous ground plane to a stable one and
//!    loads the candidates near the ground. For the serpentine gait the body stays flat on its
//!    wheels; for sidewinding it lifts and rolls, and the lifted parts carry nothing.
//! 5. **Motion.** Slow gaits are quasi-static: the planar rigid motion over the step is the
//!    minimiser of the friction work ([`quasi_static_step`]), a second-order cone program
//!    solved with clarabel. Wheels have an elliptic limit surface with a rolling and a
//!    lateral coefficient; the shell is isotropic.
//!
//! # Step rate
//! [`LocomotionSettings::rate_hz`] sets the samples of the run; the result should not depend
//! on it. Three things made the sidewinding speed move with it (2.5 % between 50 and 100 Hz
//! at β = 45°, ω = 276°/s), each fixed:
//! * **Tips are events.** Sidewinding rolls the body over the edges of its support many
//!   times a period, and a tip happens when the centre of mass leaves the support, inside a
//!   step. A step that tips is redone in equal parts of at most [`TIP_RESOLUTION`] (5 ms), so
//!   the tip is placed to that resolution at every rate up to 200 Hz.
//! * **A tip is a rotation about the support, not sliding.** The tip turns the body first,
//!   each tip about its own edge ([`Rest::tipping`]), and the friction step then takes the
//!   shape change alone, both of its ends seen in the tipped pose: parts that swing through
//!   the air during a tip do not slide on the ground.
//! * **The motors are a pursuit.** [`GaitFollower`] moves in parts of at most
//!   [`FOLLOW_RESOLUTION`] (1 ms), so the motor-limited bend does not depend on the step.
//!
//! What is left is the midpoint rule of the steps without events, of relative order
//! `(ω Δt)²` (0.9 % at 50 Hz for ω = 276°/s); measured when this was written, the speed at
//! 25, 50, 100 and 200 Hz is 80.6, 80.4, 80.5 and 80.4 mm/s, and a test holds 50 against
//! 100 Hz and 100 against 200 Hz to `(ω Δt)²`. The tip resolution itself has an error: with
//! steps of 0.625 ms (1600 Hz, every step finer than 5 ms) the speed is 80.0 mm/s, 0.5 % lower.
//!
//! # Frames and units
//! SI units. The world frame has `z` up and the ground at `z = 0`; the straight body starts
//! along world `x` with its tail at the origin, wheels down. The body frame is described in
//! [`body`](SnakeBody) (tail end, `z` towards the head, `x` the serpentine bending direction).
//!
//! # Validation
//! The tests check the step against closed forms (a straight body translating, the
//! weighted-median rule of a straight body stretching on wheels, a planted contact), the
//! symmetries of the serpentine gait (no net rotation per period for a mirror-symmetric body,
//! no net motion for a standing wave), the friction forces against the limit surfaces and
//! force balance, the step rate («Step rate» above), and the whole model against rigid-body
//! dynamics: rapier3d (a dev-dependency) drives a chain of rigid links on sprung wheels
//! through a slow isotropic serpentine, with inertia; its displacement per period differs
//! from the quasi-static one by 7.5 % at γ = 30°/s and 1.9 % at 15°/s, falling as γ², the
//! inertia the quasi-static model leaves out (`tests/it/locomotion_rapier.rs` derives the
//! tolerance).
//!
//! An isotropic-friction serpenoid does *not* stand still here. Zero net speed is the closed
//! form for linear (viscous) isotropic drag, where force balance pins the load-weighted
//! centroid; Coulomb friction is rate-independent but not linear, and a shape change that
//! slides different contacts on its way out and back moves the body (the three-mass crawler
//! on an isotropic floor is the simplest case). The OriSnake's default serpentine with every
//! contact isotropic creeps at 3–10 % of its wheeled speed, the same at 50 and 200 steps
//! per second (so not a discretisation error); the tests check both, and that the speed
//! grows with the wheels' lateral-to-rolling ratio.
//!
//! # Chapter 5.1, measured
//! The searches of Figs. 5.2 and 5.3 (serpentine: β × α; sidewinding: β × ω), the speeds
//! beside the dissertation's, and why they differ are `cc_toolkit::reproduce::locomotion`:
//! see `RESULTS.md` at the repository root, sections «Serpentine parameter search» and
//! «Sidewinding parameter search».
//!
//! # Performance
//! Medians of `taskset -c 0 cargo bench --bench cc -- locomotion/` (release, one core of the
//! 2-core machine, load average 0.5–0.8 when measured): a 10 s serpentine run at 100 Hz takes
//! 23 ms (most steps certified by Newton, 1.8 µs for ten sliding contacts; the 1 ms parts of
//! the motor follower cost about 5 ms of it), a 10 s sidewinding run 39 ms (1551 solves, its
//! tipping steps redone in 5 ms parts; 95 % of them certified with one contact sticking, 2 %
//! by the cone program at 99 µs for ten contacts), and the 18 runs of the serpentine search
//! (β ∈ {45°, 60°} × nine α, 10 s at 100 Hz each) 0.43 s. Both gaits meet the 50 ms
//! per 10 s gait at 100 Hz (under a load average of 2–4 from other work the sidewinding run
//! took 41–44 ms). Before the sticking shortcut it took 65 ms (every step a cone program).
//!
//! # Limitations
//! * Quasi-static: no inertia, so no coasting on the wheels and no dynamic tipping; the
//!   tipping has no rolling resistance (a body tips as soon as its centre of mass leaves
//!   the support).
//! * The shell is rigid and the modules are torsion-free constant-curvature arcs; a module's
//!   fabrication twist ([`SnakeBody::module_twist`]) is the only torsion.
//! * Where this departs from the dissertation: it gives no friction coefficients, wheel
//!   geometry, head-board mass or bending rate `γ`; the values taken are in the field docs
//!   of [`SnakeBody`] and [`FrictionParams`].

mod body;
mod contact;
mod follow;
mod simulate;

pub use body::{
    BodyShape, CandidateKind, FrictionParams, GRAVITY, Rest, RestContact, RestStatus, ShapeModel,
    SnakeBody, Tip, settle,
};
pub use contact::{
    Contact, ContactFriction, PlanarStep, StepMethod, StepStatus, quasi_static_step,
    quasi_static_step_conic,
};
pub use follow::{FOLLOW_RESOLUTION, FollowReport, GaitFollower, MotorRate};
pub use simulate::{
    Locomotion, LocomotionSample, LocomotionSettings, MAX_STEPS, Snapshot, SweepRow,
    TIP_RESOLUTION, fastest, simulate, sweep, sweep_with_progress,
};
