//! The OpenAPI document, served at `/api/openapi.json` (no UI bundled: Swagger UI would need a
//! download at build time, Scalar a CDN at run time — useless on closed hospital networks).

use crate::error::PROBLEM_JSON;
use crate::handlers::*;
use axum::Json;
use utoipa::OpenApi;
use utoipa::openapi::content::ContentBuilder;
use utoipa::openapi::header::HeaderBuilder;
use utoipa::openapi::path::{Operation, ParameterIn};
use utoipa::openapi::response::{Response, ResponseBuilder};
use utoipa::openapi::schema::{AllOfBuilder, ObjectBuilder, Type};
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
use utoipa::openapi::{Ref, RefOr};

#[derive(OpenApi)]
#[openapi(
    info(title = "rotometer study server", description = "Studies, devices, calibrations, recordings, durable analysis jobs, laterality summaries and validations on a known path. Errors are application/problem+json."),
    modifiers(&BearerAuth, &ErrorAnswers, &RequiredOnCreate),
    security(("bearer" = [])),
    paths(
        health::healthz, document,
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
        exports::turns, exports::summary, exports::days, exports::reliability, exports::turn_list,
        validations::create_path, validations::list_paths, validations::get_path,
        validations::create, validations::list, validations::get,
    ),
    // LevelRates is referenced only from a hand-written schema (the `schema_with` of
    // AmbulationSummary's counts_per_walking_hour in rotometer-core), JobState and GyroBias only
    // from a `value_type` (not collected by utoipa).
    components(schemas(crate::error::Problem, rotometer_core::ambulation::LevelRates, jobs::JobState, recordings::GyroBias))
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

/// A file's bytes as they are: the body of an upload (its schema only).
#[derive(Debug, utoipa::ToSchema)]
#[schema(value_type = String, format = Binary)]
pub struct FileBytes(#[allow(dead_code)] Vec<u8>);

/// Operations that need no token.
const PUBLIC: [&str; 2] = ["health_healthz", "openapi_document"];
/// Operations outside the request timeout (`app::router`'s `uploads`: a streamed body has an
/// idle timeout instead, answered 400).
const UNTIMED: [&str; 3] = [
    "recordings_upload_raw",
    "recordings_upload_multipart",
    "calibrations_create",
];

/// Adds to every operation the error answers that do not depend on its handler, so that the
/// document lists every status the server can answer (schemathesis holds the server to it:
/// `tests/tests/server_schemathesis.rs`). Statuses that depend on the handler — 403 for a role
/// above viewer, 409, 422 — are in the handlers' own annotations; a status they already
/// declare keeps their description. Every error body is `application/problem+json`: the
/// annotations say `body = Problem`, and this moves it to that media type.
///
/// - 401 with `WWW-Authenticate: Bearer` wherever a token is needed; the public operations
///   (`/healthz`, this document) declare no security at all;
/// - 400 where there is a parameter or a body to be malformed (path, query, header, JSON);
/// - 404 where a path names an object (it may not exist, or not be visible to the token);
/// - 413 where there is a body (JSON bodies: `ROTOMETER_MAX_JSON_BYTES`, uploads:
///   `ROTOMETER_MAX_UPLOAD_BYTES`);
/// - 408 outside the uploads (`ROTOMETER_REQUEST_TIMEOUT_S`);
/// - 507 on every operation that writes (a full disk);
/// - 500 wherever a handler reaches the database or the store (all but `/healthz`, which
///   answers 503 instead).
#[derive(Debug)]
struct ErrorAnswers;

impl utoipa::Modify for ErrorAnswers {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        for item in openapi.paths.paths.values_mut() {
            if let Some(op) = item.get.as_mut() {
                add_error_answers(op, false);
            }
            let writes = [&mut item.put, &mut item.post, &mut item.patch, &mut item.delete];
            for op in writes.into_iter().flatten() {
                add_error_answers(op, true);
            }
        }
    }
}

