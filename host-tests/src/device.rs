//! A haptic device in the loop: the probe's force moves a device of some mass and friction,
//! held by a hand that follows a scripted set point, and the device's encoder reading is the
//! next tick's tool. The loop is sampled as a device samples it (one probe tick and one mesh
//! step a millisecond, the force held between ticks and reaching the motors `delay` ticks
//! late), while the device and the hand are integrated finely between the samples.
//!
//! The hand is a spring-damper to its set point. The ranges used here, 100 to 1,500 N/m and
//! 1 to 10 N s/m from a loose grip to a tight one, are of the order of those measured at the
//! fingertip by Hajian & Howe (1997, "Identification of the mechanical impedance at the
//! human finger tip", ASME J. Biomech. Eng. 119) and at the wrist by Kuchenbecker, Park &
//! Niemeyer (2003, "Characterizing the human wrist for improved haptic interaction", IMECE).
//!
//! The port's energy is measured here independently of the probe's observer: the work the
//! device does on the virtual environment, `-F . dx`, summed over each held force and the
//! device's true (unquantized) motion while it is held.

use crate::multirate::TwoRate;
use crate::surface::{Lobe, RADIUS};
use springmesh::contact::Boundary;
use springmesh::port::{Controller, Port, PortSettings};
use springmesh::{Integrator, PositionVerlet, Probe, ProbeSettings, State, Tool, Vec3};

/// How many axes the device moves along.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axes {
    /// Along z only: x and y stay where the run starts, the device's axis through the touch.
    One,
    /// Along x, y and z.
    Three,
}

/// The device at its tip.
#[derive(Clone, Copy, Debug)]
pub struct Device {
    /// Effective mass (kg).
    pub mass: f64,
    /// Viscous friction (N s/m).
    pub friction: f64,
    /// Encoder resolution at the tip (m), on each axis.
    pub resolution: f64,
    /// The axes it moves along.
    pub axes: Axes,
    /// Force (N) along -z that the device's gravity compensation leaves: what keeps a device
    /// let go of resting on the tissue; 0 when compensated.
    pub weight: f64,
}

impl Device {
    /// A light, low-friction device (0.05 kg, 0.001 N s/m, 10 um encoder): the hardest to
    /// keep passive.
    pub const LIGHT: Device = Device {
        mass: 0.05,
        friction: 0.001,
        resolution: 1.0e-5,
        axes: Axes::One,
        weight: 0.0,
    };
    /// A heavy, damped one (0.3 kg, 0.05 N s/m, 10 um).
    pub const HEAVY: Device = Device {
        mass: 0.3,
        friction: 0.05,
        resolution: 1.0e-5,
        axes: Axes::One,
        weight: 0.0,
    };
}

/// The hand: a spring-damper to its set point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hand {
    /// Stiffness (N/m).
    pub stiffness: f64,
    /// Damping (N s/m).
    pub damping: f64,
}

impl Hand {
    /// A loose grip: 100 N/m, 1 N s/m.
    pub const LOOSE: Hand = Hand {
        stiffness: 100.0,
        damping: 1.0,
    };
    /// A firm grip: 500 N/m, 4 N s/m.
    pub const FIRM: Hand = Hand {
        stiffness: 500.0,
        damping: 4.0,
    };
    /// A tight grip: 1,500 N/m, 10 N s/m.
    pub const TIGHT: Hand = Hand {
        stiffness: 1500.0,
        damping: 10.0,
    };
    /// No hand (let go).
    pub const NONE: Hand = Hand {
        stiffness: 0.0,
        damping: 0.0,
    };
}

