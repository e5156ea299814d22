//! Dynamic programming over a known cycle (thesis §3.4.2, (3.81)–(3.88)).
//!
//! State: the SOC χ on a uniform grid of `grid` points in [SOC_min, SOC_max], and a second
//! state, the ICE's state in the previous step, when a start costs something — a start
//! penalty, or the start transients of the quasistatic model (`[pcs].start_time`,
//! `start_fuel_time`: in the step the ICE starts in, it delivers only after them). Without either the SOC is
//! the only state. The same structure carries a minimum on-time or any other discrete state. Control:
//! ζ ∈ {off, on}. Step: the profile's Δt.
//!
//! - Terminal cost (3.84): g_N(χ) = `final_penalty` · |χ − SOC_final|.
//! - Backward recursion (3.85): J_k(χ_i, s) = min_ζ { h_k(ζ) + Φ_k + [start penalty if
//!   s = off, ζ = on] + J_{k+1}(χ_i + f_k(χ_i, ζ), ζ) }, J_{k+1} interpolated linearly
//!   between grid points; h_k = fuel mass of the step; Φ_k = `infeasible_penalty` where the
//!   battery limits or the SOC window are crossed (the state then stays where it was).
//! - §3.4.3: everything that does not depend on χ (battery power and fuel per step and
//!   control) comes precalculated in the [`CycleProfile`]; U_oc and R_i are precalculated
//!   per grid node; the inner loop is one square root, one division and one interpolation
//!   per node and control (off, on, and with two layers the start), both layers in one pass.
//! - Speed (issue #13): per step the grid is cut into chunks of `CHUNK` (512) nodes; per chunk a
//!   branch-free loop gives every control's next SOC as a grid position, then a second loop
//!   interpolates J_{k+1} and takes the minimum over ζ for both layers and stores J_k (f64
//!   for the next step, f32 for the forward pass). On x86-64 CPUs with AVX2 (checked at run
//!   time) both loops run four nodes at a time, the interpolation with two plain loads where
//!   the four indices are consecutive and gathers otherwise; there is no FMA, so every
//!   operation rounds as in the portable code and J is the same bit for bit (unit test).
//!   From [`PARALLEL_NODES`] nodes per step the grid is split into a few parts per thread of
//!   the rayon pool; each node is computed by the same code from the same J_{k+1}, so the
//!   result does not depend on the thread count (`tests/dp_threads.rs`). The recursion's
//!   loop over the steps then runs on a thread of the pool, so each step's fork and join
//!   happen among the pool's threads. Every 16 blocks of
//!   64 steps one block runs serially and one in parallel, and the faster way runs until the
//!   next probe: on cores busy with other work, waiting for a delayed thread at every step
//!   costs more than the second thread saves.
//! - Forward pass: from the actual SOC_0 (off the grid), per step both controls are
//!   evaluated with the continuous SOC and the stored J_{k+1}; the cheaper one (ties: off)
//!   is ζ*(k), and the SOC follows the quasistatic model exactly, so the planned SOC and fuel
//!   are those of the model, not of the grid.
//!
//! Memory: J is kept for every step (f32, steps × layers × grid, 120 MB for 3646 × 4096 × 2;
//! at most [`MAX_COST_TO_GO`], 1 GiB), allocated once in [`DpSolver::new`]; the recursion allocates nothing.

use std::time::{Duration, Instant};

use hev_data::VehicleData;

use crate::error::PcsError;
use crate::quasistatic::{BatteryStep, CycleProfile, QuasistaticModel};

/// The optimisation problem's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct DpOptions {
    /// SOC grid points N_χ (≥ 2).
    pub grid: usize,
    /// Initial SOC χ_0 (within [SOC_min, SOC_max]).
    pub soc_init: f64,
    /// Final SOC target.
    pub soc_final: f64,
    /// The planned final SOC must be within ± this of the target.
    pub final_tolerance: f64,
    /// Terminal cost per unit of |χ_N − target| [kg].
    pub final_penalty: f64,
    /// Cost of an infeasible point [kg].
    pub infeasible_penalty: f64,
    /// Cost of an ICE start [kg]; > 0 adds the ICE state as a second DP state.
    pub start_penalty: f64,
    /// ICE state before the first step (matters with a start penalty).
    pub ice_initially_on: bool,
    /// Accept a plan whose final SOC stays above the target window (the lowest end the
    /// cycle allows, e.g. when even all-electric driving does not use the battery down to
    /// the target); false: that is an error.
    pub accept_higher_final_soc: bool,
}

impl DpOptions {
    /// The `[pcs]` defaults of `data`, starting at `soc_init`.
    pub fn from_data(data: &VehicleData, soc_init: f64) -> Self {
        let p = &data.pcs;
        DpOptions {
            grid: p.soc_grid.value as usize,
            soc_init,
            soc_final: p.soc_final.value,
            final_tolerance: p.final_soc_tolerance.value,
            final_penalty: p.final_soc_penalty.value,
            infeasible_penalty: p.infeasible_penalty.value,
            start_penalty: p.start_penalty.value,
            ice_initially_on: false,
            accept_higher_final_soc: false,
        }
    }
}

impl DpOptions {
    /// DP layers the problem needs: 2 (SOC and the ICE's previous state) when a start has a
    /// cost — a start penalty or the model's start transient — else 1.
    pub fn layers(&self, model: &QuasistaticModel) -> usize {
        if self.start_penalty > 0.0 || model.start_time > 0.0 || model.start_fuel_time > 0.0 {
            2
        } else {
            1
        }
    }
}

/// The optimal schedule and what it gives.
#[derive(Clone, Debug, PartialEq)]
pub struct PcsPlan {
    /// Step length [s].
    pub dt: f64,
    /// SOC grid points used.
    pub grid: usize,
    /// ζ*(k): ICE on in step k.
    pub schedule: Vec<bool>,
    /// Planned SOC at the start of each step and after the last (len = steps + 1).
    pub soc: Vec<f64>,
    /// Fuel of the schedule over the cycle [kg] (quasistatic model, exact SOC).
    pub fuel: f64,
    /// SOC at the end.
    pub final_soc: f64,
    /// Changes of the ICE state between consecutive steps.
    pub switches: usize,
    /// ICE starts (off → on, counting from the initial ICE state).
    pub starts: usize,
    /// The DP's own cost estimate J_0(χ_0) [kg] (interpolated on the grid).
    pub cost_estimate: f64,
    /// Wall time of the backward recursion and the forward pass.
    pub solve_time: Duration,
}

