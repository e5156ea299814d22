//! The controller FMU's step on a second thread while the plant FMU steps on the calling
//! one. In Jacobi order both FMUs step from the values at the same communication point, so
//! their two steps are independent: side by side on two cores a communication step costs
//! about the longer of the two (the plant's) instead of their sum. Each instance gets the
//! same FMI calls, with the same arguments and in the same order, as when both step on one
//! thread, so the results are bit-identical (docs/master.md, "Concurrent stepping").
//!
//! The controller's side of the exchange — its instance, the [`Inbox`] of inputs it is
//! given and the [`Outbox`] of outputs read from it — is handed over in turns: the calling
//! thread has it between steps (it delivers the plant's outputs into the inbox, takes the
//! controller's outputs from the outbox, reads results rows); [`ControllerThread::start`]
//! hands it to the worker for one step (inputs written, `fmi2DoStep`, outputs read);
//! [`Pending::finish`] waits until the worker has handed it back. The [`Pending`] token
//! borrows the [`ControllerThread`] mutably, so the borrow checker keeps the calling thread
//! off the controller's side while the worker has it; and every way back to the side
//! (`parts`, `start`, `busy`) first waits for a reply still outstanding, so that even a
//! forgotten token cannot let both threads at it.
//!
//! A step takes under a microsecond, so both sides wait by spinning; a side that waits
//! longer than [`SPIN_BUDGET`] parks (the worker) or yields (the caller) instead of burning
//! the core. A slow hand-over — the worker found parked although it was stepping the step
//! before, or the caller's wait longer than the budget — means that the two threads do not
//! have two cores to themselves (other runs, other programs): the rule of [`Fallback`] then
//! has the calling thread step the controller itself for a while. What one thread writes
//! and the other spins on sits on cache lines of its own: a request line (step number, t,
//! h) and a reply line (step number, failed), so that a step moves as few cache lines
//! between the cores as it can (a round trip between the two cores of the benchmark machine
//! costs about 110 ns).
//!
//! The worker calls the controller instance from another thread than the one that
//! instantiated it. This project's FMUs (`fmi_shell`) keep no thread-local state and take
//! their logger through the instance, so any thread may call them, one call at a time; the
//! master steps another FMU pair on one thread unless told otherwise (`--threads 2`),
//! because FMI 2.0 does not promise that for every FMU.

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::Thread;
use std::time::{Duration, Instant};

use crate::cosim::{Inbox, Outbox};
use crate::fmu::Instance;

/// How long a side spins before it parks (the worker) or yields (the caller).
pub const SPIN_BUDGET: Duration = Duration::from_micros(50);

/// Request step number that ends the worker.
const STOP: u64 = u64::MAX;

/// When the calling thread steps the controller itself instead of the worker: after
/// [`Self::SLOW_LIMIT`] slow hand-overs within [`Self::WINDOW`] steps it does for
/// [`Self::FIRST_PAUSE`] steps, twice as long after every further window that ends so (at
/// most [`Self::LONGEST_PAUSE`]); a window without a slow hand-over resets the pause. The
/// first hand-over after a pause (the worker parked meanwhile) is not counted. Measured on
/// the two-core machine: two runs at once took 65 s without this rule and 3.1 s with it
/// (3.0 s with one thread each; docs/master.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Fallback {
    /// Steps begun so far.
    begun: u64,
    /// Steps up to and including this one are stepped here.
    here_through: u64,
    /// The next pause [steps].
    pause: u64,
    window_start: u64,
    slow: u32,
    /// The step begun last went to the worker.
    previous_on_worker: bool,
    /// The step just begun runs on the worker right after a step that ran on it too.
    follows_worker: bool,
    /// Steps begun on the worker and here, and the pauses taken.
    pub on_worker: u64,
    pub here: u64,
    pub pauses: u32,
}

