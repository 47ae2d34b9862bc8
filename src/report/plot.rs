//! Figures as PNG: stacked time-series panels ([`draw`]) and histograms ([`histogram`]),
//! drawn by plotters with an embedded DejaVu font (so that text renders on a machine
//! without fonts) when cfbs is built with its `figures` feature (the default). Without it
//! ([`DRAWS`] false) a run writes its trace and reports and says that it drew no figure.

#[cfg(feature = "figures")]
pub use backend::{draw, draw_labelled, draw_plan, histogram};
#[cfg(not(feature = "figures"))]
pub use without::{draw, draw_labelled, draw_plan, histogram};

/// Whether this build draws figures (the `figures` feature).
pub const DRAWS: bool = cfg!(feature = "figures");

/// The note of a run that drew no figure because [`DRAWS`] is false.
pub const NOT_DRAWN: &str = "figures not drawn: this cfbs was built without its `figures` feature";

/// One curve.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates; NaN leaves a gap (a signal undefined while another behavior runs).
    pub y: Vec<f64>,
    /// Line style.
    pub style: Style,
}

/// How a curve is drawn: the paper's convention is actual solid, command dashed, filtered
/// command dotted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// Solid blue.
    Actual,
    /// Dashed green.
    Command,
    /// Dotted red.
    Filtered,
    /// Solid in the n-th extra color.
    Other(usize),
    /// A limit a check or the plant holds the curves to: long grey dashes.
    Limit,
    /// A band about another curve (an estimate's +-3 sigma) that does not set the panel's
    /// vertical range: dotted red like [`Style::Filtered`], clipped at the panel's edge, so
    /// that a wide start does not flatten the rest.
    Band,
    /// Measured points: filled circles in the n-th extra colour, no line (drawn above
    /// the lines).
    Points(usize),
}

/// One panel: its title, y-axis label and curves.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// y-axis label.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

/// The drawing, by plotters.
#[cfg(feature = "figures")]
mod backend {
    use super::{Panel, Style};
    use crate::report::{write_atomic, OutputError};
    use plotters::prelude::*;
    use plotters::style::{register_font, FontStyle};
    use std::path::Path;
    use std::sync::Once;

    static FONT: Once = Once::new();

    fn ensure_font() {
        FONT.call_once(|| {
            // Registering the embedded font can only fail on malformed bytes; the DejaVu crate's are fixed.
            let _ = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        });
    }

    /// Eight colours apart from the three of the paper's styles and the limits' grey (the
    /// rest of Tableau's ten but its grey, then black and navy): a figure with up to eight
    /// `Other` curves gives each its own.
    const EXTRA: [RGBColor; 8] = [
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
        RGBColor(188, 189, 34),
        RGBColor(0, 0, 0),
        RGBColor(0, 0, 128),
    ];

    fn color(s: Style) -> RGBColor {
        match s {
            Style::Actual => RGBColor(31, 119, 180),
            Style::Command => RGBColor(44, 160, 44),
            Style::Filtered | Style::Band => RGBColor(214, 39, 40),
            Style::Other(k) | Style::Points(k) => EXTRA[k % EXTRA.len()],
            Style::Limit => RGBColor(120, 120, 120),
        }
    }

