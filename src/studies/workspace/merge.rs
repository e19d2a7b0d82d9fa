//! Shards of one study put back together.

use super::Workspace;
use crate::error::{Error, Result};
use crate::kinematics::reach::{Grid, Reduction};
use crate::studies::ShardRange;
use crate::studies::refine::Refinement;

impl Workspace {
    /// The study that `count` shards merged into ([`merge_shards`], [`merge_refinements`]): no
    /// samples, no time of its own, `backend` "merged".
    pub fn merged(grid: Grid, reduction: Reduction, refinement: Option<Refinement>, count: usize) -> Self {
        Workspace {
            grid,
            reduction,
            samples: None,
            backend: "merged".into(),
            adapter: format!("{count} shards"),
            wall_s: 0.0,
            kernel_s: None,
            refinement,
        }
    }

    /// The reduction that a study's voxel table ([`Workspace::voxel_table`]), its fixed-point sums
    /// (one per row) and its histogram describe: what a merge reads back from a study's files or
    /// arrays. The voxels are placed by their integer coordinates. The extremes that the table
    /// does not hold (bounding box, reach, the near-singular and outside counts) are the
    /// caller's to set; `what` names the table in errors.
    pub fn reduction_from_table(
        grid: &Grid,
        table: &[f64],
        sums: &[u64],
        histogram: Vec<u64>,
        histogram_max: f64,
        what: &str,
    ) -> Result<Reduction> {
        let bad = |message: String| Error::Shape { input: what.into(), message };
        let cols = Self::VOXEL_COLUMNS.len();
        if !table.len().is_multiple_of(cols) || table.len() / cols != sums.len() {
            return Err(bad(format!(
                "{} values and {} sums: expected rows of {cols} ({}) and one sum per row",
                table.len(),
                sums.len(),
                Self::VOXEL_COLUMNS.join(", ")
            )));
        }
        let mut r = Reduction::new(grid, histogram.len(), histogram_max);
        r.histogram = histogram;
        let [nx, ny, nz] = grid.dims;
        for (row, &sum) in table.chunks_exact(cols).zip(sums) {
            let ix = [row[0], row[1], row[2]];
            let inside =
                ix.iter().zip([nx, ny, nz]).all(|(&i, n)| i >= 0.0 && i.fract() == 0.0 && i < n as f64);
            if !inside {
                return Err(bad(format!("a voxel at {ix:?}, outside the grid of {:?} voxels", grid.dims)));
            }
            let v = ix[0] as usize + nx * (ix[1] as usize + ny * ix[2] as usize);
            // Counts as the table holds them, never cast into range.
            let whole = |x: f64, max: f64, column: &str| match x >= 0.0 && x.fract() == 0.0 && x <= max {
                true => Ok(x),
                false => Err(bad(format!(
                    "the voxel at {ix:?} has {column} {}, not a whole number from 0 to {max:e}",
                    crate::error::short(x)
                ))),
            };
            let count = whole(row[6], (1u64 << 53) as f64, "count")? as u64;
            let refined = whole(row[10], u32::MAX as f64, "refined")? as u32;
            (r.counts[v], r.max_manipulability[v], r.sum_fixed[v]) = (count, row[7], sum);
            (r.max_inverse_condition[v], r.refined[v]) = (row[9], refined);
        }
        Ok(r)
    }
}

/// The shards of one study merged: counts, fixed-point sums and the histogram add, maxima and
/// the bounding box take the extremes, so that the shards of a uniform study (`refine: None`)
/// merge into the single run bit for bit. Refined shards' refinement counts add too, and their
/// occupancy is the union of theirs ([`merge_refinements`] says what that refinement did).
/// Every shard `1..=count` must be there once; they are merged in their order, and the voxels
/// their uniform samples reach read after each (`occupied_at`, for the volume's convergence).
/// Whether the shards are of the same study (robot, samples, seed, grid) is the caller's to check.
pub fn merge_shards(mut shards: Vec<(ShardRange, Reduction)>) -> Result<Reduction> {
    let bad = |message: String| Error::Shape { input: "shards".into(), message };
    shards.sort_by_key(|s| s.0.index);
    let count =
        shards.first().ok_or_else(|| bad("none given: a merge takes every shard of a study".into()))?.0.count;
    for w in shards.windows(2) {
        if w[0].0.index == w[1].0.index {
            return Err(bad(format!("shard {} is given twice", w[0].0.index)));
        }
    }
    if let Some(s) = shards.iter().find(|s| s.0.count != count) {
        return Err(bad(format!("shard {} of {}, beside shards of {count}", s.0.index, s.0.count)));
    }
    if shards.len() as u32 != count {
        let missing: Vec<u32> = (1..=count).filter(|k| shards.iter().all(|s| s.0.index != *k)).collect();
        return Err(bad(format!(
            "shards {missing:?} of {count} are missing: a merge takes every shard of the study"
        )));
    }
    let mut shards = shards.into_iter();
    let (first, mut merged) = shards.next().expect("one at least");
    merged.occupied_at = vec![(first.end, merged.occupied_uniformly())];
    for (range, r) in shards {
        merged.merge(&r)?;
        merged.occupied_at.push((range.end, merged.occupied_uniformly()));
    }
    Ok(merged)
}

/// What the refinement of merged shards did ([`Refinement::merged`]), from each shard's index
/// and refinement, on `grid` and the shards' `merged` reduction ([`merge_shards`]): `None` for
/// the shards of a uniform study, an error where some shards were refined and some not.
pub fn merge_refinements(
    grid: &Grid,
    merged: &Reduction,
    parts: Vec<(u32, Option<Refinement>)>,
) -> Result<Option<Refinement>> {
    let refined: Vec<(u32, Refinement)> = parts.iter().filter_map(|(k, r)| Some((*k, r.clone()?))).collect();
    if refined.is_empty() {
        return Ok(None);
    }
    if let Some((k, _)) = parts.iter().find(|(_, r)| r.is_none()) {
        return Err(Error::Shape {
            input: "shards".into(),
            message: format!(
                "shard {k} is uniform (no refinement) beside refined shards: shards of another study"
            ),
        });
    }
    Refinement::merged(&refined, merged.occupied_uniformly() as f64 * grid.voxel.powi(3)).map(Some)
}
