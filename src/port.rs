//! The device port: the force the probe hands the device, watched and kept passive.
//!
//! A sampled coupling can give the device more energy than the device gave it. The force is
//! held for a tick (zero-order hold) and may reach the motors a tick or two late, so it lags
//! the motion, and a lagging spring pushes harder on the way out than on the way in: the
//! haptic buzz. Colgate & Brown (1994) bound it for a virtual wall of stiffness `K` (N/m) and
//! damping `B` (N s/m) sampled every `T` (s): the device's own damping `b` must exceed
//! `K T / 2 + |B|`, and `K (T / 2 + d T) + |B|` with a delay of `d` ticks (Gil, Avello,
//! Rubio & Florez 2004). [`Colgate`] is that condition for a probe's settings.
//!
//! A device rarely has that much damping, and the hand holding it changes with every grip, so
//! the port does not rely on it. Each tick, the passivity observer (Hannaford & Ryu 2002) adds
//! the work the device did on the virtual environment, `-F . dx` for the force `F` that acted
//! while the device moved by `dx`: exact for a held force, up to the encoder's resolution
//! ([`PortSettings::floor`]). The controller then adds a damper `-a v` to the new force:
//! - a steady one in contact, 1.5 times the damping the sampled, late coupling lacks to be
//!   stable (`K T (1/2 + d) - B - b`, Gil et al.) and 0.3 N s/m more, so that a device let
//!   go of comes to rest;
//! - more when the observer predicts the work of the coupling's forces still to act (those in
//!   flight and the new one) would take the energy below zero: just enough to bring it back.
//!
//! Its damping is at most twice `K T (1/2 + d)` above the steady one, bounded by the coupling
//! and not by the device, so that a port told no mass, or a wrong one, cannot ring the device
//! with its own damper; with a mass it also stays below half the damping that rings that mass
//! `d` ticks late. Its force is at most the coupling's: the device feels at most twice the
//! coupling, and at contact, where the coupling is small, the brake is too.
//!
//! The damper acts along the coupling's force, where its spring is, and only in contact. It
//! is between the device and the ground, not the mesh: the mesh feels the coupling
//! alone, and the device force is the coupling's plus [`Port::brake`], within the force limit
//! and the slew of the last output, as the coupling's is. Fixed work: a loop over the
//! [`MAX_DELAY`] forces in flight, two square roots and two divisions a tick; up to four
//! divisions more and the limits when the damper acts.

use crate::error::{non_negative, Error, Param};
use crate::force_limit::{clamp, l1, limit};
use crate::math::Vec3;

/// The longest delay (ticks) the observer follows.
pub const MAX_DELAY: usize = 2;

/// Whether the passivity controller acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Controller {
    /// It adds the damper when the observer finds the environment giving out energy (the
    /// default).
    #[default]
    On,
    /// The observer only watches: the device gets the coupling's force as it is.
    Off,
}

/// The device port's configuration, set by [`Probe::set_port`](crate::Probe::set_port). Its
/// default is zero bits, so a probe in a `static` stays in `.bss`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PortSettings {
    /// The passivity controller, on by default.
    pub controller: Controller,
    /// Ticks (0 to [`MAX_DELAY`]) from a force leaving the probe to its reaching the
    /// motors, beyond the tick it is held for.
    pub delay: u8,
    /// The device's own viscous damping (N s/m), >= 0: only for the [`Colgate`] report;
    /// 0 when unknown.
    pub device_damping: f32,
    /// The encoder's resolution at the tip (m), >= 0: the motion the observer cannot see,
    /// whose work it keeps in reserve.
    pub resolution: f32,
    /// The device's effective mass at the tip (kg), >= 0; 0 when unknown. A damper that acts
    /// `delay` ticks late on a mass `m` rings when its damping passes about
    /// `2 m sin(pi / (4 delay + 2)) / T`: with a mass, the controller's damping stays below
    /// half that; without, the coupling bounds it (the module doc).
    pub mass: f32,
}

impl PortSettings {
    /// Controller on, no delay, device damping unknown.
    pub const DEFAULT: PortSettings = PortSettings {
        controller: Controller::On,
        delay: 0,
        device_damping: 0.0,
        resolution: 0.0,
        mass: 0.0,
    };

