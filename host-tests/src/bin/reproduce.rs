//! Reproduces the seed paper's tables 2.2.1 to 2.2.3 and figures 2 to 4 with the kernel, beside
//! the paper's own numbers, and writes a report marking each of its claims held or not held.
//!
//! `cargo run --release -p springmesh-host-tests --bin reproduce [-- --out DIR]`
//! (default `out/reproduce` under the folder it runs in).

use indicatif::{ProgressBar, ProgressStyle};
use springmesh::{ImplicitEuler, NewtonSettings, NewtonStart, Termination, Vec3};
use springmesh_host_tests::experiments::{self, Method};
use springmesh_host_tests::scenario::{self, *};
use springmesh_host_tests::table::Table;
use springmesh_host_tests::{reference, svg};
use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::time::Instant;

const COLORS: [&str; 7] = [
    "#d62728", "#ff7f0e", "#1f77b4", "#17becf", "#2ca02c", "#9467bd", "#8c564b",
];

/// Reproduces the paper's tables 2.2.1 to 2.2.3 and figures with the kernel, and writes a
/// report marking each of its claims held or not held.
#[derive(clap::Parser)]
#[command(version)]
struct Args {
    /// Folder for the tables, figures and report (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/reproduce")]
    out: PathBuf,
}

/// A progress bar on a terminal; elsewhere (CI, a pipe) nothing until [`done`] prints a line.
fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{prefix:>28} [{bar:30}] {pos}/{len} {elapsed}")
            .unwrap()
            .progress_chars("=> "),
    );
    pb.set_prefix(what.to_string());
    pb
}

/// Ends a stage: clears the bar, or prints a plain line when stderr is not a terminal.
fn done(pb: &ProgressBar) {
    pb.finish_and_clear();
    if !std::io::stderr().is_terminal() {
        eprintln!(
            "{}: done in {:.1} s",
            pb.prefix(),
            pb.elapsed().as_secs_f64()
        );
    }
}

/// Static positions of the figure mesh under `force` (N) at `node`, by implicit Euler run to
/// rest (its numerical damping makes it a static solver at long steps).
fn settled(node: u16, force: f32) -> Box<experiments::Sheet> {
    let mesh = scenario::figure_mesh();
    let mut m = experiments::build(&mesh);
    m.set_force(node, Vec3::new(0.0, -force, 0.0)).unwrap();
    let settings = NewtonSettings {
        newton_iterations: 10,
        cg_iterations: 400,
        tolerance: 1.0e-8,
        termination: Termination::Tolerance,
        start: NewtonStart::Prediction,
    };
    let mut ie: Box<ImplicitEuler<{ experiments::NODES }>> =
        Box::new(ImplicitEuler::with_settings(settings).unwrap());
    for _ in 0..60 {
        m.step(&mut *ie, 0.05).unwrap();
    }
    m
}

