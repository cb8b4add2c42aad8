//! Where the time of the default scheme goes: an embed, a blind read and an informed read of one
//! file, timed phase by phase (read, weld, partition, spectra, mark, distortion, write,
//! registration, resampling, decoding) with a clock the caller supplies (`Instant` natively,
//! `performance.now` in wasm). The phases are the pipeline's own steps, called in its order.

use crate::error::Result;
use crate::io;
use crate::mesh::metrics;
use crate::mesh::{RawMesh, WeldedMesh};
use crate::schemes::key::Key;
use crate::schemes::payload;
use crate::schemes::robust::{self, blind};
use crate::spectral::{Model, ModelPlan, DEFAULT_PATCH_SIZE};
use crate::verify::register::{Reference, RegisterOptions};
use crate::verify::resample;
use serde::Serialize;

/// One timed phase.
#[derive(Debug, Clone, Serialize)]
pub struct Phase {
    /// "embed", "blind" or "informed".
    pub operation: &'static str,
    /// What ran, e.g. "spectra".
    pub phase: &'static str,
    /// Wall-clock seconds.
    pub seconds: f64,
}

struct Timer<'a> {
    clock: &'a mut dyn FnMut() -> f64,
    last: f64,
    phases: Vec<Phase>,
}

impl Timer<'_> {
    fn lap(&mut self, operation: &'static str, phase: &'static str) {
        let now = (self.clock)();
        self.phases.push(Phase { operation, phase, seconds: now - self.last });
        self.last = now;
    }
}

/// The model of `mesh` built in timed steps: partition (with adjacency), then spectra.
fn timed_model(mesh: WeldedMesh, timer: &mut Timer, operation: &'static str) -> Result<Model> {
    let plan = ModelPlan::new(mesh, DEFAULT_PATCH_SIZE, Some(robust::harmonics_needed));
    timer.lap(operation, "partition");
    let model = plan.finish(&mut |_, _| {})?;
    timer.lap(operation, "spectra");
    Ok(model)
}

/// Profiles embed, blind read and informed read (the marked copy against `bytes`) of the file
/// `name` with the default scheme and strength; `clock` returns seconds.
pub fn profile(name: &str, bytes: &[u8], clock: &mut dyn FnMut() -> f64) -> Result<Vec<Phase>> {
    let key = Key::from_passphrase("meshmark profile");
    let message = 0x0123_4567_89ab_cdef_u64;
    let start = clock();
    let mut t = Timer { clock, last: start, phases: Vec::new() };

    let doc = io::read(name, bytes)?;
    t.lap("embed", "read");
    let welded = WeldedMesh::weld(doc.mesh())?;
    t.lap("embed", "weld");
    // As the pipeline does once a mesh is admitted.
    crate::pipeline::heap::reserve_for(welded.vertex_count());
    let original = timed_model(welded, &mut t, "embed")?;
    let marked = robust::embed(&original, &key, message, robust::DEFAULT_STRENGTH)?;
    t.lap("embed", "mark");
    let mesh = &original.mesh;
    let _ = metrics::distortion(
        &mesh.positions,
        &marked.positions,
        &mesh.triangles,
        &original.adjacency,
        mesh.bbox_diagonal(),
    );
    t.lap("embed", "distortion");
    let out = mesh.unweld(&doc.mesh().positions, &marked.positions);
    let file = doc.write(&out)?;
    t.lap("embed", "write");

    let suspect_doc = io::read(name, &file)?;
    t.lap("blind", "read");
    let suspect = WeldedMesh::weld(suspect_doc.mesh())?;
    t.lap("blind", "weld");
    let suspect_model = timed_model(suspect.clone(), &mut t, "blind")?;
    let (read, _, _) = blind::read(&suspect_model, &key, &suspect_model.mesh.positions);
    t.lap("blind", "decode");

    let reference = Reference::new(&original.mesh.positions, &original.mesh.triangles)?;
    let raw = RawMesh { positions: suspect.positions.clone(), triangles: suspect.triangles.clone() };
    let reg = reference.register_mesh(&raw, &RegisterOptions::default())?;
    t.lap("informed", "registration");
    let moved: Vec<[f64; 3]> = raw.positions.iter().map(|&p| reg.transform.apply(p)).collect();
    let normals = original.mesh.vertex_normals();
    let resampled = resample::resample(
        &original.mesh.positions,
        &original.mesh.triangles,
        &normals,
        &moved,
        &raw.triangles,
        &resample::ResampleOptions::default(),
    )?;
    t.lap("informed", "resampling");
    let soft = robust::read_informed(&original, &key, &resampled.positions, &resampled.found);
    t.lap("informed", "decode");

    // Only the informed read must find the mark: the blind one still times every step where it
    // misses, as on a flat subdivision, whose interior vertices look alike to the partition.
    if soft.payload() != message {
        return Err(crate::error::MeshmarkError::Numerical(format!(
            "profile: the mark did not read back ({} blind, {} informed)",
            payload::payload_hex(read.payload),
            payload::payload_hex(soft.payload())
        )));
    }
    Ok(t.phases)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_phase_is_timed_and_the_mark_reads_back() {
        let path = format!("{}/../tests/fixtures/meshes/cow.obj", env!("CARGO_MANIFEST_DIR"));
        let started = std::time::Instant::now();
        let mut clock = || started.elapsed().as_secs_f64();
        let phases = profile("cow.obj", &std::fs::read(path).unwrap(), &mut clock).unwrap();
        let names: Vec<String> = phases.iter().map(|p| format!("{} {}", p.operation, p.phase)).collect();
        assert!(names.contains(&"embed spectra".to_string()) && names.contains(&"informed resampling".to_string()));
        assert!(phases.iter().all(|p| p.seconds >= 0.0));
    }
}
