//! Drive cycles for the co-simulation: the project's CSV format, a loader that checks every
//! line, interpolation, and a sequential cursor for the master's 1 ms loop.
//!
//! # The format
//!
//! ```text
//! # WLTC class 3b (UN GTR No. 15, Annex 1), 1 Hz        <- optional comment lines
//! time_s,speed_mps,grade_rad,speed_limit_mps            <- header, these four columns first
//! 0.0,0.0,0.0,13.88888888888889
//! 1.0,0.0,0.0,13.88888888888889
//! ```
//!
//! * UTF-8 text (a leading byte-order mark is skipped), `\n` or `\r\n` line ends, fields
//!   separated by `,` (spaces around a field are ignored). Blank lines are ignored.
//! * Lines whose first non-blank character is `#` are comments. The comment lines before the
//!   header are kept with the cycle ([`Cycle::comments`]) and written back by
//!   [`Cycle::write_csv`]; comment lines further down are skipped.
//! * The header must begin with `time_s,speed_mps,grade_rad,speed_limit_mps` in this order.
//!   It may name further columns after these four (say `road_type`); their values are not
//!   read, but every data line must then have exactly as many fields as the header.
//! * Units are SI: time in s, speed in m/s, grade in rad (positive uphill), speed limit in
//!   m/s (the legal limit, fed to the controller's `v_limit`).
//! * Time starts at exactly 0 and increases strictly; the sampling need not be uniform (the
//!   standard cycles are 1 Hz; a coarser, piecewise-linear breakpoint list is accepted as
//!   well, and the cycle is linear between samples).
//! * At least two samples. Speed ≥ 0, speed limit > 0 (the controller divides by it), both at
//!   most [`MAX_SPEED`] (100 m/s = 360 km/h: anything above is taken for a unit mistake);
//!   |grade| ≤ [`MAX_GRADE`] (0.5 rad ≈ 55 %). No NaN or infinity.
//!
//! Every violation is a [`CycleError`] whose `Display` is `file:line: message`.
//!
//! # Between the samples
//!
//! [`Cycle::sample`] interpolates speed, grade and speed limit linearly between samples and
//! holds the first and last sample outside the cycle (a NaN time gives the first sample).
//! It is exact at the samples. [`Cycle::acceleration`] is the slope of the speed on the
//! segment that starts at or before `t` (right-continuous), 0 outside the cycle.
//! [`CycleCursor`] gives the same values bit for bit, in O(1) amortised time and without
//! allocating for increasing times.

pub mod csv;
mod error;

pub use error::{CycleError, CycleErrorKind};

use std::path::Path;

/// The header's four columns, in their required order.
pub const COLUMNS: [&str; 4] = ["time_s", "speed_mps", "grade_rad", "speed_limit_mps"];
/// The highest accepted speed and speed limit (m/s).
pub const MAX_SPEED: f64 = 100.0;
/// The highest accepted |grade| (rad).
pub const MAX_GRADE: f64 = 0.5;
/// Concatenation: the largest accepted speed difference at a joint (m/s).
pub const JOINT_TOLERANCE: f64 = 1e-6;

/// A checked drive cycle: samples of speed, grade and speed limit over time (SI units).
///
/// The fields are private so that every `Cycle` keeps the format's rules (time from 0,
/// strictly increasing, values in range); read them with the accessors.
#[derive(Clone, Debug, PartialEq)]
pub struct Cycle {
    name: String,
    comments: Vec<String>,
    time: Vec<f64>,
    speed: Vec<f64>,
    grade: Vec<f64>,
    speed_limit: Vec<f64>,
}

/// The cycle's values at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CycleSample {
    /// Speed in m/s.
    pub speed: f64,
    /// Grade in rad, positive uphill.
    pub grade: f64,
    /// Legal speed limit in m/s.
    pub speed_limit: f64,
}

/// Where a time falls.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Locus {
    Before,
    Segment(usize),
    After,
}

impl Cycle {
    /// Builds a cycle from its columns, checking the same rules as the loader (errors name
    /// the sample index instead of a line).
    pub fn new(
        name: impl Into<String>,
        time: Vec<f64>,
        speed: Vec<f64>,
        grade: Vec<f64>,
        speed_limit: Vec<f64>,
    ) -> Result<Cycle, CycleError> {
        let name = name.into();
        let n = time.len();
        if speed.len() != n || grade.len() != n || speed_limit.len() != n {
            return Err(CycleError::new(
                &name,
                None,
                CycleErrorKind::InvalidArgument,
                format!(
                    "columns of different lengths: time {n}, speed {}, grade {}, speed limit {}",
                    speed.len(),
                    grade.len(),
                    speed_limit.len()
                ),
            ));
        }
        let mut previous = None;
        for i in 0..n {
            check_sample(previous, time[i], speed[i], grade[i], speed_limit[i]).map_err(|(kind, message)| {
                CycleError::new(&name, None, kind, format!("sample {i} (time_s = {}): {message}", time[i]))
            })?;
            previous = Some(time[i]);
        }
        if n < 2 {
            return Err(CycleError::new(
                &name,
                None,
                CycleErrorKind::TooFewSamples,
                format!("{n} sample(s); a cycle needs at least 2"),
            ));
        }
        Ok(Cycle { name, comments: Vec::new(), time, speed, grade, speed_limit })
    }

