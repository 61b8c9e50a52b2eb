//! A gmsh organ pressed at 1 kHz on an STM32F405 (Cortex-M4F at 168 MHz): each SysTick
//! period, one probe tick on the organ's surface (the proxy, the coupling and the device
//! port) and one mesh step; the force goes to the motors.
//!
//! It prints over USART1: the organ, its coupling, the force against the tool's depth as the
//! tool presses 8 mm into the organ's top at 10 mm/s, the ticks that overran their period,
//! and `done, N failures` (a failure: an overrun, an error, or a force not finite or over
//! the device's limit). Under QEMU (`cargo qemu`) it then exits with the failures' status.
#![no_std]
#![no_main]

mod clock;
mod organ;
mod usart;

use core::fmt::Write;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use panic_halt as _;
use springmesh::contact::Boundary;
use springmesh::mesh::Mesh;
use springmesh::{
    stability, Error, Integrator, Loads, PositionVerlet, Probe, ProbeSettings, State, Tool, Vec3,
};
use usart::Usart1;

/// The haptic tick and the mesh step (s): 1 kHz.
const DT: f32 = 1.0e-3;
/// The tool's tip radius (m).
const RADIUS: f32 = 0.004;
/// The largest force the device may be sent (N).
const MAX_FORCE: f32 = 5.0;
/// Ticks of the press, 10 um a tick: from 18 mm down to 8 mm.
const TICKS: u32 = 1001;
/// Steps the organ settles under gravity before the press: 2 s.
const SETTLE: u32 = 2000;

/// The organ's storage, in a `static`: the state, gravity and the probe.
struct Organ {
    state: State<{ organ::NODES }>,
    gravity: Loads<0>,
    probe: Probe<16>,
}

/// What the loop saw: the force every 100 ticks (N, up), the ticks that overran their period,
/// the errors and the forces that were not finite or over [`MAX_FORCE`].
struct Seen {
    force: [f32; 11],
    overran: u32,
    errors: u32,
    bad: u32,
}

/// The tool's tip at tick `k` (m): from 2 mm above the organ's top (16 mm) down at 10 mm/s.
fn tip(k: u32) -> f32 {
    0.018 - 1.0e-5 * k as f32
}

/// Sets the organ at rest under gravity and couples the probe at half the stiffest coupling a
/// 1 ms step holds; returns that coupling (N/m).
fn set_up(o: &mut Organ, mesh: &Mesh<'_>) -> Result<f32, Error> {
    o.state.reset(mesh)?;
    o.gravity.set_gravity(Vec3::new(0.0, 0.0, -9.81))?;
    let k = 0.5 * stability::max_coupling_stiffness(mesh, &mut o.state, DT, 0.01);
    o.probe.configure(
        ProbeSettings::new(k, 0.01, MAX_FORCE, 0.5, DT),
        mesh,
        &mut o.state,
    )?;
    for _ in 0..SETTLE {
        PositionVerlet.step(mesh, &o.gravity, &mut o.state, DT)?;
    }
    Ok(k)
}

/// One haptic tick: the device force (N) for the tool at `tool`, then the mesh step. Out of
/// line, so that an instruction counter can find it.
#[inline(never)]
fn tick(o: &mut Organ, mesh: &Mesh<'_>, surface: &Boundary<'_>, tool: Tool) -> Result<Vec3, Error> {
    let force = o.probe.surface_tick(mesh, surface, &o.state, tool)?;
    PositionVerlet.step(mesh, &(&o.gravity, &o.probe), &mut o.state, DT)?;
    Ok(force)
}

/// A quantity printed in thousandths of its unit, to 3 decimals (f32's own formatting would
/// bring in code that can panic).
struct Milli(f32);

impl core::fmt::Display for Milli {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let x = self.0 * 1.0e6;
        let n = if x < 0.0 { x - 0.5 } else { x + 0.5 } as i64;
        let sign = if n < 0 { "-" } else { "" };
        write!(f, "{sign}{}.{:03}", n.abs() / 1000, n.abs() % 1000)
    }
}

/// Where a board hands the force (N) on: through the device's Jacobian to motor torques,
/// then its PWM. Here it only keeps the last one.
fn to_motors(force: Vec3, last: &mut Vec3) {
    *last = force;
}

