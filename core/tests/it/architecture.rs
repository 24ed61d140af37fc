//! The module graph of `core/src` has no cycle (docs/architecture.md, "The core's module graph").
//!
//! Each file is a module (`lib.rs` the crate root, `x/mod.rs` the module `x`); an edge A -> B is
//! a path in A's code (a `use`, or an inline `crate::`, `super::` or `self::` path) that names an
//! item of B, re-exports followed to the module that defines the item. `mod` declarations are not
//! edges, and neither are comments or the `#[cfg(test)]` modules at the end of a file (unit tests
//! may build on anything in the crate).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module: its path from the crate root ("" for the root) and its code.
struct Module {
    path: String,
    code: String,
}

fn modules(src: &Path) -> Vec<Module> {
    let mut out = Vec::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            if p.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = p.strip_prefix(src).unwrap().with_extension("");
            let mut segs: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if segs.last().is_some_and(|s| s == "mod" || s == "lib") {
                segs.pop();
            }
            let text = std::fs::read_to_string(&p).unwrap();
            out.push(Module {
                path: segs.join("::"),
                code: code_of(&text),
            });
        }
    }
    out
}

/// The code of a file: without comments and without its trailing `#[cfg(test)] mod ...` block.
fn code_of(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut end = lines.len();
    for (i, l) in lines.iter().enumerate() {
        if l.trim() == "#[cfg(test)]"
            && lines
                .get(i + 1)
                .is_some_and(|n| n.trim_start().starts_with("mod "))
        {
            end = i;
            break;
        }
    }
    lines[..end]
        .iter()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every path of the code that starts with `crate`, `super` or `self`, as segments, with the
/// `use` trees expanded (`use a::{b, c::d}` gives a::b and a::c::d).
fn paths(code: &str) -> Vec<Vec<String>> {
    let chars: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let at_word = i == 0 || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '_');
        if at_word {
            for root in ["crate", "super", "self"] {
                let r: Vec<char> = root.chars().collect();
                if chars[i..].starts_with(&r) && chars[i + r.len()..].starts_with(&[':', ':']) {
                    let (trees, next) = tree(&chars, i);
                    out.extend(trees);
                    i = next;
                    break;
                }
            }
        }
        i += 1;
    }
    out
}

/// The paths of the use tree (or plain path) starting at `i`, and the index after it.
fn tree(chars: &[char], mut i: usize) -> (Vec<Vec<String>>, usize) {
    let mut prefix = Vec::new();
    loop {
        let start = i;
        while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
            i += 1;
        }
        if i > start {
            prefix.push(chars[start..i].iter().collect::<String>());
        }
        while i < chars.len() && chars[i].is_whitespace() {
            i += 1;
        }
        if chars[i..].starts_with(&[':', ':']) {
            i += 2;
            while i < chars.len() && chars[i].is_whitespace() {
                i += 1;
            }
            if i < chars.len() && chars[i] == '{' {
                i += 1;
                let mut out = Vec::new();
                loop {
                    while i < chars.len() && (chars[i].is_whitespace() || chars[i] == ',') {
                        i += 1;
                    }
                    if i >= chars.len() || chars[i] == '}' {
                        return (out, i + 1);
                    }
                    let (sub, next) = tree(chars, i);
                    for s in sub {
                        out.push(prefix.iter().cloned().chain(s).collect());
                    }
                    i = next;
                    // Skip `as name`.
                    while i < chars.len() && !matches!(chars[i], ',' | '}') {
                        i += 1;
                    }
                }
            }
            continue;
        }
        return (vec![prefix], i);
    }
}

/// The module a path names an item of, relative to the module `from`, following re-exports;
/// `None` for a path outside the crate's modules.
fn resolve(
    from: &str,
    path: &[String],
    known: &BTreeSet<String>,
    reexports: &BTreeMap<(String, String), Vec<String>>,
    depth: usize,
) -> Option<String> {
    let mut segs: Vec<String> = if from.is_empty() {
        Vec::new()
    } else {
        from.split("::").map(str::to_owned).collect()
    };
    let mut rest = path;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            segs.clear();
            rest = &rest[1..];
        }
        _ => {
            while let Some(first) = rest.first() {
                match first.as_str() {
                    "super" => {
                        segs.pop();
                    }
                    "self" => {}
                    _ => break,
                }
                rest = &rest[1..];
            }
        }
    }
    let mut module = segs.join("::");
    let mut k = 0;
    while k < rest.len() {
        let candidate = if module.is_empty() {
            rest[k].clone()
        } else {
            format!("{module}::{}", rest[k])
        };
        if !known.contains(&candidate) {
            break;
        }
        module = candidate;
        k += 1;
    }
    if let (Some(item), true) = (rest.get(k), depth < 16) {
        if let Some(target) = reexports.get(&(module.clone(), item.clone())) {
            let full: Vec<String> = target
                .iter()
                .cloned()
                .chain(rest[k + 1..].to_vec())
                .collect();
            return resolve(&module, &full, known, reexports, depth + 1);
        }
    }
    Some(module)
}

