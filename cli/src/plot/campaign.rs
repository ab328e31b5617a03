//! Campaign plots (PNG + SVG): the CDF of the RMS tracking error per spec,
//! chattering box plots, RMS against the draw's trim α and wind speed, and
//! the worst flight's path. Drawn with the font, backend, writer and axis
//! rules of [`super`].
use std::path::{Path, PathBuf};

use fsmc_campaign::{FlightRecord, Header, ShardResult};
use fsmc_runtime::Actuator;
use plotters::{coord::Shift, prelude::*};

use super::{
    axis::{log_range, padded_range, short_tick as tick, LOG_FLOOR},
    boxed, write_png_svg, Draw, Entry, PathFigure, Pen, Result, Track, FAMILY,
};

/// Line colours of the specs, in this order: blue, green, purple, red.
const SPEC_COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(214, 39, 40),
];

fn color(i: usize) -> RGBColor {
    SPEC_COLORS[i % SPEC_COLORS.len()]
}

/// One line or point set per spec.
struct SpecSeries<T> {
    label: String,
    data: T,
}

/// The CDF panel of one scenario: per spec the sorted RMS of its completed
/// flights and the number of feasible flights (the CDF's denominator, so a
/// curve tops out at the completed fraction).
struct CdfPanel {
    title: String,
    specs: Vec<SpecSeries<(Vec<f64>, usize)>>,
}

/// One CDF panel per scenario, side by side.
struct CdfFigure(Vec<CdfPanel>);

impl Draw for CdfFigure {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_cdf(root, &self.0)
    }
}

fn draw_cdf<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, panels: &[CdfPanel]) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(boxed)?;
    let root = root
        .titled(
            "CDF of RMS e_tr (feasible flights; failed flights never arrive)",
            (FAMILY, 18),
        )
        .map_err(boxed)?;
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (area, panel) in areas.iter().zip(panels) {
        let x = log_range(panel.specs.iter().flat_map(|s| s.data.0.iter().copied()));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FAMILY, 15))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(50)
            .build_cartesian_2d(x.clone().log_scale(), 0.0..1.0)
            .map_err(boxed)?;
        chart
            .configure_mesh()
            .x_desc("RMS e_tr [m]")
            .x_label_formatter(&tick)
            .y_desc("fraction of flights")
            .label_style((FAMILY, 12))
            .draw()
            .map_err(boxed)?;
        for (i, s) in panel.specs.iter().enumerate() {
            let (values, feasible) = &s.data;
            let n = (*feasible).max(1) as f64;
            let mut points = vec![(x.start, 0.0)];
            for (k, v) in values.iter().enumerate() {
                let v = v.max(LOG_FLOOR);
                points.push((v, k as f64 / n));
                points.push((v, (k + 1) as f64 / n));
            }
            points.push((x.end, values.len() as f64 / n));
            let c = color(i);
            chart
                .draw_series(LineSeries::new(points, c.stroke_width(2)))
                .map_err(boxed)?
                .label(s.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(boxed)?;
    }
    root.present().map_err(boxed)?;
    Ok(())
}

/// Quartiles and extremes of sorted values.
fn five(sorted: &[f64]) -> Option<[f64; 5]> {
    if sorted.is_empty() {
        return None;
    }
    let q = |p: f64| {
        let rank = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
        sorted[rank - 1]
    };
    Some([
        sorted[0],
        q(0.25),
        q(0.5),
        q(0.75),
        sorted[sorted.len() - 1],
    ])
}

/// One box plot panel: an actuator, a box per (spec, commands|positions).
struct BoxPanel {
    title: String,
    boxes: Vec<(String, usize, Vec<f64>)>,
}

/// One box-plot panel per actuator, 2 × 2.
struct BoxFigure(Vec<BoxPanel>);

impl Draw for BoxFigure {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_boxes(root, &self.0)
    }
}

