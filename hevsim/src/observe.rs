//! What a run hands out as it goes, apart from the stepping: [`CoSimulation::observe`]
//! calls every [`Observer`] once at the start, at every results row (every output
//! interval) and after every communication step, and once at the end. Three observers:
//!
//! - [`CsvRecorder`]: the results rows as CSV (`results.csv`);
//! - [`SummaryAccumulator`]: the per-step statistics of the summary ([`Totals`]);
//! - [`TraceCollector`]: chosen columns kept in memory (figures), no text in between.
//!
//! A run without a recorder or collector reads no results rows at all.
//!
//! [`CoSimulation::observe`]: crate::cosim::CoSimulation::observe

use std::io::Write;

use hev_comfort::WeightedMetrics;

use crate::cosim::{speed_tolerance, PlanDeviation, Totals, SEAT_X_WEIGHTING, SEAT_Z_WEIGHTING};

/// One value of a results row, in its FMI type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RowValue {
    Real(f64),
    Integer(i32),
    /// An FMI Boolean as C int (1 / 0).
    Boolean(i32),
}

impl RowValue {
    /// The value as a number (a Boolean as 1 / 0).
    pub fn as_f64(self) -> f64 {
        match self {
            RowValue::Real(x) => x,
            RowValue::Integer(i) | RowValue::Boolean(i) => f64::from(i),
        }
    }
}

/// A results row: the time and, per column after `time`
/// ([`crate::cosim::CoSimulation::output_names`]), its value.
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    pub time: f64,
    pub values: &'a [RowValue],
}

/// The signals the master probes every step (named, read in the batched exchange).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Probes {
    /// Vehicle speed [m/s].
    pub v_veh: f64,
    /// Battery terminal power [W] (> 0: discharging).
    pub p_bat: f64,
    pub soc: f64,
    /// Fuel used [kg].
    pub fuel_mass: f64,
    /// Battery current [A].
    pub i_bat: f64,
    /// Seat accelerations, x and z [m/s²].
    pub a_seat_x: f64,
    pub a_seat_z: f64,
}

/// What an observer learns before the first step.
#[derive(Clone, Copy, Debug)]
pub struct RunStart<'a> {
    /// Names of the results columns after `time`.
    pub columns: &'a [String],
    /// Communication step [s].
    pub step: f64,
    /// The probes after initialisation.
    pub probes: Probes,
    /// The plant's `bat_energy_nominal` [J], if it has one.
    pub bat_energy_nominal: Option<f64>,
    /// Whether the HCU follows a PCS plan (strategy 2; [`StepSample::soc_planned`] given).
    pub pcs: bool,
    /// Whether the stimulus drives the pedals (a manoeuvre): no cycle to follow.
    pub open_loop: bool,
}

/// One communication step from `t` to `t + step`, as seen at its end.
#[derive(Clone, Copy, Debug)]
pub struct StepSample {
    /// Start of the step [s].
    pub t: f64,
    /// Communication step [s].
    pub step: f64,
    /// The cycle's speed at `t` (fed during the step) and at `t + step` [m/s].
    pub v_cycle: f64,
    pub v_cycle_next: f64,
    /// The probes at `t + step`.
    pub probes: Probes,
    /// The HCU's `ice_on` at `t + step` (`None`: the HCU has no such output).
    pub ice_on: Option<bool>,
    /// The HCU's `pcs_soc_plan` at `t + step` (strategy 2 only).
    pub soc_planned: Option<f64>,
}

/// Wall time of the run's parts [s] (with [`crate::cosim::Config::profile`]), and where
/// the controller stepped (always counted).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Profile {
    pub plant: f64,
    pub hcu: f64,
    /// The loop's time less the plant's steps and the controller's steps on the calling
    /// thread (with the controller on its own thread: what the loop waited for it).
    pub exchange: f64,
    /// Controller steps taken on its own thread, beside the plant's ([`crate::cosim::Threads`]).
    pub controller_beside: u64,
    /// Times the controller came back to the calling thread for a while because hand-overs
    /// were slow ([`crate::concurrent::Fallback`]).
    pub controller_pauses: u32,
}

/// What an observer learns after the last step (both FMUs terminated).
#[derive(Clone, Debug)]
pub struct RunEnd {
    /// Simulated time [s].
    pub duration: f64,
    pub steps: u64,
    /// The probes after the last step.
    pub probes: Probes,
    /// The plant's `distance` at the end [m].
    pub distance: f64,
    pub profile: Profile,
    /// The distinct warnings both FMUs logged, prefixed with the instance name.
    pub warnings: Vec<String>,
}

