//! Recording uploads (streamed), listing, re-analysis and the audited delete.

use super::{PageQuery, Paged, study_for};
use crate::analysis;
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, jobs::Job, recordings::Recording};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use crate::storage::Staged;
use axum::body::Body;
use axum::extract::{Multipart, State};
use axum::http::{HeaderMap, StatusCode};
use rotometer_core::error::ReadError;
use rotometer_core::mounting::MountingSpec;
use rotometer_core::pipeline::{AnalysisChoices, AnalysisConfig};
use serde::{Deserialize, Serialize};

/// Analysis options of an upload (query) or a re-analysis (JSON body).
#[derive(Debug, Clone, Default, Deserialize, utoipa::IntoParams, utoipa::ToSchema)]
#[into_params(parameter_in = Query)]
#[serde(deny_unknown_fields)]
pub struct AnalysisOptions {
    /// Device id (as registered in this study). Default: the device whose serial the file
    /// reports, if any.
    pub device: Option<String>,
    /// `marg`, `imu`, `raw` or `mag` (any case); default: MARG when the profile's magnetometer
    /// passed, else IMU.
    #[param(pattern = "^([mM][aA][rR][gG]|[iI][mM][uU]|[rR][aA][wW]|[mM][aA][gG])$")]
    #[schema(pattern = "^([mM][aA][rR][gG]|[iI][mM][uU]|[rR][aA][wW]|[mM][aA][gG])$")]
    pub method: Option<String>,
    /// Madgwick gain (rad/s, > 0); default the method's.
    #[param(exclusive_minimum = 0)]
    #[schema(exclusive_minimum = 0)]
    pub beta: Option<f64>,
    /// `auto` or signed axes (`-z,y,x`); default the device's mounting.
    pub mounting: Option<String>,
    /// `auto`, `track` or `off`; default auto (off for the `raw` method).
    #[param(value_type = Option<GyroBias>)]
    #[schema(value_type = Option<GyroBias>)]
    pub gyro_bias: Option<String>,
    /// `on` (default): count turns only inside detected walking segments; `off`: over all data
    /// (any case).
    #[param(pattern = "^\\s*([oO][nN]|[oO][fF][fF])\\s*$")]
    #[schema(pattern = "^\\s*([oO][nN]|[oO][fF][fF])\\s*$")]
    pub ambulation: Option<String>,
    /// Walking-detector parameters (`AmbulationParams`, docs/ambulation.md; any subset, the rest
    /// take their defaults): a JSON object in a re-analysis body, the same object as JSON text
    /// in an upload's query.
    #[serde(default, deserialize_with = "ambulation_params_object_or_text")]
    #[param(value_type = Option<String>)]
    #[schema(value_type = Option<Object>)]
    pub ambulation_params: Option<rotometer_core::ambulation::AmbulationParams>,
    /// File name to record (uploads; default none).
    pub file_name: Option<String>,
}

/// The values of `gyro_bias` (its schema only; [`build_config`] reads the text).
#[derive(Debug, utoipa::ToSchema)]
#[schema(rename_all = "lowercase")]
#[allow(dead_code)]
pub enum GyroBias {
    Auto,
    Track,
    Off,
}

/// `ambulation_params` as a JSON object (request bodies) or as JSON text (query strings), read
/// with the same checks as `rotometer analyze --ambulation-params`: the error names the field.
fn ambulation_params_object_or_text<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<rotometer_core::ambulation::AmbulationParams>, D::Error> {
    let v = Option::<serde_json::Value>::deserialize(d)?;
    let text = match v {
        None | Some(serde_json::Value::Null) => return Ok(None),
        Some(serde_json::Value::String(s)) => s,
        Some(other) => other.to_string(),
    };
    rotometer_core::ambulation::AmbulationParams::from_json(&text)
        .map(Some)
        .map_err(|e| serde::de::Error::custom(format!("ambulation_params: {e}")))
}

