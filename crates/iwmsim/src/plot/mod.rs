//! Publication figures: drawn once as SVG (plotters), then rasterised to an anti-aliased PNG at
//! 300 dpi (resvg) and converted to a vector PDF (svg2pdf), with the `print` feature (on by
//! default); without it the PNG is plotters' own bitmap and there is no PDF.
//!
//! One style for every figure: sized for a two-column journal page (3.5 in for one column,
//! 7.16 in for a full-width panel grid), DejaVu Sans (bundled in `assets/` with its licence, so no
//! system font is needed) at 7–8 pt, the Okabe–Ito colour-blind-safe palette, and every series
//! told apart by colour, line style and, for sparse data, marker. Labels take Unicode symbols
//! (ε_x, θ_on, λ, m/s²). The figure's title is not drawn on it: it is the SVG's `<title>` and the
//! caption of the report; a panel of a grid carries a short heading. A legend never lies over the
//! data: it takes a free corner or goes outside the plotting area (`legend.rs`). Every file is
//! written under a temporary name and renamed.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::write::write_atomic;

mod heat;
mod legend;
pub use heat::HeatMap;
use heat::draw_heat;
pub use legend::{Layout, Rect, capture};

const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";
/// Drawing units per CSS pixel (1/96 in): plotters draws on an integer grid, so the canvas is
/// drawn at 4× and declared at its physical size.
const SCALE: f64 = 4.0;
/// Resolution of the PNG \[dots per inch\].
pub const PNG_DPI: f64 = 300.0;
/// One column of a two-column journal page \[in\].
pub const COLUMN_IN: f64 = 3.5;
/// The full text width \[in\].
pub const PAGE_IN: f64 = 7.16;

/// Colour-blind-safe palette (Okabe–Ito), then black.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// Drawing units of `pt` points.
fn pt(points: f64) -> i32 {
    (points * 96.0 / 72.0 * SCALE).round() as i32
}

/// One named line, with an optional ± band drawn as error bars at its points.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Half-width of an error bar at each point (e.g. the standard deviation over seeds).
    pub errors: Option<Vec<f64>>,
    /// Markers at every point and no line (a scatter).
    pub scatter: bool,
}

impl Series {
    /// A line labelled `label` through `points`.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self { label: label.into(), points, errors: None, scatter: false }
    }

    /// The same points as a scatter: a marker at each, no line.
    pub fn scatter(mut self) -> Self {
        self.scatter = true;
        self
    }

    /// The same line with error bars of half-width `errors` at its points.
    pub fn with_errors(mut self, errors: Vec<f64>) -> Self {
        self.errors = Some(errors);
        self
    }
}

/// A chart: title, axis labels with units, and its lines.
#[derive(Debug, Clone)]
pub struct Chart {
    /// What it shows: the SVG's title and a grid panel's heading.
    pub title: String,
    /// x-axis label with its unit.
    pub x_label: String,
    /// y-axis label with its unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Where the legend goes (default: upper right).
    pub legend: Legend,
    /// Markers at the points: `None` decides (sparse data get them).
    pub markers: Option<bool>,
    /// A fixed y range.
    pub y_range: Option<(f64, f64)>,
    /// A logarithmic x axis (the points' x must be positive; others are left out).
    pub x_log: bool,
}

/// The legend's preferred corner: it goes there unless its box would cover data, and then to
/// the first free place, or outside the plotting area (legend.rs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Legend {
    /// Upper right (default).
    #[default]
    UpperRight,
    /// Lower right.
    LowerRight,
    /// Upper left.
    UpperLeft,
    /// Lower left.
    LowerLeft,
    /// No legend.
    None,
}

impl Chart {
    /// A chart with the legend in the upper right.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            legend: Legend::UpperRight,
            markers: None,
            y_range: None,
            x_log: false,
        }
    }

    /// The same chart with the legend in `legend`.
    pub fn legend(mut self, legend: Legend) -> Self {
        self.legend = legend;
        self
    }

    /// The same chart with markers on (or off).
    pub fn markers(mut self, on: bool) -> Self {
        self.markers = Some(on);
        self
    }

    /// The same chart on a logarithmic x axis (a Bode plot's frequency axis).
    pub fn x_log(mut self) -> Self {
        self.x_log = true;
        self
    }

    /// The same chart with a fixed y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_err() {
            panic!("the bundled DejaVu Sans is not a valid TrueType file");
        }
    });
}

