//! Text widths for layout, without a font library.
//!
//! The SVG asks for DejaVu Sans (the font shipped in `assets/fonts`), whose
//! advance widths for printable ASCII are tabulated here, so labels can be
//! sized before any renderer sees them. Other characters count as a wide
//! glyph, so an estimate errs on the roomy side.

/// Advance widths of DejaVu Sans for the characters `' '..='~'`, in font
/// units (2048 per em), read from `assets/fonts/DejaVuSans.ttf`.
const ADVANCE: [u16; 95] = [
    651, 821, 942, 1716, 1303, 1946, 1597, 563, 799, 799, 1024, 1716, 651, 739, 651, 690, 1303,
    1303, 1303, 1303, 1303, 1303, 1303, 1303, 1303, 1303, 690, 690, 1716, 1716, 1716, 1087, 2048,
    1401, 1405, 1430, 1577, 1294, 1178, 1587, 1540, 604, 604, 1343, 1141, 1767, 1532, 1612, 1235,
    1612, 1423, 1300, 1251, 1499, 1401, 2025, 1403, 1251, 1403, 799, 690, 799, 1716, 1024, 1024,
    1255, 1300, 1126, 1300, 1260, 721, 1300, 1298, 569, 569, 1186, 569, 1995, 1298, 1253, 1300,
    1300, 842, 1067, 803, 1298, 1212, 1675, 1212, 1212, 1075, 1303, 690, 1303, 1716,
];
const UNITS_PER_EM: f64 = 2048.0;
/// The width counted for a character outside the table.
const WIDE: u16 = 2048;

/// The width of `text` set at `size` pixels.
pub fn width(text: &str, size: f64) -> f64 {
    let units: u32 = text
        .chars()
        .map(|c| {
            let code = c as u32;
            if (32..127).contains(&code) {
                u32::from(ADVANCE[(code - 32) as usize])
            } else {
                u32::from(WIDE)
            }
        })
        .sum();
    f64::from(units) / UNITS_PER_EM * size
}

#[cfg(test)]
mod tests {
    use super::width;

    #[test]
    fn known_widths() {
        // Digits are 1303 units wide; `C:C3` is C + colon + C + 3.
        assert!((width("0", 2048.0) - 1303.0).abs() < 1e-9);
        assert!((width("C:C3", 2048.0) - (1430.0 + 690.0 + 1430.0 + 1303.0)).abs() < 1e-9);
        assert!(width("é", 10.0) >= width("e", 10.0));
    }
}
