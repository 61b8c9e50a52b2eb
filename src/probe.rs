//! Haptic tool coupling: each tick, the tool tip's position in, a bounded force for the device
//! out, and its opposite applied to the mesh.
//!
//! The tool is a sphere (centre in m, radius in m) joined to the mesh by a virtual coupling,
//! a spring-damper of `stiffness` (N/m) and `damping` (N s/m), in one of two modes:
//! - contact: every node inside the sphere is pushed out along the radius, with force
//!   `k (r - |x - p|) n + c ((v_tool - v_node) . n) n` for penetration `r - |x - p|`;
//! - grasp: [`Probe::grasp`] seizes the nodes inside the sphere (up to `G`) and each follows its
//!   grasp point `p + o` through `k (p + o - x) + c (v_tool - v_node)`, until
//!   [`Probe::release`].
//!
//! The probe keeps the coupling forces in its own buffer and is a [`Load`]: the step adds them
//! (`integrator.step(&mesh, &(&loads, &probe), &mut state, dt)`), and the application's own
//! loads are never written.
//!
//! The device gets minus the sum, limited to [`ProbeSettings::max_force`] in magnitude and to
//! [`ProbeSettings::max_slew`] of change per tick. Whatever the limits take off is taken off the
//! mesh forces too (shared equally by the coupled nodes), so the force on the device and the
//! force on the mesh always sum to zero. A bad tick (non-finite tool position) returns its error
//! and drives the output to zero, the safe state, with the mesh forces removed.
//!
//! ```
//! use springmesh::mesh::{MeshBuffer, SpringParams, SquareMesh};
//! use springmesh::{Integrator, Loads, PositionVerlet, Probe, ProbeSettings, State, Tool, Vec3};
//! const MESH: SquareMesh = SquareMesh::uniform(6, 3, 0.01, 0.02, SpringParams { stiffness: 100.0, damping: 0.5 });
//! let mut buffer: MeshBuffer<{ MESH.node_count() }, { MESH.spring_count() }> = MeshBuffer::new();
//! MESH.build(&mut buffer)?;
//! MESH.pin_left_edge(&mut buffer)?;
//! let mesh = buffer.mesh();
//! let mut state: State<{ MESH.node_count() }> = State::new();
//! state.reset(&mesh)?;
//! let loads: Loads<1> = Loads::new();
//! let settings = ProbeSettings { stiffness: 500.0, damping: 0.05, max_force: 2.0, max_slew: 0.1,
//!                                dt: 1.0e-4, device_dt: 1.0e-4 };
//! let mut probe: Probe<4> = Probe::new();
//! probe.configure(settings, &mesh, &mut state)?;
//! // The tool presses 1 mm into the free right edge.
//! let edge = mesh.rest_positions()[MESH.node(5, 1).unwrap() as usize];
//! let tool = Tool { position: edge + Vec3::new(0.004, 0.0, 0.0), radius: 0.005 };
//! for _ in 0..100 {
//!     let device = probe.tick(&mesh, &state, tool)?;
//!     assert!(device.length() <= settings.max_force);
//!     PositionVerlet.step(&mesh, &(&loads, &probe), &mut state, 1.0e-4)?;
//! }
//! assert!(probe.force().x > 0.0); // the mesh pushes the tool back out
//! # Ok::<(), springmesh::Error>(())
//! ```
//!
//! Multirate: call [`Probe::tick`] before each mesh step and [`Probe::fast_tick`] at the device
//! ticks between: it recomputes the coupling against the node positions of the last mesh step,
//! so the force follows the tool with the coupling's local stiffness (`k` per coupled node) at
//! the device rate, for the cost of the coupled nodes alone. With the mesh at 1 kHz and the
//! device at 4 kHz, three fast ticks follow each tick.
//!
//! Surface contact ([`Probe::surface_tick`], [`contact`](crate::contact)) couples the tool to
//! the organ's surface through a proxy on its boundary triangles instead of to the nodes
//! inside the sphere: the contact of a haptic loop on a coarse mesh, whose nodes a tool falls
//! between.
//!
//! A tick is a fixed list of stages, the pipeline this file holds: the contact (the nodes
//! inside the sphere, `contact/node.rs`; the grasped ones, `contact/grasp.rs`; or the surface
//! point, [`contact::proxy`](crate::contact::proxy)), then the coupling's force on each
//! coupled node, then the limits ([`force_limit`](crate::force_limit)), whatever they take
//! off taken off the mesh too, and last the device [`port`](crate::port).
//!
//! Work per tick: contact scans every node once (a fixed loop over the model's nodes); grasp
//! visits only its `G` slots; surface contact the bounds of [`contact::proxy`](crate::contact::proxy).
//! No loop depends on the state beyond these caps.

