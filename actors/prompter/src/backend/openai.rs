//! Any OpenAI-compatible chat-completions endpoint: OpenAI, vLLM, Ollama, llama.cpp.
//!
//! The key is read from an environment variable at start and only ever placed in the
//! `Authorization` header: it is not logged, not recorded, and not shown by `Debug`.

use std::sync::Arc;
use std::time::Duration;

use base64::Engine as _;
use serde_json::{Value, json};

use super::{Backend, Request, Role, VlmError, excerpt};

/// Where and how to reach the endpoint.
#[derive(Clone, PartialEq)]
pub struct OpenAiConfig {
    /// The endpoint: a full `.../chat/completions` URL or its base (`http://host:port/v1`).
    pub url: String,
    /// The model name.
    pub model: String,
    /// The environment variable holding the key (none needed for a local server).
    pub key_env: String,
    /// Time limit of one HTTP call.
    pub timeout: Duration,
    /// How many times a call is retried on 429, 5xx, time-outs and refused connections.
    pub max_retries: u32,
    /// The first retry's wait; it doubles with each retry.
    pub backoff: Duration,
}

impl Default for OpenAiConfig {
    fn default() -> Self {
        OpenAiConfig {
            url: "https://api.openai.com/v1/chat/completions".into(),
            model: "gpt-4o-mini".into(),
            key_env: "OPENAI_API_KEY".into(),
            timeout: Duration::from_secs(60),
            max_retries: 3,
            backoff: Duration::from_millis(500),
        }
    }
}

impl std::fmt::Debug for OpenAiConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OpenAiConfig")
            .field("url", &self.url)
            .field("model", &self.model)
            .field("key_env", &self.key_env)
            .field("timeout", &self.timeout)
            .field("max_retries", &self.max_retries)
            .finish()
    }
}

/// The chat-completions client.
pub struct OpenAi {
    config: OpenAiConfig,
    url: String,
    key: Option<String>,
    agent: ureq::Agent,
}

/// The longest wait a `Retry-After` header may impose.
const MAX_RETRY_AFTER: Duration = Duration::from_secs(30);

impl OpenAi {
    /// Builds a client, reading the key from the environment variable `config.key_env` if set.
    pub fn new(config: OpenAiConfig) -> Self {
        let key = std::env::var(&config.key_env)
            .ok()
            .filter(|k| !k.trim().is_empty());
        Self::with_key(config, key)
    }

    /// Builds a client with an explicit key (`None`: no `Authorization` header).
    pub fn with_key(config: OpenAiConfig, key: Option<String>) -> Self {
        // ring has no post-quantum key exchange (hence the deprecation); for calls to a VLM API
        // that is an acceptable trade for a much shorter cold build than aws-lc-rs.
        #[allow(deprecated)]
        let crypto = Arc::new(rustls::crypto::ring::default_provider());
        let tls = ureq::tls::TlsConfig::builder()
            .provider(ureq::tls::TlsProvider::Rustls)
            .unversioned_rustls_crypto_provider(crypto)
            .build();
        let agent = ureq::Agent::config_builder()
            .timeout_global(Some(config.timeout))
            .http_status_as_error(false)
            .tls_config(tls)
            .build()
            .new_agent();
        OpenAi {
            url: completions_url(&config.url),
            config,
            key,
            agent,
        }
    }

    fn body(&self, request: &Request<'_>) -> Value {
        let messages: Vec<Value> = request
            .messages
            .iter()
            .map(|m| {
                let role = match m.role {
                    Role::System => "system",
                    Role::User => "user",
                    Role::Assistant => "assistant",
                };
                match &m.image_png {
                    Some(png) => {
                        let b64 = base64::engine::general_purpose::STANDARD.encode(png.as_slice());
                        json!({"role": role, "content": [
                            {"type": "text", "text": m.text},
                            {"type": "image_url", "image_url": {"url": format!("data:image/png;base64,{b64}")}}
                        ]})
                    }
                    None => json!({"role": role, "content": m.text}),
                }
            })
            .collect();
        json!({
            "model": self.config.model,
            "messages": messages,
            "temperature": request.temperature,
            "max_tokens": request.max_tokens,
        })
    }