impl PcsPlan {
    /// The schedule as CSV: `time,pcs_ice_on,pcs_soc_plan` (time = step start; a last row
    /// at the end time carries the final SOC and the last step's ICE state).
    pub fn schedule_csv(&self) -> String {
        let mut s = String::from("time,pcs_ice_on,pcs_soc_plan\n");
        for (k, x) in self.soc.iter().enumerate() {
            let on = self.schedule.get(k).or(self.schedule.last()).copied().unwrap_or(false);
            s.push_str(&format!("{},{},{:.6}\n", k as f64 * self.dt, u8::from(on), x));
        }
        s
    }

    /// A one-object JSON summary.
    pub fn summary_json(&self, fuel_density: f64) -> String {
        format!(
            "{{\"steps\": {}, \"dt\": {}, \"grid\": {}, \"fuel_kg\": {:.6}, \"fuel_l\": {:.6}, \"final_soc\": {:.6}, \
             \"ice_switches\": {}, \"ice_starts\": {}, \"ice_on_steps\": {}, \"cost_estimate_kg\": {:.6}, \
             \"solve_time_s\": {:.6}}}\n",
            self.schedule.len(),
            self.dt,
            self.grid,
            self.fuel,
            self.fuel / fuel_density * 1e3,
            self.final_soc,
            self.switches,
            self.starts,
            self.schedule.iter().filter(|&&on| on).count(),
            self.cost_estimate,
            self.solve_time.as_secs_f64()
        )
    }
}

/// Linear interpolation on a uniform grid starting at `x0` with spacing 1/`inv_dx`, held
/// at the ends.
#[inline(always)]
fn interp<T: Copy + Into<f64>>(row: &[T], x0: f64, inv_dx: f64, x: f64) -> f64 {
    let n = row.len();
    let u = ((x - x0) * inv_dx).max(0.0);
    let i = (u as usize).min(n - 2);
    let f = (u - i as f64).min(1.0);
    let (a, b): (f64, f64) = (row[i].into(), row[i + 1].into());
    a + f * (b - a)
}

/// Largest cost-to-go table [f32 elements] a workspace allocates (1 GiB).
pub const MAX_COST_TO_GO: usize = 1 << 28;

/// Nodes per chunk of the recursion (its grid positions fit the L1 cache).
const CHUNK: usize = 512;

/// From this many nodes per step (grid × layers) the recursion runs on the rayon thread
/// pool; below, the synchronisation per step costs more than it saves.
pub const PARALLEL_NODES: usize = 2048;

/// Parts of a step's grid per thread of the pool in the parallel recursion: a few, so that
/// a thread the machine delays is balanced by work stealing, each still many chunks long.
const PARTS_PER_THREAD: usize = 2;

/// The SOC grid nodes and their circuit values (U_oc, U_oc², 4 R_i).
struct Nodes<'a> {
    soc: &'a [f64],
    u: &'a [f64],
    u2: &'a [f64],
    r4: &'a [f64],
}

/// The SOC window and the battery's current limits, as the recursion uses them.
struct Limits {
    x0: f64,
    x1: f64,
    inv_dx: f64,
    /// Δt / Q: SOC change per ampere.
    k_soc: f64,
    i_lo: f64,
    i_hi: f64,
    x_lo: f64,
    x_hi: f64,
    /// Use the AVX2 kernel where the CPU has it (false: the portable code only; the tests
    /// compare the two).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    vector: bool,
}

/// What one step of the profile gives the recursion: battery power and fuel per control,
/// whether the power limits allow each, the infeasibility cost Φ and the start penalty.
struct StepData {
    p_off: f64,
    p_on: f64,
    p_start: f64,
    fuel_on: f64,
    fuel_start: f64,
    off_ok: bool,
    on_ok: bool,
    start_ok: bool,
    phi: f64,
    pen: f64,
    /// From ICE on (layer 1) the ICE may stop in this step (the HCU executes a scheduled
    /// stop only below `StepPoint::stop_refused`'s threshold); false: it keeps running.
    stop_ok: bool,
}

/// Grid positions of the next SOC (3.101), (3.102) for the nodes `start..start + out.len()`
/// under the battery power `p`, in the cancellation-free form I = 2P / (U + √(U² − 4 R P)),
/// or −1 where the combination is infeasible (all −1 without a square root when the power
/// itself is not allowed). Branch-free, so the loop vectorises.
#[inline(always)]
fn positions(nodes: &Nodes, lim: &Limits, p: f64, ok: bool, hold_at_max: bool, start: usize, out: &mut [f64]) {
    if !ok {
        out.fill(-1.0);
        return;
    }
    let end = start + out.len();
    let (soc, u, u2, r4) = (&nodes.soc[start..end], &nodes.u[start..end], &nodes.u2[start..end], &nodes.r4[start..end]);
    for (i, o) in out.iter_mut().enumerate() {
        let disc = u2[i] - r4[i] * p;
        let cur = 2.0 * p / (u[i] + disc.max(0.0).sqrt());
        let raw = soc[i] - cur * lim.k_soc;
        let nx = if hold_at_max { raw.min(lim.x1) } else { raw };
        let feasible = (disc >= 0.0) & (cur <= lim.i_hi) & (cur >= lim.i_lo) & (nx >= lim.x_lo) & (nx <= lim.x_hi);
        *o = if feasible { ((nx - lim.x0) * lim.inv_dx).max(0.0) } else { -1.0 };
    }
}