    /// Finite runs of a curve, so that NaN gaps are not bridged.
    fn runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
        let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for (&a, &b) in x.iter().zip(y) {
            if a.is_finite() && b.is_finite() {
                out.last_mut().expect("nonempty").push((a, b));
            } else if !out.last().expect("nonempty").is_empty() {
                out.push(Vec::new());
            }
        }
        out.retain(|r| !r.is_empty());
        out
    }

    /// A count's tick label: whole numbers only (no tick at half a mission).
    pub(super) fn whole(v: &f64) -> String {
        if v.fract() == 0.0 {
            format!("{v:.0}")
        } else {
            String::new()
        }
    }

    /// A tick label with as many decimals as an axis spanning `span` needs to tell its
    /// ticks (about ten) apart, with no `-0` (a value that rounds to zero reads `0`); one
    /// that needs more than four in scientific notation.
    pub(super) fn tick(v: f64, span: f64) -> String {
        let step = (span / 10.0).abs();
        if !(step > 0.0 && step.is_finite()) {
            return format!("{v}");
        }
        let decimals = (-libm::floor(libm::log10(step))).max(0.0) as usize;
        if decimals > 4 {
            return format!("{v:.2e}");
        }
        let text = format!("{v:.decimals$}");
        if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
            "0".into()
        } else {
            text
        }
    }

    fn range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in vals.filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !lo.is_finite() {
            return (-1.0, 1.0);
        }
        let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
        (lo - pad, hi + pad)
    }

    /// The corner of a panel whose box (the outer 30 % of its width, 40 % of its height) the
    /// fewest points of its curves fall in, upper right when no corner has fewer: where the
    /// legend covers the least.
    fn legend_corner(p: &Panel, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> SeriesLabelPosition {
        let (wx, wy) = (0.3 * (x1 - x0), 0.4 * (y1 - y0));
        let corners = [
            (SeriesLabelPosition::UpperRight, x1 - wx..=x1, y1 - wy..=y1),
            (SeriesLabelPosition::UpperLeft, x0..=x0 + wx, y1 - wy..=y1),
            (SeriesLabelPosition::LowerRight, x1 - wx..=x1, y0..=y0 + wy),
            (SeriesLabelPosition::LowerLeft, x0..=x0 + wx, y0..=y0 + wy),
        ];
        let inside = |xs: &std::ops::RangeInclusive<f64>, ys: &std::ops::RangeInclusive<f64>| {
            p.series
                .iter()
                .flat_map(|s| s.x.iter().zip(&s.y))
                .filter(|(x, y)| xs.contains(x) && ys.contains(y))
                .count()
        };
        let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
        for (corner, xs, ys) in corners {
            let n = inside(&xs, &ys);
            if n < best.0 {
                best = (n, corner);
            }
        }
        best.1
    }

    /// A run of more points than the panel has pixel columns, thinned to what the columns
    /// can show: in each column its first, lowest, highest and last points, in their order
    /// (the curve's envelope, every peak kept); and whether it was that dense. Drawn whole,
    /// a noisy curve of 60,000 points zigzags through each pixel many times, and the wide
    /// pen's joins at those turns spike far outside its panel.
    pub(super) fn thinned(run: Vec<(f64, f64)>, (x0, x1): (f64, f64), columns: usize) -> (Vec<(f64, f64)>, bool) {
        if run.len() <= columns || columns == 0 || x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater) {
            return (run, false);
        }
        let column = |x: f64| (((x - x0) / (x1 - x0) * columns as f64).max(0.0) as usize).min(columns - 1);
        let mut out = Vec::with_capacity(4 * columns);
        let mut start = 0;
        while start < run.len() {
            let c = column(run[start].0);
            let end = (start..run.len()).find(|&i| column(run[i].0) != c).unwrap_or(run.len());
            let cell = &run[start..end];
            let by_y = |a: &&(f64, f64), b: &&(f64, f64)| a.1.total_cmp(&b.1);
            let lo = cell.iter().enumerate().min_by(|a, b| by_y(&a.1, &b.1)).map_or(0, |(i, _)| i);
            let hi = cell.iter().enumerate().max_by(|a, b| by_y(&a.1, &b.1)).map_or(0, |(i, _)| i);
            let mut keep = [0, lo, hi, cell.len() - 1];
            keep.sort_unstable();
            let mut last = usize::MAX;
            for i in keep {
                if i != last {
                    out.push(cell[i]);
                    last = i;
                }
            }
            start = end;
        }
        (out, true)
    }

    /// A panel's curves in their styles, each labelled once in the legend (a curve with an
    /// empty label not at all: the second line of a band); a dense curve
    /// is thinned to the plotting area's columns and drawn with a one-pixel pen.
    fn curves<DB: DrawingBackend>(
        chart: &mut ChartContext<'_, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>,
        p: &Panel,
        path: &Path,
    ) -> Result<(), OutputError> {
        let columns = chart.plotting_area().dim_in_pixel().0 as usize;
        let xs = chart.x_range();
        // points above every line
        let mut series: Vec<&super::Series> = p.series.iter().collect();
        series.sort_by_key(|s| matches!(s.style, Style::Points(_)));
        for s in series {
            if let Style::Points(_) = s.style {
                let c = color(s.style);
                let points = s.x.iter().zip(&s.y).filter(|(x, y)| x.is_finite() && y.is_finite());
                let anno = chart
                    .draw_series(points.map(|(&x, &y)| Circle::new((x, y), 5, c.filled())))
                    .map_err(|e| draw_error(path, e))?;
                if !s.label.is_empty() {
                    anno.label(s.label.clone())
                        .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
                }
                continue;
            }
            let c = color(s.style);
            for (k, run) in runs(&s.x, &s.y).into_iter().enumerate() {
                let (run, dense) = thinned(run, (xs.start, xs.end), columns);
                let style = c.stroke_width(if dense { 1 } else { 2 });
                let anno = match s.style {
                    Style::Command => chart.draw_series(DashedLineSeries::new(run, 8, 5, style)),
                    Style::Filtered | Style::Band => chart.draw_series(DashedLineSeries::new(run, 2, 3, style)),
                    Style::Limit => chart.draw_series(DashedLineSeries::new(run, 12, 6, c.stroke_width(1))),
                    _ => chart.draw_series(LineSeries::new(run, style)),
                }
                .map_err(|e| draw_error(path, e))?;
                if k == 0 && !s.label.is_empty() {
                    anno.label(s.label.clone())
                        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
                }
            }
        }
        Ok(())
    }

    /// Draws `panels` stacked under `title` into the PNG `path`, each with the x-axis label
    /// `x_label`, with a vertical grey line at each time in `marks` (switch times).
    pub fn draw(path: &Path, title: &str, x_label: &str, panels: &[Panel], marks: &[f64]) -> Result<(), OutputError> {
        let labelled: Vec<(&str, &Panel)> = panels.iter().map(|p| (x_label, p)).collect();
        draw_labelled(path, title, &labelled, marks)
    }

    /// [`draw`] with each panel's own x-axis label: `(label, panel)`.
    pub fn draw_labelled(path: &Path, title: &str, panels: &[(&str, &Panel)], marks: &[f64]) -> Result<(), OutputError> {
        ensure_font();
        let height = 60 + 300 * panels.len() as u32;
        let mut buf = vec![0u8; (1000 * height * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (1000, height)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| draw_error(path, e))?;
            let root = root.titled(title, ("sans-serif", 26)).map_err(|e| draw_error(path, e))?;
            let areas = root.split_evenly((panels.len(), 1));
            for (area, &(x_label, p)) in areas.iter().zip(panels) {
                let (x0, x1) = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
                // the vertical range is the curves' other than the raw commands and the bands (a raw command
                // can jump far beyond what the filter passes on and flatten the rest; it is
                // clipped at the panel's edge)
                let unranged = |s: &super::Series| matches!(s.style, Style::Command | Style::Band);
                let ranged = p.series.iter().filter(|s| !unranged(s)).count() > 0;
                let (y0, y1) = range(
                    p.series
                        .iter()
                        .filter(|s| !ranged || !unranged(s))
                        .flat_map(|s| s.y.iter().copied()),
                );
                let mut chart = ChartBuilder::on(area)
                    .caption(&p.title, ("sans-serif", 20))
                    .margin(10)
                    .x_label_area_size(40)
                    .y_label_area_size(80)
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(|e| draw_error(path, e))?;
                let y_tick = |v: &f64| tick(*v, y1 - y0);
                chart
                    .configure_mesh()
                    .x_desc(x_label)
                    .y_desc(&p.y_label)
                    .y_label_formatter(&y_tick)
                    .label_style(("sans-serif", 15))
                    .axis_desc_style(("sans-serif", 16))
                    .draw()
                    .map_err(|e| draw_error(path, e))?;
                let switch_color = RGBColor(90, 90, 90);
                for (k, &m) in marks.iter().filter(|m| (x0..=x1).contains(*m)).enumerate() {
                    let anno = chart
                        .draw_series(DashedLineSeries::new([(m, y0), (m, y1)], 6, 4, switch_color.stroke_width(1)))
                        .map_err(|e| draw_error(path, e))?;
                    if k == 0 {
                        anno.label("switch")
                            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], switch_color.stroke_width(1)));
                    }
                }
                curves(&mut chart, p, path)?;
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 15))
                    .position(legend_corner(p, (x0, x1), (y0, y1)))
                    .draw()
                    .map_err(|e| draw_error(path, e))?;
            }
            root.present().map_err(|e| draw_error(path, e))?;
        }
        let img = image_png(&buf, 1000, height)?;
        write_atomic(path, &img).map_err(|e| OutputError::io(path, e))
    }

    /// Draws one plan view (`panel`'s x against its y, both in the same unit) into the PNG
    /// `path`: square, at equal scale on both axes (the shorter span widened about its
    /// middle), with the first curve's start (a circle) and end (a cross) marked.
    pub fn draw_plan(path: &Path, title: &str, x_label: &str, panel: &Panel) -> Result<(), OutputError> {
        ensure_font();
        let (width, height) = (900u32, 900u32);
        let mut buf = vec![0u8; (width * height * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| draw_error(path, e))?;
            let root = root.titled(title, ("sans-serif", 26)).map_err(|e| draw_error(path, e))?;
            let root = root.titled(&panel.title, ("sans-serif", 20)).map_err(|e| draw_error(path, e))?;
            let (x0, x1) = range(panel.series.iter().flat_map(|s| s.x.iter().copied()));
            let (y0, y1) = range(panel.series.iter().flat_map(|s| s.y.iter().copied()));
            let build = |xs: std::ops::Range<f64>, ys: std::ops::Range<f64>| {
                ChartBuilder::on(&root)
                    .margin(20)
                    .x_label_area_size(40)
                    .y_label_area_size(80)
                    .build_cartesian_2d(xs, ys)
            };
            // the plotting area's pixels, then the spans widened to the same metres per pixel
            let (w, h) = build(x0..x1, y0..y1)
                .map_err(|e| draw_error(path, e))?
                .plotting_area()
                .dim_in_pixel();
            let per_pixel = ((x1 - x0) / f64::from(w.max(1))).max((y1 - y0) / f64::from(h.max(1)));
            let widen = |lo: f64, hi: f64, pixels: u32| {
                let (mid, half) = (0.5 * (lo + hi), 0.5 * per_pixel * f64::from(pixels.max(1)));
                (mid - half)..(mid + half)
            };
            let (xs, ys) = (widen(x0, x1, w), widen(y0, y1, h));
            let shown = ((xs.start, xs.end), (ys.start, ys.end));
            let mut chart = build(xs, ys).map_err(|e| draw_error(path, e))?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(&panel.y_label)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 16))
                .draw()
                .map_err(|e| draw_error(path, e))?;
            curves(&mut chart, panel, path)?;
            if let Some(first) = panel.series.first() {
                let points: Vec<(f64, f64)> = runs(&first.x, &first.y).into_iter().flatten().collect();
                if let (Some(&start), Some(&end)) = (points.first(), points.last()) {
                    let black = BLACK.stroke_width(2);
                    chart
                        .draw_series([Circle::new(start, 8, black)])
                        .map_err(|e| draw_error(path, e))?
                        .label("start")
                        .legend(move |(x, y)| Circle::new((x + 10, y), 5, black));
                    chart
                        .draw_series([Cross::new(end, 8, black)])
                        .map_err(|e| draw_error(path, e))?
                        .label("end")
                        .legend(move |(x, y)| Cross::new((x + 10, y), 5, black));
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .position(legend_corner(panel, shown.0, shown.1))
                .draw()
                .map_err(|e| draw_error(path, e))?;
            root.present().map_err(|e| draw_error(path, e))?;
        }
        let img = image_png(&buf, width, height)?;
        write_atomic(path, &img).map_err(|e| OutputError::io(path, e))
    }

    /// Encodes an RGB buffer as PNG.
    fn image_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, OutputError> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, w, h);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            // a figure is white with a few colours: per-row filters and the best deflate level
            // make it several times smaller than the defaults
            enc.set_compression(png::Compression::Best);
            enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
            let mut writer = enc.write_header().map_err(|e| OutputError::encode("PNG", e))?;
            writer.write_image_data(rgb).map_err(|e| OutputError::encode("PNG", e))?;
        }
        Ok(out)
    }

    fn draw_error(path: &Path, e: impl std::fmt::Display) -> OutputError {
        OutputError::Draw {
            path: path.display().to_string(),
            reason: e.to_string(),
        }
    }

    /// A histogram over logarithmic bins as a PNG: each bar `(lower edge, upper edge, count)`,
    /// drawn over `log10` of the edges; `limit`, if given, as a red vertical line (the value
    /// at which the check fails).
    pub fn histogram(path: &Path, title: &str, x_label: &str, bars: &[(f64, f64, u64)], limit: Option<f64>) -> Result<(), OutputError> {
        ensure_font();
        let (w, h) = (900u32, 500u32);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| draw_error(path, e))?;
            let lg = |x: f64| libm::log10(x);
            let xs = bars.iter().flat_map(|b| [lg(b.0), lg(b.1)]).chain(limit.map(lg));
            let (x0, x1) = range(xs);
            let top = bars.iter().map(|b| b.2).max().unwrap_or(1) as f64 * 1.1;
            // about 85 characters fit the width at size 20: a longer title gets a smaller font
            let size = (1700.0 / title.chars().count().max(1) as f64).clamp(11.0, 20.0);
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", size))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, 0.0..top)
                .map_err(|e| draw_error(path, e))?;
            chart
                .configure_mesh()
                .x_desc(format!("log10 {x_label}"))
                .y_desc("missions")
                .y_label_formatter(&whole)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 16))
                .draw()
                .map_err(|e| draw_error(path, e))?;
            let fill = color(Style::Actual).filled();
            chart
                .draw_series(
                    bars.iter()
                        .map(|&(a, b, c)| Rectangle::new([(lg(a), 0.0), (lg(b), c as f64)], fill)),
                )
                .map_err(|e| draw_error(path, e))?;
            if let Some(l) = limit {
                let red = color(Style::Filtered).stroke_width(2);
                chart
                    .draw_series(LineSeries::new([(lg(l), 0.0), (lg(l), top)], red))
                    .map_err(|e| draw_error(path, e))?;
            }
            root.present().map_err(|e| draw_error(path, e))?;
        }
        let img = image_png(&buf, w, h)?;
        write_atomic(path, &img).map_err(|e| OutputError::io(path, e))
    }
}

