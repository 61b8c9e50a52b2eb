//! springmesh on an STM32F405 (Cortex-M4F at 168 MHz, 1 MiB of flash, 128 KiB of RAM), run
//! under QEMU's netduinoplus2 in CI: prints over USART1, as a board would, the golden hashes of
//! the square, tetrahedral and contact scenarios (the host's rows), then runs a haptic loop
//! from SysTick at 1 kHz: a probe pressing in and out of a 216-node, 1,115-spring liver box,
//! stepped by semi-implicit Euler with refined lengths, for 1,000 ticks, and prints how many
//! ran late.
//!
//! SysTick, not TIM2: QEMU 7.2's TIM2 model arms each update about the elapsed time late, so
//! it cannot keep 1 kHz (see the README).
//!
//! `cargo run --release` in this folder (needs qemu-system-arm).
#![no_std]
#![no_main]

use panic_halt as _;

#[path = "../../../host-tests/src/golden.rs"]
#[allow(dead_code)]
mod golden;
mod usart;

use core::fmt::Write;
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use golden::{ContactScenario, SquareScenario, TetScenario};
use springmesh::integrate::Refined;
use springmesh::mesh::{MeshBuffer, Split, TetBox};
use springmesh::{
    Integrator, Loads, Material, Probe, ProbeSettings, SemiImplicitEuler, State, Tool, Vec3,
};
use usart::Usart1;

/// The haptic loop's mesh: a 5 x 5 x 5-cell liver box, 216 nodes and 1,115 springs (the speed
/// issue's 1,527-spring box steps in about 1 ms alone, which leaves the probe no room).
const BOX: TetBox = TetBox::new([5, 5, 5], 0.01, Split::Six);
const N: usize = BOX.node_count();
const S: usize = BOX.spring_count();
/// Ticks of the haptic loop.
const TICKS: u32 = 1000;
/// The mesh step and the tick (s).
const DT: f32 = 1.0e-3;
/// SysTick's reload for 1 kHz from the 168 MHz core clock.
const RELOAD: u32 = 168_000 - 1;

/// Everything the SysTick handler works on.
struct Haptic {
    buffer: MeshBuffer<N, S>,
    state: State<N>,
    loads: Loads<1>,
    integrator: Refined<SemiImplicitEuler, S>,
    probe: Probe<16>,
    errors: u32,
}

impl Haptic {
    const fn new() -> Self {
        Haptic {
            buffer: MeshBuffer::new(),
            state: State::new(),
            loads: Loads::new(),
            integrator: Refined::new(SemiImplicitEuler),
            probe: Probe::new(),
            errors: 0,
        }
    }

    /// Builds the box standing on its pinned base under gravity, and couples the probe at half
    /// the stiffest stable coupling.
    fn set_up(&mut self) -> Result<(), springmesh::Error> {
        BOX.build(&Material::LIVER, &mut self.buffer)?;
        for i in 0..=BOX.cells[0] {
            for j in 0..=BOX.cells[1] {
                let node = BOX
                    .node_at(i, j, 0)
                    .ok_or(springmesh::Error::IndexOutOfRange)?;
                self.buffer.pin(node)?;
            }
        }
        let mesh = self.buffer.mesh();
        self.state.reset(&mesh)?;
        self.loads.set_gravity(Vec3::new(0.0, 0.0, -9.81))?;
        let k = springmesh::stability::max_coupling_stiffness(&mesh, &mut self.state, DT, 0.01);
        let settings = ProbeSettings {
            stiffness: 0.5 * k,
            damping: 0.01,
            max_force: 5.0,
            max_slew: 0.5,
            dt: DT,
            device_dt: DT,
        };
        self.probe.configure(settings, &mesh, &mut self.state)?;
        // One step before the loop starts: the first step of refined lengths sets them exactly
        // (a square root and a division a spring), which would make the first tick late.
        self.integrator
            .step(&mesh, &(&self.loads, &self.probe), &mut self.state, DT)
            .map(|_| ())
    }

    /// Tick `k`: the tool 8 mm into the middle of the top face and out at 0.5 m/s (a 32 ms
    /// cycle), the probe's force, a mesh step.
    fn tick(&mut self, k: u32) {
        let phase = (k % 32) as f32 / 32.0;
        let depth = 0.016 * if phase < 0.5 { phase } else { 1.0 - phase };
        let radius = 0.004;
        let tool = Tool {
            position: Vec3::new(0.025, 0.025, 0.05 + radius - depth),
            radius,
        };
        let mesh = self.buffer.mesh();
        let ok = self.probe.tick(&mesh, &self.state, tool).is_ok()
            && self
                .integrator
                .step(&mesh, &(&self.loads, &self.probe), &mut self.state, DT)
                .is_ok();
        self.errors += !ok as u32;
    }
}

