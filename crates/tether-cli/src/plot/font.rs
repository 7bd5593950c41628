//! The embedded font: DejaVu Sans (Bitstream Vera license, see
//! `assets/DejaVuSans-LICENSE.txt`), registered with plotters as its
//! `sans-serif` family so that figures need no system font.

use std::sync::OnceLock;

use plotters::style::FontStyle;

/// The TTF file, compiled into the program.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The family name the font is registered under (plotters' default).
pub const FAMILY: &str = "sans-serif";

/// Registers the embedded font (once per process); every figure function
/// calls this first.
pub fn ensure_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            plotters::style::register_font(FAMILY, style, DEJAVU_SANS)
                .map_err(|_| "the embedded font could not be loaded".to_string())?;
        }
        Ok(())
    })
    .clone()
}

#[cfg(test)]
mod tests {
    #[test]
    fn registers() {
        super::ensure_font().unwrap();
        super::ensure_font().unwrap();
    }
}
