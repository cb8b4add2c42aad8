//! The wasm heap's growth: a big mesh's working memory taken from the host in one step. The
//! allocator grows the wasm memory by each request that does not fit, a few megabytes at a
//! time, and V8 ran a full garbage collection on nearly every grow: 137 of them, 0.4–0.5 s,
//! in the first embed of a million-vertex mesh, and none once the memory was there.

/// Working memory per welded vertex taken ahead, below what any operation uses: an embed of Spot
/// × 361 peaked at about 670 bytes per vertex, and an informed read holds two meshes.
#[cfg(target_arch = "wasm32")]
const BYTES_PER_VERTEX: usize = 512;

/// On wasm32, has the allocator take the working memory of a mesh of `vertices` in one grow of
/// the wasm memory and keep it free for what follows (the allocator never returns memory to the
/// host). Elsewhere, or when the host refuses, nothing happens: it is only a head start.
pub fn reserve_for(vertices: usize) {
    #[cfg(target_arch = "wasm32")]
    {
        let mut block: Vec<u8> = Vec::new();
        if block.try_reserve_exact(vertices.saturating_mul(BYTES_PER_VERTEX)).is_ok() {
            // An allocation nothing reads may be optimised away, and with it the grow.
            std::hint::black_box(block.as_ptr());
        }
    }
    #[cfg(not(target_arch = "wasm32"))]
    let _ = vertices;
}
