//! The HTTP API (documented in the README's "Study server API"): pages, JSON state, submits,
//! animations, charts and exports. Every handler checks its token first; every error is a
//! JSON `{"error": "..."}` with a 4xx status (5xx only for the server's own file problems).

use super::{assets, App, Job, MAX_BODY_BYTES};
use crate::study::{chart_svg, export_csv, Metric, StudyError};
use axum::extract::rejection::JsonRejection;
use axum::extract::{DefaultBodyLimit, Path, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::Deserialize;
use serde_json::json;
use std::sync::Arc;

type AppState = State<Arc<App>>;

/// An error answer: status and message.
pub(crate) struct ApiError(StatusCode, String);

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.0, Json(json!({ "error": self.1 }))).into_response()
    }
}

impl From<StudyError> for ApiError {
    fn from(e: StudyError) -> Self {
        use crate::session::SessionError;
        let status = match &e {
            StudyError::WrongGeneration { .. }
            | StudyError::Advancing(_)
            | StudyError::NoSubmits(_)
            | StudyError::AlreadyInvited(_) => StatusCode::CONFLICT,
            StudyError::BadCards(_) | StudyError::BadName(_) | StudyError::BadArms(_) => {
                StatusCode::BAD_REQUEST
            }
            StudyError::UnknownParticipant(_) => StatusCode::NOT_FOUND,
            StudyError::Session {
                source: SessionError::BadIds(_) | SessionError::BadUser(_),
                ..
            } => StatusCode::BAD_REQUEST,
            _ => StatusCode::INTERNAL_SERVER_ERROR,
        };
        ApiError(status, e.to_string())
    }
}

fn not_found() -> ApiError {
    ApiError(
        StatusCode::NOT_FOUND,
        "not found: check the link you were given".into(),
    )
}

/// A request body that must be a JSON object. serde's derived structs also take their fields
/// as an array (`[1, [2]]` for `{"generation": 1, "collect": [2]}`); the API documents objects
/// only, so an array (or any other value) is the wrong shape, a 422.
struct Object<T>(T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Object<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for Visit<T> {
            type Value = T;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
                T::deserialize(serde::de::value::MapAccessDeserializer::new(map))
            }
        }
        d.deserialize_map(Visit(std::marker::PhantomData))
            .map(Object)
    }
}

fn json_body<T>(body: Result<Json<Object<T>>, JsonRejection>) -> Result<T, ApiError> {
    body.map(|Json(Object(b))| b).map_err(|e| {
        let status = match e {
            JsonRejection::MissingJsonContentType(_) => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            _ => e.status(),
        };
        ApiError(status, format!("request body: {}", e.body_text()))
    })
}

/// Runs file work off the async threads.
async fn blocking<T: Send + 'static>(
    f: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(f).await.unwrap_or_else(|e| {
        Err(ApiError(
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("internal error: {e}"),
        ))
    })
}

pub(crate) fn router(app: Arc<App>) -> Router {
    Router::new()
        .route("/", get(|| async { assets::page(assets::INDEX_HTML) }))
        .route("/static/{file}", get(static_file))
        // A favicon the browser asks for on its own: nothing, rather than a 404 in its log.
        .route("/favicon.ico", get(|| async { StatusCode::NO_CONTENT }))
        .route("/p/{token}", get(participant_page))
        .route("/p/{token}/", get(participant_page))
        .route("/api/p/{token}", get(participant_state))
        .route("/api/p/{token}/submit", post(submit))
        .route("/api/p/{token}/gif/{generation}/{card}", get(card_gif))
        .route("/admin/{token}", get(admin_page))
        .route("/admin/{token}/", get(admin_page))
        .route("/api/admin/{token}", get(admin_state))
        .route("/api/admin/{token}/advance", post(advance))
        .route("/api/admin/{token}/auto-advance", post(auto_advance))
        .route("/api/admin/{token}/export.csv", get(export_csv_route))
        .route("/api/admin/{token}/export.json", get(export_json_route))
        .route("/api/admin/{token}/chart/{metric}", get(chart))
        .route(
            "/api/admin/{token}/gif/{arm}/{generation}/{id}",
            get(admin_gif),
        )
        .fallback(|| async { not_found() })
        .layer(DefaultBodyLimit::max(MAX_BODY_BYTES))
        .layer(axum::middleware::map_response(security_headers))
        .with_state(app)
}

