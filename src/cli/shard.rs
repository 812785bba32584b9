//! Studies split over a job array: which shard a run is, the study it belongs to, and
//! the manifest each shard writes so that `flipflow merge` can put the shards back
//! together (docs/batch.md, "Studies on a scheduler").
//!
//! A *study* is one command that runs many independent items (sweep points × curves,
//! identification rig runs); item `k` of a study belongs to shard `k mod N`. Shard `I`
//! of `N` writes its outputs into `OUT/shard-I-of-N/` and, last of all, its
//! [`Manifest`] (`shard.json`, written atomically): the study identity (a hash of the
//! command, its study parameters and the resolved scenario(s)), the shard, and whether
//! every item of the shard completed. A manifest that exists and says `complete` means
//! every output of the shard is in place; a re-run of the same study skips such a
//! shard ([`already_complete`]).
//!
//! The shard comes from `--shard I/N`, or from the scheduler's array index when asked
//! for explicitly (`--shard auto` or `FLIPFLOW_SHARD=auto`, see [`resolve`]): a command
//! started inside an array job without either runs the whole study, as it would
//! anywhere else.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

/// The manifest file of a shard folder.
pub const MANIFEST: &str = "shard.json";
/// The `format` of the manifests this version writes.
pub const FORMAT: &str = "flipflow-shard/1";
/// The environment variable that asks for a shard when `--shard` is absent
/// (`I/N` or `auto`).
pub const SHARD_ENV: &str = "FLIPFLOW_SHARD";
/// The shard count of a Kubernetes Indexed Job (its `completions`), which Kubernetes
/// does not put in the environment itself.
pub const K8S_COUNT_ENV: &str = "FLIPFLOW_SHARD_COUNT";

/// Shard `index` of `count` (0-based): the items `k` with `k mod count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// I, 0 ≤ I < N.
    pub index: usize,
    /// N ≥ 1.
    pub count: usize,
}

