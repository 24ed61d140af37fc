//! Reads a figure back from its SVG text and lists what a reader would trip over: tick labels
//! with float noise or uneven steps, text running off the canvas or into other text, markers
//! cut by the frame, scatter series shown as lines in the legend.
//!
//! The test oracle of the figures, beside the tests that use it. It knows the figure only as
//! SVG (frames are the `fill="none" stroke="black"` rectangles;
//! text extents come from [`text_width`] and the font's ascent and descent), so that it also
//! reads the files `towsteer` writes.

use towsteer_cli::svg::{text_width, ASCENT, DESCENT};

/// One element: its name, its attributes, and for `<text>` its content (unescaped).
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    text: String,
}

impl Element {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    fn num(&self, name: &str) -> Option<f64> {
        self.attr(name)?.trim_end_matches("px").parse().ok()
    }
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&amp;", "&")
}

/// The start tags of `svg` in document order (the generated SVG has no comments or CDATA).
fn elements(svg: &str) -> Result<Vec<Element>, String> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(open) = rest.find('<') {
        rest = &rest[open + 1..];
        let close = rest.find('>').ok_or("unterminated tag")?;
        let tag = &rest[..close];
        rest = &rest[close + 1..];
        if tag.starts_with('/') || tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        let tag = tag.trim_end_matches('/');
        let (name, mut attrs_text) = tag.split_once(char::is_whitespace).unwrap_or((tag, ""));
        let mut attrs = Vec::new();
        while let Some(eq) = attrs_text.find('=') {
            let key = attrs_text[..eq].trim().to_string();
            let after = attrs_text[eq + 1..].trim_start();
            let quote = after.chars().next().ok_or("attribute without value")?;
            let end = after[1..]
                .find(quote)
                .ok_or_else(|| format!("unterminated attribute {key}"))?;
            attrs.push((key, unescape(&after[1..1 + end])));
            attrs_text = &after[end + 2..];
        }
        let text = if name == "text" {
            let end = rest.find("</text>").ok_or("unterminated <text>")?;
            unescape(&rest[..end])
        } else {
            String::new()
        };
        out.push(Element {
            name: name.to_string(),
            attrs,
            text,
        });
    }
    Ok(out)
}

/// An axis-aligned box: x0, y0, x1, y1.
#[derive(Debug, Clone, Copy)]
struct Box(f64, f64, f64, f64);

impl Box {
    fn inside(&self, outer: &Box, tol: f64) -> bool {
        self.0 >= outer.0 - tol
            && self.1 >= outer.1 - tol
            && self.2 <= outer.2 + tol
            && self.3 <= outer.3 + tol
    }

    fn overlaps(&self, other: &Box) -> bool {
        self.0 < other.2 && other.0 < self.2 && self.1 < other.3 && other.1 < self.3
    }

    fn contains(&self, x: f64, y: f64) -> bool {
        (self.0..=self.2).contains(&x) && (self.1..=self.3).contains(&y)
    }
}

/// The extent of a `<text>`: horizontal, or turned by `rotate(-90)` about `translate(x,y)`.
fn text_box(e: &Element, font_size: f64) -> Result<Box, String> {
    let size = e.num("font-size").unwrap_or(font_size);
    let w = text_width(&e.text, size);
    // Offset of the start of the text from its anchor.
    let along = match e.attr("text-anchor").unwrap_or("start") {
        "middle" => -w / 2.0,
        "end" => -w,
        _ => 0.0,
    };
    let (asc, desc) = (ASCENT * size, DESCENT * size);
    match e.attr("transform") {
        None => {
            let (x, y) = (
                e.num("x").ok_or("text without x")?,
                e.num("y").ok_or("text without y")?,
            );
            Ok(Box(x + along, y - asc, x + along + w, y + desc))
        }
        Some(t) => {
            let inner = t
                .strip_prefix("translate(")
                .and_then(|t| t.strip_suffix(") rotate(-90)"))
                .ok_or_else(|| format!("unexpected transform {t}"))?;
            let (x, y) = inner.split_once(',').ok_or("translate without y")?;
            let (x, y): (f64, f64) = (
                x.trim().parse().map_err(|_| "bad translate")?,
                y.trim().parse().map_err(|_| "bad translate")?,
            );
            // rotate(-90) takes the local (u, v) to (v, -u).
            Ok(Box(x - asc, y - along - w, x + desc, y - along))
        }
    }
}

/// Significant digits of a decimal or scientific label.
fn significant_digits(label: &str) -> usize {
    let mantissa = label.split(['e', 'E']).next().unwrap_or("");
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    digits.trim_start_matches('0').len().max(1)
}

fn decimals(label: &str) -> Option<usize> {
    if label.contains(['e', 'E']) {
        return None;
    }
    Some(label.split_once('.').map_or(0, |(_, f)| f.len()))
}

