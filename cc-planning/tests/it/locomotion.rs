//! Locomotion on the ground: the quasi-static step against closed forms and its optimality
//! conditions, the gaits' symmetries, contacts of the lifted body, motor limits, bad input.

use cc_kinematics::nalgebra::Vector2;
use cc_planning::locomotion::{
    Contact, ContactFriction, FrictionParams, LocomotionSettings, MotorRate, SnakeBody, StepMethod,
    quasi_static_step, quasi_static_step_conic, simulate,
};
use cc_planning::{GaitParams, PlanError};
use proptest::prelude::*;

fn wheel(x: f64, y: f64, du: Vector2<f64>, load: f64) -> Contact {
    Contact {
        position: Vector2::new(x, y),
        shape_displacement: du,
        rolling_direction: Vector2::new(1.0, 0.0),
        normal_force: load,
        friction: ContactFriction {
            rolling: 0.05,
            lateral: 0.5,
        },
    }
}

#[test]
fn a_straight_body_translating_moves_back_rigidly() {
    // Every contact displaced by the same vector is a rigid translation of the shape: the body
    // moves back by exactly that vector and nothing slides. The solution is a kink of the
    // cost (every contact sticks), found by the cone program to its tolerance: clarabel's
    // default 1e-8 relative gap on a cost of order one in units of the 1 mm scale.
    let du = Vector2::new(0.4e-3, -0.9e-3);
    let contacts: Vec<Contact> = (0..5)
        .map(|k| wheel(0.1 * k as f64, 0.0, du, 1.0 + k as f64))
        .collect();
    let step = quasi_static_step(&contacts).unwrap();
    assert!((step.translation + du).norm() < 1e-8 * du.norm().max(1e-3) * 10.0);
    assert!(step.rotation.abs() < 1e-7);
    assert!(step.dissipation < 1e-9, "{}", step.dissipation);
}

#[test]
fn a_straight_body_stretching_stays_at_its_weighted_median() {
    // Contacts on a line along their rolling direction, stretched about x = 0 by a strain e:
    // contact k is pushed by e x_k. Moving by Δ costs Σ N_k μ_r |Δ + e x_k|, minimal at
    // Δ = −e x_med with x_med the load-weighted median: loads 1, 2, 3, 1, 1 (total 8) put it at
    // the third contact, x = 0.2 m, where the slope jumps from −2 to +4 (units of μ_r e): a
    // sharp minimum, found to the solver's 1e-8 relative tolerance.
    let e = 1e-2;
    let loads = [1.0, 2.0, 3.0, 1.0, 1.0];
    let contacts: Vec<Contact> = loads
        .iter()
        .enumerate()
        .map(|(k, &n)| {
            let x = 0.1 * k as f64;
            wheel(x, 0.0, Vector2::new(e * x, 0.0), n)
        })
        .collect();
    let step = quasi_static_step(&contacts).unwrap();
    assert!(
        (step.translation.x + e * 0.2).abs() < 1e-6 * e,
        "{:?}",
        step.translation
    );
    assert!(step.translation.y.abs() < 1e-6 * e);
    assert!(step.rotation.abs() < 1e-6 * e);
}

fn contact_strategy() -> impl Strategy<Value = Contact> {
    (
        -0.3..0.3f64,
        -0.3..0.3f64,
        -1e-3..1e-3f64,
        -1e-3..1e-3f64,
        0.0..std::f64::consts::TAU,
        0.1..2.0f64,
        0.02..0.6f64,
        0.02..0.6f64,
    )
        .prop_map(|(x, y, ux, uy, a, n, mr, ml)| Contact {
            position: Vector2::new(x, y),
            shape_displacement: Vector2::new(ux, uy),
            rolling_direction: Vector2::new(a.cos(), a.sin()),
            normal_force: n,
            friction: ContactFriction {
                rolling: mr,
                lateral: ml,
            },
        })
}

