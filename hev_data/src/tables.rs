//! Characteristic curves and maps of the data file, with linear / bilinear interpolation.
//!
//! ```toml
//! full_load = { x_unit = "rad/s", y_unit = "N.m", source = "...",
//!               x = [104.7, 209.4, 314.2], y = [120.0, 150.0, 165.0] }
//! bsfc = { x_unit = "rad/s", y_unit = "N.m", z_unit = "g/(kW.h)", source = "...",
//!          x = [...], y = [...], z = [[...], [...]] }   # z[i][j] at x[i], y[j]
//! ```
//!
//! Axes must be strictly increasing and finite, and every table must have the size of its
//! axes; outside the axes the value is held at the edge (no extrapolation).
//!
//! This is the one interpolation module of the models: [`Curve`] and [`Map2`] for the data
//! file's tables, [`Axis`] and [`Grid2`] for the look-ups of every time step (the same bits,
//! found faster), [`interp`] for traces and [`interp_first_of_plateau`] for the eCVT line.
//! Two look-ups live elsewhere on purpose: `hev_cycle` samples a cycle from the last sample
//! it found (a crate of the lowest layer, it does not depend on this one), and the DP's
//! cost-to-go interpolation in `hev_pcs` runs on a uniform SOC grid without a search, inside
//! its vectorised kernel.

use serde::Deserialize;

use crate::DataError;

/// A curve y(x).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curve {
    pub x_unit: String,
    pub y_unit: String,
    pub source: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// A point located on a map's axes ([`Map2::locate`]): lower indices and fractions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapPoint {
    i: usize,
    fx: f64,
    j: usize,
    fy: f64,
}

/// A map z(x, y) on a rectangular grid: `z[i][j]` is the value at `x[i]`, `y[j]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Map2 {
    pub x_unit: String,
    pub y_unit: String,
    pub z_unit: String,
    pub source: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<Vec<f64>>,
}

fn check_axis(key: &str, axis: &str, values: &[f64]) -> Result<(), DataError> {
    if values.len() < 2 {
        return Err(DataError(format!("{key}: axis {axis} needs at least 2 points, has {}", values.len())));
    }
    for (i, w) in values.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
            return Err(DataError(format!(
                "{key}: axis {axis} must be finite and strictly increasing ({axis}[{i}] = {}, {axis}[{}] = {})",
                w[0],
                i + 1,
                w[1]
            )));
        }
    }
    Ok(())
}

fn check_unit(key: &str, which: &str, given: &str, expected: &str) -> Result<(), DataError> {
    if given == expected {
        Ok(())
    } else {
        Err(DataError(format!("{key}: {which} '{given}' given, '{expected}' expected")))
    }
}

/// Position of `v` on `axis`: the lower index and the fraction towards the next point,
/// clamped to the axis ends (index 0 and fraction 0 at and below the first point, for NaN and
/// on an axis of fewer than 2 points; index n − 2 and fraction 1 at and beyond the last).
/// Between the ends `interior(axis, v)` finds the lower index, the largest i with
/// axis[i] ≤ v (axis[0] < v < axis[n − 1] there): every search of this module ends here, so
/// they differ only in how they find i.
#[inline]
fn locate_with(axis: &[f64], v: f64, interior: impl FnOnce(&[f64], f64) -> usize) -> (usize, f64) {
    let n = axis.len();
    if n < 2 || v <= axis[0] || v.is_nan() {
        return (0, 0.0);
    }
    if v >= axis[n - 1] {
        return (n - 2, 1.0);
    }
    let i = interior(axis, v);
    (i, (v - axis[i]) / (axis[i + 1] - axis[i]))
}

/// Position of `v` on `axis`: the lower index and the fraction towards the next point,
/// clamped to the axis ends ([`locate_with`]).
fn locate(axis: &[f64], v: f64) -> (usize, f64) {
    // The lower index is the number of inner breakpoints at or below v. Axes are short
    // (tens of points), so counting all of them (a loop without branches that vectorises)
    // is faster than a binary search's unpredictable branches, and gives the same index on
    // a non-decreasing axis.
    locate_with(axis, v, |axis, v| axis[1..axis.len() - 1].iter().map(|&a| usize::from(a <= v)).sum::<usize>())
}

