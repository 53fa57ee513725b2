//! The pages, styles and scripts, embedded in the binary (no build step). The pages hold no
//! token: their scripts read it from the page's own address.

use axum::http::header;
use axum::response::{IntoResponse, Response};

pub const INDEX_HTML: &str = include_str!("static/index.html");
pub const PARTICIPANT_HTML: &str = include_str!("static/participant.html");
pub const ADMIN_HTML: &str = include_str!("static/admin.html");
/// What a page link with an unknown token shows (a person reads it, not a program).
pub const NOT_FOUND_HTML: &str = include_str!("static/not-found.html");

/// An HTML page.
pub fn page(html: &'static str) -> Response {
    ([(header::CONTENT_TYPE, "text/html; charset=utf-8")], html).into_response()
}

/// [`NOT_FOUND_HTML`] with status 404.
pub fn page_not_found() -> Response {
    (axum::http::StatusCode::NOT_FOUND, page(NOT_FOUND_HTML)).into_response()
}

/// `/static/NAME`: one of the embedded files by exact name, with its content type.
pub fn static_file(name: &str) -> Option<(&'static str, &'static str)> {
    Some(match name {
        "style.css" => (include_str!("static/style.css"), "text/css; charset=utf-8"),
        "participant.js" => (
            include_str!("static/participant.js"),
            "text/javascript; charset=utf-8",
        ),
        "admin.js" => (
            include_str!("static/admin.js"),
            "text/javascript; charset=utf-8",
        ),
        _ => return None,
    })
}
