//! Where a chart's legend goes: never over the data.
//!
//! The plotted data (lines sampled along their segments, markers, error bars) are marked on a
//! grid over the plotting area. The legend takes the chart's preferred corner if its box covers
//! no marked cell, else the first free place of the other corners and the middle of the top and
//! bottom edges; when every place covers data, the chart is drawn narrower (or lower) and the
//! legend goes outside the plotting area, beside it (or above it).

use std::sync::Mutex;

use super::Legend;

/// A rectangle in drawing units: (x0, y0, x1, y1), x0 ≤ x1 and y0 ≤ y1.
pub type Rect = (i32, i32, i32, i32);

/// The plotted data of a chart, on a grid of square cells over its plotting area.
#[derive(Debug, Clone)]
pub(super) struct Occupancy {
    bounds: Rect,
    cell: i32,
    width: usize,
    cells: Vec<bool>,
}

impl Occupancy {
    /// An empty grid of `cell`-unit cells over `bounds`.
    pub(super) fn new(bounds: Rect, cell: i32) -> Self {
        let cell = cell.max(1);
        let width = ((bounds.2 - bounds.0) / cell + 1).max(1) as usize;
        let height = ((bounds.3 - bounds.1) / cell + 1).max(1) as usize;
        Self { bounds, cell, width, cells: vec![false; width * height] }
    }

    fn index(&self, (x, y): (i32, i32)) -> Option<usize> {
        let (x0, y0, x1, y1) = self.bounds;
        if x < x0 || x > x1 || y < y0 || y > y1 {
            return None;
        }
        Some(((y - y0) / self.cell) as usize * self.width + ((x - x0) / self.cell) as usize)
    }

    /// Marks a point and the cells within `radius` of it (a marker's extent).
    pub(super) fn point(&mut self, (x, y): (i32, i32), radius: i32) {
        let step = self.cell.max(1);
        let mut dy = -radius;
        loop {
            let mut dx = -radius;
            loop {
                if let Some(i) = self.index((x + dx, y + dy)) {
                    self.cells[i] = true;
                }
                if dx >= radius {
                    break;
                }
                dx = (dx + step).min(radius);
            }
            if dy >= radius {
                break;
            }
            dy = (dy + step).min(radius);
        }
    }

    /// Marks the segment from `a` to `b`, sampled at half a cell.
    pub(super) fn segment(&mut self, a: (i32, i32), b: (i32, i32)) {
        let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
        let n = ((dx.hypot(dy) / (0.5 * self.cell as f64)).ceil() as usize).max(1);
        // Far outside the grid, a long segment is not sampled where it cannot be seen.
        let (x0, y0, x1, y1) = self.bounds;
        if a.0.max(b.0) < x0 || a.0.min(b.0) > x1 || a.1.max(b.1) < y0 || a.1.min(b.1) > y1 {
            return;
        }
        for k in 0..=n {
            let u = k as f64 / n as f64;
            let p = ((a.0 as f64 + u * dx).round() as i32, (a.1 as f64 + u * dy).round() as i32);
            if let Some(i) = self.index(p) {
                self.cells[i] = true;
            }
        }
    }

    /// The marked cells inside `r` grown by `clearance` on every side.
    pub(super) fn covered(&self, r: Rect, clearance: i32) -> usize {
        let (x0, y0, x1, y1) = (r.0 - clearance, r.1 - clearance, r.2 + clearance, r.3 + clearance);
        let (bx0, by0, bx1, by1) = self.bounds;
        let (x0, y0, x1, y1) = (x0.max(bx0), y0.max(by0), x1.min(bx1), y1.min(by1));
        if x0 > x1 || y0 > y1 {
            return 0;
        }
        let (i0, i1) = (((x0 - bx0) / self.cell) as usize, ((x1 - bx0) / self.cell) as usize);
        let (j0, j1) = (((y0 - by0) / self.cell) as usize, ((y1 - by0) / self.cell) as usize);
        (j0..=j1).map(|j| (i0..=i1).filter(|i| self.cells[j * self.width + i]).count()).sum()
    }
}

