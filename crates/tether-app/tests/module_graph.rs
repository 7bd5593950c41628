//! No import cycles between the modules of any crate of the workspace.
//!
//! # The rule
//!
//! Every crate's `src/` is read, file by file. A file `src/a/b.rs` or
//! `src/a/b/mod.rs` is the module `a::b`; `src/lib.rs` and `src/main.rs` are
//! the crate root.
//!
//! A **reference** is a path, outside comments and string literals, that
//! starts with `crate::`, `super::` or `self::` — in a `use` declaration
//! (every leaf of a `use a::{b, c::{d, e}}` tree) or anywhere in the code.
//! `super` and `self` are resolved against the module the path is written in
//! (an inline `mod tests { use super::*; }` is inside its file's module).
//! The reference points at the module file that **defines** the item: the
//! longest prefix of the path that is a module file, and when that module
//! only re-exports the next name (`pub use x::Name;`, or a glob `pub use
//! x::*` of a module defining `Name`), the module the re-export comes from,
//! followed to its end. A path naming a module itself points at that module.
//!
//! For every module `M`, its child modules are the nodes of one graph, each
//! standing for its whole subtree: child `A` depends on child `B` when a file
//! in `A`'s subtree refers to a module in `B`'s subtree. Every such graph must
//! be acyclic. A reference between a module and one of its own ancestors or
//! descendants (a child using its parent's items through `super::`, a parent
//! using or re-exporting its children, the parent's `mod` declarations) is
//! not an edge of any graph: a module and its submodules are one unit to
//! the rest of the crate. References inside a `#[cfg(test)]` module are not
//! edges either: a unit test may build its fixture from any module of its
//! crate (`model`'s tests start from `deployment::initial_state`, which
//! itself uses `model`'s state layout; `contact::quad`'s tests use
//! `contact::edge::side`, and `edge` uses `quad::Edge`).
//!
//! So `config ↔ reel` (two children of the root), `cli → commands::envelope`
//! with `commands::run → cli` (the root's children `cli` and `commands`), and
//! `scenario::build ↔ scenario::schema` (two children of `scenario`) are all
//! cycles. Paths through another crate (`tether_core::…`) are not
//! references: the crates themselves form a graph without cycles because
//! Cargo allows no other.
//!
//! Set `TETHER_MODULE_GRAPH_ROOT` to a checkout's root to check that tree
//! instead of this one.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// A module path inside its crate (`[]` is the root).
type ModPath = Vec<String>;

/// One token of Rust source: an identifier or keyword, `::`, or one
/// punctuation character; with its 1-based line.
#[derive(Debug, Clone, PartialEq)]
struct Tok {
    text: String,
    line: usize,
}

/// Splits source into tokens, dropping comments, string, byte-string and
/// character literals, and lifetimes.
fn tokens(src: &str) -> Vec<Tok> {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    let ident_start = |ch: char| ch.is_alphabetic() || ch == '_';
    let ident_char = |ch: char| ch.is_alphanumeric() || ch == '_';
    // Skips a quoted literal whose opening quote is at c[i]; `hashes` > 0
    // or `raw` makes it a raw string (no escapes).
    let skip_string = |i: &mut usize, line: &mut usize, raw: bool, hashes: usize| {
        *i += 1;
        while *i < c.len() {
            match c[*i] {
                '\n' => *line += 1,
                '\\' if !raw => *i += 1,
                '"' if (0..hashes).all(|k| c.get(*i + 1 + k) == Some(&'#')) => {
                    *i += 1 + hashes;
                    return;
                }
                _ => {}
            }
            *i += 1;
        }
    };
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if c[i] == '\n' {
                        line += 1;
                    }
                    i += 1;
                }
            }
        } else if ch == '"' {
            skip_string(&mut i, &mut line, false, 0);
        } else if ch == '\'' {
            // A character literal ('x', '\n', '\u{1F600}') or a lifetime ('a).
            if c.get(i + 1) == Some(&'\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
                while i < c.len() && ident_char(c[i]) {
                    i += 1;
                }
            }
        } else if ident_start(ch) {
            let start = i;
            while i < c.len() && ident_char(c[i]) {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            let prefix = matches!(word.as_str(), "r" | "b" | "br" | "c" | "cr");
            if prefix && c.get(i) == Some(&'"') {
                skip_string(&mut i, &mut line, word.contains('r'), 0);
            } else if prefix && word.contains('r') && c.get(i) == Some(&'#') {
                let hashes = c[i..].iter().take_while(|&&h| h == '#').count();
                if c.get(i + hashes) == Some(&'"') {
                    i += hashes;
                    skip_string(&mut i, &mut line, true, hashes);
                } else {
                    // A raw identifier r#name.
                    i += 1;
                }
            } else if word == "b" && c.get(i) == Some(&'\'') {
                // A byte literal b'x': the quote is handled next round.
            } else {
                out.push(Tok { text: word, line });
            }
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push(Tok {
                text: "::".into(),
                line,
            });
            i += 2;
        } else {
            out.push(Tok {
                text: ch.to_string(),
                line,
            });
            i += 1;
        }
    }
    out
}

