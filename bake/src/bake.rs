//! The baker: a checked, reordered mesh and a material into a Rust source file of `static`
//! tables that `springmesh::mesh::BakedMesh::mesh` lends to the integrators from flash, with no
//! copy and no other work.

use crate::import::Imported;
use springmesh::contact::Boundary;
use springmesh::material::Elasticity;
use springmesh::mesh::{TetMesh, TetSource};
use springmesh::{stability, Material, Model, PositionVerlet, State};
use std::fmt::Write;

/// Capacity of the host model the baker builds in (nodes, springs, tetrahedra).
pub type BakeModel = Model<8192, 65_536, 32_768>;

/// Which nodes a bake pins: those whose x, y or z (m) is below `x_below`, `y_below` or
/// `z_below` (an organ held at one end, or lying in a cradle), and those at the positions
/// `at` (the nodes of a gmsh physical group, `import::read_gmsh_groups`).
#[derive(Clone, Debug)]
pub struct Pins {
    /// Pin below this x (m); `-inf` for none.
    pub x_below: f32,
    /// Pin below this y (m); `-inf` for none.
    pub y_below: f32,
    /// Pin below this z (m); `-inf` for none.
    pub z_below: f32,
    /// Pin the nodes at exactly these positions (m).
    pub at: Vec<[f32; 3]>,
}

impl Pins {
    /// No node pinned.
    pub const NONE: Pins = Pins {
        x_below: f32::NEG_INFINITY,
        y_below: f32::NEG_INFINITY,
        z_below: f32::NEG_INFINITY,
        at: Vec::new(),
    };

    /// Whether a node at rest position `p` (m) is pinned.
    pub fn holds(&self, p: springmesh::Vec3) -> bool {
        p.x < self.x_below
            || p.y < self.y_below
            || p.z < self.z_below
            || self.at.contains(&[p.x, p.y, p.z])
    }
}

/// The stack (bytes) a build runs on: `Model::new()` is made there before it moves into its
/// box, and a `BakeModel` is megabytes, more than a test thread's 2 MiB.
const BUILD_STACK: usize = 64 << 20;

/// Builds `mesh` with `material` at run time, the way the firmware would without baking, and
/// pins the nodes `pins` names. On a thread of its own with a stack of [`BUILD_STACK`].
pub fn build(
    mesh: &Imported,
    material: &Material,
    pins: &Pins,
) -> Result<Box<BakeModel>, springmesh::Error> {
    std::thread::scope(|s| {
        let builder = std::thread::Builder::new()
            .name("bake".into())
            .stack_size(BUILD_STACK)
            .spawn_scoped(s, || build_here(mesh, material, pins));
        match builder {
            Ok(b) => b
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            // No thread: build here, on the caller's stack.
            Err(_) => build_here(mesh, material, pins),
        }
    })
}

fn build_here(
    mesh: &Imported,
    material: &Material,
    pins: &Pins,
) -> Result<Box<BakeModel>, springmesh::Error> {
    let mut m: Box<BakeModel> = Box::new(Model::new());
    let tables = TetMesh {
        nodes: &mesh.nodes,
        tetrahedra: &mesh.tetrahedra,
    };
    // Indexed: linear in the mesh, where a plain table scan is nodes x tetrahedra.
    let mut storage = vec![0u32; TetMesh::index_words(mesh.nodes.len(), mesh.tetrahedra.len())];
    // Volume terms are set from the mesh's relaxed response (homogenize), not the builder's
    // affine model, which overestimates an irregular mesh's stiffness.
    let springs_alone = Material {
        elasticity: Elasticity::Springs,
        ..*material
    };
    tables
        .index(&mut storage)?
        .build(&springs_alone, &mut *m.edit())?;
    if material.elasticity == Elasticity::SpringsAndVolume {
        crate::homogenize::calibrate(&mut m, material)?;
    }
    let pins: Vec<u16> = (0..m.node_count() as u16)
        .filter(|&i| pins.holds(m.rest_positions()[i as usize]))
        .collect();
    m.pin_all(&pins)?;
    Ok(m)
}

fn f(x: f32) -> String {
    format!("f(0x{:08x})", x.to_bits())
}

/// The coupling damper (N s/m) [`fit`] takes the ceiling with: the haptic loop's.
pub const COUPLING_DAMPING: f32 = 0.01;