use crate::contact::boundary::Boundary;
use crate::contact::coupling::{CouplingContact, ImplicitCoupling};
use crate::contact::grasp;
use crate::contact::node::{self, inside};
use crate::contact::proxy::{self, Anchor, Contact, ProxySettings};
use crate::error::{non_negative, positive, Error, Param};
use crate::force_limit::{check_limit, clamp, l1, limit};
use crate::load::Load;
use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::port::{Colgate, Law, Port, PortSettings};
use crate::stability::{max_coupling_step, max_coupling_stiffness};
use crate::state::State;
use crate::tool::Tool;
use heapless::Vec;

/// How the tool holds the mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Mode {
    /// Push on the nodes inside the sphere.
    Contact,
    /// Hold the grasped nodes (after [`Probe::grasp`]).
    Grasp,
}

/// The probe's configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ProbeSettings {
    /// Coupling stiffness (N/m) per coupled node.
    pub stiffness: f32,
    /// Coupling damping (N s/m) per coupled node.
    pub damping: f32,
    /// Largest force magnitude (N) sent to the device: its limit, within [`LIMIT_RANGE`](crate::force_limit::LIMIT_RANGE).
    pub max_force: f32,
    /// Largest change of the device force per tick (N), within [`LIMIT_RANGE`](crate::force_limit::LIMIT_RANGE).
    pub max_slew: f32,
    /// Mesh step (s) the probe runs with: the coupling is checked against it.
    pub dt: f32,
    /// Device tick (s): the time between two calls of `tick` or `fast_tick`, for the tool's
    /// velocity in the coupling damper. Equal to `dt` when the force loop runs at the mesh
    /// rate.
    pub device_dt: f32,
}

impl Default for ProbeSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl ProbeSettings {
    /// A gentle start for a 1 kHz loop: 8 N/m and 0.001 N s/m a coupled node (a 5 mm liver
    /// lattice's stiffest stable coupling at 1 ms is 18 N/m, of which `configure` accepts
    /// half), at most 1 N and 0.01 N of change a tick to the device. [`Probe::configure`]
    /// still checks the coupling against the mesh.
    pub const DEFAULT: ProbeSettings = ProbeSettings {
        stiffness: 8.0,
        damping: 0.001,
        max_force: 1.0,
        max_slew: 0.01,
        dt: 1.0e-3,
        device_dt: 1.0e-3,
    };

    /// Settings from the coupling's `stiffness` (N/m) and `damping` (N s/m), the device's
    /// `max_force` (N) and `max_slew` (N a tick), at a mesh step `dt` (s) equal to the device
    /// tick. Checked by [`Probe::configure`].
    pub const fn new(stiffness: f32, damping: f32, max_force: f32, max_slew: f32, dt: f32) -> Self {
        ProbeSettings {
            stiffness,
            damping,
            max_force,
            max_slew,
            dt,
            device_dt: dt,
        }
    }
}

/// A tool probe coupling to at most `G` nodes at once: `28 G` bytes and a few words.
#[derive(Clone)]
pub struct Probe<const G: usize> {
    settings: ProbeSettings,
    /// Settings accepted by [`Probe::configure`].
    configured: bool,
    mode: Mode,
    /// Coupled nodes: index, grasp offset (m) from the tool (in surface contact, the node's
    /// share of the reaction in `x`), force (N) applied to it.
    coupled: Vec<(u16, Vec3, Vec3), G>,
    /// Device force (N) of the last tick.
    last: Vec3,
    /// Tool position (m) of the last tick, for the tool velocity.
    last_tool: Option<Vec3>,
    /// The last contact search found more nodes than `G`.
    saturated: bool,
    /// The coupled nodes are past contacts carrying the device force down to zero.
    carrying: bool,
    /// How surface contact renders ([`Probe::set_proxy`]).
    proxy_settings: ProxySettings,
    /// The surface contact of the last [`surface_tick`](Probe::surface_tick); the coupled
    /// nodes are its reaction's patch.
    contact: Option<Contact>,
    /// Where friction holds the proxy, while `anchored` (in contact with friction on). Not an
    /// `Option`: `Anchor`'s bool would make `None` non-zero bits, and a probe in a `static`
    /// must start as zero bits (`.bss`).
    anchor: Anchor,
    anchored: bool,
    /// The tool entered the surface and has not come back out of it: a contact lost is found
    /// again from inside.
    inside: bool,
    /// The device port: the passivity observer and controller ([`Probe::set_port`]).
    port: Port,
}

