//! The STM32F405's haptic loop written with RTIC 2: a hardware task at 1 kHz runs one tick
//! of the haptic scenario (the probe's touch, then a mesh step), and `idle` sets up each run
//! and prints what it did. The scenario, its tick and its hashes are `src/main.rs`'s; here the
//! state is shared through RTIC's resources, with no `static mut`.
//!
//! On the chip the task is bound to TIM2's update. With the `emulator` feature (`cargo qemu
//! --bin rtic`), it is bound to SysTick: QEMU 7.2's TIM2 arms each update about the elapsed
//! time late, so it cannot keep 1 kHz (docs/firmware.md).
//!
//! A tick is late when its next period begins before it ends; the run prints how many were.
#![no_std]
#![no_main]

#[cfg(feature = "defmt")]
use defmt_rtt as _;
#[cfg(not(feature = "defmt"))]
use panic_halt as _;
#[cfg(feature = "defmt")]
use panic_probe as _;

#[rtic::app(device = stm32f4::stm32f405, peripherals = true)]
mod app {
    use springmesh::mesh::Mesh;
    use springmesh_scenarios::golden;
    use springmesh_scenarios::haptic::{self, Haptic};
    use springmesh_stm32f405::clock::Clock;
    use springmesh_stm32f405::report::Out;
    use springmesh_stm32f405::say;
    use springmesh_stm32f405::tick::{self, Run};
    use springmesh_stm32f405::timebase::{End, SysTickBase, Tim2Base};

    /// The loop: the scenario, the mesh it steps, and what the ticks did.
    pub struct Loop {
        haptic: &'static mut Haptic,
        mesh: Option<Mesh<'static>>,
        /// What the ticks did; its `missed` counts the late ones (a tick is late when its
        /// next period begins before it ends).
        run: Run,
        /// Set up and waiting for its first period: the tick that sees it may have been held
        /// back by the set-up, so the run starts at the next.
        armed: bool,
        /// Whether the timer's ticks step the scenario.
        active: bool,
    }

    #[shared]
    struct Shared {
        lp: Loop,
    }

    #[local]
    struct Local {
        #[cfg(not(feature = "emulator"))]
        tim2: Tim2Base,
        #[cfg(feature = "emulator")]
        systick: SysTickBase,
        out: Out,
        clock: Clock,
    }

    #[init(local = [haptic: Haptic = Haptic::new()])]
    fn init(cx: init::Context) -> (Shared, Local) {
        let dp = cx.device;
        let mut core = cx.core;
        let (clock, out) = springmesh_stm32f405::bring_up(
            (&dp.RCC, &dp.FLASH),
            (dp.USART1, &dp.GPIOA),
            (&mut core.DCB, &mut core.DWT),
        );
        let lp = Loop {
            haptic: cx.local.haptic,
            mesh: None,
            run: Run::NONE,
            armed: false,
            active: false,
        };
        let local = Local {
            #[cfg(not(feature = "emulator"))]
            tim2: Tim2Base::start(dp.TIM2, &dp.RCC, clock.apb1_timers),
            #[cfg(feature = "emulator")]
            systick: SysTickBase::start(core.SYST, clock.sysclk),
            out,
            clock,
        };
        (Shared { lp }, local)
    }

    /// Sets up each run, waits for its ticks, prints its hash and timing.
    #[idle(shared = [lp], local = [out, clock])]
    fn idle(mut cx: idle::Context) -> ! {
        let out = cx.local.out;
        let clock = cx.local.clock;
        say!(out, "rtic: clock {} Hz, {}", clock.sysclk, clock.name());
        let mut failures = 0u32;
        let Ok(mesh) = haptic::lobe_coarse::MESH.mesh() else {
            say!(out, "done, 1 failures");
            springmesh_stm32f405::finish(clock, 1)
        };
        for (scenario, touch) in haptic::TOUCHES {
            for (k, method) in haptic::METHODS.iter().enumerate() {
                if !tick::timed(touch, k) {
                    match cx
                        .shared
                        .lp
                        .lock(|lp| haptic::run_touching(lp.haptic, k, touch))
                    {
                        Ok(h) => say!(out, "hash {} {} {:016x}", scenario, method, h),
                        Err(_) => failures += 1,
                    }
                    continue;
                }
                let ready = cx.shared.lp.lock(|lp| {
                    let ready = lp.haptic.set_up_touching(&mesh, k, touch);
                    lp.mesh = Some(mesh);
                    lp.run = Run::NONE;
                    lp.armed = ready.is_ok();
                    ready
                });
                if ready.is_err() {
                    failures += 1;
                    continue;
                }
                while cx.shared.lp.lock(|lp| lp.armed || lp.active) {
                    cortex_m::asm::wfi();
                }
                let (r, h) = cx
                    .shared
                    .lp
                    .lock(|lp| (lp.run, golden::hash(&lp.haptic.state)));
                say!(out, "hash {} {} {:016x}", scenario, method, h);
                say!(
                    out,
                    "rtic {} {}: {} ticks at 1 kHz, {} late, longest tick {}.{:03} periods, {} errors, worst tick {} cycles",
                    scenario,
                    method,
                    r.ticks,
                    r.missed,
                    r.worst_permille / 1000,
                    r.worst_permille % 1000,
                    r.errors,
                    r.worst_tick
                );
                failures += r.missed + r.errors + (r.ticks != haptic::TICKS) as u32;
            }
        }
        say!(out, "done, {} failures", failures);
        springmesh_stm32f405::finish(clock, failures)
    }

    /// One tick, on the chip from TIM2's update.
    #[cfg(not(feature = "emulator"))]
    #[task(binds = TIM2, shared = [lp], local = [tim2], priority = 1)]
    fn tim2(cx: tim2::Context) {
        let t = cx.local.tim2;
        t.begin();
        let period = t.period();
        tick(cx.shared.lp, || t.end(), period);
    }

    /// One tick, under QEMU from SysTick.
    #[cfg(feature = "emulator")]
    #[task(binds = SysTick, shared = [lp], local = [systick], priority = 1)]
    fn systick(cx: systick::Context) {
        let t = cx.local.systick;
        t.begin();
        let period = t.period();
        tick(cx.shared.lp, || t.end(), period);
    }

    /// The tick: the scenario's next tick while a run is active; `end` reads the timer
    /// when it is done, of a `period`-count period.
    #[inline(always)]
    fn tick(mut lp: impl rtic::Mutex<T = Loop>, end: impl FnOnce() -> End, period: u32) {
        lp.lock(|lp| {
            if lp.armed {
                lp.armed = false;
                lp.active = true;
                return;
            }
            if !lp.active {
                return;
            }
            let Some(mesh) = lp.mesh else {
                lp.active = false;
                return;
            };
            let k = lp.run.ticks;
            tick::one(lp.haptic, &mesh, k, &mut lp.run);
            let end = end();
            lp.run.timed(end.late as u32, end.length, period);
            lp.active = lp.run.ticks < haptic::TICKS;
        });
    }
}