impl Fallback {
    /// Steps over which slow hand-overs are counted.
    pub const WINDOW: u64 = 4096;
    /// Slow hand-overs within a window that start a pause.
    pub const SLOW_LIMIT: u32 = 3;
    /// The first pause [steps].
    pub const FIRST_PAUSE: u64 = 1 << 16;
    /// The longest pause (about 35 min of a 1 ms run).
    pub const LONGEST_PAUSE: u64 = 1 << 21;

    pub fn new() -> Self {
        Fallback {
            begun: 0,
            here_through: 0,
            pause: Self::FIRST_PAUSE,
            window_start: 1,
            slow: 0,
            previous_on_worker: false,
            follows_worker: false,
            on_worker: 0,
            here: 0,
            pauses: 0,
        }
    }

    /// Begins a step: whether it goes to the worker.
    pub fn begin(&mut self) -> bool {
        self.begun += 1;
        if self.begun <= self.here_through {
            self.here += 1;
            (self.previous_on_worker, self.follows_worker) = (false, false);
            return false;
        }
        if self.begun - self.window_start >= Self::WINDOW {
            if self.slow == 0 {
                self.pause = Self::FIRST_PAUSE;
            }
            (self.window_start, self.slow) = (self.begun, 0);
        }
        (self.previous_on_worker, self.follows_worker) = (true, self.previous_on_worker);
        self.on_worker += 1;
        true
    }

    /// The calling thread did work of its own before the next step (a results row, a
    /// progress report) that may outlast the spin budget: a parked worker at the next
    /// hand-over is then no sign of shared cores.
    pub fn caller_was_busy(&mut self) {
        self.previous_on_worker = false;
    }

    /// Books the step just begun on the worker as a slow hand-over (at most once per
    /// step; not the first step after a pause, when the worker was parked on purpose).
    pub fn slow(&mut self) {
        if !self.follows_worker {
            return;
        }
        self.follows_worker = false;
        self.slow += 1;
        if self.slow >= Self::SLOW_LIMIT {
            self.here_through = self.begun + self.pause;
            self.pause = (2 * self.pause).min(Self::LONGEST_PAUSE);
            (self.window_start, self.slow) = (self.here_through + 1, 0);
            self.pauses += 1;
        }
    }
}

impl Default for Fallback {
    fn default() -> Self {
        Self::new()
    }
}

/// The controller's side of the exchange: what a step works on.
struct Side<'a> {
    instance: &'a mut Instance,
    inbox: &'a mut Inbox,
    outbox: &'a mut Outbox,
}

/// What the worker alone writes during its steps.
struct Record {
    /// The error of the last step that failed.
    error: Option<String>,
    /// Wall time inside `do_step` [s] (measured when profiling).
    busy: f64,
    profile: bool,
}

/// A value on cache lines of its own (two 64-byte lines, for the adjacent-line prefetch),
/// so that a write by one thread does not evict what the other spins on or reads.
#[repr(align(128))]
struct Line<T>(T);

/// The calling thread's request: step number (from 1; [`STOP`] ends the worker) and the
/// step's start and length (their bits, published by the Release store of `step`).
struct Request {
    step: AtomicU64,
    t: AtomicU64,
    h: AtomicU64,
}

/// The worker's reply: the step number it finished last and whether that step failed.
struct Reply {
    step: AtomicU64,
    failed: AtomicBool,
}

/// The state both threads see.
struct Shared<'a> {
    request: Line<Request>,
    reply: Line<Reply>,
    /// The worker is parked (or about to park) and needs an unpark to see a request.
    parked: Line<AtomicBool>,
    side: Line<UnsafeCell<Side<'a>>>,
    record: Line<UnsafeCell<Record>>,
}

// SAFETY: `side` and `record` are touched by one thread at a time: by the worker from the
// moment it sees a new request (Acquire) until it publishes the reply (Release), and by the
// calling thread only after the reply to every request it made (`ControllerThread::settle`,
// Acquire). The controller instance inside may be called from another thread than the one
// that made it (this project's FMUs: the module documentation); inbox and outbox are plain
// buffers.
unsafe impl Sync for Shared<'_> {}

