//! The two-rate haptic loop on the host: the device's ticks against the local contact model
//! ([`springmesh::contact::LocalContact`]) at the haptic rate, the mesh stepped implicitly
//! with the coupling in its solve at its own, every `ratio` ticks.

use crate::surface::Lobe;
use crate::tissue::Press;
use springmesh::contact::{CouplingContact, ImplicitCoupling, LocalContact};
use springmesh::{Error, ImplicitEuler, NewtonSettings, Tool, Vec3};

/// The two-rate loop on a settled lobe: a [`Press`] for the mesh's rate, its local model for
/// the device's.
pub struct TwoRate<'a, const M: usize, const S: usize, const T: usize> {
    /// The mesh's loop: its state, proxy, coupling and step.
    pub press: Press<'a, M, S, T>,
    /// What the last mesh step (or a first touch since) left the haptic ticks.
    pub local: LocalContact,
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
    last: Option<Vec3>,
    sent: Vec3,
}

impl<'a, const M: usize, const S: usize, const T: usize> TwoRate<'a, M, S, T> {
    /// The loop on `lobe`, its mesh at the lobe's step with `settings`, `ratio` haptic ticks
    /// a mesh step.
    pub fn new(lobe: &'a Lobe<M, 24>, settings: NewtonSettings, ratio: usize) -> Self {
        TwoRate {
            press: Press::new(lobe, settings),
            local: LocalContact::EMPTY,
            ratio: ratio.max(1),
            touch: touch_compliances(lobe),
            overrun: 1,
            ticks: 0,
            last: None,
            sent: Vec3::ZERO,
        }
    }

    /// The haptic tick (s).
    pub fn dt(&self) -> f32 {
        self.press.lobe.dt / self.ratio as f32
    }

    /// One haptic tick with the tool at `tool`: the device's force (N). Out of contact the
    /// proxy looks for the surface as the last mesh step left it; in contact the local model
    /// gives the force, its change limited to the lobe's slew a tick. Every `ratio`-th tick
    /// (every `ratio * overrun`-th, overrunning) then steps the mesh, coupled to the tool
    /// where it is, and rebuilds the model.
    pub fn tick(&mut self, tool: Tool) -> Result<Vec3, Error> {
        let lobe = self.press.lobe;
        let dt = self.dt();
        let v = self
            .last
            .map_or(Vec3::ZERO, |q| (tool.position - q) * (1.0 / dt));
        self.last = Some(tool.position);
        if !self.local.is_touching() {
            let boundary = lobe.boundary();
            self.press
                .probe
                .surface_tick(&lobe.mesh, &boundary, &self.press.state, tool)?;
            if let Some(c) = self.press.probe.contact() {
                let contact = CouplingContact {
                    point: c.point,
                    normal: c.normal,
                    anchor: tool.position - c.normal * tool.radius,
                    anchor_velocity: v,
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
                self.local = LocalContact::touching(contact, w)?;
            }
        }
        let anchor = tool.position - self.local.normal() * tool.radius;
        let raw = self.local.force(anchor, v)?;
        let slew = lobe.settings.max_slew;
        let change = raw - self.sent;
        let length = change.length();
        let force = if length > slew {
            self.sent + change * (slew / length)
        } else {
            raw
        };
        self.sent = force;
        self.ticks += 1;
        if self.ticks.is_multiple_of(self.ratio * self.overrun) {
            self.press.step(tool)?;
            let p = &mut self.press;
            self.local = LocalContact::after_step(
                &mut p.integrator,
                &lobe.mesh,
                &p.state,
                lobe.dt,
                &p.coupling,
            )?;
        }
        Ok(force)
    }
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
