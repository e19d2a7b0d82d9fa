//! Long batch calls in blocks sized by time, the GIL released, the signals heard between.

use crate::signals::Signals;
use pyo3::prelude::*;
use screwbatch::batch::Joints;
use screwbatch::layout::Real;
use std::ops::Range;
use std::time::{Duration, Instant};

/// The rows of a long batch call's first block; each next one is sized by the time the last one
/// took, to about [`BLOCK_TIME`] (at most eight times the last, in whole multiples of
/// [`BLOCK_ROWS`]). A small batch is one block.
pub(crate) const FIRST_BLOCK: usize = 16_384;
pub(crate) const BLOCK_ROWS: usize = 64;
pub(crate) const BLOCK_TIME: Duration = Duration::from_millis(100);

/// Runs `call` over the rows `0..n` of a batch in blocks (one, for a batch of up to `first`
/// rows), the GIL released, hearing the signals between blocks ([`Signals`]); a block's error
/// about one of its rows names the batch's row.
pub(crate) fn in_blocks(
    py: Python<'_>,
    n: usize,
    first: usize,
    mut call: impl FnMut(Range<usize>) -> screwbatch::Result<()> + Send,
) -> PyResult<()> {
    py.detach(|| {
        let mut signals = Signals::new();
        let mut size = first.max(BLOCK_ROWS);
        let mut start = 0;
        let outcome = (|| loop {
            let end = (start + size).min(n);
            let started = Instant::now();
            call(start..end).map_err(|e| e.in_batch_from(start))?;
            if end == n {
                return Ok(());
            }
            let wanted =
                (end - start) as f64 * BLOCK_TIME.as_secs_f64() / started.elapsed().as_secs_f64().max(1e-6);
            size = (wanted.min(8.0 * size as f64) as usize / BLOCK_ROWS * BLOCK_ROWS).max(BLOCK_ROWS);
            start = end;
            signals.hear()?;
        })();
        outcome.map_err(|e| signals.error(e))
    })
}

/// The rows `r` of a batch of `dof` values per row.
pub(crate) fn rows_of<'a, T: Real>(
    x: &'a [T],
    r: &Range<usize>,
    dof: usize,
) -> screwbatch::Result<Joints<'a, T>> {
    Joints::borrowed(&x[r.start * dof..r.end * dof], dof)
}

/// A block's results after those of the blocks before, of `total` in all: the first block's are
/// kept as they are (a batch of one block is never copied).
pub(crate) fn gather<T>(out: &mut Vec<T>, mut block: Vec<T>, total: usize) {
    if out.is_empty() {
        *out = block;
        out.reserve(total.saturating_sub(out.len()));
    } else {
        out.append(&mut block);
    }
}
