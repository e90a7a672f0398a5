//! [`pipelined`]: rows traced ahead on worker threads while the
//! `RayTrace` driver consumes them, one by one, in raster order.
//!
//! The picture is cut into blocks of a few rows, numbered from the top.
//! Worker threads claim blocks in order from one atomic counter and trace
//! each into a slot of a small ring of reusable buffers; the driver reads
//! the blocks in order and frees each slot when it has read its last row.
//! When the block the driver needs has not been claimed yet (the workers
//! are behind), the driver claims and traces it itself instead of
//! waiting. It never traces further ahead: a block the driver traces is
//! on the critical path of the raster order, and a driver busy tracing
//! (or preempted while it traces) would hold up everything behind it.
//! A thread waits only when it has nothing to do: a worker whose slot is
//! still being read, the driver whose block a worker is tracing (a short
//! spin, two yields, then it parks until the other side wakes it).
//!
//! The workers start only once the driver, tracing the first blocks
//! alone, finds the picture worth them (`SOLO_BUDGET`): a cheap
//! picture is traced on one thread, without starting any. After the
//! first block the driver traces the first row of the middle one ahead
//! of its turn (kept, not traced again) to judge the picture by it: the
//! top rows are often sky, and an expensive picture gets its workers at
//! once.
//!
//! Every row is a pure function of its `Z` ([`Tracer`]), so which
//! thread traced it, and when, never shows in the result.

use std::hint;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::thread::{self, Thread};
use std::time::{Duration, Instant};

use crate::ray::raytrace::{Prepare, PreparedRow, RowBytes, RowSource};
use crate::ray::real::Real;
use crate::ray::trace::{Color, Tracer};
mod driver;
use driver::*;

/// About this many pixels per block: a block is the unit threads claim,
/// so a few hundred microseconds of work at most (a waiting driver waits
/// for one block), and a row at least.
const BLOCK_PIXELS: usize = 1024;

/// Ring slots per worker: how far the workers may run ahead of the
/// driver.
const SLOTS_PER_WORKER: usize = 4;

/// The driver traces the first blocks alone, and starts the workers
/// only once the picture's tracing, what it took so far plus the recent
/// time per block for each block left, comes to more than this on one
/// thread. Starting, feeding and joining threads on two shared cores
/// costs more than a cheap picture's tracing gains from them: measured
/// for `--features none` (about 2 ms of tracing), one thread alone used
/// 0.8 ms less CPU and its fastest run was 0.4 ms shorter; Figure 1
/// (about 8 ms) gains from the workers.
const SOLO_BUDGET: Duration = Duration::from_millis(4);

/// The driver's probe of the middle block ([`DriverRows::probe`])
/// starts the workers at once only when the picture projects past this:
/// tracing then dominates (many-1024: about 100 ms on one thread), and
/// the workers are the critical path. Below it the driver's own work is
/// comparable to the tracing and its start alone costs little: for
/// Figure 1 (about 8 ms) starting them at once made the whole process
/// 0.3 ms slower (median of 41 interleaved quiet rounds) and used 1.2 ms
/// more CPU; it gets them from [`SOLO_BUDGET`]'s rule as before.
const PROBE_BUDGET: Duration = Duration::from_millis(16);

/// Spins (`PAUSE`) before a waiting thread starts yielding.
const SPINS: u32 = 64;

/// Yields before a waiting thread parks (few: under load, a thread that
/// yields gives its core away for a whole time slice, and one that sleeps
/// is scheduled promptly when woken).
const YIELDS: u32 = 2;

/// The number of worker threads `--threads` asks for by default: the
/// available cores.
pub fn default_threads() -> usize {
    thread::available_parallelism().map_or(1, |n| n.get())
}

/// Rows traced ahead on other threads while the driver consumes them:
/// `threads` workers (at least one) trace while the caller's thread, the
/// driver, runs the palette, screen and TGA work, and traces a block
/// itself only when no worker has claimed it by the time it is needed.
///
/// `consume` gets the [`RowSource`]; rows must be asked for in the
/// driver's order (`Z` from `height` down to 1). A row asked for out of
/// that order, or of another width, is traced on the spot, so the result
/// never depends on the pipeline.
pub fn pipelined<R, P, T>(
    source: &P,
    width: usize,
    height: usize,
    threads: usize,
    consume: impl FnOnce(&mut dyn RowSource<R>) -> T,
) -> T
where
    R: Real,
    P: Tracer<R>,
{
    pipelined_preparing(source, width, height, threads, Prepare::Nothing, consume)
}