/// The re-exports of every module: (module, name) -> the path it re-exports.
fn reexports(mods: &[Module]) -> BTreeMap<(String, String), Vec<String>> {
    let mut map = BTreeMap::new();
    for m in mods {
        for stmt in m.code.split(';') {
            let t = stmt.trim_start();
            let body = ["pub use ", "pub(crate) use ", "pub(super) use "]
                .iter()
                .find_map(|p| t.strip_prefix(p));
            let Some(body) = body else { continue };
            let chars: Vec<char> = body.chars().collect();
            let (trees, _) = tree(&chars, 0);
            for p in trees {
                if let Some(last) = p.last() {
                    map.insert((m.path.clone(), last.clone()), p.clone());
                }
            }
        }
    }
    map
}

/// The module graph of the crate at `src`: module -> the modules its code names items of.
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mods = modules(src);
    let known: BTreeSet<String> = mods.iter().map(|m| m.path.clone()).collect();
    let re = reexports(&mods);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for m in &mods {
        let edges = g.entry(m.path.clone()).or_default();
        for p in paths(&m.code) {
            if let Some(to) = resolve(&m.path, &p, &known, &re, 0) {
                if to != m.path {
                    edges.insert(to);
                }
            }
        }
    }
    g
}

/// A cycle of the graph, if it has one.
fn cycle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_owned(), 1);
        stack.push(n.to_owned());
        for m in g.get(n).into_iter().flatten() {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let from = stack.iter().position(|s| s == m).unwrap();
                    let mut c = stack[from..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_owned(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, g, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn the_core_module_graph_has_no_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let g = graph(&src);
    assert!(g.len() > 30, "modules not found: {:?}", g.keys());
    // The checker sees edges through `use` trees, inline paths and re-exports.
    assert!(g["plate"].contains("stability"), "{:?}", g["plate"]);
    assert!(g["stability::scan"].contains("stability::branches"));
    if let Some(c) = cycle(&g) {
        panic!("import cycle in core/src: {}", c.join(" -> "));
    }
    // The graph, for docs/architecture.md (`-- --nocapture` shows it).
    for (m, to) in &g {
        let name = |s: &str| {
            if s.is_empty() {
                "lib".to_owned()
            } else {
                s.to_owned()
            }
        };
        let to: Vec<String> = to.iter().map(|s| name(s)).collect();
        eprintln!("{} -> {}", name(m), to.join(", "));
    }
}

/// The checker itself finds a cycle, through a re-export and a `super` path.
#[test]
fn the_module_graph_checker_finds_a_cycle() {
    let dir = std::env::temp_dir().join(format!("towsteer-graph-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("a")).unwrap();
    std::fs::write(
        dir.join("lib.rs"),
        "pub mod a;\npub mod b;\npub use b::Thing;\n",
    )
    .unwrap();
    std::fs::write(dir.join("a/mod.rs"), "mod c;\npub use c::Other;\n").unwrap();
    std::fs::write(dir.join("a/c.rs"), "use crate::Thing;\npub struct Other;\n").unwrap();
    std::fs::write(dir.join("b.rs"), "pub struct Thing(crate::a::Other);\n").unwrap();
    let g = graph(&dir);
    assert!(g["a::c"].contains("b"), "{g:?}");
    assert!(g["b"].contains("a::c"), "{g:?}");
    assert!(cycle(&g).is_some());
    std::fs::write(dir.join("a/c.rs"), "pub struct Other;\n").unwrap();
    assert!(cycle(&graph(&dir)).is_none(), "{:?}", graph(&dir));
    let _ = std::fs::remove_dir_all(&dir);
}
