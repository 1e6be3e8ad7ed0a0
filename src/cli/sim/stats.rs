//! What a run of `bgc sim` (or `bgc sweep`) writes to stderr: the progress
//! bar, the line of a run a `stop when` ended, and the `--stats` table
//! with the solver's work.

use super::Loaded;
use bgc::runtime::solver::Method;
use bgc::sim::run::Report;
use std::io::{self, IsTerminal};
use std::time::{Duration, Instant};

/// A progress bar on stderr, drawn at most ten times a second, only when
/// stderr is a terminal and the run has lasted half a second.
pub(super) struct Progress {
    enabled: bool,
    t_start: f64,
    t_end: f64,
    start: Instant,
    last: Instant,
    drawn: bool,
}

impl Progress {
    pub(super) fn new(enabled: bool, t_start: f64, t_end: f64) -> Self {
        let now = Instant::now();
        Progress {
            enabled: enabled && io::stderr().is_terminal(),
            t_start,
            t_end,
            start: now,
            last: now,
            drawn: false,
        }
    }

    pub(super) fn update(&mut self, t: f64) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        if now.duration_since(self.start) < Duration::from_millis(500)
            || now.duration_since(self.last) < Duration::from_millis(100)
        {
            return;
        }
        self.last = now;
        self.drawn = true;
        let frac = ((t - self.t_start) / (self.t_end - self.t_start)).clamp(0.0, 1.0);
        let width = 40;
        let done = (frac * width as f64) as usize;
        eprint!(
            "\r[{}{}] {:5.1}%  t = {:<12.6}",
            "=".repeat(done),
            " ".repeat(width - done),
            100.0 * frac,
            t
        );
    }

    pub(super) fn finish(&mut self) {
        if self.drawn {
            eprint!("\r{}\r", " ".repeat(72));
        }
    }
}

/// The `--stats` line of a run that a `stop when` condition ended.
pub(crate) fn stop_line(loaded: &Loaded, report: &Report) -> Option<String> {
    let stop = &loaded.model.graph().stops[report.stopped_by?];
    let text = loaded.model.sources().text(stop.span);
    let text: Vec<&str> = text.split_whitespace().collect();
    Some(format!(
        "stopped       at t = {} by `{}`",
        bgc::diagnostics::number(report.t_reached),
        text.join(" ")
    ))
}

/// The `--stats` table; `exact` for a run of `--solver exact`, whose
/// "steps" are propagations and "LU" matrix exponentials.
pub(crate) fn stats_table(report: &Report, wall: Duration, exact: bool) -> String {
    let s = &report.stats;
    let method = match report.method {
        _ if exact => "exact (matrix exponential)",
        m => m.map_or("-", method_name),
    };
    let per_rhs = if s.rhs_evals > 0 {
        format!(
            " ({:.2} us per rhs incl. solver)",
            wall.as_secs_f64() * 1e6 / s.rhs_evals as f64
        )
    } else {
        String::new()
    };
    format!(
        "solver        {method}\n\
         {}\
         steps         {} accepted, {} rejected\n\
         rhs evals     {}\n\
         jacobians     {}\n\
         LU            {} ({})\n\
         events        {} ({} Zeno holds)\n\
         {}\
         rows          {} (t reached {})\n\
         wall time     {:.3} s{per_rhs}\n",
        method_spans(report),
        s.steps,
        s.rejected,
        s.rhs_evals,
        s.jac_evals,
        s.lu_decomps,
        report.linear_algebra,
        s.events,
        s.zeno_holds,
        recovery_line(&report.recovery),
        report.rows,
        report.t_reached,
        wall.as_secs_f64(),
    )
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Dopri5 => "dopri5",
        Method::Radau5 => "radau5",
        Method::Rodas4 => "rodas4",
        Method::Auto => "-",
    }
}

/// The methods that covered the run, when there was more than one: each
/// span (the first ones), then the totals per method.
fn method_spans(report: &Report) -> String {
    let log = &report.methods;
    if !log.switched() {
        return String::new();
    }
    let mut out = String::new();
    for span in log.spans() {
        out.push_str(&format!(
            "  {:<11} t = {} .. {} ({} steps)\n",
            method_name(span.method),
            bgc::diagnostics::number(span.t_start),
            bgc::diagnostics::number(span.t_end),
            span.steps
        ));
    }
    if log.more > 0 {
        out.push_str(&format!("  ... {} more spans\n", log.more));
    }
    let methods = [Method::Dopri5, Method::Radau5, Method::Rodas4];
    let totals: Vec<String> = methods
        .iter()
        .zip(&log.totals)
        .filter(|(_, (_, steps))| *steps > 0)
        .map(|(m, (time, steps))| {
            format!(
                "{} {} s ({} steps)",
                method_name(*m),
                bgc::diagnostics::number(*time),
                steps
            )
        })
        .collect();
    out.push_str(&format!("  in total    {}\n", totals.join(", ")));
    out
}

/// The remedies the solver needed, when it needed any.
fn recovery_line(s: &bgc::runtime::solver::recovery::RecoveryStats) -> String {
    let parts: Vec<String> = [
        (s.surface_restarts, "switching-point restarts"),
        (s.surface_holds, "holds at a switching surface"),
        (s.fresh_restarts, "fresh restarts"),
        (s.fallbacks, "method fallbacks"),
        (s.stiffness_switches, "stiffness switches"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{n} {what}"))
    .collect();
    if parts.is_empty() {
        String::new()
    } else {
        format!("recovery      {}\n", parts.join(", "))
    }
}