/// J_{k+1} at a grid position (linear between nodes), or Φ + J_{k+1}(χ_i) where the
/// position is infeasible (−1: the state stays where it was). Branch-free (both values are
/// computed, one is selected), so the loops over the nodes vectorise with gathers.
#[inline(always)]
fn cost_at(row: &[f64], pos: f64, i: usize, phi: f64) -> f64 {
    let last = row.len() - 2;
    // pos < the grid size ≤ MAX_COST_TO_GO < 2^31: the i32 conversion is exact.
    let j = ((pos.max(0.0) as i32) as usize).min(last);
    let f = (pos - j as f64).min(1.0);
    let (a, b) = (row[j], row[j + 1]);
    let v = a + f * (b - a);
    if pos >= 0.0 {
        v
    } else {
        phi + row[i]
    }
}

/// One step of the recursion (3.85) for the nodes `start..start + out.cost0.len()`: J_k of
/// layer 0 (ICE off before) and, with two layers, of layer 1 (ICE on before) into `out`,
/// from J_{k+1} in `next` (layer-major, `g` nodes per layer). `scratch` holds the grid
/// positions (at least 3 × the chunk's nodes, reused across calls).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn recursion_chunk_body(
    nodes: &Nodes,
    lim: &Limits,
    s: &StepData,
    next: &[f64],
    start: usize,
    out: &mut CostToGoRows,
    g: usize,
    layers: usize,
    scratch: &mut [f64],
) {
    let m = out.cost0.len();
    let (pos_off, rest) = scratch.split_at_mut(m);
    let (pos_on, rest) = rest.split_at_mut(m);
    let pos_start = &mut rest[..m];
    positions(nodes, lim, s.p_off, s.off_ok, true, start, pos_off);
    positions(nodes, lim, s.p_on, s.on_ok, false, start, pos_on);
    if layers == 2 {
        positions(nodes, lim, s.p_start, s.start_ok, false, start, pos_start);
    }
    let pos = Positions { off: pos_off, on: pos_on, start: pos_start };
    costs(s, next, start, &pos, out, g, layers, 0);
}

/// The grid positions of one chunk's nodes per control.
struct Positions<'a> {
    off: &'a [f64],
    on: &'a [f64],
    start: &'a [f64],
}

/// The minimum over ζ (3.85) for the chunk's nodes `from..` (scalar): J_k of layer 0 into
/// `out`'s layer 0, of layer 1 into its layer 1.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn costs(
    s: &StepData,
    next: &[f64],
    start: usize,
    pos: &Positions,
    out: &mut CostToGoRows,
    g: usize,
    layers: usize,
    from: usize,
) {
    let m = out.cost0.len();
    let next_off = &next[0..g];
    let next_on = &next[(layers - 1) * g..layers * g];
    if layers == 1 {
        for c in from..m {
            let i = start + c;
            let c_off = cost_at(next_off, pos.off[c], i, s.phi);
            let c_on = s.fuel_on + cost_at(next_on, pos.on[c], i, s.phi);
            let j = c_off.min(c_on);
            (out.cost0[c], out.j0[c]) = (j, j as f32);
        }
    } else {
        for c in from..m {
            let i = start + c;
            let c_off = cost_at(next_off, pos.off[c], i, s.phi);
            let c_on = s.fuel_on + cost_at(next_on, pos.on[c], i, s.phi);
            // Layer 0: the ICE was off, "on" is a start; layer 1: it was running.
            let c_start = s.fuel_start + cost_at(next_on, pos.start[c], i, s.phi);
            let j0 = c_off.min(c_start + s.pen);
            let j1 = if s.stop_ok { c_off.min(c_on) } else { c_on };
            (out.cost0[c], out.j0[c]) = (j0, j0 as f32);
            (out.cost1[c], out.j1[c]) = (j1, j1 as f32);
        }
    }
}

/// [`recursion_chunk_body`] for AVX2: the grid positions by the same (auto-vectorised)
/// loop, the interpolation of J_{k+1} and the minimum over ζ four nodes at a time with
/// gathers ([`costs_avx2`]), the remainder by [`costs`]. No FMA: every operation rounds as
/// in the scalar code, so the result is the same bit for bit.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn recursion_chunk_avx2(
    nodes: &Nodes,
    lim: &Limits,
    s: &StepData,
    next: &[f64],
    start: usize,
    out: &mut CostToGoRows,
    g: usize,
    layers: usize,
    scratch: &mut [f64],
) {
    let m = out.cost0.len();
    let (pos_off, rest) = scratch.split_at_mut(m);
    let (pos_on, rest) = rest.split_at_mut(m);
    let pos_start = &mut rest[..m];
    positions(nodes, lim, s.p_off, s.off_ok, true, start, pos_off);
    positions(nodes, lim, s.p_on, s.on_ok, false, start, pos_on);
    if layers == 2 {
        positions(nodes, lim, s.p_start, s.start_ok, false, start, pos_start);
    }
    let pos = Positions { off: pos_off, on: pos_on, start: pos_start };
    let done = costs_avx2(s, next, start, &pos, out, g, layers);
    costs(s, next, start, &pos, out, g, layers, done);
}

/// [`cost_at`] for four consecutive nodes `i..i + 4` with AVX2: the same operations in the
/// same order (truncation to i32, clamp, min, one multiply and two additions), the two
/// neighbours of each position by gathers. The index is clamped to [0, g − 2] whatever the
/// position, so the gathers stay inside `row`.
///
/// # Safety
/// AVX2; `row.len() ≥ 2`; `i + 4 ≤ row.len()`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn cost_at_x4(
    row: &[f64],
    pos: std::arch::x86_64::__m256d,
    i: usize,
    phi: std::arch::x86_64::__m256d,
) -> std::arch::x86_64::__m256d {
    use std::arch::x86_64::*;
    let zero = _mm256_setzero_pd();
    let last = _mm_set1_epi32((row.len() - 2) as i32);
    let j = _mm_min_epi32(_mm_max_epi32(_mm256_cvttpd_epi32(_mm256_max_pd(pos, zero)), _mm_setzero_si128()), last);
    let f = _mm256_min_pd(_mm256_sub_pd(pos, _mm256_cvtepi32_pd(j)), _mm256_set1_pd(1.0));
    // The next SOC moves by about the same amount at neighbouring nodes, so the four
    // indices are mostly consecutive: then two plain loads give the same values as the
    // gathers.
    let j0 = _mm_cvtsi128_si32(j);
    let consecutive =
        _mm_movemask_epi8(_mm_cmpeq_epi32(j, _mm_add_epi32(_mm_set1_epi32(j0), _mm_setr_epi32(0, 1, 2, 3))));
    let (a, b) = if consecutive == 0xffff && (j0 as usize) + 5 <= row.len() {
        let p = row.as_ptr().add(j0 as usize);
        (_mm256_loadu_pd(p), _mm256_loadu_pd(p.add(1)))
    } else {
        (_mm256_i32gather_pd::<8>(row.as_ptr(), j), _mm256_i32gather_pd::<8>(row.as_ptr().add(1), j))
    };
    let v = _mm256_add_pd(a, _mm256_mul_pd(f, _mm256_sub_pd(b, a)));
    let hold = _mm256_add_pd(phi, _mm256_loadu_pd(row.as_ptr().add(i)));
    let feasible = _mm256_cmp_pd::<_CMP_GE_OQ>(pos, zero);
    _mm256_blendv_pd(hold, v, feasible)
}

