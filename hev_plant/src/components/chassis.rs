//! Hub-pitch model of the chassis with a seat (thesis §3.1.9, (3.51)–(3.63), Fig. 3.13/3.14).
//!
//! Five vertical degrees of freedom, all measured from the static equilibrium on a flat road
//! (z up, pitch φ > 0 nose down): the sprung body's heave z_c and pitch φ_c, the front and
//! rear unsprung masses z_f, z_r (per axle, both sides), and a seat mass z_s on a cushion
//! spring–damper. Per side of an axle (the thesis's factor 2):
//!
//! - tyre (3.55)–(3.56): F_z,Tire = ½F⁰_z − c_Tire·(z − z_Road), z_Road = 0, and ≥ 0 (a
//!   lifted wheel carries nothing); tyre damping neglected as in the thesis;
//! - spring (3.57): F_s = c_s(Δz)·Δz + ½(F⁰_z − m·g), Δz = z_wheel − z_body,point (> 0 in
//!   compression), progressive (3.62) with z_am = −z_ap, z_dm = −z_dp:
//!   c_s = c₀·(1 + (max(|Δz| − z_ap, 0)/(z_dp − z_ap))²);
//! - damper (3.58), (3.61), (3.63): F_d = d(Δż)·Δż, i_d = 1, degressive and symmetric
//!   (p_c = p_r = p): d = d₀/(1 + p·|Δż|);
//! - body points (3.59)–(3.60) with signed lever arms: z_f,c = z_c − a_f·φ,
//!   z_r,c = z_c + a_r·φ, seat base z_c − x_s·φ.
//!
//! Equations of motion, g_n = g·cos β (the road-normal part of gravity):
//! m_f·z̈_f = 2F_z,f,Tire − m_f·g_n − 2(F_s,f + F_d,f) − Q (3.51);
//! m_r·z̈_r = 2F_z,r,Tire − m_r·g_n − 2(F_s,r + F_d,r) + Q (3.52);
//! m_c·z̈_c = 2(F_s,f + F_d,f) + 2(F_s,r + F_d,r) − F_seat − m_c·g_n (3.53);
//! Θ_c·φ̈_c = 2a_r(F_s,r + F_d,r) − 2a_f(F_s,f + F_d,f) + (1 − ε)·M + x_s·F_seat (3.54);
//! m_s·z̈_s = F_seat − m_s·g_n, F_seat = m_s·g + k_s·(z_base − z_s) + d_s·(ż_base − ż_s).
//!
//! **Pitch excitation M** (extends the −(T_f + T_r) of (3.54)). The wheels are guided
//! vertically (a vertical slider per axle, no fore–aft compliance), so the body receives at
//! hub height r_dyn the longitudinal tyre forces less the unsprung masses' inertia, and the
//! reaction of the wheel torques (drive through the driveshafts, brake through the
//! knuckles); the seat mass's longitudinal inertia acts at the seat height:
//! M = (r_dyn − h_c)·[F_x,f + F_x,r − (m_f + m_r)·a_t] − (T_f + T_r) − (h_s − h_c)·m_s·a_t,
//! a_t = a_x + g·sin β. Braking (F_x, T < 0) gives M > 0: nose-dive; traction gives squat.
//! A share ε (`anti_pitch`: anti-dive/anti-lift/anti-squat geometry, lumped) of M is reacted
//! by the linkage as the vertical force pair Q = ε·M/l (up on the body at the front axle,
//! down at the rear, reversed on the wheels); the springs take (1 − ε)·M. With the body's
//! centre of gravity placed so that the whole vehicle's is at (l_f, h_COG) — x_c =
//! (m_r·l_r − m_f·l_f − m_s·l_s)/m_c ahead of it, h_c = (m·h_COG − (m_f + m_r)·r − m_s·h_s)/m_c —
//! the steady-state wheel loads under a constant a_x (with T = F_x·r) or on a grade equal
//! the axle loads (3.33)–(3.37) exactly, and the static ones equal (3.34)/(3.36).
//!
//! **Integration**: [`Chassis::step`] does semi-implicit (symplectic) Euler — velocities from
//! the forces at the start of the step, then positions from the new velocities. For a damped
//! mode it is stable while ω·h < √(4 + 4ζ²) − 2ζ, ≈ 1.4 for the stiffest mode (wheel hop,
//! 12–13 Hz, ζ ≈ 0.35), i.e. h < 18 ms (a test runs it at 10 ms). Steps longer than
//! `max_substep` (default [`MAX_SUBSTEP`] = 1 ms, the plant's default step; ω·h ≤ 0.09 for
//! the wheel hop) are split into equal sub-steps, so a caller with a longer step gets the
//! accuracy of 1 ms. First order: in a 6 m/s² braking step 1 ms and 0.5 ms differ by 0.14 %
//! of the peak pitch and by 0.9 % of the load transfer in the front axle load (the wheel-hop
//! transient); the bare scheme at 10 ms stays stable (tests).
//!
//! Non-finite inputs count as 0; |a_x| ≤ 100 m/s², |β| ≤ 0.8 rad, |F| ≤ 1e6 N, |T| ≤ 1e6 N·m.

