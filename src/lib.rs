//! The `lmi` facade: reads spec and data files for the language (which does no file
//! access itself), chains the two halves of the toolkit, and writes outputs atomically.

pub use lmi_control as control;
pub use lmi_dsl as dsl;
pub use lmi_solver as solver;

pub mod bisect;
pub mod controller;
pub mod explain;
#[doc(hidden)]
pub mod fuzzing;
pub mod pipeline;
#[cfg(feature = "plots")]
pub mod plots;
pub mod progress;
pub mod report;
#[cfg(feature = "simulate")]
pub mod simulate;
pub mod summary;

use lmi_dsl::{Compilation, ParamSource};

/// The largest spec file `lmi` reads (16 MiB): a spec is text written or generated for
/// people; its data can come in `--data` files, up to [`MAX_DATA_BYTES`].
pub const MAX_SPEC_BYTES: u64 = 16 << 20;

/// The largest `--data` file `lmi` reads (256 MiB).
pub const MAX_DATA_BYTES: u64 = 256 << 20;

/// Read an input file as UTF-8 text of at most `limit` bytes (checked before reading).
/// A non-UTF-8 file is an error located at its first bad byte (line:column).
pub fn read_input(path: &str, what: &str, limit: u64) -> Result<String, String> {
    let cannot = |e: std::io::Error| format!("cannot read {what} `{path}`: {e}");
    let meta = std::fs::metadata(path).map_err(cannot)?;
    if meta.is_file() && meta.len() > limit {
        return Err(format!(
            "{what} `{path}` is {} bytes, above the limit of {limit} bytes",
            meta.len()
        ));
    }
    let mut bytes = Vec::new();
    {
        use std::io::Read;
        let f = std::fs::File::open(path).map_err(cannot)?;
        // `take`: a file that grows while it is read (or a device) stays bounded.
        f.take(limit + 1).read_to_end(&mut bytes).map_err(cannot)?;
    }
    if bytes.len() as u64 > limit {
        return Err(format!(
            "{what} `{path}` is larger than the limit of {limit} bytes"
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let good = &e.as_bytes()[..at];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        let start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let col = String::from_utf8_lossy(&good[start..]).chars().count() + 1;
        format!(
            "{path}:{line}:{col}: {what} is not valid UTF-8 (byte 0x{:02x}); lmi reads UTF-8 text",
            e.as_bytes()[at]
        )
    })
}

/// A `--data` argument: `FILE.json` or `FILE.json#/json/pointer`.
pub fn data_source(arg: &str) -> Result<ParamSource, String> {
    let (path, pointer) = match arg.split_once('#') {
        Some((p, ptr)) => (p, Some(ptr.to_string())),
        None => (arg, None),
    };
    let text = read_input(path, "data file", MAX_DATA_BYTES)?;
    Ok(ParamSource::Data {
        file: path.to_string(),
        text,
        pointer,
    })
}

/// A `--set NAME=EXPR` argument.
pub fn set_source(arg: &str) -> Result<ParamSource, String> {
    match lmi_dsl::data::split_set(arg) {
        Some((name, expr)) => Ok(ParamSource::Set { name, expr }),
        None => Err(format!(
            "`--set {arg}`: expected NAME=EXPR, e.g. `--set r=400`"
        )),
    }
}

/// Read a spec file and compile it with its param sources.
pub fn compile_file(path: &str, params: &[ParamSource]) -> Result<Compilation, String> {
    let text = read_input(path, "spec", MAX_SPEC_BYTES)?;
    Ok(lmi_dsl::compile(path, &text, params))
}

/// Why an output could not be written.
#[derive(Debug, PartialEq, Eq)]
pub enum OutputError {
    /// The reader closed stdout early (`lmi compile … | head`): the output ends
    /// quietly, with the conventional status of a process stopped by SIGPIPE.
    Closed,
    /// Any other failure (a full disk, a missing directory), with the path.
    Failed(String),
}

impl OutputError {
    /// Prints the error (nothing for [`OutputError::Closed`]) and gives the exit
    /// code: 141 (128 + SIGPIPE) for a closed pipe, 1 otherwise.
    pub fn report(&self) -> std::process::ExitCode {
        match self {
            OutputError::Closed => std::process::ExitCode::from(141),
            OutputError::Failed(e) => {
                eprintln!("error: {e}");
                std::process::ExitCode::from(1)
            }
        }
    }
}

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OutputError::Closed => write!(f, "stdout was closed by its reader"),
            OutputError::Failed(e) => write!(f, "{e}"),
        }
    }
}