/// Problems with one axis's tick labels, given as (position along the axis, label).
fn axis_problems(what: &str, mut ticks: Vec<(f64, String)>, out: &mut Vec<String>) {
    ticks.sort_by(|a, b| a.0.total_cmp(&b.0));
    if ticks.len() < 3 {
        out.push(format!("{what}: only {} tick labels", ticks.len()));
        return;
    }
    let values: Vec<f64> = ticks.iter().filter_map(|t| t.1.parse().ok()).collect();
    if values.len() != ticks.len() {
        return;
    }
    let places: Vec<Option<usize>> = ticks.iter().map(|t| decimals(&t.1)).collect();
    if places.iter().any(|p| *p != places[0]) {
        out.push(format!("{what}: labels with different decimals {ticks:?}"));
    }
    let step = values[1] - values[0];
    let slope = (ticks[1].0 - ticks[0].0) / step;
    for (k, (v, t)) in values.iter().zip(&ticks).enumerate() {
        let expected = values[0] + k as f64 * step;
        if (v - expected).abs() > 1e-9 * step.abs() {
            out.push(format!("{what}: uneven steps at {:?}", t.1));
        }
        if (ticks[0].0 + slope * (v - values[0]) - t.0).abs() > 0.05 {
            out.push(format!("{what}: label {:?} is not at its value", t.1));
        }
    }
    let magnitude = 10f64.powf(step.abs().log10().floor());
    let mantissa = step.abs() / magnitude;
    // (10 for a step just below a power of ten, 0.0999... = 2.9 - 2.8.)
    if ![1.0, 2.0, 5.0, 10.0]
        .iter()
        .any(|m| (mantissa - m).abs() < 1e-6)
    {
        out.push(format!("{what}: step {step} is not 1, 2 or 5 x 10^k"));
    }
    if let Some(Some(d)) = places.first() {
        let needed = (-step.abs().log10().floor()).max(0.0) as usize;
        if *d > needed {
            out.push(format!("{what}: {d} decimals for a step of {step}"));
        }
    }
}

