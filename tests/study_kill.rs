//! Nothing confirmed is lost: `facevo serve` killed with SIGKILL in the middle of a stream of
//! submits and in the middle of an advance restarts with every acknowledged rating and with
//! either the old or the new generation, never half of one.

mod common;
use common::study::{admin_token, new_study, Server};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

#[test]
fn kill_9_during_submits_and_during_an_advance_loses_nothing_confirmed() {
    let names: Vec<String> = (0..12).map(|i| format!("p{i:02}")).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let Some((dir, tokens)) = new_study("kill", 10, 64, &refs) else {
        return;
    };
    let admin = admin_token(&dir);
    let mut server = Server::start(&dir);
    server.wait_for(&format!("/api/p/{}", tokens[0]), 60, |v| {
        v["state"] == "rate"
    });

    // Every participant submits again and again with a new choice each time; the last
    // acknowledged choice of each is what must survive.
    let confirmed: Mutex<BTreeMap<String, Vec<usize>>> = Mutex::new(BTreeMap::new());
    let stop = AtomicBool::new(false);
    let addr = server.addr.clone();
    std::thread::scope(|s| {
        for (name, token) in names.iter().zip(&tokens) {
            let (confirmed, stop, addr) = (&confirmed, &stop, &addr);
            s.spawn(move || {
                for round in 0.. {
                    if stop.load(Ordering::SeqCst) {
                        return;
                    }
                    let cards = vec![1 + round % 10];
                    let body = json!({"generation": 1, "collect": cards}).to_string();
                    let path = format!("/api/p/{token}/submit");
                    // After the kill, connections fail: that request was never confirmed.
                    let r = std::panic::catch_unwind(|| {
                        common::study::request(
                            addr,
                            "POST",
                            &path,
                            Some(body.as_bytes()),
                            "application/json",
                        )
                    });
                    match r {
                        Ok(r) if r.status == 200 => {
                            confirmed.lock().unwrap().insert(name.clone(), cards);
                        }
                        _ => return,
                    }
                }
            });
        }
        // Kill once a good number of submits are confirmed, while the others are in flight.
        while confirmed.lock().unwrap().len() < names.len() {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        std::thread::sleep(std::time::Duration::from_millis(300));
        server.kill();
        stop.store(true, Ordering::SeqCst);
    });
    let confirmed = confirmed.into_inner().unwrap();

    let server = Server::start(&dir);
    for (name, token) in names.iter().zip(&tokens) {
        let s = server.wait_for(&format!("/api/p/{token}"), 60, |v| v["state"] != "wait");
        let Some(cards) = confirmed.get(name) else {
            continue;
        };
        // The stored choice is the last confirmed one or a later one whose answer the kill
        // cut off (each participant had at most one request in flight).
        let stored: Vec<usize> = serde_json::from_value(s["collect"].clone()).unwrap();
        let next = vec![1 + (cards[0] % 10)];
        assert!(
            stored == *cards || stored == next,
            "{name}: confirmed {cards:?}, stored {stored:?}"
        );
    }
    // Every arm holds each submitter's rating (the arm files agree with the submit files).
    let csv = server.get(&format!("/api/admin/{admin}/export.csv")).text();
    for name in confirmed.keys() {
        assert_eq!(
            csv.lines()
                .filter(|l| l.starts_with(&format!("{name},")))
                .count(),
            3,
            "{csv}"
        );
    }

    // An advance killed while it renders: the restarted server finishes it.
    let r = server.post(&format!("/api/admin/{admin}/advance"), "");
    assert_eq!(r.status, 202, "{}", r.text());
    let mut server = server;
    server.wait_for(&format!("/api/admin/{admin}"), 60, |v| {
        v["advancing"] == true
    });
    server.kill();
    let state: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("state.json")).unwrap()).unwrap();
    assert_eq!(
        state["generation"], 1,
        "the kill came after the advance committed: make the render slower"
    );
    let server = Server::start(&dir);
    // Submits stay closed while the advance finishes; then generation 2 opens whole.
    let r = server.post(
        &format!("/api/p/{}/submit", tokens[0]),
        &json!({"generation": 1, "collect": [1]}).to_string(),
    );
    assert_eq!(r.status, 409, "{}", r.text());
    let status = server.wait_for(&format!("/api/admin/{admin}"), 180, |v| {
        v["generation"] == 2 && v["work"]["running"].is_null()
    });
    assert!(status["work"]["error"].is_null(), "{status}");
    for arm in ["uniform", "exclusion", "shared"] {
        let render = dir.join(format!("arms/{arm}/generations/gen-002/render"));
        let gifs = facevo::fsutil::files_with_extension(&render, "gif")
            .unwrap()
            .len();
        assert_eq!(gifs, 11, "{arm}: 10 animations and the sheet");
        assert!(!dir.join(format!("arms/{arm}/generations/gen-003")).exists());
    }
    // Generation 1's ratings are unchanged by the advance and the kills.
    assert_eq!(
        server.get(&format!("/api/admin/{admin}/export.csv")).text(),
        csv
    );
    let _ = std::fs::remove_dir_all(&dir);
}
