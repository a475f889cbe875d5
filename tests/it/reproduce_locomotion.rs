//! The locomotion studies of `cc_toolkit::reproduce` (Figs. 5.2–5.3): the claims their
//! sections make, and the step-rate and rate-scaling checks their text states.

use cc_toolkit::planning::locomotion::{LocomotionSettings, SnakeBody, simulate};
use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::locomotion::{
    self, DURATION, GAMMA, LOW_ANISOTROPY, RATE_HZ, SERPENTINE_BEST, SIDEWINDING_BEST,
    SerpentineSearch, SidewindingSearch, at_alpha, fastest, serpentine,
};

#[test]
fn the_searches_hold_their_claims_and_the_step_rate_does_not_matter() {
    let serp = SerpentineSearch::run().unwrap();
    // The section's own checks (motors never limiting at γ, β = 45° beating 60°, the fall
    // with α, the 3:1 wheels' interior optimum, the twist) all hold.
    let section = serp.section(&Options::default()).unwrap();
    assert!(section.body.contains("40.5"));
    let best = fastest(&serp.low_anisotropy).unwrap();
    let a = best.gait.offset.to_degrees();
    assert!((25.0..=65.0).contains(&a), "{a}");
    // The γ argument of the docs: 4 cm tendons, β = 60°, γ = 90°/s stay below the motors'
    // 0.0793 m/s (r β γ = 0.0658 m/s; chord routing asks a little less).
    let r_beta_gamma = 0.04 * 60f64.to_radians() * GAMMA;
    assert!(
        r_beta_gamma < 0.0793 && r_beta_gamma > 0.06,
        "{r_beta_gamma}"
    );
    // 100 Hz against the study's 50 Hz, at the 3:1 optimum and at the dissertation's gait with
    // the default wheels: the quasi-static steps are first-order accurate in the shape change,
    // and halving the step changes the speed by less than 1 % (the claim of `RATE_HZ`'s docs).
    let fine = LocomotionSettings {
        duration: DURATION,
        rate_hz: 2.0 * RATE_HZ,
        ..LocomotionSettings::default()
    };
    let low = SnakeBody {
        friction: LOW_ANISOTROPY,
        ..SnakeBody::orisnake()
    };
    let v = simulate(&low, &best.gait, &fine).unwrap().speed;
    assert!(
        (v - best.run.speed).abs() < 0.01 * best.run.speed,
        "{v} vs {}",
        best.run.speed
    );
    let at50 = at_alpha(&serp.beta45, 50.0).unwrap();
    let v = simulate(&SnakeBody::orisnake(), &serpentine(45.0, 50.0), &fine)
        .unwrap()
        .speed;
    assert!(
        (v - at50.run.speed).abs() < 0.01 * at50.run.speed,
        "{v} vs {}",
        at50.run.speed
    );
    assert!((SERPENTINE_BEST.speed - 0.0405).abs() < 1e-12);
    // The section's claim that the speeds scale with γ: with a rate-independent friction law
    // and no inertia the motion depends on the path through shape space only, so half the
    // rate over twice the time (the same three periods, twice the steps per period) gives
    // half the speed, to the step-size effect bounded above (1 %).
    let slow = cc_toolkit::planning::GaitParams {
        rate: 0.5 * GAMMA,
        ..serpentine(45.0, 50.0)
    };
    let half = LocomotionSettings {
        duration: 2.0 * DURATION,
        rate_hz: RATE_HZ,
        ..LocomotionSettings::default()
    };
    let v = simulate(&SnakeBody::orisnake(), &slow, &half)
        .unwrap()
        .speed;
    assert!(
        (2.0 * v - at50.run.speed).abs() < 0.01 * at50.run.speed,
        "{v} vs {}",
        at50.run.speed
    );

    let side = SidewindingSearch::run().unwrap();
    side.section(&Options::default()).unwrap();
    let reported = side.at(45.0, 276.0).unwrap();
    assert!(reported.run.follow.limited_by_motors);
    // The step rate (the claim of the section's table): 50 Hz, the study's rate, against
    // 100 Hz within the midpoint rule's (ω Δt)² at 50 Hz, 0.93 %.
    let at = |hz: f64| side.rates.iter().find(|(r, _)| *r == hz).unwrap().1.speed;
    assert!((at(RATE_HZ) - reported.run.speed).abs() < 1e-12);
    let bound = (SIDEWINDING_BEST.parameter / RATE_HZ).powi(2);
    assert!(
        (at(50.0) - at(100.0)).abs() < bound * at(100.0),
        "{} vs {}",
        at(50.0),
        at(100.0)
    );
    assert!(reported.run.speed > SIDEWINDING_BEST.speed / 3.0);
    assert_eq!(locomotion::sections(&Options::default()).unwrap().len(), 3);
}
