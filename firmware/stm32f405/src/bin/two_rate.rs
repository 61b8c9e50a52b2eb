//! The two rates on one STM32F405, written with RTIC 2: the device's loop at 1 kHz in a
//! high-priority task on the last local contact model, and the mesh (the coarse lobe at
//! 30 kPa with the volume terms, stepped implicitly with its 2 kN/m coupling in the solve) in
//! a task of lower priority that the device's ticks preempt.
//!
//! The schedule is `scenarios::stiff::run_pipelined`'s: every `PIPELINE_TICKS` device ticks
//! the device's task takes the model the mesh task left, hands it the tool's tick and pends
//! it; the mesh task steps (`PIPELINE_DT`) and leaves the next model. The handoff is lock-free:
//! a flag the device's task reads (the mesh busy or not) and a [`Handoff`] slot it takes only
//! while the mesh is not busy, so neither task ever waits on the other. Run as scheduled, the
//! hash of every device force and then the mesh's final state is the host's `stiff pipelined`
//! row.
//!
//! A second run makes one mesh step take three mesh periods (it waits out two before its
//! work): the device's task then renders the last model through the periods that bring none,
//! and no device tick is late.
//!
//! On the chip the device's task would be bound to TIM2; under QEMU (`cargo qemu --bin
//! two_rate`) it is SysTick, as in `src/bin/rtic.rs`. The mesh task is bound to EXTI0, an
//! interrupt nothing else raises, pended by the device's task.
#![no_std]
#![no_main]

#[cfg(feature = "defmt")]
use defmt_rtt as _;
#[cfg(not(feature = "defmt"))]
use panic_halt as _;
#[cfg(feature = "defmt")]
use panic_probe as _;

use core::sync::atomic::{AtomicBool, AtomicU32};
use springmesh::contact::LocalContact;
use springmesh_stm32f405::handoff::Handoff;

/// Set by the device's task when it hands the mesh a step, cleared by the mesh task when the
/// step's model is in [`MODEL`].
static BUSY: AtomicBool = AtomicBool::new(false);
/// The device tick whose tool the mesh's next step takes.
static REQUEST: AtomicU32 = AtomicU32::new(0);
/// Device ticks run in the current run, for the mesh task's timing and its stall.
static TICKS: AtomicU32 = AtomicU32::new(0);
/// The mesh step to stall for two more mesh periods (the overrun run), or `u32::MAX`.
static STALL: AtomicU32 = AtomicU32::new(u32::MAX);
/// The mesh task's errors in the current run.
static MESH_ERRORS: AtomicU32 = AtomicU32::new(0);
/// The longest mesh step of the run, in device ticks from its request to its model.
static MESH_WORST: AtomicU32 = AtomicU32::new(0);
/// The most SysTick counts a mesh step of the run took itself, the device's ticks that
/// preempted it taken out.
static MESH_OWN: AtomicU32 = AtomicU32::new(0);
/// SysTick counts the device's ticks of the run took, from each period's start to its end.
static SPENT: AtomicU32 = AtomicU32::new(0);
/// SysTick counts a period.
static PERIOD: AtomicU32 = AtomicU32::new(1);
/// The last step's model, written by the mesh task while it is busy, taken by the device's
/// task while it is not.
static MODEL: Handoff<Option<LocalContact>> = Handoff::new(None);

#[rtic::app(device = stm32f4::stm32f405, peripherals = true)]
mod app {
    use super::{
        BUSY, MESH_ERRORS, MESH_OWN, MESH_WORST, MODEL, PERIOD, REQUEST, SPENT, STALL, TICKS,
    };
    use core::sync::atomic::Ordering;
    use springmesh::haptic_loop::HapticLoop;
    use springmesh::mesh::Mesh;
    use springmesh::port::PortSettings;
    use springmesh::Vec3;
    use springmesh_scenarios::golden::{fnv1a_more, FNV_OFFSET};
    use springmesh_scenarios::stack;
    use springmesh_scenarios::stiff::{
        self, lobe_stiff, pipeline_tool, Stiff, DEVICE, PIPELINE_DT, PIPELINE_RUN, PIPELINE_TICKS,
    };
    use springmesh_stm32f405::clock::Clock;
    use springmesh_stm32f405::report::Out;
    use springmesh_stm32f405::say;
    use springmesh_stm32f405::tick::Run;
    use springmesh_stm32f405::timebase::SysTickBase;
    use stm32f4::stm32f405::Interrupt;

    /// The device's side of a run.
    pub struct Device {
        device: Option<HapticLoop>,
        /// The hash of every device force so far.
        hash: u64,
        /// The ticks' timing and errors.
        run: Run,
        /// Mesh periods whose model was not ready when due.
        overruns: u32,
        /// Mesh steps handed out.
        steps: u32,
        /// The longest tick, in SysTick counts from its period's start.
        worst_length: u64,
        /// The largest change of the device force between ticks (N).
        jump: f32,
        /// The lowest energy (J) the port observed put in by the device.
        lowest: f32,
        last: Vec3,
        /// Waiting for its first period, which the set-up may have held back.
        armed: bool,
        active: bool,
    }

