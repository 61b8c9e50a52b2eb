//! Bakes a tetrahedral mesh file and a material into a Rust source file of `static` tables.
//!
//! ```text
//! bake (--tetgen BASE | --gmsh FILE.msh) --material liver|gallbladder|E,RHO \
//!     [--poissons-ratio NU] [--pin-x-below X] [--pin-y-below Y] [--pin-z-below Z] \
//!     [--pin-group NAME]... [--scale S] [--rate HZ] [--force] [--no-reorder] --out FILE.rs
//! ```
//! `BASE` names `BASE.node` and `BASE.ele`; `E` in Pa, `RHO` in kg/m^3, `X`, `Y` and `Z` in m.
//! A body outside 1 mm to 1 m across is refused unless `--force`: its file is most likely in
//! other units (`--scale 0.001` for mm). Prints the counts, the bounding box, the mass, the
//! stable step, the bandwidth and the host step time before and after reordering, the size
//! of each table in flash, and whether the mesh runs at `--rate` (1 kHz by default): the
//! coupling ceiling there and the `Probe<G>` its surface needs, with a warning naming the
//! levers when it does not.

use clap::Parser;
use springmesh::{Material, PositionVerlet};
use springmesh_bake::bake;
use springmesh_bake::import::{self, Imported, Limits};
use std::path::PathBuf;
use std::time::Instant;

/// Bakes a tetrahedral mesh and a material into `static` tables for firmware.
#[derive(Parser)]
#[command(version)]
struct Args {
    /// TetGen mesh: BASE names BASE.node and BASE.ele.
    #[arg(
        long,
        value_name = "BASE",
        conflicts_with = "gmsh",
        required_unless_present = "gmsh"
    )]
    tetgen: Option<String>,
    /// gmsh 4.1 mesh file (.msh).
    #[arg(long, value_name = "FILE.msh")]
    gmsh: Option<PathBuf>,
    /// Tissue: liver, gallbladder, or E,RHO (Pa, kg/m^3).
    #[arg(long, value_parser = parse_material)]
    material: Material,
    /// Poisson's ratio: gives every tetrahedron a volume term, set from the mesh's relaxed
    /// response (`homogenize`); without it, the paper's springs alone.
    #[arg(long, value_name = "NU")]
    poissons_ratio: Option<f32>,
    /// Pin every node whose x (m) is below this.
    #[arg(long, value_name = "X", allow_negative_numbers = true, default_value_t = f32::NEG_INFINITY)]
    pin_x_below: f32,
    /// Pin every node whose y (m) is below this.
    #[arg(long, value_name = "Y", allow_negative_numbers = true, default_value_t = f32::NEG_INFINITY)]
    pin_y_below: f32,
    /// Pin every node whose z (m) is below this.
    #[arg(long, value_name = "Z", allow_negative_numbers = true, default_value_t = f32::NEG_INFINITY)]
    pin_z_below: f32,
    /// Pin every node of the gmsh physical group of this name (or tag), such as a Physical
    /// Surface where the organ is held; may be given more than once.
    #[arg(long, value_name = "NAME")]
    pin_group: Vec<String>,
    /// Multiply the file's coordinates by this to get metres (0.001 for a file in mm); the
    /// pins are in metres, after it.
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    scale: f32,
    /// Bake a body larger than 1 m or smaller than 1 mm across, which is refused otherwise
    /// (its file is most likely in other units: see --scale).
    #[arg(long)]
    force: bool,
    /// The haptic loop's rate (Hz) the mesh is checked against: one explicit step a tick.
    #[arg(long, value_name = "HZ", default_value_t = 1000.0)]
    rate: f32,
    /// Keep the file's node order (no reverse Cuthill-McKee).
    #[arg(long)]
    no_reorder: bool,
    /// The Rust source file to write.
    #[arg(long, value_name = "FILE.rs")]
    out: PathBuf,
}

fn parse_material(s: &str) -> Result<Material, String> {
    match s {
        "liver" => Ok(Material::LIVER),
        "gallbladder" => Ok(Material::GALLBLADDER),
        other => {
            let want = "a preset (liver, gallbladder) or E,RHO (Pa, kg/m^3)";
            let v: Vec<f32> = other
                .split(',')
                .map(|x| x.trim().parse::<f32>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("{other:?} is not {want}"))?;
            let [e, rho] = v[..] else {
                return Err(format!("{other:?} is not {want}"));
            };
            let m = Material {
                youngs_modulus: e,
                density: rho,
                ..Material::LIVER
            };
            m.validate().map_err(|e| format!("{other:?}: {e}"))?;
            Ok(m)
        }
    }
}

fn fail(what: impl std::fmt::Display) -> ! {
    eprintln!("bake: {what}");
    std::process::exit(1)
}

