//! Every bad input returns its own error and leaves the model bit for bit as it was.

use springmesh::mesh::{SpringParams, SquareMesh};
use springmesh::{
    Capacity, Error, ExplicitEuler, Integrator, Model, Param, PositionVerlet, SemiImplicitEuler,
    StormerVerlet, Vec3,
};
use springmesh_host_tests::snapshot;

const P: SpringParams = SpringParams {
    stiffness: 10.0,
    damping: 0.01,
};
const MESH: SquareMesh = SquareMesh::uniform(4, 3, 0.01, 0.012, P);
type M = Model<{ MESH.node_count() }, { MESH.spring_count() }>;

fn built() -> M {
    let mut m = M::new();
    MESH.build(&mut *m.edit()).unwrap();
    MESH.pin_left_edge(&mut *m.edit()).unwrap();
    m.set_force(MESH.middle().unwrap(), Vec3::new(0.0, -0.1, 0.0))
        .unwrap();
    // Move it off rest so that a changed state would show.
    for _ in 0..10 {
        m.step(&mut PositionVerlet, 1.0e-4).unwrap();
    }
    m
}

/// Runs `f` on a built model and checks it returns `want` and changes nothing.
fn refused(want: Error, f: impl FnOnce(&mut M) -> Result<(), Error>) {
    let mut m = built();
    let before = snapshot(&m);
    assert_eq!(f(&mut m), Err(want));
    assert_eq!(
        snapshot(&m),
        before,
        "model changed by a refused call ({want:?})"
    );
}

#[test]
fn bad_node_inputs() {
    let nan = f32::NAN;
    refused(Error::NonFinite(Param::Position), |m| {
        m.add_node(Vec3::new(nan, 0.0, 0.0), 1.0).map(|_| ())
    });
    refused(Error::NonFinite(Param::Mass), |m| {
        m.add_node(Vec3::ZERO, f32::INFINITY).map(|_| ())
    });
    refused(Error::NonPositive(Param::Mass), |m| {
        m.add_node(Vec3::ZERO, -1.0).map(|_| ())
    });
    refused(Error::CapacityExceeded(Capacity::Nodes), |m| {
        m.add_node(Vec3::ZERO, 1.0).map(|_| ())
    });
    refused(Error::NonPositive(Param::Mass), |m| m.set_mass(1, 0.0));
    refused(Error::IndexOutOfRange, |m| m.set_mass(99, 1.0));
    refused(Error::NonFinite(Param::Position), |m| {
        m.set_position(1, Vec3::new(0.0, f32::INFINITY, 0.0))
    });
    refused(Error::IndexOutOfRange, |m| m.set_position(12, Vec3::ZERO));
    refused(Error::NonFinite(Param::Velocity), |m| {
        m.set_velocity(1, Vec3::new(0.0, 0.0, nan))
    });
    refused(Error::IndexOutOfRange, |m| m.pin(200));
    refused(Error::IndexOutOfRange, |m| m.pin_all(&[1, 2, 300]));
    refused(Error::IndexOutOfRange, |m| m.unpin(12));
}

#[test]
fn bad_spring_inputs() {
    refused(Error::IndexOutOfRange, |m| {
        m.add_spring(0, 12, 1.0, 0.0).map(|_| ())
    });
    refused(Error::DegenerateSpring, |m| {
        m.add_spring(3, 3, 1.0, 0.0).map(|_| ())
    });
    refused(Error::NonPositive(Param::Stiffness), |m| {
        m.add_spring_with_rest(0, 5, 0.01, 0.0, 0.0).map(|_| ())
    });
    refused(Error::NonFinite(Param::Stiffness), |m| {
        m.add_spring_with_rest(0, 5, 0.01, f32::NAN, 0.0)
            .map(|_| ())
    });
    refused(Error::Negative(Param::Damping), |m| {
        m.add_spring_with_rest(0, 5, 0.01, 1.0, -0.1).map(|_| ())
    });
    refused(Error::NonPositive(Param::RestLength), |m| {
        m.add_spring_with_rest(0, 5, 0.0, 1.0, 0.1).map(|_| ())
    });
    refused(Error::CapacityExceeded(Capacity::Springs), |m| {
        m.add_spring(0, 5, 1.0, 0.1).map(|_| ())
    });
    refused(Error::IndexOutOfRange, |m| m.set_spring(999, 1.0, 0.0));
    refused(Error::Negative(Param::Damping), |m| {
        m.set_spring(0, 1.0, -1.0)
    });
}