impl Shard {
    /// Parse `I/N` with 0 ≤ I < N; `what` names the source in the error (`--shard`).
    pub fn parse(text: &str, what: &str) -> anyhow::Result<Self> {
        let err = || anyhow::anyhow!("{what} {text}: expected I/N with 0 <= I < N, e.g. 0/4");
        let (i, n) = text.split_once('/').ok_or_else(err)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| err())?,
            n.trim().parse().map_err(|_| err())?,
        );
        if count == 0 || index >= count {
            return Err(err());
        }
        Ok(Self { index, count })
    }

    /// Whether item `k` of the study is this shard's.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// This shard's items among `total`, in order.
    pub fn items(&self, total: usize) -> Vec<usize> {
        (self.index..total).step_by(self.count).collect()
    }

    /// `shard-I-of-N`: the name of the shard's folder.
    pub fn name(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }

    /// The shard's folder in the study folder `out`.
    pub fn dir(&self, out: &Path) -> PathBuf {
        out.join(self.name())
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The shard of this run: `--shard` (`flag`) if given, else `FLIPFLOW_SHARD`; either
/// may be `I/N` or `auto`. `auto` takes the scheduler's array index ([`from_env`]).
/// Without both, `None`: the whole study, even inside an array job.
pub fn resolve(flag: Option<&str>) -> anyhow::Result<Option<Shard>> {
    resolve_with(flag, &|k| std::env::var(k).ok())
}

/// [`resolve`] with the environment given as a lookup (for tests).
pub fn resolve_with(
    flag: Option<&str>,
    env: &dyn Fn(&str) -> Option<String>,
) -> anyhow::Result<Option<Shard>> {
    let (text, what) = match flag {
        Some(t) => (t.to_string(), "--shard".to_string()),
        None => match env(SHARD_ENV) {
            Some(t) if !t.trim().is_empty() => (t, SHARD_ENV.to_string()),
            _ => return Ok(None),
        },
    };
    if text.trim() == "auto" {
        return from_env(env).map(Some);
    }
    Shard::parse(&text, &what).map(Some)
}

/// The shard from a scheduler's array index: Slurm's `SLURM_ARRAY_TASK_ID` −
/// `SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT` (an array `--array=0-(N-1)` or
/// `1-N`, step 1), or Kubernetes' `JOB_COMPLETION_INDEX` of `FLIPFLOW_SHARD_COUNT`.
pub fn from_env(env: &dyn Fn(&str) -> Option<String>) -> anyhow::Result<Shard> {
    let num = |k: &str| -> anyhow::Result<Option<usize>> {
        match env(k) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse()
                .map(Some)
                .map_err(|_| anyhow::anyhow!("--shard auto: {k}={v} is not a whole number")),
        }
    };
    let slurm = num("SLURM_ARRAY_TASK_ID")?;
    let k8s = num("JOB_COMPLETION_INDEX")?;
    match (slurm, k8s) {
        (Some(_), Some(_)) => bail!(
            "--shard auto: both SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX are set; give --shard I/N"
        ),
        (Some(id), None) => {
            let Some(count) = num("SLURM_ARRAY_TASK_COUNT")? else {
                bail!(
                    "--shard auto: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not; give --shard I/N"
                )
            };
            if let Some(step) = num("SLURM_ARRAY_TASK_STEP")?
                && step != 1
            {
                bail!(
                    "--shard auto: the array's step is {step}; submit --array=0-{} (step 1) or give --shard I/N",
                    count.saturating_sub(1)
                );
            }
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).filter(|&i| i < count).ok_or_else(|| {
                anyhow::anyhow!(
                    "--shard auto: SLURM_ARRAY_TASK_ID={id} is not in a {count}-task array from {min}; submit --array=0-{} or give --shard I/N",
                    count.saturating_sub(1)
                )
            })?;
            Ok(Shard { index, count })
        }
        (None, Some(index)) => {
            let Some(count) = num(K8S_COUNT_ENV)? else {
                bail!(
                    "--shard auto: JOB_COMPLETION_INDEX is set but {K8S_COUNT_ENV} is not; set it to the Job's completions"
                )
            };
            if count == 0 || index >= count {
                bail!(
                    "--shard auto: JOB_COMPLETION_INDEX={index} is not below {K8S_COUNT_ENV}={count}; set {K8S_COUNT_ENV} to the Job's completions"
                );
            }
            Ok(Shard { index, count })
        }
        (None, None) => bail!(
            "--shard auto: no array index in the environment (SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX); give --shard I/N"
        ),
    }
}

/// The identity of a study: 16 hex digits of a 64-bit FNV-1a hash over `command` and
/// `parts` (study parameters, resolved scenarios), each length-prefixed so no two
/// different lists hash the same text.
pub fn study_id(command: &str, parts: &[String]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for b in (bytes.len() as u64).to_le_bytes().iter().chain(bytes) {
            h = (h ^ *b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    };
    feed(command.as_bytes());
    for p in parts {
        feed(p.as_bytes());
    }
    format!("{h:016x}")
}

/// What a shard writes last into its folder (`shard.json`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: String,
    /// The command (`sweep`, `identify`).
    pub command: String,
    /// [`study_id`] of the study.
    pub study: String,
    /// The study in words, for messages (`flipflow sweep worlds/baseline.ron …`).
    pub what: String,
    /// This shard.
    pub shard: Shard,
    /// Items in the whole study.
    pub items: usize,
    /// Whether every item of this shard completed.
    pub complete: bool,
    /// `completed`, `interrupted` or `diverged`.
    pub end: String,
    /// What the command needs to merge the shards (its own layout).
    pub data: serde_json::Value,
}