fn work(contacts: &[Contact], t: Vector2<f64>, r: f64) -> f64 {
    contacts
        .iter()
        .map(|c| {
            let w = t + Vector2::new(-c.position.y, c.position.x) * r + c.shape_displacement;
            let er = c.rolling_direction;
            let el = Vector2::new(-er.y, er.x);
            c.normal_force
                * ((c.friction.rolling * er.dot(&w)).powi(2)
                    + (c.friction.lateral * el.dot(&w)).powi(2))
                .sqrt()
        })
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The step against its definition: the friction forces balance (force and moment), each
    /// lies on or inside its contact's limit ellipse and opposes the sliding there, and no
    /// nearby rigid motion dissipates less. Tolerances: the solvers stop at relative
    /// stationarity 1e-12 (Newton) or a relative duality gap 1e-8 (clarabel) on a cost of
    /// order one in units of the total load times the largest displacement; 1e-6 of those
    /// units covers both with margin.
    #[test]
    fn the_step_balances_friction_and_minimises_work(
        contacts in proptest::collection::vec(contact_strategy(), 2..8),
        conic in any::<bool>(),
    ) {
        let step = if conic {
            quasi_static_step_conic(&contacts).unwrap()
        } else {
            quasi_static_step(&contacts).unwrap()
        };
        let total: f64 = contacts.iter().map(|c| c.normal_force).sum();
        let scale = contacts.iter().map(|c| c.shape_displacement.norm()).fold(0.0, f64::max);
        prop_assert!(step.force_residual <= 1e-6 * total, "{}", step.force_residual);
        prop_assert!(step.moment_residual <= 1e-6 * total * 0.5, "{}", step.moment_residual);
        for (c, f) in contacts.iter().zip(&step.forces) {
            let er = c.rolling_direction;
            let el = Vector2::new(-er.y, er.x);
            let on = ((f.dot(&er) / c.friction.rolling).powi(2)
                + (f.dot(&el) / c.friction.lateral).powi(2))
            .sqrt();
            prop_assert!(on <= c.normal_force * (1.0 + 1e-6), "{on} > {}", c.normal_force);
            let w = step.translation
                + Vector2::new(-c.position.y, c.position.x) * step.rotation
                + c.shape_displacement;
            // Friction never pushes a sliding contact along its sliding.
            prop_assert!(f.dot(&w) <= 1e-6 * total * scale);
        }
        let best = work(&contacts, step.translation, step.rotation);
        prop_assert!((best - step.dissipation).abs() <= 1e-9 * total * scale.max(1e-12) + 1e-15);
        for (dx, dy, dr) in [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 3.0), (-0.7, 0.7, -2.0)] {
            let h = 1e-2 * scale;
            let t = step.translation + Vector2::new(dx, dy) * h;
            prop_assert!(work(&contacts, t, step.rotation + dr * h) >= best - 1e-6 * total * scale);
            let t = step.translation - Vector2::new(dx, dy) * h;
            prop_assert!(work(&contacts, t, step.rotation - dr * h) >= best - 1e-6 * total * scale);
        }
    }
}

fn short() -> LocomotionSettings {
    LocomotionSettings {
        duration: 4.0,
        ..LocomotionSettings::default()
    }
}

fn unlimited() -> LocomotionSettings {
    LocomotionSettings {
        motors: MotorRate {
            tendon_speed_max: 10.0,
        },
        ..short()
    }
}

