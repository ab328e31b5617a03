//! Drawing of the two figure kinds of [`super`]: stacked panels over a
//! shared x axis, and a path's top view beside its altitude profile.
use plotters::{coord::Shift, prelude::*};
use plotters_backend::text_anchor::{HPos, VPos};

use super::{
    axis::{centred_range as range, tick_label},
    boxed, Draw, Entry, Figure, PathFigure, Pen, Result, FAMILY, GRID, LIMIT,
};

impl Draw for Figure {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_figure(root, self)
    }
}

impl Draw for PathFigure {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_path(root, self)
    }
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

/// The pixel layout shared by the two halves of a path figure.
#[derive(Clone, Copy)]
struct PathLayout {
    /// Width of the body below the header.
    w: u32,
    label_x: u32,
    label_y: u32,
    margin: u32,
    /// Height of a plot's data area.
    plot_h: f64,
}

/// The points of a track whose coordinates are all finite.
fn finite_track(points: &[[f64; 3]]) -> impl Iterator<Item = &[f64; 3]> {
    points.iter().filter(|p| p.iter().all(|v| v.is_finite()))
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
    let (label_x, margin) = (50u32, 20u32);
    let layout = PathLayout {
        w,
        label_x,
        label_y: 90,
        margin,
        plot_h: h.saturating_sub(label_x + 2 * margin + 30).max(10) as f64,
    };
    draw_top_view(&left, figure, layout)?;
    draw_profile(&right, figure, layout)?;
    root.present().map_err(boxed)?;
    Ok(())
}

/// Top view, north up, one metre the same length on both axes.
fn draw_top_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    figure: &PathFigure,
    layout: PathLayout,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let all = || figure.tracks.iter().flat_map(|t| finite_track(&t.points));
    let plot_w = (layout.w * 47 / 100)
        .saturating_sub(layout.label_y + 2 * layout.margin)
        .max(10) as f64;
    let plot_h = layout.plot_h;
    let (mut e0, mut e1) = range(all().map(|p| p[1]), 10.0);
    let (mut n0, mut n1) = range(all().map(|p| p[0]), 10.0);
    let per_px = ((e1 - e0) / plot_w).max((n1 - n0) / plot_h);
    let (ec, nc) = (0.5 * (e0 + e1), 0.5 * (n0 + n1));
    (e0, e1) = (ec - 0.5 * per_px * plot_w, ec + 0.5 * per_px * plot_w);
    (n0, n1) = (nc - 0.5 * per_px * plot_h, nc + 0.5 * per_px * plot_h);
    let lines = figure
        .tracks
        .iter()
        .map(|t| {
            (
                finite_track(&t.points).map(|p| (p[1], p[0])).collect(),
                t.pen,
            )
        })
        .collect();
    let axes = PathAxes {
        caption: "top view (north up, equal scales)".into(),
        x: (e0, e1, "east [m]"),
        y: (n0, n1, "north [m]"),
    };
    draw_path_half(area, layout, axes, lines)
}

/// Altitude profile over the distance flown over ground.
fn draw_profile<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    figure: &PathFigure,
    layout: PathLayout,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let lines: Vec<(Vec<(f64, f64)>, Pen)> = figure
        .tracks
        .iter()
        .map(|t| {
            let pts: Vec<[f64; 3]> = finite_track(&t.points).copied().collect();
            let d = ground_distance(&pts);
            (d.into_iter().zip(pts.iter().map(|p| p[2])).collect(), t.pen)
        })
        .collect();
    let (d0, d1) = range(lines.iter().flat_map(|l| l.0.iter().map(|p| p.0)), 10.0);
    let d0 = d0.max(0.0);
    let all = || figure.tracks.iter().flat_map(|t| finite_track(&t.points));
    let (h0, h1) = range(all().map(|p| p[2]), 10.0);
    let rw = layout.w.saturating_sub(layout.w * 47 / 100);
    let pw = rw
        .saturating_sub(layout.label_y + 2 * layout.margin)
        .max(10) as f64;
    let exaggeration = ((pw / (d1 - d0)) / (layout.plot_h / (h1 - h0))).recip();
    let axes = PathAxes {
        caption: format!(
            "altitude profile (vertical exaggeration ×{})",
            fsmc_sim::fmt::num_sig(exaggeration, 2)
        ),
        x: (d0, d1, "distance over ground [m]"),
        y: (h0, h1, "altitude h [m]"),
    };
    draw_path_half(area, layout, axes, lines)
}

/// Caption and axes (from, to, description) of one half of a path figure.
struct PathAxes {
    caption: String,
    x: (f64, f64, &'static str),
    y: (f64, f64, &'static str),
}

/// One half of a path figure: its axes, every line, then a start and an
/// end marker on each line (so no line hides a marker).
fn draw_path_half<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    layout: PathLayout,
    axes: PathAxes,
    lines: Vec<(Vec<(f64, f64)>, Pen)>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1, x_desc), (y0, y1, y_desc)) = (axes.x, axes.y);
    let mut chart = ChartBuilder::on(area)
        .caption(axes.caption, (FAMILY, 16))
        .margin(layout.margin)
        .x_label_area_size(layout.label_x)
        .y_label_area_size(layout.label_y)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(boxed)?;
    let (xs, ys) = (x1 - x0, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 15))
        .x_label_formatter(&|v| tick_label(*v, xs))
        .y_label_formatter(&|v| tick_label(*v, ys))
        .light_line_style(WHITE)
        .bold_line_style(GRID)
        .draw()
        .map_err(boxed)?;
    for (points, pen) in &lines {
        draw_series(&mut chart, points.clone(), *pen)?;
    }
    for (points, pen) in &lines {
        if let (Some(&a), Some(&b)) = (points.first(), points.last()) {
            draw_markers(&mut chart, a, b, pen.color)?;
        }
    }
    Ok(())
}
