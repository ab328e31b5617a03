//! Flight plots (the thesis's figures 5.2–5.23), as PNG and SVG.
//!
//! The data model is deliberately plain — named series over an x axis — so
//! the plotting knows nothing of plants or controllers. PNG text is rendered
//! with an embedded DejaVu Sans Mono (no system fonts needed on a fresh
//! machine) through [`Crisp`], which places each glyph at its own left
//! bearing: plotters' `ab_glyph` text drawing puts every glyph's ink box at
//! the pen position, so narrow glyphs (`.`, `-`, `1`) sit at the left of
//! their cell and numbers read "150. 0", "- 0. 2". SVG text is left to the
//! viewer.
use std::{error::Error, path::Path, sync::Once};

use ab_glyph::{Font as _, FontRef, ScaleFont as _};
use plotters::{coord::Shift, prelude::*, style::FontStyle};
use plotters_backend::{
    text_anchor::{HPos, VPos},
    BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind,
};

const FONT: &[u8] = include_bytes!("../assets/DejaVuSansMono.ttf");
pub(crate) const FAMILY: &str = "sans-serif";
pub(crate) const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),  // blue: flown
    RGBColor(214, 39, 40),   // red: reference
    RGBColor(44, 160, 44),   // green
    RGBColor(148, 103, 189), // purple
];

/// Line colours of the runs (colour-blind safe: Okabe–Ito), reference black.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
];
pub const REFERENCE: RGBColor = RGBColor(0, 0, 0);
const LIMIT: RGBColor = RGBColor(150, 150, 150);
const GRID: RGBColor = RGBColor(225, 225, 225);

/// How a line is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pen {
    pub color: RGBColor,
    pub width: u32,
    pub dashed: bool,
}

impl Pen {
    /// A flown line: solid, 2 px, drawn over the reference.
    pub fn flown(i: usize) -> Pen {
        Pen {
            color: PALETTE[i % PALETTE.len()],
            width: 2,
            dashed: false,
        }
    }

    /// The reference: thin black dashes, drawn first.
    pub fn reference() -> Pen {
        Pen {
            color: REFERENCE,
            width: 1,
            dashed: true,
        }
    }
}

/// One line: points (x, y) and its pen.
pub struct Series {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub pen: Pen,
}

/// One stacked sub-plot.
pub struct Panel {
    /// Axis title with unit, e.g. "north [m]".
    pub y_label: String,
    /// Drawn in order: put references first so flown lines lie on top.
    pub series: Vec<Series>,
    /// Horizontal limit lines (actuator limits), grey dashes, labelled.
    pub limits: Vec<f64>,
}

/// A legend entry of a figure (drawn above the panels, off the data).
pub struct Entry {
    pub label: String,
    pub pen: Pen,
}

/// A figure of stacked panels sharing the x axis.
pub struct Figure {
    pub title: String,
    /// Second title line: verdict and environment.
    pub subtitle: String,
    pub x_label: String,
    pub legend: Vec<Entry>,
    pub panels: Vec<Panel>,
}

/// A path in space, points as (north, east, h) [m].
pub struct Track {
    pub points: Vec<[f64; 3]>,
    pub pen: Pen,
}

/// A top view (north up) and an altitude profile of several tracks.
pub struct PathFigure {
    pub title: String,
    pub subtitle: String,
    pub legend: Vec<Entry>,
    pub tracks: Vec<Track>,
}

type Result<T> = std::result::Result<T, Box<dyn Error>>;

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Registration only fails for a corrupt font, which include_bytes! rules out.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

pub(crate) fn boxed<E: Error + Send + Sync + 'static>(e: E) -> Box<dyn Error> {
    Box::new(e)
}

/// A bitmap backend whose text is laid out glyph by glyph at the glyphs'
/// own bearings (see the module doc); everything else is the bitmap's.
pub struct Crisp<'a> {
    inner: BitMapBackend<'a>,
    font: FontRef<'static>,
}

