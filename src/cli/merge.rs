//! `flipflow merge DIR…`: the shards of one study (`--shard I/N` runs of `sweep`,
//! `identify` or `screen --vary`, [`super::shard`]) into the files a single run of the study writes.
//!
//! Every shard is checked before anything is written: one study identity, one shard
//! count, each shard once, none missing, each complete. A refusal is one line naming
//! the file and what to do, exit status 1, and no file written. The merged files are
//! written atomically, like every output.

use std::path::PathBuf;

use anyhow::bail;
use clap::Args;

use super::shard;

/// Arguments of `flipflow merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Study folders (the --out of the sharded runs, holding shard-I-of-N/ folders) or
    /// shard folders themselves.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder (default: the folder the shard folders are in).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print what was merged as one JSON document on stdout (command, study, shard
    /// count, items, shard folders, files written) instead of the lines.
    #[arg(long)]
    pub json: bool,
}

/// What a command's merge gives: the files it wrote and, for commands whose single run
/// prints a result line (identify's recommended panel element), that line.
pub type Merged = (Vec<PathBuf>, Option<String>);

/// What `merge --json` prints.
#[derive(Debug, serde::Serialize)]
struct MergeSummary<'a> {
    /// The sharded command (`sweep`, `identify`).
    command: &'a str,
    /// What the study is (the shards' own description).
    what: &'a str,
    /// The study's identity, the same in every shard.
    study: &'a str,
    /// Shards merged (= the study's shard count).
    shards: usize,
    /// Items of the whole study (curves, rig runs).
    items: usize,
    /// The shard folders, in shard order.
    shard_dirs: Vec<String>,
    /// The merged files.
    wrote: Vec<String>,
    /// The study's result line, for commands that print one (identify).
    #[serde(skip_serializing_if = "Option::is_none")]
    result: Option<&'a str>,
}

/// Run the command.
pub fn run(args: MergeArgs) -> anyhow::Result<()> {
    let found = shard::collect(&args.dirs)?;
    let out = match args.out.clone().or_else(|| shard::common_parent(&found)) {
        Some(o) => o,
        None => bail!(
            "{}: the shard folders are in different folders; give --out for the merged files",
            found[0].dir.display()
        ),
    };
    let m = &found[0].manifest;
    let (files, result) = match m.command.as_str() {
        "sweep" => super::sweep::merge(&found, &out)?,
        "identify" => super::identify::merge(&found, &out)?,
        "screen" => super::screen::merge(&found, &out)?,
        other => bail!(
            "{}: shards of `flipflow {other}`, which this flipflow cannot merge; merge them with the version that wrote them",
            found[0].path().display()
        ),
    };
    if args.json {
        return super::common::print_json(&MergeSummary {
            command: &m.command,
            what: &m.what,
            study: &m.study,
            shards: found.len(),
            items: m.items,
            shard_dirs: found.iter().map(|f| f.dir.display().to_string()).collect(),
            wrote: files.iter().map(|f| f.display().to_string()).collect(),
            result: result.as_deref(),
        });
    }
    if let Some(line) = &result {
        println!("{line}");
    }
    println!(
        "{}: merged {} shard(s) of study {} ({} items)",
        m.what,
        found.len(),
        m.study,
        m.items
    );
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
