//! Study server tests' harness: a tiny study, `facevo serve` as a child process on a free
//! loopback port, and a minimal HTTP/1.1 client (one request per connection).

use super::cli::{facevo, gpu_available, ok};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Creates a study of three arms with `n` individuals rendered tiny, and invites `names`.
/// Returns the directory and each participant's token, or `None` (skipped) without a GPU.
pub fn new_study(
    name: &str,
    n: usize,
    size: u32,
    names: &[&str],
) -> Option<(PathBuf, Vec<String>)> {
    let dir = std::env::temp_dir().join(format!("facevo-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let (n, size) = (n.to_string(), size.to_string());
    let out = facevo(&[
        "study",
        "new",
        d,
        "--seed",
        "11",
        "-N",
        &n,
        "--size",
        &size,
        "--frame-cap",
        "2",
        "-q",
        "-j",
        "2",
    ]);
    if !gpu_available(&out) {
        return None;
    }
    ok(out);
    let mut args = vec!["study", "invite", d, "--json"];
    args.extend(names);
    let out = ok(facevo(&args));
    let tokens = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            let link = v["link"].as_str().unwrap();
            link.rsplit('/').next().unwrap().to_string()
        })
        .collect();
    Some((dir, tokens))
}

/// The study's admin token.
pub fn admin_token(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("secrets.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["admin_token"].as_str().unwrap().to_string()
}

/// A running `facevo serve`; killed (SIGKILL) when dropped.
pub struct Server {
    pub child: Child,
    pub addr: String,
}

impl Server {
    pub fn start(dir: &Path) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_facevo"))
            .args([
                "serve",
                dir.to_str().unwrap(),
                "--bind",
                "127.0.0.1:0",
                "--json",
                "-j",
                "2",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("start facevo serve");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let v: serde_json::Value =
            serde_json::from_str(&line).unwrap_or_else(|e| panic!("serve printed {line:?}: {e}"));
        Server {
            child,
            addr: v["address"].as_str().unwrap().to_string(),
        }
    }

    /// kill -9, then reaps the process.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    pub fn get(&self, path: &str) -> Reply {
        request(&self.addr, "GET", path, None, "application/json")
    }

    pub fn post(&self, path: &str, body: &str) -> Reply {
        request(
            &self.addr,
            "POST",
            path,
            Some(body.as_bytes()),
            "application/json",
        )
    }

    /// Polls `GET path` until `done` holds for its JSON (or panics after `secs`).
    pub fn wait_for(
        &self,
        path: &str,
        secs: u64,
        done: impl Fn(&serde_json::Value) -> bool,
    ) -> serde_json::Value {
        let start = Instant::now();
        loop {
            let r = self.get(path);
            if r.status == 200 && done(&r.json()) {
                return r.json();
            }
            assert!(
                start.elapsed() < Duration::from_secs(secs),
                "{path}: still not ready after {secs} s: {}",
                r.text()
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.kill();
    }
}

/// An HTTP answer.
#[derive(Debug)]
pub struct Reply {
    pub status: u16,
    pub headers: String,
    pub body: Vec<u8>,
}

impl Reply {
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }

    pub fn json(&self) -> serde_json::Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.text()))
    }

    /// The value of header `name` (case-insensitive), if present.
    pub fn header(&self, name: &str) -> Option<String> {
        self.headers.lines().find_map(|l| {
            let (k, v) = l.split_once(':')?;
            k.eq_ignore_ascii_case(name).then(|| v.trim().to_string())
        })
    }
}

/// One request on a new connection (`Connection: close`); the raw `path` is sent as is.
pub fn request(addr: &str, method: &str, path: &str, body: Option<&[u8]>, kind: &str) -> Reply {
    let mut s = TcpStream::connect(addr).unwrap_or_else(|e| panic!("connect {addr}: {e}"));
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    let body = body.unwrap_or_default();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nContent-Type: {kind}\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    // A server may answer (413) before reading a large body; a failed write is then fine.
    let _ = s.write_all(body);
    let mut raw = Vec::new();
    let _ = s.read_to_end(&mut raw);
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| {
            panic!(
                "{method} {path}: no HTTP answer: {:?}",
                String::from_utf8_lossy(&raw)
            )
        });
    let headers = String::from_utf8_lossy(&raw[..split]).into_owned();
    let status = headers.split(' ').nth(1).unwrap().parse().unwrap();
    let mut body = raw[split + 4..].to_vec();
    if headers
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        body = dechunk(&body);
    }
    Reply {
        status,
        headers,
        body,
    }
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let Some(eol) = b.windows(2).position(|w| w == b"\r\n") else {
            return out;
        };
        let size =
            usize::from_str_radix(std::str::from_utf8(&b[..eol]).unwrap().trim(), 16).unwrap();
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&b[eol + 2..eol + 2 + size]);
        b = &b[eol + 2 + size + 2..];
    }
}
