//! Figures drawn with `plotters`: a grid of panels, each with a title, axis
//! labels with units, a legend, lines, markers (a paper's values, impact
//! points, an aim) and dashed horizontal lines (limits). Every figure is
//! written twice, `NAME.png` (bitmap backend) and `NAME.svg`.
//!
//! Text is drawn with DejaVu Sans, embedded (crate `dejavu`, through
//! plotters' `ab_glyph` feature): no system font or fontconfig is needed.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

/// A colour, RGB.
pub type Rgb = (u8, u8, u8);

/// The series colours, in order (matplotlib's tab10).
pub const PALETTE: [Rgb; 6] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (255, 127, 14),
    (148, 103, 189),
    (140, 86, 75),
];

/// Grey of limits and references.
pub const GREY: Rgb = (110, 110, 110);

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A line through the points (a non-finite point breaks it).
    Line,
    /// A filled circle at each point.
    Points,
    /// A cross at each point (an aim, a paper's value).
    Cross,
}

/// One named series.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Colour.
    pub color: Rgb,
    /// How it is drawn.
    pub mark: Mark,
}

impl Series {
    /// A line.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: Rgb) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            color,
            mark: Mark::Line,
        }
    }

    /// Points.
    pub fn points(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: Rgb) -> Self {
        Self {
            mark: Mark::Points,
            ..Self::line(label, x, y, color)
        }
    }

    /// Crosses.
    pub fn crosses(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: Rgb) -> Self {
        Self {
            mark: Mark::Cross,
            ..Self::line(label, x, y, color)
        }
    }

    fn finite(&self) -> impl Iterator<Item = (f64, f64)> + Clone + '_ {
        self.x
            .iter()
            .zip(&self.y)
            .map(|(&x, &y)| (x, y))
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    }
}

/// A dashed horizontal line across a panel (a limit), in the legend by its label.
#[derive(Clone, Debug)]
pub struct HLine {
    /// Legend text.
    pub label: String,
    /// Ordinate.
    pub y: f64,
    /// Colour.
    pub color: Rgb,
}

/// One chart.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Title above it.
    pub title: String,
    /// x axis label, with the unit.
    pub x_label: String,
    /// y axis label, with the unit.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Horizontal dashed lines.
    pub hlines: Vec<HLine>,
    /// Names of the x positions 0, 1, … when x is a choice, not a number.
    pub x_names: Option<Vec<String>>,
}

/// A grid of panels under one title.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Title over the grid.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// Size of one panel, px.
    pub panel_px: (u32, u32),
}

/// What writing a figure made.
#[derive(Clone, Debug)]
pub struct Written {
    /// The PNG file.
    pub png: PathBuf,
    /// The SVG file.
    pub svg: PathBuf,
    /// Its size, px.
    pub size: (u32, u32),
    /// Series and limit lines drawn, per panel.
    pub series: Vec<usize>,
}

/// A figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct PlotError {
    /// The file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

const TITLE_PX: u32 = 36;

fn register_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        // DejaVu Sans parses (it is a valid TrueType file): a failure would
        // only lose text, never the figure.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

impl Figure {
    /// The image size, px.
    pub fn size(&self) -> (u32, u32) {
        let columns = self.columns.clamp(1, self.panels.len().max(1));
        let rows = self.panels.len().div_ceil(columns).max(1);
        (
            self.panel_px.0 * columns as u32,
            self.panel_px.1 * rows as u32 + TITLE_PX,
        )
    }

    /// Writes `STEM.png` and `STEM.svg`.
    pub fn write(&self, stem: &Path) -> Result<Written, PlotError> {
        register_font();
        let png = stem.with_extension("png");
        let svg = stem.with_extension("svg");
        let size = self.size();
        let err = |p: &Path| {
            let path = p.display().to_string();
            move |e: String| PlotError {
                path: path.clone(),
                message: e,
            }
        };
        let series = {
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            let n = self.draw(&root).map_err(err(&png))?;
            root.present().map_err(|e| err(&png)(e.to_string()))?;
            n
        };
        {
            let root = SVGBackend::new(&svg, size).into_drawing_area();
            self.draw(&root).map_err(err(&svg))?;
            root.present().map_err(|e| err(&svg)(e.to_string()))?;
        }
        Ok(Written {
            png,
            svg,
            size,
            series,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<usize>, String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (w, _) = self.size();
        let (top, body) = root.split_vertically(TITLE_PX);
        let style = TextStyle::from(("sans-serif", 22).into_font()).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ),
        );
        top.draw_text(&self.title, &style, (w as i32 / 2, TITLE_PX as i32 / 2))
            .map_err(e)?;
        let columns = self.columns.clamp(1, self.panels.len().max(1));
        let rows = self.panels.len().div_ceil(columns).max(1);
        let cells = body.split_evenly((rows, columns));
        let mut drawn = Vec::new();
        for (cell, panel) in cells.iter().zip(&self.panels) {
            drawn.push(draw_panel(cell, panel).map_err(e)?);
        }
        Ok(drawn)
    }
}

