//! The CLI client of a running host: `skillhost skill|task|goal|runs|events --host URL`.

use anyhow::{Context as _, bail};
use base64::Engine as _;
use std::io::BufRead as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Where the host is, and how to talk to it.
#[derive(clap::Args, Clone)]
pub struct HostArgs {
    /// The host's URL (default: $SKILLHOST_HOST, else http://127.0.0.1:7878);
    /// https://... for a host serving TLS, which needs --ca-cert (no system roots).
    #[arg(long, global = true)]
    host: Option<String>,
    /// The bearer token for a host started with --token-file (default:
    /// $SKILLHOST_TOKEN); its role decides what the command may do.
    #[arg(long, global = true, value_name = "TOKEN")]
    token: Option<String>,
    /// Trust the host's TLS certificate from this PEM file (its own self-signed
    /// certificate, or the CA that signed it).
    #[arg(long, global = true, value_name = "FILE")]
    ca_cert: Option<PathBuf>,
}

impl HostArgs {
    /// An HTTP agent for the host: its bearer token on every request, its TLS
    /// certificate trusted.
    fn agent(&self) -> anyhow::Result<ureq::Agent> {
        let mut config = ureq::Agent::config_builder().http_status_as_error(false);
        let token = self
            .token
            .clone()
            .or_else(|| std::env::var("SKILLHOST_TOKEN").ok())
            .filter(|t| !t.is_empty());
        if let Some(token) = token {
            let value = format!("Bearer {token}");
            config = config.middleware(
                move |mut req: ureq::http::Request<ureq::SendBody>,
                      next: ureq::middleware::MiddlewareNext| {
                    if let Ok(v) = ureq::http::HeaderValue::from_str(&value) {
                        req.headers_mut()
                            .insert(ureq::http::header::AUTHORIZATION, v);
                    }
                    next.handle(req)
                },
            );
        }
        let mut roots = Vec::new();
        // No built-in or system roots (webpki-roots and rustls-native-certs are not
        // dependencies): an https host is trusted only through --ca-cert.
        if self.ca_cert.is_none() && self.base().starts_with("https://") {
            bail!(
                "{}: https needs --ca-cert FILE (the host's certificate, or the CA that signed it); this client trusts no built-in or system roots",
                self.base()
            );
        }
        if let Some(file) = &self.ca_cert {
            let pem =
                std::fs::read(file).with_context(|| format!("--ca-cert {}", file.display()))?;
            for item in ureq::tls::parse_pem(&pem) {
                if let ureq::tls::PemItem::Certificate(c) =
                    item.with_context(|| format!("--ca-cert {}", file.display()))?
                {
                    roots.push(c);
                }
            }
            anyhow::ensure!(
                !roots.is_empty(),
                "--ca-cert {}: no certificate in it",
                file.display()
            );
        }
        let tls = ureq::tls::TlsConfig::builder()
            .root_certs(ureq::tls::RootCerts::Specific(std::sync::Arc::new(roots)))
            .unversioned_rustls_crypto_provider(std::sync::Arc::new(crate::tls::ring_provider()))
            .build();
        Ok(config.tls_config(tls).build().into())
    }

    /// The host's base URL, without a trailing `/`.
    fn base(&self) -> String {
        let base = self
            .host
            .clone()
            .or_else(|| std::env::var("SKILLHOST_HOST").ok())
            .unwrap_or_else(|| "http://127.0.0.1:7878".into());
        base.trim_end_matches('/').to_string()
    }

    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base())
    }
}

