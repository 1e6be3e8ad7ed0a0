//! Rules of the layout that the compiler does not check.
//!
//! `runtime_is_std_only`: every file of `src/runtime/` (the ground floor,
//! pasted verbatim into emitted code) uses only `std` and `self::`/`super::`
//! paths: no `crate::` path, no external crate, no `unsafe`, no test module,
//! and opens with `//!`.
//!
//! `modules_form_no_cycle`: the top-level modules of `src/`, with an arrow
//! from each to every module its code names by a `crate::` path, form no
//! cycle, so that the layout reads from the ground floor (`diagnostics`,
//! `runtime`, which use no other module; `stack`, `units` and `raster`
//! use only them) up to `cli`.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("the folder is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The crates a `use` or path may start with in the runtime.
const ALLOWED_ROOTS: &[&str] = &["std", "core", "self", "super"];

#[test]
fn runtime_is_std_only() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/runtime");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    assert!(files.len() >= 3, "src/runtime has its files: {files:?}");
    let mut problems = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("a runtime file is readable");
        let name = file.strip_prefix(&root).unwrap_or(file).display();
        if !text.starts_with("//!") {
            problems.push(format!("{name}: does not open with //!"));
        }
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("").trim();
            let mut bad = Vec::new();
            if code.contains("crate::") {
                bad.push("a crate:: path");
            }
            if code.contains("unsafe") {
                bad.push("unsafe");
            }
            if code.contains("#[cfg(test)]") || code.contains("#[test]") {
                bad.push("a test");
            }
            if code.starts_with("extern crate") {
                bad.push("an external crate");
            }
            if let Some(path) = code
                .strip_prefix("pub use ")
                .or_else(|| code.strip_prefix("use "))
            {
                let first = path.split("::").next().unwrap_or("").trim();
                if !ALLOWED_ROOTS.contains(&first) {
                    bad.push("a use of a crate other than std");
                }
            }
            for what in bad {
                problems.push(format!("{name}:{}: {what}: {line}", i + 1));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The code of a line: what comes before a `//` comment.
fn code(line: &str) -> &str {
    line.split("//").next().unwrap_or("")
}

/// The top-level module a file of `src/` belongs to (`src/sim/plan.rs` and
/// `src/sim.rs` both to `sim`), or `None` for the crate root.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let first = file.strip_prefix(src).ok()?.components().next()?;
    let name = first
        .as_os_str()
        .to_str()?
        .trim_end_matches(".rs")
        .to_string();
    (name != "lib" && name != "main").then_some(name)
}

#[test]
fn modules_form_no_cycle() {
    use std::collections::{BTreeMap, BTreeSet};
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let modules: BTreeSet<String> = files.iter().filter_map(|f| module_of(&src, f)).collect();
    assert!(modules.len() >= 10, "src has its modules: {modules:?}");
    let mut arrows: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &files {
        let Some(from) = module_of(&src, file) else {
            continue;
        };
        let text = std::fs::read_to_string(file).expect("a source file is readable");
        for line in text.lines() {
            for (at, _) in code(line).match_indices("crate::") {
                let rest = &code(line)[at + "crate::".len()..];
                let to: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if to != from && modules.contains(&to) {
                    arrows.entry(from.clone()).or_default().insert(to);
                }
            }
        }
    }
    // Depth-first search; a module met again while it is on the path closes a cycle.
    fn visit(
        m: &str,
        arrows: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == m) {
            let mut cycle = path[at..].to_vec();
            cycle.push(m.to_string());
            return Some(cycle);
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.to_string());
        for next in arrows.get(m).into_iter().flatten() {
            if let Some(cycle) = visit(next, arrows, path, done) {
                return Some(cycle);
            }
        }
        path.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for m in &modules {
        let cycle = visit(m, &arrows, &mut Vec::new(), &mut done);
        assert!(
            cycle.is_none(),
            "an import cycle: {}",
            cycle.unwrap_or_default().join(" -> ")
        );
    }
    // The ground floor uses nothing; the small helpers only the ground floor.
    let ground = ["diagnostics", "runtime"];
    for (m, allowed) in [
        ("diagnostics", &[][..]),
        ("runtime", &[]),
        ("stack", &ground),
        ("units", &ground),
        ("raster", &ground),
    ] {
        let used = arrows.get(m).into_iter().flatten();
        let above: Vec<&String> = used.filter(|to| !allowed.contains(&to.as_str())).collect();
        assert!(above.is_empty(), "{m} uses {above:?}, above it");
    }
    // The two back ends are peers: both read `Equations` and the runtime,
    // neither the other (the CSV format both write is `runtime::csv`).
    for (m, peer) in [("sim", "codegen"), ("codegen", "sim")] {
        let uses = arrows.get(m).is_some_and(|to| to.contains(peer));
        assert!(!uses, "{m} uses {peer}, its peer back end");
    }
}

/// `line` without its comment and with the contents of its string literals
/// taken out (`"..."` becomes `""`), so that emitted code in strings and
/// words in docs do not count.
fn code_outside_strings(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars().peekable();
    let mut in_string = false;
    while let Some(c) = chars.next() {
        match (in_string, c) {
            (false, '/') if chars.peek() == Some(&'/') => break,
            (false, '\'') => {
                // A char literal such as '"' or '\\'; a lifetime is left as is.
                let rest: String = chars.clone().take(3).collect();
                if rest.starts_with("\"'") || rest.starts_with("\\\"'") {
                    chars.nth(rest.find('\'').unwrap_or(0));
                }
                out.push(c);
            }
            (false, '"') => {
                in_string = true;
                out.push(c);
            }
            (true, '\\') => {
                chars.next();
            }
            (true, '"') => {
                in_string = false;
                out.push(c);
            }
            (true, _) => {}
            (false, _) => out.push(c),
        }
    }
    out
}

/// Whether `code` names `word`: not as the tail of a longer name
/// (`SimpleFile::` does not name `File::`).
fn names(code: &str, word: &str) -> bool {
    code.match_indices(word).any(|(at, _)| {
        !code[..at]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

/// The library does no command-line work: no clap, no exit, no printing
/// (`src/cli/` is the binary's, `mod cli` in `src/main.rs`), and only
/// `src/files/` touches the file system (it reads; the binary writes).
#[test]
fn the_library_prints_nothing_and_only_files_reads() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).expect("lib.rs");
    assert!(
        !lib.lines().any(|l| code(l).contains("mod cli")),
        "the library declares the command line"
    );
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut problems = Vec::new();
    for file in &files {
        let name = file.strip_prefix(&src).unwrap_or(file);
        if name.starts_with("cli") || name == Path::new("main.rs") {
            continue;
        }
        let reads = name.starts_with("files");
        let text = std::fs::read_to_string(file).expect("a source file is readable");
        for (i, line) in text.lines().enumerate() {
            let code = code_outside_strings(line);
            let mut words = vec![
                "clap",
                "std::process",
                "println!",
                "print!",
                "eprintln!",
                "eprint!",
                "stdout()",
                "stderr()",
            ];
            if !reads {
                words.extend(["std::fs", "fs::", "File::"]);
            }
            for word in words.iter().filter(|w| names(&code, w)) {
                problems.push(format!("{}:{}: {word}: {line}", name.display(), i + 1));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
