//! The heat map: cells on a regular grid in viridis, a colour bar, and an optional marked point.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{DrawError, FAMILY, pt};
use crate::error::{Error, Result};

/// A heat map on a regular grid, with a colour bar and an optional marked point.
#[derive(Debug, Clone)]
pub struct HeatMap {
    /// What it shows.
    pub title: String,
    /// x-axis label with its unit.
    pub x_label: String,
    /// y-axis label with its unit.
    pub y_label: String,
    /// The colour bar's label with its unit.
    pub z_label: String,
    /// Cell centres along x (ascending, evenly spaced).
    pub xs: Vec<f64>,
    /// Cell centres along y (ascending, evenly spaced).
    pub ys: Vec<f64>,
    /// `z[j][i]` at (xs\[i\], ys\[j\]); NaN for a cell without a value (drawn grey).
    pub z: Vec<Vec<f64>>,
    /// A point to mark, with its label.
    pub mark: Option<(f64, f64, String)>,
}

/// Viridis at `u` ∈ \[0, 1\] (eleven anchors of the matplotlib map, linearly interpolated).
fn viridis(u: f64) -> RGBColor {
    const V: [(u8, u8, u8); 11] = [
        (68, 1, 84),
        (72, 36, 117),
        (65, 68, 135),
        (53, 95, 141),
        (42, 120, 142),
        (33, 145, 140),
        (34, 168, 132),
        (68, 191, 112),
        (122, 209, 81),
        (189, 223, 38),
        (253, 231, 37),
    ];
    let x = u.clamp(0.0, 1.0) * 10.0;
    let i = (x.floor() as usize).min(9);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (V[i], V[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

pub(super) fn draw_heat<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, map: &HeatMap) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawError<DB>| Error::Input(format!("cannot draw `{}`: {x:?}", map.title));
    let (w, _) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally(w as i32 - pt(58.0));
    let half = |v: &[f64]| if v.len() > 1 { 0.5 * (v[1] - v[0]) } else { 0.5 };
    let (hx, hy) = (half(&map.xs), half(&map.ys));
    let (x0, x1) = (map.xs[0] - hx, map.xs[map.xs.len() - 1] + hx);
    let (y0, y1) = (map.ys[0] - hy, map.ys[map.ys.len() - 1] + hy);
    let finite = || map.z.iter().flatten().copied().filter(|v| v.is_finite());
    let (zmin, zmax) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let (zmin, zmax) = if zmin.is_finite() && zmax > zmin { (zmin, zmax) } else { (0.0, 1.0) };
    let mut c = ChartBuilder::on(&main)
        .margin(pt(3.0))
        .x_label_area_size(pt(24.0))
        .y_label_area_size(pt(30.0))
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    c.configure_mesh()
        .disable_mesh()
        .x_desc(&map.x_label)
        .y_desc(&map.y_label)
        .label_style((FAMILY, pt(7.0) as f64))
        .axis_desc_style((FAMILY, pt(8.0) as f64))
        .axis_style(BLACK.stroke_width(pt(0.6) as u32))
        .set_all_tick_mark_size(pt(2.0))
        .draw()
        .map_err(e)?;
    for (j, &y) in map.ys.iter().enumerate() {
        for (i, &x) in map.xs.iter().enumerate() {
            let v = map.z.get(j).and_then(|r| r.get(i)).copied().unwrap_or(f64::NAN);
            let color = if v.is_finite() { viridis((v - zmin) / (zmax - zmin)) } else { RGBColor(200, 200, 200) };
            // In drawing units, each cell overlapping its neighbours by a hair: no anti-aliased
            // seams between cells.
            let (a, b) = (c.backend_coord(&(x - hx, y + hy)), c.backend_coord(&(x + hx, y - hy)));
            root.draw(&Rectangle::new([(a.0 - 1, a.1 - 1), (b.0 + 1, b.1 + 1)], color.filled())).map_err(e)?;
        }
    }
    if let Some((mx, my, label)) = &map.mark {
        let p = c.backend_coord(&(*mx, *my));
        let r = pt(3.5);
        for (st, grow) in [(WHITE.stroke_width(pt(2.2) as u32), 1), (BLACK.stroke_width(pt(0.9) as u32), 1)] {
            root.draw(&PathElement::new(vec![(p.0 - r * grow, p.1 - r * grow), (p.0 + r * grow, p.1 + r * grow)], st)).map_err(e)?;
            root.draw(&PathElement::new(vec![(p.0 - r * grow, p.1 + r * grow), (p.0 + r * grow, p.1 - r * grow)], st)).map_err(e)?;
        }
        let font = (FAMILY, pt(7.0) as f64).into_font().color(&BLACK);
        let size = root.estimate_text_size(label, &font).unwrap_or((0, 0));
        let (w, h) = (size.0 as i32, size.1 as i32);
        let plot = c.plotting_area().get_pixel_range();
        // Beside the mark, inside the plot: to its left near the right edge, below it near the top.
        let x = if p.0 + r + pt(2.0) + w < plot.0.end { p.0 + r + pt(2.0) } else { p.0 - r - pt(2.0) - w };
        let y = if p.1 - r - pt(1.0) - h > plot.1.start { p.1 - r - pt(1.0) - h } else { p.1 + r + pt(1.0) };
        let text_at = (x, y);
        root.draw(&Rectangle::new(
            [(text_at.0 - pt(1.0), text_at.1 - pt(1.0)), (text_at.0 + size.0 as i32 + pt(1.0), text_at.1 + size.1 as i32 + pt(1.0))],
            WHITE.mix(0.85).filled(),
        ))
        .map_err(e)?;
        root.draw(&Text::new(label.clone(), text_at, font)).map_err(e)?;
    }
    // The colour bar.
    let mut b = ChartBuilder::on(&bar)
        .margin_top(pt(3.0))
        .margin_bottom(pt(24.0) + pt(3.0))
        .margin_left(pt(4.0))
        .margin_right(pt(2.0))
        .y_label_area_size(pt(0.0))
        .right_y_label_area_size(pt(38.0))
        .build_cartesian_2d(0.0..1.0, zmin..zmax)
        .map_err(e)?
        .set_secondary_coord(0.0..1.0, zmin..zmax);
    let steps = 64;
    for k in 0..steps {
        let (lo, hi) = (zmin + (zmax - zmin) * k as f64 / steps as f64, zmin + (zmax - zmin) * (k + 1) as f64 / steps as f64);
        let (p0, p1) = (b.backend_coord(&(0.0, hi)), b.backend_coord(&(1.0, lo)));
        root.draw(&Rectangle::new([(p0.0, p0.1 - 1), (p1.0, p1.1 + 1)], viridis((k as f64 + 0.5) / steps as f64).filled())).map_err(e)?;
    }
    b.configure_secondary_axes()
        .y_desc(&map.z_label)
        .label_style((FAMILY, pt(7.0) as f64))
        .axis_desc_style((FAMILY, pt(8.0) as f64))
        .axis_style(BLACK.stroke_width(pt(0.6) as u32))
        .set_all_tick_mark_size(pt(2.0))
        .x_labels(0)
        .y_labels(6)
        .draw()
        .map_err(e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_viridis_ends_are_matplotlib_s() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 145, 140));
    }
}
