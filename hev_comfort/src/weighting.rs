//! Frequency weightings of ISO 2631-1 / ISO 2631-2 / ISO 2631-4 as specified for instruments
//! in ISO 8041 (Table of weighting parameters; Annex B gives the resulting factors at the
//! one-third-octave bands).
//!
//! Every weighting is the product of up to four analogue second-order stages
//! (p = j·2πf, ω_i = 2πf_i):
//!
//! * band-limiting high-pass (Butterworth, Q1 = 1/√2): `H_h = 1 / (1 + √2·ω1/p + (ω1/p)²)`
//! * band-limiting low-pass (Butterworth, Q2 = 1/√2): `H_l = 1 / (1 + √2·p/ω2 + (p/ω2)²)`
//! * acceleration-velocity transition: `H_t = (1 + p/ω3) / (1 + p/(Q4·ω4) + (p/ω4)²)`
//!   (numerator 1 when f3 = ∞; stage absent when f3 = f4 = ∞)
//! * upward step: `H_s = (1 + p/(Q5·ω5) + (p/ω5)²) / (1 + p/(Q6·ω6) + (p/ω6)²) · (ω5/ω6)²`
//!   (stage absent when f5 = f6 = ∞)
//!
//! and the gain K. Each analogue stage becomes one digital second-order section (biquad).
//! Two discretisations are available (see [`Discretisation`]); the default matches the poles
//! exactly (z = e^{pT}) and fits the numerator to the analogue magnitude, which keeps the
//! digital response within 1.3 % of ISO 8041 Annex B up to fs/10 at fs = 1 kHz. The pre-warped
//! bilinear transform is kept for comparison: it is exact at each stage's own corner frequency
//! but its frequency compression costs about 3.3 % at 100 Hz for fs = 1 kHz.

use crate::error::ComfortError;
use std::f64::consts::{PI, SQRT_2};
use std::fmt;
use std::str::FromStr;

/// Default sampling rate of the digital filters, Hz.
pub const DEFAULT_RATE_HZ: f64 = 1000.0;

/// A frequency weighting of ISO 2631-1 (Wc, Wd, We, Wf, Wj, Wk), ISO 2631-2 (Wm) or
/// ISO 2631-4 (Wb), with the parameters of ISO 8041.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Weighting {
    /// Vertical, seated/standing/recumbent, rail vehicles (ISO 2631-4).
    Wb,
    /// Seat back, x axis (ISO 2631-1).
    Wc,
    /// Horizontal x, y (ISO 2631-1).
    Wd,
    /// Rotational r_x, r_y, r_z (ISO 2631-1).
    We,
    /// Motion sickness, vertical (ISO 2631-1).
    Wf,
    /// Vertical beneath the head, recumbent (ISO 2631-1).
    Wj,
    /// Vertical z (ISO 2631-1).
    Wk,
    /// Buildings, undefined posture (ISO 2631-2).
    Wm,
}

impl Weighting {
    /// All weightings, in alphabetical order.
    pub const ALL: [Weighting; 8] = [
        Weighting::Wb,
        Weighting::Wc,
        Weighting::Wd,
        Weighting::We,
        Weighting::Wf,
        Weighting::Wj,
        Weighting::Wk,
        Weighting::Wm,
    ];

