//! The runtime of emitted code, pasted verbatim from bgc's own sources: the
//! ground floor `src/runtime/` (kernels, Newton's method of loops, the
//! settings and the run, the solvers) as `pub mod runtime`, each `pub mod name;` of a `mod.rs` replaced
//! by the inline module. Emitted code therefore evaluates and integrates with
//! the very code `bgc sim` runs. The files are embedded at bgc's build time
//! with `include_str!`; they use only `std` and `self::`/`super::` paths (see
//! their module docs), so they compile as nested modules of any crate.

use super::writer::Writer;

/// The files of `src/runtime/`, by path in the tree.
const RUNTIME_FILES: &[(&str, &str)] = &[
    ("mod.rs", include_str!("../runtime/mod.rs")),
    ("csv.rs", include_str!("../runtime/csv.rs")),
    ("kernels.rs", include_str!("../runtime/kernels.rs")),
    ("lu.rs", include_str!("../runtime/lu.rs")),
    ("model.rs", include_str!("../runtime/model.rs")),
    ("newton.rs", include_str!("../runtime/newton.rs")),
    ("run.rs", include_str!("../runtime/run.rs")),
    ("settings.rs", include_str!("../runtime/settings.rs")),
    ("solver/mod.rs", include_str!("../runtime/solver/mod.rs")),
    (
        "solver/dopri5.rs",
        include_str!("../runtime/solver/dopri5.rs"),
    ),
    (
        "solver/driver/mod.rs",
        include_str!("../runtime/solver/driver/mod.rs"),
    ),
    (
        "solver/driver/crossings.rs",
        include_str!("../runtime/solver/driver/crossings.rs"),
    ),
    (
        "solver/driver/remedies.rs",
        include_str!("../runtime/solver/driver/remedies.rs"),
    ),
    (
        "solver/driver/stepping.rs",
        include_str!("../runtime/solver/driver/stepping.rs"),
    ),
    ("solver/eval.rs", include_str!("../runtime/solver/eval.rs")),
    (
        "solver/events.rs",
        include_str!("../runtime/solver/events.rs"),
    ),
    (
        "solver/linear.rs",
        include_str!("../runtime/solver/linear.rs"),
    ),
    (
        "solver/methods.rs",
        include_str!("../runtime/solver/methods.rs"),
    ),
    (
        "solver/radau5/mod.rs",
        include_str!("../runtime/solver/radau5/mod.rs"),
    ),
    (
        "solver/radau5/stages.rs",
        include_str!("../runtime/solver/radau5/stages.rs"),
    ),
    (
        "solver/recovery.rs",
        include_str!("../runtime/solver/recovery.rs"),
    ),
    (
        "solver/restart.rs",
        include_str!("../runtime/solver/restart.rs"),
    ),
    (
        "solver/rodas4.rs",
        include_str!("../runtime/solver/rodas4.rs"),
    ),
    (
        "solver/sparse.rs",
        include_str!("../runtime/solver/sparse.rs"),
    ),
    (
        "solver/tolerance.rs",
        include_str!("../runtime/solver/tolerance.rs"),
    ),
];

/// `pub mod runtime { ... }`, the `use` of its modules and `solver` at the
/// top of the file (`model::solver::Method`, as before the move); without the
/// solver (`with_solver` false) the tree leaves out `solver` and `run`, the
/// run that needs it.
pub fn emit_runtime(w: &mut Writer, with_solver: bool) {
    w.comment(
        "bgc's runtime (src/runtime/), verbatim: the kernels, Newton's method of\n\
         loops, the settings and the run over the output grid, and the solvers\n\
         (DOPRI5, Radau IIA 5 and Rodas4 with event location), the same code as\n\
         `bgc sim`. A program uses only part of it, hence the\n\
         allowances.",
    );
    w.line("#[allow(unused_imports)]");
    w.line("use self::runtime::{kernels, lu, newton};");
    if with_solver {
        w.line("pub use self::runtime::solver;");
    }
    w.line("#[allow(dead_code, unused_imports, clippy::needless_range_loop, clippy::too_many_arguments)]");
    w.line("pub mod runtime {");
    let skip: &[&str] = if with_solver { &[] } else { &["run", "solver"] };
    w.verbatim(&tree_source(RUNTIME_FILES, "", skip));
    w.line("}");
}

/// The `mod.rs` of directory `dir` in `files` (`""` for the root), with each
/// `pub mod name;` replaced by `pub mod name { <dir/name.rs or
/// dir/name/mod.rs, inlined the same way> }`; a `pub mod name;` of a name
/// in `skip` is left out.
fn tree_source(files: &[(&str, &str)], dir: &str, skip: &[&str]) -> String {
    let file = |path: &str| files.iter().find(|(p, _)| *p == path).map(|(_, t)| *t);
    let mod_rs = file(&format!("{dir}mod.rs")).expect("every directory of the tree has a mod.rs");
    let mut out = String::new();
    for line in mod_rs.lines() {
        let name = line
            .strip_prefix("pub mod ")
            .and_then(|rest| rest.strip_suffix(';'));
        if name.is_some_and(|name| skip.contains(&name)) {
            continue;
        }
        let text = name.and_then(|name| {
            let sub = format!("{dir}{name}/");
            file(&format!("{dir}{name}.rs"))
                .map(str::to_string)
                .or_else(|| file(&format!("{sub}mod.rs")).map(|_| tree_source(files, &sub, skip)))
        });
        match (name, text) {
            (Some(name), Some(text)) => {
                out.push_str(&format!("pub mod {name} {{\n"));
                out.push_str(&text);
                if !text.ends_with('\n') {
                    out.push('\n');
                }
                out.push_str("}\n");
            }
            _ => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    out
}