/// Data range with a 5 % margin (a flat range gets ±1).
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        return (lo - 1.0, hi + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// The line style of series `k`: solid, dashed, dotted, long dash, in turn with the colours.
#[derive(Debug, Clone, Copy)]
enum Dash {
    Solid,
    Dashed,
    Dotted,
    Long,
}

fn dash(k: usize) -> Dash {
    [Dash::Solid, Dash::Dashed, Dash::Dotted, Dash::Long][k % 4]
}

/// The marker of series `k`.
#[derive(Debug, Clone, Copy)]
enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    OpenCircle,
    OpenSquare,
}

fn marker(k: usize) -> Marker {
    [Marker::Circle, Marker::Square, Marker::Triangle, Marker::Diamond, Marker::OpenCircle, Marker::OpenSquare][k % 6]
}

type DrawError<DB> = DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>;

fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    m: Marker,
    (x, y): (i32, i32),
    color: RGBColor,
) -> std::result::Result<(), DrawError<DB>> {
    let r = pt(2.0);
    let open = color.stroke_width(pt(0.6) as u32);
    match m {
        Marker::Circle => area.draw(&Circle::new((x, y), r, color.filled())),
        Marker::OpenCircle => area.draw(&Circle::new((x, y), r, open)),
        Marker::Square => area.draw(&Rectangle::new([(x - r, y - r), (x + r, y + r)], color.filled())),
        Marker::OpenSquare => area.draw(&Rectangle::new([(x - r, y - r), (x + r, y + r)], open)),
        Marker::Triangle => {
            let h = r * 6 / 5;
            area.draw(&Polygon::new(vec![(x, y - h), (x + h, y + h * 4 / 5), (x - h, y + h * 4 / 5)], color.filled()))
        }
        Marker::Diamond => {
            let h = r * 6 / 5;
            area.draw(&Polygon::new(vec![(x, y - h), (x + h, y), (x, y + h), (x - h, y)], color.filled()))
        }
    }
}

/// A polyline with the dash pattern, in drawing units.
fn draw_dashed<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: &[(i32, i32)],
    d: Dash,
    style: ShapeStyle,
) -> std::result::Result<(), DrawError<DB>> {
    let (on, off) = match d {
        Dash::Solid => return area.draw(&PathElement::new(pts.to_vec(), style)),
        Dash::Dashed => (pt(3.0) as f64, pt(1.8) as f64),
        Dash::Dotted => (pt(0.8) as f64, pt(1.2) as f64),
        Dash::Long => (pt(6.0) as f64, pt(1.8) as f64),
    };
    // Walk the polyline: `left` is what remains of the current dash or gap.
    let Some(&first) = pts.first() else { return Ok(()) };
    let (mut drawing, mut left) = (true, on);
    let mut piece = vec![first];
    for w in pts.windows(2) {
        let (a, b) = ((w[0].0 as f64, w[0].1 as f64), (w[1].0 as f64, w[1].1 as f64));
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let at = |u: f64| ((a.0 + (b.0 - a.0) * u / len).round() as i32, (a.1 + (b.1 - a.1) * u / len).round() as i32);
        let mut s = 0.0;
        while len - s > left {
            s += left;
            if drawing {
                piece.push(at(s));
                area.draw(&PathElement::new(std::mem::take(&mut piece), style))?;
            } else {
                piece = vec![at(s)];
            }
            drawing = !drawing;
            left = if drawing { on } else { off };
        }
        left -= len - s;
        if drawing {
            piece.push(w[1]);
        }
    }
    if drawing && piece.len() > 1 {
        area.draw(&PathElement::new(piece, style))?;
    }
    Ok(())
}