fn draw_boxes<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, panels: &[BoxPanel]) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(boxed)?;
    let root = root
        .titled(
            "chattering index per feasible flight, over its flown part [1/s] (box: quartiles, whiskers: min–max)",
            (FAMILY, 18),
        )
        .map_err(boxed)?;
    let areas = root.split_evenly((2, 2));
    for (area, panel) in areas.iter().zip(panels) {
        let y = log_range(panel.boxes.iter().flat_map(|b| b.2.iter().copied()));
        let n = panel.boxes.len().max(1);
        let labels: Vec<String> = panel.boxes.iter().map(|b| b.0.clone()).collect();
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FAMILY, 15))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5..(n as f64 - 0.5), y.clone().log_scale())
            .map_err(boxed)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 0.01 && i >= 0.0 {
                    labels.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc("chattering index [1/s]")
            .y_label_formatter(&tick)
            .label_style((FAMILY, 11))
            .draw()
            .map_err(boxed)?;
        for (i, (_, spec, values)) in panel.boxes.iter().enumerate() {
            let mut sorted: Vec<f64> = values.iter().map(|v| v.max(LOG_FLOOR)).collect();
            sorted.sort_by(f64::total_cmp);
            let Some([lo, q1, med, q3, hi]) = five(&sorted) else {
                continue;
            };
            let c = color(*spec);
            let x = i as f64;
            let w = 0.3;
            chart
                .draw_series([
                    Rectangle::new([(x - w, q1), (x + w, q3)], c.mix(0.25).filled()),
                    Rectangle::new([(x - w, q1), (x + w, q3)], c.stroke_width(1)),
                ])
                .map_err(boxed)?;
            chart
                .draw_series([
                    PathElement::new(vec![(x - w, med), (x + w, med)], c.stroke_width(3)),
                    PathElement::new(vec![(x, q3), (x, hi)], c.stroke_width(1)),
                    PathElement::new(vec![(x, q1), (x, lo)], c.stroke_width(1)),
                    PathElement::new(
                        vec![(x - w / 2.0, hi), (x + w / 2.0, hi)],
                        c.stroke_width(1),
                    ),
                    PathElement::new(
                        vec![(x - w / 2.0, lo), (x + w / 2.0, lo)],
                        c.stroke_width(1),
                    ),
                ])
                .map_err(boxed)?;
        }
    }
    root.present().map_err(boxed)?;
    Ok(())
}

/// One scatter panel: per spec, (x, RMS) of its completed flights.
struct ScatterPanel {
    title: String,
    specs: Vec<SpecSeries<Vec<(f64, f64)>>>,
}

/// RMS against one property of the draw, one panel per scenario.
struct ScatterFigure {
    title: &'static str,
    x_desc: &'static str,
    panels: Vec<ScatterPanel>,
}

impl Draw for ScatterFigure {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_scatter(root, self.title, self.x_desc, &self.panels)
    }
}

fn draw_scatter<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    panels: &[ScatterPanel],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(boxed)?;
    let root = root.titled(title, (FAMILY, 18)).map_err(boxed)?;
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (area, panel) in areas.iter().zip(panels) {
        let all = || panel.specs.iter().flat_map(|s| s.data.iter());
        let x = padded_range(all().map(|p| p.0));
        let y = log_range(all().map(|p| p.1));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FAMILY, 15))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(50)
            .build_cartesian_2d(x, y.log_scale())
            .map_err(boxed)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("RMS e_tr [m]")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style((FAMILY, 12))
            .draw()
            .map_err(boxed)?;
        for (i, s) in panel.specs.iter().enumerate() {
            let c = color(i);
            chart
                .draw_series(
                    s.data
                        .iter()
                        .map(|&(x, y)| Circle::new((x, y.max(LOG_FLOOR)), 3, c.mix(0.7).filled())),
                )
                .map_err(boxed)?
                .label(s.label.as_str())
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(boxed)?;
    }
    root.present().map_err(boxed)?;
    Ok(())
}

/// The worst flight's flown path and reference, (north, east, h) at 100 Hz.
#[derive(Clone, Debug, Default)]
pub struct WorstPath {
    pub flown: Vec<[f64; 3]>,
    pub reference: Vec<[f64; 3]>,
}

/// Writes every campaign plot into `dir` (`<name><suffix>.png/.svg`); the
/// worst flight's path when it was flown again with its samples. Returns
/// the files written.
pub fn write_all(
    dir: &Path,
    suffix: &str,
    result: &ShardResult,
    worst: Option<(&FlightRecord, &WorstPath)>,
) -> Result<Vec<PathBuf>> {
    let h = &result.campaign;
    let stem = |name: &str| dir.join(format!("{name}{suffix}"));
    // One panel per scenario, 500 px each.
    let width = 500 * h.scenarios.len().max(1) as u32;
    let mut written = Vec::new();
    let cdf = CdfFigure(cdf_panels(result));
    written.extend(write_png_svg(&stem("rms_cdf"), (width, 450), &cdf)?);
    let boxes = BoxFigure(box_panels(result));
    let box_width = (260 * h.specs.len().max(1) as u32).max(900);
    written.extend(write_png_svg(
        &stem("chattering"),
        (box_width, 800),
        &boxes,
    )?);
    let alpha = ScatterFigure {
        title: "RMS e_tr against the flown plant's trim α at 20 m/s (completed flights)",
        x_desc: "trim α [deg]",
        panels: scatter_panels(result, &|r| r.draw_info.trim_alpha_rad.map(f64::to_degrees)),
    };
    written.extend(write_png_svg(&stem("rms_vs_alpha"), (width, 450), &alpha)?);
    let wind = ScatterFigure {
        title: "RMS e_tr against the draw's mean wind speed (completed flights)",
        x_desc: "mean wind [m/s]",
        panels: scatter_panels(result, &|r| Some(r.draw_info.wind_speed())),
    };
    written.extend(write_png_svg(&stem("rms_vs_wind"), (width, 450), &wind)?);
    if let Some((record, path)) = worst {
        let figure = worst_path_figure(h, record, path);
        written.extend(write_png_svg(
            &stem("worst_path"),
            super::PATH_SIZE,
            &figure,
        )?);
    }
    Ok(written)
}

