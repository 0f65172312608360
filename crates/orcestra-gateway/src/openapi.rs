//! The OpenAPI 3.1 document: paths and gateway types from utoipa, the plan types (`Scene`,
//! `VlmResponse` and everything they use) from their schemars schemas, hoisted from `$defs`
//! into `components/schemas`.

use serde_json::{Map, Value, json};
use utoipa::OpenApi;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "orcestra gateway",
        description = "Headset view + scene snapshot + command (text or audio) → the typed response R, \
            through an OpenAI-compatible VLM (Qwen3-VL on vLLM/SGLang) or the embedded offline interpreter. \
            Every error is `{\"error\": {\"code\", \"message\"}}` with a typed code. When the gateway has a \
            token, every request needs `Authorization: Bearer TOKEN`."
    ),
    paths(crate::routes::plan, crate::routes::healthz, crate::routes::openapi_json),
    components(schemas(
        crate::api::PlanResponse,
        crate::api::PlanRequestJson,
        crate::api::PlanMultipartForm,
        crate::api::Health,
        crate::api::BackendHealth,
        crate::error::ErrorBody,
        crate::error::ErrorDetail,
        crate::error::ErrorCode,
    )),
    tags(
        (name = "plan", description = "Language commands to typed plans"),
        (name = "meta", description = "Health and API description"),
    )
)]
struct ApiDoc;

/// The OpenAPI document served at `/openapi.json`.
pub fn openapi_document() -> Value {
    let mut doc = serde_json::to_value(ApiDoc::openapi()).unwrap_or_else(|_| json!({}));
    let Some(root) = doc.as_object_mut() else {
        return doc;
    };
    let mut components = match root.remove("components") {
        Some(Value::Object(m)) => m,
        _ => Map::new(),
    };
    let mut schemas = match components.remove("schemas") {
        Some(Value::Object(m)) => m,
        _ => Map::new(),
    };
    hoist(
        &mut schemas,
        "VlmResponse",
        orcestra_plan::schema::schema_of::<orcestra_plan::VlmResponse>(),
    );
    hoist(
        &mut schemas,
        "Scene",
        orcestra_plan::schema::schema_of::<orcestra_plan::Scene>(),
    );
    components.insert("schemas".to_owned(), Value::Object(schemas));
    components.insert(
        "securitySchemes".to_owned(),
        json!({"bearer": {
            "type": "http",
            "scheme": "bearer",
            "description": "Required only when the gateway is started with a token (always when it listens beyond loopback)."
        }}),
    );
    root.insert("components".to_owned(), Value::Object(components));
    doc
}

/// Adds a schemars root schema as component `name`, its `$defs` as sibling components, with
/// `#/$defs/X` references rewritten to `#/components/schemas/X`.
fn hoist(schemas: &mut Map<String, Value>, name: &str, mut schema: Value) {
    let defs = schema.as_object_mut().and_then(|m| {
        m.remove("$schema");
        m.remove("$defs")
    });
    if let Some(Value::Object(defs)) = defs {
        for (def_name, mut def) in defs {
            rewrite_refs(&mut def);
            schemas.entry(def_name).or_insert(def);
        }
    }
    rewrite_refs(&mut schema);
    schemas.insert(name.to_owned(), schema);
}

fn rewrite_refs(value: &mut Value) {
    match value {
        Value::Object(map) => {
            for (key, v) in map.iter_mut() {
                if key == "$ref"
                    && let Value::String(s) = v
                    && let Some(rest) = s.strip_prefix("#/$defs/")
                {
                    *s = format!("#/components/schemas/{rest}");
                } else {
                    rewrite_refs(v);
                }
            }
        }
        Value::Array(items) => items.iter_mut().for_each(rewrite_refs),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refs(value: &Value, out: &mut Vec<String>) {
        match value {
            Value::Object(m) => {
                for (k, v) in m {
                    match (k.as_str(), v) {
                        ("$ref", Value::String(s)) => out.push(s.clone()),
                        _ => refs(v, out),
                    }
                }
            }
            Value::Array(a) => a.iter().for_each(|v| refs(v, out)),
            _ => {}
        }
    }

    #[test]
    fn every_reference_resolves_to_a_component() {
        let doc = openapi_document();
        assert!(doc["openapi"].as_str().unwrap().starts_with("3."));
        assert!(doc["paths"]["/v1/plan"]["post"].is_object());
        let schemas = doc["components"]["schemas"].as_object().unwrap();
        for name in [
            "VlmResponse",
            "Scene",
            "Grounding",
            "PlanResponse",
            "ErrorBody",
            "ErrorCode",
        ] {
            assert!(schemas.contains_key(name), "{name} missing");
        }
        let mut all = Vec::new();
        refs(&doc, &mut all);
        assert!(!all.is_empty());
        for r in all {
            let name = r
                .strip_prefix("#/components/schemas/")
                .unwrap_or_else(|| panic!("{r}"));
            assert!(schemas.contains_key(name), "dangling {r}");
        }
    }
}