impl Curve {
    /// Checks axis, sizes, units and that every value is finite and within `[min, max]`.
    pub fn check(&self, key: &str, x_unit: &str, y_unit: &str, min: f64, max: f64) -> Result<(), DataError> {
        check_unit(key, "x_unit", &self.x_unit, x_unit)?;
        check_unit(key, "y_unit", &self.y_unit, y_unit)?;
        check_axis(key, "x", &self.x)?;
        if self.y.len() != self.x.len() {
            return Err(DataError(format!("{key}: y has {} values, x has {}", self.y.len(), self.x.len())));
        }
        if let Some((i, v)) = self.y.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v >= min && **v <= max)) {
            return Err(DataError(format!("{key}: y[{i}] = {v} {y_unit} is outside [{min}, {max}]")));
        }
        if self.source.trim().is_empty() {
            return Err(DataError(format!("{key}: no source given")));
        }
        Ok(())
    }

    /// y at `x`, linear between breakpoints, held at the ends.
    pub fn eval(&self, x: f64) -> f64 {
        let (i, f) = locate(&self.x, x);
        match (self.y.get(i), self.y.get(i + 1)) {
            (Some(a), Some(b)) => a + f * (b - a),
            (Some(a), None) => *a,
            _ => 0.0,
        }
    }
}

impl Map2 {
    /// Checks axes, sizes, units and that every value is finite and within `[min, max]`.
    #[allow(clippy::too_many_arguments)]
    pub fn check(
        &self,
        key: &str,
        x_unit: &str,
        y_unit: &str,
        z_unit: &str,
        min: f64,
        max: f64,
    ) -> Result<(), DataError> {
        check_unit(key, "x_unit", &self.x_unit, x_unit)?;
        check_unit(key, "y_unit", &self.y_unit, y_unit)?;
        check_unit(key, "z_unit", &self.z_unit, z_unit)?;
        check_axis(key, "x", &self.x)?;
        check_axis(key, "y", &self.y)?;
        if self.z.len() != self.x.len() {
            return Err(DataError(format!("{key}: z has {} rows, x has {} points", self.z.len(), self.x.len())));
        }
        for (i, row) in self.z.iter().enumerate() {
            if row.len() != self.y.len() {
                return Err(DataError(format!(
                    "{key}: z row {i} has {} values, y has {} points",
                    row.len(),
                    self.y.len()
                )));
            }
            if let Some((j, v)) = row.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v >= min && **v <= max)) {
                return Err(DataError(format!("{key}: z[{i}][{j}] = {v} {z_unit} is outside [{min}, {max}]")));
            }
        }
        if self.source.trim().is_empty() {
            return Err(DataError(format!("{key}: no source given")));
        }
        Ok(())
    }

    /// z at (`x`, `y`), bilinear, held at the edges.
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        self.eval_at(self.locate(x, y))
    }

    /// The cell of (`x`, `y`) on this map's axes and the fractions within it, for
    /// [`Self::eval_at`] on every map with the same axes ([`Self::same_axes`]): one search
    /// for several maps of the same operating point.
    pub fn locate(&self, x: f64, y: f64) -> MapPoint {
        let (i, fx) = locate(&self.x, x);
        let (j, fy) = locate(&self.y, y);
        MapPoint { i, fx, j, fy }
    }

    /// Whether `other` has exactly this map's axes (so a [`MapPoint`] of one is the other's).
    pub fn same_axes(&self, other: &Map2) -> bool {
        self.x == other.x && self.y == other.y
    }

    /// z at a located point: [`Self::eval`] bit for bit when `p` was located on this map's
    /// axes.
    pub fn eval_at(&self, p: MapPoint) -> f64 {
        let MapPoint { i, fx, j, fy } = p;
        let z = |i: usize, j: usize| self.z.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0);
        let (i1, j1) = ((i + 1).min(self.x.len().saturating_sub(1)), (j + 1).min(self.y.len().saturating_sub(1)));
        let low = z(i, j) + fy * (z(i, j1) - z(i, j));
        let high = z(i1, j) + fy * (z(i1, j1) - z(i1, j));
        low + fx * (high - low)
    }
}

