//! [`ParallelRows`]: a [`RowSource`] that traces blocks of rows on all
//! cores and hands them to the `RayTrace` driver in raster order.

use rayon::prelude::*;

use crate::raytrace::RowSource;
use crate::real::Real;
use crate::trace::Color;

/// Something that gives the true colour of pixel `(X, Z)` and may be
/// shared between threads.
pub trait PixelSource<R>: Sync {
    /// The colour of column `x` at world height `z`.
    fn pixel(&self, x: i32, z: i32) -> Color<R>;
    /// The colours of row `z`, one per column.
    fn row_into(&self, z: i32, row: &mut [Color<R>]) {
        for (x, c) in row.iter_mut().enumerate() {
            *c = self.pixel(x as i32, z);
        }
    }
}

impl<R: super::FastReal, K: super::Kernel<R>> PixelSource<R> for super::FastTracer<R, K> {
    #[inline]
    fn pixel(&self, x: i32, z: i32) -> Color<R> {
        super::FastTracer::pixel(self, x, z)
    }
    fn row_into(&self, z: i32, row: &mut [Color<R>]) {
        super::FastTracer::row_into(self, z, row)
    }
}

impl<R: Real> PixelSource<R> for crate::trace::World<R> {
    #[inline]
    fn pixel(&self, x: i32, z: i32) -> Color<R> {
        crate::trace::World::pixel(self, x, z)
    }
}

/// Traces `block` rows at a time in parallel (on `pool`, or on rayon's
/// global pool) and serves them one by one, top row first.
pub struct ParallelRows<'a, R, P> {
    source: &'a P,
    pool: Option<&'a rayon::ThreadPool>,
    width: usize,
    block: usize,
    buffer: Vec<Color<R>>,
    /// `Z` of the first row in `buffer`, and the number of rows it holds.
    first_z: i32,
    rows: usize,
}

impl<'a, R: Real, P: PixelSource<R>> ParallelRows<'a, R, P> {
    /// Rows of `width` pixels from `source`.
    pub fn new(source: &'a P, width: usize, pool: Option<&'a rayon::ThreadPool>) -> Self {
        // About 32k pixels per block: enough work per block to keep the
        // cores busy, little memory.
        let block = (32_768 / width.max(1)).clamp(4, 256);
        ParallelRows {
            source,
            pool,
            width,
            block,
            buffer: Vec::new(),
            first_z: 0,
            rows: 0,
        }
    }

    fn fill(&mut self, z: i32) {
        let rows = (z.max(0) as usize).min(self.block).max(1);
        let width = self.width;
        self.buffer.resize(rows * width, Color::default());
        let (source, buffer) = (self.source, &mut self.buffer);
        match self.pool {
            Some(pool) => pool.install(|| fill_rows(source, buffer, width, z)),
            None => fill_rows(source, buffer, width, z),
        }
        self.first_z = z;
        self.rows = rows;
    }
}

impl<R: Real, P: PixelSource<R>> RowSource<R> for ParallelRows<'_, R, P> {
    fn row(&mut self, z: i32, out: &mut [Color<R>]) {
        let k = self.first_z - z;
        if self.rows == 0 || k < 0 || k as usize >= self.rows || out.len() != self.width {
            if out.len() != self.width {
                self.width = out.len();
            }
            self.fill(z);
        }
        let k = (self.first_z - z) as usize;
        out.copy_from_slice(&self.buffer[k * self.width..(k + 1) * self.width]);
    }
}

/// Traces the rows `z, z-1, ...` into `buffer` (`width` pixels each) in
/// parallel.
fn fill_rows<R: Real, P: PixelSource<R>>(
    source: &P,
    buffer: &mut [Color<R>],
    width: usize,
    z: i32,
) {
    buffer
        .par_chunks_mut(width.max(1))
        .enumerate()
        .for_each(|(k, row)| {
            source.row_into(z - k as i32, row);
        });
}

/// Rows traced ahead on other threads while the driver consumes them: a
/// producer thread traces blocks of rows (in parallel, on `pool` or on
/// rayon's global pool) and sends them through a bounded channel; the
/// palette, screen and TGA work of the driver overlaps with the tracing.
///
/// `consume` gets the [`RowSource`]; rows must be asked for in the
/// driver's order (`Z` from `height` down to 1). A row that does not come
/// from the producer (a different order, or a producer that stopped) is
/// traced on the spot, so the result never depends on the pipeline.
pub fn pipelined<R, P, T>(
    source: &P,
    width: usize,
    height: usize,
    pool: Option<&rayon::ThreadPool>,
    consume: impl FnOnce(&mut dyn RowSource<R>) -> T,
) -> T
where
    R: Real,
    P: PixelSource<R>,
{
    let block = (8192 / width.max(1)).clamp(2, 64);
    std::thread::scope(|s| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<(i32, Vec<Color<R>>)>(3);
        s.spawn(move || {
            let mut z = height as i32;
            while z >= 1 {
                let rows = (z as usize).min(block);
                let mut buffer = vec![Color::default(); rows * width];
                match pool {
                    Some(pool) => pool.install(|| fill_rows(source, &mut buffer, width, z)),
                    None => fill_rows(source, &mut buffer, width, z),
                }
                if tx.send((z, buffer)).is_err() {
                    return;
                }
                z -= rows as i32;
            }
        });
        let mut rows = ChannelRows {
            source,
            rx,
            buffer: Vec::new(),
            first_z: 0,
            rows: 0,
            width,
        };
        consume(&mut rows)
    })
}

/// The consumer side of [`pipelined`].
struct ChannelRows<'a, R, P> {
    source: &'a P,
    rx: std::sync::mpsc::Receiver<(i32, Vec<Color<R>>)>,
    buffer: Vec<Color<R>>,
    first_z: i32,
    rows: usize,
    width: usize,
}

impl<R: Real, P: PixelSource<R>> RowSource<R> for ChannelRows<'_, R, P> {
    fn row(&mut self, z: i32, out: &mut [Color<R>]) {
        if out.len() == self.width {
            loop {
                let k = self.first_z - z;
                if self.rows > 0 && k >= 0 && (k as usize) < self.rows {
                    let k = k as usize;
                    out.copy_from_slice(&self.buffer[k * self.width..(k + 1) * self.width]);
                    return;
                }
                if self.rows > 0 && k < 0 {
                    // Asked for a row already passed: not the driver's order.
                    break;
                }
                match self.rx.recv() {
                    Ok((first_z, buffer)) => {
                        self.rows = buffer.len() / self.width.max(1);
                        self.first_z = first_z;
                        self.buffer = buffer;
                    }
                    Err(_) => break,
                }
            }
        }
        for (x, c) in out.iter_mut().enumerate() {
            *c = self.source.pixel(x as i32, z);
        }
    }
}
