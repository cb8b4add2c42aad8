//! The one error type of the core: every failure a caller can meet, one documented variant each.
//! Messages are written for the person who dropped the file; callers prefix the file name.

use std::fmt;

/// Everything that can go wrong in meshmark's core.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshmarkError {
    /// The file's format could not be told from its name or its first bytes.
    UnknownFormat {
        /// What was seen (extension or magic) that did not match a known format.
        hint: String,
    },
    /// The bytes do not follow the format they claim (bad token, truncated data, bad header).
    Parse {
        /// Format name, e.g. "OBJ".
        format: &'static str,
        /// Where and what, e.g. "line 12: expected 3 coordinates".
        detail: String,
    },
    /// A header declares more elements than the file's size can possibly hold.
    CountTooLarge {
        /// Format name.
        format: &'static str,
        /// What was counted, e.g. "vertices".
        what: &'static str,
        /// The count the header declares.
        declared: u64,
        /// The most that fit in the bytes that are there.
        possible: u64,
    },
    /// A face refers to a vertex that does not exist.
    IndexOutOfRange {
        /// Face number (0-based, in file order).
        face: usize,
        /// The index as written (1-based for OBJ, 0-based elsewhere).
        index: i64,
        /// How many vertices the file has.
        vertices: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    NonFinite {
        /// Vertex number (0-based).
        vertex: usize,
    },
    /// The mesh has no usable (non-degenerate) triangle.
    NoFaces,
    /// The mesh is too small to carry the payload with this scheme and strength.
    TooSmall {
        /// How many carriers the mesh offers.
        capacity: usize,
        /// How many it needs.
        needed: usize,
        /// Referenced vertices after welding.
        vertices: usize,
        /// Payload bits that got at least one carrier.
        covered_bits: usize,
    },
    /// A file the main file refers to (a glTF's external `.bin` buffer) was not given.
    MissingFile {
        /// The file name as the main file refers to it (URI decoded).
        name: String,
    },
    /// The geometry is compressed with an extension the core does not decode (the JS library
    /// decodes it before calling the core).
    Compressed {
        /// The extension, e.g. `KHR_draco_mesh_compression`.
        extension: String,
    },
    /// The mesh is larger than this build can process.
    TooLarge {
        /// Vertices in the file.
        vertices: usize,
        /// Largest supported count.
        limit: usize,
    },
    /// A caller-supplied parameter is invalid (message, key, strength, scheme name, array shape).
    InvalidArgument(String),
    /// The original and the suspect cannot be matched (informed extraction).
    Mismatch(String),
    /// A numerical routine failed to converge.
    Numerical(String),
}

/// [`WASM_RAW_VERTEX_LIMIT`](crate::pipeline::WASM_RAW_VERTEX_LIMIT) as the messages write it.
const RAW_VERTEX_TEXT: &str = "15,000,000";
pub(crate) const RAW_VERTEX_LIMIT: usize = 15_000_000;

impl fmt::Display for MeshmarkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use MeshmarkError::*;
        match self {
            UnknownFormat { hint } => write!(
                f,
                "unknown mesh format ({hint}); meshmark reads OBJ, PLY, OFF, STL, glTF, GLB and 3MF (and, in the JavaScript fronts, FBX, USD, COLLADA, 3DS and AMF)"
            ),
            Parse { format, detail } => write!(f, "not a valid {format} file: {detail}"),
            CountTooLarge { format, what, declared, possible } => write!(
                f,
                "not a valid {format} file: header declares {declared} {what} but the file can hold at most {possible}"
            ),
            IndexOutOfRange { face, index, vertices } => write!(
                f,
                "face {} refers to vertex {index}, but the mesh has {vertices} vertices",
                face + 1
            ),
            NonFinite { vertex } => {
                write!(f, "vertex {} has a coordinate that is NaN or infinite", vertex + 1)
            }
            NoFaces => write!(f, "the mesh has no usable triangles (no faces, or only degenerate ones)"),
            TooSmall { capacity, needed, vertices, covered_bits } => write!(
                f,
                "the mesh is too small to carry a {needed}-bit mark (it could carry {covered_bits} bit{}): its {vertices} vertices give {capacity} carrier{}; try a higher --strength or a denser mesh",
                if *covered_bits == 1 { "" } else { "s" },
                if *capacity == 1 { "" } else { "s" }
            ),
            MissingFile { name } => write!(
                f,
                "it refers to the file '{name}', which was not given (it belongs next to the .gltf file)"
            ),
            Compressed { extension } => write!(
                f,
                "the geometry is compressed with {extension}; the meshmark library and command line decode it first (the bare core does not)"
            ),
            TooLarge { vertices, limit } => {
                write!(
                    f,
                    "the mesh has {vertices} vertices, more than this scheme handles within WebAssembly's 4 GB of memory ({limit}); mark a simplified copy"
                )?;
                if *limit < RAW_VERTEX_LIMIT {
                    write!(f, ", or use the robust scheme (up to {RAW_VERTEX_TEXT})")?;
                }
                Ok(())
            }
            InvalidArgument(m) => write!(f, "{m}"),
            Mismatch(m) => write!(f, "suspect and original do not match: {m}"),
            Numerical(m) => write!(f, "numerical failure: {m}"),
        }
    }
}

impl std::error::Error for MeshmarkError {}

/// Short stable code for each variant, used by the JS layer's `MeshmarkError.code`.
impl MeshmarkError {
    /// A stable machine-readable code for this error.
    pub fn code(&self) -> &'static str {
        use MeshmarkError::*;
        match self {
            UnknownFormat { .. } => "UNKNOWN_FORMAT",
            Parse { .. } => "PARSE",
            CountTooLarge { .. } => "COUNT_TOO_LARGE",
            IndexOutOfRange { .. } => "INDEX_OUT_OF_RANGE",
            NonFinite { .. } => "NON_FINITE",
            NoFaces => "NO_FACES",
            TooSmall { .. } => "TOO_SMALL",
            MissingFile { .. } => "MISSING_FILE",
            Compressed { .. } => "COMPRESSED",
            TooLarge { .. } => "TOO_LARGE",
            InvalidArgument(_) => "INVALID_ARGUMENT",
            Mismatch(_) => "MISMATCH",
            Numerical(_) => "NUMERICAL",
        }
    }
}

/// Result alias for the core.
pub type Result<T> = std::result::Result<T, MeshmarkError>;