/// `skillhost skill ...`.
#[derive(clap::Subcommand)]
pub enum SkillCommand {
    /// The host's skills, their versions and which is active.
    List,
    /// Upload a component as a new version (validated before anything changes).
    Load {
        /// The .wasm file.
        file: PathBuf,
        /// Make it the active version at once.
        #[arg(long)]
        activate: bool,
        /// Accept a version older than the newest loaded.
        #[arg(long)]
        allow_downgrade: bool,
        /// Its signature (default: FILE.minisig, sent when it exists).
        #[arg(long, value_name = "FILE")]
        signature: Option<PathBuf>,
    },
    /// Make a loaded version the active one.
    Activate {
        /// The skill.
        name: String,
        /// The version.
        #[arg(id = "skill-version", value_name = "VERSION")]
        version: String,
    },
    /// Make the previously active version active again.
    Rollback {
        /// The skill.
        name: String,
    },
    /// Remove a version no run uses.
    Unload {
        /// The skill.
        name: String,
        /// The version.
        #[arg(id = "skill-version", value_name = "VERSION")]
        version: String,
    },
}

/// Prints the response (JSON pretty) and maps its status to an exit code: 0 for 2xx,
/// 1 for an API error (its message on stderr).
fn finish(
    resp: Result<ureq::http::Response<ureq::Body>, ureq::Error>,
    url: &str,
) -> anyhow::Result<ExitCode> {
    let mut resp =
        resp.with_context(|| format!("cannot reach {url} (is `skillhost serve` running?)"))?;
    let status = resp.status();
    let text = resp.body_mut().read_to_string().unwrap_or_default();
    let value: Option<serde_json::Value> = serde_json::from_str(&text).ok();
    if status.is_success() {
        match value {
            Some(v) => println!("{}", serde_json::to_string_pretty(&v)?),
            None if !text.is_empty() => println!("{text}"),
            None => {}
        }
        return Ok(ExitCode::SUCCESS);
    }
    let message = value
        .as_ref()
        .and_then(|v| v["error"]["message"].as_str().map(str::to_string))
        .unwrap_or(text);
    eprintln!("error ({}): {message}", status.as_u16());
    Ok(ExitCode::FAILURE)
}

/// Runs `skillhost skill ...`.
pub fn skill(cmd: &SkillCommand, host: &HostArgs) -> anyhow::Result<ExitCode> {
    let a = host.agent()?;
    match cmd {
        SkillCommand::List => {
            let url = host.url("/skills");
            finish(a.get(&url).call(), &url)
        }
        SkillCommand::Load {
            file,
            activate,
            allow_downgrade,
            signature,
        } => {
            let bytes =
                std::fs::read(file).with_context(|| format!("cannot read {}", file.display()))?;
            let url = host.url(&format!(
                "/skills?activate={activate}&allow-downgrade={allow_downgrade}"
            ));
            let mut req = a.post(&url).header("content-type", "application/wasm");
            let sig_file = signature
                .clone()
                .unwrap_or_else(|| skillhost_signing::signature_path(file));
            if signature.is_some() || sig_file.exists() {
                let text = std::fs::read(&sig_file)
                    .with_context(|| format!("cannot read {}", sig_file.display()))?;
                let encoded = base64::engine::general_purpose::STANDARD.encode(text);
                req = req.header(skillhost_service::SIGNATURE_HEADER, &encoded);
            }
            finish(req.send(&bytes[..]), &url)
        }
        SkillCommand::Activate { name, version } => {
            let url = host.url(&format!("/skills/{name}/activate"));
            finish(
                a.post(&url)
                    .send_json(serde_json::json!({ "version": version })),
                &url,
            )
        }
        SkillCommand::Rollback { name } => {
            let url = host.url(&format!("/skills/{name}/rollback"));
            finish(a.post(&url).send_empty(), &url)
        }
        SkillCommand::Unload { name, version } => {
            let url = host.url(&format!("/skills/{name}/{version}"));
            finish(a.delete(&url).call(), &url)
        }
    }
}

/// `skillhost task submit` / `skillhost goal submit`: queues it; prints the run id.
pub fn submit_task(file: &PathBuf, host: &HostArgs) -> anyhow::Result<ExitCode> {
    let text = std::fs::read(file).with_context(|| format!("cannot read {}", file.display()))?;
    let url = host.url("/tasks");
    finish(
        host.agent()?
            .post(&url)
            .header("content-type", "application/toml")
            .send(&text[..]),
        &url,
    )
}

