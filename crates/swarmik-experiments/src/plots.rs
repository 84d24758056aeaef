//! Plots with plotters, as SVG and PNG: convergence curves, box plots, heat maps.
//!
//! PNG text is rendered with DejaVu Sans Mono (Bitstream Vera licence, see
//! `assets/DejaVu-LICENSE.txt`), embedded in the crate and registered once as `sans-serif`.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{Error, Result};
use crate::stats::Quartiles;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSansMono.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() -> std::result::Result<(), String> {
    static DONE: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .map_err(|_| "the embedded font does not load".to_string())
    })
    .clone()
}

/// Which files to write.
#[derive(Clone, Copy, Debug)]
pub struct Formats {
    /// Write `STEM.svg`.
    pub svg: bool,
    /// Write `STEM.png`.
    pub png: bool,
}

type DrawResult = std::result::Result<(), String>;

trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

fn render(
    stem: &Path,
    size: (u32, u32),
    formats: Formats,
    fig: &impl Figure,
) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let fail = |path: &Path, message: String| Error::Plot {
        path: path.to_path_buf(),
        message,
    };
    register_font().map_err(|m| fail(stem, m))?;
    if formats.svg {
        let path = with_ext(stem, "svg");
        {
            let root = SVGBackend::new(&path, size).into_drawing_area();
            root.fill(&WHITE).map_err(|e| fail(&path, e.to_string()))?;
            fig.draw(&root).map_err(|m| fail(&path, m))?;
            root.present().map_err(|e| fail(&path, e.to_string()))?;
        }
        out.push(path);
    }
    if formats.png {
        let path = with_ext(stem, "png");
        {
            let root = BitMapBackend::new(&path, size).into_drawing_area();
            root.fill(&WHITE).map_err(|e| fail(&path, e.to_string()))?;
            fig.draw(&root).map_err(|m| fail(&path, m))?;
            root.present().map_err(|e| fail(&path, e.to_string()))?;
        }
        out.push(path);
    }
    for p in &out {
        let ok = std::fs::metadata(p).is_ok_and(|m| m.len() > 0);
        if !ok {
            return Err(fail(p, "the file was not written".into()));
        }
    }
    Ok(out)
}

fn s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// The positive range of `values` for a log axis, padded; `(1e-12, 1)` if none is positive.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() || hi <= 0.0 {
        return (1e-12, 1.0);
    }
    if hi / lo < 10.0 {
        (lo / 3.0, hi * 3.0)
    } else {
        (lo / 2.0, hi * 2.0)
    }
}

fn clamp_log(v: f64, lo: f64, hi: f64) -> f64 {
    if v.is_nan() {
        hi
    } else {
        v.clamp(lo, hi)
    }
}

fn colour(i: usize) -> RGBColor {
    let c = Palette99::pick(i).to_rgba();
    RGBColor(c.0, c.1, c.2)
}

struct Convergence<'a> {
    title: &'a str,
    /// Per series: per iteration `(q1, median, q3)`, subsampled, with the iteration.
    bands: Vec<(String, Vec<(f64, Quartiles)>)>,
    x_max: f64,
    y: (f64, f64),
}

impl Figure for Convergence<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (lo, hi) = self.y;
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, (FAMILY, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(0f64..self.x_max, (lo..hi).log_scale())
            .map_err(s)?;
        chart
            .configure_mesh()
            .x_desc("iteration")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc("best fitness")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style((FAMILY, 13))
            .draw()
            .map_err(s)?;
        // fainter bands when many series overlap
        let alpha = if self.bands.len() > 6 { 0.06 } else { 0.15 };
        for (i, (name, band)) in self.bands.iter().enumerate() {
            let c = colour(i);
            let mut poly: Vec<(f64, f64)> = band
                .iter()
                .map(|(t, q)| (*t, clamp_log(q.q1, lo, hi)))
                .collect();
            poly.extend(
                band.iter()
                    .rev()
                    .map(|(t, q)| (*t, clamp_log(q.q3, lo, hi))),
            );
            chart
                .draw_series(std::iter::once(Polygon::new(poly, c.mix(alpha).filled())))
                .map_err(s)?;
            chart
                .draw_series(LineSeries::new(
                    band.iter().map(|(t, q)| (*t, clamp_log(q.median, lo, hi))),
                    c.stroke_width(2),
                ))
                .map_err(s)?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(s)?;
        Ok(())
    }
}

