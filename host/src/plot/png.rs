//! PNG output: the same SVG document rasterised by resvg, with the text in
//! DejaVu Sans compiled into the binary (no system fonts needed).

use resvg::{tiny_skia, usvg};

/// Pixels per SVG unit: 2 gives a sharp image for documents and slides.
pub const SCALE: f32 = 2.0;

/// Rasterises an SVG document into PNG bytes.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, String> {
    let mut opt = usvg::Options::default();
    let db = opt.fontdb_mut();
    db.load_font_data(dejavu::sans::regular().to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| format!("bad SVG: {e}"))?;
    let size = tree
        .size()
        .to_int_size()
        .scale_by(SCALE)
        .ok_or("empty plot")?;
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("plot too large")?;
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(SCALE, SCALE),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| format!("PNG encoding: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_and_lines_are_drawn() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="40" font-family="sans-serif" font-size="12">
<rect width="100%" height="100%" fill="white"/>
<text x="5" y="25">P2 (N)</text></svg>"#;
        let png = svg_to_png(svg).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let img = tiny_skia::Pixmap::decode_png(&png).unwrap();
        assert_eq!((img.width(), img.height()), (200, 80));
        // The text left dark pixels: the font was found.
        let dark = img.pixels().iter().filter(|p| p.red() < 100).count();
        assert!(dark > 100, "{dark} dark pixels");
        assert!(svg_to_png("not svg").is_err());
    }
}
