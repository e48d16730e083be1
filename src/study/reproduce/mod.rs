//! [`reproduce`]: the paper's Figs. 2-4 on its linear plant and on the physics plants, the
//! frontier of trigger rules, and Tables II for event-driven dHDP on the cart-pole (under the
//! physics protocol and Si & Wang's), as JSON, markdown and SVG in one folder per plant, and
//! an `index.html` linking every figure and table of the folder.

mod physics;

use self::physics::physics;
use super::timing::Timing;
use crate::algorithm::trigger::parse_groups;
use crate::error::Error;
use crate::experiment::config::Config;
use crate::experiment::noise::NoiseSpec;
use crate::experiment::runner::RunOutcome;
use crate::figures::svg;
use crate::figures::{
    eta_curves, events_point, frontier_of, plain_runs, record_runs, state_curves, table_row,
    trigger_runs, Budget, CurveFigure, EventsFigure, Recorded, Table,
};
use crate::results::write_json;
use std::path::{Path, PathBuf};

/// What `reproduce` makes, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct Reproduce {
    /// Where the figures go (one folder per plant).
    pub out_dir: PathBuf,
    /// Seeds per β on the linear plant (and per cell of its frontier).
    pub seeds: usize,
    /// Seeds per β on the physics plants (each run learns over up to 1000 trials).
    pub physics_seeds: usize,
    /// Seeds per trigger rule and parameter in the physics plants' frontier.
    pub frontier_seeds: usize,
    /// Seeds per row of Si & Wang's Table II reproduced with their protocol (cart-pole).
    pub si_wang_seeds: usize,
    /// Steps of a successful trial in that table (Si & Wang 2001: 600,000).
    pub si_wang_steps: usize,
    /// The plants, or `["all"]` (every primary plant of the registry).
    pub plants: Vec<String>,
    /// The parts to make.
    pub parts: Parts,
}

/// What a caller hears while [`reproduce`] works: a stage starts, a stage ends, a file was
/// written. Every method does nothing by default.
pub trait Reporter {
    /// The work has `stages` stages (one per figure, or per noise condition of a Table II).
    fn start(&self, stages: u64) {
        let _ = stages;
    }
    /// The stage `what` starts.
    fn stage(&self, what: String) {
        let _ = what;
    }
    /// The current stage ended.
    fn step(&self) {}
    /// A line for the user (`wrote …`); an error stops the work (an unwritable stdout).
    fn say(&self, line: String) -> Result<(), Error> {
        let _ = line;
        Ok(())
    }
}

/// Says `line`, and ends the stage.
fn line(report: &dyn Reporter, line: String) -> Result<(), Error> {
    report.step();
    report.say(line)
}

/// Which parts of [`reproduce`] run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parts {
    /// Figs. 2-4 (and the cart-pole's Table II under the physics protocol).
    pub figures: bool,
    /// The frontier of trigger rules.
    pub frontier: bool,
    /// Si & Wang's Table II under their own protocol (cart-pole).
    pub si_wang: bool,
}

impl Parts {
    /// The names `--parts` takes, in the order they run.
    pub const NAMES: [&'static str; 3] = ["figures", "frontier", "si-wang"];

    /// `all`, or a comma-separated list of [`Parts::NAMES`], each at most once.
    pub fn parse(text: &str) -> Result<Self, Error> {
        if text == "all" {
            return Ok(Self::ALL);
        }
        let mut parts = Self {
            figures: false,
            frontier: false,
            si_wang: false,
        };
        for name in text.split(',').map(str::trim) {
            let slot = match name {
                "figures" => &mut parts.figures,
                "frontier" => &mut parts.frontier,
                "si-wang" => &mut parts.si_wang,
                _ => {
                    return Err(Error::bad(
                        "parts",
                        format!("'{name}' is not one of all, {}", Self::NAMES.join(", ")),
                    ))
                }
            };
            if *slot {
                return Err(Error::bad("parts", format!("{name} is given twice")));
            }
            *slot = true;
        }
        Ok(parts)
    }

    /// Every part.
    pub const ALL: Parts = Parts {
        figures: true,
        frontier: true,
        si_wang: true,
    };

    /// The names of the parts chosen, in [`Parts::NAMES`]' order.
    pub fn names(&self) -> Vec<&'static str> {
        [self.figures, self.frontier, self.si_wang]
            .iter()
            .zip(Self::NAMES)
            .filter(|(on, _)| **on)
            .map(|(_, name)| name)
            .collect()
    }
}

