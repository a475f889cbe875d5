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
//! | [`report`] | | the sections of `RESULTS.md` |

pub mod arm;
pub mod grow;
pub mod ik;
pub mod kinematics;
pub mod module;
pub mod report;
pub mod sensing;
pub mod wrap;

pub use report::{Options, Result, Section};