/// A path written in a file: its segments (first `crate`, `super`, `self`
/// or a plain name) and line, and whether it is a `pub use` leaf (with the
/// name it is re-exported under).
#[derive(Debug, Clone)]
struct WrittenPath {
    /// The module the path is written in (file module plus inline modules).
    at: ModPath,
    segments: Vec<String>,
    line: usize,
    reexport_as: Option<String>,
}

/// What one file holds: its paths, and the names its top level defines.
#[derive(Debug, Default)]
struct FileScan {
    paths: Vec<WrittenPath>,
    defines: BTreeSet<String>,
    /// Modules of `pub use m::*` (resolved later).
    globs: Vec<WrittenPath>,
}

fn is_ident(t: &str) -> bool {
    t.chars()
        .next()
        .is_some_and(|ch| ch.is_alphabetic() || ch == '_')
}

/// Reads a `use` tree starting at `toks[*i]`, appending each leaf's full
/// path (`prefix` + its segments) to `leaves` as (segments, alias, glob).
fn use_tree(
    toks: &[Tok],
    i: &mut usize,
    prefix: Vec<String>,
    leaves: &mut Vec<(Vec<String>, Option<String>, bool, usize)>,
) {
    let mut path = prefix;
    if toks.get(*i).map(|t| t.text.as_str()) == Some("::") {
        *i += 1; // a leading `::`
    }
    loop {
        let Some(t) = toks.get(*i) else { return };
        let line = t.line;
        match t.text.as_str() {
            "{" => {
                *i += 1;
                loop {
                    match toks.get(*i).map(|t| t.text.as_str()) {
                        Some("}") => {
                            *i += 1;
                            return;
                        }
                        Some(",") => *i += 1,
                        Some(_) => use_tree(toks, i, path.clone(), leaves),
                        None => return,
                    }
                }
            }
            "*" => {
                *i += 1;
                leaves.push((path, None, true, line));
                return;
            }
            s if is_ident(s) => {
                *i += 1;
                if s == "self" && !path.is_empty() {
                    // `a::{self}` names `a` itself.
                } else {
                    path.push(s.to_string());
                }
                match toks.get(*i).map(|t| t.text.as_str()) {
                    Some("::") => *i += 1,
                    Some("as") => {
                        let alias = toks.get(*i + 1).map(|t| t.text.clone());
                        *i += 2;
                        leaves.push((path, alias, false, line));
                        return;
                    }
                    _ => {
                        let name = path.last().cloned();
                        leaves.push((path, name, false, line));
                        return;
                    }
                }
            }
            _ => return,
        }
    }
}