/// Figure 2 panel: the mesh with displacements drawn `exaggerate` times, coloured by the
/// true displacement.
fn mesh_figure(title: &str, m: &experiments::Sheet, exaggerate: f64, max_mm: f64) -> String {
    let nodes: Vec<(f64, f64)> = m
        .positions()
        .iter()
        .zip(m.rest_positions())
        .map(|(p, r)| {
            (
                r.x as f64 + exaggerate * (p.x - r.x) as f64,
                r.y as f64 + exaggerate * (p.y - r.y) as f64,
            )
        })
        .collect();
    let disp: Vec<f64> = (0..m.node_count())
        .map(|i| m.displacement(i as u16) as f64 * 1e3)
        .collect();
    let springs: Vec<(usize, usize)> = m
        .springs()
        .iter()
        .map(|s| (s.i() as usize, s.j() as usize))
        .collect();
    let pinned: Vec<usize> = (0..m.node_count())
        .filter(|&i| m.is_pinned(i as u16))
        .collect();
    svg::mesh(
        title,
        &nodes,
        &disp,
        &springs,
        &pinned,
        max_mm,
        (-0.005, 0.1, -0.03, 0.05),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    let out = springmesh_host_tests::parse_args::<Args>().out;
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("reproduce: {}: {e} (--out names a folder)", out.display());
        std::process::exit(1);
    }
    let seed_time = reference::computation_time()?;
    let seed_step = reference::time_step()?;
    let seed_error = reference::deformation_error()?;

    // Table 2.2.1.
    let pb = bar(
        (TIMING_GRIDS.len() * Method::ALL.len()) as u64,
        "table 2.2.1 (timing)",
    );
    let timing = experiments::computation_time(|| pb.inc(1));
    done(&pb);
    let names: Vec<String> = Method::ALL
        .iter()
        .map(|m| format!("{}_s", m.name()))
        .collect();
    let mut header = vec!["points", "springs", "dt_us"];
    header.extend(names.iter().map(String::as_str));
    header.extend([
        "seed_euler_s",
        "seed_verlet_s",
        "seed_verlet_over_euler",
        "ours_stormer_over_explicit_euler",
    ]);
    let mut table = Table::new(
        &format!("Wall time (s) of {TIMING_STEPS} steps per method; seed columns in s, its step count unknown."),
        &header,
    );
    for (row, seed) in timing.iter().zip(&seed_time) {
        let mut fields = vec![
            row.points.to_string(),
            row.springs.to_string(),
            format!("{:.3}", row.dt * 1e6),
        ];
        fields.extend(row.seconds.iter().map(|s| format!("{s:.5}")));
        fields.extend([
            seed.1.to_string(),
            seed.2.to_string(),
            format!("{:.3}", seed.2 / seed.1),
            format!("{:.3}", row.seconds[2] / row.seconds[0]),
        ]);
        table.row(&fields);
    }
    table.write(&out.join("table_2_2_1_computation_time.csv"))?;

    // Table 2.2.2.
    let pb = bar(Method::ALL.len() as u64, "table 2.2.2 (steps)");
    let step_ref = experiments::step_reference();
    let steps = experiments::largest_steps(&step_ref, || pb.inc(1));
    done(&pb);
    let mut table = Table::new(
        "Largest usable step by bisection (see report.md for the meaning of usable); seed columns beside.",
        &[
            "method",
            "time_step_ms",
            "comp_time_per_step_us",
            "comp_time_per_simulated_s_ms",
            "next_step_failed_by",
            "seed_time_step_ms",
            "seed_comp_time_ms",
        ],
    );
    for row in &steps {
        let seed = row.method.seed_row(&seed_step);
        table.row(&[
            row.method.name().to_string(),
            format!("{:.4}", row.dt * 1e3),
            format!("{:.3}", row.seconds_per_step * 1e6),
            format!("{:.3}", row.seconds_per_second * 1e3),
            format!("{:?}", row.failure),
            seed.map_or(String::new(), |s| s.1.to_string()),
            seed.map_or(String::new(), |s| s.2.to_string()),
        ]);
    }
    table.write(&out.join("table_2_2_2_time_step.csv"))?;

    // Table 2.2.3.
    let pb = bar((FORCES.len() * 2) as u64, "table 2.2.3 (deformation)");
    let errors = experiments::deformation_error(|| pb.inc(1));
    done(&pb);
    let error_dt = experiments::error_step();
    let mut table = Table::new(
        "Deformation error (mm): displacement left after release (the seed's definition), and distance from a converged reference.",
        &[
            "force_n",
            "euler_residual_mm",
            "verlet_residual_mm",
            "euler_vs_reference_mm",
            "verlet_vs_reference_mm",
            "seed_euler_mm",
            "seed_verlet_mm",
        ],
    );
    for (row, seed) in errors.iter().zip(&seed_error) {
        table.row(&[
            row.force.to_string(),
            format!("{:.4}", row.residual_mm[0]),
            format!("{:.4}", row.residual_mm[1]),
            format!("{:.5}", row.reference_mm[0]),
            format!("{:.5}", row.reference_mm[1]),
            seed.1.to_string(),
            seed.2.to_string(),
        ]);
    }
    table.write(&out.join("table_2_2_3_deformation_error.csv"))?;

    // Figure 5 data: where each method goes unstable.
    let pb = bar(Method::ALL.len() as u64, "figure 5 (stability sweep)");
    let sweep = experiments::stability_sweep(&step_ref, || pb.inc(1));
    done(&pb);

    // Figures.
    let pb = bar(6, "figures");
    let fig_mesh = scenario::figure_mesh();
    let rest = experiments::build(&fig_mesh);
    let middle = settled(fig_mesh.middle().unwrap(), FIGURE_FORCE);
    let corner_node = fig_mesh.node(1, fig_mesh.rows - 1).unwrap();
    let corner = settled(corner_node, FIGURE_FORCE);
    let max_mm = middle.max_displacement().max(corner.max_displacement()) as f64 * 1e3;
    let ex = 5.0;
    let figs = [
        (
            "figure_2a_rest.svg",
            mesh_figure(
                "Figure 2 (a): the square mesh at rest, left edge pinned",
                &rest,
                ex,
                max_mm,
            ),
        ),
        (
            "figure_2b_middle.svg",
            mesh_figure(
                &format!("Figure 2 (b): {FIGURE_FORCE} N at the middle (displacement drawn {ex}x)"),
                &middle,
                ex,
                max_mm,
            ),
        ),
        (
            "figure_2c_left_corner.svg",
            mesh_figure(
                &format!("Figure 2 (c): {FIGURE_FORCE} N at the left corner (drawn {ex}x)"),
                &corner,
                ex,
                max_mm,
            ),
        ),
    ];
    for (name, text) in &figs {
        std::fs::write(out.join(name), text)?;
        pb.inc(1);
    }
    let fig3 = svg::LinePlot {
        title: "Figure 3: computation time against points".into(),
        x_label: "points".into(),
        y_label: format!("seconds (ours: {TIMING_STEPS} steps; seed: its runs)"),
        log_y: true,
        series: Method::ALL
            .iter()
            .enumerate()
            .map(|(k, m)| svg::Series {
                name: m.name().into(),
                points: timing
                    .iter()
                    .map(|r| (r.points as f64, r.seconds[k]))
                    .collect(),
                color: COLORS[k],
                dashed: false,
            })
            .chain([
                svg::Series {
                    name: "seed euler".into(),
                    points: seed_time.iter().map(|r| (r.0 as f64, r.1)).collect(),
                    color: "#000000",
                    dashed: true,
                },
                svg::Series {
                    name: "seed verlet".into(),
                    points: seed_time.iter().map(|r| (r.0 as f64, r.2)).collect(),
                    color: "#777777",
                    dashed: true,
                },
            ])
            .collect(),
    };
    std::fs::write(out.join("figure_3_computation_time.svg"), fig3.render())?;
    pb.inc(1);
    let fig4 = svg::LinePlot {
        title: "Figure 4: deformation error against force".into(),
        x_label: "force (N)".into(),
        y_label: "deformation error (mm)".into(),
        log_y: false,
        series: vec![
            svg::Series {
                name: "euler, left after release".into(),
                points: errors
                    .iter()
                    .map(|r| (r.force as f64, r.residual_mm[0] as f64))
                    .collect(),
                color: COLORS[0],
                dashed: false,
            },
            svg::Series {
                name: "verlet, left after release".into(),
                points: errors
                    .iter()
                    .map(|r| (r.force as f64, r.residual_mm[1] as f64))
                    .collect(),
                color: COLORS[2],
                dashed: false,
            },
            svg::Series {
                name: "euler, vs reference".into(),
                points: errors
                    .iter()
                    .map(|r| (r.force as f64, r.reference_mm[0] as f64))
                    .collect(),
                color: COLORS[1],
                dashed: false,
            },
            svg::Series {
                name: "verlet, vs reference".into(),
                points: errors
                    .iter()
                    .map(|r| (r.force as f64, r.reference_mm[1] as f64))
                    .collect(),
                color: COLORS[3],
                dashed: false,
            },
            svg::Series {
                name: "seed euler".into(),
                points: seed_error.iter().map(|r| (r.0, r.1)).collect(),
                color: "#000000",
                dashed: true,
            },
            svg::Series {
                name: "seed verlet".into(),
                points: seed_error.iter().map(|r| (r.0, r.2)).collect(),
                color: "#777777",
                dashed: true,
            },
        ],
    };
    std::fs::write(out.join("figure_4_deformation_error.svg"), fig4.render())?;
    pb.inc(1);
    let fig5 = svg::LinePlot {
        title: "Figure 5: energy gained against step (where each method goes unstable)".into(),
        x_label: "log10 of the step (ms)".into(),
        y_label: "largest energy rise / load work (1e3: diverged)".into(),
        log_y: true,
        series: sweep
            .iter()
            .enumerate()
            .map(|(k, (m, curve))| svg::Series {
                name: m.name().into(),
                points: curve.iter().map(|(dt, e)| (dt.log10(), *e)).collect(),
                color: COLORS[k],
                dashed: false,
            })
            .chain([svg::Series {
                name: "usable limit (1%)".into(),
                points: vec![
                    (-2.0, STEP_ENERGY_TOLERANCE as f64),
                    (2.0, STEP_ENERGY_TOLERANCE as f64),
                ],
                color: "#000000",
                dashed: true,
            }])
            .collect(),
    };
    std::fs::write(out.join("figure_5_stability.svg"), fig5.render())?;
    pb.inc(1);
    done(&pb);

    // Report.
    let report = springmesh_host_tests::report::write(&springmesh_host_tests::report::Inputs {
        timing: &timing,
        steps: &steps,
        errors: &errors,
        sweep: &sweep,
        seed_time: &seed_time,
        seed_step: &seed_step,
        seed_error: &seed_error,
        error_dt,
        u_static: step_ref.u_static.length(),
    });
    std::fs::write(out.join("report.md"), report)?;
    println!(
        "wrote 3 tables, 6 figures and report.md to {} in {:.1} s",
        out.display(),
        started.elapsed().as_secs_f64()
    );
    println!(
        "square mesh {}x{} ({} m apart), left edge pinned, {} N at the middle: the middle node moved {:.3} mm, the farthest node {:.3} mm",
        fig_mesh.columns,
        fig_mesh.rows,
        fig_mesh.spacing,
        FIGURE_FORCE,
        middle.displacement(fig_mesh.middle().unwrap()) * 1e3,
        middle.max_displacement() * 1e3
    );
    for row in &steps {
        println!(
            "largest usable step, {:>20}: {} ms",
            row.method.name(),
            if row.dt.is_nan() {
                "none".into()
            } else {
                format!("{:.4}", row.dt * 1e3)
            }
        );
    }
    Ok(())
}
