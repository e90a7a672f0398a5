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

impl<R: super::FastReal, K: super::Kernel<R>> Tracer<R> for super::FastTracer<R, K> {
    #[inline]
    fn pixel(&self, x: i32, z: i32) -> Color<R> {
        super::FastTracer::pixel(self, x, z)
    }
    fn row_into(&self, z: i32, row: &mut [Color<R>]) {
        super::FastTracer::row_into(self, z, row)
    }
    fn row_into_prepared(&self, z: i32, row: &mut [Color<R>], bytes: RowBytes<'_>) {
        K::trace_row_prepared(self, z, row, bytes)
    }
    /// Without `#define Diffuse` every pixel is `I = Ambient`: `Scene::Ray`
    /// adds nothing to it ([`super::analysis::Plan::diffuse`]; `pixel` and
    /// the packets return the ambient as it is).
    fn uniform(&self) -> Option<Color<R>> {
        (!self.plan().diffuse).then(|| self.world().ambient)
    }
}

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

/// The driver's side of [`pipelined`].
struct DriverRows<'s, 'a, 'w, R, P> {
    shared: &'s Shared<'a, R, P>,
    /// The row the driver asks for next, in raster order.
    next_z: i32,
    /// The block being read and its rows (its slot locked).
    current: Option<(usize, MutexGuard<'s, Block<R>>)>,
    /// While the workers have not been started: what the driver's own
    /// tracing has cost so far ([`SOLO_BUDGET`]).
    solo: Option<Solo<'w>>,
}

/// The driver tracing alone, until the picture proves expensive.
struct Solo<'w> {
    /// Starts the workers.
    start_workers: &'w dyn Fn(),
    /// Time spent tracing the blocks traced so far.
    traced: Duration,
    /// A moving average of the time per block, over the last few.
    recent: Duration,
    /// The probe block ([`DriverRows::probe`]) and the time it took.
    probe: Option<(usize, Duration)>,
}

