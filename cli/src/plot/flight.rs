//! The flight figures of `fsmc sim --out` and `fsmc compare --out`: path,
//! position, attitude, actuators and (full plant) air data, of one run or
//! of several overlaid, one colour each.
use std::path::Path;

use fsmc_runtime::Actuator;
use fsmc_sim::{fmt::num as num_sig, scenario::PlantKind, scenario::Sample};

use super::{Entry, Figure, Panel, PathFigure, Pen, Result, Series, Track, LIMIT};
use crate::{
    report::{environment, plant_name, status, verdict},
    sim::Run,
};

/// One number of a 100 Hz sample.
type Get<'a> = &'a dyn Fn(&Sample) -> f64;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Writes the figures of `runs` into `dir` (`labels[i]` names run i).
pub fn write(dir: &Path, runs: &[&Run], labels: &[String]) -> Result<()> {
    let Some(flights) = Flights::new(dir, runs, labels) else {
        return Ok(());
    };
    flights.write_path()?;
    flights.write_position()?;
    flights.write_attitude()?;
    flights.write_actuators()?;
    if flights.full_plant() {
        flights.write_airdata()?;
    }
    Ok(())
}

/// The runs of one figure set, their 100 Hz traces and the shared titles.
struct Flights<'a> {
    dir: &'a Path,
    runs: &'a [&'a Run],
    labels: &'a [String],
    traces: Vec<Vec<&'a Sample>>,
    times: Vec<Vec<f64>>,
    subtitle: String,
    /// The reference, then each run's line.
    legend: Vec<Entry>,
}

