//! The file commands' streaming: an NPY batch read, computed and written a block of rows at a
//! time, the writing of one block overlapping the computing of the next, so that memory stays
//! bounded at any N (the NPY shapes are known from the headers up front).

use clap::Args;

use screwbatch::Result;

/// How many rows a block holds.
#[derive(Args, Clone, Copy)]
pub struct BlockArgs {
    /// Rows read, computed and written at a time, 1 to 16777216 (default: as many as fit in
    /// 128 MiB of f64 inputs and outputs, at least 4096). Memory stays within about three blocks.
    #[arg(long, allow_negative_numbers = true, value_name = "ROWS", value_parser = super::values::whole_in(1, MAX_BLOCK_ROWS))]
    block_rows: Option<u64>,
}

/// The most rows `--block-rows` takes: a block of 2^24 rows of a 7-joint Jacobian (65 scalars in
/// and out) holds 8.7 GB.
const MAX_BLOCK_ROWS: u64 = 1 << 24;

/// The default block's inputs and outputs, in bytes.
const BLOCK_BYTES: usize = 128 << 20;

impl BlockArgs {
    /// Rows per block of `scalars` f64 values per row, in and out.
    pub fn rows(&self, scalars: usize) -> usize {
        match self.block_rows {
            Some(r) => r as usize,
            None => (BLOCK_BYTES / (8 * scalars.max(1))).max(4096),
        }
    }
}

/// Rows `0..n` in blocks of `block`: `compute` gives each block's results (in order, from the
/// block's first row) on a second thread, and `write` writes them here while the next block is
/// computed. The first error stops both; one from `compute` is reported first.
pub fn blocks<B: Send>(
    n: usize,
    block: usize,
    mut compute: impl FnMut(usize) -> Result<B> + Send,
    mut write: impl FnMut(B) -> Result<()>,
) -> Result<()> {
    std::thread::scope(|s| {
        // One block waits while another is written: three in memory at most.
        let (tx, rx) = std::sync::mpsc::sync_channel::<B>(1);
        let computer = s.spawn(move || {
            for first in (0..n).step_by(block.max(1)) {
                // A closed channel means the writer failed: its error is reported below.
                if tx.send(compute(first)?).is_err() {
                    break;
                }
            }
            Ok(())
        });
        // Stop at the first failed write; dropping `rx` stops the computing.
        let written = rx.into_iter().try_for_each(&mut write);
        let computed = computer.join().expect("the block computation panicked");
        computed.and(written)
    })
}
