//! The documentation says only what is true of this version: every `bgc`
//! command line it shows names a command and options that exist, every
//! diagnostic code it names is in the registry, the table of
//! `docs/errors/README.md` is the registry's, and no page says that
//! something is missing, coming or not produced in words that go stale
//! ("not produced yet", "being added", ...) about a command, option or
//! code that exists. Pages are `README.md` and every `.md` under `docs/`.

use clap::{CommandFactory, Parser};

// The command line is the binary's alone (src/main.rs): this test compiles
// its module once more, to ask its clap parser about every line of the
// docs without running a command (see ARCHITECTURE.md's Decisions).
#[allow(dead_code)]
#[path = "../src/cli/mod.rs"]
mod cli;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn pages() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut dirs = vec![root.join("docs")];
    while let Some(dir) = dirs.pop() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
            .expect("docs dir")
            .map(|e| e.expect("entry").path())
            .collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "md") {
                files.push(path);
            }
        }
    }
    files
        .into_iter()
        .map(|path| {
            let name = path
                .strip_prefix(root)
                .unwrap_or(&path)
                .display()
                .to_string();
            (name, std::fs::read_to_string(&path).expect("a page"))
        })
        .collect()
}

/// The command lines of a page: each line of a code block that starts with
/// `bgc ` or `$ bgc `, and each inline code span that starts with `bgc `
/// (a span may run over a line break within its paragraph).
fn command_lines(page: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut in_block = false;
    let mut paragraph = String::new();
    let flush = |paragraph: &mut String, lines: &mut Vec<String>| {
        for (i, span) in paragraph.split('`').enumerate() {
            if i % 2 == 1 && span.starts_with("bgc ") {
                lines.push(span.to_string());
            }
        }
        paragraph.clear();
    };
    for line in page.lines() {
        if line.trim_start().starts_with("```") {
            flush(&mut paragraph, &mut lines);
            in_block = !in_block;
            continue;
        }
        if in_block {
            let l = line.trim_start().trim_start_matches("$ ");
            if l.starts_with("bgc ") {
                lines.push(l.to_string());
            }
        } else if line.trim().is_empty() {
            flush(&mut paragraph, &mut lines);
        } else {
            paragraph.push_str(line.trim());
            paragraph.push(' ');
        }
    }
    flush(&mut paragraph, &mut lines);
    lines
}

/// The long and short options of a command, with the global ones.
fn options(command: &clap::Command) -> BTreeSet<String> {
    let mut set: BTreeSet<String> = ["--help", "-h", "--version", "-V", "--color"]
        .map(String::from)
        .into();
    for arg in command.get_arguments() {
        if let Some(long) = arg.get_long() {
            set.insert(format!("--{long}"));
        }
        if let Some(short) = arg.get_short() {
            set.insert(format!("-{short}"));
        }
    }
    set
}

#[test]
fn every_command_line_in_the_docs_exists() {
    let mut cli = cli::Cli::command();
    cli.build();
    let mut checked = 0;
    for (name, page) in pages() {
        for line in command_lines(&page) {
            // What follows a pipe, a redirection or a comment is the shell's.
            let line = line
                .split(['|', '>', '#', '&', ';'])
                .next()
                .unwrap_or_default();
            let mut words = line.split_whitespace().skip(1);
            let Some(sub) = words.next() else { continue };
            // `bgc --help`, `bgc CODE`-style placeholders in capitals.
            if sub.starts_with('-') || sub.chars().all(|c| !c.is_ascii_lowercase()) {
                continue;
            }
            let command = cli.find_subcommand(sub).unwrap_or_else(|| {
                panic!("{name}: `{line}` names `bgc {sub}`, which does not exist")
            });
            let known = options(command);
            for word in words {
                let flag = word.split('=').next().unwrap_or(word);
                let flag = flag.trim_end_matches([',', '.', ')', ':']);
                if flag.starts_with('-') && flag.len() > 1 && !flag.starts_with("-1") {
                    let is_number = flag[1..].chars().next().is_some_and(|c| c.is_ascii_digit());
                    assert!(
                        is_number || known.contains(flag),
                        "{name}: `{line}` uses `{flag}`, which `bgc {sub}` does not have"
                    );
                }
            }
            // A line without placeholders (`NAME=VALUE`, `[--latex]`,
            // `...`) is a command a user can type: clap accepts it whole,
            // values included (`--param yo=0..0.005/5`).
            let placeholder = |w: &str| {
                w.contains(['[', ']'])
                    || w.contains("...")
                    || w.chars().any(|c| c.is_ascii_uppercase()) && !w.contains(['/', '.'])
            };
            // (`bgc sim` or `bgc check --dump` name a command or a flag.)
            let typed = line
                .split_whitespace()
                .any(|w| w.ends_with(".bg") || !codes_in(w).is_empty())
                || sub == "man"
                || (sub == "completions" && line.split_whitespace().count() > 2);
            if typed && !line.split_whitespace().any(placeholder) {
                if let Err(error) = cli::Cli::try_parse_from(line.split_whitespace()) {
                    let display = matches!(
                        error.kind(),
                        clap::error::ErrorKind::DisplayHelp
                            | clap::error::ErrorKind::DisplayVersion
                    );
                    assert!(display, "{name}: `{line}` is refused:\n{error}");
                }
            }
            checked += 1;
        }
    }
    assert!(checked > 50, "only {checked} command lines found");
}

