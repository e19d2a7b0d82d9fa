//! Shards of a study: the ranges of its sample indices that they take (`--shard K/N`,
//! `shard=(k, n)`), and the one check that a merge makes of them, for every kind of study
//! ([`crate::studies::workspace::merge`], [`crate::studies::capability::merge`]) and both front
//! ends: the command line reads a shard from its folder, Python from its dict, and each hands the
//! library the same [`Part`].

use serde::Serialize;

use crate::error::{Error, Result};
use crate::kinematics::reach::Grid;
use crate::sampling::Sampler;

/// The `index`-th (from 1) of `count` equal ranges of a study's sample indices, as `--shard K/N`
/// names it: the samplers are pure functions of the seed and the index, so the shards of a study
/// run anywhere, in any order.
///
/// ```
/// use screwbatch::studies::Shard;
/// let s = Shard::parse("2/3")?;
/// assert_eq!(s.range(10), (3, 6));
/// assert_eq!(Shard::parse("3/3")?.range(10), (6, 10));
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    pub fn parse(text: &str) -> Result<Self> {
        let bad =
            || Error::parameter("shard", text, "K/N: the K-th (1 to N) of N equal ranges of the samples");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) =
            (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Its sample indices of a study of `samples`: `[first, end)`.
    pub fn range(&self, samples: u64) -> (u64, u64) {
        let at = |k: u32| (u128::from(samples) * u128::from(k) / u128::from(self.count)) as u64;
        (at(self.index - 1), at(self.index))
    }
}

/// A shard and its sample indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct ShardRange {
    pub index: u32,
    pub count: u32,
    /// The study's samples, of which the shard took `[first, end)`.
    pub of_samples: u64,
    pub first: u64,
    pub end: u64,
}

impl ShardRange {
    pub fn of(shard: Shard, samples: u64) -> Self {
        let (first, end) = shard.range(samples);
        Self { index: shard.index, count: shard.count, of_samples: samples, first, end }
    }
}

/// What the shards of one study share, as each shard's summary says it: the arm, how its
/// samples are drawn, and the grid they are binned on. (The samples and the shard count are the
/// [`ShardRange`]'s.)
#[derive(Clone, Debug, PartialEq)]
pub struct StudyOf {
    pub robot: String,
    pub tip: String,
    pub dof: usize,
    pub sampler: Sampler,
    pub seed: u64,
    pub grid: Grid,
}

impl StudyOf {
    /// What a summary opens with, for a study of `samples`.
    pub fn study(&self, samples: u64) -> crate::studies::workspace::Study {
        crate::studies::workspace::Study {
            robot: self.robot.clone(),
            tip: self.tip.clone(),
            dof: self.dof,
            samples,
            sampler: self.sampler,
            seed: self.seed,
            voxel_m: self.grid.voxel,
        }
    }
}

/// Where a shard ran, as its summary says.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShardRun {
    pub backend: String,
    pub adapter: String,
    pub wall_s: f64,
}

/// One shard as a merge takes it: how errors name it, the study it says it is one part of, its
/// range of the samples, where it ran, and `data`: what its kind of study merges (a workspace
/// study's reduction, a capability map).
#[derive(Clone, Debug)]
pub struct Part<T> {
    /// Its folder (the command line), "part 2" (Python).
    pub name: String,
    /// The folder it was read from, which the merged summary lists; `None` where it was never
    /// one (Python's dicts).
    pub folder: Option<String>,
    pub study: StudyOf,
    pub range: ShardRange,
    pub run: ShardRun,
    pub data: T,
}

/// A shard as the merged summary lists it (`merged_from`).
#[derive(Clone, Debug, Serialize)]
pub struct MergedFrom {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub folder: Option<String>,
    pub shard: ShardRange,
    #[serde(flatten)]
    pub run: ShardRun,
}

impl<T> Part<T> {
    pub fn merged_from(&self) -> MergedFrom {
        MergedFrom { folder: self.folder.clone(), shard: self.range, run: self.run.clone() }
    }
}