    /// Loads a cycle file; the cycle's name is the file name without its extension.
    pub fn from_csv_file(path: impl AsRef<Path>) -> Result<Cycle, CycleError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| CycleError::new(&origin, None, CycleErrorKind::Io, format!("cannot read the file: {e}")))?;
        Cycle::from_csv_str(&text, &origin)
    }

    /// Parses cycle text; `origin` names it in errors (a path, say), and its file stem is
    /// the cycle's name.
    pub fn from_csv_str(text: &str, origin: &str) -> Result<Cycle, CycleError> {
        let name =
            Path::new(origin).file_stem().map_or_else(|| origin.to_owned(), |s| s.to_string_lossy().into_owned());
        let parsed = csv::parse(text, origin)?;
        Ok(Cycle {
            name,
            comments: parsed.comments,
            time: parsed.time,
            speed: parsed.speed,
            grade: parsed.grade,
            speed_limit: parsed.speed_limit,
        })
    }

    /// The cycle in the file format: its leading comments, the header and one line per
    /// sample, every number in Rust's shortest round-trip form (`{:?}`), so that
    /// [`Cycle::from_csv_str`] reads back exactly the same values.
    pub fn write_csv(&self) -> String {
        csv::write(self)
    }

    /// The same cycle under another name.
    pub fn with_name(mut self, name: impl Into<String>) -> Cycle {
        self.name = name.into();
        self
    }

    /// The same cycle with these comment lines (text after the `#`, one per line; newlines
    /// inside a comment become separate comment lines when written).
    pub fn with_comments(mut self, comments: Vec<String>) -> Cycle {
        self.comments = comments.iter().flat_map(|c| c.lines().map(str::to_owned)).collect();
        self
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The comment lines that preceded the header (text after the `#`).
    pub fn comments(&self) -> &[String] {
        &self.comments
    }

    /// Sample times (s), from 0, strictly increasing.
    pub fn time(&self) -> &[f64] {
        &self.time
    }

    /// Speeds (m/s).
    pub fn speed(&self) -> &[f64] {
        &self.speed
    }

    /// Grades (rad).
    pub fn grade(&self) -> &[f64] {
        &self.grade
    }

    /// Speed limits (m/s).
    pub fn speed_limit(&self) -> &[f64] {
        &self.speed_limit
    }

    /// Number of samples (at least 2).
    pub fn sample_count(&self) -> usize {
        self.time.len()
    }

    /// The time of the last sample in s (the first is at 0).
    pub fn duration(&self) -> f64 {
        self.time[self.time.len() - 1] - self.time[0]
    }

    /// Distance (m): the trapezoidal integral of the speed, exact for the piecewise-linear
    /// cycle that [`Cycle::sample`] describes.
    pub fn distance(&self) -> f64 {
        self.time.windows(2).zip(self.speed.windows(2)).map(|(t, v)| 0.5 * (v[0] + v[1]) * (t[1] - t[0])).sum()
    }

    /// The highest speed (m/s).
    pub fn max_speed(&self) -> f64 {
        self.speed.iter().copied().fold(0.0, f64::max)
    }

    /// The values at time `t` (s), interpolated linearly (held outside the cycle). For a
    /// sequence of increasing times use [`Cycle::cursor`].
    pub fn sample(&self, t: f64) -> CycleSample {
        self.sample_at(self.locate(t), t)
    }

    /// The acceleration (m/s²) at `t`: the slope of the speed on the segment that starts at
    /// or before `t`; 0 before the start and from the last sample on.
    pub fn acceleration(&self, t: f64) -> f64 {
        self.acceleration_at(self.locate(t))
    }

    /// A cursor for increasing times (the master's loop).
    pub fn cursor(&self) -> CycleCursor<'_> {
        CycleCursor { cycle: self, segment: 0 }
    }

    /// [`Cycle::sample`] for a caller that keeps the segment index itself between calls
    /// (`*segment`, start with 0): the values of [`CycleCursor::sample`] bit for bit, for an
    /// owner of the cycle that cannot hold a borrowing cursor.
    pub fn sample_from(&self, segment: &mut usize, t: f64) -> CycleSample {
        let locus = locate_from(&self.time, segment, t);
        self.sample_at(locus, t)
    }

    /// The cycles one after the other (a long trip, say WLTC twice). Each next cycle is
    /// shifted in time to start where the previous one ends; the two samples that meet at
    /// that time become one, the earlier cycle's (so its grade and speed limit hold up to the
    /// joint). Their speeds must agree within [`JOINT_TOLERANCE`]. The duration and the
    /// distance are the sums of the parts'. The name is the parts' names joined by `+`.
    pub fn concatenate(parts: &[&Cycle]) -> Result<Cycle, CycleError> {
        let Some((first, rest)) = parts.split_first() else {
            return Err(CycleError::new(
                "concatenate",
                None,
                CycleErrorKind::InvalidArgument,
                "no cycle to concatenate",
            ));
        };
        let name = parts.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join("+");
        let total: usize = parts.iter().map(|c| c.time.len()).sum();
        let (mut time, mut speed, mut grade, mut speed_limit) = (
            Vec::with_capacity(total),
            Vec::with_capacity(total),
            Vec::with_capacity(total),
            Vec::with_capacity(total),
        );
        time.extend_from_slice(&first.time);
        speed.extend_from_slice(&first.speed);
        grade.extend_from_slice(&first.grade);
        speed_limit.extend_from_slice(&first.speed_limit);
        let mut previous = first;
        for part in rest {
            let offset = time[time.len() - 1];
            let end_speed = speed[speed.len() - 1];
            if (part.speed[0] - end_speed).abs() > JOINT_TOLERANCE {
                return Err(CycleError::new(
                    &name,
                    None,
                    CycleErrorKind::JointMismatch,
                    format!(
                        "'{}' ends at {end_speed} m/s but '{}' starts at {} m/s (t = {offset} s)",
                        previous.name, part.name, part.speed[0]
                    ),
                ));
            }
            time.extend(part.time[1..].iter().map(|t| t + offset));
            speed.extend_from_slice(&part.speed[1..]);
            grade.extend_from_slice(&part.grade[1..]);
            speed_limit.extend_from_slice(&part.speed_limit[1..]);
            previous = part;
        }
        let comment =
            format!(" concatenation of {}", parts.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "));
        Ok(Cycle::new(name, time, speed, grade, speed_limit)?.with_comments(vec![comment]))
    }

    /// A gentler (factor < 1) or harder (factor > 1) version of the cycle: every speed times
    /// `speed_factor`, time, grade and speed limit unchanged, so distance and accelerations
    /// scale by the factor and the durations of stops and phases stay. The factor must be
    /// finite and positive and the scaled speeds must stay within [`MAX_SPEED`].
    pub fn scaled(&self, speed_factor: f64, name: impl Into<String>) -> Result<Cycle, CycleError> {
        let name = name.into();
        if !(speed_factor.is_finite() && speed_factor > 0.0) {
            return Err(CycleError::new(
                &name,
                None,
                CycleErrorKind::InvalidArgument,
                format!("speed factor {speed_factor} must be finite and positive"),
            ));
        }
        let speed = self.speed.iter().map(|v| v * speed_factor).collect();
        let comment = format!(" '{}' with every speed times {speed_factor:?}", self.name);
        Ok(Cycle::new(name, self.time.clone(), speed, self.grade.clone(), self.speed_limit.clone())?
            .with_comments(vec![comment]))
    }

    fn locate(&self, t: f64) -> Locus {
        let n = self.time.len();
        if t.is_nan() || t < self.time[0] {
            Locus::Before
        } else if t >= self.time[n - 1] {
            Locus::After
        } else {
            // time[0] <= t < time[n-1]: the last sample at or before t, at most n - 2.
            Locus::Segment(self.time.partition_point(|&x| x <= t).saturating_sub(1))
        }
    }

    fn sample_at(&self, locus: Locus, t: f64) -> CycleSample {
        match locus {
            Locus::Before => self.sample_index(0),
            Locus::After => self.sample_index(self.time.len() - 1),
            Locus::Segment(i) => {
                let w = (t - self.time[i]) / (self.time[i + 1] - self.time[i]);
                CycleSample {
                    speed: lerp(self.speed[i], self.speed[i + 1], w),
                    grade: lerp(self.grade[i], self.grade[i + 1], w),
                    speed_limit: lerp(self.speed_limit[i], self.speed_limit[i + 1], w),
                }
            }
        }
    }

    fn acceleration_at(&self, locus: Locus) -> f64 {
        match locus {
            Locus::Before | Locus::After => 0.0,
            Locus::Segment(i) => (self.speed[i + 1] - self.speed[i]) / (self.time[i + 1] - self.time[i]),
        }
    }

    fn sample_index(&self, i: usize) -> CycleSample {
        CycleSample { speed: self.speed[i], grade: self.grade[i], speed_limit: self.speed_limit[i] }
    }
}

