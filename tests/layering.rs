//! The layer map of `src/lib.rs`: each layer `use`s only the layers before it. One sibling use
//! is allowed: `viz` builds on `eval` (its sweep hook, policies and episode records), never the
//! other way round.

use std::collections::HashMap;
use std::path::Path;

fn layer_rank() -> HashMap<&'static str, usize> {
    // sim → obs, reward → env → rl, eval, viz → cli
    HashMap::from([
        ("sim", 0),
        ("obs", 1),
        ("reward", 1),
        ("env", 2),
        ("rl", 3),
        ("eval", 3),
        ("viz", 3),
        ("cli", 4),
    ])
}

/// (user, used) pairs of the same rank that are allowed.
const ALLOWED_SIBLINGS: [(&str, &str); 1] = [("viz", "eval")];

fn visit(dir: &Path, files: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            visit(&p, files);
        } else if p.extension().is_some_and(|e| e == "rs") {
            files.push(p);
        }
    }
}

#[test]
fn layers_only_use_earlier_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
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
