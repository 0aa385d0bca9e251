//! The benchmark workloads as WebAssembly functions. Each runs its workload once and returns a
//! small result so that nothing is optimised away; `time.mjs` times the calls from node.

use pendulum::data::Measurement;
use wasm_bindgen::prelude::*;

#[path = "../../common/workloads.rs"]
mod workloads;

/// Still air, 10 s, output every 1 ms: returns φ at the end, rad.
#[wasm_bindgen]
pub fn simulate_still_air() -> f64 {
    *workloads::still_air().phi_rad.last().unwrap()
}

/// The first period of the still-air run, s.
#[wasm_bindgen]
pub fn still_air_first_period() -> f64 {
    workloads::still_air().first_period_s().unwrap_or(f64::NAN)
}

/// Fig. 8 flow with spring and generator, 60 s, output every 10 ms: returns the harvested energy, J.
#[wasm_bindgen]
pub fn simulate_flow_generator() -> f64 {
    *workloads::flow_generator().energy_j.last().unwrap()
}

/// The synthetic 10-cycle, 60 Hz record (built once, inside wasm, by the same code as native).
#[wasm_bindgen]
pub struct Record(Measurement);

#[wasm_bindgen]
impl Record {
    #[wasm_bindgen(constructor)]
    pub fn new() -> Record {
        Record(workloads::record())
    }

    /// Samples in the record.
    pub fn len(&self) -> usize {
        self.0.t_s.len()
    }

    /// `fit::compare` on the record: returns the best-fit C.
    pub fn compare(&self) -> f64 {
        workloads::compare_record(&self.0).best_c
    }

    /// `diagnose::diagnose` on the record: returns the verdict's effect.
    pub fn diagnose(&self) -> String {
        workloads::diagnose_record(&self.0).verdict.effect
    }
}

impl Default for Record {
    fn default() -> Self {
        Self::new()
    }
}
