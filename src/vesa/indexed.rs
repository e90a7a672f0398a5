//! The index/data port pair that the VGA's sequencer and graphics
//! controller share: a write to the index port selects a register, the
//! data port then reads or writes it, each register keeping only the bits
//! it has.

/// `out` to an index/data pair: `is_index` for the index port (its value
/// masked by `index_bits`), else the selected register, masked by its
/// entry in `masks`. An index past the registers selects nothing.
pub(crate) fn write(
    index: &mut u8,
    regs: &mut [u8],
    masks: &[u8],
    index_bits: u8,
    is_index: bool,
    value: u8,
) {
    if is_index {
        *index = value & index_bits;
    } else if let (Some(r), Some(m)) = (regs.get_mut(*index as usize), masks.get(*index as usize)) {
        *r = value & m;
    }
}

/// `in` from an index/data pair: the index, or the selected register (FFh
/// when the index selects nothing).
pub(crate) fn read(index: u8, regs: &[u8], is_index: bool) -> u8 {
    if is_index {
        index
    } else {
        regs.get(index as usize).copied().unwrap_or(0xFF)
    }
}