use hev_data::{Chassis as ChassisData, Vehicle};
use serde::{Deserialize, Serialize};

use super::axle_load::AxleLoad;

/// Default largest sub-step of [`Chassis::step`] [s].
pub const MAX_SUBSTEP: f64 = 0.001;

/// Most sub-steps one call of [`Chassis::step`] takes (bounds the work of an absurd `h`;
/// beyond `MAX_SUBSTEPS·max_substep` the sub-steps grow longer).
pub const MAX_SUBSTEPS: f64 = 100_000.0;

/// Parameters of the hub-pitch model, derived from `[chassis]` and `[vehicle]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Chassis {
    /// g [m/s²].
    pub gravity: f64,
    /// Wheelbase l [m].
    pub wheelbase: f64,
    /// Sprung body mass m_c (vehicle mass less unsprung and seat masses) [kg].
    pub mass_body: f64,
    /// Θ_c [kg.m2].
    pub pitch_inertia: f64,
    /// m_f, m_r: unsprung masses per axle [kg].
    pub mass_front: f64,
    pub mass_rear: f64,
    /// m_s [kg].
    pub mass_seat: f64,
    /// a_f, a_r: distances of the front/rear axle from the body's centre of gravity [m].
    pub arm_front: f64,
    pub arm_rear: f64,
    /// x_s: seat position from the body's centre of gravity, positive forward [m].
    pub arm_seat: f64,
    /// h_c: height of the body's centre of gravity [m].
    pub height_body: f64,
    /// h_s: height of the seat mass [m].
    pub height_seat: f64,
    /// Hub height = r_dyn [m].
    pub hub_height: f64,
    /// ½F⁰_z,f, ½F⁰_z,r: static load of one tyre (3.34)/(3.36) [N].
    pub tyre_static_front: f64,
    pub tyre_static_rear: f64,
    /// ½(F⁰_z − m·g): static force of one spring (3.57) [N].
    pub spring_preload_front: f64,
    pub spring_preload_rear: f64,
    /// c_f,0, c_r,0 per spring [N/m].
    pub spring_front: f64,
    pub spring_rear: f64,
    /// z_ap, z_dp (3.62) [m].
    pub linear_travel: f64,
    pub double_rate_travel: f64,
    /// d_f,0, d_r,0 per damper [N.s/m].
    pub damper_front: f64,
    pub damper_rear: f64,
    /// p_c = p_r [s/m].
    pub degression: f64,
    /// c_Tire per tyre [N/m].
    pub tyre_stiffness: f64,
    /// ε [1].
    pub anti_pitch: f64,
    /// Seat cushion stiffness and damping [N/m], [N.s/m].
    pub seat_stiffness: f64,
    pub seat_damping: f64,
    /// Largest internal sub-step of [`Chassis::step`] [s].
    pub max_substep: f64,
}

/// Positions (from the flat-road static equilibrium) and velocities.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChassisState {
    /// z_c [m].
    pub z_body: f64,
    /// φ_c, > 0 nose down [rad].
    pub pitch: f64,
    /// z_f, z_r [m].
    pub z_front: f64,
    pub z_rear: f64,
    /// z_s [m].
    pub z_seat: f64,
    pub v_body: f64,
    /// φ̇_c [rad/s].
    pub pitch_rate: f64,
    pub v_front: f64,
    pub v_rear: f64,
    pub v_seat: f64,
}

/// What drives the chassis in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChassisInputs {
    /// Longitudinal acceleration of the vehicle a_x [m/s²].
    pub accel: f64,
    /// Road grade β, > 0 uphill [rad].
    pub grade: f64,
    /// Longitudinal tyre force of the whole front / rear axle, > 0 forward [N].
    pub force_front: f64,
    pub force_rear: f64,
    /// Torque on the front / rear wheels from the body side (driveshaft + friction brake),
    /// whole axle, > 0 driving [N.m].
    pub torque_front: f64,
    pub torque_rear: f64,
}

/// Results of a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChassisOutputs {
    /// Vertical load of the whole front / rear axle after the step (two tyres) [N].
    pub fz_front: f64,
    pub fz_rear: f64,
    /// φ_c after the step [rad].
    pub pitch: f64,
    /// Longitudinal acceleration at the seat: a_x + (h_s − h_c)·φ̈_c [m/s²].
    pub a_seat_x: f64,
    /// Vertical acceleration of the seat mass (gravity removed: 0 at rest) [m/s²].
    pub a_seat_z: f64,
    /// Power dissipated in the four dampers and the seat cushion (≥ 0) [W].
    pub damper_power: f64,
}

/// Accelerations of the five degrees of freedom and the damper power at one state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChassisRates {
    pub body: f64,
    pub pitch: f64,
    pub front: f64,
    pub rear: f64,
    pub seat: f64,
    pub damper_power: f64,
}

fn clean(x: f64, limit: f64) -> f64 {
    if x.is_finite() {
        x.clamp(-limit, limit)
    } else {
        0.0
    }
}