    /// Refuses a delay over [`MAX_DELAY`] (`OutOfRange(Param::Delay)`), and a device
    /// damping or a resolution that is negative or not finite.
    pub fn check(&self) -> Result<(), Error> {
        if self.delay as usize > MAX_DELAY {
            return Err(Error::OutOfRange(Param::Delay));
        }
        non_negative(self.device_damping, Param::Damping)?;
        non_negative(self.resolution, Param::Position)?;
        non_negative(self.mass, Param::Mass)
    }

    /// The lowest port energy (J) a passive loop may show on a device whose forces stay
    /// within `force` (N): the observer sees the motion to within the encoder's resolution
    /// on each axis, and the work of a force over that motion is out of its sight.
    pub fn floor(&self, force: f32) -> f32 {
        -FLOOR_ENERGY - FLOOR_COUNTS * self.resolution * force
    }
}

/// The energy (J) below zero the floor allows whatever the resolution: rounding.
pub const FLOOR_ENERGY: f32 = 1.0e-6;

/// The encoder counts of motion, at the largest force, whose work the observer cannot see.
pub const FLOOR_COUNTS: f32 = 4.0;

/// Colgate & Brown's passivity condition for a virtual coupling, `b > K (T / 2 + d T) + |B|`,
/// and the stability margin of a device let go of on it, `b + B - K (T / 2 + d T)` (Gil,
/// Avello, Rubio & Florez 2004): the coupling's own damper `B` breaks passivity but steadies the
/// device.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Colgate {
    /// The device damping (N s/m) the coupling needs to be passive without the controller.
    pub required: f32,
    /// The device's own damping (N s/m), from [`PortSettings::device_damping`].
    pub device: f32,
    /// The damping (N s/m) by which the device and the coupling's damper exceed what the
    /// sampled, late spring gives out: above 0 a device let go of on the coupling comes to
    /// rest without the controller, below 0 it buzzes unless the controller steadies it.
    /// At the stiffness the device feels (the coupling in series with the tissue) the edge
    /// is within 15% of the spring's share over delays of 0 to 2 ticks, masses of 0.03 to
    /// 0.3 kg and 1 and 4 kHz (`cargo test -p springmesh-host-tests --test safety`); at the
    /// coupling's own stiffness, which is stiffer, the margin errs on the safe side.
    pub margin: f32,
}

impl Colgate {
    /// The condition for one coupling of `stiffness` (N/m) and `damping` (N s/m), sampled
    /// every `tick` (s) with `delay` ticks, on a device of `device_damping` (N s/m).
    ///
    /// ```
    /// use springmesh::port::Colgate;
    /// // 200 N/m at 1 kHz with a tick of delay needs 0.3 N s/m; a device with 0.01 has less.
    /// let c = Colgate::of(200.0, 0.0, 1.0e-3, 1, 0.01);
    /// assert!((c.required - 0.3).abs() < 1e-6 && !c.holds());
    /// // Nor is it stable let go of: 0.29 N s/m short.
    /// assert!((c.margin + 0.29).abs() < 1e-6 && !c.stable());
    /// // A coupling damper of 0.4 N s/m steadies it, though it is not passive.
    /// let damped = Colgate::of(200.0, 0.4, 1.0e-3, 1, 0.01);
    /// assert!(damped.stable() && !damped.holds());
    /// ```
    pub fn of(stiffness: f32, damping: f32, tick: f32, delay: u8, device_damping: f32) -> Colgate {
        let spring = stiffness * tick * (0.5 + delay as f32);
        Colgate {
            required: spring + damping.abs(),
            device: device_damping,
            margin: device_damping + damping - spring,
        }
    }

    /// True when the device's damping alone keeps the coupling passive.
    pub fn holds(&self) -> bool {
        self.device > self.required
    }

    /// True when a device let go of on the coupling comes to rest without the controller.
    pub fn stable(&self) -> bool {
        self.margin > 0.0
    }
}

/// The observer and controller's state: the energy so far and the forces still held.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Port {
    settings: PortSettings,
    /// Work (J) the device has done on the virtual environment so far.
    energy: f32,
    /// The forces (N) sent, newest first: `sent[d]` acted over the last tick.
    sent: [Vec3; MAX_DELAY + 1],
    /// The device's position (m) at the last tick, `None` after a reset.
    position: Option<Vec3>,
    /// The device's motion (m) over each of the ticks before the last, newest first.
    motion: [Vec3; MAX_DELAY],
    /// The damper's part (N) of each force in `sent`.
    braked: [Vec3; MAX_DELAY + 1],
    /// The damper's force (N) in the last output, and its damping (N s/m).
    brake: Vec3,
    damping: f32,
}