#[test]
fn bad_load_inputs() {
    refused(Error::NonFinite(Param::Force), |m| {
        m.set_force(2, Vec3::new(f32::NAN, 0.0, 0.0))
    });
    refused(Error::IndexOutOfRange, |m| m.set_force(12, Vec3::ZERO));
    refused(Error::IndexOutOfRange, |m| {
        m.set_force_all(&[0, 1, 12], Vec3::new(1.0, 0.0, 0.0))
    });
    refused(Error::NonFinite(Param::Force), |m| {
        m.set_gravity(Vec3::new(0.0, f32::NEG_INFINITY, 0.0))
    });
}

#[test]
fn bad_square_mesh_inputs() {
    let bad = |f: fn(&mut SquareMesh), want: Error| {
        let mut mesh = MESH;
        f(&mut mesh);
        let mut m: Model<64, 256> = Model::new();
        m.add_node(Vec3::new(1.0, 1.0, 1.0), 1.0).unwrap();
        let before = snapshot(&m);
        assert_eq!(mesh.build(&mut *m.edit()), Err(want));
        assert_eq!(snapshot(&m), before);
    };
    bad(|m| m.spacing = 0.0, Error::NonPositive(Param::Spacing));
    bad(|m| m.spacing = f32::NAN, Error::NonFinite(Param::Spacing));
    bad(|m| m.mass = -1.0, Error::NonPositive(Param::Mass));
    bad(
        |m| {
            m.structural = Some(SpringParams {
                stiffness: 0.0,
                damping: 0.0,
            })
        },
        Error::NonPositive(Param::Stiffness),
    );
    bad(
        |m| {
            m.bend = Some(SpringParams {
                stiffness: 1.0,
                damping: -1.0,
            })
        },
        Error::Negative(Param::Damping),
    );
    bad(|m| m.columns = 1, Error::OutOfRange(Param::Dimension));
    bad(
        |m| m.origin.x = f32::INFINITY,
        Error::NonFinite(Param::Position),
    );
    // 9 x 8 = 72 nodes do not fit beside the one already there in 64.
    bad(
        |m| {
            m.columns = 9;
            m.rows = 8;
            m.shear = None;
        },
        Error::CapacityExceeded(Capacity::Nodes),
    );
    // 9 x 7 = 63 nodes fit beside the one; their 300 springs do not fit in 256.
    bad(
        |m| {
            m.columns = 9;
            m.rows = 7;
            m.bend = Some(P);
        },
        Error::CapacityExceeded(Capacity::Springs),
    );
}

#[test]
fn bad_step_sizes_for_every_integrator() {
    let cases = [
        (f32::NAN, Error::NonFinite(Param::TimeStep)),
        (f32::INFINITY, Error::NonFinite(Param::TimeStep)),
        (0.0, Error::NonPositive(Param::TimeStep)),
        (-1.0e-3, Error::NonPositive(Param::TimeStep)),
        (1.5, Error::OutOfRange(Param::TimeStep)),
    ];
    let mut integs: Vec<Box<dyn Integrator<{ MESH.node_count() }>>> = vec![
        Box::new(ExplicitEuler),
        Box::new(SemiImplicitEuler),
        Box::new(StormerVerlet::new()),
        Box::new(PositionVerlet),
    ];
    for integ in integs.iter_mut() {
        for (dt, want) in cases {
            refused(want, |m| m.step(&mut **integ, dt).map(|_| ()));
        }
    }
}

#[test]
fn refused_stormer_step_keeps_its_history() {
    // A refused step must not disturb the integrator either: the run continues exactly as if
    // the bad call had not been made.
    let mut a = built();
    let mut b = built();
    let (mut ia, mut ib) = (StormerVerlet::new(), StormerVerlet::new());
    for k in 0..20 {
        a.step(&mut ia, 1.0e-4).unwrap();
        if k == 10 {
            assert!(b.step(&mut ib, -1.0).is_err());
        }
        b.step(&mut ib, 1.0e-4).unwrap();
    }
    assert_eq!(snapshot(&a), snapshot(&b));
}

