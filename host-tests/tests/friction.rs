//! Coulomb friction on the proxy (`ProxySettings::static_friction`, `dynamic_friction`): on the
//! flat top of a box, a tool pressed 1 mm in and drawn sideways sticks, with a tangential force
//! of the coupling stiffness times the drawn distance, up to the static share of the normal
//! force, then slides at the dynamic share; device and mesh forces sum to zero; off, there is
//! no tangential force; bad coefficients are refused.

use springmesh::contact::{BoundaryBuffer, ProxySettings};
use springmesh::mesh::{MeshBuffer, Split, TetBox, TetSource};
use springmesh::port::{Controller, PortSettings};
use springmesh::{Error, Material, Param, Probe, ProbeSettings, State, Tool, Vec3};
use springmesh_host_tests::imbalance;

const CUBE: TetBox = TetBox::new([3, 3, 2], 0.01, Split::Six);
/// Coupling stiffness (N/m).
const K: f32 = 5.0;
/// Tool radius (m); its centre 1 mm below the top's plane plus the radius presses 1 mm.
const R: f32 = 2.0e-3;
/// The box's top (m).
const TOP: f32 = 0.02;

/// The tangential force (N) on the device along x, and the normal one along z, over a draw
/// along x from x = 12 mm in steps of 0.1 mm, the mesh held still (no step), at 1 mm deep.
fn draw(settings: ProxySettings, steps: usize) -> Vec<(f32, f32, f32)> {
    let path: Vec<f32> = (0..steps).map(|k| k as f32 * 1.0e-4).collect();
    draw_along(settings, &path)
}

/// As [`draw`], the tool at these distances (m) from x = 12 mm, one a tick.
fn draw_along(settings: ProxySettings, path: &[f32]) -> Vec<(f32, f32, f32)> {
    draw_set_up(
        |probe| {
            probe
                .set_proxy(ProxySettings {
                    faceted: true,
                    ..settings
                })
                .unwrap()
        },
        path,
    )
}

/// As [`draw_along`], the proxy set up by `set_up` on the configured probe.
fn draw_set_up(set_up: impl FnOnce(&mut Probe<16>), path: &[f32]) -> Vec<(f32, f32, f32)> {
    let mut b: Box<MeshBuffer<64, 400, 120>> = Box::default();
    CUBE.build(&Material::LIVER, &mut *b).unwrap();
    let mut surface: Box<BoundaryBuffer<120>> = Box::default();
    CUBE.boundary(&mut *surface).unwrap();
    let mesh = b.mesh();
    let boundary = surface.boundary(&mesh).unwrap();
    let mut state: State<64> = State::new();
    state.reset(&mesh).unwrap();
    let mut probe: Probe<16> = Probe::new();
    probe
        .configure(
            ProbeSettings::new(K, 0.0, 1.0, 1.0, 1.0e-3),
            &mesh,
            &mut state,
        )
        .unwrap();
    // The friction law alone: the port's damper, which would brake the kinematic tool's
    // motion along the coupling, is off.
    probe
        .set_port(PortSettings {
            controller: Controller::Off,
            ..PortSettings::DEFAULT
        })
        .unwrap();
    set_up(&mut probe);
    let mut out = Vec::new();
    for (k, &along) in path.iter().enumerate() {
        let x = 0.012 + along;
        let tool = Tool::new(Vec3::new(x, 0.013, TOP + R - 1.0e-3), R);
        let f = probe.surface_tick(&mesh, &boundary, &state, tool).unwrap();
        let (worst, scale) = imbalance(&probe, f);
        assert!(worst <= 1e-6 * scale.max(1e-3), "tick {k}: {worst} N off");
        out.push((x - 0.012, f.x, f.z));
    }
    out
}

