//! Figures drawn with plotters' SVG backend: lines with markers, histogram bars, vertical
//! marks (limits, quantiles) and shaded bands (the on-structure window). Text is SVG `<text>`
//! in the viewer's sans-serif font: nothing is fetched or embedded.

use plotters::prelude::*;

/// Figure size in pixels (width, height), for a legend of up to [`LEGEND_ROWS`] rows; each
/// further row makes the figure 20 px taller, so the data keeps its height.
pub const SIZE: (u32, u32) = (760, 420);

/// Legend rows a figure of [`SIZE`] holds above its data.
pub const LEGEND_ROWS: usize = 4;

/// Legend rows of `chart`: its lines, marks and the band entry.
fn legend_rows(chart: &Chart) -> usize {
    chart.lines.len() + chart.marks.len() + usize::from(!chart.bands.is_empty())
}

/// The size of `chart`'s figure, px.
fn size(chart: &Chart) -> (u32, u32) {
    let more = legend_rows(chart).saturating_sub(LEGEND_ROWS).min(40) as u32;
    (SIZE.0, SIZE.1 + 20 * more)
}

/// Series colours, cycled (Tableau 10, readable on white and in grey print).
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Mark colours: quantiles and limits are dark so they stand out from the series.
const MARKS: [RGBColor; 5] = [
    RGBColor(0, 0, 0),
    RGBColor(178, 24, 43),
    RGBColor(33, 102, 172),
    RGBColor(90, 90, 90),
    RGBColor(118, 42, 131),
];

/// One plotted line (or, with `line: false`, a scatter of markers).
#[derive(Clone, Debug, Default)]
pub struct Line {
    /// Legend entry.
    pub label: String,
    /// Data points, in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Join the points with a line.
    pub line: bool,
    /// Draw a marker on each point.
    pub markers: bool,
}

/// A vertical mark across the plot at `x` (a limit or a quantile).
#[derive(Clone, Debug)]
pub struct Mark {
    /// Legend entry, e.g. `p95 = 0.41` or `Table 6 CL2/CL3 1.0`.
    pub label: String,
    /// Where, in data units.
    pub x: f64,
}

/// What one figure shows.
#[derive(Clone, Debug, Default)]
pub struct Chart {
    /// Title drawn above the plot.
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// Lines and scatters.
    pub lines: Vec<Line>,
    /// Histogram bars as (left, right, height).
    pub bars: Vec<(f64, f64, f64)>,
    /// Vertical marks.
    pub marks: Vec<Mark>,
    /// Shaded x intervals, with their legend entry.
    pub bands: Vec<(f64, f64)>,
    /// Legend entry of the bands.
    pub band_label: String,
    /// Category names when x is categorical (x = 0, 1, … indexes them).
    pub categories: Option<Vec<String>>,
    /// Start y at zero (histograms, probabilities, peaks).
    pub y_from_zero: bool,
}

/// The data-to-pixel map of a drawn figure: data (lo, hi) on each axis and the pixels they map
/// to, so a reader of the SVG can turn plotted points back into data values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// X data range.
    pub x: (f64, f64),
    /// Y data range.
    pub y: (f64, f64),
    /// Pixel x of `x.0` and `x.1`.
    pub px: (i32, i32),
    /// Pixel y of `y.0` and `y.1`.
    pub py: (i32, i32),
}

/// A padded range holding every value (a single value gets a unit-wide range around it).
fn range(values: impl Iterator<Item = f64>, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    if from_zero {
        lo = lo.min(0.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
        let half = (hi.abs() * 0.1).max(0.5);
        return (lo - half, hi + half);
    }
    let pad = 0.05 * (hi - lo);
    hi += pad;
    if !(from_zero && lo == 0.0) {
        lo -= pad;
    }
    (lo, hi)
}

/// A number for an axis tick: short, without trailing zeros.
fn tick(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Draw `chart` as a standalone SVG document; returns it with its data-to-pixel frame.
pub fn render(chart: &Chart) -> Result<(String, Frame), String> {
    let xs = chart
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.0))
        .chain(chart.bars.iter().flat_map(|b| [b.0, b.1]))
        .chain(chart.marks.iter().map(|m| m.x))
        .chain(chart.bands.iter().flat_map(|b| [b.0, b.1]));
    let x = match &chart.categories {
        Some(c) => (-0.5, c.len() as f64 - 0.5),
        None => range(xs, false),
    };
    let ys = chart
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .chain(chart.bars.iter().map(|b| b.2));
    let (lo, hi) = range(ys, chart.y_from_zero);
    // Headroom for the legend (upper left), so it covers no data: the box takes 20 px a row
    // and 25 px of padding from the top of a plot `plot` px high (the figure less its margins,
    // title and x label area), the data the rest; at most three times the data's height.
    let plot = f64::from(size(chart).1) - 52.0 - f64::from(x_label_area(chart));
    let legend = legend_rows(chart) as f64 * 20.0 + 25.0;
    let share = (legend / (plot - legend).max(plot / 4.0)).min(3.0);
    let y = (lo, hi + (hi - lo) * share);
    let mut svg = String::new();
    let frame = draw(chart, x, y, hi, &mut svg).map_err(|e| format!("drawing a figure: {e}"))?;
    Ok((svg, frame))
}