impl<const G: usize> Default for Probe<G> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const G: usize> Probe<G> {
    /// A probe with no settings yet: every tick is refused (`Error::Unconfigured`, zero
    /// force) until [`configure`](Self::configure) accepts some. `const`, so it can live in a
    /// `static`.
    pub const fn new() -> Self {
        Probe {
            settings: ProbeSettings {
                stiffness: 0.0,
                damping: 0.0,
                max_force: 0.0,
                max_slew: 0.0,
                dt: 0.0,
                device_dt: 0.0,
            },
            configured: false,
            mode: Mode::Contact,
            coupled: Vec::new(),
            last: Vec3::ZERO,
            last_tool: None,
            saturated: false,
            carrying: false,
            proxy_settings: ProxySettings::DEFAULT,
            contact: None,
            anchor: Anchor::NONE,
            anchored: false,
            inside: false,
            port: Port::new(PortSettings::DEFAULT),
        }
    }

    /// A probe configured for `mesh`; see [`configure`](Self::configure).
    pub fn with_settings<const N: usize>(
        settings: ProbeSettings,
        mesh: &Mesh<'_>,
        scratch: &mut State<N>,
    ) -> Result<Self, Error> {
        let mut p = Self::new();
        p.configure(settings, mesh, scratch)?;
        Ok(p)
    }

    /// Checks `settings` for `mesh` and, if they pass, takes them and lets go of any nodes
    /// coupled (the proxy and port settings are kept, the port's energy starts from zero).
    /// Refused, with the probe unchanged: a limit or the stiffness <= 0 or non-finite, a
    /// limit outside [`LIMIT_RANGE`](crate::force_limit::LIMIT_RANGE), damping < 0, a step out of range, or a coupling stiffer
    /// than [`COUPLING_SHARE`](crate::stability::COUPLING_SHARE) of the stiffest stable for
    /// `dt` on this mesh ([`max_coupling_stiffness`], which uses the force buffer of
    /// `scratch`, a state of this mesh): [`Error::CouplingTooStiff`] with that ceiling (N/m),
    /// or [`Error::StepTooLong`] with the longest step (s) that takes the coupling, when the
    /// mesh takes none at `dt`.
    pub fn configure<const N: usize>(
        &mut self,
        settings: ProbeSettings,
        mesh: &Mesh<'_>,
        scratch: &mut State<N>,
    ) -> Result<(), Error> {
        positive(settings.stiffness, Param::Stiffness)?;
        non_negative(settings.damping, Param::Damping)?;
        check_limit(settings.max_force)?;
        check_limit(settings.max_slew)?;
        crate::integrate::check_step(settings.dt)?;
        crate::integrate::check_step(settings.device_dt)?;
        let share = crate::stability::COUPLING_SHARE;
        let ceiling = share * max_coupling_stiffness(mesh, scratch, settings.dt, settings.damping);
        // Refused when NaN too.
        let fits = settings.stiffness <= ceiling;
        if !fits {
            return Err(if ceiling > 0.0 {
                Error::CouplingTooStiff { ceiling }
            } else {
                Error::StepTooLong {
                    longest: max_coupling_step(
                        mesh,
                        scratch,
                        settings.stiffness / share,
                        settings.damping,
                    ),
                }
            });
        }
        // Field by field, not `*self = Self::new()`: that builds a whole probe, its `G`
        // slots among them, on the stack to copy in (1,152 B more of a firmware's main frame
        // at G = 24). The pattern names every field, so that a new one cannot be missed.
        let Probe {
            settings: own,
            configured,
            mode,
            coupled,
            last,
            last_tool,
            saturated,
            carrying,
            proxy_settings: _,
            contact,
            anchor,
            anchored,
            inside,
            port,
        } = self;
        *own = settings;
        *configured = true;
        *mode = Mode::Contact;
        coupled.clear();
        *last = Vec3::ZERO;
        *last_tool = None;
        *saturated = false;
        *carrying = false;
        *contact = None;
        *anchor = Anchor::NONE;
        *anchored = false;
        *inside = false;
        *port = Port::new(port.settings());
        Ok(())
    }

