//! The two-rate haptic loop on the host: the device's ticks against the local contact model
//! ([`springmesh::contact::LocalContact`]) at the haptic rate, the mesh stepped implicitly
//! with the coupling in its solve at its own, every `ratio` ticks.

use crate::haptic::lobe_coarse;
use crate::surface::Lobe;
use crate::tissue::Press;
use springmesh::contact::{CouplingContact, ImplicitCoupling, LocalContact};
use springmesh::haptic_loop::{HapticLoop, HapticSettings};
use springmesh::port::PortSettings;
use springmesh::{Error, ImplicitEuler, NewtonSettings, Tool, Vec3};

/// The two-rate loop on a settled lobe: a [`Press`] for the mesh's rate, its local model for
/// the device's.
pub struct TwoRate<
    'a,
    const M: usize = { lobe_coarse::NODES },
    const S: usize = { lobe_coarse::SPRINGS },
    const T: usize = { lobe_coarse::TETRAHEDRA },
> {
    /// The mesh's loop: its state, proxy, coupling and step.
    pub press: Press<'a, M, S, T>,
    /// The device's loop, on what the last mesh step (or a first touch since) left it.
    pub haptic: HapticLoop,
    /// Haptic ticks a mesh step.
    pub ratio: usize,
    /// Each node's compliance (m/N) along its surface's outward normal on the settled lobe, a
    /// unit force on the node alone (0 inside): a first touch between mesh steps gives at its
    /// triangle's corners' by the contact's weights until the next step. A patch spreads the
    /// force, so this is the softer side of the step's own.
    pub touch: Vec<f32>,
    /// Mesh periods a mesh step takes to come back: 1 normally; at 3, a mesh task that
    /// overruns, each model three periods old by the time the next one replaces it.
    pub overrun: usize,
    ticks: usize,
}

impl<'a, const M: usize, const S: usize, const T: usize> TwoRate<'a, M, S, T> {
    /// The loop on `lobe`, its mesh at the lobe's step with `settings`, `ratio` haptic ticks
    /// a mesh step, the device's port at its defaults.
    pub fn new(lobe: &'a Lobe<M, 24>, settings: NewtonSettings, ratio: usize) -> Self {
        let ratio = ratio.max(1);
        TwoRate {
            press: Press::new(lobe, settings),
            haptic: haptic(lobe, ratio, PortSettings::DEFAULT),
            ratio,
            touch: touch_compliances(lobe),
            overrun: 1,
            ticks: 0,
        }
    }

    /// The loop with the device's port set to `port`.
    pub fn with_port(mut self, port: PortSettings) -> Self {
        self.haptic = haptic(self.press.lobe, self.ratio, port);
        self
    }

    /// The haptic tick (s).
    pub fn dt(&self) -> f32 {
        self.haptic.settings().dt
    }

    /// One haptic tick with the tool at `tool`: the device's force (N). Out of contact the
    /// proxy looks for the surface as the last mesh step left it; in contact the local model
    /// gives the force, through the limits and the port ([`HapticLoop`]). Every `ratio`-th tick
    /// (every `ratio * overrun`-th, overrunning) then steps the mesh, coupled to the tool
    /// where it is, and rebuilds the model.
    pub fn tick(&mut self, tool: Tool) -> Result<Vec3, Error> {
        let lobe = self.press.lobe;
        if !self.haptic.model().is_touching() {
            let boundary = lobe.boundary();
            self.press
                .probe
                .surface_tick(&lobe.mesh, &boundary, &self.press.state, tool)?;
            if let Some(c) = self.press.probe.contact() {
                let contact = CouplingContact {
                    point: c.point,
                    normal: c.normal,
                    anchor: tool.position - c.normal * tool.radius,
                    anchor_velocity: Vec3::ZERO,
                    stiffness: lobe.settings.stiffness,
                    damping: lobe.settings.damping,
                    max_force: lobe.settings.max_force,
                };
                let w = c
                    .corners
                    .iter()
                    .zip(c.weights)
                    .map(|(&i, w)| w * self.touch[i as usize])
                    .sum();
                self.haptic.set_model(LocalContact::touching(contact, w)?);
            }
        }
        let force = self.haptic.tick(tool)?;
        self.ticks += 1;
        if self.ticks.is_multiple_of(self.ratio * self.overrun) {
            self.press.step(tool)?;
            let p = &mut self.press;
            self.haptic.set_model(LocalContact::after_assembled_step(
                &mut p.integrator,
                &lobe.mesh,
                &p.state,
                lobe.dt,
                (&p.coupling, &mut *p.jacobian),
            )?);
        }
        Ok(force)
    }
}

/// The device's loop for `lobe` at `ratio` ticks a mesh step: the lobe's limits, `port`.
fn haptic<const M: usize>(lobe: &Lobe<M, 24>, ratio: usize, port: PortSettings) -> HapticLoop {
    let settings = HapticSettings {
        dt: lobe.dt / ratio as f32,
        max_force: lobe.settings.max_force,
        max_slew: lobe.settings.max_slew,
    };
    HapticLoop::new(settings, port).expect("the lobe's limits")
}

/// [`TwoRate::touch`] of `lobe`: each boundary node's compliance (m/N) along the mean of its
/// triangles' outward normals, by [`ImplicitEuler::compliance`] at the settled state with the
/// lobe's step, the node coupled alone.
pub fn touch_compliances<const M: usize>(lobe: &Lobe<M, 24>) -> Vec<f32> {
    let x = lobe.settled.positions();
    let mut normals = vec![Vec3::ZERO; M];
    for tri in lobe.boundary().triangles() {
        let [a, b, c] = tri.map(|i| x[i as usize]);
        let n = (b - a).cross(c - a);
        for i in tri {
            normals[*i as usize] += n;
        }
    }
    let mut ie: Box<ImplicitEuler<M>> = Box::default();
    ie.set_settings(NewtonSettings::new(1, 64)).unwrap();
    let mut coupling: ImplicitCoupling<1> = ImplicitCoupling::new();
    normals
        .iter()
        .enumerate()
        .map(|(i, n)| {
            if *n == Vec3::ZERO {
                return 0.0;
            }
            let contact = CouplingContact {
                point: x[i],
                normal: *n,
                anchor: x[i],
                anchor_velocity: Vec3::ZERO,
                stiffness: 0.0,
                damping: 0.0,
                max_force: 1.0,
            };
            coupling
                .set(&*lobe.settled, &[(i as u16, 1.0)], contact)
                .unwrap();
            ie.compliance(&lobe.mesh, &lobe.settled, lobe.dt, &coupling)
        })
        .collect()
}