impl ChassisState {
    /// Static equilibrium on a flat road, at rest: every coordinate 0.
    pub fn at_rest(_chassis: &Chassis) -> Self {
        ChassisState::default()
    }
}

impl ChassisInputs {
    /// Non-finite entries → 0, magnitudes clamped (see the module documentation).
    pub fn sanitised(&self) -> Self {
        ChassisInputs {
            accel: clean(self.accel, 100.0),
            grade: clean(self.grade, 0.8),
            force_front: clean(self.force_front, 1e6),
            force_rear: clean(self.force_rear, 1e6),
            torque_front: clean(self.torque_front, 1e6),
            torque_rear: clean(self.torque_rear, 1e6),
        }
    }
}

impl Chassis {
    pub fn from_data(c: &ChassisData, v: &Vehicle) -> Self {
        let g = v.gravity.value;
        let m = v.mass.value;
        let r = v.wheel_radius.value;
        let axle = AxleLoad::from_data(c, v);
        let (l_f, l_r) = (axle.l_f, axle.l_r);
        let (m_f, m_r, m_s) = (c.unsprung_mass_front.value, c.unsprung_mass_rear.value, c.seat_mass.value);
        // The data ranges keep this ≥ 80 kg; the floor only guards hand-built data.
        let m_c = (m - m_f - m_r - m_s).max(1.0);
        let l_s = c.seat_position.value;
        let h_s = c.seat_height.value;
        let x_c = (m_r * l_r - m_f * l_f - m_s * l_s) / m_c;
        let h_c = (m * c.cog_height.value - (m_f + m_r) * r - m_s * h_s) / m_c;
        let st = axle.static_loads(0.0);
        Chassis {
            gravity: g,
            wheelbase: axle.wheelbase(),
            mass_body: m_c,
            pitch_inertia: c.pitch_inertia.value,
            mass_front: m_f,
            mass_rear: m_r,
            mass_seat: m_s,
            arm_front: l_f - x_c,
            arm_rear: l_r + x_c,
            arm_seat: l_s - x_c,
            height_body: h_c,
            height_seat: h_s,
            hub_height: r,
            tyre_static_front: 0.5 * st.front,
            tyre_static_rear: 0.5 * st.rear,
            spring_preload_front: 0.5 * (st.front - m_f * g),
            spring_preload_rear: 0.5 * (st.rear - m_r * g),
            spring_front: c.spring_rate_front.value,
            spring_rear: c.spring_rate_rear.value,
            linear_travel: c.spring_linear_travel.value,
            double_rate_travel: c.spring_double_rate_travel.value,
            damper_front: c.damper_front.value,
            damper_rear: c.damper_rear.value,
            degression: c.damper_degression.value,
            tyre_stiffness: c.tyre_vertical_stiffness.value,
            anti_pitch: c.anti_pitch.value,
            seat_stiffness: c.seat_stiffness.value,
            seat_damping: c.seat_damping.value,
            max_substep: MAX_SUBSTEP,
        }
    }

    /// Progressive spring force without preload, c_s(Δz)·Δz (3.62) [N].
    pub fn spring_force(&self, rate: f64, dz: f64) -> f64 {
        let beyond = (dz.abs() - self.linear_travel).max(0.0) / (self.double_rate_travel - self.linear_travel);
        rate * (1.0 + beyond * beyond) * dz
    }

    /// ∫₀^Δz c_s(u)·u du: the spring's energy relative to the static position [J].
    fn spring_energy(&self, rate: f64, dz: f64) -> f64 {
        let w = self.double_rate_travel - self.linear_travel;
        let t = (dz.abs() - self.linear_travel).max(0.0);
        rate * (0.5 * dz * dz + (0.25 * t.powi(4) + self.linear_travel * t.powi(3) / 3.0) / (w * w))
    }

    /// Degressive damper force d₀·Δż/(1 + p·|Δż|) (3.63) [N].
    pub fn damper_force(&self, d0: f64, dv: f64) -> f64 {
        d0 * dv / (1.0 + self.degression * dv.abs())
    }

    /// Load of one tyre (3.55)–(3.56), not below 0 [N].
    fn tyre_force(&self, static_load: f64, z: f64) -> f64 {
        (static_load - self.tyre_stiffness * z).max(0.0)
    }

    /// ∫₀^z (½F⁰ − F_Tire(u)) du: one tyre's energy relative to the static position [J].
    fn tyre_energy(&self, static_load: f64, z: f64) -> f64 {
        let z_lift = static_load / self.tyre_stiffness;
        if z <= z_lift {
            0.5 * self.tyre_stiffness * z * z
        } else {
            0.5 * self.tyre_stiffness * z_lift * z_lift + static_load * (z - z_lift)
        }
    }

    /// Vertical loads of the whole front and rear axle at a state (two tyres each) [N].
    pub fn axle_loads(&self, s: &ChassisState) -> (f64, f64) {
        (
            2.0 * self.tyre_force(self.tyre_static_front, s.z_front),
            2.0 * self.tyre_force(self.tyre_static_rear, s.z_rear),
        )
    }

