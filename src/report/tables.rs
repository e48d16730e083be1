//! The report's tables: each plant's cells (sortable, each cell's configuration on demand) and,
//! when several learners are present, learners × plants.

use crate::figures::aggregates::configuration;
use crate::figures::frontier_point;
use crate::report::page::{anchor, esc, num, num_td, opt_td, table, text_td};
use crate::report::Named;
use crate::results::Cell;
use std::fmt::Write as _;

/// What a row of a plant's table shows of a cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Row<'a> {
    /// The file's name.
    pub file: &'a str,
    /// The cell.
    pub cell: &'a Cell,
    /// Its configuration: the trigger, led by the learner unless `dhdp`.
    pub configuration: String,
    /// All updates over all steps of the cell.
    pub updates_per_step: f64,
    /// All training cycles over all steps, where every run recorded them.
    pub cycles_per_step: Option<f64>,
    /// Mean trials of the runs that succeeded.
    pub trials: Option<f64>,
    /// Mean environment steps per run.
    pub steps: Option<f64>,
    /// Median environment steps of the runs that succeeded (the aggregate's
    /// `steps_to_success`).
    pub steps_to_success: Option<f64>,
    /// CPU seconds of all the cell's runs over its successes: the compute one success costs,
    /// where the runs recorded their CPU time (a file of schema 4) and some succeeded.
    pub cpu_per_success: Option<f64>,
}

/// The row of `cell` of the file `file`.
pub fn row<'a>(file: &'a str, cell: &'a Cell) -> Row<'a> {
    let metrics: Vec<_> = cell.runs.iter().map(|r| &r.metrics).collect();
    let point = frontier_point(cell.config.agent.trigger.parameter, &metrics);
    let ok: Vec<f64> = metrics
        .iter()
        .filter(|m| m.success)
        .map(|m| m.trials as f64)
        .collect();
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let steps: Vec<f64> = metrics.iter().map(|m| m.steps as f64).collect();
    Row {
        file,
        cell,
        configuration: configuration(cell),
        updates_per_step: point.updates_per_step,
        cycles_per_step: point.cycles_per_step,
        trials: mean(&ok),
        steps: mean(&steps),
        steps_to_success: cell
            .aggregate
            .metrics
            .get(crate::experiment::metrics::STEPS_TO_SUCCESS)
            .map(|s| s.median),
        cpu_per_success: cell.cpu_seconds_per_success(),
    }
}

/// The plants of `files`, in the order they first appear.
pub fn plant_names(files: &[Named]) -> Vec<String> {
    let mut plants: Vec<String> = Vec::new();
    for c in files.iter().flat_map(|f| &f.file.cells) {
        if !plants.contains(&c.config.plant) {
            plants.push(c.config.plant.clone());
        }
    }
    plants
}

/// The rows of `plant` over `files`, in the files' order.
pub fn rows_of<'a>(files: &'a [Named], plant: &str) -> Vec<Row<'a>> {
    files
        .iter()
        .flat_map(|f| {
            f.file
                .cells
                .iter()
                .filter(move |c| c.config.plant == plant)
                .map(move |c| row(&f.name, c))
        })
        .collect()
}

/// A cell's configuration on demand: the plant's parameters and the whole `config` as JSON.
fn details(r: &Row<'_>) -> String {
    let params: Vec<String> = r
        .cell
        .plant
        .parameters
        .iter()
        .map(|p| format!("{} = {} {}", p.name, p.value, p.unit))
        .collect();
    let config = serde_json::to_string_pretty(&r.cell.config).unwrap_or_default();
    format!(
        "<details><summary>{}</summary><p class=\"note\">{} runs of seeds {}..{}; plant \
         parameters: {}</p><pre>{}</pre></details>",
        esc(&r.configuration),
        r.cell.runs.len(),
        r.cell.config.seed,
        r.cell
            .config
            .seed
            .saturating_add(r.cell.config.seeds as u64),
        esc(&params.join(", ")),
        esc(&config)
    )
}

