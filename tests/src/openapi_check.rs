//! Checks a JSON value against its schema in an OpenAPI document: keys the schema does not
//! declare, required keys the value lacks, JSON types it does not allow, at every depth
//! (`$ref`, `allOf`, `oneOf`/`anyOf` followed). Shared by the server's unit tests of its
//! schemas and the e2e test of the served document against real answers.

use serde_json::Value;

/// The 200 JSON response schema of an operation.
pub fn ok_schema<'a>(doc: &'a Value, method: &str, path: &str) -> &'a Value {
    let content = &doc["paths"][path][method]["responses"]["200"]["content"];
    let schema = &content["application/json"]["schema"];
    assert!(schema.is_object(), "{method} {path}: no JSON 200 schema: {content}");
    schema
}

pub fn resolve<'a>(doc: &'a Value, mut schema: &'a Value) -> &'a Value {
    while let Some(r) = schema["$ref"].as_str() {
        let name = r
            .strip_prefix("#/components/schemas/")
            .unwrap_or_else(|| panic!("not a component reference: {r}"));
        schema = &doc["components"]["schemas"][name];
        assert!(schema.is_object(), "{r} is not in the components");
    }
    schema
}

/// The object schemas `schema` is made of (itself and its `allOf` parts, resolved).
pub fn parts<'a>(doc: &'a Value, schema: &'a Value) -> Vec<&'a Value> {
    let schema = resolve(doc, schema);
    let mut out = vec![schema];
    for p in schema["allOf"].as_array().into_iter().flatten() {
        out.extend(parts(doc, p));
    }
    out
}

/// The top-level keys a schema declares.
pub fn declared_keys(doc: &Value, schema: &Value) -> Vec<String> {
    parts(doc, schema)
        .iter()
        .flat_map(|s| {
            s["properties"]
                .as_object()
                .into_iter()
                .flatten()
                .map(|(k, _)| k.clone())
        })
        .collect()
}

/// Where a real value and its schema disagree, at every depth.
pub fn mismatches(doc: &Value, schema: &Value, value: &Value, at: &str, out: &mut Vec<String>) {
    let schema = resolve(doc, schema);
    for key in ["oneOf", "anyOf"] {
        if let Some(alts) = schema[key].as_array() {
            let fits = alts.iter().any(|alt| {
                let mut p = Vec::new();
                mismatches(doc, alt, value, at, &mut p);
                p.is_empty()
            });
            if !fits {
                let before = out.len();
                for alt in alts.iter().filter(|a| resolve(doc, a)["type"] != "null") {
                    mismatches(doc, alt, value, at, out);
                }
                if out.len() == before {
                    out.push(format!("{at}: {value} fits no alternative of {schema}"));
                }
            }
            return;
        }
    }
    let parts = parts(doc, schema);
    let types: Vec<&str> = parts
        .iter()
        .flat_map(|s| match &s["type"] {
            Value::String(t) => vec![t.as_str()],
            Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        })
        .collect();
    let actual = match value {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(n) if n.is_i64() || n.is_u64() => "integer",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    };
    let allowed = types.is_empty() || types.contains(&actual) || (actual == "integer" && types.contains(&"number"));
    if !allowed {
        out.push(format!("{at}: a {actual} ({value}) where the schema says {types:?}"));
        return;
    }
    match value {
        Value::Object(obj) => {
            let mut props = serde_json::Map::new();
            let mut extra = None;
            for s in &parts {
                if let Some(p) = s["properties"].as_object() {
                    props.extend(p.clone());
                }
                for name in s["required"].as_array().into_iter().flatten().filter_map(Value::as_str) {
                    if !obj.contains_key(name) {
                        out.push(format!("{at}: required key '{name}' is missing"));
                    }
                }
                if s["additionalProperties"].is_object() {
                    extra = Some(&s["additionalProperties"]);
                }
            }
            for (k, v) in obj {
                let here = format!("{at}.{k}");
                match (props.get(k), extra) {
                    (Some(s), _) | (None, Some(s)) => mismatches(doc, s, v, &here, out),
                    (None, None) if props.is_empty() => {} // a free-form object
                    (None, None) => out.push(format!("{here}: not declared in the schema")),
                }
            }
        }
        Value::Array(items) => {
            if let Some(s) = parts.iter().map(|p| &p["items"]).find(|i| i.is_object()) {
                for (i, v) in items.iter().enumerate().take(50) {
                    mismatches(doc, s, v, &format!("{at}[{i}]"), out);
                }
            }
        }
        _ => {}
    }
}
