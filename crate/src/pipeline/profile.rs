//! Where the time of the default scheme goes: an embed, a blind read and an informed read of one
//! file through the pipeline's own entry points ([`Prepared`]), each phase timed where the
//! pipeline reports it (its progress callback), with a clock the caller supplies (`Instant`
//! natively, `performance.now` in wasm). Nothing here repeats a step of the pipeline.

use super::{EmbedOptions, ExtractOptions, Prepared};
use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;
use serde::Serialize;

/// One timed phase.
#[derive(Debug, Clone, Serialize)]
pub struct Phase {
    /// "embed", "blind" or "informed".
    pub operation: &'static str,
    /// What ran: "prepare" (read, weld, partition), or a phase the pipeline reports ("spectra",
    /// "mark", "write", "registration"), or "decode" (what follows the last report).
    pub phase: String,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Laps a clock whenever the phase the pipeline reports changes.
struct Timer<'a> {
    clock: &'a mut dyn FnMut() -> f64,
    /// When the last phase was closed.
    last: f64,
    /// When the pipeline last reported.
    reported: f64,
    current: Option<String>,
    phases: Vec<Phase>,
}

impl Timer<'_> {
    /// Closes the running phase (if any) as `phase` of `operation`.
    fn lap(&mut self, operation: &'static str, phase: &str) {
        let now = (self.clock)();
        self.phases.push(Phase { operation, phase: phase.to_string(), seconds: now - self.last });
        self.last = now;
        self.current = None;
    }

    /// A progress report: a new phase name closes the one before.
    fn report(&mut self, operation: &'static str, phase: &str) {
        self.reported = (self.clock)();
        match self.current.take() {
            Some(running) if running != phase => {
                self.lap(operation, &running);
                self.current = Some(phase.to_string());
            }
            Some(running) => self.current = Some(running),
            // The first report of an operation: the time since the last lap is its phase's.
            None => self.current = Some(phase.to_string()),
        }
    }

    /// Ends an operation: the running phase is closed at its last report, and what ran after
    /// that is `tail`.
    fn finish(&mut self, operation: &'static str, tail: &str) {
        if let Some(running) = self.current.take() {
            let seconds = (self.reported - self.last).max(0.0);
            self.phases.push(Phase { operation, phase: running, seconds });
            self.last = self.reported.max(self.last);
        }
        self.lap(operation, tail);
    }
}

/// Profiles embed, blind read and informed read (the marked copy against `bytes`) of the file
/// `name` with the default scheme and strength; `clock` returns seconds.
pub fn profile(name: &str, bytes: &[u8], clock: &mut dyn FnMut() -> f64) -> Result<Vec<Phase>> {
    let message = "hex:0123456789abcdef";
    let key = "meshmark profile";
    let start = clock();
    let mut t = Timer { clock, last: start, reported: start, current: None, phases: Vec::new() };

    let mut original = Prepared::from_file(name, bytes, &[], None)?;
    t.lap("embed", "prepare");
    let embed = EmbedOptions { key: key.into(), message: message.into(), ..Default::default() };
    let (files, _) = original.embed_files(&embed, name, &mut |p, _, _| t.report("embed", p))?;
    t.finish("embed", "report");
    let marked = &files[0].bytes;

    let read = ExtractOptions { key: key.into(), message: Some(message.into()), ..Default::default() };
    let mut suspect = Prepared::from_file(name, marked, &[], None)?;
    t.lap("blind", "prepare");
    let blind = suspect.extract_blind(&read, &mut |p, _, _| t.report("blind", p))?;
    t.finish("blind", "decode");

    let raw: RawMesh = suspect.raw()?.clone();
    t.lap("informed", "prepare");
    let informed = original.extract_against(&raw, &read, &mut |p, _, _| t.report("informed", p))?;
    t.finish("informed", "decode");

    // Only the informed read must find the mark: the blind one still times every step where it
    // misses, as on a flat subdivision, whose interior vertices look alike to the partition.
    if informed.bit_errors != Some(0) {
        return Err(MeshmarkError::Numerical(format!(
            "profile: the mark did not read back ({} blind, {} informed)",
            blind.payload, informed.payload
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
        assert!(names.contains(&"embed spectra".to_string()) && names.contains(&"informed registration".to_string()));
        assert!(phases.iter().all(|p| p.seconds >= 0.0));
    }
}
