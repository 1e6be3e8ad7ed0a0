//! The bitmap side shared by plots (`sim::plot`) and drawings (`draw::png`):
//! the bundled font their text is drawn with, and PNG encoding.

use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};

/// The bundled font (DejaVu Sans, see `assets/fonts/LICENSE-DejaVu.txt`).
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled font under the generic family names, once; false
/// when it cannot be loaded. Plots and bitmap drawings (`bgc draw -o
/// x.png`) both draw their text with it.
pub fn register_fonts() -> bool {
    static FONT_OK: OnceLock<bool> = OnceLock::new();
    *FONT_OK.get_or_init(|| {
        ["sans-serif", "serif", "monospace"]
            .iter()
            .all(|name| register_font(name, FontStyle::Normal, FONT).is_ok())
    })
}

/// The PNG file (its bytes) of an RGB image of `width` by `height` pixels.
pub fn encode_png(pixels: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder
        .write_header()
        .and_then(|mut w| w.write_image_data(pixels))
        .map_err(|e| e.to_string())?;
    Ok(bytes)
}
