//! File input and output: `t,value` CSV signals (errors carry the line number), CSV writers
//! for friction and servo results, and atomic files.
//!
//! Atomicity: an [`AtomicFile`] writes to a hidden temporary file in the destination's
//! directory and renames it over the destination on [`AtomicFile::commit`]; dropped without
//! a commit, it deletes the temporary file. A rename within one directory is atomic on POSIX
//! file systems, so a reader sees either the old file or the complete new one, and a failed
//! run leaves no half-written output. Callers that produce several files compute everything
//! first and commit all files at the end.
//!
//! Number format: `{:.10e}` (11 significant digits) for samples, `{:.12e}` for switch
//! instants, `-0` written as `0`, so that the same input gives the same bytes.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::friction::{FrictionSample, SwitchEvent};
use crate::signal::PiecewiseLinear;

/// Reads a signal CSV: optional `#` comment lines and blank lines, a header `t,value`, then
/// rows of two finite numbers with strictly increasing t.
pub fn read_signal_csv(path: &Path) -> Result<PiecewiseLinear> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_signal_csv(&text, path)
}

/// Parses the text of a signal CSV; `path` is only used in messages.
pub fn parse_signal_csv(text: &str, path: &Path) -> Result<PiecewiseLinear> {
    let err = |line: usize, message: String| Error::Csv {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut header_seen = false;
    let (mut ts, mut ys) = (Vec::new(), Vec::new());
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if !header_seen {
            if fields != ["t", "value"] {
                return Err(err(
                    line_no,
                    format!("expected the header `t,value`, found `{line}`"),
                ));
            }
            header_seen = true;
            continue;
        }
        if fields.len() != 2 {
            return Err(err(
                line_no,
                format!("expected 2 fields, found {}", fields.len()),
            ));
        }
        let mut nums = [0.0; 2];
        for (j, f) in fields.iter().enumerate() {
            let name = if j == 0 { "t" } else { "value" };
            let x: f64 = f
                .parse()
                .map_err(|_| err(line_no, format!("`{f}` is not a number (column `{name}`)")))?;
            if !x.is_finite() {
                return Err(err(
                    line_no,
                    format!("`{name}` must be finite, found `{f}`"),
                ));
            }
            nums[j] = x;
        }
        if let Some(&prev) = ts.last()
            && nums[0] <= prev
        {
            return Err(err(
                line_no,
                format!("times must increase strictly: {} follows {}", nums[0], prev),
            ));
        }
        ts.push(nums[0]);
        ys.push(nums[1]);
    }
    if !header_seen {
        return Err(err(1, "missing header `t,value`".to_string()));
    }
    if ts.is_empty() {
        return Err(err(text.lines().count().max(1), "no data rows".to_string()));
    }
    PiecewiseLinear::new(ts, ys)
}

/// Formats a number for output: fixed scientific notation, `-0` as `0`.
pub fn fmt_num(x: f64, digits: usize) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    if x.is_nan() {
        "nan".to_string()
    } else {
        format!("{x:.digits$e}")
    }
}