/// Median wall time (s) of one position Verlet step over 5 runs of 500 steps; `None` when
/// the mesh has no safe step or a step fails (it is then not timed).
fn step_time(m: &bake::BakeModel) -> Option<f64> {
    let mut times = Vec::new();
    for _ in 0..5 {
        let mut w = Box::new(m.clone());
        let dt = 0.5 * w.safe_step(&PositionVerlet)?;
        let t = Instant::now();
        for _ in 0..500 {
            w.step(&mut PositionVerlet, dt).ok()?;
        }
        times.push(t.elapsed().as_secs_f64() / 500.0);
    }
    times.sort_by(f64::total_cmp);
    times.get(2).copied()
}

/// The pinned nodes as the provenance line states them: `nodes with z < Z m`, `nodes in
/// physical group "held"`, ...
fn pinned_rule(p: &bake::Pins, groups: &[String]) -> String {
    let rules: Vec<String> = [("x", p.x_below), ("y", p.y_below), ("z", p.z_below)]
        .iter()
        .filter(|(_, v)| v.is_finite())
        .map(|(axis, v)| format!("nodes with {axis} < {v} m"))
        .chain(
            groups
                .iter()
                .map(|g| format!("nodes in physical group {g:?}")),
        )
        .collect();
    if rules.is_empty() {
        "no node".into()
    } else {
        rules.join(" or ")
    }
}

/// The smallest and largest corner (m) of the nodes' bounding box.
fn bounds(nodes: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    nodes.iter().fold(
        ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])],
                [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])],
            )
        },
    )
}

/// The sizes a body in metres is taken to be, across its bounding box (m).
const SIZE_RANGE: (f32, f32) = (1.0e-3, 1.0);

/// The stack (bytes) the bake runs on: the model it times is cloned there, megabytes in a
/// build without optimisation.
const STACK: usize = 256 << 20;

fn main() {
    let baker = std::thread::Builder::new()
        .name("bake".into())
        .stack_size(STACK)
        .spawn(bake_it)
        .unwrap_or_else(|e| fail(format!("no thread for the bake: {e}")));
    if baker.join().is_err() {
        fail("the bake failed: a bug, please report it with the command line");
    }
}