/// The controller's side of the exchange with a worker thread that steps it on request.
pub struct ControllerThread<'s, 'a> {
    shared: &'s Shared<'a>,
    worker: Thread,
    /// Steps handed to the worker so far.
    issued: u64,
    /// Where the next steps go.
    fallback: Fallback,
    /// Whether slow hand-overs make the calling thread step the controller for a while.
    may_fall_back: bool,
    /// Wall time the calling thread spent in the controller's `do_step` [s] (profiling).
    busy_here: f64,
}

/// A step of the controller that runs on the worker; [`Pending::finish`] waits for it.
/// Dropped without `finish` (an error elsewhere ended the step early), the next way back to
/// the controller's side waits for it instead (`settle`).
#[must_use = "finish() returns the controller step's result"]
pub struct Pending<'t, 's, 'a> {
    thread: &'t mut ControllerThread<'s, 'a>,
}

/// One controller step: its inputs written, `do_step`, its outputs read.
fn step(side: &mut Side<'_>, record: &mut Record, t: f64, h: f64) -> Result<(), String> {
    side.inbox.write(side.instance)?;
    let clock = record.profile.then(Instant::now);
    let stepped = side.instance.do_step(t, h);
    record.busy += clock.map_or(0.0, |c| c.elapsed().as_secs_f64());
    stepped?;
    side.outbox.read(side.instance)
}

/// Spins until `ready`; once the wait is longer than [`SPIN_BUDGET`], `idle` (park or
/// yield) runs between looks instead of the spin. Whether it had to run `idle`. The clock
/// is first read after 64 spins (the budget counts from there): a short wait, the common
/// one, reads no clock.
fn wait(mut ready: impl FnMut() -> bool, mut idle: impl FnMut()) -> bool {
    let mut started = None;
    let mut spins = 0u32;
    let mut idled = false;
    while !ready() {
        spins = spins.wrapping_add(1);
        if spins % 64 == 0 && started.get_or_insert_with(Instant::now).elapsed() > SPIN_BUDGET {
            idle();
            idled = true;
        } else {
            std::hint::spin_loop();
        }
    }
    idled
}

/// The worker's loop: wait for a request (spinning, then parked), do the step, reply.
fn serve(shared: &Shared<'_>) {
    let request = &shared.request.0;
    let mut seen = 0;
    loop {
        let park = || {
            // Announce the park, then look once more: a request stored before the
            // announcement is seen here, one stored after it comes with an unpark (both
            // sides use SeqCst, so neither misses the other).
            shared.parked.0.store(true, Ordering::SeqCst);
            if request.step.load(Ordering::SeqCst) == seen {
                std::thread::park();
            }
            shared.parked.0.store(false, Ordering::SeqCst);
        };
        wait(|| request.step.load(Ordering::Acquire) != seen, park);
        let number = request.step.load(Ordering::Acquire);
        if number == STOP {
            return;
        }
        seen = number;
        let t = f64::from_bits(request.t.load(Ordering::Relaxed));
        let h = f64::from_bits(request.h.load(Ordering::Relaxed));
        // SAFETY: the calling thread published this request (Release, seen with Acquire
        // above) and keeps off the side and the record until the reply.
        let (side, record) = unsafe { (&mut *shared.side.0.get(), &mut *shared.record.0.get()) };
        // A panic in the master's own code must not leave the caller waiting for a reply.
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| step(side, record, t, h)))
            .unwrap_or_else(|_| Err(format!("controller step at t = {t}: internal error (panic) in the master")));
        let failed = result.is_err();
        record.error = result.err();
        shared.reply.0.failed.store(failed, Ordering::Relaxed);
        shared.reply.0.step.store(number, Ordering::Release);
    }
}