fn add_error_answers(op: &mut Operation, writes: bool) {
    let id = op.operation_id.clone().unwrap_or_default();
    let params: Vec<ParameterIn> = op
        .parameters
        .iter()
        .flatten()
        .filter_map(|p| match p {
            RefOr::T(p) => Some(p.parameter_in.clone()),
            RefOr::Ref(_) => None,
        })
        .collect();
    let has_body = op.request_body.is_some();
    let answers = &mut op.responses.responses;
    for answer in answers.values_mut() {
        if let RefOr::T(answer) = answer {
            move_problem_to_problem_json(answer);
        }
    }
    let mut add = |status: &str, answer: Response| {
        answers.entry(status.to_string()).or_insert(RefOr::T(answer));
    };
    if PUBLIC.contains(&id.as_str()) {
        op.security = Some(Vec::new());
    } else {
        let www_authenticate = HeaderBuilder::new()
            .schema(Some(
                ObjectBuilder::new()
                    .schema_type(Type::String)
                    .enum_values(Some(["Bearer"])),
            ))
            .description(Some("the scheme the server wants"))
            .build();
        add(
            "401",
            problem("no valid token: missing, malformed, unknown or revoked (problem+json)")
                .header("WWW-Authenticate", www_authenticate)
                .build(),
        );
    }
    if !params.is_empty() || has_body {
        add(
            "400",
            problem("a malformed parameter or body; `detail` names it (problem+json)").build(),
        );
    }
    if params.contains(&ParameterIn::Path) {
        add(
            "404",
            problem("not found, or not visible to this token (problem+json)").build(),
        );
    }
    if has_body {
        add(
            "413",
            problem("body larger than the configured limit (problem+json)").build(),
        );
    }
    if !UNTIMED.contains(&id.as_str()) {
        add(
            "408",
            problem("not answered within ROTOMETER_REQUEST_TIMEOUT_S (problem+json)").build(),
        );
    }
    if writes {
        add(
            "507",
            problem("the disk of the database or the file store is full: nothing was stored (problem+json)").build(),
        );
    }
    if id != "health_healthz" {
        add(
            "500",
            problem("internal error; the details are in the server log, with the request id (problem+json)").build(),
        );
    }
}

/// Fields a create operation requires (the handlers' `required(…)`: present and not blank)
/// although its body type is shared with the update, where they are optional. The document
/// adds `required` and `minLength: 1` to the create's body (`allOf` the shared schema);
/// schemathesis' `negative_data_rejection` holds the server to it.
const REQUIRED_ON_CREATE: [(&str, &str); 5] = [
    ("studies_create", "name"),
    ("cohorts_create", "name"),
    ("participants_create", "code"),
    ("devices_create", "serial"),
    ("validations_create", "reference_path_id"),
];

#[derive(Debug)]
struct RequiredOnCreate;

impl utoipa::Modify for RequiredOnCreate {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        for item in openapi.paths.paths.values_mut() {
            let Some(op) = item.post.as_mut() else { continue };
            let id = op.operation_id.as_deref().unwrap_or_default();
            let Some(&(_, field)) = REQUIRED_ON_CREATE.iter().find(|(op, _)| *op == id) else {
                continue;
            };
            let Some(RefOr::T(body)) = op.request_body.as_mut() else {
                continue;
            };
            let Some(RefOr::T(json)) = body.content.get_mut("application/json") else {
                continue;
            };
            let Some(shared) = json.schema.take() else { continue };
            let required = ObjectBuilder::new().required(field).property(
                field,
                ObjectBuilder::new().schema_type(Type::String).min_length(Some(1)),
            );
            json.schema = Some(AllOfBuilder::new().item(shared).item(required).into());
        }
    }
}

/// A response with a problem document.
fn problem(description: &str) -> ResponseBuilder {
    ResponseBuilder::new().description(description).content(
        PROBLEM_JSON,
        ContentBuilder::new()
            .schema(Some(Ref::from_schema_name("Problem")))
            .build(),
    )
}

/// An annotation's `body = Problem` is `application/json`; the server sends it as
/// `application/problem+json`.
fn move_problem_to_problem_json(answer: &mut Response) {
    let is_problem = answer.content.get("application/json").is_some_and(|c| match c {
        RefOr::T(c) => matches!(&c.schema, Some(RefOr::Ref(r)) if r.ref_location.ends_with("/Problem")),
        RefOr::Ref(_) => false,
    });
    if is_problem && let Some(content) = answer.content.shift_remove("application/json") {
        answer.content.insert(PROBLEM_JSON.to_string(), content);
    }
}