/// [`pipelined`], the threads that trace a block also making its rows'
/// bytes as `prepare` says ([`RowSource::row_prepared`] gives them), so
/// that the driver's sequential loop only runs over bytes.
pub fn pipelined_preparing<R, P, T>(
    source: &P,
    width: usize,
    height: usize,
    threads: usize,
    prepare: Prepare,
    consume: impl FnOnce(&mut dyn RowSource<R>) -> T,
) -> T
where
    R: Real,
    P: Tracer<R>,
{
    if height == 0 || width == 0 {
        return consume(&mut OnTheSpot(source));
    }
    if let Some(color) = source.uniform() {
        return consume(&mut Uniform::new(color, width, prepare));
    }
    let block = BLOCK_PIXELS.div_ceil(width).clamp(1, height);
    let blocks = height.div_ceil(block);
    let workers = threads.clamp(1, blocks);
    let slots = (SLOTS_PER_WORKER * workers).min(blocks);
    let shared = Shared {
        source,
        width,
        height,
        block,
        blocks,
        prepare,
        slots: (0..slots)
            .map(|s| Slot {
                rows: Mutex::new(Block::default()),
                done: AtomicUsize::new(0),
                free: AtomicUsize::new(s),
                waiter: Mutex::new(None),
                waiting: AtomicUsize::new(0),
            })
            .collect(),
        next: AtomicUsize::new(0),
        stop: AtomicBool::new(false),
        driver: thread::current(),
        driver_waiting: AtomicUsize::new(0),
        workers: Mutex::new(Vec::with_capacity(workers)),
        probe: Mutex::new(None),
    };
    thread::scope(|s| {
        let shared_ref = &shared;
        let start_workers = || {
            for _ in 0..workers {
                s.spawn(move || shared_ref.work());
            }
        };
        let mut rows = DriverRows {
            shared: &shared,
            next_z: height as i32,
            current: None,
            solo: Some(Solo {
                start_workers: &start_workers,
                traced: Duration::ZERO,
                recent: Duration::ZERO,
                probe: None,
            }),
        };
        consume(&mut rows)
        // Dropping `rows` stops the workers that are still waiting.
    })
}

/// Rows traced on the calling thread as they are asked for.
struct OnTheSpot<'a, P>(&'a P);

impl<R: Real, P: Tracer<R>> RowSource<R> for OnTheSpot<'_, P> {
    fn row(&mut self, z: i32, out: &mut [Color<R>]) {
        self.0.row_into(z, out);
    }
}

/// The rows of a picture whose pixels are all one colour
/// ([`Tracer::uniform`]): one row, its bytes made once as a tracing
/// thread makes them ([`RowBytes::fill`]), is every row. Nothing is
/// traced and no thread is started.
struct Uniform<R> {
    /// One row of the colour.
    colors: Vec<Color<R>>,
    /// What its bytes are.
    prepare: Prepare,
    /// Its TGA bytes ([`Prepare::tga_bytes`] per pixel).
    tga: Vec<u8>,
    /// Its pixels' cells (colour mode; empty otherwise).
    cells: Vec<u32>,
}

impl<R: Real> Uniform<R> {
    /// Rows of `width` (at least 1) pixels of `color`, with the bytes
    /// `prepare` asks for: the first pixel's, repeated.
    fn new(color: Color<R>, width: usize, prepare: Prepare) -> Self {
        let colors = vec![color; width];
        let bytes = prepare.tga_bytes();
        let mut pixel = [0u8; 3];
        let mut cell = [0u32];
        let with_cells = matches!(prepare, Prepare::Color(_));
        RowBytes {
            prepare: &prepare,
            tga: &mut pixel[..bytes],
            cells: if with_cells { &mut cell } else { &mut [] },
        }
        .fill(&colors[..1]);
        let tga = pixel[..bytes].repeat(width);
        let cells = if with_cells {
            vec![cell[0]; width]
        } else {
            Vec::new()
        };
        Uniform {
            colors,
            prepare,
            tga,
            cells,
        }
    }
}

impl<R: Real> RowSource<R> for Uniform<R> {
    fn row(&mut self, _z: i32, out: &mut [Color<R>]) {
        out.fill(self.colors[0]);
    }