/// `skillhost goal submit`.
pub fn submit_goal(goal: &str, host: &HostArgs) -> anyhow::Result<ExitCode> {
    let url = host.url("/goals");
    finish(
        host.agent()?
            .post(&url)
            .send_json(serde_json::json!({ "goal": goal })),
        &url,
    )
}

/// `skillhost runs [ID] [--cancel | --resume]`.
pub fn runs(
    id: Option<u64>,
    cancel: bool,
    resume: bool,
    host: &HostArgs,
) -> anyhow::Result<ExitCode> {
    let a = host.agent()?;
    if resume {
        let Some(id) = id else {
            bail!("--resume needs a run id");
        };
        let url = host.url(&format!("/runs/{id}/resume"));
        return finish(a.post(&url).send_empty(), &url);
    }
    match (id, cancel) {
        (None, true) => bail!("--cancel needs a run id"),
        (None, false) => {
            let url = host.url("/runs");
            finish(a.get(&url).call(), &url)
        }
        (Some(id), false) => {
            let url = host.url(&format!("/runs/{id}"));
            finish(a.get(&url).call(), &url)
        }
        (Some(id), true) => {
            let url = host.url(&format!("/runs/{id}/cancel"));
            finish(a.post(&url).send_empty(), &url)
        }
    }
}

/// `skillhost runs ID --traces`: the kept traces of a run's failed executions.
pub fn traces(id: Option<u64>, host: &HostArgs) -> anyhow::Result<ExitCode> {
    let Some(id) = id else {
        bail!("--traces needs a run id");
    };
    let url = host.url(&format!("/runs/{id}/traces"));
    finish(host.agent()?.get(&url).call(), &url)
}

/// `skillhost runs ID --trace STEP`: fetches one trace to a file for `skillhost replay`.
pub fn trace(
    id: Option<u64>,
    step: usize,
    output: Option<&std::path::Path>,
    host: &HostArgs,
) -> anyhow::Result<ExitCode> {
    let Some(id) = id else {
        bail!("--trace needs a run id");
    };
    let url = host.url(&format!("/runs/{id}/traces/{step}"));
    let mut resp = host
        .agent()?
        .get(&url)
        .call()
        .with_context(|| format!("cannot reach {url} (is `skillhost serve` running?)"))?;
    if !resp.status().is_success() {
        return finish(Ok(resp), &url);
    }
    let body = resp.body_mut().read_to_string()?;
    let default = std::path::PathBuf::from(format!("run-{id}-step-{step}.trace.json"));
    let path = output.unwrap_or(&default);
    std::fs::write(path, body).with_context(|| format!("cannot write {}", path.display()))?;
    println!(
        "{} (replay it: skillhost replay {})",
        path.display(),
        path.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `skillhost events`: follows the event stream, one JSON event per line.
pub fn events(host: &HostArgs) -> anyhow::Result<ExitCode> {
    let url = host.url("/events");
    let resp = host
        .agent()?
        .get(&url)
        .call()
        .with_context(|| format!("cannot reach {url} (is `skillhost serve` running?)"))?;
    let reader = std::io::BufReader::new(resp.into_body().into_reader());
    for line in reader.lines() {
        let Ok(line) = line else {
            // The host stopped or dropped us: the stream is over.
            eprintln!("the host closed the event stream");
            break;
        };
        if let Some(data) = line.strip_prefix("data:") {
            println!("{}", data.trim_start());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `skillhost world export [-o FILE]`.
pub fn export_world(output: Option<&std::path::Path>, host: &HostArgs) -> anyhow::Result<ExitCode> {
    let url = host.url("/world/snapshot");
    let mut resp = host
        .agent()?
        .get(&url)
        .call()
        .with_context(|| format!("cannot reach {url} (is `skillhost serve` running?)"))?;
    let text = resp.body_mut().read_to_string()?;
    if !resp.status().is_success() {
        bail!("{url}: {} {text}", resp.status());
    }
    match output {
        Some(path) => {
            std::fs::write(path, &text)
                .with_context(|| format!("cannot write {}", path.display()))?;
            eprintln!("wrote {}", path.display());
        }
        None => println!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}
