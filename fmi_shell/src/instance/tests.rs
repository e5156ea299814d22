//! The state machine driven directly, with a small test model: a first-order lag
//! `dy/dt = (u - y) / tau` integrated exactly over each step, whose `tau` parameter comes
//! either from a variable or from a resource file.

use super::*;
use crate::logger::Logger;
use crate::variables::{real_var, string_var, Causality, RealVar, StringVar};
use crate::{FmuInfo, ModelError};
use serde::{Deserialize, Serialize};

const VARS: &[Variable] = &[
    Variable::real("tau", Causality::Parameter, "time constant").start(1.0).unit("s").range(1e-3, 100.0),
    Variable::string("tau_file", Causality::Parameter, "file holding tau (empty: use tau)"),
    Variable::real("u", Causality::Input, "input"),
    Variable::real("y", Causality::Output, "output"),
    Variable::real("y0", Causality::Parameter, "initial output").start(0.5),
];
const TAU: RealVar = real_var(VARS, "tau");
const TAU_FILE: StringVar = string_var(VARS, "tau_file");
const U: RealVar = real_var(VARS, "u");
const Y: RealVar = real_var(VARS, "y");
const Y0: RealVar = real_var(VARS, "y0");

struct Lag {
    tau: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct LagState {
    y: f64,
    steps: u64,
}

impl Model for Lag {
    type State = LagState;
    const INFO: FmuInfo = FmuInfo::test_model("lag", "first-order lag test model", VARS);
    fn configure(values: &Values, env: &Environment<'_>) -> Result<Self, ModelError> {
        let file = &values[TAU_FILE];
        if file.is_empty() {
            return Ok(Lag { tau: values[TAU] });
        }
        let path = env.resource(file)?;
        let text = std::fs::read_to_string(&path).map_err(|e| ModelError(format!("{}: {e}", path.display())))?;
        let tau = text.trim().parse().map_err(|_| ModelError(format!("{}: not a number", path.display())))?;
        Ok(Lag { tau })
    }
    fn initialize(&self, _t0: f64, io: &mut Values, _log: &Logger) -> Result<LagState, ModelError> {
        io[Y] = io[Y0];
        Ok(LagState { y: io[Y0], steps: 0 })
    }
    fn do_step(&self, s: &mut LagState, _t: f64, h: f64, io: &mut Values, _log: &Logger) -> Result<(), ModelError> {
        if io[U] > 1e6 {
            return Err(ModelError::new("input beyond what the lag accepts"));
        }
        s.y = io[U] + (s.y - io[U]) * (-h / self.tau).exp();
        s.steps += 1;
        io[Y] = s.y;
        Ok(())
    }
}

fn vr(name: &str) -> u32 {
    VARS.iter().position(|v| v.name == name).unwrap() as u32
}

fn new_instance() -> Instance<Lag> {
    Instance::new("lag1", &description::guid(&Lag::INFO), None, Logger::in_memory("lag1", false)).unwrap()
}

fn initialized() -> Instance<Lag> {
    let mut i = new_instance();
    assert_eq!(i.setup_experiment(0.0, Some(10.0)), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    i
}

fn y(i: &mut Instance<Lag>) -> f64 {
    let mut out = [0.0];
    assert_eq!(i.get_real(&[vr("y")], &mut out), Status::Ok);
    out[0]
}

fn last_error(i: &Instance<Lag>) -> String {
    i.logger().records().last().map(|r| r.message.clone()).unwrap_or_default()
}

#[test]
fn wrong_guid_and_empty_name_are_refused() {
    let log = Logger::in_memory("x", false);
    assert!(Instance::<Lag>::new("x", "{nope}", None, log).is_none());
    assert!(Instance::<Lag>::new("", &description::guid(&Lag::INFO), None, Logger::in_memory("", false)).is_none());
}

#[test]
fn step_follows_the_analytic_solution() {
    let mut i = initialized();
    assert_eq!(i.set_real(&[vr("u")], &[1.0]), Status::Ok);
    for k in 0..10 {
        assert_eq!(i.do_step(k as f64 * 0.1, 0.1), Status::Ok);
    }
    // y(1) = 1 - 0.5 e^-1 for y0 = 0.5, u = 1, tau = 1
    assert!((y(&mut i) - (1.0 - 0.5 * (-1.0f64).exp())).abs() < 1e-12);
}

#[test]
fn illegal_call_sequences_change_nothing() {
    let mut i = new_instance();
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert!(last_error(&i).contains("illegal call sequence"));
    let mut out = [0.0];
    assert_eq!(i.get_real(&[vr("y")], &mut out), Status::Error, "getters need initialisation mode");
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert_eq!(i.terminate(), Status::Error);
    assert_eq!(i.phase(), Phase::Instantiated);
    let mut i = initialized();
    assert_eq!(i.setup_experiment(0.0, None), Status::Error);
    assert_eq!(i.enter_initialization_mode(), Status::Error);
    assert_eq!(i.terminate(), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert_eq!(i.set_real(&[vr("u")], &[1.0]), Status::Error);
    assert_eq!(i.terminate(), Status::Error);
    assert_eq!(i.phase(), Phase::Terminated);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.phase(), Phase::Instantiated);
}

#[test]
fn do_step_checks_its_arguments() {
    let mut i = initialized();
    assert_eq!(i.do_step(0.5, 0.1), Status::Error);
    assert!(last_error(&i).contains("currentCommunicationPoint"));
    assert_eq!(i.do_step(0.0, 0.0), Status::Error);
    assert_eq!(i.do_step(0.0, -1.0), Status::Error);
    assert_eq!(i.do_step(0.0, f64::NAN), Status::Error);
    assert_eq!(i.do_step(f64::NAN, 0.1), Status::Error);
    assert_eq!(i.do_step(0.0, 11.0), Status::Error, "past the stop time");
    assert_eq!(i.phase(), Phase::StepComplete, "argument errors leave the instance usable");
    // A master whose time differs from the FMU's by rounding is accepted.
    assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    assert_eq!(i.do_step(0.1 + 1e-15, 0.1), Status::Ok);
    assert_eq!(i.do_step(0.2, 9.8), Status::Ok, "exactly to the stop time");
}

#[test]
fn setters_enforce_type_causality_phase_and_range() {
    let mut i = new_instance();
    assert_eq!(i.set_real(&[99], &[1.0]), Status::Error);
    assert!(last_error(&i).contains("unknown value reference 99"));
    assert_eq!(i.set_integer(&[vr("tau")], &[1]), Status::Error);
    assert!(last_error(&i).contains("is a Real variable"));
    assert_eq!(i.set_real(&[vr("y")], &[1.0]), Status::Error, "calculated output");
    assert_eq!(i.set_real(&[vr("tau")], &[0.0]), Status::Error, "below min");
    assert_eq!(i.set_real(&[vr("u")], &[f64::INFINITY]), Status::Error);
    // An array with one bad element changes nothing.
    assert_eq!(i.set_real(&[vr("tau"), vr("u")], &[2.0, f64::NAN]), Status::Error);
    assert_eq!(i.values()[TAU], 1.0);
    assert_eq!(i.set_real(&[vr("tau")], &[2.0, 3.0]), Status::Error, "length mismatch");
    assert_eq!(i.set_real(&[vr("tau")], &[2.0]), Status::Ok);
    let mut i = initialized();
    assert_eq!(i.set_real(&[vr("tau")], &[2.0]), Status::Error, "fixed parameter after initialisation");
    assert!(last_error(&i).contains("cannot be set in state 'stepComplete'"));
    assert_eq!(i.set_real(&[vr("u")], &[2.0]), Status::Ok);
    assert_eq!(i.set_string(&[vr("tau_file")], &["x"]), Status::Error);
}

#[test]
fn initialization_mode_getters_see_parameters() {
    let mut i = new_instance();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(y(&mut i), 0.5);
    assert_eq!(i.set_real(&[vr("y0")], &[0.25]), Status::Ok);
    assert_eq!(y(&mut i), 0.25, "outputs follow parameters set in initialisation mode");
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(y(&mut i), 0.25);
}

#[test]
fn resource_file_errors_surface_at_initialisation() {
    let mut i = new_instance();
    assert_eq!(i.set_string(&[vr("tau_file")], &["tau.txt"]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert!(last_error(&i).contains("no resource location"), "{}", last_error(&i));
    assert_eq!(i.phase(), Phase::InitializationMode);

    let dir = std::env::temp_dir().join(format!("fmi_shell_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("tau.txt"), "0.5").unwrap();
    std::fs::write(dir.join("bad.txt"), "half").unwrap();
    let uri = format!("file://{}", dir.display());
    let mut i =
        Instance::<Lag>::new("lag", &description::guid(&Lag::INFO), Some(&uri), Logger::in_memory("lag", false))
            .unwrap();
    assert_eq!(i.set_string(&[vr("tau_file")], &["bad.txt"]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert!(last_error(&i).contains("bad.txt: not a number"));
    assert_eq!(i.set_string(&[vr("tau_file")], &["tau.txt"]), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.set_real(&[vr("u")], &[1.0]), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
    assert!((y(&mut i) - (1.0 - 0.5 * (-1.0f64).exp())).abs() < 1e-12, "tau = 0.5 from the file");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn model_failure_moves_to_error_and_reset_recovers() {
    let mut i = initialized();
    assert_eq!(i.set_real(&[vr("u")], &[2e6]), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert_eq!(i.phase(), Phase::Error);
    assert!(last_error(&i).contains("input beyond"));
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    let mut out = [0.0];
    assert_eq!(i.get_real(&[vr("y")], &mut out), Status::Ok, "getters stay allowed in the error state");
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.values(), &Values::from_table(VARS));
}

#[test]
fn snapshots_continue_bit_identically_and_serialise() {
    let mut i = initialized();
    i.set_real(&[vr("u")], &[1.0]);
    i.do_step(0.0, 0.1);
    let snap = i.snapshot();
    let blob = i.serialize(&snap).unwrap();
    i.do_step(0.1, 0.1);
    let y_a = y(&mut i);
    assert_eq!(i.restore(&snap), Status::Ok);
    assert_eq!(i.time(), 0.1);
    i.do_step(0.1, 0.1);
    assert_eq!(y(&mut i).to_bits(), y_a.to_bits());

    // Into a fresh, never-initialised instance: it configures itself from the state.
    let mut fresh = new_instance();
    let back = fresh.deserialize(&blob).unwrap();
    assert_eq!(fresh.restore(&back), Status::Ok);
    assert_eq!(fresh.phase(), Phase::StepComplete);
    fresh.do_step(0.1, 0.1);
    assert_eq!(y(&mut fresh).to_bits(), y_a.to_bits());

    let mut broken = blob.clone();
    let n = broken.len();
    broken[n / 2] ^= 0xff;
    assert!(fresh.deserialize(&broken).unwrap_err().contains("CRC-32"));
    assert!(fresh.deserialize(&blob[..n - 3]).is_err());
}

#[test]
fn status_queries() {
    let mut i = initialized();
    i.do_step(0.0, 0.25);
    assert_eq!(i.real_status(StatusKind::LastSuccessfulTime), Ok(0.25));
    assert_eq!(i.boolean_status(StatusKind::Terminated), Ok(false));
    assert_eq!(i.status(StatusKind::DoStepStatus), Ok(Status::Ok));
    assert_eq!(i.status(StatusKind::PendingStatus), Err(Status::Discard));
    let fresh = new_instance();
    assert_eq!(fresh.real_status(StatusKind::LastSuccessfulTime), Err(Status::Error));
}

#[test]
fn two_instances_are_independent() {
    let mut a = initialized();
    let mut b = initialized();
    a.set_real(&[vr("u")], &[1.0]);
    a.do_step(0.0, 1.0);
    b.do_step(0.0, 1.0);
    assert_ne!(y(&mut a), y(&mut b));
    assert_eq!(y(&mut b), 0.5 * (-1.0f64).exp());
}

#[test]
fn restored_states_with_values_a_setter_would_refuse_are_rejected() {
    let mut i = initialized();
    i.do_step(0.0, 0.1);
    let good = i.snapshot();
    let mut bad = good.clone();
    bad.values[U] = f64::NAN;
    assert_eq!(i.restore(&bad), Status::Error);
    assert!(last_error(&i).contains("'u' = NaN is not finite"), "{}", last_error(&i));
    let mut bad = good.clone();
    bad.time = f64::NAN;
    assert_eq!(i.restore(&bad), Status::Error);
    let mut bad = good.clone();
    bad.values[TAU] = 1e9;
    assert_eq!(i.restore(&bad), Status::Error, "tau outside [1e-3, 100]");
    assert_eq!(i.time(), 0.1, "a refused state changes nothing");
    assert_eq!(i.restore(&good), Status::Ok);
}