/// Linear interpolation of `ys` over the increasing `xs` at `x`, held at the ends: exactly
/// the first value below the first point (and for NaN), exactly the last value at and beyond
/// the last point; NaN without values. The study resamples traces with it. Between the
/// points it is [`Curve::eval`] bit for bit; at and beyond the last point `Curve::eval`
/// gives y[n−2] + 1·(y[n−1] − y[n−2]), which may differ from y[n−1] in the last bit, so the
/// two stay apart (the plant and the controller keep `Curve::eval`'s bits).
pub fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let i = xs.partition_point(|&t| t <= x);
    if i == 0 {
        return ys.first().copied().unwrap_or(f64::NAN);
    }
    if i >= xs.len() {
        return ys.last().copied().unwrap_or(f64::NAN);
    }
    let (a, b) = (xs[i - 1], xs[i]);
    ys[i - 1] + (x - a) / (b - a) * (ys[i] - ys[i - 1])
}

/// Linear interpolation of `ys` over `xs` at `x`, held at the ends. `xs` must be
/// non-decreasing; on a plateau (equal neighbours) the first point of the plateau is used.
/// Binary search: the HCU looks the eCVT line up every step. Apart from [`interp`] for the
/// plateaus of the eCVT line (equal powers at neighbouring points, where the first point must
/// win), and because at a breakpoint x = xs[i] it computes ys[i−1] + 1·(ys[i] − ys[i−1]),
/// which may differ from ys[i] in the last bit: the controller keeps these bits.
pub fn interp_first_of_plateau(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len().min(ys.len());
    if n == 0 {
        return 0.0;
    }
    if x.is_nan() || x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    // First point at or beyond x; its predecessor lies below x, so the segment is not flat.
    let i = xs[..n].partition_point(|&a| a < x).clamp(1, n - 1);
    let (a, b) = (xs[i - 1], xs[i]);
    if b > a {
        ys[i - 1] + (x - a) / (b - a) * (ys[i] - ys[i - 1])
    } else {
        ys[i]
    }
}

/// Buckets per axis interval of an [`Axis`]'s index table.
const BUCKETS_PER_INTERVAL: usize = 4;

/// An axis prepared for look-ups in a time step: the breakpoints and a table that gives,
/// for each of `BUCKETS_PER_INTERVAL`·(n − 1) equal buckets over the axis, the interval of
/// the bucket's lower edge, so that [`Axis::locate`] is one multiply and a step or two
/// instead of a search. It gives the index and fraction of the free function `locate` bit for
/// bit (on a non-decreasing axis, which every checked axis is).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    points: Vec<f64>,
    /// Buckets per unit of the axis (0 when the axis has fewer than 2 points or is not finite).
    scale: f64,
    /// The interval of each bucket's lower edge, approximately.
    guess: Vec<u32>,
}

impl Axis {
    /// Prepares `points` (any length; fewer than 2 points locate everything at index 0).
    pub fn new(points: &[f64]) -> Self {
        let n = points.len();
        let mut axis = Axis { points: points.to_vec(), scale: 0.0, guess: vec![0] };
        if n < 2 {
            return axis;
        }
        let span = points[n - 1] - points[0];
        let buckets = BUCKETS_PER_INTERVAL * (n - 1);
        if !(span.is_finite() && span > 0.0) {
            return axis;
        }
        axis.scale = buckets as f64 / span;
        axis.guess = (0..buckets)
            .map(|b| {
                let edge = points[0] + b as f64 / axis.scale;
                u32::try_from(locate(points, edge).0).unwrap_or(0)
            })
            .collect();
        axis
    }

    /// The breakpoints.
    pub fn points(&self) -> &[f64] {
        &self.points
    }

    /// Position of `v`: the lower index and the fraction towards the next point, clamped to
    /// the axis ends — `locate(points, v)` bit for bit.
    #[inline]
    pub fn locate(&self, v: f64) -> (usize, f64) {
        locate_with(&self.points, v, |axis, v| {
            // The guess may be off (several points in one bucket, the bucket of v by rounded
            // arithmetic); the steps below make it the largest index with axis[i] ≤ v, the
            // index of the search, from any start.
            let n = axis.len();
            let bucket = ((v - axis[0]) * self.scale) as usize;
            let mut i = self.guess.get(bucket).or(self.guess.last()).map_or(0, |&g| g as usize).min(n - 2);
            while i < n - 2 && axis[i + 1] <= v {
                i += 1;
            }
            while i > 0 && axis[i] > v {
                i -= 1;
            }
            i
        })
    }
}