/// Draws one chart into `area` (the whole canvas is `root`, for drawing in drawing units).
fn draw_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
    heading: Option<&str>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawError<DB>| Error::Input(format!("cannot draw `{}`: {x:?}", chart.title));
    // A logarithmic x axis is drawn as a linear axis in log10 x, labelled with x itself.
    let logged;
    let chart = if chart.x_log {
        let mut c = chart.clone();
        for s in &mut c.series {
            let keep: Vec<bool> = s.points.iter().map(|p| p.0 > 0.0).collect();
            s.points = s.points.iter().filter(|p| p.0 > 0.0).map(|p| (p.0.log10(), p.1)).collect();
            if let Some(errs) = &mut s.errors {
                *errs = errs.iter().zip(&keep).filter(|(_, k)| **k).map(|(v, _)| *v).collect();
            }
        }
        logged = c;
        &logged
    } else {
        chart
    };
    let area = match heading {
        Some(h) => area.titled(h, (FAMILY, pt(8.0) as f64)).map_err(e)?,
        None => area.clone(),
    };
    let xs = range(chart.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let ys = chart.y_range.unwrap_or_else(|| {
        range(chart.series.iter().flat_map(|s| {
            let errs = s.errors.clone().unwrap_or_default();
            s.points.iter().enumerate().flat_map(move |(i, p)| {
                let err = errs.get(i).copied().unwrap_or(0.0);
                [p.1 - err, p.1 + err]
            })
        }))
    });
    let sparse = chart.series.iter().map(|s| s.points.len()).max().unwrap_or(0) <= 40;
    let markers = chart.markers.unwrap_or(sparse);
    let line = pt(1.0) as u32;
    // The legend's entries and box size, known before the chart is laid out (legend.rs).
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let font = TextStyle::from((FAMILY, pt(7.0) as f64).into_font()).color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    let (row, sample, inset) = (pt(9.5), pt(14.0), pt(3.0));
    let labelled: Vec<(usize, &Series)> = chart.series.iter().enumerate().filter(|(_, s)| !s.label.is_empty()).collect();
    let with_legend = chart.legend != Legend::None && !labelled.is_empty();
    let text_width =
        labelled.iter().map(|(_, s)| root.estimate_text_size(&s.label, &font).map(|(w, _)| w as i32).unwrap_or(0)).max().unwrap_or(0);
    let (bw, bh) = (sample + pt(4.0) + text_width + pt(6.0), row * labelled.len() as i32 + pt(4.0));
    let build = |right: i32, top: i32| {
        ChartBuilder::on(&area)
            .margin(pt(3.0))
            .margin_right(pt(6.0) + right)
            .margin_top(pt(3.0) + top)
            .x_label_area_size(pt(24.0))
            .y_label_area_size(pt(36.0))
            .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
    };
    let occupancy = |c: &ChartContext<DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>| {
        let r = c.plotting_area().get_pixel_range();
        let plot: legend::Rect = (r.0.start, r.1.start, r.0.end, r.1.end);
        let mut o = legend::Occupancy::new(plot, pt(1.0));
        for s in &chart.series {
            let pix: Vec<(i32, i32)> = s.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()).map(|p| c.backend_coord(p)).collect();
            if s.scatter || markers {
                for p in &pix {
                    o.point(*p, pt(2.0));
                }
            }
            if !s.scatter {
                for w in pix.windows(2) {
                    o.segment(w[0], w[1]);
                }
            }
            for (p, err) in s.points.iter().zip(s.errors.iter().flatten()) {
                o.segment(c.backend_coord(&(p.0, p.1 - err)), c.backend_coord(&(p.0, p.1 + err)));
            }
        }
        (plot, o)
    };
    let mut c = build(0, 0).map_err(e)?;
    let mut placed: Option<(legend::Rect, bool)> = None;
    if with_legend {
        let (plot, o) = occupancy(&c);
        placed =
            legend::candidates(plot, (bw, bh), inset, chart.legend).into_iter().find(|r| o.covered(*r, pt(1.0)) == 0).map(|r| (r, false));
        if placed.is_none() {
            // Every place inside covers data: beside the plot if the box is narrow, else above.
            let (w, _) = area.dim_in_pixel();
            let beside = bw + 2 * inset <= (w as i32) * 2 / 5;
            c = if beside { build(bw + 2 * inset, 0) } else { build(0, bh + inset) }.map_err(e)?;
            let r = c.plotting_area().get_pixel_range();
            let (x0, y0) = if beside { (r.0.end + inset, r.1.start) } else { (r.0.end - bw, r.1.start - bh - inset) };
            placed = Some(((x0, y0, x0 + bw, y0 + bh), true));
        }
    }
    let log_label = |v: &f64| format_log_tick(*v);
    let mut mesh = c.configure_mesh();
    if chart.x_log {
        mesh.x_label_formatter(&log_label);
    }
    mesh.x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style((FAMILY, pt(7.0) as f64))
        .axis_desc_style((FAMILY, pt(8.0) as f64))
        .light_line_style(RGBColor(240, 240, 240).stroke_width(pt(0.3) as u32))
        .bold_line_style(RGBColor(222, 222, 222).stroke_width(pt(0.4) as u32))
        .axis_style(BLACK.stroke_width(pt(0.6) as u32))
        .set_all_tick_mark_size(pt(2.0))
        .x_labels(6)
        .y_labels(6)
        .draw()
        .map_err(e)?;
    for (k, s) in chart.series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let pix: Vec<(i32, i32)> = s.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()).map(|p| c.backend_coord(p)).collect();
        if s.scatter {
            for p in &pix {
                draw_marker(root, marker(k), *p, color).map_err(e)?;
            }
            continue;
        }
        draw_dashed(root, &pix, dash(k), color.stroke_width(line)).map_err(e)?;
        if let Some(errs) = &s.errors {
            let cap = pt(1.8);
            for (p, err) in s.points.iter().zip(errs) {
                let (lo, hi) = (c.backend_coord(&(p.0, p.1 - err)), c.backend_coord(&(p.0, p.1 + err)));
                let st = color.stroke_width(pt(0.6) as u32);
                root.draw(&PathElement::new(vec![lo, hi], st)).map_err(e)?;
                root.draw(&PathElement::new(vec![(lo.0 - cap, lo.1), (lo.0 + cap, lo.1)], st)).map_err(e)?;
                root.draw(&PathElement::new(vec![(hi.0 - cap, hi.1), (hi.0 + cap, hi.1)], st)).map_err(e)?;
            }
        }
        if markers {
            // At most about a dozen markers on a dense line.
            let every = (pix.len() / 12).max(1);
            for (i, p) in pix.iter().enumerate() {
                if i % every == 0 {
                    draw_marker(root, marker(k), *p, color).map_err(e)?;
                }
            }
        }
    }
    legend::record(|| {
        let (plot, o) = occupancy(&c);
        legend::Layout {
            title: chart.title.clone(),
            x_label: chart.x_label.clone(),
            y_label: chart.y_label.clone(),
            legend: placed.map(|p| p.0),
            plot,
            covered: placed.map_or(0, |(r, _)| o.covered(r, 0)),
            outside: placed.is_some_and(|p| p.1),
        }
    });
    if let Some(((x0, y0, _, _), _)) = placed {
        root.draw(&Rectangle::new([(x0, y0), (x0 + bw, y0 + bh)], WHITE.mix(0.9).filled())).map_err(e)?;
        root.draw(&Rectangle::new([(x0, y0), (x0 + bw, y0 + bh)], RGBColor(190, 190, 190).stroke_width(pt(0.4) as u32))).map_err(e)?;
        for (r, (k, s)) in labelled.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let y = y0 + pt(2.0) + row * r as i32 + row / 2;
            let (a, b) = ((x0 + pt(3.0), y), (x0 + pt(3.0) + sample, y));
            if !s.scatter {
                draw_dashed(root, &[a, b], dash(*k), color.stroke_width(line)).map_err(e)?;
            }
            if markers || s.scatter {
                draw_marker(root, marker(*k), ((a.0 + b.0) / 2, y), color).map_err(e)?;
            }
            root.draw(&Text::new(s.label.clone(), (b.0 + pt(3.0), y), font.clone())).map_err(e)?;
        }
    }
    Ok(())
}