    /// The pitch excitation M (module documentation) for sanitised inputs [N.m].
    pub fn pitch_moment(&self, inp: &ChassisInputs) -> f64 {
        let a_t = inp.accel + self.gravity * inp.grade.sin();
        let hub = inp.force_front + inp.force_rear - (self.mass_front + self.mass_rear) * a_t;
        (self.hub_height - self.height_body) * hub
            - (inp.torque_front + inp.torque_rear)
            - (self.height_seat - self.height_body) * self.mass_seat * a_t
    }

    /// Accelerations and damper power at state `s` for sanitised inputs.
    pub fn rates(&self, s: &ChassisState, inp: &ChassisInputs) -> ChassisRates {
        let g_n = self.gravity * inp.grade.cos();
        // Body points (3.59)–(3.60).
        let (zf_c, vf_c) = (s.z_body - self.arm_front * s.pitch, s.v_body - self.arm_front * s.pitch_rate);
        let (zr_c, vr_c) = (s.z_body + self.arm_rear * s.pitch, s.v_body + self.arm_rear * s.pitch_rate);
        let (zs_c, vs_c) = (s.z_body - self.arm_seat * s.pitch, s.v_body - self.arm_seat * s.pitch_rate);
        // Suspension per side (3.57)–(3.58), (3.62)–(3.63).
        let (dz_f, dv_f) = (s.z_front - zf_c, s.v_front - vf_c);
        let (dz_r, dv_r) = (s.z_rear - zr_c, s.v_rear - vr_c);
        let damp_f = self.damper_force(self.damper_front, dv_f);
        let damp_r = self.damper_force(self.damper_rear, dv_r);
        let susp_f = self.spring_preload_front + self.spring_force(self.spring_front, dz_f) + damp_f;
        let susp_r = self.spring_preload_rear + self.spring_force(self.spring_rear, dz_r) + damp_r;
        // Tyres (3.55)–(3.56).
        let tyre_f = self.tyre_force(self.tyre_static_front, s.z_front);
        let tyre_r = self.tyre_force(self.tyre_static_rear, s.z_rear);
        // Seat cushion.
        let (dz_s, dv_s) = (zs_c - s.z_seat, vs_c - s.v_seat);
        let seat = self.mass_seat * self.gravity + self.seat_stiffness * dz_s + self.seat_damping * dv_s;
        // Pitch excitation and its linkage share.
        let moment = self.pitch_moment(inp);
        let link = self.anti_pitch * moment / self.wheelbase;
        ChassisRates {
            front: (2.0 * tyre_f - self.mass_front * g_n - 2.0 * susp_f - link) / self.mass_front,
            rear: (2.0 * tyre_r - self.mass_rear * g_n - 2.0 * susp_r + link) / self.mass_rear,
            body: (2.0 * susp_f + 2.0 * susp_r - seat - self.mass_body * g_n) / self.mass_body,
            pitch: (2.0 * self.arm_rear * susp_r - 2.0 * self.arm_front * susp_f
                + (1.0 - self.anti_pitch) * moment
                + self.arm_seat * seat)
                / self.pitch_inertia,
            seat: (seat - self.mass_seat * g_n) / self.mass_seat,
            damper_power: 2.0 * (damp_f * dv_f + damp_r * dv_r) + self.seat_damping * dv_s * dv_s,
        }
    }

    /// Advances the state by `h` [s] with semi-implicit Euler (sub-steps ≤ `max_substep`).
    /// The accelerations in the outputs are those of the last sub-step's start; loads and
    /// pitch are at the end. A non-finite or non-positive `h` leaves the state unchanged.
    pub fn step(&self, s: &mut ChassisState, inputs: &ChassisInputs, h: f64) -> ChassisOutputs {
        let inp = inputs.sanitised();
        let h = if h.is_finite() && h > 0.0 { h } else { 0.0 };
        let n = (h / self.max_substep).ceil().clamp(1.0, MAX_SUBSTEPS);
        let dt = h / n;
        let mut rates = ChassisRates::default();
        for _ in 0..(n as u64) {
            rates = self.rates(s, &inp);
            s.v_body += dt * rates.body;
            s.pitch_rate += dt * rates.pitch;
            s.v_front += dt * rates.front;
            s.v_rear += dt * rates.rear;
            s.v_seat += dt * rates.seat;
            s.z_body += dt * s.v_body;
            s.pitch += dt * s.pitch_rate;
            s.z_front += dt * s.v_front;
            s.z_rear += dt * s.v_rear;
            s.z_seat += dt * s.v_seat;
        }
        if h == 0.0 {
            rates = self.rates(s, &inp);
        }
        let (fz_front, fz_rear) = self.axle_loads(s);
        ChassisOutputs {
            fz_front,
            fz_rear,
            pitch: s.pitch,
            a_seat_x: inp.accel + (self.height_seat - self.height_body) * rates.pitch,
            a_seat_z: rates.seat,
            damper_power: rates.damper_power,
        }
    }