/// A [`Map2`] prepared for look-ups in a time step: its axes as [`Axis`] and its values in
/// one block, row by row. [`Grid2::eval`] is [`Map2::eval`] bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid2 {
    x: Axis,
    y: Axis,
    /// z[i][j] at `i·ny + j`; 0 where the map has no value (as [`Map2::eval_at`] reads it).
    z: Vec<f64>,
}

impl Grid2 {
    /// The prepared form of `map`.
    pub fn new(map: &Map2) -> Self {
        let (nx, ny) = (map.x.len(), map.y.len());
        let z = (0..nx)
            .flat_map(|i| (0..ny).map(move |j| map.z.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0)))
            .collect();
        Grid2 { x: Axis::new(&map.x), y: Axis::new(&map.y), z }
    }

    /// The cell of (`x`, `y`) and the fractions within it ([`Map2::locate`]).
    #[inline]
    pub fn locate(&self, x: f64, y: f64) -> MapPoint {
        let (i, fx) = self.x.locate(x);
        let (j, fy) = self.y.locate(y);
        MapPoint { i, fx, j, fy }
    }

    /// The values, row by row (z[i][j] at `i·ny + j`, 0 where the map had none).
    pub fn values(&self) -> &[f64] {
        &self.z
    }

    /// Whether `other` has exactly this grid's axes (so a [`MapPoint`] of one is the other's).
    pub fn same_axes(&self, other: &Grid2) -> bool {
        self.x.points == other.x.points && self.y.points == other.y.points
    }

    /// z at (`x`, `y`), bilinear, held at the edges: [`Map2::eval`] bit for bit.
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        self.eval_at(self.locate(x, y))
    }

    /// z at a located point ([`Map2::eval_at`] bit for bit).
    #[inline]
    pub fn eval_at(&self, p: MapPoint) -> f64 {
        let MapPoint { i, fx, j, fy } = p;
        let (nx, ny) = (self.x.points.len(), self.y.points.len());
        let (i1, j1) = ((i + 1).min(nx.saturating_sub(1)), (j + 1).min(ny.saturating_sub(1)));
        let z = |i: usize, j: usize| self.z.get(i * ny + j).copied().unwrap_or(0.0);
        let low = z(i, j) + fy * (z(i, j1) - z(i, j));
        let high = z(i1, j) + fy * (z(i1, j1) - z(i1, j));
        low + fx * (high - low)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve() -> Curve {
        Curve {
            x_unit: "rad/s".into(),
            y_unit: "N.m".into(),
            source: "test".into(),
            x: vec![0.0, 1.0, 3.0],
            y: vec![10.0, 20.0, 0.0],
        }
    }

    #[test]
    fn curve_interpolates_and_holds_at_the_ends() {
        let c = curve();
        assert_eq!(c.eval(0.5), 15.0);
        assert_eq!(c.eval(2.0), 10.0);
        assert_eq!(c.eval(1.0), 20.0);
        assert_eq!(c.eval(-5.0), 10.0);
        assert_eq!(c.eval(9.0), 0.0);
        assert!(c.check("k", "rad/s", "N.m", 0.0, 100.0).is_ok());
    }

    #[test]
    fn curve_errors_name_the_key() {
        let mut c = curve();
        c.x[2] = 1.0;
        assert!(c
            .check("ice.full_load", "rad/s", "N.m", 0.0, 100.0)
            .unwrap_err()
            .0
            .starts_with("ice.full_load: axis x"));
        let mut c = curve();
        c.y.pop();
        assert!(c.check("k", "rad/s", "N.m", 0.0, 100.0).unwrap_err().0.contains("y has 2 values, x has 3"));
        let c = curve();
        assert_eq!(c.check("k", "rpm", "N.m", 0.0, 100.0).unwrap_err().0, "k: x_unit 'rad/s' given, 'rpm' expected");
        assert!(c.check("k", "rad/s", "N.m", 0.0, 15.0).unwrap_err().0.contains("y[1] = 20"));
    }

    /// The search of `locate` before it counted breakpoints: a binary search.
    fn locate_by_bisection(axis: &[f64], v: f64) -> (usize, f64) {
        locate_with(axis, v, |axis, v| axis.partition_point(|&a| a <= v).saturating_sub(1).min(axis.len() - 2))
    }

    /// The axes of the default data, a plateau, uneven and short axes, and one whose points
    /// fall on bucket edges of rounded arithmetic.
    fn test_axes() -> Vec<Vec<f64>> {
        let data = crate::VehicleData::default_data().unwrap();
        vec![
            data.battery.ocv.x.clone(),
            data.battery.ocv.y.clone(),
            data.traction_machine.efficiency.x.clone(),
            data.traction_machine.efficiency.y.clone(),
            data.generator_machine.efficiency.x.clone(),
            data.engine.bsfc.x.clone(),
            data.engine.bsfc.y.clone(),
            data.engine.full_load.x.clone(),
            data.engine.drag.x.clone(),
            vec![0.0, 1.0, 1.0, 2.0],
            vec![0.0, 1e-9, 1.0, 1e6],
            vec![5.0],
            vec![],
            (0..40).map(|k| 0.1 * f64::from(k)).collect(),
        ]
    }

    /// Every breakpoint and its two neighbours, 5001 points from 1 below to 1 above the axis,
    /// NaN, ±∞ and −0.
    fn probes(points: &[f64]) -> Vec<f64> {
        let (lo, hi) = (points.first().copied().unwrap_or(0.0), points.last().copied().unwrap_or(1.0));
        let mut probes: Vec<f64> = points.iter().flat_map(|&a| [a, a.next_down(), a.next_up()]).collect();
        probes.extend((0..=5000).map(|k| lo - 1.0 + (hi - lo + 2.0) * f64::from(k) / 5000.0));
        probes.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0]);
        probes
    }

    #[test]
    fn counting_search_locates_as_the_bisection_did() {
        for axis in &test_axes() {
            for v in probes(axis) {
                let (i, f) = locate(axis, v);
                let (i_ref, f_ref) = locate_by_bisection(axis, v);
                assert_eq!((i, f.to_bits()), (i_ref, f_ref.to_bits()), "{axis:?} at {v}");
            }
        }
        assert_eq!(locate(&[0.0, 1.0, 1.0, 2.0], 1.0), (2, 0.0), "a plateau: its last point");
        // The ends, which the two share (`locate_with`): held, fraction 0 and 1.
        let axis = [1.0, 2.0, 4.0];
        for (v, at) in [(0.5, (0, 0.0)), (1.0, (0, 0.0)), (f64::NAN, (0, 0.0)), (4.0, (1, 1.0)), (9.0, (1, 1.0))] {
            assert_eq!(locate(&axis, v), at, "{v}");
        }
        assert_eq!(locate(&axis, 3.0), (1, 0.5));
        assert_eq!(locate(&[5.0], 7.0), (0, 0.0), "a single point");
    }

    /// Every probe of `counting_search_locates_as_the_bisection_did` on a prepared axis.
    #[test]
    fn prepared_axis_locates_as_the_search() {
        for points in &test_axes() {
            let axis = Axis::new(points);
            for v in probes(points) {
                let (i, f) = axis.locate(v);
                let (i_ref, f_ref) = locate(points, v);
                assert_eq!((i, f.to_bits()), (i_ref, f_ref.to_bits()), "{points:?} at {v}");
            }
        }
    }

    /// On a plateau the first point wins, NaN and the ends are held, and between points it
    /// is the straight line.
    #[test]
    fn interp_first_of_plateau_takes_the_plateau_s_first_point() {
        let (xs, ys) = ([0.0, 1.0, 1.0, 3.0], [10.0, 20.0, 40.0, 60.0]);
        assert_eq!(interp_first_of_plateau(&xs, &ys, 1.0), 20.0);
        assert_eq!(interp(&xs, &ys, 1.0), 40.0, "tables::interp takes the plateau's last point");
        assert_eq!(interp_first_of_plateau(&xs, &ys, 0.5), 15.0);
        assert_eq!(interp_first_of_plateau(&xs, &ys, 2.0), 50.0);
        assert_eq!(interp_first_of_plateau(&xs, &ys, f64::NAN), 10.0);
        assert_eq!((interp_first_of_plateau(&xs, &ys, -1.0), interp_first_of_plateau(&xs, &ys, 9.0)), (10.0, 60.0));
        assert_eq!(interp_first_of_plateau(&[], &[], 1.0), 0.0);
    }

    #[test]
    fn interp_is_the_curve_between_the_points_and_exact_at_the_ends() {
        let c = Curve { y: vec![0.3, 0.7, 0.1], ..curve() };
        for k in 1..300 {
            let x = 3.0 * f64::from(k) / 300.0;
            assert_eq!(interp(&c.x, &c.y, x).to_bits(), c.eval(x).to_bits(), "{x}");
        }
        assert_eq!(interp(&c.x, &c.y, 1.0), 0.7);
        assert_eq!(interp(&c.x, &c.y, -1.0), 0.3);
        assert_eq!(interp(&c.x, &c.y, f64::NAN), 0.3);
        assert_eq!(interp(&c.x, &c.y, 3.0), 0.1);
        assert_eq!(interp(&c.x, &c.y, 7.0), 0.1);
        // Curve::eval holds the end as 0.7 + (0.1 - 0.7), one bit off 0.1.
        assert_ne!(c.eval(7.0).to_bits(), 0.1f64.to_bits());
        assert!(interp(&[], &[], 1.0).is_nan());
        assert_eq!(interp(&[2.0], &[5.0], 1.0), 5.0);
        assert_eq!(interp(&[2.0], &[5.0], 3.0), 5.0);
    }

    #[test]
    fn grid_evaluates_as_the_map() {
        let data = crate::VehicleData::default_data().unwrap();
        let mut short = data.engine.bsfc.clone();
        short.z[3].truncate(5);
        short.z.pop();
        for map in [&data.traction_machine.efficiency, &data.engine.bsfc, &data.battery.r_diffusion, &short] {
            let grid = Grid2::new(map);
            let (x0, x1) = (map.x[0], map.x[map.x.len() - 1]);
            let (y0, y1) = (map.y[0], map.y[map.y.len() - 1]);
            for a in 0..=120 {
                for b in 0..=120 {
                    let x = x0 - 0.1 * (x1 - x0) + 1.2 * (x1 - x0) * f64::from(a) / 120.0;
                    let y = y0 - 0.1 * (y1 - y0) + 1.2 * (y1 - y0) * f64::from(b) / 120.0;
                    assert_eq!(grid.eval(x, y).to_bits(), map.eval(x, y).to_bits(), "({x}, {y})");
                }
            }
            for (&x, &y) in map.x.iter().zip(&map.y) {
                assert_eq!(grid.eval(x, y).to_bits(), map.eval(x, y).to_bits(), "breakpoint ({x}, {y})");
            }
            assert_eq!(grid.eval(f64::NAN, f64::INFINITY).to_bits(), map.eval(f64::NAN, f64::INFINITY).to_bits());
        }
        assert!(Grid2::new(&data.battery.ocv).same_axes(&Grid2::new(&data.battery.r_ohmic)));
        assert!(!Grid2::new(&data.battery.ocv).same_axes(&Grid2::new(&data.engine.bsfc)));
    }

    #[test]
    fn map_is_bilinear() {
        let m = Map2 {
            x_unit: "a".into(),
            y_unit: "b".into(),
            z_unit: "c".into(),
            source: "test".into(),
            x: vec![0.0, 2.0],
            y: vec![0.0, 1.0, 2.0],
            z: vec![vec![0.0, 1.0, 2.0], vec![2.0, 3.0, 4.0]],
        };
        // z = x + y on this grid, which bilinear interpolation reproduces exactly.
        for (x, y) in [(0.5, 0.5), (1.0, 1.5), (2.0, 2.0), (0.0, 0.0), (1.7, 0.2)] {
            assert!((m.eval(x, y) - (x + y)).abs() < 1e-12, "{x} {y}");
        }
        assert_eq!(m.eval(5.0, 5.0), 4.0, "held at the corner");
        let mut twin = m.clone();
        twin.z = vec![vec![5.0, 1.5, -2.0], vec![0.25, 3.0, 7.0]];
        assert!(m.same_axes(&twin));
        for (x, y) in [(0.5, 0.5), (1.0, 1.5), (-1.0, 0.3), (1.7, 9.0)] {
            let p = m.locate(x, y);
            assert_eq!(twin.eval_at(p).to_bits(), twin.eval(x, y).to_bits(), "{x} {y}");
        }
        assert!(m.check("k", "a", "b", "c", 0.0, 10.0).is_ok());
        let mut bad = m.clone();
        bad.z[1].pop();
        assert!(bad.check("k", "a", "b", "c", 0.0, 10.0).unwrap_err().0.contains("z row 1 has 2 values"));
    }
}
