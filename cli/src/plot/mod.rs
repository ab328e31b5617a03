//! Every figure fsmc draws, as PNG and SVG: the flight figures of `fsmc sim`
//! and `fsmc compare` (the thesis's figures 5.2–5.23, [`flight`]) and the
//! campaign figures ([`campaign`]). One font, one PNG backend ([`crisp`]),
//! one writer ([`write_png_svg`]), one set of axis rules ([`axis`]).
//!
//! The data model of the flight figures is deliberately plain — named
//! series over an x axis — so the drawing ([`figure`]) knows nothing of
//! plants or controllers.
use std::{
    error::Error,
    path::{Path, PathBuf},
};

use plotters::{coord::Shift, prelude::*};

pub mod axis;
pub mod campaign;
mod crisp;
mod figure;
pub mod flight;

pub use axis::tick_label;
pub use crisp::Crisp;
pub(crate) use crisp::FAMILY;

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
pub(crate) const LIMIT: RGBColor = RGBColor(150, 150, 150);
pub(crate) const GRID: RGBColor = RGBColor(225, 225, 225);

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
#[derive(Clone, Debug)]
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

pub(crate) type Result<T> = std::result::Result<T, Box<dyn Error>>;

pub(crate) fn boxed<E: Error + Send + Sync + 'static>(e: E) -> Box<dyn Error> {
    Box::new(e)
}

/// A figure drawn the same way on any backend (PNG and SVG).
pub(crate) trait Draw {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Draws `figure` into `<stem>.png` (through [`Crisp`], so PNG text is
/// legible) and `<stem>.svg`; the two paths written. Each file is drawn
/// under a hidden temporary name and renamed when complete, so a failure
/// leaves no partial figure.
pub(crate) fn write_png_svg(
    stem: &Path,
    size: (u32, u32),
    figure: &impl Draw,
) -> Result<[PathBuf; 2]> {
    crisp::register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    crate::write_whole(&png, |tmp| {
        figure.draw(Crisp::new(tmp, size).into_drawing_area())
    })?;
    crate::write_whole(&svg, |tmp| {
        figure.draw(SVGBackend::new(tmp, size).into_drawing_area())
    })?;
    Ok([png, svg])
}

/// Writes `<stem>.png` and `<stem>.svg` of stacked panels.
pub fn write_figure(stem: &Path, figure: &Figure) -> Result<()> {
    let size = (1100, 230 * figure.panels.len().max(1) as u32 + 110);
    write_png_svg(stem, size, figure)?;
    Ok(())
}

/// Pixel size of a path figure.
const PATH_SIZE: (u32, u32) = (1500, 760);

/// Writes `<stem>.png` and `<stem>.svg` of a top view and altitude profile.
pub fn write_path(stem: &Path, figure: &PathFigure) -> Result<()> {
    write_png_svg(stem, PATH_SIZE, figure)?;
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
