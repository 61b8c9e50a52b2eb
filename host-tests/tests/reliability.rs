//! Reliability: no partial changes by refused calls, no bad numbers handed on, no drift from a
//! kinematic drive, no dependence on where the mesh sits.

use springmesh::mesh::{MeshBuffer, Split, SpringParams, SquareMesh, TetBox};
use springmesh::{Error, Material, Model, Param, StormerVerlet, Vec3};
use springmesh_host_tests::{oscillator, pinned_block, snapshot};

/// A pinned node moved by hand before every step (a haptic handle's attachment) leaves the
/// free nodes' Stormer history alone: an undamped oscillator at `w h = 0.1` keeps its energy.
#[test]
fn reliability_stormer_driven_oscillator_keeps_its_energy() {
    let (m, k) = (1.0f32, 100.0f32);
    let mut osc = oscillator(m, k, 0.0, 0.1, 0.01);
    let h = 0.1 / (k / m).sqrt();
    let mut sv = StormerVerlet::<2>::new();
    let anchor = osc.positions()[0];
    osc.step(&mut sv, h).unwrap();
    let e0 = osc.energy();
    let (mut lo, mut hi) = (e0, e0);
    for _ in 0..10_000 {
        osc.set_position(0, anchor).unwrap();
        osc.step(&mut sv, h).unwrap();
        lo = lo.min(osc.energy());
        hi = hi.max(osc.energy());
    }
    println!(
        "driven oscillator: energy {:.4} to {:.4} of its start",
        lo / e0,
        hi / e0
    );
    assert!(hi <= 1.1 * e0 && lo >= 0.9 * e0, "{lo} to {hi}, start {e0}");
}

/// The same for a 4 x 4 x 4 liver lattice whose pinned face is driven every step at 1 ms
/// (its safe step is 1.389 ms): bounded, never 10% above its start (it is damped).
#[test]
fn reliability_stormer_driven_lattice_stays_bounded() {
    let (mut m, _) = pinned_block(&Material::LIVER, 0.005);
    let n = m.node_count() as u16;
    for i in 0..n {
        let s = i as f32;
        let v = Vec3::new((s * 1.3).sin(), (s * 0.7).cos(), (s * 2.9).sin()) * 1e-2;
        m.set_velocity(i, v).unwrap();
    }
    let pinned: Vec<(u16, Vec3)> = (0..n)
        .filter(|&i| m.is_pinned(i))
        .map(|i| (i, m.rest_positions()[i as usize]))
        .collect();
    let mut sv: Box<StormerVerlet<125>> = Box::default();
    // From the end of the first step: its Taylor start is where the history begins.
    m.step(&mut *sv, 1.0e-3).unwrap();
    let e0 = m.energy();
    let mut hi = e0;
    for step in 0..10_000 {
        for &(i, p) in &pinned {
            m.set_position(i, p).unwrap();
        }
        m.step(&mut *sv, 1.0e-3)
            .unwrap_or_else(|e| panic!("step {step}: {e}"));
        hi = hi.max(m.energy());
    }
    println!("driven lattice: largest energy {:.4} of its start", hi / e0);
    assert!(hi <= 1.1 * e0, "{hi} against {e0}");
}

const P: SpringParams = SpringParams {
    stiffness: 10.0,
    damping: 0.01,
};

/// A model with something in it already, for "left as it was" checks.
fn started() -> Box<Model<200, 800, 64>> {
    let mut m: Box<Model<200, 800, 64>> = Box::default();
    SquareMesh::uniform(3, 3, 0.01, 0.01, P)
        .build(&mut *m.edit())
        .unwrap();
    m.add_repulsive_spring(0, 8, 0.0).unwrap();
    m.set_force(4, Vec3::new(0.0, -0.1, 0.0)).unwrap();
    m
}

/// Builders that fail part-way undo what they wrote: the model is bit for bit as it was.
#[test]
fn reliability_failed_builds_leave_the_model_as_it_was() {
    let cases: Vec<(&str, SquareMesh, Error)> = vec![
        (
            "a node mass that overflows",
            SquareMesh::uniform(4, 4, 0.01, f32::MAX, P),
            Error::NonFinite(Param::Mass),
        ),
        (
            "an origin so far out that neighbours coincide",
            SquareMesh {
                origin: Vec3::new(1e15, 0.0, 0.0),
                ..SquareMesh::uniform(4, 4, 0.01, 0.01, P)
            },
            Error::DegenerateSpring,
        ),
        (
            "a total mass too small for its nodes' inverses",
            SquareMesh::uniform(4, 4, 0.01, f32::MIN_POSITIVE, P),
            Error::NonPositive(Param::Mass),
        ),
    ];
    for (what, mesh, want) in cases {
        let mut m = started();
        let before = snapshot(&*m);
        let got = mesh.build(&mut *m.edit());
        assert!(got.is_err(), "{what}: built");
        assert!(
            matches!(got, Err(e) if e == want || matches!(e, Error::OutOfRange(Param::Mass))),
            "{what}: {got:?}, want {want:?}"
        );
        assert_eq!(snapshot(&*m), before, "{what}: the model changed");
    }
    // Tetrahedral builds: the material is refused up front where it is out of its range.
    let cube = TetBox::new([2, 2, 2], 0.01, Split::Six);
    for (what, material, want) in [
        (
            "a subnormal Young's modulus",
            Material::LIVER.with_youngs_modulus(1e-44),
            Error::OutOfRange(Param::YoungsModulus),
        ),
        (
            "a damping time of 1e38 s",
            Material::LIVER.with_damping(springmesh::Damping::StiffnessProportional { time: 1e38 }),
            Error::OutOfRange(Param::Damping),
        ),
    ] {
        assert_eq!(material.validate(), Err(want), "{what}");
        let mut m = started();
        let before = snapshot(&*m);
        assert_eq!(cube.build(&material, &mut *m.edit()), Err(want), "{what}");
        assert_eq!(snapshot(&*m), before, "{what}: the model changed");
    }
}

