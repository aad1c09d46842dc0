//! The structure of `src/`, read from the code's own paths:
//! 1. the layer map of `src/lib.rs`: each layer `use`s only the layers before it. One sibling
//!    use is allowed: `viz` builds on `eval` (its sweep hook, policies and episode records),
//!    never the other way round;
//! 2. the folder map inside `src/rl` (its `mod.rs` lists it): `ops` → `loss` → `networks` →
//!    `config`, `checkpoint` → `ppo` → `train`, each folder using only those before it;
//! 3. no import circle anywhere: neither between files nor between the rooms of any folder
//!    (its files and subfolders, a subfolder counted as one room);
//!
//! 4. every `mod.rs` is a face: the folder's doc, its module list and re-exports, no
//!    definitions; and no file imports a face of a folder it lies in (its own `mod.rs` or an
//!    ancestor's): it names the file that defines what it uses, so no arrow runs back up.
//!
//! A file imports another when it names a path `crate::…`, `super::…` or `self::…` (in a `use`
//! or inline) that resolves to the other file's module or to an item inside it. Comments,
//! strings and test code (`#[cfg(test)]` modules, inline or in their own file) are left out.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

fn layer_rank() -> HashMap<&'static str, usize> {
    // sim → obs, reward → env → rl, eval, viz → agents → cli
    HashMap::from([
        ("sim", 0),
        ("obs", 1),
        ("reward", 1),
        ("env", 2),
        ("rl", 3),
        ("eval", 3),
        ("viz", 3),
        ("agents", 4),
        ("cli", 5),
    ])
}

/// (user, used) pairs of the same rank that are allowed.
const ALLOWED_SIBLINGS: [(&str, &str); 1] = [("viz", "eval")];

/// The folders of `src/rl`, bottom to top (the order of `src/rl/mod.rs`).
fn rl_rank() -> HashMap<&'static str, usize> {
    HashMap::from([
        ("ops", 0),
        ("loss", 1),
        ("networks", 2),
        ("config", 3),
        ("checkpoint", 3),
        ("ppo", 4),
        ("train", 5),
    ])
}

fn visit(dir: &Path, files: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            visit(&p, files);
        } else if p.extension().is_some_and(|e| e == "rs") {
            files.push(p);
        }
    }
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn layers_only_use_earlier_layers() {
    let src = src_dir();
    let ranks = layer_rank();
    let mut files = Vec::new();
    visit(&src, &mut files);
    let mut violations = Vec::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let Some(layer) = rel.components().next().and_then(|c| c.as_os_str().to_str()) else {
            continue;
        };
        let Some(&own) = ranks.get(layer.trim_end_matches(".rs")) else {
            continue;
        };
        let text = std::fs::read_to_string(&f).unwrap();
        for (i, line) in text.lines().enumerate() {
            for (pos, _) in line.match_indices("crate::") {
                let used: String = line[pos + 7..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if let Some(&r) = ranks.get(used.as_str())
                    && r > own
                    && used != layer
                {
                    violations.push(format!("{}:{}: {layer} uses {used}", rel.display(), i + 1));
                }
                let layer_name = layer.trim_end_matches(".rs");
                if let Some(&r) = ranks.get(used.as_str())
                    && r == own
                    && used != layer_name
                    && !ALLOWED_SIBLINGS.contains(&(layer_name, used.as_str()))
                {
                    violations.push(format!(
                        "{}:{}: {layer} uses sibling layer {used}",
                        rel.display(),
                        i + 1
                    ));
                }
            }
        }
    }
    assert!(
        violations.is_empty(),
        "layering violations:\n{}",
        violations.join("\n")
    );
}

/// A module path, e.g. `["rl", "networks", "mlp"]` for `src/rl/networks/mlp/mod.rs`.
type Module = Vec<String>;

/// The crate's files as modules, test files left out.
struct Crate {
    files: BTreeMap<Module, PathBuf>,
}

impl Crate {
    fn read() -> Self {
        let src = src_dir();
        let mut paths = Vec::new();
        visit(&src, &mut paths);
        let mut files = BTreeMap::new();
        for p in paths {
            let rel = p.strip_prefix(&src).unwrap().with_extension("");
            let mut m: Module = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if matches!(m.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                m.pop();
            }
            files.insert(m, p);
        }
        // `#[cfg(test)] mod x;` declares a test file.
        let mut tests = Vec::new();
        for (m, p) in &files {
            let text = strip(&std::fs::read_to_string(p).unwrap());
            let mut rest = text.as_str();
            while let Some(at) = rest.find("#[cfg(test)]") {
                rest = &rest[at + 12..];
                let decl = rest.trim_start();
                let decl = decl.strip_prefix("pub ").unwrap_or(decl);
                if let Some(d) = decl.strip_prefix("mod ") {
                    let name: String = d
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if d[name.len()..].trim_start().starts_with(';') {
                        let mut t = m.clone();
                        t.push(name);
                        tests.push(t);
                    }
                }
            }
        }
        for t in tests {
            files.remove(&t);
        }
        Self { files }
    }