/// Where the hand takes the device, relative to the point above the lobe's top where the
/// tool's sphere touches the settled surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Script {
    /// Down at 20 mm/s from 2 mm above to `depth` (m) below, then held.
    Hold {
        /// Depth (m) of the set point below the surface.
        depth: f64,
    },
    /// Taps 4 mm deep, 0.1 s each, every 0.3 s.
    Tap,
    /// Pressed 3 mm deep, stroked 8 mm either way along x at 0.5 Hz.
    Stroke,
    /// Down at `speed` (m/s) from 2 mm above to `depth` (m) below, then held.
    Press {
        /// Speed (m/s).
        speed: f64,
        /// Depth (m) of the set point below the surface.
        depth: f64,
    },
    /// Pressed 4 mm deep as `Hold`, let go of at `at` (s): from then on there is no hand.
    Release {
        /// When the hand lets go (s).
        at: f64,
    },
    /// Pressed 3 mm deep, then wandering, each axis a sum of five sines of random frequency
    /// (0.2 to 5 Hz), phase and amplitude (up to 1.5 mm) from `seed`; in the second before
    /// `hold` (s) the hand stops dead where it is fastest along the device's axes, and holds there
    /// ([`Trace::hold`]).
    Random {
        /// The wander's seed.
        seed: u64,
        /// When the hand stops and holds (s).
        hold: f64,
    },
}

/// A closed loop: the device, the hand, the script and the port's delay.
#[derive(Clone, Copy, Debug)]
pub struct Rig {
    /// The device.
    pub device: Device,
    /// The hand.
    pub hand: Hand,
    /// Ticks (0 to 2) between a force leaving the probe and its reaching the motors.
    pub delay: usize,
    /// The port's settings (its delay is set to `delay`).
    pub port: PortSettings,
    /// The probe's settings (the lobe's, or stiffer).
    pub settings: ProbeSettings,
    /// The mass told to the port, in the device's true mass (1): 0 for "unknown", 3 for a
    /// mass told three times too large.
    pub told: f64,
    /// Device ticks a mesh step (1 or more): above 1 the probe's `surface_tick` comes before
    /// each mesh step and `fast_tick` at the device ticks between, at `dt / rate`; `delay`
    /// and every trace entry are in device ticks.
    pub rate: usize,
}

/// What a run gave, one entry a tick.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// The work (J) the device did on the virtual environment so far, measured here.
    pub energy: Vec<f64>,
    /// The probe's observed port energy (J).
    pub observed: Vec<f32>,
    /// The device force (N) sent.
    pub force: Vec<Vec3>,
    /// The coupling's part of it (N): the force less the port's brake.
    pub coupling: Vec<Vec3>,
    /// The device's kinetic energy (J).
    pub kinetic: Vec<f64>,
    /// The device's position (m).
    pub position: Vec<[f64; 3]>,
    /// The damping (N s/m) the port's controller added.
    pub damping: Vec<f32>,
    /// The tick the hand stopped and held at, for [`Script::Random`].
    pub hold: Option<usize>,
    /// The height (m) of the tool's centre where its sphere touches the settled surface.
    pub touch: f64,
}

/// The residual weight (N) of the device let go of in [`Rig::let_go`]: a gravity
/// compensation 0.1 N short.
pub const WEIGHT: f64 = 0.1;

/// Ticks of the [`Rig::let_go`] runs: 6 s, let go of at 1 s.
pub const LET_GO_TICKS: usize = 6000;

/// When the hand lets go (s) in [`Rig::let_go`].
pub const LET_GO_AT: f64 = 1.0;

impl Trace {
    /// The kinetic energy's peaks (J) in the first and the last 10% of the run after `from`
    /// ticks: a motion that dies out has the second far below the first.
    pub fn decay(&self, from: usize) -> (f64, f64) {
        (
            peak(&self.kinetic, from, (0.0, 0.1)),
            peak(&self.kinetic, from, (0.9, 1.0)),
        )
    }

    /// The golden hash of the run: every tick's device force and observed port energy, bit
    /// for bit (FNV-1a over their f32 words).
    pub fn hash(&self) -> u64 {
        crate::golden::fnv1a(
            self.force
                .iter()
                .zip(&self.observed)
                .flat_map(|(f, e)| [f.x, f.y, f.z, *e])
                .map(f32::to_bits),
        )
    }
}

/// Fine steps of the device a tick: 100 kHz at 1 ms.
pub const SUBSTEPS: usize = 100;