/// Runs `body` with the controller's side of the exchange (`instance`, the `inbox` of its
/// inputs, the `outbox` of outputs read from it) served by a worker thread spawned in a
/// scope of its own; the worker ends when `body` returns (or unwinds). `may_fall_back`:
/// the [`Fallback`] rule applies (otherwise every step goes to the worker). An error if the
/// thread cannot be started.
pub fn with_controller_thread<R>(
    instance: &mut Instance,
    inbox: &mut Inbox,
    outbox: &mut Outbox,
    profile: bool,
    may_fall_back: bool,
    body: impl FnOnce(&mut ControllerThread<'_, '_>) -> R,
) -> Result<R, String> {
    let shared = Shared {
        request: Line(Request { step: AtomicU64::new(0), t: AtomicU64::new(0), h: AtomicU64::new(0) }),
        reply: Line(Reply { step: AtomicU64::new(0), failed: AtomicBool::new(false) }),
        parked: Line(AtomicBool::new(false)),
        side: Line(UnsafeCell::new(Side { instance, inbox, outbox })),
        record: Line(UnsafeCell::new(Record { error: None, busy: 0.0, profile })),
    };
    std::thread::scope(|scope| {
        let handle = std::thread::Builder::new()
            .name("hevsim-controller".to_owned())
            // The main thread's size, so that a controller needs no more stack beside the
            // plant than on the calling thread.
            .stack_size(8 << 20)
            .spawn_scoped(scope, || serve(&shared))
            .map_err(|e| format!("cannot start the controller's thread ({e}); run with --threads 1"))?;
        /// Stops the worker however `body` ends, so that the scope can join it.
        struct Stop<'s, 'a>(&'s Shared<'a>, Thread);
        impl Drop for Stop<'_, '_> {
            fn drop(&mut self) {
                self.0.request.0.step.store(STOP, Ordering::SeqCst);
                self.1.unpark();
            }
        }
        let _stop = Stop(&shared, handle.thread().clone());
        let mut thread = ControllerThread {
            shared: &shared,
            worker: handle.thread().clone(),
            issued: 0,
            fallback: Fallback::new(),
            may_fall_back,
            busy_here: 0.0,
        };
        let result = body(&mut thread);
        thread.settle();
        Ok(result)
    })
}

impl<'s, 'a> ControllerThread<'s, 'a> {
    /// Waits for the reply to the last request, if it is still outstanding; whether the
    /// wait was slow (longer than the spin budget).
    fn settle(&mut self) -> bool {
        let (reply, issued) = (&self.shared.reply.0, self.issued);
        if reply.step.load(Ordering::Acquire) == issued {
            return false;
        }
        wait(|| reply.step.load(Ordering::Acquire) == issued, std::thread::yield_now)
    }

    /// The instance, its inputs and its outputs, for the calling thread between steps.
    pub fn parts(&mut self) -> (&mut Instance, &mut Inbox, &mut Outbox) {
        self.settle();
        // SAFETY: the worker replied to every request (`settle`), so it waits for the
        // next one and does not touch the side.
        let side = unsafe { &mut *self.shared.side.0.get() };
        (&mut *side.instance, &mut *side.inbox, &mut *side.outbox)
    }

    /// Wall time spent in the controller's `do_step` so far [s] (with profiling): on the
    /// worker, and here during pauses.
    pub fn busy(&mut self) -> (f64, f64) {
        self.settle();
        // SAFETY: as in `parts`.
        let on_worker = unsafe { (*self.shared.record.0.get()).busy };
        (on_worker - self.busy_here, self.busy_here)
    }

    /// Where the steps went so far.
    pub fn fallback(&self) -> &Fallback {
        &self.fallback
    }

    /// See [`Fallback::caller_was_busy`].
    pub fn caller_was_busy(&mut self) {
        self.fallback.caller_was_busy();
    }

