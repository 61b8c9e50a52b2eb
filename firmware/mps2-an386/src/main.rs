//! springmesh on a Cortex-M4F (QEMU mps2-an386): prints the golden hashes of every scenario
//! and integrator, which a host test asserts too, the instructions each integrator's step
//! takes on square meshes of three sizes, counted exactly with SysTick under
//! `-icount shift=6`, and the peak stack of building, loading, stepping and probing,
//! measured by painting.
//!
//! Every mesh, state, integrator and probe is a `static` (cortex-m-rt hands the `static mut`s
//! declared in `main` out as `&'static mut`, initialised at link time), so none of them ever
//! passes through the stack. The baked lobe is read from its tables in flash.
//!
//! `cargo run --release` in this folder (needs qemu-system-arm).
//! `cargo build --release --features panic-never` is the panic-freedom link check.
#![no_std]
#![no_main]

#[cfg(not(feature = "panic-never"))]
use panic_halt as _;
#[cfg(feature = "panic-never")]
use panic_never as _;

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::debug;
mod c_step;
use springmesh::mesh::{Mesh, SquareMesh};
use springmesh::{Integrator, Load, PositionVerlet, Probe, ProbeSettings, State, Tool, Vec3};
use springmesh_scenarios::golden::{
    self, ContactScenario, LobeScenario, Scenario, SquareScenario, TetScenario,
};
use springmesh_scenarios::stiff::{self, Stiff};
use springmesh_scenarios::timing_mesh::mesh;
use springmesh_scenarios::{c_ffi, stack, timing};

#[cfg(not(feature = "panic-never"))]
macro_rules! say {
    ($($t:tt)*) => { cortex_m_semihosting::hprintln!($($t)*) };
}
// core's formatting has panic paths: the panic-never build computes everything and prints
// nothing, handing the results to black_box so that nothing is optimised away.
#[cfg(feature = "panic-never")]
macro_rules! say {
    ($fmt:literal $(, $a:expr)*) => {{ $( core::hint::black_box(&$a); )* }};
}

/// Storage for every timing mesh: the 40 x 20 square's nodes and springs, the box's
/// tetrahedra.
const BIG: SquareMesh = mesh(40, 20);
type Timing =
    Scenario<{ BIG.node_count() }, { BIG.spring_count() }, { timing::BOX.tetrahedron_count() }>;

/// The golden scenarios' storage, one static.
struct Goldens {
    square: SquareScenario,
    tet: TetScenario,
    lobe: LobeScenario,
    contact: ContactScenario,
}

impl Goldens {
    const fn new() -> Self {
        Goldens {
            square: SquareScenario::new(),
            tet: TetScenario::new(),
            lobe: LobeScenario::new(),
            contact: ContactScenario::new(),
        }
    }
}

/// SysTick wraps (every 2^24 ticks), counted by its exception.
static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// A point in SysTick time: (wraps, count-down value).
fn now() -> (u32, u32) {
    loop {
        let w = WRAPS.load(Ordering::Relaxed);
        let c = cortex_m::peripheral::SYST::get_current();
        if WRAPS.load(Ordering::Relaxed) == w {
            return (w, c);
        }
    }
}

/// Instructions since `start`: QEMU with -icount shift=6 takes 64 ns of virtual time per
/// instruction and SysTick at 25 MHz ticks every 40 ns, so instructions = ticks * 40 / 64.
fn instructions_since(start: (u32, u32)) -> u32 {
    let end = now();
    let ticks = (end.0 - start.0) as u64 * (1 << 24) + start.1 as u64 - end.1 as u64;
    ((ticks * 40 + 32) / 64) as u32
}

