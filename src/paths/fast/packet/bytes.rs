//! A packet's TGA bytes and palette cells, made from its lanes: what
//! [`crate::ray::raytrace::prepare_row`] makes from the colours, without
//! gathering the channels out of the colours first.

use super::{Color, L, LANES};
use crate::ray::palette::CellIndexer;

/// Where the colours and bytes of a packet (or of a run of packets) go:
/// `colors.len()` pixels (at most [`LANES`] for a packet),
/// `3 * colors.len()` TGA bytes and as many cells.
pub struct PacketBytes<'a> {
    /// Where each colour's cell is in the palette table.
    pub indexer: &'a CellIndexer,
    /// The colours.
    pub colors: &'a mut [Color<f32>],
    /// B,G,R per pixel: `min(255,(int)I.B)`, ...
    pub tga: &'a mut [u8],
    /// The offset of each pixel's cell in the palette table.
    pub cells: &'a mut [u32],
}

/// `(int)x` of each lane as the C conversion (`cvttss2si`): NaN and
/// values outside the `int` range give `INT_MIN` (`cvttps2dq` gives the
/// same, four lanes at a time).
#[inline(always)]
pub(super) fn to_c_int_lanes(l: &L) -> [i32; LANES] {
    let mut k = [0i32; LANES];
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_cvttps_epi32, _mm_loadu_ps, _mm_storeu_si128};
        for (src, dst) in l.chunks_exact(4).zip(k.chunks_exact_mut(4)) {
            // SAFETY: SSE2 is part of x86_64; both chunks hold four
            // values, unaligned loads and stores.
            unsafe {
                let v = _mm_cvttps_epi32(_mm_loadu_ps(src.as_ptr()));
                _mm_storeu_si128(dst.as_mut_ptr().cast(), v);
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for (src, dst) in l.iter().zip(k.iter_mut()) {
        *dst = crate::ray::real::Real::to_c_int(*src);
    }
    k
}

/// The colours, TGA bytes and cells of a packet whose channels are
/// `lanes` (R, G, B).
#[inline(always)]
pub(super) fn prepare_lanes(lanes: &[L; 3], out: PacketBytes<'_>) {
    let k = [
        to_c_int_lanes(&lanes[0]),
        to_c_int_lanes(&lanes[1]),
        to_c_int_lanes(&lanes[2]),
    ];
    let at = out.indexer.offsets(&k);
    let byte = |c: usize| -> [u8; LANES] {
        let mut b = [0u8; LANES];
        for (b, &x) in b.iter_mut().zip(&k[c]) {
            *b = x.min(255) as u8;
        }
        b
    };
    let (r, g, b) = (byte(0), byte(1), byte(2));
    // A whole packet (all but a row's last, short one): fixed lengths,
    // so that the stores need no count, no overlap test and no `memcpy`.
    if let (Ok(colors), Ok(tga), Ok(cells)) = (
        <&mut [Color<f32>; LANES]>::try_from(&mut *out.colors),
        <&mut [u8; 3 * LANES]>::try_from(&mut *out.tga),
        <&mut [u32; LANES]>::try_from(&mut *out.cells),
    ) {
        let (tga, _) = tga.as_chunks_mut::<3>();
        // The cells in the same loop: alone, their copy became a call of
        // `memcpy`, which costs more than the copy (the call's setup, and
        // the vector registers saved and restored around it).
        for i in 0..LANES {
            colors[i] = Color::new(lanes[0][i], lanes[1][i], lanes[2][i]);
            tga[i] = [b[i], g[i], r[i]];
            cells[i] = at[i];
        }
        return;
    }
    let n = out.colors.len().min(LANES);
    let (tga, _) = out.tga.as_chunks_mut::<3>();
    for i in 0..n {
        out.colors[i] = Color::new(lanes[0][i], lanes[1][i], lanes[2][i]);
        tga[i] = [b[i], g[i], r[i]];
    }
    out.cells[..n].copy_from_slice(&at[..n]);
}
