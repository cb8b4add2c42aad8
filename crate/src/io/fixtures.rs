//! The fixture meshes of `tests/fixtures/meshes`, read and welded, for the unit tests of every
//! stage (compiled into tests only).

use crate::mesh::WeldedMesh;

/// The welded mesh of `tests/fixtures/meshes/<name>`.
pub(crate) fn fixture(name: &str) -> WeldedMesh {
    let path = format!("{}/../tests/fixtures/meshes/{name}", env!("CARGO_MANIFEST_DIR"));
    let doc = super::read(name, &std::fs::read(path).unwrap()).unwrap();
    WeldedMesh::weld(doc.mesh()).unwrap()
}