/// `E0042` and `W0005` as written in the docs (not `E00NN` or ranges).
fn codes_in(text: &str) -> Vec<String> {
    let bytes = text.as_bytes();
    let mut codes = Vec::new();
    for i in 0..bytes.len().saturating_sub(4) {
        let starts = (bytes[i] == b'E' || bytes[i] == b'W')
            && (i == 0 || !bytes[i - 1].is_ascii_alphanumeric())
            && bytes[i + 1..i + 5].iter().all(u8::is_ascii_digit)
            && bytes.get(i + 5).is_none_or(|b| !b.is_ascii_alphanumeric());
        if starts {
            codes.push(text[i..i + 5].to_string());
        }
    }
    codes
}

#[test]
fn every_code_the_docs_name_is_in_the_registry() {
    let known: BTreeSet<&str> = bgc::diagnostics::codes::ALL
        .iter()
        .map(|c| c.code.as_str())
        .collect();
    for (name, page) in pages() {
        for code in codes_in(&page) {
            assert!(
                known.contains(code.as_str()),
                "{name} names {code}, which is not a diagnostic code"
            );
        }
    }
}

#[test]
fn the_table_of_codes_is_the_registry() {
    let page = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/errors/README.md"
    ))
    .expect("the table");
    let rows: Vec<Vec<String>> = page
        .lines()
        .filter(|l| l.starts_with("| [") || l.starts_with("|["))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect();
    let all = bgc::diagnostics::codes::ALL;
    assert_eq!(rows.len(), all.len(), "one row per code");
    for (row, info) in rows.iter().zip(all) {
        let code = info.code.as_str();
        let severity = if code.starts_with('E') {
            "error"
        } else {
            "warning"
        };
        assert_eq!(row[0], format!("[{code}]({code}.md)"), "{row:?}");
        assert_eq!(row[1], severity, "{code}");
        assert_eq!(
            row[2], info.summary,
            "{code}: the summary is the registry's"
        );
        // Every code is produced (tests/registry.rs finds its use in src/).
        assert!(
            row.len() == 3,
            "{code}: the table has no status column: {row:?}"
        );
    }
}

/// Words that announce what a version lacks; true the day they are written,
/// false the day the feature lands.
const STALE: &[&str] = &[
    "not produced yet",
    "being added",
    "will be added",
    "to be added",
    "not yet implemented",
    "not implemented yet",
    "coming soon",
    "does not yet",
    "is planned",
    "are planned",
];

#[test]
fn no_page_announces_what_is_already_there() {
    for (name, page) in pages() {
        let mut in_block = false;
        // Prose only: code blocks show real output, checked elsewhere.
        let prose: String = page
            .lines()
            .filter(|l| {
                if l.trim_start().starts_with("```") {
                    in_block = !in_block;
                    return false;
                }
                !in_block
            })
            .collect::<Vec<_>>()
            .join(" ")
            .to_lowercase();
        for phrase in STALE {
            assert!(
                !prose.contains(phrase),
                "{name} says \"{phrase}\": say what is true of this version, or nothing"
            );
        }
    }
}