/// The analysis configuration a job stores (without the profile, which is chosen at run time).
/// It starts from the pipeline's defaults — the same as `rotometer analyze` without flags — and
/// each option given replaces the matching `analyze` flag (`--method`, `--beta`, `--mounting`,
/// `--gyro-bias`, `--ambulation`, `--ambulation-params`), so a result equals
/// `rotometer analyze --json` with those flags.
pub fn build_config(opts: &AnalysisOptions, device_mounting: Option<&str>) -> ApiResult<AnalysisConfig> {
    fn bad(field: &'static str) -> impl Fn(String) -> ApiError {
        move |e| ApiError::bad_request(format!("{field}: {e}"))
    }
    let mounting = opts.mounting.as_deref().or(device_mounting).unwrap_or("auto");
    AnalysisChoices {
        method: opts
            .method
            .as_deref()
            .map(str::parse)
            .transpose()
            .map_err(bad("method"))?,
        beta: opts.beta,
        calibration: None,
        mounting: Some(
            mounting
                .parse::<MountingSpec>()
                .map_err(|e| ApiError::bad_request(e.to_string()))?,
        ),
        gyro_bias: opts
            .gyro_bias
            .as_deref()
            .map(str::parse)
            .transpose()
            .map_err(bad("gyro_bias"))?,
        ambulation: opts
            .ambulation
            .as_deref()
            .map(str::parse)
            .transpose()
            .map_err(ApiError::bad_request)?,
        ambulation_params: opts.ambulation_params.clone(),
        heading_rate_hz: None,
        max_gap_s: None,
    }
    .config()
    .map_err(|e| ApiError::bad_request(e.to_string()))
}

/// Answer of an upload: the recording and its analysis job.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct UploadResponse {
    pub recording: Recording,
    /// The analysis job (for a duplicate: the recording's newest job).
    pub job: Option<Job>,
    /// True when these bytes were already uploaded to this study (status 200).
    pub duplicate: bool,
}

