//! The learning curve as an SVG (plotters, SVG backend only).

use crate::ppo::Row;
use plotters::prelude::*;

/// A panel: its name and the value it plots.
type Series = (&'static str, fn(&Row) -> f64);

fn range(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    if lo > hi {
        (0.0, 1.0)
    } else if (hi - lo).abs() < 1e-12 {
        (lo - 1.0, hi + 1.0)
    } else {
        let pad = (hi - lo) * 0.05;
        (lo - pad, hi + pad)
    }
}

/// Episode reward (top) and resets per 100 m, or the policy's std for Pendulum (bottom),
/// against simulation steps. Rendered to a string, so the caller writes it with the other
/// outputs (through a temporary file and a rename, see `rdw_io`).
pub fn learning_curve(rows: &[Row], component: &str) -> Result<String, String> {
    let mut svg = String::new();
    let mut draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::with_string(&mut svg, (900, 640)).into_drawing_area();
        root.fill(&WHITE)?;
        let panels = root.split_evenly((2, 1));
        let x_max = rows.last().map(|r| r.steps as f64).unwrap_or(1.0).max(1.0);
        let bottom: Series = if component == "pendulum" {
            ("policy std", |r| r.std)
        } else {
            ("resets per 100 m", |r| r.resets_per_100m)
        };
        let series: [Series; 2] = [("episode reward", |r| r.episode_reward), bottom];
        for (area, (name, f)) in panels.iter().zip(series) {
            let (lo, hi) = range(rows.iter().map(f));
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{component}: {name}"), ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(32)
                .y_label_area_size(64)
                .build_cartesian_2d(0.0..x_max, lo..hi)?;
            chart
                .configure_mesh()
                .x_desc("simulation steps")
                .y_desc(name)
                .draw()?;
            chart.draw_series(LineSeries::new(
                rows.iter()
                    .map(|r| (r.steps as f64, f(r)))
                    .filter(|p| p.1.is_finite()),
                &BLUE,
            ))?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| format!("the learning-curve plot: {e}"))?;
    Ok(svg)
}