#[test]
fn a_symmetric_wave_turns_the_body_by_nothing_per_period() {
    // Half a period later the serpentine shape is the mirror image (κ_i(t + π/γ) = −κ_i(t)),
    // so on a left-right symmetric body the second half-period turns the body back by what
    // the first turned it: no net rotation per period. With 100 steps per period the discrete
    // steps of the halves mirror each other exactly; what is left is solver precision, 1e-8
    // relative per step on rotations of order 1e-2 rad, over 400 steps: below 1e-6 rad.
    let run = simulate(
        &SnakeBody::orisnake(),
        &GaitParams::serpentine(),
        &unlimited(),
    )
    .unwrap();
    assert!(!run.follow.limited_by_motors);
    assert!(
        run.rotation_per_period.abs() < 1e-6,
        "{}",
        run.rotation_per_period
    );
    // The heading oscillates within the period, though.
    let h: Vec<f64> = run.samples.iter().map(|s| s.heading).collect();
    let spread =
        h.iter().copied().fold(f64::MIN, f64::max) - h.iter().copied().fold(f64::MAX, f64::min);
    assert!(spread > 0.05, "{spread}");
    // A twisted module breaks the mirror symmetry, and then the body turns.
    let twisted = SnakeBody {
        module_twist: 3f64.to_radians(),
        ..SnakeBody::orisnake()
    };
    let run = simulate(&twisted, &GaitParams::serpentine(), &unlimited()).unwrap();
    assert!(
        run.rotation_per_period.abs() > 1e-4,
        "{}",
        run.rotation_per_period
    );
}

#[test]
fn a_standing_wave_goes_nowhere() {
    // α = 0 bends every module in phase: the shape goes back and forth along one path, and a
    // rate-independent friction law undoes on the way back what it did on the way out. Per
    // period the steps of the second half retrace the first's in reverse to solver precision
    // (1e-8 relative on displacements of order 1 mm per step).
    let gait = GaitParams {
        offset: 0.0,
        ..GaitParams::serpentine()
    };
    let run = simulate(&SnakeBody::orisnake(), &gait, &unlimited()).unwrap();
    assert!(
        run.displacement_per_period < 1e-5,
        "{}",
        run.displacement_per_period
    );
    let wave = simulate(
        &SnakeBody::orisnake(),
        &GaitParams::serpentine(),
        &unlimited(),
    )
    .unwrap();
    assert!(
        wave.displacement_per_period > 0.05,
        "{}",
        wave.displacement_per_period
    );
}

#[test]
fn wheels_are_what_propels_the_serpentine_gait() {
    // With isotropic Coulomb friction the gait still creeps (Coulomb friction is not linear,
    // so nothing pins the body as linear drag pins its load-weighted centroid), but the
    // wheels' anisotropy is what makes it a gait: the same schedule with isotropic contacts is
    // less than a tenth as fast, and speed grows with the lateral-to-rolling ratio.
    let gait = GaitParams::serpentine();
    let speed = |friction: FrictionParams| {
        let body = SnakeBody {
            friction,
            ..SnakeBody::orisnake()
        };
        simulate(&body, &gait, &unlimited()).unwrap().speed
    };
    let iso = speed(FrictionParams::isotropic(0.3));
    let mut last = iso;
    for lateral in [0.1, 0.2, 0.5] {
        let v = speed(FrictionParams {
            wheel_rolling: 0.05,
            wheel_lateral: lateral,
            shell: 0.3,
        });
        assert!(v > last, "lateral {lateral}: {v} <= {last}");
        last = v;
    }
    assert!(iso < 0.1 * last, "{iso} vs {last}");
    // But it is not zero, and not a discretisation error: 50 and 200 steps per second give
    // the same speed to 1 % (the steps are first order in the shape change; 4x finer moved
    // it by 0.1 % when this was written).
    assert!(iso > 0.03 * last, "{iso} vs {last}");
    let iso_body = SnakeBody {
        friction: FrictionParams::isotropic(0.3),
        ..SnakeBody::orisnake()
    };
    let at = |rate_hz: f64| {
        simulate(
            &iso_body,
            &gait,
            &LocomotionSettings {
                rate_hz,
                ..unlimited()
            },
        )
        .unwrap()
        .speed
    };
    let (coarse, fine) = (at(50.0), at(200.0));
    assert!((coarse - fine).abs() < 0.01 * fine, "{coarse} vs {fine}");
}

