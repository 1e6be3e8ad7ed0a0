//! Tests of `bgc emit-rust` (`src/codegen/`), three ways:
//!
//! - golden: the emitted RLC (`tests/codegen/rlc_series.rs.golden`, the
//!   runtime modules pasted from bgc's sources replaced by one line) and the
//!   relief valve checked in for the example
//!   (`examples/generated/relief_valve.rs`); `BLESS=1` rewrites both;
//! - compiled: for every model in `models/` and `tests/codegen/models/`, the
//!   file emitted with `--main` is compiled by plain `rustc -D warnings -O`
//!   (edition 2015, rustc's default) and checked by `clippy-driver
//!   --edition 2021 -D warnings`, run, and
//!   its CSV compared with `bgc sim`'s: same header, same rows, every value
//!   within 1e-9 relative;
//! - parameters: a program that changes `Params` fields (a plain one, a
//!   derived one overridden) prints the CSV of `bgc sim --set` for the same
//!   values (also for the composed relief valve, whose fields and `--set`
//!   names are instance paths: `poppet_yo`, `poppet.yo`).
//!
//! Compilers run with the package root as working directory so that rustup
//! picks the toolchain of `rust-toolchain.toml`.

use bgc::sim::csv::read_csv;
use libtest_mimic::{Arguments, Failed, Trial};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A scratch directory for one trial.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bgc-codegen-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// Runs `bgc` in the package root; gives stdout, or the failure.
fn bgc(args: &[&str]) -> Result<String, Failed> {
    let output = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(args)
        .arg("--color")
        .arg("never")
        .current_dir(root())
        .output()
        .map_err(|e| format!("cannot run bgc: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "bgc {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&output.stderr)
        )
        .into());
    }
    String::from_utf8(output.stdout).map_err(|e| format!("bgc output is not UTF-8: {e}").into())
}

/// Runs a compiler in the package root (the pinned toolchain).
fn compile(tool: &str, args: &[&str]) -> Result<(), Failed> {
    let output = Command::new(tool)
        .args(args)
        .current_dir(root())
        .output()
        .map_err(|e| format!("cannot run {tool}: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "{tool} {} failed:\n{}",
            args.join(" "),
            String::from_utf8_lossy(&output.stderr)
        )
        .into());
    }
    Ok(())
}

/// Compiles `source` as a program with plain rustc (edition 2015, its
/// default) and checks it with clippy under edition 2021 (clippy-driver
/// also gives rustc's own warnings for that edition).
fn build_program(dir: &Path, source: &Path) -> Result<PathBuf, Failed> {
    let exe = dir.join("program");
    let (src, out) = (source.to_string_lossy(), exe.to_string_lossy());
    compile("rustc", &["-D", "warnings", "-O", &src, "-o", &out])?;
    let meta = dir.join("clippy");
    compile(
        "clippy-driver",
        &[
            "--edition",
            "2021",
            "-D",
            "warnings",
            "--emit=metadata",
            &src,
            "-o",
            &meta.to_string_lossy(),
        ],
    )?;
    Ok(exe)
}

/// Runs a compiled program; gives its stdout.
fn run(exe: &Path) -> Result<String, Failed> {
    let output = Command::new(exe)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    if !output.status.success() {
        return Err(format!(
            "{} failed: {}",
            exe.display(),
            String::from_utf8_lossy(&output.stderr)
        )
        .into());
    }
    String::from_utf8(output.stdout).map_err(|e| format!("output is not UTF-8: {e}").into())
}