/// Exact at both ends (w = 0 gives `a`, w = 1 gives `b`) and at the midpoint
/// (w = 0.5 gives `(a + b) / 2` rounded once).
fn lerp(a: f64, b: f64, w: f64) -> f64 {
    (1.0 - w) * a + w * b
}

/// Checks one sample against the format's rules; `previous` is the time of the sample
/// before (None for the first).
fn check_sample(previous: Option<f64>, t: f64, v: f64, grade: f64, limit: f64) -> Result<(), (CycleErrorKind, String)> {
    for (column, value) in COLUMNS.iter().zip([t, v, grade, limit]) {
        if !value.is_finite() {
            return Err((CycleErrorKind::NotFinite, format!("{column} is {value}; values must be finite")));
        }
    }
    match previous {
        None if t != 0.0 => {
            return Err((CycleErrorKind::FirstTimeNotZero, format!("the first time_s is {t}; a cycle starts at 0")))
        }
        Some(p) if t <= p => {
            return Err((
                CycleErrorKind::TimeNotIncreasing,
                format!("time_s {t} does not come after the previous sample's {p} (time must increase strictly)"),
            ))
        }
        _ => {}
    }
    if v < 0.0 {
        return Err((CycleErrorKind::NegativeSpeed, format!("speed_mps {v} is negative")));
    }
    if v > MAX_SPEED {
        return Err((CycleErrorKind::OutOfRange, format!("speed_mps {v} is above {MAX_SPEED} m/s (km/h given?)")));
    }
    if grade.abs() > MAX_GRADE {
        return Err((
            CycleErrorKind::OutOfRange,
            format!("grade_rad {grade} is outside ±{MAX_GRADE} rad (percent or degrees given?)"),
        ));
    }
    if limit <= 0.0 {
        return Err((CycleErrorKind::SpeedLimitNotPositive, format!("speed_limit_mps {limit} must be positive")));
    }
    if limit > MAX_SPEED {
        return Err((
            CycleErrorKind::OutOfRange,
            format!("speed_limit_mps {limit} is above {MAX_SPEED} m/s (km/h given?)"),
        ));
    }
    Ok(())
}