impl<'a> Flights<'a> {
    fn new(dir: &'a Path, runs: &'a [&'a Run], labels: &'a [String]) -> Option<Self> {
        let first = runs.first()?;
        let single = runs.len() == 1;
        let subtitle = if single {
            format!("{} · {}", verdict(first), environment(first))
        } else {
            environment(first)
        };
        let traces: Vec<Vec<&Sample>> = runs
            .iter()
            .map(|r| r.flight.trace_100hz().collect())
            .collect();
        let times = traces
            .iter()
            .map(|tr| tr.iter().map(|s| s.t).collect())
            .collect();
        let mut legend = vec![Entry {
            label: "reference".into(),
            pen: Pen::reference(),
        }];
        for (i, l) in labels.iter().enumerate() {
            legend.push(Entry {
                label: if single {
                    "flown".into()
                } else {
                    // The verdict of each run in its legend entry.
                    format!(
                        "{l} ({}, RMS {} m)",
                        status(runs[i]),
                        num_sig(runs[i].metrics.rms)
                    )
                },
                pen: Pen::flown(i),
            });
        }
        Some(Flights {
            dir,
            runs,
            labels,
            traces,
            times,
            subtitle,
            legend,
        })
    }

    fn first(&self) -> &Run {
        self.runs[0]
    }

    fn single(&self) -> bool {
        self.runs.len() == 1
    }

    fn full_plant(&self) -> bool {
        self.first().flight.plant == PlantKind::Full
    }

    fn title(&self, figure: &str) -> String {
        let f = &self.first().flight;
        let what = format!("{}, {} plant", f.scenario, plant_name(f.plant));
        let who = if self.single() {
            self.labels[0].clone()
        } else {
            self.labels.join(" vs ")
        };
        format!("{who} — {what}: {figure}")
    }

    /// The legend without its reference entry, plus a grey dashed `extra`
    /// (the limits of the actuator figure, the envelope of the air data).
    fn runs_legend(&self, extra: &str) -> Vec<Entry> {
        let mut legend = self.legend[1..].to_vec();
        legend.push(Entry {
            label: extra.into(),
            pen: Pen {
                color: LIMIT,
                width: 1,
                dashed: true,
            },
        });
        legend
    }

    fn col(&self, i: usize, g: Get) -> Vec<f64> {
        self.traces[i].iter().map(|s| g(s)).collect()
    }

    /// Run i's line of `g`, drawn with `pen`.
    fn series(&self, i: usize, g: Get, pen: Pen) -> Series {
        Series {
            x: self.times[i].clone(),
            y: self.col(i, g),
            pen,
        }
    }

    /// Every run's flown line, the first spec last so it lies on top.
    fn flown(&self, g: Get) -> Vec<Series> {
        (0..self.runs.len())
            .rev()
            .map(|i| self.series(i, g, Pen::flown(i)))
            .collect()
    }

    /// A panel: the first run's reference (the path is the same for all)
    /// dashed, then every run's flown line on top.
    fn tracked(&self, y_label: &str, flown: Get, reference: Option<Get>) -> Panel {
        Panel {
            y_label: y_label.into(),
            series: reference
                .map(|r| self.series(0, r, Pen::reference()))
                .into_iter()
                .chain(self.flown(flown))
                .collect(),
            limits: vec![],
        }
    }

    /// A panel whose reference is each run's own (attitude references differ
    /// per controller): thin dashes in the run's colour.
    fn own_reference(&self, y_label: &str, flown: Get, reference: Get) -> Panel {
        let dashes = |i: usize| Pen {
            width: 1,
            dashed: true,
            ..Pen::flown(i)
        };
        Panel {
            y_label: y_label.into(),
            series: (0..self.runs.len())
                .map(|i| self.series(i, reference, dashes(i)))
                .chain(self.flown(flown))
                .collect(),
            limits: vec![],
        }
    }

    /// An actuator command panel: thin lines and the limits.
    fn command(&self, y_label: &str, g: Get, limits: Vec<f64>) -> Panel {
        Panel {
            y_label: y_label.into(),
            series: (0..self.runs.len())
                .rev()
                .map(|i| {
                    let pen = Pen {
                        width: 1,
                        ..Pen::flown(i)
                    };
                    self.series(i, g, pen)
                })
                .collect(),
            limits,
        }
    }

    /// Writes `<name>.png/.svg` of stacked `panels` over time.
    fn figure(
        &self,
        name: &str,
        heading: &str,
        panels: Vec<Panel>,
        legend: Vec<Entry>,
    ) -> Result<()> {
        super::write_figure(
            &self.dir.join(name),
            &Figure {
                title: self.title(heading),
                subtitle: self.subtitle.clone(),
                x_label: "time t [s]".into(),
                legend,
                panels,
            },
        )
    }

    /// Path: top view and altitude profile.
    fn write_path(&self) -> Result<()> {
        let neh = |s: &Sample| [s.x[0], s.x[1], -s.x[2]];
        let ref_neh = |s: &Sample| {
            let p = s.reference.position;
            [p[0], p[1], -p[2]]
        };
        let mut tracks = vec![Track {
            points: self.traces[0].iter().map(|s| ref_neh(s)).collect(),
            pen: Pen::reference(),
        }];
        // The first spec last, so it lies on top.
        for (i, tr) in self.traces.iter().enumerate().rev() {
            tracks.push(Track {
                points: tr.iter().map(|s| neh(s)).collect(),
                pen: Pen::flown(i),
            });
        }
        super::write_path(
            &self.dir.join("path"),
            &PathFigure {
                title: self.title("flight path"),
                subtitle: self.subtitle.clone(),
                legend: self.legend.clone(),
                tracks,
            },
        )
    }

    fn write_position(&self) -> Result<()> {
        let e_tr =
            |s: &Sample| fsmc_sim::metrics::e_tr(&[s.x[0], s.x[1], s.x[2]], &s.reference.position);
        let panels = vec![
            self.tracked("north [m]", &|s| s.x[0], Some(&|s| s.reference.position[0])),
            self.tracked("east [m]", &|s| s.x[1], Some(&|s| s.reference.position[1])),
            self.tracked(
                "altitude h [m]",
                &|s| -s.x[2],
                Some(&|s| -s.reference.position[2]),
            ),
            self.tracked("tracking error e_tr [m]", &e_tr, None),
        ];
        self.figure("position", "position tracking", panels, self.legend.clone())
    }

    fn write_attitude(&self) -> Result<()> {
        let mut legend = self.legend.clone();
        legend[0].label = if self.single() {
            "attitude reference".into()
        } else {
            "attitude reference (each run's own, in its colour)".into()
        };
        let reference = |k: usize| move |s: &Sample| s.command.attitude_reference[k] * DEG;
        let panels = vec![
            self.own_reference("roll φ [deg]", &|s| s.x[6] * DEG, &reference(0)),
            self.own_reference("pitch θ [deg]", &|s| s.x[7] * DEG, &reference(1)),
            self.own_reference("yaw ψ [deg]", &|s| s.x[8] * DEG, &reference(2)),
        ];
        self.figure("attitude", "attitude tracking", panels, legend)
    }

    fn write_actuators(&self) -> Result<()> {
        let limits = self.first().flight.limits;
        let limit = |a: Actuator| vec![limits.of(a).min, limits.of(a).max];
        let mut legend = self.runs_legend("limit");
        if self.single() {
            legend[0].label = "commanded".into();
        }
        let mut panels = vec![self.command(
            "thrust U1 [N]",
            &|s| Actuator::Thrust.of(&s.command),
            limit(Actuator::Thrust),
        )];
        if self.full_plant() {
            panels.push(self.command("throttle δt [-]", &|s| s.command.delta_t, vec![0.0, 1.0]));
        }
        panels.extend([
            self.command(
                "aileron δa [rad]",
                &|s| s.command.delta_a,
                limit(Actuator::Aileron),
            ),
            self.command(
                "elevator δe [rad]",
                &|s| s.command.delta_e,
                limit(Actuator::Elevator),
            ),
            self.command(
                "rudder δr [rad]",
                &|s| s.command.delta_r,
                limit(Actuator::Rudder),
            ),
        ]);
        self.figure("actuators", "actuator commands and limits", panels, legend)
    }

    fn write_airdata(&self) -> Result<()> {
        let env = &self.first().model.plant.envelope;
        let air = |y_label: &str, g: Get, limits: Vec<f64>| Panel {
            limits,
            ..self.tracked(y_label, g, None)
        };
        let panels = vec![
            air(
                "airspeed Va [m/s]",
                &|s| s.state.va,
                vec![env.airspeed.min, env.airspeed.max],
            ),
            air(
                "angle of attack α [deg]",
                &|s| s.state.alpha * DEG,
                vec![env.alpha.min * DEG, env.alpha.max * DEG],
            ),
            air("sideslip β [deg]", &|s| s.state.beta * DEG, vec![]),
        ];
        self.figure(
            "airdata",
            "air data and envelope",
            panels,
            self.runs_legend("envelope"),
        )
    }
}
