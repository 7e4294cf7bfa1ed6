//! The openai backend against a local HTTP server that speaks the chat-completions protocol.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::Duration;

use prompter::backend::openai::{OpenAi, OpenAiConfig};
use prompter::backend::{Backend, Message, Request, VlmError};

/// What the fake server does with the n-th request (0-based).
type Script = Box<dyn Fn(usize) -> Reply + Send + Sync>;

enum Reply {
    Json(u16, String),
    Hang(Duration),
}

/// Each request's body and its `Authorization` header.
type Seen = Arc<Mutex<Vec<(String, Option<String>)>>>;

struct Server {
    url: String,
    hits: Arc<AtomicUsize>,
    bodies: Seen,
}

fn completion(text: &str) -> String {
    serde_json::json!({
        "id": "x", "object": "chat.completion",
        "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}]
    })
    .to_string()
}

fn serve(script: Script) -> Server {
    let server = tiny_http::Server::http("127.0.0.1:0").expect("bind a loopback port");
    let port = server.server_addr().to_ip().map(|a| a.port()).unwrap_or(0);
    let hits = Arc::new(AtomicUsize::new(0));
    let bodies: Seen = Arc::new(Mutex::new(Vec::new()));
    let (h, b) = (hits.clone(), bodies.clone());
    thread::spawn(move || {
        for mut req in server.incoming_requests() {
            let n = h.fetch_add(1, Ordering::SeqCst);
            let mut body = String::new();
            let _ = req.as_reader().read_to_string(&mut body);
            let auth = req
                .headers()
                .iter()
                .find(|hd| hd.field.equiv("Authorization"))
                .map(|hd| hd.value.to_string());
            if let Ok(mut v) = b.lock() {
                v.push((body, auth));
            }
            match script(n) {
                Reply::Json(status, text) => {
                    let resp = tiny_http::Response::from_string(text)
                        .with_status_code(status)
                        .with_header(
                            tiny_http::Header::from_bytes(
                                &b"Content-Type"[..],
                                &b"application/json"[..],
                            )
                            .expect("static header"),
                        );
                    let _ = req.respond(resp);
                }
                Reply::Hang(d) => {
                    thread::sleep(d);
                    let _ = req.respond(tiny_http::Response::from_string(completion("late")));
                }
            }
        }
    });
    Server {
        url: format!("http://127.0.0.1:{port}/v1"),
        hits,
        bodies,
    }
}

fn client(url: &str, key_env: &str) -> OpenAi {
    OpenAi::new(config(url, key_env))
}

fn config(url: &str, key_env: &str) -> OpenAiConfig {
    OpenAiConfig {
        url: url.to_string(),
        model: "test-model".into(),
        key_env: key_env.into(),
        timeout: Duration::from_millis(800),
        max_retries: 2,
        backoff: Duration::from_millis(20),
    }
}

fn ask(c: &mut OpenAi, png: Option<Vec<u8>>) -> Result<String, VlmError> {
    let messages = [Message::user(
        "Plan a short sequence".into(),
        png.map(Arc::new),
    )];
    c.complete(&Request {
        messages: &messages,
        temperature: 0.2,
        max_tokens: 100,
    })
}

#[test]
fn normal_answer_with_image_and_key() {
    let s = serve(Box::new(|_| {
        Reply::Json(200, completion("1. Open the fridge door."))
    }));
    let mut c = OpenAi::with_key(
        config(&s.url, "VLM_TAMP_TEST_KEY_A"),
        Some("sk-test-123".into()),
    );
    assert_eq!(
        ask(&mut c, Some(vec![137, 80, 78, 71])).ok().as_deref(),
        Some("1. Open the fridge door.")
    );
    let bodies = s.bodies.lock().expect("lock");
    let (body, auth) = &bodies[0];
    let v: serde_json::Value = serde_json::from_str(body).expect("the client sends JSON");
    assert_eq!(v["model"], "test-model");
    assert_eq!(v["temperature"], 0.2);
    let url = v["messages"][0]["content"][1]["image_url"]["url"]
        .as_str()
        .unwrap_or_default();
    assert!(url.starts_with("data:image/png;base64,iVBORw"), "{url}");
    assert_eq!(auth.as_deref(), Some("Bearer sk-test-123"));
    assert!(!c.describe().contains("sk-test"), "the key never shows");
}

#[test]
fn rate_limit_then_success_is_retried() {
    let s = serve(Box::new(|n| {
        if n == 0 {
            Reply::Json(429, r#"{"error":{"message":"slow down"}}"#.into())
        } else {
            Reply::Json(200, completion("ok"))
        }
    }));
    let mut c = client(&s.url, "VLM_TAMP_TEST_NO_KEY");
    assert_eq!(ask(&mut c, None).ok().as_deref(), Some("ok"));
    assert_eq!(s.hits.load(Ordering::SeqCst), 2);
    assert_eq!(
        s.bodies.lock().expect("lock")[0].1,
        None,
        "no key, no Authorization header"
    );
}

#[test]
fn server_errors_exhaust_the_retries() {
    let s = serve(Box::new(|_| Reply::Json(500, "internal".into())));
    let mut c = client(&s.url, "VLM_TAMP_TEST_NO_KEY");
    let err = ask(&mut c, None).expect_err("500 forever");
    assert!(
        matches!(err, VlmError::Exhausted { attempts: 3, .. }),
        "{err}"
    );
    assert_eq!(s.hits.load(Ordering::SeqCst), 3);
}

#[test]
fn garbage_is_a_clear_error_not_a_retry() {
    let s = serve(Box::new(|_| {
        Reply::Json(200, "<html>not json</html>".into())
    }));
    let mut c = client(&s.url, "VLM_TAMP_TEST_NO_KEY");
    let err = ask(&mut c, None).expect_err("garbage");
    assert!(err.to_string().contains("not a chat completion"), "{err}");
    assert_eq!(s.hits.load(Ordering::SeqCst), 1);
}

#[test]
fn a_hang_past_the_timeout_fails_after_retries() {
    let s = serve(Box::new(|_| Reply::Hang(Duration::from_secs(3))));
    let mut c = client(&s.url, "VLM_TAMP_TEST_NO_KEY");
    let err = ask(&mut c, None).expect_err("hang");
    assert!(matches!(err, VlmError::Exhausted { .. }), "{err}");
    assert!(err.to_string().contains("no answer within"), "{err}");
}

#[test]
fn unauthorized_and_not_found_say_what_to_fix() {
    let s = serve(Box::new(|n| {
        Reply::Json(if n == 0 { 401 } else { 404 }, "{}".into())
    }));
    let mut c = client(&s.url, "MY_KEY_VAR");
    let e401 = ask(&mut c, None).expect_err("401").to_string();
    assert!(e401.contains("MY_KEY_VAR"), "{e401}");
    let e404 = ask(&mut c, None).expect_err("404").to_string();
    assert!(
        e404.contains("test-model") && e404.contains("--vlm-url"),
        "{e404}"
    );
    assert_eq!(s.hits.load(Ordering::SeqCst), 2, "neither is retried");
}

#[test]
fn a_dead_endpoint_names_the_url() {
    // Bind then drop a listener: nothing listens on that port any more.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port");
    let url = format!("http://127.0.0.1:{port}/v1");
    let mut c = client(&url, "VLM_TAMP_TEST_NO_KEY");
    let err = ask(&mut c, None).expect_err("refused").to_string();
    assert!(
        err.contains(&port.to_string()) && err.contains("connection"),
        "{err}"
    );
}