    /// The name as written in the standards ("Wk", ...).
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wb => "Wb",
            Weighting::Wc => "Wc",
            Weighting::Wd => "Wd",
            Weighting::We => "We",
            Weighting::Wf => "Wf",
            Weighting::Wj => "Wj",
            Weighting::Wk => "Wk",
            Weighting::Wm => "Wm",
        }
    }

    /// The parameters of ISO 8041 (Table "Parameters of the frequency weightings").
    /// `None` stands for the standard's ∞ (stage term absent).
    pub fn params(self) -> WeightingParams {
        let inf = None;
        let p = |f1, f2, f3, f4, q4, f5, q5, f6, q6, k| WeightingParams { f1, f2, f3, f4, q4, f5, q5, f6, q6, k };
        match self {
            Weighting::Wb => p(0.4, 100.0, Some(16.0), Some(16.0), 0.55, Some(2.5), 0.9, Some(4.0), 0.95, 1.024),
            Weighting::Wc => p(0.4, 100.0, Some(8.0), Some(8.0), 0.63, inf, 1.0, inf, 1.0, 1.0),
            Weighting::Wd => p(0.4, 100.0, Some(2.0), Some(2.0), 0.63, inf, 1.0, inf, 1.0, 1.0),
            Weighting::We => p(0.4, 100.0, Some(1.0), Some(1.0), 0.63, inf, 1.0, inf, 1.0, 1.0),
            Weighting::Wf => p(0.08, 0.63, inf, Some(0.25), 0.86, Some(0.0625), 0.80, Some(0.10), 0.80, 1.0),
            Weighting::Wj => p(0.4, 100.0, inf, inf, 1.0, Some(3.75), 0.91, Some(5.32), 0.91, 1.0),
            Weighting::Wk => p(0.4, 100.0, Some(12.5), Some(12.5), 0.63, Some(2.37), 0.91, Some(3.35), 0.91, 1.0),
            // f1 = 10^-0.1 Hz, f3 = f4 = 1/(0.028·2π) Hz (exact values of ISO 8041 / ISO 2631-2).
            Weighting::Wm => {
                let f34 = 1.0 / (0.028 * 2.0 * PI);
                p(10f64.powf(-0.1), 100.0, Some(f34), Some(f34), 0.5, inf, 1.0, inf, 1.0, 1.0)
            }
        }
    }

    /// The analogue stages (one second-order section each), without the gain K.
    pub fn analog_stages(self) -> Vec<AnalogSection> {
        let p = self.params();
        let w = |f: f64| 2.0 * PI * f;
        let mut stages = Vec::with_capacity(4);
        let w1 = w(p.f1);
        stages.push(AnalogSection {
            kind: StageKind::HighPass,
            b: [1.0, 0.0, 0.0],
            a: [1.0, SQRT_2 * w1, w1 * w1],
            corner_hz: p.f1,
        });
        let w2 = w(p.f2);
        stages.push(AnalogSection {
            kind: StageKind::LowPass,
            b: [0.0, 0.0, w2 * w2],
            a: [1.0, SQRT_2 * w2, w2 * w2],
            corner_hz: p.f2,
        });
        if let Some(f4) = p.f4 {
            let w4 = w(f4);
            // (1 + p/ω3)/(1 + p/(Q4ω4) + p²/ω4²) multiplied through by ω4².
            let b1 = p.f3.map_or(0.0, |f3| w4 * w4 / w(f3));
            stages.push(AnalogSection {
                kind: StageKind::Transition,
                b: [0.0, b1, w4 * w4],
                a: [1.0, w4 / p.q4, w4 * w4],
                corner_hz: f4,
            });
        }
        if let (Some(f5), Some(f6)) = (p.f5, p.f6) {
            let (w5, w6) = (w(f5), w(f6));
            // (1 + p/(Q5ω5) + p²/ω5²)/(1 + p/(Q6ω6) + p²/ω6²)·(ω5/ω6)², multiplied through by ω6²:
            // numerator (p² + p·ω5/Q5 + ω5²), denominator (p² + p·ω6/Q6 + ω6²).
            stages.push(AnalogSection {
                kind: StageKind::UpwardStep,
                b: [1.0, w5 / p.q5, w5 * w5],
                a: [1.0, w6 / p.q6, w6 * w6],
                corner_hz: (f5 * f6).sqrt(),
            });
        }
        stages
    }

    /// Magnitude of the analogue weighting |W(j2πf)| including K (what ISO 8041 Annex B tabulates).
    pub fn analog_magnitude(self, f_hz: f64) -> f64 {
        let k = self.params().k;
        self.analog_stages().iter().fold(k, |acc, s| acc * s.response(f_hz).abs())
    }
}

impl fmt::Display for Weighting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Weighting {
    type Err = ComfortError;
    fn from_str(s: &str) -> Result<Self, ComfortError> {
        Weighting::ALL.iter().copied().find(|w| w.name().eq_ignore_ascii_case(s.trim())).ok_or_else(|| {
            let names: Vec<&str> = Weighting::ALL.iter().map(|w| w.name()).collect();
            ComfortError::UnknownWeighting { name: s.to_string(), expected: names.join(", ") }
        })
    }
}

