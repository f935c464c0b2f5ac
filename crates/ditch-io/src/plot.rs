//! PNG line plots of histories against reference data.
//!
//! [`plot_series`] draws one or more simulated series as lines and an optional
//! reference as black circles, with a title, axis labels (put the units in
//! them: `"t [s]"`) and a legend; [`plot_sheet`] draws several such [`Panel`]s on
//! one sheet. Drawing uses plotters' bitmap backend only.
//!
//! Text needs a TrueType font, which is read at run time, not embedded: the
//! file named by the `DITCH_FONT` environment variable if set, else the first
//! found of the usual system paths ([`FONT_CANDIDATES`]: DejaVu Sans, which
//! Debian's `fonts-dejavu-core` installs, then Liberation, FreeFont, and the
//! Fedora, Arch, macOS and Windows places). Without any font the plot is still
//! written, lines and markers and grid but no text, and [`plot_series`]
//! returns [`PlotText::Omitted`] so the caller can say so once.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::atomic::check_finite;
use crate::error::{Error, Result};

/// Font files tried, in order, after `DITCH_FONT`.
pub const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/liberation2/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/liberation-sans/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// The family name under which the font is registered with plotters.
const FAMILY: &str = "sans-serif";

/// One (x, y) series: a line for results, markers for a reference.
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    /// Legend text; an empty label leaves the series out of the legend.
    pub label: &'a str,
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates, as many as `x`.
    pub y: &'a [f64],
}

impl<'a> Series<'a> {
    /// A series from two equally long slices (checked when plotted).
    pub fn new(label: &'a str, x: &'a [f64], y: &'a [f64]) -> Self {
        Series { label, x, y }
    }
}

/// Whether the plot got its text (title, labels, ticks, legend).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotText {
    /// Text drawn with the font found by [`font`].
    Drawn,
    /// No font was found: lines, markers and grid only.
    Omitted,
}

/// The font file in use, found once per process (see the module docs), or
/// `None` when there is none and plots carry no text.
pub fn font() -> Option<&'static Path> {
    static FONT: OnceLock<Option<PathBuf>> = OnceLock::new();
    FONT.get_or_init(|| {
        let env = std::env::var_os("DITCH_FONT").map(PathBuf::from);
        env.into_iter().chain(FONT_CANDIDATES.iter().map(PathBuf::from)).find(|p| {
            let Ok(bytes) = std::fs::read(p) else {
                return false;
            };
            // plotters keeps fonts for the life of the process.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            register_font(FAMILY, FontStyle::Normal, bytes).is_ok()
        })
    })
    .as_deref()
}

/// Line colours (the "tab10" palette), cycled; references are black.
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Image size in pixels.
pub const SIZE: (u32, u32) = (1000, 650);

/// Plot `series` as lines and `reference` as markers into the PNG at `path`,
/// written to a temporary sibling and renamed into place.
///
/// Series of unequal `x`/`y` lengths or with a non-finite value are refused,
/// naming the series and the index. Axis ranges cover all the points with a
/// 5 % margin.
///
/// ```
/// use ditch_io::plot::{plot_series, Series};
/// let path = std::env::temp_dir().join(format!("ditch-io-doc-plot-{}.png", std::process::id()));
/// let t = [0.0, 1.0, 2.0, 3.0];
/// let z = [1.0, 1.2, 1.7, 2.4];
/// let (tr, zr) = ([0.5, 1.5, 2.5], [1.05, 1.4, 2.0]);
/// plot_series(&path, "Dam break: surge front", "t (g/a)^1/2 [-]", "x/a [-]",
///             &[Series::new("SPH", &t, &z)], Some(&Series::new("Martin & Moyce 1952", &tr, &zr)))
///     .unwrap();
/// assert!(std::fs::metadata(&path).unwrap().len() > 0);
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn plot_series(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    reference: Option<&Series>,
) -> Result<PlotText> {
    let text = if font().is_some() { PlotText::Drawn } else { PlotText::Omitted };
    plot_with(path, title, x_label, y_label, series, reference, text)?;
    Ok(text)
}

fn check(path: &Path, s: &Series, what: &str) -> Result<()> {
    let name = if s.label.is_empty() { what.to_string() } else { s.label.to_string() };
    if s.x.len() != s.y.len() {
        return Err(Error::Length {
            path: path.to_path_buf(),
            array: format!("{name} (y)"),
            expected: s.x.len(),
            found: s.y.len(),
        });
    }
    for (i, (&x, &y)) in s.x.iter().zip(s.y).enumerate() {
        check_finite(path, &format!("{name} (x)"), i, x)?;
        check_finite(path, &format!("{name} (y)"), i, y)?;
    }
    Ok(())
}

/// A range covering `lo..hi` with a 5 % margin, never empty.
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.05 * span
    } else if lo != 0.0 {
        0.05 * lo.abs()
    } else {
        1.0
    };
    (lo - pad, hi + pad)
}

