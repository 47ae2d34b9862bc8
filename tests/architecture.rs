//! The layers of docs/ARCHITECTURE.md, held by the code: the graph of paths between the
//! files of each crate (`use` items, paths in expressions and types, `$crate::` in macros,
//! test modules included) has no circle, and in the `cfbs` crate no file names a file of a
//! higher layer. The analysis reads the sources as text (comments and literals skipped),
//! and is shown to find a planted circle and a planted upward use.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path inside a crate (`[]` is the crate root).
type ModPath = Vec<String>;

/// The tokens that matter for paths: identifiers (with `$crate` as one), `::`, braces,
/// `;`, `,` and anything else as a single character.
fn tokens(src: &str) -> Vec<String> {
    let b: Vec<char> = src.chars().collect();
    let (mut out, mut i) = (Vec::new(), 0);
    while i < b.len() {
        let c = b[i];
        if c == '/' && b.get(i + 1) == Some(&'/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && b.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c == 'r' && (b.get(i + 1) == Some(&'"') || b.get(i + 1) == Some(&'#')) && !prev_ident(&b, i) {
            // a raw string r"..." or r#"..."#
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push("r".into());
                i += 1;
                continue;
            }
            j += 1;
            'raw: while j < b.len() {
                if b[j] == '"' && (0..hashes).all(|h| b.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break 'raw;
                }
                j += 1;
            }
            i = j;
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                i += if b[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
        } else if c == '\'' {
            // a char literal ('x', '\n', '\u{..}') or a lifetime ('a)
            if b.get(i + 1) == Some(&'\\') {
                i += 2;
                while i < b.len() && b[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if b.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
            }
        } else if c == '$' && src[char_offset(src, i)..].starts_with("$crate") {
            out.push("$crate".into());
            i += 6;
        } else if c.is_alphanumeric() || c == '_' {
            let s = i;
            while i < b.len() && (b[i].is_alphanumeric() || b[i] == '_') {
                i += 1;
            }
            out.push(b[s..i].iter().collect());
        } else if c == ':' && b.get(i + 1) == Some(&':') {
            out.push("::".into());
            i += 2;
        } else {
            if !c.is_whitespace() {
                out.push(c.to_string());
            }
            i += 1;
        }
    }
    out
}

