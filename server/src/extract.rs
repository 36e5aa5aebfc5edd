//! Extractors whose rejections are problem documents (axum's own answer with plain text).

use crate::error::ApiError;
use axum::extract::FromRequest;
use axum::extract::FromRequestParts;
use axum::extract::rejection::{JsonRejection, PathRejection, QueryRejection};
use axum::response::{IntoResponse, Response};

/// `axum::Json` for a JSON object, rejecting with `400 application/problem+json` (413 above the
/// body limit). Every request body of the API is an object; serde would also read a struct from
/// an array of its fields in order (`[null, null]` was accepted as `{}` — found by
/// schemathesis), so a body that is not an object is refused before it is read into `T`.
#[derive(Debug)]
pub struct Json<T>(pub T);

impl<T, S> FromRequest<S> for Json<T>
where
    T: serde::de::DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(req: axum::extract::Request, state: &S) -> Result<Self, ApiError> {
        if !is_json_content_type(req.headers()) {
            return Err(ApiError::bad_request(
                "Expected request with `Content-Type: application/json`",
            ));
        }
        let bytes = axum::body::Bytes::from_request(req, state).await.map_err(|r| {
            if r.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::PayloadTooLarge(format!(
                    "the JSON body exceeds the limit of ROTOMETER_MAX_JSON_BYTES ({})",
                    r.body_text()
                ))
            } else {
                ApiError::BadRequest(r.body_text())
            }
        })?;
        let first = bytes.iter().find(|b| !b.is_ascii_whitespace());
        if first.is_some_and(|b| *b != b'{') {
            return Err(ApiError::bad_request("the request body must be a JSON object"));
        }
        let axum::Json(value) = axum::Json::<T>::from_bytes(&bytes)?;
        Ok(Json(value))
    }
}

/// `application/json` or `application/<anything>+json`, as `axum::Json` requires.
fn is_json_content_type(headers: &axum::http::HeaderMap) -> bool {
    let Some(value) = headers
        .get(axum::http::header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
    else {
        return false;
    };
    let essence = value.split(';').next().unwrap_or_default().trim().to_ascii_lowercase();
    essence == "application/json" || (essence.starts_with("application/") && essence.ends_with("+json"))
}

impl<T: serde::Serialize> IntoResponse for Json<T> {
    fn into_response(self) -> Response {
        axum::Json(self.0).into_response()
    }
}

/// `axum::extract::Query`, rejecting with a problem document.
#[derive(Debug, FromRequestParts)]
#[from_request(via(axum::extract::Query), rejection(ApiError))]
pub struct Query<T>(pub T);

/// `axum::extract::Path`, rejecting with a problem document.
#[derive(Debug, FromRequestParts)]
#[from_request(via(axum::extract::Path), rejection(ApiError))]
pub struct Path<T>(pub T);

impl From<JsonRejection> for ApiError {
    fn from(r: JsonRejection) -> Self {
        if r.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
            return ApiError::PayloadTooLarge(format!(
                "the JSON body exceeds the limit of ROTOMETER_MAX_JSON_BYTES ({})",
                r.body_text()
            ));
        }
        ApiError::BadRequest(r.body_text())
    }
}
impl From<QueryRejection> for ApiError {
    fn from(r: QueryRejection) -> Self {
        ApiError::BadRequest(r.body_text())
    }
}
impl From<PathRejection> for ApiError {
    fn from(r: PathRejection) -> Self {
        ApiError::BadRequest(r.body_text())
    }
}

#[cfg(test)]
mod tests {
    use super::Json;
    use crate::error::ApiError;
    use axum::body::Body;
    use axum::extract::{FromRequest, Request};

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Fields {
        name: Option<String>,
        description: Option<String>,
    }

    async fn read(content_type: Option<&str>, body: &str) -> Result<Fields, ApiError> {
        let mut req = Request::builder().method("PATCH").uri("/x");
        if let Some(t) = content_type {
            req = req.header("content-type", t);
        }
        let req = req.body(Body::from(body.to_string())).unwrap();
        Json::<Fields>::from_request(req, &()).await.map(|Json(f)| f)
    }

    #[tokio::test]
    async fn only_a_json_object_is_read() {
        let json = Some("application/json");
        let ok = read(json, r#" {"name": "x"}"#).await.unwrap();
        assert_eq!(ok.name.as_deref(), Some("x"));
        assert!(
            read(Some("application/merge-patch+json; charset=utf-8"), "{}")
                .await
                .is_ok()
        );
        // serde reads a struct from an array of its fields; the API takes objects only.
        for body in ["[null, null]", " [\"x\", \"y\"]", "null", "3", "\"name\"", ""] {
            match read(json, body).await {
                Err(ApiError::BadRequest(detail)) => assert!(!detail.is_empty(), "{body}"),
                other => panic!("{body:?}: {other:?}"),
            }
        }
        for t in [None, Some("text/plain"), Some("application/jsonx")] {
            match read(t, "{}").await {
                Err(ApiError::BadRequest(detail)) => assert!(detail.contains("Content-Type"), "{t:?}: {detail}"),
                other => panic!("{t:?}: {other:?}"),
            }
        }
        match read(json, r#"{"nam": "x"}"#).await {
            Err(ApiError::BadRequest(detail)) => assert!(detail.contains("unknown field `nam`"), "{detail}"),
            other => panic!("{other:?}"),
        }
    }
}
