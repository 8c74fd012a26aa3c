//! A progress line for commands that can run longer than about 2 s (solves with
//! several attempts, `bisect`, the conflict search): a spinner on stderr with the
//! current stage and the elapsed time, drawn only when stderr is a terminal and only
//! after [`DELAY`], and nothing otherwise (pipes, files, CI logs and tests see no
//! change). One [`Activity`] at a time; [`say`] updates its message from anywhere in
//! the run.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How long a command runs before its progress line appears.
pub const DELAY: Duration = Duration::from_secs(2);

/// The message of the running activity (empty: none).
static MESSAGE: Mutex<String> = Mutex::new(String::new());

/// Set the message of the progress line (a no-op without an [`Activity`] on a
/// terminal).
pub fn say(msg: impl Into<String>) {
    let mut m = MESSAGE.lock().unwrap_or_else(|e| e.into_inner());
    *m = msg.into();
}

/// A running command's progress line; cleared when dropped.
pub struct Activity {
    done: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Activity {
    /// Start the progress line with `msg`, when `enabled` (not `--quiet`) and stderr
    /// is a terminal.
    pub fn start(msg: &str, enabled: bool) -> Activity {
        say(msg);
        let done = Arc::new(AtomicBool::new(false));
        if !enabled || !std::io::stderr().is_terminal() {
            return Activity { done, thread: None };
        }
        let flag = Arc::clone(&done);
        let thread = std::thread::Builder::new()
            .name("progress".into())
            .spawn(move || draw(&flag))
            .ok();
        Activity { done, thread }
    }
}

fn draw(done: &AtomicBool) {
    let t0 = Instant::now();
    while t0.elapsed() < DELAY {
        if done.load(Ordering::Relaxed) {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let bar = indicatif::ProgressBar::new_spinner();
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        bar.set_style(style);
    }
    while !done.load(Ordering::Relaxed) {
        let msg = MESSAGE.lock().unwrap_or_else(|e| e.into_inner()).clone();
        bar.set_message(msg);
        bar.tick();
        std::thread::sleep(Duration::from_millis(100));
    }
    bar.finish_and_clear();
}

impl Drop for Activity {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        say("");
    }
}