    /// Begins one step from `t` to `t + h` (inputs written, `do_step`, outputs read): on
    /// the worker, or here while the [`Fallback`] rule pauses the worker.
    pub fn start(&mut self, t: f64, h: f64) -> Step<'_, 's, 'a> {
        self.settle();
        if !self.fallback.begin() {
            // SAFETY: as in `parts`.
            let (side, record) = unsafe { (&mut *self.shared.side.0.get(), &mut *self.shared.record.0.get()) };
            let before = record.busy;
            let result = step(side, record, t, h);
            self.busy_here += record.busy - before;
            return Step::Done(result);
        }
        let request = &self.shared.request.0;
        request.t.store(t.to_bits(), Ordering::Relaxed);
        request.h.store(h.to_bits(), Ordering::Relaxed);
        self.issued += 1;
        request.step.store(self.issued, Ordering::SeqCst);
        if self.shared.parked.0.load(Ordering::SeqCst) {
            self.worker.unpark();
            // It was stepping the step before: it should have been spinning for this one.
            self.note_slow();
        }
        Step::Running(Pending { thread: self })
    }

    fn note_slow(&mut self) {
        if self.may_fall_back {
            self.fallback.slow();
        }
    }
}

impl Pending<'_, '_, '_> {
    /// Waits for the step and returns its result (the controller's side is the caller's
    /// again).
    pub fn finish(self) -> Result<(), String> {
        let thread = &mut *self.thread;
        if thread.settle() {
            thread.note_slow();
        }
        if !thread.shared.reply.0.failed.load(Ordering::Relaxed) {
            return Ok(());
        }
        // SAFETY: the worker replied to this step (Acquire in `settle`).
        let record = unsafe { &mut *thread.shared.record.0.get() };
        Err(record.error.take().unwrap_or_else(|| "controller step failed".to_owned()))
    }
}

/// The controller's side as the master's loop steps it: on the calling thread, or on a
/// worker ([`ControllerThread`]).
pub enum Controller<'x, 's, 'a> {
    Here { instance: &'x mut Instance, inbox: &'x mut Inbox, outbox: &'x mut Outbox, profile: bool, busy: f64 },
    Worker(&'x mut ControllerThread<'s, 'a>),
}

/// A controller step begun by [`Controller::start`].
#[must_use = "finish() returns the controller step's result"]
pub enum Step<'t, 's, 'a> {
    /// Done on the calling thread.
    Done(Result<(), String>),
    /// Running on the worker.
    Running(Pending<'t, 's, 'a>),
}

impl<'s, 'a> Controller<'_, 's, 'a> {
    /// The instance, its inputs and its outputs, between steps.
    pub fn parts(&mut self) -> (&mut Instance, &mut Inbox, &mut Outbox) {
        match self {
            Controller::Here { instance, inbox, outbox, .. } => (&mut **instance, &mut **inbox, &mut **outbox),
            Controller::Worker(thread) => thread.parts(),
        }
    }

    /// Whether steps go to a worker thread (beside the plant's).
    pub fn beside(&self) -> bool {
        matches!(self, Controller::Worker(_))
    }

    /// The calling thread did work of its own before the next step that may outlast the
    /// spin budget ([`Fallback::caller_was_busy`]).
    pub fn caller_was_busy(&mut self) {
        if let Controller::Worker(thread) = self {
            thread.caller_was_busy();
        }
    }

    /// Begins a step from `t` to `t + h` (inputs written, `do_step`, outputs read): here
    /// at once, or on the worker.
    pub fn start(&mut self, t: f64, h: f64) -> Step<'_, 's, 'a> {
        match self {
            Controller::Here { instance, inbox, outbox, profile, busy } => {
                let mut side = Side { instance, inbox, outbox };
                let mut record = Record { error: None, busy: *busy, profile: *profile };
                let result = step(&mut side, &mut record, t, h);
                *busy = record.busy;
                Step::Done(result)
            }
            Controller::Worker(thread) => thread.start(t, h),
        }
    }

    /// Wall time spent in the controller's `do_step` so far [s] (with profiling): beside
    /// the plant, and on the calling thread.
    pub fn busy(&mut self) -> (f64, f64) {
        match self {
            Controller::Here { busy, .. } => (0.0, *busy),
            Controller::Worker(thread) => thread.busy(),
        }
    }

    /// Steps the controller took on the worker and on the calling thread, and the pauses.
    pub fn placement(&self) -> (u64, u64, u32) {
        match self {
            Controller::Here { .. } => (0, 0, 0),
            Controller::Worker(thread) => {
                let f = thread.fallback();
                (f.on_worker, f.here, f.pauses)
            }
        }
    }
}