/// Something that watches a run.
pub trait Observer {
    /// Whether [`Observer::row`] is wanted (the results rows are read only if one is).
    fn wants_rows(&self) -> bool {
        false
    }
    /// Before the first row and step.
    fn start(&mut self, start: &RunStart) -> Result<(), String> {
        let _ = start;
        Ok(())
    }
    /// A results row, every output interval from the start to the end.
    fn row(&mut self, row: &Row) -> Result<(), String> {
        let _ = row;
        Ok(())
    }
    /// After every communication step.
    fn step(&mut self, sample: &StepSample) {
        let _ = sample;
    }
    /// After the last step.
    fn finish(&mut self, end: &RunEnd) -> Result<(), String> {
        let _ = end;
        Ok(())
    }
}

/// The results rows as CSV: a header `time,<columns>` and one line per row, Reals in their
/// shortest round-trip form (the text parses back to the same bits; Ryū's, and `{:?}`'s
/// outside 10⁻⁴ ≤ |x| < 10¹⁶), Integers and Booleans as integers.
pub struct CsvRecorder<W: Write> {
    out: W,
    /// The line being written (reused).
    line: Vec<u8>,
}

impl<W: Write> CsvRecorder<W> {
    pub fn new(out: W) -> Self {
        CsvRecorder { out, line: Vec::new() }
    }

    /// The writer back.
    pub fn into_inner(self) -> W {
        self.out
    }
}

fn io(e: std::io::Error) -> String {
    format!("cannot write results: {e}")
}

/// Appends `x` in its shortest round-trip form (the text parses back to the same bits), as
/// `{:?}` writes it: decimal notation for 10⁻⁴ ≤ |x| < 10¹⁶ (and zero), otherwise exponent
/// notation. Within that range Ryū (`ryu`) writes it, several times faster than the
/// formatter (the results rows are most of the master's own work per step); other values,
/// where the two notations differ, go through the formatter. Where two shortest forms are
/// equally close to the value (a decimal tie, e.g. 1000000000000000.25), Ryū takes the even
/// last digit and `{:?}` the upper one: the same bits either way.
fn push_real(line: &mut Vec<u8>, x: f64) {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e16).contains(&a) {
        line.extend_from_slice(ryu::Buffer::new().format_finite(x).as_bytes());
    } else {
        // Writing into a Vec cannot fail.
        let _ = write!(line, "{x:?}");
    }
}

impl<W: Write> Observer for CsvRecorder<W> {
    fn wants_rows(&self) -> bool {
        true
    }

    fn start(&mut self, start: &RunStart) -> Result<(), String> {
        write!(self.out, "time").map_err(io)?;
        for name in start.columns {
            write!(self.out, ",{name}").map_err(io)?;
        }
        writeln!(self.out).map_err(io)
    }

    fn row(&mut self, row: &Row) -> Result<(), String> {
        let line = &mut self.line;
        line.clear();
        push_real(line, row.time);
        for v in row.values {
            line.push(b',');
            match *v {
                RowValue::Real(x) => push_real(line, x),
                RowValue::Integer(i) | RowValue::Boolean(i) => {
                    line.extend_from_slice(itoa::Buffer::new().format(i).as_bytes())
                }
            }
        }
        line.push(b'\n');
        self.out.write_all(line).map_err(io)
    }
}

/// Chosen columns of the results rows kept as numbers (`time` names the row's time).
pub struct TraceCollector {
    names: Vec<String>,
    /// Per kept column, its index in the row values (`None`: the time).
    index: Vec<Option<usize>>,
    columns: Vec<Vec<f64>>,
}

impl TraceCollector {
    /// A collector of the columns `names`; a name the FMUs do not output fails the run's
    /// start.
    pub fn new(names: &[&str]) -> Self {
        TraceCollector {
            names: names.iter().map(|n| (*n).to_owned()).collect(),
            index: Vec::new(),
            columns: vec![Vec::new(); names.len()],
        }
    }

    /// The kept columns, in the order of the names given to [`TraceCollector::new`].
    pub fn into_columns(self) -> Vec<Vec<f64>> {
        self.columns
    }
}

impl Observer for TraceCollector {
    fn wants_rows(&self) -> bool {
        true
    }

    fn start(&mut self, start: &RunStart) -> Result<(), String> {
        self.index.clear();
        for name in &self.names {
            if name == "time" {
                self.index.push(None);
            } else {
                let i = start.columns.iter().position(|c| c == name);
                self.index.push(Some(i.ok_or_else(|| format!("the FMUs have no output '{name}'"))?));
            }
        }
        Ok(())
    }

