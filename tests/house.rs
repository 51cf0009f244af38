//! The layout's rules, checked on the sources (issue 13):
//! - no import circles: no file uses (through `crate::`, `super::`,
//!   `self::` or a child module's name) a file that uses it back, however
//!   long the way round; a module file re-exporting or declaring its own
//!   children (`pub use child::…`, `mod child;`) is its facade, not a use;
//! - `src/` is wiring: every file small.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The workspace's crates (their `src/`).
const CRATES: [&str; 8] = [
    "rt-core",
    "motion-profiles",
    "bridges",
    "recordings",
    "driver",
    "studies",
    "bench",
    ".",
];

/// Longest file of the binary's `src/` (wiring: options, a call, printing).
const MAX_WIRING_LINES: usize = 200;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("dir").flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file below `src` (`cueing/gate/mod.rs` → cueing, gate).
fn module_of(src: &Path, f: &Path) -> Vec<String> {
    let rel = f.strip_prefix(src).expect("below src").with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The file that holds the longest prefix of `path` that is a module.
fn file_of(src: &Path, path: &[String]) -> Option<PathBuf> {
    (1..=path.len()).rev().find_map(|n| {
        let p = path[..n].iter().fold(src.to_path_buf(), |p, s| p.join(s));
        [p.with_extension("rs"), p.join("mod.rs")]
            .into_iter()
            .find(|c| c.is_file())
    })
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The `a::b::c` paths following each occurrence of `head::` in `line`
/// (not inside a longer identifier or path).
fn paths_after<'a>(line: &'a str, head: &str) -> Vec<Vec<&'a str>> {
    let pat = format!("{head}::");
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = line[from..].find(&pat) {
        let at = from + i;
        from = at + pat.len();
        let before = line[..at].chars().next_back();
        if before.is_some_and(|c| is_ident(c) || c == ':') {
            continue;
        }
        let rest = &line[from..];
        let mut parts = Vec::new();
        for seg in rest.split("::") {
            let ident: &str = &seg[..seg.find(|c: char| !is_ident(c)).unwrap_or(seg.len())];
            if ident.is_empty() {
                break;
            }
            parts.push(ident);
            if ident.len() != seg.len() {
                break;
            }
        }
        out.push(parts);
    }
    out
}

/// `t` without a leading `pub`, `pub(crate)`, `pub(super)`, `pub(in …)`.
fn strip_visibility(t: &str) -> &str {
    if let Some(rest) = t.strip_prefix("pub(") {
        return rest.find(") ").map_or(t, |i| &rest[i + 2..]);
    }
    t.strip_prefix("pub ").unwrap_or(t)
}

/// Each file's uses of other files of its crate.
fn uses(src: &Path) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut edges = BTreeMap::new();
    for f in &files {
        let me = module_of(src, f);
        let text = std::fs::read_to_string(f).expect("read");
        let children: BTreeSet<String> = text
            .lines()
            .filter_map(|l| {
                strip_visibility(l.trim())
                    .strip_prefix("mod ")
                    .and_then(|m| m.strip_suffix(';'))
                    .map(str::to_string)
            })
            .collect();
        let mut to = BTreeSet::new();
        // Inside an inline `mod x { … }` (the tests, at a file's end),
        // `super` is the file itself.
        let mut inline = false;
        for line in text.lines() {
            let t = line.trim();
            if t.starts_with("//") {
                continue;
            }
            if strip_visibility(t).starts_with("mod ") && t.ends_with('{') {
                inline = true;
            }
            let item = strip_visibility(t);
            let mut targets: Vec<Vec<String>> = Vec::new();
            for (head, base) in [
                ("crate", Vec::new()),
                (
                    "super",
                    if inline {
                        me.clone()
                    } else {
                        me[..me.len().saturating_sub(1)].to_vec()
                    },
                ),
                ("self", me.clone()),
            ] {
                for p in paths_after(line, head) {
                    let mut full = base.clone();
                    // `super::super::…` climbs further.
                    let ups = p.iter().take_while(|s| **s == "super").count();
                    full.truncate(full.len().saturating_sub(ups));
                    full.extend(p[ups..].iter().map(|s| s.to_string()));
                    targets.push(full);
                }
            }
            for ch in &children {
                for p in paths_after(line, ch) {
                    let mut full = me.clone();
                    full.push(ch.clone());
                    full.extend(p.iter().map(|s| s.to_string()));
                    targets.push(full);
                }
            }
            for t in targets {
                let Some(file) = file_of(src, &t) else {
                    continue;
                };
                // A module's own `mod child;` declares, it does not use.
                let declares = item.starts_with("mod ") && module_of(src, &file).starts_with(&me);
                if file != *f && !declares {
                    to.insert(file);
                }
            }
        }
        edges.insert(f.clone(), to);
    }
    edges
}

