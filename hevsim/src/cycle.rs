//! A drive cycle (`hev_cycle`) as the master's stimulus: cycle speed and grade for the
//! plant, speed limit for the controller, linearly interpolated at every communication
//! point (`Cycle::sample_from`: the segment of the previous call is kept, so a step costs
//! one comparison instead of a binary search; the same values bit for bit).

use std::path::Path;

use hev_cycle::Cycle;

use crate::cosim::{Drive, Stimulus};

/// A cycle as stimulus.
pub struct CycleStimulus {
    cycle: Cycle,
    /// The cycle segment of the last sample (the search starts there).
    segment: usize,
}

impl CycleStimulus {
    /// Loads a cycle file (errors name the file and line).
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let cycle = Cycle::from_csv_file(path).map_err(|e| e.to_string())?;
        Ok(Self::new(cycle))
    }

    pub fn new(cycle: Cycle) -> Self {
        CycleStimulus { cycle, segment: 0 }
    }

    pub fn name(&self) -> &str {
        self.cycle.name()
    }

    pub fn cycle(&self) -> &Cycle {
        &self.cycle
    }
}

impl Stimulus for CycleStimulus {
    fn at(&mut self, t: f64) -> Drive {
        let s = self.cycle.sample_from(&mut self.segment, t);
        Drive { v_cycle: s.speed, grade: s.grade, v_limit: s.speed_limit, pedals: None }
    }

    fn duration(&self) -> f64 {
        self.cycle.duration()
    }
}