/// Pages may load only their own scripts, styles and images; links never leak the token to
/// another site (`no-referrer`); nothing is framed or cached. Errors axum answers itself (a
/// path that does not parse, a wrong method) become JSON like ours; our pages' own 404 (an
/// unknown token in a page link) stays HTML.
async fn security_headers(r: Response) -> Response {
    let ours = r.headers().get(header::CONTENT_TYPE).is_some_and(|v| {
        let v = v.as_bytes();
        v.starts_with(b"application/json") || v.starts_with(b"text/html")
    });
    let mut r = if r.status().is_client_error() && !ours {
        let status = r.status();
        let bytes = axum::body::to_bytes(r.into_body(), 64 * 1024)
            .await
            .unwrap_or_default();
        let text = String::from_utf8_lossy(&bytes).trim().to_string();
        let message = if text.is_empty() {
            status
                .canonical_reason()
                .unwrap_or("bad request")
                .to_lowercase()
        } else {
            text
        };
        ApiError(status, message).into_response()
    } else {
        r
    };
    let h = r.headers_mut();
    let set = |h: &mut axum::http::HeaderMap, k: header::HeaderName, v: &'static str| {
        h.entry(k).or_insert(HeaderValue::from_static(v));
    };
    set(
        h,
        header::CONTENT_SECURITY_POLICY,
        "default-src 'self'; img-src 'self'; frame-ancestors 'none'; form-action 'none'",
    );
    set(h, header::REFERRER_POLICY, "no-referrer");
    set(h, header::X_CONTENT_TYPE_OPTIONS, "nosniff");
    set(h, header::CACHE_CONTROL, "no-store");
    r
}

async fn static_file(Path(file): Path<String>) -> Result<Response, ApiError> {
    let (body, kind) = assets::static_file(&file).ok_or_else(not_found)?;
    Ok(([(header::CONTENT_TYPE, kind)], body).into_response())
}

/// The participant's name for `token`, or 404 (the same answer for any unknown token).
async fn who(app: &Arc<App>, token: String) -> Result<String, ApiError> {
    let app = Arc::clone(app);
    blocking(move || app.participant(&token)?.ok_or_else(not_found)).await
}

fn check_admin(app: &App, token: &str) -> Result<(), ApiError> {
    if app.is_admin(token) {
        Ok(())
    } else {
        Err(not_found())
    }
}

async fn participant_page(State(app): AppState, Path(token): Path<String>) -> Response {
    match who(&app, token).await {
        Ok(_) => assets::page(assets::PARTICIPANT_HTML),
        Err(ApiError(StatusCode::NOT_FOUND, _)) => assets::page_not_found(),
        Err(e) => e.into_response(),
    }
}

/// Why participants must wait, if they must.
enum Wait {
    /// An advance is running or unfinished: generation g + 1 is being bred.
    Advance,
    /// Generation g's own render is running, or failed.
    Render,
}

/// Whether participants must wait: an advance or a render is running or unfinished.
fn waiting(app: &App) -> Result<Option<Wait>, ApiError> {
    let running = app.work().running;
    Ok(
        if matches!(running, Some(Job::Advance(_))) || app.study.advancing()? {
            Some(Wait::Advance)
        } else if running.is_some() || !app.study.is_rendered()? {
            Some(Wait::Render)
        } else {
            None
        },
    )
}

