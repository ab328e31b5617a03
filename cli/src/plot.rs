//! Flight plots (the thesis's figures 5.2–5.23), as PNG and SVG.
//!
//! The data model is deliberately plain — named series over time — so the
//! plotting knows nothing of plants or controllers. PNG text is rendered with
//! an embedded DejaVu Sans Mono (no system fonts needed on a fresh machine);
//! SVG text is left to the viewer.
use std::{error::Error, path::Path, sync::Once};

use plotters::{coord::Shift, prelude::*, style::FontStyle};

const FONT: &[u8] = include_bytes!("../assets/DejaVuSansMono.ttf");
pub(crate) const FAMILY: &str = "sans-serif";
pub(crate) const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),  // blue: flown
    RGBColor(214, 39, 40),   // red: reference
    RGBColor(44, 160, 44),   // green
    RGBColor(148, 103, 189), // purple
];

/// One line of a panel.
pub struct Series {
    pub label: String,
    pub y: Vec<f64>,
    /// Drawn dashed (references, limits).
    pub dashed: bool,
}

/// One stacked sub-plot over the common time axis.
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Horizontal limit lines (e.g. actuator limits), drawn dashed in grey.
    pub limits: Vec<f64>,
}

/// A figure of stacked panels sharing the time axis `t`.
pub struct Figure {
    pub title: String,
    pub t: Vec<f64>,
    pub panels: Vec<Panel>,
}

/// A 3-D path against its reference, points as (north, east, h).
pub struct PathFigure {
    pub title: String,
    pub flown: Vec<[f64; 3]>,
    pub reference: Vec<[f64; 3]>,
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

/// Writes `<stem>.png` and `<stem>.svg`.
pub fn write_figure(stem: &Path, figure: &Figure) -> Result<()> {
    register_font();
    let height = 220 * figure.panels.len().max(1) as u32 + 40;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_figure(
        BitMapBackend::new(&png, (1000, height)).into_drawing_area(),
        figure,
    )?;
    draw_figure(
        SVGBackend::new(&svg, (1000, height)).into_drawing_area(),
        figure,
    )?;
    Ok(())
}

/// Writes `<stem>.png` and `<stem>.svg` of a 3-D path.
pub fn write_path(stem: &Path, figure: &PathFigure) -> Result<()> {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_path(
        BitMapBackend::new(&png, (900, 800)).into_drawing_area(),
        figure,
    )?;
    draw_path(
        SVGBackend::new(&svg, (900, 800)).into_drawing_area(),
        figure,
    )?;
    Ok(())
}

/// Range of finite values with a small margin; never empty.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-3 * (1.0 + lo.abs().max(hi.abs())));
    (lo - pad, hi + pad)
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &Figure) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(boxed)?;
    let root = root.titled(&figure.title, (FAMILY, 20)).map_err(boxed)?;
    let areas = root.split_evenly((figure.panels.len().max(1), 1));
    let (t0, t1) = range(figure.t.iter().copied());
    for (area, panel) in areas.iter().zip(&figure.panels) {
        let all = panel
            .series
            .iter()
            .flat_map(|s| s.y.iter().copied())
            .chain(panel.limits.iter().copied());
        let (y0, y1) = range(all);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FAMILY, 15))
            .margin(6)
            .x_label_area_size(28)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(boxed)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(panel.y_label.as_str())
            .label_style((FAMILY, 12))
            .draw()
            .map_err(boxed)?;
        for &limit in &panel.limits {
            let grey = RGBColor(120, 120, 120);
            chart
                .draw_series(DashedLineSeries::new(
                    [(t0, limit), (t1, limit)],
                    6,
                    4,
                    grey.stroke_width(1),
                ))
                .map_err(boxed)?;
        }
        for (i, series) in panel.series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let points: Vec<(f64, f64)> = figure
                .t
                .iter()
                .zip(&series.y)
                .filter(|(_, y)| y.is_finite())
                .map(|(t, y)| (*t, *y))
                .collect();
            let anno = if series.dashed {
                chart
                    .draw_series(DashedLineSeries::new(points, 8, 4, color.stroke_width(2)))
                    .map_err(boxed)?
            } else {
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(1)))
                    .map_err(boxed)?
            };
            anno.label(series.label.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(boxed)?;
    }
    root.present().map_err(boxed)?;
    Ok(())
}

fn draw_path<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &PathFigure) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(boxed)?;
    let both = || figure.flown.iter().chain(&figure.reference);
    let (n0, n1) = range(both().map(|p| p[0]));
    let (e0, e1) = range(both().map(|p| p[1]));
    let (h0, h1) = range(both().map(|p| p[2]));
    let mut chart = ChartBuilder::on(&root)
        .caption(&figure.title, (FAMILY, 20))
        .margin(20)
        .build_cartesian_3d(e0..e1, h0..h1, n0..n1)
        .map_err(boxed)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.6;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .label_style((FAMILY, 12))
        .draw()
        .map_err(boxed)?;
    let to_xyz = |p: &[f64; 3]| (p[1], p[2], p[0]);
    let flown: Vec<_> = figure
        .flown
        .iter()
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .map(to_xyz)
        .collect();
    let reference: Vec<_> = figure.reference.iter().map(to_xyz).collect();
    chart
        .draw_series(LineSeries::new(reference, COLORS[1].stroke_width(2)))
        .map_err(boxed)?
        .label("reference")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], COLORS[1].stroke_width(2)));
    chart
        .draw_series(LineSeries::new(flown, COLORS[0].stroke_width(1)))
        .map_err(boxed)?
        .label("flown")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], COLORS[0].stroke_width(2)));
    chart
        .configure_series_labels()
        .label_font((FAMILY, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(boxed)?;
    root.draw(&Text::new(
        "axes: east [m] (x), altitude h [m] (up), north [m] (depth)",
        (20, 770),
        (FAMILY, 13),
    ))
    .map_err(boxed)?;
    root.present().map_err(boxed)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("fsmc-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
        let fig = Figure {
            title: "test".into(),
            t: t.clone(),
            panels: vec![Panel {
                title: "sine".into(),
                y_label: "y".into(),
                series: vec![
                    Series {
                        label: "flown".into(),
                        y: t.iter().map(|t| t.sin()).collect(),
                        dashed: false,
                    },
                    Series {
                        label: "ref".into(),
                        y: t.iter().map(|t| t.cos()).collect(),
                        dashed: true,
                    },
                ],
                limits: vec![-0.92, 0.92],
            }],
        };
        write_figure(&dir.join("fig"), &fig).unwrap();
        let path = PathFigure {
            title: "path".into(),
            flown: t.iter().map(|t| [t.cos(), t.sin(), *t]).collect(),
            reference: t.iter().map(|t| [t.cos(), t.sin(), *t + 0.1]).collect(),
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
