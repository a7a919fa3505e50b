//! CSV tables and PNG line plots for benchmarks and reports: the one place that writes
//! them. Text is drawn with a shipped font (DejaVu Sans), so no system fonts are needed.

use anyhow::{Context, Result};
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        // A shipped, valid TTF: failure here would be a build defect.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// Write `rows` under `header` as CSV.
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<String>]) -> Result<()> {
    let mut f =
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    writeln!(f, "{}", header.join(","))?;
    for r in rows {
        writeln!(f, "{}", r.join(","))?;
    }
    Ok(())
}

/// One named curve of (x, y) points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Build `chart`'s coordinates for `scales` on the ranges `x`, `y` and hand the chart to the
/// caller's `draw` macro: each of the four log/linear pairs is a different plotters type.
macro_rules! on_scales {
    ($scales:expr, $chart:ident, $x:expr, $y:expr, $draw:ident) => {
        match $scales {
            (Scale::Log, Scale::Log) => {
                $draw!($chart.build_cartesian_2d(($x).log_scale(), ($y).log_scale())?)
            }
            (Scale::Log, Scale::Linear) => $draw!($chart.build_cartesian_2d(($x).log_scale(), $y)?),
            (Scale::Linear, Scale::Log) => $draw!($chart.build_cartesian_2d($x, ($y).log_scale())?),
            (Scale::Linear, Scale::Linear) => $draw!($chart.build_cartesian_2d($x, $y)?),
        }
    };
}

/// Axis scaling.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// Axis tick text: short, exponent form for very large or small magnitudes.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.0e}")
    } else {
        let t = format!("{v:.3}");
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A line plot of `series` with axis labels; log axes drop non-positive values. A plot with
/// nothing to show says so on the plot.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    scales: (Scale, Scale),
    series: &[Series],
) -> Result<()> {
    register_font();
    let root = BitMapBackend::new(path, (960, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let keep = |v: f64, s: Scale| v.is_finite() && (s == Scale::Linear || v > 0.0);
    let pts: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|&(x, y)| keep(x, scales.0) && keep(y, scales.1))
        .collect();
    if pts.is_empty() {
        root.draw(&Text::new(
            format!("{title}: nothing to show"),
            (40, 300),
            ("sans-serif", 28).into_font(),
        ))?;
        root.present()?;
        return Ok(());
    }
    let range = |vals: Vec<f64>, s: Scale| {
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        match s {
            Scale::Log => (lo / 2.0, hi * 2.0),
            Scale::Linear => {
                let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
                (lo - pad, hi + pad)
            }
        }
    };
    let (x0, x1) = range(pts.iter().map(|p| p.0).collect(), scales.0);
    let (y0, y1) = range(pts.iter().map(|p| p.1).collect(), scales.1);
    let mut builder = ChartBuilder::on(&root);
    let chart = builder
        .caption(title, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80);
    let palette = [
        RED,
        BLUE,
        GREEN,
        MAGENTA,
        CYAN,
        BLACK,
        RGBColor(255, 140, 0),
        RGBColor(128, 0, 128),
    ];
    macro_rules! draw {
        ($chart:expr) => {{
            let mut c = $chart;
            c.configure_mesh()
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .x_desc(x_label)
                .y_desc(y_label)
                .label_style(("sans-serif", 16))
                .draw()?;
            for (k, s) in series.iter().enumerate() {
                let color = palette[k % palette.len()];
                let p: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|&(x, y)| keep(x, scales.0) && keep(y, scales.1))
                    .collect();
                c.draw_series(LineSeries::new(p.clone(), color.stroke_width(2)))?
                    .label(s.name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
                c.draw_series(p.into_iter().map(|xy| Circle::new(xy, 3, color.filled())))?;
            }
            c.configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 16))
                .draw()?;
        }};
    }
    on_scales!(scales, chart, x0..x1, y0..y1, draw);
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Image size of every plot, pixels.
const SIZE: (u32, u32) = (960, 640);

