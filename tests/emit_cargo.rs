//! Emitted Rust in a cargo project as `cargo new` makes it today (edition
//! 2024, no dependencies): the relief valve emitted as a program
//! (`src/main.rs`, with `--main`) and as a library (`src/lib.rs`) passes
//! `cargo clippy --all-targets -- -D warnings`, offline. One model keeps
//! the cost small; `tests/codegen.rs` compiles and runs every model under
//! edition 2021.
//!
//! The project lives under cargo's target directory, so that the
//! toolchain pinned by `rust-toolchain.toml` (with its clippy) is the one
//! used, and declares its own workspace.

use std::process::Command;

fn bgc(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("bgc runs");
    assert!(
        out.status.success(),
        "bgc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn emitted_rust_passes_clippy_in_an_edition_2024_cargo_project() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("emitted-2024");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("src")).expect("project dir");
    std::fs::write(
        dir.join("Cargo.toml"),
        "[package]\nname = \"emitted\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n[dependencies]\n\n[workspace]\n",
    )
    .expect("Cargo.toml");
    let (main, lib) = (dir.join("src/main.rs"), dir.join("src/lib.rs"));
    let model = "models/relief_valve.bg";
    bgc(&["emit-rust", model, "--main", "-o", main.to_str().unwrap()]);
    bgc(&["emit-rust", model, "-o", lib.to_str().unwrap()]);
    let cargo = option_env!("CARGO").unwrap_or("cargo");
    let out = Command::new(cargo)
        .args(["clippy", "--offline", "--all-targets", "--quiet", "--", "-D", "warnings"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("RUSTFLAGS")
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo clippy on the emitted relief valve:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
