//! The study server over loopback: a whole round through the HTTP API, every kind of bad
//! request answered with a clear 4xx, tokens that reach only their own pages, two
//! participants submitting at once, and the CLI's status and export agreeing with the pages.

mod common;
use common::cli::{facevo, ok};
use common::study::{admin_token, new_study, request, Server};
use serde_json::{json, Value};

fn error_of(r: &common::study::Reply) -> String {
    r.json()["error"].as_str().unwrap_or_default().to_string()
}

#[test]
fn a_round_through_the_api_with_bad_requests_refused() {
    let Some((dir, tokens)) = new_study("api", 3, 32, &["ann", "bob"]) else {
        return;
    };
    let (ann, bob) = (&tokens[0], &tokens[1]);
    let admin = admin_token(&dir);
    let server = Server::start(&dir);
    let state = server.wait_for(&format!("/api/p/{ann}"), 30, |v| v["state"] == "rate");
    assert_eq!(state["generation"], 1);
    // Generation 1 is shared by the three arms: one card per animation.
    let cards = state["cards"].as_array().unwrap();
    assert_eq!(cards.len(), 3);
    let gif = server.get(cards[0]["src"].as_str().unwrap());
    assert_eq!(gif.status, 200);
    assert!(gif.body.starts_with(b"GIF89a"));
    assert_eq!(gif.header("content-type").as_deref(), Some("image/gif"));
    // An animation's URL names its generation, so it may be cached; state never is.
    assert_eq!(
        gif.header("cache-control").as_deref(),
        Some("private, max-age=3600")
    );
    assert_eq!(
        server
            .get(&format!("/api/p/{ann}"))
            .header("cache-control")
            .as_deref(),
        Some("no-store")
    );

    // Pages and the headers that keep the tokens in.
    let lost = server.get("/p/0123456789abcdef");
    assert_eq!(lost.status, 404);
    assert!(lost
        .header("content-type")
        .is_some_and(|t| t.starts_with("text/html")));
    let page = server.get(&format!("/p/{ann}"));
    assert_eq!(page.status, 200);
    assert!(page.text().contains("participant.js"));
    assert!(
        !page.text().contains(ann.as_str()),
        "the page itself holds no token"
    );
    assert_eq!(
        page.header("referrer-policy").as_deref(),
        Some("no-referrer")
    );
    assert!(page
        .header("content-security-policy")
        .unwrap()
        .contains("default-src 'self'"));
    assert_eq!(server.get(&format!("/admin/{admin}")).status, 200);
    assert_eq!(server.get("/static/participant.js").status, 200);

    // Submits: ann collects 1 and saves 2; bob liked none; ann changes her mind.
    let submit =
        |t: &str, body: Value| server.post(&format!("/api/p/{t}/submit"), &body.to_string());
    let r = submit(
        ann,
        json!({"generation": 1, "collect": [1, 2], "save": [2]}),
    );
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.json()["saved"], true);
    let r = submit(bob, json!({"generation": 1, "collect": []}));
    assert_eq!(r.status, 200, "{}", r.text());
    let r = submit(ann, json!({"generation": 1, "collect": [3], "save": [3]}));
    assert_eq!(r.status, 200, "{}", r.text());
    let mine = server.get(&format!("/api/p/{ann}")).json();
    assert_eq!(
        (
            mine["state"].clone(),
            mine["collect"].clone(),
            mine["save"].clone()
        ),
        (json!("submitted"), json!([3]), json!([3]))
    );
    // Bob sees his own (empty) choice, never ann's.
    let his = server.get(&format!("/api/p/{bob}")).json();
    assert_eq!(
        (his["collect"].clone(), his["save"].clone()),
        (json!([]), json!([]))
    );

    // Bad requests: each a 4xx with a message, nothing stored.
    let cases: Vec<(u16, common::study::Reply, &str)> = vec![
        (
            400,
            submit(ann, json!({"generation": 1, "collect": [4]})),
            "card 4",
        ),
        (
            400,
            submit(ann, json!({"generation": 1, "collect": [0]})),
            "card 0",
        ),
        (
            409,
            submit(ann, json!({"generation": 2, "collect": [1]})),
            "current generation is 1",
        ),
        (422, submit(ann, json!({"generation": 1})), "collect"),
        (
            422,
            submit(ann, json!({"generation": 1, "collect": [1], "extra": 1})),
            "extra",
        ),
        (
            422,
            submit(ann, json!({"generation": -1, "collect": [1]})),
            "generation",
        ),
        (
            400,
            server.post(&format!("/api/p/{ann}/submit"), "{\"generation\": 1, "),
            "JSON",
        ),
        // A body is a JSON object: the same fields as an array are the wrong shape.
        (
            422,
            server.post(&format!("/api/p/{ann}/submit"), "[1, [1]]"),
            "expected a JSON object",
        ),
        (
            415,
            request(
                &server.addr,
                "POST",
                &format!("/api/p/{ann}/submit"),
                Some(b"{}"),
                "text/plain",
            ),
            "Content-Type",
        ),
        (
            413,
            server.post(
                &format!("/api/p/{ann}/submit"),
                &format!(
                    "{{\"generation\":1,\"collect\":[{}1]}}",
                    "1,".repeat(20_000)
                ),
            ),
            "",
        ),
        (
            404,
            submit(
                "0123456789abcdef0123456789abcdef",
                json!({"generation": 1, "collect": [1]}),
            ),
            "not found",
        ),
        (404, server.get(&format!("/api/admin/{ann}")), "not found"),
        (
            404,
            server.get(&format!("/admin/{ann}")),
            "This link does not work",
        ),
        // A page link a person opened: a page they can read, not JSON.
        (
            404,
            server.get("/p/0123456789abcdef"),
            "This link does not work",
        ),
        (200, server.get(&format!("/p/{ann}/")), "Rate the faces"),
        (204, server.get("/favicon.ico"), ""),
        (404, server.get(&format!("/api/p/{admin}")), "not found"),
        (
            404,
            server.post(&format!("/api/admin/{ann}/advance"), "{}"),
            "not found",
        ),
        (405, server.get(&format!("/api/p/{ann}/submit")), ""),
        (
            404,
            server.get(&format!("/api/p/{ann}/gif/1/99")),
            "card 99",
        ),
        (
            404,
            server.get(&format!("/api/p/{ann}/gif/2/1")),
            "not found",
        ),
        (400, server.get(&format!("/api/p/{ann}/gif/1/..")), ""),
        (404, server.get("/static/../Cargo.toml"), ""),
        (404, server.get("/static/..%2fCargo.toml"), ""),
        (
            404,
            server.get(&format!(
                "/api/admin/{admin}/gif/..%2f..%2fsecrets.json/1/x"
            )),
            "not found",
        ),
        (
            404,
            server.get(&format!(
                "/api/admin/{admin}/gif/uniform/1/..%2f..%2f..%2fsecrets"
            )),
            "not found",
        ),
        (
            404,
            server.get(&format!("/api/admin/{admin}/chart/nope")),
            "f_mean",
        ),
        (
            422,
            server.post(
                &format!("/api/admin/{admin}/auto-advance"),
                "{\"on\": \"yes\"}",
            ),
            "on",
        ),
        (
            422,
            server.post(&format!("/api/admin/{admin}/auto-advance"), "[true]"),
            "expected a JSON object",
        ),
    ];
    for (i, (want, r, says)) in cases.iter().enumerate() {
        assert_eq!(r.status, *want, "case {i}: {}", r.text());
        assert!(
            r.text().contains(says),
            "case {i}: {:?} lacks {says:?}",
            r.text()
        );
    }
    // Every error answer is JSON with a message, axum's own (bad path, wrong method) too, but
    // for a page link's 404, which is the page a person reads.
    for (i, (want, r, _)) in cases.iter().enumerate() {
        let page = r
            .header("content-type")
            .is_some_and(|t| t.starts_with("text/html"));
        match *want {
            ..400 => {}
            _ if page => assert!(r.text().contains("This link does not work"), "case {i}"),
            _ => assert!(!error_of(r).is_empty(), "case {i}: {}", r.text()),
        }
    }
    // Nothing of that changed ann's stored choice.
    let mine = server.get(&format!("/api/p/{ann}")).json();
    assert_eq!(mine["collect"], json!([3]));

    // The researcher sees both submits and advances; both participants get generation 2.
    let status = server.get(&format!("/api/admin/{admin}")).json();
    assert_eq!(status["submitted"], 2);
    let r = server.post(&format!("/api/admin/{admin}/advance"), "");
    assert_eq!(r.status, 202, "{}", r.text());
    let status = server.wait_for(&format!("/api/admin/{admin}"), 120, |v| {
        v["generation"] == 2 && v["work"]["running"].is_null()
    });
    assert!(status["work"]["error"].is_null(), "{status}");
    for t in [ann, bob] {
        let s = server.wait_for(&format!("/api/p/{t}"), 30, |v| v["state"] == "rate");
        assert_eq!(s["generation"], 2);
        assert!(s["cards"].as_array().unwrap().len() >= 3);
    }
    // A late submit of generation 1 is refused; advancing without submits too.
    let r = submit(bob, json!({"generation": 1, "collect": [1]}));
    assert_eq!(r.status, 409);
    let r = server.post(&format!("/api/admin/{admin}/advance"), "");
    assert_eq!(r.status, 409, "{}", r.text());
    assert!(error_of(&r).contains("no submits"));

    // The export holds exactly the final choices of generation 1: ann saved one card in each
    // arm (the cards are shared), bob liked none in each arm.
    let csv = server.get(&format!("/api/admin/{admin}/export.csv")).text();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 6, "{csv}");
    assert_eq!(
        rows.iter()
            .filter(|r| r.starts_with("ann,") && r.contains(",save,"))
            .count(),
        3
    );
    assert_eq!(
        rows.iter()
            .filter(|r| r.starts_with("bob,") && r.contains(",,none,"))
            .count(),
        3
    );
    let json = server
        .get(&format!("/api/admin/{admin}/export.json"))
        .json();
    assert_eq!(json["ratings"].as_array().unwrap().len(), 6);
    // The charts draw the rated generation of every arm.
    let svg = server.get(&format!("/api/admin/{admin}/chart/f_max"));
    assert_eq!(svg.header("content-type").as_deref(), Some("image/svg+xml"));
    assert_eq!(svg.text().matches("<polyline").count(), 3);

    // The command line reads the same study.
    let served = server.addr.clone();
    drop(server);
    let d = dir.to_str().unwrap();
    // Links printed after `serve` name its address and port (server.json); --base-url wins.
    let out = ok(facevo(&["study", "invite", d, "cat"]));
    let line = String::from_utf8(out.stdout).unwrap();
    assert!(
        line.starts_with(&format!("cat\thttp://{served}/p/")),
        "{line}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("last listened"));
    let out = ok(facevo(&[
        "study",
        "invite",
        d,
        "dan",
        "--base-url",
        "https://lab.example/s/",
    ]));
    let line = String::from_utf8(out.stdout).unwrap();
    assert!(line.starts_with("dan\thttps://lab.example/s/p/"), "{line}");
    let record = dir.join("server.json");
    let text = std::fs::read_to_string(&record).unwrap();
    std::fs::write(&record, text.replace(&served, "0.0.0.0:9999")).unwrap();
    let out = ok(facevo(&["study", "invite", d, "eve"]));
    let line = String::from_utf8(out.stdout).unwrap();
    assert!(line.starts_with("eve\thttp://127.0.0.1:9999/p/"), "{line}");
    let warning = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        warning.contains("every address") && warning.contains("--base-url"),
        "{warning}"
    );
    // A bad name on the command line is a bad option value (exit 2), and invites nobody.
    let out = facevo(&["study", "invite", d, "fay", "../x"]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(e.contains("participant name \"../x\""), "{e}");
    let secrets = std::fs::read_to_string(dir.join("secrets.json")).unwrap();
    assert!(
        secrets.contains("\"eve\"") && !secrets.contains("fay"),
        "{secrets}"
    );
    let out = ok(facevo(&["study", "status", d, "--json"]));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["generation"], 2);
    assert_eq!(v["metrics"].as_array().unwrap().len(), 6);
    let out = ok(facevo(&["study", "export", d]));
    assert_eq!(String::from_utf8(out.stdout).unwrap(), csv);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn participants_submitting_at_the_same_instant_all_survive_and_auto_advance() {
    let names: Vec<String> = (0..8).map(|i| format!("p{i}")).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let Some((dir, tokens)) = new_study("concurrent", 3, 16, &refs) else {
        return;
    };
    let server = Server::start(&dir);
    server.wait_for(&format!("/api/p/{}", tokens[0]), 30, |v| {
        v["state"] == "rate"
    });
    // A second server on the same study is refused, naming the study.
    let second = facevo(&["serve", dir.to_str().unwrap(), "--bind", "127.0.0.1:0"]);
    assert!(!second.status.success());
    assert!(String::from_utf8_lossy(&second.stderr).contains("another facevo serve"));
    // The researcher lets the study advance by itself once everyone has submitted.
    let admin = admin_token(&dir);
    let r = server.post(
        &format!("/api/admin/{admin}/auto-advance"),
        &json!({"on": true}).to_string(),
    );
    assert_eq!(r.status, 200, "{}", r.text());
    let barrier = std::sync::Barrier::new(tokens.len());
    std::thread::scope(|s| {
        for (i, t) in tokens.iter().enumerate() {
            let (server, barrier) = (&server, &barrier);
            s.spawn(move || {
                barrier.wait();
                let body = json!({"generation": 1, "collect": [1 + i % 3]}).to_string();
                let r = server.post(&format!("/api/p/{t}/submit"), &body);
                assert_eq!(r.status, 200, "{}", r.text());
            });
        }
    });
    // All eight submits are stored, and the last one started generation 2.
    let status = server.wait_for(&format!("/api/admin/{admin}"), 120, |v| {
        v["generation"] == 2 && v["work"]["running"].is_null()
    });
    assert!(status["work"]["error"].is_null(), "{status}");
    assert_eq!(status["auto_advance"], true);
    let csv = server.get(&format!("/api/admin/{admin}/export.csv")).text();
    assert_eq!(csv.lines().count(), 1 + 8 * 3, "{csv}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_submit_is_taken_while_the_current_generation_is_not_rendered() {
    let Some((dir, tokens)) = new_study("unrendered", 3, 16, &["ann"]) else {
        return;
    };
    // One arm's contact sheet gone, and its path taken by a folder: serve's render of the
    // current generation fails, so participants wait and never see these cards.
    let sheet = dir.join("arms/shared/generations/gen-001/render/sheet.gif");
    std::fs::remove_file(&sheet).unwrap();
    std::fs::create_dir_all(sheet.join("in-the-way")).unwrap();
    let server = Server::start(&dir);
    let admin = admin_token(&dir);
    let status = server.wait_for(&format!("/api/admin/{admin}"), 60, |v| {
        v["work"]["running"].is_null() && !v["work"]["error"].is_null()
    });
    assert!(
        status["work"]["error"]
            .as_str()
            .unwrap()
            .contains("sheet.gif"),
        "{status}"
    );
    let state = server.get(&format!("/api/p/{}", tokens[0])).json();
    assert_eq!(state["state"], "wait", "{state}");
    let body = json!({"generation": 1, "collect": [1]}).to_string();
    let r = server.post(&format!("/api/p/{}/submit", tokens[0]), &body);
    assert_eq!(r.status, 409, "{}", r.text());
    let error = error_of(&r);
    assert!(
        error.contains("generation 1 is not rendered yet"),
        "{error}"
    );
    assert!(!dir.join("submissions/gen-001/ann.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
