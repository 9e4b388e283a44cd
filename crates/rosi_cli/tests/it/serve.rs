//! `rosi3d serve`: the real binary serving a real demo folder on a free loopback port.

use std::io::{BufRead as _, BufReader, Read as _, Write as _};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};

use crate::util::TestDir;

/// Kills the server when the test ends, passed or not.
struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `GET path` with the given Host header; (status line, body).
fn get(port: u16, path: &str, host: &str) -> (String, String) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut text = String::new();
    s.read_to_string(&mut text).unwrap();
    let status = text.lines().next().unwrap_or_default().to_owned();
    let body = text
        .split_once("\r\n\r\n")
        .map(|(_, b)| b.to_owned())
        .unwrap_or_default();
    (status, body)
}

#[test]
fn serve_prints_the_url_and_answers_only_its_own_host() {
    let t = TestDir::new();
    t.run(&["demo", "--out", "d", "--reproducible"])
        .expect_code(0);
    let mut child = Command::new(env!("CARGO_BIN_EXE_rosi3d"))
        .args(["serve", "d", "--port", "0"])
        .current_dir(t.join(""))
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let server = Server(child);
    let mut url = String::new();
    let mut lines = BufReader::new(stdout).lines();
    for line in lines.by_ref() {
        let line = line.unwrap();
        if let Some(u) = line.strip_prefix("open ") {
            url = u.to_owned();
            break;
        }
    }
    // Keep reading (and so the pipe open) while the server runs.
    std::thread::spawn(move || lines.for_each(drop));
    assert!(url.starts_with("http://127.0.0.1:"), "{url}");
    let port: u16 = url
        .trim_start_matches("http://127.0.0.1:")
        .trim_end_matches('/')
        .parse()
        .unwrap();
    let (status, body) = get(port, "/api/report", &format!("127.0.0.1:{port}"));
    assert!(status.contains("200"), "{status}");
    assert!(body.contains("IRB4400_60"), "{body}");
    let (status, body) = get(port, "/api/report", &format!("localhost:{port}"));
    assert!(status.contains("200"), "{status}");
    assert!(!body.is_empty());
    let (status, body) = get(port, "/api/report", "rebind.evil.example");
    assert!(status.contains("403"), "{status}");
    assert!(body.contains("DNS-rebinding"), "{body}");
    let (status, _) = get(
        port,
        "/api/file/..%2freport.json",
        &format!("127.0.0.1:{port}"),
    );
    assert!(status.contains("400"), "{status}");
    drop(server);
}

#[test]
fn serve_refuses_a_folder_that_is_not_an_output_folder() {
    let t = TestDir::new();
    std::fs::create_dir(t.join("empty")).unwrap();
    let r = t.run(&["serve", "empty", "--port", "0"]).expect_code(2);
    assert!(r.stderr.contains("no report.json"), "{}", r.stderr);
    let r = t.run(&["serve", "nowhere", "--port", "0"]).expect_code(2);
    assert!(r.stderr.contains("not found"), "{}", r.stderr);
}