    #[shared]
    struct Shared {
        dev: Device,
        stiff: &'static mut Stiff,
    }

    #[local]
    struct Local {
        systick: SysTickBase,
        out: Out,
        clock: Clock,
        mesh: Option<Mesh<'static>>,
    }

    #[init(local = [stiff: Stiff = Stiff::new()])]
    fn init(cx: init::Context) -> (Shared, Local) {
        let dp = cx.device;
        let mut core = cx.core;
        let (clock, out) = springmesh_stm32f405::bring_up(
            (&dp.RCC, &dp.FLASH),
            (dp.USART1, &dp.GPIOA),
            (&mut core.DCB, &mut core.DWT),
        );
        let dev = Device {
            device: None,
            hash: FNV_OFFSET,
            run: Run::NONE,
            overruns: 0,
            steps: 0,
            worst_length: 0,
            jump: 0.0,
            lowest: 0.0,
            last: Vec3::ZERO,
            armed: false,
            active: false,
        };
        let systick = SysTickBase::start(core.SYST, clock.sysclk);
        PERIOD.store(systick.period(), Ordering::Relaxed);
        let local = Local {
            systick,
            out,
            clock,
            mesh: lobe_stiff::MESH.mesh().ok(),
        };
        (
            Shared {
                dev,
                stiff: cx.local.stiff,
            },
            local,
        )
    }

    /// Runs the schedule as the host does, then with one mesh step stalled; prints each.
    #[idle(shared = [dev, stiff], local = [out, clock])]
    fn idle(mut cx: idle::Context) -> ! {
        let mesh = lobe_stiff::MESH.mesh().ok();
        let out = cx.local.out;
        let clock = cx.local.clock;
        say!(out, "two_rate: clock {} Hz, {}", clock.sysclk, clock.name());
        let mut failures = 0u32;
        let painted = stack::paint();
        for (name, stall) in [("pipelined", u32::MAX), ("overrun", 3)] {
            STALL.store(stall, Ordering::Relaxed);
            MESH_ERRORS.store(0, Ordering::Relaxed);
            MESH_WORST.store(0, Ordering::Relaxed);
            MESH_OWN.store(0, Ordering::Relaxed);
            SPENT.store(0, Ordering::Relaxed);
            TICKS.store(0, Ordering::Relaxed);
            if let Some(mut slot) = MODEL.take() {
                *slot = None;
            }
            let set_up = match mesh {
                Some(mesh) => cx.shared.stiff.lock(|s| s.set_up_at(&mesh, PIPELINE_DT)),
                None => Err(springmesh::Error::Unconfigured),
            };
            let ready = set_up.is_ok()
                && cx.shared.dev.lock(|d| {
                    d.device = HapticLoop::new(DEVICE, PortSettings::DEFAULT).ok();
                    d.hash = FNV_OFFSET;
                    d.run = Run::NONE;
                    (d.overruns, d.steps, d.jump, d.last) = (0, 0, 0.0, Vec3::ZERO);
                    d.worst_length = 0;
                    d.lowest = 0.0;
                    d.armed = d.device.is_some();
                    d.armed
                });
            if !ready {
                failures += 1;
                continue;
            }
            while cx.shared.dev.lock(|d| d.armed || d.active) || BUSY.load(Ordering::Acquire) {
                cortex_m::asm::wfi();
            }
            let d = cx.shared.dev.lock(|d| {
                (
                    d.hash,
                    d.run,
                    d.overruns,
                    d.steps,
                    d.jump,
                    d.worst_length,
                    d.lowest,
                )
            });
            let (hash, run, overruns, steps, jump, worst_length, lowest) = d;
            let hash = cx.shared.stiff.lock(|s| stiff::hash_state(hash, s));
            let errors = run.errors + MESH_ERRORS.load(Ordering::Relaxed);
            let period = PERIOD.load(Ordering::Relaxed).max(1) as u64;
            let instructions = |counts: u64| counts * QEMU_MS / period;
            if stall == u32::MAX {
                say!(out, "hash stiff pipelined {:016x}", hash);
            }
            say!(
                out,
                "two_rate {}: {} device ticks at 1 kHz, {} late, longest tick {}.{:03} periods ({} QEMU instructions); {} mesh steps of {} ms ({} QEMU instructions at most, its own), {} periods without a new model, longest mesh step {} ticks; {} errors; largest change of force a tick {} uN; port energy at least {} nJ",
                name,
                run.ticks,
                run.missed,
                run.worst_permille / 1000,
                run.worst_permille % 1000,
                instructions(worst_length),
                steps,
                (PIPELINE_DT * 1000.0) as u32,
                instructions(MESH_OWN.load(Ordering::Relaxed) as u64),
                overruns,
                MESH_WORST.load(Ordering::Relaxed),
                errors,
                (jump * 1.0e6) as u32,
                (lowest * 1.0e9) as i32
            );
            let stalled_as_made = if stall == u32::MAX {
                overruns == 0
            } else {
                overruns == 2
            };
            failures += run.missed
                + errors
                + (run.ticks != PIPELINE_RUN) as u32
                + (!stalled_as_made) as u32
                + (jump > DEVICE.max_slew * 1.0001) as u32
                + (lowest < -1.0e-6) as u32;
        }
        say!(
            out,
            "two_rate: peak stack {} B from the reset stack pointer",
            painted.used_from_reset()
        );
        say!(out, "done, {} failures", failures);
        springmesh_stm32f405::finish(clock, failures)
    }