impl Manifest {
    /// Write the manifest into `dir` atomically.
    pub fn write(&self, dir: &Path) -> anyhow::Result<PathBuf> {
        let path = dir.join(MANIFEST);
        let text = serde_json::to_string_pretty(self).context("serialising the shard manifest")?;
        crate::output::write_atomic(&path, format!("{text}\n").as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        Ok(path)
    }

    /// Read the manifest at `path`.
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let m: Manifest = serde_json::from_str(&text).map_err(|e| {
            anyhow::anyhow!(
                "{}: not a flipflow shard manifest ({e}); remove the folder and re-run its shard",
                path.display()
            )
        })?;
        if m.format != FORMAT {
            bail!(
                "{}: shard format {:?}, this flipflow reads {FORMAT:?}; re-run the shard with this version",
                path.display(),
                m.format
            );
        }
        Ok(m)
    }

    /// The command-specific data, typed.
    pub fn data<T: serde::de::DeserializeOwned>(&self, path: &Path) -> anyhow::Result<T> {
        serde_json::from_value(self.data.clone()).map_err(|e| {
            anyhow::anyhow!(
                "{}: the {} data does not read ({e}); re-run the shard",
                path.display(),
                self.command
            )
        })
    }
}

/// The manifest of `shard` in the study folder `out` if the shard already completed
/// for study `study` (a re-run skips it).
pub fn already_complete(out: &Path, shard: Shard, study: &str) -> Option<PathBuf> {
    let path = shard.dir(out).join(MANIFEST);
    let m = Manifest::read(&path).ok()?;
    (m.study == study && m.shard == shard && m.complete).then_some(path)
}

/// One shard found by [`collect`]: its folder and manifest.
#[derive(Debug, Clone)]
pub struct Found {
    /// The shard's folder.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
}

impl Found {
    /// The manifest's path.
    pub fn path(&self) -> PathBuf {
        self.dir.join(MANIFEST)
    }
}

/// The shard folders named by `dirs`: each is a shard folder (it holds `shard.json`)
/// or a study folder (its `shard-I-of-N/` subfolders are taken).
pub fn shard_dirs(dirs: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for d in dirs {
        if d.join(MANIFEST).is_file() {
            out.push(d.clone());
            continue;
        }
        let entries = std::fs::read_dir(d).with_context(|| {
            format!(
                "{}: cannot read the folder; give the --out folder of the sharded runs",
                d.display()
            )
        })?;
        let mut subs: Vec<PathBuf> = entries
            .flatten()
            .filter(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.starts_with("shard-") && n.contains("-of-")
            })
            .map(|e| e.path())
            .filter(|p| p.join(MANIFEST).is_file())
            .collect();
        if subs.is_empty() {
            bail!(
                "{}: no shards here (no {MANIFEST}, no shard-I-of-N/ folder with one); give the --out folder of the sharded runs",
                d.display()
            );
        }
        subs.sort();
        out.extend(subs);
    }
    Ok(out)
}

