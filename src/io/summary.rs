//! A study's `summary.json` read back (by `merge`, `reach`, `place` and the Python package),
//! with lookups whose errors name the file, the key and what it should have been.

use crate::error::Result;

/// The most bytes of a study's `summary.json` read back: ours take a few kilobytes, a merge of
/// many shards a few hundred bytes more per shard.
pub const MAX_SUMMARY: u64 = 64 << 20;

/// The UTF-8 text of `path`, refused past `limit` bytes before they are read (and, for a FIFO or
/// a device, once `limit` have been).
pub fn read_text(path: &std::path::Path, limit: u64) -> std::io::Result<String> {
    use std::io::Read;
    let file = std::fs::File::open(path)?;
    let too_long = |n: Option<u64>| {
        let what = n.map_or(format!("more than {limit} bytes"), |n| format!("{n} bytes"));
        std::io::Error::new(std::io::ErrorKind::InvalidData, format!("{what}, past the {limit} read here"))
    };
    let meta = file.metadata()?;
    if meta.is_dir() {
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, "a folder, not a file"));
    }
    if meta.is_file() && meta.len() > limit {
        return Err(too_long(Some(meta.len())));
    }
    let mut text = String::new();
    file.take(limit + 1).read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        return Err(too_long(None));
    }
    Ok(text)
}

/// A study's `summary.json` read back (by `merge` and `reach`), with lookups whose errors name
/// the file, the key and what it should have been.
pub struct SummaryFile {
    pub path: std::path::PathBuf,
    pub json: serde_json::Value,
    /// "a capability map's", "a workspace study's".
    what: &'static str,
}

impl SummaryFile {
    /// The summary in `dir`, read whole if it is at most [`MAX_SUMMARY`] bytes of UTF-8.
    pub fn read(dir: &std::path::Path, what: &'static str) -> Result<Self> {
        let path = dir.join("summary.json");
        let bad = |message: String| crate::Error::Format { path: path.clone(), message };
        let text = read_text(&path, MAX_SUMMARY).map_err(|e| bad(format!("cannot read: {e}")))?;
        let json = serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
        Ok(Self { path, json, what })
    }

    /// A summary already parsed, named by `path` in its errors.
    pub fn of(path: &std::path::Path, json: serde_json::Value, what: &'static str) -> Self {
        Self { path: path.into(), json, what }
    }

    pub fn bad(&self, message: String) -> crate::Error {
        crate::Error::Format { path: self.path.clone(), message }
    }

    fn at(&self, keys: &[&str]) -> Option<&serde_json::Value> {
        keys.iter().try_fold(&self.json, |v, k| v.get(k))
    }

    /// The number at `keys`, a path into the JSON.
    pub fn number(&self, keys: &[&str]) -> Result<f64> {
        self.at(keys)
            .and_then(|v| v.as_f64())
            .ok_or_else(|| self.bad(format!("no number at {}: not {} summary", keys.join("."), self.what)))
    }

    /// The text at `keys`.
    pub fn text(&self, keys: &[&str]) -> Result<String> {
        self.at(keys)
            .and_then(|v| v.as_str())
            .map(String::from)
            .ok_or_else(|| self.bad(format!("no text at {}: not {} summary", keys.join("."), self.what)))
    }

    /// The whole number at `keys`, exactly (a seed takes all 64 bits).
    pub fn whole(&self, keys: &[&str]) -> Result<u64> {
        self.at(keys).and_then(|v| v.as_u64()).ok_or_else(|| {
            self.bad(format!(
                "no whole number from 0 to {} at {}: not {} summary",
                u64::MAX,
                keys.join("."),
                self.what
            ))
        })
    }

    /// What a shard's summary says of the study it is part of, on `grid` (its own, read by
    /// [`SummaryFile::grid`]).
    pub fn study_of(&self, grid: crate::kinematics::reach::Grid) -> Result<crate::studies::shards::StudyOf> {
        Ok(crate::studies::shards::StudyOf {
            robot: self.text(&["robot"])?,
            tip: self.text(&["tip"])?,
            dof: self.count(&["dof"], u32::MAX.into())? as usize,
            sampler: self.text(&["sampler"])?.parse().map_err(|e: crate::Error| self.bad(e.to_string()))?,
            seed: self.whole(&["seed"])?,
            grid,
        })
    }

