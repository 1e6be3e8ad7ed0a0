//! `bgc draw model.bg [-o model.svg|png] [--format svg|png|dot] [--flat]`:
//! the bond graph as a textbook figure, or as DOT for Graphviz; a model
//! built from submodels as its word bond graph, or (`--flat`) its whole graph.

use super::output::{Claims, Destination};
use super::report::{print_diagnostics, summary_line};
use super::{check_model, ColorChoice};
use bgc::draw;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Output formats of `bgc draw`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A laid-out figure (bgc's own layout).
    Svg,
    /// The same figure as a PNG image.
    Png,
    /// Graphviz DOT, for laying out with Graphviz.
    Dot,
}

/// Arguments of `bgc draw`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  bgc draw models/relief_valve.bg -o valve.svg
  bgc draw models/relief_valve.bg -o valve.png
  bgc draw models/rlc_series.bg --format dot | dot -Tpdf -o rlc.pdf")]
pub struct DrawArgs {
    /// The model file.
    pub file: PathBuf,
    /// Where to write the drawing (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// The format; by default the extension of `-o` (`.svg`, `.png`, `.dot`, `.gv`), else SVG.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Draw the whole flattened graph of a model built from submodels (by
    /// default its top level is drawn, each instance as a box).
    #[arg(long)]
    pub flat: bool,
}

/// The format asked for, or named by the output's extension.
fn format_of(args: &DrawArgs) -> Result<Format, String> {
    if let Some(format) = args.format {
        return Ok(format);
    }
    let Some(path) = &args.output else {
        return Ok(Format::Svg);
    };
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        Some("dot" | "gv") => Ok(Format::Dot),
        _ => Err(format!(
            "cannot tell the format from {}: use a .svg, .png or .dot path, or --format svg|png|dot",
            path.display()
        )),
    }
}

pub(crate) fn run(args: &DrawArgs, color: ColorChoice) -> u8 {
    let format = match format_of(args) {
        Ok(format) => format,
        Err(message) => {
            eprintln!("error: {message}");
            return 2;
        }
    };
    if format == Format::Png && args.output.is_none() && std::io::stdout().is_terminal() {
        eprintln!("error: a PNG is not for the terminal: write it with -o model.png, or pipe it");
        return 2;
    }
    let mut claims = Claims::reading(&[&args.file]);
    let out = match Destination::open(&mut claims, args.output.as_deref()) {
        Ok(out) => out,
        Err(code) => return code,
    };
    let checked = match check_model(&args.file, &mut claims) {
        Ok(checked) => checked,
        Err(code) => return code,
    };
    print_diagnostics(color, &checked.sources, &checked.diagnostics);
    let failed = checked.has_errors();
    // Without a graph and its causality there is nothing to draw; a
    // causality with conflicts is drawn, its conflicting bonds in red.
    let (Some(graph), Some(causality)) = (&checked.graph, &checked.causality) else {
        if let Some(line) = summary_line(&checked.diagnostics) {
            eprintln!("error: {line}");
        }
        return 1;
    };
    let scene = match &checked.flat {
        Some(flat) if !args.flat && !flat.instances.is_empty() => {
            draw::word::scene(flat, graph, causality)
        }
        _ => draw::scene(graph, causality),
    };
    let bytes = match format {
        Format::Svg => draw::svg::write(&draw::layout(scene.clone())).into_bytes(),
        Format::Dot => draw::dot::write(&scene).into_bytes(),
        Format::Png => match draw::png::write(&draw::layout(scene.clone())) {
            Ok(bytes) => bytes,
            Err(error) => {
                eprintln!("error: {error}");
                return 2;
            }
        },
    };
    if let Err(code) = out.write_all_and_finish(&bytes, "the drawing") {
        return code;
    }
    if let Some(line) = summary_line(&checked.diagnostics) {
        if failed {
            let errors = checked.diagnostics.iter().filter(|d| d.is_error()).count();
            let marked = if scene.bonds.iter().any(|b| b.conflict) {
                ", conflicting bonds in red"
            } else {
                ""
            };
            eprintln!(
                "error: {} error{}; drawn anyway{marked}",
                errors,
                if errors == 1 { "" } else { "s" }
            );
            return 1;
        }
        eprintln!("warning: {line}");
    }
    u8::from(failed)
}