/// `GET /api/openapi.json` (no token needed).
#[utoipa::path(get, path = "/api/openapi.json", operation_id = "openapi_document", tag = "operations",
    responses((status = 200, description = "this OpenAPI 3.1 document", body = Object)))]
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

    /// Holds the served document to what OpenAPI 3.1 requires and validators check (openapi-spec-validator
    /// finds them): path templates and `in: path`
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

    /// What schemathesis found (issue 19) and `tests/tests/server_schemathesis.rs` holds against
    /// the real server, checked here on the document alone: every error answer is a problem
    /// document, a token is declared needed exactly where it is (with 401 and its
    /// `WWW-Authenticate`), and the page bounds are those `PageQuery::page` enforces.
    #[test]
    fn errors_security_and_bounds_are_declared() {
        use crate::handlers::MAX_LIMIT;
        let doc = serde_json::to_value(ApiDoc::openapi()).unwrap();
        assert!(
            doc["paths"]["/api/openapi.json"]["get"].is_object(),
            "the document itself"
        );
        let mut problems = Vec::new();
        let mut limits = 0;
        for (path, item) in doc["paths"].as_object().unwrap() {
            for method in METHODS {
                let Some(op) = item.get(method) else { continue };
                let at = format!("{} {path}", method.to_uppercase());
                let public = path == "/healthz" || path == "/api/openapi.json";
                let responses = op["responses"].as_object().unwrap();
                if public {
                    if op["security"] != serde_json::json!([]) {
                        problems.push(format!("{at}: needs no token but declares {}", op["security"]));
                    }
                    if responses.contains_key("401") {
                        problems.push(format!("{at}: needs no token but declares 401"));
                    }
                } else {
                    let header = &responses["401"]["headers"]["WWW-Authenticate"];
                    if !header.is_object() {
                        problems.push(format!("{at}: no 401 with WWW-Authenticate"));
                    }
                }
                for (status, r) in responses {
                    let is_error = status.starts_with('4') || status.starts_with('5');
                    if !is_error || (path == "/healthz" && status == "503") {
                        continue;
                    }
                    let types: Vec<&String> = r["content"].as_object().map(|c| c.keys().collect()).unwrap_or_default();
                    if types != ["application/problem+json"]
                        || r["content"]["application/problem+json"]["schema"]["$ref"] != "#/components/schemas/Problem"
                    {
                        problems.push(format!(
                            "{at}: {status} is not a Problem as application/problem+json: {types:?}"
                        ));
                    }
                }
                let has_path_param = op["parameters"]
                    .as_array()
                    .is_some_and(|ps| ps.iter().any(|p| p["in"] == "path"));
                if has_path_param && !responses.contains_key("404") {
                    problems.push(format!("{at}: a path parameter but no 404"));
                }
                for p in op["parameters"].as_array().into_iter().flatten() {
                    let (name, schema) = (p["name"].as_str().unwrap(), &p["schema"]);
                    let expected = match name {
                        "limit" => Some((1, Some(MAX_LIMIT))),
                        "offset" | "after" => Some((0, None)),
                        _ => None,
                    };
                    if let Some((min, max)) = expected {
                        limits += 1;
                        if schema["minimum"] != min || max.is_some_and(|m| schema["maximum"] != m) {
                            problems.push(format!("{at}: {name} bounds {schema}, not {min}..{max:?}"));
                        }
                    }
                }
            }
        }
        assert!(limits > 20, "only {limits} paging parameters");
        // Fields required on create only: in the shared body schema, and required by the create.
        for (op_id, field) in super::REQUIRED_ON_CREATE {
            let op = doc["paths"]
                .as_object()
                .unwrap()
                .values()
                .find_map(|item| item.get("post").filter(|op| op["operationId"] == op_id))
                .unwrap_or_else(|| panic!("no POST {op_id}"));
            let parts = op["requestBody"]["content"]["application/json"]["schema"]["allOf"]
                .as_array()
                .unwrap_or_else(|| panic!("{op_id}: no allOf body: {op}"));
            let shared = rotometer_e2e::openapi_check::resolve(&doc, &parts[0]);
            if !shared["properties"][field].is_object() {
                problems.push(format!("{op_id}: the body has no field {field}"));
            }
            if parts[1]["required"] != serde_json::json!([field]) {
                problems.push(format!("{op_id}: {field} not required"));
            }
        }
        let recordings = &doc["components"]["schemas"]["ValidationRequest"]["properties"]["recordings"];
        assert_eq!(
            recordings["maxItems"],
            crate::handlers::validations::MAX_VALIDATION_RECORDINGS,
            "{recordings}"
        );
        assert!(
            problems.is_empty(),
            "{} problems:\n{}",
            problems.len(),
            problems.join("\n")
        );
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
            uncertainty: None,
        };
        // Bouts over three days (one without enough walking), one level without turns: every
        // optional statistic present somewhere and absent somewhere.
        use stats::bouts::{BoutRow, DayRow, HalfRow};
        let lr = |left, right| LeftRight { left, right };
        let bouts: Vec<BoutRow> = (0..12)
            .flat_map(|i: u64| {
                [(90, lr(i % 3, (i * 5) % 4)), (360, lr(0, 0))].map(|(level_deg, counts)| BoutRow {
                    seq: i as usize,
                    day: format!("2024-05-0{}", 1 + i / 4),
                    start_s: i as f64 * 100.0,
                    end_s: i as f64 * 100.0 + 60.0,
                    level_deg,
                    counts,
                })
            })
            .collect();
        let days: Vec<DayRow> = (1..=3)
            .map(|d| DayRow {
                day: format!("2024-05-0{d}"),
                walking_s: if d == 3 { 100.0 } else { 2000.0 },
                level_deg: 90,
                counts: lr(d, 4),
            })
            .collect();
        let halves = [true, false].map(|odd| HalfRow {
            odd,
            level_deg: 90,
            counts: lr(3, if odd { 5 } else { 2 }),
        });
        let uncertainty = stats::uncertainty::participant_uncertainty(&bouts, &days, &halves, 900.0, 200, 1);
        assert!(uncertainty.levels[0].li_ci_bootstrap.is_some() && uncertainty.levels[1].li_ci_bootstrap.is_none());
        let p = "/api/v1/studies/{study}/participants/{participant}/summary";
        for (s, cohort) in [(&a[0], Some("c")), (&b[0], None)] {
            assert_fits(&doc, "get", p, &view(s, cohort));
            let with = ParticipantSummaryView {
                uncertainty: Some(uncertainty.clone()),
                ..view(s, cohort)
            };
            assert_fits(&doc, "get", p, &with);
        }
        let cohort_rows: Vec<stats::uncertainty::ParticipantRows> = (0..5u64)
            .map(|i| stats::uncertainty::ParticipantRows {
                days: (1..=3)
                    .map(|d| DayRow {
                        day: format!("2024-05-0{d}"),
                        walking_s: 2000.0,
                        level_deg: 90,
                        counts: lr(i + d, 5),
                    })
                    .collect(),
                halves: halves.to_vec(),
                pooled: [(90, lr(i + 3, 9)), (360, lr(0, 0))].into_iter().collect(),
            })
            .collect();
        let reliability = stats::uncertainty::cohort_reliability(&cohort_rows, 900.0);
        assert!(reliability.levels[0].icc_days.is_some() && reliability.levels[1].random_effects.is_none());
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
                filter: crate::handlers::groups::GroupFilter {
                    handedness: Some("left".into()),
                    attribute: Some("onset:left".into()),
                    ..Default::default()
                },
                reliability: reliability.clone(),
            };
            assert_fits(&doc, "get", "/api/v1/studies/{study}/cohorts/{cohort}/summary", &cohort);
        }
        let ci = serde_json::to_value(stats::cohort_summary(&a).unwrap()).unwrap();
        assert!(
            ci["levels"][0]["median_li_ci"].is_object(),
            "the test covers the CIs: {ci}"
        );
        for (x, y) in [(&a, &b), (&a, &Vec::new())] {
            let group = |value: &str| crate::handlers::summaries::GroupDefinition {
                cohort_id: Some("a".into()),
                by: Some("handedness".into()),
                value: Some(value.into()),
                filter: Default::default(),
            };
            let compare = ComparisonView {
                cohort_a: "a".into(),
                cohort_b: "b".into(),
                group_a: group("left"),
                group_b: crate::handlers::summaries::GroupDefinition {
                    cohort_id: None,
                    by: None,
                    value: None,
                    filter: Default::default(),
                },
                comparison: stats::compare_cohorts(x, y).unwrap(),
            };
            assert_fits(&doc, "get", "/api/v1/studies/{study}/compare", &compare);
        }
    }
}