/// Parameters of one weighting (ISO 8041). Frequencies in Hz; `None` = ∞.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeightingParams {
    /// Band-limiting high-pass corner.
    pub f1: f64,
    /// Band-limiting low-pass corner.
    pub f2: f64,
    /// Acceleration-velocity transition, numerator corner.
    pub f3: Option<f64>,
    /// Acceleration-velocity transition, denominator corner.
    pub f4: Option<f64>,
    /// Quality factor of the transition.
    pub q4: f64,
    /// Upward step, numerator corner.
    pub f5: Option<f64>,
    /// Quality factor at f5.
    pub q5: f64,
    /// Upward step, denominator corner.
    pub f6: Option<f64>,
    /// Quality factor at f6.
    pub q6: f64,
    /// Gain.
    pub k: f64,
}

/// Which stage of the weighting a section realises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageKind {
    /// Band-limiting high-pass.
    HighPass,
    /// Band-limiting low-pass.
    LowPass,
    /// Acceleration-velocity transition.
    Transition,
    /// Upward step.
    UpwardStep,
}

/// An analogue second-order section `H(s) = (b0 s² + b1 s + b2) / (a0 s² + a1 s + a2)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalogSection {
    /// The stage this section realises.
    pub kind: StageKind,
    /// Numerator coefficients, descending powers of s.
    pub b: [f64; 3],
    /// Denominator coefficients, descending powers of s.
    pub a: [f64; 3],
    /// Characteristic frequency (pre-warping / matching frequency), Hz.
    pub corner_hz: f64,
}

impl AnalogSection {
    /// Complex response at frequency `f_hz`.
    pub fn response(&self, f_hz: f64) -> Complex {
        let s = Complex::new(0.0, 2.0 * PI * f_hz);
        let poly = |c: &[f64; 3]| s * s * c[0] + s * c[1] + Complex::new(c[2], 0.0);
        poly(&self.b) / poly(&self.a)
    }
}

/// A small complex number type (enough for transfer functions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Complex {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Complex {
    /// `re + j·im`.
    pub fn new(re: f64, im: f64) -> Self {
        Complex { re, im }
    }
    /// Modulus.
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    /// e^self.
    pub fn exp(self) -> Self {
        let m = self.re.exp();
        Complex::new(m * self.im.cos(), m * self.im.sin())
    }
    /// Principal square root.
    pub fn sqrt(self) -> Self {
        let r = self.abs();
        let re = ((r + self.re) / 2.0).max(0.0).sqrt();
        let im = ((r - self.re) / 2.0).max(0.0).sqrt();
        Complex::new(re, if self.im < 0.0 { -im } else { im })
    }
}

impl std::ops::Add for Complex {
    type Output = Complex;
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
}
impl std::ops::Sub for Complex {
    type Output = Complex;
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
}
impl std::ops::Mul for Complex {
    type Output = Complex;
    fn mul(self, o: Complex) -> Complex {
        Complex::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
}
impl std::ops::Mul<f64> for Complex {
    type Output = Complex;
    fn mul(self, k: f64) -> Complex {
        Complex::new(self.re * k, self.im * k)
    }
}
impl std::ops::Div for Complex {
    type Output = Complex;
    fn div(self, o: Complex) -> Complex {
        let d = o.re * o.re + o.im * o.im;
        Complex::new((self.re * o.re + self.im * o.im) / d, (self.im * o.re - self.re * o.im) / d)
    }
}

/// How an analogue section is turned into a digital biquad.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Discretisation {
    /// Poles mapped exactly (z = e^{pT}); numerator chosen so that the digital magnitude equals
    /// the analogue one at 0 Hz, at the section's characteristic frequency and at fs/2
    /// (magnitude matching in the manner of M. Vicanek, "Matched Second Order Digital Filters",
    /// 2016). Minimum-phase numerator; the phase is close to, not equal to, the analogue one.
    #[default]
    MatchedMagnitude,
    /// Bilinear transform pre-warped at the section's characteristic frequency (f1 for the
    /// high-pass, f2 for the low-pass, f4 for the transition, √(f5·f6) for the upward step).
    Bilinear,
}