/// A mass whose inverse is not a normal float is refused with its own error.
#[test]
fn reliability_masses_with_no_usable_inverse_are_refused() {
    let mut b: MeshBuffer<4, 0> = MeshBuffer::new();
    for m in [1e-45, 1e-39, f32::MIN_POSITIVE / 2.0, f32::MAX] {
        assert_eq!(
            b.add_node(Vec3::ZERO, m),
            Err(Error::OutOfRange(Param::Mass)),
            "mass {m:e}"
        );
    }
    b.add_node(Vec3::ZERO, 1.0).unwrap();
    assert_eq!(b.set_mass(0, 1e-40), Err(Error::OutOfRange(Param::Mass)));
    assert_eq!(b.mesh().masses(), &[1.0]);
}

/// Index helpers never wrap: out of the mesh or past `u16`, they say `None`.
#[test]
fn reliability_index_helpers_do_not_wrap() {
    assert_eq!(SquareMesh::uniform(1000, 1000, 0.01, 1.0, P).middle(), None);
    assert_eq!(
        SquareMesh::uniform(0, 3, 0.01, 1.0, P).node_mass(0, 0),
        None
    );
    assert_eq!(
        SquareMesh::uniform(4, 4, 0.01, 1.0, P).node_mass(4, 0),
        None
    );
    assert_eq!(SquareMesh::uniform(4, 4, 0.01, 1.0, P).node(3, 3), Some(15));
    let big = TetBox::new([300, 300, 1], 0.01, Split::Six);
    assert_eq!(big.node_at(300, 300, 1), None);
    assert_eq!(big.node_at(301, 0, 0), None);
    assert_eq!(
        TetBox::new([2, 2, 2], 0.01, Split::Six).node_at(2, 2, 2),
        Some(26)
    );
}

/// A tetrahedral mesh of 65,536 nodes (all a `u16` can number) is built, or refused for what
/// is wrong with it, never skipped: here node 4 is in no tetrahedron.
#[test]
fn reliability_a_mesh_of_65536_nodes_is_not_skipped() {
    let mut nodes = vec![[0.0f32; 3]; 65_536];
    nodes[1] = [0.01, 0.0, 0.0];
    nodes[2] = [0.0, 0.01, 0.0];
    nodes[3] = [0.0, 0.0, 0.01];
    let mesh = springmesh::mesh::TetMesh {
        nodes: &nodes,
        tetrahedra: &[[0, 1, 2, 3]],
    };
    let mut b: Box<MeshBuffer<65_536, 16>> = Box::default();
    use springmesh::mesh::TetSource;
    assert_eq!(
        mesh.build(&Material::LIVER, &mut *b),
        Err(Error::UnusedNode)
    );
    assert_eq!(b.node_count(), 0);
}

/// The docs and the behaviour agree: coincident ends are a degenerate spring; ordinary springs
/// keep their indices, repulsive ones follow in the order added.
#[test]
fn reliability_spring_errors_and_indices_are_as_documented() {
    let mut b: MeshBuffer<4, 8> = MeshBuffer::new();
    for p in [
        Vec3::ZERO,
        Vec3::ZERO,
        Vec3::new(0.01, 0.0, 0.0),
        Vec3::new(0.0, 0.01, 0.0),
    ] {
        b.add_node(p, 0.1).unwrap();
    }
    assert_eq!(b.add_spring(0, 1, 10.0, 0.0), Err(Error::DegenerateSpring));
    assert_eq!(b.add_spring(2, 2, 10.0, 0.0), Err(Error::DegenerateSpring));
    assert_eq!(
        b.add_spring_with_rest(0, 2, 0.0, 10.0, 0.0),
        Err(Error::NonPositive(Param::RestLength))
    );
    let s0 = b.add_spring(0, 2, 10.0, 0.0).unwrap();
    let r0 = b.add_repulsive_spring(2, 3, 0.0).unwrap();
    let r1 = b.add_repulsive_spring(0, 3, 0.0).unwrap();
    let s1 = b.add_spring(1, 3, 20.0, 0.0).unwrap();
    assert_eq!((s0, r0, r1, s1), (0, 1, 2, 1));
    let ends: Vec<(u16, u16)> = b.mesh().springs().iter().map(|s| (s.i(), s.j())).collect();
    // Ordinary in the order added, then repulsive in the order added, each moved up by one.
    assert_eq!(ends, [(0, 2), (1, 3), (2, 3), (0, 3)]);
    assert_eq!(b.mesh().repulsive_spring_count(), 2);
}

/// Draws from the values that break code: zeros, signs, subnormals, huge, NaN, infinities, and
/// the ordinary range.
struct Gen(u64);