impl<'s, R: Real, P: Tracer<R>> DriverRows<'s, '_, '_, R, P> {
    /// Block `b`, traced (by a worker or here); `None` if a worker
    /// panicked.
    fn acquire(&mut self, b: usize) -> Option<MutexGuard<'s, Block<R>>> {
        let shared = self.shared;
        let slot = shared.slot(b);
        let done = || slot.done.load(Ordering::SeqCst) == b + 1;
        if let Some(solo) = &mut self.solo {
            // Alone so far: this block is not claimed. Trace it here,
            // and start the workers once the blocks traced so far
            // project the whole picture over the budget.
            if shared
                .next
                .compare_exchange(b, b + 1, Ordering::SeqCst, Ordering::SeqCst)
                .is_ok()
            {
                let started = Instant::now();
                shared.trace(b);
                let elapsed = started.elapsed();
                solo.traced += elapsed;
                let took = match solo.probe {
                    // Its first row was traced (and counted) as the probe.
                    Some((p, row)) if p == b => elapsed + row,
                    _ => elapsed,
                };
                let left = (shared.blocks - b - 1) as u32;
                // The first pass over the ring also faults its buffers
                // in: not what the other blocks cost. After it, a block
                // costs about the moving average of the last few (one
                // preempted or faulting block moves it by a quarter).
                solo.recent = if b <= shared.slots.len() {
                    took
                } else {
                    solo.recent * 3 / 4 + took / 4
                };
                let over = b >= shared.slots.len()
                    && left > 0
                    && solo.traced + solo.recent * left > SOLO_BUDGET;
                // (The probe only after block 0, and only if not over.)
                if over || (b == 0 && shared.blocks > 2 && Self::probe(shared, solo)) {
                    (solo.start_workers)();
                    self.solo = None;
                }
            }
        }
        // Not claimed yet (the workers are behind): trace it here.
        if !done()
            && shared
                .next
                .compare_exchange(b, b + 1, Ordering::SeqCst, Ordering::SeqCst)
                .is_ok()
        {
            shared.trace(b);
        }
        // Being traced by a worker: wait for it.
        let stop = || shared.stop.load(Ordering::SeqCst);
        wait_until(|| done() || stop(), &shared.driver_waiting);
        if !done() {
            return None;
        }
        Some(lock(&slot.rows))
    }

    /// After block 0, the driver traces the first row of the middle
    /// block ahead of its turn, into rows of its own that whoever traces
    /// that block later completes and takes ([`Shared::trace`]), and says
    /// whether the picture projects over [`PROBE_BUDGET`] at that row's
    /// cost: the top rows (often sky) say little about the rest, and an
    /// expensive picture gets its workers at once instead of after
    /// [`SOLO_BUDGET`]'s first blocks. One row, not a block: the probe
    /// holds up the workers' start. Its buffers are faulted in before
    /// the clock starts, and the code is warm from block 0; nothing is
    /// traced twice.
    fn probe(shared: &Shared<'_, R, P>, solo: &mut Solo<'_>) -> bool {
        let m = shared.blocks / 2;
        let mut rows = Block::default();
        shared.size(&mut rows);
        let started = Instant::now();
        shared.trace_into(m, &mut rows, 0..1);
        let took = started.elapsed();
        *lock(&shared.probe) = Some((m, rows));
        solo.traced += took;
        solo.probe = Some((m, took));
        let left = (shared.height - shared.rows_of(0).1 - 1) as u32;
        solo.traced + took * left > PROBE_BUDGET
    }

    /// Frees the slot of the block being read.
    fn release(&mut self) {
        if let Some((b, rows)) = self.current.take() {
            drop(rows);
            let shared = self.shared;
            let slot = shared.slot(b);
            slot.free.store(b + shared.slots.len(), Ordering::SeqCst);
            // Only the worker waiting for this slot, if any.
            if slot.waiting.load(Ordering::SeqCst) != 0 {
                if let Some(t) = lock(&slot.waiter).as_ref() {
                    t.unpark();
                }
            }
        }
    }
}

impl<R: Real, P: Tracer<R>> DriverRows<'_, '_, '_, R, P> {
    /// Makes row `z` available: the offset of its first colour in the
    /// current block, or `None` once it has been traced into `out`
    /// instead (a row out of order, of another width, or after a worker
    /// panicked).
    fn locate(&mut self, z: i32, out: &mut [Color<R>]) -> Option<usize> {
        let shared = self.shared;
        if z != self.next_z || z < 1 || out.len() != shared.width {
            shared.source.row_into(z, out);
            return None;
        }
        self.next_z -= 1;
        let k = shared.height - z as usize;
        let (b, row) = (k / shared.block, k % shared.block);
        if self.current.as_ref().is_none_or(|(c, _)| *c != b) {
            self.release();
            match self.acquire(b) {
                Some(rows) => self.current = Some((b, rows)),
                None => {
                    shared.source.row_into(z, out);
                    return None;
                }
            }
        }
        Some(row * shared.width)
    }
}

impl<R: Real, P: Tracer<R>> RowSource<R> for DriverRows<'_, '_, '_, R, P> {
    fn row(&mut self, z: i32, out: &mut [Color<R>]) {
        if let (Some(at), Some((_, rows))) = (self.locate(z, out), &self.current) {
            out.copy_from_slice(&rows.colors[at..at + out.len()]);
        }
    }

    /// The row in its slot of the ring, not copied.
    fn row_ref<'r>(&'r mut self, z: i32, scratch: &'r mut [Color<R>]) -> &'r [Color<R>] {
        match (self.locate(z, scratch), &self.current) {
            (Some(at), Some((_, rows))) => &rows.colors[at..at + scratch.len()],
            _ => scratch,
        }
    }

    /// The row and its bytes in their slot of the ring, not copied.
    fn row_prepared<'r>(
        &'r mut self,
        z: i32,
        scratch: &'r mut [Color<R>],
    ) -> (&'r [Color<R>], Option<PreparedRow<'r>>) {
        let width = self.shared.width;
        let kind = &self.shared.prepare;
        match (self.locate(z, scratch), &self.current) {
            (Some(at), Some((_, rows))) => {
                let colors = &rows.colors[at..at + width];
                let prepared = (*kind != Prepare::Nothing).then(|| {
                    let k = at / width;
                    let bytes = kind.tga_bytes() * width;
                    let cells = if rows.cells.is_empty() { 0 } else { width };
                    PreparedRow {
                        kind,
                        tga: &rows.tga[k * bytes..(k + 1) * bytes],
                        cells: &rows.cells[k * cells..(k + 1) * cells],
                        uniform: false,
                    }
                });
                (colors, prepared)
            }
            _ => (scratch, None),
        }
    }
}