/// Registers staged bytes as a recording of participant `p`, with its analysis job.
async fn register(
    st: &AppState,
    auth: &Auth,
    study: &str,
    p: &str,
    opts: &AnalysisOptions,
    staged: Staged,
    check: EarlyCheck,
) -> ApiResult<(StatusCode, Json<UploadResponse>)> {
    let duplicate = |rec: Recording, job: Option<Job>| {
        (
            StatusCode::OK,
            Json(UploadResponse {
                recording: rec,
                job,
                duplicate: true,
            }),
        )
    };
    // A device given by id must be one of this study's, duplicate or not (a bad id is the
    // client's mistake whatever the bytes are).
    let given_device = match opts.device.as_deref() {
        Some(d) => Some(
            db::devices::get(&st.pool, study, d)
                .await?
                .ok_or_else(|| ApiError::bad_request(format!("device '{d}' is not a device of this study")))?,
        ),
        None => None,
    };
    // Fast path for a duplicate: no parse, no write.
    if let Some(rec) = db::recordings::find_by_sha256(&st.pool, study, &staged.sha256).await? {
        same_owner(&mut *st.pool.acquire().await?, &rec, p, given_device.as_ref()).await?;
        let job = db::jobs::list_for_recording(&st.pool, &rec.id)
            .await?
            .into_iter()
            .next();
        return Ok(duplicate(rec, job));
    }

    // Check the whole file before anything is registered.
    let inspection = join_check(check).await?;

    // The device: given, else the one whose serial the file reports.
    let device = match given_device.clone() {
        Some(d) => Some(d),
        None => match inspection.device_serial.as_deref() {
            Some(serial) => db::devices::find_by_serial(&st.pool, study, serial).await?,
            None => None,
        },
    };
    let config = build_config(opts, device.as_ref().map(|d| d.mounting.as_str()))?;
    let params_json = serde_json::to_string(&config).map_err(|e| ApiError::Internal(e.into()))?;
    let method = config.method.map(|m| m.name().to_string());

    let sha = staged.sha256.clone();
    let size = staged.size as i64;
    // From the commit until the row is written, no delete may count this object's references.
    let refs = st.objects.adding().await;
    let committed = st.store.commit(staged).await?;
    let outcome = async {
        let mut tx = db::begin_write(&st.pool).await?;
        // A concurrent identical upload may have registered it meanwhile.
        if let Some(rec) = db::recordings::find_by_sha256(&mut *tx, study, &sha).await? {
            same_owner(&mut tx, &rec, p, given_device.as_ref()).await?;
            let job = db::jobs::list_for_recording(&mut *tx, &rec.id)
                .await?
                .into_iter()
                .next();
            return Ok::<_, ApiError>(duplicate(rec, job));
        }
        let rec = db::recordings::insert(
            &mut *tx,
            &db::recordings::NewRecording {
                study_id: study,
                participant_id: p,
                device_id: device.as_ref().map(|d| d.id.as_str()),
                sha256: &sha,
                size_bytes: size,
                storage_key: &committed.key,
                format: inspection.format.as_deref(),
                file_name: opts.file_name.as_deref(),
                start_time: inspection.start_time.as_deref(),
                samples: Some(inspection.samples as i64),
                duration_s: Some(inspection.duration_s),
                device_serial: inspection.device_serial.as_deref(),
                uploaded_by: Some(&auth.token_id),
            },
        )
        .await?;
        let job = db::jobs::insert(
            &mut *tx,
            &db::jobs::NewJob {
                kind: db::jobs::KIND_ANALYZE,
                study_id: study,
                recording_id: Some(&rec.id),
                device_id: rec.device_id.as_deref(),
                input_key: None,
                params_json: &params_json,
                method: method.as_deref(),
                algorithm_version: rotometer_core::report::ALGORITHM_VERSION,
                max_attempts: st.config.job_max_attempts as i64,
            },
        )
        .await?;
        db::audit::append(
            &mut *tx,
            &auth.actor(),
            "recording.upload",
            Some(study),
            Some(&rec.id),
            Some(&serde_json::json!({"sha256": sha, "size_bytes": size, "participant_id": p, "job_id": job.id})),
        )
        .await?;
        tx.commit().await?;
        Ok((
            StatusCode::CREATED,
            Json(UploadResponse {
                recording: rec,
                job: Some(job),
                duplicate: false,
            }),
        ))
    }
    .await;
    match &outcome {
        Ok((StatusCode::CREATED, _)) => st.jobs.wake(),
        _ if committed.created => refs.drop_if_orphan(&st.pool, &*st.store, &committed.key).await,
        _ => {}
    }
    drop(refs);
    outcome
}

/// A duplicate is the same upload only for the same participant (and, when one is given, the
/// same device): the same bytes sent for another participant are a mix-up that must be seen at
/// once — answering `200 duplicate` registered nothing for the second participant and said so
/// nowhere. 409, naming the recording that has them and its owner.
async fn same_owner(
    conn: &mut db::Conn,
    rec: &Recording,
    participant: &str,
    device: Option<&db::devices::Device>,
) -> ApiResult<()> {
    if rec.participant_id != participant {
        let owner = db::participants::get(&mut *conn, &rec.study_id, &rec.participant_id)
            .await?
            .map(|o| o.code)
            .unwrap_or_else(|| rec.participant_id.clone());
        return Err(ApiError::Conflict(format!(
            "these bytes were already uploaded for participant '{owner}' ({}) as recording {} on {}; if that was a mix-up, delete that recording and upload again",
            rec.participant_id, rec.id, rec.uploaded_at
        )));
    }
    if let Some(d) = device
        && rec.device_id.as_deref() != Some(d.id.as_str())
    {
        let owner = match rec.device_id.as_deref() {
            Some(id) => match db::devices::get(&mut *conn, &rec.study_id, id).await? {
                Some(o) => format!("device '{}' ({id})", o.serial),
                None => format!("device {id}"),
            },
            None => "no device".to_string(),
        };
        return Err(ApiError::Conflict(format!(
            "these bytes were already uploaded as recording {} with {owner}, not device '{}' ({}); if that was a mix-up, delete that recording and upload again",
            rec.id, d.serial, d.id
        )));
    }
    Ok(())
}