/// Whether a baked mesh runs at a haptic rate, stepped explicitly once a tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// The tick (s): one over the rate.
    pub step: f32,
    /// The longest stable position Verlet step (s); `None` for a mesh with no free node.
    pub safe_step: Option<f32>,
    /// The stiffest probe coupling (N/m) stable at `step` with a damper of
    /// [`COUPLING_DAMPING`] (`stability::max_coupling_stiffness`); 0 or less when none is.
    pub ceiling: f32,
    /// Nodes in the boundary's widest reaction patch: the least `G` of a `Probe<G>` that
    /// touches the surface (`Boundary::widest_patch`).
    pub widest_patch: usize,
}

impl Fit {
    /// Whether the mesh steps stably at the rate and takes some coupling there.
    pub fn runs(&self) -> bool {
        self.safe_step.is_some_and(|h| h >= self.step) && self.ceiling > 0.0
    }
}

/// How `m` fits a loop at `rate` (Hz, finite and above 0): its safe step, the coupling
/// ceiling at that step, and the probe its surface needs.
pub fn fit(m: &BakeModel, rate: f32) -> Result<Fit, springmesh::Error> {
    let step = 1.0 / rate;
    let safe_step = m.clone().safe_step(&PositionVerlet);
    let mesh = m.mesh();
    let mut scratch: Box<State<8192>> = Box::default();
    scratch.reset(&mesh)?;
    let ceiling = stability::max_coupling_stiffness(&mesh, &mut scratch, step, COUPLING_DAMPING);
    let (triangles, neighbours) = boundary(m)?;
    let widest_patch = Boundary::new(&triangles, &neighbours, &mesh)?.widest_patch();
    Ok(Fit {
        step,
        safe_step,
        ceiling,
        widest_patch,
    })
}

/// Table sizes (bytes) in flash: positions, masses, inverse masses, springs, tetrahedra,
/// boundary (12 bytes a triangle: its corners and its neighbours; 0 if it does not close).
pub fn table_bytes(m: &BakeModel) -> [usize; 6] {
    [
        12 * m.node_count(),
        4 * m.node_count(),
        4 * m.node_count(),
        16 * m.spring_count(),
        std::mem::size_of_val(m.tetrahedra()) + std::mem::size_of_val(m.mesh().volume_terms()),
        boundary(m).map_or(0, |(t, _)| 12 * t.len()),
    ]
}

/// Boundary triangles (node indices wound outward) and their neighbours across their edges.
pub type Triangles = (Vec<[u16; 3]>, Vec<[u16; 3]>);

/// The boundary of `m`'s tetrahedra (`contact::BoundaryBuffer::from_tetrahedra`).
pub fn boundary(m: &BakeModel) -> Result<Triangles, springmesh::Error> {
    let nodes: Vec<[f32; 3]> = m.rest_positions().iter().map(|p| [p.x, p.y, p.z]).collect();
    let tets: Vec<[u16; 4]> = m.tetrahedra().iter().map(|t| t.nodes()).collect();
    let mut out: Box<springmesh::contact::BoundaryBuffer<16_384>> = Box::default();
    springmesh::mesh::TetSource::boundary(
        &springmesh::mesh::TetMesh {
            nodes: &nodes,
            tetrahedra: &tets,
        },
        &mut *out,
    )?;
    let b = out.boundary(&m.mesh())?;
    Ok((b.triangles().to_vec(), b.neighbours().to_vec()))
}