    /// Kinetic plus potential energy relative to the flat-road static equilibrium (springs,
    /// tyres, cushion and gravity; exact on a flat road, where the preloads balance gravity)
    /// [J]. Without inputs its decrease equals the integral of `damper_power`.
    pub fn energy(&self, s: &ChassisState) -> f64 {
        let kinetic = 0.5
            * (self.mass_body * s.v_body * s.v_body
                + self.pitch_inertia * s.pitch_rate * s.pitch_rate
                + self.mass_front * s.v_front * s.v_front
                + self.mass_rear * s.v_rear * s.v_rear
                + self.mass_seat * s.v_seat * s.v_seat);
        let dz_f = s.z_front - (s.z_body - self.arm_front * s.pitch);
        let dz_r = s.z_rear - (s.z_body + self.arm_rear * s.pitch);
        let dz_s = s.z_body - self.arm_seat * s.pitch - s.z_seat;
        let potential = 2.0
            * (self.spring_energy(self.spring_front, dz_f)
                + self.spring_energy(self.spring_rear, dz_r)
                + self.tyre_energy(self.tyre_static_front, s.z_front)
                + self.tyre_energy(self.tyre_static_rear, s.z_rear))
            + 0.5 * self.seat_stiffness * dz_s * dz_s;
        kinetic + potential
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hev_data::VehicleData;

    fn data() -> VehicleData {
        VehicleData::default_data().unwrap()
    }

    fn chassis() -> Chassis {
        let d = data();
        Chassis::from_data(&d.chassis, &d.vehicle)
    }

    fn axle() -> AxleLoad {
        let d = data();
        AxleLoad::from_data(&d.chassis, &d.vehicle)
    }

    /// Constant deceleration or acceleration with quasi-static wheels (T = F_x·r): braking
    /// split 65/35 (`[driveline].brake_front_share`), traction on the front axle only.
    fn manoeuvre(c: &Chassis, accel: f64) -> ChassisInputs {
        let total = 1800.0 * accel;
        let front_share = if accel < 0.0 { 0.65 } else { 1.0 };
        let (ff, fr) = (front_share * total, (1.0 - front_share) * total);
        ChassisInputs {
            accel,
            grade: 0.0,
            force_front: ff,
            force_rear: fr,
            torque_front: ff * c.hub_height,
            torque_rear: fr * c.hub_height,
        }
    }

    fn run(c: &Chassis, inp: &ChassisInputs, h: f64, t_end: f64) -> (ChassisState, Vec<ChassisOutputs>) {
        let mut s = ChassisState::at_rest(c);
        let n = (t_end / h).round() as usize;
        let out = (0..n).map(|_| c.step(&mut s, inp, h)).collect();
        (s, out)
    }

    #[test]
    fn derived_geometry_is_consistent() {
        let c = chassis();
        // Hand: m_c = 1800 - 95 - 75 - 60 = 1570 kg; x_c = (75·1.665 - 95·1.11 + 60·0.45)/1570
        // = 0.029570 m; h_c = (990 - 170·0.317 - 60·0.65)/1570 = 0.571408 m.
        assert!((c.mass_body - 1570.0).abs() < 1e-9);
        assert!((c.arm_front - (1.11 - 0.029_570_063_694)).abs() < 1e-9, "{}", c.arm_front);
        assert!((c.arm_front + c.arm_rear - 2.775).abs() < 1e-12);
        assert!((c.height_body - 0.571_407_643_312).abs() < 1e-9, "{}", c.height_body);
        // The whole vehicle's centre of gravity is at (l_f, h_COG): first moments vanish.
        let moment_x = c.mass_front * c.arm_front - c.mass_rear * c.arm_rear + c.mass_seat * c.arm_seat;
        let x_cog = moment_x / 1800.0; // vehicle COG ahead of the body's COG by this
        assert!((c.arm_front - x_cog - 1.11).abs() < 1e-12, "{x_cog}");
        let h = (c.mass_body * c.height_body + 170.0 * c.hub_height + c.mass_seat * c.height_seat) / 1800.0;
        assert!((h - 0.55).abs() < 1e-12);
    }

    #[test]
    fn rest_is_static_equilibrium_for_60_s() {
        let c = chassis();
        let (s, out) = run(&c, &ChassisInputs::default(), 1e-3, 60.0);
        for x in [s.z_body, s.z_front, s.z_rear, s.z_seat, s.pitch * c.wheelbase] {
            assert!(x.abs() < 1e-9, "{s:?}");
        }
        let st = axle().static_loads(0.0);
        let last = out.last().unwrap();
        assert!((last.fz_front / st.front - 1.0).abs() < 1e-6 && (last.fz_rear / st.rear - 1.0).abs() < 1e-6);
        assert!((last.fz_front - 10591.182).abs() < 1e-6 * 1e4, "(3.34) by hand: 0.6 m g");
        assert!(out.iter().all(|o| o.a_seat_x.abs() < 1e-9 && o.a_seat_z.abs() < 1e-9 && o.damper_power < 1e-12));
    }

    /// Steady state of a constant deceleration, from the linear springs by hand:
    /// per axle the springs take ΔS = (1 − ε)·M/l, the tyres ΔT = M/l;
    /// φ = [ΔS·(1/(2c_f,0) + 1/(2c_r,0)) + ΔT·2/(2c_Tire)]/l.
    fn steady_pitch(c: &Chassis, moment: f64) -> f64 {
        let l = c.wheelbase;
        let ds = (1.0 - c.anti_pitch) * moment / l;
        let dt = moment / l;
        (ds * (0.5 / c.spring_front + 0.5 / c.spring_rear) + dt / c.tyre_stiffness) / l
    }

    #[test]
    fn braking_dives_and_traction_squats() {
        let c = chassis();
        let axle = axle();
        for accel in [-5.0, -1.0, 1.0, 2.5] {
            let inp = manoeuvre(&c, accel);
            // M = -m·h_COG·a when T = F_x·r and ΣF_x = m·a.
            assert!((c.pitch_moment(&inp) + 1800.0 * 0.55 * accel).abs() < 1e-9, "{}", c.pitch_moment(&inp));
            let (s, out) = run(&c, &inp, 1e-3, 20.0);
            let last = out.last().unwrap();
            if accel < 0.0 {
                assert!(s.pitch > 0.0, "nose-dive under braking");
            } else {
                assert!(s.pitch < 0.0, "squat under traction");
            }
            let want = steady_pitch(&c, c.pitch_moment(&inp));
            assert!((s.pitch / want - 1.0).abs() < 1e-6, "a {accel}: {} vs {want}", s.pitch);
            let per = s.pitch / -accel * 1e3;
            assert!((1.0..=2.5).contains(&per), "{per} mrad per m/s2");
            // Steady wheel loads = axle loads (3.33)-(3.37).
            let want = axle.loads(accel, 0.0);
            assert!((last.fz_front / want.front - 1.0).abs() < 1e-6, "{} {}", last.fz_front, want.front);
            assert!((last.fz_rear / want.rear - 1.0).abs() < 1e-6, "{} {}", last.fz_rear, want.rear);
            assert!((last.a_seat_x - accel).abs() < 1e-9 && last.a_seat_z.abs() < 1e-9);
        }
        // The default set: 2.015 mrad per m/s² (hand: spring part 1.453 + tyre part 0.562).
        let per = steady_pitch(&c, 1800.0 * 0.55) * 1e3;
        assert!((per - 2.015).abs() < 0.002, "{per}");
    }

    #[test]
    fn grade_at_rest_gives_the_static_axle_loads_on_grade() {
        let c = chassis();
        let beta = 0.1f64.atan(); // 10 %
        let hold = 1800.0 * c.gravity * beta.sin();
        let inp = ChassisInputs {
            accel: 0.0,
            grade: beta,
            force_front: 0.65 * hold,
            force_rear: 0.35 * hold,
            torque_front: 0.65 * hold * c.hub_height,
            torque_rear: 0.35 * hold * c.hub_height,
        };
        let (_, out) = run(&c, &inp, 1e-3, 20.0);
        let last = out.last().unwrap();
        let want = axle().static_loads(beta);
        assert!((last.fz_front / want.front - 1.0).abs() < 1e-6, "{} {}", last.fz_front, want.front);
        assert!((last.fz_rear / want.rear - 1.0).abs() < 1e-6, "{} {}", last.fz_rear, want.rear);
    }

    /// Undamped 2-DOF sprung body (heave z, pitch φ) on the ride rates (spring in series with
    /// the tyre), seat rigid, unsprung masses neglected: det(K − ω²M) = 0.
    /// Returns (f [Hz], node x of the mode shape from the body's centre of gravity [m]) for
    /// both modes, lower first.
    fn body_modes(c: &Chassis) -> [(f64, f64); 2] {
        let ride = |k: f64| k * c.tyre_stiffness / (k + c.tyre_stiffness);
        let (kf, kr) = (2.0 * ride(c.spring_front), 2.0 * ride(c.spring_rear));
        let (af, ar, xs, ms) = (c.arm_front, c.arm_rear, c.arm_seat, c.mass_seat);
        let (kzz, kzp, kpp) = (kf + kr, -kf * af + kr * ar, kf * af * af + kr * ar * ar);
        let (mzz, mzp, mpp) = (c.mass_body + ms, -ms * xs, c.pitch_inertia + ms * xs * xs);
        let a = mzz * mpp - mzp * mzp;
        let b = -(kzz * mpp + kpp * mzz - 2.0 * kzp * mzp);
        let cc = kzz * kpp - kzp * kzp;
        let disc = (b * b - 4.0 * a * cc).sqrt();
        [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)].map(|w2| {
            let z_per_phi = -(kzp - w2 * mzp) / (kzz - w2 * mzz);
            (w2.sqrt() / (2.0 * std::f64::consts::PI), z_per_phi)
        })
    }