/// The two CSVs have the same header and rows, every value within 1e-9
/// relative. Gives how many values are bit-for-bit equal and how many there are.
fn compare_csv(emitted: &str, interpreted: &str) -> Result<(usize, usize), Failed> {
    let (h1, rows1) = read_csv(emitted).map_err(|e| format!("emitted CSV: {e}"))?;
    let (h2, rows2) = read_csv(interpreted).map_err(|e| format!("bgc sim CSV: {e}"))?;
    if h1 != h2 {
        return Err(format!("headers differ: {h1:?} vs {h2:?}").into());
    }
    if rows1.len() != rows2.len() {
        return Err(format!("{} rows vs {} from bgc sim", rows1.len(), rows2.len()).into());
    }
    let (mut same, mut total) = (0, 0);
    for (r, (a, b)) in rows1.iter().zip(&rows2).enumerate() {
        for (c, (x, y)) in a.iter().zip(b).enumerate() {
            total += 1;
            if x.to_bits() == y.to_bits() {
                same += 1;
            } else if (x - y).abs() > 1e-9 * x.abs().max(y.abs()) {
                return Err(format!(
                    "row {r} ({}), column {}: {x:e} emitted vs {y:e} by bgc sim",
                    a[0], h1[c]
                )
                .into());
            }
        }
    }
    Ok((same, total))
}

/// Every model the compiled test runs: `models/` and `tests/codegen/models/`.
fn models() -> Vec<String> {
    let mut out = Vec::new();
    for dir in ["models", "tests/codegen/models"] {
        let Ok(entries) = std::fs::read_dir(root().join(dir)) else {
            continue;
        };
        let mut names: Vec<String> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".bg"))
            .collect();
        names.sort();
        out.extend(names.into_iter().map(|n| format!("{dir}/{n}")));
    }
    out
}

