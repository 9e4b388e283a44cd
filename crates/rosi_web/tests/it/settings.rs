//! Editing a task's settings: validated, saved atomically, read back; size limit; read-only.

use axum::body::Body;
use axum::http::{Method, StatusCode};

use crate::util::{get, send, Folder, HOST};

const JSON: (&str, &str) = ("content-type", "application/json");

#[tokio::test]
async fn a_change_is_saved_and_reloaded() {
    let f = Folder::planned();
    let r = f.router();
    let p = get(&r, "/api/project").await.json();
    assert_eq!(p["editable"], true);
    assert_eq!(p["tasks"][0]["standoff_mm"], 150.0);
    let a = send(
        &r,
        Method::PUT,
        "/api/project/task/T_ROB1",
        &[("host", HOST), JSON],
        Body::from(r#"{"standoff_mm": 180, "speed_mm_s": 250.5}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    assert_eq!(a.json()["tasks"][0]["standoff_mm"], 180.0);
    // The file on disk holds it, and a fresh server reads it.
    let saved = rosi_io::project::load(&f.path().join("project.toml")).unwrap();
    assert!((saved.tasks[0].standoff - 0.18).abs() < 1e-12);
    assert!((saved.tasks[0].speed - 0.2505).abs() < 1e-12);
    let p = get(&f.router(), "/api/project").await.json();
    assert_eq!(p["tasks"][0]["standoff_mm"], 180.0);
    assert_eq!(
        p["tasks"][1]["standoff_mm"], 100.0,
        "the other task is unchanged"
    );
}

#[tokio::test]
async fn a_task_may_change_its_process() {
    let f = Folder::planned();
    let r = f.router();
    let a = send(
        &r,
        Method::PUT,
        "/api/project/task/T_ROB2",
        &[("host", HOST), JSON],
        Body::from(r#"{"process": "spray"}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    assert_eq!(a.json()["tasks"][1]["process"], "spray");
    let saved = rosi_io::project::load(&f.path().join("project.toml")).unwrap();
    assert_eq!(saved.tasks[1].process, rosi_cell::Process::Spray);
    let a = send(
        &r,
        Method::PUT,
        "/api/project/task/T_ROB2",
        &[("host", HOST), JSON],
        Body::from(r#"{"process": "paint"}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST);
    assert!(a.error().contains("unknown variant"), "{}", a.error());
}

#[tokio::test]
async fn bad_changes_are_refused_and_nothing_is_saved() {
    let f = Folder::planned();
    let r = f.router();
    let before = std::fs::read(f.path().join("project.toml")).unwrap();
    for (body, status, needle) in [
        (
            r#"{"speed_mm_s": 100000}"#,
            StatusCode::UNPROCESSABLE_ENTITY,
            "speed",
        ),
        (
            r#"{"standof_mm": 1}"#,
            StatusCode::BAD_REQUEST,
            "unknown field",
        ),
        (
            r#"{"standoff_mm": "far"}"#,
            StatusCode::BAD_REQUEST,
            "expected f64",
        ),
        ("not json", StatusCode::BAD_REQUEST, "T_ROB1"),
    ] {
        let a = send(
            &r,
            Method::PUT,
            "/api/project/task/T_ROB1",
            &[("host", HOST), JSON],
            Body::from(body),
        )
        .await;
        assert_eq!(a.status, status, "{body}: {}", a.text());
        assert!(a.error().contains(needle), "{body}: {}", a.error());
    }
    let a = send(
        &r,
        Method::PUT,
        "/api/project/task/T_ROB7",
        &[("host", HOST), JSON],
        Body::from("{}"),
    )
    .await;
    assert_eq!(a.status, StatusCode::NOT_FOUND);
    let a = send(
        &r,
        Method::PUT,
        "/api/project/task/T_ROB1",
        &[("host", HOST)],
        Body::from("{}"),
    )
    .await;
    assert_eq!(a.status, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    assert_eq!(
        std::fs::read(f.path().join("project.toml")).unwrap(),
        before
    );
}

#[tokio::test]
async fn an_oversized_body_is_refused_with_the_limit() {
    let f = Folder::planned();
    let r = f.router();
    let big = format!(
        r#"{{"standoff_mm": 150{}}}"#,
        " ".repeat(rosi_web::MAX_BODY_BYTES)
    );
    let a = send(
        &r,
        Method::PUT,
        "/api/project/task/T_ROB1",
        &[("host", HOST), JSON],
        Body::from(big),
    )
    .await;
    assert_eq!(a.status, StatusCode::PAYLOAD_TOO_LARGE);
    assert!(
        a.error()
            .contains(&format!("at most {} bytes", rosi_web::MAX_BODY_BYTES)),
        "{}",
        a.error()
    );
}

#[tokio::test]
async fn read_only_refuses_changes_and_planning() {
    let f = Folder::planned();
    let r = f.router_with(true);
    let before = std::fs::read(f.path().join("project.toml")).unwrap();
    assert_eq!(get(&r, "/api/project").await.json()["editable"], false);
    let a = send(
        &r,
        Method::PUT,
        "/api/project/task/T_ROB1",
        &[("host", HOST), JSON],
        Body::from("{\"standoff_mm\": 170}"),
    )
    .await;
    assert_eq!(a.status, StatusCode::FORBIDDEN);
    assert!(a.error().contains("read-only"), "{}", a.error());
    let a = send(
        &r,
        Method::POST,
        "/api/plan",
        &[("host", HOST)],
        Body::empty(),
    )
    .await;
    assert_eq!(a.status, StatusCode::FORBIDDEN);
    assert_eq!(
        std::fs::read(f.path().join("project.toml")).unwrap(),
        before
    );
}