impl<'a> Crisp<'a> {
    pub fn new(path: &'a Path, size: (u32, u32)) -> Crisp<'a> {
        Crisp {
            inner: BitMapBackend::new(path, size),
            // The embedded font is valid (include_bytes!); parse failure is impossible.
            font: FontRef::try_from_slice(FONT).expect("embedded DejaVu Sans Mono"),
        }
    }
}

impl DrawingBackend for Crisp<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: plotters_backend::BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: plotters_backend::BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: plotters_backend::BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        // The same layout box as plotters' own estimate, so anchoring and
        // the space it reserves for labels agree.
        let ((min_x, min_y), (max_x, max_y)) = style
            .layout_box(text)
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let font = self.font.as_scaled(style.size() as f32);
        // Baseline: digits centred in the layout box.
        let cap = font
            .outline_glyph(font.scaled_glyph('0'))
            .map_or(0.7 * style.size() as f32, |g| -g.px_bounds().min.y);
        let baseline = 0.5 * (height as f32 + cap);
        let trans = style.transform();
        let (w, h) = self.get_size();
        let mut pixels = Vec::new();
        let mut pen = 0f32;
        let mut prev = None;
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                pen += font.kern(p, id);
            }
            prev = Some(id);
            let glyph = id.with_scale_and_position(font.scale(), ab_glyph::point(pen, baseline));
            if let Some(outline) = font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                outline.draw(|x, y, cov| {
                    pixels.push((b.min.x as i32 + x as i32, b.min.y as i32 + y as i32, cov));
                });
            }
            pen += font.h_advance(id);
        }
        for (x, y, cov) in pixels {
            let (x, y) = trans.transform(x + dx - min_x, y + dy - min_y);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 && cov > 0.0 {
                let c = BackendColor {
                    alpha: color.alpha * f64::from(cov.min(1.0)),
                    rgb: color.rgb,
                };
                self.inner.draw_pixel((x, y), c)?;
            }
        }
        Ok(())
    }
}

/// Tick labels: as many decimals as the tick spacing needs, no "-0".
pub fn tick_label(v: f64, span: f64) -> String {
    let step = nice_step(span / 6.0);
    // The decimals the spacing needs, or more when the tick itself needs
    // them (plotters may space ticks finer than the estimate).
    let tol = 1e-5 * span.abs().max(f64::MIN_POSITIVE);
    let own = (0..9)
        .find(|&d| {
            let p = 10f64.powi(d);
            ((v * p).round() / p - v).abs() < tol
        })
        .unwrap_or(9) as usize;
    let decimals = ((-step.log10().floor()).max(0.0) as usize).max(own);
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        // -0, -0.00 → 0, 0.00
        return s.trim_start_matches('-').to_string();
    }
    s
}

/// 1, 2 or 5 × 10^k at or above `x`.
fn nice_step(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    p * if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    }
}

/// Range of finite values with a 5 % margin and at least `min_span`.
fn range(values: impl Iterator<Item = f64>, min_span: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = (hi - lo)
        .max(min_span)
        .max(1e-9 * (1.0 + lo.abs().max(hi.abs())));
    let mid = 0.5 * (lo + hi);
    let half = 0.5 * span * 1.08;
    (mid - half, mid + half)
}

/// Writes `<stem>.png` and `<stem>.svg` of stacked panels.
pub fn write_figure(stem: &Path, figure: &Figure) -> Result<()> {
    register_font();
    let size = (1100, 230 * figure.panels.len().max(1) as u32 + 110);
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_figure(Crisp::new(&png, size).into_drawing_area(), figure)?;
    draw_figure(SVGBackend::new(&svg, size).into_drawing_area(), figure)?;
    Ok(())
}

/// Writes `<stem>.png` and `<stem>.svg` of a top view and altitude profile.
pub fn write_path(stem: &Path, figure: &PathFigure) -> Result<()> {
    register_font();
    let size = (1500, 760);
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_path(Crisp::new(&png, size).into_drawing_area(), figure)?;
    draw_path(SVGBackend::new(&svg, size).into_drawing_area(), figure)?;
    Ok(())
}

