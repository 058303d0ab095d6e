//! Rendering a figure to SVG text and to RGB pixels, and writing `stem.svg` and `stem.png`.

use super::{Drawing, FAMILY};
use crate::output::{write_atomic, write_atomic_with};
use anyhow::{anyhow, bail, Context};
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The two files [`save`] writes for `stem`: `stem.svg` and `stem.png`.
pub fn outputs(stem: &Path) -> [PathBuf; 2] {
    [with_suffix(stem, "svg"), with_suffix(stem, "png")]
}

/// Writes `fig` as `stem.svg` and `stem.png`.
///
/// Both images are rendered in memory first, then each is written atomically: a file with the
/// final name is always complete.
pub fn save(fig: &impl Drawing, stem: &Path) -> anyhow::Result<()> {
    let [svg_path, png_path] = outputs(stem);
    let svg = render_svg(fig).with_context(|| format!("drawing {}", svg_path.display()))?;
    let (pixels, size) =
        render_rgb(fig).with_context(|| format!("drawing {}", png_path.display()))?;

    write_atomic(&svg_path, svg.as_bytes())?;
    write_atomic_with(&png_path, |tmp| write_png(tmp, &pixels, size))?;
    Ok(())
}

/// The figure as an SVG document.
pub fn render_svg(fig: &impl Drawing) -> anyhow::Result<String> {
    fig.validate()?;
    register_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area();
        fig.draw(&root).map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok(svg)
}

/// The figure rasterised: RGB bytes, row by row, and the pixel size.
pub fn render_rgb(fig: &impl Drawing) -> anyhow::Result<(Vec<u8>, (u32, u32))> {
    fig.validate()?;
    register_font()?;
    let (w, h) = fig.size();
    let mut pixels = vec![255u8; 3 * w as usize * h as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        fig.draw(&root).map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok((pixels, (w, h)))
}

/// Encodes RGB pixels as PNG at `path` (whose extension must be `png`: the encoder picks the
/// format from it).
fn write_png(path: &Path, pixels: &[u8], (w, h): (u32, u32)) -> anyhow::Result<()> {
    let mut backend = BitMapBackend::new(path, (w, h));
    backend
        .blit_bitmap((0, 0), (w, h), pixels)
        .map_err(|e| anyhow!("{e}"))?;
    backend.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// Registers the embedded font under [`FAMILY`], once per process.
fn register_font() -> anyhow::Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(
            FAMILY,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .is_ok()
    });
    if ok {
        Ok(())
    } else {
        bail!("the embedded Ubuntu Light font could not be parsed")
    }
}

fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::figure::{Figure, Inset, Panel, Series, Style};
    use crate::plot::{palette, PALETTE, ROW_HEIGHT, WIDTH};
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn scratch_dir(name: &str) -> PathBuf {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "ppctl-plot-{name}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn small_figure() -> Figure<'static> {
        let t: Vec<f64> = (0..=300).map(|i| f64::from(i) * 0.01).collect();
        let mut e: Vec<f64> = t
            .iter()
            .map(|t| 2.0 * (-t).exp() * (5.0 * t).cos())
            .collect();
        e[100] = f64::NAN; // must break the line, not the plot
        e[101] = f64::INFINITY;
        let up: Vec<f64> = t.iter().map(|t| 0.1 + 2.0 * (-t).exp()).collect();
        let panel_a = Panel {
            inset: Some(Inset {
                title: "zoom".into(),
                x_range: (2.0, 3.0),
                y_range: None,
                place: ((0.5, 0.95), (0.35, 0.8)),
            }),
            ..Panel::new("(a) error ξ", "t (s)", "e(t) μ")
                .with(Series::new(
                    "e(t)",
                    t.clone(),
                    e,
                    Style::solid(palette::BLUE),
                ))
                .with(Series::new(
                    "upper σ",
                    t.clone(),
                    up,
                    Style::dashed(palette::RED),
                ))
                .with_vline(1.5, "t_s", Style::dotted(palette::GREY))
        };
        let panel_b = Panel {
            y_range: Some((-1.0, 1.0)),
            ..Panel::new("(b) sine", "t (s)", "y").with(Series::new(
                "sin",
                t.clone(),
                t.iter().map(|t| (3.0 * t).sin()).collect::<Vec<_>>(),
                Style::solid(palette::GREEN),
            ))
        };
        Figure {
            title: Some("Test figure".into()),
            panels: vec![panel_a, panel_b],
            layout: (1, 2),
        }
    }

    /// Width and height from the IHDR chunk, after checking the PNG signature.
    fn png_size(bytes: &[u8]) -> (u32, u32) {
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        assert_eq!(&bytes[12..16], b"IHDR");
        let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
        (be(16), be(20))
    }

    #[test]
    fn save_writes_both_files_and_no_temporaries() {
        let dir = scratch_dir("save");
        let stem = dir.join("small");
        let fig = small_figure();
        save(&fig, &stem).unwrap();

        let svg = std::fs::read_to_string(dir.join("small.svg")).unwrap();
        for text in [
            "t (s)",
            "e(t) μ",
            "upper σ",
            "(a) error ξ",
            "Test figure",
            "zoom",
        ] {
            assert!(svg.contains(text), "SVG lacks {text:?}");
        }

        let png = std::fs::read(dir.join("small.png")).unwrap();
        assert_eq!(png_size(&png), (WIDTH, ROW_HEIGHT));

        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["small.png", "small.svg"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn raster_is_not_blank_and_has_coloured_lines() {
        let fig = small_figure();
        let (pixels, (w, h)) = render_rgb(&fig).unwrap();
        assert_eq!(pixels.len(), 3 * (w * h) as usize);
        let white = pixels.chunks(3).filter(|p| p == &[255, 255, 255]).count();
        let total = (w * h) as usize;
        assert!(
            white < total * 99 / 100,
            "almost blank: {white} of {total} white"
        );
        assert!(white > total / 2, "mostly ink: {white} of {total} white");
        // Some pixels of the blue series and of the dark text.
        let blue = PALETTE[palette::BLUE];
        assert!(pixels.chunks(3).any(|p| p == [blue.0, blue.1, blue.2]));
        assert!(pixels.chunks(3).any(|p| p.iter().all(|&c| c < 60)));
    }

    #[test]
    fn missing_directory_is_an_error_naming_the_file() {
        let scratch = scratch_dir("missing");
        let dir = scratch.join("does-not-exist");
        let stem = dir.join("fig");
        let err = save(&small_figure(), &stem).unwrap_err();
        let msg = format!("{err:#}");
        assert!(
            msg.contains(&dir.join("fig.svg").display().to_string()),
            "{msg}"
        );
        std::fs::remove_dir_all(&scratch).unwrap();
    }

    #[test]
    fn bad_layout_is_refused() {
        let mut fig = small_figure();
        fig.layout = (1, 1);
        let msg = format!("{:#}", render_svg(&fig).unwrap_err());
        assert!(msg.contains("room for 1 panels, not 2"), "{msg}");
    }

    #[test]
    fn all_non_finite_data_still_plots() {
        let nan = vec![f64::NAN; 10];
        let fig = Figure {
            title: None,
            panels: vec![Panel::new("empty", "x", "y").with(Series::new(
                "nan",
                nan.clone(),
                nan,
                Style::solid(0),
            ))],
            layout: (1, 1),
        };
        assert!(render_svg(&fig).unwrap().contains("nan"));
        render_rgb(&fig).unwrap();
    }
}