    fn row(&mut self, row: &Row) -> Result<(), String> {
        for (column, index) in self.columns.iter_mut().zip(&self.index) {
            column.push(index.map_or(row.time, |i| row.values[i].as_f64()));
        }
        Ok(())
    }
}

/// The summary's statistics, accumulated step by step ([`Totals`]).
#[derive(Default)]
pub struct SummaryAccumulator {
    totals: Totals,
    plan: Option<PlanDeviation>,
    ice_was_on: bool,
    ice_stopped_at: f64,
    /// Why a seat comfort metric is not computed (the weighting filter refused the step).
    comfort_warnings: Vec<String>,
}

impl SummaryAccumulator {
    pub fn new() -> Self {
        SummaryAccumulator::default()
    }

    /// The totals of the finished run.
    pub fn into_totals(self) -> Totals {
        self.totals
    }
}

impl Observer for SummaryAccumulator {
    fn start(&mut self, start: &RunStart) -> Result<(), String> {
        let soc = start.probes.soc;
        self.comfort_warnings.clear();
        // ISO 2631-1 weightings band-limited to 100 Hz need more than 200 samples per second:
        // at a coarser communication step the metrics are left out, and the summary says why.
        let mut seat = |weighting, axis: &str| match WeightedMetrics::new(weighting, 1.0 / start.step) {
            Ok(metrics) => Some(metrics),
            Err(e) => {
                self.comfort_warnings.push(format!(
                    "hevsim: seat comfort metrics ({axis}) not computed at a communication step of {} s: {e}",
                    start.step
                ));
                None
            }
        };
        let (seat_x, seat_z) = (seat(SEAT_X_WEIGHTING, "x, Wd"), seat(SEAT_Z_WEIGHTING, "z, Wk"));
        self.totals = Totals {
            seat_x,
            seat_z,
            soc_initial: soc,
            soc_min: soc,
            soc_max: soc,
            quick_restart_p_bat_min: f64::INFINITY,
            bat_energy_nominal: start.bat_energy_nominal,
            open_loop: start.open_loop,
            ..Totals::default()
        };
        self.plan = start.pcs.then(PlanDeviation::default);
        self.ice_was_on = false;
        self.ice_stopped_at = f64::NEG_INFINITY;
        Ok(())
    }

    fn step(&mut self, s: &StepSample) {
        let (t, h, p) = (s.t, s.step, &s.probes);
        let totals = &mut self.totals;
        // The speed error against the cycle at the step's end, and the GTR 15 band at the
        // cycle's slope over the step.
        let err = s.v_cycle_next - p.v_veh;
        totals.speed_error_sq_integral += err * err * h;
        if err.abs() > totals.speed_error_max {
            totals.speed_error_max = err.abs();
            totals.speed_error_max_time = t + h;
        }
        let excess = err.abs() - speed_tolerance((s.v_cycle_next - s.v_cycle) / h);
        if excess > 0.0 {
            totals.time_outside_speed_band += h;
        }
        if excess > totals.speed_band_excess_max {
            totals.speed_band_excess_max = excess;
            totals.speed_band_excess_time = t + h;
        }
        totals.distance_cycle += 0.5 * (s.v_cycle + s.v_cycle_next) * h;
        if p.p_bat > 0.0 {
            totals.energy_bat_out += p.p_bat * h;
        } else {
            totals.energy_bat_in -= p.p_bat * h;
        }
        totals.p_bat_max = totals.p_bat_max.max(p.p_bat);
        totals.p_bat_min = totals.p_bat_min.min(p.p_bat);
        totals.i_bat_max = totals.i_bat_max.max(p.i_bat);
        totals.i_bat_min = totals.i_bat_min.min(p.i_bat);
        totals.soc_min = totals.soc_min.min(p.soc);
        totals.soc_max = totals.soc_max.max(p.soc);
        if let Some(seat) = totals.seat_x.as_mut() {
            seat.push(p.a_seat_x);
        }
        if let Some(seat) = totals.seat_z.as_mut() {
            seat.push(p.a_seat_z);
        }
        if let (Some(deviation), Some(planned)) = (self.plan.as_mut(), s.soc_planned) {
            deviation.soc_planned_at_end = planned;
            if (p.soc - planned).abs() > deviation.deviation_max {
                deviation.deviation_max = (p.soc - planned).abs();
                deviation.deviation_max_time = t + h;
            }
        }
        if let Some(on) = s.ice_on {
            if on && !self.ice_was_on {
                totals.ice_starts += 1;
                if t + h - self.ice_stopped_at < 2.0 {
                    totals.ice_quick_restarts += 1;
                    totals.quick_restart_p_bat_min = totals.quick_restart_p_bat_min.min(p.p_bat);
                }
            }
            if !on && self.ice_was_on {
                self.ice_stopped_at = t + h;
            }
            if on {
                totals.ice_on_time += h;
            }
            self.ice_was_on = on;
        }
        totals.steps += 1;
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), String> {
        let totals = &mut self.totals;
        totals.duration = end.duration;
        totals.time_plant = end.profile.plant;
        totals.time_hcu = end.profile.hcu;
        totals.time_exchange = end.profile.exchange;
        totals.controller_beside = end.profile.controller_beside;
        totals.controller_pauses = end.profile.controller_pauses;
        totals.soc_final = end.probes.soc;
        totals.fuel_mass = end.probes.fuel_mass;
        totals.distance = end.distance;
        totals.pcs_plan = self.plan;
        totals.warnings = end.warnings.iter().chain(&self.comfort_warnings).cloned().collect();
        Ok(())
    }
}

