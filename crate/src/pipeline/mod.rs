//! The pipeline: file-level operations shared by every front. A file is read and welded
//! ([`load`]), admitted for a scheme (size checked before any large allocation), decomposed,
//! marked or read, measured, and written back in its own format; [`Prepared`] keeps the
//! key-independent work for many operations on one mesh. The wasm bindings, the native benches
//! and the profile call only this.
//!
//! May use every stage below it: `io`, `verify`, `schemes`, `spectral`, `mesh`, `numeric`, `error`.

mod admit;
mod embed;
mod extract;
pub(crate) mod heap;
mod options;
mod places;
mod prepared;
pub mod profile;
mod report;
mod trace;

pub use admit::{load, DEFAULT_SCHEME, WASM_RAW_VERTEX_LIMIT, WASM_VERTEX_LIMITS};
pub use embed::{embed_file, embed_files, embed_mesh, marked_name};
pub use extract::{
    extract_mesh, extract_prepared, prepare_original, prepare_suspect, read_prepared, PreparedSuspect, DECISIVE_LOG10_P,
};
pub use options::{EmbedOptions, ExtractOptions, Progress};
pub use places::{best_of_parts, extract_file, extract_files, pieces_of, Places, COMPLETE_PIECE, PIECE_SHARE};
pub use prepared::Prepared;
pub use report::{CopyReport, EmbedReport, ExtractReport, QuantizationCheck, SoftReport, TransformReport};
pub use trace::{
    trace, trace_chosen, trace_readings, trace_soft, Recipient, RecipientResult, TraceReport, FALSE_ACCUSATION,
};
