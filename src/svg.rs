//! Figures as SVG: stacked panels sharing one x axis, each with nice ticks, axis labels and a
//! legend to its right; series drawn as lines (V-g / V-f, quantile curves) or as markers
//! (Pareto fronts).
//!
//! There are no font metrics at hand, so the layout sizes its margins from [`text_width`], an
//! upper bound of the rendered width: tick labels never run into the axis label and the canvas
//! grows to hold the longest legend entry or title instead of cutting it off.

use std::fmt::Write;

/// One curve: a label and its points; `None` breaks the line.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points; `None` where the curve is undefined.
    pub points: Vec<Option<(f64, f64)>>,
    /// Draw markers at the points instead of a line (a scatter plot).
    pub markers: bool,
}

impl Series {
    /// A curve through `points`.
    pub fn line(label: impl Into<String>, points: Vec<Option<(f64, f64)>>) -> Self {
        Self {
            label: label.into(),
            points,
            markers: false,
        }
    }

    /// Markers at `points`.
    pub fn scatter(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points: points.into_iter().map(Some).collect(),
            markers: true,
        }
    }

    /// The finite points.
    fn finite(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.points
            .iter()
            .flatten()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    }
}

/// A panel of a figure.
pub struct Panel {
    /// Y-axis label.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Draw a horizontal reference line at y = 0.
    pub zero_line: bool,
    /// Reference lines across the panel (a flutter speed, a required damping ratio), each
    /// with its legend entry.
    pub marks: Vec<Mark>,
    /// The y range to show (extended to its ticks); the curves are cut at the frame where they
    /// leave it. `None`: the range of the data.
    pub y_window: Option<(f64, f64)>,
}

impl Panel {
    /// A panel of `series` under the y-axis label `y_label`, without reference lines.
    pub fn new(y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Self {
            y_label: y_label.into(),
            series,
            zero_line: false,
            marks: Vec::new(),
            y_window: None,
        }
    }
}

/// A dashed reference line across a panel: vertical at an x value or horizontal at a y value.
pub struct Mark {
    /// Vertical (at an x value) or horizontal (at a y value).
    pub vertical: bool,
    /// Where it is.
    pub at: f64,
    /// Its legend text.
    pub label: String,
}

impl Mark {
    /// A vertical line at `x`.
    pub fn at_x(x: f64, label: impl Into<String>) -> Self {
        Self {
            vertical: true,
            at: x,
            label: label.into(),
        }
    }

    /// A horizontal line at `y`.
    pub fn at_y(y: f64, label: impl Into<String>) -> Self {
        Self {
            vertical: false,
            at: y,
            label: label.into(),
        }
    }
}

const COLOURS: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];
/// The dash patterns of line series, one per round through [`COLOURS`] (solid first), so that
/// up to 32 curves of a panel differ in colour or dash.
const DASHES: [&str; 4] = ["", "7 3", "2 2", "9 3 2 3"];
/// The colours of reference lines (marks), apart from the series' palette.
const MARK_COLOURS: [&str; 4] = ["#000000", "#555555", "#7f7f00", "#003f5c"];

/// The fonts asked for; DejaVu Sans (and Verdana, of the same metrics) is the widest of the
/// usual sans-serif faces, so [`text_width`] bounds the others too.
const FONT_FAMILY: &str = "DejaVu Sans, Verdana, Arial, Helvetica, sans-serif";
/// Font size of tick labels, axis labels and legend (px).
const FONT: f64 = 12.0;
/// Font size of the title (px).
const TITLE_FONT: f64 = 15.0;
/// Extent of a line of text above and below its baseline, in font sizes (DejaVu Sans: 0.928
/// and 0.236).
pub const ASCENT: f64 = 0.93;
/// See [`ASCENT`].
pub const DESCENT: f64 = 0.24;
/// Blank border of the canvas (px).
const PAD: f64 = 10.0;
/// Plot area of a panel (px).
const PLOT_W: f64 = 540.0;
const PLOT_H: f64 = 300.0;
/// Top of the first plot area, below the title (px).
const TOP: f64 = 40.0;
/// From the bottom of one plot area to the top of the next, room for the x axis (px).
const GAP: f64 = 64.0;
/// Below a plot area: baselines of the x tick labels and of the x-axis label (px).
const X_TICK_BASELINE: f64 = 19.0;
const X_LABEL_BASELINE: f64 = 40.0;
/// Between a y tick label and the plot area, and between the labels and the y-axis label (px).
const TICK_GAP: f64 = 6.0;
/// Legend: from the plot area to the swatch, swatch length, swatch to text, line pitch (px).
const LEGEND_GAP: f64 = 14.0;
const SWATCH: f64 = 22.0;
const SWATCH_GAP: f64 = 8.0;
const LEGEND_PITCH: f64 = 18.0;
/// Marker size (px): circle radius, half the side of the square and so on.
const MARKER: f64 = 3.5;
/// Intervals between ticks: from 3 to 10, about 6 preferred.
const INTERVALS: std::ops::RangeInclusive<i64> = 3..=10;
const PREFERRED_INTERVALS: i64 = 6;