/// Tick label text for an axis spanning `lo..hi`: plain decimals with enough
/// digits for the span, or scientific notation for very large or small values.
fn tick_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let big = lo.abs().max(hi.abs());
    let sci = !(1e-3..1e5).contains(&big);
    let decimals = (1.0 - span.log10().floor()).clamp(0.0, 6.0) as usize;
    move |v: &f64| {
        if *v == 0.0 {
            "0".to_string()
        } else if sci {
            format!("{v:.2e}")
        } else {
            format!("{v:.decimals$}")
        }
    }
}

/// One chart of a plot or a sheet: its title, axis labels, series and reference.
#[derive(Clone, Copy, Debug)]
pub struct Panel<'a> {
    /// Title.
    pub title: &'a str,
    /// Abscissa label, with its unit.
    pub x_label: &'a str,
    /// Ordinate label, with its unit.
    pub y_label: &'a str,
    /// Simulated series (lines).
    pub series: &'a [Series<'a>],
    /// Reference (markers).
    pub reference: Option<&'a Series<'a>>,
}

/// A sheet of `panels` in rows of `cols` (the cases of a study side by side, so that
/// their trends are seen at a glance), each panel the size of a single plot scaled to
/// 0.8, under a `title`. Returns whether the text was drawn, as [`plot_series`].
pub fn plot_sheet(path: &Path, title: &str, panels: &[Panel], cols: usize) -> Result<PlotText> {
    let text = if font().is_some() { PlotText::Drawn } else { PlotText::Omitted };
    let cols = cols.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(cols).max(1);
    let size = ((cols as f64 * 0.8 * SIZE.0 as f64) as u32, (rows as f64 * 0.8 * SIZE.1 as f64) as u32 + 50);
    write_png(path, size, |root, err| {
        let body = if text == PlotText::Drawn { root.titled(title, (FAMILY, 30)).map_err(|e| err(&e))? } else { root };
        for (p, area) in panels.iter().zip(body.split_evenly((rows, cols))) {
            draw_panel(path, &area, p, text)?;
        }
        Ok(())
    })?;
    Ok(text)
}