/// A file that appears at its destination only when committed.
pub struct AtomicFile {
    dest: PathBuf,
    tmp: PathBuf,
    writer: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    /// Creates the temporary file next to `dest` (same directory, same extension, so that
    /// encoders that look at the extension still work).
    /// It is created exclusively (`O_EXCL`): never an existing file or a link planted
    /// at its name; a taken name gets a numbered sibling.
    pub fn create(dest: &Path) -> Result<Self> {
        let base = temp_path_for(dest);
        let mut k = 0;
        let (tmp, f) = loop {
            let tmp = if k == 0 {
                base.clone()
            } else {
                base.with_file_name(format!(
                    "{}-{k}",
                    base.file_name()
                        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
                ))
            };
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&tmp)
            {
                Ok(f) => break (tmp, f),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && k < 100 => k += 1,
                Err(e) => return Err(Error::io(&tmp, e)),
            }
        };
        pending(Some(tmp.clone()), None);
        Ok(AtomicFile {
            dest: dest.to_path_buf(),
            tmp,
            writer: Some(std::io::BufWriter::with_capacity(1 << 20, f)),
        })
    }

    /// Reserves a temporary path next to `dest` for a file that another library writes
    /// itself (an image encoder); [`Self::commit`] renames it. The temporary file is
    /// created exclusively and empty, as in [`Self::create`], so the encoder writes
    /// into a file of ours, never into one planted at its name.
    pub fn reserve(dest: &Path) -> Result<Self> {
        let mut f = Self::create(dest)?;
        f.writer = None;
        Ok(f)
    }

    /// The final destination.
    pub fn destination(&self) -> &Path {
        &self.dest
    }

    /// The temporary path being written.
    pub fn temp_path(&self) -> &Path {
        &self.tmp
    }

    /// The buffered writer.
    pub fn writer(&mut self) -> Option<&mut std::io::BufWriter<std::fs::File>> {
        self.writer.as_mut()
    }

    /// Writes text, mapping errors to the temporary path.
    pub fn write_str(&mut self, s: &str) -> Result<()> {
        let tmp = self.tmp.clone();
        match self.writer.as_mut() {
            Some(w) => w.write_all(s.as_bytes()).map_err(|e| Error::io(tmp, e)),
            None => Err(Error::io(
                tmp,
                std::io::Error::other("file reserved for another writer"),
            )),
        }
    }

    /// Flushes, syncs and renames the temporary file over the destination.
    pub fn commit(mut self) -> Result<()> {
        if let Some(w) = self.writer.take() {
            let f = w
                .into_inner()
                .map_err(|e| Error::io(&self.tmp, e.into_error()))?;
            f.sync_all().map_err(|e| Error::io(&self.tmp, e))?;
        }
        std::fs::rename(&self.tmp, &self.dest).map_err(|e| Error::io(&self.dest, e))?;
        pending(None, Some(&self.tmp));
        self.tmp = PathBuf::new();
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            self.writer.take();
            let _ = std::fs::remove_file(&self.tmp);
            pending(None, Some(&self.tmp));
        }
    }
}

/// The temporary files of [`AtomicFile`]s not yet committed or dropped, removed by
/// [`remove_pending_outputs`] when the process is interrupted.
static PENDING: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn pending(add: Option<PathBuf>, remove: Option<&Path>) {
    let mut list = PENDING.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(a) = add {
        list.push(a);
    }
    if let Some(r) = remove {
        list.retain(|x| x != r);
    }
}

/// Remove the temporary files of the writes in progress: the `gms-sim` and `lmi`
/// commands call it on SIGINT, SIGTERM or SIGHUP before they exit (a committed
/// output, or one that existed before, is never touched).
pub fn remove_pending_outputs() {
    let list = PENDING.lock().unwrap_or_else(|e| e.into_inner());
    for t in list.iter() {
        let _ = std::fs::remove_file(t);
    }
}

/// `dir/.name.tmp-PID.ext` for `dir/name.ext`.
pub fn temp_path_for(dest: &Path) -> PathBuf {
    let dir = dest
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let stem = dest
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let ext = dest
        .extension()
        .map(|s| format!(".{}", s.to_string_lossy()))
        .unwrap_or_default();
    dir.join(format!(".{stem}.tmp-{}{ext}", std::process::id()))
}

/// Header of the friction output: `t,x,v,F,z1..zN,mode1..modeN,Ff`.
pub fn friction_header(n: usize) -> String {
    let mut h = String::from("t,x,v,F");
    for i in 1..=n {
        h.push_str(&format!(",z{i}"));
    }
    for i in 1..=n {
        h.push_str(&format!(",mode{i}"));
    }
    h.push_str(",Ff\n");
    h
}

