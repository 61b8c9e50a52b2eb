//! The 1 kHz haptic loop, in two exceptions of different priority:
//! - SysTick, the highest priority, is the timebase: it counts the periods begun and pends
//!   PendSV, a few instructions a millisecond;
//! - PendSV, the lowest, runs one tick of the haptic scenario (the probe's touch, then a mesh
//!   step) for [`haptic::TICKS`] ticks.
//!
//! SysTick preempts a tick that runs long, so its count of periods stays right however long a
//! tick takes: a tick's periods missed are the periods that began while it ran (a tick made
//! 7.1 ms long misses 7), and its length in periods is that count plus what SysTick's counter
//! moved. The worst DWT cycle counts of a tick and of its step are kept too.
//!
//! Each tick runs between the markers `count_begin` and `count_end`, its step after
//! `count_split` (`scenarios/src/markers.rs`), so that QEMU's
//! instruction-counting plugin (`report.sh`) can count every tick and step exactly.

use core::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use cortex_m::peripheral::scb::SystemHandler;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::{SCB, SYST};
use cortex_m_rt::exception;
use springmesh::mesh::Mesh;
use springmesh::Error;
use springmesh_scenarios::golden;
use springmesh_scenarios::haptic::{self, Haptic, Touch};
use springmesh_stm32f405::handoff::Handoff;
use springmesh_stm32f405::tick::{self, Run};

/// The loop's storage: the haptic scenario and the mesh it steps.
struct Ticker {
    haptic: Haptic,
    mesh: Option<Mesh<'static>>,
    run: Run,
    /// SysTick's reload value plus one: core clock cycles a period.
    period: u32,
}

/// Taken by PendSV for a tick while the loop runs, by [`run`] otherwise.
static TICKER: Handoff<Ticker> = Handoff::new(Ticker {
    haptic: Haptic::new(),
    mesh: None,
    run: Run::NONE,
    period: 0,
});
/// Ticks run so far: PendSV's count, which `run` waits on.
static TICKS_RUN: AtomicU32 = AtomicU32::new(haptic::TICKS);
/// Periods begun since SysTick started: SysTick's count.
static PERIODS: AtomicU32 = AtomicU32::new(0);
/// Whether SysTick should pend a tick.
static RUNNING: AtomicBool = AtomicBool::new(false);

/// Runs the haptic loop on `mesh` with integrator `method` (an index into
/// [`haptic::METHODS`]), the probe touching as `touch` says: sets it up, gives PendSV the lowest priority, starts SysTick at
/// 1 kHz of a `sysclk` Hz core clock, sleeps until the ticks are done, stops SysTick, and
/// returns what ran and the final state's hash.
pub fn run(
    syst: &mut SYST,
    scb: &mut SCB,
    sysclk: u32,
    mesh: Mesh<'static>,
    method: usize,
    touch: Touch,
) -> Result<(Run, u64), Error> {
    let reload = sysclk / 1000 - 1;
    {
        // SysTick is stopped (it is started below and stopped before `run` returns), so
        // PendSV does not hold it.
        let mut t = TICKER.take().ok_or(Error::Unconfigured)?;
        t.haptic.set_up_touching(&mesh, method, touch)?;
        t.mesh = Some(mesh);
        t.run = Run::NONE;
        t.period = reload + 1;
    }
    // SAFETY: priorities are set while neither exception can run; 0xff is the lowest, so
    // SysTick (priority 0) preempts PendSV.
    #[allow(unsafe_code)]
    unsafe {
        scb.set_priority(SystemHandler::PendSV, 0xff);
        scb.set_priority(SystemHandler::SysTick, 0);
    }
    PERIODS.store(0, Ordering::Relaxed);
    TICKS_RUN.store(0, Ordering::Release);
    RUNNING.store(true, Ordering::Release);
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(reload);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();
    while TICKS_RUN.load(Ordering::Acquire) < haptic::TICKS {
        cortex_m::asm::wfi();
    }
    RUNNING.store(false, Ordering::Release);
    syst.disable_interrupt();
    syst.disable_counter();
    // A pend left by the last SysTick finds TICKS_RUN at TICKS and returns: wait it out.
    SCB::clear_pendsv();
    // SysTick's interrupt is off and no PendSV is pending: PendSV no longer holds it.
    let t = TICKER.take().ok_or(Error::Unconfigured)?;
    Ok((t.run, golden::hash(&t.haptic.state)))
}

/// The haptic scenario's hash under `method` and `touch`, run in the loop's storage with no
/// timer: for a loop whose ticks do not fit QEMU's instruction budget (see `main`).
pub fn untimed(method: usize, touch: Touch) -> Result<u64, Error> {
    // SysTick is stopped (only `run` starts it, and it stops it before it returns): PendSV
    // does not hold it.
    let mut t = TICKER.take().ok_or(Error::Unconfigured)?;
    haptic::run_touching(&mut t.haptic, method, touch)
}

/// The timebase: one period begun.
#[exception]
fn SysTick() {
    PERIODS.fetch_add(1, Ordering::Relaxed);
    if RUNNING.load(Ordering::Relaxed) {
        SCB::set_pendsv();
    }
}

/// One haptic tick.
#[exception]
fn PendSV() {
    let k = TICKS_RUN.load(Ordering::Relaxed);
    if k >= haptic::TICKS {
        return;
    }
    // `run` lets SysTick pend PendSV only after it gave the loop back: held here, a tick is
    // skipped (and counted short).
    let Some(mut t) = TICKER.take() else {
        return;
    };
    let t = &mut *t;
    let Some(mesh) = t.mesh else {
        return;
    };
    let start = now();
    tick::one(&mut t.haptic, &mesh, k, &mut t.run);
    let end = now();
    let missed = end.0.wrapping_sub(start.0);
    // SysTick counts down: the counter moved start - end, plus a period for each wrap.
    let length = (missed as u64 * t.period as u64 + start.1 as u64).saturating_sub(end.1 as u64);
    t.run.timed(missed, length, t.period);
    TICKS_RUN.store(k + 1, Ordering::Release);
}

/// The periods begun and SysTick's counter, read as one: again if SysTick ran between the
/// reads (it cannot run twice within them).
fn now() -> (u32, u32) {
    let read = || {
        let p = PERIODS.load(Ordering::Relaxed);
        let v = SYST::get_current();
        (p, v, PERIODS.load(Ordering::Relaxed))
    };
    let (p, v, q) = read();
    if p == q {
        return (p, v);
    }
    let (p, v, _) = read();
    (p, v)
}
