//! The quasi-static locomotion against a rigid-body dynamics engine (rapier3d): a chain of
//! rigid links on sprung wheels, driven through the serpentine schedule, with inertia.
//!
//! # The dynamic model
//! The OriSnake of [`SnakeBody::orisnake`] as rigid bodies: every rigid base and the head
//! board is a link carrying its mass and an axle, every origami arc is four links (the chords
//! of four equal sub-arcs, a quarter of the arc's mass each, at the QS model's ring places),
//! joined by revolute joints about the vertical. The joints are rapier's kinematic multibody
//! joints: their angles follow the schedule exactly (`θ/8, θ/4, θ/4, θ/4, θ/8` of the module's
//! bend `θ`, the polygon of the arc's chords), while the chain as a whole is a free body moved
//! by gravity, the ground's contact forces and its own inertia. Each axle has two wheels, balls
//! of 1 cm radius (2 g each, taken from the base's mass) on vertical prismatic joints held by
//! equal springs (2000 N/m, critically damped): equal linear springs under a body that is
//! rigid in the vertical, which is the load rule of the QS model at zero gap. The wheels do
//! not turn: contact with the ground is isotropic Coulomb friction, μ = 0.5 both in rapier and
//! in the QS model (`FrictionParams::isotropic(0.5)`), so that both use one friction law (a
//! turning wheel with axle friction has a rectangular limit surface, the QS wheel an
//! elliptic one).
//!
//! # What is compared, and to what tolerance
//! The slow serpentine gait (β = 45°, α = 50°) over its second period (the chain starts from
//! rest with its joints at full speed, and the jolt takes about a period to die out): the net
//! displacement of the centre of mass and the heading change, at γ = 30°/s and 15°/s. An
//! isotropic Coulomb serpenoid creeps in the QS model (its module docs: Coulomb friction is not
//! linear, so nothing pins the body); the dynamics engine checks that claim as well.
//!
//! The QS model leaves out inertia. The parts swing sideways by about `A = 5 cm` at `γ`, so
//! their accelerations are about `A γ²` against the friction's `μ g`: the inertial forces are
//! `ε = A γ² / (μ g)` of the friction forces (2.8·10⁻³ at 30°/s). Coulomb friction is
//! rate-independent, so a force error of relative size `ε` moves each sliding contact by about
//! `ε` of its sliding path, and the body by a few `ε S`, `S` the sliding path of a period (the
//! QS run's dissipated work over `μ m g`, 0.20 m) — not by `ε` of the much smaller net
//! displacement. The test allows `10 ε S` (the turn: over the body length) and checks that the
//! difference is inertia: it must fall as `γ²`, by 2.5 to 6 when γ halves. Measured when this
//! was written: the creep is 39.9 mm per period in the QS model; the dynamics differ by
//! 3.0 mm at 30°/s and 0.76 mm at 15°/s (5.4 ε S both, a ratio of 4.0), and neither model
//! turns (below 10⁻⁴ rad). rapier's step is 4 ms (2 ms moves the result by 0.03 mm); its
//! contacts are soft, and the chord polygon of an arc is 0.16 % shorter than the arc at 45°,
//! both far below the inertia's share.

use cc_planning::GaitParams;
use cc_planning::locomotion::{FrictionParams, LocomotionSettings, SnakeBody, simulate};
use rapier3d_f64::prelude::*;

/// The serpentine gait of the cross-check at `γ = rate_deg` degrees per second.
fn slow_serpentine(rate_deg: f64) -> GaitParams {
    GaitParams {
        bend: 45f64.to_radians(),
        offset: 50f64.to_radians(),
        rate: rate_deg.to_radians(),
        ..GaitParams::serpentine()
    }
}
const MU: f64 = 0.5;
const WHEEL_RADIUS: f64 = 0.01;
const WHEEL_MASS: f64 = 0.002;
const SPRING: f64 = 2000.0;

/// The rigid-link chain in rapier and the handles the run needs.
struct Chain {
    world: PhysicsWorld,
    /// Every body with its mass (links and wheels), for the centre of mass.
    bodies: Vec<RigidBodyHandle>,
    /// The tail link (frame at its centre, x along the body) and its half length.
    tail: (RigidBodyHandle, f64),
    /// The head link and its half length.
    head: (RigidBodyHandle, f64),
    /// Kinematic joints: handle, module, fraction of the module's bend.
    joints: Vec<(MultibodyJointHandle, usize, f64)>,
}