    #[test]
    fn heave_and_pitch_frequencies_are_1_to_2_hz() {
        let c = chassis();
        let [(f1, node1), (f2, node2)] = body_modes(&c);
        // Lower mode: node behind the rear axle (x < -a_r): heave ("bounce") dominated;
        // upper: node within the wheelbase: pitch dominated.
        assert!(node1 < -c.arm_rear && node2 > -c.arm_rear && node2 < c.arm_front, "{node1} {node2}");
        assert!((1.2..=1.5).contains(&f1), "heave {f1} Hz");
        assert!((1.3..=1.8).contains(&f2), "pitch {f2} Hz");
        assert!((f1 - 1.309).abs() < 0.002 && (f2 - 1.519).abs() < 0.002, "{f1} {f2}");

        // Free decay of the full nonlinear 5-DOF model, dampers off, started in each mode
        // shape (5 mm at the axle that moves more, within the linear spring range; wheels and
        // seat in quasi-static positions): the period from the zero crossings of z_c (mode 1)
        // or φ (mode 2) agrees within 1 % (measured: 0.2 % and 0.3 %).
        let mut undamped = c.clone();
        undamped.damper_front = 0.0;
        undamped.damper_rear = 0.0;
        undamped.seat_damping = 0.0;
        for (mode, (f, node)) in body_modes(&c).into_iter().enumerate() {
            let phi = 0.005 / (node - c.arm_front).abs().max((node + c.arm_rear).abs());
            let mut s = ChassisState { z_body: node * phi, pitch: phi, ..Default::default() };
            let q = |k: f64| k / (k + c.tyre_stiffness);
            s.z_front = q(c.spring_front) * (s.z_body - c.arm_front * phi);
            s.z_rear = q(c.spring_rear) * (s.z_body + c.arm_rear * phi);
            s.z_seat = s.z_body - c.arm_seat * phi;
            let h = 2e-4;
            let signal = |s: &ChassisState| if mode == 0 { s.z_body } else { s.pitch };
            let mut prev = signal(&s);
            let mut crossings = Vec::new();
            for i in 0..(10.0 / h) as usize {
                undamped.step(&mut s, &ChassisInputs::default(), h);
                let now = signal(&s);
                if prev.signum() != now.signum() {
                    crossings.push((i as f64 + prev.abs() / (prev.abs() + now.abs())) * h);
                }
                prev = now;
            }
            let n = crossings.len();
            let period = 2.0 * (crossings[n - 1] - crossings[0]) / (n - 1) as f64;
            assert!((1.0 / period / f - 1.0).abs() < 0.01, "mode {mode}: {} Hz vs {f} Hz", 1.0 / period);
        }
    }