impl Rig {
    /// A rig on `lobe` with its probe settings and the port's defaults.
    pub fn new(lobe: &Lobe, device: Device, hand: Hand, delay: usize) -> Rig {
        Rig {
            device,
            hand,
            delay,
            port: PortSettings::DEFAULT,
            settings: lobe.settings,
            told: 1.0,
            rate: 1,
        }
    }

    /// The set-up that buzzes without the controller: a light device (0.05 kg,
    /// 0.001 N s/m) pressed 4 mm into the lobe by a loose hand that lets go at 1 s; it rests
    /// on the tissue under its residual weight ([`WEIGHT`]), and the port's force reaches the
    /// motors 2 ticks late. The rig, and its run of [`LET_GO_TICKS`] ticks.
    pub fn let_go(lobe: &Lobe, controller: Controller) -> (Rig, Trace) {
        let device = Device {
            weight: WEIGHT,
            ..Device::LIGHT
        };
        let mut rig = Rig::new(lobe, device, Hand::LOOSE, 2);
        rig.port = PortSettings {
            controller,
            ..PortSettings::DEFAULT
        };
        let trace = rig.run(lobe, Script::Release { at: LET_GO_AT }, LET_GO_TICKS);
        (rig, trace)
    }

    /// The port's settings as the rig tells them: its delay, the device's resolution and the
    /// mass told.
    fn port_settings(&self) -> PortSettings {
        PortSettings {
            delay: self.delay as u8,
            resolution: self.device.resolution as f32,
            mass: (self.told * self.device.mass) as f32,
            ..self.port
        }
    }

    /// Runs `script` for `ticks` ticks from the settled lobe, the device at rest at the
    /// script's start, through the probe (one rate: position Verlet at the lobe's step).
    pub fn run(&self, lobe: &Lobe, script: Script, ticks: usize) -> Trace {
        let rate = self.rate.max(1);
        let mut probe: Box<Probe<24>> = Box::default();
        let mut scratch = lobe.at_rest();
        let settings = ProbeSettings {
            device_dt: self.settings.dt / rate as f32,
            ..self.settings
        };
        probe
            .configure(settings, &lobe.mesh, &mut scratch)
            .expect("settings");
        probe.set_port(self.port_settings()).expect("port");
        let mut one = OneRate {
            lobe,
            state: lobe.settled.clone(),
            boundary: lobe.boundary(),
            probe,
            rate,
            ticks: 0,
        };
        self.run_on(lobe, script, ticks, &mut one)
    }

    /// [`run`](Self::run) through the two-rate loop ([`TwoRate`]): the mesh implicit at the
    /// lobe's step with the rig's coupling and limits in its solve, the device's loop at
    /// `rate` ticks a step with the rig's port.
    pub fn run_two_rate(&self, lobe: &Lobe, script: Script, ticks: usize) -> Trace {
        let mut lobe = lobe.clone();
        lobe.settings = ProbeSettings {
            device_dt: lobe.dt,
            dt: lobe.settings.dt,
            ..self.settings
        };
        let mut two: TwoRate = TwoRate::new(&lobe, crate::tissue::SETTINGS, self.rate.max(1))
            .with_port(self.port_settings());
        self.run_on(&lobe, script, ticks, &mut two)
    }

