//! DNS-rebinding protection: the server answers only requests addressed to itself.
//!
//! A page on another site can make the browser resolve its own host name to 127.0.0.1 and then
//! talk to this server; such requests carry that foreign name in `Host` (and `Origin`). Every
//! request must name one of [`crate::allowed_hosts`] in `Host`, and an `Origin`, when present,
//! must be `http://` plus one of them.

use axum::extract::{Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::Next;
use axum::response::Response;

use crate::api::error_response;
use crate::AppState;

/// Why a request was refused, or `None` when it may pass.
pub(crate) fn refusal(
    host: Option<&str>,
    origin: Option<&str>,
    allowed: &[String],
) -> Option<String> {
    let expected = allowed
        .iter()
        .take(2)
        .map(String::as_str)
        .collect::<Vec<_>>()
        .join(" or ");
    let Some(host) = host else {
        return Some(format!(
            "refused: the request has no Host header (expected {expected})"
        ));
    };
    let h = host.trim().to_ascii_lowercase();
    if !allowed.contains(&h) {
        return Some(format!(
            "refused: Host '{host}' is not this server (expected {expected}); RoSi3D answers \
             only requests addressed to the local server (DNS-rebinding protection)"
        ));
    }
    if let Some(origin) = origin {
        let o = origin.trim().to_ascii_lowercase();
        let same = o
            .strip_prefix("http://")
            .is_some_and(|rest| allowed.iter().any(|a| a == rest));
        if !same {
            return Some(format!(
                "refused: Origin '{origin}' is not this server (expected http://{}); requests \
                 from other web pages are not allowed",
                allowed.first().map_or("127.0.0.1", String::as_str)
            ));
        }
    }
    None
}

/// The middleware: 403 with a JSON `{"error": ...}` body for a foreign Host or Origin.
pub(crate) async fn check_host_origin(
    State(state): State<AppState>,
    req: Request,
    next: Next,
) -> Response {
    let headers = req.headers();
    let host = headers
        .get(header::HOST)
        .map(|v| v.to_str().unwrap_or("(not text)"));
    let origin = headers
        .get(header::ORIGIN)
        .map(|v| v.to_str().unwrap_or("(not text)"));
    if let Some(why) = refusal(host, origin, &state.allowed_hosts) {
        return error_response(StatusCode::FORBIDDEN, why);
    }
    next.run(req).await
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::{IpAddr, Ipv4Addr};

    fn allowed() -> Vec<String> {
        crate::allowed_hosts(IpAddr::V4(Ipv4Addr::LOCALHOST), 8787)
    }

    #[test]
    fn own_names_pass() {
        let a = allowed();
        for h in [
            "127.0.0.1:8787",
            "localhost:8787",
            "LOCALHOST:8787",
            "[::1]:8787",
        ] {
            assert_eq!(refusal(Some(h), None, &a), None, "{h}");
        }
        assert_eq!(
            refusal(Some("localhost:8787"), Some("http://localhost:8787"), &a),
            None
        );
        assert_eq!(
            refusal(Some("localhost:8787"), Some("http://127.0.0.1:8787"), &a),
            None
        );
    }

    #[test]
    fn foreign_names_are_refused() {
        let a = allowed();
        for h in [
            "evil.example:8787",
            "127.0.0.1:8788",
            "127.0.0.1",
            "localhost",
            "localhost.evil.example:8787",
        ] {
            let why = refusal(Some(h), None, &a);
            assert!(why.as_deref().is_some_and(|w| w.contains("Host")), "{h}");
        }
        assert!(refusal(None, None, &a).is_some());
        for o in [
            "http://evil.example:8787",
            "null",
            "https://127.0.0.1:8787",
            "http://127.0.0.1:9999",
        ] {
            let why = refusal(Some("127.0.0.1:8787"), Some(o), &a);
            assert!(why.as_deref().is_some_and(|w| w.contains("Origin")), "{o}");
        }
    }

    #[test]
    fn port_80_may_omit_the_port_and_lan_binds_add_their_address() {
        let a = crate::allowed_hosts(IpAddr::V4(Ipv4Addr::new(192, 168, 1, 5)), 80);
        assert!(refusal(Some("192.168.1.5:80"), None, &a).is_none());
        assert!(refusal(Some("192.168.1.5"), None, &a).is_none());
        assert!(refusal(Some("localhost"), None, &a).is_none());
        assert!(refusal(Some("evil.example"), None, &a).is_some());
    }
}
