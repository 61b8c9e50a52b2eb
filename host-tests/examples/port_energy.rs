//! The port energy of a light device let go of while pressed into the coarse lobe (the
//! passivity tests' set-up, `Rig::let_go`), with the passivity controller off and on: the
//! work the device has done on the virtual environment so far, measured on the device's true
//! motion, and the device's height.
//!
//! `cargo run --release -p springmesh-host-tests --example port_energy [OUT_DIR]` from the
//! repository root (default `docs/figures`): writes `port_energy.csv` and `.svg`.

use springmesh::port::Controller;
use springmesh_host_tests::device::{Rig, LET_GO_AT};
use springmesh_host_tests::surface::Lobe;
use springmesh_host_tests::svg;
use springmesh_host_tests::table::Table;

/// Ticks between plotted points.
const EVERY: usize = 10;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from("docs/figures"));
    std::fs::create_dir_all(&out)?;
    let lobe = Lobe::new();
    let dt = lobe.dt as f64;
    let mut table = Table::new(
        "A light device (0.05 kg, 0.001 N s/m, 2 ticks of delay) let go of at 1 s while pressed 4 mm into the coarse lobe: the port energy with the passivity controller off and on.",
        &["controller", "time_s", "energy_mj", "observed_mj", "height_mm"],
    );
    let mut series = Vec::new();
    for (controller, name, color) in [
        (Controller::Off, "controller off", "#d62728"),
        (Controller::On, "controller on", "#1f77b4"),
    ] {
        let (_, trace) = Rig::let_go(&lobe, controller);
        let mut points = Vec::new();
        for k in (0..trace.energy.len()).step_by(EVERY) {
            let t = k as f64 * dt;
            let (e, o) = (trace.energy[k] * 1e3, trace.observed[k] as f64 * 1e3);
            table.row(&[
                name.to_string(),
                format!("{t:.3}"),
                format!("{e:.6}"),
                format!("{o:.6}"),
                format!("{:.4}", trace.position[k][2] * 1e3),
            ]);
            points.push((t, e));
        }
        let lowest = trace.energy.iter().cloned().fold(f64::INFINITY, f64::min);
        println!("{name}: port energy at least {:.3e} J", lowest);
        series.push(svg::Series {
            name: name.into(),
            points,
            color,
            dashed: false,
        });
    }
    table.write(&out.join("port_energy.csv"))?;
    let plot = svg::LinePlot {
        title: format!("Device let go of at {LET_GO_AT} s: the port's energy"),
        x_label: "time (s)".into(),
        y_label: "work the device did on the environment (mJ)".into(),
        log_y: false,
        series,
    };
    std::fs::write(out.join("port_energy.svg"), plot.render())?;
    println!("wrote port_energy.csv and .svg to {}", out.display());
    Ok(())
}