fn point_mass(mass: f64, gyration: f64) -> MassProperties {
    MassProperties::new(
        Vector::ZERO,
        mass,
        Vector::splat(mass * gyration * gyration),
    )
}

fn build(body: &SnakeBody, gait: &GaitParams) -> Chain {
    let mut world = PhysicsWorld {
        gravity: Vector::new(0.0, 0.0, -9.81),
        ..PhysicsWorld::default()
    };
    // 4 ms: 2 ms moves the displacement per period by 0.03 mm.
    world.integration_parameters.dt = 4e-3;
    world.insert_collider(
        ColliderBuilder::cuboid(20.0, 20.0, 0.1)
            .translation(Vector::new(0.0, 0.0, -0.1))
            .friction(MU)
            .friction_combine_rule(CoefficientCombineRule::Average),
        None,
    );
    let rigid_mass = body.module_mass * body.rigid_mass_fraction;
    let chord_mass = (body.module_mass - rigid_mass) / 4.0;
    let drop = body.module.body_radius() + body.wheel_drop;
    // Axis height at rest: the wheels' reach plus the springs' sag under a tenth of the weight.
    let height = drop + body.mass() * 9.81 / 10.0 / SPRING;
    let chord = body.module_length / 4.0;
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    let mut x = 0.0;
    let mut add_link = |world: &mut PhysicsWorld, length: f64, mass: f64| {
        let h = world.insert_body(
            RigidBodyBuilder::dynamic()
                .can_sleep(false)
                .translation(Vector::new(x + 0.5 * length, 0.0, height))
                .additional_mass_properties(point_mass(mass, 0.02)),
        );
        x += length;
        h
    };
    let mut wheel_list: Vec<(RigidBodyHandle, RigidBodyHandle, Vector)> = Vec::new();
    let mut wheels = |world: &mut PhysicsWorld, axle: RigidBodyHandle, bodies: &mut Vec<_>| {
        let at = world.bodies[axle].translation();
        for side in [-0.5, 0.5] {
            let offset = Vector::new(0.0, side * body.wheel_track, -(drop - WHEEL_RADIUS));
            let w = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .translation(at + offset)
                    .additional_mass_properties(point_mass(WHEEL_MASS, WHEEL_RADIUS)),
            );
            world.insert_collider(
                ColliderBuilder::ball(WHEEL_RADIUS)
                    .density(0.0)
                    .friction(MU)
                    .friction_combine_rule(CoefficientCombineRule::Average),
                Some(w),
            );
            let damping = 2.0 * (SPRING * 0.06).sqrt();
            let joint = PrismaticJointBuilder::new(Vector::Z)
                .local_anchor1(offset)
                .local_anchor2(Vector::ZERO)
                .motor_position(0.0, SPRING, damping);
            // An impulse joint: rapier 0.36 cannot drive a motor on a multibody that also has
            // kinematic joints (a dimension mismatch in its motor constraint).
            world.insert_impulse_joint(axle, w, joint);
            bodies.push(w);
            wheel_list.push((w, axle, offset));
        }
    };
    let base_mass = rigid_mass - 2.0 * WHEEL_MASS;
    let mut prev = add_link(&mut world, body.rigid_length, base_mass);
    let tail = (prev, 0.5 * body.rigid_length);
    bodies.push(prev);
    wheels(&mut world, prev, &mut bodies);
    let mut prev_len = body.rigid_length;
    let mut head = tail;
    for i in 0..body.modules {
        let fractions = [0.125, 0.25, 0.25, 0.25];
        for f in fractions {
            let link = add_link(&mut world, chord, chord_mass);
            let joint = RevoluteJointBuilder::new(Vector::Z)
                .local_anchor1(Vector::new(0.5 * prev_len, 0.0, 0.0))
                .local_anchor2(Vector::new(-0.5 * chord, 0.0, 0.0));
            let h = world
                .multibody_joints
                .insert_kinematic(prev, link, joint, true)
                .expect("a tree");
            joints.push((h, i, f));
            bodies.push(link);
            prev = link;
            prev_len = chord;
        }
        let last = i + 1 == body.modules;
        let (length, mass) = if last {
            (body.head_length, body.head_mass - 2.0 * WHEEL_MASS)
        } else {
            (body.rigid_length, base_mass)
        };
        let link = add_link(&mut world, length, mass);
        let joint = RevoluteJointBuilder::new(Vector::Z)
            .local_anchor1(Vector::new(0.5 * prev_len, 0.0, 0.0))
            .local_anchor2(Vector::new(-0.5 * length, 0.0, 0.0));
        let h = world
            .multibody_joints
            .insert_kinematic(prev, link, joint, true)
            .expect("a tree");
        joints.push((h, i, 0.125));
        bodies.push(link);
        wheels(&mut world, link, &mut bodies);
        prev = link;
        prev_len = length;
        if last {
            head = (link, 0.5 * length);
        }
    }
    let wheel_list = wheel_list;
    let mut chain = Chain {
        world,
        bodies,
        tail,
        head,
        joints,
    };
    // The schedule's shape at t = 0: every joint displaced to its share of the bend.
    let (mb_handle, _) = (chain.joints[0].0, ());
    let ndofs = chain
        .world
        .multibody_joints
        .get(mb_handle)
        .unwrap()
        .0
        .ndofs();
    let mut disp = vec![0.0; ndofs];
    for &(h, module, fraction) in &chain.joints {
        let (mb, id) = chain.world.multibody_joints.get(h).unwrap();
        let idx = mb.link(id).unwrap().assembly_id();
        disp[idx] = fraction * bend(gait, module, 0.0);
    }
    let (mb, _) = chain.world.multibody_joints.get_mut(mb_handle).unwrap();
    mb.apply_displacements(&disp);
    mb.forward_kinematics(&chain.world.bodies, false);
    let poses: Vec<(RigidBodyHandle, Pose)> = mb
        .links()
        .map(|l| (l.rigid_body_handle(), *l.local_to_world()))
        .collect();
    for (h, p) in poses {
        chain.world.bodies[h].set_position(p, true);
    }
    for (w, axle, offset) in wheel_list {
        let p = *chain.world.bodies[axle].position() * Pose::from_translation(offset);
        chain.world.bodies[w].set_position(p, true);
    }
    chain
}