/// Title, subtitle and legend across the top; returns the area below.
fn header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    legend: &[Entry],
) -> Result<DrawingArea<DB, Shift>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(boxed)?;
    let (w, _) = root.dim_in_pixel();
    let center = |size: u32| {
        TextStyle::from((FAMILY, size).into_font()).pos(plotters::style::text_anchor::Pos::new(
            HPos::Center,
            VPos::Top,
        ))
    };
    root.draw(&Text::new(title.to_string(), (w as i32 / 2, 8), center(20)))
        .map_err(boxed)?;
    root.draw(&Text::new(
        subtitle.to_string(),
        (w as i32 / 2, 36),
        center(15).color(&RGBColor(60, 60, 60)),
    ))
    .map_err(boxed)?;
    // Legend: centred rows (wrapped to the width), each entry a line
    // sample and its label; the 14 px monospace glyphs are 8.4 px wide.
    let label_style = TextStyle::from((FAMILY, 14).into_font());
    let widths: Vec<i32> = legend
        .iter()
        .map(|e| 36 + (8.4 * e.label.chars().count() as f64).ceil() as i32 + 28)
        .collect();
    let mut rows: Vec<Vec<usize>> = vec![vec![]];
    let mut used = 0;
    for (i, &wd) in widths.iter().enumerate() {
        let row = rows.last_mut().expect("at least one row");
        if !row.is_empty() && used + wd > w as i32 - 40 {
            rows.push(vec![i]);
            used = wd;
        } else {
            row.push(i);
            used += wd;
        }
    }
    for (r, row) in rows.iter().enumerate() {
        let total: i32 = row.iter().map(|&i| widths[i]).sum();
        let mut x = (w as i32 - total) / 2;
        let y = 66 + 22 * r as i32;
        for &i in row {
            let e = &legend[i];
            let style = e.pen.color.stroke_width(e.pen.width.max(2));
            if e.pen.dashed {
                for (a, b) in [(0, 8), (13, 21), (26, 30)] {
                    root.draw(&PathElement::new(vec![(x + a, y), (x + b, y)], style))
                        .map_err(boxed)?;
                }
            } else {
                root.draw(&PathElement::new(vec![(x, y), (x + 30, y)], style))
                    .map_err(boxed)?;
            }
            root.draw(&Text::new(
                e.label.clone(),
                (x + 36, y - 8),
                label_style.clone(),
            ))
            .map_err(boxed)?;
            x += widths[i];
        }
    }
    let top = 84 + 22 * (rows.len() as u32 - 1);
    Ok(root.margin(top, 0, 0, 0))
}

fn draw_series<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    points: Vec<(f64, f64)>,
    pen: Pen,
) -> Result<()>
where
    DB::ErrorType: 'static,
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let style = pen.color.stroke_width(pen.width);
    if pen.dashed {
        chart
            .draw_series(DashedLineSeries::new(points, 6, 4, style))
            .map_err(boxed)?;
    } else {
        chart
            .draw_series(LineSeries::new(points, style))
            .map_err(boxed)?;
    }
    Ok(())
}

fn finite_points(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter()
        .zip(y)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .collect()
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &Figure) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let body = header(&root, &figure.title, &figure.subtitle, &figure.legend)?;
    let areas = body.split_evenly((figure.panels.len().max(1), 1));
    let (x0, x1) = range(
        figure
            .panels
            .iter()
            .flat_map(|p| p.series.iter().flat_map(|s| s.x.iter().copied())),
        0.0,
    );
    let x1 = x1.max(x0 + 1e-9);
    // The time axis starts where the data starts (no margin before t = 0).
    let x_lo = figure
        .panels
        .iter()
        .flat_map(|p| p.series.iter().flat_map(|s| s.x.first().copied()))
        .fold(f64::INFINITY, f64::min);
    let x_hi = figure
        .panels
        .iter()
        .flat_map(|p| p.series.iter().flat_map(|s| s.x.last().copied()))
        .fold(f64::NEG_INFINITY, f64::max);
    let (x0, x1) = if x_lo.is_finite() && x_hi > x_lo {
        (x_lo, x_hi)
    } else {
        (x0, x1)
    };
    for (area, panel) in areas.iter().zip(&figure.panels) {
        let all = panel
            .series
            .iter()
            .flat_map(|s| s.y.iter().copied())
            .chain(panel.limits.iter().copied());
        let (y0, y1) = range(all, 1e-6);
        let mut chart = ChartBuilder::on(area)
            .margin_left(10)
            .margin_right(30)
            .margin_top(6)
            .margin_bottom(4)
            .x_label_area_size(42)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(boxed)?;
        let (xs, ys) = (x1 - x0, y1 - y0);
        chart
            .configure_mesh()
            .x_desc(figure.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style((FAMILY, 13))
            .axis_desc_style((FAMILY, 15))
            .x_label_formatter(&|v| tick_label(*v, xs))
            .y_label_formatter(&|v| tick_label(*v, ys))
            .x_labels(12)
            .y_labels(6)
            .light_line_style(WHITE)
            .bold_line_style(GRID)
            .draw()
            .map_err(boxed)?;
        for &limit in &panel.limits {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, limit), (x1, limit)],
                    3,
                    3,
                    LIMIT.stroke_width(1),
                ))
                .map_err(boxed)?;
        }
        for series in &panel.series {
            draw_series(&mut chart, finite_points(&series.x, &series.y), series.pen)?;
        }
    }
    root.present().map_err(boxed)?;
    Ok(())
}