/// A digital second-order section `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`,
/// transposed direct form II.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Biquad {
    /// Numerator.
    pub b: [f64; 3],
    /// Denominator a1, a2 (a0 = 1).
    pub a: [f64; 2],
    s1: f64,
    s2: f64,
}

impl Biquad {
    /// A section from its coefficients (state zero).
    pub fn new(b: [f64; 3], a: [f64; 2]) -> Self {
        Biquad { b, a, s1: 0.0, s2: 0.0 }
    }

    /// Bilinear transform of `sec` at `fs`, pre-warped at `f_warp` (must be below fs/2).
    pub fn bilinear(sec: &AnalogSection, fs: f64, f_warp: f64) -> Self {
        let wt = 2.0 * PI * f_warp;
        let c = wt / (wt / (2.0 * fs)).tan();
        let (b, a) = (sec.b, sec.a);
        let c2 = c * c;
        let nb = [b[0] * c2 + b[1] * c + b[2], 2.0 * (b[2] - b[0] * c2), b[0] * c2 - b[1] * c + b[2]];
        let na = [a[0] * c2 + a[1] * c + a[2], 2.0 * (a[2] - a[0] * c2), a[0] * c2 - a[1] * c + a[2]];
        Biquad::new([nb[0] / na[0], nb[1] / na[0], nb[2] / na[0]], [na[1] / na[0], na[2] / na[0]])
    }

    /// Matched poles, magnitude-matched numerator (see [`Discretisation::MatchedMagnitude`]).
    pub fn matched_magnitude(sec: &AnalogSection, fs: f64, f_match: f64) -> Self {
        let t = 1.0 / fs;
        let [a0, a1, a2] = sec.a;
        let disc = Complex::new(a1 * a1 - 4.0 * a0 * a2, 0.0).sqrt();
        let p1 = (Complex::new(-a1, 0.0) + disc) * (1.0 / (2.0 * a0));
        let p2 = (Complex::new(-a1, 0.0) - disc) * (1.0 / (2.0 * a0));
        let z1 = (p1 * t).exp();
        let z2 = (p2 * t).exp();
        let da1 = -(z1 + z2).re;
        let da2 = (z1 * z2).re;
        // |H(e^{jω})|² = (B0 φ0 + B1 φ1 + B2 φ2)/(A0 φ0 + A1 φ1 + A2 φ2),
        // φ1 = sin²(ω/2), φ0 = 1 − φ1, φ2 = 4 φ0 φ1.
        let big_a = [(1.0 + da1 + da2).powi(2), (1.0 - da1 + da2).powi(2), -4.0 * da2];
        let mag2 = |f: f64| sec.response(f).abs().powi(2);
        let b0 = mag2(0.0) * big_a[0];
        let b1 = mag2(fs / 2.0) * big_a[1];
        let w = 2.0 * PI * f_match / fs;
        let phi1 = (w / 2.0).sin().powi(2);
        let phi0 = 1.0 - phi1;
        let phi2 = 4.0 * phi0 * phi1;
        let den = big_a[0] * phi0 + big_a[1] * phi1 + big_a[2] * phi2;
        let b2 = (mag2(f_match) * den - b0 * phi0 - b1 * phi1) / phi2;
        let (r0, r1) = (b0.max(0.0).sqrt(), b1.max(0.0).sqrt());
        let ww = 0.5 * (r0 + r1);
        let nb1 = 0.5 * (r0 - r1);
        // W² + B2 may come out a rounding error below zero (high-pass: B0 = 0).
        let nb0 = 0.5 * (ww + (ww * ww + b2).max(0.0).sqrt());
        let nb2 = if nb0 != 0.0 { -b2 / (4.0 * nb0) } else { 0.0 };
        Biquad::new([nb0, nb1, nb2], [da1, da2])
    }

    /// Complex response at `f_hz` for sampling rate `fs`.
    pub fn response(&self, f_hz: f64, fs: f64) -> Complex {
        let w = 2.0 * PI * f_hz / fs;
        let z1 = Complex::new(w.cos(), -w.sin()); // z⁻¹
        let z2 = z1 * z1;
        let num = Complex::new(self.b[0], 0.0) + z1 * self.b[1] + z2 * self.b[2];
        let den = Complex::new(1.0, 0.0) + z1 * self.a[0] + z2 * self.a[1];
        num / den
    }