/// Writes to stdout without panicking (see [`OutputError`]).
pub fn write_stdout(contents: &str) -> Result<(), OutputError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out
        .write_all(contents.as_bytes())
        .and_then(|()| out.flush())
    {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(OutputError::Closed),
        Err(e) => Err(OutputError::Failed(format!("cannot write to stdout: {e}"))),
    }
}

/// Checks, before any work, that `path` can be written by [`write_atomic`]: `-`, or a
/// file in an existing directory (so that a `--json` into a missing directory fails
/// at once, not after the whole solve).
pub fn check_output_path(path: &str) -> Result<(), OutputError> {
    if path == "-" {
        return Ok(());
    }
    let followed = follow_symlinks(std::path::Path::new(path))
        .map_err(|e| OutputError::Failed(format!("cannot write `{path}`: {e}")))?;
    let p = followed.as_path();
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => std::path::Path::new("."),
    };
    if std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().readonly()) {
        return Err(OutputError::Failed(format!(
            "cannot write `{path}`: it is read-only (lmi does not replace a read-only file)"
        )));
    }
    if !dir.is_dir() {
        return Err(OutputError::Failed(format!(
            "cannot write `{path}`: the directory `{}` does not exist",
            dir.display()
        )));
    }
    if p.is_dir() {
        return Err(OutputError::Failed(format!(
            "cannot write `{path}`: it is a directory"
        )));
    }
    Ok(())
}

/// Write `contents` to `path` atomically: a temporary file in the same directory
/// (created exclusively, removed on failure and on interruption), then a rename, so
/// that a failed run leaves no half-written file and an existing OUT survives every
/// failure. `-` is stdout. A symlinked OUT stays a link (its target is replaced); an
/// existing OUT keeps its permissions; a read-only OUT is refused; a device or pipe
/// is written directly.
pub fn write_atomic(path: &str, contents: &str) -> Result<(), OutputError> {
    use std::io::Write;
    if path == "-" {
        return write_stdout(contents);
    }
    let fail = |e: std::io::Error| OutputError::Failed(format!("cannot write `{path}`: {e}"));
    // A symlinked OUT stays a symlink: the file it points to is what gets replaced.
    let p = follow_symlinks(std::path::Path::new(path)).map_err(fail)?;
    let existing = std::fs::metadata(&p).ok();
    if let Some(m) = &existing {
        // Devices and pipes (e.g. /dev/null) cannot be renamed onto: write them directly.
        if !m.is_file() {
            return std::fs::write(&p, contents).map_err(fail);
        }
        if m.permissions().readonly() {
            return Err(OutputError::Failed(format!(
                "cannot write `{path}`: it is read-only (lmi does not replace a read-only file)"
            )));
        }
    }
    let (dir, name) = dir_and_name(&p);
    let (tmp, mut f) = exclusive_temp(&dir, &name, "").map_err(fail)?;
    let result = (|| {
        f.write_all(contents.as_bytes())?;
        // An existing OUT keeps its permissions.
        if let Some(m) = &existing {
            f.set_permissions(m.permissions())?;
        }
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, &p)
    })();
    pending(None, Some(&tmp));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(e));
    }
    Ok(())
}