/// The records of spec `spec` on scenario `scenario`.
fn of(
    result: &ShardResult,
    spec: usize,
    scenario: usize,
) -> impl Iterator<Item = &FlightRecord> + '_ {
    result
        .records
        .iter()
        .filter(move |r| r.spec as usize == spec && r.scenario as usize == scenario)
}

fn completed(r: &&FlightRecord) -> bool {
    r.verdict.completed()
}

/// Per scenario, per spec: the sorted RMS of the completed flights over the
/// feasible ones.
fn cdf_panels(result: &ShardResult) -> Vec<CdfPanel> {
    let h = &result.campaign;
    (0..h.scenarios.len())
        .map(|j| CdfPanel {
            title: h.scenarios[j].clone(),
            specs: h
                .specs
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let mut v: Vec<f64> = of(result, i, j)
                        .filter(completed)
                        .filter_map(|r| r.rms_m)
                        .collect();
                    v.sort_by(f64::total_cmp);
                    // Of every draw: a failed flight is a CDF that never arrives.
                    let flights = of(result, i, j).count();
                    SpecSeries {
                        label: s.label.clone(),
                        data: (v, flights),
                    }
                })
                .collect(),
        })
        .collect()
}

/// Per actuator, per spec: the chattering of commands and of positions over
/// every flight (all scenarios).
fn box_panels(result: &ShardResult) -> Vec<BoxPanel> {
    let h = &result.campaign;
    let values = |spec: usize, a: usize, position: bool| {
        result
            .records
            .iter()
            .filter(|r| r.spec as usize == spec)
            .map(|r| {
                if position {
                    r.chattering_position[a]
                } else {
                    r.chattering_command[a]
                }
            })
            .collect::<Vec<f64>>()
    };
    (0..4)
        .map(|a| BoxPanel {
            title: Actuator::ALL[a].name().into(),
            boxes: h
                .specs
                .iter()
                .enumerate()
                .flat_map(|(i, s)| {
                    [
                        (format!("{} cmd", s.label), i, values(i, a, false)),
                        (format!("{} pos", s.label), i, values(i, a, true)),
                    ]
                })
                .collect(),
        })
        .collect()
}

/// Per scenario, per spec: (x, RMS) of the completed flights.
fn scatter_panels(
    result: &ShardResult,
    x: &dyn Fn(&FlightRecord) -> Option<f64>,
) -> Vec<ScatterPanel> {
    let h = &result.campaign;
    (0..h.scenarios.len())
        .map(|j| ScatterPanel {
            title: h.scenarios[j].clone(),
            specs: h
                .specs
                .iter()
                .enumerate()
                .map(|(i, s)| SpecSeries {
                    label: s.label.clone(),
                    data: of(result, i, j)
                        .filter(completed)
                        .filter_map(|r| Some((x(r)?, r.rms_m?)))
                        .collect(),
                })
                .collect(),
        })
        .collect()
}

/// The worst flight's path and its reference, titled with its verdict.
fn worst_path_figure(h: &Header, record: &FlightRecord, path: &WorstPath) -> PathFigure {
    PathFigure {
        title: format!(
            "worst flight: {} on {}, draw {} — {}{}",
            h.specs[record.spec as usize].label,
            h.scenarios[record.scenario as usize],
            record.draw,
            record.verdict.name(),
            record
                .rms_m
                .map_or(String::new(), |r| format!(", RMS {r:.2} m"))
        ),
        subtitle: "top view and altitude profile of the flight with the largest RMS e_tr".into(),
        legend: vec![
            Entry {
                label: "flown".into(),
                pen: Pen::flown(0),
            },
            Entry {
                label: "reference".into(),
                pen: Pen::reference(),
            },
        ],
        // The reference first, so the flown path lies on top.
        tracks: vec![
            Track {
                points: path.reference.clone(),
                pen: Pen::reference(),
            },
            Track {
                points: path.flown.clone(),
                pen: Pen::flown(0),
            },
        ],
    }
}