    /// Runs `script` for `ticks` ticks with the device coupled to `environment`.
    fn run_on(
        &self,
        lobe: &Lobe,
        script: Script,
        ticks: usize,
        environment: &mut impl Environment,
    ) -> Trace {
        let rate = self.rate.max(1);
        let dt = lobe.dt as f64 / rate as f64;
        let h = dt / SUBSTEPS as f64;
        let (top, _) = lobe
            .height(lobe.settled.positions(), (0.0, 0.0))
            .expect("the lobe's top");
        let touch = [0.0, 0.0, top + RADIUS as f64];
        let wander = Wander::new(script, self.device.axes);
        let set = |t: f64| add(touch, wander.at(t));
        let mut x = set(0.0);
        let mut v = [0.0f64; 3];
        let mut held = vec![[0.0f64; 3]; self.delay + 1];
        let mut work = 0.0f64;
        let mut out = Trace {
            hold: wander.stop.map(|t| (t / dt).ceil() as usize),
            touch: touch[2],
            ..Trace::default()
        };
        let m = self.device.mass;
        for k in 0..ticks {
            let t0 = k as f64 * dt;
            let q = self.device.resolution;
            let read = if q > 0.0 {
                x.map(|c| (c / q).round() * q)
            } else {
                x
            };
            let tool = Tool::new(
                Vec3::new(read[0] as f32, read[1] as f32, read[2] as f32),
                RADIUS,
            );
            let f = environment.tick(tool);
            let port = environment.port();
            held.rotate_right(1);
            held[0] = [f.x as f64, f.y as f64, f.z as f64];
            let applied = held[self.delay];
            let before = x;
            let hand = match script {
                Script::Release { at } if t0 >= at => Hand::NONE,
                _ => self.hand,
            };
            for j in 0..SUBSTEPS {
                let t = t0 + (j as f64 + 0.5) * h;
                let (s, sv) = (set(t), derivative(&set, t));
                for a in 0..3 {
                    if self.device.axes == Axes::One && a < 2 {
                        continue;
                    }
                    let force =
                        applied[a] + hand.stiffness * (s[a] - x[a]) + hand.damping * (sv[a] - v[a])
                            - self.device.friction * v[a]
                            - if a == 2 { self.device.weight } else { 0.0 };
                    v[a] += force / m * h;
                    x[a] += v[a] * h;
                }
            }
            let moved = sub(x, before);
            let axes = if self.device.axes == Axes::One {
                2..3
            } else {
                0..3
            };
            work -= axes.map(|a| applied[a] * moved[a]).sum::<f64>();
            out.energy.push(work);
            out.observed.push(port.energy());
            out.force.push(f);
            out.coupling.push(f - port.brake());
            out.kinetic
                .push(0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
            out.position.push(x);
            out.damping.push(port.damping());
        }
        out
    }
}

/// The largest of `values` over the fraction `range` of the run after `from` ticks.
fn peak(values: &[f64], from: usize, range: (f64, f64)) -> f64 {
    let n = values.len() - from;
    let (a, b) = (
        from + (range.0 * n as f64) as usize,
        from + (range.1 * n as f64) as usize,
    );
    values[a..b].iter().cloned().fold(0.0, f64::max)
}

/// The lowest port energy (J) of `trace`: as observed by the port, and as measured on the
/// device's true motion.
pub fn lowest(trace: &Trace) -> (f64, f64) {
    let observed = trace.observed.iter().map(|&e| e as f64);
    (
        observed.fold(f64::INFINITY, f64::min),
        trace.energy.iter().cloned().fold(f64::INFINITY, f64::min),
    )
}

/// What the device is coupled to: the encoder's reading in, the device's force out, a tick.
trait Environment {
    /// One device tick with the tool at `tool`: the force (N).
    fn tick(&mut self, tool: Tool) -> Vec3;
    /// The port the force left through.
    fn port(&self) -> &Port;
}

/// The one-rate loop: the probe's `surface_tick` and a position Verlet step every `rate`
/// device ticks, its `fast_tick` between.
struct OneRate<'a> {
    lobe: &'a Lobe,
    state: Box<State<{ crate::surface::N }>>,
    boundary: Boundary<'a>,
    probe: Box<Probe<24>>,
    rate: usize,
    ticks: usize,
}

impl Environment for OneRate<'_> {
    fn tick(&mut self, tool: Tool) -> Vec3 {
        let lobe = self.lobe;
        let k = self.ticks;
        self.ticks += 1;
        if k.is_multiple_of(self.rate) {
            let f = self
                .probe
                .surface_tick(&lobe.mesh, &self.boundary, &self.state, tool)
                .expect("tick");
            PositionVerlet
                .step(
                    &lobe.mesh,
                    &(&lobe.loads, &*self.probe),
                    &mut self.state,
                    lobe.dt,
                )
                .expect("step");
            f
        } else {
            self.probe
                .fast_tick(&lobe.mesh, &self.state, tool)
                .expect("tick")
        }
    }

    fn port(&self) -> &Port {
        self.probe.port()
    }
}

