//! docs/model.md's "where each piece lives" table names every discrete
//! feature file, and every feature file it names exists (`model/features/`) (the table is
//! checked against the source tree, not against itself).

use std::path::Path;

#[test]
fn model_md_lists_every_feature_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("../../docs/model.md")).expect("docs/model.md");
    let src = root.join("src");
    let mut files: Vec<String> = std::fs::read_dir(src.join("model/features"))
        .expect("src/model/features")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".rs"))
        .map(|f| format!("model/features/{f}"))
        .collect();
    files.sort();
    assert!(files.len() >= 11, "{files:?}");
    for f in &files {
        assert!(
            doc.contains(&format!("`{f}`")),
            "docs/model.md does not name {f}"
        );
    }
    // Every `features/…` the table names is a file.
    for (i, _) in doc.match_indices("`model/features/") {
        let name = &doc[i + 1..];
        let name = &name[..name.find('`').expect("closing backquote")];
        assert!(
            src.join(name).is_file(),
            "docs/model.md names {name}, which does not exist"
        );
    }
}