/// Many category names are set upright so they do not overlap.
fn upright(chart: &Chart) -> bool {
    chart.categories.as_ref().is_some_and(|c| c.len() > 6)
}

/// Height of the x label area, px: room for upright category names.
fn x_label_area(chart: &Chart) -> u32 {
    if upright(chart) { 150 } else { 46 }
}

fn draw(
    chart: &Chart,
    x: (f64, f64),
    y: (f64, f64),
    data_top: f64,
    svg: &mut String,
) -> Result<Frame, Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, size(chart)).into_drawing_area();
    root.fill(&WHITE)?;
    let upright = upright(chart);
    let mut ctx = ChartBuilder::on(&root)
        .caption(&chart.title, ("sans-serif", 21))
        .margin(12)
        .x_label_area_size(x_label_area(chart))
        .y_label_area_size(64)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
    let categories = chart.categories.clone();
    let x_fmt = move |v: &f64| match &categories {
        Some(c) => {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < c.len() {
                c[i as usize].clone()
            } else {
                String::new()
            }
        }
        None => tick(*v),
    };
    // No y numbers in the legend's headroom: the axis reads as far as the data goes.
    let y_fmt = |v: &f64| {
        if *v > data_top {
            String::new()
        } else {
            tick(*v)
        }
    };
    let mut mesh = ctx.configure_mesh();
    mesh.x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(WHITE.mix(0.0));
    if let Some(c) = &chart.categories {
        mesh.x_labels(c.len().max(2) * 2 + 1);
    }
    if upright {
        mesh.x_label_style(
            ("sans-serif", 14)
                .into_font()
                .transform(FontTransform::Rotate90),
        );
    }
    mesh.draw()?;
    let shade = RGBColor(255, 200, 80).mix(0.25);
    for (i, b) in chart.bands.iter().enumerate() {
        let s = ctx.draw_series(std::iter::once(Rectangle::new(
            [(b.0, y.0), (b.1, y.1)],
            shade.filled(),
        )))?;
        if i == 0 {
            s.label(&chart.band_label).legend(move |(px, py)| {
                Rectangle::new([(px, py - 5), (px + 18, py + 5)], shade.filled())
            });
        }
    }
    let bar = COLOURS[0].mix(0.6);
    for b in &chart.bars {
        ctx.draw_series(std::iter::once(Rectangle::new(
            [(b.0, 0.0), (b.1, b.2)],
            bar.filled(),
        )))?;
    }
    for (i, l) in chart.lines.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        let style = c.stroke_width(2);
        let anno = if l.line {
            ctx.draw_series(LineSeries::new(l.points.iter().copied(), style))?
        } else {
            ctx.draw_series(
                l.points
                    .iter()
                    .map(|p| Circle::new(*p, 3, c.mix(0.7).filled())),
            )?
        };
        // The legend key looks like the series: a line, or a dot for a scatter.
        if l.line {
            anno.label(&l.label).legend(move |(px, py)| {
                PathElement::new(vec![(px, py), (px + 18, py)], c.stroke_width(2))
            });
        } else {
            anno.label(&l.label)
                .legend(move |(px, py)| Circle::new((px + 9, py), 4, c.mix(0.7).filled()));
        }
        if l.line && l.markers {
            ctx.draw_series(l.points.iter().map(|p| Circle::new(*p, 3, c.filled())))?;
        }
    }
    for (i, m) in chart.marks.iter().enumerate() {
        let c = MARKS[i % MARKS.len()];
        ctx.draw_series(LineSeries::new([(m.x, y.0), (m.x, y.1)], c.stroke_width(1)))?
            .label(&m.label)
            .legend(move |(px, py)| {
                PathElement::new(vec![(px + 9, py - 6), (px + 9, py + 6)], c.stroke_width(2))
            });
    }
    let (lo, hi) = (
        ctx.backend_coord(&(x.0, y.0)),
        ctx.backend_coord(&(x.1, y.1)),
    );
    ctx.configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 16))
        .draw()?;
    root.present()?;
    Ok(Frame {
        x,
        y,
        px: (lo.0, hi.0),
        py: (lo.1, hi.1),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_pad_and_hold_single_values() {
        assert_eq!(range([2.0, 4.0].into_iter(), false), (1.9, 4.1));
        assert_eq!(range([1.0].into_iter(), false), (0.5, 1.5));
        assert_eq!(range([f64::NAN].into_iter(), true), (0.0, 1.0));
        assert_eq!(tick(0.5000), "0.5");
        assert_eq!(tick(-0.0), "0");
    }
}
