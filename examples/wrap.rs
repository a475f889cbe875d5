//! Touch-based wraps of the dissertation's objects (section 5.2), and the picture of Fig. 5.5.
//!
//! `cargo run --release --example wrap [OUT.svg]` (default `target/wraps.svg`): one planar
//! wrap of each object of Tables 5.1/5.2 by the 3-section arm, seen from above (base x–z
//! plane): the object's silhouette grey, intermediate shapes light, the final commanded
//! shape light and the final actual shape bold; and `OUT_spatial.svg`, three spatial wraps
//! of a bottle, a box and a teapot by the 4-section arm (Fig. 5.7).

use cc_toolkit::planning::objects::dissertation_objects;
use cc_toolkit::planning::{WrapMode, WrapObject, WrapProblem, WrapSettings};
use cc_toolkit::plot;
use rand::SeedableRng;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/wraps.svg".into());
    let robot = cc_toolkit::kinematics::Robot::wrap_arm();
    let mut panels = Vec::new();
    for (name, spec) in dissertation_objects() {
        let p = WrapProblem::new(
            robot.clone(),
            &WrapObject::new(spec),
            WrapMode::Planar,
            WrapSettings::default(),
        )?;
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let t = Instant::now();
        let w = p.wrap(None, &mut rng)?;
        let dt = t.elapsed();
        println!(
            "{name:8} {:3} configurations, stop {:?}, {:.2} ms, contacts {:?}",
            w.steps.len(),
            w.stop,
            dt.as_secs_f64() * 1e3,
            w.last().contacts
        );
        assert!(
            w.steps.iter().any(|s| s.contacts.iter().any(|&c| c)),
            "{name}: the arm never touched the object"
        );
        assert!(
            w.stop != cc_toolkit::planning::WrapStop::StepLimit,
            "{name}"
        );
        panels.push(plot::wrap_panel(&p, std::slice::from_ref(&w), name)?);
    }
    plot::wrap_panels(std::path::Path::new(&out), (1200, 1200), 3, &panels)?;
    println!("wrote {out}");

    // Fig. 5.7: three spatial wraps (lifts −0.35, 0, 0.35 rad) of one object per family by
    // the 4-section arm with distal sensors, projected on the same plane.
    let spatial_out = out.replace(".svg", "_spatial.svg");
    let settings = cc_toolkit::planning::classify::WrapDatasetSettings::spatial().wrap;
    let mut panels = Vec::new();
    for (name, spec) in dissertation_objects() {
        if !["bottle1", "box1", "teapot1"].contains(&name) {
            continue;
        }
        let p = WrapProblem::new(
            cc_toolkit::kinematics::Robot::wrap_arm_4(),
            &WrapObject::new(spec),
            WrapMode::Spatial,
            settings,
        )?;
        let wraps = p.wraps(3, &mut rand::rngs::StdRng::seed_from_u64(1))?;
        for w in &wraps {
            println!(
                "{name:8} spatial, lift {:+.2} rad: {:3} configurations, stop {:?}",
                w.lift.unwrap_or(0.0),
                w.steps.len(),
                w.stop
            );
            assert!(
                w.steps.iter().any(|s| s.contacts.iter().any(|&c| c)),
                "{name}"
            );
        }
        panels.push(plot::wrap_panel(&p, &wraps, name)?);
    }
    plot::wrap_panels(std::path::Path::new(&spatial_out), (1200, 420), 3, &panels)?;
    println!("wrote {spatial_out}");
    Ok(())
}