/// Cumulative horizontal distance along a track [m].
fn ground_distance(points: &[[f64; 3]]) -> Vec<f64> {
    let mut d = 0.0;
    let mut out = Vec::with_capacity(points.len());
    let mut prev: Option<&[f64; 3]> = None;
    for p in points {
        if let Some(q) = prev {
            let step = (p[0] - q[0]).hypot(p[1] - q[1]);
            if step.is_finite() {
                d += step;
            }
        }
        out.push(d);
        prev = Some(p);
    }
    out
}

fn draw_markers<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    start: (f64, f64),
    end: (f64, f64),
    color: RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    chart
        .draw_series(std::iter::once(Circle::new(start, 6, color.filled())))
        .map_err(boxed)?;
    chart
        .draw_series(std::iter::once(Circle::new(
            start,
            6,
            BLACK.stroke_width(1),
        )))
        .map_err(boxed)?;
    chart
        .draw_series(std::iter::once(
            EmptyElement::at(end) + Rectangle::new([(-6, -6), (6, 6)], color.filled()),
        ))
        .map_err(boxed)?;
    chart
        .draw_series(std::iter::once(
            EmptyElement::at(end) + Rectangle::new([(-6, -6), (6, 6)], BLACK.stroke_width(1)),
        ))
        .map_err(boxed)?;
    Ok(())
}

