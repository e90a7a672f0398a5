//! The driver's side of `pipelined`: rows asked for in raster order, traced ahead by the workers or on the spot, the first blocks alone.

use super::*;

/// The driver's side of [`pipelined`].
pub(super) struct DriverRows<'s, 'a, 'w, R, P> {
    pub(super) shared: &'s Shared<'a, R, P>,
    /// The row the driver asks for next, in raster order.
    pub(super) next_z: i32,
    /// The block being read and its rows (its slot locked).
    pub(super) current: Option<(usize, MutexGuard<'s, Block<R>>)>,
    /// While the workers have not been started: what the driver's own
    /// tracing has cost so far ([`SOLO_BUDGET`]).
    pub(super) solo: Option<Solo<'w>>,
}

/// The driver tracing alone, until the picture proves expensive.
pub(super) struct Solo<'w> {
    /// Starts the workers.
    pub(super) start_workers: &'w dyn Fn(),
    /// Time spent tracing the blocks traced so far.
    pub(super) traced: Duration,
    /// A moving average of the time per block, over the last few.
    pub(super) recent: Duration,
    /// The probe block ([`DriverRows::probe`]) and the time it took.
    pub(super) probe: Option<(usize, Duration)>,
}

impl<'s, R: Real, P: Tracer<R>> DriverRows<'s, '_, '_, R, P> {
    /// Block `b`, traced (by a worker or here); `None` if a worker
    /// panicked.
    pub(super) fn acquire(&mut self, b: usize) -> Option<MutexGuard<'s, Block<R>>> {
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
    pub(super) fn probe(shared: &Shared<'_, R, P>, solo: &mut Solo<'_>) -> bool {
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
    pub(super) fn release(&mut self) {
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
    pub(super) fn locate(&mut self, z: i32, out: &mut [Color<R>]) -> Option<usize> {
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
