//! Shards of one study put back together.

use serde::Serialize;

use super::{Study, StudyMeasures, Workspace};
use crate::error::{Error, Result};
use crate::kinematics::reach::{Grid, Reduction};
use crate::studies::ShardRange;
use crate::studies::refine::Refinement;
use crate::studies::shards::{self, MergedFrom, Part};

/// What a merge takes of a workspace study's shard beside its [`Part`]'s: its reduction (from
/// its voxel table, [`Workspace::reduction_from_table`], with the summary's extremes set), the
/// near-singular threshold it counted by, and its refinement, if it was refined. The command
/// line reads them from the shard's folder (`summary.json`, `voxels.npy`, `voxel_sums.npy`,
/// `histogram.npy`), Python from its dict.
#[derive(Clone, Debug)]
pub struct ShardReduction {
    pub reduction: Reduction,
    /// `near_singular.sigma_min_below`.
    pub sigma_threshold: f64,
    pub refinement: Option<Refinement>,
}

/// What `summary.json` holds for merged shards: the study's, with its measures read again from
/// the merged reduction, no shard and no time of its own (`backend` "merged"), and the shards
/// it was merged from.
#[derive(Serialize)]
pub struct MergedSummary {
    #[serde(flatten)]
    pub study: Study,
    pub grid: Grid,
    #[serde(flatten)]
    pub measures: StudyMeasures,
    /// Each shard's rounds, the union's volume and budget ([`merge_refinements`]); absent for
    /// the shards of a uniform study.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refinement: Option<Refinement>,
    pub backend: String,
    pub adapter: String,
    /// In the order of the shards' indices.
    pub merged_from: Vec<MergedFrom>,
}

/// The shards of one study, merged, as `screwbatch merge` and Python's `merge_workspace` merge
/// them: checked first ([`shards::check`]: one study, every shard once, its near-singular
/// threshold, histogram range and bins alike too), then merged in the order of their indices
/// ([`merge_shards`], [`merge_refinements`]), so that the shards of a uniform study merge into
/// the single run bit for bit; the measures are read again from the merged reduction.
pub fn merge(parts: Vec<Part<ShardReduction>>) -> Result<(Workspace, MergedSummary)> {
    let parts = shards::check(parts, |s| {
        vec![
            ("near_singular.sigma_min_below", s.sigma_threshold.to_string()),
            ("manipulability.histogram_max", s.reduction.hist_max.to_string()),
            ("histogram's bins", s.reduction.histogram.len().to_string()),
        ]
    })?;
    let first = &parts[0];
    let (study, grid, sigma) = (first.study.clone(), first.study.grid, first.data.sigma_threshold);
    let count = parts.len();
    let merged_from = parts.iter().map(Part::merged_from).collect();
    let mut ranges = Vec::with_capacity(count);
    let mut refinements = Vec::with_capacity(count);
    for p in parts {
        if p.data.reduction.counts.len() != grid.len() {
            let message = format!(
                "a reduction of {} voxels on a grid of {:?}",
                p.data.reduction.counts.len(),
                grid.dims
            );
            return Err(Error::Shape { input: p.name, message });
        }
        refinements.push((p.range.index, p.data.refinement));
        ranges.push((p.range, p.data.reduction));
    }
    let samples = ranges[0].0.of_samples;
    let reduction = merge_shards(ranges)?;
    let refinement = merge_refinements(&grid, &reduction, refinements)?;
    let summary = MergedSummary {
        study: study.study(samples),
        grid,
        measures: StudyMeasures::of(&grid, &reduction, samples, sigma),
        refinement: refinement.clone(),
        backend: "merged".into(),
        adapter: format!("{count} shards"),
        merged_from,
    };
    Ok((Workspace::merged(grid, reduction, refinement, count), summary))
}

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
    /// caller's to set; `what` names the table in errors. The grid, read back with the table,
    /// is refused before it is allocated where it would not fit in memory.
    pub fn reduction_from_table(
        grid: &Grid,
        table: &[f64],
        sums: &[u64],
        histogram: Vec<u64>,
        histogram_max: f64,
        what: &str,
    ) -> Result<Reduction> {
        let bad = |message: String| Error::Shape { input: what.into(), message };
        grid.checked(Reduction::BYTES_PER_VOXEL).map_err(|e| bad(e.to_string()))?;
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
        for (row, &sum) in table.chunks_exact(cols).zip(sums) {
            let ix = [row[0], row[1], row[2]];
            let Some(v) = grid.index_of(&ix) else {
                return Err(bad(format!("a voxel at {ix:?}, outside the grid of {:?} voxels", grid.dims)));
            };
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
/// Every shard `1..=count` must be there once ([`shards::check_ranges`]); they are merged in
/// their order, and the voxels their uniform samples reach read after each (`occupied_at`, for
/// the volume's convergence). Whether the shards are of the same study (robot, samples, seed,
/// grid) is [`merge`]'s to check, which calls this.
pub fn merge_shards(shards: Vec<(ShardRange, Reduction)>) -> Result<Reduction> {
    let ranges: Vec<(&str, ShardRange)> = shards.iter().map(|s| ("shards", s.0)).collect();
    let order = shards::check_ranges(&ranges)?;
    let mut shards: Vec<Option<(ShardRange, Reduction)>> = shards.into_iter().map(Some).collect();
    let mut shards = order.into_iter().map(|k| shards[k].take().expect("each index once"));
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