fn plot_with(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    reference: Option<&Series>,
    text: PlotText,
) -> Result<()> {
    let panel = Panel { title, x_label, y_label, series, reference };
    write_png(path, SIZE, |root, _| draw_panel(path, &root, &panel, text))
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draw into a white picture of `size` with `draw`, then write it to `path` through a
/// temporary file (no half-written picture is left behind).
fn write_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(Area<'_>, &dyn Fn(&dyn std::fmt::Display) -> Error) -> Result<()>,
) -> Result<()> {
    // The backend picks the encoder from the extension: keep `.png` last.
    let stem = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{stem}.tmp.png"));
    let err = |e: &dyn std::fmt::Display| Error::Plot { path: path.to_path_buf(), message: e.to_string() };
    let result = (|| {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        draw(root.clone(), &err)?;
        root.present().map_err(|e| err(&e))
    })()
    .and_then(|()| std::fs::rename(&tmp, path).map_err(crate::error::io(path)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// One panel's chart on `area`.
fn draw_panel(path: &Path, area: &Area<'_>, p: &Panel, text: PlotText) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| Error::Plot { path: path.to_path_buf(), message: e.to_string() };
    let (series, reference) = (p.series, p.reference);
    for (k, s) in series.iter().enumerate() {
        check(path, s, &format!("series {k}"))?;
    }
    if let Some(r) = reference {
        check(path, r, "reference")?;
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for s in series.iter().chain(reference) {
        for (&x, &y) in s.x.iter().zip(s.y) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    let (x0, x1) = padded(x0, x1);
    let (y0, y1) = padded(y0, y1);
    let with_text = text == PlotText::Drawn;
    let mut builder = ChartBuilder::on(area);
    builder.margin(20);
    if with_text {
        builder.caption(p.title, (FAMILY, 26)).x_label_area_size(55).y_label_area_size(95);
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(|e| err(&e))?;
    {
        let xf = tick_format(x0, x1);
        let yf = tick_format(y0, y1);
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(RGBColor(235, 235, 235)).bold_line_style(RGBColor(200, 200, 200));
        if with_text {
            mesh.x_desc(p.x_label)
                .y_desc(p.y_label)
                .axis_desc_style((FAMILY, 20))
                .label_style((FAMILY, 16))
                .x_label_formatter(&xf)
                .y_label_formatter(&yf)
                .x_labels(10)
                .y_labels(8);
            mesh.draw().map_err(|e| err(&e))?;
        }
    }
    if !with_text {
        // plotters' mesh needs text for its ticks: draw a plain grid and frame.
        let grid = RGBColor(220, 220, 220);
        for i in 1..10 {
            let x = x0 + (x1 - x0) * i as f64 / 10.0;
            let y = y0 + (y1 - y0) * i as f64 / 10.0;
            chart
                .draw_series([
                    PathElement::new(vec![(x, y0), (x, y1)], grid),
                    PathElement::new(vec![(x0, y), (x1, y)], grid),
                ])
                .map_err(|e| err(&e))?;
        }
        chart.draw_series([Rectangle::new([(x0, y0), (x1, y1)], BLACK)]).map_err(|e| err(&e))?;
    }
    let mut legend = false;
    for (k, s) in series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let drawn = chart
            .draw_series(LineSeries::new(s.x.iter().copied().zip(s.y.iter().copied()), colour.stroke_width(2)))
            .map_err(|e| err(&e))?;
        if !s.label.is_empty() {
            legend = true;
            drawn
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2)));
        }
    }
    if let Some(r) = reference {
        let drawn = chart
            .draw_series(r.x.iter().zip(r.y).map(|(&x, &y)| Circle::new((x, y), 4, BLACK.stroke_width(2))))
            .map_err(|e| err(&e))?;
        if !r.label.is_empty() {
            legend = true;
            drawn.label(r.label).legend(|(x, y)| Circle::new((x + 12, y), 4, BLACK.stroke_width(2)));
        }
    }
    if legend && with_text {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FAMILY, 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ditch-io-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn png_size(path: &Path) -> (u32, u32) {
        let b = std::fs::read(path).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
        (w, h)
    }

    #[test]
    fn writes_png_with_and_without_text() {
        let dir = tmp("plot");
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 1e-4).collect();
        let f: Vec<f64> = t.iter().map(|t| 3e4 * (t * 300.0).sin()).collect();
        let g: Vec<f64> = t.iter().map(|t| 2.5e4 * (t * 300.0).sin()).collect();
        let (tr, fr): (Vec<f64>, Vec<f64>) = (0..10).map(|i| (i as f64 * 2e-3, 3e4 * (i as f64 * 0.6).sin())).unzip();
        let path = dir.join("force.png");
        let text = plot_series(
            &path,
            "Panel slamming: vertical force",
            "t [s]",
            "F_z [N]",
            &[Series::new("SPH-FE dx=2mm", &t, &f), Series::new("SPH-FE dx=1mm", &t, &g)],
            Some(&Series::new("experiment", &tr, &fr)),
        )
        .unwrap();
        assert_eq!(png_size(&path), SIZE);
        assert_eq!(text == PlotText::Drawn, font().is_some());
        let plain = dir.join("plain.png");
        plot_with(&plain, "x", "x", "y", &[Series::new("a", &t, &f)], None, PlotText::Omitted).unwrap();
        assert_eq!(png_size(&plain), SIZE);
        // Degenerate and empty inputs still give a picture.
        plot_series(&dir.join("flat.png"), "flat", "t [s]", "p [Pa]", &[Series::new("", &[1.0], &[0.0])], None)
            .unwrap();
        plot_series(&dir.join("empty.png"), "empty", "t [s]", "p [Pa]", &[], None).unwrap();
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 4, "no temporary left: {names:?}");
        if std::env::var_os("DITCH_IO_KEEP_PLOT").is_none() {
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }

    /// Four panels in rows of two make a sheet of two rows; a bad series in any panel
    /// is refused and leaves no file.
    #[test]
    fn a_sheet_holds_its_panels() {
        let dir = tmp("sheet");
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 1e-3).collect();
        let f: Vec<f64> = t.iter().map(|t| t * t).collect();
        let s = [Series::new("case", &t, &f)];
        let panel = |title| Panel { title, x_label: "t [s]", y_label: "F [N]", series: &s, reference: None };
        let panels = [panel("1122"), panel("1132"), panel("2122"), panel("3122")];
        let path = dir.join("sheet.png");
        plot_sheet(&path, "Guided ditching: normal force", &panels, 2).unwrap();
        assert_eq!(png_size(&path), (1600, 1090));
        let bad = [Series::new("nan", &[0.0], &[f64::NAN])];
        let worse = Panel { series: &bad, ..panel("bad") };
        assert!(plot_sheet(&dir.join("bad.png"), "x", &[panel("ok"), worse], 2).is_err());
        assert!(!dir.join("bad.png").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn refuses_nan_and_length_mismatch() {
        let dir = tmp("plot-bad");
        let path = dir.join("bad.png");
        let e =
            plot_series(&path, "t", "x", "y", &[Series::new("sph", &[0.0, 1.0], &[0.0, f64::NAN])], None).unwrap_err();
        assert!(e.to_string().contains("sph (y)") && e.to_string().contains("index 1"), "{e}");
        let e = plot_series(&path, "t", "x", "y", &[], Some(&Series::new("", &[0.0], &[]))).unwrap_err();
        assert!(matches!(e, Error::Length { .. }), "{e}");
        assert!(!path.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn tick_labels() {
        let f = tick_format(0.0, 0.05);
        assert_eq!(f(&0.01), "0.010");
        let f = tick_format(0.0, 3e4);
        assert_eq!(f(&25000.0), "25000");
        let f = tick_format(0.0, 2e6);
        assert_eq!(f(&1.5e6), "1.50e6");
        assert_eq!(padded(2.0, 2.0), (1.9, 2.1));
        assert_eq!(padded(0.0, 0.0), (-1.0, 1.0));
    }
}
