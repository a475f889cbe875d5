//! The pieces of `RESULTS.md`: one [`Section`] per study, rendered as Markdown.
//!
//! Every study of [`crate::reproduce`] returns a [`Section`]: its title, the command that reruns
//! it, Markdown tables with the dissertation's figure beside ours, and the SVG files it drew.
//! `cargo run --release --example reproduce` writes them all to `RESULTS.md`; the test
//! `results_md_is_current` (in `tests/it/`) computes them again and fails when any figure in the
//! committed file has drifted from what the code now produces.
//!
//! Figures are deterministic (seeded), so they are compared exactly as printed. Wall-clock
//! times depend on the machine: a study prints them with [`timing`], which marks them with `†`,
//! and [`mask_timings`] blanks them before the comparison. Speed is measured by `cargo bench`;
//! a `†` figure is what the run that wrote the file saw.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The error of a study: any library error, a failed file write, or a claim that did not hold.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// The result of a study.
pub type Result<T> = std::result::Result<T, Error>;

/// How to run a study.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Directory for the SVG pictures (`None`: draw nothing). `RESULTS.md` links to
    /// `results/NAME.svg`, so the example passes `results/`.
    pub plots: Option<PathBuf>,
}

impl Options {
    /// The path of a picture called `name`, or `None` when no pictures are wanted. Creates the
    /// directory.
    ///
    /// # Errors
    /// The directory cannot be created.
    pub fn plot_path(&self, name: &str) -> Result<Option<PathBuf>> {
        let Some(dir) = &self.plots else {
            return Ok(None);
        };
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        Ok(Some(dir.join(name)))
    }
}

/// One section of `RESULTS.md`.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// Heading, without the `##`.
    pub title: String,
    /// The command that reruns only this study.
    pub command: String,
    /// Tables and short notes, Markdown.
    pub body: String,
    /// File names of the pictures it drew (under [`Options::plots`]).
    pub plots: Vec<String>,
}

impl Section {
    /// A section with a title, its rerun command and an empty body.
    pub fn new(title: impl Into<String>, command: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            command: command.into(),
            body: String::new(),
            plots: Vec::new(),
        }
    }

    /// Appends a line of Markdown to the body.
    pub fn line(&mut self, text: impl AsRef<str>) -> &mut Self {
        self.body.push_str(text.as_ref());
        self.body.push('\n');
        self
    }

    /// Appends a table: a header row and rows of cells.
    pub fn table<S: AsRef<str>>(&mut self, header: &[S], rows: &[Vec<String>]) -> &mut Self {
        let row = |cells: &mut dyn Iterator<Item = &str>| {
            let mut s = String::from("|");
            for c in cells {
                let _ = write!(s, " {} |", c.replace('|', "\\|"));
            }
            s
        };
        if !self.body.is_empty() && !self.body.ends_with("\n\n") {
            self.body.push('\n');
        }
        self.line(row(&mut header.iter().map(AsRef::as_ref)));
        self.line(format!("|{}", " --- |".repeat(header.len())));
        for r in rows {
            self.line(row(&mut r.iter().map(String::as_str)));
        }
        self.body.push('\n');
        self
    }

    /// Records a picture called `name` (a file under [`Options::plots`]).
    pub fn plot(&mut self, name: impl Into<String>) -> &mut Self {
        self.plots.push(name.into());
        self
    }

    /// The section as Markdown, pictures linked under `plot_dir` (relative to `RESULTS.md`).
    pub fn markdown(&self, plot_dir: &Path) -> String {
        let mut s = format!("## {}\n\n`{}`\n\n{}", self.title, self.command, self.body);
        if !s.ends_with("\n\n") {
            s.push('\n');
        }
        for p in &self.plots {
            let path = plot_dir.join(p);
            let _ = writeln!(s, "![{p}]({})\n", path.display());
        }
        s
    }
}

/// A wall-clock time for a table cell, with its unit and the `†` mark (not asserted).
pub fn timing(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s >= 1.0 {
        format!("{s:.1} s†")
    } else if s >= 1e-3 {
        format!("{:.2} ms†", s * 1e3)
    } else {
        format!("{:.2} µs†", s * 1e6)
    }
}

/// A ratio of wall-clock times for a table cell (`1.23×†`), marked like [`timing`] (not
/// asserted).
pub fn timing_ratio(r: f64) -> String {
    format!("{r:.2}×†")
}

/// The text with every [`timing`] replaced by `†`, so that two runs on different machines
/// compare equal when their figures do.
pub fn mask_timings(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let mut rest = line;
        while let Some(i) = rest.find('†') {
            let head = &rest[..i];
            // Walk back over the unit, one space and the number.
            // `×` is the unit of a [`timing_ratio`].
            let unit_start = head
                .rfind(|c: char| !(c.is_alphabetic() || c == '×'))
                .map_or(0, |j| {
                    j + head[j..].chars().next().map_or(1, char::len_utf8)
                });
            let before_unit = head[..unit_start]
                .strip_suffix(' ')
                .unwrap_or(&head[..unit_start]);
            let num_start = before_unit
                .rfind(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+'))
                .map_or(0, |j| {
                    j + before_unit[j..].chars().next().map_or(1, char::len_utf8)
                });
            out.push_str(&head[..num_start]);
            out.push('†');
            rest = &rest[i + '†'.len_utf8()..];
        }
        out.push_str(rest);
    }
    out
}

/// Fails with `what` unless `holds`: the claims a study prints are also checked where it runs.
///
/// # Errors
/// `what`, when the claim does not hold.
pub fn ensure(holds: bool, what: impl FnOnce() -> String) -> Result<()> {
    if holds { Ok(()) } else { Err(what().into()) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timings_are_masked_and_figures_are_not() {
        let a = "| heuristic | 7.02 mm | 0.30 µs† |\nfull: 1.5 s† and 12.5 ms†, 3 steps\n";
        let b = "| heuristic | 7.02 mm | 0.41 µs† |\nfull: 2.0 s† and 9.1 ms†, 3 steps\n";
        assert_eq!(mask_timings(a), mask_timings(b));
        assert_eq!(
            mask_timings(a),
            "| heuristic | 7.02 mm | † |\nfull: † and †, 3 steps\n"
        );
        let c = "| heuristic | 7.03 mm | 0.30 µs† |\nfull: 1.5 s† and 12.5 ms†, 3 steps\n";
        assert_ne!(mask_timings(a), mask_timings(c));
    }

    #[test]
    fn timing_picks_a_unit() {
        assert_eq!(timing(Duration::from_micros(133)), "133.00 µs†");
        assert_eq!(timing(Duration::from_millis(12)), "12.00 ms†");
        assert_eq!(timing(Duration::from_millis(1500)), "1.5 s†");
    }

    #[test]
    fn timing_ratios_are_masked_and_plain_ratios_are_not() {
        assert_eq!(timing_ratio(1.234), "1.23×†");
        assert_eq!(mask_timings("| 1.23×† | 10.5×† | 4× |"), "| † | † | 4× |");
    }

    #[test]
    fn tables_render_as_markdown() {
        let mut s = Section::new("Fig. 1", "cargo run");
        s.line("Intro.")
            .table(&["a", "b"], &[vec!["1".into(), "x|y".into()]]);
        s.plot("fig.svg");
        assert_eq!(
            s.markdown(Path::new("results")),
            "## Fig. 1\n\n`cargo run`\n\nIntro.\n\n| a | b |\n| --- | --- |\n| 1 | x\\|y |\n\n![fig.svg](results/fig.svg)\n\n"
        );
    }
}