/// Module `i`'s bend `θ_i(t)` (rad) of the serpentine schedule.
fn bend(gait: &GaitParams, i: usize, t: f64) -> f64 {
    gait.bend * (gait.rate * t + i as f64 * gait.offset).sin()
}

/// Centre of mass on the ground plane and heading of the tail-to-head chord.
fn observe(chain: &Chain) -> ([f64; 2], f64) {
    let (mut m, mut sum) = (0.0, Vector::ZERO);
    for &h in &chain.bodies {
        let b = &chain.world.bodies[h];
        m += b.mass();
        sum += b.center_of_mass() * b.mass();
    }
    let c = sum / m;
    let end = |(h, half): (RigidBodyHandle, f64), sign: f64| {
        chain.world.bodies[h]
            .position()
            .transform_point(Vector::new(sign * half, 0.0, 0.0))
    };
    let chord = end(chain.head, 1.0) - end(chain.tail, -1.0);
    ([c.x, c.y], chord.y.atan2(chord.x))
}

/// Runs the chain to `t1` (s) and returns the observations at `t0` and `t1`.
fn run_dynamic(chain: &mut Chain, gait: &GaitParams, t0: f64, t1: f64) -> [([f64; 2], f64); 2] {
    let dt = chain.world.integration_parameters.dt;
    let (k0, k1) = ((t0 / dt).round() as usize, (t1 / dt).round() as usize);
    // The heading at the start (positions are set; the masses only after the first step).
    let mut unwrap = observe(chain).1;
    let mut out = [([0.0; 2], 0.0); 2];
    for k in 0..k1 {
        let t = k as f64 * dt;
        // Kinematic joints: the velocity that lands on the schedule at the end of the step.
        for &(h, module, fraction) in &chain.joints {
            let rate = fraction * (bend(gait, module, t + dt) - bend(gait, module, t)) / dt;
            let (mb, id) = chain.world.multibody_joints.get_mut(h).unwrap();
            let idx = mb.link(id).unwrap().assembly_id();
            mb.generalized_velocity_mut()[idx] = rate;
        }
        chain.world.step();
        let (c, h) = observe(chain);
        unwrap += (h - unwrap + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        if k + 1 == k0 {
            out[0] = (c, unwrap);
        }
        if k + 1 == k1 {
            out[1] = (c, unwrap);
        }
    }
    out
}

/// The second period of the gait at `rate_deg` °/s in both models (the dynamic chain starts
/// from rest with the joints at full speed; the jolt has died out after one period):
/// (QS displacement, dynamic displacement, QS turn, dynamic turn, ε, sliding path S).
fn one_period(body: &SnakeBody, rate_deg: f64) -> ([f64; 2], [f64; 2], f64, f64, f64, f64) {
    let gait = slow_serpentine(rate_deg);
    let period = std::f64::consts::TAU / gait.rate;
    let (t0, t1) = (period, 2.0 * period);
    let rate_hz = 100.0;
    let qs = simulate(
        body,
        &gait,
        &LocomotionSettings {
            duration: t1,
            rate_hz,
            ..LocomotionSettings::default()
        },
    )
    .unwrap();
    assert!(!qs.follow.limited_by_motors);
    let (a, b) = (
        &qs.samples[(t0 * rate_hz).round() as usize],
        &qs.samples[(t1 * rate_hz).round() as usize],
    );
    let mut chain = build(body, &gait);
    let [c, d] = run_dynamic(&mut chain, &gait, t0, t1);
    // ε = A γ² / (μ g) with A = 5 cm; S the sliding path over a period, the QS run's
    // dissipated work per period divided by μ m g.
    let eps = 0.05 * gait.rate.powi(2) / (MU * 9.81);
    let sliding = qs.dissipation / 2.0 / (MU * body.mass() * 9.81);
    (
        [b.com[0] - a.com[0], b.com[1] - a.com[1]],
        [d.0[0] - c.0[0], d.0[1] - c.0[1]],
        b.heading - a.heading,
        d.1 - c.1,
        eps,
        sliding,
    )
}

#[test]
fn the_quasi_static_serpentine_is_the_slow_limit_of_rigid_body_dynamics() {
    let body = SnakeBody {
        friction: FrictionParams::isotropic(MU),
        ..SnakeBody::orisnake()
    };
    let norm = |v: [f64; 2]| v[0].hypot(v[1]);
    let mut errors = Vec::new();
    for rate_deg in [30.0, 15.0] {
        let (qs, dynamic, qs_turn, dyn_turn, eps, sliding) = one_period(&body, rate_deg);
        let err = norm([dynamic[0] - qs[0], dynamic[1] - qs[1]]);
        eprintln!(
            "γ = {rate_deg}°/s: QS displacement {qs:?} m, turn {qs_turn:.2e} rad; dynamics \
             {dynamic:?} m, turn {dyn_turn:.2e} rad; difference {err:.2e} m; ε = {eps:.2e}, \
             sliding path {sliding:.4} m"
        );
        // Module docs: the inertia the QS model leaves out moves the body by a few ε S (the
        // constant of order one is about 5.5 with A = 5 cm); 10 ε S bounds it, and the same
        // over the body length bounds the turn. The creep itself is far above that.
        assert!(
            err < 10.0 * eps * sliding,
            "{err} m against ε S = {}",
            eps * sliding
        );
        assert!(
            (dyn_turn - qs_turn).abs() < 10.0 * eps * sliding / body.length(),
            "turn {dyn_turn} against {qs_turn}"
        );
        assert!(norm(qs) > 5.0 * err, "{qs:?}");
        errors.push(err);
    }
    // And the difference is inertia: it falls as γ², by 4 when γ halves (2.5 to 6 allows for
    // rapier's soft contacts and the terms of higher order in ε).
    let ratio = errors[0] / errors[1];
    assert!((2.5..6.0).contains(&ratio), "{errors:?}");
}