/// Owned by the SysTick handler once `main` has set it up and started SysTick.
static mut HAPTIC: Haptic = Haptic::new();
static TICKS_RUN: AtomicU32 = AtomicU32::new(0);
static LATE: AtomicU32 = AtomicU32::new(0);

/// One haptic tick a millisecond; late when SysTick wrapped again before the tick ended.
#[exception]
fn SysTick() {
    let k = TICKS_RUN.load(Ordering::Relaxed);
    if k >= TICKS {
        return;
    }
    // Reading the control register clears COUNTFLAG: set again below only by a later wrap.
    let _ = wrapped();
    // SAFETY: after `main` starts SysTick it no longer touches HAPTIC, and this handler does
    // not preempt itself: this is the only reference.
    #[allow(unsafe_code)]
    let h = unsafe { &mut *core::ptr::addr_of_mut!(HAPTIC) };
    h.tick(k);
    if wrapped() {
        LATE.fetch_add(1, Ordering::Relaxed);
    }
    TICKS_RUN.store(k + 1, Ordering::Relaxed);
}

/// SysTick's COUNTFLAG: whether it wrapped since the last read (the read clears it).
fn wrapped() -> bool {
    // SAFETY: a read of SysTick's control and status register (SYST_CSR); nothing else in
    // the firmware reads it while SysTick runs.
    #[allow(unsafe_code)]
    unsafe {
        (*cortex_m::peripheral::SYST::PTR).csr.read() & (1 << 16) != 0
    }
}

/// The golden scenarios' storage, one static.
struct Goldens {
    square: SquareScenario,
    tet: TetScenario,
    contact: ContactScenario,
}

impl Goldens {
    const fn new() -> Self {
        Goldens {
            square: SquareScenario::new(),
            tet: TetScenario::new(),
            contact: ContactScenario::new(),
        }
    }
}

#[entry]
fn main() -> ! {
    static mut GOLDEN: Goldens = Goldens::new();
    let mut out = Usart1::new();
    let mut failures = 0u32;
    type Run<G> = fn(&mut G, usize) -> Result<u64, springmesh::Error>;
    fn print<G>(out: &mut Usart1, name: &str, run: Run<G>, g: &mut G) -> u32 {
        let mut failures = 0;
        for (k, method) in golden::METHODS.iter().enumerate() {
            match run(g, k) {
                Ok(h) => {
                    let _ = writeln!(out, "hash {} {} {:016x}", name, method, h);
                }
                Err(_) => failures += 1,
            }
        }
        failures
    }
    failures += print(&mut out, "square", golden::square, &mut GOLDEN.square);
    failures += print(&mut out, "tet", golden::tet, &mut GOLDEN.tet);
    failures += print(&mut out, "contact", golden::contact, &mut GOLDEN.contact);

    // SAFETY: SysTick is not started yet: nothing else refers to HAPTIC.
    #[allow(unsafe_code)]
    let h = unsafe { &mut *core::ptr::addr_of_mut!(HAPTIC) };
    if h.set_up().is_err() {
        failures += 1;
    }
    // SAFETY: the only code that touches the core peripherals; steal() instead of take()
    // keeps take()'s unwrap out.
    #[allow(unsafe_code)]
    let mut cp = unsafe { cortex_m::Peripherals::steal() };
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(RELOAD);
    cp.SYST.clear_current();
    cp.SYST.enable_interrupt();
    cp.SYST.enable_counter();
    while TICKS_RUN.load(Ordering::Relaxed) < TICKS {
        cortex_m::asm::wfi();
    }
    cp.SYST.disable_interrupt();
    // SAFETY: SysTick's interrupt is off again: the handler no longer runs.
    #[allow(unsafe_code)]
    let h = unsafe { &*core::ptr::addr_of!(HAPTIC) };
    let _ = writeln!(
        out,
        "haptic {} nodes {} springs: {} ticks at 1 kHz, {} late, {} errors, hash {:016x}",
        h.buffer.node_count(),
        h.buffer.spring_count(),
        TICKS_RUN.load(Ordering::Relaxed),
        LATE.load(Ordering::Relaxed),
        h.errors,
        golden::hash(&h.state)
    );
    failures += h.errors + LATE.load(Ordering::Relaxed);
    let _ = writeln!(out, "done, {} failures", failures);
    cortex_m_semihosting::debug::exit(if failures == 0 {
        cortex_m_semihosting::debug::EXIT_SUCCESS
    } else {
        cortex_m_semihosting::debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}
