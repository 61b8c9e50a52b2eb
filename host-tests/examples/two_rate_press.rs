//! A press felt through the two rates: a slow press (5 mm/s, 6 mm deep) into the top of the
//! coarse lobe with the volume terms (nu 0.45) at 3.5 and 30 kPa, through a 2 kN/m coupling,
//! the mesh stepped implicitly at 10 ms. The two-rate loop's device force at 1 kHz (the local
//! contact model between mesh steps), the one-rate loop's (the device at the mesh's 100 Hz),
//! and the f64 static solve of the same mesh under the same contact every half millimetre.
//!
//! `cargo run --release -p springmesh-host-tests --example two_rate_press [OUT_DIR]` from the
//! repository root (default `docs/figures`): writes `two_rate_press.csv` and `.svg`.

use springmesh::{Tool, Vec3};
use springmesh_host_tests::equilibrium::Problem;
use springmesh_host_tests::multirate::TwoRate;
use springmesh_host_tests::surface::RADIUS;
use springmesh_host_tests::svg;
use springmesh_host_tests::table::Table;
use springmesh_host_tests::tissue::{settled, Press, SETTINGS};

const SPEED: f64 = 5e-3;
const DEPTH: f64 = 6e-3;
const GRAVITY: Vec3 = Vec3::new(0.0, 0.0, -9.81);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from("docs/figures"));
    std::fs::create_dir_all(&out)?;
    let mut table = Table::new(
        "A slow press (5 mm/s) into the top of the coarse lobe with the volume terms through 2 kN/m, the mesh at 10 ms: device force against depth below the settled surface.",
        &["tissue", "loop", "depth_mm", "force_n"],
    );
    let mut series = Vec::new();
    for (k, e) in [3.5e3f32, 30e3].into_iter().enumerate() {
        let lobe = settled(e, (2000.0, 0.0), 0.01);
        let (surface, _) = lobe
            .height(lobe.settled.positions(), (0.0, 0.0))
            .ok_or("off the lobe")?;
        let tool =
            |bottom: f64| Tool::new(Vec3::new(0.0, 0.0, (bottom + RADIUS as f64) as f32), RADIUS);
        let start = surface + 0.5e-3;
        let depth = |bottom: f64| (surface - bottom) * 1e3;
        let mut two: TwoRate = TwoRate::new(&lobe, SETTINGS, 10);
        let dt = two.dt() as f64;
        let (mut two_rate, mut reference) = (Vec::new(), Vec::new());
        let ticks = ((DEPTH + 0.5e-3) / (SPEED * dt)).round() as usize;
        for i in 0..=ticks {
            let bottom = start - i as f64 * SPEED * dt;
            let f = two.tick(tool(bottom))?;
            if i % 10 == 9 {
                two_rate.push((depth(bottom), f.length() as f64));
            }
            if i % 100 == 99 {
                let p = Problem::new(lobe.mesh, GRAVITY, Some(&two.press.coupling));
                reference.push((depth(bottom), p.push(&p.solve(two.press.state.positions()))));
            }
        }
        let mut one: Press = Press::new(&lobe, SETTINGS);
        let h = lobe.dt as f64;
        let one_rate: Vec<(f64, f64)> = (0..=((DEPTH + 0.5e-3) / (SPEED * h)).round() as usize)
            .map(|i| {
                let bottom = start - i as f64 * SPEED * h;
                one.step(tool(bottom))
                    .map(|f| (depth(bottom), f.length() as f64))
            })
            .collect::<Result<_, _>>()?;
        let tissue = format!("{} kPa", e / 1e3);
        for (name, points) in [
            ("two-rate", &two_rate),
            ("one-rate", &one_rate),
            ("static f64", &reference),
        ] {
            for (d, f) in points {
                table.row(&[
                    tissue.clone(),
                    name.to_string(),
                    format!("{d:.3}"),
                    format!("{f:.5}"),
                ]);
            }
        }
        let color = ["#1f77b4", "#d62728"][k];
        let light = ["#7fb3d9", "#eb9293"][k];
        series.push(svg::Series {
            name: format!("two-rate, {tissue}"),
            points: two_rate,
            color,
            dashed: false,
        });
        series.push(svg::Series {
            name: format!("one-rate, {tissue}"),
            points: one_rate,
            color: light,
            dashed: false,
        });
        series.push(svg::Series {
            name: format!("static, {tissue}"),
            points: reference,
            color,
            dashed: true,
        });
    }
    table.write(&out.join("two_rate_press.csv"))?;
    let plot = svg::LinePlot {
        title: "Mesh at 10 ms, device at 1 kHz (two-rate) or 100 Hz (one-rate)".into(),
        x_label: "tool depth below the settled surface (mm)".into(),
        y_label: "force on the device (N)".into(),
        log_y: false,
        series,
    };
    std::fs::write(out.join("two_rate_press.svg"), plot.render())?;
    println!("wrote two_rate_press.csv and .svg to {}", out.display());
    Ok(())
}