/// The Rust source of the baked tables of `m`, headed by `provenance` (comment lines), with
/// its boundary (refused if its tetrahedra's faces do not close).
pub fn source(m: &BakeModel, provenance: &str) -> Result<String, springmesh::Error> {
    let (triangles, neighbours) = boundary(m)?;
    let mut s = String::new();
    for l in provenance.lines() {
        let _ = writeln!(s, "// {l}");
    }
    let _ = writeln!(
        s,
        "// Floats are written as their bits, so the tables are exactly what the baker computed.\n// A firmware may use only some tables (the boundary only for surface contact): those it\n// need not use allow dead code, so that the module also works through `include!`."
    );
    let _ = writeln!(
        s,
        "\nuse springmesh::mesh::BakedMesh;\n{}use springmesh::{{Spring, Tetrahedron, Vec3}};\n",
        if m.mesh().has_volume_terms() {
            "use springmesh::volume::VolumeTerm;\n"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "/// Nodes of the baked mesh.\n#[allow(dead_code)]\npub const NODES: usize = {};",
        m.node_count()
    );
    let _ = writeln!(
        s,
        "/// Springs of the baked mesh.\n#[allow(dead_code)]\npub const SPRINGS: usize = {};",
        m.spring_count()
    );
    let _ = writeln!(
        s,
        "/// Tetrahedra of the baked mesh.\n#[allow(dead_code)]\npub const TETRAHEDRA: usize = {};",
        m.tetrahedra().len()
    );
    let _ = writeln!(
        s,
        "/// Boundary triangles of the baked mesh.\n#[allow(dead_code)]\npub const TRIANGLES: usize = {};\n",
        triangles.len()
    );
    let _ = writeln!(
        s,
        "const fn f(bits: u32) -> f32 {{\n    f32::from_bits(bits)\n}}\n"
    );
    let _ = writeln!(
        s,
        "/// Rest positions (m).\npub static POSITIONS: [Vec3; NODES] = ["
    );
    for p in m.rest_positions() {
        let _ = writeln!(s, "    Vec3::new({}, {}, {}),", f(p.x), f(p.y), f(p.z));
    }
    let _ = writeln!(
        s,
        "];\n\n/// Masses (kg).\npub static MASSES: [f32; NODES] = ["
    );
    for x in m.masses() {
        let _ = writeln!(s, "    {},", f(*x));
    }
    let _ = writeln!(s, "];\n\n/// Inverse masses (1/kg), 0 where pinned.\npub static INVERSE_MASSES: [f32; NODES] = [");
    for x in m.inverse_masses() {
        let _ = writeln!(s, "    {},", f(*x));
    }
    let _ = writeln!(s, "];\n\n/// Springs: nodes, rest length (m), stiffness (N/m), damping (N s/m).\npub static SPRING_TABLE: [Spring; SPRINGS] = [");
    for sp in m.springs() {
        let _ = writeln!(
            s,
            "    Spring::new({}, {}, {}, {}, {}),",
            sp.i(),
            sp.j(),
            f(sp.rest_length()),
            f(sp.stiffness()),
            f(sp.damping())
        );
    }
    let _ = writeln!(s, "];\n\n/// Tetrahedra: nodes and rest volume (m^3).\npub static TETRAHEDRON_TABLE: [Tetrahedron; TETRAHEDRA] = [");
    for t in m.tetrahedra() {
        let n = t.nodes();
        let _ = writeln!(
            s,
            "    Tetrahedron::new([{}, {}, {}, {}], {}),",
            n[0],
            n[1],
            n[2],
            n[3],
            f(t.rest_volume())
        );
    }
    let terms = m.mesh().volume_terms().to_vec();
    let volume = if terms.is_empty() {
        "&[]"
    } else {
        let _ = writeln!(s, "];\n\n/// Volume terms: stiffness (Pa) and damping (Pa s), one a tetrahedron.\npub static VOLUME_TABLE: [VolumeTerm; TETRAHEDRA] = [");
        for v in &terms {
            let _ = writeln!(
                s,
                "    VolumeTerm::new({}, {}),",
                f(v.stiffness),
                f(v.damping)
            );
        }
        "&VOLUME_TABLE"
    };
    let _ = writeln!(s, "];\n\n/// Boundary triangles, node indices wound outward (`contact::Boundary`).\n#[allow(dead_code)]\npub static BOUNDARY: [[u16; 3]; TRIANGLES] = [");
    for t in &triangles {
        let _ = writeln!(s, "    [{}, {}, {}],", t[0], t[1], t[2]);
    }
    let _ = writeln!(s, "];\n\n/// Each boundary triangle's neighbours across its edges (edge e from corner e to e + 1).\n#[allow(dead_code)]\npub static BOUNDARY_NEIGHBOURS: [[u16; 3]; TRIANGLES] = [");
    for t in &neighbours {
        let _ = writeln!(s, "    [{}, {}, {}],", t[0], t[1], t[2]);
    }
    let _ = writeln!(s, "];\n\n/// The baked mesh: `MESH.mesh()` checks the tables and lends them to the integrators.");
    let _ = writeln!(s, "pub static MESH: BakedMesh<'static> = BakedMesh {{\n    positions: &POSITIONS,\n    masses: &MASSES,\n    inverse_masses: &INVERSE_MASSES,\n    springs: &SPRING_TABLE,\n    tetrahedra: &TETRAHEDRON_TABLE,\n    volume_terms: {volume},\n}};");
    Ok(s)
}