#[entry]
fn main() -> ! {
    static mut ORGAN: Organ = Organ {
        state: State::new(),
        gravity: Loads::new(),
        probe: Probe::new(),
    };
    // SAFETY: the only code that touches the chip's peripherals; steal() instead of take()
    // keeps take()'s unwrap out.
    #[allow(unsafe_code)]
    let (dp, mut cp) = unsafe {
        (
            stm32f4::stm32f405::Peripherals::steal(),
            cortex_m::Peripherals::steal(),
        )
    };
    let clock = clock::init(&dp.RCC, &dp.FLASH);
    let mut out = Usart1::new(dp.USART1, &dp.GPIOA, &dp.RCC, clock.apb2);
    let _ = writeln!(out, "clock {} Hz, {}", clock.sysclk, clock.name());
    let mut seen = Seen {
        force: [0.0; 11],
        overran: 0,
        errors: 0,
        bad: 0,
    };
    let ready = organ::MESH.mesh().and_then(|mesh| {
        let surface = Boundary::new(&organ::BOUNDARY, &organ::BOUNDARY_NEIGHBOURS, &mesh)?;
        Ok((mesh, surface, set_up(ORGAN, &mesh)?))
    });
    match ready {
        Ok((mesh, surface, k)) => {
            let _ = writeln!(
                out,
                "organ: {} nodes, coupling {} N/m",
                organ::NODES,
                Milli(k * 1e-3)
            );
            // SysTick at 1 kHz, polled: its wrap flag starts each period, and a flag already
            // up when a tick ends is a tick that overran.
            let syst = &mut cp.SYST;
            syst.set_clock_source(SystClkSource::Core);
            syst.set_reload(clock.sysclk / 1000 - 1);
            syst.clear_current();
            syst.enable_counter();
            let mut motors = Vec3::ZERO;
            for k in 0..TICKS {
                while !syst.has_wrapped() {}
                let tool = Tool::new(Vec3::new(0.0, 0.0, tip(k) + RADIUS), RADIUS);
                match tick(ORGAN, &mesh, &surface, tool) {
                    Ok(f) if f.is_finite() && f.length() <= MAX_FORCE => to_motors(f, &mut motors),
                    Ok(_) => seen.bad += 1,
                    Err(_) => seen.errors += 1,
                }
                seen.overran += syst.has_wrapped() as u32;
                if k % 100 == 0 {
                    seen.force[(k / 100) as usize] = motors.z;
                }
            }
            syst.disable_counter();
            for (i, &f) in seen.force.iter().enumerate() {
                let at = Milli(tip(i as u32 * 100));
                let _ = writeln!(out, "tip at {} mm: force {} mN up", at, Milli(f));
            }
        }
        Err(_) => seen.errors += 1,
    }
    let failures = seen.overran + seen.errors + seen.bad;
    let _ = writeln!(
        out,
        "{} ticks at 1 kHz: {} overran their period, {} errors, {} bad forces",
        TICKS, seen.overran, seen.errors, seen.bad
    );
    let _ = writeln!(out, "done, {} failures", failures);
    finish(&clock, failures)
}

/// Ends a run: exits QEMU or a debugger's session with success when `failures` is 0. On a
/// board running alone, semihosting's exit (a breakpoint) would fault, so there it sleeps.
fn finish(clock: &clock::Clock, failures: u32) -> ! {
    if clock.source == clock::Source::Emulated || debugger_attached() {
        cortex_m_semihosting::debug::exit(if failures == 0 {
            cortex_m_semihosting::debug::EXIT_SUCCESS
        } else {
            cortex_m_semihosting::debug::EXIT_FAILURE
        });
    }
    loop {
        cortex_m::asm::wfi();
    }
}

/// Whether a debugger holds the core (DHCSR's C_DEBUGEN).
fn debugger_attached() -> bool {
    // SAFETY: a read of the Debug Halting Control and Status Register, which reads change
    // nothing in.
    #[allow(unsafe_code)]
    unsafe {
        core::ptr::read_volatile(0xE000_EDF0 as *const u32) & 1 != 0
    }
}