/// Every problem found in `svg`; empty when the figure is clean.
pub fn problems(svg: &str) -> Vec<String> {
    let elements = match elements(svg) {
        Ok(e) => e,
        Err(e) => return vec![format!("not readable: {e}")],
    };
    let mut out = Vec::new();
    let Some(root) = elements.first().filter(|e| e.name == "svg") else {
        return vec!["no <svg> root".into()];
    };
    let font_size = root.num("font-size").unwrap_or(16.0);
    let (Some(w), Some(h)) = (root.num("width"), root.num("height")) else {
        return vec!["root without width and height".into()];
    };
    if root.attr("viewBox") != Some(&format!("0 0 {w} {h}")) {
        out.push(format!(
            "viewBox {:?} is not the canvas",
            root.attr("viewBox")
        ));
    }
    let canvas = Box(0.0, 0.0, w, h);
    let frames: Vec<Box> = elements
        .iter()
        .filter(|e| e.name == "rect" && e.attr("fill") == Some("none"))
        .filter_map(|e| {
            let (x, y) = (e.num("x")?, e.num("y")?);
            Some(Box(x, y, x + e.num("width")?, y + e.num("height")?))
        })
        .collect();
    if frames.is_empty() {
        out.push("no plot frame".into());
    }

    // Text: inside the canvas, clear of other text; numbers are clean tick labels.
    let mut texts = Vec::new();
    for e in elements.iter().filter(|e| e.name == "text") {
        match text_box(e, font_size) {
            Ok(b) => {
                if !b.inside(&canvas, 0.0) {
                    out.push(format!(
                        "text {:?} at {b:?} leaves the canvas {w} x {h}",
                        e.text
                    ));
                }
                texts.push((e, b));
            }
            Err(err) => out.push(format!("text {:?}: {err}", e.text)),
        }
    }
    for (e, _) in &texts {
        // Float noise anywhere, such as a tow angle printed to all its digits in a title.
        let noisy = e
            .text
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .any(|n| n.split_once('.').is_some_and(|(_, f)| f.len() >= 8));
        if noisy {
            out.push(format!("text {:?} prints a number to float noise", e.text));
        }
    }
    for (i, (a, ab)) in texts.iter().enumerate() {
        for (b, bb) in &texts[i + 1..] {
            if ab.overlaps(bb) {
                out.push(format!("text {:?} overlaps {:?}", a.text, b.text));
            }
        }
    }
    let mut axes: Vec<(String, Vec<(f64, String)>)> = Vec::new();
    for (e, b) in &texts {
        let Ok(v) = e.text.parse::<f64>() else {
            continue;
        };
        let label = e.text.clone();
        if !v.is_finite() || significant_digits(&label) > 6 {
            out.push(format!("tick label {label:?} is not a short decimal"));
        }
        if v == 0.0 && label.starts_with('-') {
            out.push(format!("tick label {label:?} is a negative zero"));
        }
        let (cx, cy) = ((b.0 + b.2) / 2.0, (b.1 + b.3) / 2.0);
        let anchor = e.attr("text-anchor").unwrap_or("start");
        let axis = frames.iter().enumerate().find_map(|(k, f)| {
            if anchor == "end" && b.2 <= f.0 && (f.1 - 10.0..=f.3 + 10.0).contains(&cy) {
                Some((format!("y axis of panel {k}"), cy))
            } else if anchor == "middle" && (f.3..=f.3 + 25.0).contains(&b.1) {
                Some((format!("x axis of panel {k}"), cx))
            } else {
                None
            }
        });
        match axis {
            Some((name, pos)) => match axes.iter_mut().find(|a| a.0 == name) {
                Some(a) => a.1.push((pos, label)),
                None => axes.push((name, vec![(pos, label)])),
            },
            None => out.push(format!("number {label:?} is no tick label")),
        }
    }
    for (name, ticks) in axes {
        axis_problems(&name, ticks, &mut out);
    }

    // Series: a marker colour is a scatter series, a path colour a line series; the legend,
    // outside every frame, shows each with the same kind of symbol.
    let in_plot = |x: f64, y: f64| frames.iter().any(|f| f.contains(x, y));
    let mut scatter: Vec<&str> = Vec::new();
    let mut legend_markers: Vec<&str> = Vec::new();
    let mut lines: Vec<&str> = Vec::new();
    let mut legend_lines: Vec<&str> = Vec::new();
    for e in &elements {
        let marker_box = match e.name.as_str() {
            "circle" => (|| {
                let (x, y, r) = (e.num("cx")?, e.num("cy")?, e.num("r")?);
                Some(Box(x - r, y - r, x + r, y + r))
            })(),
            "rect" if e.attr("fill").is_some_and(|f| f.starts_with('#')) => (|| {
                let (x, y) = (e.num("x")?, e.num("y")?);
                Some(Box(x, y, x + e.num("width")?, y + e.num("height")?))
            })(),
            "polygon" => {
                let xy: Vec<f64> = e
                    .attr("points")
                    .unwrap_or("")
                    .split([' ', ','])
                    .filter_map(|v| v.parse().ok())
                    .collect();
                let (xs, ys): (Vec<f64>, Vec<f64>) = (
                    xy.iter().step_by(2).copied().collect(),
                    xy.iter().skip(1).step_by(2).copied().collect(),
                );
                let fold =
                    |v: &[f64], f: fn(f64, f64) -> f64, init| v.iter().copied().fold(init, f);
                Some(Box(
                    fold(&xs, f64::min, f64::INFINITY),
                    fold(&ys, f64::min, f64::INFINITY),
                    fold(&xs, f64::max, f64::NEG_INFINITY),
                    fold(&ys, f64::max, f64::NEG_INFINITY),
                ))
            }
            _ => None,
        };
        if let (Some(b), Some(colour)) = (marker_box, e.attr("fill")) {
            let (cx, cy) = ((b.0 + b.2) / 2.0, (b.1 + b.3) / 2.0);
            if !b.inside(&canvas, 0.0) {
                out.push(format!("marker at ({cx}, {cy}) leaves the canvas"));
            }
            match frames.iter().find(|f| f.contains(cx, cy)) {
                Some(f) => {
                    if !b.inside(f, 0.0) {
                        out.push(format!("marker at ({cx}, {cy}) is cut by the frame"));
                    }
                    scatter.push(colour);
                }
                None => legend_markers.push(colour),
            }
        }
        let stroke = e
            .attr("stroke")
            .filter(|s| s.starts_with('#') && *s != "#ddd");
        match (e.name.as_str(), stroke) {
            ("path", Some(colour)) => {
                let xy: Vec<f64> = e
                    .attr("d")
                    .unwrap_or("")
                    .split(|c: char| c == ',' || c.is_whitespace() || c == 'M' || c == 'L')
                    .filter_map(|v| v.parse().ok())
                    .collect();
                if xy.chunks(2).any(|p| p.len() == 2 && !in_plot(p[0], p[1])) {
                    out.push(format!("a {colour} curve leaves its frame"));
                }
                lines.push(colour);
            }
            ("line", Some(colour)) => {
                let ends = (e.num("x1"), e.num("y1"), e.num("x2"), e.num("y2"));
                if let (Some(x1), Some(y1), Some(x2), Some(y2)) = ends {
                    if !in_plot(x1, y1) && !in_plot(x2, y2) {
                        legend_lines.push(colour);
                    }
                }
            }
            _ => {}
        }
    }
    for colour in &scatter {
        if legend_lines.contains(colour) {
            out.push(format!("scatter series {colour} has a line in the legend"));
        }
        if !legend_markers.contains(colour) {
            out.push(format!(
                "scatter series {colour} has no marker in the legend"
            ));
        }
    }
    for colour in &lines {
        if !legend_lines.contains(colour) {
            out.push(format!("line series {colour} has no line in the legend"));
        }
    }
    out.sort();
    out.dedup();
    out
}
