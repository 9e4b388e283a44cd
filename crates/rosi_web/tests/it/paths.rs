//! No way out of the served folder: `..`, absolute paths, encoded escapes, links.

use axum::http::StatusCode;

use crate::util::{get, Folder};

#[tokio::test]
async fn traversal_is_refused_with_a_reason() {
    let f = Folder::planned();
    let r = f.router();
    for uri in [
        "/api/file/../secret.txt",
        "/api/file/T_ROB1/../../secret.txt",
        "/api/file/%2e%2e/secret.txt",
        "/api/file/..%2fsecret.txt",
        "/api/file/%2fetc%2fpasswd",
        "/api/file/a%5c..%5csecret.txt",
        "/api/file/C:/x",
        "/assets/%2e%2e/%2e%2e/secret.txt",
    ] {
        let a = get(&r, uri).await;
        assert!(
            a.status == StatusCode::BAD_REQUEST || a.status == StatusCode::NOT_FOUND,
            "{uri}: {}",
            a.status
        );
        assert!(!a.text().contains("top secret"), "{uri}");
        if a.status == StatusCode::BAD_REQUEST {
            assert!(!a.error().is_empty(), "{uri}");
        }
    }
    let a = get(&r, "/api/file/..%2fsecret.txt").await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST);
    assert!(a.error().contains("'..' is not allowed"), "{}", a.error());
}

#[cfg(unix)]
#[tokio::test]
async fn links_out_of_the_folder_are_refused() {
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(outside.path().join("secret.txt"), "top secret").unwrap();
    let f = Folder::planned();
    std::os::unix::fs::symlink(outside.path().join("secret.txt"), f.path().join("link.txt"))
        .unwrap();
    std::os::unix::fs::symlink(outside.path(), f.path().join("linkdir")).unwrap();
    let r = f.router();
    for uri in ["/api/file/link.txt", "/api/file/linkdir/secret.txt"] {
        let a = get(&r, uri).await;
        assert_eq!(a.status, StatusCode::FORBIDDEN, "{uri}");
        assert!(
            a.error().contains("outside the output folder"),
            "{}",
            a.error()
        );
    }
    // The listing shows neither.
    let list = get(&r, "/api/files").await.json();
    let names: Vec<&str> = list["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["path"].as_str().unwrap())
        .collect();
    assert!(!names.iter().any(|n| n.contains("link")), "{names:?}");
}

#[tokio::test]
async fn the_file_api_never_writes() {
    let f = Folder::planned();
    let r = f.router();
    let before = std::fs::read(f.path().join("report.json")).unwrap();
    for m in [
        axum::http::Method::PUT,
        axum::http::Method::POST,
        axum::http::Method::DELETE,
    ] {
        for uri in [
            "/api/file/report.json",
            "/api/report",
            "/api/workpiece.stl",
            "/index.html",
        ] {
            let a = crate::util::send(
                &r,
                m.clone(),
                uri,
                &[("host", crate::util::HOST)],
                axum::body::Body::from("{}"),
            )
            .await;
            assert_eq!(a.status, StatusCode::METHOD_NOT_ALLOWED, "{m} {uri}");
        }
    }
    assert_eq!(std::fs::read(f.path().join("report.json")).unwrap(), before);
}