/// Emits `model` with `--main`, compiles, runs it and compares with `bgc sim`.
fn compiled_matches_sim(model: &str) -> Result<(), Failed> {
    let name = Path::new(model)
        .file_stem()
        .map_or("model".into(), |s| s.to_string_lossy().into_owned());
    let dir = scratch(&name);
    let source = dir.join(format!("{name}.rs"));
    let code = bgc(&["emit-rust", model, "--main"])?;
    std::fs::write(&source, code).map_err(|e| format!("cannot write: {e}"))?;
    let exe = build_program(&dir, &source)?;
    let emitted = run(&exe)?;
    let interpreted = bgc(&["sim", model, "--no-progress"])?;
    compare_csv(&emitted, &interpreted)?;
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// An emitted program whose run fails keeps the rows before, as `bgc sim`
/// does, exits with 1, and names the last state and the command that names
/// the law; with its stderr closed it exits with 1 all the same.
fn failure_names_the_state() -> Result<(), Failed> {
    let model = "tests/codegen/failing/pole.bg";
    let dir = scratch("pole");
    let source = dir.join("pole.rs");
    let code = bgc(&["emit-rust", model, "--main"])?;
    std::fs::write(&source, code).map_err(|e| format!("cannot write: {e}"))?;
    let exe = build_program(&dir, &source)?;
    let output = Command::new(&exe)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    let stderr = String::from_utf8_lossy(&output.stderr);
    if output.status.code() != Some(1) {
        return Err(format!("exit {:?}, stderr: {stderr}", output.status).into());
    }
    let sim = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(["sim", model, "--no-progress"])
        .current_dir(root())
        .output()
        .map_err(|e| format!("cannot run bgc: {e}"))?;
    let kept = String::from_utf8_lossy(&output.stdout);
    if kept != String::from_utf8_lossy(&sim.stdout) || kept.lines().count() != 4 {
        return Err(format!("rows kept: {kept}").into());
    }
    let state = stderr
        .lines()
        .find(|l| l.trim_start().starts_with("the state at t = 0.53"))
        .ok_or_else(|| format!("no state in: {stderr}"))?;
    if !state.contains("mass.p = -7.5") || !state.contains("spring.q = 0.5") {
        return Err(format!("the state: {state}").into());
    }
    if !stderr.contains(&format!("`bgc sim {model}` names the law")) {
        return Err(format!("no hint in: {stderr}").into());
    }
    // A closed stderr changes nothing but what is said: the same exit.
    let (reader, writer) = std::io::pipe().map_err(|e| format!("no pipe: {e}"))?;
    drop(reader);
    let closed = Command::new(&exe)
        .stderr(writer)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    if closed.status.code() != Some(1) || closed.stdout != output.stdout {
        return Err(format!("with stderr closed: exit {:?}", closed.status).into());
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// An emitted program whose DOPRI5 run (chosen in the model's `sim` block)
/// turns out stiff warns as `bgc sim` does (`W0017`: the time and the
/// state), prints the same CSV and exits with 0; a model that is not stiff
/// says nothing.
fn stiffness_warns_as_sim_does() -> Result<(), Failed> {
    let model = "tests/ui/sim/stiff_explicit.bg";
    let dir = scratch("stiff");
    let source = dir.join("stiff.rs");
    std::fs::write(&source, bgc(&["emit-rust", model, "--main"])?)
        .map_err(|e| format!("cannot write: {e}"))?;
    let exe = build_program(&dir, &source)?;
    let output = Command::new(&exe)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    let stderr = String::from_utf8_lossy(&output.stderr);
    let sim = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(["sim", model, "--no-progress", "--color", "never"])
        .current_dir(root())
        .output()
        .map_err(|e| format!("cannot run bgc: {e}"))?;
    let sim_stderr = String::from_utf8_lossy(&sim.stderr);
    if !output.status.success() || output.stdout != sim.stdout {
        return Err(format!("exit {:?}, stderr: {stderr}", output.status).into());
    }
    // bgc gives the time to 10 significant digits, the program in full.
    let time = |text: &str| -> Option<f64> {
        let rest = text.split("from t = ").nth(1)?;
        rest.split(' ').next()?.parse().ok()
    };
    let (emitted, interpreted) = (time(&stderr), time(&sim_stderr));
    let close = match (emitted, interpreted) {
        (Some(a), Some(b)) => (a - b).abs() <= 1e-9 * b.abs(),
        _ => false,
    };
    if !stderr.starts_with("warning[W0017]: the model is stiff for `solver = dopri5`")
        || !close
        || !stderr.contains("the state `line.q`")
        || !sim_stderr.contains("`line.q`")
    {
        return Err(format!("emitted: {stderr}\nbgc sim: {sim_stderr}").into());
    }
    let quiet = run_stderr(&dir, "models/rlc_series.bg")?;
    if !quiet.is_empty() {
        return Err(format!("a model that is not stiff: {quiet}").into());
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// Emits `model` with `--main` into `dir`, builds and runs it; gives its stderr.
fn run_stderr(dir: &Path, model: &str) -> Result<String, Failed> {
    let source = dir.join("quiet.rs");
    std::fs::write(&source, bgc(&["emit-rust", model, "--main"])?)
        .map_err(|e| format!("cannot write: {e}"))?;
    let exe = build_program(dir, &source)?;
    let output = Command::new(&exe)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    Ok(String::from_utf8_lossy(&output.stderr).into_owned())
}

/// The line that replaces the pasted runtime in the golden file.
const RUNTIME_MARK: &str = "// bgc's runtime (src/runtime/), verbatim";

/// Compares `text` with a golden file, or rewrites it under `BLESS=1`.
fn golden(text: &str, path: &Path) -> Result<(), Failed> {
    if std::env::var_os("BLESS").is_some() {
        std::fs::write(path, text).map_err(|e| format!("cannot bless: {e}"))?;
        return Ok(());
    }
    let expected = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e} (BLESS=1 writes it)", path.display()))?;
    if expected != text {
        let line = expected
            .lines()
            .zip(text.lines())
            .position(|(a, b)| a != b)
            .map_or(expected.lines().count().min(text.lines().count()), |i| i);
        return Err(format!(
            "{} differs from the emitted code from line {} on (BLESS=1 rewrites it; review with git diff):\nexpected: {:?}\nemitted:  {:?}",
            path.display(),
            line + 1,
            expected.lines().nth(line).unwrap_or(""),
            text.lines().nth(line).unwrap_or("")
        )
        .into());
    }
    Ok(())
}

fn golden_rlc() -> Result<(), Failed> {
    let code = bgc(&["emit-rust", "models/rlc_series.bg", "--main"])?;
    let cut = code
        .find(RUNTIME_MARK)
        .ok_or("the emitted file has no runtime modules")?;
    let text = format!(
        "{}{RUNTIME_MARK}\n// (the runtime module `runtime` follows here in the emitted file)\n",
        &code[..cut]
    );
    golden(&text, &root().join("tests/codegen/rlc_series.rs.golden"))
}

/// The `.rs` files under `dir`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn runtime_is_verbatim() -> Result<(), Failed> {
    let code = bgc(&["emit-rust", "models/rlc_series.bg"])?;
    let mut files = Vec::new();
    rust_files(&root().join("src/runtime"), &mut files);
    if files.len() < 15 {
        return Err(format!("src/runtime has too few files: {files:?}").into());
    }
    for file in &files {
        let text = std::fs::read_to_string(file).map_err(|e| format!("{file:?}: {e}"))?;
        // A `mod.rs` is pasted with its `pub mod name;` lines inlined.
        let pasted = file.file_name().is_some_and(|n| n != "mod.rs");
        if pasted && !code.contains(&text) {
            return Err(format!("the emitted file does not hold {file:?} verbatim").into());
        }
    }
    // No `pub mod name;` of a `mod.rs` is left: every one is inlined.
    if code
        .lines()
        .any(|l| l.starts_with("pub mod ") && l.ends_with(';'))
    {
        return Err("a module declaration of the solver was not inlined".into());
    }
    let no_solver = bgc(&["emit-rust", "models/rlc_series.bg", "--no-solver"])?;
    if no_solver.contains("pub mod solver") || no_solver.contains("solver::") {
        return Err("--no-solver still refers to the solver".into());
    }
    Ok(())
}

fn deterministic() -> Result<(), Failed> {
    let a = bgc(&["emit-rust", "models/relief_valve.bg", "--main"])?;
    let b = bgc(&["emit-rust", "models/relief_valve.bg", "--main"])?;
    if a != b {
        return Err("two runs emitted different files".into());
    }
    let header = "// @generated by bgc ";
    if !a.starts_with(&format!(
        "{header}{} from models/relief_valve.bg; do not edit.\n",
        env!("CARGO_PKG_VERSION")
    )) {
        return Err(format!("bad header: {:?}", a.lines().next()).into());
    }
    Ok(())
}

fn example_file_is_current() -> Result<(), Failed> {
    let code = bgc(&["emit-rust", "models/relief_valve.bg"])?;
    golden(&code, &root().join("examples/generated/relief_valve.rs"))
}

/// Without the solver (and without `main`), the file is a library that
/// compiles without warnings.
fn library_compiles(model: &str, flag: Option<&str>) -> Result<(), Failed> {
    let dir = scratch(&format!(
        "lib-{}",
        flag.unwrap_or("solver").trim_start_matches('-')
    ));
    let source = dir.join("model.rs");
    let mut args = vec!["emit-rust", model];
    args.extend(flag);
    std::fs::write(&source, bgc(&args)?).map_err(|e| format!("cannot write: {e}"))?;
    let src = source.to_string_lossy().into_owned();
    // Plain rustc (edition 2015), then clippy under edition 2021.
    for (tool, edition) in [("rustc", None), ("clippy-driver", Some("2021"))] {
        let out = dir.join(format!("lib{tool}.rlib"));
        let mut args = Vec::new();
        if let Some(edition) = edition {
            args.extend(["--edition", edition]);
        }
        let out = out.to_string_lossy();
        args.extend([
            "-D",
            "warnings",
            "--crate-type",
            "lib",
            "--emit=metadata",
            &src,
            "-o",
            &out,
        ]);
        compile(tool, &args)?;
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// A program that sets parameters (`assignments`: struct fields) and
/// prints the CSV of the run.
fn driver(assignments: &str) -> String {
    format!(
        r#"
fn main() {{
    use std::fmt::Write as _;
    let params = Params {{ {assignments}, ..Params::default() }};
    let mut model = Model::new(params).expect("parameters");
    let settings = Settings::new(model.values());
    let mut csv = String::from(CSV_HEADER);
    simulate(&mut model, &settings, &mut |t, values| {{
        let _ = write!(csv, "{{t:.10e}}");
        for v in values {{
            let _ = write!(csv, ",{{v:.10e}}");
        }}
        csv.push('\n');
        true
    }})
    .expect("the run");
    print!("{{csv}}");
}}
"#
    )
}

/// Emits `model`, appends a driver with `assignments`, and compares its CSV
/// with `bgc sim` given `set`.
fn params_match_set(model: &str, assignments: &str, set: &[&str]) -> Result<(), Failed> {
    let dir = scratch(&format!(
        "params-{}",
        Path::new(model)
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
    ));
    let source = dir.join("driver.rs");
    let code = bgc(&["emit-rust", model])? + &driver(assignments);
    std::fs::write(&source, code).map_err(|e| format!("cannot write: {e}"))?;
    let exe = build_program(&dir, &source)?;
    let emitted = run(&exe)?;
    let mut args = vec!["sim", model, "--no-progress"];
    for s in set {
        args.push("--set");
        args.push(s);
    }
    let interpreted = bgc(&args)?;
    let defaults = bgc(&["sim", model, "--no-progress"])?;
    if interpreted == defaults {
        return Err("--set did not change the run: the test would prove nothing".into());
    }
    compare_csv(&emitted, &interpreted)?;
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

fn main() {
    let args = Arguments::from_args();
    let mut trials = vec![
        Trial::test("golden_rlc_series", golden_rlc),
        Trial::test("runtime_is_verbatim", runtime_is_verbatim),
        Trial::test("deterministic", deterministic),
        Trial::test("example_file_is_current", example_file_is_current),
        Trial::test("failure_names_the_state", failure_names_the_state),
        Trial::test("stiffness_warns_as_sim_does", stiffness_warns_as_sim_does),
        Trial::test("library_with_solver", || {
            library_compiles("tests/codegen/models/nonlinear_loop.bg", None)
        }),
        Trial::test("library_without_solver", || {
            library_compiles(
                "tests/codegen/models/nonlinear_loop.bg",
                Some("--no-solver"),
            )
        }),
        // `type` and `k_sw` feed derived parameters and the settings (t_end
        // and dt depend on tau = 1/(type*self)); `tau` overridden.
        Trial::test("params_functions", || {
            params_match_set(
                "tests/codegen/models/functions.bg",
                "r#type: 2.5, k_sw: Some(0.75)",
                &["type=2.5", "k_sw=0.75"],
            )
        }),
        Trial::test("params_relief_valve", || {
            // `Params` holds SI values; `--set` takes the model's unit (mm).
            params_match_set("models/relief_valve.bg", "yo: 2.0e-3", &["yo=2.0"])
        }),
        // A composed model: the fields and `--set` use the instance paths (and
        // the unit of the part's parameter, mm).
        Trial::test("params_relief_valve_composed", || {
            params_match_set(
                "models/relief_valve_composed.bg",
                "poppet_yo: 2.0e-3",
                &["poppet.yo=2.0"],
            )
        }),
    ];
    for model in models() {
        let name = format!("sim::{}", model.trim_end_matches(".bg"));
        trials.push(Trial::test(name, move || compiled_matches_sim(&model)));
    }
    libtest_mimic::run(&args, trials).exit();
}