impl Gen {
    fn next(&mut self) -> u64 {
        // xorshift64*: fixed seed, the same inputs every run.
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
    fn f(&mut self) -> f32 {
        const ODD: [f32; 14] = [
            0.0,
            -0.0,
            1e-45,
            1e-39,
            1e-30,
            1e-12,
            1e10,
            1e30,
            3e38,
            f32::MAX,
            f32::MIN_POSITIVE,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        let sign = if self.next() & 1 == 0 { 1.0 } else { -1.0 };
        match self.below(8) {
            0 => ODD[self.below(ODD.len() as u64) as usize],
            1 => f32::from_bits(self.next() as u32),
            _ => {
                sign * (self.below(1_000_000) as f32 * 1e-6)
                    * [1e-3, 1e-2, 1.0, 10.0][self.below(4) as usize]
            }
        }
    }
    fn pos(&mut self) -> f32 {
        if self.below(4) == 0 {
            self.f()
        } else {
            (self.below(2000) as f32 * 1e-3 + 1e-3) * [1e-3, 1e-2, 1.0][self.below(3) as usize]
        }
    }
    /// A positive value from the edges of what settings accept and beyond: the probe's
    /// limit range, the smallest and largest floats, and the ordinary range.
    fn extreme(&mut self) -> f32 {
        use springmesh::force_limit::LIMIT_RANGE;
        const EDGES: [f32; 8] = [
            LIMIT_RANGE.0,
            LIMIT_RANGE.1,
            f32::MIN_POSITIVE,
            f32::MAX,
            1e-45,
            9.9e-19,
            1.01e18,
            1e30,
        ];
        match self.below(3) {
            0 => EDGES[self.below(EDGES.len() as u64) as usize],
            _ => self.pos(),
        }
    }
    fn v(&mut self) -> Vec3 {
        Vec3::new(self.f(), self.f(), self.f())
    }
    fn node(&mut self, n: usize) -> u16 {
        if self.below(16) == 0 {
            self.next() as u16
        } else {
            self.below(n as u64 + 1) as u16
        }
    }
}

type Campaign = Model<64, 256, 96>;

/// One generated call on `m` (and `probe`); returns whether it was refused.
fn call(
    g: &mut Gen,
    m: &mut Campaign,
    probe: &mut springmesh::Probe<4>,
    surface: &mut springmesh::Probe<12>,
    integ: &mut springmesh_host_tests::golden::Suite<64, 256>,
) -> Result<(), Error> {
    let n = m.node_count();
    match g.below(29) {
        0 => m.add_node(g.v(), g.pos()).map(|_| ()),
        1 => {
            let (i, j) = (g.node(n), g.node(n));
            m.add_spring(i, j, g.pos(), g.pos()).map(|_| ())
        }
        2 => {
            let (i, j) = (g.node(n), g.node(n));
            m.add_spring_with_rest(i, j, g.pos(), g.pos(), g.pos())
                .map(|_| ())
        }
        3 => {
            let (i, j) = (g.node(n), g.node(n));
            m.add_repulsive_spring(i, j, g.pos()).map(|_| ())
        }
        4 => m.set_spring(g.below(300) as usize, g.pos(), g.f()),
        5 => m.pin(g.node(n)),
        6 => m.unpin(g.node(n)),
        7 => m.set_mass(g.node(n), g.pos()),
        8 => m.set_position(g.node(n), g.v()),
        9 => m.set_velocity(g.node(n), g.v()),
        10 => m.set_gravity(g.v()),
        11 => m.set_force(g.node(n), g.v()),
        12 => m.add_force(g.node(n), g.v()),
        13 => {
            let nodes: Vec<u16> = (0..g.below(5)).map(|_| g.node(n)).collect();
            m.set_force_all(&nodes, g.v())
        }
        14 => {
            let mesh = SquareMesh {
                origin: if g.below(4) == 0 { g.v() } else { Vec3::ZERO },
                ..SquareMesh::uniform(
                    g.below(6) as u16,
                    g.below(6) as u16,
                    g.pos(),
                    g.pos(),
                    SpringParams {
                        stiffness: g.pos(),
                        damping: g.pos(),
                    },
                )
            };
            mesh.build(&mut *m.edit())
        }
        15 => {
            let cells = [
                1 + g.below(2) as u16,
                1 + g.below(2) as u16,
                1 + g.below(2) as u16,
            ];
            let split = if g.below(2) == 0 {
                Split::Five
            } else {
                Split::Six
            };
            let b = TetBox {
                origin: if g.below(4) == 0 { g.v() } else { Vec3::ZERO },
                ..TetBox::new(cells, g.pos(), split)
            };
            let material = Material {
                youngs_modulus: g.pos() * 1e4,
                density: g.pos() * 1e3,
                damping: springmesh::Damping::StiffnessProportional {
                    time: g.pos() * 1e-3,
                },
                ..Material::LIVER
            };
            b.build(&material, &mut *m.edit())
        }
        16..=18 => {
            let k = g.below(7) as usize;
            let dt = if g.below(4) == 0 {
                g.f()
            } else {
                g.pos() * 1e-3
            };
            m.step_with(integ.get(k), &*probe, dt).map(|_| ())
        }
        19 => {
            let settings = springmesh::ProbeSettings {
                stiffness: g.extreme(),
                damping: g.extreme(),
                max_force: g.extreme(),
                max_slew: g.extreme(),
                dt: g.pos() * 1e-3,
                device_dt: g.pos() * 1e-3,
            };
            let mesh = m.mesh();
            let state = m.state().clone();
            let mut scratch = state;
            probe.configure(settings, &mesh, &mut scratch)
        }
        20 | 21 => {
            let tool = springmesh::Tool {
                position: g.v(),
                radius: g.pos(),
            };
            let out = match g.below(4) {
                0 => probe.fast_tick(&m.mesh(), m.state(), tool),
                1 | 2 => {
                    if g.below(2) == 0 {
                        probe.grasp(&m.mesh(), m.state(), tool)?;
                    } else {
                        probe.release();
                    }
                    // No force until the next tick.
                    assert!(probe.mesh_forces().all(|(_, f)| f == Vec3::ZERO));
                    return Ok(());
                }
                _ => probe.tick(&m.mesh(), m.state(), tool),
            };
            check_probe(probe, out?);
            Ok(())
        }
        22 => {
            // Baked tables made from the model's own, now and then corrupted.
            let mesh = m.mesh();
            let (mut pos, mut mass, mut inv) = (
                mesh.rest_positions().to_vec(),
                mesh.masses().to_vec(),
                mesh.inverse_masses().to_vec(),
            );
            let mut springs = mesh.springs().to_vec();
            if !pos.is_empty() && g.below(2) == 0 {
                let k = g.below(pos.len() as u64) as usize;
                match g.below(4) {
                    0 => pos[k] = g.v(),
                    1 => mass[k] = g.f(),
                    2 => inv[k] = g.f(),
                    _ => {
                        if !springs.is_empty() {
                            let s = g.below(springs.len() as u64) as usize;
                            springs[s] =
                                springmesh::Spring::new(g.node(n), g.node(n), g.f(), g.f(), g.f());
                        }
                    }
                }
            }
            let baked = springmesh::mesh::BakedMesh {
                positions: &pos,
                masses: &mass,
                inverse_masses: &inv,
                springs: &springs,
                tetrahedra: mesh.tetrahedra(),
                volume_terms: &[],
            };
            let view = baked.mesh()?;
            // A view accepted is one a step can run on.
            let mut state: Box<springmesh::State<64>> = Box::default();
            state.reset(&view)?;
            let r = springmesh::Integrator::step(
                &mut springmesh::PositionVerlet,
                &view,
                &(),
                &mut state,
                1e-5,
            );
            if r.is_ok() {
                assert!(state.positions().iter().all(|p| p.is_finite()));
            }
            Ok(())
        }
        24 => fixed_near_its_ranges(g, m),
        25 => bound_at_a_material_corner(g),
        26 => clip_at_a_magnitude(g, m, probe),
        27 => touch_a_surface(g, surface),
        _ => {
            if g.below(8) == 0 {
                m.clear();
            } else {
                m.reset();
            }
            Ok(())
        }
    }
}

/// Probe ticks that `check_probe` passed, for the campaign's summary.
static TICKS_CHECKED: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// What every accepted tick must hand on: a finite device force within the limit, finite mesh
/// forces, and the two summing to zero (to 1e-5 of the device force, or to f32's resolution of
/// subnormal forces).
fn check_probe<const G: usize>(probe: &springmesh::Probe<G>, f: Vec3) {
    TICKS_CHECKED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let limit = probe.settings().max_force;
    assert!(
        f.is_finite() && f.length() <= limit.max(0.0),
        "probe handed out {f:?} (limit {limit})"
    );
    assert!(probe.mesh_forces().all(|(_, f)| f.is_finite()));
    let (worst, scale) = imbalance(probe, f);
    // 1e-44 N: a few of f32's smallest steps, where subnormal forces round.
    assert!(
        worst <= 1e-5 * scale + 1e-44,
        "device {f:?} and mesh forces off by {worst:e} N"
    );
}

/// The fixed-point kernel on the model's mesh, pushed to its ranges: nodes moved near
/// +-64 m, near a neighbour or far from it, velocities and loads near their format limits.
/// A step is `Ok` or reports `Overflow`; never a panic (overflow checks are on in tests).
fn fixed_near_its_ranges(g: &mut Gen, m: &Campaign) -> Result<(), Error> {
    use springmesh::fixed::{FixedBuffer, FixedForce, FixedState, Method};
    let mesh = m.mesh();
    let mut fb: Box<FixedBuffer<64, 256>> = Box::default();
    let dt = [1e-4f32, 1e-3, 1e-2][g.below(3) as usize];
    fb.convert(&mesh, dt, Vec3::new(0.0, -9.81, 0.0))?;
    let fm = fb.mesh();
    let mut fs: Box<FixedState<64, 256>> = Box::default();
    fs.reset(&fm)?;
    let n = fm.node_count();
    let method = if g.below(2) == 0 {
        Method::PositionVerlet
    } else {
        Method::SemiImplicitEuler
    };
    for _ in 0..4 {
        let i = g.node(n);
        let near = |g: &mut Gen| {
            let scale = 10f32.powi(g.below(9) as i32 - 6);
            let r = mesh.rest_positions().get(i as usize).copied();
            match g.below(3) {
                0 => Vec3::new(63.99, -63.99, 63.99) * if g.below(2) == 0 { 1.0 } else { -1.0 },
                1 => {
                    let j = g.node(n) as usize;
                    mesh.rest_positions().get(j).copied().unwrap_or(Vec3::ZERO) + g.v() * 1e-6
                }
                _ => r.unwrap_or(Vec3::ZERO) + g.v() * scale,
            }
        };
        match g.below(3) {
            0 => {
                let p = near(g);
                let _ = fs.set_position(i, p);
            }
            1 => {
                let _ = fs.set_velocity(i, g.v(), &fm);
            }
            _ => {}
        }
        let edge = (1i32 << 24) - 1 - g.below(4) as i32;
        let load = [FixedForce {
            node: g.node(n),
            force: [edge, -edge, g.next() as i32 >> 8],
        }];
        match method.step(&fm, &load, &mut fs) {
            Ok(()) | Err(Error::IndexOutOfRange) => {}
            Err(Error::Overflow { node }) => {
                assert!((node as usize) < n.max(1), "overflow at node {node} of {n}");
                return Ok(());
            }
            Err(e) => panic!("fixed step refused with {e:?}"),
        }
    }
    Ok(())
}

/// A box built of a material at a corner of the documented ranges, at a spacing from 10 um
/// to 10 m: every integrator's safe step is one its step accepts, and one step there is `Ok`.
fn bound_at_a_material_corner(g: &mut Gen) -> Result<(), Error> {
    use springmesh::material::{
        DAMPING_RATIO_MAX, DAMPING_TIME_MAX, DENSITY_RANGE, POISSONS_RATIO_RANGE,
        YOUNGS_MODULUS_RANGE,
    };
    use springmesh::Damping;
    let pick = |g: &mut Gen, (lo, hi): (f32, f32)| if g.below(2) == 0 { lo } else { hi };
    let damping = match g.below(4) {
        0 => Damping::StiffnessProportional { time: 0.0 },
        1 => Damping::StiffnessProportional {
            time: DAMPING_TIME_MAX,
        },
        2 => Damping::Ratio { zeta: 0.0 },
        _ => Damping::Ratio {
            zeta: DAMPING_RATIO_MAX,
        },
    };
    let mut material = Material {
        youngs_modulus: pick(g, YOUNGS_MODULUS_RANGE),
        density: pick(g, DENSITY_RANGE),
        damping,
        ..Material::LIVER
    }
    .with_poissons_ratio(pick(g, (0.3, POISSONS_RATIO_RANGE.1)));
    if g.below(2) == 0 {
        material = material.with_volume_term();
    }
    let spacing = [1e-5f32, 1e-3, 1e-1, 10.0][g.below(4) as usize];
    let split = if g.below(2) == 0 {
        Split::Five
    } else {
        Split::Six
    };
    let b = TetBox::new([2, 1, 1], spacing, split);
    let mut m: Box<Model<12, 64, 16>> = Box::default();
    b.build(&material, &mut *m.edit())?;
    for (name, mut integ) in each::<12, 64, 16>() {
        let Some(dt) = m.safe_step(&*integ) else {
            continue;
        };
        let mesh = m.mesh();
        let mut state: Box<springmesh::State<12>> = Box::default();
        state.reset(&mesh)?;
        let r = integ.step(&mesh, &(), &mut state, dt);
        assert!(
            r.is_ok(),
            "{name}: safe step {dt:e} s of {material:?} at {spacing} m: {r:?}"
        );
    }
    Ok(())
}

/// Surface contact on a small box with tools from the odd values, probe settings from the
/// edges: every tick is refused with the probe at zero force, or balanced and within the limit.
/// The probe has room for the box's widest patch (all its 12 nodes), which a probe needs to
/// touch a surface at all.
fn touch_a_surface(g: &mut Gen, probe: &mut springmesh::Probe<12>) -> Result<(), Error> {
    use springmesh::mesh::TetSource;
    let b = TetBox::new(
        [2, 1, 1],
        [0.01, 1e-3, 1.0][g.below(3) as usize],
        Split::Six,
    );
    let mut m: Box<Model<12, 64, 16>> = Box::default();
    b.build(&Material::LIVER, &mut *m.edit())?;
    let mut surface: Box<springmesh::contact::BoundaryBuffer<32>> = Box::default();
    b.boundary(&mut *surface)?;
    let mesh = m.mesh();
    let boundary = surface.boundary(&mesh)?;
    let settings = springmesh::ProbeSettings::new(g.pos(), 0.0, g.extreme(), g.extreme(), 1e-3);
    let mut scratch = m.state().clone();
    probe.configure(settings, &mesh, &mut scratch)?;
    let mu = g.below(3) as f32 * 0.5;
    probe.set_proxy(springmesh::contact::ProxySettings {
        faceted: g.below(2) == 0,
        static_friction: mu,
        dynamic_friction: 0.5 * mu,
        ..springmesh::contact::ProxySettings::DEFAULT
    })?;
    let corner = mesh.rest_positions()[g.below(12) as usize];
    for _ in 0..4 {
        let position = if g.below(3) == 0 {
            g.v()
        } else {
            corner + Vec3::new(g.f(), g.f(), g.f()) * 1e-3
        };
        let tool = springmesh::Tool::new(position, g.pos());
        match probe.surface_tick(&mesh, &boundary, m.state(), tool) {
            Ok(f) => check_probe(probe, f),
            Err(_) => {
                assert_eq!(probe.force(), Vec3::ZERO);
                assert!(probe.mesh_forces().all(|(_, f)| f == Vec3::ZERO));
            }
        }
    }
    Ok(())
}

/// The limiter at every magnitude: a probe on the model's mesh, stiff as it may be, its tool
/// 10^-6 to 10^30 m from a node, in contact or grasping; every tick checked as in
/// `check_probe`.
fn clip_at_a_magnitude(
    g: &mut Gen,
    m: &mut Campaign,
    probe: &mut springmesh::Probe<4>,
) -> Result<(), Error> {
    let n = m.node_count();
    if n == 0 {
        return Ok(());
    }
    let dt = 1e-3;
    let k = m.max_coupling_stiffness(dt, 0.0);
    let settings = springmesh::ProbeSettings::new(
        if k.is_finite() && k > 0.0 {
            k * 0.5
        } else {
            1.0
        },
        0.0,
        g.extreme(),
        g.extreme(),
        dt,
    );
    let mesh = m.mesh();
    let mut scratch = m.state().clone();
    probe.configure(settings, &mesh, &mut scratch)?;
    let node = m.positions()[g.below(n as u64) as usize];
    let at = springmesh::Tool::new(node, 1e-3);
    if g.below(2) == 0 {
        probe.grasp(&mesh, m.state(), at)?;
    }
    for _ in 0..3 {
        let d = 10f32.powi(g.below(37) as i32 - 6);
        let dir = Vec3::new(g.below(3) as f32 - 1.0, g.below(3) as f32 - 1.0, 1.0);
        let radius = if g.below(2) == 0 { 1e-3 } else { d };
        let tool = springmesh::Tool::new(node + dir * d, radius);
        match probe.tick(&mesh, m.state(), tool) {
            Ok(f) => check_probe(probe, f),
            // A tool so far out that its squared distance from the origin overflows.
            Err(Error::CouplingOverflow | Error::OutOfRange(Param::Position)) => {}
            Err(e) => panic!("a good tool refused with {e:?}"),
        }
    }
    Ok(())
}

/// The property campaign over the public API: `SPRINGMESH_CAMPAIGN` generated calls (10^6 by
/// default). No call panics; a refused call leaves the model bit for bit as it was; every
/// state a step hands on with `Ok` is finite, and so is every probe force, within its limit
/// and balanced by the mesh forces (checked in `call`). Beside the model's own calls: the
/// fixed-point kernel near its ranges, the limiter at every magnitude, probe settings at
/// their extremes, safe steps at the corners of the material ranges, and surface contact.
#[test]
fn reliability_campaign() {
    let total: u64 = std::env::var("SPRINGMESH_CAMPAIGN")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let mut g = Gen(0x5eed_1234_abcd_0042);
    let mut m: Box<Campaign> = Box::default();
    let mut probe: springmesh::Probe<4> = springmesh::Probe::new();
    let mut surface: springmesh::Probe<12> = springmesh::Probe::new();
    let mut suite: Box<springmesh_host_tests::golden::Suite<64, 256>> = Box::default();
    let (mut refused, mut diverged, mut steps_ok) = (0u64, 0u64, 0u64);
    for k in 0..total {
        let before = snapshot(&*m);
        match call(&mut g, &mut m, &mut probe, &mut surface, &mut suite) {
            Ok(()) => {
                assert!(
                    m.positions()
                        .iter()
                        .chain(m.velocities())
                        .all(|v| v.is_finite()),
                    "call {k}: a non-finite state after Ok"
                );
                steps_ok += 1;
            }
            Err(Error::Diverged { .. }) => {
                // Reported, not handed on: start again from rest.
                diverged += 1;
                m.reset();
            }
            Err(e) => {
                refused += 1;
                assert_eq!(
                    snapshot(&*m),
                    before,
                    "call {k}: refused with {e:?} but changed the model"
                );
            }
        }
        if m.node_count() >= 60 || m.spring_count() >= 250 {
            m.clear();
        }
    }
    let ticks = TICKS_CHECKED.load(std::sync::atomic::Ordering::Relaxed);
    println!(
        "reliability campaign: {total} calls, {steps_ok} accepted, {refused} refused with the model unchanged, {diverged} divergences reported, 0 panics; {ticks} probe ticks with 0 imbalances and 0 forces over the limit"
    );
    assert!(refused > total / 10 && steps_ok > total / 10);
}

/// The integrators by name, with the golden settings, for a state of `N` nodes.
fn each<const N: usize, const S: usize, const T: usize>(
) -> Vec<(&'static str, Box<dyn springmesh::Integrator<N>>)> {
    use springmesh::{ExplicitEuler, ImplicitEuler, Pbd, SemiImplicitEuler, Xpbd};
    vec![
        ("explicit_euler", Box::new(ExplicitEuler)),
        ("semi_implicit_euler", Box::new(SemiImplicitEuler)),
        ("stormer_verlet", Box::new(StormerVerlet::<N>::new())),
        ("position_verlet", Box::new(springmesh::PositionVerlet)),
        ("implicit_euler", Box::new(ImplicitEuler::<N>::new())),
        ("pbd", Box::new(Pbd::<N, T>::new())),
        ("xpbd", Box::new(Xpbd::<N, S, T>::new())),
    ]
}

const BLOCK: TetBox = TetBox::new([4, 2, 2], 0.005, Split::Six);
type Block = Model<{ BLOCK.node_count() }, { BLOCK.spring_count() }, { BLOCK.tetrahedron_count() }>;

/// Displacement (m) of the block's far top corner after 0.05 s under gravity, x = 0 face
/// pinned, built with its corner at `at`.
fn sag(
    at: Vec3,
    name: &str,
    integ: &mut dyn springmesh::Integrator<{ BLOCK.node_count() }>,
) -> f32 {
    let b = TetBox {
        origin: at,
        ..BLOCK
    };
    let mut m: Box<Block> = Box::default();
    b.build(&Material::LIVER, &mut *m.edit()).unwrap();
    let mut face = Vec::new();
    for j in 0..=2 {
        for k in 0..=2 {
            face.push(b.node_at(0, j, k).unwrap());
        }
    }
    m.pin_all(&face).unwrap();
    m.set_gravity(Vec3::new(0.0, -9.81, 0.0)).unwrap();
    let dt: f32 = match name {
        "explicit_euler" => 1.0e-4,
        "implicit_euler" | "xpbd" => 1.0e-3,
        _ => 2.5e-4,
    };
    for _ in 0..(0.05f32 / dt).round() as usize {
        m.step(&mut *integ, dt).unwrap();
    }
    m.displacement(b.node_at(4, 2, 2).unwrap())
}

/// Results do not depend on where the mesh sits: the same block built at the origin, at 1 m
/// and at 10 m moves alike under every integrator.
#[test]
fn reliability_results_do_not_depend_on_placement() {
    for (name, mut integ) in each::<{ BLOCK.node_count() }, { BLOCK.spring_count() }, 0>() {
        let at0 = sag(Vec3::ZERO, name, &mut *integ);
        for d in [1.0f32, 10.0] {
            let at = sag(Vec3::new(d, d, d), name, &mut *integ);
            println!(
                "{name}: sag {:.5} mm at the origin, {:.5} mm at {d} m",
                at0 * 1e3,
                at * 1e3
            );
            assert!(
                (at - at0).abs() <= 1e-3 * at0,
                "{name} at {d} m: {at} against {at0}"
            );
        }
    }
}

/// Small steps lose no motion: a 30-node chain, fixed at one end, in its lowest axial mode at
/// 10^4 steps per period keeps its analytic frequency within 0.5% under every integrator,
/// those that carry velocity only through positions included.
#[test]
fn reliability_small_steps_lose_no_motion() {
    const NODES: usize = 31;
    let (k, mass, l0, amplitude) = (100.0f32, 0.01f32, 0.01f32, 1.0e-3f32);
    let n = (NODES - 1) as f64;
    let w = 2.0
        * (k as f64 / mass as f64).sqrt()
        * (std::f64::consts::PI / (2.0 * (2.0 * n + 1.0))).sin();
    let period = 2.0 * std::f64::consts::PI / w;
    let dt = (period / 1.0e4) as f32;
    for (name, mut integ) in each::<NODES, { NODES - 1 }, 0>() {
        let mut m: Box<Model<NODES, { NODES - 1 }, 0>> = Box::default();
        for i in 0..NODES {
            m.add_node(Vec3::new(i as f32 * l0, 0.0, 0.0), mass)
                .unwrap();
        }
        for i in 0..NODES - 1 {
            m.add_spring(i as u16, i as u16 + 1, k, 0.0).unwrap();
        }
        m.pin(0).unwrap();
        // The lowest mode's shape: u_i = A sin((2 kappa - 1) pi i / (2 n + 1)) with kappa = 1.
        for i in 1..NODES {
            let u = amplitude * (std::f64::consts::PI * i as f64 / (2.0 * n + 1.0)).sin() as f32;
            m.set_position(i as u16, Vec3::new(i as f32 * l0 + u, 0.0, 0.0))
                .unwrap();
        }
        let end = (NODES - 1) as u16;
        let rest = m.rest_positions()[NODES - 1].x;
        let mut last = m.positions()[NODES - 1].x - rest;
        let mut crossings = Vec::new();
        for s in 1..=25_000u32 {
            m.step(&mut *integ, dt).unwrap();
            let u = m.positions()[end as usize].x - rest;
            if (last > 0.0) != (u > 0.0) {
                // Linear interpolation of the crossing time.
                let f = last as f64 / (last as f64 - u as f64);
                crossings.push((s as f64 - 1.0 + f) * dt as f64);
            }
            last = u;
        }
        assert!(
            crossings.len() >= 4,
            "{name}: the chain did not move ({} crossings)",
            crossings.len()
        );
        let measured =
            2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let err = (measured - period).abs() / period;
        println!(
            "{name}: period {measured:.6} s, analytic {period:.6} s ({:.3}%)",
            err * 100.0
        );
        assert!(err <= 5e-3, "{name}: period {measured} against {period}");
    }
}

/// What `Material::validate` accepts, a build accepts: every corner of the documented ranges
/// builds a box lattice at spacings from 10 um to 10 m, with finite, normal masses, stiffnesses
/// and dampers.
#[test]
fn reliability_every_valid_material_builds() {
    use springmesh::material::{
        DAMPING_RATIO_MAX, DAMPING_TIME_MAX, DENSITY_RANGE, YOUNGS_MODULUS_RANGE,
    };
    use springmesh::Damping;
    let mut built = 0;
    for e in [YOUNGS_MODULUS_RANGE.0, YOUNGS_MODULUS_RANGE.1] {
        for rho in [DENSITY_RANGE.0, DENSITY_RANGE.1] {
            for damping in [
                Damping::StiffnessProportional { time: 0.0 },
                Damping::StiffnessProportional {
                    time: DAMPING_TIME_MAX,
                },
                Damping::Ratio {
                    zeta: DAMPING_RATIO_MAX,
                },
            ] {
                let material = Material {
                    youngs_modulus: e,
                    density: rho,
                    damping,
                    ..Material::LIVER
                };
                assert_eq!(material.validate(), Ok(()));
                for spacing in [1e-5f32, 1e-2, 10.0] {
                    for split in [Split::Five, Split::Six] {
                        let b = TetBox::new([2, 2, 2], spacing, split);
                        let mut m: Box<Model<27, 200>> = Box::default();
                        b.build(&material, &mut *m.edit())
                            .unwrap_or_else(|err| panic!("{material:?} at {spacing} m: {err}"));
                        let mesh = m.mesh();
                        assert!(mesh
                            .masses()
                            .iter()
                            .chain(mesh.inverse_masses())
                            .all(|x| x.is_normal()));
                        assert!(mesh
                            .springs()
                            .iter()
                            .all(|s| s.stiffness().is_normal() && s.damping().is_finite()));
                        built += 1;
                    }
                }
            }
        }
    }
    assert_eq!(built, 72);
}

/// A fixed-point step whose square-root refinement overflows `u32` reports `Overflow`, as the
/// rest of the loop does, instead of panicking under overflow checks (this profile's).
#[test]
fn reliability_fixed_spring_loop_reports_overflow_instead_of_panicking() {
    use springmesh::fixed::{FixedBuffer, FixedState, Method};
    let mut b: Box<MeshBuffer<12, 64>> = Box::default();
    TetBox::new([2, 1, 1], 10.0, Split::Six)
        .build(&Material::LIVER, &mut *b)
        .unwrap();
    b.pin_all(&[0, 3]).unwrap();
    let mut fb: Box<FixedBuffer<12, 64>> = Box::default();
    fb.convert(&b.mesh(), 1e-3, Vec3::new(0.0, -9.81, 0.0))
        .unwrap();
    let mut fs: Box<FixedState<12, 64>> = Box::default();
    fs.reset(&fb.mesh()).unwrap();
    for _ in 0..8 {
        Method::PositionVerlet
            .step(&fb.mesh(), &[], &mut fs)
            .unwrap();
    }
    fs.set_position(11, Vec3::new(10.0, -0.05, 0.05)).unwrap();
    let got = Method::PositionVerlet.step(&fb.mesh(), &[], &mut fs);
    // Node 11 now lies 7 cm from node 1, across a 17 m body diagonal of the first cell.
    assert_eq!(got, Err(Error::Overflow { node: 1 }));
}

/// `springmesh_host_tests::imbalance`, rounded to f32 as these checks compare.
fn imbalance<const G: usize>(probe: &springmesh::Probe<G>, device: Vec3) -> (f32, f32) {
    let (worst, length) = springmesh_host_tests::imbalance(probe, device);
    (worst as f32, length as f32)
}

/// A limiter that clips a raw force many orders larger than its limit still leaves the
/// device force and the mesh forces summing to zero: a grasped 4 x 4 sheet, the tool 100 m
/// away, and then at every magnitude from 1 mm to 1e30 m.
#[test]
fn reliability_clipped_coupling_forces_sum_to_zero() {
    let mut m: Box<Model<16, 64>> = Box::default();
    SquareMesh::uniform(4, 4, 0.01, 0.1, P)
        .build(&mut *m.edit())
        .unwrap();
    let settings = springmesh::ProbeSettings::new(100.0, 0.0, 1.0, 0.05, 1e-3);
    let mut probe: springmesh::Probe<4> = m.new_probe(settings).unwrap();
    let node = m.rest_positions()[5];
    let tool = springmesh::Tool::new(node, 0.001);
    probe.grasp(&m.mesh(), m.state(), tool).unwrap();
    assert_eq!(probe.coupled().count(), 1);
    let far = springmesh::Tool::new(node + Vec3::new(100.0, 0.0, 0.0), 0.001);
    let device = probe.tick(&m.mesh(), m.state(), far).unwrap();
    let (worst, scale) = imbalance(&probe, device);
    println!("tool 100 m away: device {device:?}, imbalance {worst:e} N");
    assert!((device.length() - 0.05).abs() < 1e-6, "{device:?}");
    assert!(
        worst <= 1e-6 * scale,
        "imbalance {worst:e} N against {scale:e} N"
    );
    for exp in -3..=30 {
        for sign in [1.0f32, -1.0] {
            let d = sign * 10f32.powi(exp);
            let mut p = probe.clone();
            p.grasp(&m.mesh(), m.state(), tool).unwrap();
            for off in [Vec3::new(d, 0.0, 0.0), Vec3::new(d, -d, 0.5 * d)] {
                let t = springmesh::Tool::new(node + off, 0.001);
                let Ok(device) = p.tick(&m.mesh(), m.state(), t) else {
                    continue;
                };
                let (worst, scale) = imbalance(&p, device);
                assert!(
                    worst <= 1e-6 * scale,
                    "offset {off:?}: device {device:?}, imbalance {worst:e} N"
                );
            }
        }
    }
}

/// A force or slew limit too small for its square to be a normal `f32` is refused: such a
/// limit would never be applied (the force's squared length underflows to zero).
#[test]
fn reliability_force_limits_too_small_to_apply_are_refused() {
    let mut m: Box<Model<16, 64>> = Box::default();
    SquareMesh::uniform(4, 4, 0.01, 0.1, P)
        .build(&mut *m.edit())
        .unwrap();
    for (max_force, max_slew) in [(1e-25, 1e-4), (1.0, 1e-30), (1e-30, 1e-25)] {
        let settings = springmesh::ProbeSettings::new(100.0, 0.01, max_force, max_slew, 1e-4);
        assert_eq!(
            m.new_probe::<4>(settings).err(),
            Some(Error::OutOfRange(Param::Limit)),
            "max_force {max_force:e} N, max_slew {max_slew:e} N"
        );
    }
    // The smallest accepted limits are applied: a 1 mm press stays within them.
    let (max_force, max_slew) = (
        springmesh::force_limit::LIMIT_RANGE.0,
        springmesh::force_limit::LIMIT_RANGE.0,
    );
    let settings = springmesh::ProbeSettings::new(100.0, 0.01, max_force, max_slew, 1e-4);
    let mut probe: springmesh::Probe<4> = m.new_probe(settings).unwrap();
    let node = m.rest_positions()[5];
    let tool = springmesh::Tool::new(node + Vec3::new(0.0, 0.0, 0.004), 0.005);
    for _ in 0..3 {
        let f = probe.tick(&m.mesh(), m.state(), tool).unwrap();
        assert!(f.length() <= max_force, "{f:?} over {max_force:e} N");
        assert!(f.length() > 0.0, "{f:?}");
    }
}

/// `safe_step` is a step that a step accepts, or `None`: never `Some(0.0)` (a mesh so stiff
/// that its bound underflows) and never more than `MAX_STEP` (a mesh so soft that its bound
/// is longer than a step may be).
#[test]
fn reliability_safe_step_is_a_step_that_works() {
    use springmesh::{Damping, Integrator, PositionVerlet};
    let stiff = Material {
        youngs_modulus: 1e12,
        damping: Damping::StiffnessProportional { time: 10.0 },
        ..Material::LIVER
    }
    .with_poissons_ratio(0.49)
    .with_volume_term();
    let soft = Material {
        youngs_modulus: springmesh::material::YOUNGS_MODULUS_RANGE.0,
        density: springmesh::material::DENSITY_RANGE.1,
        damping: Damping::StiffnessProportional { time: 0.0 },
        ..Material::LIVER
    };
    for (what, material, spacing) in [("stiff", stiff, 1e-6f32), ("soft", soft, 10.0)] {
        let b = TetBox::new([2, 1, 1], spacing, Split::Five);
        let mut m: Box<Model<12, 64, 16>> = Box::default();
        b.build(&material, &mut *m.edit()).unwrap();
        let dt = m.safe_step(&PositionVerlet);
        println!("{what}: safe step {dt:?}");
        if let Some(dt) = dt {
            assert!(
                dt > 0.0 && dt <= springmesh::integrate::MAX_STEP,
                "{what}: {dt:e} s"
            );
            let mesh = m.mesh();
            let mut state: Box<springmesh::State<12>> = Box::default();
            state.reset(&mesh).unwrap();
            PositionVerlet
                .step(&mesh, &(), &mut state, dt)
                .unwrap_or_else(|e| panic!("{what}: a step of {dt:e} s: {e}"));
        }
    }
}

/// Whether a Poisson's ratio can be had is the mesh's to say (its springs alone give some
/// nu, and a volume term only raises it): `TetSource::check_material` tells, before a
/// build, exactly what the build would refuse for the material's sake.
#[test]
fn reliability_check_material_refuses_what_the_build_refuses() {
    use springmesh::mesh::TetSource;
    let low = Material::LIVER.with_poissons_ratio(0.0).with_volume_term();
    assert_eq!(low.validate(), Ok(()));
    for split in [Split::Five, Split::Six] {
        let b = TetBox::new([2, 2, 2], 0.01, split);
        for nu in [0.0f32, 0.05, 0.1, 0.2, 0.25, 0.3, 0.45, 0.49] {
            let material = Material::LIVER.with_poissons_ratio(nu).with_volume_term();
            let mut m: Box<Model<27, 200, 64>> = Box::default();
            let built = b.build(&material, &mut *m.edit());
            assert_eq!(b.check_material(&material), built, "{split:?} nu {nu}");
        }
        assert_eq!(
            b.check_material(&low),
            Err(Error::OutOfRange(Param::PoissonsRatio)),
            "{split:?}"
        );
    }
}
