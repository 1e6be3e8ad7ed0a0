//! The documentation's examples are real: every ```bg block of
//! `docs/language.md` and of the README checks clean, and every error page's
//! first ```bg block produces the page's own code.

fn bg_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```bg") => current = Some(String::new()),
            (Some(_), l) if l.starts_with("```") => blocks.push(current.take().unwrap_or_default()),
            (Some(block), _) => {
                block.push_str(line);
                block.push('\n');
            }
            _ => {}
        }
    }
    blocks
}

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).expect("file exists")
}

#[test]
fn language_reference_examples_check_clean() {
    for file in ["docs/language.md", "README.md"] {
        let blocks = bg_blocks(&read(file));
        assert!(!blocks.is_empty(), "{file} has examples");
        for (i, block) in blocks.iter().enumerate() {
            let checked = bgc::check(block);
            assert!(
                checked.diagnostics.is_empty(),
                "{file}, example {}:\n{block}\n{:#?}",
                i + 1,
                checked.diagnostics
            );
        }
    }
}

#[test]
fn every_error_page_example_shows_its_code() {
    for info in bgc::diagnostics::codes::ALL {
        let code = info.code.as_str();
        // The simulation stage's codes cannot be produced by `check`.
        if matches!(code, "E0040" | "E0041" | "E0042" | "E0043") {
            continue;
        }
        let blocks = bg_blocks(info.page);
        let first = blocks
            .first()
            .unwrap_or_else(|| panic!("{code} has an example"));
        let checked = bgc::check(first);
        assert!(
            checked.diagnostics.iter().any(|d| d.code.as_str() == code),
            "the first example of {code} gives {:?}",
            checked
                .diagnostics
                .iter()
                .map(|d| d.code.as_str())
                .collect::<Vec<_>>()
        );
    }
}