/// [`costs`] four nodes at a time with AVX2 for the chunk's first ⌊m/4⌋·4 nodes; returns
/// how many it did.
///
/// # Safety
/// AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn costs_avx2(
    s: &StepData,
    next: &[f64],
    start: usize,
    pos: &Positions,
    out: &mut CostToGoRows,
    g: usize,
    layers: usize,
) -> usize {
    use std::arch::x86_64::*;
    let m = out.cost0.len();
    let done = m - m % 4;
    let next_off = &next[0..g];
    let next_on = &next[(layers - 1) * g..layers * g];
    let fits = |v: &[f64]| v.len() >= m;
    if !(start + m <= g
        && g >= 2
        && fits(pos.off)
        && fits(pos.on)
        && out.j0.len() >= m
        && (layers == 1 || fits(pos.start) && fits(out.cost1) && out.j1.len() >= m))
    {
        return 0;
    }
    let phi = _mm256_set1_pd(s.phi);
    let fuel_on = _mm256_set1_pd(s.fuel_on);
    let fuel_start = _mm256_set1_pd(s.fuel_start);
    let pen = _mm256_set1_pd(s.pen);
    // Rust's f64::min returns the other operand only for NaN, which never occurs here; for
    // equal operands both forms give the same number.
    for c in (0..done).step_by(4) {
        let i = start + c;
        let c_off = cost_at_x4(next_off, _mm256_loadu_pd(pos.off.as_ptr().add(c)), i, phi);
        let c_on = _mm256_add_pd(fuel_on, cost_at_x4(next_on, _mm256_loadu_pd(pos.on.as_ptr().add(c)), i, phi));
        if layers == 1 {
            let j = _mm256_min_pd(c_off, c_on);
            _mm256_storeu_pd(out.cost0.as_mut_ptr().add(c), j);
            _mm_storeu_ps(out.j0.as_mut_ptr().add(c), _mm256_cvtpd_ps(j));
        } else {
            let c_start =
                _mm256_add_pd(fuel_start, cost_at_x4(next_on, _mm256_loadu_pd(pos.start.as_ptr().add(c)), i, phi));
            let j0 = _mm256_min_pd(c_off, _mm256_add_pd(c_start, pen));
            let j1 = if s.stop_ok { _mm256_min_pd(c_off, c_on) } else { c_on };
            _mm256_storeu_pd(out.cost0.as_mut_ptr().add(c), j0);
            _mm256_storeu_pd(out.cost1.as_mut_ptr().add(c), j1);
            _mm_storeu_ps(out.j0.as_mut_ptr().add(c), _mm256_cvtpd_ps(j0));
            _mm_storeu_ps(out.j1.as_mut_ptr().add(c), _mm256_cvtpd_ps(j1));
        }
    }
    done
}

/// [`recursion_chunk_body`] with the widest vector unit the CPU has.
#[allow(clippy::too_many_arguments)]
fn recursion_chunk(
    nodes: &Nodes,
    lim: &Limits,
    s: &StepData,
    next: &[f64],
    start: usize,
    out: &mut CostToGoRows,
    g: usize,
    layers: usize,
    scratch: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if lim.vector && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked on the line above).
        return unsafe { recursion_chunk_avx2(nodes, lim, s, next, start, out, g, layers, scratch) };
    }
    recursion_chunk_body(nodes, lim, s, next, start, out, g, layers, scratch)
}

/// Where one part of a step's recursion writes J_k: the f64 values the next step reads
/// (`cost0`, `cost1`) and the stored f32 rows (`j0`, `j1`), per layer; layer 1's are empty
/// with one layer.
struct CostToGoRows<'a> {
    cost0: &'a mut [f64],
    cost1: &'a mut [f64],
    j0: &'a mut [f32],
    j1: &'a mut [f32],
}

/// The recursion (3.85) of one step for the nodes `start..start + out.cost0.len()`, in
/// chunks of [`CHUNK`] nodes ([`recursion_chunk`]); `scratch` holds one chunk's grid
/// positions (3 × min(CHUNK, nodes)).
#[allow(clippy::too_many_arguments)]
fn recursion_part(
    nodes: &Nodes,
    lim: &Limits,
    s: &StepData,
    next: &[f64],
    start: usize,
    out: CostToGoRows,
    g: usize,
    layers: usize,
    scratch: &mut [f64],
) {
    let m = out.cost0.len();
    let mut a = 0;
    while a < m {
        let b = (a + CHUNK).min(m);
        let mut chunk = CostToGoRows {
            cost0: &mut out.cost0[a..b],
            cost1: if layers == 2 { &mut out.cost1[a..b] } else { &mut [] },
            j0: &mut out.j0[a..b],
            j1: if layers == 2 { &mut out.j1[a..b] } else { &mut [] },
        };
        recursion_chunk(nodes, lim, s, next, start + a, &mut chunk, g, layers, scratch);
        a = b;
    }
}

/// Steps per block of the serial/parallel choice of the recursion.
const PROBE_BLOCK: usize = 64;

