//! Every byte cctk reads or writes goes through here.
//!
//! - **stdin** ([`stdin_json`]): exactly one JSON document of at most [`MAX_INPUT_BYTES`];
//!   text after it is an error, and a parse error names the field (`targets[0].rotation[1]`).
//! - **stdout** ([`print_json`], [`print_json_seq`], [`print_text`]): every float is checked
//!   finite, and no value may be `null`, before anything is written ([`finite`]);
//!   a closed pipe or a full disk is an error (exit status 1), never a panic.
//! - **files** ([`write_file`], [`write_json_file`]): written to a temporary file in the
//!   target's directory, synced, then renamed over the target, so a failure leaves the old
//!   file as it was; an output that is the same file (same device and inode, through links)
//!   as any input read so far ([`input`], [`read_file`]) or as stdin is refused before
//!   anything is written. Outputs are written after every input has been read and every
//!   result computed.
//!
//! # Test hook
//! With the environment variable `CCTK_TEST_DISK_FULL_AFTER=N`, writes of output files fail
//! with "no space left on device" after `N` bytes, as on a full disk (`tests/it/hostile.rs`
//! uses it where it cannot mount a small tmpfs). It is not part of the interface.

pub(crate) mod finite;

use anyhow::{Context, Result, anyhow, bail};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde::ser::{SerializeSeq, Serializer};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Largest stdin or input file cctk reads, bytes: 256 MiB. A request is a few bytes per
/// number (a 3-section configuration is about 150 bytes, so this holds well over a million);
/// the datasets of `sense dataset` are a few MB. The bound keeps memory bounded for any
/// input: parsed values take at most a few times their text.
pub(crate) const MAX_INPUT_BYTES: u64 = 256 << 20;

/// An input file (or stdin): what it was given as, and its identity.
struct Input {
    what: String,
    id: (u64, u64),
}

static INPUTS: Mutex<Vec<Input>> = Mutex::new(Vec::new());

#[cfg(unix)]
fn identity(meta: &std::fs::Metadata) -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    (meta.dev(), meta.ino())
}

#[cfg(not(unix))]
fn identity(_meta: &std::fs::Metadata) -> (u64, u64) {
    (0, 0)
}

fn register(what: String, meta: &std::fs::Metadata) {
    if meta.is_file() {
        let mut inputs = INPUTS
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        inputs.push(Input {
            what,
            id: identity(meta),
        });
    }
}

/// Records `path` as an input (`what`: the option that named it, e.g. `--data`), so that no
/// output overwrites it; returns `path`. A path that does not exist is not recorded (the
/// reader reports it).
pub(crate) fn input<'a>(path: &'a Path, what: &str) -> &'a Path {
    if let Ok(meta) = std::fs::metadata(path) {
        register(format!("{what} {}", path.display()), &meta);
    }
    path
}

/// Records stdin as an input when it is redirected from a file.
pub(crate) fn register_stdin() {
    #[cfg(unix)]
    {
        use std::os::fd::AsFd;
        if let Ok(fd) = std::io::stdin().as_fd().try_clone_to_owned()
            && let Ok(meta) = std::fs::File::from(fd).metadata()
        {
            register("stdin".into(), &meta);
        }
    }
}

/// Reads at most [`MAX_INPUT_BYTES`] from `r`; `name` names the source in the error.
fn read_bounded(r: impl Read, name: &str) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    r.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| anyhow!("reading {name}: {e}"))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        bail!(
            "{name} is larger than {} MiB, the limit of one input",
            MAX_INPUT_BYTES >> 20
        );
    }
    Ok(bytes)
}

/// Reads the input file `path` given as `what` (registered with [`input`]), at most
/// [`MAX_INPUT_BYTES`].
pub(crate) fn read_file(path: &Path, what: &str) -> Result<Vec<u8>> {
    let name = format!("{what} {}", path.display());
    let file = std::fs::File::open(input(path, what)).map_err(|e| anyhow!("{name}: {e}"))?;
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        bail!("{name} is a directory");
    }
    read_bounded(file, &name)
}

/// [`read_file`] as UTF-8 text.
pub(crate) fn read_text(path: &Path, what: &str) -> Result<String> {
    String::from_utf8(read_file(path, what)?)
        .map_err(|e| anyhow!("{what} {}: not UTF-8 text: {e}", path.display()))
}

/// Checks that the input file `path` (given as `what`) exists, is a file and is not larger
/// than [`MAX_INPUT_BYTES`], and records it ([`input`]): for files a library reads itself.
pub(crate) fn input_file<'a>(path: &'a Path, what: &str) -> Result<&'a Path> {
    let meta = std::fs::metadata(path).map_err(|e| anyhow!("{what} {}: {e}", path.display()))?;
    if !meta.is_file() {
        bail!("{what} {}: not a regular file", path.display());
    }
    if meta.len() > MAX_INPUT_BYTES {
        bail!(
            "{what} {} is larger than {} MiB, the limit of one input",
            path.display(),
            MAX_INPUT_BYTES >> 20
        );
    }
    Ok(input(path, what))
}