impl Default for Port {
    fn default() -> Self {
        Self::new(PortSettings::DEFAULT)
    }
}

impl Port {
    /// A port with no energy and nothing held.
    pub const fn new(settings: PortSettings) -> Port {
        Port {
            settings,
            energy: 0.0,
            sent: [Vec3::ZERO; MAX_DELAY + 1],
            position: None,
            motion: [Vec3::ZERO; MAX_DELAY],
            braked: [Vec3::ZERO; MAX_DELAY + 1],
            brake: Vec3::ZERO,
            damping: 0.0,
        }
    }

    /// The settings.
    pub fn settings(&self) -> PortSettings {
        self.settings
    }

    /// The energy (J) the device has put into the virtual environment so far, as observed:
    /// never below zero for long while the controller is on.
    pub fn energy(&self) -> f32 {
        self.energy
    }

    /// The damper's force (N) in the last output: the device force less the coupling's.
    pub fn brake(&self) -> Vec3 {
        self.brake
    }

    /// The force (N) sent to the device at the last tick.
    pub fn force(&self) -> Vec3 {
        self.sent[0]
    }

    /// The damping (N s/m) the controller added in the last output, 0 when it did not act.
    pub fn damping(&self) -> f32 {
        self.damping
    }

    /// One tick: observes the work of the last tick, with the device now at `position` (m)
    /// after `tick` (s), and returns the force (N) for the device, `coupling` plus the
    /// controller's damper, within `max_force` (N) in magnitude and `max_slew` (N) of the
    /// last output. `law` is the coupling the device feels: its stiffness (N/m) and damping
    /// (N s/m), 0 out of contact.
    ///
    /// Out of line, once a tick, so that the firmware's report can count its instructions.
    #[inline(never)]
    pub(crate) fn output(
        &mut self,
        coupling: Vec3,
        position: Vec3,
        tick: f32,
        law: Law,
        (max_force, max_slew): (f32, f32),
    ) -> Vec3 {
        let dx = match self.position {
            Some(q) => position - q,
            None => Vec3::ZERO,
        };
        let dx = if dx.is_finite() { dx } else { Vec3::ZERO };
        // `check` keeps the delay within MAX_DELAY; the `min` says so to the compiler.
        let d = (self.settings.delay as usize).min(MAX_DELAY);
        self.energy -= self.sent[d].dot(dx);
        // Only the coupling's own forces in flight: the damper's are the controller's, and
        // a prediction that counted them would feed each brake into the next.
        let (mut in_flight, mut spread) = (coupling, 0.0);
        for (j, (f, b)) in self.sent[..MAX_DELAY].iter().zip(&self.braked).enumerate() {
            if j < d {
                in_flight += *f - *b;
                spread += l1(*f - *b);
            }
        }
        let drift = self.motion.iter().fold(dx, |a, m| a + *m);
        for j in (1..MAX_DELAY).rev() {
            self.motion[j] = self.motion[j - 1];
        }
        self.motion[0] = dx;
        let moved = dx.length();
        // The prediction takes the motion to come to be this tick's. Kept in reserve: what
        // the forces in flight would do over one more tick at this speed, in any direction,
        // and what every force still to act would do over the encoder's resolution, the
        // motion the observer cannot see.
        let unseen = (spread + l1(coupling)) * self.settings.resolution * (d as f32 + 1.0);
        let reserve = spread * moved + unseen;
        let predicted = self.energy - in_flight.dot(dx) - reserve;
        let lag = tick * (0.5 + d as f32);
        // The damper acts along the force the device felt last, the coupling's direction,
        // where its spring is: a tool drawn along the surface is not dragged, and on the tick
        // of first contact, which also searches the surface, it does not act.
        let last = self.sent[0];
        let felt = last.length();
        let axis = if felt > 0.0 {
            last * (1.0 / felt)
        } else {
            Vec3::ZERO
        };
        let along = axis.dot(dx);
        let speed = along.abs();
        let pull = coupling.length();
        let mut gain = 0.0;
        if self.settings.controller == Controller::On && speed > MIN_MOTION && drift.dot(dx) > 0.0 {
            // The damping the sampled, late coupling lacks to be stable on the device
            // (Gil et al.: `b + B > K T (1/2 + d)`), with room to spare, and a little more:
            // a device let go of comes to rest.
            let lacking = law.stiffness * lag - law.damping - self.settings.device_damping;
            let steady = STABILISE * lacking.max(0.0) + REST;
            gain = steady;
            if predicted < 0.0
                && (far(drift) > NOISE * self.settings.resolution || self.energy < 0.0)
            {
                // `-brake . dx = -predicted`: the damper takes the prediction back to zero.
                let passive = -predicted * tick / (speed * speed);
                if passive > gain {
                    gain = passive;
                }
            }
            // Bounded by what the coupling can give out, not by the device: a damper
            // stiffer than that, a tick or two late, rings a device of unknown mass.
            gain = least(gain, steady + GAIN * law.stiffness * lag);
            if self.settings.mass > 0.0 {
                gain = least(gain, self.settings.mass * RING[d] / tick);
            }
        }
        // Never more than the coupling's own force: the device feels at most twice it.
        let strength = least(gain * speed / tick, pull);
        let (brake, damping) = if strength > 0.0 {
            let sign = if along > 0.0 { -1.0 } else { 1.0 };
            (axis * (sign * strength), strength * tick / speed)
        } else {
            (Vec3::ZERO, 0.0)
        };
        let out = if brake == Vec3::ZERO && self.brake == Vec3::ZERO {
            coupling
        } else {
            // Within the slew of the last output, as the coupling is of its own.
            limit(last + clamp(coupling + brake - last, max_slew), max_force)
        };
        self.brake = out - coupling;
        self.damping = damping;
        for j in (1..=MAX_DELAY).rev() {
            self.sent[j] = self.sent[j - 1];
            self.braked[j] = self.braked[j - 1];
        }
        self.sent[0] = out;
        self.braked[0] = self.brake;
        self.position = Some(position);
        out
    }

