//! The checked-in JSON Schema is the one the code generates, and every shipped study parses,
//! validates and carries the yaml-language-server modeline.

use std::path::Path;

#[test]
fn checked_in_schema_is_fresh() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas/study.schema.json");
    let on_disk = std::fs::read_to_string(&path).expect("schemas/study.schema.json exists");
    assert!(
        on_disk == stride::study::json_schema(),
        "schemas/study.schema.json is stale: regenerate it with `cargo run -- schema > schemas/study.schema.json`"
    );
}

#[test]
fn shipped_studies_load_and_carry_the_modeline() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "yaml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with("# yaml-language-server: $schema=../schemas/study.schema.json"),
            "{} lacks the schema modeline",
            path.display()
        );
        if let Err(e) = stride::study::Study::load(&path) {
            panic!("{e}");
        }
        n += 1;
    }
    assert!(n >= 2, "expected shipped studies in studies/");
}