/// β values of the trajectory and drift figures.
const CURVE_BETAS: &[f64] = &[0.0, 1e-4, 1e-3, 1e-2, 1e-1];
/// β grid of Fig. 3 on the linear plant: half decades, so the events fall gradually.
const LINEAR_GRID: &[f64] = &[
    0.0, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1,
];
/// β grid of Fig. 3 on the physics plants, merged with each plant's own sweep grid.
const PHYSICS_GRID: &[f64] = &[0.0, 1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1, 3e-1];
/// β values of the physics plants' drift figure: with learned weights `‖ω_a‖ L_a` is large,
/// so the threshold of eq. 25 is small and useful β values are larger than from scratch.
const DRIFT_BETAS: &[f64] = &[0.0, 0.01, 0.1, 1.0, 10.0, 100.0];

/// The registry row of `name`.
fn row(name: &str) -> Result<&'static edhdp_plants::PlantRow, Error> {
    edhdp_plants::row(name).ok_or_else(|| Error::bad("plants", format!("unknown plant '{name}'")))
}

/// The plant `name`.
fn plant(name: &str) -> Result<Box<dyn edhdp_plants::Plant>, Error> {
    edhdp_plants::by_name(name)
        .ok_or_else(|| Error::bad("plants", format!("unknown plant '{name}'")))
}

fn fail(e: crate::experiment::runner::RunError) -> Error {
    Error::from(e)
}

fn save<T: serde::Serialize>(dir: &Path, name: &str, value: &T) -> Result<PathBuf, Error> {
    let path = dir.join(format!("{name}.json"));
    write_json(&path, value)?;
    Ok(path)
}

/// Writes `dir/name.json` and, with `draw`, `dir/name.svg`, and says so in `report`.
fn figure<T: serde::Serialize>(
    dir: &Path,
    name: &str,
    value: &T,
    draw: impl FnOnce() -> Result<String, Error>,
    report: &dyn Reporter,
) -> Result<(), Error> {
    let svg = dir.join(format!("{name}.svg"));
    let text = draw().map_err(|e| Error::input(&svg, e.to_string()))?;
    let json = save(dir, name, value)?;
    crate::results::write_atomic(&svg, text.as_bytes())?;
    line(
        report,
        format!("wrote {} and {}", json.display(), svg.display()),
    )
}

/// Fig. 2 of one plant: the state responses of recorded runs, one curve per β.
struct Fig2<'a> {
    /// The plant's name.
    plant: &'a str,
    /// The setting in words, for the figure's JSON.
    setting: String,
    /// The configuration's seed.
    seed: u64,
    /// The β of each set of runs.
    betas: &'a [f64],
    /// The runs, one set per β.
    runs: &'a [Vec<Recorded>],
    /// The components shown: their index in the state and their name in the JSON.
    which: &'a [(usize, &'a str)],
    /// The state's dimension.
    m: usize,
    /// The steps each curve covers.
    steps: usize,
    /// The figure's title.
    title: String,
    /// The panels' labels, one per component shown.
    labels: &'a [&'a str],
    /// The step's length in seconds, for a time axis; `None` counts steps.
    dt: Option<f64>,
}

impl Fig2<'_> {
    /// Writes `dir/fig2.json` and `dir/fig2.svg`.
    fn write(self, dir: &Path, report: &dyn Reporter) -> Result<(), Error> {
        let fig = CurveFigure {
            figure: "fig2".into(),
            plant: self.plant.into(),
            setting: self.setting,
            seed: self.seed,
            curves: self
                .betas
                .iter()
                .zip(self.runs)
                .map(|(&b, r)| state_curves(r, b, self.m, self.which, self.steps))
                .collect(),
        };
        let draw = || svg::curves(&fig, &self.title, self.labels, self.dt, false);
        figure(dir, "fig2", &fig, draw, report)
    }
}