/// Sequential access for a loop over increasing times: remembers the segment of the last
/// call, so each call costs O(1) amortised and nothing is allocated. Any time may be asked
/// (going back costs a binary search); the values are those of [`Cycle::sample`] and
/// [`Cycle::acceleration`], bit for bit.
#[derive(Clone, Debug)]
pub struct CycleCursor<'a> {
    cycle: &'a Cycle,
    /// The segment of the last call: time[segment] <= t < time[segment + 1]; <= n - 2.
    segment: usize,
}

impl<'a> CycleCursor<'a> {
    pub fn cycle(&self) -> &'a Cycle {
        self.cycle
    }

    /// Same as [`Cycle::sample`].
    pub fn sample(&mut self, t: f64) -> CycleSample {
        let locus = self.locate(t);
        self.cycle.sample_at(locus, t)
    }

    /// Same as [`Cycle::acceleration`].
    pub fn acceleration(&mut self, t: f64) -> f64 {
        let locus = self.locate(t);
        self.cycle.acceleration_at(locus)
    }

    fn locate(&mut self, t: f64) -> Locus {
        locate_from(&self.cycle.time, &mut self.segment, t)
    }
}

/// The locus of `t` in `time`, starting the search at the segment `*segment` (the previous
/// call's, updated): a short walk ahead, else a binary search.
fn locate_from(time: &[f64], segment: &mut usize, t: f64) -> Locus {
    let n = time.len();
    if t.is_nan() || t < time[0] {
        return Locus::Before;
    }
    if t >= time[n - 1] {
        return Locus::After;
    }
    // time[0] <= t < time[n - 1], so the segment exists and the walks below stop.
    let mut i = (*segment).min(n - 2);
    if t < time[i] {
        i = time.partition_point(|&x| x <= t).saturating_sub(1);
    } else {
        let mut steps = 0;
        while time[i + 1] <= t {
            if steps == 8 {
                // A long jump ahead: finish with a binary search.
                i += time[i + 1..].partition_point(|&x| x <= t);
                break;
            }
            i += 1;
            steps += 1;
        }
    }
    *segment = i;
    Locus::Segment(i)
}

#[cfg(test)]
mod tests;