    /// A shard's range of the study's samples (`shard`: index and count of at most
    /// 4294967295, the samples as whole numbers).
    pub fn shard_range(&self) -> Result<crate::studies::ShardRange> {
        let small = |k: &str| {
            let x = self.whole(&["shard", k])?;
            u32::try_from(x)
                .map_err(|_| self.bad(format!("shard.{k} is {x}: a study has at most {} shards", u32::MAX)))
        };
        Ok(crate::studies::ShardRange {
            index: small("index")?,
            count: small("count")?,
            of_samples: self.whole(&["shard", "of_samples"])?,
            first: self.whole(&["shard", "first"])?,
            end: self.whole(&["shard", "end"])?,
        })
    }

    /// Where the study ran (`backend`, `adapter`, `wall_s`).
    pub fn run(&self) -> Result<crate::studies::shards::ShardRun> {
        Ok(crate::studies::shards::ShardRun {
            backend: self.text(&["backend"])?,
            adapter: self.text(&["adapter"])?,
            wall_s: self.number(&["wall_s"])?,
        })
    }

    /// The three numbers at `keys`.
    pub fn three(&self, keys: &[&str]) -> Result<[f64; 3]> {
        let mut out = [0.0; 3];
        for (k, x) in out.iter_mut().enumerate() {
            *x =
                self.at(keys).and_then(|v| v.get(k)).and_then(|v| v.as_f64()).ok_or_else(|| {
                    self.bad(format!("no {}[{k}]: not {} summary", keys.join("."), self.what))
                })?;
        }
        Ok(out)
    }

    /// A count at `keys`: a whole number from 0 to `max`, reported as it is written where it is
    /// not one (never cast into range).
    pub fn count(&self, keys: &[&str], max: u64) -> Result<u64> {
        let x = self.number(keys)?;
        count_of(x, max)
            .map_err(|why| self.bad(format!("{} is {}: {why}", keys.join("."), crate::error::short(x))))
    }

    /// The study's voxel grid (`grid`: origin, voxel, dims), each dimension a whole number of
    /// at most [`MAX_GRID_SIDE`] voxels, the voxel positive and the origin finite.
    pub fn grid(&self) -> Result<crate::kinematics::reach::Grid> {
        let dims = self.three(&["grid", "dims"])?;
        let mut sides = [0usize; 3];
        for (k, (side, d)) in sides.iter_mut().zip(dims).enumerate() {
            *side = count_of(d, MAX_GRID_SIDE)
                .map_err(|why| self.bad(format!("grid.dims[{k}] is {}: {why}", crate::error::short(d))))?
                as usize;
        }
        if sides.iter().try_fold(1u64, |n, &d| n.checked_mul(d as u64)).is_none_or(|n| n > u32::MAX as u64) {
            return Err(
                self.bad(format!("grid.dims {sides:?}: more voxels than a study's 32-bit indices count"))
            );
        }
        let voxel = self.number(&["grid", "voxel"])?;
        if !(voxel > 0.0 && voxel.is_finite()) {
            return Err(
                self.bad(format!("grid.voxel is {}: not a voxel edge in metres", crate::error::short(voxel)))
            );
        }
        Ok(crate::kinematics::reach::Grid { origin: self.three(&["grid", "origin"])?, voxel, dims: sides })
    }
}

/// The most voxels along a side of a study's grid read back: as many as a study makes
/// ([`crate::kinematics::reach::Grid::around`] refuses more).
pub const MAX_GRID_SIDE: u64 = 100_000;

/// `x` as a whole number from 0 to `max`, or why it is not one.
pub fn count_of(x: f64, max: u64) -> std::result::Result<u64, String> {
    if !(x >= 0.0 && x.fract() == 0.0 && x <= max as f64) {
        return Err(format!("not a whole number from 0 to {max}"));
    }
    Ok(x as u64)
}