#[test]
fn force_sum_overflow_is_refused() {
    let mut m = built();
    // A force whose squared length overflows would overflow the step: refused outright.
    assert_eq!(
        m.set_force(2, Vec3::new(f32::MAX, 0.0, 0.0)),
        Err(Error::OutOfRange(Param::Force))
    );
    m.set_force(2, Vec3::new(1.0e19, 0.0, 0.0)).unwrap();
    let before = snapshot(&m);
    assert_eq!(
        m.add_force(2, Vec3::new(1.0e19, 0.0, 0.0)),
        Err(Error::OutOfRange(Param::Force))
    );
    assert_eq!(
        m.add_force(2, Vec3::new(f32::INFINITY, 0.0, 0.0)),
        Err(Error::NonFinite(Param::Force))
    );
    assert_eq!(snapshot(&m), before);
}

#[test]
fn implicit_coupling_refusals_leave_it_and_the_state_as_they_were() {
    use springmesh::contact::{CouplingContact, ImplicitCoupling};
    use springmesh::ImplicitEuler;
    let mut m = built();
    let good = CouplingContact {
        point: Vec3::new(0.01, 0.0, 0.0),
        normal: Vec3::new(0.0, 1.0, 0.0),
        anchor: Vec3::new(0.01, -0.001, 0.0),
        anchor_velocity: Vec3::ZERO,
        stiffness: 2000.0,
        damping: 0.0,
        max_force: 5.0,
    };
    let mut coupling: ImplicitCoupling<2> = ImplicitCoupling::new();
    coupling
        .set(m.state(), &[(1, 1.0), (2, 3.0)], good)
        .unwrap();
    let kept = (coupling.shares().to_vec(), coupling.contact());
    let nan = Vec3::new(f32::NAN, 0.0, 0.0);
    type Case<'a> = (&'a [(u16, f32)], CouplingContact, Error);
    let cases: [Case; 11] = [
        (
            &[(1, 1.0), (2, 1.0), (3, 1.0)],
            good,
            Error::CapacityExceeded(Capacity::Coupling),
        ),
        (&[(99, 1.0)], good, Error::IndexOutOfRange),
        (&[(1, -1.0)], good, Error::Negative(Param::Weight)),
        (&[(1, 0.0)], good, Error::OutOfRange(Param::Weight)),
        (
            &[(1, 1.0)],
            CouplingContact {
                normal: Vec3::ZERO,
                ..good
            },
            Error::OutOfRange(Param::Position),
        ),
        (
            &[(1, 1.0)],
            CouplingContact {
                anchor: nan,
                ..good
            },
            Error::NonFinite(Param::Position),
        ),
        (
            &[(1, 1.0)],
            CouplingContact {
                stiffness: -1.0,
                ..good
            },
            Error::Negative(Param::Stiffness),
        ),
        (
            &[(1, 1.0)],
            CouplingContact {
                damping: f32::NAN,
                ..good
            },
            Error::NonFinite(Param::Damping),
        ),
        (
            &[(1, 1.0)],
            CouplingContact {
                max_force: f32::NAN,
                ..good
            },
            Error::NonFinite(Param::Limit),
        ),
        (
            &[(1, 1.0)],
            CouplingContact {
                max_force: 0.0,
                ..good
            },
            Error::NonPositive(Param::Limit),
        ),
        (
            &[(1, 1.0)],
            CouplingContact {
                max_force: 1.0e19,
                ..good
            },
            Error::OutOfRange(Param::Limit),
        ),
    ];
    for (patch, contact, want) in cases {
        assert_eq!(coupling.set(m.state(), patch, contact), Err(want));
        assert_eq!((coupling.shares().to_vec(), coupling.contact()), kept);
    }
    let nan = Vec3::new(f32::NAN, 0.0, 0.0);
    assert_eq!(
        coupling.re_anchor(nan, Vec3::ZERO),
        Err(Error::NonFinite(Param::Position))
    );
    assert_eq!(
        coupling.re_anchor(Vec3::ZERO, nan),
        Err(Error::NonFinite(Param::Velocity))
    );
    assert_eq!((coupling.shares().to_vec(), coupling.contact()), kept);
    // Pressing 1 mm in, then cleared: no force at all, not the last contact's.
    let (x, v) = (m.state().positions(), m.state().velocities());
    assert!(coupling.force(x, v).y < -1.0);
    coupling.clear();
    assert_eq!(coupling.force(x, v), Vec3::ZERO);
    // A coupling set on a larger state names a node this mesh does not have: refused by the
    // step before anything changes.
    let mut big: Model<64, 1> = Model::new();
    for k in 0..64 {
        big.add_node(Vec3::new(k as f32 * 0.01, 0.0, 0.0), 0.01)
            .unwrap();
    }
    let mut far: ImplicitCoupling<2> = ImplicitCoupling::new();
    far.set(big.state(), &[(63, 1.0)], good).unwrap();
    let before = snapshot(&m);
    let mut ie: ImplicitEuler<{ MESH.node_count() }> = ImplicitEuler::new();
    let (mesh, loads, state) = m.parts();
    assert_eq!(
        ie.step_coupled(&mesh, loads, state, 0.01, &far),
        Err(Error::IndexOutOfRange)
    );
    assert_eq!(snapshot(&m), before);
}

