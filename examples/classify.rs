//! Shape-based classification from simulated wraps (section 5.2).
//!
//! Trains a linear SVM on wraps of simulated bottles, boxes and teapots (as the dissertation:
//! 10, 10 and 6), then classifies held-out objects of other sizes with 10 % missed touches,
//! 5 mm / 5° object pose noise and 1 mm / 1° shape-measurement noise, and finally the real
//! objects of Tables 5.1 and 5.2 in the tables' layout. Planar wraps use the 3-section arm,
//! spatial wraps (three lifts) the 4-section arm; each with the objects in their default
//! orientation and in any orientation (uniform yaw, in training and test).
//!
//! `cargo run --release --example classify [-- TRAIN_SCALE TEST_PER_CLASS]`
//! (TRAIN_SCALE 1 = 10/10/6 training objects; default test 50 per class).

use cc_toolkit::kinematics::Robot;
use cc_toolkit::planning::ObjectClass;
use cc_toolkit::planning::WrapObject;
use cc_toolkit::planning::classify::{
    Confusion, Perturbation, ShapeClassifier, SvmSettings, WrapDatasetSettings, simulate_dataset,
    trial,
};
use cc_toolkit::planning::objects::{ObjectFamilies, dissertation_objects};
use rand::SeedableRng;
use std::f64::consts::PI;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let scale = args.first().copied().unwrap_or(1).max(1);
    let test_n = args.get(1).copied().unwrap_or(50).max(1);
    let families = ObjectFamilies::default();
    let counts = [10 * scale, 10 * scale, 6 * scale];
    let mut summary = Vec::new();
    for (label, settings, robot) in [
        (
            "planar, 1 wrap, 3-section arm",
            WrapDatasetSettings::default(),
            Robot::wrap_arm(),
        ),
        (
            "spatial, 3 wraps, 4-section arm",
            WrapDatasetSettings::spatial(),
            Robot::wrap_arm_4(),
        ),
    ] {
        for (orientation, spread) in [("default orientation", 0.0), ("any orientation", PI)] {
            let train_noise = Perturbation {
                position: 0.005,
                yaw: 0.1,
                yaw_spread: spread,
                ..Perturbation::none()
            };
            let test_noise = Perturbation {
                yaw_spread: spread,
                ..Perturbation::evaluation()
            };
            let start = std::time::Instant::now();
            let train = simulate_dataset(
                &robot,
                &families,
                counts,
                &settings,
                &train_noise,
                1,
                |_, _| {},
            )?;
            let model = ShapeClassifier::train_on(
                &train,
                settings,
                Some(robot.description().clone()),
                SvmSettings::default(),
            )?;
            let test = simulate_dataset(
                &robot,
                &families,
                [test_n; 3],
                &settings,
                &test_noise,
                2,
                |_, _| {},
            )?;
            let mut confusion = Confusion::default();
            for t in &test {
                confusion.add(t.class, model.predict(&t.descriptor)?.class);
            }
            println!(
                "## {label}, {orientation}: trained on {counts:?}, {} held-out objects, {:.1} s",
                test.len(),
                start.elapsed().as_secs_f64()
            );
            println!("held-out accuracy {:.1} %", 100.0 * confusion.accuracy());
            println!(
                "{:>9} | {:>6} {:>6} {:>6}",
                "true\\pred", "bottle", "box", "teapot"
            );
            for c in ObjectClass::ALL {
                let r = confusion.counts[c.index()];
                println!("{:>9} | {:>6} {:>6} {:>6}", c.name(), r[0], r[1], r[2]);
            }
            summary.push((label, orientation, confusion.accuracy()));
            if spread != 0.0 {
                println!();
                continue;
            }
            // Tables 5.1/5.2: the real objects' sizes, wrapped with the evaluation's noise.
            println!(
                "\n{:8} | {:15} | {:>12} | {:10} | {:>11}",
                "object", "dimension (cm)", "avg. # conf.", "prediction", "probability"
            );
            let mut rng = rand::rngs::StdRng::seed_from_u64(3);
            for (name, spec) in dissertation_objects() {
                let tr = trial(
                    &robot,
                    &WrapObject::new(spec.clone()),
                    &settings,
                    &test_noise,
                    &mut rng,
                )?;
                let p = model.predict(&tr.descriptor)?;
                let s = spec.size();
                let configs = tr.wraps.iter().map(|w| w.steps.len()).sum::<usize>() as f64
                    / tr.wraps.len() as f64;
                println!(
                    "{name:8} | {:>3.0} x {:>2.0} x {:>2.0}    | {configs:>12.0} | {:10} | {:>11.2}",
                    s[0] * 100.0,
                    s[1] * 100.0,
                    s[2] * 100.0,
                    p.class.name(),
                    p.probabilities[p.class.name()]
                );
            }
            println!();
        }
    }
    println!("## summary (held-out accuracy)");
    for (label, orientation, acc) in &summary {
        println!("{label:32} {orientation:20} {:5.1} %", 100.0 * acc);
    }
    // Far better than chance (1/3) in the default orientation, or something broke.
    assert!(
        summary
            .iter()
            .filter(|s| s.1 == "default orientation")
            .all(|s| s.2 > 0.6)
    );
    Ok(())
}