/// The circles of `edges` (Tarjan's strongly connected components of more
/// than one file).
fn circles(edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Vec<Vec<PathBuf>> {
    struct T<'a> {
        edges: &'a BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        index: BTreeMap<&'a PathBuf, usize>,
        low: BTreeMap<&'a PathBuf, usize>,
        stack: Vec<&'a PathBuf>,
        out: Vec<Vec<PathBuf>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a PathBuf) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        for w in t.edges.get(v).into_iter().flatten() {
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).expect("low");
                *lv = (*lv).min(lw);
            } else if t.stack.contains(&w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).expect("low");
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                comp.push(w.clone());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

#[test]
fn no_file_imports_a_file_that_imports_it_back() {
    let mut found = Vec::new();
    for c in CRATES {
        let src = root().join(c).join("src");
        for comp in circles(&uses(&src)) {
            found.push(
                comp.iter()
                    .map(|p| p.strip_prefix(root()).unwrap_or(p).display().to_string())
                    .collect::<Vec<_>>()
                    .join(" <-> "),
            );
        }
    }
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

#[test]
fn the_checker_finds_a_circle_when_there_is_one() {
    let dir = std::env::temp_dir().join(format!("house-{}", std::process::id()));
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("m")).expect("dir");
    for (f, text) in [
        (
            "lib.rs",
            "pub mod a;\npub mod b;\npub mod m;\npub use a::A;\n",
        ),
        ("a.rs", "use crate::b::B;\npub struct A;\n"),
        ("b.rs", "pub struct B(crate::a::A);\n"),
        // A module file re-exporting its children, the children importing
        // each other through their own files: no circle.
        ("m/mod.rs", "mod c;\nmod d;\npub use c::C;\npub use d::D;\n"),
        ("m/c.rs", "use super::d::D;\npub struct C(D);\n"),
        ("m/d.rs", "pub struct D;\n"),
    ] {
        std::fs::write(src.join(f), text).expect("write");
    }
    let c = circles(&uses(&src));
    assert_eq!(c.len(), 1, "{c:?}");
    let names: BTreeSet<String> = c[0]
        .iter()
        .map(|p| p.file_name().expect("name").to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["a.rs", "b.rs"].map(String::from).into());
    // A child reaching a sibling through the module file (which
    // re-exports it): a circle.
    std::fs::write(src.join("m/c.rs"), "use super::D;\npub struct C(D);\n").expect("write");
    assert_eq!(circles(&uses(&src)).len(), 2);
}

#[test]
fn the_binary_is_wiring_in_small_files() {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    for f in files {
        let text = std::fs::read_to_string(&f).expect("read");
        let n = text.lines().count();
        assert!(
            n <= MAX_WIRING_LINES,
            "{}: {n} lines; src/ is wiring (options, a call, printing)",
            f.display()
        );
        for domain in [
            "impl ModelVisitor",
            "plotters::",
            "Executive::new",
            "thread::spawn",
        ] {
            assert!(
                !text.contains(domain),
                "{}: `{domain}` belongs in a library crate, not in src/",
                f.display()
            );
        }
    }
}