    /// The one row, not copied (a row of another width is filled in).
    fn row_ref<'r>(&'r mut self, z: i32, scratch: &'r mut [Color<R>]) -> &'r [Color<R>] {
        if scratch.len() == self.colors.len() {
            return &self.colors;
        }
        self.row(z, scratch);
        scratch
    }

    /// The one row and its bytes, marked [`PreparedRow::uniform`].
    fn row_prepared<'r>(
        &'r mut self,
        z: i32,
        scratch: &'r mut [Color<R>],
    ) -> (&'r [Color<R>], Option<PreparedRow<'r>>) {
        if scratch.len() != self.colors.len() {
            self.row(z, scratch);
            return (scratch, None);
        }
        let prepared = (self.prepare != Prepare::Nothing).then_some(PreparedRow {
            kind: &self.prepare,
            tga: &self.tga,
            cells: &self.cells,
            uniform: true,
        });
        (&self.colors, prepared)
    }
}

/// A traced block in a slot of the ring (its buffers reused from block
/// to block).
struct Block<R> {
    /// The rows, top row first, `width` colours each.
    colors: Vec<Color<R>>,
    /// Their TGA bytes, row after row ([`Prepare`]; empty for
    /// [`Prepare::Nothing`]).
    tga: Vec<u8>,
    /// Their pixels' palette cells, row after row (colour mode).
    cells: Vec<u32>,
}

impl<R> Default for Block<R> {
    fn default() -> Self {
        Block {
            colors: Vec::new(),
            tga: Vec::new(),
            cells: Vec::new(),
        }
    }
}

/// One buffer of the ring.
struct Slot<R> {
    /// The block's rows. Only the thread the counters below make its
    /// owner locks it, so the lock is never contended.
    rows: Mutex<Block<R>>,
    /// `b + 1` once block `b` has been traced into `rows`.
    done: AtomicUsize,
    /// The block this slot may be traced into next: `b + slots` once the
    /// driver has read block `b`.
    free: AtomicUsize,
    /// The worker waiting for this slot to be free, if one is (at most
    /// one: a worker holds one claimed block at a time, and claims
    /// fewer than `slots` apart lie in different slots).
    waiter: Mutex<Option<Thread>>,
    /// Non-zero while that worker is about to park.
    waiting: AtomicUsize,
}

/// What the driver and the workers share.
struct Shared<'a, R, P> {
    source: &'a P,
    width: usize,
    height: usize,
    /// Rows per block.
    block: usize,
    /// Blocks in the picture.
    blocks: usize,
    /// What the tracing threads make of each row besides its colours.
    prepare: Prepare,
    slots: Vec<Slot<R>>,
    /// The next block to claim.
    next: AtomicUsize,
    /// Set when the driver is done (or a worker panicked): threads stop
    /// waiting.
    stop: AtomicBool,
    /// The driver's thread, to wake it when a block is done.
    driver: Thread,
    /// Non-zero while the driver is about to park.
    driver_waiting: AtomicUsize,
    /// The workers' threads, to wake them all when the run stops (a
    /// freed slot wakes only the worker waiting for it).
    workers: Mutex<Vec<Thread>>,
    /// The block whose first row the driver traced ahead of its turn to
    /// judge the picture's cost ([`DriverRows::probe`]), and its rows:
    /// whoever traces that block traces only the others into them.
    probe: Mutex<Option<(usize, Block<R>)>>,
}

/// Sets [`Shared::stop`] and wakes everybody when dropped: at the end of
/// a worker (a panicking one included) and of the driver.
struct StopOnDrop<'s, 'a, R, P>(&'s Shared<'a, R, P>, bool);

impl<R, P> Drop for StopOnDrop<'_, '_, R, P> {
    fn drop(&mut self) {
        let shared = self.0;
        if self.1 || thread::panicking() {
            shared.stop.store(true, Ordering::SeqCst);
            shared.driver.unpark();
            for t in lock(&shared.workers).iter() {
                t.unpark();
            }
        }
    }
}

