//! `edhdp merge`: shard files (or any results over the same cells) into one file.

use super::emit;
use clap::Args;
use edhdp::error::Error;
use edhdp::results;
use edhdp::results::meta::Meta;
use std::path::PathBuf;

/// Arguments of `merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The files to merge.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The merged file.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite the merged file if it exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: MergeArgs) -> Result<(), Error> {
    let files = args
        .files
        .iter()
        .map(|p| Ok((p.display().to_string(), results::read(p)?)))
        .collect::<Result<Vec<_>, Error>>()?;
    let threads = files.iter().map(|(_, f)| f.meta.threads).max().unwrap_or(1);
    let merged = edhdp::results::merge::merge(&files, Meta::now(threads))?;
    let _lock = edhdp::results::files::prepare(&args.out, args.force)?;
    results::write_json(&args.out, &merged)?;
    let mut text = super::sweep::table(&merged);
    if !merged.complete {
        text.push_str("note: some cells lack seeds (a shard is missing?)\n");
    }
    text.push_str(&format!("wrote {}\n", args.out.display()));
    emit(&text)?;
    Ok(())
}