    #[test]
    fn damping_ratios_and_seat_frequency() {
        let c = chassis();
        // Quarter car at low damper speed: zeta = d0 / (2 sqrt(k_ride M_corner)).
        let ride = |k: f64| k * c.tyre_stiffness / (k + c.tyre_stiffness);
        for (d0, k, preload) in [
            (c.damper_front, c.spring_front, c.spring_preload_front),
            (c.damper_rear, c.spring_rear, c.spring_preload_rear),
        ] {
            let zeta = d0 / (2.0 * (ride(k) * preload / c.gravity).sqrt());
            assert!((0.25..=0.35).contains(&zeta), "{zeta}");
        }
        let f_seat = (c.seat_stiffness / c.mass_seat).sqrt() / (2.0 * std::f64::consts::PI);
        assert!((f_seat - 4.0).abs() < 0.01, "{f_seat}");
        // Wheel hop (unsprung on spring + tyre) 10-15 Hz.
        for (k, m) in [(c.spring_front, c.mass_front), (c.spring_rear, c.mass_rear)] {
            let f = ((k + c.tyre_stiffness) / (0.5 * m)).sqrt() / (2.0 * std::f64::consts::PI);
            assert!((10.0..=15.0).contains(&f), "{f}");
        }
    }

    #[test]
    fn springs_and_dampers_follow_3_62_and_3_63() {
        let c = chassis();
        let k = c.spring_front;
        assert_eq!(c.spring_force(k, 0.03), k * 0.03, "linear within z_ap");
        // At z_dp the rate has doubled: F = 2 c0 z_dp, both ways.
        assert!((c.spring_force(k, 0.07) - 2.0 * k * 0.07).abs() < 1e-9);
        assert!((c.spring_force(k, -0.07) + 2.0 * k * 0.07).abs() < 1e-9);
        // Hand at 0.055 m: c = c0 (1 + 0.5²) = 1.25 c0.
        assert!((c.spring_force(k, 0.055) - 1.25 * k * 0.055).abs() < 1e-9);
        // Damper: d0 at 0, halved at 1/p = 0.667 m/s, symmetric.
        let d = c.damper_front;
        assert!((c.damper_force(d, 1.0 / 1.5) - 0.5 * d / 1.5).abs() < 1e-9);
        assert_eq!(c.damper_force(d, -0.3), -c.damper_force(d, 0.3));
        // Spring energy is the integral of the force (trapezoid on a fine grid).
        let n = 20000;
        let x = 0.09;
        let integral: f64 = (0..n)
            .map(|i| {
                let (a, b) = (x * i as f64 / n as f64, x * (i + 1) as f64 / n as f64);
                0.5 * (c.spring_force(k, a) + c.spring_force(k, b)) * (b - a)
            })
            .sum();
        assert!((c.spring_energy(k, x) / integral - 1.0).abs() < 1e-6);
    }

