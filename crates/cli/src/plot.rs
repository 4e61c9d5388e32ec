//! Charts as SVG (plotters): the experiments' grouped bars, and the pieces the suite's
//! charts share with them.

use plotters::prelude::*;
use rdw_core::Error;
use std::path::Path;

/// The error of drawing the chart `name` (a file name, for the message).
pub fn draw_err(name: &str) -> impl Fn(String) -> Error + '_ {
    move |e| Error::invalid("out", format!("cannot draw {name}: {e}"))
}

/// The x label at `x` of a chart with one group of bars per category (category i spans
/// i..i + 1, ticks fall every half): the category's name at its middle, nothing elsewhere.
pub fn category_label(categories: &[String], x: f64) -> String {
    let i = x.floor() as usize;
    if (x - i as f64 - 0.5).abs() < 0.26 {
        categories.get(i).cloned().unwrap_or_default()
    } else {
        String::new()
    }
}

/// A grouped bar chart as SVG text: one group per category, one bar per series. `path` is
/// where it will go (for messages); the caller writes it with the other outputs.
pub fn grouped_bars(
    path: &Path,
    title: &str,
    categories: &[&str],
    x_label: &str,
    series: &[(String, Vec<f64>)],
) -> Result<String, Error> {
    let name = path.display().to_string();
    let err = draw_err(&name);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 540)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let max = series
            .iter()
            .flat_map(|s| s.1.iter().copied())
            .fold(0.0f64, f64::max)
            * 1.15;
        let n = categories.len() as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..n, 0.0..max.max(1.0))
            .map_err(|e| err(e.to_string()))?;
        let cats: Vec<String> = categories.iter().map(|c| c.to_string()).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(categories.len() * 2 + 1)
            .x_label_formatter(&|x| category_label(&cats, *x))
            .x_desc(x_label)
            .y_desc("resets")
            .y_label_formatter(&|y| format!("{y:.0}"))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let k = series.len().max(1) as f64;
        let width = 0.8 / k;
        for (si, (name, values)) in series.iter().enumerate() {
            let color = Palette99::pick(si).to_rgba();
            chart
                .draw_series(values.iter().enumerate().map(|(ci, v)| {
                    let x0 = ci as f64 + 0.1 + si as f64 * width;
                    Rectangle::new([(x0, 0.0), (x0 + width * 0.92, *v)], color.filled())
                }))
                .map_err(|e| err(e.to_string()))?
                .label(name.clone())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.filled())
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(svg)
}