/// A plot with nothing to show: its title and a sentence saying why, in the image.
fn empty_plot(path: &Path, title: &str, message: &str) -> Result<()> {
    register_font();
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let style = |size| {
        ("sans-serif", size).into_font().into_text_style(&root).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ),
        )
    };
    let cx = SIZE.0 as i32 / 2;
    root.draw(&Text::new(title.to_string(), (cx, 40), style(26)))?;
    root.draw(&Text::new(
        message.to_string(),
        (cx, SIZE.1 as i32 / 2),
        style(30),
    ))?;
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Perceptually uniform colour for `t` in [0, 1] (viridis, linear between 5 anchors);
/// `t` outside is clamped, NaN is grey.
pub fn colormap(t: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    if t.is_nan() {
        return RGBColor(150, 150, 150);
    }
    let s = t.clamp(0.0, 1.0) * (ANCHORS.len() - 1) as f64;
    let k = (s.floor() as usize).min(ANCHORS.len() - 2);
    let f = s - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (ANCHORS[k], ANCHORS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// One scatter point: position (axis units) and the value its colour encodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorPoint {
    pub x: f64,
    pub y: f64,
    pub c: f64,
}

/// Axis range of `vals` with padding: a factor 2 on log axes, 5 % on linear ones.
fn padded(vals: impl Iterator<Item = f64> + Clone, s: Scale) -> (f64, f64) {
    let lo = vals.clone().fold(f64::INFINITY, f64::min);
    let hi = vals.fold(f64::NEG_INFINITY, f64::max);
    match s {
        Scale::Log => (lo / 2.0, hi * 2.0),
        Scale::Linear => {
            let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
            (lo - pad, hi + pad)
        }
    }
}

/// A scatter plot whose point colours encode `c` over `c_range` (colour bar labelled
/// `c_label` on the right). Log axes drop non-positive values; with no point left the image
/// says `empty` instead.
#[allow(clippy::too_many_arguments)]
pub fn scatter_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    scales: (Scale, Scale),
    points: &[ColorPoint],
    c_label: &str,
    c_range: (f64, f64),
    empty: &str,
) -> Result<()> {
    let keep = |v: f64, s: Scale| v.is_finite() && (s == Scale::Linear || v > 0.0);
    let pts: Vec<ColorPoint> = points
        .iter()
        .copied()
        .filter(|p| keep(p.x, scales.0) && keep(p.y, scales.1))
        .collect();
    if pts.is_empty() {
        return empty_plot(path, title, empty);
    }
    anyhow::ensure!(
        c_range.1 > c_range.0,
        "colour range {c_range:?} must be increasing"
    );
    register_font();
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (main, side) = root.split_horizontally(SIZE.0 - 150);
    let (x0, x1) = padded(pts.iter().map(|p| p.x), scales.0);
    let (y0, y1) = padded(pts.iter().map(|p| p.y), scales.1);
    let unit = |c: f64| (c - c_range.0) / (c_range.1 - c_range.0);
    let mut builder = ChartBuilder::on(&main);
    let chart = builder
        .caption(title, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80);
    macro_rules! draw {
        ($chart:expr) => {{
            let mut c = $chart;
            c.configure_mesh()
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .x_desc(x_label)
                .y_desc(y_label)
                .label_style(("sans-serif", 16))
                .draw()?;
            c.draw_series(
                pts.iter()
                    .map(|p| Circle::new((p.x, p.y), 5, colormap(unit(p.c)).filled())),
            )?;
            c.draw_series(
                pts.iter()
                    .map(|p| Circle::new((p.x, p.y), 5, BLACK.mix(0.6).stroke_width(1))),
            )?;
        }};
    }
    on_scales!(scales, chart, x0..x1, y0..y1, draw);
    // Colour bar: 200 bands on an axis of the colour value.
    let mut bar = ChartBuilder::on(&side)
        .margin_top(60)
        .margin_bottom(66)
        .margin_right(10)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..1.0, c_range.0..c_range.1)?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .disable_y_mesh()
        .y_label_formatter(&|v| tick(*v))
        .y_desc(c_label)
        .label_style(("sans-serif", 16))
        .draw()?;
    let n = 200;
    let dc = (c_range.1 - c_range.0) / n as f64;
    bar.draw_series((0..n).map(|k| {
        let c = c_range.0 + k as f64 * dc;
        Rectangle::new(
            [(0.0, c), (1.0, c + dc)],
            colormap(unit(c + 0.5 * dc)).filled(),
        )
    }))?;
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// One named layer of a stacked bar chart: its height in each category.
pub struct Stack {
    pub name: String,
    pub values: Vec<f64>,
}