/// A temporary file `.NAME.tmpPID-K` + `suffix` in `dir`, created exclusively
/// (O_EXCL: never an existing file, and never through a link someone planted at the
/// temporary name) and registered for removal on interruption.
fn exclusive_temp(
    dir: &std::path::Path,
    name: &str,
    suffix: &str,
) -> std::io::Result<(std::path::PathBuf, std::fs::File)> {
    let (tmp, f) = (0..100)
        .find_map(|k| {
            let t = dir.join(format!(".{name}.tmp{}-{k}{suffix}", std::process::id()));
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&t)
            {
                Ok(f) => Some(Ok((t, f))),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => None,
                Err(e) => Some(Err(e)),
            }
        })
        .unwrap_or_else(|| Err(std::io::Error::other("no free temporary name beside it")))?;
    pending(Some(tmp.clone()), None);
    Ok((tmp, f))
}

/// A temporary file beside a destination, for an encoder that writes a path itself
/// (plotters' PNG encoder): created exclusively and empty, with the destination's
/// extension (the encoder picks its format by it), removed on interruption
/// ([`remove_pending_outputs`]) and when dropped uncommitted; [`ReservedOutput::commit`]
/// renames it over the destination, so a failed run leaves no half-written file.
pub struct ReservedOutput {
    tmp: std::path::PathBuf,
    dest: std::path::PathBuf,
    committed: bool,
}

impl ReservedOutput {
    /// Reserve the temporary file for `dest` (a regular file or a new name; a symlinked
    /// `dest` stays a link, its target is replaced).
    pub fn new(dest: &std::path::Path) -> Result<ReservedOutput, OutputError> {
        let fail = |e: std::io::Error| {
            OutputError::Failed(format!("cannot write `{}`: {e}", dest.display()))
        };
        let p = follow_symlinks(dest).map_err(fail)?;
        if std::fs::metadata(&p).is_ok_and(|m| !m.is_file() || m.permissions().readonly()) {
            return Err(OutputError::Failed(format!(
                "cannot write `{}`: it is not a writable regular file",
                dest.display()
            )));
        }
        let (dir, name) = dir_and_name(&p);
        let ext = p
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        let (tmp, _) = exclusive_temp(&dir, &name, &ext).map_err(fail)?;
        Ok(ReservedOutput {
            tmp,
            dest: p,
            committed: false,
        })
    }

    /// The temporary path to write.
    pub fn temp_path(&self) -> &std::path::Path {
        &self.tmp
    }

    /// Rename the written temporary file over the destination.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let result = std::fs::File::open(&self.tmp)
            .and_then(|f| f.sync_all())
            .and_then(|()| std::fs::rename(&self.tmp, &self.dest));
        self.committed = result.is_ok();
        result.map_err(|e| {
            OutputError::Failed(format!("cannot write `{}`: {e}", self.dest.display()))
        })
    }
}

impl Drop for ReservedOutput {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
        pending(None, Some(&self.tmp));
    }
}

/// `path` with its symlinks followed (at most 40, as the kernel does), relative links
/// resolved against the link's directory; a dangling link gives the path it names.
fn follow_symlinks(path: &std::path::Path) -> std::io::Result<std::path::PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(d) if target.is_relative() => d.join(target),
                    _ => target,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// The directory of `p` (`.` for a bare name) and its file name: where a temporary
/// file for `p` goes, and what it is named after.
fn dir_and_name(p: &std::path::Path) -> (std::path::PathBuf, String) {
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = p
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    (dir, name)
}

/// The temporary files of writes in progress, removed by [`remove_pending_outputs`]
/// when the process is interrupted.
static PENDING: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());

fn pending(add: Option<std::path::PathBuf>, remove: Option<&std::path::Path>) {
    let mut list = PENDING.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(a) = add {
        list.push(a);
    }
    if let Some(r) = remove {
        list.retain(|x| x != r);
    }
}

/// Remove the temporary files of the writes in progress: the `lmi` command calls it
/// on SIGINT, SIGTERM or SIGHUP before it exits (an existing OUT is never touched).
pub fn remove_pending_outputs() {
    let list = PENDING.lock().unwrap_or_else(|e| e.into_inner());
    for t in list.iter() {
        let _ = std::fs::remove_file(t);
    }
}
