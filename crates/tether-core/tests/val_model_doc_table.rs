//! docs/model.md's "where each piece lives" table against the source tree:
//! every file or folder it names exists under `crates/tether-core/src/`, and
//! every force model (each file of `src/forces/`) is in it.

use std::path::Path;

/// The backticked paths of the table's second column.
fn table_paths(doc: &str) -> Vec<String> {
    let start = doc
        .find("Where each piece lives")
        .expect("docs/model.md has the table");
    let mut paths = Vec::new();
    for line in doc[start..].lines().skip(1) {
        let line = line.trim();
        if line.is_empty() && !paths.is_empty() {
            break;
        }
        let Some(cell) = line.strip_prefix('|').and_then(|l| l.split('|').nth(1)) else {
            continue;
        };
        for (i, part) in cell.split('`').enumerate() {
            if i % 2 == 1 {
                paths.push(part.to_string());
            }
        }
    }
    paths
}

#[test]
fn where_each_piece_lives_matches_the_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("../../docs/model.md")).unwrap();
    let paths = table_paths(&doc);
    assert!(paths.len() > 10, "table read: {paths:?}");
    let src = root.join("src");
    for p in &paths {
        assert!(
            src.join(p).exists(),
            "docs/model.md names `{p}`, not in src/"
        );
    }
    for entry in std::fs::read_dir(src.join("forces")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let path = format!("forces/{name}");
        assert!(
            paths.contains(&path),
            "force model `{path}` is missing from docs/model.md's table"
        );
    }
}