/// Fig. 3 of one plant: learning events and success versus β, one point per β of its runs.
struct Fig3<'a> {
    /// The plant's name.
    plant: &'a str,
    /// The setting in words, for the figure's JSON.
    setting: String,
    /// The configuration's seed.
    seed: u64,
    /// The β of each set of runs.
    betas: &'a [f64],
    /// The runs, one set per β.
    runs: &'a [Vec<RunOutcome>],
    /// The figure's title.
    title: String,
}

impl Fig3<'_> {
    /// Writes `dir/fig3.json` and `dir/fig3.svg`.
    fn write(self, dir: &Path, report: &dyn Reporter) -> Result<(), Error> {
        let fig = EventsFigure {
            figure: "fig3".into(),
            plant: self.plant.into(),
            setting: self.setting,
            seed: self.seed,
            points: self
                .betas
                .iter()
                .zip(self.runs)
                .map(|(&b, r)| events_point(b, &r.iter().map(|o| &o.metrics).collect::<Vec<_>>()))
                .collect(),
        };
        figure(dir, "fig3", &fig, || svg::events(&fig, &self.title), report)
    }
}

fn noise(specs: &[&str]) -> Vec<NoiseSpec> {
    specs
        .iter()
        .map(|s| s.parse().expect("the built-in noise specs parse"))
        .collect()
}

/// Makes the parts `args.parts` asks for on `args.plants`, into `args.out_dir` (one folder per
/// plant, each made and locked before the work starts); `report` hears of every stage and file.
pub fn reproduce(args: &Reproduce, report: &dyn Reporter) -> Result<(), Error> {
    for (field, n) in [
        ("seeds", args.seeds),
        ("physics_seeds", args.physics_seeds),
        ("frontier_seeds", args.frontier_seeds),
        ("si_wang_seeds", args.si_wang_seeds),
    ] {
        if n == 0 {
            return Err(Error::invalid(field, format!("{field} must be at least 1")));
        }
    }
    if args.si_wang_steps == 0 || args.si_wang_steps > crate::experiment::config::MAX_STEPS {
        return Err(Error::invalid(
            "si_wang_steps",
            format!(
                "si_wang_steps must be between 1 and {}, got {}",
                crate::experiment::config::MAX_STEPS,
                args.si_wang_steps
            ),
        ));
    }
    let primary: Vec<&str> = edhdp_plants::primary().map(|r| r.name).collect();
    let plants: Vec<&str> = if args.plants.len() == 1 && args.plants[0] == "all" {
        primary.clone()
    } else {
        args.plants.iter().map(|p| p.trim()).collect()
    };
    let parts = args.parts;
    let mut stages = 0;
    // The plants that have something to make among the parts asked for.
    let mut busy: Vec<&str> = Vec::new();
    for (i, name) in plants.iter().enumerate() {
        // The linear plant has the paper's figures; a plant with learning defaults the
        // physics figures, and the cart-pole also both Tables II.
        let frontier = u64::from(parts.frontier);
        let work = match edhdp_plants::row(name).filter(|r| r.is_primary()) {
            Some(r) if r.name == "linear" => 4 * u64::from(parts.figures) + frontier,
            Some(r) if r.learning.is_some() => {
                let cartpole = r.name == "cartpole";
                // The frontier twice: at update budgets and at cycle budgets.
                u64::from(parts.figures) * (3 + if cartpole { 7 } else { 0 })
                    + 2 * frontier
                    + if cartpole && parts.si_wang {
                        SI_WANG_ROWS as u64
                    } else {
                        0
                    }
            }
            _ => {
                return Err(Error::bad(
                    "plants",
                    format!("'{name}' is not one of all, {}", primary.join(", ")),
                ))
            }
        };
        if plants[..i].contains(name) {
            return Err(Error::bad("plants", format!("{name} is given twice")));
        }
        if work > 0 {
            stages += work;
            busy.push(name);
        }
    }
    let plants = busy;
    if stages == 0 {
        return Err(Error::bad(
            "parts",
            format!(
                "{} makes nothing for the plants {} (si-wang is made for the cart-pole only)",
                parts.names().join(","),
                args.plants.join(",")
            ),
        ));
    }
    // Every folder is made, checked and locked before the work starts.
    let _lock = crate::results::files::prepare_dir(&args.out_dir)?;
    let mut dirs = Vec::new();
    for name in &plants {
        let dir = args.out_dir.join(name);
        let _ = crate::results::files::prepare_dir(&dir)?;
        dirs.push(dir);
    }
    report.start(stages);
    let mut timing = Timing::new();
    for (name, dir) in plants.iter().zip(&dirs) {
        if parts.figures {
            timing.part(name, "figures", || match *name {
                "linear" => linear(dir, args.seeds, report),
                _ => physics(name, dir, args.physics_seeds, report),
            })?;
        }
        let seeds = if *name == "linear" {
            args.seeds
        } else {
            args.frontier_seeds
        };
        if parts.frontier {
            timing.part(name, "frontier", || frontier(name, dir, seeds, report))?;
        }
        if *name == "cartpole" && parts.si_wang {
            timing.part(name, "si-wang", || {
                table2_si_wang(dir, args.si_wang_seeds, args.si_wang_steps, report)
            })?;
        }
    }
    for line in timing.finish(&args.out_dir)? {
        report.say(line)?;
    }
    let index = crate::report::index::write_index(&args.out_dir)?;
    report.say(format!("wrote {}", index.display()))
}