async fn participant_for_upload(st: &AppState, auth: &Auth, study: &str, p: &str) -> ApiResult<()> {
    study_for(st, auth, study, Role::Uploader).await?;
    db::participants::get(&st.pool, study, p)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("participant '{p}'")))?;
    Ok(())
}

/// Uploads a recording as the raw request body (streamed; any size up to the limit).
/// 201 with the new recording and its job, or 200 with the existing one for identical bytes.
#[utoipa::path(put, path = "/api/v1/studies/{study}/participants/{participant}/recordings", operation_id = "recordings_upload_raw", tag = "recordings",
    params(("study" = String, Path, description = "study id"), ("participant" = String, Path, description = "participant id"), AnalysisOptions,
        ("X-Content-SHA256" = Option<String>, Header, nullable = false, pattern = "^[0-9A-Fa-f]{64}$", description = "SHA-256 of the file's bytes as 64 hex digits (optional); when given, the stored bytes are checked against it and a mismatch is refused with 422 digest-mismatch, a malformed value with 400")), request_body(content = crate::openapi::FileBytes, content_type = "application/octet-stream", description = "the file as it is, streamed; any Content-Type is taken (the format is recognised by content)"),
    responses((status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 201, description = "the new recording and its analysis job", body = UploadResponse), (status = 200, description = "these bytes were already uploaded to this study for this participant: the existing recording and its newest job", body = UploadResponse), (status = 409, description = "these bytes were already uploaded for another participant, or with another device: `detail` names that recording and its owner (problem+json)", body = crate::error::Problem),
        (status = 413, description = "body larger than the configured limit (problem+json)", body = crate::error::Problem), (status = 422, description = "input not usable; `issues` says where and why (problem+json)", body = crate::error::Problem)))]
pub async fn upload_raw(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, p)): Path<(String, String)>,
    opts: Result<Query<AnalysisOptions>, ApiError>,
    headers: HeaderMap,
    body: Body,
) -> ApiResult<(StatusCode, Json<UploadResponse>)> {
    participant_for_upload(&st, &auth, &study, &p).await?;
    // Who may upload is said before what is wrong with the request.
    let Query(opts) = opts?;
    build_config(&opts, None)?; // refuse bad options before receiving the body
    // The full-file check reads the bytes as they arrive, so the upload is not answered one
    // parse later than the transfer ends (it ran after staging before: 61 % of disk speed for
    // a 24-h CSV, docs/server.md "Benchmark"). It takes no CPU permit: it is paced by the
    // transfer, and a slow client must not hold one of the jobs' permits.
    let (tx, check) = start_check(&opts);
    let staged = crate::upload::stage_body_tee(&st, &headers, body, tx).await?;
    register(&st, &auth, &study, &p, &opts, staged, check).await
}

/// The check of an upload started while it streamed in.
type EarlyCheck = tokio::task::JoinHandle<Result<analysis::Inspection, ReadError>>;

/// Starts the full-file check of a recording upload on a blocking thread; it reads the bytes
/// given to the returned sender (pass it to the staging as its tee) until the sender is gone.
fn start_check(opts: &AnalysisOptions) -> (crate::upload::Tee, EarlyCheck) {
    let (tx, reader) = crate::upload::ChannelReader::pair();
    let name = opts.file_name.clone().unwrap_or_else(|| "upload".to_string());
    (
        tx,
        tokio::task::spawn_blocking(move || analysis::inspect_reader(reader, &name)),
    )
}

/// Waits for a file check; a rejected file becomes 422 with its issues.
async fn join_check(check: EarlyCheck) -> ApiResult<analysis::Inspection> {
    check
        .await
        .map_err(|e| ApiError::Internal(anyhow::anyhow!("upload check panicked: {e}")))?
        .map_err(ApiError::from)
}