impl Environment for TwoRate<'_> {
    fn tick(&mut self, tool: Tool) -> Vec3 {
        TwoRate::tick(self, tool).expect("tick")
    }

    fn port(&self) -> &Port {
        self.haptic.port()
    }
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The set point's velocity (m/s) at `t` (s), by a central difference of 1 us.
fn derivative(set: &impl Fn(f64) -> [f64; 3], t: f64) -> [f64; 3] {
    let e = 1.0e-6;
    let (a, b) = (set(t + e), set(t - e));
    [0, 1, 2].map(|i| (a[i] - b[i]) / (2.0 * e))
}

/// The script as an offset (m) from the touching point, a function of time.
struct Wander {
    script: Script,
    /// For `Random`: (frequency Hz, phase, amplitude m), five an axis.
    sines: Vec<[(f64, f64, f64); 5]>,
    /// For `Random`: when the hand stops (s).
    stop: Option<f64>,
}

impl Wander {
    /// The script for a device that moves along `axes`: a random hold stops where the wander
    /// is fastest along them (a 1-DOF device stopped where only x and y move would start its
    /// hold still, with nothing to die out).
    fn new(script: Script, axes: Axes) -> Wander {
        let mut sines = Vec::new();
        if let Script::Random { seed, .. } = script {
            let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
            let mut next = move || {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s >> 11) as f64 / (1u64 << 53) as f64
            };
            for _ in 0..3 {
                sines.push([(); 5].map(|_| {
                    (
                        0.2 + 4.8 * next(),
                        std::f64::consts::TAU * next(),
                        1.5e-3 * next(),
                    )
                }));
            }
        }
        let mut w = Wander {
            script,
            sines,
            stop: None,
        };
        if let Script::Random { hold, .. } = script {
            // Where the wander is fastest along the device's axes in the second before
            // `hold`, by the millisecond.
            let speed = |t: f64| {
                let v = derivative(&|t| w.wander(t), t);
                match axes {
                    Axes::One => v[2] * v[2],
                    Axes::Three => v[0] * v[0] + v[1] * v[1] + v[2] * v[2],
                }
            };
            let stop = (0..1000)
                .map(|i| hold - 1.0 + i as f64 * 1e-3)
                .max_by(|a, b| speed(*a).total_cmp(&speed(*b)))
                .unwrap_or(hold);
            w.stop = Some(stop);
        }
        w
    }

    /// The random wander (m) at `t` (s), never stopping.
    fn wander(&self, t: f64) -> [f64; 3] {
        let mut o = [0.0, 0.0, 2e-3 - (0.02 * t).min(5e-3)];
        let settle = (t / 0.5).min(1.0);
        for (a, axis) in self.sines.iter().enumerate() {
            for (f, phi, amp) in axis {
                o[a] += settle * amp * (std::f64::consts::TAU * f * t + phi).sin();
            }
        }
        o
    }

    fn at(&self, t: f64) -> [f64; 3] {
        let ramp = |depth: f64| 2e-3 - (0.02 * t).min(2e-3 + depth);
        match self.script {
            Script::Hold { depth } => [0.0, 0.0, ramp(depth)],
            Script::Press { speed, depth } => [0.0, 0.0, 2e-3 - (speed * t).min(2e-3 + depth)],
            Script::Release { .. } => [0.0, 0.0, ramp(4e-3)],
            Script::Tap => {
                let phase = (t % 0.3) / 0.1;
                let bump = if phase < 1.0 {
                    0.5 - 0.5 * (std::f64::consts::TAU * phase).cos()
                } else {
                    0.0
                };
                [0.0, 0.0, 2e-3 - 6e-3 * bump]
            }
            Script::Stroke => [
                8e-3 * (std::f64::consts::TAU * 0.5 * (t - 0.25).max(0.0)).sin(),
                0.0,
                ramp(3e-3),
            ],
            Script::Random { .. } => self.wander(self.stop.map_or(t, |stop| t.min(stop))),
        }
    }
}
