//! The repository's sources, README and docs cite the specification as "docs/model.md section N"
//! (and docs/build.md, ...). Every such reference must name a file of `docs/` that exists and,
//! when it names sections, headings `## N.` that exist in it; and no file may cite the
//! specification by the names it had before it was committed, which a reader of the repository
//! cannot open. Plain string scanning over the files a reader would read: *.rs, *.md, *.toml,
//! C, C++ and Python sources, Makefiles and `.ci/run`, skipping `target*/` and `.git/`.

use std::path::{Path, PathBuf};

/// This file: its examples of bad references are data, not references.
const THIS_FILE: &str = "tests/cli/docs_refs.rs";

/// Names under which the specification and the build notes circulated before `docs/` existed.
/// Spelled in pieces so that this file does not match itself.
const FORMER_NAMES: [&str; 3] = [
    concat!("MODEL", ".md"),
    concat!("BUILD", "-NOTES"),
    concat!("shared", " folder"),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn is_scanned(relative: &Path) -> bool {
    let name = relative.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let ext = relative.extension().and_then(|e| e.to_str()).unwrap_or("");
    matches!(
        ext,
        "rs" | "md" | "toml" | "c" | "h" | "cpp" | "hpp" | "py" | "sh"
    ) || name == "Makefile"
        || relative == Path::new(".ci/run")
}

fn walk(dir: &Path, root: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        if kind.is_dir() {
            let skipped = name == ".git"
                || name.starts_with("target")
                || (name.starts_with('.') && name != ".ci");
            if !skipped {
                walk(&path, root, out);
            }
        } else if kind.is_file() {
            let relative = path.strip_prefix(root).unwrap().to_path_buf();
            if is_scanned(&relative) && relative != Path::new(THIS_FILE) {
                out.push(relative);
            }
        }
    }
}

fn scanned_files() -> Vec<PathBuf> {
    let root = root();
    let mut files = Vec::new();
    walk(&root, &root, &mut files);
    files.sort();
    files
}

/// A reference found in a text: its line (from 1), the document ("docs/NAME.md") and the
/// sections it names (empty for the document as a whole).
#[derive(Debug, PartialEq)]
struct Reference {
    line: usize,
    doc: String,
    sections: Vec<String>,
}

/// After a newline inside a reference, the comment leader of the next line.
fn skip_comment_leader(s: &str) -> &str {
    let s = s.trim_start_matches([' ', '\t']);
    let s = ["//!", "///", "//", "*", "#", "--"]
        .iter()
        .find_map(|p| s.strip_prefix(p))
        .unwrap_or(s);
    s.trim_start_matches([' ', '\t'])
}

/// Spaces, and at most one line break followed by a comment leader.
fn skip_gap(s: &str) -> &str {
    let t = s.trim_start_matches([' ', '\t']);
    match t.strip_prefix("\r\n").or_else(|| t.strip_prefix('\n')) {
        Some(rest) => skip_comment_leader(rest),
        None => t,
    }
}

/// A section number at the start of `s` ("8", "6.2"; a trailing full stop is not part of it).
fn number(s: &str) -> Option<(String, &str)> {
    let digits = s.bytes().take_while(u8::is_ascii_digit).count();
    if digits == 0 {
        return None;
    }
    let mut end = digits;
    if let Some(fraction) = s[end..].strip_prefix('.') {
        let more = fraction.bytes().take_while(u8::is_ascii_digit).count();
        if more > 0 {
            end += 1 + more;
        }
    }
    Some((s[..end].to_string(), &s[end..]))
}

/// The sections named by "section 8", "sections 1-6", "sections 3 and 5", "sections 2, 4",
/// "sections 1..9" at the start of `s`.
fn sections(s: &str) -> Vec<String> {
    let s = skip_gap(s);
    let s = s.strip_prefix(',').map(skip_gap).unwrap_or(s);
    let lower = s.to_ascii_lowercase();
    let Some(after) = lower
        .strip_prefix("sections")
        .or_else(|| lower.strip_prefix("section"))
        .or_else(|| lower.strip_prefix('\u{a7}'))
    else {
        return Vec::new();
    };
    let mut rest = skip_gap(&s[s.len() - after.len()..]);
    let mut out: Vec<String> = Vec::new();
    while let Some((n, tail)) = number(rest) {
        out.push(n);
        let range = ["..", "-", "\u{2013}", " to "]
            .iter()
            .find_map(|sep| tail.strip_prefix(sep));
        if let Some(r) = range {
            if let Some((m, tail)) = number(r.trim_start()) {
                if let (Ok(a), Ok(b)) = (out.last().unwrap().parse::<u32>(), m.parse::<u32>()) {
                    out.extend((a + 1..=b).map(|k| k.to_string()));
                } else {
                    out.push(m);
                }
                rest = tail;
            } else {
                break;
            }
        } else {
            rest = tail;
        }
        let list = [", ", " and ", ",", " or "]
            .iter()
            .find_map(|sep| rest.strip_prefix(sep));
        match list {
            Some(r) if number(r.trim_start()).is_some() => rest = r.trim_start(),
            _ => break,
        }
    }
    out
}