#[test]
fn assembled_step_refuses_a_jacobian_not_set_up_and_set_up_refuses_a_missing_edge() {
    use springmesh::contact::ImplicitCoupling;
    use springmesh::mesh::BakedMesh;
    use springmesh::{ImplicitEuler, Jacobian, Spring, State, Tetrahedron};
    let positions = [
        Vec3::ZERO,
        Vec3::new(0.01, 0.0, 0.0),
        Vec3::new(0.0, 0.01, 0.0),
        Vec3::new(0.0, 0.0, 0.01),
    ];
    let masses = [0.001; 4];
    let inverse = [1000.0; 4];
    let edges = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let springs: Vec<Spring> = edges
        .iter()
        .map(|&(i, j)| {
            let rest = (positions[j as usize] - positions[i as usize]).length();
            Spring::new(i, j, rest, 10.0, 0.01)
        })
        .collect();
    let tets = [Tetrahedron::new([0, 1, 2, 3], 1.0e-6 / 6.0)];
    let baked = |springs: &'static [Spring]| {
        BakedMesh {
            positions: Box::leak(Box::new(positions)),
            masses: Box::leak(Box::new(masses)),
            inverse_masses: Box::leak(Box::new(inverse)),
            springs,
            tetrahedra: Box::leak(Box::new(tets)),
            volume_terms: &[],
        }
        .mesh()
        .unwrap()
    };
    let whole = baked(Box::leak(springs.clone().into_boxed_slice()));
    let mut state: State<4> = State::new();
    state.reset(&whole).unwrap();
    let mut ie: ImplicitEuler<4> = ImplicitEuler::new();
    let none: ImplicitCoupling<1> = ImplicitCoupling::new();
    let mut jacobian: Jacobian<4, 6, 1> = Jacobian::new();
    let before: Vec<Vec3> = state.positions().to_vec();
    assert_eq!(
        ie.step_assembled(&whole, &(), &mut state, 0.01, (&none, &mut jacobian)),
        Err(Error::Unconfigured)
    );
    assert_eq!(state.positions(), &before[..]);
    jacobian.set_up(&whole).unwrap();
    assert!(ie
        .step_assembled(&whole, &(), &mut state, 0.01, (&none, &mut jacobian))
        .is_ok());
    // One edge without its spring: refused, and the storage left unmapped.
    let holed = baked(Box::leak(springs[..5].to_vec().into_boxed_slice()));
    assert_eq!(jacobian.set_up(&holed), Err(Error::MissingEdge));
    assert_eq!(
        ie.step_assembled(&whole, &(), &mut state, 0.01, (&none, &mut jacobian)),
        Err(Error::Unconfigured)
    );
    let mut small: Jacobian<4, 5, 1> = Jacobian::new();
    assert_eq!(
        small.set_up(&whole),
        Err(Error::CapacityExceeded(Capacity::Springs))
    );
}