fn bake_it() {
    let raw: Vec<String> = std::env::args().skip(1).collect();
    let args: Args = springmesh_bake::parse_args();
    let material = match args.poissons_ratio {
        Some(nu) => args.material.with_poissons_ratio(nu).with_volume_term(),
        None => args.material,
    };
    material.validate().unwrap_or_else(|e| fail(e));
    let out = args.out;
    let mut pins = bake::Pins {
        x_below: args.pin_x_below,
        y_below: args.pin_y_below,
        z_below: args.pin_z_below,
        at: Vec::new(),
    };
    if !(args.rate.is_finite() && args.rate > 0.0) {
        fail(format!(
            "--rate {}: must be a positive number of Hz",
            args.rate
        ));
    }
    if !(args.scale.is_finite() && args.scale > 0.0) {
        fail(format!("--scale {}: must be a positive number", args.scale));
    }
    let (mut mesh, source): (Imported, String) = match (&args.tetgen, &args.gmsh) {
        (Some(base), _) => {
            let (n, e) = (
                PathBuf::from(format!("{base}.node")),
                PathBuf::from(format!("{base}.ele")),
            );
            (
                import::read_tetgen(&n, &e, Limits::default()).unwrap_or_else(|e| fail(e)),
                format!("TetGen {base}.node / .ele"),
            )
        }
        (None, Some(file)) => (
            import::read_gmsh(file, Limits::default()).unwrap_or_else(|e| fail(e)),
            format!("gmsh {}", file.display()),
        ),
        (None, None) => fail("give --tetgen or --gmsh"),
    };
    if args.gmsh.is_none() && !args.pin_group.is_empty() {
        fail("--pin-group needs --gmsh: a TetGen mesh has no physical groups");
    }
    if let (Some(file), false) = (&args.gmsh, args.pin_group.is_empty()) {
        let groups = import::read_gmsh_groups(file).unwrap_or_else(|e| fail(e));
        for want in &args.pin_group {
            let named = |g: &&import::PhysicalGroup| {
                g.name.as_deref() == Some(want.as_str()) || g.tag.to_string() == *want
            };
            let Some(group) = groups.iter().find(named) else {
                let known: Vec<String> = groups.iter().map(|g| g.to_string()).collect();
                fail(format!(
                    "--pin-group {want:?}: {} has no such physical group ({})",
                    file.display(),
                    if known.is_empty() {
                        "it has none".to_string()
                    } else {
                        format!("it has {}", known.join(", "))
                    }
                ))
            };
            pins.at
                .extend(group.nodes.iter().map(|p| p.map(|c| c * args.scale)));
        }
    }
    for p in &mut mesh.nodes {
        *p = p.map(|c| c * args.scale);
    }
    let (lo, hi) = bounds(&mesh.nodes);
    let extent = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let across = extent[0].max(extent[1]).max(extent[2]);
    let size = format!("{:.4} x {:.4} x {:.4} m", extent[0], extent[1], extent[2]);
    if !args.force && !(SIZE_RANGE.0..=SIZE_RANGE.1).contains(&across) {
        fail(format!(
            "the body is {size} across, outside {} to {} m: if the file is in mm give --scale 0.001 (or --scale to metres from its units), or --force to bake it as it is",
            SIZE_RANGE.0, SIZE_RANGE.1
        ));
    }
    let reorder = !args.no_reorder;
    let reordered = if reorder {
        import::reverse_cuthill_mckee(&mesh)
    } else {
        mesh.clone()
    };
    let before =
        bake::build(&mesh, &material, &pins).unwrap_or_else(|e| fail(format!("build failed: {e}")));
    let model = bake::build(&reordered, &material, &pins)
        .unwrap_or_else(|e| fail(format!("build failed: {e}")));
    let pinned = (0..model.node_count() as u16)
        .filter(|&i| model.is_pinned(i))
        .count();
    if pinned == model.node_count() {
        fail(format!(
            "every one of the {pinned} nodes is pinned ({}): nothing would move; pin a part of the body",
            pinned_rule(&pins, &args.pin_group)
        ));
    }
    if pinned == 0 {
        eprintln!("bake: warning: no node is pinned: the body is free, and a probe pushes it away; pin with --pin-x-below, --pin-y-below, --pin-z-below or --pin-group");
    }
    let provenance = format!(
        "Baked by `bake {}`: do not edit.\nSource: {source}; {} nodes, {} tetrahedra ({} reoriented on import), {}.\nMaterial: {material:?}; {} pinned.",
        raw.join(" "),
        mesh.nodes.len(),
        mesh.tetrahedra.len(),
        mesh.reoriented.len(),
        if reorder { "reordered by reverse Cuthill-McKee" } else { "in file order" },
        pinned_rule(&pins, &args.pin_group),
    );
    let text = bake::source(&model, &provenance)
        .unwrap_or_else(|e| fail(format!("the mesh's boundary: {e}")));
    // Written beside it and renamed: a failed write leaves no half file behind.
    let part = out.with_extension("rs.part");
    std::fs::write(&part, text)
        .and_then(|()| std::fs::rename(&part, &out))
        .unwrap_or_else(|e| {
            let _ = std::fs::remove_file(&part);
            fail(format!("{}: {e}", out.display()))
        });
    println!(
        "{} nodes, {} springs, {} tetrahedra, {} pinned, {} reoriented on import",
        model.node_count(),
        model.spring_count(),
        model.tetrahedra().len(),
        pinned,
        mesh.reoriented.len()
    );
    println!(
        "bandwidth (largest |i - j| of a spring): {} in file order, {} after reordering",
        import::bandwidth(&mesh),
        import::bandwidth(&reordered)
    );
    match (step_time(&before), step_time(&model)) {
        (Some(a), Some(b)) => println!("host position Verlet step: {:.2} us in file order, {:.2} us after reordering (median of 5 x 500 steps)", a * 1e6, b * 1e6),
        _ => println!("host position Verlet step: not timed (the mesh has no safe step)"),
    }
    let mass: f64 = model.masses().iter().map(|&m| m as f64).sum();
    let fit =
        bake::fit(&model, args.rate).unwrap_or_else(|e| fail(format!("the mesh's boundary: {e}")));
    println!(
        "bounding box {size}, from ({}, {}, {}) m; mass {mass:.4} kg; stable position Verlet step {}",
        lo[0],
        lo[1],
        lo[2],
        fit.safe_step.map_or("none (the mesh is rigid or too stiff for f32)".to_string(), |h| format!("{:.1} us", h * 1e6))
    );
    let b = bake::table_bytes(&model);
    println!("flash: positions {} B, masses {} B, inverse masses {} B, springs {} B, tetrahedra {} B, boundary {} B; {} B in all", b[0], b[1], b[2], b[3], b[4], b[5], b.iter().sum::<usize>());
    report_fit(&fit, args.rate);
    println!("wrote {}", out.display());
}

/// What the mesh needs at the rate, and a warning naming the levers when it cannot run there.
fn report_fit(fit: &bake::Fit, rate: f32) {
    let us = |h: f32| format!("{:.1} us", h * 1e6);
    println!(
        "at {rate} Hz (a {} tick): safe step {}, coupling ceiling {}, widest contact patch {} nodes: declare Probe<{}> for surface contact",
        us(fit.step),
        fit.safe_step.map_or("none".to_string(), us),
        if fit.ceiling > 0.0 {
            format!("{:.1} N/m (damper {} N s/m)", fit.ceiling, bake::COUPLING_DAMPING)
        } else {
            "none".to_string()
        },
        fit.widest_patch,
        fit.widest_patch.max(3),
    );
    if !fit.runs() {
        let why = match fit.safe_step {
            Some(h) if h < fit.step => format!(
                "its safe step {} is shorter than the {} tick",
                us(h),
                us(fit.step)
            ),
            Some(_) => format!("no coupling is stable at a {} step", us(fit.step)),
            None => "it has no free node".to_string(),
        };
        eprintln!("bake: warning: the mesh cannot run at {rate} Hz: {why}; the levers: a coarser mesh (longer edges), a softer --material, a lower --rate, or an implicit integrator (springmesh::ImplicitEuler, stable at any step, at the cost of added damping)");
    }
}