#[test]
fn the_flat_body_rests_on_every_wheel_and_the_sidewinder_lifts() {
    let body = SnakeBody::orisnake();
    let run = simulate(&body, &GaitParams::serpentine(), &short()).unwrap();
    // Two wheels under every module and under the head.
    assert!(
        run.samples
            .iter()
            .all(|s| s.contacts == 2 * (body.modules + 1))
    );
    // The flat body never tips, so no step is redone in parts; the sidewinder rolls over
    // its support edges and its tipping steps (10 ms) are redone in two 5 ms parts.
    assert_eq!(run.solves, run.steps);
    let side = simulate(&body, &GaitParams::sidewinding(), &short()).unwrap();
    assert!(side.solves > side.steps, "{} solves", side.solves);
    assert!(side.solves <= 2 * side.steps, "{} solves", side.solves);
    let most = side.samples.iter().map(|s| s.contacts).max().unwrap();
    assert!(most < 2 * (body.modules + 1), "{most}");
    assert!(side.speed > 0.0);
    assert_eq!(side.failed_steps, 0);
}

#[test]
fn the_sidewinding_speed_does_not_depend_on_the_step_rate() {
    // The dissertation's sidewinding gait (motor-limited) over nine whole periods at 50, 100
    // and 200 steps per second. Tips are events inside a step: they are placed to
    // TIP_RESOLUTION (5 ms) and the motors are stepped in parts of FOLLOW_RESOLUTION (1 ms)
    // whatever the rate, so the rates differ only in the steps without events. Those take
    // positions, loads and friction at the middle of the step, a midpoint rule: its relative
    // error is of the order of the square of the gait phase a step covers, (ω Δt)², 0.93 % at
    // 50 Hz and 0.23 % at 100 Hz. (Without the event handling, 50 and 100 Hz differed by
    // 2.5 %.)
    let body = SnakeBody::orisnake();
    let gait = GaitParams::sidewinding();
    let at = |rate_hz: f64| {
        let run = simulate(
            &body,
            &gait,
            &LocomotionSettings {
                duration: 12.0,
                rate_hz,
                ..LocomotionSettings::default()
            },
        )
        .unwrap();
        assert_eq!(run.failed_steps, 0);
        run.speed
    };
    let (v50, v100, v200) = (at(50.0), at(100.0), at(200.0));
    let phase = |rate_hz: f64| (gait.rate / rate_hz).powi(2);
    assert!((v50 - v100).abs() < phase(50.0) * v100, "{v50} vs {v100}");
    assert!(
        (v100 - v200).abs() < phase(100.0) * v200,
        "{v100} vs {v200}"
    );
}

#[test]
fn fast_schedules_are_limited_by_the_motors() {
    // Sidewinding at 276°/s with β = 45° asks r β ω = 0.04 × 0.785 × 4.82 = 0.151 m/s of a
    // tendon (chord routing: a few per cent less); the motors give 0.0793 m/s.
    let body = SnakeBody::orisnake();
    let run = simulate(&body, &GaitParams::sidewinding(), &short()).unwrap();
    assert!(run.follow.limited_by_motors);
    assert!(
        run.follow.required_tendon_speed > 0.13,
        "{}",
        run.follow.required_tendon_speed
    );
    assert!(run.follow.max_tendon_lag > 0.0);
    // A slow serpentine is followed exactly.
    let slow = GaitParams {
        rate: 90f64.to_radians(),
        ..GaitParams::serpentine()
    };
    let run = simulate(&body, &slow, &short()).unwrap();
    assert!(!run.follow.limited_by_motors);
    assert_eq!(run.follow.max_tendon_lag, 0.0);
    // The conic fallback and Newton agree where both apply: every step was solved.
    assert_eq!(run.failed_steps, 0);
}

