//! The OpenAPI document, served at `/api/openapi.json` (no UI bundled: Swagger UI would need a
//! download at build time, Scalar a CDN at run time — useless on closed hospital networks).

use crate::handlers::*;
use axum::Json;
use utoipa::OpenApi;
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};

#[derive(OpenApi)]
#[openapi(
    info(title = "rotometer study server", description = "Studies, devices, calibrations, recordings, durable analysis jobs, laterality summaries and validations on a known path. Errors are application/problem+json."),
    modifiers(&BearerAuth),
    security(("bearer" = [])),
    paths(
        health::healthz,
        tokens::me, tokens::create, tokens::create_for_study, tokens::list_for_study, tokens::revoke,
        studies::create, studies::list, studies::get, studies::update, studies::audit,
        cohorts::create, cohorts::list, cohorts::get, cohorts::update, cohorts::delete,
        participants::create, participants::list, participants::get, participants::update, participants::delete,
        devices::create, devices::list, devices::get, devices::update, devices::delete,
        calibrations::create, calibrations::list, calibrations::get,
        recordings::upload_raw, recordings::upload_multipart, recordings::list, recordings::get,
        recordings::jobs, recordings::reanalyze, recordings::delete,
        results::get, results::list, results::heading,
        jobs::get, jobs::list,
        summaries::participant, summaries::cohort, summaries::compare,
        exports::turns, exports::summary,
        validations::create_path, validations::list_paths, validations::get_path,
        validations::create, validations::list, validations::get,
    ),
    components(schemas(crate::error::Problem))
)]
#[derive(Debug)]
pub struct ApiDoc;

#[derive(Debug)]
struct BearerAuth;

impl utoipa::Modify for BearerAuth {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "bearer",
            SecurityScheme::Http(HttpBuilder::new().scheme(HttpAuthScheme::Bearer).build()),
        );
    }
}

/// `GET /api/openapi.json` (no token needed).
pub async fn document() -> Json<utoipa::openapi::OpenApi> {
    Json(ApiDoc::openapi())
}

#[cfg(test)]
mod tests {
    use super::ApiDoc;
    use std::collections::{BTreeMap, BTreeSet};
    use utoipa::OpenApi;

    const METHODS: [&str; 8] = ["get", "put", "post", "delete", "options", "head", "patch", "trace"];

    /// Holds the served document to what OpenAPI 3.1 requires and validators check (found in
    /// review: 208 errors from openapi-spec-validator): path templates and `in: path`
    /// parameters match one to one, query parameters are `in: query`, every response has a
    /// description, operation ids are unique.
    #[test]
    fn document_is_consistent() {
        let doc = serde_json::to_value(ApiDoc::openapi()).unwrap();
        let paths = doc["paths"].as_object().expect("paths");
        assert!(paths.len() > 30, "{} paths", paths.len());
        let mut ids: BTreeMap<String, String> = BTreeMap::new();
        let mut problems = Vec::new();
        for (path, item) in paths {
            let template: Vec<&str> = path.split('{').skip(1).map(|s| s.split('}').next().unwrap()).collect();
            for method in METHODS {
                let Some(op) = item.get(method) else { continue };
                let at = format!("{} {path}", method.to_uppercase());
                let params = op["parameters"].as_array().cloned().unwrap_or_default();
                let mut seen = BTreeSet::new();
                for p in &params {
                    let name = p["name"].as_str().unwrap_or_default();
                    let place = p["in"].as_str().unwrap_or_default();
                    if !seen.insert((name.to_string(), place.to_string())) {
                        problems.push(format!("{at}: parameter {name} ({place}) declared twice"));
                    }
                    if place == "path" {
                        if !template.contains(&name) {
                            problems.push(format!("{at}: path parameter {name} is not in the template"));
                        }
                        if p["required"] != serde_json::Value::Bool(true) {
                            problems.push(format!("{at}: path parameter {name} is not required"));
                        }
                    }
                }
                for name in &template {
                    let n = params
                        .iter()
                        .filter(|p| p["in"] == "path" && p["name"] == *name)
                        .count();
                    if n != 1 {
                        problems.push(format!("{at}: {{{name}}} declared {n} times as a path parameter"));
                    }
                }
                let responses = op["responses"].as_object().cloned().unwrap_or_default();
                if responses.is_empty() {
                    problems.push(format!("{at}: no responses"));
                }
                for (status, r) in &responses {
                    if r["description"].as_str().is_none_or(|d| d.trim().is_empty()) {
                        problems.push(format!("{at}: response {status} has no description"));
                    }
                }
                match op["operationId"].as_str() {
                    None | Some("") => problems.push(format!("{at}: no operationId")),
                    Some(id) => {
                        if let Some(first) = ids.insert(id.to_string(), at.clone()) {
                            problems.push(format!("{at}: operationId {id} also used by {first}"));
                        }
                    }
                }
            }
        }
        assert!(
            problems.is_empty(),
            "{} problems:\n{}",
            problems.len(),
            problems.join("\n")
        );

        // Query structs are query parameters, optional unless the field is required.
        let upload = &doc["paths"]["/api/v1/studies/{study}/participants/{participant}/recordings"]["put"];
        for name in ["device", "method", "beta", "mounting"] {
            let p = upload["parameters"]
                .as_array()
                .unwrap()
                .iter()
                .find(|p| p["name"] == name)
                .unwrap_or_else(|| panic!("upload has no parameter {name}"));
            assert_eq!(p["in"], "query", "{name}: {p}");
            assert_ne!(p["required"], serde_json::Value::Bool(true), "{name}: {p}");
        }
        // Every list pages, the three bare-array lists included (issue 6).
        for path in [
            "/api/v1/studies",
            "/api/v1/studies/{study}/tokens",
            "/api/v1/recordings/{recording}/results",
            "/api/v1/recordings/{recording}/jobs",
        ] {
            let params = doc["paths"][path]["get"]["parameters"].as_array().unwrap();
            for name in ["limit", "offset"] {
                let p = params
                    .iter()
                    .find(|p| p["name"] == name)
                    .unwrap_or_else(|| panic!("{path} has no parameter {name}"));
                assert_eq!(p["in"], "query", "{path} {name}: {p}");
                assert_ne!(p["required"], serde_json::Value::Bool(true), "{path} {name}: {p}");
            }
        }
    }
}
