//! One tick of the haptic loop, the same in both firmwares: the probe's touch, then a mesh
//! step, between the instruction-count markers (`count_begin`, `count_split` before the
//! step, `count_end`), with the worst DWT cycles of each kept.

use crate::cycles;
use springmesh::mesh::Mesh;
use springmesh_scenarios::haptic::{Haptic, Touch};
use springmesh_scenarios::markers::{count_begin, count_end, count_split};

/// What a run of the loop did.
#[derive(Clone, Copy)]
pub struct Run {
    /// Ticks run.
    pub ticks: u32,
    /// Periods that began while a tick was still running, summed over the ticks.
    pub missed: u32,
    /// The longest tick, in thousandths of a period (the timer's count).
    pub worst_permille: u32,
    /// Ticks whose touch or step returned an error.
    pub errors: u32,
    /// Worst cycles of a tick, from entering the handler's work to its end (DWT).
    pub worst_tick: u32,
    /// Worst cycles of a mesh step (DWT).
    pub worst_step: u32,
    /// Largest device force (uN) the probe returned.
    pub peak_force: u32,
}

impl Run {
    /// Nothing run yet.
    pub const NONE: Run = Run {
        ticks: 0,
        missed: 0,
        worst_permille: 0,
        errors: 0,
        worst_tick: 0,
        worst_step: 0,
        peak_force: 0,
    };

    /// Counts a tick that ended `length` timer counts after its period began, `missed`
    /// periods later, of a `period`-count period.
    pub fn timed(&mut self, missed: u32, length: u64, period: u32) {
        self.missed += missed;
        let permille = (length * 1000 / period.max(1) as u64).min(u32::MAX as u64) as u32;
        self.worst_permille = self.worst_permille.max(permille);
    }
}

/// Tick `k` of `haptic` on `mesh`: the touch, then the step, counted into `run`.
#[inline(always)]
pub fn one(haptic: &mut Haptic, mesh: &Mesh<'_>, k: u32, run: &mut Run) {
    count_begin();
    let t0 = cycles::now();
    let touched = haptic.touch(mesh, k);
    let t1 = cycles::now();
    count_split();
    let stepped = haptic.step(mesh);
    let t2 = cycles::now();
    count_end();
    run.worst_tick = run.worst_tick.max(t2.wrapping_sub(t0));
    run.worst_step = run.worst_step.max(t2.wrapping_sub(t1));
    match touched {
        // A finite force within the probe's limit (5 N): at most 5e6 uN.
        Ok(f) => run.peak_force = run.peak_force.max((f.length() * 1.0e6) as u32),
        Err(_) => run.errors += 1,
    }
    run.errors += stepped.is_err() as u32;
    run.ticks = k + 1;
}

/// Whether the loop of `touch` and integrator `method` runs at 1 kHz under QEMU. All but one:
/// the refined step alone takes 54,704 instructions of the 62,500 a millisecond holds under
/// QEMU at 16 ns an instruction, and the proxy's touch (up to about 18,000) would pass them, so
/// that loop's hash is computed untimed (QEMU counts instructions, not the chip's cycles: the
/// report in docs/firmware.md).
pub fn timed(touch: Touch, method: usize) -> bool {
    !(touch == Touch::Surface && method == 1)
}