/// Blocks between two probes (the first two blocks of each period are the probe).
const PROBE_PERIOD: usize = 16;

/// Chooses per block of [`PROBE_BLOCK`] steps whether the recursion runs serially or on the
/// thread pool: every [`PROBE_PERIOD`] blocks one block runs serially and one in parallel,
/// timed, and the faster way runs the blocks up to the next probe. On a machine whose cores
/// are busy with other work, waiting for a delayed thread at every step costs more than the
/// second thread saves. Both ways give the same numbers, so the choice (which depends on the
/// machine's load) does not change the result.
struct ModeProbe {
    enabled: bool,
    /// Wall time of the last serial and parallel probe block.
    times: [Duration; 2],
    block_start: Instant,
    current: bool,
}

impl ModeProbe {
    fn new(enabled: bool) -> Self {
        ModeProbe { enabled, times: [Duration::ZERO; 2], block_start: Instant::now(), current: false }
    }

    /// Whether the `i`-th step of the recursion (in the order computed) runs in parallel.
    fn parallel(&mut self, i: usize) -> bool {
        if !self.enabled {
            return false;
        }
        if i % PROBE_BLOCK == 0 {
            let block = i / PROBE_BLOCK;
            if block > 0 && (block - 1) % PROBE_PERIOD < 2 {
                self.times[(block - 1) % PROBE_PERIOD] = self.block_start.elapsed();
            }
            self.block_start = Instant::now();
            self.current = match block % PROBE_PERIOD {
                0 => false,
                1 => true,
                _ => self.times[1] < self.times[0],
            };
        }
        self.current
    }
}

/// Workspace of the solver: allocated once for a number of steps and grid points.
#[derive(Clone, Debug)]
pub struct DpSolver {
    steps: usize,
    grid: usize,
    layers: usize,
    /// J_k for k = 0..=steps: index (k · layers + l) · grid + i.
    j: Vec<f32>,
    next: Vec<f64>,
    cur: Vec<f64>,
    node_soc: Vec<f64>,
    node_u: Vec<f64>,
    node_u2: Vec<f64>,
    node_r: Vec<f64>,
    /// Grid positions of one chunk of the serial recursion (3 controls).
    scratch: Vec<f64>,
    /// Start penalty of the last backward recursion [kg] (`None`: not solved yet).
    solved_penalty: Option<f64>,
    /// SOC grid of the last backward recursion: first node and 1 / spacing.
    x0: f64,
    inv_dx: f64,
    /// The recursion may use the CPU's vector extensions (AVX2); false only in tests.
    vector: bool,
}

impl DpSolver {
    /// A workspace for `steps` steps, `grid` SOC points and `layers` (1: SOC only; 2: SOC
    /// and the previous ICE state).
    pub fn new(steps: usize, grid: usize, layers: usize) -> Result<Self, PcsError> {
        if grid < 2 {
            return Err(PcsError::InvalidArgument(format!("grid = {grid}: the SOC grid needs at least 2 points")));
        }
        if !(1..=2).contains(&layers) || steps == 0 {
            return Err(PcsError::InvalidArgument(format!("steps = {steps}, layers = {layers}")));
        }
        // At most 1 GiB of cost-to-go (2^28 f32), and the allocation itself may fail
        // cleanly: an FMU must not abort its host on a large `pcs_soc_grid`.
        let size = (steps + 1).checked_mul(layers * grid).filter(|&s| s <= MAX_COST_TO_GO);
        let Some(size) = size else {
            return Err(PcsError::InvalidArgument(format!(
                "{steps} steps × {grid} SOC points × {layers} layer(s) needs more than 1 GiB of cost-to-go \
                 (use fewer SOC points or a longer step)"
            )));
        };
        let mut j = Vec::new();
        j.try_reserve_exact(size).map_err(|e| {
            PcsError::InvalidArgument(format!("cannot allocate the cost-to-go ({} MiB): {e}", (size * 4) >> 20))
        })?;
        j.resize(size, 0.0);
        Ok(DpSolver {
            steps,
            grid,
            layers,
            j,
            next: vec![0.0; layers * grid],
            cur: vec![0.0; layers * grid],
            node_soc: vec![0.0; grid],
            node_u: vec![0.0; grid],
            node_u2: vec![0.0; grid],
            node_r: vec![0.0; grid],
            scratch: vec![0.0; 3 * CHUNK.min(grid)],
            solved_penalty: None,
            x0: 0.0,
            inv_dx: 1.0,
            vector: true,
        })
    }

    /// Steps of the problem this workspace holds.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The stored cost-to-go J_k on the grid nodes (f32, `grid` values from SOC_min to
    /// SOC_max) of step `k` (0..=steps), for the ICE off (`ice_was_on` false) or on in the
    /// step before (with one layer both are the same row); `None` before
    /// [`Self::backward`] or for `k` out of range.
    pub fn cost_to_go(&self, k: usize, ice_was_on: bool) -> Option<&[f32]> {
        self.solved_penalty?;
        let l = usize::from(ice_was_on && self.layers == 2);
        let base = (k.checked_mul(self.layers)? + l) * self.grid;
        self.j.get(base..base + self.grid)
    }

    /// Solves the problem of `options` over `profile` (whose length must be this
    /// workspace's steps): [`Self::backward`], then [`Self::forward`] from `soc_init`.
    pub fn solve(
        &mut self,
        model: &QuasistaticModel,
        profile: &CycleProfile,
        options: &DpOptions,
    ) -> Result<PcsPlan, PcsError> {
        let started = Instant::now();
        self.backward(model, profile, options)?;
        let mut plan = self.forward(model, profile, options)?;
        plan.solve_time = started.elapsed();
        Ok(plan)
    }

