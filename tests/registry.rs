//! The code registry is complete: every code in `bgc::diagnostics::codes::ALL`
//! has a documentation page with a failing example, a ui test whose expected
//! output shows it, and a use in `src/` outside the registry itself.

use bgc::diagnostics::codes::{self, CodeInfo};
use std::path::{Path, PathBuf};

/// Codes of a stage that does not exist yet: no ui test can show them and
/// `src/` may not use them yet. Keep this minimal: a code leaves the list as
/// soon as a ui test shows it (the ui check below says so).
const NOT_SHOWN_BY_UI_TESTS: &[(&str, &str)] = &[];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files_with_extension(dir: &Path, extension: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            files_with_extension(&path, extension, out);
        } else if path.extension().is_some_and(|e| e == extension) {
            out.push(path);
        }
    }
}

fn read_all(dir: &str, extension: &str) -> Vec<(PathBuf, String)> {
    let mut paths = Vec::new();
    files_with_extension(&root().join(dir), extension, &mut paths);
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            (p, text)
        })
        .collect()
}

/// The name of the constant that holds a code, read from the registry's source.
fn constant_name(source: &str, code: &str) -> Option<String> {
    source.lines().find_map(|line| {
        let (name, rest) = line.trim().split_once('=')?;
        rest.trim_start()
            .starts_with(&format!("\"{code}\""))
            .then(|| name.trim().to_string())
    })
}

#[test]
fn codes_are_unique_and_sorted() {
    let texts: Vec<&str> = codes::ALL.iter().map(|info| info.code.as_str()).collect();
    let mut sorted = texts.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(texts, sorted, "codes must be unique and listed in order");
}

#[test]
fn every_code_has_a_page_with_an_example() {
    let mut problems = Vec::new();
    for CodeInfo { code, page, .. } in codes::ALL {
        let path = root().join(format!("docs/errors/{code}.md"));
        if !path.exists() {
            problems.push(format!("{code}: docs/errors/{code}.md is missing"));
            continue;
        }
        if !page.starts_with(&format!("# {code}: ")) {
            problems.push(format!(
                "{code}: the page must start with `# {code}: <summary>`"
            ));
        }
        if !page.contains("```bg\n") {
            problems.push(format!("{code}: the page has no ```bg example"));
        }
        if page.contains("(page being written)") {
            problems.push(format!("{code}: the page is still a placeholder"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_index_lists_every_code() {
    let index = std::fs::read_to_string(root().join("docs/errors/README.md"))
        .expect("docs/errors/README.md exists");
    let missing: Vec<&str> = codes::ALL
        .iter()
        .map(|info| info.code.as_str())
        .filter(|code| !index.contains(&format!("[{code}]({code}.md)")))
        .collect();
    assert!(
        missing.is_empty(),
        "not in docs/errors/README.md: {missing:?}"
    );
}

#[test]
fn every_code_is_shown_by_a_ui_test() {
    let outputs = read_all("tests/ui", "stderr");
    let mut problems = Vec::new();
    for info in codes::ALL {
        let code = info.code.as_str();
        let tag = format!("[{code}]");
        let shown = outputs.iter().any(|(_, text)| text.contains(&tag));
        let allowed = NOT_SHOWN_BY_UI_TESTS.iter().any(|(c, _)| *c == code);
        match (shown, allowed) {
            (false, false) => problems.push(format!("{code}: no .stderr under tests/ui shows it")),
            (true, true) => problems.push(format!(
                "{code}: a ui test shows it now; remove it from NOT_SHOWN_BY_UI_TESTS"
            )),
            _ => {}
        }
    }
    for (code, _) in NOT_SHOWN_BY_UI_TESTS {
        if codes::lookup(code).is_none() {
            problems.push(format!("{code}: in NOT_SHOWN_BY_UI_TESTS but not a code"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn every_code_is_used_in_the_source() {
    let registry = std::fs::read_to_string(root().join("src/diagnostics/codes.rs"))
        .expect("the registry source exists");
    let sources: Vec<(PathBuf, String)> = read_all("src", "rs")
        .into_iter()
        .filter(|(path, _)| !path.ends_with("diagnostics/codes.rs"))
        .collect();
    let mut problems = Vec::new();
    for info in codes::ALL {
        let code = info.code.as_str();
        if NOT_SHOWN_BY_UI_TESTS.iter().any(|(c, _)| *c == code) {
            continue;
        }
        let Some(name) = constant_name(&registry, code) else {
            problems.push(format!("{code}: no constant found in codes.rs"));
            continue;
        };
        let used = sources.iter().any(|(_, text)| {
            text.match_indices(&name).any(|(at, _)| {
                // A whole identifier: `codes::SYNTAX`, not `codes::SYNTAX_ERROR`.
                let before = text[..at].chars().next_back();
                let after = text[at + name.len()..].chars().next();
                let ident = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
                !ident(before) && !ident(after)
            })
        });
        if !used {
            problems.push(format!("{code}: `{name}` is not used under src/"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