/// Scans one file of module `module`.
fn scan(module: &ModPath, src: &str) -> FileScan {
    let toks = tokens(src);
    let mut scan = FileScan::default();
    // Inline modules: (name, brace depth inside them, whether `#[cfg(test)]`).
    let mut inline: Vec<(String, usize, bool)> = Vec::new();
    let mut depth = 0usize;
    let here = |inline: &[(String, usize, bool)]| {
        let mut m = module.clone();
        m.extend(inline.iter().map(|(n, _, _)| n.clone()));
        m
    };
    let in_test = |inline: &[(String, usize, bool)]| inline.iter().any(|(_, _, t)| *t);
    // `#[cfg(test)]` just before `toks[i]`.
    let cfg_test = |i: usize| {
        i >= 7
            && toks[i - 7..i]
                .iter()
                .map(|t| t.text.as_str())
                .eq(["#", "[", "cfg", "(", "test", ")", "]"])
    };
    let mut i = 0;
    while i < toks.len() {
        let t = toks[i].text.as_str();
        let prev = if i > 0 { toks[i - 1].text.as_str() } else { "" };
        match t {
            "{" => depth += 1,
            "}" => {
                if inline.last().is_some_and(|(_, d, _)| *d == depth) {
                    inline.pop();
                }
                depth = depth.saturating_sub(1);
            }
            "mod" if toks.get(i + 2).is_some_and(|t| t.text == "{") => {
                let test = cfg_test(i) || (prev == "pub" && cfg_test(i - 1));
                inline.push((toks[i + 1].text.clone(), depth + 1, test));
            }
            "struct" | "enum" | "fn" | "const" | "static" | "trait" | "type" | "union" | "mod"
                if depth == 0 =>
            {
                if let Some(n) = toks.get(i + 1).filter(|n| is_ident(&n.text)) {
                    scan.defines.insert(n.text.clone());
                }
            }
            "use" if !in_test(&inline) => {
                let public = prev == "pub" || prev == ")";
                let at = here(&inline);
                let mut j = i + 1;
                let mut leaves = Vec::new();
                use_tree(&toks, &mut j, Vec::new(), &mut leaves);
                for (segments, alias, glob, line) in leaves {
                    let p = WrittenPath {
                        at: at.clone(),
                        segments,
                        line,
                        reexport_as: if public && depth == 0 { alias } else { None },
                    };
                    if glob && public && depth == 0 {
                        scan.globs.push(p.clone());
                    }
                    scan.paths.push(p);
                }
                i = j;
                continue;
            }
            "crate" | "super" | "self"
                if toks.get(i + 1).is_some_and(|n| n.text == "::")
                    && !in_test(&inline)
                    && prev != "::"
                    && prev != "$" =>
            {
                let mut segments = vec![t.to_string()];
                let mut j = i + 1;
                while toks.get(j).is_some_and(|n| n.text == "::")
                    && toks.get(j + 1).is_some_and(|n| is_ident(&n.text))
                {
                    segments.push(toks[j + 1].text.clone());
                    j += 2;
                }
                scan.paths.push(WrittenPath {
                    at: here(&inline),
                    segments,
                    line: toks[i].line,
                    reexport_as: None,
                });
                i = j;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    scan
}

/// One module file's scan and where it is.
struct ModFile {
    file: String,
    scan: FileScan,
}

/// A crate's module files by module path.
struct CrateGraph {
    name: String,
    files: BTreeMap<ModPath, Vec<ModFile>>,
}

impl CrateGraph {
    /// From (path relative to `src/`, text) pairs.
    fn new(name: &str, sources: &[(String, String)]) -> Self {
        let mut files: BTreeMap<ModPath, Vec<ModFile>> = BTreeMap::new();
        for (rel, text) in sources {
            let mut parts: Vec<String> = rel
                .trim_end_matches(".rs")
                .split('/')
                .map(str::to_string)
                .collect();
            if matches!(parts.as_slice(), [one] if one == "lib" || one == "main") {
                parts.clear();
            } else if parts.last().is_some_and(|p| p == "mod") {
                parts.pop();
            }
            let scan = scan(&parts, text);
            files.entry(parts).or_default().push(ModFile {
                file: format!("{name}/src/{rel}"),
                scan,
            });
        }
        CrateGraph {
            name: name.to_string(),
            files,
        }
    }

    /// The absolute module path a written path starts from, or `None` for
    /// a path into another crate.
    fn absolute(&self, p: &WrittenPath) -> Option<Vec<String>> {
        let mut base = p.at.clone();
        let mut segs = p.segments.iter().peekable();
        match segs.peek().map(|s| s.as_str()) {
            Some("crate") => {
                base.clear();
                segs.next();
            }
            Some("super") | Some("self") => {
                while let Some(s) = segs.peek() {
                    match s.as_str() {
                        "super" => {
                            base.pop();
                        }
                        "self" => {}
                        _ => break,
                    }
                    segs.next();
                }
            }
            Some(first) => {
                // A relative path: a child module of the current one, else
                // another crate (or a local name).
                let mut child = p.at.clone();
                child.push(first.to_string());
                if !self.files.contains_key(&child) {
                    return None;
                }
            }
            None => return None,
        }
        base.extend(segs.cloned());
        Some(base)
    }

    /// The module file defining what `path` (absolute) names.
    fn defining_module(&self, path: &[String], hops: usize) -> ModPath {
        let n = (0..=path.len())
            .rev()
            .find(|&n| self.files.contains_key(&path[..n]))
            .unwrap_or(0);
        let module = path[..n].to_vec();
        let Some(name) = path.get(n) else {
            return module;
        };
        if hops > 16 {
            return module;
        }
        let files = &self.files[&module];
        let defines = files.iter().any(|f| f.scan.defines.contains(name));
        if !defines {
            for f in files {
                for p in &f.scan.paths {
                    if p.reexport_as.as_ref() == Some(name) {
                        if let Some(mut abs) = self.absolute(p) {
                            abs.extend(path[n + 1..].iter().cloned());
                            return self.defining_module(&abs, hops + 1);
                        }
                    }
                }
            }
            for f in files {
                for g in &f.scan.globs {
                    let Some(abs) = self.absolute(g) else {
                        continue;
                    };
                    let target = self.defining_module(&abs, hops + 1);
                    let has = self.files.get(&target).is_some_and(|fs| {
                        fs.iter().any(|f| {
                            f.scan.defines.contains(name)
                                || f.scan
                                    .paths
                                    .iter()
                                    .any(|p| p.reexport_as.as_ref() == Some(name))
                        })
                    });
                    if has {
                        let mut abs = abs.clone();
                        abs.extend(path[n..].iter().cloned());
                        return self.defining_module(&abs, hops + 1);
                    }
                }
            }
        }
        module
    }

    /// The cycles: for each module whose children's graph has one, a
    /// description naming the cycle and the references making it.
    fn cycles(&self) -> Vec<String> {
        // level -> (from child, to child) -> evidence
        let mut levels: BTreeMap<ModPath, BTreeMap<(String, String), Vec<String>>> =
            BTreeMap::new();
        for (module, files) in &self.files {
            for f in files {
                for p in &f.scan.paths {
                    let Some(abs) = self.absolute(p) else {
                        continue;
                    };
                    let target = self.defining_module(&abs, 0);
                    let common = module
                        .iter()
                        .zip(&target)
                        .take_while(|(a, b)| a == b)
                        .count();
                    if common == module.len() || common == target.len() {
                        continue; // same module, an ancestor or a descendant
                    }
                    let level = module[..common].to_vec();
                    let from = module[common].clone();
                    let to = target[common].clone();
                    levels
                        .entry(level)
                        .or_default()
                        .entry((from, to))
                        .or_default()
                        .push(format!(
                            "{}:{} `{}` -> {}",
                            f.file,
                            p.line,
                            p.segments.join("::"),
                            show(&target)
                        ));
                }
            }
        }
        let mut found = Vec::new();
        for (level, edges) in &levels {
            for cycle in find_cycles(edges) {
                let name = |c: &String| {
                    let mut m = level.clone();
                    m.push(c.clone());
                    show(&m)
                };
                let mut text = format!(
                    "crate {}: {}",
                    self.name,
                    cycle
                        .iter()
                        .chain(std::iter::once(&cycle[0]))
                        .map(name)
                        .collect::<Vec<_>>()
                        .join(" -> ")
                );
                for w in 0..cycle.len() {
                    let (a, b) = (&cycle[w], &cycle[(w + 1) % cycle.len()]);
                    for e in &edges[&(a.clone(), b.clone())] {
                        text.push_str(&format!("\n    {e}"));
                    }
                }
                found.push(text);
            }
        }
        found
    }
}

fn show(m: &[String]) -> String {
    if m.is_empty() {
        "crate".into()
    } else {
        format!("crate::{}", m.join("::"))
    }
}

/// Every elementary cycle of the graph (at most 100), each starting at its
/// smallest node: a depth-first search from each node through larger ones.
fn find_cycles(edges: &BTreeMap<(String, String), Vec<String>>) -> Vec<Vec<String>> {
    let mut next: BTreeMap<&String, Vec<&String>> = BTreeMap::new();
    for (a, b) in edges.keys() {
        next.entry(a).or_default().push(b);
    }
    fn walk<'a>(
        next: &BTreeMap<&'a String, Vec<&'a String>>,
        start: &'a String,
        path: &mut Vec<&'a String>,
        cycles: &mut Vec<Vec<String>>,
    ) {
        let last = *path.last().expect("the path holds its start");
        for &n in next.get(last).into_iter().flatten() {
            if cycles.len() >= 100 {
                return;
            }
            if n == start {
                cycles.push(path.iter().map(|s| (*s).clone()).collect());
            } else if n > start && !path.contains(&n) {
                path.push(n);
                walk(next, start, path, cycles);
                path.pop();
            }
        }
    }
    let mut cycles = Vec::new();
    for &start in next.keys() {
        walk(&next, start, &mut vec![start], &mut cycles);
    }
    cycles
}

/// Every `.rs` file under `dir`, as (path relative to `dir`, text).
fn sources(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p
                    .strip_prefix(dir)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.push((rel, fs::read_to_string(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn workspace_root() -> PathBuf {
    std::env::var_os("TETHER_MODULE_GRAPH_ROOT").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."),
        PathBuf::from,
    )
}

#[test]
fn module_graph_has_no_cycles() {
    let crates = workspace_root().join("crates");
    let mut names: Vec<PathBuf> = fs::read_dir(&crates)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("src").is_dir())
        .collect();
    names.sort();
    assert!(names.len() >= 3, "found only {names:?}");
    let mut cycles = Vec::new();
    let mut modules = 0;
    for dir in &names {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let g = CrateGraph::new(&name, &sources(&dir.join("src")));
        modules += g.files.len();
        cycles.extend(g.cycles());
    }
    assert!(modules > 50, "read only {modules} modules");
    assert!(
        cycles.is_empty(),
        "{} import cycle(s) between modules:\n{}",
        cycles.len(),
        cycles.join("\n")
    );
}

/// The cycles of a crate given as (file, text) pairs.
fn cycles_of(files: &[(&str, &str)]) -> Vec<String> {
    let sources: Vec<(String, String)> = files
        .iter()
        .map(|(f, t)| (f.to_string(), t.to_string()))
        .collect();
    CrateGraph::new("demo", &sources).cycles()
}

#[test]
fn checker_finds_a_cycle_through_use_groups_and_code_paths() {
    let found = cycles_of(&[
        ("lib.rs", "mod cli; mod commands;"),
        (
            "cli.rs",
            "use crate::{commands::{run::{self, Args as RunArgs}}};",
        ),
        ("commands/mod.rs", "pub mod run;"),
        ("commands/run.rs", "fn f() { let _ = crate::cli::X; }"),
    ]);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].starts_with("crate demo: crate::cli -> crate::commands -> crate::cli"),
        "{found:?}"
    );
    assert!(found[0].contains("demo/src/commands/run.rs:1 `crate::cli::X`"));
}

#[test]
fn checker_follows_re_exports_to_the_defining_file() {
    // config::space uses contact::Quad (defined in contact/quad.rs); quad
    // uses config::QuadConfig (re-exported by config from config/space.rs).
    let found = cycles_of(&[
        ("lib.rs", "pub mod config; pub mod contact;"),
        (
            "config/mod.rs",
            "mod space; pub use space::{QuadConfig, SpaceConfig};",
        ),
        (
            "config/space.rs",
            "pub struct QuadConfig; fn f() { crate::contact::Quad::new(); }",
        ),
        ("contact/mod.rs", "mod quad; pub use quad::Quad;"),
        (
            "contact/quad.rs",
            "use crate::config::QuadConfig; pub struct Quad;",
        ),
    ]);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(found[0].contains("-> crate::contact::quad"), "{found:?}");
    assert!(found[0].contains("-> crate::config::space"), "{found:?}");
}

#[test]
fn checker_finds_sibling_cycles_through_super() {
    let found = cycles_of(&[
        ("lib.rs", "mod scenario;"),
        ("scenario/mod.rs", "mod build; mod schema; mod read;"),
        (
            "scenario/build.rs",
            "use super::read::Tab; pub const D: f64 = 1.0;",
        ),
        ("scenario/read.rs", "use super::schema::suggest;"),
        ("scenario/schema.rs", "const X: f64 = super::build::D;"),
    ]);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].starts_with(
            "crate demo: crate::scenario::build -> crate::scenario::read -> \
             crate::scenario::schema -> crate::scenario::build"
        ),
        "{found:?}"
    );
}

#[test]
fn checker_ignores_parents_comments_strings_tests_and_other_crates() {
    let found = cycles_of(&[
        ("lib.rs", "pub mod a; pub mod b; pub use a::A;"),
        // A parent using its child, the child using the parent's items.
        (
            "a/mod.rs",
            "mod c; pub struct A; fn f() { c::g(); self::c::g(); }",
        ),
        (
            "a/c.rs",
            "use super::A; use super::*; pub fn g() {} \
             mod tests { use super::*; use crate::a::c::g; }",
        ),
        (
            "b.rs",
            "// use crate::a::A;\n/* crate::a::A */ const S: &str = \"crate::a::A\"; \
             const R: &str = r#\"crate::a\"#; use tether_core::crate_name; \
             fn f<'a>(x: &'a str) -> char { let _ = crate::A; 'c' }",
        ),
        // b -> a (via the root re-export), and a -> b only in comments and
        // in a test module.
        (
            "a/d.rs",
            "// crate::b::S\n#[cfg(test)]\nmod tests { use crate::b::S; fn t() { crate::b::f(); } }",
        ),
    ]);
    assert!(found.is_empty(), "{found:?}");
}