/// Convergence curves: for each named series (the best-fitness curves of its runs) the median
/// and the interquartile band per iteration, log y. Curves shorter than the longest (runs that
/// stopped at the goal) are extended with their last value. Value `i` of a curve belongs to
/// iteration `i · stride`. Writes `STEM.svg`/`STEM.png`.
pub fn convergence(
    stem: &Path,
    title: &str,
    series: &[(String, Vec<Vec<f64>>)],
    stride: usize,
    formats: Formats,
) -> Result<Vec<PathBuf>> {
    let stride = stride.max(1) as f64;
    let len = series
        .iter()
        .flat_map(|(_, c)| c.iter().map(Vec::len))
        .max()
        .unwrap_or(0);
    let step = (len / 500).max(1);
    let mut bands = Vec::new();
    for (name, curves) in series {
        let mut band = Vec::new();
        let mut t = 0;
        while t < len {
            let vals: Vec<f64> = curves
                .iter()
                .filter_map(|c| c.get(t.min(c.len().saturating_sub(1))).copied())
                .collect();
            band.push((t as f64 * stride, Quartiles::of(&vals)));
            t = if t + step >= len && t != len - 1 {
                len - 1
            } else {
                t + step
            };
        }
        bands.push((name.clone(), band));
    }
    let y = log_range(
        bands
            .iter()
            .flat_map(|(_, b)| b.iter().flat_map(|(_, q)| [q.q1, q.q3])),
    );
    let fig = Convergence {
        title,
        bands,
        x_max: (len.max(2) as f64 - 1.0) * stride,
        y,
    };
    render(stem, (960, 600), formats, &fig)
}

struct BoxPlot<'a> {
    title: &'a str,
    groups: &'a [(String, Vec<f64>)],
    y: (f64, f64),
}

impl Figure for BoxPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (lo, hi) = self.y;
        let k = self.groups.len();
        let names: Vec<String> = self.groups.iter().map(|(n, _)| n.clone()).collect();
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, (FAMILY, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.5f64..(k as f64 - 0.5), (lo..hi).log_scale())
            .map_err(s)?;
        let fmt = move |v: &f64| {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 {
                names.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(k.max(1))
            .x_label_formatter(&fmt)
            .y_desc("final fitness")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style((FAMILY, 13))
            .draw()
            .map_err(s)?;
        for (i, (_, vals)) in self.groups.iter().enumerate() {
            if vals.is_empty() {
                continue;
            }
            let x = i as f64;
            let c = colour(i);
            let q = Quartiles::of(vals);
            let clamp = |v: f64| clamp_log(v, lo, hi);
            let min = vals
                .iter()
                .copied()
                .map(clamp)
                .fold(f64::INFINITY, f64::min);
            let max = vals.iter().copied().map(clamp).fold(0.0, f64::max);
            chart
                .draw_series([
                    PathElement::new(vec![(x, min), (x, clamp(q.q1))], BLACK.stroke_width(1)),
                    PathElement::new(vec![(x, clamp(q.q3)), (x, max)], BLACK.stroke_width(1)),
                    PathElement::new(
                        vec![(x - 0.15, min), (x + 0.15, min)],
                        BLACK.stroke_width(1),
                    ),
                    PathElement::new(
                        vec![(x - 0.15, max), (x + 0.15, max)],
                        BLACK.stroke_width(1),
                    ),
                ])
                .map_err(s)?;
            chart
                .draw_series([
                    Rectangle::new(
                        [(x - 0.3, clamp(q.q1)), (x + 0.3, clamp(q.q3))],
                        c.mix(0.35).filled(),
                    ),
                    Rectangle::new(
                        [(x - 0.3, clamp(q.q1)), (x + 0.3, clamp(q.q3))],
                        c.stroke_width(1),
                    ),
                ])
                .map_err(s)?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x - 0.3, clamp(q.median)), (x + 0.3, clamp(q.median))],
                    BLACK.stroke_width(2),
                )))
                .map_err(s)?;
            chart
                .draw_series(
                    vals.iter()
                        .map(|v| Circle::new((x, clamp(*v)), 2, c.filled())),
                )
                .map_err(s)?;
        }
        Ok(())
    }
}