/// A stacked bar chart: one column per category, the `stacks` on top of each other in order,
/// with a legend. With every value zero (or no category) the image says `empty` instead.
pub fn stacked_bar_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    categories: &[String],
    stacks: &[Stack],
    empty: &str,
) -> Result<()> {
    for s in stacks {
        anyhow::ensure!(
            s.values.len() == categories.len(),
            "stack {:?} has {} values for {} categories",
            s.name,
            s.values.len(),
            categories.len()
        );
    }
    let totals: Vec<f64> = (0..categories.len())
        .map(|i| stacks.iter().map(|s| s.values[i].max(0.0)).sum())
        .collect();
    let top = totals.iter().copied().fold(0.0, f64::max);
    if categories.is_empty() || top <= 0.0 {
        return empty_plot(path, title, empty);
    }
    register_font();
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let n = categories.len();
    // Counts: integer ticks only (plotters picks round steps for at most this many labels).
    let y_top = top * 1.4;
    let mut c = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..n as f64, 0.0..y_top)?;
    c.configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_labels((y_top.ceil() as usize).clamp(2, 10))
        .y_label_formatter(&|v| {
            if v.fract() == 0.0 || top > 10.0 {
                tick(*v)
            } else {
                String::new()
            }
        })
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 16))
        .draw()?;
    // Category names centred under their columns.
    let label_style = ("sans-serif", 16).into_font().into_text_style(&root).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Top,
        ),
    );
    for (i, name) in categories.iter().enumerate() {
        let (x, y) = c.backend_coord(&(i as f64 + 0.5, 0.0));
        root.draw(&Text::new(name.clone(), (x, y + 6), label_style.clone()))?;
    }
    let palette = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    let mut base = vec![0.0; categories.len()];
    for (k, s) in stacks.iter().enumerate() {
        let color = palette[k % palette.len()];
        let rects: Vec<Rectangle<(f64, f64)>> = (0..n)
            .filter(|&i| s.values[i] > 0.0)
            .map(|i| {
                let (lo, hi) = (base[i], base[i] + s.values[i]);
                let x = i as f64;
                Rectangle::new([(x + 0.12, lo), (x + 0.88, hi)], color.filled())
            })
            .collect();
        for (b, v) in base.iter_mut().zip(&s.values) {
            *b += v.max(0.0);
        }
        c.draw_series(rects)?
            .label(s.name.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], color.filled()));
    }
    c.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()?;
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colormap_ends_and_clamps() {
        assert_eq!(colormap(0.0), RGBColor(68, 1, 84));
        assert_eq!(colormap(1.0), RGBColor(253, 231, 37));
        assert_eq!(colormap(2.0), colormap(1.0));
        assert_eq!(colormap(-1.0), colormap(0.0));
        assert_eq!(colormap(0.5), RGBColor(33, 145, 140));
        assert_eq!(colormap(f64::NAN), RGBColor(150, 150, 150));
    }

    #[test]
    fn plots_with_one_category_point_or_none() {
        let dir = std::env::temp_dir().join(format!("popsynth-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let one = [Stack {
            name: "perfect_merge".into(),
            values: vec![3.0],
        }];
        stacked_bar_chart(
            &dir.join("b1.png"),
            "t",
            "x",
            "y",
            &["1–10".into()],
            &one,
            "none",
        )
        .unwrap();
        stacked_bar_chart(&dir.join("b0.png"), "t", "x", "y", &[], &[], "nothing").unwrap();
        let bad = [Stack {
            name: "x".into(),
            values: vec![1.0, 2.0],
        }];
        assert!(
            stacked_bar_chart(&dir.join("bx.png"), "t", "x", "y", &["a".into()], &bad, "").is_err()
        );
        let p = [ColorPoint {
            x: 1.0,
            y: 0.1,
            c: 0.3,
        }];
        let log = (Scale::Log, Scale::Log);
        scatter_plot(
            &dir.join("s1.png"),
            "t",
            "x",
            "y",
            log,
            &p,
            "c",
            (0.0, 1.0),
            "none",
        )
        .unwrap();
        scatter_plot(
            &dir.join("s0.png"),
            "t",
            "x",
            "y",
            log,
            &[],
            "c",
            (0.0, 1.0),
            "none",
        )
        .unwrap();
        for f in ["b1", "b0", "s1", "s0"] {
            let b = std::fs::read(dir.join(format!("{f}.png"))).unwrap();
            assert_eq!(&b[1..4], b"PNG", "{f}");
        }
    }
}
