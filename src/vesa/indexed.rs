//! The index/data port pair that the VGA's sequencer and graphics
//! controller share: a write to the index port selects a register, the
//! data port (the next port) then reads or writes it, each register
//! keeping only the bits it has.

/// `out port, value` to the pair at `index_port`, `index_port + 1`:
/// the index port takes `value & index_bits`, the data port writes the
/// selected register, masked by its entry in `masks`. An index past the
/// registers selects nothing; other ports are ignored.
pub(crate) fn write_port(
    index_port: u16,
    port: u16,
    index: &mut u8,
    regs: &mut [u8],
    masks: &[u8],
    index_bits: u8,
    value: u8,
) {
    if port == index_port {
        *index = value & index_bits;
    } else if port == index_port + 1 {
        if let (Some(r), Some(m)) = (regs.get_mut(*index as usize), masks.get(*index as usize)) {
            *r = value & m;
        }
    }
}

/// `in al, port` from the pair at `index_port`, `index_port + 1`: the
/// index, or the selected register (FFh when the index selects nothing,
/// and for other ports).
pub(crate) fn read_port(index_port: u16, port: u16, index: u8, regs: &[u8]) -> u8 {
    if port == index_port {
        index
    } else if port == index_port + 1 {
        regs.get(index as usize).copied().unwrap_or(0xFF)
    } else {
        0xFF
    }
}