/// Rows of Si & Wang's Table II reproduced.
const SI_WANG_ROWS: usize = 9;

/// Si & Wang 2001's Table II with their own protocol (`--protocol si-wang`): every noise
/// condition beside the success rate and mean trials they report (100 runs each). Their
/// Gaussian sensor noise is read both as a variance in rad² and in deg².
fn table2_si_wang(
    dir: &Path,
    seeds: usize,
    steps: usize,
    report: &dyn Reporter,
) -> Result<(), Error> {
    let p = plant("cartpole")?;
    let mut base = Config::with_protocol(p.as_ref(), crate::experiment::protocol::Protocol::SiWang);
    base.steps = steps;
    let deg = 1f64.to_radians();
    let gauss = |var: f64| format!("sensor.2:gauss:0,{}", var.sqrt());
    let conditions: [(&str, Vec<String>, &str); SI_WANG_ROWS] = [
        ("none", vec![], "100 %, 6 trials"),
        (
            "actuator uniform ±5 % of F_max",
            vec!["actuator:uniform:-0.5,0.5".into()],
            "100 %, 8 trials",
        ),
        (
            "actuator uniform ±10 % of F_max",
            vec!["actuator:uniform:-1,1".into()],
            "100 %, 14 trials",
        ),
        (
            "sensor θ(1+ρ), ρ uniform ±5 %",
            vec!["sensor.2:mul-uniform:-0.05,0.05".into()],
            "100 %, 32 trials",
        ),
        (
            "sensor θ(1+ρ), ρ uniform ±10 %",
            vec!["sensor.2:mul-uniform:-0.1,0.1".into()],
            "100 %, 54 trials",
        ),
        (
            "sensor θ + Gaussian, variance 0.1 rad²",
            vec![gauss(0.1)],
            "100 %, 164 trials",
        ),
        (
            "sensor θ + Gaussian, variance 0.2 rad²",
            vec![gauss(0.2)],
            "100 %, 193 trials",
        ),
        (
            "sensor θ + Gaussian, variance 0.1 deg²",
            vec![gauss(0.1 * deg * deg)],
            "100 %, 164 trials (variance 0.1)",
        ),
        (
            "sensor θ + Gaussian, variance 0.2 deg²",
            vec![gauss(0.2 * deg * deg)],
            "100 %, 193 trials (variance 0.2)",
        ),
    ];
    let mut rows = Vec::new();
    for (i, (condition, specs, reported)) in conditions.iter().enumerate() {
        report.stage(format!(
            "cartpole: Si & Wang's Table II, noise {} of {SI_WANG_ROWS}",
            i + 1
        ));
        let mut c = base.clone();
        c.noise = noise(&specs.iter().map(String::as_str).collect::<Vec<_>>());
        let runs = plain_runs(&c, &[0.0], seeds).map_err(fail)?;
        let mut row = table_row(condition, &c.noise, &[0.0], &runs);
        row.reference = Some((*reported).into());
        rows.push(row);
        report.step();
    }
    let table = Table {
        table: "table2-si-wang".into(),
        plant: "cartpole".into(),
        setting: format!(
            "cartpole, the si-wang protocol (Si & Wang 2001), {seeds} seeds, success = a trial of {steps} steps within 1000; each cell: successes, mean trials of the successful runs counted from the run's start (a re-draw of the weights does not start a new run; in brackets: counted from their last re-draw), and the share of the successes that needed no re-draw (where a run re-drew); 'reported' is Si & Wang's Table II (100 runs)"
        ),
        betas: vec![0.0],
        rows,
    };
    let j = save(dir, "table2-si-wang", &table)?;
    let md = dir.join("table2-si-wang.md");
    crate::results::write_atomic(&md, table.markdown().as_bytes())?;
    report.say(format!("wrote {} and {}", j.display(), md.display()))?;
    Ok(())
}