/// The places a legend box of `size` may take inside the plotting area `plot`, `inset` from its
/// edges: `preferred` first, then the other corners, then the middle of the top and bottom.
pub(super) fn candidates(plot: Rect, (w, h): (i32, i32), inset: i32, preferred: Legend) -> Vec<Rect> {
    let (px0, py0, px1, py1) = plot;
    let at = |x: i32, y: i32| (x, y, x + w, y + h);
    let corner = |l: Legend| match l {
        Legend::UpperRight | Legend::None => at(px1 - w - inset, py0 + inset),
        Legend::LowerRight => at(px1 - w - inset, py1 - h - inset),
        Legend::UpperLeft => at(px0 + inset, py0 + inset),
        Legend::LowerLeft => at(px0 + inset, py1 - h - inset),
    };
    let mut out = vec![corner(preferred)];
    for l in [Legend::UpperRight, Legend::UpperLeft, Legend::LowerRight, Legend::LowerLeft] {
        if l != preferred {
            out.push(corner(l));
        }
    }
    let mid = (px0 + px1 - w) / 2;
    out.push(at(mid, py0 + inset));
    out.push(at(mid, py1 - h - inset));
    out.retain(|r| r.0 >= px0 && r.2 <= px1 && r.1 >= py0 && r.3 <= py1);
    out
}

/// Where one chart's legend went.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// The chart's title.
    pub title: String,
    /// The x-axis label.
    pub x_label: String,
    /// The y-axis label.
    pub y_label: String,
    /// The legend box (None: the chart has no legend).
    pub legend: Option<Rect>,
    /// The plotting area.
    pub plot: Rect,
    /// The cells of plotted data the legend box covers (0 on every figure iwmsim draws).
    pub covered: usize,
    /// The legend is outside the plotting area (every place inside covered data).
    pub outside: bool,
}

static CAPTURED: Mutex<Option<Vec<Layout>>> = Mutex::new(None);

/// Records the layout `layout` computes, while [`capture`] runs; outside a capture (every
/// figure a user draws) it is not computed.
pub(super) fn record(layout: impl FnOnce() -> Layout) {
    if !CAPTURED.lock().is_ok_and(|c| c.is_some()) {
        return;
    }
    let layout = layout();
    if let Ok(mut c) = CAPTURED.lock()
        && let Some(v) = c.as_mut()
    {
        v.push(layout);
    }
}

/// Runs `f` and returns, beside its result, the layout of every chart drawn meanwhile (on any
/// thread): how tests check that no legend lies over the data of a real figure. One capture at a
/// time per process.
#[doc(hidden)]
pub fn capture<R>(f: impl FnOnce() -> R) -> (R, Vec<Layout>) {
    *CAPTURED.lock().unwrap_or_else(|e| e.into_inner()) = Some(Vec::new());
    let r = f();
    let layouts = CAPTURED.lock().unwrap_or_else(|e| e.into_inner()).take().unwrap_or_default();
    (r, layouts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A segment through a box marks cells inside it (hand geometry: the diagonal of a 100-unit
    /// square crosses the box [40, 60]²); one beside it marks none.
    #[test]
    fn a_segment_marks_the_cells_it_crosses() {
        let mut o = Occupancy::new((0, 0, 100, 100), 5);
        o.segment((0, 0), (100, 100));
        assert!(o.covered((40, 40, 60, 60), 0) >= 4);
        assert_eq!(o.covered((60, 0, 100, 30), 0), 0);
        assert!(o.covered((60, 0, 100, 30), 35) > 0, "within the clearance");
        let mut p = Occupancy::new((0, 0, 100, 100), 5);
        p.point((50, 50), 6);
        assert!(p.covered((54, 54, 60, 60), 0) > 0 && p.covered((70, 70, 90, 90), 0) == 0);
    }

    /// The preferred corner comes first, every candidate lies inside the plotting area.
    #[test]
    fn the_candidates_start_at_the_preferred_corner_and_stay_inside() {
        let plot = (100, 50, 1100, 850);
        let c = candidates(plot, (200, 100), 10, Legend::LowerLeft);
        assert_eq!(c[0], (110, 740, 310, 840));
        assert_eq!(c.len(), 6);
        assert!(c.iter().all(|r| r.0 >= 100 && r.2 <= 1100 && r.1 >= 50 && r.3 <= 850));
        assert!(candidates(plot, (2000, 100), 10, Legend::UpperRight).is_empty(), "a box wider than the plot fits nowhere");
    }
}
