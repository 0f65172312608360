//! The JSON Schemas in `assets/schemas/` must equal the ones generated from the types.
//! Regenerate with `cargo xtask schemas`.

use std::path::PathBuf;

#[test]
fn checked_in_schemas_match_the_types() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/schemas");
    let mut stale = Vec::new();
    for (name, schema) in orcestra_plan::schema::all_schemas() {
        let path = dir.join(format!("{name}.schema.json"));
        let expected = orcestra_plan::schema::schema_text(&schema);
        match std::fs::read_to_string(&path) {
            Ok(found) if found == expected => {}
            Ok(_) => stale.push(format!("{} differs", path.display())),
            Err(e) => stale.push(format!("{}: {e}", path.display())),
        }
    }
    assert!(
        stale.is_empty(),
        "stale JSON Schemas (run `cargo xtask schemas`): {stale:#?}"
    );
}

#[test]
fn every_schema_names_its_version_field() {
    for (name, schema) in orcestra_plan::schema::all_schemas() {
        let required = schema["required"]
            .as_array()
            .expect("top-level required list");
        assert!(
            required.iter().any(|r| r == "schema_version"),
            "{name} schema does not require schema_version"
        );
    }
}
