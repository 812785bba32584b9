//! `flipflow merge DIR…`: the shards of one study (`--shard I/N` runs of `sweep` or
//! `identify`, [`super::shard`]) into the files a single run of the study writes.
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
    let files = match m.command.as_str() {
        "sweep" => super::sweep::merge(&found, &out)?,
        "identify" => super::identify::merge(&found, &out)?,
        other => bail!(
            "{}: shards of `flipflow {other}`, which this flipflow cannot merge; merge them with the version that wrote them",
            found[0].path().display()
        ),
    };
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