    /// Sets how surface contact renders ([`ProxySettings`]); kept by `configure`. Refused,
    /// with the probe unchanged, as [`ProxySettings::check`] says.
    pub fn set_proxy(&mut self, settings: ProxySettings) -> Result<(), Error> {
        settings.check()?;
        self.proxy_settings = settings;
        self.anchored = false;
        Ok(())
    }

    /// Sets the device port ([`port`](crate::port)): the passivity controller on or off, the
    /// device's delay and damping. Kept by `configure`; the port's energy starts from zero.
    /// Refused, with the probe unchanged, as [`PortSettings::check`] says.
    ///
    /// ```
    /// use springmesh::port::{Controller, PortSettings};
    /// use springmesh::{Param, Error, Probe};
    /// let mut probe: Probe<4> = Probe::new();
    /// let late = PortSettings { delay: 1, device_damping: 0.02, ..PortSettings::DEFAULT };
    /// probe.set_port(late)?;
    /// let too_late = PortSettings { delay: 3, ..late };
    /// assert_eq!(probe.set_port(too_late), Err(Error::OutOfRange(Param::Delay)));
    /// assert_eq!(probe.port().settings(), late);
    /// assert_eq!(probe.port().settings().controller, Controller::On);
    /// # Ok::<(), springmesh::Error>(())
    /// ```
    pub fn set_port(&mut self, settings: PortSettings) -> Result<(), Error> {
        settings.check()?;
        self.port = Port::new(settings);
        Ok(())
    }

    /// The device port: its energy, and the damper of the last tick.
    pub fn port(&self) -> &Port {
        &self.port
    }

    /// Colgate & Brown's condition for these settings, for one coupling (the device feels
    /// `stiffness` in surface contact, that times the coupled nodes in node contact) at the
    /// device tick and the port's delay: whether the device's own damping keeps the coupling
    /// passive without the controller, and the margin by which a device let go of on it is
    /// stable (at the coupling's stiffness, not the softer series of it and the tissue the
    /// device feels: on the safe side).
    pub fn colgate(&self) -> Colgate {
        let (s, p) = (self.settings, self.port.settings());
        Colgate::of(
            s.stiffness,
            s.damping,
            s.device_dt,
            p.delay,
            p.device_damping,
        )
    }

    /// The surface contact of the last [`surface_tick`](Self::surface_tick), if the tool
    /// touches the surface.
    pub fn contact(&self) -> Option<Contact> {
        self.contact
    }

    /// The settings (all zero before [`configure`](Self::configure)).
    pub fn settings(&self) -> ProbeSettings {
        self.settings
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// True when the last tick found more nodes in contact than the `G` it can hold (the rest
    /// were ignored): in node contact, nodes inside the tool; in surface contact, the nodes
    /// within a [`reach`](crate::contact::ProxySettings::reach) that `G` cannot hold.
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// The device force (N) of the last tick: the coupling's, and the port's damper
    /// ([`Port::brake`]).
    pub fn force(&self) -> Vec3 {
        self.port.force()
    }

    /// The coupling's force (N) on the device at the last tick, limited: the device force
    /// less the port's damper. The mesh forces sum to its opposite.
    pub fn coupling_force(&self) -> Vec3 {
        self.last
    }

    /// The last [`surface_tick`](Self::surface_tick)'s contact as a coupling inside the
    /// implicit step's solve ([`contact::coupling`](crate::contact::coupling)), into `out`:
    /// its patch and shares, its point and normal, the anchor at the tool's deepest point
    /// moving at `tool_velocity` (m/s), through `stiffness` (N/m) and `damping` (N s/m), its
    /// push limited to the settings' `max_force` inside the solve.
    /// Out of surface contact, `out` keeps its patch, re-anchored to the tool, while the tool
    /// is within its radius of it, and is cleared past that. Refused, and `out` left as it
    /// was, as [`ImplicitCoupling::set`] refuses.
    pub fn implicit_coupling<const N: usize>(
        &self,
        state: &State<N>,
        tool: Tool,
        tool_velocity: Vec3,
        (stiffness, damping): (f32, f32),
        out: &mut ImplicitCoupling<G>,
    ) -> Result<(), Error> {
        tool.check()?;
        let Some(c) = self.contact else {
            // The proxy sees no penetration, but the surface may only have overshot the tool
            // in the last step: the last patch stays, re-anchored, and the solve's
            // pushing-only clamp decides, until the tool is a radius clear of it. Dropped at
            // once, the contact would switch off and on from step to step and pump energy in.
            let anchor = tool.position - out.contact().normal * tool.radius;
            if out.shares().is_empty() || out.clearance(state.positions(), anchor) > tool.radius {
                out.clear();
                return Ok(());
            }
            return out.re_anchor(anchor, tool_velocity);
        };
        let mut patch: Vec<(u16, f32), G> = Vec::new();
        for s in &self.coupled {
            // As many as the probe's own slots: never full.
            let _ = patch.push((s.0, s.1.x));
        }
        let contact = CouplingContact {
            point: c.point,
            normal: c.normal,
            anchor: tool.position - c.normal * tool.radius,
            anchor_velocity: tool_velocity,
            stiffness,
            damping,
            max_force: self.settings.max_force,
        };
        out.set(state, &patch, contact)
    }

    /// Nodes coupled now.
    pub fn coupled(&self) -> impl Iterator<Item = u16> + '_ {
        self.coupled.iter().map(|c| c.0)
    }