    /// The longest prefix of `parts` that is a file of the crate.
    fn module_file(&self, parts: &[String]) -> Option<Module> {
        (0..=parts.len())
            .rev()
            .map(|k| parts[..k].to_vec())
            .find(|m| self.files.contains_key(m))
    }

    /// File → the files it imports (by module path).
    fn imports(&self) -> BTreeMap<Module, BTreeSet<Module>> {
        let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
        for (m, p) in &self.files {
            let text = without_test_block(&strip(&std::fs::read_to_string(p).unwrap()));
            let out = edges.entry(m.clone()).or_default();
            for (head, tails) in paths(&text) {
                let base: Module = match head {
                    "crate" => Vec::new(),
                    "self" => m.clone(),
                    _ => m[..m.len().saturating_sub(1)].to_vec(),
                };
                for tail in tails {
                    let mut full = base.clone();
                    full.extend(tail);
                    let Some(target) = self.module_file(&full) else {
                        continue;
                    };
                    // The crate root and the file itself tie nothing; a folder's own face
                    // (an ancestor `mod.rs`) is an arrow up, reported by
                    // `no_file_imports_its_own_folders_face`.
                    if target.is_empty() || &target == m {
                        continue;
                    }
                    out.insert(target);
                }
            }
        }
        edges
    }
}

/// The source without comments and string literals (each replaced by a space).
fn strip(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            out.push(' ');
        } else if b[i..].starts_with(b"/*") {
            let end = src[i + 2..].find("*/").map_or(b.len(), |e| i + 2 + e + 2);
            i = end;
            out.push(' ');
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push(' ');
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || b[i + 1] == b'\\') {
            // a char literal ('"', '\'', '\\'): skip it so its quote opens no string
            let close = src[i + 1..].find('\'').map_or(b.len(), |e| i + 1 + e);
            let close = if b[i + 1] == b'\\' {
                src[i + 3..].find('\'').map_or(b.len(), |e| i + 3 + e)
            } else {
                close
            };
            i = close + 1;
            out.push(' ');
        } else {
            let ch = src[i..].chars().next().unwrap();
            out.push(ch);
            i += ch.len_utf8();
        }
    }
    out
}

/// The source up to its inline test module (`#[cfg(test)] mod … {`, at a file's end).
fn without_test_block(src: &str) -> String {
    let mut rest = src;
    let mut kept = 0;
    while let Some(at) = rest.find("#[cfg(test)]") {
        let after = rest[at + 12..].trim_start();
        let after = after.strip_prefix("pub ").unwrap_or(after);
        if let Some(d) = after.strip_prefix("mod ") {
            let name_len = d
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .count();
            if d[name_len..].trim_start().starts_with('{') {
                return src[..kept + at].to_string();
            }
        }
        kept += at + 12;
        rest = &rest[at + 12..];
    }
    src.to_string()
}

fn ident(s: &str) -> &str {
    let n = s
        .char_indices()
        .find(|(_, c)| !(c.is_alphanumeric() || *c == '_'))
        .map_or(s.len(), |(i, _)| i);
    &s[..n]
}

/// Every `crate::a::b…`, `super::…`, `self::…` path: its head and the segment lists it names
/// (one, or one per item of a `::{…}` group).
fn paths(src: &str) -> Vec<(&'static str, Vec<Module>)> {
    let mut found = Vec::new();
    for head in ["crate", "super", "self"] {
        let mut from = 0;
        while let Some(at) = src[from..].find(head) {
            let start = from + at;
            from = start + head.len();
            let before = src[..start].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            let mut rest = &src[from..];
            let mut segs = Vec::new();
            while let Some(r) = rest.strip_prefix("::") {
                let id = ident(r);
                if id.is_empty() {
                    break;
                }
                segs.push(id.to_string());
                rest = &r[id.len()..];
            }
            if segs.is_empty() {
                continue;
            }
            let mut tails = vec![segs.clone()];
            if let Some(group) = rest.strip_prefix("::{") {
                let end = group.find('}').unwrap_or(group.len());
                for item in group[..end].split(',') {
                    let item = item.split(" as ").next().unwrap_or("").trim();
                    if item.is_empty() || item == "self" {
                        continue;
                    }
                    let mut t = segs.clone();
                    t.extend(item.split("::").map(|s| ident(s.trim()).to_string()));
                    tails.push(t);
                }
            }
            found.push((head, tails));
        }
    }
    found
}

