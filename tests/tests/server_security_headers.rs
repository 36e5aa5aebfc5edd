//! Security headers on every kind of answer (issue 19): `X-Content-Type-Options: nosniff` and
//! `Referrer-Policy: no-referrer` everywhere; the dashboard's files under a strict
//! Content-Security-Policy (scripts and styles from the server only, no inline script or style,
//! no framing); every other answer under `default-src 'none'; frame-ancestors 'none'` and
//! `Cache-Control: no-store`. The dashboard tests in headless Chromium (`scripts/test-browser.sh`)
//! run the dashboard under that policy.

use rotometer_e2e::*;

/// One answer's status and headers.
struct Answer {
    status: u16,
    headers: reqwest::header::HeaderMap,
}

impl Answer {
    fn header(&self, name: &str) -> &str {
        self.headers
            .get(name)
            .unwrap_or_else(|| panic!("no {name} header (status {}): {:?}", self.status, self.headers))
            .to_str()
            .unwrap()
    }
}

async fn answer(c: &Client, method: reqwest::Method, path: &str, token: bool) -> Answer {
    let mut req = c.http.request(method, c.url(path));
    if token {
        req = req.bearer_auth(&c.token);
    }
    let resp = req.send().await.expect("request failed");
    Answer {
        status: resp.status().as_u16(),
        headers: resp.headers().clone(),
    }
}

/// What every answer carries.
fn assert_everywhere(a: &Answer, what: &str) {
    assert_eq!(a.header("x-content-type-options"), "nosniff", "{what}");
    assert_eq!(a.header("referrer-policy"), "no-referrer", "{what}");
    assert_eq!(a.header("x-frame-options"), "DENY", "{what}");
    let csp = a.header("content-security-policy");
    assert!(csp.contains("frame-ancestors 'none'"), "{what}: {csp}");
    assert!(
        !csp.contains("unsafe-inline") && !csp.contains("unsafe-eval"),
        "{what}: {csp}"
    );
}

/// What an API answer carries on top.
fn assert_api(a: &Answer, what: &str) {
    assert_everywhere(a, what);
    assert_eq!(
        a.header("content-security-policy"),
        "default-src 'none'; frame-ancestors 'none'",
        "{what}"
    );
    assert_eq!(a.header("cache-control"), "no-store", "{what}");
}

/// The directives of a policy, by name.
fn directives(csp: &str) -> std::collections::BTreeMap<String, String> {
    csp.split(';')
        .filter_map(|d| {
            let d = d.trim();
            let (name, value) = d.split_once(' ').unwrap_or((d, ""));
            (!name.is_empty()).then(|| (name.to_string(), value.trim().to_string()))
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_answer_has_the_security_headers() {
    let dir = tempfile::tempdir().unwrap();
    let token = create_admin_token(dir.path());
    let web = workspace_root().join("web-static");
    let server = Server::start(dir.path(), &[("ROTOMETER_WEB_DIR", web.to_str().unwrap())]);
    let c = server.client(&token);
    let fx = Fixture::create(&c, "headers").await;
    use reqwest::Method;

    // API answers: JSON, CSV, the document, the health check, and errors of every origin (a
    // handler's 401 and 404, the router's 404 for an unknown API path and 405).
    let me = answer(&c, Method::GET, "/api/v1/me", true).await;
    assert_eq!(me.status, 200);
    assert_api(&me, "GET /api/v1/me");
    let csv = format!("/api/v1/studies/{}/export/summary.csv", fx.study);
    let export = answer(&c, Method::GET, &csv, true).await;
    assert_eq!(export.status, 200);
    assert_api(&export, "CSV export");
    for (method, path, token, status) in [
        (Method::GET, "/healthz", false, 200),
        (Method::GET, "/api/openapi.json", false, 200),
        (Method::GET, "/api/v1/me", false, 401),
        (Method::GET, "/api/v1/studies/nope", true, 404),
        (Method::GET, "/api/v1/no-such-route", true, 404),
        (Method::DELETE, "/api/v1/me", true, 405),
    ] {
        let a = answer(&c, method.clone(), path, token).await;
        assert_eq!(a.status, status, "{method} {path}");
        assert_api(&a, &format!("{method} {path}"));
    }

    // The dashboard page and a static asset: the dashboard's policy, revalidated not stored.
    for (path, kind) in [
        ("/", "text/html"),
        ("/js/main.js", "javascript"),
        ("/app.css", "text/css"),
    ] {
        let a = answer(&c, Method::GET, path, false).await;
        assert_eq!(a.status, 200, "GET {path}");
        assert!(
            a.header("content-type").contains(kind),
            "GET {path}: {}",
            a.header("content-type")
        );
        assert_everywhere(&a, &format!("GET {path}"));
        let csp = directives(a.header("content-security-policy"));
        for (name, value) in [
            ("default-src", "'none'"),
            ("script-src", "'self'"),
            ("style-src", "'self'"),
            ("connect-src", "'self'"),
            ("base-uri", "'none'"),
            ("frame-ancestors", "'none'"),
        ] {
            assert_eq!(
                csp.get(name).map(String::as_str),
                Some(value),
                "GET {path}: {name} in {csp:?}"
            );
        }
        assert_eq!(a.header("cache-control"), "no-cache", "GET {path}");
    }
    // A file the dashboard does not have is a problem document, still under a policy.
    let missing = answer(&c, Method::GET, "/no-such-file.js", false).await;
    assert_eq!(missing.status, 404);
    assert_everywhere(&missing, "a missing dashboard file");
}

/// The dashboard's HTML has nothing a policy without `'unsafe-inline'` blocks: no inline
/// script, no event-handler attribute, no style element or attribute, no `javascript:` URL.
#[test]
fn the_dashboard_html_has_no_inline_script_or_style() {
    let web = workspace_root().join("web-static");
    let mut checked = 0;
    for entry in std::fs::read_dir(&web).unwrap().flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "html") {
            continue;
        }
        checked += 1;
        let html = std::fs::read_to_string(&path).unwrap().to_lowercase();
        let name = path.display();
        for (at, _) in html.match_indices("<script") {
            let tag_end = at + html[at..].find('>').expect("a closed <script> tag");
            let tag = &html[at..=tag_end];
            let body_end = tag_end + html[tag_end..].find("</script>").expect("a </script>");
            assert!(tag.contains(" src="), "{name}: inline <script> {tag}");
            assert!(
                html[tag_end + 1..body_end].trim().is_empty(),
                "{name}: a script body in {tag}"
            );
        }
        assert!(!html.contains("<style"), "{name}: a <style> element");
        assert!(!html.contains(" style="), "{name}: a style attribute");
        assert!(!html.contains("javascript:"), "{name}: a javascript: URL");
        let handler = html.split(|c: char| c.is_whitespace()).find(|w| {
            w.starts_with("on")
                && w.split_once('=')
                    .is_some_and(|(n, _)| n[2..].chars().all(|c| c.is_ascii_alphabetic()) && n.len() > 2)
        });
        assert!(handler.is_none(), "{name}: an event-handler attribute {handler:?}");
    }
    assert!(checked > 0, "no HTML in {}", web.display());
}