#[test]
fn the_newton_shortcut_agrees_with_the_cone_program() {
    // A sliding configuration (every contact slides): both methods reach the same minimiser.
    let contacts: Vec<Contact> = (0..6)
        .map(|k| {
            let a = 0.7 * k as f64;
            let mut c = wheel(
                0.1 * k as f64,
                0.03 * a.sin(),
                Vector2::new(1e-3 * a.cos(), 1e-3 * (1.3 * a).sin()),
                1.0,
            );
            c.rolling_direction = Vector2::new(a.cos(), a.sin());
            c
        })
        .collect();
    let a = quasi_static_step(&contacts).unwrap();
    let b = quasi_static_step_conic(&contacts).unwrap();
    assert_eq!(a.method, StepMethod::Newton);
    assert_eq!(b.method, StepMethod::Conic);
    // Clarabel's 1e-8 relative tolerance on a strictly convex smooth minimum: the minimisers
    // agree to about the square root of the gap in units of the 1 mm scale.
    assert!((a.translation - b.translation).norm() < 1e-4 * 1e-3);
    assert!((a.dissipation - b.dissipation).abs() < 1e-8 * 6.0 * 0.6 * 1e-3);
}

#[test]
fn a_planted_contact_sticks_and_the_shortcut_certifies_it() {
    // A heavy isotropic contact (10 N, μ = 0.5: it holds up to 5 N) and three light wheels
    // (1 N each, at most 0.5 N of friction each): the light ones can never balance a sliding
    // heavy one, so the heavy contact sticks and the body pivots about it. The shortcut must
    // find that case (not the cone program) and agree with the cone program: its motion is the
    // exact minimiser, so clarabel's costs at least as much (to rounding, 1e-12 of the scale
    // N·|δu|), and no more than its 1e-8 relative tolerance above it.
    let mut planted = wheel(0.0, 0.0, Vector2::new(0.6e-3, -0.2e-3), 10.0);
    planted.friction = ContactFriction::isotropic(0.5);
    let mut contacts = vec![planted];
    for (k, (x, y)) in [(0.15, 0.02), (-0.12, 0.05), (0.05, -0.1)]
        .iter()
        .enumerate()
    {
        let a = 1.1 * k as f64;
        let mut c = wheel(*x, *y, Vector2::new(1e-3 * a.cos(), 1e-3 * a.sin()), 1.0);
        c.rolling_direction = Vector2::new((0.4 + a).cos(), (0.4 + a).sin());
        contacts.push(c);
    }
    let fast = quasi_static_step(&contacts).unwrap();
    let reference = quasi_static_step_conic(&contacts).unwrap();
    assert_eq!(fast.method, StepMethod::NewtonSticking);
    // The planted contact does not slide: the body moves it back by its shape displacement.
    let w = fast.translation
        + Vector2::new(-contacts[0].position.y, contacts[0].position.x) * fast.rotation
        + contacts[0].shape_displacement;
    assert!(w.norm() < 1e-12, "{w:?}");
    // Its friction balances the others' and stays inside its limit (5 N).
    assert!(fast.forces[0].norm() < 5.0);
    assert!(fast.force_residual < 1e-9 * 13.0, "{}", fast.force_residual);
    assert!(
        fast.moment_residual < 1e-9 * 13.0,
        "{}",
        fast.moment_residual
    );
    let scale = 13.0 * 1e-3;
    let (best, conic) = (
        work(&contacts, fast.translation, fast.rotation),
        work(&contacts, reference.translation, reference.rotation),
    );
    assert!(conic >= best - 1e-12 * scale, "{conic} < {best}");
    assert!(conic - best <= 1e-8 * scale, "{conic} vs {best}");
}