fn draw_path<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &PathFigure) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let mut legend: Vec<Entry> = figure
        .legend
        .iter()
        .map(|e| Entry {
            label: e.label.clone(),
            pen: e.pen,
        })
        .collect();
    legend.push(Entry {
        label: "● start  ■ end".into(),
        pen: Pen {
            color: WHITE,
            width: 1,
            dashed: false,
        },
    });
    let body = header(&root, &figure.title, &figure.subtitle, &legend)?;
    let (w, h) = body.dim_in_pixel();
    let (left, right) = body.split_horizontally(w * 47 / 100);
    let finite = |p: &&[f64; 3]| p.iter().all(|v| v.is_finite());
    let all = || {
        figure
            .tracks
            .iter()
            .flat_map(|t| t.points.iter().filter(finite))
    };

    // Top view, north up, one metre the same length on both axes.
    let (label_x, label_y, margin) = (50u32, 90u32, 20u32);
    let plot_w = (w * 47 / 100).saturating_sub(label_y + 2 * margin).max(10) as f64;
    let plot_h = h.saturating_sub(label_x + 2 * margin + 30).max(10) as f64;
    let (mut e0, mut e1) = range(all().map(|p| p[1]), 10.0);
    let (mut n0, mut n1) = range(all().map(|p| p[0]), 10.0);
    let per_px = ((e1 - e0) / plot_w).max((n1 - n0) / plot_h);
    let (ec, nc) = (0.5 * (e0 + e1), 0.5 * (n0 + n1));
    (e0, e1) = (ec - 0.5 * per_px * plot_w, ec + 0.5 * per_px * plot_w);
    (n0, n1) = (nc - 0.5 * per_px * plot_h, nc + 0.5 * per_px * plot_h);
    let mut top = ChartBuilder::on(&left)
        .caption("top view (north up, equal scales)", (FAMILY, 16))
        .margin(margin)
        .x_label_area_size(label_x)
        .y_label_area_size(label_y)
        .build_cartesian_2d(e0..e1, n0..n1)
        .map_err(boxed)?;
    let (es, ns) = (e1 - e0, n1 - n0);
    top.configure_mesh()
        .x_desc("east [m]")
        .y_desc("north [m]")
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 15))
        .x_label_formatter(&|v| tick_label(*v, es))
        .y_label_formatter(&|v| tick_label(*v, ns))
        .light_line_style(WHITE)
        .bold_line_style(GRID)
        .draw()
        .map_err(boxed)?;
    for track in &figure.tracks {
        let pts: Vec<(f64, f64)> = track
            .points
            .iter()
            .filter(finite)
            .map(|p| (p[1], p[0]))
            .collect();
        draw_series(&mut top, pts, track.pen)?;
    }
    for track in &figure.tracks {
        let pts: Vec<_> = track.points.iter().filter(finite).collect();
        if let (Some(a), Some(b)) = (pts.first(), pts.last()) {
            draw_markers(&mut top, (a[1], a[0]), (b[1], b[0]), track.pen.color)?;
        }
    }

    // Altitude profile over the distance flown over ground.
    let profiles: Vec<(Vec<f64>, Vec<f64>, Pen)> = figure
        .tracks
        .iter()
        .map(|t| {
            let pts: Vec<[f64; 3]> = t.points.iter().filter(finite).copied().collect();
            let d = ground_distance(&pts);
            (d, pts.iter().map(|p| p[2]).collect(), t.pen)
        })
        .collect();
    let (d0, d1) = range(profiles.iter().flat_map(|p| p.0.iter().copied()), 10.0);
    let d0 = d0.max(0.0);
    let (h0, h1) = range(all().map(|p| p[2]), 10.0);
    let rw = w.saturating_sub(w * 47 / 100);
    let pw = rw.saturating_sub(label_y + 2 * margin).max(10) as f64;
    let exaggeration = ((pw / (d1 - d0)) / (plot_h / (h1 - h0))).recip();
    let caption = format!(
        "altitude profile (vertical exaggeration ×{})",
        fsmc_sim::fmt::num_sig(exaggeration, 2)
    );
    let mut prof = ChartBuilder::on(&right)
        .caption(caption, (FAMILY, 16))
        .margin(margin)
        .x_label_area_size(label_x)
        .y_label_area_size(label_y)
        .build_cartesian_2d(d0..d1, h0..h1)
        .map_err(boxed)?;
    let (ds, hs) = (d1 - d0, h1 - h0);
    prof.configure_mesh()
        .x_desc("distance over ground [m]")
        .y_desc("altitude h [m]")
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 15))
        .x_label_formatter(&|v| tick_label(*v, ds))
        .y_label_formatter(&|v| tick_label(*v, hs))
        .light_line_style(WHITE)
        .bold_line_style(GRID)
        .draw()
        .map_err(boxed)?;
    for (d, hh, pen) in &profiles {
        draw_series(&mut prof, finite_points(d, hh), *pen)?;
    }
    for (d, hh, pen) in &profiles {
        if let (Some(&a), Some(&b)) = (d.first(), d.last()) {
            draw_markers(&mut prof, (a, hh[0]), (b, hh[hh.len() - 1]), pen.color)?;
        }
    }
    root.present().map_err(boxed)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_clean() {
        assert_eq!(tick_label(-0.000001, 1.0), "0.0");
        assert_eq!(tick_label(150.0, 400.0), "150");
        assert_eq!(tick_label(-0.2, 1.0), "-0.2");
        assert_eq!(tick_label(0.005, 0.04), "0.005");
    }

    #[test]
    fn writes_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("fsmc-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
        let fig = Figure {
            title: "test".into(),
            subtitle: "sub".into(),
            x_label: "t [s]".into(),
            legend: vec![Entry {
                label: "flown".into(),
                pen: Pen::flown(0),
            }],
            panels: vec![Panel {
                y_label: "sine [-]".into(),
                series: vec![
                    Series {
                        x: t.clone(),
                        y: t.iter().map(|t| t.cos()).collect(),
                        pen: Pen::reference(),
                    },
                    Series {
                        x: t.clone(),
                        y: t.iter().map(|t| t.sin()).collect(),
                        pen: Pen::flown(0),
                    },
                ],
                limits: vec![-0.92, 0.92],
            }],
        };
        write_figure(&dir.join("fig"), &fig).unwrap();
        let path = PathFigure {
            title: "path".into(),
            subtitle: "sub".into(),
            legend: vec![],
            tracks: vec![Track {
                points: t.iter().map(|t| [t.cos(), t.sin(), *t]).collect(),
                pen: Pen::flown(0),
            }],
        };
        write_path(&dir.join("path"), &path).unwrap();
        for f in ["fig.png", "fig.svg", "path.png", "path.svg"] {
            let len = std::fs::metadata(dir.join(f)).unwrap().len();
            assert!(len > 1000, "{f} is only {len} bytes");
        }
        let svg = std::fs::read_to_string(dir.join("fig.svg")).unwrap();
        assert!(svg.contains("sine"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