/// Read the shards in `dirs` and check that they are one whole study: one study
/// identity, one shard count, every shard present once and complete. Returned in
/// shard order.
pub fn collect(dirs: &[PathBuf]) -> anyhow::Result<Vec<Found>> {
    let mut found: Vec<Found> = Vec::new();
    for dir in shard_dirs(dirs)? {
        let manifest = Manifest::read(&dir.join(MANIFEST))?;
        found.push(Found { dir, manifest });
    }
    let first = found[0].clone();
    let m0 = &first.manifest;
    for f in &found[1..] {
        let m = &f.manifest;
        if m.study != m0.study || m.command != m0.command {
            bail!(
                "{}: a shard of another study ({}, study {}) than {} ({}, study {}); merge the shards of one study only",
                f.path().display(),
                m.what,
                m.study,
                first.path().display(),
                m0.what,
                m0.study
            );
        }
        if m.shard.count != m0.shard.count {
            bail!(
                "{}: shard {} but {} is shard {}: one study split two ways; merge the shards of one --shard I/N split (remove the others)",
                f.path().display(),
                m.shard,
                first.path().display(),
                m0.shard
            );
        }
    }
    let n = m0.shard.count;
    let mut by_index: Vec<Option<Found>> = vec![None; n];
    for f in found {
        let i = f.manifest.shard.index;
        if let Some(other) = &by_index[i] {
            bail!(
                "{}: shard {} is given twice (also {}); give each shard once",
                f.path().display(),
                f.manifest.shard,
                other.path().display()
            );
        }
        if !f.manifest.complete {
            bail!(
                "{}: shard {} is incomplete ({}); re-run it with --shard {}",
                f.path().display(),
                f.manifest.shard,
                f.manifest.end,
                f.manifest.shard
            );
        }
        by_index[i] = Some(f);
    }
    let missing: Vec<usize> = (0..n).filter(|&i| by_index[i].is_none()).collect();
    if let Some(&i) = missing.first() {
        let parent = first.dir.parent().unwrap_or(Path::new("."));
        let names: Vec<String> = missing.iter().map(|i| format!("{i}/{n}")).collect();
        bail!(
            "{}: shard(s) {} of study {} are missing (expected {}); run them with --shard I/N, or give their folders too",
            parent.display(),
            names.join(", "),
            m0.study,
            Shard { index: i, count: n }
                .dir(parent)
                .join(MANIFEST)
                .display()
        );
    }
    Ok(by_index.into_iter().flatten().collect())
}

/// The folder merged outputs go to by default: the one study folder every shard
/// folder is in.
pub fn common_parent(found: &[Found]) -> Option<PathBuf> {
    let p = found[0].dir.parent()?.to_path_buf();
    found
        .iter()
        .all(|f| f.dir.parent() == Some(p.as_path()))
        .then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            pairs
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn items_partition_the_study() {
        for total in [0, 1, 5, 7] {
            for n in 1..=9 {
                let mut all: Vec<usize> = (0..n)
                    .flat_map(|i| Shard { index: i, count: n }.items(total))
                    .collect();
                all.sort();
                assert_eq!(
                    all,
                    (0..total).collect::<Vec<_>>(),
                    "{total} items, {n} shards"
                );
            }
        }
    }

    #[test]
    fn an_array_job_without_a_request_runs_the_whole_study() {
        let e = env(&[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(resolve_with(None, &e).unwrap(), None);
        let s = resolve_with(Some("auto"), &e).unwrap().unwrap();
        assert_eq!((s.index, s.count), (2, 4));
        // --shard wins over the environment.
        let s = resolve_with(Some("1/3"), &e).unwrap().unwrap();
        assert_eq!((s.index, s.count), (1, 3));
    }

    #[test]
    fn slurm_arrays_from_one_and_kubernetes_indices() {
        let e = env(&[
            (SHARD_ENV, "auto"),
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(
            resolve_with(None, &e).unwrap(),
            Some(Shard { index: 3, count: 4 })
        );
        let e = env(&[("JOB_COMPLETION_INDEX", "0"), (K8S_COUNT_ENV, "3")]);
        assert_eq!(from_env(&e).unwrap(), Shard { index: 0, count: 3 });
        for bad in [
            env(&[
                ("SLURM_ARRAY_TASK_ID", "4"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ]),
            env(&[("SLURM_ARRAY_TASK_ID", "1")]),
            env(&[("JOB_COMPLETION_INDEX", "1")]),
            env(&[("JOB_COMPLETION_INDEX", "3"), (K8S_COUNT_ENV, "3")]),
            env(&[]),
        ] {
            let msg = from_env(&bad).unwrap_err().to_string();
            assert!(msg.contains("--shard"), "{msg}");
        }
    }

    #[test]
    fn study_ids_change_with_any_part() {
        let a = study_id("sweep", &["x".into(), "y".into()]);
        assert_eq!(a, study_id("sweep", &["x".into(), "y".into()]));
        assert_ne!(a, study_id("sweep", &["xy".into()]));
        assert_ne!(a, study_id("identify", &["x".into(), "y".into()]));
        assert_eq!(a.len(), 16);
    }
}
