//! A drawing as a PNG image: the same lines, half-arrows, strokes and text
//! as the SVG (`svg.rs` says what colour each has and what the legend
//! holds), painted by plotters' bitmap backend at twice the SVG's scale
//! (less for a drawing too large for an image, never cut off) with the
//! DejaVu Sans font the plots ship. The image is returned as PNG
//! bytes; nothing here touches files.

use super::geometry::{BOND_FONT, ELEMENT_FONT, JUNCTION_FONT, NAME_FONT, PORT_FONT, TITLE_FONT};
use super::svg::{bond_style, Page, FAINT, INK};
use super::{Drawing, Point};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Pixels of the image per pixel of the SVG, for a drawing that fits.
const SCALE: f64 = 2.0;
/// The longest side of an image, in pixels.
const MAX_SIDE: f64 = 16384.0;
/// The most pixels of an image (about 200 MB of RGB while it is painted).
const MAX_PIXELS: f64 = 64e6;

/// Pixels of the image per pixel of the SVG for a page `width` x `height`:
/// [`SCALE`], or less for a page too large for [`MAX_SIDE`] and
/// [`MAX_PIXELS`]. The whole drawing is always in the image, smaller: a
/// long chain of parts is not cut off at the image's edge.
pub fn scale_for(width: f64, height: f64) -> f64 {
    let (w, h) = (width.max(1.0), height.max(1.0));
    SCALE
        .min(MAX_SIDE / w)
        .min(MAX_SIDE / h)
        .min((MAX_PIXELS / (w * h)).sqrt())
}

/// Why a drawing could not be made into a PNG.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PngError(pub String);

impl std::fmt::Display for PngError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot draw the PNG: {}", self.0)
    }
}

impl std::error::Error for PngError {}

/// The PNG file (its bytes) of a drawing.
pub fn write(drawing: &Drawing) -> Result<Vec<u8>, PngError> {
    if !crate::raster::register_fonts() {
        return Err(PngError("the bundled font could not be loaded".into()));
    }
    let page = Page::of(drawing);
    let scale = scale_for(page.width, page.height);
    let size = |v: f64| (v * scale).ceil().clamp(1.0, MAX_SIDE) as u32;
    let (width, height) = (size(page.width), size(page.height));
    let mut pixels = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        paint(&root, drawing, &page, scale).map_err(|e| PngError(e.to_string()))?;
        root.present().map_err(|e| PngError(e.to_string()))?;
    }
    crate::raster::encode_png(&pixels, width, height).map_err(PngError)
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
type Failed<'a> = DrawingAreaErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>;

/// Paints the drawing at `scale` image pixels per SVG pixel.
fn paint<'a>(
    root: &Area<'a>,
    drawing: &Drawing,
    page: &Page,
    scale: f64,
) -> Result<(), Failed<'a>> {
    let scene = &drawing.scene;
    let at = |p: Point| ((p.x * scale).round() as i32, (p.y * scale).round() as i32);
    let line = |a: Point, b: Point, colour: RGBColor, width: f64| {
        let style = colour.stroke_width((width * scale).round().max(1.0) as u32);
        root.draw(&PathElement::new(vec![at(a), at(b)], style))
    };
    // Text centred on `p` (horizontally too, unless `left`).
    let text = |s: &str, p: Point, size: f64, colour: RGBColor, left: bool| {
        let h = if left { HPos::Left } else { HPos::Center };
        let style = TextStyle::from(("sans-serif", size * scale).into_font())
            .color(&colour)
            .pos(Pos::new(h, VPos::Center));
        root.draw_text(s, &style, at(p))
    };
    // The SVG's title and legend positions are baselines; these are centres.
    let centre_of_baseline = |p: Point, size: f64| Point {
        x: p.x,
        y: p.y - 0.36 * size,
    };
    text(
        &scene.title,
        centre_of_baseline(drawing.title_at, TITLE_FONT),
        TITLE_FONT,
        rgb(INK),
        true,
    )?;
    for (bond, shape) in scene.bonds.iter().zip(&drawing.bonds) {
        let colour = rgb(bond_style(bond).0);
        line(shape.start, shape.end, colour, 1.3)?;
        line(shape.end, shape.barb, colour, 1.3)?;
        if let Some((a, b)) = shape.stroke {
            line(a, b, colour, 1.8)?;
        }
        text(&bond.name, shape.label_at, BOND_FONT, colour, false)?;
        for (port, label) in bond.ports.iter().zip(&shape.port_labels) {
            if let (Some(port), Some((p, _))) = (port, label) {
                text(port, *p, PORT_FONT, rgb(FAINT), false)?;
            }
        }
    }
    for (node, shape) in scene.nodes.iter().zip(&drawing.nodes) {
        let size = if node.junction {
            JUNCTION_FONT
        } else {
            ELEMENT_FONT
        };
        if node.instance {
            let b = shape.body;
            let corners = [
                b.min,
                Point {
                    x: b.max.x,
                    y: b.min.y,
                },
                b.max,
                Point {
                    x: b.min.x,
                    y: b.max.y,
                },
            ];
            for k in 0..4 {
                line(corners[k], corners[(k + 1) % 4], rgb(INK), 1.2)?;
            }
        }
        text(&node.label, shape.center, size, rgb(INK), false)?;
        if let Some(p) = shape.name_at {
            text(&node.name, p, NAME_FONT, rgb(FAINT), false)?;
        }
    }
    for (row, (colour, words)) in page.legend.iter().enumerate() {
        let baseline = Point {
            x: drawing.title_at.x,
            y: Page::legend_y(drawing, row),
        };
        let p = centre_of_baseline(baseline, BOND_FONT);
        text(words, p, BOND_FONT, rgb(colour), true)?;
    }
    Ok(())
}

/// `#rrggbb` as a colour (black for anything else).
fn rgb(hex: &str) -> RGBColor {
    let channel = |i: usize| {
        hex.get(i..i + 2)
            .and_then(|h| u8::from_str_radix(h, 16).ok())
            .unwrap_or(0)
    };
    RGBColor(channel(1), channel(3), channel(5))
}