/// Several observers watching as one, in their order.
pub struct Together<'a, 'o>(pub &'a mut [&'o mut dyn Observer]);

impl Observer for Together<'_, '_> {
    fn wants_rows(&self) -> bool {
        self.0.iter().any(|o| o.wants_rows())
    }

    fn start(&mut self, start: &RunStart) -> Result<(), String> {
        self.0.iter_mut().try_for_each(|o| o.start(start))
    }

    fn row(&mut self, row: &Row) -> Result<(), String> {
        self.0.iter_mut().try_for_each(|o| o.row(row))
    }

    fn step(&mut self, sample: &StepSample) {
        self.0.iter_mut().for_each(|o| o.step(sample));
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), String> {
        self.0.iter_mut().try_for_each(|o| o.finish(end))
    }
}

/// An observer lent out.
impl<T: Observer + ?Sized> Observer for &mut T {
    fn wants_rows(&self) -> bool {
        (**self).wants_rows()
    }

    fn start(&mut self, start: &RunStart) -> Result<(), String> {
        (**self).start(start)
    }

    fn row(&mut self, row: &Row) -> Result<(), String> {
        (**self).row(row)
    }

    fn step(&mut self, sample: &StepSample) {
        (**self).step(sample);
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), String> {
        (**self).finish(end)
    }
}

/// Two observers, the first called first (statically dispatched: the summary and a
/// recorder cost no indirect call per step).
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn wants_rows(&self) -> bool {
        self.0.wants_rows() || self.1.wants_rows()
    }

    fn start(&mut self, start: &RunStart) -> Result<(), String> {
        self.0.start(start)?;
        self.1.start(start)
    }

    fn row(&mut self, row: &Row) -> Result<(), String> {
        self.0.row(row)?;
        self.1.row(row)
    }

    fn step(&mut self, sample: &StepSample) {
        self.0.step(sample);
        self.1.step(sample);
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), String> {
        self.0.finish(end)?;
        self.1.finish(end)
    }
}

#[cfg(test)]
mod tests {
    use super::{push_real, Observer, Probes, RunEnd, RunStart, SummaryAccumulator};
    use rand_chacha::rand_core::{RngCore, SeedableRng};

    /// The seat metrics' warnings belong to one run: a coarse run gives one per axis after
    /// the FMUs' warnings, the next run at 1 ms with the same accumulator none.
    #[test]
    fn comfort_warnings_are_per_run_and_follow_the_fmus() {
        let mut summary = SummaryAccumulator::new();
        let start = |step| RunStart {
            columns: &[],
            step,
            probes: Probes::default(),
            bat_energy_nominal: None,
            pcs: false,
            open_loop: false,
        };
        let end = RunEnd {
            duration: 1.0,
            steps: 100,
            probes: Probes::default(),
            distance: 0.0,
            profile: Default::default(),
            warnings: vec!["plant: an FMU's warning".to_owned()],
        };
        summary.start(&start(0.01)).unwrap();
        summary.finish(&end).unwrap();
        let warnings = &summary.totals.warnings;
        assert_eq!(warnings.len(), 3, "{warnings:?}");
        assert_eq!(warnings[0], "plant: an FMU's warning");
        assert!(warnings[1].contains("(x, Wd) not computed") && warnings[2].contains("(z, Wk) not computed"));
        assert!(summary.totals.seat_x.is_none() && summary.totals.seat_z.is_none());
        summary.start(&start(0.001)).unwrap();
        summary.finish(&RunEnd { warnings: Vec::new(), ..end }).unwrap();
        assert!(summary.totals.warnings.is_empty(), "{:?}", summary.totals.warnings);
        assert!(summary.totals.seat_x.is_some() && summary.totals.seat_z.is_some());
    }