impl Step<'_, '_, '_> {
    /// The step's result, once it is done.
    pub fn finish(self) -> Result<(), String> {
        match self {
            Step::Done(result) => result,
            Step::Running(pending) => pending.finish(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Fallback;

    /// Runs `steps` steps through the rule; `slow(k)` says whether step k (from 1), if it
    /// goes to the worker, is a slow hand-over. Returns where each step went.
    fn drive(steps: u64, slow: impl Fn(u64) -> bool) -> (Fallback, Vec<bool>) {
        let mut f = Fallback::new();
        let placed = (1..=steps)
            .map(|k| {
                let worker = f.begin();
                if worker && slow(k) {
                    f.slow();
                }
                worker
            })
            .collect();
        (f, placed)
    }

    #[test]
    fn windows_are_4096_steps_and_the_caller_s_own_work_is_not_counted() {
        // Slow hand-overs at steps 4094-4096 fall into the first window (steps 1-4096).
        let (f, _) = drive(4200, |k| (4094..=4096).contains(&k));
        assert_eq!(f.pauses, 1);
        // At 4095-4097 they straddle two windows: no pause.
        let (f, _) = drive(4200, |k| (4095..=4097).contains(&k));
        assert_eq!(f.pauses, 0);
        // A parked worker after the caller's own work (a results row) is not counted.
        let mut f = Fallback::new();
        for _ in 0..10 {
            assert!(f.begin());
            f.caller_was_busy();
            assert!(f.begin());
            f.slow();
        }
        assert_eq!(f.pauses, 0);
    }

    #[test]
    fn steps_stay_on_the_worker_while_hand_overs_are_fast_or_rare() {
        let (f, placed) = drive(100_000, |_| false);
        assert!(placed.iter().all(|&w| w) && f.pauses == 0 && f.on_worker == 100_000);
        // Two slow hand-overs in every window: below the limit of three.
        let (f, _) = drive(100_000, |k| k % 2048 == 1);
        assert_eq!((f.pauses, f.here), (0, 0));
    }

    #[test]
    fn slow_hand_overs_pause_the_worker_for_longer_and_longer_and_a_clean_window_resets_it() {
        // Every hand-over slow: three of them start a pause of FIRST_PAUSE steps (the
        // first of all does not follow a worker step and is not counted).
        let (f, placed) = drive(4 + Fallback::FIRST_PAUSE, |_| true);
        assert_eq!(f.pauses, 1);
        assert!(placed[..4].iter().all(|&w| w), "steps 1-4 on the worker");
        assert!(placed[4..].iter().all(|&w| !w), "then FIRST_PAUSE steps here");
        assert_eq!(f.here, Fallback::FIRST_PAUSE);
        // Back on the worker after the pause; the first step there is not slow (it was
        // parked on purpose), the next three are: a pause twice as long.
        let total = 4 + Fallback::FIRST_PAUSE + 4 + 2 * Fallback::FIRST_PAUSE + 1;
        let (f, placed) = drive(total, |_| true);
        assert_eq!(f.pauses, 2);
        let back = (4 + Fallback::FIRST_PAUSE) as usize;
        assert!(placed[back..back + 4].iter().all(|&w| w));
        assert_eq!(f.here, 3 * Fallback::FIRST_PAUSE);
        assert!(placed[total as usize - 1], "then the worker again");
        // The pause doubles up to its cap.
        let (f, _) = drive(40_000_000, |_| true);
        assert!(f.pause == Fallback::LONGEST_PAUSE && f.pauses < 30, "{} pauses", f.pauses);
        // A clean window after a pause resets the next pause to the first length.
        let slow_until = 4 + Fallback::FIRST_PAUSE + 4;
        let (f, _) = drive(slow_until + 2 * Fallback::FIRST_PAUSE + Fallback::WINDOW + 1, |k| k <= slow_until);
        assert_eq!((f.pauses, f.pause), (2, Fallback::FIRST_PAUSE));
    }
}