/// A build without figures: every figure asked is an error (callers check [`DRAWS`]
/// first, so a run never meets it).
#[cfg(not(feature = "figures"))]
mod without {
    use super::Panel;
    use crate::report::OutputError;
    use std::path::Path;

    fn refused(path: &Path) -> OutputError {
        OutputError::Draw {
            path: path.display().to_string(),
            reason: "cfbs was built without its `figures` feature".into(),
        }
    }

    /// No figure: see [`super::DRAWS`].
    pub fn draw(path: &Path, _title: &str, _x_label: &str, _panels: &[Panel], _marks: &[f64]) -> Result<(), OutputError> {
        Err(refused(path))
    }

    /// No figure: see [`super::DRAWS`].
    pub fn draw_labelled(path: &Path, _title: &str, _panels: &[(&str, &Panel)], _marks: &[f64]) -> Result<(), OutputError> {
        Err(refused(path))
    }

    /// No figure: see [`super::DRAWS`].
    pub fn draw_plan(path: &Path, _title: &str, _x_label: &str, _panel: &Panel) -> Result<(), OutputError> {
        Err(refused(path))
    }

    /// No figure: see [`super::DRAWS`].
    pub fn histogram(path: &Path, _title: &str, _x_label: &str, _bars: &[(f64, f64, u64)], _limit: Option<f64>) -> Result<(), OutputError> {
        Err(refused(path))
    }
}