/// An upper bound of the width of `s` set in `font_size` px, from DejaVu Sans's advance widths
/// rounded up by classes of characters (digits 0.636 em, 'O' 0.787, 'W' 0.989, 'r' 0.411).
pub fn text_width(s: &str, font_size: f64) -> f64 {
    let em: f64 = s
        .chars()
        .map(|c| match c {
            ' ' | '!' | '\'' | '(' | ')' | ',' | '-' | '.' | '/' | ':' | ';' | '[' | '\\' | ']'
            | '|' | '`' | 'I' | 'J' | 'f' | 'i' | 'j' | 'l' | 'r' | 't' => 0.42,
            '#' | '+' | '<' | '=' | '>' | '^' | '~' | '±' | '−' => 0.84,
            'm' | 'w' | 'M' | 'W' | '%' | '@' => 1.0,
            'A'..='Z' => 0.8,
            c if c.is_ascii() || c == '°' => 0.64,
            _ => 1.0,
        })
        .sum();
    em * font_size
}

/// Ticks at `i * step` for `i` in `first..=last`, `step = mantissa * 10^exponent` with a
/// mantissa of 1, 2 or 5; the axis runs from the first tick to the last, so both ends carry
/// a label.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ticks {
    first: i64,
    last: i64,
    mantissa: i64,
    exponent: i32,
}

impl Ticks {
    /// The 1-2-5 step whose ticks enclose `[lo, hi]` (finite, `lo < hi`) with the least blank
    /// axis beyond the data, in [`INTERVALS`] intervals: each interval away from
    /// [`PREFERRED_INTERVALS`] counts as 2 % more blank.
    fn covering(lo: f64, hi: f64) -> Self {
        let finest = ((hi - lo) / *INTERVALS.end() as f64).log10().floor() as i32;
        let candidates = (finest..finest + 3).flat_map(|exponent| {
            [1, 2, 5].map(|mantissa| {
                let step = Self::scaled(mantissa, exponent);
                // Ends that sit on a tick (to rounding) do not add an interval.
                Self {
                    first: (lo / step + 1e-9).floor() as i64,
                    last: (hi / step - 1e-9).ceil() as i64,
                    mantissa,
                    exponent,
                }
            })
        });
        let score = |t: &Self| {
            let n = t.last - t.first;
            (hi - lo) / (t.hi() - t.lo()) - 0.02 * (n - PREFERRED_INTERVALS).abs() as f64
        };
        let usable: Vec<Self> = candidates.collect();
        usable
            .iter()
            .filter(|t| INTERVALS.contains(&(t.last - t.first)))
            .max_by(|a, b| score(a).total_cmp(&score(b)))
            // Unreachable for finite input: some 1-2-5 step in the three decades fits.
            .or(usable.last())
            .copied()
            .unwrap_or(Self {
                first: 0,
                last: 1,
                mantissa: 1,
                exponent: 0,
            })
    }

    /// `n * 10^exponent`, correctly rounded also for negative exponents.
    fn scaled(n: i64, exponent: i32) -> f64 {
        if exponent >= 0 {
            n as f64 * 10f64.powi(exponent)
        } else {
            n as f64 / 10f64.powi(-exponent)
        }
    }

    fn lo(&self) -> f64 {
        Self::scaled(self.first * self.mantissa, self.exponent)
    }

    fn hi(&self) -> f64 {
        Self::scaled(self.last * self.mantissa, self.exponent)
    }

    /// (value, label) of every tick. Labels are exact decimals with the decimals the step
    /// needs (0.0, 0.2, ... 1.0), in scientific notation for steps below 10^-4 or values of a
    /// million and more.
    fn labelled(&self) -> Vec<(f64, String)> {
        let largest = self.lo().abs().max(self.hi().abs());
        let scientific = self.exponent < -4 || largest >= 1e6;
        (self.first..=self.last)
            .map(|i| {
                let n = i * self.mantissa;
                let label = if scientific {
                    scientific_label(n, self.exponent)
                } else {
                    decimal_label(n, self.exponent)
                };
                (Self::scaled(n, self.exponent), label)
            })
            .collect()
    }
}