    /// One HTTP call: `Ok(Ok(text))`, `Ok(Err(retryable reason, wait hint))` or a final error.
    fn call_once(
        &self,
        body: &Value,
    ) -> Result<Result<String, (String, Option<Duration>)>, VlmError> {
        let mut req = self
            .agent
            .post(&self.url)
            .header("Content-Type", "application/json");
        if let Some(key) = &self.key {
            req = req.header("Authorization", format!("Bearer {key}"));
        }
        let mut resp = match req.send_json(body) {
            Ok(r) => r,
            Err(ureq::Error::Timeout(t)) => {
                return Ok(Err((
                    format!("no answer within {:?} ({t})", self.config.timeout),
                    None,
                )));
            }
            Err(ureq::Error::Io(e)) => return Ok(Err((format!("connection failed: {e}"), None))),
            Err(ureq::Error::HostNotFound) => {
                return Ok(Err(("host not found".to_string(), None)));
            }
            Err(e) => return Ok(Err((format!("request failed: {e}"), None))),
        };
        let status = resp.status().as_u16();
        let retry_after = resp
            .headers()
            .get("retry-after")
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.trim().parse::<f64>().ok())
            .map(|s| Duration::from_secs_f64(s.max(0.0)).min(MAX_RETRY_AFTER));
        let text = match resp.body_mut().read_to_string() {
            Ok(t) => t,
            Err(ureq::Error::Timeout(_)) => {
                return Ok(Err(("the answer stopped arriving (time-out)".into(), None)));
            }
            Err(e) => return Ok(Err((format!("reading the answer failed: {e}"), None))),
        };
        match status {
            200..=299 => parse_completion(&self.url, &text).map(Ok),
            401 | 403 => Err(VlmError::Unauthorized {
                url: self.url.clone(),
                key_env: self.config.key_env.clone(),
            }),
            404 => Err(VlmError::NotFound {
                url: self.url.clone(),
                model: self.config.model.clone(),
            }),
            429 | 500..=599 => Ok(Err((
                format!("HTTP {status}: {}", excerpt(&text, 200)),
                retry_after,
            ))),
            _ => Err(VlmError::Status {
                url: self.url.clone(),
                status,
                body: excerpt(&text, 300),
            }),
        }
    }
}

impl Backend for OpenAi {
    fn describe(&self) -> String {
        format!("openai-compatible `{}` at {}", self.config.model, self.url)
    }

    fn complete(&mut self, request: &Request<'_>) -> Result<String, VlmError> {
        let body = self.body(request);
        let mut wait = self.config.backoff;
        let mut attempts = 0;
        loop {
            attempts += 1;
            match self.call_once(&body)? {
                Ok(text) => return Ok(text),
                Err((reason, hint)) => {
                    if attempts > self.config.max_retries {
                        return Err(VlmError::Exhausted {
                            url: self.url.clone(),
                            attempts,
                            last: reason,
                        });
                    }
                    let pause = hint.unwrap_or(wait);
                    tracing::warn!(url = %self.url, attempt = attempts, %reason, "VLM call failed; retrying in {pause:?}");
                    std::thread::sleep(pause);
                    wait = wait.saturating_mul(2);
                }
            }
        }
    }
}

/// Completes a base URL to the chat-completions endpoint.
fn completions_url(url: &str) -> String {
    let u = url.trim().trim_end_matches('/');
    if u.ends_with("/chat/completions") {
        u.to_string()
    } else if u.ends_with("/v1") {
        format!("{u}/chat/completions")
    } else {
        format!("{u}/v1/chat/completions")
    }
}

/// The assistant text of a chat-completion body.
fn parse_completion(url: &str, text: &str) -> Result<String, VlmError> {
    let bad = |what: &str| VlmError::BadResponse {
        url: url.to_string(),
        what: what.to_string(),
        body: excerpt(text, 300),
    };
    let v: Value = serde_json::from_str(text).map_err(|e| bad(&format!("not JSON: {e}")))?;
    let content = v
        .get("choices")
        .and_then(|c| c.get(0))
        .and_then(|c| c.get("message"))
        .and_then(|m| m.get("content"))
        .ok_or_else(|| bad("no choices[0].message.content"))?;
    match content {
        Value::String(s) => Ok(s.clone()),
        // Some servers answer with content parts.
        Value::Array(parts) => Ok(parts
            .iter()
            .filter_map(|p| p.get("text").and_then(Value::as_str))
            .collect::<Vec<_>>()
            .join("")),
        _ => Err(bad("choices[0].message.content is not text")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_urls_are_completed() {
        assert_eq!(
            completions_url("http://h:1/v1"),
            "http://h:1/v1/chat/completions"
        );
        assert_eq!(
            completions_url("http://h:1/"),
            "http://h:1/v1/chat/completions"
        );
        assert_eq!(
            completions_url("https://api.openai.com/v1/chat/completions"),
            "https://api.openai.com/v1/chat/completions"
        );
    }

    #[test]
    fn debug_never_shows_the_key() {
        let c = OpenAiConfig::default();
        assert!(!format!("{c:?}").to_lowercase().contains("bearer"));
    }

    #[test]
    fn completion_bodies_are_read_strictly() {
        let ok = r#"{"choices":[{"message":{"role":"assistant","content":"1. Open"}}]}"#;
        assert_eq!(parse_completion("u", ok).ok().as_deref(), Some("1. Open"));
        assert!(parse_completion("u", "<html>").is_err());
        assert!(parse_completion("u", r#"{"choices":[]}"#).is_err());
    }
}