    /// The forces (N) the probe puts on the mesh now, by node: what a step adds.
    pub fn mesh_forces(&self) -> impl Iterator<Item = (u16, Vec3)> + '_ {
        self.coupled.iter().map(|c| (c.0, c.2))
    }

    /// Seizes the free nodes inside the tool (up to `G`) and switches to grasp mode.
    pub fn grasp<const N: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
        tool: Tool,
    ) -> Result<(), Error> {
        if !self.configured {
            return Err(Error::Unconfigured);
        }
        tool.check()?;
        self.coupled.clear();
        for (i, d) in inside(mesh, state, tool) {
            let _ = self.coupled.push((i, d, Vec3::ZERO));
        }
        self.mode = Mode::Grasp;
        Ok(())
    }

    /// Lets go of the grasped nodes and returns to contact mode.
    pub fn release(&mut self) {
        self.coupled.clear();
        self.contact = None;
        self.anchored = false;
        self.mode = Mode::Contact;
    }

    /// One haptic tick against the surface (proxy contact, [`contact`](crate::contact)), before
    /// a mesh step: the device gets the coupling `k d + c v` along the surface normal, for a
    /// depth `d` (m) by which the tool's sphere reaches past the deformed surface and the
    /// speed `v` (m/s) at which it closes on it, and with friction
    /// ([`ProxySettings::static_friction`]) a pull back along the surface; limited as
    /// [`tick`](Self::tick)'s is. The mesh gets its opposite, shared by the nodes around the
    /// contact point (its triangle's corners and their neighbours,
    /// [`NEIGHBOUR_SHARE`](crate::contact::proxy::NEIGHBOUR_SHARE), or within
    /// [`ProxySettings::reach`]), so the two sum to zero. The contact point stays on the
    /// surface while the tool is inside, wherever the nodes are. Out of contact the boundary
    /// is scanned (`O(B)`); in contact a walk of at most
    /// [`MAX_WALK`](crate::contact::proxy::MAX_WALK) steps follows the tool. A tool that
    /// starts inside the tissue does not touch it; one that entered and lost the surface
    /// inside finds it again. In grasp mode, as `tick`. Errors as `tick`'s, and
    /// [`Error::ProbeTooSmall`] for a probe of fewer than 3 slots or fewer than the
    /// boundary's [`widest_patch`](Boundary::widest_patch).
    ///
    /// ```
    /// use springmesh::contact::{BoundaryBuffer, ProxySettings};
    /// use springmesh::mesh::{MeshBuffer, Split, TetBox, TetSource};
    /// use springmesh::{Material, Probe, ProbeSettings, State, Tool, Vec3};
    /// const CUBE: TetBox = TetBox::new([2, 2, 2], 0.01, Split::Six);
    /// let mut b: MeshBuffer<27, 200, 48> = MeshBuffer::new();
    /// CUBE.build(&Material::LIVER, &mut b)?;
    /// let mut surface: BoundaryBuffer<48> = BoundaryBuffer::new();
    /// CUBE.boundary(&mut surface)?;
    /// let mesh = b.mesh();
    /// let boundary = surface.boundary(&mesh)?;
    /// let mut state: State<27> = State::new();
    /// state.reset(&mesh)?;
    /// // Room for the widest reaction the surface gives.
    /// assert!(boundary.widest_patch() <= 16);
    /// let mut probe: Probe<16> = Probe::new();
    /// probe.configure(ProbeSettings::new(5.0, 0.0, 1.0, 1.0, 1.0e-3), &mesh, &mut state)?;
    /// // The cube's own faces, unshaded (its edges' vertex normals lean out).
    /// probe.set_proxy(ProxySettings { faceted: true, ..ProxySettings::DEFAULT })?;
    /// // A 2 mm tool above the top face, between its nodes, then 1 mm into it.
    /// let above = Tool::new(Vec3::new(0.005, 0.007, 0.0225), 0.002);
    /// assert_eq!(probe.surface_tick(&mesh, &boundary, &state, above)?, Vec3::ZERO);
    /// let pressed = Tool::new(Vec3::new(0.005, 0.007, 0.021), 0.002);
    /// let f = probe.surface_tick(&mesh, &boundary, &state, pressed)?;
    /// // Pushed back out by the coupling, 5 N/m times 1 mm; while the tool moves, the device
    /// // also gets the port's damper along it, at most as much again.
    /// let c = probe.coupling_force();
    /// assert!((c.z - 5.0 * 0.001).abs() < 1e-6 && c.x.abs() < 1e-6);
    /// assert!(f.z >= c.z && f.z <= 2.0 * c.z + 1e-6);
    /// # Ok::<(), springmesh::Error>(())
    /// ```
    pub fn surface_tick<const N: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        boundary: &Boundary<'_>,
        state: &State<N>,
        tool: Tool,
    ) -> Result<Vec3, Error> {
        if self.mode == Mode::Grasp {
            return self.tick(mesh, state, tool);
        }
        let checked = if !self.configured {
            Err(Error::Unconfigured)
        } else if G < 3 || G < boundary.widest_patch() {
            Err(Error::ProbeTooSmall {
                needed: boundary.widest_patch().max(3) as u16,
            })
        } else {
            tool.check()
        };
        if let Err(e) = checked {
            self.safe_state();
            return Err(e);
        }
        let v_tool = tool.velocity_from(self.last_tool, self.settings.device_dt);
        let x = state.positions();
        let (p, r, how) = (tool.position, tool.radius, &self.proxy_settings);
        self.contact = match self.contact {
            Some(c) => proxy::track(boundary, x, &c, p, r, how),
            None => match proxy::find(boundary, x, (p, r), self.inside, how) {
                Ok(c) => Some(c),
                Err(miss) => {
                    self.inside &= miss == proxy::Miss::Inside;
                    None
                }
            },
        };
        self.inside |= self.contact.is_some();
        self.saturated = false;
        if self.contact.is_none() {
            self.anchored = false;
        }
        match self.contact {
            Some(c) => {
                self.carrying = false;
                match self.proxy_settings.reach {
                    0.0 => proxy::patch(boundary, &c, &mut self.coupled),
                    reach => {
                        self.saturated =
                            proxy::wide_patch(boundary, x, &c, reach, &mut self.coupled);
                    }
                }
            }
            None if self.last != Vec3::ZERO => self.carrying = true,
            None => self.coupled.clear(),
        }
        self.finish(state, tool, v_tool)
    }

    /// One haptic tick before a mesh step: couples the tool to the mesh and returns the
    /// device force (N), always finite and within [`ProbeSettings::max_force`]; the mesh
    /// forces are this probe's [`Load`] until the next tick. On a bad tool, or a coupling that
    /// overflowed ([`Error::CouplingOverflow`]), the error comes back, the probe's mesh forces
    /// are removed and the output is zero; the next good tick starts afresh.
    pub fn tick<const N: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
        tool: Tool,
    ) -> Result<Vec3, Error> {
        self.run_tick(mesh, state, tool, self.mode == Mode::Contact)
    }

    /// A device tick between mesh steps: the coupling against the nodes as they are, limits
    /// applied, the mesh forces updated but no contact search (the coupled set of the last
    /// tick is kept). For the multirate loop described in the module doc.
    pub fn fast_tick<const N: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
        tool: Tool,
    ) -> Result<Vec3, Error> {
        self.run_tick(mesh, state, tool, false)
    }

    fn run_tick<const N: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
        tool: Tool,
        search: bool,
    ) -> Result<Vec3, Error> {
        let checked = if self.configured {
            tool.check()
        } else {
            Err(Error::Unconfigured)
        };
        if let Err(e) = checked {
            self.safe_state();
            return Err(e);
        }
        let v_tool = tool.velocity_from(self.last_tool, self.settings.device_dt);
        if search {
            self.contact = None;
            self.find_contacts(mesh, state, tool);
        }
        self.finish(state, tool, v_tool)
    }

    /// The coupling forces, the limits and the checks every tick ends with.
    fn finish<const N: usize>(
        &mut self,
        state: &State<N>,
        tool: Tool,
        v_tool: Vec3,
    ) -> Result<Vec3, Error> {
        let device = self.couple(state, tool, v_tool);
        // Checked where the force leaves the probe: extreme but finite inputs (a radius of
        // 1e37, a tool 3e38 m away) can overflow the coupling; then nothing is handed on.
        let finite = device.is_finite() && self.coupled.iter().all(|c| c.2.is_finite());
        if !finite {
            self.safe_state();
            return Err(Error::CouplingOverflow);
        }
        self.last_tool = Some(tool.position);
        Ok(device)
    }

    /// Tool velocity (m/s) from the last tick's position; zero on the first tick, and after a
    /// jump too large for `f32` (a glitch, not a motion: the coupling starts afresh).
    fn safe_state(&mut self) {
        for c in self.coupled.iter_mut() {
            c.2 = Vec3::ZERO;
        }
        self.last = Vec3::ZERO;
        self.last_tool = None;
        self.contact = None;
        self.anchored = false;
        self.inside = false;
        self.port.interrupt();
    }

    /// Every free node inside the tool, up to `G`: one pass over all nodes. When none is and
    /// the device force has not yet slewed back to zero, the last contacts stay on (with no
    /// coupling force of their own) to carry it: the device force keeps ramping down within the
    /// slew and the mesh still feels its opposite.
    fn find_contacts<const N: usize>(&mut self, mesh: &Mesh<'_>, state: &State<N>, tool: Tool) {
        // In place, not gathered apart and copied: a second set of `G` slots on the stack.
        // The last contacts are let go of at the first node found.
        let mut found = false;
        self.saturated = false;
        for (i, _) in inside(mesh, state, tool) {
            if !found {
                self.coupled.clear();
                found = true;
            }
            if self.coupled.push((i, Vec3::ZERO, Vec3::ZERO)).is_err() {
                self.saturated = true;
            }
        }
        if !found && self.last != Vec3::ZERO {
            self.carrying = true;
            for c in self.coupled.iter_mut() {
                c.2 = Vec3::ZERO;
            }
        } else {
            self.carrying = false;
            if !found {
                self.coupled.clear();
            }
        }
    }

    /// Coupling forces on the coupled nodes, the limits, and the device force.
    fn couple<const N: usize>(&mut self, state: &State<N>, tool: Tool, v_tool: Vec3) -> Vec3 {
        let s = self.settings;
        let gain = (s.stiffness, s.damping);
        let surface = self.surface_force(state, tool, v_tool);
        let mut total = Vec3::ZERO;
        for c in self.coupled.iter_mut() {
            let i = c.0 as usize;
            let (Some(x), Some(v)) = (state.positions().get(i), state.velocities().get(i)) else {
                c.2 = Vec3::ZERO;
                continue;
            };
            let f = match self.mode {
                Mode::Contact if self.carrying => Vec3::ZERO,
                Mode::Contact if surface.is_some() => surface.map_or(Vec3::ZERO, |f| f * c.1.x),
                Mode::Contact => node::force(*x, *v, (tool, v_tool), gain),
                Mode::Grasp => grasp::force(*x, *v, c.1, (tool, v_tool), gain),
            };
            c.2 = f;
            total += f;
        }
        // The device feels -total; limit it, and take the same off the mesh.
        let raw = -total;
        let slewed = self.last + clamp(raw - self.last, s.max_slew);
        let limited = limit(slewed, s.max_force);
        let count = self.coupled.len();
        if count > 0 {
            if limited != raw {
                self.take_off(raw, limited);
            }
            self.last = limited;
        } else {
            // Nothing to push on: the coupling's force must be what the mesh feels, zero.
            self.last = Vec3::ZERO;
        }
        // The coupling the device feels: one spring in surface contact, one a node else.
        let springs = match (count, surface) {
            (0, _) => 0.0,
            (_, Some(_)) => 1.0,
            (n, None) => n as f32,
        };
        let law = Law {
            stiffness: springs * s.stiffness,
            damping: springs * s.damping,
        };
        self.port.output(
            self.last,
            tool.position,
            s.device_dt,
            law,
            (s.max_force, s.max_slew),
        )
    }
}