/// Points of one line beyond which it is thinned (a 13 s run at 1 kHz has
/// 13 000; a panel is a few hundred pixels wide).
pub const MAX_LINE_POINTS: usize = 4000;

/// Thins a line to about `max` points, keeping each bucket's first, lowest,
/// highest and last point in order, so that peaks stay drawn.
pub fn decimate(points: Vec<(f64, f64)>, max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max || max < 8 {
        return points;
    }
    let per = points.len().div_ceil(max / 4);
    let mut out = Vec::with_capacity(max + 4);
    for b in points.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in b.iter().enumerate() {
            if p.1 < b[lo].1 {
                lo = i;
            }
            if p.1 > b[hi].1 {
                hi = i;
            }
        }
        let mut keep = [0, lo.min(hi), lo.max(hi), b.len() - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(b[k]);
                last = k;
            }
        }
    }
    out
}

/// The axis range over `values`, padded by 5 % below and `above` of the
/// span above (room for the legend); a degenerate range is widened.
fn range(values: impl Iterator<Item = f64>, above: f64) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d)..(hi + d);
    }
    (lo - 0.05 * span)..(hi + above * span)
}

/// Room above the data for the legend (upper right), share of the data's span.
const LEGEND_ROOM: f64 = 0.25;

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> Result<usize, DrawingAreaErrorKind<DB::ErrorType>> {
    let xr = range(
        p.series.iter().flat_map(|s| s.finite().map(|(x, _)| x)),
        0.05,
    );
    let xr = match &p.x_names {
        Some(n) => -0.5..(n.len() as f64 - 0.5),
        None => xr,
    };
    let yr = range(
        p.series
            .iter()
            .flat_map(|s| s.finite().map(|(_, y)| y))
            .chain(p.hlines.iter().map(|h| h.y)),
        LEGEND_ROOM,
    );
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(xr.clone(), yr)?;
    let names = p.x_names.clone();
    let x_fmt = move |v: &f64| match &names {
        Some(n) => {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n.len() {
                n[i as usize].clone()
            } else {
                String::new()
            }
        }
        None => format!("{}", (v * 1e6).round() / 1e6),
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .x_label_formatter(&x_fmt)
        .light_line_style(WHITE);
    if let Some(n) = &p.x_names {
        mesh.x_labels(n.len() * 2 + 1);
    }
    mesh.draw()?;
    let mut drawn = 0;
    for s in &p.series {
        let c = RGBColor(s.color.0, s.color.1, s.color.2);
        let anno =
            match s.mark {
                Mark::Line => {
                    // A non-finite point breaks the line: one path per finite run.
                    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
                    for (&x, &y) in s.x.iter().zip(&s.y) {
                        if x.is_finite() && y.is_finite() {
                            if let Some(r) = runs.last_mut() {
                                r.push((x, y));
                            }
                        } else if runs.last().is_some_and(|r| !r.is_empty()) {
                            runs.push(Vec::new());
                        }
                    }
                    chart.draw_series(runs.into_iter().filter(|r| !r.is_empty()).map(|r| {
                        PathElement::new(decimate(r, MAX_LINE_POINTS), c.stroke_width(2))
                    }))?
                }
                Mark::Points => {
                    chart.draw_series(s.finite().map(|pt| Circle::new(pt, 4, c.filled())))?
                }
                Mark::Cross => {
                    chart.draw_series(s.finite().map(|pt| Cross::new(pt, 6, c.stroke_width(2))))?
                }
            };
        let mark = s.mark;
        anno.label(&s.label).legend(move |(x, y)| match mark {
            Mark::Line => PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)).into_dyn(),
            Mark::Points => Circle::new((x + 9, y), 4, c.filled()).into_dyn(),
            Mark::Cross => Cross::new((x + 9, y), 5, c.stroke_width(2)).into_dyn(),
        });
        drawn += 1;
    }
    for h in &p.hlines {
        let c = RGBColor(h.color.0, h.color.1, h.color.2);
        chart
            .draw_series(DashedLineSeries::new(
                [(xr.start, h.y), (xr.end, h.y)],
                8,
                5,
                c.stroke_width(1),
            ))?
            .label(&h.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
        drawn += 1;
    }
    if drawn > 0 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 12))
            .draw()?;
    }
    Ok(drawn)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
        let file = std::io::BufReader::new(std::fs::File::open(path).expect("png"));
        let mut r = png::Decoder::new(file).read_info().expect("header");
        let mut buf = vec![0; r.output_buffer_size().expect("size")];
        let info = r.next_frame(&mut buf).expect("frame");
        buf.truncate(info.buffer_size());
        (info.width, info.height, buf)
    }

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("studies-plot-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("dir");
        d.join(name)
    }

    #[test]
    fn a_figure_is_written_as_png_and_svg_with_every_series() {
        let t: Vec<f64> = (0..200).map(|i| f64::from(i) * 0.01).collect();
        let a: Vec<f64> = t.iter().map(|t| (t * 6.0).sin()).collect();
        let mut gap = a.clone();
        gap[50] = f64::NAN;
        let fig = Figure {
            title: "test figure".into(),
            panels: vec![
                Panel {
                    title: "lines".into(),
                    x_label: "t [s]".into(),
                    y_label: "a [m/s²]".into(),
                    series: vec![
                        Series::line("first", t.clone(), a.clone(), PALETTE[0]),
                        Series::line("with a gap", t.clone(), gap, PALETTE[1]),
                    ],
                    hlines: vec![HLine {
                        label: "limit".into(),
                        y: 0.9,
                        color: GREY,
                    }],
                    x_names: None,
                },
                Panel {
                    title: "marks".into(),
                    x_label: "shape".into(),
                    y_label: "v [rad/s]".into(),
                    series: vec![
                        Series::points(
                            "ours",
                            vec![0.0, 1.0, 2.0],
                            vec![1.0, 2.0, 1.5],
                            PALETTE[2],
                        ),
                        Series::crosses("paper", vec![1.0], vec![1.8], GREY),
                    ],
                    hlines: Vec::new(),
                    x_names: Some(vec!["a".into(), "b".into(), "c".into()]),
                },
                Panel::default(),
            ],
            columns: 2,
            panel_px: (400, 300),
        };
        let w = fig.write(&temp("figure")).expect("written");
        assert_eq!(w.size, (800, 2 * 300 + TITLE_PX));
        assert_eq!(w.series, vec![3, 2, 0]);
        let (width, height, px) = decode(&w.png);
        assert_eq!((width, height), w.size);
        // Not blank: the lines' colours are there.
        let has = |c: Rgb| px.chunks(3).any(|p| p == [c.0, c.1, c.2]);
        assert!(has(PALETTE[0]) && has(PALETTE[1]) && has(PALETTE[2]));
        let svg = std::fs::read_to_string(&w.svg).expect("svg");
        for label in [
            "test figure",
            "lines",
            "first",
            "with a gap",
            "limit",
            "ours",
            "paper",
            "t [s]",
        ] {
            assert!(svg.contains(label), "{label} missing from the SVG");
        }
    }

    #[test]
    fn thinning_keeps_the_peaks_and_the_ends() {
        let pts: Vec<(f64, f64)> = (0..100_000)
            .map(|i| {
                (
                    f64::from(i),
                    if i == 54_321 {
                        9.0
                    } else {
                        (f64::from(i) * 0.01).sin()
                    },
                )
            })
            .collect();
        let d = decimate(pts.clone(), 1000);
        assert!(d.len() <= 1004, "{}", d.len());
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        assert!(d.contains(&(54_321.0, 9.0)));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(decimate(pts[..10].to_vec(), 1000), pts[..10].to_vec());
    }

    #[test]
    fn degenerate_and_non_finite_data_still_draw() {
        let fig = Figure {
            title: String::new(),
            panels: vec![Panel {
                series: vec![
                    Series::line("nan", vec![f64::NAN; 3], vec![f64::NAN; 3], PALETTE[0]),
                    Series::line("flat", vec![1.0, 1.0], vec![2.0, 2.0], PALETTE[1]),
                    Series::points("empty", Vec::new(), Vec::new(), PALETTE[2]),
                ],
                ..Panel::default()
            }],
            columns: 0,
            panel_px: (300, 200),
        };
        let w = fig.write(&temp("degenerate")).expect("written");
        assert_eq!(w.series, vec![3]);
        assert_eq!(decode(&w.png).0, 300);
    }
}