    /// The device's tick, under QEMU from SysTick: at each mesh period the model the mesh
    /// left and the next step handed out, then the device's loop on the tool.
    #[task(binds = SysTick, shared = [dev], local = [systick], priority = 2)]
    fn device_tick(mut cx: device_tick::Context) {
        let t = cx.local.systick;
        t.begin();
        let period = t.period();
        cx.shared.dev.lock(|d| {
            if d.armed {
                d.armed = false;
                d.active = true;
                return;
            }
            if !d.active {
                return;
            }
            let Some(device) = &mut d.device else {
                d.active = false;
                return;
            };
            let k = d.run.ticks;
            if k % PIPELINE_TICKS == 0 {
                if BUSY.load(Ordering::Acquire) {
                    d.overruns += 1;
                } else {
                    if let Some(model) = MODEL.take().and_then(|mut slot| slot.take()) {
                        device.set_model(model);
                    }
                    REQUEST.store(k, Ordering::Relaxed);
                    BUSY.store(true, Ordering::Release);
                    rtic::pend(Interrupt::EXTI0);
                    d.steps += 1;
                }
            }
            match device.tick(pipeline_tool(k)) {
                Ok(f) => {
                    d.hash = fnv1a_more(d.hash, [f.x, f.y, f.z].map(f32::to_bits).into_iter());
                    d.jump = d.jump.max((f - d.last).length());
                    d.last = f;
                    d.lowest = d.lowest.min(device.port().energy());
                }
                Err(_) => d.run.errors += 1,
            }
            d.run.ticks += 1;
            TICKS.store(d.run.ticks, Ordering::Release);
            let end = t.end();
            d.run.timed(end.late as u32, end.length, period);
            d.worst_length = d.worst_length.max(end.length);
            SPENT.fetch_add(end.length as u32, Ordering::Release);
            d.active = d.run.ticks < PIPELINE_RUN;
        });
    }

    /// The mesh's step for the tool at the tick it was handed, and its local model into the
    /// handoff.
    #[task(binds = EXTI0, shared = [stiff], local = [mesh], priority = 1)]
    fn mesh_step(mut cx: mesh_step::Context) {
        let k = REQUEST.load(Ordering::Relaxed);
        let Some(mesh) = cx.local.mesh.as_ref() else {
            MESH_ERRORS.fetch_add(1, Ordering::Relaxed);
            BUSY.store(false, Ordering::Release);
            return;
        };
        if k / PIPELINE_TICKS == STALL.load(Ordering::Relaxed) {
            while TICKS.load(Ordering::Acquire) < k + 2 * PIPELINE_TICKS {
                cortex_m::asm::nop();
            }
        }
        let (t0, s0) = (now(), SPENT.load(Ordering::Acquire));
        let model = cx.shared.stiff.lock(|s| s.mesh_task(mesh, k));
        let (t1, s1) = (now(), SPENT.load(Ordering::Acquire));
        let own = t1.wrapping_sub(t0).wrapping_sub(s1.wrapping_sub(s0));
        MESH_OWN.fetch_max(own, Ordering::Relaxed);
        match (model, MODEL.take()) {
            (Ok(m), Some(mut slot)) => *slot = Some(m),
            _ => {
                MESH_ERRORS.fetch_add(1, Ordering::Relaxed);
            }
        }
        let took = TICKS.load(Ordering::Acquire).saturating_sub(k);
        MESH_WORST.fetch_max(took, Ordering::Relaxed);
        BUSY.store(false, Ordering::Release);
    }

    /// SysTick counts since the run began, read outside the device's task (which preempts
    /// whoever reads it, so its tick count and the counter agree).
    fn now() -> u32 {
        let period = PERIOD.load(Ordering::Relaxed);
        let into = (period - 1).saturating_sub(cortex_m::peripheral::SYST::get_current());
        TICKS
            .load(Ordering::Acquire)
            .wrapping_mul(period)
            .wrapping_add(into)
    }

    /// Instructions QEMU runs a millisecond (`-icount shift=4`: 16 ns each), for the counts'
    /// instructions. On the chip the counts are time, and these are not instructions.
    const QEMU_MS: u64 = 62_500;
}
