//! PNG copies of the SVG figures, rasterised by resvg (text in the system's fonts).

use std::path::Path;
use std::sync::{Arc, OnceLock};

use resvg::usvg::fontdb::Database;

/// plotters asks for the generic "sans-serif"; this names one that Debian ships
/// (fonts-dejavu).
const SANS_SERIF: &str = "DejaVu Sans";

/// The system's fonts, scanned once per process: the scan reads every font file, and a run
/// writes several figures.
fn system_fonts() -> Arc<Database> {
    static FONTS: OnceLock<Arc<Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut fonts = Database::new();
            fonts.load_system_fonts();
            fonts.set_sans_serif_family(SANS_SERIF);
            Arc::new(fonts)
        })
        .clone()
}

/// Writes `svg` (a whole SVG document) as a PNG at `path`, atomically.
///
/// # Errors
/// If the SVG does not parse or the file cannot be written.
pub fn write_png(svg: &str, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let mut options = resvg::usvg::Options {
        fontdb: system_fonts(),
        ..Default::default()
    };
    options.font_family = SANS_SERIF.into();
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
