//! Issue 32, the command-line tool's layout: its modules import each other without a circle,
//! its tests include no file by path (they link the library), no file of it is over 900 lines,
//! and the one little-endian codec is `plugin_api`'s (the MPI engine and the plugin-host protocol
//! both speak it).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The top-level module of a file of `src/` (`src/analyse/section.rs` -> `analyse`), `None` for
/// the crate root and `main.rs`.
fn module_of(file: &Path) -> Option<String> {
    let rel = file.strip_prefix(root().join("src")).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    let name = first.trim_end_matches(".rs");
    (name != "lib" && name != "main").then(|| name.to_string())
}

/// The top-level modules `text` names as `crate::NAME`.
fn uses(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in text.match_indices("crate::") {
        // `towsteer_crate::` and the like are not this crate.
        if text[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &text[i + "crate::".len()..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // A module, not an item of the root (`crate::Failure`).
        if name.chars().next().is_some_and(|c| c.is_ascii_lowercase()) {
            out.insert(name);
        }
    }
    out
}

#[test]
fn the_modules_of_the_tool_import_each_other_without_a_circle() {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in sources(&root().join("src")) {
        let Some(m) = module_of(&file) else { continue };
        let text = std::fs::read_to_string(&file).unwrap();
        let entry = graph.entry(m.clone()).or_default();
        entry.extend(uses(&text).into_iter().filter(|u| *u != m));
    }
    assert!(graph.contains_key("analyse") && graph["analyse"].contains("analysis"));
    // Depth-first search for a back edge.
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == m) {
            let mut circle = path[at..].to_vec();
            circle.push(m.to_string());
            return Some(circle);
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.to_string());
        for next in graph.get(m).into_iter().flatten() {
            if let Some(c) = visit(next, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for m in graph.keys() {
        if let Some(circle) = visit(m, &graph, &mut Vec::new(), &mut done) {
            panic!("an import circle: {}", circle.join(" -> "));
        }
    }
}

#[test]
fn the_tests_include_no_file_by_path_and_no_file_is_over_900_lines() {
    let mut files = sources(&root().join("src"));
    files.extend(sources(&root().join("tests/cli")));
    assert!(files.len() > 30, "{} files", files.len());
    let attribute = ["#[", "path"].concat();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        assert!(
            !text.contains(&attribute),
            "{} includes a file by path",
            f.display()
        );
        let lines = text.lines().count();
        assert!(lines <= 900, "{}: {lines} lines", f.display());
    }
}

#[test]
fn the_little_endian_codec_is_written_once() {
    let codec = root().join("plugin_api/src/codec.rs");
    // The messages of the tool and of the plugin hosts; `src/fmu.rs` reads the header of an ELF
    // file, a format of its own.
    let mut files: Vec<PathBuf> = sources(&root().join("src"))
        .into_iter()
        .filter(|f| !f.ends_with("fmu.rs"))
        .collect();
    files.extend(sources(&root().join("plugin_api/src/process")));
    let encoding = ["to_le", "_bytes"].concat();
    let decoding = ["from_le", "_bytes"].concat();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        assert!(
            !text.contains(&encoding) && !text.contains(&decoding),
            "{} encodes bytes itself instead of through {}",
            f.display(),
            codec.display()
        );
    }
    let text = std::fs::read_to_string(&codec).unwrap();
    assert!(text.contains(&encoding) && text.contains(&decoding));
}