impl<R: Real, P: Tracer<R>> Shared<'_, R, P> {
    /// The slot of block `b`.
    fn slot(&self, b: usize) -> &Slot<R> {
        &self.slots[b % self.slots.len()]
    }

    /// `Z` of the first row of block `b`, and its number of rows.
    fn rows_of(&self, b: usize) -> (i32, usize) {
        let top = b * self.block;
        (
            (self.height - top) as i32,
            self.block.min(self.height - top),
        )
    }

    /// Traces block `b` into its slot (which the caller owns) and
    /// publishes it; the probe block's rows after its first, into the
    /// probe's rows, if `b` is the probe block.
    fn trace(&self, b: usize) {
        let slot = self.slot(b);
        {
            let mut guard = lock(&slot.rows);
            let mut probe = lock(&self.probe);
            match probe.take() {
                Some((p, rows)) if p == b => {
                    drop(probe);
                    *guard = rows;
                    self.trace_into(b, &mut guard, 1..usize::MAX);
                }
                other => {
                    *probe = other;
                    drop(probe);
                    self.size(&mut guard);
                    self.trace_into(b, &mut guard, 0..usize::MAX);
                }
            }
        }
        slot.done.store(b + 1, Ordering::SeqCst);
        if self.driver_waiting.load(Ordering::SeqCst) != 0 {
            self.driver.unpark();
        }
    }

    /// Sizes `block`'s buffers for a block of rows.
    fn size(&self, block: &mut Block<R>) {
        let tga_row = self.prepare.tga_bytes() * self.width;
        block
            .colors
            .resize(self.block * self.width, Color::default());
        block.tga.resize(self.block * tga_row, 0);
        block.cells.resize(self.block * self.cell_row(), 0);
    }

    /// Palette cells per row in a block: one per pixel in colour mode.
    fn cell_row(&self) -> usize {
        match self.prepare {
            Prepare::Color(_) => self.width,
            _ => 0,
        }
    }

    /// Traces rows `rows` (counted from its first, as far as it has
    /// them) of block `b` into `block` (sized by [`Shared::size`]).
    fn trace_into(&self, b: usize, block: &mut Block<R>, rows: Range<usize>) {
        let (z, n) = self.rows_of(b);
        let tga_row = self.prepare.tga_bytes() * self.width;
        let cell_row = self.cell_row();
        for (k, row) in block
            .colors
            .chunks_exact_mut(self.width)
            .take(n.min(rows.end))
            .enumerate()
            .skip(rows.start)
        {
            let bytes = RowBytes {
                prepare: &self.prepare,
                tga: &mut block.tga[k * tga_row..(k + 1) * tga_row],
                cells: &mut block.cells[k * cell_row..(k + 1) * cell_row],
            };
            self.source.row_into_prepared(z - k as i32, row, bytes);
        }
    }

    /// A worker: claims blocks in order and traces each once its slot is
    /// free, until there are none left or the driver is gone.
    fn work(&self) {
        let _stop_if_panicking = StopOnDrop(self, false);
        lock(&self.workers).push(thread::current());
        while !self.stop.load(Ordering::SeqCst) {
            let b = self.next.fetch_add(1, Ordering::SeqCst);
            if b >= self.blocks {
                return;
            }
            let slot = self.slot(b);
            let ready =
                || slot.free.load(Ordering::SeqCst) == b || self.stop.load(Ordering::SeqCst);
            if !ready() {
                // Named before it counts itself as waiting, so that the
                // driver, seeing the count, wakes this thread.
                *lock(&slot.waiter) = Some(thread::current());
                wait_until(ready, &slot.waiting);
            }
            if self.stop.load(Ordering::SeqCst) {
                return;
            }
            self.trace(b);
        }
    }
}

/// Locks a slot or the worker list (never poisoned in practice: a
/// panicking tracer stops the run anyway).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Waits until `ready()`: a short spin, two yields, then parks until the
/// thread that makes `ready()` true wakes it. `waiting` counts the
/// threads about to park; the waker stores its condition, then reads
/// `waiting` (both `SeqCst`, as `ready` must be), so a wake-up is never
/// lost: either the waiter sees the condition, or the waker sees the
/// waiter.
fn wait_until(ready: impl Fn() -> bool, waiting: &AtomicUsize) {
    for _ in 0..SPINS {
        if ready() {
            return;
        }
        hint::spin_loop();
    }
    for _ in 0..YIELDS {
        if ready() {
            return;
        }
        thread::yield_now();
    }
    loop {
        waiting.fetch_add(1, Ordering::SeqCst);
        if ready() {
            waiting.fetch_sub(1, Ordering::SeqCst);
            return;
        }
        thread::park();
        waiting.fetch_sub(1, Ordering::SeqCst);
        if ready() {
            return;
        }
    }
}

#[cfg(test)]
mod tests;
