//! The static front end: the files of `web/dist` compiled in by `build.rs`, a folder on disk,
//! or the built-in page that says the front end was not built.

use std::path::PathBuf;

use axum::extract::State;
use axum::http::{header, HeaderValue, Method, StatusCode, Uri};
use axum::response::Response;

use crate::api::{error_response, file_response};
use crate::folder::{content_type, resolve_file, safe_relative_path, Resolve};
use crate::AppState;

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/embedded.rs"));
}

/// Whether this build carries the front end (`web/dist` existed when it was compiled).
pub const FRONTEND_EMBEDDED: bool = !embedded::EMBEDDED.is_empty();

/// The page served at `/` when there is no built front end.
pub const FALLBACK_HTML: &str = r#"<!doctype html>
<html lang="en">
<head><meta charset="utf-8"><title>RoSi3D — front end not built</title>
<style>body{font:16px/1.5 system-ui,sans-serif;max-width:44em;margin:3em auto;padding:0 1em;color:#222}
code{background:#eee;padding:0 .3em;border-radius:3px}</style></head>
<body>
<h1>RoSi3D web app</h1>
<p><strong>The front end was not built</strong> into this <code>rosi3d</code>, so there is no 3-D
view. Build it and then <code>rosi3d</code> again:</p>
<p><code>cd web &amp;&amp; npm ci &amp;&amp; npm run build</code>, then
<code>cargo build -p rosi_cli</code>.</p>
<p>The server and its API work without it:
<a href="/api/report">report.json</a>, <a href="/api/file/report.html">report.html</a>,
<a href="/api/files">files</a>, <a href="/api/cell">cell</a>.</p>
</body>
</html>
"#;

/// Where the front end's files come from.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Frontend {
    /// The files compiled into the binary ([`FRONTEND_EMBEDDED`]); the built-in page
    /// [`FALLBACK_HTML`] when there are none.
    #[default]
    Embedded,
    /// A built front end in a folder (e.g. `web/dist`), read at request time; the built-in page
    /// when it has no `index.html`.
    Dir(PathBuf),
    /// Only the built-in page.
    Fallback,
}

/// A file of the front end.
enum Asset {
    Bytes(Vec<u8>),
    Static(&'static [u8]),
}

fn lookup_embedded(rel: &str) -> Option<&'static [u8]> {
    embedded::EMBEDDED
        .binary_search_by(|(p, _)| (*p).cmp(rel))
        .ok()
        .map(|i| embedded::EMBEDDED[i].1)
}

fn lookup(frontend: &Frontend, rel: &str) -> Result<Option<Asset>, Resolve> {
    match frontend {
        Frontend::Embedded => Ok(lookup_embedded(rel).map(Asset::Static)),
        Frontend::Dir(dir) => {
            let Ok(root) = dir.canonicalize() else {
                return Ok(None);
            };
            match resolve_file(&root, rel) {
                Ok(full) => Ok(std::fs::read(full).ok().map(Asset::Bytes)),
                Err(Resolve::NotFound) => Ok(None),
                Err(e) => Err(e),
            }
        }
        Frontend::Fallback => Ok(None),
    }
}

fn html_headers(r: &mut Response) {
    let h = r.headers_mut();
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(
            "default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; \
             object-src 'none'; base-uri 'none'; frame-ancestors 'none'",
        ),
    );
    h.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
}

/// The fallback handler: the front end's files (`/` is `index.html`); unknown `/api/...`
/// paths get a JSON 404.
pub(crate) async fn asset(State(s): State<AppState>, method: Method, uri: Uri) -> Response {
    let path = uri.path();
    if path.starts_with("/api/") || path == "/api" {
        return error_response(
            StatusCode::NOT_FOUND,
            format!("unknown API endpoint: {path}"),
        );
    }
    if method != Method::GET && method != Method::HEAD {
        return error_response(
            StatusCode::METHOD_NOT_ALLOWED,
            format!("the server is read-only: {method} is not allowed"),
        );
    }
    let rel = match path.trim_start_matches('/') {
        "" => "index.html",
        p => p,
    };
    if let Err(why) = safe_relative_path(rel) {
        return error_response(StatusCode::BAD_REQUEST, why);
    }
    let frontend = s.frontend.clone();
    let rel_owned = rel.to_owned();
    let found = tokio::task::spawn_blocking(move || lookup(&frontend, &rel_owned))
        .await
        .unwrap_or(Ok(None));
    let mime = content_type(rel);
    let mut r = match found {
        Ok(Some(Asset::Static(b))) => file_response(b.to_vec(), mime),
        Ok(Some(Asset::Bytes(b))) => file_response(b, mime),
        Ok(None) if rel == "index.html" => {
            file_response(FALLBACK_HTML.as_bytes().to_vec(), content_type("x.html"))
        }
        Ok(None) => {
            return error_response(StatusCode::NOT_FOUND, format!("not found: {path}"));
        }
        Err(Resolve::Refused(why)) => return error_response(StatusCode::BAD_REQUEST, why),
        Err(_) => return error_response(StatusCode::FORBIDDEN, format!("refused: {path}")),
    };
    if mime.starts_with("text/html") {
        html_headers(&mut r);
    }
    r
}