fn linear(dir: &Path, seeds: usize, report: &dyn Reporter) -> Result<(), Error> {
    let p = plant("linear")?;
    let base = Config::for_plant(p.as_ref());
    let setting = |s: &str| {
        format!("linear plant, paper settings (N_h = 6, l = 0.1, weights ±0.4, Q = I, R = 0.1, x0 = [-1, 1]), {seeds} seeds; {s}")
    };

    // Fig. 2: state trajectories.
    report.stage("linear: Fig. 2".into());
    let mut c = base.clone();
    c.steps = 600;
    let runs = record_runs(&c, CURVE_BETAS, seeds, &|_, _| None).map_err(fail)?;
    Fig2 {
        plant: "linear",
        setting: setting("600 steps; median and interquartile range over seeds"),
        seed: c.seed,
        betas: CURVE_BETAS,
        runs: &runs,
        which: &[(0, "x1"), (1, "x2")],
        m: 2,
        steps: 600,
        title: "Fig. 2, linear plant: state trajectories".into(),
        labels: &["x1", "x2"],
        dt: None,
    }
    .write(dir, report)?;

    // Fig. 3: events versus β.
    report.stage("linear: Fig. 3".into());
    let mut c = base.clone();
    c.steps = 1000;
    let runs = plain_runs(&c, LINEAR_GRID, seeds).map_err(fail)?;
    Fig3 {
        plant: "linear",
        setting: setting("1000 steps"),
        seed: c.seed,
        betas: LINEAR_GRID,
        runs: &runs,
        title: "Fig. 3, linear plant: learning events versus β".into(),
    }
    .write(dir, report)?;

    // Fig. 4: weight drift under the paper's noise, and under a tenth of it.
    for (name, spec, what) in [
        (
            "fig4",
            "process:gauss:0.1,1@100..300",
            "the paper's noise N(0.1, 1)",
        ),
        (
            "fig4-small-noise",
            "process:gauss:0.01,0.1@100..300",
            "a tenth of the paper's noise, N(0.01, 0.1²)",
        ),
    ] {
        report.stage(format!("linear: {name}"));
        let mut c = base.clone();
        c.steps = 500;
        c.agent.time_driven_steps = 100;
        c.noise = noise(&[spec]);
        let runs = record_runs(&c, CURVE_BETAS, seeds, &|_, _| None).map_err(fail)?;
        let fig = CurveFigure {
            figure: name.into(),
            plant: "linear".into(),
            setting: setting(&format!(
                "500 steps: 0-99 time-driven without noise, {what} added to x(k+1) on steps 100-299, none after"
            )),
            seed: c.seed,
            curves: CURVE_BETAS
                .iter()
                .zip(&runs)
                .map(|(&b, r)| eta_curves(r, b, 500))
                .collect(),
        };
        let title = format!("Fig. 4, linear plant: weight variation η(k) under {what}");
        figure(
            dir,
            name,
            &fig,
            || svg::curves(&fig, &title, &["η (eq. 39)"], None, true),
            report,
        )?;
    }
    Ok(())
}

