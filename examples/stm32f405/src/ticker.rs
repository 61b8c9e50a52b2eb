//! The 1 kHz haptic loop: SysTick's handler runs one tick of the haptic scenario (the probe's
//! touch, then a mesh step) each millisecond for [`haptic::TICKS`] ticks, counts the ticks
//! that ran late (SysTick wrapped again before the tick ended), and keeps the worst cycle
//! counts of a tick and of its step (DWT).
//!
//! Each tick runs between the markers `count_begin` and `count_end`, its step after
//! `count_split` (`host-tests/tools/qemu-insn-count/markers.rs`), so that QEMU's
//! instruction-counting plugin (`report.sh`) can count every tick and step exactly.

use crate::cycles;
use crate::haptic::{self, Haptic};
use crate::markers::{count_begin, count_end, count_split};
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::exception;
use springmesh::mesh::Mesh;
use springmesh::Error;

/// What a run of the loop did.
#[derive(Clone, Copy, Default)]
pub struct Run {
    /// Ticks run.
    pub ticks: u32,
    /// Ticks that ended after the next was due.
    pub late: u32,
    /// Ticks whose touch or step returned an error.
    pub errors: u32,
    /// Worst cycles of a tick, from entering the handler's work to its end (DWT).
    pub worst_tick: u32,
    /// Worst cycles of a mesh step (DWT).
    pub worst_step: u32,
    /// Largest device force (uN) the probe returned.
    pub peak_force: u32,
}

/// The loop's storage: the haptic scenario and the mesh it steps.
struct Ticker {
    haptic: Haptic,
    mesh: Option<Mesh<'static>>,
    run: Run,
}

/// Owned by the SysTick handler while the loop runs, by [`run`] otherwise.
static mut TICKER: Ticker = Ticker {
    haptic: Haptic::new(),
    mesh: None,
    run: Run {
        ticks: 0,
        late: 0,
        errors: 0,
        worst_tick: 0,
        worst_step: 0,
        peak_force: 0,
    },
};
/// Ticks run so far: the handler's count, which `run` waits on.
static TICKS_RUN: AtomicU32 = AtomicU32::new(haptic::TICKS);

/// Runs the haptic loop on `mesh` with integrator `method` (an index into
/// [`haptic::METHODS`]): sets it up, starts SysTick at 1 kHz of a `sysclk` Hz core clock,
/// sleeps until the ticks are done, stops SysTick, and returns what ran and the final state's
/// hash.
pub fn run(
    syst: &mut SYST,
    sysclk: u32,
    mesh: Mesh<'static>,
    method: usize,
) -> Result<(Run, u64), Error> {
    {
        // SAFETY: SysTick is stopped (it is started below and stopped before `run`
        // returns): nothing else refers to TICKER.
        #[allow(unsafe_code)]
        let t = unsafe { &mut *core::ptr::addr_of_mut!(TICKER) };
        t.haptic.set_up(&mesh, method)?;
        t.mesh = Some(mesh);
        t.run = Run::default();
    }
    TICKS_RUN.store(0, Ordering::Release);
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(sysclk / 1000 - 1);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();
    while TICKS_RUN.load(Ordering::Acquire) < haptic::TICKS {
        cortex_m::asm::wfi();
    }
    syst.disable_interrupt();
    syst.disable_counter();
    // SAFETY: SysTick's interrupt is off again: the handler no longer runs.
    #[allow(unsafe_code)]
    let t = unsafe { &*core::ptr::addr_of!(TICKER) };
    Ok((t.run, crate::golden::hash(&t.haptic.state)))
}

/// One haptic tick a millisecond.
#[exception]
fn SysTick() {
    let k = TICKS_RUN.load(Ordering::Relaxed);
    if k >= haptic::TICKS {
        return;
    }
    // Reading the control register clears COUNTFLAG: set again below only by a later wrap.
    let _ = wrapped();
    // SAFETY: `run` starts SysTick only after it is done with TICKER and touches it again
    // only after stopping it, and this handler does not preempt itself: the only reference.
    #[allow(unsafe_code)]
    let t = unsafe { &mut *core::ptr::addr_of_mut!(TICKER) };
    let Some(mesh) = t.mesh else {
        return;
    };
    count_begin();
    let t0 = cycles::now();
    let touched = t.haptic.touch(&mesh, k);
    let t1 = cycles::now();
    count_split();
    let stepped = t.haptic.step(&mesh);
    let t2 = cycles::now();
    count_end();
    let r = &mut t.run;
    r.worst_tick = r.worst_tick.max(t2.wrapping_sub(t0));
    r.worst_step = r.worst_step.max(t2.wrapping_sub(t1));
    match touched {
        // A finite force within the probe's limit (5 N): at most 5e6 uN.
        Ok(f) => r.peak_force = r.peak_force.max((f.length() * 1.0e6) as u32),
        Err(_) => r.errors += 1,
    }
    r.errors += stepped.is_err() as u32;
    r.late += wrapped() as u32;
    r.ticks = k + 1;
    TICKS_RUN.store(k + 1, Ordering::Release);
}

/// SysTick's COUNTFLAG: whether it wrapped since the last read (the read clears it).
fn wrapped() -> bool {
    // SAFETY: a read of SysTick's control and status register (SYST_CSR); nothing else in
    // the firmware reads it while SysTick runs.
    #[allow(unsafe_code)]
    unsafe {
        (*SYST::PTR).csr.read() & (1 << 16) != 0
    }
}
