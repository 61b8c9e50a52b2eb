//! The force-depth curve of a slow press (5 mm/s, 6 mm deep) into the top of the coarse lobe
//! with the haptic loop's settings, the lobe settled under gravity: the proxy's (surface
//! contact), the static f64 solve of the same mesh under the same contact, and the node
//! contact's (the nodes inside the tool's sphere), at the top's axis and between its nodes.
//!
//! `cargo run --release -p springmesh-host-tests --example proxy_press [OUT_DIR]` from the
//! repository root (default `docs/figures`): writes `proxy_force_depth.csv` and `.svg`.

use springmesh::{Integrator, PositionVerlet, Tool, Vec3};
use springmesh_host_tests::surface::{press, static_press, Lobe, RADIUS};
use springmesh_host_tests::svg;
use springmesh_host_tests::table::Table;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from("docs/figures"));
    std::fs::create_dir_all(&out)?;
    let lobe = Lobe::new();
    let mut table = Table::new(
        "A slow press (5 mm/s) into the coarse lobe's top: device force against depth below the settled surface.",
        &["point", "contact", "depth_mm", "force_n"],
    );
    let mut series = Vec::new();
    let colors = ["#1f77b4", "#d62728"];
    for (k, (name, at)) in [("top", (0.0, 0.0)), ("between nodes", (4.5e-3, 1.5e-3))]
        .into_iter()
        .enumerate()
    {
        let (surface, _) = lobe
            .height(lobe.settled.positions(), at)
            .ok_or("off the lobe")?;
        let depth = |bottom: f64| (surface - bottom) * 1e3;
        let proxy: Vec<(f64, f64)> = press(&lobe, at, surface + 5e-4, surface - 6e-3, 5e-3)
            .iter()
            .step_by(20)
            .map(|s| (depth(s.bottom), s.force.length() as f64))
            .collect();
        let reference: Vec<(f64, f64)> = (1..=24)
            .filter_map(|q| {
                let bottom = surface - q as f64 * 2.5e-4;
                static_press(&lobe, at, bottom).map(|f| (depth(bottom), f))
            })
            .collect();
        let nodes = node_press(&lobe, at, surface)
            .into_iter()
            .step_by(20)
            .map(|(b, f)| (depth(b), f))
            .collect::<Vec<_>>();
        for (contact, points) in [
            ("proxy", &proxy),
            ("static f64", &reference),
            ("nodes", &nodes),
        ] {
            for (d, f) in points {
                table.row(&[
                    name.to_string(),
                    contact.to_string(),
                    format!("{d:.3}"),
                    format!("{f:.5}"),
                ]);
            }
        }
        series.push(svg::Series {
            name: format!("proxy, {name}"),
            points: proxy,
            color: colors[k],
            dashed: false,
        });
        series.push(svg::Series {
            name: format!("static, {name}"),
            points: reference,
            color: colors[k],
            dashed: true,
        });
        series.push(svg::Series {
            name: format!("nodes, {name}"),
            points: nodes,
            color: ["#7fb3d9", "#eb9293"][k],
            dashed: false,
        });
    }
    table.write(&out.join("proxy_force_depth.csv"))?;
    let plot = svg::LinePlot {
        title: "Coarse lobe, slow press: force against depth".into(),
        x_label: "tool depth below the settled surface (mm)".into(),
        y_label: "force on the device (N)".into(),
        log_y: false,
        series,
    };
    std::fs::write(out.join("proxy_force_depth.svg"), plot.render())?;
    println!("wrote proxy_force_depth.csv and .svg to {}", out.display());
    Ok(())
}

/// The same press with the node contact: (the tool's lowest point (m), device force (N)).
fn node_press(lobe: &Lobe, at: (f64, f64), surface: f64) -> Vec<(f64, f64)> {
    let mut state = lobe.settled.clone();
    let mut probe = lobe.probe();
    let mut out = Vec::new();
    let ticks = (6.5e-3 / 5e-6) as usize;
    for k in 0..=ticks {
        let bottom = surface + 5e-4 - k as f64 * 5e-6;
        let tool = Tool::new(
            Vec3::new(at.0 as f32, at.1 as f32, (bottom + RADIUS as f64) as f32),
            RADIUS,
        );
        let f = probe.tick(&lobe.mesh, &state, tool).unwrap_or(Vec3::ZERO);
        if PositionVerlet
            .step(&lobe.mesh, &(&lobe.loads, &*probe), &mut state, lobe.dt)
            .is_err()
        {
            break;
        }
        out.push((bottom, f.length() as f64));
    }
    out
}
