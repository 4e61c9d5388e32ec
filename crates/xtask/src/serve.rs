//! Serving `out/www` on 127.0.0.1 (`cargo xtask run`).

use crate::web::{build_page, build_train_worker, www_out};
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;

pub(crate) fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "wasm" => "application/wasm",
        "json" => "application/json",
        "csv" | "md" | "txt" => "text/plain; charset=utf-8",
        "svg" => "image/svg+xml",
        "png" => "image/png",
        _ => "application/octet-stream",
    }
}

/// Answers one HTTP request with a file under `dir` (GET and HEAD only).
pub(crate) fn answer(mut s: TcpStream, dir: &Path) {
    let mut line = String::new();
    let mut reader = BufReader::new(match s.try_clone() {
        Ok(c) => c,
        Err(_) => return,
    });
    if reader.read_line(&mut line).is_err() {
        return;
    }
    loop {
        let mut h = String::new();
        match reader.read_line(&mut h) {
            Ok(0) | Err(_) => break,
            Ok(_) if h.trim().is_empty() => break,
            Ok(_) => {}
        }
    }
    let mut parts = line.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
    let path = target.split(['?', '#']).next().unwrap_or("/");
    let rel = path.trim_start_matches('/');
    let rel = if rel.is_empty() || rel.ends_with('/') {
        format!("{rel}index.html")
    } else {
        rel.to_string()
    };
    let file = dir.join(&rel);
    let ok = !rel.split('/').any(|c| c == "..") && file.is_file();
    let (status, body, ctype) = if method != "GET" && method != "HEAD" {
        (
            "405 Method Not Allowed",
            b"method not allowed\n".to_vec(),
            "text/plain",
        )
    } else if ok {
        match std::fs::read(&file) {
            Ok(b) => ("200 OK", b, content_type(&file)),
            Err(_) => (
                "500 Internal Server Error",
                b"read error\n".to_vec(),
                "text/plain",
            ),
        }
    } else {
        ("404 Not Found", b"not found\n".to_vec(), "text/plain")
    };
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n",
        body.len()
    );
    let _ = s.write_all(head.as_bytes());
    if method != "HEAD" {
        let _ = s.write_all(&body);
    }
}

/// Serves `dir` on 127.0.0.1 from `port` (or the next free of ten), forever.
pub(crate) fn serve_dir(dir: &Path, port: u16) -> Result<(), String> {
    let listener = (port..port.saturating_add(10))
        .find_map(|p| TcpListener::bind(("127.0.0.1", p)).ok())
        .ok_or_else(|| format!("no free port in {port}..{}", port.saturating_add(10)))?;
    let addr = listener.local_addr().map_err(|e| e.to_string())?;
    println!(
        "RDW Playground: http://{addr}/  (serving {}; Ctrl-C stops)",
        dir.display()
    );
    let _ = std::io::stdout().flush();
    for s in listener.incoming().flatten() {
        let dir = dir.to_path_buf();
        std::thread::spawn(move || answer(s, &dir));
    }
    Ok(())
}

pub(crate) fn serve(extra: &[String]) -> Result<(), String> {
    let mut port = 8080u16;
    let (mut build, mut wasm_opt) = (true, false);
    let mut it = extra.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--port" => {
                port = it
                    .next()
                    .and_then(|p| p.parse().ok())
                    .ok_or("--port needs a number")?
            }
            "--no-build" => build = false,
            "--wasm-opt" => wasm_opt = true,
            other => {
                return Err(format!(
                    "unknown flag {other} (allowed: --port N, --no-build, --wasm-opt)"
                ));
            }
        }
    }
    let dir = if build {
        let dir = build_page(wasm_opt)?;
        // Served as soon as the page's own module is built: the training worker's module
        // (candle and the trainer on top of the page's tract) follows while the page is in
        // use, and "train for this room" waits for it, saying so.
        let out = dir.clone();
        std::thread::spawn(move || match build_train_worker(&out, wasm_opt) {
            Ok(_) => eprintln!(
                "xtask: the training worker's module is built: \"train for this room\" is ready"
            ),
            Err(e) => eprintln!(
                "xtask: the training worker's module did not build, \"train for this room\" stays off: {e}"
            ),
        });
        dir
    } else {
        www_out()
    };
    serve_dir(&dir, port)
}
