//! A sweep in slices, for a cluster: `cordon sweep --shard I/N` flies the I-th of N
//! slices of the seeds and leaves in its directory what the merge needs (seeds.csv,
//! resolved.toml, shard.json); `cordon sweep merge` checks that the shards are of one
//! sweep and cover its seeds exactly once, and gives back the rows of the unsharded
//! sweep, in seed order, for [`crate::sweep::report`].
//!
//! Slices are strided: seed `A + k` belongs to shard `k mod N + 1`. Their sizes differ
//! by at most one, and a stretch of long missions (or of short ones) among neighbouring
//! seeds is spread over every shard instead of landing on one.

use crate::sweep::{Row, CSV_HEADER, MAX_SEEDS};
use cordon_core::model::Model;
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

/// The file that makes a directory a shard: written last, so a shard interrupted before
/// it is not taken for a finished one.
pub const SHARD_FILE: &str = "shard.json";

/// Version of [`ShardMeta`]'s layout; the merge refuses any other.
pub const FORMAT: u32 = 1;

/// Slice `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

/// `--shard I/N` for a sweep of `seeds` seeds: 1 <= I <= N <= seeds (no shard is empty).
pub fn parse_shard(s: &str, seeds: u64) -> Result<Shard, String> {
    let bad = || format!("--shard {s:?}: expected I/N, 1-based, with 1 <= I <= N (shard I of N)");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let index: u64 = i.trim().parse().map_err(|_| bad())?;
    let count: u64 = n.trim().parse().map_err(|_| bad())?;
    if index == 0 || count == 0 || index > count {
        return Err(bad());
    }
    if count > seeds {
        return Err(format!("--shard {s:?}: {count} shards of {seeds} seeds: allowed N from 1 to {seeds} (the seeds)"));
    }
    Ok(Shard { index, count })
}

impl Shard {
    /// This shard's seeds of `range`, in order: `A + index - 1`, then every `count`-th.
    pub fn seeds(&self, range: &RangeInclusive<u64>) -> Vec<u64> {
        let (a, b) = (*range.start(), *range.end());
        let first = a.saturating_add(self.index - 1);
        (first..=b).step_by(self.count as usize).collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// shard.json: which sweep a shard belongs to and which slice it is.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ShardMeta {
    pub format: u32,
    /// `run.name`: the label of the merged sweep's table.
    pub scenario: String,
    /// Hash (hex) of the resolved scenario (resolved.toml beside it): shards of different
    /// scenarios or `--set`s do not merge.
    pub scenario_hash: String,
    /// The sweep's seeds, inclusive: [A, B].
    pub seeds: [u64; 2],
    pub shard: u64,
    pub shards: u64,
}

impl ShardMeta {
    pub fn new(model: &Model, range: &RangeInclusive<u64>, shard: Shard) -> Self {
        ShardMeta {
            format: FORMAT,
            scenario: model.scenario.run.name.clone(),
            scenario_hash: scenario_hash(model),
            seeds: [*range.start(), *range.end()],
            shard: shard.index,
            shards: shard.count,
        }
    }

    fn range(&self) -> RangeInclusive<u64> {
        self.seeds[0]..=self.seeds[1]
    }

    fn slice(&self) -> Shard {
        Shard { index: self.shard, count: self.shards }
    }

    /// `shard 2/3 of seeds 1..12`.
    fn describe(&self) -> String {
        format!("shard {}/{} of seeds {}..{}", self.shard, self.shards, self.seeds[0], self.seeds[1])
    }
}

/// The hash of the resolved scenario's text (what resolved.toml holds).
pub fn scenario_hash(model: &Model) -> String {
    format!("{:016x}", cordon_record::hash::hash(&[model.scenario.to_toml().as_bytes()]))
}

/// Why shards do not merge (every case is bad input: exit 2).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("{}: not a finished shard of a sweep ({why}); make it with cordon sweep --shard I/N", dir.display())]
    NotAShard { dir: PathBuf, why: String },
    #[error("{}/seeds.csv: {why}", dir.display())]
    Rows { dir: PathBuf, why: String },
    #[error("{}: {this}, but {} is {that}: not one sweep (compare their resolved.toml)", dir.display(), first.display())]
    Scenario { dir: PathBuf, this: String, first: PathBuf, that: String },
    #[error("{}: {this}, but {} is {that}: not one sweep", dir.display(), first.display())]
    Sweep { dir: PathBuf, this: String, first: PathBuf, that: String },
    #[error("{}: {what} again (also {}): the seeds overlap", dir.display(), other.display())]
    Overlap { dir: PathBuf, what: String, other: PathBuf },
    #[error("missing {what} (seeds {seeds}): not in any directory given ({dirs})")]
    Missing { what: String, seeds: String, dirs: String },
    #[error("no shard directories given")]
    Empty,
}

/// A shard's directory, read and checked against itself.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub dir: PathBuf,
    pub meta: ShardMeta,
    pub rows: Vec<Row>,
}

