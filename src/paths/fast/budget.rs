//! [`MemoryBudget`]: the bytes the fast path's candidate lists may take,
//! so that no scene makes it use more than `O(objects + pixels)` memory.
//!
//! The lists of the light and mirror pencils ([`super::pencil::Pencil`])
//! and of the pixel blocks ([`super::tiles::Tiles`]) grow with the number
//! of cells each sphere covers, which a scene can make as large as
//! spheres × cells × lights. Each kind of list gets a budget in bytes;
//! what does not fit is not listed and goes the slower way with the same
//! result: a pencil that does not fit is not built (its rays go through
//! the BVH), and objects that do not fit in the blocks' lists are tested
//! by every primary ray. The BVH itself takes `O(objects)`.

/// The fixed part of each budget: 16 MiB.
pub const BASE_BYTES: usize = 16 << 20;
/// Bytes of the pencils' budget per object and per light.
pub const PENCIL_BYTES_PER_OBJECT: usize = 1024;
/// Bytes of the pixel blocks' budget per object and per pixel.
pub const TILE_BYTES_PER_OBJECT_OR_PIXEL: usize = 16;

/// How many bytes each kind of candidate list may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryBudget {
    /// For all the light pencils together, and as much again for all the
    /// mirror pencils.
    pub pencils: usize,
    /// For the pixel blocks' lists.
    pub tiles: usize,
}

impl MemoryBudget {
    /// The budget for a scene of `objects` objects and `lights` lights
    /// traced at `pixels` pixels: [`BASE_BYTES`] plus
    /// [`PENCIL_BYTES_PER_OBJECT`] per object and light for the pencils
    /// (of each kind), [`BASE_BYTES`] plus
    /// [`TILE_BYTES_PER_OBJECT_OR_PIXEL`] per object and pixel for the
    /// blocks.
    pub fn for_scene(objects: usize, lights: usize, pixels: usize) -> MemoryBudget {
        let per = |n: usize, bytes: usize| n.saturating_mul(bytes);
        MemoryBudget {
            pencils: BASE_BYTES
                .saturating_add(per(objects.saturating_add(lights), PENCIL_BYTES_PER_OBJECT)),
            tiles: BASE_BYTES.saturating_add(per(
                objects.saturating_add(pixels),
                TILE_BYTES_PER_OBJECT_OR_PIXEL,
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_grow_with_the_scene_and_saturate() {
        let b = MemoryBudget::for_scene(1000, 1, 640 * 480);
        assert_eq!(b.pencils, (16 << 20) + 1001 * 1024);
        assert_eq!(b.tiles, (16 << 20) + (1000 + 307_200) * 16);
        let huge = MemoryBudget::for_scene(usize::MAX, 1, usize::MAX);
        assert_eq!((huge.pencils, huge.tiles), (usize::MAX, usize::MAX));
    }
}
