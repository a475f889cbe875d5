//! Every table and figure of the dissertation that this library reproduces, run again and
//! written to `RESULTS.md` (pictures in `results/`).
//!
//! Run with `cargo run --release --example reproduce` (all areas) or
//! `cargo run --release --example reproduce -- AREA [AREA …]` to print only those areas
//! (`kinematics`, `module`, `arm`, `ik`, `grow`, `sensing`, `wrap`, `locomotion`, `workspace`, `mechanics`, `calibrate`) without touching
//! `RESULTS.md`. Every study checks the claims it prints and the run fails if one does not hold.

use cc_toolkit::reproduce::{self, Options};
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let names: Vec<String> = std::env::args().skip(1).collect();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let plot_dir = Path::new("results");
    let opts = Options {
        plots: Some(root.join(plot_dir)),
    };
    let areas = reproduce::run(&names, &opts)?;
    let md = reproduce::results_markdown(&areas, plot_dir);
    if names.is_empty() {
        // Whole or not at all: a temporary file beside RESULTS.md, then a rename.
        let path = root.join("RESULTS.md");
        let tmp = root.join(".RESULTS.md.tmp");
        std::fs::write(&tmp, &md)?;
        std::fs::rename(&tmp, &path)?;
        println!("wrote {}", path.display());
    } else {
        print!("{md}");
    }
    Ok(())
}
