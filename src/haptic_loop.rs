//! The device's loop between mesh steps: the tool against the last [`LocalContact`], then the
//! limits and the port, at the device's rate.
//!
//! With two rates the probe's stages split: the mesh task finds the contact, couples it into
//! its step ([`ImplicitCoupling`](crate::contact::ImplicitCoupling)) and leaves a
//! [`LocalContact`]; the device's task, at 1 kHz or faster and preempting it, runs this loop
//! on whichever model it was handed last ([`HapticLoop::set_model`], a copy of a few words):
//! the coupling solved in series with the mesh's compliance, within the slew and the force
//! limit, and the device port's observer and controller on the result. A mesh step that
//! comes late leaves the device rendering the last model; nothing here waits on the mesh.
//!
//! The port sees the coupling as the device feels it, `k / (1 + k W)` in stiffness and
//! `c / (1 + k W)` in damping for a compliance `W`: the stiffness that can give out energy
//! through the sampling and the delay (Colgate and Brown 1994). Fixed work: one model's force,
//! the clamps and one [`Port`] output, whatever the mesh.

use crate::contact::LocalContact;
use crate::error::Error;
use crate::force_limit::{check_limit, clamp, limit};
use crate::math::Vec3;
use crate::port::{Port, PortSettings};
use crate::tool::Tool;

/// The device's side of the loop: its tick and its limits.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HapticSettings {
    /// The device's tick (s).
    pub dt: f32,
    /// The largest device force (N).
    pub max_force: f32,
    /// The largest change (N) of the coupling's force a tick.
    pub max_slew: f32,
}

/// The haptic loop on a local contact model: tool in, a finite force within the limits out.
///
/// ```
/// use springmesh::contact::{CouplingContact, LocalContact};
/// use springmesh::haptic_loop::{HapticLoop, HapticSettings};
/// use springmesh::port::PortSettings;
/// use springmesh::{Tool, Vec3};
/// let settings = HapticSettings { dt: 1.0e-3, max_force: 5.0, max_slew: 0.5 };
/// let mut haptic = HapticLoop::new(settings, PortSettings::DEFAULT)?;
/// // A surface of 5 mm/N under a 2 kN/m coupling at z = 0; a tool of 2 mm radius 1 mm in.
/// let contact = CouplingContact {
///     point: Vec3::ZERO,
///     normal: Vec3::new(0.0, 0.0, 1.0),
///     anchor: Vec3::ZERO,
///     anchor_velocity: Vec3::ZERO,
///     stiffness: 2000.0,
///     damping: 0.0,
///     max_force: 5.0,
/// };
/// haptic.set_model(LocalContact::touching(contact, 0.005)?);
/// let tool = Tool::new(Vec3::new(0.0, 0.0, 0.001), 0.002);
/// let f = haptic.tick(tool)?;
/// assert!((f.z - 0.001 / (1.0 / 2000.0 + 0.005)).abs() < 1.0e-6);
/// // A bad tool is refused, and the device gets nothing.
/// assert!(haptic.tick(Tool::new(Vec3::new(f32::NAN, 0.0, 0.0), 0.002)).is_err());
/// assert_eq!(haptic.force(), Vec3::ZERO);
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HapticLoop {
    settings: HapticSettings,
    model: LocalContact,
    port: Port,
    /// The coupling's force (N) at the last tick, before the port's damper.
    last: Vec3,
    /// The tool's position (m) at the last good tick.
    last_tool: Option<Vec3>,
}

impl HapticLoop {
    /// A loop with no contact. Refused, nothing made: a tick not a valid step
    /// ([`check_step`](crate::integrate::check_step)), a limit <= 0, non-finite or outside
    /// [`LIMIT_RANGE`](crate::force_limit::LIMIT_RANGE), or port settings that
    /// [`PortSettings::check`] refuses.
    pub fn new(settings: HapticSettings, port: PortSettings) -> Result<Self, Error> {
        crate::integrate::check_step(settings.dt)?;
        check_limit(settings.max_force)?;
        check_limit(settings.max_slew)?;
        port.check()?;
        Ok(HapticLoop {
            settings,
            model: LocalContact::EMPTY,
            port: Port::new(port),
            last: Vec3::ZERO,
            last_tool: None,
        })
    }

    /// Hands the loop a new model: a mesh step's ([`LocalContact::after_step`]), a first
    /// touch's ([`LocalContact::touching`]) or [`LocalContact::EMPTY`] when the tool has let
    /// go. The force moves to the new model's within the slew.
    pub fn set_model(&mut self, model: LocalContact) {
        self.model = model;
    }

    /// The model the ticks render.
    pub fn model(&self) -> &LocalContact {
        &self.model
    }

    /// The settings.
    pub fn settings(&self) -> HapticSettings {
        self.settings
    }

    /// The port: its observed energy, its damper.
    pub fn port(&self) -> &Port {
        &self.port
    }

    /// The force (N) sent to the device at the last tick.
    pub fn force(&self) -> Vec3 {
        self.port.force()
    }

    /// The coupling's part (N) of the last force, the port's damper left out.
    pub fn coupling_force(&self) -> Vec3 {
        self.last
    }

    /// One device tick with the tool at `tool`: the model's force for the tool's deepest
    /// point along the model's normal, its change within the slew, within the force limit,
    /// then the port. Refused for a tool not finite or of radius <= 0, or a force that
    /// overflowed ([`Error::CouplingOverflow`]): then the device gets zero, and the next good
    /// tick starts afresh (its first velocity is zero).
    ///
    /// Out of line, once a tick, so that the firmware's report can count its instructions.
    #[inline(never)]
    pub fn tick(&mut self, tool: Tool) -> Result<Vec3, Error> {
        let s = self.settings;
        if let Err(e) = tool.check() {
            self.interrupt();
            return Err(e);
        }
        let v = tool.velocity_from(self.last_tool, s.dt);
        let anchor = tool.position - self.model.normal() * tool.radius;
        let raw = match self.model.force(anchor, v) {
            Ok(f) => f,
            Err(_) => {
                self.interrupt();
                return Err(Error::CouplingOverflow);
            }
        };
        let coupling = limit(self.last + clamp(raw - self.last, s.max_slew), s.max_force);
        let out = self.port.output(
            coupling,
            tool.position,
            s.dt,
            self.model.law(),
            (s.max_force, s.max_slew),
        );
        if !(coupling.is_finite() && out.is_finite()) {
            self.interrupt();
            return Err(Error::CouplingOverflow);
        }
        self.last = coupling;
        self.last_tool = Some(tool.position);
        Ok(out)
    }

    fn interrupt(&mut self) {
        self.last = Vec3::ZERO;
        self.last_tool = None;
        self.port.interrupt();
    }
}
