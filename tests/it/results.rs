//! `RESULTS.md` is what the code produces: every study runs again here and every figure in the
//! committed file must match (wall-clock times, marked †, excepted).

use cc_toolkit::reproduce::{self, Options, report::mask_timings};
use std::path::Path;

#[test]
fn results_md_is_current() {
    // The pictures are drawn too (into a scratch directory), so their links match and the
    // plotting code runs.
    let scratch = std::env::temp_dir().join(format!("cc-results-{}", std::process::id()));
    let opts = Options {
        plots: Some(scratch.clone()),
    };
    let areas = reproduce::run(&[], &opts).expect("every study runs and holds");
    std::fs::remove_dir_all(&scratch).expect("the scratch pictures can be removed");
    let fresh = mask_timings(&reproduce::results_markdown(&areas, Path::new("results")));
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("RESULTS.md");
    let committed = mask_timings(&std::fs::read_to_string(&path).expect("RESULTS.md exists"));
    if fresh != committed {
        let diff: Vec<String> = fresh
            .lines()
            .zip(committed.lines())
            .enumerate()
            .filter(|(_, (a, b))| a != b)
            .take(10)
            .map(|(i, (a, b))| format!("line {}:\n  code:      {a}\n  RESULTS.md: {b}", i + 1))
            .collect();
        panic!(
            "RESULTS.md is stale ({} vs {} lines); run `cargo run --release --example reproduce` \
             and commit it.\n{}",
            fresh.lines().count(),
            committed.lines().count(),
            diff.join("\n")
        );
    }
}

#[test]
fn unknown_areas_are_refused() {
    let e = reproduce::run(&["nowhere".into()], &Options::default()).unwrap_err();
    assert!(e.to_string().contains("unknown area \"nowhere\""), "{e}");
}
