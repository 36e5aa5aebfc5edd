//! Participant codes and cohort names are one spelling per name: NFC-normalised; control,
//! format (zero-width, bidi), compatibility (full-width) and mixed-script characters refused
//! with 422 naming the field and position; look-alikes of an existing code refused with 409.

use rotometer_e2e::*;
use serde_json::json;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn codes_and_names_that_only_look_alike_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "names").await;
    let participants = format!("/api/v1/studies/{}/participants", fx.study);
    let cohorts = format!("/api/v1/studies/{}/cohorts", fx.study);
    c.create(&participants, json!({"code": "P1"})).await;

    for (code, position) in [
        ("P\u{0}1", 2),
        ("P\u{200B}1", 2),
        ("\u{202E}P1", 1),
        ("\u{FF30}\u{FF11}", 1),
        ("P\u{A0}2", 2),
        ("X\u{420}1", 2),
    ] {
        let r = c.post(&participants, json!({"code": code})).await;
        let detail = r.problem(422);
        assert_eq!(r.json["type"], "/problems/invalid-value", "{}", r.text);
        assert!(detail.contains(&format!("character {position}:")), "{code:?}: {detail}");
        assert_eq!(r.json["issues"][0]["field"], "code", "{}", r.text);
    }
    // A Cyrillic Р is one script, but looks like the existing P1.
    let r = c.post(&participants, json!({"code": "\u{420}1"})).await;
    assert!(r.problem(409).contains("'P1'"), "{}", r.text);
    // NFC: a decomposed é is stored composed, and the composed spelling is then the same code.
    let zoe = c.create(&participants, json!({"code": "Zoe\u{301}"})).await;
    assert_eq!(zoe["code"], "Zo\u{e9}");
    c.post(&participants, json!({"code": "Zo\u{e9}"})).await.problem(409);
    // Renaming checks the same way, and a participant may keep its own code.
    let id = zoe["id"].as_str().unwrap();
    c.patch(&format!("{participants}/{id}"), json!({"code": "P\u{200D}1"}))
        .await
        .problem(422);
    c.patch(&format!("{participants}/{id}"), json!({"code": "Pl"}))
        .await
        .problem(409);
    let r = c
        .patch(&format!("{participants}/{id}"), json!({"code": "Zo\u{e9}"}))
        .await;
    assert_eq!(r.status, 200, "{}", r.text);

    // Cohort names: spaces inside are fine, invisible or look-alike characters are not.
    c.create(&cohorts, json!({"name": "early PD"})).await;
    for name in ["early\u{200B} PD", "early  PD", " early", "\u{440}atients"] {
        c.post(&cohorts, json!({"name": name})).await.problem(422);
    }
    let r = c.post(&cohorts, json!({"name": "early Р\u{0044}"})).await;
    assert!(r.status == 422 || r.status == 409, "{}", r.text);
    let r = c.post(&cohorts, json!({"name": "еarly PD"})).await;
    assert!(r.problem(422).contains("character"), "{}", r.text);
    let listed = c.get(&format!("{cohorts}?limit=100")).await;
    assert_eq!(listed.json["items"].as_array().unwrap().len(), 3, "{}", listed.text);
}