    /// The backward recursion (3.84)–(3.85): the cost-to-go J_k(χ) of every step and grid
    /// node. It does not depend on `options.soc_init`, so one recursion serves every
    /// initial SOC ([`Self::forward`]) and the run-time policy ([`Self::decide`]).
    pub fn backward(
        &mut self,
        model: &QuasistaticModel,
        profile: &CycleProfile,
        options: &DpOptions,
    ) -> Result<(), PcsError> {
        self.solved_penalty = None;
        check_options(model, options)?;
        let layers_needed = options.layers(model);
        if profile.len() != self.steps || options.grid != self.grid || layers_needed != self.layers {
            return Err(PcsError::InvalidArgument(format!(
                "workspace for {} steps × {} points × {} layers, problem has {} × {} × {}",
                self.steps,
                self.grid,
                self.layers,
                profile.len(),
                options.grid,
                layers_needed
            )));
        }
        let (n, g, layers) = (self.steps, self.grid, self.layers);
        let (x0, x1) = (model.soc_min, model.soc_max);
        let dx = (x1 - x0) / (g - 1) as f64;
        let inv_dx = 1.0 / dx;
        let dt = profile.dt;
        (self.x0, self.inv_dx) = (x0, inv_dx);
        for i in 0..g {
            let x = if i + 1 == g { x1 } else { x0 + dx * i as f64 };
            let (u, r) = model.circuit(x);
            self.node_soc[i] = x;
            self.node_u[i] = u;
            self.node_r[i] = r;
        }
        // (3.84): terminal cost.
        for l in 0..layers {
            for i in 0..g {
                let c = options.final_penalty * (self.node_soc[i] - options.soc_final).abs();
                self.next[l * g + i] = c;
                self.j[(n * layers + l) * g + i] = c as f32;
            }
        }
        let k_soc = dt / model.capacity();
        // (3.85): backward recursion. Per node: U², 4 R_i and U precalculated; the power
        // limits do not depend on the SOC and are checked once per step.
        for i in 0..g {
            self.node_r[i] *= 4.0;
            self.node_u2[i] = self.node_u[i] * self.node_u[i];
        }
        let nodes = Nodes { soc: &self.node_soc, u: &self.node_u, u2: &self.node_u2, r4: &self.node_r };
        let limits = Limits {
            x0,
            x1,
            inv_dx,
            k_soc,
            i_lo: model.i_charge_max,
            i_hi: model.i_discharge_max,
            x_lo: x0 - 1e-12,
            x_hi: x1 + 1e-12,
            vector: self.vector,
        };
        // Every node is independent given J_{k+1}: the parts give the same numbers whichever
        // thread computes them, so the result does not depend on the thread count.
        let threads = if g * layers >= PARALLEL_NODES { rayon::current_num_threads() } else { 1 };
        let part = if threads > 1 { g.div_ceil(PARTS_PER_THREAD * threads).next_multiple_of(4) } else { g };
        let part_scratch = 3 * CHUNK.min(part);
        let serial_scratch = 3 * CHUNK.min(g);
        let parts = g.div_ceil(part);
        let scratch_len = (parts * part_scratch).max(serial_scratch);
        if self.scratch.len() < scratch_len {
            self.scratch.resize(scratch_len, 0.0);
        }
        let mut recursion = || {
            let mut mode = ModeProbe::new(parts > 1);
            for k in (0..n).rev() {
                let parallel = mode.parallel(n - 1 - k);
                let s = &profile.steps[k];
                let power_ok = |p: f64| p <= model.p_discharge_max && p >= model.p_charge_max - 1e-6;
                let step = StepData {
                    p_off: s.p_bat_off,
                    p_on: s.p_bat_on,
                    p_start: s.p_bat_start,
                    fuel_on: s.fuel_on,
                    fuel_start: s.fuel_start,
                    off_ok: power_ok(s.p_bat_off) && !s.ice_required,
                    on_ok: power_ok(s.p_bat_on),
                    start_ok: power_ok(s.p_bat_start),
                    phi: options.infeasible_penalty,
                    pen: options.start_penalty,
                    stop_ok: !s.stop_refused,
                };
                let next = &self.next[..];
                let (cur0, cur1) = self.cur.split_at_mut(g);
                let base = k * layers * g;
                let (j0, j1) = self.j[base..base + layers * g].split_at_mut(g);
                let task = |p: usize, out: CostToGoRows, scratch: &mut [f64]| {
                    recursion_part(&nodes, &limits, &step, next, p * part, out, g, layers, scratch)
                };
                if !parallel {
                    task(0, CostToGoRows { cost0: cur0, cost1: cur1, j0, j1 }, &mut self.scratch[..serial_scratch]);
                } else {
                    use rayon::prelude::*;
                    let scratch = self.scratch.par_chunks_mut(part_scratch);
                    if layers == 1 {
                        cur0.par_chunks_mut(part).zip(j0.par_chunks_mut(part)).zip(scratch).enumerate().for_each(
                            |(p, ((cost0, j0), scratch))| {
                                task(p, CostToGoRows { cost0, cost1: &mut [], j0, j1: &mut [] }, scratch)
                            },
                        );
                    } else {
                        cur0.par_chunks_mut(part)
                            .zip(cur1.par_chunks_mut(part))
                            .zip(j0.par_chunks_mut(part))
                            .zip(j1.par_chunks_mut(part))
                            .zip(scratch)
                            .enumerate()
                            .for_each(|(p, ((((cost0, cost1), j0), j1), scratch))| {
                                task(p, CostToGoRows { cost0, cost1, j0, j1 }, scratch)
                            });
                    }
                }
                std::mem::swap(&mut self.next, &mut self.cur);
            }
        };
        // With parts, the whole loop runs on a thread of the pool: each step's fork and join
        // then happen among the pool's threads (the idle one steals a part), instead of the
        // calling thread handing every step to the pool and sleeping until it is done, a
        // wake-up per step that cost more than the second thread saved (issue #13: 3646 ×
        // 4096 with two layers 91–116 ms before, 64–70 ms after, on two cores).
        if parts > 1 {
            rayon::scope(|_| recursion());
        } else {
            recursion();
        }
        let pen = options.start_penalty;
        self.solved_penalty = Some(pen);
        Ok(())
    }