/// Uploads a recording as `multipart/form-data` (field `file`; the dashboard's form). Options
/// are query parameters as for PUT; the file name defaults to the part's file name.
#[utoipa::path(post, path = "/api/v1/studies/{study}/participants/{participant}/recordings", operation_id = "recordings_upload_multipart", tag = "recordings",
    params(("study" = String, Path, description = "study id"), ("participant" = String, Path, description = "participant id"), AnalysisOptions,
        ("X-Content-SHA256" = Option<String>, Header, nullable = false, pattern = "^[0-9A-Fa-f]{64}$", description = "SHA-256 of the file's bytes as 64 hex digits (optional); when given, the stored bytes are checked against it and a mismatch is refused with 422 digest-mismatch, a malformed value with 400")),
    request_body(content = UploadForm, content_type = "multipart/form-data", description = "the recording in the part named `file`; other parts are ignored; a body that is not multipart/form-data, or has no `file` part, is 400"),
    responses((status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 422, description = "input not usable; `issues` says where and why; also a body whose SHA-256 is not X-Content-SHA256 (problem+json)", body = crate::error::Problem), (status = 201, description = "the new recording and its analysis job", body = UploadResponse), (status = 200, description = "these bytes were already uploaded to this study for this participant: the existing recording and its newest job", body = UploadResponse), (status = 409, description = "these bytes were already uploaded for another participant, or with another device: `detail` names that recording and its owner (problem+json)", body = crate::error::Problem)))]
pub async fn upload_multipart(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, p)): Path<(String, String)>,
    opts: Result<Query<AnalysisOptions>, ApiError>,
    headers: HeaderMap,
    form: Result<Multipart, axum::extract::multipart::MultipartRejection>,
) -> ApiResult<(StatusCode, Json<UploadResponse>)> {
    participant_for_upload(&st, &auth, &study, &p).await?;
    // Who may upload is said before what is wrong with the request.
    let Query(mut opts) = opts?;
    let mut form =
        form.map_err(|e| ApiError::bad_request(format!("not a multipart/form-data upload: {}", e.body_text())))?;
    build_config(&opts, None)?;
    crate::upload::check_declared_length(&headers, st.config.max_upload_bytes)?;
    let digest = crate::upload::client_digest(&headers)?;
    while let Some(field) = form
        .next_field()
        .await
        .map_err(|e| ApiError::bad_request(e.body_text()))?
    {
        if field.name() != Some("file") {
            continue;
        }
        if opts.file_name.is_none() {
            opts.file_name = field.file_name().map(str::to_string);
        }
        // As for PUT: the full-file check reads the part's bytes while they are staged.
        let (tx, check) = start_check(&opts);
        let staged = crate::upload::stage_stream_tee(&st, field, digest.as_deref(), tx).await?;
        return register(&st, &auth, &study, &p, &opts, staged, check).await;
    }
    Err(ApiError::bad_request("the form has no 'file' field"))
}

/// The multipart form of an upload (its schema only: the handler streams the parts).
#[derive(Debug, utoipa::ToSchema)]
#[allow(dead_code)]
pub struct UploadForm {
    /// The recording's bytes (any format the server reads; the part's file name is recorded
    /// unless `file_name` is given).
    #[schema(value_type = String, format = Binary)]
    pub file: Vec<u8>,
}

/// Filters of the recording list.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ListQuery {
    pub participant: Option<String>,
    pub cohort: Option<String>,
    /// Start time (or upload time) at or after this instant (RFC 3339 or a date).
    pub from: Option<String>,
    /// …and before this one.
    pub to: Option<String>,
    /// Items per page (default 100, at most 1000).
    #[param(minimum = 1, maximum = 1000)]
    pub limit: Option<i64>,
    /// Items to skip (default 0).
    #[param(minimum = 0)]
    pub offset: Option<i64>,
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/recordings", operation_id = "recordings_list", tag = "recordings", params(("study" = String, Path, description = "study id"), ListQuery),
    responses((status = 200, description = "one page of the study's recordings", body = Paged<Recording>)))]