impl<const G: usize> Probe<G> {
    /// Makes the mesh forces, which sum to `-raw`, sum to `-limited` instead: the difference
    /// shared equally by the coupled nodes (at least one). When the limit took off much more
    /// than it left (a tool far out of reach), the shared difference would swamp the limited
    /// force in the nodes' rounding; then the forces are first scaled down to the limited
    /// force's size, and the rest shared. Two passes over `G` slots at most.
    fn take_off(&mut self, raw: Vec3, limited: Vec3) {
        let count = 1.0 / self.coupled.len() as f32;
        let carried = self.coupled.iter().fold(0.0f32, |a, c| a + l1(c.2));
        // The difference and each sum round by half an ulp of forces no larger than
        // `carried`: within SPREAD of the limited force, a few ulps of it.
        let out = l1(limited);
        if carried <= SPREAD * out {
            let share = -(limited - raw) * count;
            for c in self.coupled.iter_mut() {
                c.2 += share;
            }
            return;
        }
        // carried > 0 here (or infinite, when sigma is 0).
        let sigma = out / carried;
        let mut sum = Vec3::ZERO;
        for c in self.coupled.iter_mut() {
            c.2 = c.2 * sigma;
            sum += c.2;
        }
        let share = (-limited - sum) * count;
        for c in self.coupled.iter_mut() {
            c.2 += share;
        }
    }
}