    /// The optimal control in step `k` at the actual SOC `soc` (off the grid), the ICE
    /// having been on in the step before (`prev_on`): both controls are evaluated with the
    /// quasistatic model from the continuous SOC and J_{k+1} interpolated; the cheaper wins
    /// (ties: off). This is the DP's feedback policy ζ*(k, χ); the forward pass and the
    /// HCU at run time both use it. Errors: not solved yet, `k` out of range, or neither
    /// control keeps the battery within its limits.
    pub fn decide(
        &self,
        model: &QuasistaticModel,
        profile: &CycleProfile,
        k: usize,
        soc: f64,
        prev_on: bool,
    ) -> Result<Decision, PcsError> {
        let Some(pen) = self.solved_penalty else {
            return Err(PcsError::InvalidArgument("the backward recursion has not been run".into()));
        };
        let (Some(s), true) = (profile.steps.get(k), profile.len() == self.steps) else {
            return Err(PcsError::InvalidArgument(format!("step {k} of a {}-step problem", self.steps)));
        };
        let (g, layers) = (self.grid, self.layers);
        let layer_of = |on: bool| if layers == 2 && on { 1 } else { 0 };
        let row = |on: bool| {
            let base = ((k + 1) * layers + layer_of(on)) * g;
            &self.j[base..base + g]
        };
        let (u, r) = model.circuit(soc);
        // With one layer there is no start transient (DpOptions::layers): start = on.
        let (p_on, fuel_on) = s.with_ice(true, prev_on || layers == 1);
        let off = model.battery_step(soc, u, r, s.p_bat_off, profile.dt, false);
        let on = model.battery_step(soc, u, r, p_on, profile.dt, true);
        let off = if s.ice_required {
            BatteryStep::Infeasible("TC1 starts the ICE (EM power)")
        } else if layers == 2 && prev_on && s.stop_refused && matches!(on, BatteryStep::Ok { .. }) {
            // The HCU keeps a running ICE on at this EM power (ccu::scheduled_stop); only when
            // running is itself infeasible is off left to the battery's verdict.
            BatteryStep::Infeasible("the HCU does not stop a running ICE at this EM power")
        } else {
            off
        };
        let c_off = match off {
            BatteryStep::Ok { soc, .. } => Some((interp(row(false), self.x0, self.inv_dx, soc), soc)),
            BatteryStep::Infeasible(_) => None,
        };
        let c_on = match on {
            BatteryStep::Ok { soc, .. } => {
                let start = if prev_on || layers == 1 { 0.0 } else { pen };
                Some((fuel_on + start + interp(row(true), self.x0, self.inv_dx, soc), soc))
            }
            BatteryStep::Infeasible(_) => None,
        };
        match (c_off, c_on) {
            (Some((a, x)), Some((b, y))) => Ok(if b < a {
                Decision { ice_on: true, next_soc: y, fuel: fuel_on }
            } else {
                Decision { ice_on: false, next_soc: x, fuel: 0.0 }
            }),
            (Some((_, x)), None) => Ok(Decision { ice_on: false, next_soc: x, fuel: 0.0 }),
            (None, Some((_, y))) => Ok(Decision { ice_on: true, next_soc: y, fuel: fuel_on }),
            (None, None) => {
                let why = |b: BatteryStep| match b {
                    BatteryStep::Infeasible(w) => w,
                    BatteryStep::Ok { .. } => "",
                };
                // The power the ICE-on branch was tested with: in a starting step it carries
                // the start transient (cranking), not the running charge power.
                let starting = if prev_on || layers == 1 { "" } else { " in the starting step" };
                Err(PcsError::Infeasible(format!(
                    "at t = {} s (step {k}) with SOC {soc:.4} neither ICE off ({}, {:.1} kW) nor on ({}, {:.1} kW{starting}) \
                     keeps the battery within its limits",
                    s.t,
                    why(off),
                    s.p_bat_off / 1e3,
                    why(on),
                    p_on / 1e3
                )))
            }
        }
    }

    /// The forward pass from `options.soc_init` after [`Self::backward`]: ζ*(k) by
    /// [`Self::decide`], the SOC following the quasistatic model exactly, so the planned SOC
    /// and fuel are those of the model, not of the grid. Errors when the final SOC misses
    /// the target window (see [`DpOptions::accept_higher_final_soc`]).
    pub fn forward(
        &self,
        model: &QuasistaticModel,
        profile: &CycleProfile,
        options: &DpOptions,
    ) -> Result<PcsPlan, PcsError> {
        let started = Instant::now();
        check_options(model, options)?;
        if self.solved_penalty != Some(options.start_penalty) {
            return Err(PcsError::InvalidArgument(
                "forward pass with other options than the backward recursion".into(),
            ));
        }
        let (n, g, layers) = (self.steps, self.grid, self.layers);
        let mut schedule = Vec::with_capacity(n);
        let mut soc = Vec::with_capacity(n + 1);
        let mut x = options.soc_init;
        let mut prev_on = options.ice_initially_on;
        let mut fuel = 0.0;
        let cost_estimate = {
            let l = if layers == 2 && prev_on { 1 } else { 0 };
            interp(&self.j[l * g..(l + 1) * g], self.x0, self.inv_dx, x)
        };
        for k in 0..profile.len() {
            soc.push(x);
            let d = self.decide(model, profile, k, x, prev_on)?;
            x = d.next_soc;
            fuel += d.fuel;
            schedule.push(d.ice_on);
            prev_on = d.ice_on;
        }
        soc.push(x);
        let solve_time = started.elapsed();
        let above_ok = options.accept_higher_final_soc && x > options.soc_final;
        if (x - options.soc_final).abs() > options.final_tolerance && !above_ok {
            return Err(final_soc_error(model, profile, options, x));
        }
        let switches = schedule.windows(2).filter(|w| w[0] != w[1]).count();
        let mut starts = 0;
        let mut before = options.ice_initially_on;
        for &on in &schedule {
            if on && !before {
                starts += 1;
            }
            before = on;
        }
        Ok(PcsPlan {
            dt: profile.dt,
            grid: g,
            schedule,
            soc,
            fuel,
            final_soc: x,
            switches,
            starts,
            cost_estimate,
            solve_time,
        })
    }
}