/// A linear axis tick as plotters labels it by default (shortest decimal form).
fn format_tick(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// A tick of a log10 axis: the value 10^v, in a short form.
fn format_log_tick(v: f64) -> String {
    let x = 10f64.powf(v);
    if (0.01..100_000.0).contains(&x) { format_tick(float_round(x)) } else { format!("{x:.0e}") }
}

/// `x` rounded to 3 significant digits.
fn float_round(x: f64) -> f64 {
    let e = x.abs().log10().floor() as i32 - 2;
    let p = 10f64.powi(-e);
    (x * p).round() / p
}

/// What to draw.
#[derive(Debug, Clone, Copy)]
enum Figure<'a> {
    Chart(&'a Chart),
    Panels(&'a str, &'a [Chart], usize),
    Heat(&'a HeatMap),
}

impl Figure<'_> {
    fn title(&self) -> String {
        match self {
            Figure::Chart(c) => c.title.clone(),
            Figure::Panels(title, _, _) => title.to_string(),
            Figure::Heat(h) => h.title.clone(),
        }
    }

    /// Physical size \[in\].
    fn size_in(&self) -> (f64, f64) {
        match self {
            Figure::Chart(_) => (COLUMN_IN, 2.5),
            Figure::Heat(_) => (COLUMN_IN, 2.7),
            Figure::Panels(_, cs, cols) => {
                let rows = cs.len().div_ceil(*cols);
                let w = if *cols == 1 { COLUMN_IN } else { PAGE_IN };
                (w, 2.3 * rows as f64 + 0.05)
            }
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let e = |x: DrawError<DB>| Error::Input(format!("cannot draw a figure: {x:?}"));
        root.fill(&WHITE).map_err(e)?;
        match self {
            Figure::Chart(c) => draw_chart(&root, &root, c, None)?,
            Figure::Heat(h) => draw_heat(&root, h)?,
            Figure::Panels(_, cs, cols) => {
                let rows = cs.len().div_ceil(*cols);
                for (k, (area, chart)) in root.split_evenly((rows, *cols)).iter().zip(cs.iter()).enumerate() {
                    let letter = (b'a' + k as u8) as char;
                    draw_chart(&root, area, chart, Some(&format!("({letter}) {}", chart.title)))?;
                }
            }
        }
        root.present().map_err(e)?;
        Ok(())
    }
}

/// The SVG of a figure, declared at its physical size, with its title.
fn svg_of(fig: &Figure) -> Result<String> {
    register_font();
    let (w_in, h_in) = fig.size_in();
    let size = ((w_in * 96.0 * SCALE).round() as u32, (h_in * 96.0 * SCALE).round() as u32);
    let mut svg = String::new();
    fig.draw(SVGBackend::with_string(&mut svg, size).into_drawing_area())?;
    let head = format!(r#"<svg width="{}" height="{}" "#, size.0, size.1);
    let title = fig.title().replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    let svg = svg.replacen(&head, &format!(r#"<svg width="{w_in}in" height="{h_in}in" "#), 1);
    // The title element goes right after the opening tag.
    Ok(match svg.find('>') {
        Some(i) => format!("{}>\n<title>{title}</title>{}", &svg[..i], &svg[i + 1..]),
        None => svg,
    })
}

#[cfg(feature = "print")]
fn usvg_tree(svg: &str) -> Result<resvg::usvg::Tree> {
    let mut opt = resvg::usvg::Options::default();
    let db = opt.fontdb_mut();
    db.load_font_data(FONT.to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    resvg::usvg::Tree::from_str(svg, &opt).map_err(|e| Error::Input(format!("cannot read the figure's SVG: {e}")))
}

/// The PNG of an SVG at [`PNG_DPI`].
#[cfg(feature = "print")]
fn png_of(svg: &str, _fig: &Figure) -> Result<Vec<u8>> {
    let tree = usvg_tree(svg)?;
    // usvg sizes the tree in CSS pixels (96 per inch).
    let k = PNG_DPI / 96.0;
    let size = tree.size();
    let (w, h) = ((size.width() as f64 * k).round() as u32, (size.height() as f64 * k).round() as u32);
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).ok_or_else(|| Error::Input("cannot allocate the figure's bitmap".into()))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(&tree, resvg::tiny_skia::Transform::from_scale(k as f32, k as f32), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| Error::Input(format!("cannot encode the PNG: {e}")))
}

/// The PNG from plotters' own bitmap backend (without the `print` feature).
#[cfg(not(feature = "print"))]
fn png_of(_svg: &str, fig: &Figure) -> Result<Vec<u8>> {
    let (w_in, h_in) = fig.size_in();
    let size = ((w_in * 96.0 * SCALE).round() as u32, (h_in * 96.0 * SCALE).round() as u32);
    let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
    fig.draw(BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area())?;
    let img = image::RgbImage::from_raw(size.0, size.1, rgb).ok_or_else(|| Error::Input("the bitmap has the wrong size".into()))?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageOutputFormat::Png)
        .map_err(|e| Error::Input(format!("cannot encode the PNG: {e}")))?;
    Ok(png)
}

#[cfg(feature = "print")]
fn pdf_of(svg: &str) -> Result<Option<Vec<u8>>> {
    let tree = usvg_tree(svg)?;
    svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), svg2pdf::PageOptions::default())
        .map(Some)
        .map_err(|e| Error::Input(format!("cannot write the figure's PDF: {e}")))
}

#[cfg(not(feature = "print"))]
fn pdf_of(_svg: &str) -> Result<Option<Vec<u8>>> {
    Ok(None)
}

/// Writes `<base>.svg`, `<base>.png` and (with `print`) `<base>.pdf`; returns the file names.
fn write_figure(fig: &Figure, base: &Path) -> Result<Vec<String>> {
    let svg = svg_of(fig)?;
    let png = png_of(&svg, fig)?;
    let pdf = pdf_of(&svg)?;
    write_atomic(&base.with_extension("svg"), svg.as_bytes())?;
    write_atomic(&base.with_extension("png"), &png)?;
    let name = |ext: &str| base.with_extension(ext).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let mut files = vec![name("svg"), name("png")];
    if let Some(pdf) = pdf {
        write_atomic(&base.with_extension("pdf"), &pdf)?;
        files.push(name("pdf"));
    }
    Ok(files)
}

/// Renders `chart` (one column wide); returns the file names (SVG, PNG, PDF).
pub fn render(chart: &Chart, base: &Path) -> Result<Vec<String>> {
    write_figure(&Figure::Chart(chart), base)
}

/// Renders `charts` as a grid of panels (a), (b), … with `columns` per row (full text width, or
/// one column for a single column), under the figure's `title` (the SVG's title).
pub fn render_panels(title: &str, charts: &[Chart], columns: usize, base: &Path) -> Result<Vec<String>> {
    if charts.is_empty() || columns == 0 {
        return Err(Error::Input("a panel figure needs at least one chart and one column".into()));
    }
    write_figure(&Figure::Panels(title, charts, columns), base)
}

/// Renders a heat map with its colour bar.
pub fn render_heat(map: &HeatMap, base: &Path) -> Result<Vec<String>> {
    if map.xs.is_empty() || map.ys.is_empty() {
        return Err(Error::Input(format!("the heat map `{}` has no cells", map.title)));
    }
    write_figure(&Figure::Heat(map), base)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_figure_declares_its_physical_size_and_title() {
        let chart = Chart::new("a <test>", "x [m]", "y [m]", vec![Series::new("s", vec![(0.0, 0.0), (1.0, 1.0)])]);
        let svg = svg_of(&Figure::Chart(&chart)).unwrap();
        assert!(svg.starts_with(r#"<svg width="3.5in" height="2.5in" viewBox="0 0 1344 960""#), "{}", &svg[..120]);
        assert!(svg.contains("<title>a &lt;test&gt;</title>"));
    }

    #[cfg(feature = "print")]
    #[test]
    fn the_png_is_anti_aliased_at_print_resolution_and_the_pdf_is_vector() {
        let dir = tempfile::tempdir().unwrap();
        let pts: Vec<(f64, f64)> = (0..400).map(|i| (i as f64 * 0.01, (i as f64 * 0.03).sin())).collect();
        let chart = Chart::new("sine", "t [s]", "ε_x [m]", vec![Series::new("one curve", pts)]);
        let files = render(&chart, &dir.path().join("f")).unwrap();
        assert_eq!(files, ["f.svg", "f.png", "f.pdf"]);
        let img = image::open(dir.path().join("f.png")).unwrap().to_rgb8();
        assert_eq!((img.width(), img.height()), ((COLUMN_IN * PNG_DPI) as u32, (2.5 * PNG_DPI) as u32));
        // Along the curve, anti-aliasing blends the line colour into white: count the distinct
        // colours of the image (a non-anti-aliased rendering has about ten: the line, the
        // grid greys, black and white).
        let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
        colours.sort_unstable();
        colours.dedup();
        assert!(colours.len() > 200, "{} distinct colours", colours.len());
        let pdf = std::fs::read(dir.path().join("f.pdf")).unwrap();
        assert!(pdf.starts_with(b"%PDF-"), "a PDF");
    }
}