    fn written(x: f64) -> String {
        let mut line = Vec::new();
        push_real(&mut line, x);
        String::from_utf8(line).unwrap_or_default()
    }

    /// The results rows' Reals read back to the same bits and read as `{:?}` writes them —
    /// the same text, or at a decimal tie the other of the two shortest forms (same length,
    /// last digit one apart) — also at the edges of the range Ryū writes (10⁻⁴ and 10¹⁶ and
    /// their neighbours), for zeros, non-finite values, integers, and a million random bit
    /// patterns and magnitudes.
    #[test]
    fn reals_are_written_shortest_and_read_back_to_the_same_bits() {
        let mut values = vec![0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE, f64::MAX];
        for edge in [1e-4, 1e16, 1e-5, 1e15, 1.0, 0.1, 100.0] {
            let bits = f64::to_bits(edge);
            for d in 0..4u64 {
                values.extend([f64::from_bits(bits + d), f64::from_bits(bits - d), -f64::from_bits(bits + d)]);
            }
        }
        values.extend((0..2000).map(|i| f64::from(i) * 0.5 - 300.0));
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20261225);
        let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        for _ in 0..500_000 {
            values.push(f64::from_bits(((unit() * (1u64 << 53) as f64) as u64) << 11 | 0x3ff));
            let magnitude = -8.0 + 28.0 * unit();
            values.push((2.0 * unit() - 1.0) * 10f64.powf(magnitude));
        }
        for x in values {
            let (ours, debug) = (written(x), format!("{x:?}"));
            let back: f64 = ours.parse().unwrap_or(f64::NAN);
            assert!(back.to_bits() == x.to_bits() || x.is_nan() && back.is_nan(), "{ours} for {x:?}");
            if ours != debug {
                assert!(is_even_side_of_tie(x, &ours, &debug), "{ours} for {debug}");
            }
        }
        // The tie of the documentation: 10¹⁵ + 0.25 (exact) lies halfway between both.
        let tie = 1e15 + 0.25;
        assert_eq!(
            (written(tie), format!("{tie:?}")),
            ("1000000000000000.2".to_owned(), "1000000000000000.3".to_owned())
        );
        // Ties by construction: n + 1/4 and n + 3/4 between 10^15 and 2^51 (a quarter is
        // exact there, one decimal is the shortest form, and both neighbours are as near).
        let mut ties = 0;
        for _ in 0..10_000 {
            let n = (1e15 + unit() * 1.2e15).floor();
            for x in [n + 0.25, n + 0.75] {
                let (ours, debug) = (written(x), format!("{x:?}"));
                if ours != debug {
                    assert!(is_even_side_of_tie(x, &ours, &debug), "{ours} for {debug}");
                    ties += 1;
                }
            }
        }
        assert!(ties > 1000, "only {ties} of 20 000 constructed ties written apart from {{:?}}");
    }

    /// Whether `ours` and `debug` are the two shortest decimal forms of `x` at an exact
    /// tie (`x` exactly halfway between them: same length and point, last digits one apart)
    /// and `ours` takes the even last digit.
    fn is_even_side_of_tie(x: f64, ours: &str, debug: &str) -> bool {
        let (a, b) = (ours.as_bytes(), debug.as_bytes());
        let n = a.len();
        if n != b.len() || a[..n - 1] != b[..n - 1] || a[n - 1].abs_diff(b[n - 1]) != 1 || a[n - 1] % 2 != 0 {
            return false;
        }
        // Both as integers D over 10^k; x = m·2^e exactly; the tie is 2·x·10^k = D_a + D_b.
        let k = ours.find('.').map_or(0, |p| n - p - 1) as u32;
        let digits = |s: &str| s.replace(['.', '-'], "").parse::<i128>().ok();
        let (Some(da), Some(db)) = (digits(ours), digits(debug)) else { return false };
        let bits = x.abs().to_bits();
        let (exponent, fraction) = ((bits >> 52) as i32, (bits & ((1 << 52) - 1)) as i128);
        let (m, e) = if exponent == 0 { (fraction, -1074) } else { (fraction | 1 << 52, exponent - 1075) };
        let lhs = 2 * m * 10i128.pow(k);
        let rhs = da + db;
        if e >= 0 {
            lhs.checked_mul(1i128 << e.min(126)) == Some(rhs)
        } else {
            -e < 120 && rhs.checked_mul(1i128 << -e) == Some(lhs)
        }
    }
}
