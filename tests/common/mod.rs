//! What the adversarial suites share: the release binary run under an
//! address-space limit (`ulimit -v`, through `sh`) and a time limit, its
//! output collected, and the assertion that it ended cleanly (an exit code,
//! never a signal; a diagnostic whenever it failed).
#![allow(dead_code)] // each suite uses its own part

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The address space a run may use, in KiB (4 GiB).
pub const MEMORY_KIB: u64 = 4 << 20;

/// The time a run may take.
pub const TIME_LIMIT: Duration = Duration::from_secs(60);

/// What a run gave.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
    pub elapsed: Duration,
}

/// A run of bgc: its arguments, limits and where its standard output goes.
pub struct Bgc<'a> {
    args: Vec<&'a str>,
    memory_kib: u64,
    stdout: Option<&'a Path>,
}

impl<'a> Bgc<'a> {
    /// `bgc ARGS --color never`, with the default limits.
    pub fn new(args: &[&'a str]) -> Self {
        Bgc {
            args: args.to_vec(),
            memory_kib: MEMORY_KIB,
            stdout: None,
        }
    }

    /// A tighter (or looser) address-space limit [MiB].
    pub fn memory_mib(mut self, mib: u64) -> Self {
        self.memory_kib = mib << 10;
        self
    }

    /// Standard output into `path` (`/dev/full`, a file) instead of a pipe.
    pub fn stdout_to(mut self, path: &'a Path) -> Self {
        self.stdout = Some(path);
        self
    }

    /// Runs it; panics on a signal or when it runs over [`TIME_LIMIT`].
    pub fn run(&self) -> Run {
        let script = format!("ulimit -v {} && exec \"$0\" \"$@\"", self.memory_kib);
        let start = Instant::now();
        let stdout = match self.stdout {
            Some(path) => Stdio::from(
                std::fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .expect("the stdout file"),
            ),
            None => Stdio::piped(),
        };
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(script)
            .arg(env!("CARGO_BIN_EXE_bgc"))
            .args(&self.args)
            .args(["--color", "never"])
            .stdin(Stdio::null())
            .stdout(stdout)
            .stderr(Stdio::piped())
            .spawn()
            .expect("sh runs");
        let reader = |pipe: Option<Box<dyn Read + Send>>| {
            std::thread::spawn(move || {
                let mut s = Vec::new();
                if let Some(mut pipe) = pipe {
                    let _ = pipe.read_to_end(&mut s);
                }
                s
            })
        };
        let out = reader(child.stdout.take().map(|p| Box::new(p) as _));
        let err = reader(child.stderr.take().map(|p| Box::new(p) as _));
        let shown = self.args.join(" ");
        let status = loop {
            if let Some(status) = child.try_wait().expect("wait") {
                break status;
            }
            if start.elapsed() > TIME_LIMIT {
                let _ = child.kill();
                let _ = child.wait();
                panic!("bgc {shown} ran over {TIME_LIMIT:?}");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let elapsed = start.elapsed();
        let stdout = String::from_utf8_lossy(&out.join().expect("reader")).into_owned();
        let stderr = String::from_utf8_lossy(&err.join().expect("reader")).into_owned();
        let Some(code) = status.code() else {
            panic!(
                "bgc {shown} ended by a signal ({status}); stderr ends: {}",
                tail(&stderr)
            );
        };
        Run {
            code,
            stdout,
            stderr,
            elapsed,
        }
    }
}

/// Runs `bgc ARGS FILE` under the default limits.
pub fn bgc(args: &[&str], file: &Path) -> Run {
    let file = file.to_str().expect("a UTF-8 path");
    let mut all = args.to_vec();
    all.push(file);
    Bgc::new(&all).run()
}

/// A scratch directory of this test process, named for its suite, emptied
/// at its first use in the process: an earlier process with the same id
/// may have left files there (a FIFO, a link) that a test creates again.
pub fn dir_of(suite: &str) -> PathBuf {
    static FRESH: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let dir = std::env::temp_dir().join(format!("bgc-{suite}-{}", std::process::id()));
    let mut fresh = FRESH.lock().unwrap_or_else(|e| e.into_inner());
    if !fresh.iter().any(|s| s == suite) {
        let _ = std::fs::remove_dir_all(&dir);
        fresh.push(suite.to_string());
    }
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The last 600 bytes of `text` (whole characters).
pub fn tail(text: &str) -> &str {
    let start = text.len().saturating_sub(600);
    let start = (start..=text.len())
        .find(|&i| text.is_char_boundary(i))
        .unwrap_or(0);
    &text[start..]
}

/// Asserts a clean exit with the given code; a failure must say why.
pub fn expect(run: &Run, code: i32, what: &str) {
    assert_eq!(
        run.code,
        code,
        "{what}: exit {} in {:?}; stderr ends: {}",
        run.code,
        run.elapsed,
        tail(&run.stderr)
    );
    if code != 0 {
        assert!(
            run.stderr.contains("error"),
            "{what}: exit {code} without a diagnostic"
        );
    }
}
