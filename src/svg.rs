//! Figures as SVG: stacked panels sharing one x axis, each with nice ticks, axis labels and a
//! legend to its right; series drawn as lines (V-g / V-f, quantile curves) or as markers
//! (Pareto fronts).
//!
//! There are no font metrics at hand, so the layout sizes its margins from [`text_width`], an
//! upper bound of the rendered width: tick labels never run into the axis label and the canvas
//! grows to hold the longest legend entry or title instead of cutting it off.

use std::fmt::Write;

// A path that also holds when tests/ include this file with #[path].
#[cfg(test)]
#[path = "svg/check.rs"]
pub(crate) mod check;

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
}

const COLOURS: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// The fonts asked for; DejaVu Sans (and Verdana, of the same metrics) is the widest of the
/// usual sans-serif faces, so [`text_width`] bounds the others too.
const FONT_FAMILY: &str = "DejaVu Sans, Verdana, Arial, Helvetica, sans-serif";
/// Font size of tick labels, axis labels and legend (px).
const FONT: f64 = 12.0;
/// Font size of the title (px).
const TITLE_FONT: f64 = 15.0;
/// Extent of a line of text above and below its baseline, in font sizes (DejaVu Sans: 0.928
/// and 0.236).
const ASCENT: f64 = 0.93;
const DESCENT: f64 = 0.24;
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
fn text_width(s: &str, font_size: f64) -> f64 {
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

/// Renders stacked panels sharing the x axis. Line series get a line in the legend, scatter
/// series their marker; markers are kept clear of the frame by a margin around the data.
pub fn figure(title: &str, x_label: &str, panels: &[Panel]) -> String {
    let scatter = |p: &Panel| p.series.iter().any(|s| s.markers);
    let margin = |scatter: bool| if scatter { 0.04 } else { 0.0 };
    let (x0, x1) = range(
        panels
            .iter()
            .flat_map(|p| &p.series)
            .flat_map(|s| s.finite().map(|p| p.0)),
        false,
        margin(panels.iter().any(scatter)),
    );
    let x_ticks = Ticks::covering(x0, x1);
    let y_ticks: Vec<Ticks> = panels
        .iter()
        .map(|p| {
            let (y0, y1) = range(
                p.series.iter().flat_map(|s| s.finite().map(|p| p.1)),
                p.zero_line,
                margin(scatter(p)),
            );
            Ticks::covering(y0, y1)
        })
        .collect();

    // Margins from the widest y tick label and legend entry.
    let widest = |texts: &mut dyn Iterator<Item = String>| {
        texts.map(|t| text_width(&t, FONT)).fold(0.0, f64::max)
    };
    let y_tick_w = widest(&mut y_ticks.iter().flat_map(|t| t.labelled()).map(|t| t.1));
    let legend_w = widest(
        &mut panels
            .iter()
            .flat_map(|p| &p.series)
            .map(|s| s.label.clone()),
    );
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
        for (i, s) in panel.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            if s.markers {
                for (x, y) in s.finite() {
                    marker(&mut svg, i, sx(x), sy(y), colour);
                }
            } else {
                let mut path = String::new();
                let mut pen_up = true;
                for p in &s.points {
                    match p {
                        Some((x, y)) if x.is_finite() && y.is_finite() => {
                            let _ = write!(
                                path,
                                "{}{:.2},{:.2} ",
                                if pen_up { "M" } else { "L" },
                                sx(*x),
                                sy(*y)
                            );
                            pen_up = false;
                        }
                        _ => pen_up = true,
                    }
                }
                if !path.is_empty() {
                    let _ = writeln!(
                        svg,
                        r#"<path d="{}" fill="none" stroke="{colour}" stroke-width="1.6"/>"#,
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
                    r#"<line x1="{lx:.2}" y1="{ly}" x2="{:.2}" y2="{ly}" stroke="{colour}" stroke-width="2"/>"#,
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

    /// A V-g / V-f figure of `towsteer sweep` and Figures 5, 6 and 9: six branches over
    /// 0..60 m/s, one crossing zero damping, one ending at divergence.
    fn vg_figure(title: &str) -> String {
        let speeds: Vec<f64> = (0..=120).map(|i| 0.5 * i as f64).collect();
        let f0 = [8.1, 21.5, 47.9, 62.0, 93.4, 120.7];
        let branches = |damping: bool| -> Vec<Series> {
            (0..6)
                .map(|m| {
                    let points = speeds.iter().map(|&v| {
                        let mf = m as f64;
                        let g = match m {
                            1 => 0.02 - 0.0009 * v,
                            _ => (0.01 + 0.002 * mf + 0.0015 * v * (1.0 - v / (35.0 + 8.0 * mf)))
                                .abs(),
                        };
                        let f = f0[m] + if m == 0 { 0.2 * v } else { -0.05 * v };
                        (m != 0 || v <= 46.4).then_some((v, if damping { g } else { f }))
                    });
                    Series::line(format!("mode {}", m + 1), points.collect())
                })
                .collect()
        };
        figure(
            title,
            "airspeed V (m/s)",
            &[
                Panel {
                    y_label: "damping ratio".into(),
                    series: branches(true),
                    zero_line: true,
                },
                Panel {
                    y_label: "frequency (Hz)".into(),
                    series: branches(false),
                    zero_line: false,
                },
            ],
        )
    }

    /// Figure 7: quantile curves of N = 100 samples under the legend entries `reproduce` writes.
    fn quantile_figure() -> String {
        let curve = |label: &str, lo: f64, hi: f64| {
            let n = 100;
            let points = (0..n).map(|i| {
                let p = (i as f64 + 0.5) / n as f64;
                Some((p, lo + (hi - lo) * p.powf(0.7)))
            });
            Series::line(label, points.collect())
        };
        figure(
            "C1: instability speed under ±2° tow-angle perturbations (N = 100)",
            "cumulative fraction of perturbed samples",
            &[Panel {
                y_label: "instability speed (m/s)".into(),
                series: vec![
                    curve("paper det. -13.84°/62.83°", 31.5, 41.2),
                    curve("paper rob. -2.005°/35.53°", 36.42, 37.86),
                    curve("our det. -13.52°/61.97°", 31.9, 41.4),
                ],
                zero_line: false,
            }],
        )
    }

    /// Figure 8: two fronts of 15 designs, J from 0.004 to 0.066.
    fn fronts_figure() -> String {
        let front = |m0: f64, j0: f64| -> Vec<(f64, f64)> {
            (0..15)
                .map(|i| {
                    let t = i as f64 / 14.0;
                    (m0 + 6.0 * t, j0 + 0.06 * t * t)
                })
                .collect()
        };
        figure(
            "Robust Pareto fronts (maximise mean instability speed, minimise J)",
            "mean instability speed f_eff (m/s)",
            &[Panel {
                y_label: "variation J = mean |V_k - V_0| / V_0".into(),
                series: vec![
                    Series::scatter("C1", front(35.2, 0.004)),
                    Series::scatter("C2", front(38.0, 0.0062)),
                ],
                zero_line: false,
            }],
        )
    }

    /// The figures above, and corner cases: no data, one point, non-finite values.
    fn figures() -> Vec<(&'static str, String)> {
        let one = |title: &str, series| {
            figure(
                title,
                "x",
                &[Panel {
                    y_label: "y".into(),
                    series,
                    zero_line: true,
                }],
            )
        };
        vec![
            (
                "vg",
                vg_figure("[0/-45/45]s, T0 = -2.005°, T1 = 35.533°: V-g and V-f"),
            ),
            ("quantile", quantile_figure()),
            ("fronts", fronts_figure()),
            ("long_title", one(&"a long title ".repeat(8), vec![])),
            ("empty", one("t", vec![Series::line("nothing", vec![None])])),
            (
                "point",
                one("t", vec![Series::scatter("one", vec![(3.0, 3.0)])]),
            ),
            (
                "non_finite",
                one(
                    "t",
                    vec![Series::line(
                        "gaps",
                        vec![
                            Some((0.0, 1.0)),
                            Some((1.0, f64::NAN)),
                            Some((2.0, f64::INFINITY)),
                            Some((3.0, -2.0)),
                        ],
                    )],
                ),
            ),
        ]
    }

    /// Every figure reads back clean; with TOWSTEER_FIGURE_DIR set they are also written there,
    /// to be looked at (rsvg-convert -o f.png f.svg).
    #[test]
    fn figures_read_back_clean() {
        let dir = std::env::var_os("TOWSTEER_FIGURE_DIR").map(std::path::PathBuf::from);
        for (name, svg) in figures() {
            if let Some(dir) = &dir {
                std::fs::create_dir_all(dir).unwrap();
                std::fs::write(dir.join(format!("{name}.svg")), &svg).unwrap();
            }
            let problems = check::problems(&svg);
            assert!(problems.is_empty(), "{name}: {problems:#?}");
        }
    }

    #[test]
    fn scatter_legends_show_markers() {
        let svg = fronts_figure();
        // 15 circles for C1 and one in the legend; the legend draws no line.
        assert_eq!(svg.matches("<circle").count(), 16);
        // The frame, and 15 squares and one legend square for C2.
        assert_eq!(svg.matches("<rect x").count(), 1 + 16);
        assert_eq!(
            svg.matches("<line").count() - svg.matches("stroke=\"#ddd\"").count(),
            0
        );
    }

    #[test]
    fn the_check_catches_the_old_defects() {
        let svg = quantile_figure();
        let noisy = svg.replacen(">0.6<", ">0.6000000000000001<", 1);
        let clipped = svg.replace("paper det.", "paper deterministic optimum of the paper");
        let lined = fronts_figure().replacen(
            "<circle",
            r##"<line x1="700" y1="52" x2="722" y2="52" stroke="#1f77b4"/><circle"##,
            1,
        );
        for (what, svg, needle) in [
            ("noise", noisy, "not a short decimal"),
            ("clipped", clipped, "leaves the canvas"),
            ("lined", lined, "has a line in the legend"),
            (
                "title",
                vg_figure("T0 = -2.0049731234567891: V-g and V-f"),
                "float noise",
            ),
        ] {
            let p = check::problems(&svg);
            assert!(p.iter().any(|p| p.contains(needle)), "{what}: {p:#?}");
        }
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