#[test]
fn bad_input_is_refused_with_its_name() {
    let body = SnakeBody::orisnake();
    let gait = GaitParams::serpentine();
    let e = simulate(
        &body,
        &gait,
        &LocomotionSettings {
            duration: f64::NAN,
            ..short()
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            PlanError::Setting {
                name: "duration [s]",
                ..
            }
        ),
        "{e}"
    );
    let e = simulate(&body, &GaitParams { rate: -1.0, ..gait }, &short()).unwrap_err();
    assert!(e.to_string().contains("gait rate"), "{e}");
    let bad = SnakeBody {
        module_length: 0.5,
        ..SnakeBody::orisnake()
    };
    assert!(matches!(
        bad.validate(),
        Err(PlanError::InvalidRobot { .. })
    ));
    let bad = SnakeBody {
        friction: FrictionParams {
            wheel_lateral: -0.1,
            ..FrictionParams::default()
        },
        ..SnakeBody::orisnake()
    };
    let e = bad.validate().unwrap_err();
    assert!(e.to_string().contains("friction.wheel_lateral"), "{e}");
    let mut c = wheel(0.0, 0.0, Vector2::new(1e-3, 0.0), 1.0);
    c.rolling_direction = Vector2::new(2.0, 0.0);
    assert!(quasi_static_step(&[c]).is_err());
    let e = simulate(
        &body,
        &gait,
        &LocomotionSettings {
            duration: 1e9,
            ..short()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("1e6 steps"), "{e}");
}

#[test]
fn parameters_round_trip_through_json() {
    let body = SnakeBody {
        module_twist: 0.01,
        ..SnakeBody::orisnake()
    };
    let s = serde_json::to_string(&body).unwrap();
    let back: SnakeBody = serde_json::from_str(&s).unwrap();
    assert_eq!(back, body);
    let partial: SnakeBody = serde_json::from_str(r#"{"head_mass": 0.1}"#).unwrap();
    assert_eq!(partial.head_mass, 0.1);
    assert_eq!(partial.modules, 4);
    let settings: LocomotionSettings = serde_json::from_str(r#"{"duration": 3}"#).unwrap();
    assert_eq!(settings.rate_hz, 100.0);
    assert!(serde_json::from_str::<SnakeBody>(r#"{"wheels": 3}"#).is_err());
}

#[test]
fn the_body_is_four_tenths_of_a_metre_and_its_mass_adds_up() {
    let body = SnakeBody::orisnake();
    assert!((body.length() - 0.40).abs() < 1e-12);
    assert!((body.mass() - (4.0 * 0.135 + 0.05)).abs() < 1e-12);
}

#[test]
fn the_straight_body_starts_along_world_x_from_the_origin() {
    // α = 0: every module's curvature is β/s · sin(γ t) = 0 at t = 0, a straight body. It lies
    // along world x with its tail at the origin (the module docs' frame), so its centre of
    // mass is on the x axis at the mass-weighted mean of the parts' centres: rigid bases at
    // 5 mm + 9 cm·i, the arcs' rings at 1 cm + 9 cm·i + 2 cm·(j + ½), the head at 38 cm.
    let body = SnakeBody::orisnake();
    let gait = GaitParams {
        offset: 0.0,
        ..GaitParams::serpentine()
    };
    let run = simulate(
        &body,
        &gait,
        &LocomotionSettings {
            duration: 0.1,
            ..LocomotionSettings::default()
        },
    )
    .unwrap();
    let rigid = body.module_mass * body.rigid_mass_fraction;
    let ring = (body.module_mass - rigid) / 4.0;
    let mut moment = body.head_mass * 0.38;
    for i in 0..4 {
        let start = 0.09 * i as f64;
        moment += rigid * (start + 0.005);
        for j in 0..4 {
            moment += ring * (start + 0.01 + 0.02 * (j as f64 + 0.5));
        }
    }
    let x = moment / body.mass();
    let s0 = run.samples[0];
    // Rounding of the forward kinematics and the leveling rotation only: 1e-12 m.
    assert!((s0.com[0] - x).abs() < 1e-12, "{:?} vs {x}", s0.com);
    assert!(s0.com[1].abs() < 1e-12, "{:?}", s0.com);
    assert!(s0.heading.abs() < 1e-12, "{}", s0.heading);
}