/// Every "docs/NAME.md" in `text`, with the sections that follow it.
fn references(text: &str) -> Vec<Reference> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = text[from..].find("docs/") {
        let start = from + at;
        from = start + "docs/".len();
        let tail = &text[from..];
        let name_len = tail
            .bytes()
            .take_while(|b| b.is_ascii_alphanumeric() || *b == b'_' || *b == b'-')
            .count();
        if name_len == 0 || !tail[name_len..].starts_with(".md") {
            continue;
        }
        let doc = format!("docs/{}.md", &tail[..name_len]);
        let after = &tail[name_len + ".md".len()..];
        out.push(Reference {
            line: text[..start].matches('\n').count() + 1,
            doc,
            sections: sections(after),
        });
    }
    out
}

/// The section numbers of a markdown document: "## 8. Reference values" gives "8",
/// "### 6.2 Humps" gives "6.2".
fn headings(doc: &str) -> Vec<String> {
    doc.lines()
        .filter(|l| l.starts_with('#'))
        .filter_map(|l| number(l.trim_start_matches('#').trim_start()))
        .map(|(n, _)| n)
        .collect()
}

/// The broken references of `text` (of file `file`): "file:line: ..." for each.
fn check(file: &str, text: &str, doc_text: &dyn Fn(&str) -> Option<String>) -> Vec<String> {
    let mut bad = Vec::new();
    for r in references(text) {
        let Some(doc) = doc_text(&r.doc) else {
            bad.push(format!("{file}:{}: {} does not exist", r.line, r.doc));
            continue;
        };
        let have = headings(&doc);
        for s in &r.sections {
            if !have.contains(s) {
                bad.push(format!(
                    "{file}:{}: {} has no section {s} (its sections: {})",
                    r.line,
                    r.doc,
                    have.join(", ")
                ));
            }
        }
    }
    bad
}

fn read_doc(doc: &str) -> Option<String> {
    std::fs::read_to_string(root().join(doc)).ok()
}

#[test]
fn every_docs_reference_points_at_an_existing_section() {
    let files = scanned_files();
    assert!(
        files.iter().any(|f| f == Path::new("README.md")),
        "the walk from {} found no README.md",
        root().display()
    );
    let mut bad = Vec::new();
    let mut found = 0;
    for file in &files {
        let Ok(text) = std::fs::read_to_string(root().join(file)) else {
            continue;
        };
        found += references(&text).len();
        bad.extend(check(&file.display().to_string(), &text, &read_doc));
    }
    println!("{found} references to docs/ in {} files", files.len());
    // The code cites the model some 40 times: finding few means the scan is broken.
    assert!(found >= 20, "only {found} references to docs/ found");
    assert!(
        bad.is_empty(),
        "{} broken reference(s) to docs/:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn no_file_cites_the_specification_by_a_former_name() {
    let mut bad = Vec::new();
    for file in scanned_files() {
        let Ok(text) = std::fs::read_to_string(root().join(&file)) else {
            continue;
        };
        for (i, line) in text.lines().enumerate() {
            for name in FORMER_NAMES {
                if line.contains(name) {
                    bad.push(format!(
                        "{}:{}: cites {name}, which is not in the repository \
                         (docs/model.md, docs/build.md are)",
                        file.display(),
                        i + 1
                    ));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn the_scanner_reads_the_forms_the_code_uses() {
    let refs = references(
        "x (docs/model.md section 8) y\n\
         //! docs/model.md sections 1-6 and\n\
         /// as in docs/model.md\n\
         /// section 4, and docs/build.md.\n\
         see [docs/model.md](docs/model.md), docs/model.md sections 3 and 5, \
         docs/model.md section 6.2. docs/ and docs/x.txt",
    );
    let got: Vec<(usize, &str, Vec<&str>)> = refs
        .iter()
        .map(|r| {
            (
                r.line,
                r.doc.as_str(),
                r.sections.iter().map(String::as_str).collect(),
            )
        })
        .collect();
    assert_eq!(
        got,
        [
            (1, "docs/model.md", vec!["8"]),
            (2, "docs/model.md", vec!["1", "2", "3", "4", "5", "6"]),
            (3, "docs/model.md", vec!["4"]),
            (4, "docs/build.md", vec![]),
            (5, "docs/model.md", vec![]),
            (5, "docs/model.md", vec![]),
            (5, "docs/model.md", vec!["3", "5"]),
            (5, "docs/model.md", vec!["6.2"]),
        ]
    );
    assert_eq!(
        headings("# Title\n## 1. One\ntext 2.\n## 10. Ten\n### 6.2 Sub\n## Sources\n"),
        ["1", "10", "6.2"]
    );
}

#[test]
fn a_missing_section_or_document_is_reported_with_file_and_line() {
    let docs = |doc: &str| (doc == "docs/model.md").then(|| "## 1. A\n## 2. B\n".to_string());
    let text = "ok docs/model.md section 2\nbad docs/model.md sections 2-3\ngone docs/nope.md\n";
    assert_eq!(
        check("src/x.rs", text, &docs),
        [
            "src/x.rs:2: docs/model.md has no section 3 (its sections: 1, 2)",
            "src/x.rs:3: docs/nope.md does not exist",
        ]
    );
}
