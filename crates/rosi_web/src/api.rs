//! The read-only JSON / file API over the served folder.

use std::path::Path;

use axum::extract::{Path as UrlPath, Query, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use rosi_cell::Project;
use rosi_robot::Joints;
use serde::Deserialize;

use crate::cell::{cell_view, pose_view};
use crate::folder::{content_type, list_files, resolve_file, FileEntry, Resolve, MAX_FILES};
use crate::motion::{motion_view, parse_motion, MotionOptions};
use crate::AppState;

/// Largest accepted joint angle magnitude (degrees) in a pose request.
const MAX_JOINT_DEG: f64 = 100_000.0;

/// A JSON `{"error": message}` answer.
pub(crate) fn error_response(status: StatusCode, message: impl Into<String>) -> Response {
    let body = serde_json::json!({ "error": message.into() });
    let mut r = (status, Json(body)).into_response();
    r.headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

/// Mark an answer as not cacheable (the folder changes when the project is planned again).
pub(crate) fn no_store(mut r: Response) -> Response {
    r.headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

/// The bytes of a file, with its type; the folder may change between plans, so no caching.
pub(crate) fn file_response(bytes: Vec<u8>, mime: &'static str) -> Response {
    let mut r = bytes.into_response();
    let h = r.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(mime));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    r
}

async fn send_file(root: &Path, rel: &str) -> Response {
    match resolve_file(root, rel) {
        Ok(full) => match tokio::fs::read(&full).await {
            Ok(bytes) => file_response(bytes, content_type(rel)),
            Err(e) => error_response(
                StatusCode::INTERNAL_SERVER_ERROR,
                format!("cannot read {rel}: {e}"),
            ),
        },
        Err(Resolve::Refused(why)) => error_response(StatusCode::BAD_REQUEST, why),
        Err(Resolve::NotFound) => error_response(
            StatusCode::NOT_FOUND,
            format!("no such file in the output folder: {rel}"),
        ),
        Err(Resolve::Outside) => error_response(
            StatusCode::FORBIDDEN,
            format!("refused: the file lies outside the output folder: {rel}"),
        ),
    }
}

/// `GET /api/report`: `report.json` as written.
pub(crate) async fn report(State(s): State<AppState>) -> Response {
    send_file(&s.root, "report.json").await
}

/// `GET /api/workpiece.stl`: the planned workpiece (binary STL, world frame, mm).
pub(crate) async fn workpiece(State(s): State<AppState>) -> Response {
    send_file(&s.root, "workpiece.stl").await
}

/// `GET /api/file/{path}`: any file of the folder.
pub(crate) async fn file(State(s): State<AppState>, UrlPath(path): UrlPath<String>) -> Response {
    send_file(&s.root, &path).await
}

/// `GET /api/files`: `{"files": [{"path", "bytes"}], "truncated": bool}`, sorted by path.
pub(crate) async fn files(State(s): State<AppState>) -> Response {
    let root = s.root.clone();
    let (list, cut): (Vec<FileEntry>, bool) =
        tokio::task::spawn_blocking(move || list_files(&root))
            .await
            .unwrap_or_default();
    let mut r = Json(serde_json::json!({
        "files": list,
        "truncated": cut,
        "max_files": MAX_FILES,
    }))
    .into_response();
    r.headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

pub(crate) async fn load_project(root: &Path) -> Result<Project, Response> {
    let path = root.join("project.toml");
    let text = tokio::fs::read_to_string(&path).await.map_err(|e| {
        error_response(
            StatusCode::NOT_FOUND,
            format!("the output folder has no readable project.toml ({e})"),
        )
    })?;
    rosi_io::project::from_toml_str(&text, Some(&path)).map_err(|e| {
        error_response(
            StatusCode::UNPROCESSABLE_ENTITY,
            format!("project.toml cannot be used: {e}"),
        )
    })
}

/// `GET /api/cell`: robots (base, model, link geometry, home pose), tools, table.
pub(crate) async fn cell(State(s): State<AppState>) -> Response {
    match load_project(&s.root).await {
        Ok(p) => {
            let mut r = Json(cell_view(&p)).into_response();
            r.headers_mut()
                .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
            r
        }
        Err(r) => r,
    }
}

/// Query of [`pose`].
#[derive(Debug, Deserialize)]
pub(crate) struct PoseQuery {
    /// `j1,…,j6` in degrees (ABB angles); the home pose when absent.
    joints: Option<String>,
}

/// Parse `j1,…,j6` (degrees) into joints (radians).
pub(crate) fn parse_joints_deg(s: &str) -> Result<Joints, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 6 {
        return Err(format!(
            "joints: expected 6 comma-separated angles in degrees, got {}: {s}",
            parts.len()
        ));
    }
    let mut deg = [0.0; 6];
    for (i, (d, p)) in deg.iter_mut().zip(&parts).enumerate() {
        let v: f64 = p
            .parse()
            .map_err(|_| format!("joints: axis {} is not a number: {p}", i + 1))?;
        if !v.is_finite() || v.abs() > MAX_JOINT_DEG {
            return Err(format!(
                "joints: axis {} must be finite and at most {MAX_JOINT_DEG}° in size: {p}",
                i + 1
            ));
        }
        *d = v;
    }
    Ok(Joints::from_degrees(deg))
}

/// `GET /api/robot/{task}/pose?joints=j1,…,j6`: link poses for ABB joint angles in degrees.
pub(crate) async fn pose(
    State(s): State<AppState>,
    UrlPath(task): UrlPath<String>,
    Query(q): Query<PoseQuery>,
) -> Response {
    let project = match load_project(&s.root).await {
        Ok(p) => p,
        Err(r) => return r,
    };
    let Some(setup) = project.robot(&task) else {
        let tasks: Vec<&str> = project.robots.iter().map(|r| r.task.as_str()).collect();
        return error_response(
            StatusCode::NOT_FOUND,
            format!("no robot runs task '{task}' (tasks: {})", tasks.join(", ")),
        );
    };
    let joints = match q.joints.as_deref() {
        None | Some("") => rosi_robot::RobotModel::from_id(setup.model).home(),
        Some(j) => match parse_joints_deg(j) {
            Ok(j) => j,
            Err(why) => return error_response(StatusCode::BAD_REQUEST, why),
        },
    };
    let mut r = Json(pose_view(setup, &joints)).into_response();
    r.headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

/// `GET /api/robot/{task}/motion`: `TASK/motion.json` with link frames per sample (404 when
/// the folder has no motion for the task yet).
pub(crate) async fn motion(State(s): State<AppState>, UrlPath(task): UrlPath<String>) -> Response {
    let project = match load_project(&s.root).await {
        Ok(p) => p,
        Err(r) => return r,
    };
    let Some(setup) = project.robot(&task).cloned() else {
        return error_response(
            StatusCode::NOT_FOUND,
            format!("no robot runs task '{task}'"),
        );
    };
    let rel = format!("{task}/motion.json");
    let full = match resolve_file(&s.root, &rel) {
        Ok(f) => f,
        Err(Resolve::Refused(why)) => return error_response(StatusCode::BAD_REQUEST, why),
        Err(Resolve::NotFound) => {
            return error_response(
                StatusCode::NOT_FOUND,
                format!("no planned motion for {task} in this folder ({rel} is missing)"),
            )
        }
        Err(Resolve::Outside) => {
            return error_response(StatusCode::FORBIDDEN, format!("refused: {rel}"))
        }
    };
    let bytes = match tokio::fs::read(&full).await {
        Ok(b) => b,
        Err(e) => {
            return error_response(
                StatusCode::INTERNAL_SERVER_ERROR,
                format!("cannot read {rel}: {e}"),
            )
        }
    };
    let answer = tokio::task::spawn_blocking(move || {
        let doc: serde_json::Value =
            serde_json::from_slice(&bytes).map_err(|e| format!("{rel}: not JSON: {e}"))?;
        let ins = parse_motion(&doc).map_err(|e| format!("{rel}: {e}"))?;
        Ok::<_, String>(motion_view(&setup, &rel, ins, &MotionOptions::default()))
    })
    .await;
    match answer {
        Ok(Ok(v)) => no_store(Json(v).into_response()),
        Ok(Err(why)) => error_response(StatusCode::UNPROCESSABLE_ENTITY, why),
        Err(_) => error_response(
            StatusCode::INTERNAL_SERVER_ERROR,
            "reading the motion failed (a bug; please report)",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joints_parse_in_degrees() {
        let j = parse_joints_deg("0, 10,-20,0,90,0").unwrap_or_default();
        assert!((j.0[4] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((j.0[2] + 20f64.to_radians()).abs() < 1e-15);
        for bad in [
            "1,2,3",
            "1,2,3,4,5,6,7",
            "a,0,0,0,0,0",
            "NaN,0,0,0,0,0",
            "1e9,0,0,0,0,0",
        ] {
            assert!(parse_joints_deg(bad).is_err(), "{bad}");
        }
    }
}