#[test]
fn friction_sticks_then_slides_at_the_dynamic_share_and_sums_to_zero() {
    let (ms, md) = (0.5f32, 0.3f32);
    let ticks = draw(
        ProxySettings {
            static_friction: ms,
            dynamic_friction: md,
            ..ProxySettings::DEFAULT
        },
        60,
    );
    // Pressed 1 mm: 5 mN along the normal.
    let normal = K * 1.0e-3;
    let (mut stuck, mut slid) = (0, 0);
    for &(drawn, fx, fz) in &ticks {
        assert!((fz - normal).abs() < 1e-5, "{drawn}: normal {fz} N");
        assert!(fx <= 0.0, "{drawn}: friction pulls back, {fx} N");
        assert!(
            -fx <= ms * fz * (1.0 + 1e-5),
            "{drawn}: {fx} N over the static share"
        );
        if K * drawn <= ms * normal * 0.999 {
            // Stuck: the anchor holds where the contact began.
            assert!((fx + K * drawn).abs() < 1e-6, "{drawn}: {fx} N, stuck");
            stuck += 1;
        } else if K * drawn > ms * normal * 1.001 {
            assert!((fx + md * fz).abs() < 1e-6, "{drawn}: {fx} N, sliding");
            slid += 1;
        }
    }
    println!(
        "friction 0.5 / 0.3 at {normal} N: stuck {stuck} ticks (|F_t| = K x drawn, up to {} N), slid {slid} ticks at {} N",
        ms * normal,
        md * normal
    );
    assert!(stuck >= 4 && slid >= 40, "{stuck} stuck, {slid} slid");
}

#[test]
fn friction_off_by_default_gives_no_tangential_force() {
    assert_eq!(ProxySettings::DEFAULT.static_friction, 0.0);
    assert_eq!(ProxySettings::default(), ProxySettings::DEFAULT);
    for (drawn, fx, fz) in draw(ProxySettings::DEFAULT, 20) {
        assert_eq!(fx, 0.0, "{drawn}");
        assert!(fz > 0.0, "{drawn}");
    }
}

/// Each bad pair is refused, and the probe keeps the good settings it had: drawn 1 mm, it
/// slides at their dynamic share (1 mN at 5 mN pressed).
#[test]
fn friction_bad_coefficients_are_refused_and_change_nothing() {
    let good = ProxySettings {
        faceted: true,
        static_friction: 0.4,
        dynamic_friction: 0.2,
        reach: 0.0,
    };
    let path: Vec<f32> = (0..10).map(|k| k as f32 * 1.0e-4).collect();
    let ticks = draw_set_up(|probe| refuse_bad_after(probe, good), &path);
    let (_, fx, fz) = ticks[9];
    assert!((fx + 0.2 * fz).abs() < 1e-6, "{fx} N at {fz} N pressed");
}

/// Sets `good`, then tries the bad pairs, each refused, and bad reaches (negative, not
/// finite), each refused as a reach.
fn refuse_bad_after(probe: &mut Probe<16>, good: ProxySettings) {
    probe.set_proxy(good).unwrap();
    for (s, d) in [
        (-0.1, 0.0),
        (0.5, -0.1),
        (f32::NAN, 0.1),
        (0.5, f32::INFINITY),
        (0.3, 0.5),
    ] {
        let bad = ProxySettings {
            static_friction: s,
            dynamic_friction: d,
            ..ProxySettings::DEFAULT
        };
        assert_eq!(
            probe.set_proxy(bad),
            Err(Error::OutOfRange(Param::Friction)),
            "{s} {d}"
        );
    }
    for reach in [-1e-3, f32::NAN, f32::INFINITY] {
        let bad = ProxySettings { reach, ..good };
        assert_eq!(
            probe.set_proxy(bad),
            Err(Error::OutOfRange(Param::Reach)),
            "{reach}"
        );
    }
}

/// After a slide the tool stops, then comes back 0.1 mm: the anchor sticks where the slide
/// left it, the force holding at the dynamic share, then easing by the stiffness times 0.1 mm.
#[test]
fn friction_sticks_again_when_the_slide_stops() {
    let mut path: Vec<f32> = (0..30).map(|k| k as f32 * 1.0e-4).collect();
    path.extend([2.9e-3; 5]);
    path.push(2.8e-3);
    let ticks = draw_along(
        ProxySettings {
            static_friction: 0.5,
            dynamic_friction: 0.3,
            ..ProxySettings::DEFAULT
        },
        &path,
    );
    let dynamic = 0.3 * K * 1.0e-3;
    for &(drawn, fx, _) in &ticks[29..35] {
        assert!((fx + dynamic).abs() < 1e-6, "{drawn}: {fx} N, held at rest");
    }
    let (_, back, _) = ticks[35];
    assert!(
        (back + dynamic - K * 1.0e-4).abs() < 1e-6,
        "back 0.1 mm: {back} N"
    );
}
