//! A study's folder read back: a capability map from the files `screwbatch capability` writes
//! (or the same parts as `sb.capability` returns them), each checked as it is read, named
//! where it is wrong.

use std::path::Path;

use super::npy;
use super::summary::{SummaryFile, count_of};
use crate::error::{Error, Result};
use crate::kinematics::capability::{CapabilityMap, Orientations};

/// What a summary says its folder is, where it is not a capability map's: the refusal's words.
fn not_a_map(file: &SummaryFile) -> Option<&'static str> {
    let json = &file.json;
    if json.get("orientations").is_some() {
        return None;
    }
    Some(if json.get("kind").and_then(|k| k.as_str()) == Some("placement") {
        "a base placement's"
    } else if json.get("manipulability").is_some() {
        "a workspace study's"
    } else {
        "not a study's"
    })
}

/// Reads a map back from its folder: the grid and cells from `summary.json`, the voxels and
/// counts from `reachability.npy`, the bits from `bitsets.npy`.
pub fn read_capability(dir: &Path) -> Result<(CapabilityMap, SummaryFile)> {
    let file = SummaryFile::read(dir, "a capability map's")?;
    let table_path = dir.join("reachability.npy");
    let cols = CapabilityMap::COLUMNS.len();
    if let Some(what) = not_a_map(&file) {
        return Err(file.bad(format!(
            "{what} summary, not a capability map's: give the folder of `screwbatch capability`"
        )));
    }
    let table = npy::read_checked(&table_path, |shape| {
        npy::expect_2d(shape, &table_path, "a voxel table", Some(cols)).map(drop)
    })?;
    let bits_path = dir.join("bitsets.npy");
    let (shape, bits) = npy::read_u32(&bits_path)?;
    let map = capability_from(&file, (&table_path, &table.data), (&bits_path, &shape, &bits))?;
    Ok((map, file))
}

/// A map from its parts as `sb.capability` returns them: the summary's JSON text, the voxel
/// table (`reachability`, `(V, 10)` as [`CapabilityMap::COLUMNS`]) and the bitsets (`(V, words)`),
/// each named in an error by `names` (the summary's, the table's, the bitsets').
pub fn capability_from_parts(
    summary: &str,
    table: &[f64],
    bits_shape: &[usize],
    bits: &[u32],
    names: [&str; 3],
) -> Result<CapabilityMap> {
    let path = Path::new(names[0]);
    let json = serde_json::from_str(summary)
        .map_err(|e| Error::Format { path: path.into(), message: format!("not JSON: {e}") })?;
    let file = SummaryFile::of(path, json, "a capability map's");
    if let Some(what) = not_a_map(&file) {
        return Err(file.bad(format!("{what} summary, not a capability map's")));
    }
    capability_from(&file, (Path::new(names[1]), table), (Path::new(names[2]), bits_shape, bits))
}

/// The map of `file`'s grid and cells, from its voxel table and bitsets (each with the path
/// that names it).
fn capability_from(
    file: &SummaryFile,
    (table_path, table): (&Path, &[f64]),
    (bits_path, shape, bits): (&Path, &[usize], &[u32]),
) -> Result<CapabilityMap> {
    let bad = |path: &Path, message: String| Error::Format { path: path.into(), message };
    // The grid it describes is allocated next: checked first, as a study checks its own.
    let grid = file.grid()?.checked(CapabilityMap::BYTES_PER_VOXEL).map_err(|e| file.bad(e.to_string()))?;
    let orientations = Orientations::new(
        file.count(&["orientations", "directions"], u32::MAX.into())? as u32,
        file.count(&["orientations", "rolls"], u32::MAX.into())? as u32,
    )
    .map_err(|e| file.bad(e.to_string()))?;
    let cols = CapabilityMap::COLUMNS.len();
    if !table.len().is_multiple_of(cols) {
        return Err(bad(table_path, format!("{} values, not rows of {cols}", table.len())));
    }
    let rows = table.len() / cols;
    // The voxel indices and counts as the table holds them: whole numbers in range, each
    // reported as it is where it is not one (never cast into range).
    let whole = |k: usize, column: usize, max: u64| {
        let x = table[k * cols + column];
        count_of(x, max).map_err(|why| {
            let name = CapabilityMap::COLUMNS[column];
            bad(table_path, format!("row {k}: {name} is {}: {why}", crate::error::short(x)))
        })
    };
    let last = (grid.len() as u64).saturating_sub(1);
    let voxels: Vec<u32> = (0..rows).map(|k| whole(k, 0, last).map(|v| v as u32)).collect::<Result<_>>()?;
    let counts: Vec<u64> = (0..rows).map(|k| whole(k, cols - 1, 1 << 53)).collect::<Result<_>>()?;
    if shape != [rows, orientations.words()] || bits.len() != rows * orientations.words() {
        return Err(bad(
            bits_path,
            format!(
                "shape {shape:?}, expected ({rows}, {}) for the map's voxels and cells",
                orientations.words()
            ),
        ));
    }
    // Bits past the map's cells in a voxel's last word would count cells it does not have (D
    // above 1): refused, naming the row.
    let (words, cells) = (orientations.words(), orientations.cells());
    if cells % 32 != 0 {
        let spare = u32::MAX << (cells % 32);
        if let Some(k) = (0..rows).find(|&k| bits[k * words + words - 1] & spare != 0) {
            return Err(bad(bits_path, format!("row {k}: bits set past the map's {cells} cells")));
        }
    }
    let mut map = CapabilityMap::from_parts(grid, orientations, &voxels, bits, &counts)?;
    map.outside = file.count(&["samples_outside_grid"], 1 << 53)?;
    Ok(map)
}

/// A workspace study's manipulability read back from its folder: the grid from `summary.json`,
/// each occupied voxel's largest manipulability from `voxels.npy`.
pub fn read_manipulability(
    dir: &Path,
) -> Result<(crate::studies::placement::ManipulabilityMap, SummaryFile)> {
    let file = SummaryFile::read(dir, "a workspace study's")?;
    if file.json.get("manipulability").is_none() {
        let what = match not_a_map(&file) {
            None => "a capability map's",
            Some(what) => what,
        };
        return Err(file.bad(format!(
            "{what} summary, not a workspace study's: give the folder of `screwbatch workspace`"
        )));
    }
    let grid = file.grid()?.checked(size_of::<f64>()).map_err(|e| file.bad(e.to_string()))?;
    let path = dir.join("voxels.npy");
    let columns = crate::studies::workspace::Workspace::VOXEL_COLUMNS.len();
    let table = npy::read_checked(&path, |shape| {
        npy::expect_2d(shape, &path, "a voxel table", Some(columns)).map(drop)
    })?;
    let map = crate::studies::placement::ManipulabilityMap::from_table(
        grid,
        &table.data,
        &path.display().to_string(),
    )?;
    Ok((map, file))
}