pub async fn list(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<ListQuery>,
) -> ApiResult<Json<Paged<Recording>>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let page = super::PageQuery {
        limit: q.limit,
        offset: q.offset,
    }
    .page()?;
    let norm = |v: &Option<String>, name: &str| -> ApiResult<Option<String>> {
        v.as_deref()
            .map(|s| {
                crate::timeutil::normalize(s)
                    .ok_or_else(|| ApiError::bad_request(format!("{name}: '{s}' is not a date or RFC 3339 instant")))
            })
            .transpose()
    };
    let from = norm(&q.from, "from")?;
    let to = norm(&q.to, "to")?;
    let f = db::recordings::RecordingFilter {
        participant_id: q.participant.as_deref(),
        cohort_id: q.cohort.as_deref(),
        from: from.as_deref(),
        to: to.as_deref(),
    };
    Ok(Json(Paged::new(
        db::recordings::list(&st.pool, &study, &f, page).await?,
        page,
    )))
}

/// Loads a recording addressed without its study, checking the caller's role in its study.
pub async fn recording_for(st: &AppState, auth: &Auth, rec: &str, min: Role) -> ApiResult<Recording> {
    let r = db::recordings::get_any(&st.pool, rec)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("recording '{rec}'")))?;
    auth.require(&r.study_id, min).map_err(|e| match e {
        ApiError::NotFound(_) => ApiError::not_found(format_args!("recording '{rec}'")),
        other => other,
    })?;
    Ok(r)
}

#[utoipa::path(get, path = "/api/v1/recordings/{recording}", operation_id = "recordings_get", tag = "recordings",
    params(("recording" = String, Path, description = "recording id")),
    responses((status = 200, description = "the recording", body = Recording)))]
pub async fn get(State(st): State<AppState>, auth: Auth, Path(rec): Path<String>) -> ApiResult<Json<Recording>> {
    Ok(Json(recording_for(&st, &auth, &rec, Role::Viewer).await?))
}

/// Jobs of a recording, newest first: a bare JSON array (not `{items, …}`), one page of
/// `limit`/`offset` as for every list.
#[utoipa::path(get, path = "/api/v1/recordings/{recording}/jobs", operation_id = "recordings_jobs", tag = "recordings",
    params(("recording" = String, Path, description = "recording id"), PageQuery),
    responses((status = 200, description = "the recording's jobs, newest first, a bare array paged by limit/offset", body = Vec<Job>)))]
pub async fn jobs(
    State(st): State<AppState>,
    auth: Auth,
    Path(rec): Path<String>,
    Query(q): Query<PageQuery>,
) -> ApiResult<Json<Vec<Job>>> {
    recording_for(&st, &auth, &rec, Role::Viewer).await?;
    let page = q.page()?;
    Ok(Json(db::jobs::page_for_recording(&st.pool, &rec, page).await?))
}

/// Re-analyses a recording with other options: a new job and, when it succeeds, a new result
/// (earlier results are kept).
#[utoipa::path(post, path = "/api/v1/recordings/{recording}/analyses", operation_id = "recordings_reanalyze", tag = "recordings", request_body = AnalysisOptions,
    params(("recording" = String, Path, description = "recording id")),
    responses((status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 201, description = "the new analysis job", body = Job)))]
pub async fn reanalyze(
    State(st): State<AppState>,
    auth: Auth,
    Path(rec): Path<String>,
    opts: Result<Json<AnalysisOptions>, ApiError>,
) -> ApiResult<(StatusCode, Json<Job>)> {
    let r = recording_for(&st, &auth, &rec, Role::Uploader).await?;
    let Json(opts) = opts?;
    if opts.device.is_some() || opts.file_name.is_some() {
        return Err(ApiError::bad_request(
            "a re-analysis takes method, beta, mounting, gyro_bias, ambulation and ambulation_params only",
        ));
    }
    let device = match &r.device_id {
        Some(d) => db::devices::get_any(&st.pool, d).await?,
        None => None,
    };
    let config = build_config(&opts, device.as_ref().map(|d| d.mounting.as_str()))?;
    let params_json = serde_json::to_string(&config).map_err(|e| ApiError::Internal(e.into()))?;
    let method = config.method.map(|m| m.name().to_string());
    let mut tx = db::begin_write(&st.pool).await?;
    let job = db::jobs::insert(
        &mut *tx,
        &db::jobs::NewJob {
            kind: db::jobs::KIND_ANALYZE,
            study_id: &r.study_id,
            recording_id: Some(&r.id),
            device_id: r.device_id.as_deref(),
            input_key: None,
            params_json: &params_json,
            method: method.as_deref(),
            algorithm_version: rotometer_core::report::ALGORITHM_VERSION,
            max_attempts: st.config.job_max_attempts as i64,
        },
    )
    .await?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "recording.reanalyze",
        Some(&r.study_id),
        Some(&r.id),
        Some(&serde_json::json!({"job_id": job.id})),
    )
    .await?;
    tx.commit().await?;
    st.jobs.wake();
    Ok((StatusCode::CREATED, Json(job)))
}