/// Strongly connected sets of more than one node (Tarjan).
fn circles<N: Ord + Clone>(edges: &BTreeMap<N, BTreeSet<N>>) -> Vec<Vec<N>> {
    struct Walk<'a, N> {
        edges: &'a BTreeMap<N, BTreeSet<N>>,
        index: BTreeMap<N, usize>,
        low: BTreeMap<N, usize>,
        stack: Vec<N>,
        on: BTreeSet<N>,
        out: Vec<Vec<N>>,
    }
    impl<N: Ord + Clone> Walk<'_, N> {
        fn visit(&mut self, v: &N) {
            let i = self.index.len();
            self.index.insert(v.clone(), i);
            self.low.insert(v.clone(), i);
            self.stack.push(v.clone());
            self.on.insert(v.clone());
            for w in self.edges.get(v).into_iter().flatten() {
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let lw = self.low[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if self.on.contains(w) {
                    let iw = self.index[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[v] == self.index[v] {
                let mut c = Vec::new();
                loop {
                    let w = self.stack.pop().unwrap();
                    self.on.remove(&w);
                    let done = &w == v;
                    c.push(w);
                    if done {
                        break;
                    }
                }
                if c.len() > 1 {
                    self.out.push(c);
                }
            }
        }
    }
    let mut walk = Walk {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !walk.index.contains_key(v) {
            walk.visit(v);
        }
    }
    walk.out
}

fn show(m: &Module) -> String {
    if m.is_empty() {
        "src".into()
    } else {
        format!("src/{}", m.join("/"))
    }
}

#[test]
fn no_file_imports_form_a_circle() {
    let krate = Crate::read();
    let found = circles(&krate.imports());
    let text: Vec<String> = found
        .iter()
        .map(|c| c.iter().map(show).collect::<Vec<_>>().join(" ↔ "))
        .collect();
    assert!(
        found.is_empty(),
        "import circles between files:\n{}",
        text.join("\n")
    );
}

#[test]
fn no_folder_has_rooms_that_form_a_circle() {
    let krate = Crate::read();
    let imports = krate.imports();
    let folders: BTreeSet<Module> = krate
        .files
        .keys()
        .flat_map(|m| (0..m.len()).map(move |k| m[..k].to_vec()))
        .collect();
    let mut found = Vec::new();
    for folder in folders {
        // Each file under `folder` as the room it lies in: the folder's direct child.
        let room = |m: &Module| -> Option<Module> {
            (m.len() > folder.len() && m.starts_with(&folder))
                .then(|| m[..folder.len() + 1].to_vec())
        };
        let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
        for (a, targets) in &imports {
            let Some(ra) = room(a) else { continue };
            for b in targets {
                if let Some(rb) = room(b)
                    && rb != ra
                {
                    edges.entry(ra.clone()).or_default().insert(rb);
                }
            }
        }
        for c in circles(&edges) {
            found.push(format!(
                "in {}: {}",
                show(&folder),
                c.iter().map(show).collect::<Vec<_>>().join(" ↔ ")
            ));
        }
    }
    assert!(
        found.is_empty(),
        "import circles between the rooms of a folder:\n{}",
        found.join("\n")
    );
}

#[test]
fn rl_folders_only_use_earlier_folders() {
    let krate = Crate::read();
    let ranks = rl_rank();
    let rl_folder =
        |m: &Module| -> Option<String> { (m.len() >= 3 && m[0] == "rl").then(|| m[1].clone()) };
    let mut violations = Vec::new();
    for (a, targets) in krate.imports() {
        let Some(fa) = rl_folder(&a) else { continue };
        let Some(&ra) = ranks.get(fa.as_str()) else {
            continue;
        };
        for b in targets {
            let Some(fb) = rl_folder(&b) else { continue };
            let Some(&rb) = ranks.get(fb.as_str()) else {
                continue;
            };
            if fb != fa && rb >= ra {
                violations.push(format!(
                    "{} uses {} (rl/{fa} may use only folders before it)",
                    show(&a),
                    show(&b)
                ));
            }
        }
    }
    let known: BTreeSet<&str> = ranks.keys().copied().collect();
    let on_disk: BTreeSet<String> = krate
        .files
        .keys()
        .filter(|m| m.len() >= 3 && m[0] == "rl")
        .map(|m| m[1].clone())
        .collect();
    for f in &on_disk {
        assert!(
            known.contains(f.as_str()),
            "src/rl/{f}/ is on no floor of the rl map: add it to rl_rank()"
        );
    }
    assert!(
        violations.is_empty(),
        "rl folder-order violations:\n{}",
        violations.join("\n")
    );
}

#[test]
fn the_circle_check_sees_a_circle() {
    // The checks above would pass on a parser that found nothing: this one must find its two.
    let a: Module = vec!["x".into(), "a".into()];
    let b: Module = vec!["x".into(), "b".into()];
    let c: Module = vec!["x".into(), "c".into()];
    let edges = BTreeMap::from([
        (a.clone(), BTreeSet::from([b.clone()])),
        (b.clone(), BTreeSet::from([a.clone(), c.clone()])),
        (c.clone(), BTreeSet::new()),
    ]);
    assert_eq!(circles(&edges).len(), 1);
    let src = "use crate::rl::{ops::adam::Adam, loss};\nuse super::x; // crate::nope\nlet s = \"crate::no\";";
    let found = paths(&strip(src));
    let names: Vec<String> = found
        .iter()
        .flat_map(|(h, t)| t.iter().map(move |t| format!("{h}::{}", t.join("::"))))
        .collect();
    assert_eq!(
        names,
        [
            "crate::rl",
            "crate::rl::ops::adam::Adam",
            "crate::rl::loss",
            "super::x"
        ]
    );
    // And the real crate has imports to check.
    let imports = Crate::read().imports();
    assert!(imports.values().map(BTreeSet::len).sum::<usize>() > 100);
}

/// Whether `target` is the face of a folder that `m` lies in (a proper ancestor module).
fn is_own_face(m: &Module, target: &Module) -> bool {
    !target.is_empty() && target.len() < m.len() && m.starts_with(target)
}

#[test]
fn no_file_imports_its_own_folders_face() {
    let krate = Crate::read();
    let mut found = Vec::new();
    for (m, targets) in krate.imports() {
        for t in targets.iter().filter(|t| is_own_face(&m, t)) {
            found.push(format!(
                "{} imports {}/mod.rs, the face of a folder it lies in: name the file that defines the item",
                show(&m),
                show(t)
            ));
        }
    }
    assert!(
        found.is_empty(),
        "arrows that run back up:\n{}",
        found.join("\n")
    );
}

/// The definitions a file holds outside its test code: lines at brace depth 0 that open an
/// item other than `mod` and `use`.
fn definitions(src: &str) -> Vec<String> {
    const ITEMS: [&str; 10] = [
        "fn ",
        "struct ",
        "enum ",
        "trait ",
        "impl",
        "const ",
        "static ",
        "type ",
        "union ",
        "macro_rules!",
    ];
    let text = without_test_block(&strip(src));
    let mut depth = 0usize;
    let mut found = Vec::new();
    for line in text.lines() {
        if depth == 0 {
            let mut l = line.trim_start();
            while let Some(rest) = l.strip_prefix("#[") {
                l = rest.split_once(']').map_or("", |(_, r)| r).trim_start();
            }
            for vis in ["pub(crate) ", "pub(super) ", "pub "] {
                if let Some(rest) = l.strip_prefix(vis) {
                    l = rest;
                }
            }
            for q in ["unsafe ", "async ", "extern "] {
                if let Some(rest) = l.strip_prefix(q) {
                    l = rest;
                }
            }
            if ITEMS.iter().any(|k| l.starts_with(k)) {
                found.push(line.trim().to_string());
            }
        }
        for c in line.chars() {
            match c {
                '{' => depth += 1,
                '}' => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
    }
    found
}

#[test]
fn every_mod_rs_is_a_face() {
    let krate = Crate::read();
    let mut found = Vec::new();
    for p in krate.files.values() {
        if !p.ends_with("mod.rs") && !p.ends_with("lib.rs") {
            continue;
        }
        for d in definitions(&std::fs::read_to_string(p).unwrap()) {
            found.push(format!(
                "{}: `{d}`: move the definition into a named file of the folder",
                p.strip_prefix(src_dir()).unwrap_or(p).display()
            ));
        }
    }
    assert!(
        found.is_empty(),
        "mod.rs files that hold definitions:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_face_checks_see_a_definition_and_an_arrow_up() {
    let face =
        "//! doc\npub mod a;\npub use a::{X, y};\n#[cfg(test)]\nmod tests {\n    fn t() {}\n}\n";
    assert!(definitions(face).is_empty(), "{:?}", definitions(face));
    let room = "pub mod a;\n#[derive(Clone)]\npub struct Config {\n    fn_like: u8,\n}\nimpl Config {}\npub(crate) fn run() {}\n";
    assert_eq!(definitions(room).len(), 3, "{:?}", definitions(room));
    let m: Module = vec!["sim".into(), "rng".into(), "fast".into()];
    assert!(is_own_face(&m, &vec!["sim".into(), "rng".into()]));
    assert!(is_own_face(&m, &vec!["sim".into()]));
    assert!(!is_own_face(&m, &vec!["sim".into(), "math".into()]));
    assert!(!is_own_face(&m, &Vec::new()));
}