/// `n * 10^exponent` written out: "120", "0.05", "-1.5"; zero without a sign.
fn decimal_label(n: i64, exponent: i32) -> String {
    let sign = if n < 0 { "-" } else { "" };
    let digits = n.unsigned_abs().to_string();
    match usize::try_from(-exponent) {
        Ok(decimals) if decimals > 0 => {
            let padded = format!("{digits:0>width$}", width = decimals + 1);
            let (whole, fraction) = padded.split_at(padded.len() - decimals);
            format!("{sign}{whole}.{fraction}")
        }
        _ if n == 0 => "0".into(),
        _ => format!(
            "{sign}{digits}{}",
            "0".repeat(exponent.unsigned_abs() as usize)
        ),
    }
}

/// `n * 10^exponent` as "2.5e-5".
fn scientific_label(mut n: i64, mut exponent: i32) -> String {
    if n == 0 {
        return "0".into();
    }
    while n % 10 == 0 {
        n /= 10;
        exponent += 1;
    }
    let sign = if n < 0 { "-" } else { "" };
    let digits = n.unsigned_abs().to_string();
    let (lead, rest) = digits.split_at(1);
    let power = exponent + rest.len() as i32;
    if rest.is_empty() {
        format!("{sign}{lead}e{power}")
    } else {
        format!("{sign}{lead}.{rest}e{power}")
    }
}

