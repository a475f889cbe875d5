//! `cctk` under hostile input: every case of the table is refused with exit status 1 (2 for
//! command-line usage), a message naming the culprit, no panic, a bounded run time and
//! memory, and nothing on stdout; a closed stdout or a full disk is an error; an output that
//! is an input is refused; a failed run leaves a pre-existing output byte for byte; and no
//! output ever holds a JSON `null`.

use serde_json::Value;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a run of this file may take. Every refusal comes from checking the input, before
/// any long work, and takes milliseconds; the happy-path runs take well under a second. The
/// bound leaves room for a loaded 2-core CI machine and catches runs that do not end.
const TIME_LIMIT: Duration = Duration::from_secs(60);

/// Address space of each run, KiB: 4 GiB (`ulimit -v`). A run that tries an unbounded
/// allocation (a plan of 10⁹ steps, a network of 10⁵ neurons) aborts instead of swapping,
/// and the abort is not exit status 1 or 2; the binary itself maps a few hundred MB.
const MEMORY_LIMIT_KIB: u64 = 4 << 20;

/// Text that only a panic, an abort or a debug dump prints.
const PANIC_TEXT: [&str; 6] = [
    "panicked",
    "RUST_BACKTRACE",
    "stack backtrace",
    "memory allocation",
    "capacity overflow",
    "DrawingAreaErrorKind",
];

/// One finished run.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// How to run cctk.
struct Spec<'a> {
    args: Vec<String>,
    stdin: Stdio,
    stdin_text: Option<&'a str>,
    stdout: Option<Stdio>,
    env: Vec<(&'a str, String)>,
    dir: Option<&'a Path>,
}

impl<'a> Spec<'a> {
    fn new<S: AsRef<str>>(args: &[S], stdin: &'a str) -> Self {
        Self {
            args: args.iter().map(|a| a.as_ref().to_owned()).collect(),
            stdin: Stdio::piped(),
            stdin_text: Some(stdin),
            stdout: None,
            env: Vec::new(),
            dir: None,
        }
    }

    fn in_dir(mut self, dir: &'a Path) -> Self {
        self.dir = Some(dir);
        self
    }