    /// After a bad tick: the device got zero, and the next tick's motion is not measured.
    pub(crate) fn interrupt(&mut self) {
        for j in (1..=MAX_DELAY).rev() {
            self.sent[j] = self.sent[j - 1];
            self.braked[j] = self.braked[j - 1];
        }
        self.sent[0] = Vec3::ZERO;
        self.braked[0] = Vec3::ZERO;
        self.position = None;
        self.motion = [Vec3::ZERO; MAX_DELAY];
        self.brake = Vec3::ZERO;
        self.damping = 0.0;
    }
}

/// The largest of a motion's axes (m), each of which an encoder counts on its own.
fn far(v: Vec3) -> f32 {
    let (x, y, z) = (v.x.abs(), v.y.abs(), v.z.abs());
    let xy = if y > x { y } else { x };
    if z > xy {
        z
    } else {
        xy
    }
}

/// `a.min(b)` for an `a` that may be NaN and a `b` that is not, in two instructions where
/// `f32::min` is a call on the M4F.
fn least(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// Half of `2 sin(pi / (4 d + 2))` for a delay of `d` ticks: the damping, in `m / T`, a
/// damper `d` ticks late stays below (`v' = v - (a T / m) v` delayed rings past the full
/// value).
const RING: [f32; MAX_DELAY + 1] = [1.0, 0.5, 0.309];

/// The coupling the device feels, for the controller.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct Law {
    /// Stiffness (N/m).
    pub stiffness: f32,
    /// Damping (N s/m).
    pub damping: f32,
}

/// The controller's stabilising damper, in the damping the coupling lacks (1).
const STABILISE: f32 = 1.5;

/// The damping (N s/m) the controller adds in contact beyond what steadies the coupling,
/// so that a device let go of comes to rest: a drag of 6 mN at 20 mm/s, and a sixtieth of
/// the damping that rings a 30 g device two ticks late at 1 kHz.
const REST: f32 = 0.3;

/// The controller's largest damping, in `K T (1/2 + d)` (1): twice the damping the coupling
/// gives out at most.
const GAIN: f32 = 2.0;

/// The least motion (m) a tick over which the controller damps.
const MIN_MOTION: f32 = 1.0e-9;

/// Motion over the last [`MAX_DELAY`]` + 1` ticks of at most a count of the encoder on every
/// axis is taken as noise, in counts: a device at rest reads a count now and then, and a
/// damper on that speed, a tick or two late, pushes it rather than brakes it. A device that
/// keeps moving a count a tick is not at rest, and is damped; so is slower motion, one way,
/// once the observed energy is below zero (a slow unloading gave out 1.4e-6 J a count at a
/// time in the `passivity` tests).
const NOISE: f32 = 1.5;