fn prev_ident(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

fn char_offset(s: &str, chars: usize) -> usize {
    s.char_indices().nth(chars).map_or(s.len(), |(o, _)| o)
}

fn is_ident(t: &str) -> bool {
    t.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_')
}

/// The paths a file names, each as the absolute module path it starts from plus its
/// segments, read from the tokens of the file at module path `at`.
fn paths(at: &ModPath, toks: &[String]) -> Vec<ModPath> {
    // modules declared in each (inline) module of this file: `mod x;` or `mod x { ... }`
    let mut children: BTreeMap<ModPath, BTreeSet<String>> = BTreeMap::new();
    {
        let (mut stack, mut depth) = (vec![(at.clone(), 0usize)], 0usize);
        for (k, t) in toks.iter().enumerate() {
            match t.as_str() {
                "{" => depth += 1,
                "}" => {
                    depth = depth.saturating_sub(1);
                    if stack.len() > 1 && stack.last().is_some_and(|(_, d)| *d == depth + 1) {
                        stack.pop();
                    }
                }
                "mod" if k + 2 < toks.len() && is_ident(&toks[k + 1]) => {
                    let here = stack.last().expect("the file's module").0.clone();
                    children.entry(here.clone()).or_default().insert(toks[k + 1].clone());
                    if toks[k + 2] == "{" {
                        let mut inner = here;
                        inner.push(toks[k + 1].clone());
                        stack.push((inner, depth + 1));
                    }
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    let (mut stack, mut depth) = (vec![(at.clone(), 0usize)], 0usize);
    let mut k = 0;
    while k < toks.len() {
        let t = toks[k].as_str();
        match t {
            "{" => depth += 1,
            "}" => {
                depth = depth.saturating_sub(1);
                if stack.len() > 1 && stack.last().is_some_and(|(_, d)| *d == depth + 1) {
                    stack.pop();
                }
            }
            "mod" if k + 2 < toks.len() && toks[k + 2] == "{" => {
                let mut inner = stack.last().expect("module").0.clone();
                inner.push(toks[k + 1].clone());
                stack.push((inner, depth + 1));
                depth += 1;
                k += 3;
                continue;
            }
            _ => {}
        }
        let here = stack.last().expect("module").0.clone();
        // a path starts here (not after `::`, and followed by `::`: `pub(crate)` is none)
        let starts = !(k > 0 && toks[k - 1] == "::") && toks.get(k + 1).is_some_and(|n| n == "::");
        let start: Option<ModPath> = match t {
            _ if !starts => None,
            "crate" | "$crate" => Some(Vec::new()),
            "super" => Some(here[..here.len().saturating_sub(1)].to_vec()),
            "self" => Some(here.clone()),
            _ if children.get(&here).is_some_and(|c| c.contains(t)) => Some(here.clone()),
            _ => None,
        };
        let Some(mut base) = start else {
            k += 1;
            continue;
        };
        if !matches!(t, "crate" | "$crate" | "super" | "self") {
            base.push(t.to_string());
        }
        k = path_tail(toks, k + 1, base, &mut out);
    }
    out
}

/// Reads `:: seg :: seg ...` (and a use tree's `{a, b::c}`) from token `k` after `base`;
/// pushes every full path; returns the token after it.
fn path_tail(toks: &[String], mut k: usize, mut base: ModPath, out: &mut Vec<ModPath>) -> usize {
    while k + 1 < toks.len() && toks[k] == "::" {
        let next = &toks[k + 1];
        if next == "super" {
            base.pop();
            k += 2;
        } else if is_ident(next) && next != "self" {
            base.push(next.clone());
            k += 2;
        } else if next == "{" {
            k += 2;
            loop {
                match toks.get(k).map(String::as_str) {
                    None => return k,
                    Some("}") => return k + 1,
                    Some(",") => k += 1,
                    Some("self") => {
                        out.push(base.clone());
                        k += 1;
                    }
                    Some(s) if is_ident(s) => {
                        let mut b = base.clone();
                        b.push(s.to_string());
                        k = path_tail(toks, k + 1, b, out);
                    }
                    Some(_) => k += 1,
                }
            }
        } else {
            break;
        }
    }
    out.push(base);
    k
}

/// A crate's files by module path, from `(relative path, text)` pairs under its `src/`.
fn modules(files: &[(String, String)]) -> BTreeMap<ModPath, (String, String)> {
    files
        .iter()
        .filter(|(p, _)| p != "main.rs")
        .map(|(p, text)| {
            let mut m: ModPath = p.trim_end_matches(".rs").split('/').map(String::from).collect();
            if matches!(m.last().map(String::as_str), Some("mod" | "lib")) {
                m.pop();
            }
            (m, (p.clone(), text.clone()))
        })
        .collect()
}

/// The graph between a crate's files: file -> the files its paths land in.
fn graph(files: &[(String, String)]) -> BTreeMap<String, BTreeSet<String>> {
    let mods = modules(files);
    let root_mods: BTreeSet<&str> = mods.keys().filter(|m| m.len() == 1).map(|m| m[0].as_str()).collect();
    // names the crate root re-exports from other crates (`pub use cfbs_core::{checks, ..}`)
    let root_toks = mods.get(&Vec::new()).map(|(_, t)| tokens(t)).unwrap_or_default();
    let mut foreign = BTreeSet::new();
    for w in root_toks.windows(2) {
        if w[0] == "use" && !matches!(w[1].as_str(), "crate" | "self" | "super") && !root_mods.contains(w[1].as_str()) {
            foreign.insert(w[1].clone());
        }
    }
    let mut reexported = BTreeSet::new();
    {
        let mut out = Vec::new();
        let mut k = 0;
        while k + 1 < root_toks.len() {
            if root_toks[k] == "use" && foreign.contains(&root_toks[k + 1]) {
                k = path_tail(&root_toks, k + 2, vec![root_toks[k + 1].clone()], &mut out);
                // `use x as y`
                if root_toks.get(k).is_some_and(|t| t == "as") {
                    reexported.insert(root_toks[k + 1].clone());
                }
            } else {
                k += 1;
            }
        }
        reexported.extend(out.iter().filter_map(|p| p.last().cloned()));
    }
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, (file, text)) in &mods {
        let entry = g.entry(file.clone()).or_default();
        for p in paths(m, &tokens(text)) {
            if p.first().is_some_and(|s| !root_mods.contains(s.as_str()) && reexported.contains(s)) {
                continue; // another crate's, through the root's re-export
            }
            let target = (0..=p.len()).rev().map(|n| &p[..n]).find_map(|pre| mods.get(pre));
            if let Some((to, _)) = target {
                if to != file {
                    entry.insert(to.clone());
                }
            }
        }
    }
    g
}

/// The graph's circles: its strongly connected components of more than one file.
fn circles(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Tarjan, iteratively enough for a few hundred files
    struct T<'a> {
        g: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let i = t.index.len();
        t.index.insert(v, i);
        t.low.insert(v, i);
        t.stack.push(v);
        t.on.insert(v);
        let g = t.g;
        for w in g.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut c = Vec::new();
            loop {
                let w = t.stack.pop().expect("on the stack");
                t.on.remove(w);
                c.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if c.len() > 1 {
                c.sort();
                t.out.push(c);
            }
        }
    }
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

/// The `cfbs` crate's layers, lowest first (docs/ARCHITECTURE.md): a file's layer is that
/// of the longest prefix of its path listed here.
const LAYERS: [&[&str]; 12] = [
    &["fault.rs", "filter.rs", "input.rs", "poly.rs", "sdp", "sos", "gains.rs", "scenario"],
    &["outcome"],
    &["report"],
    &["certify"],
    &["run.rs"],
    &["campaign"],
    &["navigation"],
    &["vehicle/"],
    &["vehicles"],
    &["registry.rs", "regress.rs"],
    &["cli"],
    &["lib.rs"],
];

fn layer(file: &str) -> Option<usize> {
    LAYERS
        .iter()
        .enumerate()
        .flat_map(|(i, l)| l.iter().map(move |p| (i, *p)))
        .filter(|(_, p)| file.starts_with(p))
        .max_by_key(|(_, p)| p.len())
        .map(|(i, _)| i)
}

/// Every use of a higher layer's file, as `from -> to`.
fn upward(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let mut out = Vec::new();
    for (from, tos) in g {
        for to in tos {
            match (layer(from), layer(to)) {
                (Some(a), Some(b)) if b > a => out.push(format!("{from} (layer {a}) -> {to} (layer {b})")),
                (None, _) => out.push(format!("{from}: in no layer")),
                _ => {}
            }
        }
    }
    out.sort();
    out.dedup();
    out
}

fn read_crate(src: &Path) -> Vec<(String, String)> {
    fn walk(dir: &Path, root: &Path, out: &mut Vec<(String, String)>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .expect("a source folder")
            .map(|e| e.expect("entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, root, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(root).expect("under src").to_string_lossy().replace('\\', "/");
                out.push((rel, std::fs::read_to_string(&p).expect("readable source")));
            }
        }
    }
    let mut out = Vec::new();
    walk(src, src, &mut out);
    out
}

fn show(g: &BTreeMap<String, BTreeSet<String>>, c: &[String]) -> String {
    let inside: BTreeSet<&String> = c.iter().collect();
    c.iter()
        .flat_map(|a| g[a].iter().filter(|b| inside.contains(b)).map(move |b| format!("  {a} -> {b}")))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn no_crate_has_a_circle_of_files() {
    for src in [
        "src",
        "crates/cfbs-core/src",
        "crates/cfbs-derivations/src",
        "crates/cfbs-kernel/src",
    ] {
        let files = read_crate(Path::new(src));
        assert!(files.len() > 5, "{src}: read its files");
        let g = graph(&files);
        let edges: usize = g.values().map(BTreeSet::len).sum();
        assert!(edges > files.len(), "{src}: the files use each other ({edges} uses found)");
        let c = circles(&g);
        let text: Vec<String> = c.iter().map(|c| show(&g, c)).collect();
        assert!(c.is_empty(), "{src}: circles of files:\n{}", text.join("\n\n"));
    }
}

#[test]
fn the_cfbs_crate_uses_only_its_own_and_lower_layers() {
    let g = graph(&read_crate(Path::new("src")));
    let up = upward(&g);
    assert!(up.is_empty(), "uses against the layers:\n{}", up.join("\n"));
    // the list has no stale entry: each names files
    for p in LAYERS.iter().flat_map(|l| l.iter()) {
        assert!(g.keys().any(|f| f.starts_with(p)), "layer entry {p}: no such file");
    }
}

fn planted(files: &[(&str, &str)]) -> Vec<(String, String)> {
    files.iter().map(|(p, t)| (p.to_string(), t.to_string())).collect()
}

#[test]
fn a_planted_circle_is_found_whichever_way_the_path_is_written() {
    let cases: [&[(&str, &str)]; 6] = [
        // a use item and a path in an expression
        &[
            ("lib.rs", "pub mod a; pub mod b;"),
            ("a.rs", "use crate::b::f;"),
            ("b.rs", "fn g() { crate::a::h() }"),
        ],
        // a use tree, and `super` from a child
        &[
            ("lib.rs", "pub mod a; pub mod b;"),
            ("a.rs", "use crate::{b::{x, y}};"),
            ("b.rs", "pub fn x() {} pub fn y() { super::a::z() }"),
        ],
        // a parent's bare path to its child, and the child's `super`
        &[
            ("lib.rs", "pub mod m;"),
            ("m/mod.rs", "mod c; pub fn f() { c::g() }"),
            ("m/c.rs", "pub fn g() { super::f() }"),
        ],
        // a macro's `$crate`, and a test module's `super::super`
        &[
            ("lib.rs", "pub mod a; pub mod b;"),
            ("a.rs", "macro_rules! m { () => { $crate::b::X } }"),
            ("b.rs", "#[cfg(test)] mod tests { use super::super::a::Y; }"),
        ],
        // through the crate root's own item
        &[
            ("lib.rs", "pub mod a; pub use a::A; pub fn f() {}"),
            ("a.rs", "pub struct A; fn g() { crate::f() }"),
        ],
        // three files
        &[
            ("lib.rs", "pub mod a; pub mod b; pub mod c;"),
            ("a.rs", "use crate::b::X;"),
            ("b.rs", "use crate::c::Y;"),
            ("c.rs", "use crate::a::Z;"),
        ],
    ];
    for files in cases {
        let g = graph(&planted(files));
        assert_eq!(circles(&g).len(), 1, "{files:?}: {g:?}");
    }
    // and none where the paths are in comments, strings, another crate or a test's `super`
    let clean = planted(&[
        (
            "lib.rs",
            "pub mod a; pub mod b; pub use other_crate::{c, d}; pub use kernel_crate as k;",
        ),
        (
            "a.rs",
            "use crate::b::X; // crate::b and crate::a\n fn f() { let s = \"crate::a::x\"; crate::c::y(); crate::k::z(); }",
        ),
        ("b.rs", "/* crate::a::X */ pub struct X; #[cfg(test)] mod tests { use super::X; }"),
    ]);
    let g = graph(&clean);
    assert!(circles(&g).is_empty(), "{g:?}");
    assert_eq!(g["a.rs"], BTreeSet::from(["b.rs".to_string()]), "{g:?}");
}

#[test]
fn a_planted_upward_use_is_found() {
    // the run engine naming a vehicle
    let mut g = graph(&read_crate(Path::new("src")));
    assert!(upward(&g).is_empty());
    g.get_mut("run.rs").expect("the run engine").insert("vehicles/auv/mod.rs".into());
    assert_eq!(upward(&g), vec!["run.rs (layer 4) -> vehicles/auv/mod.rs (layer 8)".to_string()]);
}

/// Where a file's code (comments and its unit tests left out) names one of the vehicles
/// cfbs ships: `file:line: name`.
fn vehicle_names(files: &[(String, String)]) -> Vec<String> {
    const NAMES: [&str; 5] = ["auv", "bluerov2", "second_order", "cetus", "heave"];
    let mut out = Vec::new();
    for (file, text) in files {
        let code = text.split("#[cfg(test)]").next().unwrap_or_default();
        for (n, line) in code.lines().enumerate() {
            let line = line.split("//").next().unwrap_or_default().to_ascii_lowercase();
            for w in line.split(|c: char| !c.is_ascii_alphanumeric() && c != '_') {
                if NAMES.contains(&w) {
                    out.push(format!("{file}:{}: {w}", n + 1));
                }
            }
        }
    }
    out
}

/// The kernel knows no vehicle: the built-in systems' derivations are in
/// `cfbs-derivations`, and the kernel's code names none of them.
#[test]
fn the_kernel_names_no_vehicle() {
    let kernel = read_crate(Path::new("crates/cfbs-kernel/src"));
    assert!(kernel.len() > 5);
    let found = vehicle_names(&kernel);
    assert!(found.is_empty(), "the kernel names a vehicle:\n{}", found.join("\n"));
    let derivations = read_crate(Path::new("crates/cfbs-derivations/src"));
    assert!(vehicle_names(&derivations).len() > 10, "the derivations are where the vehicles are");
    let planted = planted(&[
        ("system.rs", "//! the AUV, in a comment\npub const X: &str = \"auv\";\n"),
        ("rate.rs", "#[cfg(test)]\nmod tests { const Y: &str = \"bluerov2\"; }\n"),
    ]);
    assert_eq!(vehicle_names(&planted), ["system.rs:2: auv"]);
}