/// Deletes a recording with its jobs and results (study admin; audited). The stored file is
/// removed when no other study's recording uses the same bytes.
#[utoipa::path(delete, path = "/api/v1/recordings/{recording}", operation_id = "recordings_delete", tag = "recordings",
    params(("recording" = String, Path, description = "recording id")),
    responses((status = 204, description = "deleted (audited)"), (status = 403, description = "the token's role does not allow this (problem+json)", body = crate::error::Problem)))]
pub async fn delete(State(st): State<AppState>, auth: Auth, Path(rec): Path<String>) -> ApiResult<StatusCode> {
    let r = recording_for(&st, &auth, &rec, Role::Admin).await?;
    let mut tx = db::begin_write(&st.pool).await?;
    // Read under the write lock: a result committed just before the delete is deleted with the
    // recording, and its heading file must go with it.
    let heading_keys: Vec<String> = db::results::list_for_recording(&mut *tx, &rec)
        .await?
        .into_iter()
        .map(|x| x.heading_key)
        .collect();
    if !db::recordings::delete(&mut *tx, &rec).await? {
        return Err(ApiError::not_found(format_args!("recording '{rec}'")));
    }
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "recording.delete",
        Some(&r.study_id),
        Some(&rec),
        Some(&serde_json::json!({"sha256": r.sha256, "participant_id": r.participant_id})),
    )
    .await?;
    tx.commit().await?;
    st.objects.drop_if_orphan(&st.pool, &*st.store, &r.storage_key).await;
    for k in heading_keys {
        st.objects.drop_if_orphan(&st.pool, &*st.store, &k).await;
    }
    Ok(StatusCode::NO_CONTENT)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ambulation_params_reach_the_job_config_from_a_body_and_from_a_query() {
        // A re-analysis body: a JSON object.
        let body: AnalysisOptions =
            serde_json::from_str(r#"{"ambulation": "on", "ambulation_params": {"merge_gap_s": 5.0}}"#).unwrap();
        let c = build_config(&body, None).unwrap();
        assert_eq!(c.ambulation_params.merge_gap_s, 5.0);
        assert_eq!(
            c.ambulation_params.min_steps,
            AnalysisConfig::default().ambulation_params.min_steps
        );
        // An upload's query: the same object as JSON text.
        let query = |q: &str| {
            let uri: axum::http::Uri = format!("/upload?{q}").parse().unwrap();
            axum::extract::Query::<AnalysisOptions>::try_from_uri(&uri).map(|q| q.0)
        };
        let q = query("ambulation_params=%7B%22weak_step_min_g%22%3A0.04%7D").unwrap();
        assert_eq!(build_config(&q, None).unwrap().ambulation_params.weak_step_min_g, 0.04);
        // The job stores it, so the worker analyses with it.
        let stored: AnalysisConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(stored.ambulation_params, c.ambulation_params);
        // Errors name the field.
        let e = serde_json::from_str::<AnalysisOptions>(r#"{"ambulation_params": {"merge_gap_s": -1}}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("merge_gap_s"), "{e}");
        let e = query("ambulation_params=%7B%22nope%22%3A1%7D").unwrap_err().body_text();
        assert!(e.contains("nope"), "{e}");
        // Absent: the defaults.
        let none: AnalysisOptions = serde_json::from_str("{}").unwrap();
        assert_eq!(build_config(&none, None).unwrap().ambulation_params, Default::default());
    }
}
