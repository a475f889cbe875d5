//! Calibrates the real ftdcr robot (opencr-mujoco's motion capture, `fixtures/ftdcr_v4/`) from
//! its nominal geometry and its single-tendon pulls, evaluates it on the validation recording,
//! prints the table beside opencr-mujoco's figures and draws measured against predicted tip
//! paths (top and side view, before and after calibration).
//!
//! `cargo run --release --example calibrate_ftdcr [-- OUT_DIR]` (default `target/calibrate_ftdcr`);
//! fails unless the validation RMSE (mean offset removed) is at most 6 mm. The same study is the
//! `calibrate` area of `RESULTS.md` (`cc_toolkit::reproduce::calibrate`).

use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::calibrate::sections;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let dir = std::env::args().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/calibrate_ftdcr"),
        PathBuf::from,
    );
    // The study checks its claims (converged, validation ≤ 6 mm and below opencr-mujoco's
    // best) and returns an error when one does not hold.
    let secs = sections(&Options {
        plots: Some(dir.clone()),
    })?;
    for s in &secs {
        println!("{}", s.markdown(&dir));
    }
    Ok(())
}
