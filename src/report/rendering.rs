//! The page of a report: checked ([`Report`] needs files with cells and one base per file),
//! made of the rooms of this layer (header, compare view, tables, charts), and written.

use crate::error::Error;
use crate::report::page;
use crate::report::Report;
use crate::report::{charts, compare, header, tables};
use crate::results::compare::check_time_threshold;
use crate::results::files::Output;
use std::path::{Path, PathBuf};

/// A page made.
#[derive(Clone, Debug, PartialEq)]
pub struct Rendered {
    /// The HTML text.
    pub html: String,
    /// Cells reported on, over every file.
    pub cells: usize,
    /// With base files: what `edhdp compare --fail-on regression` would exit (0 or 3) on the
    /// worst pair.
    pub compare_exit: Option<u8>,
}

/// Checks what a report needs beyond a readable file: at least one file, some cell, one base
/// per file, a threshold that is a number of percent.
fn check(report: &Report) -> Result<(), Error> {
    if report.files.is_empty() {
        return Err(Error::bad("files", "give at least one results file"));
    }
    check_time_threshold(report.time_threshold)?;
    if !report.base.is_empty() && report.base.len() != report.files.len() {
        return Err(Error::bad(
            "base",
            format!(
                "give one base file per file ({} base file(s) for {} file(s))",
                report.base.len(),
                report.files.len()
            ),
        ));
    }
    if let Some(empty) = report.files.iter().find(|f| f.file.cells.is_empty()) {
        return Err(Error::input(
            Path::new(&empty.name),
            "holds no cell: there is nothing to report (an empty sweep or a checkpoint made \
             before the first cell finished)",
        ));
    }
    Ok(())
}

/// The page of `report`. Refuses a report without files, a file without cells, base files
/// that do not pair with the files, and a pair with no cell in common (as `compare` does).
pub fn render(report: &Report) -> Result<Rendered, Error> {
    check(report)?;
    let mut body = String::new();
    let comparisons = compare::comparisons(report)?;
    body.push_str(&header::header(report, &comparisons));
    if !comparisons.is_empty() {
        body.push_str(&compare::view(report, &comparisons));
    }
    body.push_str(&tables::learners_by_plants(&report.files));
    for plant in tables::plant_names(&report.files) {
        let mut part = tables::plant_table(&report.files, &plant);
        part.push_str(&charts::plant_figures(&report.files, &plant));
        body.push_str(&page::section(
            &format!("plant-{}", page::anchor(&plant)),
            &format!("Plant {plant}"),
            &part,
        ));
    }
    body.push_str(&charts::across_plants(&report.files));
    let names: Vec<&str> = report.files.iter().map(|f| f.name.as_str()).collect();
    let title = format!("edhdp report: {}", names.join(", "));
    Ok(Rendered {
        html: page::page(&title, &body),
        cells: report.files.iter().map(|f| f.file.cells.len()).sum(),
        compare_exit: compare::exit_status(&comparisons),
    })
}

/// Reads `files` (and `base`, one per file), makes their page and writes it atomically to
/// `out`, an output checked and locked before anything is read ([`Output::prepare`]).
pub fn write(
    files: &[PathBuf],
    base: &[PathBuf],
    out: &Output,
    time_threshold: f64,
) -> Result<Rendered, Error> {
    let report = Report {
        files: crate::report::read(files)?,
        base: crate::report::read(base)?,
        time_threshold,
    };
    let rendered = render(&report)?;
    crate::results::write_atomic(out.path(), rendered.html.as_bytes())?;
    Ok(rendered)
}
