//! What a caller asks of the pipeline: the options of an embed and of an extraction, and the
//! progress callback long operations report through.

/// What to embed and how.
#[derive(Debug, Clone, Default)]
pub struct EmbedOptions {
    /// Secret passphrase.
    pub key: String,
    /// Message: `hex:` + 16 hex digits, or up to 8 UTF-8 bytes of text.
    pub message: String,
    /// Scheme strength; `None` picks the scheme's default.
    pub strength: Option<f64>,
    /// Scheme name; `None` picks the default scheme.
    pub scheme: Option<String>,
}
/// How to extract.
#[derive(Debug, Clone, Default)]
pub struct ExtractOptions {
    /// Secret passphrase.
    pub key: String,
    /// The original, unmarked file (name, bytes) for informed extraction.
    pub original: Option<(String, Vec<u8>)>,
    /// The message expected, to count bit errors.
    pub message: Option<String>,
    /// Scheme name; `None` picks the default scheme.
    pub scheme: Option<String>,
}
/// Progress of a long operation: `(phase, done, total)`, e.g. `("spectra", 12, 70)`.
pub type Progress<'a> = &'a mut dyn FnMut(&str, usize, usize);