/// One decision of the DP policy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision {
    /// ζ: the ICE on in this step.
    pub ice_on: bool,
    /// SOC at the end of the step by the quasistatic model.
    pub next_soc: f64,
    /// Fuel of the step [kg] (with the start transient if the ICE starts in it).
    pub fuel: f64,
}

fn check_options(model: &QuasistaticModel, o: &DpOptions) -> Result<(), PcsError> {
    let (lo, hi) = (model.soc_min, model.soc_max);
    let bad = |m: String| Err(PcsError::InvalidArgument(m));
    if !(o.soc_init.is_finite() && o.soc_init >= lo && o.soc_init <= hi) {
        return bad(format!("soc_init = {} is outside [SOC_min, SOC_max] = [{lo}, {hi}]", o.soc_init));
    }
    if !(o.soc_final.is_finite() && o.soc_final >= lo && o.soc_final <= hi) {
        return bad(format!("soc_final = {} is outside [SOC_min, SOC_max] = [{lo}, {hi}]", o.soc_final));
    }
    for (name, v) in [
        ("final_tolerance", o.final_tolerance),
        ("final_penalty", o.final_penalty),
        ("infeasible_penalty", o.infeasible_penalty),
        ("start_penalty", o.start_penalty),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return bad(format!("{name} = {v} must be finite and ≥ 0"));
        }
    }
    Ok(())
}

/// Explains a missed final SOC: the two extreme schedules show which side is unreachable.
fn final_soc_error(model: &QuasistaticModel, profile: &CycleProfile, o: &DpOptions, reached: f64) -> PcsError {
    let n = profile.len();
    let all_off = model.simulate(profile, &vec![false; n], o.soc_init).map(|t| t.final_soc);
    let detail = match all_off {
        Ok(end) if end > o.soc_final + o.final_tolerance => format!(
            "the cycle needs too little energy: even with the ICE never on the SOC ends at {end:.4} \
             (raise soc_final, lower soc_init, or accept a higher final SOC)"
        ),
        _ if reached > o.soc_final => format!(
            "the SOC cannot end lower on this cycle without leaving [SOC_min, SOC_max] or the battery limits \
             on the way (e.g. recuperation after the last possible discharge); {reached:.4} is the lowest end"
        ),
        _ => format!(
            "the ICE cannot charge enough on this cycle to end at the target (lower soc_final or raise soc_init); \
             the best schedule ends at {reached:.4}"
        ),
    };
    PcsError::Infeasible(format!(
        "final SOC {reached:.4} misses the target {} ± {} from soc_init {}: {detail}",
        o.soc_final, o.final_tolerance, o.soc_init
    ))
}

/// Solves with a fresh workspace.
pub fn solve(model: &QuasistaticModel, profile: &CycleProfile, options: &DpOptions) -> Result<PcsPlan, PcsError> {
    DpSolver::new(profile.len(), options.grid, options.layers(model))?.solve(model, profile, options)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quasistatic::{EcvtOptimal, StyleLine};
    use hev_cycle::Cycle;

    /// The AVX2 kernel and the portable code give the same cost-to-go bit for bit: grids
    /// that are not multiples of four (the scalar remainder), below and above the parallel
    /// threshold, one and two layers, two engine-speed lines.
    #[test]
    fn the_vector_kernel_gives_the_portable_cost_to_go_bit_for_bit() {
        let data = VehicleData::default_data().unwrap();
        let cycle = Cycle::from_csv_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../cycles/wltc_3b.csv")).unwrap();
        let mut compared = 0;
        for (start_time, line) in [(1.0, 0), (0.0, 1), (1.0, 1)] {
            let mut model = QuasistaticModel::from_data(&data);
            model.start_time = start_time;
            model.start_fuel_time = start_time;
            let profile = if line == 0 {
                model.profile(&cycle, 1.0, 0.5, &EcvtOptimal::from_data(&data)).unwrap()
            } else {
                model.profile(&cycle, 1.0, 0.5, &StyleLine::from_data(&data)).unwrap()
            };
            let profile = profile.truncated(900);
            for grid in [2, 3, 7, 64, 301, 1027] {
                let mut options = DpOptions::from_data(&data, 0.6);
                options.grid = grid;
                options.soc_final = 0.4;
                let layers = options.layers(&model);
                let mut vector = DpSolver::new(profile.len(), grid, layers).unwrap();
                let mut portable = DpSolver::new(profile.len(), grid, layers).unwrap();
                portable.vector = false;
                vector.backward(&model, &profile, &options).unwrap();
                portable.backward(&model, &profile, &options).unwrap();
                let bits = |s: &DpSolver| s.j.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&vector), bits(&portable), "grid {grid}, start time {start_time}, line {line}");
                // Not a trivial table: the cost-to-go varies over the grid.
                let j0 = vector.cost_to_go(0, false).unwrap();
                assert!(j0.iter().any(|&x| x != j0[0]), "grid {grid}");
                compared += 1;
            }
        }
        assert_eq!(compared, 18);
    }

    /// The probe runs one block serially and one in parallel every period, then the faster
    /// way; disabled (small grids, one thread) it stays serial.
    #[test]
    fn the_mode_probe_times_both_ways_then_keeps_the_faster() {
        let mut off = ModeProbe::new(false);
        assert!((0..5 * PROBE_BLOCK).all(|i| !off.parallel(i)));
        let mut probe = ModeProbe::new(true);
        assert!((0..PROBE_BLOCK).all(|i| !probe.parallel(i)), "first block serial");
        assert!((PROBE_BLOCK..2 * PROBE_BLOCK).all(|i| probe.parallel(i)), "second block parallel");
        // Pretend the serial block took 1 ms and the parallel one (timed at the next block's
        // start) a second.
        probe.times[0] = Duration::from_millis(1);
        probe.block_start = Instant::now().checked_sub(Duration::from_secs(1)).unwrap();
        let later: Vec<bool> = (2 * PROBE_BLOCK..PROBE_PERIOD * PROBE_BLOCK).map(|i| probe.parallel(i)).collect();
        assert!(later.iter().all(|&p| !p), "the faster (serial) way runs until the next probe");
        assert!(!probe.parallel(PROBE_PERIOD * PROBE_BLOCK), "the next probe starts serially");
    }
}