    /// Runs cctk under the memory limit; kills it and fails the test after [`TIME_LIMIT`].
    fn run(self) -> Run {
        let mut cmd = Command::new("sh");
        cmd.arg("-c")
            .arg(format!(
                "ulimit -v {MEMORY_LIMIT_KIB} && exec \"$0\" \"$@\""
            ))
            .arg(env!("CARGO_BIN_EXE_cctk"))
            .args(&self.args)
            .stdin(self.stdin)
            .stderr(Stdio::piped());
        let capture = self.stdout.is_none();
        cmd.stdout(self.stdout.unwrap_or_else(Stdio::piped));
        for (k, v) in &self.env {
            cmd.env(k, v);
        }
        if let Some(d) = self.dir {
            cmd.current_dir(d);
        }
        let start = Instant::now();
        let mut child = cmd.spawn().expect("sh runs");
        let stdin = child.stdin.take();
        let text = self.stdin_text.unwrap_or("").to_owned();
        let writer = std::thread::spawn(move || {
            if let Some(mut s) = stdin {
                // cctk may refuse before reading stdin: a broken pipe is fine then.
                let _ = s.write_all(text.as_bytes());
            }
        });
        let read = |r: Option<Box<dyn Read + Send>>| {
            std::thread::spawn(move || {
                let mut buf = Vec::new();
                if let Some(mut r) = r {
                    let _ = r.read_to_end(&mut buf);
                }
                String::from_utf8_lossy(&buf).into_owned()
            })
        };
        let out = read(
            capture
                .then(|| {
                    child
                        .stdout
                        .take()
                        .map(|s| Box::new(s) as Box<dyn Read + Send>)
                })
                .flatten(),
        );
        let err = read(
            child
                .stderr
                .take()
                .map(|s| Box::new(s) as Box<dyn Read + Send>),
        );
        let status = loop {
            if let Some(s) = child.try_wait().expect("wait") {
                break s;
            }
            if start.elapsed() > TIME_LIMIT {
                let _ = child.kill();
                let _ = child.wait();
                panic!("cctk {:?} ran longer than {TIME_LIMIT:?}", self.args);
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        writer.join().unwrap();
        Run {
            code: status.code(),
            stdout: out.join().unwrap(),
            stderr: err.join().unwrap(),
        }
    }
}

fn cctk<S: AsRef<str>>(args: &[S], stdin: &str) -> Run {
    Spec::new(args, stdin).run()
}

/// Asserts the run was a clean refusal: status 1 or 2, nothing on stdout, no panic text, a
/// short message that names every `culprit`, and no number of more than 20 digits.
fn assert_refused(what: &str, r: &Run, culprits: &[&str]) {
    assert!(
        matches!(r.code, Some(1 | 2)),
        "{what}: exit status {:?} (want 1 or 2); stderr: {}",
        r.code,
        r.stderr
    );
    assert!(
        r.stdout.is_empty(),
        "{what}: printed on a refusal: {}",
        r.stdout
    );
    for p in PANIC_TEXT {
        assert!(!r.stderr.contains(p), "{what}: `{p}` in {}", r.stderr);
    }
    for c in culprits {
        assert!(
            r.stderr.contains(c),
            "{what}: message does not name `{c}`: {}",
            r.stderr
        );
    }
    let longest_digits = r
        .stderr
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(
        longest_digits <= 20,
        "{what}: a {longest_digits}-digit number: {}",
        r.stderr
    );
    assert!(
        r.stderr.len() < 1000,
        "{what}: a message of {} bytes: {}",
        r.stderr.len(),
        r.stderr
    );
}

/// A scratch directory, removed at the end of the test.
struct Dir(PathBuf);

impl Dir {
    fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("cctk-hostile-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn s(&self, name: &str) -> String {
        self.path(name).display().to_string()
    }

    fn write(&self, name: &str, text: &str) -> String {
        std::fs::write(self.path(name), text).unwrap();
        self.s(name)
    }

    /// The names of the files in the directory, sorted.
    fn listing(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The default robot's description with `edit` applied, as a file in `dir`.
fn robot_file(dir: &Dir, name: &str, edit: impl FnOnce(&mut Value)) -> String {
    let r = cctk(&["robot"], "");
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let mut v: Value = serde_json::from_str(&r.stdout).unwrap();
    edit(&mut v);
    dir.write(name, &v.to_string())
}

/// The first module's hardware (origami-gen2) with `edit` applied, as a file in `dir`.
fn hardware_file(dir: &Dir, name: &str, edit: impl FnOnce(&mut Value)) -> String {
    let r = cctk(&["scalability"], "");
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let mut v: Value = serde_json::from_str(&r.stdout).unwrap();
    let mut hw = v["hardware"].take();
    edit(&mut hw);
    dir.write(name, &hw.to_string())
}

/// A small simulated dataset (the coarse test sweep, 576 samples) in `dir`.
fn dataset(dir: &Dir, name: &str) -> String {
    let path = dir.s(name);
    let r = cctk(&["sense", "dataset", "--test-sweep", "-o", &path], "");
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    path
}

/// `csv` with the cell of `column` in data row `row` replaced by `value`.
fn edit_csv(csv: &str, row: usize, column: &str, value: &str) -> String {
    let mut lines: Vec<String> = csv.lines().map(str::to_owned).collect();
    let col = lines[0].split(',').position(|c| c == column).unwrap();
    let mut cells: Vec<&str> = lines[row + 1].split(',').collect();
    cells[col] = value;
    lines[row + 1] = cells.join(",");
    lines.join("\n") + "\n"
}

const CONFIG3: &str = r#"[[{"s":0.12,"kappa":2.0,"phi":0.3},{"s":0.12,"kappa":0.0,"phi":0.0},{"s":0.12,"kappa":3.0,"phi":1.0}]]"#;
const IDENTITY: &str = "[[1,0,0],[0,1,0],[0,0,1]]";

fn segments(n: usize, steps: &str) -> String {
    let seg = r#"{"length":0.12,"curvature":0.5,"direction":0}"#;
    format!(
        r#"{{"segments":[{}],"steps":{steps}}}"#,
        vec![seg; n].join(",")
    )
}

#[test]
fn the_hostile_table_is_refused_cleanly() {
    let dir = Dir::new("table");
    let conn = robot_file(&dir, "conn.json", |v| {
        v["sections"][1]["connector"]["translation"][0] = 1e308.into();
    });
    let tendon = robot_file(&dir, "tendon.json", |v| {
        v["sections"][0]["tendon_radius"] = 1e308.into();
    });
    let long = robot_file(&dir, "long.json", |v| {
        let s = v["sections"][0].clone();
        v["sections"] = Value::Array(vec![s; 1000]);
    });
    let r112 = robot_file(&dir, "r112.json", |v| {
        let s = v["sections"][0].clone();
        v["sections"] = Value::Array(vec![s; 112]);
    });
    let heavy = hardware_file(&dir, "heavy.json", |h| h["mass"] = 1e308.into());
    let prs = dir.write("prs.json", r#"{"plant_radius_scale":1e308}"#);
    let dt = dir.write("dt.json", r#"{"dt":1e-9}"#);
    let window = dir.write("window.json", r#"{"fault_window":1e-6}"#);
    let data = dataset(&dir, "d.csv");
    let csv = std::fs::read_to_string(&data).unwrap();
    let big_b = dir.write("big_b.csv", &edit_csv(&csv, 4, "bx_t", "1e308"));
    let big_s = dir.write("big_s.csv", &edit_csv(&csv, 4, "s_m", "1e308"));
    let model = dir.s("m.json");
    assert_eq!(
        cctk(
            &[
                "sense",
                "train",
                "--model",
                "knn",
                "--features",
                "encoder",
                "--data",
                &data,
                "-o",
                &model
            ],
            ""
        )
        .code,
        Some(0)
    );
    let out = |n: &str| dir.s(n);
    let target =
        |t: &str| format!(r#"{{"targets":[{{"translation":{t},"rotation":{IDENTITY}}}]}}"#);
    let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));

    // (what, args, stdin, the words the message must contain)
    let cases: Vec<(&str, Vec<String>, String, Vec<&str>)> = vec![
        // stdin: one JSON document, field paths, limits of the input itself
        ("trailing text", v(&["fk"]), format!("{CONFIG3} [CONFIG] xyz"), vec!["text after the JSON document"]),
        ("two documents", v(&["fk"]), format!("{CONFIG3}{CONFIG3}"), vec!["text after the JSON document"]),
        ("empty stdin", v(&["fk"]), String::new(), vec!["stdin is empty"]),
        ("1e400", v(&["fk"]), CONFIG3.replace("0.12", "1e400"), vec!["[0][0].s", "out of range"]),
        ("NaN literal", v(&["fk"]), CONFIG3.replace("2.0", "NaN"), vec!["[0][0]"]),
        ("nested JSON", v(&["fk"]), deep.clone(), vec!["stdin"]),
        ("nested JSON ik", v(&["ik"]), deep.clone(), vec!["stdin"]),
        ("wrong type", v(&["fk"]), r#"[[{"s":"a","kappa":0,"phi":0}]]"#.into(), vec!["[0][0].s"]),
        ("unknown field", v(&["ik"]), r#"{"targets":[],"x":1}"#.into(), vec!["`x`", "unknown field"]),
        ("4 tendons", v(&["config"]), "[[[0.1,0.1,0.1,0.1]]]".into(), vec!["[0][0]", "too many elements"]),
        ("s 1e308", v(&["fk"]), CONFIG3.replace("0.12", "1e308"), vec!["configuration 0", "section 0"]),
        ("tendon 1e308", v(&["config"]), "[[[1e308,0.1,0.1],[0.1,0.1,0.1],[0.1,0.1,0.1]]]".into(), vec!["tendon set 0", "section 0"]),
        // robots: sane ranges, named fields, a bounded section count
        ("connector 1e308", v(&["--robot", &conn, "jacobian"]), CONFIG3.into(), vec!["--robot", "sections[1].connector.translation[0]", "1e308"]),
        ("connector 1e308 fk", v(&["--robot", &conn, "fk"]), CONFIG3.into(), vec!["sections[1].connector"]),
        ("tendon_radius 1e308", v(&["--robot", &tendon, "robot"]), String::new(), vec!["tendon_radius", "1e308"]),
        ("1000 sections", v(&["--robot", &long, "hw", "scan"]), String::new(), vec!["--robot", "1000 sections", "at most 112"]),
        ("1000 sections ik", v(&["--robot", &long, "ik"]), target("[0.1,0,0.3]"), vec!["--robot", "at most 112"]),
        ("1000 sections wrap", v(&["--robot", &long, "wrap"]), r#"{"object":{"kind":"bottle","diameter":0.07,"height":0.2}}"#.into(), vec!["--robot", "at most 112"]),
        ("missing robot", v(&["--robot", &out("nope.json"), "fk"]), CONFIG3.into(), vec!["--robot", "nope.json"]),
        // jacobian, urdf
        ("taylor 0", v(&["jacobian", "--taylor", "0"]), CONFIG3.into(), vec!["degree"]),
        ("taylor 10^5", v(&["jacobian", "--taylor", "100000"]), CONFIG3.into(), vec!["degree"]),
        ("links 10^7", v(&["export-urdf", "--links-per-section", "10000000"]), String::new(), vec!["--links-per-section", "at most 100"]),
        ("links 0", v(&["urdf-joints", "--links-per-section", "0"]), CONFIG3.into(), vec!["--links-per-section"]),
        // ik
        ("target 1e154", v(&["ik"]), target("[1e154,1e154,1e154]"), vec!["targets[0]", "at most 1000 m"]),
        ("target 1e308", v(&["ik", "--method", "pose-error"]), target("[1e308,0,0]"), vec!["targets[0]"]),
        ("no targets", v(&["ik"]), r#"{"targets":[]}"#.into(), vec!["targets"]),
        ("no rotation", v(&["ik"]), r#"{"targets":[{"translation":[0.1,0,0.3]}]}"#.into(), vec!["targets[0]", "rotation"]),
        ("bad rotation", v(&["ik"]), r#"{"targets":[{"translation":[0.1,0,0.3],"rotation":[[2,0,0],[0,1,0],[0,0,1]]}]}"#.into(), vec!["targets[0]"]),
        // grow: counts that used to overflow, abort or wrap around; work on long robots
        ("steps 2^63", v(&["grow"]), segments(3, "9223372036854775808"), vec!["steps", "at most 10000"]),
        ("steps 2^64-1", v(&["grow"]), segments(3, "18446744073709551615"), vec!["steps", "at most 10000"]),
        ("steps 10^9", v(&["grow"]), segments(3, "1000000000"), vec!["steps", "at most 10000"]),
        ("steps 2^64", v(&["grow"]), segments(3, "18446744073709551616"), vec!["steps"]),
        ("insertion_steps 10^9", v(&["grow"]), segments(3, r#"10,"insertion_steps":1000000000"#), vec!["insertion_steps"]),
        ("grow 112 sections", v(&["--robot", &r112, "grow"]), segments(112, "1000"), vec!["steps", "112 sections", "--method full"]),
        // gait
        ("gait modules 10^9", v(&["gait", "--kind", "serpentine", "--modules", "1000000000"]), String::new(), vec!["--modules", "at most 112"]),
        ("gait modules 1e9", v(&["gait", "--kind", "serpentine", "--modules", "1e9"]), String::new(), vec!["--modules"]),
        ("gait rate 1e308", v(&["gait", "--kind", "serpentine", "--rate", "1e308"]), String::new(), vec!["--rate", "1e308"]),
        ("gait rate 0", v(&["gait", "--kind", "serpentine", "--rate", "0"]), String::new(), vec!["--rate 0", "positive"]),
        ("statics rod length 1e308", v(&["statics"]), r#"{"rod":{"length":1e308,"radius":0.001,"youngs_modulus":2e11,"poisson_ratio":0.3,"density":7800}}"#.into(), vec!["rod.length", "at most 1000"]),
        ("statics trailing text", v(&["statics"]), r#"{"tensions":[[1,0,0],[0,0,0],[0,0,0]]} xyz"#.into(), vec!["trailing characters"]),
        ("workspace samples 10^12", v(&["workspace", "--samples", "1000000000000"]), String::new(), vec!["--samples", "100000000"]),
        ("workspace voxel 0", v(&["workspace", "--voxel", "0"]), String::new(), vec!["--voxel", "positive"]),
        ("ik threads 10^5", v(&["ik", "--threads", "100000"]), r#"{"targets":[{"translation":[0.1,0,0.4],"rotation":[[1,0,0],[0,1,0],[0,0,1]]}]}"#.into(), vec!["--threads", "at most 1024"]),
        ("locomote duration 1e9", v(&["locomote", "--gait", "serpentine", "--duration", "1e9"]), String::new(), vec!["--duration", "at most 1e6 steps"]),
        ("locomote beta NaN", v(&["locomote", "--gait", "serpentine", "--beta", "NaN"]), String::new(), vec!["--beta", "finite"]),
        ("locomote omega 1e308", v(&["locomote", "--gait", "sidewinding", "--omega", "1e308"]), String::new(), vec!["--omega", "at most"]),
        ("locomote omega 0", v(&["locomote", "--gait", "serpentine", "--omega", "0"]), String::new(), vec!["--omega", "positive"]),
        ("locomote missing body", v(&["locomote", "--gait", "serpentine", "--body", "/nonexistent/body.json"]), String::new(), vec!["--body", "No such file"]),
        ("gait rate NaN", v(&["gait", "--kind", "serpentine", "--rate", "NaN"]), String::new(), vec!["--rate"]),
        ("gait duration 1e6", v(&["gait", "--kind", "serpentine", "--duration", "1e6"]), String::new(), vec!["--duration", "a day"]),
        ("gait samples", v(&["gait", "--kind", "serpentine", "--duration", "86400", "--rate", "1000", "--modules", "100"]), String::new(), vec!["module samples"]),
        // wrap and classify
        ("wraps 10^9", v(&["wrap"]), r#"{"object":{"kind":"bottle","diameter":0.07,"height":0.2},"wraps":1000000000}"#.into(), vec!["wraps", "1 to 100"]),
        ("bottle 1e308", v(&["wrap"]), r#"{"object":{"kind":"bottle","diameter":1e308,"height":0.2}}"#.into(), vec!["diameter", "1e308"]),
        ("miss probability", v(&["wrap", "--miss-probability", "2"]), r#"{"object":{"kind":"bottle","diameter":0.07,"height":0.2}}"#.into(), vec!["--miss-probability"]),
        ("bottles 10^9", v(&["classify", "train", "--bottles", "1000000000", "--out", &out("c.json")]), String::new(), vec!["--bottles", "at most 1000"]),
        ("classify wraps 0", v(&["classify", "train", "--wraps", "0", "--out", &out("c.json")]), String::new(), vec!["--wraps"]),
        ("classify missing model", v(&["classify", "predict", "--model", &out("nope.json")]), String::new(), vec!["--model", "nope.json"]),
        ("classify bad model", v(&["classify", "predict", "--model", &data]), String::new(), vec!["--model"]),
        // hw
        ("sim-step duration 1e6", v(&["hw", "sim-step", "--duration", "1e6"]), String::new(), vec!["--duration", "60"]),
        ("circle period 0", v(&["hw", "circle", "--period", "0"]), String::new(), vec!["--period"]),
        ("soak rate 1e-6", v(&["hw", "soak", "--rate", "1e-6"]), String::new(), vec!["--rate", "1e-6"]),
        ("soak commands 10^9", v(&["hw", "soak", "--commands", "1000000000"]), String::new(), vec!["--commands", "1000000"]),
        ("soak faults 2", v(&["hw", "soak", "--faults", "2"]), String::new(), vec!["--faults"]),
        ("plant_radius_scale", v(&["hw", "--sim", &prs, "circle", "--plot", &out("c.svg")]), String::new(), vec!["--sim", "plant_radius_scale", "1e308"]),
        ("dt 1e-9", v(&["hw", "--sim", &dt, "sim-step"]), String::new(), vec!["--sim", "`dt`", "1e-9"]),
        ("fault_window", v(&["hw", "--sim", &window, "sim-step"]), String::new(), vec!["--sim", "fault_window"]),
        ("missing sim", v(&["hw", "--sim", &out("nope.json"), "soak"]), String::new(), vec!["--sim", "nope.json"]),
        ("sim not JSON", v(&["hw", "--sim", &data, "soak"]), String::new(), vec!["--sim"]),
        ("mass 1e308", v(&["scalability", "--hardware", &heavy]), String::new(), vec!["--hardware", "mass", "1e308"]),
        ("mass 1e308 table", v(&["scalability", "--table", "--hardware", &heavy]), String::new(), vec!["mass"]),
        ("bad hardware", v(&["scalability", "--hardware", "origami-gen9"]), String::new(), vec!["--hardware origami-gen9"]),
        // sense
        ("noise 1e308", v(&["sense", "dataset", "--noise", "1e308", "-o", &out("n.csv")]), String::new(), vec!["--noise", "1e308"]),
        ("section 7", v(&["sense", "dataset", "--section", "7", "-o", &out("n.csv")]), String::new(), vec!["--section 7"]),
        ("hidden 10^5", v(&["sense", "train", "--model", "mlp", "--features", "both", "--hidden", "100000", "--data", &data, "-o", &out("h.json")]), String::new(), vec!["hidden", "at most 5000"]),
        ("hidden 2^64-1", v(&["sense", "train", "--model", "mlp", "--features", "both", "--hidden", "18446744073709551615,3", "--data", &data, "-o", &out("h.json")]), String::new(), vec!["hidden"]),
        ("epochs 10^9", v(&["sense", "train", "--model", "mlp", "--features", "both", "--epochs", "1000000000", "--data", &data, "-o", &out("h.json")]), String::new(), vec!["--epochs"]),
        ("k 10^6", v(&["sense", "train", "--model", "knn", "--features", "both", "--k", "1000000", "--data", &data, "-o", &out("h.json")]), String::new(), vec!["k = 1000000"]),
        ("train on 1e308", v(&["sense", "train", "--model", "knn", "--features", "both", "--data", &big_b, "-o", &model]), String::new(), vec!["--data", "row 5", "bx_t", "1e308"]),
        ("eval on 1e308", v(&["sense", "eval", "--model", &model, "--data", &big_s, "--plot", &out("e.svg")]), String::new(), vec!["--data", "row 5", "s_m", "1e308"]),
        ("eval bad model", v(&["sense", "eval", "--model", &data, "--data", &data]), String::new(), vec!["--model"]),
        ("missing data", v(&["sense", "train", "--model", "knn", "--features", "both", "--data", &out("nope.csv"), "-o", &out("h.json")]), String::new(), vec!["--data", "nope.csv"]),
        ("data is a directory", v(&["sense", "train", "--model", "knn", "--features", "both", "--data", &dir.s(""), "-o", &out("h.json")]), String::new(), vec!["--data", "directory"]),
        ("data /dev/zero", v(&["sense", "train", "--model", "knn", "--features", "both", "--data", "/dev/zero", "-o", &out("h.json")]), String::new(), vec!["--data /dev/zero", "256 MiB"]),
        ("robot /dev/zero", v(&["--robot", "/dev/zero", "robot"]), String::new(), vec!["--robot /dev/zero", "not a regular file"]),
        // magnet-field
        ("point 1e308", v(&["magnet-field"]), r#"{"magnet":{"diameter":0.006,"thickness":0.003,"remanence":1.3},"points":[[0,0,0.01],[1e308,0,0]]}"#.into(), vec!["points[1]", "1e308"]),
        ("magnet 1e308", v(&["magnet-field"]), r#"{"magnet":{"diameter":1e308,"thickness":0.003,"remanence":1.3},"points":[[0,0,0.01]]}"#.into(), vec!["magnet"]),
        ("edge point", v(&["magnet-field"]), r#"{"magnet":{"diameter":0.006,"thickness":0.004,"remanence":1.3},"points":[[0.003,0,0.002]]}"#.into(), vec!["points[0]"]),
        // output paths that cannot be written
        ("output is a directory", v(&["export-urdf", "-o", &dir.s("")]), String::new(), vec!["--output"]),
        ("output directory missing", v(&["export-urdf", "-o", &out("no/such/dir/x.urdf")]), String::new(), vec!["--output", "x.urdf"]),
    ];
    for (what, args, stdin, culprits) in &cases {
        let r = cctk(args, stdin);
        assert_refused(what, &r, culprits);
    }
    // Only the right files exist: no temporary file is left behind.
    let left: Vec<String> = dir
        .listing()
        .into_iter()
        .filter(|f| f.contains("cctk-") || f.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

fn v(args: &[&str]) -> Vec<String> {
    args.iter().map(|a| (*a).to_owned()).collect()
}

#[test]
fn missing_files_say_the_os_error_once() {
    let dir = Dir::new("missing");
    for args in [
        v(&["--robot", &dir.s("r.json"), "robot"]),
        v(&[
            "sense",
            "eval",
            "--model",
            &dir.s("m.json"),
            "--data",
            &dir.s("d.csv"),
        ]),
        v(&["hw", "--hardware", &dir.s("h.json"), "soak"]),
        v(&["hw", "--sim", &dir.s("s.json"), "soak"]),
    ] {
        let r = cctk(&args, "");
        assert_refused(&args.join(" "), &r, &[]);
        let said =
            r.stderr.matches("No such file").count() + r.stderr.matches("neither a preset").count();
        assert_eq!(said, 1, "{args:?}: {}", r.stderr);
    }
}

/// The JSON value holds no `null` anywhere.
fn assert_no_null(what: &str, v: &Value, path: &str) {
    match v {
        Value::Null => panic!("{what}: null at {path}"),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| assert_no_null(what, x, &format!("{path}[{i}]"))),
        Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| assert_no_null(what, x, &format!("{path}.{k}"))),
        _ => {}
    }
}

#[test]
fn no_output_holds_a_null() {
    let dir = Dir::new("null");
    let data = dataset(&dir, "d.csv");
    let model = dir.s("m.json");
    let plain = r#"{"object":{"kind":"bottle","diameter":0.07,"height":0.2}}"#;
    let mut runs: Vec<(Vec<String>, String)> = cc_toolkit::kinematics::PRESET_NAMES
        .iter()
        .map(|p| (v(&["--robot", p, "robot"]), String::new()))
        .collect();
    runs.extend([
        (v(&["fk"]), CONFIG3.to_owned()),
        (v(&["config"]), "[[[0.12,0.12,0.12],[0.1,0.11,0.12],[0.15,0.14,0.15]]]".to_owned()),
        (v(&["jacobian", "--wrt", "arc"]), CONFIG3.to_owned()),
        (v(&["urdf-joints"]), CONFIG3.to_owned()),
        (v(&["export-urdf", "-o", &dir.s("r.urdf")]), String::new()),
        (
            v(&["ik", "--method", "pose-error"]),
            format!(r#"{{"targets":[{{"translation":[0.05,0.02,0.35],"rotation":{IDENTITY}}},{{"translation":[30,0,0],"rotation":{IDENTITY}}}]}}"#),
        ),
        (v(&["grow", "--method", "heuristic"]), segments(3, "20")),
        (v(&["gait", "--kind", "sidewinding"]), String::new()),
        (v(&["wrap"]), plain.to_owned()),
        (v(&["hw", "sim-step"]), String::new()),
        (v(&["hw", "circle"]), String::new()),
        (v(&["hw", "soak", "--commands", "200"]), String::new()),
        (v(&["hw", "scan"]), String::new()),
        (v(&["scalability"]), String::new()),
        (v(&["--robot", "origami-gen1", "scalability"]), String::new()),
        (
            v(&["magnet-field", "--dipole"]),
            r#"{"magnet":{"diameter":0.006,"thickness":0.003,"remanence":1.3},"points":[[0,0,0.01],[0.01,0.01,0.01]]}"#.to_owned(),
        ),
        (v(&["sense", "dataset", "--test-sweep", "--load", "-o", &dir.s("l.csv")]), String::new()),
        (v(&["sense", "train", "--model", "knn", "--features", "both", "--data", &data, "-o", &model]), String::new()),
        (v(&["sense", "eval", "--model", &model, "--data", &data]), String::new()),
    ]);
    for (args, stdin) in &runs {
        let r = cctk(args, stdin);
        assert_eq!(r.code, Some(0), "{args:?}: {}", r.stderr);
        let out: Value =
            serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"));
        assert_no_null(&args.join(" "), &out, "");
    }
    // The files written hold no null either.
    let written: Value = serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_no_null(&model, &written, "");
}

#[test]
fn a_closed_stdout_is_an_error_not_a_panic() {
    // The read end of the pipe is closed before cctk starts: every write fails with EPIPE.
    for (args, stdin) in [
        (v(&["robot"]), ""),
        (v(&["fk"]), CONFIG3),
        (v(&["export-urdf"]), ""),
        (v(&["scalability", "--table"]), ""),
        (v(&["scalability"]), ""),
        (v(&["gait", "--kind", "serpentine"]), ""),
        (v(&["jacobian"]), CONFIG3),
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let mut spec = Spec::new(&args, stdin);
        spec.stdout = Some(writer.into());
        let r = spec.run();
        assert_eq!(r.code, Some(1), "{args:?}: {}", r.stderr);
        for p in PANIC_TEXT {
            assert!(!r.stderr.contains(p), "{args:?}: {}", r.stderr);
        }
        assert!(
            r.stderr.contains("stdout was closed"),
            "{args:?}: {}",
            r.stderr
        );
    }
}

#[test]
fn a_full_disk_is_an_error_and_keeps_the_old_file() {
    // stdout on a full device (Linux's /dev/full).
    if Path::new("/dev/full").exists() {
        for args in [
            v(&["export-urdf"]),
            v(&["scalability", "--table"]),
            v(&["robot"]),
        ] {
            let mut spec = Spec::new(&args, "");
            spec.stdout = Some(std::fs::File::create("/dev/full").unwrap().into());
            let r = spec.run();
            assert_eq!(r.code, Some(1), "{args:?}: {}", r.stderr);
            assert!(r.stderr.contains("No space left"), "{args:?}: {}", r.stderr);
        }
    }
    // Output files on a disk that fills after 100 bytes (the io module's test hook): the old
    // file stays, byte for byte, and no temporary file is left.
    let dir = Dir::new("full");
    let data = dataset(&dir, "d.csv");
    let old = "the user's good file\n";
    for (name, args) in [
        ("a.urdf", v(&["export-urdf", "-o", "a.urdf"])),
        (
            "b.csv",
            v(&["sense", "dataset", "--test-sweep", "-o", "b.csv"]),
        ),
        (
            "m.json",
            v(&[
                "sense",
                "train",
                "--model",
                "knn",
                "--features",
                "both",
                "--data",
                &data,
                "-o",
                "m.json",
            ]),
        ),
        (
            "c.json",
            v(&[
                "classify",
                "train",
                "--bottles",
                "2",
                "--boxes",
                "2",
                "--teapots",
                "2",
                "--out",
                "c.json",
            ]),
        ),
        ("s.svg", v(&["hw", "sim-step", "--plot", "s.svg"])),
    ] {
        dir.write(name, old);
        let before = dir.listing();
        let mut spec = Spec::new(&args, "").in_dir(&dir.0);
        spec.env.push(("CCTK_TEST_DISK_FULL_AFTER", "100".into()));
        let r = spec.run();
        assert_refused(name, &r, &[name, "No space left", "unchanged"]);
        assert_eq!(
            std::fs::read_to_string(dir.path(name)).unwrap(),
            old,
            "{name} changed"
        );
        assert_eq!(dir.listing(), before, "{name}: a file was left behind");
    }
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = Dir::new("same");
    let data = dataset(&dir, "d.csv");
    let model = dir.s("m.json");
    assert_eq!(
        cctk(
            &[
                "sense",
                "train",
                "--model",
                "knn",
                "--features",
                "encoder",
                "--data",
                &data,
                "-o",
                &model
            ],
            ""
        )
        .code,
        Some(0)
    );
    let robot = robot_file(&dir, "r.json", |_| {});
    let sim = dir.write("sim.json", r#"{"seed":3}"#);
    let hw = hardware_file(&dir, "hw.json", |_| {});
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(dir.path("d.csv"), dir.path("link.csv")).unwrap();
        std::fs::hard_link(dir.path("r.json"), dir.path("hard.json")).unwrap();
    }
    let mut cases = vec![
        (
            data.clone(),
            v(&[
                "sense",
                "train",
                "--model",
                "knn",
                "--features",
                "both",
                "--data",
                &data,
                "-o",
                &data,
            ]),
            "--data",
        ),
        (
            robot.clone(),
            v(&["--robot", &robot, "export-urdf", "-o", &robot]),
            "--robot",
        ),
        (
            model.clone(),
            v(&[
                "sense", "eval", "--model", &model, "--data", &data, "--plot", &model,
            ]),
            "--model",
        ),
        (
            data.clone(),
            v(&[
                "sense", "eval", "--model", &model, "--data", &data, "--plot", &data,
            ]),
            "--data",
        ),
        (
            sim.clone(),
            v(&["hw", "--sim", &sim, "sim-step", "--plot", &sim]),
            "--sim",
        ),
        (
            hw.clone(),
            v(&["hw", "--hardware", &hw, "circle", "--plot", &hw]),
            "--hardware",
        ),
        (
            robot.clone(),
            v(&["--robot", &robot, "wrap", "--plot", &robot]),
            "--robot",
        ),
    ];
    #[cfg(unix)]
    cases.extend([
        (
            data.clone(),
            v(&[
                "sense",
                "train",
                "--model",
                "knn",
                "--features",
                "both",
                "--data",
                &data,
                "-o",
                &dir.s("link.csv"),
            ]),
            "--data",
        ),
        (
            robot.clone(),
            v(&["--robot", &robot, "export-urdf", "-o", &dir.s("hard.json")]),
            "--robot",
        ),
    ]);
    for (file, args, input) in &cases {
        let before = std::fs::read(file).unwrap();
        let stdin = r#"{"object":{"kind":"bottle","diameter":0.07,"height":0.2}}"#;
        let r = cctk(args, stdin);
        assert_refused(&args.join(" "), &r, &["never overwrites an input", input]);
        assert_eq!(
            std::fs::read(file).unwrap(),
            before,
            "{args:?} changed {file}"
        );
    }
    // stdin redirected from the file that is the output.
    let before = std::fs::read(&data).unwrap();
    let mut spec = Spec::new(
        &["sense", "dataset", "--test-sweep", "-o", data.as_str()],
        "",
    );
    spec.stdin = std::fs::File::open(&data).unwrap().into();
    spec.stdin_text = None;
    let r = spec.run();
    assert_refused(
        "stdin as output",
        &r,
        &["stdin", "never overwrites an input"],
    );
    assert_eq!(std::fs::read(&data).unwrap(), before);
}

#[test]
fn a_failed_run_leaves_the_old_output_byte_for_byte() {
    let dir = Dir::new("keep");
    let data = dataset(&dir, "d.csv");
    let csv = std::fs::read_to_string(&data).unwrap();
    let bad = dir.write("bad.csv", &edit_csv(&csv, 10, "bz_t", "1e308"));
    let old = "{\"a good model\":1}";
    for (name, args) in [
        (
            "m.json",
            v(&[
                "sense",
                "train",
                "--model",
                "knn",
                "--features",
                "both",
                "--data",
                &bad,
                "-o",
                &dir.s("m.json"),
            ]),
        ),
        (
            "u.urdf",
            v(&[
                "export-urdf",
                "--links-per-section",
                "0",
                "-o",
                &dir.s("u.urdf"),
            ]),
        ),
        (
            "c.json",
            v(&[
                "classify",
                "train",
                "--bottles",
                "5000",
                "--out",
                &dir.s("c.json"),
            ]),
        ),
        (
            "p.svg",
            v(&[
                "hw",
                "sim-step",
                "--duration",
                "1e9",
                "--plot",
                &dir.s("p.svg"),
            ]),
        ),
        (
            "n.csv",
            v(&["sense", "dataset", "--noise", "-1", "-o", &dir.s("n.csv")]),
        ),
    ] {
        dir.write(name, old);
        let r = cctk(&args, "");
        assert_refused(name, &r, &[]);
        assert_eq!(
            std::fs::read_to_string(dir.path(name)).unwrap(),
            old,
            "{name}"
        );
    }
}

#[test]
fn plots_of_degenerate_data_end_and_are_whole() {
    use cc_toolkit::plot::{Panel, line_panels_svg};
    // Non-finite, huge and constant series: the axis ranges stay finite and the picture ends.
    let series = vec![
        (
            "huge".to_owned(),
            vec![
                (0.0, 0.0),
                (1.0, 1e308),
                (2.0, f64::NAN),
                (3.0, -1e308),
                (4.0, f64::INFINITY),
            ],
        ),
        ("flat".to_owned(), vec![(0.0, 1e300), (1.0, 1e300)]),
        ("tiny".to_owned(), vec![(1e-300, 1e-300), (2e-300, 1e-300)]),
    ];
    let panels: Vec<Panel> = series
        .into_iter()
        .map(|s| Panel {
            title: s.0.clone(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![s],
        })
        .chain(std::iter::once(Panel {
            title: "empty".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![("nan".into(), vec![(f64::NAN, f64::NAN)])],
        }))
        .collect();
    let svg = line_panels_svg((800, 400), 2, &panels).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));

    // Through the CLI: the largest values the inputs accept still draw, in bounded time.
    let dir = Dir::new("plot");
    let data = dataset(&dir, "d.csv");
    let csv = std::fs::read_to_string(&data).unwrap();
    let edge = dir.write(
        "edge.csv",
        &edit_csv(&edit_csv(&csv, 3, "s_m", "1000"), 4, "bx_t", "10"),
    );
    let model = dir.s("m.json");
    assert_eq!(
        cctk(
            &[
                "sense",
                "train",
                "--model",
                "knn",
                "--features",
                "both",
                "--data",
                &data,
                "-o",
                &model
            ],
            ""
        )
        .code,
        Some(0)
    );
    let sim = dir.write("sim.json", r#"{"plant_radius_scale":2.0}"#);
    for (svg, args) in [
        (
            "e.svg",
            v(&[
                "sense",
                "eval",
                "--model",
                &model,
                "--data",
                &edge,
                "--plot",
                &dir.s("e.svg"),
            ]),
        ),
        (
            "c.svg",
            v(&["hw", "--sim", &sim, "circle", "--plot", &dir.s("c.svg")]),
        ),
    ] {
        let r = cctk(&args, "");
        for p in PANIC_TEXT {
            assert!(!r.stderr.contains(p), "{args:?}: {}", r.stderr);
        }
        if r.code == Some(0) {
            let text = std::fs::read_to_string(dir.path(svg)).unwrap();
            assert!(text.trim_end().ends_with("</svg>"), "{svg} is not whole");
        } else {
            assert_refused(svg, &r, &[]);
            assert!(!dir.path(svg).exists(), "{svg} written on a refusal");
        }
    }
}