/// One friction output row.
pub fn friction_row(s: &FrictionSample) -> String {
    let mut r = String::with_capacity(32 * (5 + 2 * s.z.len()));
    r.push_str(&fmt_num(s.t, 10));
    for x in [s.x, s.v, s.force] {
        r.push(',');
        r.push_str(&fmt_num(x, 10));
    }
    for &z in s.z {
        r.push(',');
        r.push_str(&fmt_num(z, 10));
    }
    for m in s.modes {
        r.push(',');
        r.push(if m.code() == 0 { '0' } else { '1' });
    }
    r.push(',');
    r.push_str(&fmt_num(s.ff, 10));
    r.push('\n');
    r
}

/// The events file: `t,kind,element,x,v,F,Ff_before,Ff_after,z1..zN`; element 0 of a
/// `slip->stick` row means every element that was slipping.
pub fn events_csv(events: &[SwitchEvent], n: usize) -> String {
    let mut s = String::from("t,kind,element,x,v,F,Ff_before,Ff_after");
    for i in 1..=n {
        s.push_str(&format!(",z{i}"));
    }
    s.push('\n');
    for e in events {
        s.push_str(&fmt_num(e.t, 12));
        s.push(',');
        s.push_str(e.kind.as_str());
        s.push_str(&format!(",{}", e.element));
        for x in [e.x, e.v, e.force, e.ff_before, e.ff_after] {
            s.push(',');
            s.push_str(&fmt_num(x, 10));
        }
        for &z in &e.z {
            s.push(',');
            s.push_str(&fmt_num(z, 10));
        }
        s.push('\n');
    }
    s
}

/// A servo trace as CSV (every column of [`crate::servo::ServoTrace`], plus `row` = grid/event).
pub fn servo_csv(trace: &crate::servo::ServoTrace) -> String {
    let mut s = trace.names.join(",");
    s.push_str(",row\n");
    let n_mode_first = 13 + 2 * trace.n;
    let n_mode_last = n_mode_first + 2 * trace.n;
    for k in 0..trace.len() {
        for (j, c) in trace.columns.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            if (n_mode_first..n_mode_last).contains(&j) {
                s.push(if c[k] == 0.0 { '0' } else { '1' });
            } else {
                s.push_str(&fmt_num(c[k], 10));
            }
        }
        s.push_str(match trace.kind[k] {
            crate::ode::SampleKind::Grid => ",grid\n",
            crate::ode::SampleKind::Event => ",switch\n",
        });
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::Signal;

    #[test]
    fn signal_csv_errors_name_the_line() {
        let p = Path::new("x.csv");
        let e = parse_signal_csv("t,value\n0,1\n1,abc\n", p).unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.csv:3: `abc` is not a number (column `value`)"
        );
        let e = parse_signal_csv("# c\nt,value\n0,1\n0,2\n", p).unwrap_err();
        assert!(
            e.to_string().starts_with("x.csv:4: times must increase"),
            "{e}"
        );
        let e = parse_signal_csv("time,x\n", p).unwrap_err();
        assert!(
            e.to_string().contains("expected the header `t,value`"),
            "{e}"
        );
        let e = parse_signal_csv("t,value\n0,1,2\n", p).unwrap_err();
        assert!(e.to_string().contains("x.csv:2: expected 2 fields"), "{e}");
        let s = parse_signal_csv("t,value\n0,0\n2,4\n", p).unwrap();
        assert_eq!(s.at(1.0), [2.0, 2.0, 0.0]);
    }

    #[test]
    fn atomic_file_leaves_nothing_when_dropped() {
        let dir = std::env::temp_dir().join(format!("gms-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let dest = dir.join("out.csv");
        {
            let mut f = AtomicFile::create(&dest).unwrap();
            f.write_str("partial").unwrap();
        }
        assert!(!dest.exists());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        let mut f = AtomicFile::create(&dest).unwrap();
        f.write_str("done\n").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "done\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn numbers_are_fixed_format() {
        assert_eq!(fmt_num(-0.0, 3), "0.000e0");
        assert_eq!(fmt_num(1.5e-5, 3), "1.500e-5");
    }
}