fn table2(
    dir: &Path,
    base: &Config,
    betas: &[f64],
    seeds: usize,
    report: &dyn Reporter,
) -> Result<(), Error> {
    let conditions: [(&str, Vec<&str>); 7] = [
        ("none", vec![]),
        (
            "actuator uniform ±5 % of F_max",
            vec!["actuator:uniform:-0.5,0.5"],
        ),
        (
            "actuator uniform ±10 % of F_max",
            vec!["actuator:uniform:-1,1"],
        ),
        (
            "sensor θ(1+ρ), ρ uniform ±5 %",
            vec!["sensor.2:mul-uniform:-0.05,0.05"],
        ),
        (
            "sensor θ(1+ρ), ρ uniform ±10 %",
            vec!["sensor.2:mul-uniform:-0.1,0.1"],
        ),
        (
            "sensor θ + Gaussian, variance 0.1 rad²",
            vec!["sensor.2:gauss:0,0.31622776601683794"],
        ),
        (
            "sensor θ + Gaussian, variance 0.2 rad²",
            vec!["sensor.2:gauss:0,0.4472135954999579"],
        ),
    ];
    let mut rows = Vec::new();
    for (i, (condition, specs)) in conditions.iter().enumerate() {
        report.stage(format!("cartpole: Table II, noise {} of 7", i + 1));
        let mut c = base.clone();
        c.noise = noise(specs);
        let runs = plain_runs(&c, betas, seeds).map_err(fail)?;
        rows.push(table_row(condition, &c.noise, betas, &runs));
        report.step();
    }
    let table = Table {
        table: "table2".into(),
        plant: "cartpole".into(),
        setting: format!(
            "cartpole, the physics protocol, {seeds} seeds; each cell: successes, mean trials of the successful runs counted from the run's start (a re-draw of the weights does not start a new run; in brackets: counted from their last re-draw), the share of the successes that needed no re-draw (where a run re-drew), updates per step as a share of time-driven (β = 0) in the same row"
        ),
        betas: betas.to_vec(),
        rows,
    };
    let j = save(dir, "table2", &table)?;
    let md = dir.join("table2.md");
    crate::results::write_atomic(&md, table.markdown().as_bytes())?;
    report.say(format!("wrote {} and {}", j.display(), md.display()))?;
    Ok(())
}

/// The frontier of trigger rules on `name`: `frontier.json` and `.svg` (success or cost
/// versus updates per step, one curve per rule) and `frontier.md`, the verdict at matched
/// budgets; on a physics plant (whose updates run many training cycles, fewer when the
/// tolerances stop them) also `frontier-cycles.json`, `.svg` and `.md`, the same runs at
/// matched budgets of training cycles per step.
fn frontier(name: &str, dir: &Path, seeds: usize, report: &dyn Reporter) -> Result<(), Error> {
    report.stage(format!("{name}: frontier of trigger rules"));
    let p = plant(name)?;
    let base = Config::for_plant(p.as_ref());
    let triggers = parse_groups(row(name)?.frontier)?;
    let runs = trigger_runs(&base, &triggers, seeds).map_err(fail)?;
    let cells: Vec<_> = triggers
        .iter()
        .zip(&runs)
        .map(|(t, r)| (*t, r.iter().map(|o| &o.metrics).collect::<Vec<_>>()))
        .collect();
    let setting = format!(
        "{name}, the {} protocol, {seeds} seeds per cell; x = all updates over all steps of a cell",
        base.protocol
    );
    let fig = frontier_of(name, &setting, &cells);
    let mut budgets = vec![(Budget::Updates, fig.clone())];
    if name != "linear" {
        let mut cycles = fig.at_budget(Budget::Cycles);
        cycles.setting = format!(
            "{name}, the {} protocol, {seeds} seeds per cell; x = all training cycles (critic \
             + actor) over all steps of a cell",
            base.protocol
        );
        budgets.push((Budget::Cycles, cycles));
    }
    for (i, (budget, fig)) in budgets.iter().enumerate() {
        if i > 0 {
            report.stage(format!("{name}: frontier at {}", budget.plural()));
        }
        let md = dir.join(format!("{}.md", budget.figure()));
        crate::results::write_atomic(&md, fig.verdict_markdown().as_bytes())?;
        figure(
            dir,
            budget.figure(),
            fig,
            || {
                svg::frontier(
                    fig,
                    &format!(
                        "{name}: trigger rules at equal {} ({seeds} seeds)",
                        budget.plural()
                    ),
                )
            },
            report,
        )?;
        report.say(format!("wrote {}", md.display()))?;
    }
    Ok(())
}
