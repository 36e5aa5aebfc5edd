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
        devices::create, devices::list, devices::get, devices::update,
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