/// Parses `bytes` as exactly one JSON document of type `T`. Errors name `source`, the
/// field path (`targets[0].rotation[1]`) and the rule; `what` describes the expected shape.
pub(crate) fn parse_json<T: DeserializeOwned>(bytes: &[u8], source: &str, what: &str) -> Result<T> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let inner = e.inner();
        if inner.is_eof() && e.path().iter().next().is_none() {
            return anyhow!("{source} is empty or ends early: expected {what}");
        }
        let path = e.path().to_string();
        let message = inner.to_string();
        // serde_json says "trailing characters" for an array longer than a fixed-size one.
        let message = if path != "." && message.starts_with("trailing characters") {
            message.replacen("trailing characters", "too many elements", 1)
        } else {
            message
        };
        if path == "." {
            anyhow!("{source} is not {what}: {message}")
        } else {
            anyhow!("{source}: `{path}`: {message} (expected {what})")
        }
    })?;
    de.end().map_err(|e| {
        anyhow!(
            "{source}: text after the JSON document at line {} column {} (the input must be exactly one JSON document)",
            e.line(),
            e.column()
        )
    })?;
    Ok(value)
}

/// Reads stdin, at most [`MAX_INPUT_BYTES`], as exactly one JSON document of type `T`
/// ([`parse_json`]).
pub(crate) fn stdin_json<T: DeserializeOwned>(what: &str) -> Result<T> {
    let bytes = read_bounded(std::io::stdin().lock(), "stdin")?;
    parse_json(&bytes, "stdin", what)
}

/// Reads stdin, at most [`MAX_INPUT_BYTES`], as UTF-8 text (for subcommands that parse
/// more than one request shape themselves); `what` names it in errors.
pub(crate) fn stdin_text(what: &str) -> Result<String> {
    let bytes = read_bounded(std::io::stdin().lock(), what)?;
    String::from_utf8(bytes).map_err(|e| anyhow!("{what}: not UTF-8 text: {e}"))
}

/// Reads the JSON file `path` given as `what` ([`read_file`], [`parse_json`]).
pub(crate) fn json_file<T: DeserializeOwned>(path: &Path, what: &str, shape: &str) -> Result<T> {
    let bytes = read_file(path, what)?;
    parse_json(&bytes, &format!("{what} {}", path.display()), shape)
}

/// The refusal of a non-finite number at `path` of an output.
fn non_finite(e: &finite::NonFinite, output: &str) -> anyhow::Error {
    let at = if e.path == "." {
        String::new()
    } else {
        format!(" `{}`", e.path)
    };
    match e.value {
        Some(v) => anyhow!(
            "{output}{at} would be {v} (an input too large for the model, or a computation that overflowed); nothing was written"
        ),
        None => anyhow!("{output}{at} would be null (a missing value); nothing was written"),
    }
}

/// Checks that every number of `value` is finite; the error names `output` and the field.
pub(crate) fn check_finite<T: Serialize + ?Sized>(value: &T, output: &str) -> Result<()> {
    finite::check(value).map_err(|e| non_finite(&e, output))
}

/// A stdout error in words: a closed pipe, a full disk, or another failure.
fn stdout_error(e: &std::io::Error) -> anyhow::Error {
    match e.kind() {
        std::io::ErrorKind::BrokenPipe => {
            anyhow!("stdout was closed before the output was written")
        }
        _ => anyhow!("writing stdout: {e}"),
    }
}

fn json_error(e: serde_json::Error) -> anyhow::Error {
    match e.io_error_kind() {
        Some(kind) => stdout_error(&std::io::Error::from(kind)),
        None => anyhow!("serializing the output: {e}"),
    }
}

/// Runs `write` on a buffered stdout and flushes it.
fn with_stdout(write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    match write(&mut out) {
        Ok(()) => out.flush().map_err(|e| stdout_error(&e)),
        Err(e) => {
            // Drop what is still buffered: a refusal within the first 64 KiB prints nothing.
            let _ = out.into_parts();
            Err(e)
        }
    }
}

/// Prints `value` as one line of JSON (indented with `pretty`), after checking that every
/// number in it is finite.
pub(crate) fn print_json<T: Serialize + ?Sized>(value: &T, pretty: bool) -> Result<()> {
    check_finite(value, "the output")?;
    with_stdout(|out| {
        if pretty {
            serde_json::to_writer_pretty(&mut *out, value).map_err(json_error)?;
        } else {
            serde_json::to_writer(&mut *out, value).map_err(json_error)?;
        }
        out.write_all(b"\n").map_err(|e| stdout_error(&e))
    })
}