async fn participant_state(
    State(app): AppState,
    Path(token): Path<String>,
) -> Result<Response, ApiError> {
    let name = who(&app, token.clone()).await?;
    blocking(move || {
        let g = app.study.generation()?;
        if waiting(&app)?.is_some() {
            return Ok(Json(json!({"generation": g, "state": "wait"})).into_response());
        }
        let view = app.study.card_view(&name, g)?;
        let sub = app.study.submission(g, &name)?;
        let (collect, save) = sub.as_ref().map(|s| view.numbers_of(s)).unwrap_or_default();
        let cards: Vec<_> = (1..=view.cards.len())
            .map(|n| json!({"card": n, "src": format!("/api/p/{token}/gif/{g}/{n}")}))
            .collect();
        let s = &app.study.arms()[0].settings().render;
        Ok(Json(json!({
            "generation": g,
            "state": if sub.is_some() { "submitted" } else { "rate" },
            "submitted_at": sub.map(|s| s.time),
            "cards": cards,
            "collect": collect,
            "save": save,
            "size": [s.width, s.height],
        }))
        .into_response())
    })
    .await
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SubmitBody {
    generation: usize,
    collect: Vec<usize>,
    /// Optional: no saves.
    #[serde(default)]
    save: Vec<usize>,
}

async fn submit(
    State(app): AppState,
    Path(token): Path<String>,
    body: Result<Json<Object<SubmitBody>>, JsonRejection>,
) -> Result<Response, ApiError> {
    let name = who(&app, token).await?;
    let body = json_body(body)?;
    let app2 = Arc::clone(&app);
    let (sub, everyone) = blocking(move || {
        let app = app2;
        let g = app.study.generation()?;
        // 409 while participants wait: a blind submit would count cards nobody was shown.
        match waiting(&app)? {
            Some(Wait::Advance) => return Err(StudyError::Advancing(g + 1).into()),
            Some(Wait::Render) => {
                return Err(ApiError(
                    StatusCode::CONFLICT,
                    format!(
                        "generation {g} is not rendered yet (its render is running, or failed: \
                         see the researcher page); submits open when its animations are ready"
                    ),
                ))
            }
            None => {}
        }
        if body.generation != g {
            return Err(StudyError::WrongGeneration {
                given: body.generation,
                current: g,
            }
            .into());
        }
        let view = app.study.card_view(&name, g)?;
        let collect = view.resolve(&body.collect)?;
        let save = view.resolve(&body.save)?;
        let sub = app.study.submit(&name, g, &collect, &save)?;
        let auto = app.study.state()?.auto_advance && app.study.all_submitted(g)?;
        Ok((sub, auto))
    })
    .await?;
    if everyone {
        app.start(false);
    }
    Ok(
        Json(json!({"saved": true, "generation": sub.generation, "time": sub.time}))
            .into_response(),
    )
}

fn gif_response(path: std::path::PathBuf) -> Result<Response, ApiError> {
    let bytes = std::fs::read(&path).map_err(|_| not_found())?;
    Ok((
        [
            (header::CONTENT_TYPE, "image/gif"),
            (header::CACHE_CONTROL, "private, max-age=3600"),
        ],
        bytes,
    )
        .into_response())
}

async fn card_gif(
    State(app): AppState,
    Path((token, g, card)): Path<(String, usize, usize)>,
) -> Result<Response, ApiError> {
    let name = who(&app, token).await?;
    blocking(move || {
        if g != app.study.generation()? || waiting(&app)?.is_some() {
            return Err(not_found());
        }
        let view = app.study.card_view(&name, g)?;
        let (arm, id) = view
            .resolve(&[card])
            .map_err(|e| ApiError(StatusCode::NOT_FOUND, e.to_string()))?
            .swap_remove(0);
        let session = app.study.arm(&arm).expect("card arms are the study's");
        gif_response(session.render_dir(g).join(format!("{id}.gif")))
    })
    .await
}

async fn admin_page(State(app): AppState, Path(token): Path<String>) -> Response {
    match check_admin(&app, &token) {
        Ok(()) => assets::page(assets::ADMIN_HTML),
        Err(_) => assets::page_not_found(),
    }
}

async fn admin_state(
    State(app): AppState,
    Path(token): Path<String>,
) -> Result<Response, ApiError> {
    check_admin(&app, &token)?;
    blocking(move || {
        let study = &app.study;
        let state = study.state()?;
        let g = state.generation;
        let subs = study.submissions(g)?;
        let participants: Vec<_> = study
            .secrets()?
            .participants
            .into_iter()
            .map(|p| {
                let s = subs.iter().find(|s| s.participant == p.name);
                json!({
                    "name": p.name,
                    "link": format!("/p/{}", p.token),
                    "submitted": s.is_some(),
                    "time": s.map(|s| s.time.clone()),
                })
            })
            .collect();
        let shown = if study.is_rendered()? { Some(g) } else { None };
        let gallery: Vec<_> = study
            .settings()
            .arms
            .iter()
            .zip(study.arms())
            .map(|(arm, session)| {
                let ids: Vec<String> = match shown {
                    Some(g) => session.population_ids(g).unwrap_or_default(),
                    None => Vec::new(),
                };
                let srcs: Vec<String> = ids
                    .iter()
                    .map(|id| format!("/api/admin/{token}/gif/{arm}/{g}/{id}"))
                    .collect();
                json!({"arm": arm, "ids": ids, "srcs": srcs})
            })
            .collect();
        Ok(Json(json!({
            "generation": g,
            "arms": study.settings().arms,
            "auto_advance": state.auto_advance,
            "advancing": study.advancing()?,
            "work": app.work(),
            "participants": participants,
            "submitted": subs.len(),
            "metrics": study.metrics()?,
            "gallery": gallery,
        }))
        .into_response())
    })
    .await
}

async fn advance(State(app): AppState, Path(token): Path<String>) -> Result<Response, ApiError> {
    check_admin(&app, &token)?;
    let app2 = Arc::clone(&app);
    blocking(move || {
        let g = app2.study.generation()?;
        if !app2.study.advancing()? && app2.study.submissions(g)?.is_empty() {
            return Err(StudyError::NoSubmits(g).into());
        }
        Ok(())
    })
    .await?;
    if !app.start(false) {
        return Err(ApiError(
            StatusCode::CONFLICT,
            "a generation is already being bred or rendered: wait for it".into(),
        ));
    }
    Ok((StatusCode::ACCEPTED, Json(json!({"started": true}))).into_response())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AutoBody {
    on: bool,
}

async fn auto_advance(
    State(app): AppState,
    Path(token): Path<String>,
    body: Result<Json<Object<AutoBody>>, JsonRejection>,
) -> Result<Response, ApiError> {
    check_admin(&app, &token)?;
    let on = json_body(body)?.on;
    let app2 = Arc::clone(&app);
    let start = blocking(move || {
        app2.study.set_auto_advance(on)?;
        let g = app2.study.generation()?;
        Ok(on && !app2.study.advancing()? && app2.study.all_submitted(g)?)
    })
    .await?;
    if start {
        app.start(false);
    }
    Ok(Json(json!({"auto_advance": on})).into_response())
}

async fn export_csv_route(
    State(app): AppState,
    Path(token): Path<String>,
) -> Result<Response, ApiError> {
    check_admin(&app, &token)?;
    let rows = blocking(move || Ok(app.study.export()?)).await?;
    Ok((
        [
            (header::CONTENT_TYPE, "text/csv; charset=utf-8"),
            (
                header::CONTENT_DISPOSITION,
                "attachment; filename=\"ratings.csv\"",
            ),
        ],
        export_csv(&rows),
    )
        .into_response())
}

async fn export_json_route(
    State(app): AppState,
    Path(token): Path<String>,
) -> Result<Response, ApiError> {
    check_admin(&app, &token)?;
    let rows = blocking(move || Ok(app.study.export()?)).await?;
    Ok(Json(json!({ "ratings": rows })).into_response())
}

async fn chart(
    State(app): AppState,
    Path((token, metric)): Path<(String, String)>,
) -> Result<Response, ApiError> {
    check_admin(&app, &token)?;
    let metric = Metric::from_name(&metric).ok_or_else(|| {
        ApiError(
            StatusCode::NOT_FOUND,
            format!("chart {metric:?}: expected f_mean, f_max or sim_i"),
        )
    })?;
    let svg = blocking(move || {
        let m = app.study.metrics()?;
        Ok(chart_svg(&m, &app.study.settings().arms, metric))
    })
    .await?;
    Ok(([(header::CONTENT_TYPE, "image/svg+xml")], svg).into_response())
}

async fn admin_gif(
    State(app): AppState,
    Path((token, arm, g, id)): Path<(String, String, usize, String)>,
) -> Result<Response, ApiError> {
    check_admin(&app, &token)?;
    blocking(move || {
        let session = app.study.arm(&arm).ok_or_else(not_found)?;
        if g == 0 || g > app.study.generation()? {
            return Err(not_found());
        }
        let pop = session.population(g).map_err(|_| not_found())?;
        if !pop.iter().any(|i| i.id == id) {
            return Err(not_found());
        }
        gif_response(session.render_dir(g).join(format!("{id}.gif")))
    })
    .await
}
