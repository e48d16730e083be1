//! The paper's figures on a physics plant (Figs. 2, 3 and 4 under the physics protocol, and
//! Table II on the cart-pole): [`physics`], one figure per method of [`Physics`].

use super::{
    fail, figure, noise, plant, row, table2, Fig2, Fig3, Reporter, DRIFT_BETAS, PHYSICS_GRID,
};
use crate::algorithm::networks::Weights;
use crate::error::Error;
use crate::experiment::config::Config;
use crate::experiment::runner::RunOutcome;
use crate::figures::svg;
use crate::figures::{eta_curves, plain_runs, record_runs, CurveFigure};
use std::path::Path;

/// One physics plant's part of `reproduce`: what its figures share.
struct Physics<'a> {
    /// The plant's name.
    name: &'a str,
    /// Its folder.
    dir: &'a Path,
    /// Seeds per configuration.
    seeds: usize,
    /// Who hears of every stage and file.
    report: &'a dyn Reporter,
    /// The plant.
    p: Box<dyn edhdp_plants::Plant>,
    /// Its default configuration (the physics protocol).
    base: Config,
}

/// Figs. 3, 2 and 4 of the physics plant `name` (and Table II on the cart-pole) into `dir`, each
/// configuration over `seeds` seeds.
pub(super) fn physics(
    name: &str,
    dir: &Path,
    seeds: usize,
    report: &dyn Reporter,
) -> Result<(), Error> {
    let p = plant(name)?;
    let base = Config::for_plant(p.as_ref());
    // The plant's useful range of eq. 25 (its registry row): Fig. 3 adds its sweep grid to
    // the common one, Fig. 2 and Table II use its figure β values.
    let learning = row(name)?
        .learning
        .ok_or_else(|| Error::invalid("plants", format!("{name} has no physics protocol")))?;
    let mut grid: Vec<f64> = PHYSICS_GRID.iter().chain(learning.betas).copied().collect();
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    let physics = Physics {
        name,
        dir,
        seeds,
        report,
        p,
        base,
    };
    let runs = physics.fig3(&grid)?;
    // The weights each (β, seed) run ended with.
    let learned = |beta: f64, seed: u64| -> Option<Weights> {
        let b = grid.iter().position(|g| *g == beta)?;
        runs[b]
            .iter()
            .find(|o| o.seed == seed)
            .and_then(|o| o.final_weights.clone())
    };
    physics.fig2(learning.figure_betas, &learned)?;
    physics.fig4(&learned)?;
    if name == "cartpole" {
        table2(dir, &physics.base, learning.figure_betas, seeds, report)?;
    }
    Ok(())
}

impl Physics<'_> {
    /// The setting a figure records: the plant, the protocol and the seeds, then `s`.
    fn setting(&self, s: &str) -> String {
        format!(
            "{}, the physics protocol (README), {} seeds; {s}",
            self.name, self.seeds
        )
    }

    /// Fig. 3: events and success versus β over `grid`, learning from scratch; the runs, for
    /// the weights they ended with.
    fn fig3(&self, grid: &[f64]) -> Result<Vec<Vec<RunOutcome>>, Error> {
        let (name, dir, seeds, report, base) =
            (self.name, self.dir, self.seeds, self.report, &self.base);
        report.stage(format!("{name}: Fig. 3"));
        let runs = plain_runs(base, grid, seeds).map_err(fail)?;
        Fig3 {
            plant: name,
            setting: self.setting("runs of up to 1000 trials, success = a trial of 5000 steps"),
            seed: base.seed,
            betas: grid,
            runs: &runs,
            title: format!("Fig. 3, {name}: learning events versus β"),
        }
        .write(dir, report)?;
        Ok(runs)
    }

    /// Fig. 2: the learned controller's response from x0 at each of `curve_betas`, still
    /// learning at its β, from the weights `learned` gives.
    fn fig2(
        &self,
        curve_betas: &[f64],
        learned: &(dyn Fn(f64, u64) -> Option<Weights> + Sync),
    ) -> Result<(), Error> {
        let Physics {
            name,
            dir,
            seeds,
            report,
            ref p,
            ref base,
        } = *self;
        let (m, dt) = (p.state_dim(), p.dt());
        report.stage(format!("{name}: Fig. 2"));
        let mut c = base.clone();
        c.steps = 250;
        c.max_trials = 1;
        let rec = record_runs(&c, curve_betas, seeds, &|b, seed| {
            learned(curve_betas[b], seed)
        })
        .map_err(fail)?;
        // The components the plant's registry row shows, named as in its state.
        let shown = row(name)?.shown;
        let which: Vec<(usize, &str)> = shown
            .iter()
            .map(|&(i, _)| (i, p.state_names()[i]))
            .collect();
        let labels: Vec<&str> = shown.iter().map(|&(_, label)| label).collect();
        Fig2 {
            plant: name,
            setting: self.setting("the weights each run ended with, from x0 for 250 steps (5 s), learning on at the same β; a curve stops where a trial failed"),
            seed: c.seed,
            betas: curve_betas,
            runs: &rec,
            which: &which,
            m,
            steps: 250,
            title: format!("Fig. 2, {name}: response of the learned controller"),
            labels: &labels,
            dt,
        }
        .write(dir, report)?;
        Ok(())
    }

    /// Fig. 4: drift under process noise, from the weights `learned` time-driven.
    fn fig4(&self, learned: &(dyn Fn(f64, u64) -> Option<Weights> + Sync)) -> Result<(), Error> {
        let (name, dir, seeds, report, base) =
            (self.name, self.dir, self.seeds, self.report, &self.base);
        let m = self.p.state_dim();
        report.stage(format!("{name}: Fig. 4"));
        let scale = base
            .agent
            .input_scale
            .clone()
            .unwrap_or_else(|| vec![1.0; m + 1]);
        let specs: Vec<String> = (0..m)
            .map(|i| format!("process.{i}:gauss:0,{}@100..300", 0.02 * scale[i]))
            .collect();
        let mut c = base.clone();
        c.steps = 500;
        c.agent.time_driven_steps = 100;
        c.noise = noise(&specs.iter().map(String::as_str).collect::<Vec<_>>());
        let rec =
            record_runs(&c, DRIFT_BETAS, seeds, &|_, seed| learned(0.0, seed)).map_err(fail)?;
        let fig = CurveFigure {
            figure: "fig4".into(),
            plant: name.into(),
            setting: self.setting("from the weights each seed learned time-driven: 0-99 time-driven without noise, Gaussian noise of 2 % of each state component's scale added to x(k+1) on steps 100-299, none after; failed trials restart"),
            seed: c.seed,
            curves: DRIFT_BETAS
                .iter()
                .zip(&rec)
                .map(|(&b, r)| eta_curves(r, b, 500))
                .collect(),
        };
        for (b, r) in DRIFT_BETAS.iter().zip(&rec) {
            let events: u64 = r.iter().map(|x| x.outcome.metrics.events).sum();
            let steps: usize = r.iter().map(|x| x.outcome.metrics.steps).sum();
            report.say(format!(
                "{name} fig4 beta {b}: {:.3} events per step",
                events as f64 / steps as f64
            ))?;
        }
        figure(
            dir,
            "fig4",
            &fig,
            || {
                // Six β whose bands overlap on one log axis: one panel each.
                svg::small_multiples(
                    &fig,
                    &format!("Fig. 4, {name}: weight variation η(k) under process noise"),
                    "η (eq. 39)",
                    None,
                    true,
                )
            },
            report,
        )?;
        Ok(())
    }
}
