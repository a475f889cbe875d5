//! The dissertation reproduced: its experiments, its printed formulas and its tables' numbers,
//! in one place, apart from the library.
//!
//! The library crates hold methods: maps, solvers, planners, estimators, drivers, each
//! documented with the section it comes from and where it departs from it. Everything that
//! exists only to reproduce a result of the dissertation lives here: the formulas as printed
//! (kept to measure what they get wrong), the numbers of its tables and figures (to print
//! beside ours), and the experiments that produced them (step and circle runs, the soak run,
//! the task-space loop through the drivers, the chapter 3, 4 and 5 studies). No equation,
//! table or figure number is an identifier outside this module.
//!
//! `cargo run --release --example reproduce` runs every study and writes `RESULTS.md` at the
//! repository root, with the pictures in `results/`; a test fails when a figure in that file
//! no longer matches what the code produces ([`report`]).
//!
//! | module | dissertation | what |
//! | --- | --- | --- |
//! | [`kinematics`] | eqs. 2.1–2.3 | the printed tendon-length inverse beside the closed form |
//! | [`module`] | Figs. 2.9–2.11, Tables 2.3–2.4 | step and circle on the simulated module; scalability as printed |
//! | [`arm`] | section 3.4 | task-space feedback through the drivers; the soak run with bus faults |
//! | [`ik`] | Figs. 3.5–3.6, 3.9 | pick-and-place with every IK method; task-space feedback |
//! | [`grow`] | Figs. 3.11–3.13 | grow-to-shape on the inverted S, the sweeps, the walls |
//! | [`sensing`] | section 2.4.4, chapter 4 | motion capture as printed; Tables 4.1–4.2, Figs. 4.8–4.11 |
//! | [`wrap`] | section 5.2 | Fig. 5.5's wraps; Tables 5.1–5.2's objects and classification |
//! | [`locomotion`] | section 5.1 | Figs. 5.2–5.3: the serpentine and sidewinding parameter searches |
//! | [`mechanics`] | (issue 14) | `cc-mechanics` against SoRoSim and closed forms; where the reduced model breaks down; solve times |
//! | [`calibrate`] | (beyond it) | calibration on a real base-routed robot's motion capture, beside opencr-mujoco |
//! | [`report`] | | the sections of `RESULTS.md` |

pub mod arm;
pub mod calibrate;
pub mod grow;
pub mod ik;
pub mod kinematics;
pub mod locomotion;
pub mod mechanics;
pub mod module;
pub mod report;
pub mod sensing;
pub mod workspace;
pub mod wrap;

pub use report::{Options, Result, Section};

use std::path::Path;

/// A study area: its name (the argument of `reproduce`) and the function that runs its studies.
pub type Area = (&'static str, fn(&Options) -> Result<Vec<Section>>);

/// Every area of the reproduction, in the order of `RESULTS.md`.
pub const AREAS: [Area; 11] = [
    ("kinematics", kinematics::sections),
    ("module", module::sections),
    ("arm", arm::sections),
    ("ik", ik::sections),
    ("grow", grow::sections),
    ("sensing", sensing::sections),
    ("wrap", wrap::sections),
    ("locomotion", locomotion::sections),
    ("workspace", workspace::sections),
    ("mechanics", mechanics::sections),
    ("calibrate", calibrate::sections),
];

/// Runs the named areas (all when `names` is empty), two at a time on separate threads, and
/// returns their sections in the order of [`AREAS`].
///
/// # Errors
/// An unknown area name, or the first study that failed (with its area named).
pub fn run(names: &[String], opts: &Options) -> Result<Vec<(&'static str, Vec<Section>)>> {
    for n in names {
        if !AREAS.iter().any(|(a, _)| a == n) {
            let known: Vec<&str> = AREAS.iter().map(|(a, _)| *a).collect();
            return Err(format!("unknown area {n:?} (known: {})", known.join(", ")).into());
        }
    }
    let chosen: Vec<Area> = AREAS
        .into_iter()
        .filter(|(a, _)| names.is_empty() || names.iter().any(|n| n == a))
        .collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut results: Vec<Option<Result<Vec<Section>>>> = (0..chosen.len()).map(|_| None).collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slots = std::sync::Mutex::new(&mut results);
    std::thread::scope(|scope| {
        for _ in 0..threads.min(chosen.len()) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some((_, f)) = chosen.get(i) else { break };
                    let r = f(opts);
                    if let Ok(mut s) = slots.lock() {
                        s[i] = Some(r);
                    }
                }
            });
        }
    });
    let mut out = Vec::with_capacity(chosen.len());
    for ((name, _), r) in chosen.iter().zip(results) {
        match r {
            Some(Ok(sections)) => out.push((*name, sections)),
            Some(Err(e)) => return Err(format!("{name}: {e}").into()),
            None => return Err(format!("{name}: the study thread panicked").into()),
        }
    }
    Ok(out)
}

/// `RESULTS.md`: a header, then every section of every area, pictures linked under `plot_dir`
/// (relative to the file).
pub fn results_markdown(areas: &[(&str, Vec<Section>)], plot_dir: &Path) -> String {
    let mut md = String::from(RESULTS_HEADER);
    for (name, sections) in areas {
        md.push_str(&format!("<!-- area: {name} -->\n\n"));
        for s in sections {
            md.push_str(&s.markdown(plot_dir));
        }
    }
    md
}

const RESULTS_HEADER: &str = "\
# Results

The dissertation's tables and figures beside this library's, produced by
`cargo run --release --example reproduce` (all areas, about three minutes on two cores) or
`cargo run --release --example reproduce -- AREA` (one area; the command is under each heading).
Do not edit this file by hand: the test `results_md_is_current` (`cargo test --workspace`)
computes every figure again and fails when one no longer matches. Pictures are in `results/`.

Figures marked † are wall-clock times of the run that wrote this file; they depend on the
machine and are not compared (speed is measured by `cargo bench --bench cc`). Everything else is
deterministic: seeded noise, fixed configurations.

";
