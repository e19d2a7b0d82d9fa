//! A study's folder read back: a capability map from the files `screwbatch capability` (and
//! `sb.capability`'s caller) writes, each checked as it is read, named where it is wrong.

use std::path::Path;

use super::npy;
use super::summary::{SummaryFile, count_of};
use crate::error::{Error, Result};
use crate::kinematics::capability::{CapabilityMap, Orientations};

/// Reads a map back from its folder: the grid and cells from `summary.json`, the voxels and
/// counts from `reachability.npy`, the bits from `bitsets.npy`.
pub fn read_capability(dir: &Path) -> Result<(CapabilityMap, SummaryFile)> {
    let file = SummaryFile::read(dir, "a capability map's")?;
    let bad = |path: &Path, message: String| Error::Format { path: path.into(), message };
    // The grid it describes is allocated next: checked first, as a study checks its own.
    let grid = file.grid()?.checked(CapabilityMap::BYTES_PER_VOXEL).map_err(|e| file.bad(e.to_string()))?;
    let orientations = Orientations::new(
        file.count(&["orientations", "directions"], u32::MAX.into())? as u32,
        file.count(&["orientations", "rolls"], u32::MAX.into())? as u32,
    )
    .map_err(|e| file.bad(e.to_string()))?;
    let table_path = dir.join("reachability.npy");
    let cols = CapabilityMap::COLUMNS.len();
    let table = npy::read_checked(&table_path, |shape| {
        npy::expect_2d(shape, &table_path, "a voxel table", Some(cols)).map(drop)
    })?;
    let rows = table.shape[0];
    // The voxel indices and counts as the table holds them: whole numbers in range, each
    // reported as it is where it is not one (never cast into range).
    let whole = |k: usize, column: usize, max: u64| {
        let x = table.data[k * cols + column];
        count_of(x, max).map_err(|why| {
            let name = CapabilityMap::COLUMNS[column];
            bad(&table_path, format!("row {k}: {name} is {}: {why}", crate::error::short(x)))
        })
    };
    let last = (grid.len() as u64).saturating_sub(1);
    let voxels: Vec<u32> = (0..rows).map(|k| whole(k, 0, last).map(|v| v as u32)).collect::<Result<_>>()?;
    let counts: Vec<u64> = (0..rows).map(|k| whole(k, cols - 1, 1 << 53)).collect::<Result<_>>()?;
    let bits_path = dir.join("bitsets.npy");
    let (shape, bits) = npy::read_u32(&bits_path)?;
    if shape != [rows, orientations.words()] {
        return Err(bad(
            &bits_path,
            format!(
                "shape {shape:?}, expected ({rows}, {}) for the map's voxels and cells",
                orientations.words()
            ),
        ));
    }
    let mut map = CapabilityMap::from_parts(grid, orientations, &voxels, &bits, &counts)?;
    map.outside = file.count(&["samples_outside_grid"], 1 << 53)?;
    Ok((map, file))
}