/// Prints the items of `items` as one JSON array, each computed, checked finite and written
/// in turn, so a long result is streamed rather than held. An item's error (or a
/// non-finite number, named `[i]…`) stops the output there: the array is then incomplete
/// and the exit status 1.
pub(crate) fn print_json_seq<T: Serialize>(
    items: impl IntoIterator<Item = Result<T>>,
    pretty: bool,
) -> Result<()> {
    fn run<T: Serialize, F: serde_json::ser::Formatter>(
        out: &mut dyn Write,
        formatter: F,
        items: impl IntoIterator<Item = Result<T>>,
    ) -> Result<()> {
        let mut ser = serde_json::Serializer::with_formatter(&mut *out, formatter);
        let mut seq = ser.serialize_seq(None).map_err(json_error)?;
        for (i, item) in items.into_iter().enumerate() {
            let item = item?;
            check_finite(&item, &format!("output [{i}]"))?;
            seq.serialize_element(&item).map_err(json_error)?;
        }
        SerializeSeq::end(seq).map_err(json_error)?;
        out.write_all(b"\n").map_err(|e| stdout_error(&e))
    }
    with_stdout(|out| {
        if pretty {
            run(out, serde_json::ser::PrettyFormatter::new(), items)
        } else {
            run(out, serde_json::ser::CompactFormatter, items)
        }
    })
}

/// Prints `text` as it is.
pub(crate) fn print_text(text: &str) -> Result<()> {
    with_stdout(|out| out.write_all(text.as_bytes()).map_err(|e| stdout_error(&e)))
}

/// Refuses `path` (given as `what`) when it is the same file as an input or stdin.
fn refuse_inputs(path: &Path, what: &str) -> Result<()> {
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(());
    };
    let id = identity(&meta);
    let inputs = INPUTS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(i) = inputs.iter().find(|i| i.id == id) {
        bail!(
            "{what} {} is the same file as {}: an output never overwrites an input",
            path.display(),
            i.what
        );
    }
    Ok(())
}

/// A writer that fails like a full disk after `left` bytes (the test hook).
struct Limited<W> {
    inner: W,
    left: Option<u64>,
}

impl<W: Write> Write for Limited<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if let Some(left) = &mut self.left {
            if *left == 0 {
                return Err(disk_full());
            }
            let n = buf.len().min(usize::try_from(*left).unwrap_or(usize::MAX));
            let n = self.inner.write(&buf[..n])?;
            *left -= n as u64;
            return Ok(n);
        }
        self.inner.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// The error of a full disk, as the OS reports it.
fn disk_full() -> std::io::Error {
    #[cfg(unix)]
    {
        // ENOSPC on Linux, macOS and the BSDs.
        std::io::Error::from_raw_os_error(28)
    }
    #[cfg(not(unix))]
    {
        std::io::Error::from(std::io::ErrorKind::StorageFull)
    }
}

fn disk_full_after() -> Option<u64> {
    std::env::var("CCTK_TEST_DISK_FULL_AFTER")
        .ok()
        .and_then(|v| v.parse().ok())
}

/// The file a write to `path` replaces: `path`, or the file a symbolic link at `path`
/// points to (so the link survives).
fn target(path: &Path) -> PathBuf {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            std::fs::canonicalize(path).unwrap_or_else(|_| path.into())
        }
        _ => path.into(),
    }
}

/// Writes `bytes` to the output file `path` given as `what` (e.g. `--output`): to a
/// temporary file in the same directory, then renamed over `path`. On failure nothing at
/// `path` changes. Refuses an output that is an input (module docs).
pub(crate) fn write_file(path: &Path, what: &str, bytes: &[u8]) -> Result<()> {
    let name = format!("{what} {}", path.display());
    refuse_inputs(path, what)?;
    let target = target(path);
    if target.is_dir() {
        bail!("{name} is a directory");
    }
    let file_name = target
        .file_name()
        .ok_or_else(|| anyhow!("{name}: not a file name"))?
        .to_string_lossy()
        .into_owned();
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let (tmp, file) = (0..100)
        .find_map(|k| {
            let tmp = dir.join(format!(".{file_name}.cctk-{}-{k}.tmp", std::process::id()));
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&tmp)
            {
                Ok(f) => Some(Ok((tmp, f))),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => None,
                Err(e) => Some(Err(e)),
            }
        })
        .unwrap_or_else(|| Err(std::io::Error::other("no free temporary name")))
        .map_err(|e| {
            anyhow!(
                "{name}: cannot create a temporary file in {}: {e}",
                dir.display()
            )
        })?;
    let result = (|| -> std::io::Result<()> {
        let mut w = Limited {
            inner: &file,
            left: disk_full_after(),
        };
        w.write_all(bytes)?;
        w.flush()?;
        file.sync_all()?;
        if let Ok(old) = std::fs::metadata(&target) {
            file.set_permissions(old.permissions())?;
        }
        drop(file);
        std::fs::rename(&tmp, &target)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        let kept = if target.exists() {
            format!("; {} is unchanged", path.display())
        } else {
            String::new()
        };
        bail!("{name}: {e}{kept}");
    }
    Ok(())
}

/// Writes `value` as JSON to the output file `path` given as `what` ([`write_file`]), after
/// checking that every number in it is finite (a model holding NaN is never written).
pub(crate) fn write_json_file<T: Serialize + ?Sized>(
    path: &Path,
    what: &str,
    value: &T,
) -> Result<()> {
    check_finite(value, &format!("{what} {}", path.display()))?;
    let text = serde_json::to_vec(value).context("serializing")?;
    write_file(path, what, &text)
}