/// The table of `plant`'s cells over `files`.
pub fn plant_table(files: &[Named], plant: &str) -> String {
    let many = files.len() > 1;
    let rows: Vec<String> = rows_of(files, plant)
        .iter()
        .map(|r| {
            let a = &r.cell.aggregate;
            let mut s = format!(
                "<tr data-configuration=\"{}\" data-file=\"{}\"><td data-v=\"{}\">{}</td>",
                esc(&r.configuration),
                esc(r.file),
                esc(&r.configuration),
                details(r)
            );
            if many {
                s.push_str(&text_td(r.file));
            }
            s.push_str(&text_td(&r.cell.config.learner));
            let t = &r.cell.config.agent.trigger;
            s.push_str(&text_td(t.rule));
            s.push_str(&num_td(t.parameter));
            let _ = write!(
                s,
                "<td class=\"n\" data-v=\"{}\" data-successes=\"{}\" data-runs=\"{}\">{}/{}</td>",
                a.success_rate, a.successes, a.runs, a.successes, a.runs
            );
            s.push_str(&num_td(a.success_ci95[0]));
            s.push_str(&num_td(a.success_ci95[1]));
            s.push_str(&num_td(a.diverged as f64));
            s.push_str(&opt_td(r.trials));
            s.push_str(&opt_td(r.steps));
            s.push_str(&opt_td(r.steps_to_success));
            s.push_str(&opt_td(r.cpu_per_success));
            s.push_str(&num_td(r.updates_per_step));
            s.push_str(&opt_td(r.cycles_per_step));
            s.push_str(&opt_td(r.cell.yardstick.as_ref().map(|y| y.median_ratio)));
            s.push_str("</tr>");
            s
        })
        .collect();
    let mut headers = vec!["configuration"];
    if many {
        headers.push("file");
    }
    headers.extend([
        "learner",
        "rule",
        "parameter",
        "success",
        "Wilson 95 % low",
        "Wilson 95 % high",
        "diverged",
        "trials to succeed (mean)",
        "steps per run (mean)",
        "steps to success (median)",
        "CPU seconds per success",
        "updates per step",
        "cycles per step",
        "J / J_LQR (median)",
    ]);
    let mut s = table(&format!("cells-{}", anchor(plant)), &headers, &rows);
    s.push_str(
        "<p class=\"note\">Success: runs in which a trial lasted the configured steps, with \
         its Wilson 95 % interval; trials: the mean over the runs that succeeded, counted \
         from each run's start; steps: environment steps per run, every trial counted, and \
         the median of those of the runs that succeeded; CPU seconds per success: the CPU \
         time of all the cell's runs over its successes (machine-dependent; absent for a file \
         of schema 3 or older, which did not record it); updates and cycles per step: all \
         updates, and all critic and actor training cycles, over all steps of the cell; \
         J / J_LQR: the median over runs of each run's cost over the LQR yardstick's on the \
         same seed. Click a header to sort; click a configuration \
         for its settings.</p>\n",
    );
    s
}

/// The learners of `files`, in the order they first appear.
pub fn learners(files: &[Named]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for c in files.iter().flat_map(|f| &f.file.cells) {
        if !out.contains(&c.config.learner) {
            out.push(c.config.learner.clone());
        }
    }
    out
}

/// Learners × plants, when `files` hold more than one learner: a row per configuration (a
/// configuration two files hold is named with its file), a column per plant, each entry the
/// success and the median `J / J_LQR`. Empty otherwise.
pub fn learners_by_plants(files: &[Named]) -> String {
    if learners(files).len() < 2 {
        return String::new();
    }
    let plants = plant_names(files);
    // (label, learner, the cell on each plant)
    let mut rows: Vec<(String, String, Vec<Option<&Cell>>)> = Vec::new();
    for f in files {
        let mut mine: Vec<usize> = Vec::new();
        for c in &f.file.cells {
            let name = configuration(c);
            let at = plants
                .iter()
                .position(|p| *p == c.config.plant)
                .unwrap_or(0);
            let found = mine
                .iter()
                .copied()
                .find(|&i| rows[i].0 == name || rows[i].0 == format!("{name} ({})", f.name));
            let i = match found {
                Some(i) => i,
                None => {
                    let label = if rows.iter().any(|r| r.0 == name) {
                        format!("{name} ({})", f.name)
                    } else {
                        name
                    };
                    rows.push((label, c.config.learner.clone(), vec![None; plants.len()]));
                    mine.push(rows.len() - 1);
                    rows.len() - 1
                }
            };
            rows[i].2[at].get_or_insert(c);
        }
    }
    let body: Vec<String> = rows
        .iter()
        .map(|(label, learner, cells)| {
            let mut s = format!(
                "<tr data-configuration=\"{}\">{}{}",
                esc(label),
                text_td(label),
                text_td(learner)
            );
            for c in cells {
                match c {
                    Some(c) => {
                        let a = &c.aggregate;
                        let ratio = c.yardstick.as_ref().map_or(String::new(), |y| {
                            format!(" · J/J_LQR {}", num(y.median_ratio))
                        });
                        let _ = write!(
                            s,
                            "<td class=\"n\" data-v=\"{}\" data-successes=\"{}\" \
                             data-runs=\"{}\">{}/{}{}</td>",
                            a.success_rate,
                            a.successes,
                            a.runs,
                            a.successes,
                            a.runs,
                            esc(&ratio)
                        );
                    }
                    None => s.push_str("<td class=\"n\">–</td>"),
                }
            }
            s.push_str("</tr>");
            s
        })
        .collect();
    let escaped: Vec<String> = plants.iter().map(|p| esc(p)).collect();
    let mut headers = vec!["configuration", "learner"];
    headers.extend(escaped.iter().map(String::as_str));
    let mut s = String::from(
        "<p class=\"note\">Success (runs that succeeded of all runs) and the median J / J_LQR \
         of every configuration on every plant; a dash where the files hold no such cell.</p>\n",
    );
    s.push_str(&table("learners", &headers, &body));
    crate::report::page::section("learners", "Learners × plants", &s)
}
