//! Shape-based classification from simulated wraps (section 5.2): train a linear SVM on
//! wraps of simulated bottles, boxes and teapots, then classify held-out objects of other
//! sizes with missed touches and pose noise, and the real objects of Tables 5.1 and 5.2.
//!
//! `cargo run --release --example classify [-- TRAIN_PER_CLASS TEST_PER_CLASS]`
//! (defaults 10 and 20; the dissertation trained on 10 bottles, 10 boxes and 6 teapots).

use cc_toolkit::planning::classify::{
    Confusion, DatasetSettings, Perturbation, ShapeClassifier, SvmSettings, simulate_dataset, trial,
};
use cc_toolkit::planning::objects::{ObjectFamilies, dissertation_objects};
use cc_toolkit::planning::{ObjectClass, WrapObject};
use rand::SeedableRng;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let train_n = args.first().copied().unwrap_or(10);
    let test_n = args.get(1).copied().unwrap_or(20);
    let robot = cc_toolkit::kinematics::Robot::wrap_arm();
    let families = ObjectFamilies::default();
    let train_noise = Perturbation {
        position: 0.005,
        yaw: 0.1,
        ..Perturbation::none()
    };
    for (label, settings, robot) in [
        ("planar, 1 wrap", DatasetSettings::default(), robot.clone()),
        ("spatial, 3 wraps", DatasetSettings::spatial(), cc_toolkit::kinematics::Robot::wrap_arm_4()),
    ] {
        let counts = [train_n, train_n, (train_n * 6).div_ceil(10).max(2)];
        let t = std::time::Instant::now();
        let train = simulate_dataset(&robot, &families, counts, &settings, &train_noise, 1, |_, _| {})?;
        let model = ShapeClassifier::train_on(&train, settings, Some(robot.description().clone()), SvmSettings::default())?;
        let test = simulate_dataset(
            &robot,
            &families,
            [test_n; 3],
            &settings,
            &Perturbation::evaluation(),
            2,
            |_, _| {},
        )?;
        let mut confusion = Confusion::default();
        for t in &test {
            confusion.add(t.class, model.predict(&t.descriptor)?.class);
        }
        println!("## {label}: trained on {counts:?}, {} held-out objects ({:.1} s)", test.len(), t.elapsed().as_secs_f64());
        println!("held-out accuracy {:.1} %", 100.0 * confusion.accuracy());
        println!("{:>8} | {:>7} {:>7} {:>7}", "true\\pred", "bottle", "box", "teapot");
        for c in ObjectClass::ALL {
            let r = confusion.counts[c.index()];
            println!("{:>9} | {:>7} {:>7} {:>7}", c.name(), r[0], r[1], r[2]);
        }
        println!("\n{:8} | {:18} | {:>8} | {:10} | {:>11}", "object", "dimension (cm)", "# config", "prediction", "probability");
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        for (name, spec) in dissertation_objects() {
            let tr = trial(&robot, &WrapObject::new(spec.clone()), &settings, &Perturbation::evaluation(), &mut rng)?;
            let p = model.predict(&tr.descriptor)?;
            let s = spec.size();
            let configs = tr.wraps.iter().map(|w| w.steps.len()).sum::<usize>() as f64 / tr.wraps.len() as f64;
            println!(
                "{name:8} | {:>4.0} x {:>3.0} x {:>3.0}    | {configs:>8.0} | {:10} | {:>11.2}",
                s[0] * 100.0, s[1] * 100.0, s[2] * 100.0,
                p.class.name(),
                p.probabilities[p.class.name()]
            );
        }
        println!();
    }
    Ok(())
}