impl<R, P> Drop for DriverRows<'_, '_, '_, R, P> {
    fn drop(&mut self) {
        self.current = None;
        drop(StopOnDrop(self.shared, true));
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
mod tests {
    use super::*;

    /// A source whose pixel says where it is.
    struct Coords;
    impl Tracer<f32> for Coords {
        fn pixel(&self, x: i32, z: i32) -> Color<f32> {
            Color::new(x as f32, z as f32, (x * 7 + z) as f32)
        }
    }

    fn expected(width: usize, z: i32) -> Vec<Color<f32>> {
        (0..width).map(|x| Coords.pixel(x as i32, z)).collect()
    }

    /// Every row comes out as traced on the spot, for any thread count
    /// and size, in order, out of order and of another width.
    #[test]
    fn rows_are_the_sources_whatever_the_threads() {
        for threads in [1, 2, 3, 8] {
            for (width, height) in [(1, 1), (3, 2), (640, 7), (100, 480), (1000, 33)] {
                pipelined(&Coords, width, height, threads, |rows| {
                    let mut out = vec![Color::default(); width];
                    for z in (1..=height as i32).rev() {
                        rows.row(z, &mut out);
                        assert_eq!(out, expected(width, z), "{threads} {width} {height} {z}");
                        if z % 5 == 0 {
                            rows.row(z + 3, &mut out);
                            assert_eq!(out, expected(width, z + 3));
                            let mut other = vec![Color::default(); width + 1];
                            rows.row(z, &mut other);
                            assert_eq!(other, expected(width + 1, z));
                        }
                    }
                });
            }
        }
    }

    /// A driver that stops early leaves no thread waiting.
    /// A source that notes which threads traced its rows, taking `cost`
    /// per row.
    struct Noting {
        cost: std::time::Duration,
        threads: Mutex<std::collections::HashSet<thread::ThreadId>>,
    }
    impl Tracer<f32> for Noting {
        fn pixel(&self, x: i32, z: i32) -> Color<f32> {
            Coords.pixel(x, z)
        }
        fn row_into(&self, z: i32, row: &mut [Color<f32>]) {
            lock(&self.threads).insert(thread::current().id());
            let until = std::time::Instant::now() + self.cost;
            while std::time::Instant::now() < until {
                hint::spin_loop();
            }
            Coords.row_into(z, row);
        }
    }

    /// Traces a 640x480 picture of `source` on two workers and says how
    /// many threads traced it.
    fn tracing_threads(source: &Noting) -> usize {
        let (w, h) = (640, 480);
        pipelined(source, w, h, 2, |rows| {
            let mut out = vec![Color::default(); w];
            for z in (1..=h as i32).rev() {
                rows.row(z, &mut out);
                assert_eq!(out, expected(w, z));
            }
        });
        let n = lock(&source.threads).len();
        n
    }

    /// A cheap picture (2 us a row, about 1 ms) is traced by the driver
    /// alone: no worker is started (they were, and took blocks, before
    /// [`SOLO_BUDGET`]).
    ///
    /// The decision is made from the time the first blocks took, so a
    /// run preempted for a time slice (a loaded machine: CI, other jobs)
    /// rightly finds the picture expensive and starts the workers. The
    /// test asks for one unhurried run in ten: code that starts workers
    /// for a cheap picture fails all ten.
    #[test]
    fn a_cheap_picture_starts_no_workers() {
        let threads: Vec<usize> = (0..10)
            .map(|_| {
                let source = Noting {
                    cost: std::time::Duration::from_micros(2),
                    threads: Mutex::default(),
                };
                tracing_threads(&source)
            })
            .take_while(|&n| n != 1)
            .collect();
        assert!(threads.len() < 10, "threads of each run: {threads:?}");
    }

    /// An expensive picture (20 us a row, about 10 ms) starts them.
    #[test]
    fn an_expensive_picture_starts_the_workers() {
        let source = Noting {
            cost: std::time::Duration::from_micros(20),
            threads: Mutex::default(),
        };
        assert!(tracing_threads(&source) > 1);
    }

    /// A source whose top `cheap` rows cost nothing and the others
    /// `cost` each; notes which thread traced each row.
    struct CheapTop {
        cheap: usize,
        height: usize,
        cost: std::time::Duration,
        by: Mutex<std::collections::HashMap<i32, thread::ThreadId>>,
    }
    impl Tracer<f32> for CheapTop {
        fn pixel(&self, x: i32, z: i32) -> Color<f32> {
            Coords.pixel(x, z)
        }
        fn row_into(&self, z: i32, row: &mut [Color<f32>]) {
            lock(&self.by).insert(z, thread::current().id());
            if self.height - z as usize >= self.cheap {
                let until = std::time::Instant::now() + self.cost;
                while std::time::Instant::now() < until {
                    hint::spin_loop();
                }
            }
            Coords.row_into(z, row);
        }
    }

    /// A picture whose top rows are cheap and the rest expensive (50 us
    /// a row, about 22 ms) gets its workers after the first block and the
    /// probe of the middle one, not once the driver has traced the cheap
    /// top alone: while the driver pauses after its first row, workers
    /// trace the blocks after it. The rows come out as traced on the
    /// spot, the probe block's too.
    #[test]
    fn an_expensive_middle_starts_the_workers_at_once() {
        let (w, h) = (640, 480);
        let source = CheapTop {
            cheap: 40,
            height: h,
            cost: std::time::Duration::from_micros(50),
            by: Mutex::default(),
        };
        let driver = thread::current().id();
        pipelined(&source, w, h, 2, |rows| {
            let mut out = vec![Color::default(); w];
            for z in (1..=h as i32).rev() {
                rows.row(z, &mut out);
                assert_eq!(out, expected(w, z), "{z}");
                if z == h as i32 {
                    thread::sleep(std::time::Duration::from_millis(200));
                }
            }
        });
        let by = lock(&source.by);
        assert_eq!(by.len(), h);
        // Blocks 1 to 8 (two rows each), which the driver traced alone
        // before it could judge the picture.
        let top: Vec<i32> = (h as i32 - 17..h as i32 - 1)
            .filter(|z| by[z] != driver)
            .collect();
        assert!(!top.is_empty(), "the driver traced rows 463..=478 alone");
    }

    #[test]
    fn early_end_stops_the_workers() {
        for stop_at in [480, 300, 1] {
            let got = pipelined(&Coords, 64, 480, 4, |rows| {
                let mut out = vec![Color::default(); 64];
                for z in (stop_at..=480).rev() {
                    rows.row(z, &mut out);
                }
                out
            });
            assert_eq!(got, expected(64, stop_at));
        }
    }

    /// A source of colours the palette and TGA bytes find hard: negative,
    /// above 255 and far above, NaN, infinite, values near the cell
    /// boundaries, runs of equal pixels.
    struct Odd;
    impl Tracer<f32> for Odd {
        fn pixel(&self, x: i32, z: i32) -> Color<f32> {
            let h = (x as u32).wrapping_mul(0x9e37_79b9) ^ (z as u32).wrapping_mul(0x85eb_ca6b);
            let h = h ^ (h >> 15);
            let channel = |k: u32| match (h >> k) % 16 {
                0 => f32::NAN,
                1 => -3.5,
                2 => 1e12,
                3 => -1e12,
                4 => f32::INFINITY,
                5 => 300.0 + (x % 7) as f32,
                6 => -600.0,
                7 => 1600.0,
                _ => ((h >> (k + 4)) % 256) as f32 + 0.5,
            };
            if x % 5 < 2 {
                // Runs of one colour.
                Color::new(40.0 + (z % 3) as f32, 80.0, 120.25)
            } else {
                Color::new(channel(0), channel(7), channel(14))
            }
        }
    }

    /// The TGA rows of a run.
    struct Collect(Vec<u8>);
    impl crate::ray::raytrace::TgaRows for Collect {
        fn write_row(&mut self, row: &[u8]) -> std::io::Result<()> {
            self.0.extend_from_slice(row);
            Ok(())
        }
    }

    /// The screen, the DAC and the TGA bytes of a run over `rows`.
    fn run_over(
        settings: &crate::scene::RenderSettings,
        rows: &mut dyn RowSource<f32>,
    ) -> (Vec<u8>, Vec<[u8; 3]>, Vec<u8>, u32) {
        use crate::ray::raytrace::{ray_trace, Ending};
        let mut svga = crate::ray::RaySvga::new(crate::vesa::CardConfig::default());
        let mut tga = Collect(Vec::new());
        let mut rows = crate::ray::raytrace::KeepTrueColor {
            inner: rows,
            rgb: None,
        };
        let summary = ray_trace(settings, &mut rows, &mut svga, &mut tga, Ending::File).unwrap();
        let capture = svga.take_capture().unwrap();
        (
            capture.vram,
            capture.dac.to_vec(),
            tga.0,
            summary.colors_used,
        )
    }

    /// A picture of one colour, and whether its source says so; counts
    /// the rows it traces.
    struct OneColour {
        color: Color<f32>,
        says_so: bool,
        traced: AtomicUsize,
    }
    impl OneColour {
        fn new(color: Color<f32>, says_so: bool) -> Self {
            OneColour {
                color,
                says_so,
                traced: AtomicUsize::new(0),
            }
        }
    }
    impl Tracer<f32> for OneColour {
        fn pixel(&self, _x: i32, _z: i32) -> Color<f32> {
            self.color
        }
        fn row_into(&self, _z: i32, row: &mut [Color<f32>]) {
            self.traced.fetch_add(1, Ordering::SeqCst);
            row.fill(self.color);
        }
        fn uniform(&self) -> Option<Color<f32>> {
            self.says_so.then_some(self.color)
        }
    }

    /// A source that knows its picture is one colour is not traced at all
    /// (no row, no thread), and the run gives the bytes of the same
    /// picture traced row by row: colour and grey mode, palettes, spreads
    /// (negative too), colours the bytes and cells find hard.
    #[test]
    fn a_uniform_picture_is_not_traced_and_gives_the_same_bytes() {
        let colours = [
            Color::new(40.0, 40.0, 40.0),
            Color::new(0.0, 0.0, 0.0),
            Color::new(255.9, 0.5, 128.0),
            Color::new(f32::NAN, 300.0, -5.0),
            Color::new(1e12, -1e12, f32::INFINITY),
        ];
        for colour in colours {
            for settings in palette_cases() {
                let (bw, a, spread) = (settings.bw, settings.palette_size, settings.spread);
                let (width, height) = settings.resolution();
                let (width, height) = (width as usize, height as usize);
                let want = run_over(&settings, &mut OnTheSpot(&OneColour::new(colour, false)));
                for threads in [1, 2] {
                    let source = OneColour::new(colour, true);
                    let prepare = Prepare::for_settings(&settings);
                    let got =
                        pipelined_preparing(&source, width, height, threads, prepare, |rows| {
                            run_over(&settings, rows)
                        });
                    let what =
                        format!("{colour:?} bw {bw} A {a} spread {spread} threads {threads}");
                    assert!(got == want, "{what}");
                    assert_eq!(source.traced.load(Ordering::SeqCst), 0, "{what}");
                }
            }
        }
    }

    /// Without `#define Diffuse` the fast tracer knows its picture: the
    /// ambient, in every kernel; with it, it does not.
    #[test]
    fn without_diffuse_the_fast_tracer_is_uniform() {
        use crate::paths::fast::{FastTracer, Listing};
        use crate::paths::robust::Robust;
        use crate::ray::trace::Features;
        let mut world: crate::ray::trace::World<f32> = crate::scene::Scene::figure1().world();
        assert_eq!(FastTracer::<f32, Listing>::new(&world).uniform(), None);
        world.features = Features::all() - Features::DIFFUSE;
        let ambient = world.ambient;
        let listing = FastTracer::<f32, Listing>::new(&world);
        let robust = FastTracer::<f32, Robust>::new(&world);
        assert_eq!(listing.uniform(), Some(ambient));
        assert_eq!(robust.uniform(), Some(ambient));
        for (x, z) in [(0, 1), (320, 240), (639, 480), (17, 100)] {
            assert_eq!(listing.pixel(x, z), ambient);
            assert_eq!(robust.pixel(x, z), ambient);
        }
    }

    /// Render settings for the byte tests: colour and grey mode, palette
    /// sizes `A` and visibilities `A0`, spreads (negative too) and
    /// searches.
    fn palette_cases() -> impl Iterator<Item = crate::scene::RenderSettings> {
        [
            (false, 63, 10, 0, 1),
            (false, 1, 0, 2, 3),
            (false, 255, 255, 0, 0),
            (false, 7, 3, -1, 2),
            (false, 31, 0, 5, 9),
            (true, 63, 10, 0, 1),
        ]
        .into_iter()
        .map(|(bw, a, a0, spread, search)| crate::scene::RenderSettings {
            bw,
            palette_size: a,
            visibility: a0,
            spread,
            search,
            ..crate::scene::RenderSettings::default()
        })
    }

    /// Rows whose TGA bytes and palette cells the workers made give the
    /// bytes the driver makes from the colours: colour and grey mode,
    /// palette sizes and visibilities, spreads (negative too) and
    /// searches, thread counts; bytes made for another palette are not
    /// used.
    #[test]
    fn prepared_rows_give_the_drivers_bytes() {
        use crate::ray::palette::CellIndexer;
        for settings in palette_cases() {
            let (bw, a, a0, spread) = (
                settings.bw,
                settings.palette_size,
                settings.visibility,
                settings.spread,
            );
            let (width, height) = settings.resolution();
            let (width, height) = (width as usize, height as usize);
            let want = run_over(&settings, &mut OnTheSpot(&Odd));
            for threads in [1, 2, 3] {
                let prepare = Prepare::for_settings(&settings);
                let got = pipelined_preparing(&Odd, width, height, threads, prepare, |rows| {
                    run_over(&settings, rows)
                });
                assert!(
                    got == want,
                    "bw {bw} A {a} A0 {a0} spread {spread} threads {threads}"
                );
            }
            // Another palette's cells, and grey bytes in colour mode (or the
            // other way round), are not taken.
            for prepare in [
                Prepare::Color(CellIndexer::new(a % 200 + 2, 0)),
                if bw {
                    Prepare::Color(CellIndexer::new(a, a0))
                } else {
                    Prepare::Grey
                },
            ] {
                let got = pipelined_preparing(&Odd, width, height, 2, prepare, |rows| {
                    run_over(&settings, rows)
                });
                assert!(got == want, "bw {bw} A {a}: another preparation");
            }
        }
    }
}