/// The range of the finite `values` (0 to 1 when there are none, widened when they are all
/// equal), with `zero` included on request and a margin of `pad` of the range on both sides.
fn range(values: impl Iterator<Item = f64>, zero: bool, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    if lo == hi {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    let margin = pad * (hi - lo);
    (lo - margin, hi + margin)
}

/// An angle for a title or legend: at most three decimals, no "-0", a degree sign
/// ("-2.005°", "45°").
pub fn degrees(a: f64) -> String {
    let s = format!("{a:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{}°", if s == "-0" { "0" } else { s })
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Draws marker number `shape` (circle, square, triangle, diamond, ...) centred at (x, y).
fn marker(svg: &mut String, shape: usize, x: f64, y: f64, colour: &str) {
    let r = MARKER;
    let style = format!(r#"fill="{colour}" fill-opacity="0.8""#);
    let _ = match shape % 4 {
        0 => writeln!(svg, r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r}" {style}/>"#),
        1 => writeln!(
            svg,
            r#"<rect x="{:.2}" y="{:.2}" width="{}" height="{}" {style}/>"#,
            x - r,
            y - r,
            2.0 * r,
            2.0 * r
        ),
        2 => writeln!(
            svg,
            r#"<polygon points="{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}" {style}/>"#,
            x,
            y - 1.2 * r,
            x + 1.1 * r,
            y + 0.8 * r,
            x - 1.1 * r,
            y + 0.8 * r
        ),
        _ => writeln!(
            svg,
            r#"<polygon points="{:.2},{:.2} {:.2},{:.2} {:.2},{:.2} {:.2},{:.2}" {style}/>"#,
            x,
            y - 1.3 * r,
            x + 1.3 * r,
            y,
            x,
            y + 1.3 * r,
            x - 1.3 * r,
            y
        ),
    };
}

/// The finite points of a curve in runs that stay within `lo..=hi` in y: a segment that leaves
/// the band ends where it crosses the band's edge, and one that comes back starts there.
fn clipped(points: &[Option<(f64, f64)>], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |y: f64| (lo..=hi).contains(&y);
    let edge = |a: (f64, f64), b: (f64, f64)| {
        let y = if b.1 > hi || a.1 > hi { hi } else { lo };
        let t = (y - a.1) / (b.1 - a.1);
        (a.0 + t * (b.0 - a.0), y)
    };
    let mut runs = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let mut last: Option<(f64, f64)> = None;
    for p in points {
        let p = p.filter(|(x, y)| x.is_finite() && y.is_finite());
        match (last, p) {
            (_, None) => {
                runs.push(std::mem::take(&mut run));
            }
            (None, Some(b)) => {
                if inside(b.1) {
                    run.push(b);
                }
            }
            (Some(a), Some(b)) => match (inside(a.1), inside(b.1)) {
                (true, true) => run.push(b),
                (true, false) => {
                    run.push(edge(a, b));
                    runs.push(std::mem::take(&mut run));
                }
                (false, true) => {
                    run.push(edge(b, a));
                    run.push(b);
                }
                // Across the whole band in one step: the part inside, on its own.
                (false, false) if (a.1 < lo && b.1 > hi) || (a.1 > hi && b.1 < lo) => {
                    let at = |y: f64| {
                        let t = (y - a.1) / (b.1 - a.1);
                        (a.0 + t * (b.0 - a.0), y)
                    };
                    let (first, second) = if a.1 < lo { (lo, hi) } else { (hi, lo) };
                    runs.push(vec![at(first), at(second)]);
                }
                (false, false) => {}
            },
        }
        last = p;
    }
    runs.push(run);
    runs.retain(|r| !r.is_empty());
    runs
}

/// Renders stacked panels sharing the x axis. Line series get a line in the legend, scatter
/// series their marker; markers are kept clear of the frame by a margin around the data.
pub fn figure(title: &str, x_label: &str, panels: &[Panel]) -> String {
    let scatter = |p: &Panel| p.series.iter().any(|s| s.markers);
    let margin = |scatter: bool| if scatter { 0.04 } else { 0.0 };
    let marks = |p: &'_ Panel, vertical: bool| -> Vec<f64> {
        p.marks
            .iter()
            .filter(|m| m.vertical == vertical && m.at.is_finite())
            .map(|m| m.at)
            .collect()
    };
    let (x0, x1) = range(
        panels
            .iter()
            .flat_map(|p| &p.series)
            .flat_map(|s| s.finite().map(|p| p.0))
            .chain(panels.iter().flat_map(|p| marks(p, true))),
        false,
        margin(panels.iter().any(scatter)),
    );
    let x_ticks = Ticks::covering(x0, x1);
    let y_ticks: Vec<Ticks> = panels
        .iter()
        .map(|p| {
            let (y0, y1) = match p.y_window {
                Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
                _ => range(
                    p.series
                        .iter()
                        .flat_map(|s| s.finite().map(|p| p.1))
                        .chain(marks(p, false)),
                    p.zero_line,
                    margin(scatter(p)),
                ),
            };
            Ticks::covering(y0, y1)
        })
        .collect();

    // Margins from the widest y tick label and legend entry.
    let widest = |texts: &mut dyn Iterator<Item = String>| {
        texts.map(|t| text_width(&t, FONT)).fold(0.0, f64::max)
    };
    let y_tick_w = widest(&mut y_ticks.iter().flat_map(|t| t.labelled()).map(|t| t.1));
    let legend_w = widest(&mut panels.iter().flat_map(|p| {
        p.series
            .iter()
            .map(|s| s.label.clone())
            .chain(p.marks.iter().map(|m| m.label.clone()))
    }));
    let y_label_x = PAD + ASCENT * FONT;
    let ml = y_label_x + DESCENT * FONT + TICK_GAP + y_tick_w + TICK_GAP;
    let mr = LEGEND_GAP + SWATCH + SWATCH_GAP + legend_w + PAD;
    let w = (ml + PLOT_W + mr)
        .max(text_width(title, TITLE_FONT) + 2.0 * PAD)
        .ceil();
    let n = panels.len() as f64;
    let h = (TOP + n * PLOT_H + (n - 1.0).max(0.0) * GAP + X_LABEL_BASELINE + DESCENT * FONT + PAD)
        .ceil();

    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT_FAMILY}" font-size="{FONT}">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="{:.2}" text-anchor="middle" font-size="{TITLE_FONT}">{}</text>"#,
        w / 2.0,
        PAD + ASCENT * TITLE_FONT,
        esc(title)
    );
    let sx = |x: f64| ml + (x - x_ticks.lo()) / (x_ticks.hi() - x_ticks.lo()) * PLOT_W;
    for (k, (panel, y_ticks)) in panels.iter().zip(&y_ticks).enumerate() {
        let top = TOP + k as f64 * (PLOT_H + GAP);
        let bottom = top + PLOT_H;
        let sy = |y: f64| bottom - (y - y_ticks.lo()) / (y_ticks.hi() - y_ticks.lo()) * PLOT_H;
        for (t, label) in x_ticks.labelled() {
            let x = sx(t);
            let _ = writeln!(
                svg,
                r##"<line x1="{x:.2}" y1="{top}" x2="{x:.2}" y2="{bottom}" stroke="#ddd"/>"##
            );
            let _ = writeln!(
                svg,
                r#"<text x="{x:.2}" y="{:.2}" text-anchor="middle">{label}</text>"#,
                bottom + X_TICK_BASELINE
            );
        }
        for (t, label) in y_ticks.labelled() {
            let y = sy(t);
            let _ = writeln!(
                svg,
                r##"<line x1="{ml:.2}" y1="{y:.2}" x2="{:.2}" y2="{y:.2}" stroke="#ddd"/>"##,
                ml + PLOT_W
            );
            let _ = writeln!(
                svg,
                r#"<text x="{:.2}" y="{:.2}" text-anchor="end">{label}</text>"#,
                ml - TICK_GAP,
                y + 0.35 * FONT
            );
        }
        if panel.zero_line {
            let y = sy(0.0);
            let _ = writeln!(
                svg,
                r#"<line x1="{ml:.2}" y1="{y:.2}" x2="{:.2}" y2="{y:.2}" stroke="black" stroke-dasharray="4 3"/>"#,
                ml + PLOT_W
            );
        }
        let _ = writeln!(
            svg,
            r#"<rect x="{ml:.2}" y="{top}" width="{PLOT_W}" height="{PLOT_H}" fill="none" stroke="black"/>"#
        );
        let _ = writeln!(
            svg,
            r#"<text transform="translate({y_label_x:.2},{:.2}) rotate(-90)" text-anchor="middle">{}</text>"#,
            top + PLOT_H / 2.0,
            esc(&panel.y_label)
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
            ml + PLOT_W / 2.0,
            bottom + X_LABEL_BASELINE,
            esc(x_label)
        );
        for (j, m) in panel.marks.iter().filter(|m| m.at.is_finite()).enumerate() {
            let colour = MARK_COLOURS[j % MARK_COLOURS.len()];
            let (x1, y1, x2, y2) = if m.vertical {
                (sx(m.at), top, sx(m.at), bottom)
            } else {
                (ml, sy(m.at), ml + PLOT_W, sy(m.at))
            };
            let _ = writeln!(
                svg,
                r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" stroke="{colour}" stroke-width="1.4" stroke-dasharray="8 3 2 3"/>"#
            );
        }
        for (i, s) in panel.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let dash = DASHES[(i / COLOURS.len()) % DASHES.len()];
            let dash = if dash.is_empty() {
                String::new()
            } else {
                format!(r#" stroke-dasharray="{dash}""#)
            };
            let (ylo, yhi) = (y_ticks.lo(), y_ticks.hi());
            if s.markers {
                for (x, y) in s.finite().filter(|p| (ylo..=yhi).contains(&p.1)) {
                    marker(&mut svg, i, sx(x), sy(y), colour);
                }
            } else {
                let mut path = String::new();
                for run in clipped(&s.points, ylo, yhi) {
                    for (k, (x, y)) in run.iter().enumerate() {
                        let _ = write!(
                            path,
                            "{}{:.2},{:.2} ",
                            if k == 0 { "M" } else { "L" },
                            sx(*x),
                            sy(*y)
                        );
                    }
                }
                if !path.is_empty() {
                    let _ = writeln!(
                        svg,
                        r#"<path d="{}" fill="none" stroke="{colour}" stroke-width="1.6"{dash}/>"#,
                        path.trim_end()
                    );
                }
            }
            let ly = top + 12.0 + LEGEND_PITCH * i as f64;
            let lx = ml + PLOT_W + LEGEND_GAP;
            if s.markers {
                marker(&mut svg, i, lx + SWATCH / 2.0, ly, colour);
            } else {
                let _ = writeln!(
                    svg,
                    r#"<line x1="{lx:.2}" y1="{ly}" x2="{:.2}" y2="{ly}" stroke="{colour}" stroke-width="2"{dash}/>"#,
                    lx + SWATCH
                );
            }
            let _ = writeln!(
                svg,
                r#"<text x="{:.2}" y="{:.2}">{}</text>"#,
                lx + SWATCH + SWATCH_GAP,
                ly + 0.35 * FONT,
                esc(&s.label)
            );
        }
        for (j, m) in panel.marks.iter().filter(|m| m.at.is_finite()).enumerate() {
            let colour = MARK_COLOURS[j % MARK_COLOURS.len()];
            let ly = top + 12.0 + LEGEND_PITCH * (panel.series.len() + j) as f64;
            let lx = ml + PLOT_W + LEGEND_GAP;
            let _ = writeln!(
                svg,
                r#"<line x1="{lx:.2}" y1="{ly}" x2="{:.2}" y2="{ly}" stroke="{colour}" stroke-width="1.4" stroke-dasharray="8 3 2 3"/>"#,
                lx + SWATCH
            );
            let _ = writeln!(
                svg,
                r#"<text x="{:.2}" y="{:.2}">{}</text>"#,
                lx + SWATCH + SWATCH_GAP,
                ly + 0.35 * FONT,
                esc(&m.label)
            );
        }
    }
    svg.push_str("</svg>\n");
    svg
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(lo: f64, hi: f64) -> Vec<String> {
        Ticks::covering(lo, hi)
            .labelled()
            .into_iter()
            .map(|t| t.1)
            .collect()
    }

    #[test]
    fn ticks_are_nice_and_enclose_the_range() {
        assert_eq!(labels(0.0, 60.0), ["0", "10", "20", "30", "40", "50", "60"]);
        // The quantile axis of Figure 7: (i + 0.5) / N for N = 100.
        assert_eq!(
            labels(0.005, 0.995),
            ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]
        );
        // 0.01 steps fill the axis (0.02 would leave -0.035..0.048 on -0.04..0.06).
        assert_eq!(
            labels(-0.035, 0.048),
            ["-0.04", "-0.03", "-0.02", "-0.01", "0.00", "0.01", "0.02", "0.03", "0.04", "0.05"]
        );
        // The front of Figure 8 with its 4 % margin: 2s, not 25..45 by 5.
        assert_eq!(
            labels(29.46, 44.04),
            ["28", "30", "32", "34", "36", "38", "40", "42", "44", "46"]
        );
        assert_eq!(
            labels(1.6, 127.0),
            ["0", "20", "40", "60", "80", "100", "120", "140"]
        );
        assert_eq!(
            labels(31.5, 41.4),
            ["30", "32", "34", "36", "38", "40", "42"]
        );
        // The damping of a sweep into divergence: 0.2 steps, not 0.5 over -1..1.
        assert_eq!(
            labels(-0.55, 0.95),
            ["-0.6", "-0.4", "-0.2", "0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]
        );
        assert_eq!(
            labels(-3e-6, 2.1e-5),
            ["-5e-6", "0", "5e-6", "1e-5", "1.5e-5", "2e-5", "2.5e-5"]
        );
        assert_eq!(
            labels(0.0, 2.5e6),
            ["0", "5e5", "1e6", "1.5e6", "2e6", "2.5e6"]
        );
        for (lo, hi) in [(0.0013, 0.0641), (-7.0, -1.0), (1e3, 1e3 + 1.0), (0.1, 0.7)] {
            let t = Ticks::covering(lo, hi);
            let n = t.last - t.first;
            assert!(
                t.lo() <= lo && t.hi() >= hi && INTERVALS.contains(&n),
                "{lo} {hi} {t:?}"
            );
        }
    }

    #[test]
    fn labels_are_exact_decimals() {
        assert_eq!(decimal_label(6, -1), "0.6");
        assert_eq!(decimal_label(-15, -1), "-1.5");
        assert_eq!(decimal_label(0, -2), "0.00");
        assert_eq!(decimal_label(0, 1), "0");
        assert_eq!(decimal_label(12, 1), "120");
        assert_eq!(decimal_label(-5, -4), "-0.0005");
        assert_eq!(scientific_label(-25, -6), "-2.5e-5");
        assert_eq!(scientific_label(100, 4), "1e6");
    }

    #[test]
    fn angles_are_short() {
        assert_eq!(degrees(-2.004_973_123_456_789), "-2.005°");
        assert_eq!(degrees(35.532_987_654_321_09), "35.533°");
        assert_eq!(degrees(45.0), "45°");
        assert_eq!(degrees(-0.0001), "0°");
        assert_eq!(degrees(62.83), "62.83°");
    }

    #[test]
    fn text_width_bounds_dejavu_sans() {
        // DejaVu Sans advance widths (em) of the widest characters of their classes.
        for (s, em) in [
            ("0", 0.636),
            ("O", 0.787),
            ("W", 0.989),
            ("m", 0.974),
            ("r", 0.411),
        ] {
            assert!(text_width(s, 1.0) >= em, "{s}");
        }
        assert_eq!(text_width("", 12.0), 0.0);
    }
}
