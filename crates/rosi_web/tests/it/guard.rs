//! DNS-rebinding protection: foreign Host or Origin headers are refused with a clear message.

use axum::body::Body;
use axum::http::{Method, StatusCode};

use crate::util::{get, send, Folder, HOST};

#[tokio::test]
async fn foreign_host_is_refused_on_every_route() {
    let f = Folder::planned();
    let r = f.router();
    for uri in [
        "/api/report",
        "/api/cell",
        "/",
        "/api/file/report.html",
        "/api/nothing",
    ] {
        let a = send(
            &r,
            Method::GET,
            uri,
            &[("host", "evil.example:8787")],
            Body::empty(),
        )
        .await;
        assert_eq!(a.status, StatusCode::FORBIDDEN, "{uri}");
        let e = a.error();
        assert!(
            e.contains("Host 'evil.example:8787'") && e.contains("DNS-rebinding"),
            "{e}"
        );
        // The answer carries nothing of the folder.
        assert!(!a.text().contains("IRB4400"), "{uri}");
    }
    let a = send(&r, Method::GET, "/api/report", &[], Body::empty()).await;
    assert_eq!(a.status, StatusCode::FORBIDDEN);
    assert!(a.error().contains("no Host header"), "{}", a.error());
    // Right name, wrong port (another local server's page).
    let a = send(
        &r,
        Method::GET,
        "/api/report",
        &[("host", "127.0.0.1:9999")],
        Body::empty(),
    )
    .await;
    assert_eq!(a.status, StatusCode::FORBIDDEN);
}

#[tokio::test]
async fn foreign_origin_is_refused_even_for_changes() {
    let f = Folder::planned();
    let r = f.router();
    for origin in ["http://evil.example", "null", "https://127.0.0.1:8787"] {
        let a = send(
            &r,
            Method::GET,
            "/api/report",
            &[("host", HOST), ("origin", origin)],
            Body::empty(),
        )
        .await;
        assert_eq!(a.status, StatusCode::FORBIDDEN, "{origin}");
        assert!(a.error().contains("Origin"), "{}", a.error());
        let a = send(
            &r,
            Method::POST,
            "/api/plan",
            &[("host", HOST), ("origin", origin)],
            Body::empty(),
        )
        .await;
        assert_eq!(a.status, StatusCode::FORBIDDEN, "{origin}");
    }
    // Nothing was started by the refused POSTs.
    assert_eq!(get(&r, "/api/job").await.json()["job"], 0);
    // The server's own pages pass.
    let a = send(
        &r,
        Method::GET,
        "/api/report",
        &[
            ("host", "localhost:8787"),
            ("origin", "http://localhost:8787"),
        ],
        Body::empty(),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK);
}