    #[test]
    fn halving_the_step_agrees_and_10_ms_is_stable() {
        let c = chassis();
        let inp = manoeuvre(&c, -6.0);
        let (_, fine) = run(&c, &inp, 5e-4, 4.0);
        let peak = fine.iter().map(|o| o.pitch.abs()).fold(0.0, f64::max);
        let transfer = 1800.0 * 6.0 * 0.55 / 2.775;
        // Largest deviation from the 0.5 ms run of pitch and front axle load.
        let dev = |a: &[ChassisOutputs], stride: usize| {
            a.iter().take(fine.len() / stride).enumerate().fold((0.0f64, 0.0f64), |(p, f), (i, o)| {
                let r = &fine[(i + 1) * stride - 1];
                (p.max((o.pitch - r.pitch).abs()), f.max((o.fz_front - r.fz_front).abs()))
            })
        };
        let (_, base) = run(&c, &inp, 1e-3, 4.0);
        let (dp, df) = dev(&base, 2);
        assert!(dp < 0.01 * peak && df < 0.01 * transfer, "1 ms vs 0.5 ms: pitch {dp} of {peak}, load {df} N");
        // 10 ms steps (10 sub-steps of 1 ms) keep the 1 ms accuracy.
        let (_, coarse) = run(&c, &inp, 1e-2, 4.0);
        let (dp, df) = dev(&coarse, 20);
        assert!(dp < 0.01 * peak && df < 0.01 * transfer, "10 ms vs 0.5 ms: pitch {dp} of {peak}, load {df} N");
        // The bare scheme (no sub-steps) at 10 ms is stable: bounded, and settles to the same
        // steady state; pitch within 5 % of the peak throughout.
        let want = steady_pitch(&c, c.pitch_moment(&inp));
        let mut raw = c.clone();
        raw.max_substep = 1e-2;
        let (s10, bare) = run(&raw, &inp, 1e-2, 20.0);
        let (dp, _) = dev(&bare, 20);
        assert!(dp < 0.05 * peak, "bare 10 ms: pitch {dp} of {peak}");
        assert!((s10.pitch / want - 1.0).abs() < 1e-6);
        // A 0.1 s step is split into sub-steps and converges too.
        let (s, _) = run(&c, &inp, 0.1, 20.0);
        assert!((s.pitch / want - 1.0).abs() < 1e-6);
    }

    #[test]
    fn damper_power_closes_the_energy_balance() {
        let c = chassis();
        // Released from a 20 mm heave and 5 mrad pitch displacement, no inputs.
        let mut s = ChassisState { z_body: 0.02, pitch: 0.005, ..Default::default() };
        let e0 = c.energy(&s);
        let h = 1e-3;
        let mut dissipated = 0.0;
        for _ in 0..5000 {
            let out = c.step(&mut s, &ChassisInputs::default(), h);
            assert!(out.damper_power >= 0.0);
            dissipated += out.damper_power * h;
        }
        let e1 = c.energy(&s);
        assert!(e1 < 1e-3 * e0, "decayed: {e1} of {e0}");
        assert!(((e0 - e1) / dissipated - 1.0).abs() < 2e-3, "E0 {e0} E1 {e1} dissipated {dissipated}");
    }

    #[test]
    fn seat_sees_pitch_and_heave() {
        let c = chassis();
        let inp = manoeuvre(&c, -6.0);
        let (_, out) = run(&c, &inp, 1e-3, 2.0);
        // During the dive onset the seat's longitudinal acceleration differs from a_x by the
        // pitch term (h_s - h_c)·φ̈, and the seat moves vertically.
        let max_x = out.iter().map(|o| (o.a_seat_x + 6.0).abs()).fold(0.0, f64::max);
        let max_z = out.iter().map(|o| o.a_seat_z.abs()).fold(0.0, f64::max);
        assert!(max_x > 1e-3 && max_x < 1.0, "{max_x}");
        assert!(max_z > 1e-2 && max_z < 5.0, "{max_z}");
    }

    #[test]
    fn absurd_inputs_do_not_produce_nan() {
        let c = chassis();
        let mut s = ChassisState::at_rest(&c);
        let bad = ChassisInputs {
            accel: f64::NAN,
            grade: f64::INFINITY,
            force_front: -1e30,
            force_rear: f64::NAN,
            torque_front: 1e30,
            torque_rear: f64::NEG_INFINITY,
        };
        for _ in 0..2000 {
            let o = c.step(&mut s, &bad, 1e-3);
            assert!([o.fz_front, o.fz_rear, o.pitch, o.a_seat_x, o.a_seat_z, o.damper_power]
                .iter()
                .all(|x| x.is_finite()));
        }
        let before = s;
        c.step(&mut s, &ChassisInputs::default(), f64::NAN);
        assert_eq!(s, before, "non-finite h leaves the state");
        // Determinism: same inputs, bit-identical states.
        let (a, _) = run(&c, &manoeuvre(&c, -3.0), 1e-3, 1.0);
        let (b, _) = run(&c, &manoeuvre(&c, -3.0), 1e-3, 1.0);
        assert_eq!(a, b);
    }
}