/// An error about one part, or (`"shards"`) about them all.
fn bad(name: &str, message: String) -> Error {
    Error::Shape { input: name.into(), message }
}

/// The one check of a merge, before any shard is merged: the parts are shards of one study
/// (the same arm, sampler, seed and grid, and the same values of the fields that `alike` adds
/// for the kind of study: its threshold, its histogram, its cells), of one split of the same
/// samples, each with its index's range of them, every index once ([`check_ranges`], which
/// names the odd one out). An error
/// names the part, and for another study the field that differs from the first part's. `alike`
/// gives each field as the summary names it, written as it compares. Returns the parts in the
/// order of their indices.
///
/// ```
/// use screwbatch::kinematics::reach::Grid;
/// use screwbatch::sampling::Sampler;
/// use screwbatch::studies::shards::{Part, ShardRun, StudyOf, check};
/// use screwbatch::studies::{Shard, ShardRange};
/// let grid = Grid { origin: [-1.0; 3], voxel: 0.5, dims: [4, 4, 4] };
/// let study = StudyOf { robot: "ur5e".into(), tip: "tool0".into(), dof: 6, sampler: Sampler::Random, seed: 7, grid };
/// let run = ShardRun { backend: "cpu".into(), adapter: "cpu".into(), wall_s: 1.0 };
/// let part = |index, seed| Part {
///     name: format!("part {index}"),
///     folder: None,
///     study: StudyOf { seed, ..study.clone() },
///     range: ShardRange::of(Shard { index, count: 2 }, 1000),
///     run: run.clone(),
///     data: (),
/// };
/// let parts = check(vec![part(2, 7), part(1, 7)], |_| vec![])?;
/// assert_eq!(parts.iter().map(|p| p.range.index).collect::<Vec<_>>(), [1, 2]);
/// let e = check(vec![part(1, 7), part(2, 8)], |_| vec![]).unwrap_err().to_string();
/// assert_eq!(e, "part 2: a shard of another study than part 1's: its seed is 8, not 7");
/// let e = check(vec![part(1, 7)], |_| vec![]).unwrap_err().to_string();
/// assert!(e.contains("shards [2] of 2 are missing"), "{e}");
/// // A shard of another split, given first, is the one named: most of them are of 3.
/// let of = |index, count| Part { range: ShardRange::of(Shard { index, count }, 1000), ..part(index, 7) };
/// let e = check(vec![of(1, 4), of(1, 3), of(2, 3), of(3, 3)], |_| vec![]).unwrap_err().to_string();
/// assert_eq!(e, "part 1: shard 1 of 4, beside shards of 3");
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn check<T>(
    parts: Vec<Part<T>>,
    alike: impl Fn(&T) -> Vec<(&'static str, String)>,
) -> Result<Vec<Part<T>>> {
    let fields = |p: &Part<T>| {
        let (s, g) = (&p.study, &p.study.grid);
        let mut fields = vec![
            ("robot", s.robot.clone()),
            ("tip", s.tip.clone()),
            ("dof", s.dof.to_string()),
            ("sampler", s.sampler.to_string()),
            ("seed", s.seed.to_string()),
            ("grid.origin", format!("{:?}", g.origin)),
            ("grid.voxel", g.voxel.to_string()),
            ("grid.dims", format!("{:?}", g.dims)),
        ];
        fields.extend(alike(&p.data));
        fields
    };
    if let Some(first) = parts.first() {
        let want = fields(first);
        for p in &parts[1..] {
            let differs = fields(p).into_iter().zip(&want).find(|(theirs, ours)| theirs.1 != ours.1);
            if let Some(((field, theirs), (_, ours))) = differs {
                return Err(bad(
                    &p.name,
                    format!(
                        "a shard of another study than {}'s: its {field} is {theirs}, not {ours}",
                        first.name
                    ),
                ));
            }
        }
    }
    let ranges: Vec<(&str, ShardRange)> = parts.iter().map(|p| (p.name.as_str(), p.range)).collect();
    let order = check_ranges(&ranges)?;
    let mut parts: Vec<Option<Part<T>>> = parts.into_iter().map(Some).collect();
    Ok(order.into_iter().map(|k| parts[k].take().expect("each index once")).collect())
}

/// Whether named shard ranges are every shard of one split once each: one shard count, each
/// index from 1 to it with that index's range of one study's samples, none twice, none
/// missing. Returns the positions of the ranges in the order of their indices.
///
/// ```
/// use screwbatch::studies::shards::check_ranges;
/// use screwbatch::studies::{Shard, ShardRange};
/// let r = |index| ShardRange::of(Shard { index, count: 3 }, 30);
/// assert_eq!(check_ranges(&[("a", r(3)), ("b", r(1)), ("c", r(2))])?, [1, 2, 0]);
/// let twice = check_ranges(&[("a", r(1)), ("b", r(1)), ("c", r(2))]).unwrap_err().to_string();
/// assert_eq!(twice, "b: shard 1 is given twice");
/// let odd = ShardRange { end: 11, ..r(1) };
/// let e = check_ranges(&[("a", odd), ("b", r(2)), ("c", r(3))]).unwrap_err().to_string();
/// assert_eq!(e, "a: shard 1 of 3 takes the samples [0, 11) of 30, not [0, 10)");
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn check_ranges(ranges: &[(&str, ShardRange)]) -> Result<Vec<usize>> {
    if ranges.is_empty() {
        return Err(bad("shards", "none given: a merge takes every shard of a study".into()));
    }
    // The odd one out is named against the value most of them share (the first's, at a tie).
    fn most<V: PartialEq + Copy>(ranges: &[(&str, ShardRange)], of: impl Fn(&ShardRange) -> V) -> V {
        let share = |v: V| ranges.iter().filter(|(_, r)| of(r) == v).count();
        ranges
            .iter()
            .map(|(_, r)| of(r))
            .fold(of(&ranges[0].1), |m, v| if share(v) > share(m) { v } else { m })
    }
    let (count, samples) = (most(ranges, |r| r.count), most(ranges, |r| r.of_samples));
    for (name, r) in ranges {
        if r.count != count {
            return Err(bad(name, format!("shard {} of {}, beside shards of {count}", r.index, r.count)));
        }
    }
    for (name, r) in ranges {
        if r.index == 0 || r.index > count {
            return Err(bad(
                name,
                format!("shard {} of {count}: not a shard's index (1 to {count})", r.index),
            ));
        }
        if r.of_samples != samples {
            return Err(bad(
                name,
                format!("shard {} of {} samples, beside shards of {samples}", r.index, r.of_samples),
            ));
        }
        let (a, b) = Shard { index: r.index, count }.range(r.of_samples);
        if (r.first, r.end) != (a, b) {
            return Err(bad(
                name,
                format!(
                    "shard {} of {count} takes the samples [{}, {}) of {}, not [{a}, {b})",
                    r.index, r.first, r.end, r.of_samples
                ),
            ));
        }
    }
    let mut order: Vec<usize> = (0..ranges.len()).collect();
    order.sort_by_key(|&k| (ranges[k].1.index, k));
    for w in order.windows(2) {
        if ranges[w[0]].1.index == ranges[w[1]].1.index {
            return Err(bad(ranges[w[1]].0, format!("shard {} is given twice", ranges[w[1]].1.index)));
        }
    }
    if order.len() as u64 != u64::from(count) {
        // The first few, however many are missing.
        const LISTED: usize = 16;
        let absent = u64::from(count) - order.len() as u64;
        let missing: Vec<u32> =
            (1..=count).filter(|k| ranges.iter().all(|(_, r)| r.index != *k)).take(LISTED).collect();
        let more = if absent > LISTED as u64 {
            format!(" and {} more", absent - LISTED as u64)
        } else {
            String::new()
        };
        return Err(bad(
            "shards",
            format!(
                "shards {missing:?}{more} of {count} are missing: a merge takes every shard of the study"
            ),
        ));
    }
    Ok(order)
}
