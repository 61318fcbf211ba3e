//! PNG copies of the SVG figures, rasterised by resvg (text in the system's fonts).

use std::path::Path;

/// Writes `svg` (a whole SVG document) as a PNG at `path`, atomically.
///
/// # Errors
/// If the SVG does not parse or the file cannot be written.
pub fn write_png(svg: &str, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let mut options = resvg::usvg::Options::default();
    let fonts = options.fontdb_mut();
    fonts.load_system_fonts();
    // plotters asks for the generic "sans-serif"; name one that Debian ships (fonts-dejavu).
    fonts.set_sans_serif_family("DejaVu Sans");
    options.font_family = "DejaVu Sans".into();
    let tree = resvg::usvg::Tree::from_str(svg, &options)
        .map_err(|e| format!("{}: the figure is not valid SVG ({e})", path.display()))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("{}: an empty figure", path.display()))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    let bytes = pixmap
        .encode_png()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    rl_core::checkpoint::write_atomically(path, &bytes)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}
