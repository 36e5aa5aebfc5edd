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
    // LevelRates is referenced only from a hand-written schema (the `schema_with` of
    // AmbulationSummary's counts_per_walking_hour in rotometer-core).
    components(schemas(crate::error::Problem, rotometer_core::ambulation::LevelRates))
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
    use rotometer_e2e::openapi_check::{mismatches, ok_schema};
    use serde_json::Value;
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
        // Both uploads declare the client's digest header (optional, 64 hex digits).
        for method in ["put", "post"] {
            let p = upload_params(&doc, method)
                .into_iter()
                .find(|p| p["name"] == "X-Content-SHA256")
                .unwrap_or_else(|| panic!("{method} upload has no X-Content-SHA256"));
            assert_eq!(p["in"], "header", "{p}");
            assert_ne!(p["required"], Value::Bool(true), "{p}");
            assert_eq!(p["schema"]["type"], "string", "{p}");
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

    fn upload_params(doc: &Value, method: &str) -> Vec<Value> {
        doc["paths"]["/api/v1/studies/{study}/participants/{participant}/recordings"][method]["parameters"]
            .as_array()
            .cloned()
            .unwrap_or_default()
    }

    /// `/healthz` answers with the declared `Health` object, serving or not.
    #[test]
    fn health_schema_matches_both_answers() {
        use crate::handlers::health::Health;
        let doc = serde_json::to_value(ApiDoc::openapi()).unwrap();
        let ok = Health {
            status: "ok".into(),
            version: Some("0.1.0".into()),
            error: None,
            database: "ok".into(),
            free_bytes: Some(1 << 30),
            min_free_bytes: 1 << 26,
            disk_full: false,
        };
        assert_fits(&doc, "get", "/healthz", &ok);
        let down = Health {
            status: "unavailable".into(),
            version: None,
            error: Some("database is locked".into()),
            database: "database is locked".into(),
            free_bytes: None,
            min_free_bytes: 1 << 26,
            disk_full: false,
        };
        let schema = &doc["paths"]["/healthz"]["get"]["responses"]["503"]["content"]["application/json"]["schema"];
        let mut out = Vec::new();
        mismatches(&doc, schema, &serde_json::to_value(down).unwrap(), "$", &mut out);
        assert!(out.is_empty(), "{out:?}");
    }

    fn assert_fits(doc: &Value, method: &str, path: &str, value: &impl serde::Serialize) {
        let value = serde_json::to_value(value).unwrap();
        let mut out = Vec::new();
        mismatches(doc, ok_schema(doc, method, path), &value, "$", &mut out);
        assert!(out.is_empty(), "{method} {path}:\n{}\nvalue: {value}", out.join("\n"));
    }

    /// The summaries' schemas are derived from `rotometer_core::stats` (its `utoipa` feature),
    /// with schema attributes of their own (`required`, `value_type`) that must match serde: real
    /// summaries — with every optional statistic present (n ≥ 6 for the median CI) and absent
    /// (a level nobody turned at, no walking) — serialise to exactly the declared keys (every
    /// Option of these types is always written, so all are required), at every depth.
    #[test]
    fn summary_schemas_match_the_core_types() {
        use crate::handlers::summaries::{CohortSummaryView, ComparisonView, ParticipantSummaryView};
        use rotometer_core::stats::{self, LeftRight};
        use std::collections::BTreeMap as Map;
        let doc = serde_json::to_value(ApiDoc::openapi()).unwrap();
        let person = |i: u64, walking_s: f64| {
            let mut levels = Map::new();
            levels.insert(
                90,
                LeftRight {
                    left: 3 + i,
                    right: 7 + 2 * i % 5,
                },
            );
            levels.insert(180, LeftRight { left: i % 3, right: 1 });
            levels.insert(360, LeftRight { left: 0, right: 0 });
            stats::pooled_participant_summary(2, walking_s, &levels).unwrap()
        };
        let a: Vec<_> = (0..8).map(|i| person(i, 3600.0 + i as f64)).collect();
        let b: Vec<_> = (0..3).map(|i| person(i + 10, 0.0)).collect();
        let view = |s: &stats::ParticipantSummary, cohort: Option<&str>| ParticipantSummaryView {
            participant_id: "p".into(),
            code: "P001".into(),
            cohort_id: cohort.map(str::to_string),
            summary: s.clone(),
        };
        let p = "/api/v1/studies/{study}/participants/{participant}/summary";
        for (s, cohort) in [(&a[0], Some("c")), (&b[0], None)] {
            assert_fits(&doc, "get", p, &view(s, cohort));
        }
        assert_fits(&doc, "get", p, &view(&stats::participant_summary(&[]).unwrap(), None));
        // The check itself sees an undeclared key, a missing one and a wrong type, nested too.
        let mut bad = serde_json::to_value(view(&a[0], None)).unwrap();
        bad["bogus"] = Value::Bool(true);
        bad.as_object_mut().unwrap().remove("walking_hours");
        bad["levels"][0]["left"] = Value::String("3".into());
        let mut out = Vec::new();
        mismatches(&doc, ok_schema(&doc, "get", p), &bad, "$", &mut out);
        assert_eq!(out.len(), 3, "{out:?}");
        for parts in [&a, &b] {
            let cohort = CohortSummaryView {
                cohort_id: "c".into(),
                name: "patients".into(),
                summary: stats::cohort_summary(parts).unwrap(),
                participant_summaries: parts.iter().map(|s| view(s, Some("c"))).collect(),
            };
            assert_fits(&doc, "get", "/api/v1/studies/{study}/cohorts/{cohort}/summary", &cohort);
        }
        let ci = serde_json::to_value(stats::cohort_summary(&a).unwrap()).unwrap();
        assert!(
            ci["levels"][0]["median_li_ci"].is_object(),
            "the test covers the CIs: {ci}"
        );
        for (x, y) in [(&a, &b), (&a, &Vec::new())] {
            let compare = ComparisonView {
                cohort_a: "a".into(),
                cohort_b: "b".into(),
                comparison: stats::compare_cohorts(x, y).unwrap(),
            };
            assert_fits(&doc, "get", "/api/v1/studies/{study}/compare", &compare);
        }
    }
}