#[entry]
fn main() -> ! {
    static mut GOLDEN: Goldens = Goldens::new();
    static mut PLAIN: c_step::Plain<{ BIG.node_count() }> = c_step::Plain::new();
    static mut TIMING: Timing = Timing::new();
    static mut PROBE: Probe<24> = Probe::new();
    static mut TOUR_PROBE: Probe<4> = Probe::new();
    static mut STIFF: Stiff = Stiff::new();
    static mut COPY: springmesh::mesh::MeshBuffer<
        { golden::SQUARE.node_count() },
        { golden::SQUARE.spring_count() },
    > = springmesh::mesh::MeshBuffer::new();

    // SAFETY: the only code that touches the core peripherals; steal() instead of take()
    // keeps the panic path of take()'s unwrap out of the panic-never build.
    let mut cp = unsafe { cortex_m::Peripherals::steal() };
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(0x00FF_FFFF);
    cp.SYST.clear_current();
    cp.SYST.enable_interrupt();
    cp.SYST.enable_counter();

    #[cfg(feature = "deliberate-panic")]
    {
        let table = [1u32, 2, 3];
        let i = core::hint::black_box(7usize);
        core::hint::black_box(table[i]);
    }

    let mut failures = 0u32;
    for (k, name) in golden::METHODS.iter().enumerate() {
        match golden::square(&mut GOLDEN.square, k) {
            Ok(h) => say!("hash square {} {:016x}", name, h),
            Err(_) => failures += 1,
        }
    }
    for (k, name) in golden::METHODS.iter().enumerate() {
        match golden::tet(&mut GOLDEN.tet, k) {
            Ok(h) => say!("hash tet {} {:016x}", name, h),
            Err(_) => failures += 1,
        }
    }
    for (k, name) in golden::METHODS.iter().enumerate() {
        match golden::volume(&mut GOLDEN.tet, k) {
            Ok(h) => say!("hash volume {} {:016x}", name, h),
            Err(_) => failures += 1,
        }
    }
    for (k, name) in golden::METHODS.iter().enumerate() {
        match golden::volume_undamped(&mut GOLDEN.tet, k) {
            Ok(h) => say!("hash volume-undamped {} {:016x}", name, h),
            Err(_) => failures += 1,
        }
    }
    // The baked organ sample, read from its flash tables.
    for (k, name) in golden::METHODS.iter().enumerate() {
        match golden::lobe(&mut GOLDEN.lobe, k) {
            Ok(h) => say!("hash lobe {} {:016x}", name, h),
            Err(_) => failures += 1,
        }
    }
    for (k, name) in golden::METHODS.iter().enumerate() {
        match golden::contact(&mut GOLDEN.contact, k) {
            Ok(h) => say!("hash contact {} {:016x}", name, h),
            Err(_) => failures += 1,
        }
    }
    // Real tissue stepped implicitly with the coupling in the solve: in the panic-never
    // build too.
    match stiff::run(STIFF) {
        Ok((h, _)) => say!("hash stiff implicit_euler {:016x}", h),
        Err(_) => failures += 1,
    }
    match stiff::run_two_rate(STIFF) {
        Ok((h, _)) => say!("hash stiff two_rate {:016x}", h),
        Err(_) => failures += 1,
    }
    match stiff::run_pipelined(STIFF) {
        Ok((h, _)) => say!("hash stiff pipelined {:016x}", h),
        Err(_) => failures += 1,
    }

    failures += stack_report(&mut GOLDEN.square, &mut GOLDEN.tet, &mut GOLDEN.lobe, PROBE);

    // One position Verlet step of the baked lobe.
    match golden::lobe::MESH.mesh() {
        Ok(mesh) => {
            let _ = GOLDEN.lobe.state.reset(&mesh);
            let start = now();
            let ok = PositionVerlet
                .step(
                    &mesh,
                    &GOLDEN.lobe.loads,
                    &mut GOLDEN.lobe.state,
                    golden::LOBE_DT,
                )
                .is_ok();
            let n = instructions_since(start);
            say!(
                "instructions lobe {} nodes {} springs position_verlet {} per step",
                mesh.node_count(),
                mesh.spring_count(),
                if ok { n } else { 0 }
            );
        }
        Err(_) => failures += 1,
    }

    let t = TIMING;
    // The 288-node, 1,527-spring liver box built at run time (its tetrahedra kept).
    let start = now();
    let built = timing::build(5, &springmesh::Material::LIVER, &mut t.buffer).is_ok();
    let n = instructions_since(start);
    failures += !built as u32;
    say!(
        "instructions build box-7x5x5-six nodes {} springs {} tetrahedra {} {}",
        t.buffer.node_count(),
        t.buffer.spring_count(),
        t.buffer.mesh().tetrahedra().len(),
        n
    );
    failures += instruction_report(t);
    failures += c_report(t, PLAIN);
    // The haptic probe: instructions of one contact tick (the scan of every node and the
    // coupling) while pressing into the right edge of the 200-node mesh.
    let pmesh = mesh(20, 10);
    t.buffer.clear();
    t.loads.clear_forces();
    let built = pmesh
        .build(&mut t.buffer)
        .and_then(|_| pmesh.pin_left_edge(&mut t.buffer))
        .and_then(|_| t.state.reset(&t.buffer.mesh()));
    let view = t.buffer.mesh();
    let probe = PROBE;
    match built.and_then(|_| probe.configure(PROBE_SETTINGS, &view, &mut t.state)) {
        Ok(()) => {
            let node = pmesh.node(pmesh.columns - 1, pmesh.rows / 2).unwrap_or(0);
            let surface = view
                .rest_positions()
                .get(node as usize)
                .copied()
                .unwrap_or(Vec3::ZERO);
            let mut count = [0u32; 2];
            for k in 0..100usize {
                let start = now();
                let ok = probe.tick(&view, &t.state, press(surface, k)).is_ok();
                let n = instructions_since(start);
                if k == 50 || k == 99 {
                    count[(k == 99) as usize] = if ok { n } else { 0 };
                }
                let _ = PositionVerlet.step(&view, &(&t.loads, &*probe), &mut t.state, 1.0e-4);
            }
            say!(
                "instructions probe tick {} nodes {} coupled {} then {}",
                view.node_count(),
                probe.coupled().count(),
                count[0],
                count[1]
            );
        }
        Err(_) => failures += 1,
    }
    failures += api_tour(&mut GOLDEN.square, TOUR_PROBE, COPY);
    say!("done, {} failures", failures);
    debug::exit(if failures == 0 {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    halt()
}

/// Prints the instructions of one step of every integrator on every timing mesh, after 3
/// warm-up steps and again after 50 more, to show the count does not depend on the state; then
/// the explicit ones on the boxes with volume terms. Returns the number of failures.
#[inline(never)]
fn instruction_report(t: &mut Timing) -> u32 {
    let mut failures = 0u32;
    for (m, mesh_name) in timing::NAMES.iter().enumerate() {
        for (k, name) in golden::METHODS.iter().enumerate() {
            let Some(counts) = count_step(t, m, k, &springmesh::Material::LIVER) else {
                failures += 1;
                continue;
            };
            let view = t.buffer.mesh();
            say!(
                "instructions mesh {} nodes {} springs {} {} {} then {}",
                mesh_name,
                view.node_count(),
                view.spring_count(),
                name,
                counts[0],
                counts[1]
            );
        }
    }
    // The boxes (the last two meshes) again with volume terms, damped and not: the same nodes
    // and springs, so the difference is the tetrahedra's. Explicit integrators only (implicit
    // Euler's and XPBD's count their iterations).
    for (material, label) in [
        (&golden::VOLUME, "volume"),
        (&golden::VOLUME_UNDAMPED, "volume-undamped"),
    ] {
        for (m, mesh_name) in timing::NAMES.iter().enumerate().skip(4) {
            for (k, name) in golden::METHODS.iter().enumerate() {
                if matches!(*name, "implicit_euler" | "xpbd") {
                    continue;
                }
                let Some(counts) = count_step(t, m, k, material) else {
                    failures += 1;
                    continue;
                };
                let view = t.buffer.mesh();
                say!(
                    "instructions {} {} nodes {} springs {} tetrahedra {} {} {} then {}",
                    label,
                    mesh_name,
                    view.node_count(),
                    view.spring_count(),
                    view.tetrahedra().len(),
                    name,
                    counts[0],
                    counts[1]
                );
            }
        }
    }
    failures
}

/// The instructions of one step of integrator `k` on timing mesh `m` (its boxes in
/// `material`), after 3 warm-up steps and after 50 more; `None` if a step failed.
fn count_step(
    t: &mut Timing,
    m: usize,
    k: usize,
    material: &springmesh::Material,
) -> Option<[u32; 2]> {
    timing::set_up(m, material, t).ok()?;
    let view = t.buffer.mesh();
    let integ = t.suite.get(k);
    let dt = timing::dt(m);
    let mut counts = [0u32; 2];
    for (count, warm) in counts.iter_mut().zip([3usize, 50]) {
        for _ in 0..warm {
            let _ = integ.step(&view, &t.loads, &mut t.state, dt);
        }
        let start = now();
        integ.step(&view, &t.loads, &mut t.state, dt).ok()?;
        *count = instructions_since(start);
    }
    Some(counts)
}

/// Prints the instructions of one semi-implicit Euler and one position Verlet step in plain C
/// (`c_step`) on every timing mesh, counted as the kernel's are, after checking that 20 steps
/// of each give the kernel's bits. Returns the number of failures.
#[inline(never)]
fn c_report(t: &mut Timing, plain: &mut c_step::Plain<{ BIG.node_count() }>) -> u32 {
    use springmesh::{PositionVerlet, SemiImplicitEuler};
    let mut failures = 0u32;
    let steps: [(
        &str,
        c_ffi::CStepFn,
        &mut dyn Integrator<{ BIG.node_count() }>,
    ); 2] = [
        (
            "c_semi_implicit_euler",
            c_ffi::c_semi_implicit_euler,
            &mut SemiImplicitEuler,
        ),
        (
            "c_position_verlet",
            c_ffi::c_position_verlet,
            &mut PositionVerlet,
        ),
    ];
    for (name, c, kernel) in steps {
        for (m, mesh_name) in timing::NAMES.iter().enumerate() {
            t.loads.clear_forces();
            let built = timing::build(m, &springmesh::Material::LIVER, &mut t.buffer)
                .and_then(|_| t.state.reset(&t.buffer.mesh()));
            if built.is_err() {
                failures += 1;
                continue;
            }
            let view = t.buffer.mesh();
            let n = view.node_count();
            let dt = timing::dt(m);
            for ((x, v), (sx, sv)) in plain
                .x
                .iter_mut()
                .zip(plain.v.iter_mut())
                .zip(t.state.positions().iter().zip(t.state.velocities()))
            {
                *x = *sx;
                *v = *sv;
            }
            for _ in 0..20 {
                let _ = kernel.step(&view, &t.loads, &mut t.state, dt);
                plain.step(c, &view, dt);
            }
            let same = t.state.positions() == plain.x.get(..n).unwrap_or(&[])
                && t.state.velocities() == plain.v.get(..n).unwrap_or(&[]);
            if !same {
                say!("{} on {} differs from the kernel", name, mesh_name);
                failures += 1;
            }
            let mut counts = [0u32; 2];
            for (count, warm) in counts.iter_mut().zip([3usize, 50]) {
                for _ in 0..warm {
                    plain.step(c, &view, dt);
                }
                let start = now();
                plain.step(c, &view, dt);
                *count = instructions_since(start);
            }
            say!(
                "instructions mesh {} nodes {} springs {} {} {} then {}",
                mesh_name,
                n,
                view.spring_count(),
                name,
                counts[0],
                counts[1]
            );
        }
    }
    failures
}

/// The probe of the timing and stack runs: stiff, limited, at the mesh rate.
const PROBE_SETTINGS: ProbeSettings = ProbeSettings {
    stiffness: 1000.0,
    damping: 0.1,
    max_force: 5.0,
    max_slew: 0.05,
    dt: 1.0e-4,
    device_dt: 1.0e-4,
};

/// The tool at tick `k` of a slow press into the node whose rest position is `surface`.
fn press(surface: Vec3, k: usize) -> Tool {
    Tool {
        position: surface + Vec3::new(0.003 - 1.0e-5 * k as f32, 0.0, 0.0),
        radius: 0.003,
    }
}

/// Prints the peak stack (bytes, painted) of building and loading the meshes, of one step of
/// each integrator on the baked lobe and of a probe tick. Returns the number of failures.
fn stack_report(
    sq: &mut SquareScenario,
    te: &mut TetScenario,
    lobe: &mut LobeScenario,
    probe: &mut Probe<24>,
) -> u32 {
    let mut failures = 0u32;
    let (r, used) = stack::measure(|| golden::square_setup(sq));
    failures += r.is_err() as u32;
    say!("stack build square {} bytes", used);
    let (r, used) = stack::measure(|| golden::tet_setup(te));
    failures += r.is_err() as u32;
    say!("stack build tet {} bytes", used);
    let (r, used) = stack::measure(|| golden::lobe::MESH.mesh());
    say!("stack load lobe {} bytes", used);
    let Ok(mesh) = r else {
        return failures + 1;
    };
    let (r, used) = stack::measure(|| lobe.state.reset(&mesh));
    failures += r.is_err() as u32;
    say!("stack reset lobe {} bytes", used);
    let _ = lobe.loads.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    for (k, name) in golden::METHODS.iter().enumerate() {
        let integ = lobe.suite.get(k);
        let (r, used) = stack::measure(|| step_once(&mesh, &lobe.loads, &mut lobe.state, integ));
        failures += r.is_err() as u32;
        say!("stack step lobe {} {} bytes", name, used);
    }
    // The lobe's nodes are light: couple at half the stiffest stable coupling.
    let k = springmesh::stability::max_coupling_stiffness(&mesh, &mut lobe.state, 1.0e-4, 0.01);
    let settings = ProbeSettings {
        stiffness: 0.5 * k,
        damping: 0.01,
        ..PROBE_SETTINGS
    };
    let (r, used) = stack::measure(|| probe.configure(settings, &mesh, &mut lobe.state));
    failures += r.is_err() as u32;
    say!("stack probe configure lobe {} bytes", used);
    let at = mesh
        .rest_positions()
        .get(500)
        .copied()
        .unwrap_or(Vec3::ZERO);
    let (r, used) = stack::measure(|| probe.tick(&mesh, &lobe.state, press(at, 0)));
    failures += r.is_err() as u32;
    say!("stack probe tick lobe {} bytes", used);
    // Surface contact on the lobe's baked boundary: the tool touches it, then presses in.
    match springmesh::contact::Boundary::new(
        &golden::lobe::BOUNDARY,
        &golden::lobe::BOUNDARY_NEIGHBOURS,
        &mesh,
    ) {
        Ok(boundary) => {
            probe.release();
            let top = mesh
                .rest_positions()
                .iter()
                .fold(Vec3::ZERO, |t, p| if p.z > t.z { *p } else { t });
            let (r, used) = stack::measure(|| {
                let above = Tool::new(top + Vec3::new(0.0, 0.0, 0.0029), 0.003);
                let inside = Tool::new(top + Vec3::new(0.0, 0.0, 0.002), 0.003);
                probe
                    .surface_tick(&mesh, &boundary, &lobe.state, above)
                    .and_then(|_| probe.surface_tick(&mesh, &boundary, &lobe.state, inside))
            });
            failures += (r.is_err() || probe.contact().is_none()) as u32;
            say!("stack probe surface tick lobe {} bytes", used);
        }
        Err(_) => failures += 1,
    }
    failures
}

/// One step, not inlined, so that the painted depth is the step's own.
#[inline(never)]
fn step_once<const N: usize>(
    mesh: &Mesh<'_>,
    loads: &dyn Load,
    state: &mut State<N>,
    integ: &mut dyn Integrator<N>,
) -> Result<springmesh::StepReport, springmesh::Error> {
    integ.step(mesh, loads, state, golden::LOBE_DT)
}

/// Calls the rest of the public API once, so that the panic-never link covers it too: energies,
/// safe steps and bounds, spring and mass edits, repulsive springs, materials, grasping, mesh
/// copies. Returns the number of calls that failed.
fn api_tour(
    sc: &mut SquareScenario,
    probe: &mut Probe<4>,
    copy: &mut springmesh::mesh::MeshBuffer<
        { golden::SQUARE.node_count() },
        { golden::SQUARE.spring_count() },
    >,
) -> u32 {
    use springmesh::{stability, Material, StormerVerlet};
    let mut failures = 0u32;
    let mut check = |ok: bool| failures += (!ok) as u32;
    check(golden::square_setup(sc).is_ok());
    {
        let mesh = sc.buffer.mesh();
        let s = &sc.state;
        core::hint::black_box((
            s.energy(&mesh, &sc.loads),
            s.momentum(&mesh),
            s.max_displacement(&mesh),
            mesh.total_mass(),
        ));
        core::hint::black_box((
            s.kinetic_energy(&mesh),
            s.elastic_energy(&mesh),
            s.load_energy(&mesh, &sc.loads),
            s.displacement(&mesh, 3),
        ));
    }
    check(sc.buffer.set_spring(0, 150.0, 0.02).is_ok());
    check(sc.buffer.set_mass(3, 0.002).is_ok());
    check(sc.buffer.unpin(0).is_ok() && sc.buffer.pin(0).is_ok());
    check(sc.state.set_velocity(5, Vec3::new(0.0, 0.01, 0.0)).is_ok());
    check(
        sc.loads
            .add_force(
                golden::SQUARE.middle().unwrap_or(0),
                Vec3::new(0.01, 0.0, 0.0),
            )
            .is_ok(),
    );
    let last = sc.buffer.node_count().saturating_sub(1) as u16;
    // Full mesh: the repulsive spring is refused, which must not panic either.
    let _ = core::hint::black_box(sc.buffer.add_repulsive_spring(1, last, 0.0));
    check(copy.copy_from(&sc.buffer.mesh()).is_ok());
    let mesh = sc.buffer.mesh();
    let b = stability::bounds(&mesh, &mut sc.state);
    core::hint::black_box((b.symplectic_step(), b.explicit_euler_step()));
    core::hint::black_box(stability::max_coupling_stiffness(
        &mesh,
        &mut sc.state,
        1.0e-4,
        0.1,
    ));
    for k in 0..golden::METHODS.len() {
        let dt = sc.suite.get(k).safe_step(&mesh, &mut sc.state);
        core::hint::black_box(dt);
    }
    core::hint::black_box(StormerVerlet::<4>::new());
    let sheet =
        springmesh::mesh::SquareMesh::from_material(10, 5, 0.01, 0.005, &Material::GALLBLADDER);
    check(sheet.is_ok());
    core::hint::black_box(Material::LIVER.damping_for(10.0, 0.001, 0.002));
    core::hint::black_box(springmesh::math::cbrt(core::hint::black_box(2.0)));
    let settings = ProbeSettings {
        stiffness: 500.0,
        damping: 0.05,
        max_force: 2.0,
        max_slew: 0.1,
        dt: 1.0e-4,
        device_dt: 2.5e-5,
    };
    match probe.configure(settings, &mesh, &mut sc.state) {
        Ok(()) => {
            let at = sc
                .state
                .positions()
                .get(last as usize)
                .copied()
                .unwrap_or(Vec3::ZERO);
            let tool = Tool {
                position: at,
                radius: 0.004,
            };
            check(probe.grasp(&mesh, &sc.state, tool).is_ok());
            check(probe.tick(&mesh, &sc.state, tool).is_ok());
            check(probe.fast_tick(&mesh, &sc.state, tool).is_ok());
            for (i, f) in probe.mesh_forces() {
                core::hint::black_box((i, f));
            }
            probe.release();
            core::hint::black_box((probe.force(), probe.saturated(), probe.mode()));
        }
        Err(_) => check(false),
    }
    check(sc.state.reset(&mesh).is_ok());
    sc.loads.clear_forces();
    failures
}

/// Where the firmware ends: semihosting's exit returns only when no debugger is attached.
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
