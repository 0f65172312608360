//! JSON Schemas of every document type, generated from the Rust types with schemars.
//! `cargo xtask schemas` writes them to `assets/schemas/`; a test fails when they are stale.

/// `(name, schema)` for every document type; files are `assets/schemas/NAME.schema.json`.
pub fn all_schemas() -> Vec<(&'static str, serde_json::Value)> {
    vec![
        ("scene", schema_of::<crate::Scene>()),
        ("episode", schema_of::<crate::Episode>()),
        ("vlm_response", schema_of::<crate::VlmResponse>()),
        ("metric_plan", schema_of::<crate::MetricPlan>()),
        ("validation_report", schema_of::<crate::ValidationReport>()),
        ("operator_script", schema_of::<crate::OperatorScript>()),
    ]
}

/// The schema of one document, by name.
pub fn schema_named(name: &str) -> Option<serde_json::Value> {
    all_schemas()
        .into_iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| s)
}

/// The JSON Schema (draft 2020-12) of a type.
pub fn schema_of<T: schemars::JsonSchema>() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(T)).expect("schemars output is JSON")
}

/// Pretty text of a schema as written to disk (trailing newline).
pub fn schema_text(schema: &serde_json::Value) -> String {
    let mut s = serde_json::to_string_pretty(schema).expect("schema is JSON");
    s.push('\n');
    s
}