/// Box plots of final fitness per group (box: quartiles; bar: median; whiskers: minimum and
/// maximum; dots: every run), log y. Writes `STEM.svg`/`STEM.png`.
pub fn boxplot(
    stem: &Path,
    title: &str,
    groups: &[(String, Vec<f64>)],
    formats: Formats,
) -> Result<Vec<PathBuf>> {
    let y = log_range(groups.iter().flat_map(|(_, v)| v.iter().copied()));
    let width = (120 + 70 * groups.len() as u32).clamp(480, 1400);
    render(stem, (width, 560), formats, &BoxPlot { title, groups, y })
}

struct HeatMap<'a> {
    title: &'a str,
    xs: &'a [String],
    ys: &'a [String],
    values: Vec<Vec<Option<f64>>>,
    x_name: &'a str,
    y_name: &'a str,
    range: (f64, f64),
}

fn ramp(t: f64) -> RGBColor {
    // light yellow → dark blue
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let a = (255.0, 247.0, 188.0);
    let b = (8.0, 48.0, 107.0);
    let mix = |x: f64, y: f64| (x + (y - x) * t).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl Figure for HeatMap<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (nx, ny) = (self.xs.len(), self.ys.len());
        let xs = self.xs.to_vec();
        let ys = self.ys.to_vec();
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, (FAMILY, 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5f64..(nx as f64 - 0.5), -0.5f64..(ny as f64 - 0.5))
            .map_err(s)?;
        let pick = |labels: Vec<String>| {
            move |v: &f64| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 {
                    labels.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            }
        };
        let fx = pick(xs);
        let fy = pick(ys);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(nx.max(1))
            .y_labels(ny.max(1))
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .x_desc(self.x_name)
            .y_desc(self.y_name)
            .label_style((FAMILY, 13))
            .draw()
            .map_err(s)?;
        let (lo, hi) = self.range;
        let span = if hi > lo { hi - lo } else { 1.0 };
        for (j, row) in self.values.iter().enumerate() {
            for (i, v) in row.iter().enumerate() {
                let (x, y) = (i as f64, j as f64);
                let (fill, text) = match v {
                    Some(v) if v.is_finite() => {
                        let t = (v - lo) / span;
                        (ramp(t), (format!("{v:.2}"), t > 0.5))
                    }
                    _ => (RGBColor(200, 200, 200), ("–".to_string(), false)),
                };
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                        fill.filled(),
                    )))
                    .map_err(s)?;
                let colour = if text.1 { WHITE } else { BLACK };
                let style = TextStyle::from((FAMILY, 13).into_font())
                    .color(&colour)
                    .pos(Pos::new(HPos::Center, VPos::Center));
                chart
                    .draw_series(std::iter::once(Text::new(text.0, (x, y), style)))
                    .map_err(s)?;
            }
        }
        Ok(())
    }
}

/// A heat map: `values[row][column]`, rows labelled `ys`, columns `xs`; each cell coloured and
/// labelled with its value (`log10` of it if `log`), grey for missing. Writes
/// `STEM.svg`/`STEM.png`.
#[allow(clippy::too_many_arguments)]
pub fn heatmap(
    stem: &Path,
    title: &str,
    xs: &[String],
    ys: &[String],
    values: &[Vec<Option<f64>>],
    x_name: &str,
    y_name: &str,
    log: bool,
    formats: Formats,
) -> Result<Vec<PathBuf>> {
    let values: Vec<Vec<Option<f64>>> = values
        .iter()
        .map(|row| {
            row.iter()
                .map(|v| {
                    v.and_then(|v| {
                        if !log {
                            Some(v)
                        } else if v > 0.0 && v.is_finite() {
                            Some(v.log10())
                        } else {
                            None
                        }
                    })
                })
                .collect()
        })
        .collect();
    let finite = values
        .iter()
        .flatten()
        .flatten()
        .copied()
        .filter(|v| v.is_finite());
    let range = if log {
        finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
    } else {
        (0.0, 1.0)
    };
    let range = if range.0.is_finite() {
        range
    } else {
        (0.0, 1.0)
    };
    let size = (
        (140 + 80 * xs.len() as u32).clamp(480, 1400),
        (140 + 50 * ys.len() as u32).clamp(360, 1000),
    );
    render(
        stem,
        size,
        formats,
        &HeatMap {
            title,
            xs,
            ys,
            values,
            x_name,
            y_name,
            range,
        },
    )
}
