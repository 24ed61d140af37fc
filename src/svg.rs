//! A minimal SVG line-chart writer for V-g / V-f plots (axes, ticks, labels, legend).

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

/// "Nice" tick positions covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Renders stacked panels sharing the x axis.
pub fn figure(title: &str, x_label: &str, panels: &[Panel]) -> String {
    let (w, ph, ml, mr, mt, gap) = (760.0, 300.0, 80.0, 150.0, 40.0, 60.0);
    let h = mt + panels.len() as f64 * (ph + gap) + 10.0;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="24" text-anchor="middle" font-size="15">{}</text>"#,
        w / 2.0,
        esc(title)
    );
    let all_x: Vec<f64> = panels
        .iter()
        .flat_map(|p| p.series.iter())
        .flat_map(|s| s.points.iter().flatten().map(|p| p.0))
        .collect();
    let (x0, x1) = (
        all_x.iter().copied().fold(f64::INFINITY, f64::min),
        all_x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let (x0, x1) = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else {
        (0.0, 1.0)
    };
    let pw = w - ml - mr;
    for (k, panel) in panels.iter().enumerate() {
        let top = mt + k as f64 * (ph + gap);
        let ys: Vec<f64> = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().flatten().map(|p| p.1))
            .collect();
        let mut y0 = ys.iter().copied().fold(f64::INFINITY, f64::min);
        let mut y1 = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if panel.zero_line {
            y0 = y0.min(0.0);
            y1 = y1.max(0.0);
        }
        if !(y0.is_finite() && y1 > y0) {
            y0 = 0.0;
            y1 = 1.0;
        }
        let pad = 0.05 * (y1 - y0);
        let (y0, y1) = (y0 - pad, y1 + pad);
        let sx = |x: f64| ml + (x - x0) / (x1 - x0) * pw;
        let sy = |y: f64| top + ph - (y - y0) / (y1 - y0) * ph;
        let _ = writeln!(
            svg,
            r#"<rect x="{ml}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
        );
        for t in ticks(x0, x1) {
            let x = sx(t);
            let _ = writeln!(
                svg,
                r##"<line x1="{x:.2}" y1="{top}" x2="{x:.2}" y2="{:.2}" stroke="#ddd"/>"##,
                top + ph
            );
            let _ = writeln!(
                svg,
                r#"<text x="{x:.2}" y="{:.2}" text-anchor="middle">{t}</text>"#,
                top + ph + 16.0
            );
        }
        for t in ticks(y0, y1) {
            let y = sy(t);
            let _ = writeln!(
                svg,
                r##"<line x1="{ml}" y1="{y:.2}" x2="{:.2}" y2="{y:.2}" stroke="#ddd"/>"##,
                ml + pw
            );
            let _ = writeln!(
                svg,
                r#"<text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"#,
                ml - 6.0,
                y + 4.0,
                format_tick(t)
            );
        }
        if panel.zero_line {
            let y = sy(0.0);
            let _ = writeln!(
                svg,
                r#"<line x1="{ml}" y1="{y:.2}" x2="{:.2}" y2="{y:.2}" stroke="black" stroke-dasharray="4 3"/>"#,
                ml + pw
            );
        }
        let _ = writeln!(
            svg,
            r#"<text transform="translate({:.2},{:.2}) rotate(-90)" text-anchor="middle">{}</text>"#,
            22.0,
            top + ph / 2.0,
            esc(&panel.y_label)
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
            ml + pw / 2.0,
            top + ph + 36.0,
            esc(x_label)
        );
        for (i, s) in panel.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let mut path = String::new();
            let mut pen_up = true;
            if s.markers {
                for (x, y) in s.points.iter().flatten() {
                    if x.is_finite() && y.is_finite() {
                        let _ = writeln!(
                            svg,
                            r#"<circle cx="{:.2}" cy="{:.2}" r="3.5" fill="{colour}" fill-opacity="0.75"/>"#,
                            sx(*x),
                            sy(*y)
                        );
                    }
                }
            }
            for p in s.points.iter().filter(|_| !s.markers) {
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
            let ly = top + 14.0 + 18.0 * i as f64;
            let lx = ml + pw + 12.0;
            let _ = writeln!(
                svg,
                r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{colour}" stroke-width="2"/>"#,
                lx + 22.0
            );
            let _ = writeln!(
                svg,
                r#"<text x="{}" y="{}">{}</text>"#,
                lx + 28.0,
                ly + 4.0,
                esc(&s.label)
            );
        }
    }
    svg.push_str("</svg>\n");
    svg
}

fn format_tick(t: f64) -> String {
    if t == 0.0 {
        "0".into()
    } else if t.abs() >= 1e4 || t.abs() < 1e-3 {
        format!("{t:.1e}")
    } else {
        let s = format!("{t:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_cover_the_range() {
        assert_eq!(
            ticks(0.0, 60.0),
            vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
        );
        let t = ticks(-0.013, 0.21);
        assert!(t.first().unwrap() >= &-0.013 && t.last().unwrap() <= &0.21 && t.len() >= 3);
    }

    #[test]
    fn figure_is_well_formed() {
        let s = figure(
            "t",
            "V",
            &[Panel {
                y_label: "g".into(),
                zero_line: true,
                series: vec![
                    Series::line(
                        "mode 1",
                        vec![Some((0.0, 1.0)), None, Some((1.0, -1.0)), Some((2.0, 0.5))],
                    ),
                    Series::scatter("front", vec![(0.5, 0.2), (1.5, 0.1)]),
                ],
            }],
        );
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        assert_eq!(s.matches("<path").count(), 1);
        assert_eq!(s.matches("<circle").count(), 2);
        assert!(s.contains("M") && s.contains("L"));
    }
}