/// Read `dir`'s shard.json and seeds.csv; its rows must be exactly its slice's seeds.
pub fn load(dir: &Path) -> Result<Loaded, MergeError> {
    let not = |why: String| MergeError::NotAShard { dir: dir.to_path_buf(), why };
    let rows_err = |why: String| MergeError::Rows { dir: dir.to_path_buf(), why };
    let text = std::fs::read_to_string(dir.join(SHARD_FILE)).map_err(|e| not(format!("{SHARD_FILE}: {e}")))?;
    let meta: ShardMeta = serde_json::from_str(&text).map_err(|e| not(format!("{SHARD_FILE}: {e}")))?;
    if meta.format != FORMAT {
        return Err(not(format!("{SHARD_FILE}: format {}, this cordon reads {FORMAT}", meta.format)));
    }
    let s = meta.slice();
    let [a, b] = meta.seeds;
    if a > b || b - a >= MAX_SEEDS || s.index == 0 || s.index > s.count || s.count > b - a + 1 {
        return Err(not(format!("{SHARD_FILE}: {} is no slice of a sweep", meta.describe())));
    }
    let csv = std::fs::read_to_string(dir.join("seeds.csv")).map_err(|e| rows_err(e.to_string()))?;
    let mut lines = csv.lines();
    if lines.next() != Some(CSV_HEADER) {
        return Err(rows_err("the header is not that of cordon sweep".into()));
    }
    let rows = lines
        .enumerate()
        .map(|(k, l)| Row::parse(l).map_err(|why| rows_err(format!("line {}: {why}", k + 2))))
        .collect::<Result<Vec<Row>, _>>()?;
    let want = s.seeds(&meta.range());
    let got: Vec<u64> = rows.iter().map(|r| r.seed).collect();
    if got != want {
        return Err(rows_err(format!("seeds {}, but {} is seeds {}", list(&got), meta.describe(), list(&want))));
    }
    Ok(Loaded { dir: dir.to_path_buf(), meta, rows })
}

/// Check that `shards` are of one sweep (one scenario, one seed range, one N) and cover
/// its seeds exactly once; then the label of its table and its rows in seed order.
pub fn merge(shards: &[Loaded]) -> Result<(String, Vec<Row>), MergeError> {
    let first = shards.first().ok_or(MergeError::Empty)?;
    let (m0, d0) = (&first.meta, &first.dir);
    let mut by_index: Vec<Option<&Loaded>> = vec![None; m0.shards as usize];
    for s in shards {
        let m = &s.meta;
        if m.scenario_hash != m0.scenario_hash || m.scenario != m0.scenario {
            let scenario = |m: &ShardMeta| format!("of scenario {} (hash {})", m.scenario, m.scenario_hash);
            return Err(MergeError::Scenario {
                dir: s.dir.clone(),
                this: scenario(m),
                first: d0.clone(),
                that: scenario(m0),
            });
        }
        if m.seeds != m0.seeds || m.shards != m0.shards {
            let sweep = |m: &ShardMeta| format!("of seeds {}..{} in {} shards", m.seeds[0], m.seeds[1], m.shards);
            return Err(MergeError::Sweep { dir: s.dir.clone(), this: sweep(m), first: d0.clone(), that: sweep(m0) });
        }
        let Some(slot) = by_index.get_mut(m.shard.wrapping_sub(1) as usize) else {
            return Err(MergeError::NotAShard { dir: s.dir.clone(), why: format!("{} is no slice", m.describe()) });
        };
        if let Some(other) = slot {
            return Err(MergeError::Overlap { dir: s.dir.clone(), what: m.describe(), other: other.dir.clone() });
        }
        *slot = Some(s);
    }
    if let Some(k) = by_index.iter().position(Option::is_none) {
        let missing = Shard { index: k as u64 + 1, count: m0.shards };
        let what = format!("shard {missing} of seeds {}..{}", m0.seeds[0], m0.seeds[1]);
        let dirs: Vec<String> = shards.iter().map(|s| s.dir.display().to_string()).collect();
        return Err(MergeError::Missing { what, seeds: list(&missing.seeds(&m0.range())), dirs: dirs.join(", ") });
    }
    // strided slices: seed A + k is row k / N of shard k mod N + 1
    let n = m0.shards as usize;
    let total: usize = shards.iter().map(|s| s.rows.len()).sum();
    let rows = (0..total).filter_map(|k| by_index[k % n].and_then(|s| s.rows.get(k / n)).cloned()).collect();
    Ok((m0.scenario.clone(), rows))
}

/// `2, 5, 8, 11` (the first few, then how many more).
fn list(seeds: &[u64]) -> String {
    const SHOWN: usize = 6;
    if seeds.is_empty() {
        return "none".into();
    }
    let head: Vec<String> = seeds.iter().take(SHOWN).map(u64::to_string).collect();
    match seeds.len().saturating_sub(SHOWN) {
        0 => head.join(", "),
        more => format!("{}, ... ({more} more)", head.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_flag_is_checked() {
        assert_eq!(parse_shard("2/3", 10), Ok(Shard { index: 2, count: 3 }));
        assert_eq!(parse_shard("1/1", 1), Ok(Shard { index: 1, count: 1 }));
        for bad in ["0/3", "4/3", "1/0", "3", "a/3", "2/b", "-1/3", "1/3/4", ""] {
            let e = parse_shard(bad, 10).expect_err(bad);
            assert!(e.starts_with("--shard") && e.contains("1 <= I <= N"), "{bad}: {e}");
        }
        let e = parse_shard("2/11", 10).expect_err("more shards than seeds");
        assert!(e.contains("allowed N from 1 to 10"), "{e}");
    }

    #[test]
    fn strided_slices_cover_the_seeds_once() {
        for (a, b, n) in [(1, 20, 3), (5, 5, 1), (7, 56, 50), (0, 9, 10), (3, 10, 8)] {
            let range = a..=b;
            let mut all: Vec<u64> = (1..=n).flat_map(|i| Shard { index: i, count: n }.seeds(&range)).collect();
            let sizes: Vec<usize> = (1..=n).map(|i| Shard { index: i, count: n }.seeds(&range).len()).collect();
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{sizes:?}");
            all.sort_unstable();
            assert_eq!(all, range.collect::<Vec<u64>>());
        }
        assert_eq!(Shard { index: 2, count: 3 }.seeds(&(1..=10)), [2, 5, 8]);
    }
}