/// How much larger (in the 1-norm) than the limited force the mesh forces may be before they
/// are scaled down to it.
const SPREAD: f32 = 4.0;

impl<const G: usize> Probe<G> {
    /// The surface contact's force on the mesh (N), to share by the coupled nodes' shares:
    /// against the contact point as the corners now lie (a fast tick's tool moves, its nodes
    /// do not), along the contact's normal, pushing only, plus friction's drag along the
    /// surface when the proxy has friction (moving its anchor). `None` out of surface contact.
    fn surface_force<const N: usize>(
        &mut self,
        state: &State<N>,
        tool: Tool,
        v_tool: Vec3,
    ) -> Option<Vec3> {
        let c = self.contact?;
        let (mut point, mut v) = (Vec3::ZERO, Vec3::ZERO);
        for (&i, w) in c.corners.iter().zip(c.weights) {
            point += *state.positions().get(i as usize)? * w;
            v += *state.velocities().get(i as usize)? * w;
        }
        let n = c.normal;
        // The sphere's reach past the surface along the normal, as `track` measured it when
        // the tool is straight over the point.
        let depth = tool.radius - (tool.position - point).dot(n);
        let f = (self.settings.stiffness * depth + self.settings.damping * (v - v_tool).dot(n))
            .max(0.0);
        if !self.proxy_settings.friction() {
            return Some(-n * f);
        }
        let (anchor, drag) = proxy::friction(
            &self.proxy_settings,
            state.positions(),
            &c,
            point,
            f,
            self.settings.stiffness,
            self.anchored.then_some(self.anchor),
        );
        self.anchor = anchor;
        self.anchored = true;
        Some(-n * f + drag)
    }
}

/// The probe's coupling forces, for the step to add.
impl<const G: usize> Load for Probe<G> {
    fn gravity(&self) -> Vec3 {
        Vec3::ZERO
    }
    fn point_forces(&self, visit: &mut dyn FnMut(u16, Vec3)) {
        for c in &self.coupled {
            visit(c.0, c.2);
        }
    }
}

crate::summary::summary!("Probe", impl[const G: usize] Probe<G>, |p| {
    configured: p.configured,
    mode: p.mode,
    coupled: p.coupled.len(),
    capacity: G,
    force: p.force(),
    energy: p.port.energy(),
});