/// The two rates' refusals: `HapticLoop::new` names each bad setting; `LocalContact::touching`
/// each bad contact or compliance; a bad tool on `HapticLoop::tick` is refused with nothing
/// sent, and the next good tick starts afresh (its velocity zero: the same force as a loop
/// that never saw the bad tool).
#[test]
fn two_rate_refusals() {
    use springmesh::contact::{CouplingContact, LocalContact};
    use springmesh::haptic_loop::{HapticLoop, HapticSettings};
    use springmesh::port::{PortSettings, MAX_DELAY};
    use springmesh::Tool;
    let good = HapticSettings {
        dt: 1.0e-3,
        max_force: 5.0,
        max_slew: 0.5,
    };
    let port = PortSettings::DEFAULT;
    let cases = [
        (
            HapticSettings { dt: 0.0, ..good },
            port,
            Error::NonPositive(Param::TimeStep),
        ),
        (
            HapticSettings {
                dt: f32::NAN,
                ..good
            },
            port,
            Error::NonFinite(Param::TimeStep),
        ),
        (
            HapticSettings { dt: 10.0, ..good },
            port,
            Error::OutOfRange(Param::TimeStep),
        ),
        (
            HapticSettings {
                max_force: -1.0,
                ..good
            },
            port,
            Error::NonPositive(Param::Limit),
        ),
        (
            HapticSettings {
                max_force: 1e20,
                ..good
            },
            port,
            Error::OutOfRange(Param::Limit),
        ),
        (
            HapticSettings {
                max_slew: f32::INFINITY,
                ..good
            },
            port,
            Error::NonFinite(Param::Limit),
        ),
        (
            good,
            PortSettings {
                delay: MAX_DELAY as u8 + 1,
                ..port
            },
            Error::OutOfRange(Param::Delay),
        ),
        (
            good,
            PortSettings { mass: -1.0, ..port },
            Error::Negative(Param::Mass),
        ),
    ];
    for (settings, port, error) in cases {
        assert_eq!(
            HapticLoop::new(settings, port),
            Err(error),
            "{settings:?} {port:?}"
        );
    }

    let contact = CouplingContact {
        point: Vec3::ZERO,
        normal: Vec3::new(0.0, 0.0, 2.0),
        anchor: Vec3::ZERO,
        anchor_velocity: Vec3::ZERO,
        stiffness: 2000.0,
        damping: 0.0,
        max_force: 5.0,
    };
    let touches = [
        (contact, -1.0, Error::Negative(Param::Compliance)),
        (contact, f32::NAN, Error::NonFinite(Param::Compliance)),
        (
            CouplingContact {
                normal: Vec3::ZERO,
                ..contact
            },
            0.0,
            Error::OutOfRange(Param::Position),
        ),
        (
            CouplingContact {
                stiffness: -1.0,
                ..contact
            },
            0.0,
            Error::Negative(Param::Stiffness),
        ),
        (
            CouplingContact {
                max_force: 0.0,
                ..contact
            },
            0.0,
            Error::NonPositive(Param::Limit),
        ),
    ];
    for (c, w, error) in touches {
        assert_eq!(LocalContact::touching(c, w), Err(error), "{c:?} {w}");
    }
    // The normal is taken as a direction: length 2 is length 1.
    let model = LocalContact::touching(contact, 0.005).unwrap();
    assert_eq!(model.normal(), Vec3::new(0.0, 0.0, 1.0));

    let mut a = HapticLoop::new(good, port).unwrap();
    let mut b = a;
    a.set_model(model);
    b.set_model(model);
    let pressed = Tool::new(Vec3::new(0.0, 0.0, 0.001), 0.002);
    a.tick(Tool::new(Vec3::new(0.0, 0.0, 0.01), 0.002)).unwrap();
    for bad in [
        Tool::new(Vec3::new(f32::NAN, 0.0, 0.0), 0.002),
        Tool::new(Vec3::ZERO, 0.0),
        Tool::new(Vec3::ZERO, f32::INFINITY),
    ] {
        assert!(a.tick(bad).is_err(), "{bad:?}");
        assert_eq!(a.force(), Vec3::ZERO);
        assert_eq!(a.coupling_force(), Vec3::ZERO);
    }
    assert_eq!(a.tick(pressed), b.tick(pressed));
}