#[cfg(all(test, feature = "figures"))]
mod tests {
    #[test]
    fn ticks_tell_their_axis_apart_and_never_read_minus_zero() {
        use super::backend::tick;
        // a sway velocity of micrometres per second: the ticks are not all "-0.0"
        assert_eq!(tick(-2e-6, 1.2e-5), "-2.00e-6");
        assert_eq!(tick(-1e-18, 1.2e-5), "-1.00e-18");
        assert_eq!(tick(0.25, 0.5), "0.25");
        assert_eq!(tick(-0.001, 0.5), "0");
        assert_eq!(tick(100.0, 200.0), "100");
        assert_eq!(tick(10.0, 40.0), "10");
        assert_eq!(tick(12.5, 4.0), "12.5");
        // a histogram's counts: whole missions only
        assert_eq!(super::backend::whole(&3.0), "3");
        assert_eq!(super::backend::whole(&2.5), "");
    }

    #[test]
    fn a_dense_curve_is_thinned_to_its_columns_with_every_peak_kept() {
        use super::backend::thinned;
        // a zigzag of 10,000 points with one spike, over 100 columns
        let run: Vec<(f64, f64)> = (0..10_000)
            .map(|i| {
                (
                    i as f64,
                    if i == 4321 {
                        50.0
                    } else if i % 2 == 0 {
                        1.0
                    } else {
                        -1.0
                    },
                )
            })
            .collect();
        let (thin, dense) = thinned(run.clone(), (0.0, 10_000.0), 100);
        assert!(dense && thin.len() <= 400, "{} points", thin.len());
        assert!(thin.windows(2).all(|w| w[0].0 < w[1].0), "order kept");
        assert!(thin.contains(&(4321.0, 50.0)), "the spike kept");
        assert_eq!(thin.iter().map(|p| p.1).fold(f64::INFINITY, f64::min), -1.0);
        // a sparse curve is drawn as it is
        let (same, dense) = thinned(run[..50].to_vec(), (0.0, 50.0), 100);
        assert!(!dense && same == run[..50]);
    }
}
