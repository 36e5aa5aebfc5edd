//! API tokens and roles.
//!
//! A token is 32 random bytes shown once as `rtm_<64 hex>`; the database keeps only its SHA-256,
//! so a leaked database does not leak usable tokens. Roles are per study — `admin` (manages the
//! study, its tokens, deletions), `uploader` (participants, devices, calibrations, uploads, jobs),
//! `viewer` (read-only) — plus the server admin, who may do everything.
//!
//! A token without any role in a study gets `404` for that study's objects, exactly as if they
//! did not exist, so ids of other studies cannot be probed; a role too low gets `403`.

use crate::app::AppState;
use crate::db::{self, audit::Actor};
use crate::error::ApiError;
use axum::extract::FromRequestParts;
use axum::http::request::Parts;
use sha2::{Digest, Sha256};
use std::collections::HashMap;

/// Prefix of every token secret (lets secret scanners recognise leaked tokens).
pub const TOKEN_PREFIX: &str = "rtm_";
/// Random bytes per token secret.
pub const TOKEN_BYTES: usize = 32;

/// Role of a token in one study, ordered by power.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize, utoipa::ToSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Viewer,
    Uploader,
    Admin,
}

impl Role {
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Viewer => "viewer",
            Role::Uploader => "uploader",
            Role::Admin => "admin",
        }
    }
    pub fn parse(s: &str) -> Option<Role> {
        match s {
            "viewer" => Some(Role::Viewer),
            "uploader" => Some(Role::Uploader),
            "admin" => Some(Role::Admin),
            _ => None,
        }
    }
}

/// A fresh secret and the hash to store.
pub fn generate_secret() -> (String, String) {
    let bytes: [u8; TOKEN_BYTES] = rand::random();
    let secret = format!("{TOKEN_PREFIX}{}", hex::encode(bytes));
    let hash = hash_secret(&secret);
    (secret, hash)
}

/// SHA-256 of a secret, hex.
pub fn hash_secret(secret: &str) -> String {
    hex::encode(Sha256::digest(secret.as_bytes()))
}

/// Creates a token (and its roles) in the given transaction; returns (row, secret).
pub async fn create_token(
    tx: &mut db::Tx,
    label: Option<&str>,
    server_admin: bool,
    roles: &[(String, Role)],
    created_by: Option<&str>,
) -> sqlx::Result<(db::tokens::TokenRow, String)> {
    let (secret, hash) = generate_secret();
    let row = db::tokens::insert(&mut **tx, &hash, label, server_admin, created_by).await?;
    for (study, role) in roles {
        db::tokens::set_role(&mut **tx, &row.id, study, role.as_str()).await?;
    }
    Ok((row, secret))
}

/// The authenticated caller of a request.
#[derive(Debug, Clone)]
pub struct Auth {
    pub token_id: String,
    pub server_admin: bool,
    pub roles: HashMap<String, Role>,
    pub request_id: Option<String>,
}

impl Auth {
    /// Fails unless the caller is a server admin.
    pub fn require_server_admin(&self) -> Result<(), ApiError> {
        if self.server_admin {
            Ok(())
        } else {
            Err(ApiError::Forbidden("this action needs a server-admin token".into()))
        }
    }

    /// Fails unless the caller has at least `min` in `study_id` (server admins always pass).
    /// No role at all → 404 (the study is invisible), a lower role → 403.
    pub fn require(&self, study_id: &str, min: Role) -> Result<(), ApiError> {
        if self.server_admin {
            return Ok(());
        }
        match self.roles.get(study_id) {
            None => Err(ApiError::not_found(format_args!("study '{study_id}'"))),
            Some(r) if *r < min => Err(ApiError::Forbidden(format!(
                "this action needs the '{}' role in study '{study_id}' (the token has '{}')",
                min.as_str(),
                r.as_str()
            ))),
            Some(_) => Ok(()),
        }
    }

    /// The role in a study (server admins count as admin).
    pub fn role_in(&self, study_id: &str) -> Option<Role> {
        if self.server_admin {
            Some(Role::Admin)
        } else {
            self.roles.get(study_id).copied()
        }
    }

    /// For the audit log.
    pub fn actor(&self) -> Actor {
        Actor {
            token_id: Some(self.token_id.clone()),
            request_id: self.request_id.clone(),
        }
    }
}

impl FromRequestParts<AppState> for Auth {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, Self::Rejection> {
        let header = parts
            .headers
            .get(axum::http::header::AUTHORIZATION)
            .ok_or_else(|| ApiError::Unauthorized("missing 'Authorization: Bearer <token>' header".into()))?;
        let value = header
            .to_str()
            .map_err(|_| ApiError::Unauthorized("Authorization header is not ASCII".into()))?;
        // The scheme is case-insensitive (RFC 9110 §11.1): `bearer` and `BEARER` are Bearer.
        let secret = value
            .split_once(' ')
            .filter(|(scheme, _)| scheme.eq_ignore_ascii_case("bearer"))
            .map(|(_, secret)| secret.trim())
            .ok_or_else(|| ApiError::Unauthorized("Authorization header must be 'Bearer <token>'".into()))?;
        if !secret.starts_with(TOKEN_PREFIX) {
            return Err(ApiError::Unauthorized("invalid token".into()));
        }
        let token = db::tokens::find_active_by_hash(&state.pool, &hash_secret(secret))
            .await?
            .ok_or_else(|| ApiError::Unauthorized("invalid or revoked token".into()))?;
        let roles = db::tokens::roles(&state.pool, &token.id)
            .await?
            .into_iter()
            .filter_map(|r| Role::parse(&r.role).map(|role| (r.study_id, role)))
            .collect();
        let request_id = parts
            .headers
            .get(crate::app::REQUEST_ID_HEADER)
            .and_then(|v| v.to_str().ok())
            .map(str::to_string);
        Ok(Auth {
            token_id: token.id,
            server_admin: token.server_admin,
            roles,
            request_id,
        })
    }
}