    /// One sample through the section.
    pub fn process(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.s1;
        self.s1 = self.b[1] * x - self.a[0] * y + self.s2;
        self.s2 = self.b[2] * x - self.a[1] * y;
        y
    }

    /// Clear the state.
    pub fn reset(&mut self) {
        self.s1 = 0.0;
        self.s2 = 0.0;
    }

    /// Set the state to the steady state for a constant input `u`; returns the steady output.
    pub fn prime(&mut self, u: f64) -> f64 {
        let dc = (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1]);
        let y = dc * u;
        self.s2 = self.b[2] * u - self.a[1] * y;
        self.s1 = y - self.b[0] * u;
        y
    }
}

/// A frequency weighting as a cascade of digital biquads at a fixed sampling rate.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightingFilter {
    weighting: Weighting,
    fs: f64,
    gain: f64,
    sections: Vec<Biquad>,
}

impl WeightingFilter {
    /// The filter with the default discretisation ([`Discretisation::MatchedMagnitude`]).
    pub fn new(weighting: Weighting, fs: f64) -> Result<Self, ComfortError> {
        Self::with_discretisation(weighting, fs, Discretisation::default())
    }

    /// The filter with a chosen discretisation. The sampling rate must exceed twice every
    /// stage's characteristic frequency (for the weightings with f2 = 100 Hz: fs > 200 Hz;
    /// the validation against ISO 8041 is for fs = 1 kHz).
    pub fn with_discretisation(weighting: Weighting, fs: f64, disc: Discretisation) -> Result<Self, ComfortError> {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(ComfortError::SamplingRate(fs));
        }
        let stages = weighting.analog_stages();
        let mut sections = Vec::with_capacity(stages.len());
        for s in &stages {
            if s.corner_hz >= fs / 2.0 {
                return Err(ComfortError::SamplingRateTooLow { weighting, fs, corner_hz: s.corner_hz });
            }
            sections.push(match disc {
                Discretisation::MatchedMagnitude => Biquad::matched_magnitude(s, fs, s.corner_hz),
                Discretisation::Bilinear => Biquad::bilinear(s, fs, s.corner_hz),
            });
        }
        Ok(WeightingFilter { weighting, fs, gain: weighting.params().k, sections })
    }

    /// The weighting.
    pub fn weighting(&self) -> Weighting {
        self.weighting
    }

    /// Sampling rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.fs
    }

    /// The digital sections (one per analogue stage, in the order of [`Weighting::analog_stages`]).
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// Magnitude of the digital response at `f_hz` (including K).
    pub fn magnitude(&self, f_hz: f64) -> f64 {
        self.sections.iter().fold(self.gain, |acc, s| acc * s.response(f_hz, self.fs).abs())
    }

    /// One sample through the filter.
    pub fn process(&mut self, x: f64) -> f64 {
        let mut y = x * self.gain;
        for s in &mut self.sections {
            y = s.process(y);
        }
        y
    }

    /// Filter a whole signal (from the current state).
    pub fn filter(&mut self, x: &[f64]) -> Vec<f64> {
        x.iter().map(|&v| self.process(v)).collect()
    }

    /// Clear the state.
    pub fn reset(&mut self) {
        self.sections.iter_mut().for_each(Biquad::reset);
    }

    /// Set the state as if the input had been constant at `x0` forever (all weightings block
    /// DC, so the output then starts at 0 instead of with the step response to `x0`, e.g. to
    /// gravity in a z acceleration). A signal that starts at 0 is unaffected.
    pub fn prime(&mut self, x0: f64) {
        let mut u = x0 * self.gain;
        for s in &mut self.sections {
            u = s.prime(u);
        }
    }

    /// Filter a whole signal from the steady state for its first sample (see [`Self::prime`]).
    pub fn filter_primed(&mut self, x: &[f64]) -> Vec<f64> {
        if let Some(&x0) = x.first() {
            self.prime(x0);
        }
        self.filter(x)
    }
}

/// Apply `weighting` to `x` sampled at `fs` (filter starts at rest).
pub fn weight(x: &[f64], weighting: Weighting, fs: f64) -> Result<Vec<f64>, ComfortError> {
    Ok(WeightingFilter::new(weighting, fs)?.filter(x))
}
