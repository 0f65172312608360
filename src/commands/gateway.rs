//! `orcestra gateway`: the VLM gateway server (axum on loopback by default). With no VLM
//! configured it answers through the embedded interpreter.

use std::net::SocketAddr;

use orcestra_gateway::{GatewayConfig, TranscriptionConfig, VlmConfig};

use crate::{Failure, Outcome, ResultExt, bad_input};

/// Arguments of `orcestra gateway` (flags override the ORCESTRA_* environment).
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Address to listen on (default 127.0.0.1:8787, or ORCESTRA_GATEWAY_BIND).
    #[arg(long)]
    pub bind: Option<SocketAddr>,
    /// Allow a non-loopback address (also needs --token).
    #[arg(long)]
    pub allow_non_loopback: bool,
    /// Bearer token every request must carry.
    #[arg(long)]
    pub token: Option<String>,
    /// OpenAI-compatible VLM endpoint (vLLM/SGLang), e.g. http://127.0.0.1:8000/v1.
    #[arg(long)]
    pub vlm_url: Option<String>,
    /// Model name served there (e.g. Qwen/Qwen3-VL-8B-Instruct).
    #[arg(long)]
    pub vlm_model: Option<String>,
    /// OpenAI-compatible transcription endpoint (Whisper on vLLM).
    #[arg(long)]
    pub asr_url: Option<String>,
    /// Transcription model name.
    #[arg(long)]
    pub asr_model: Option<String>,
    /// Request body limit, bytes.
    #[arg(long)]
    pub body_limit: Option<usize>,
}

/// Runs `orcestra gateway` until interrupted.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let mut config = GatewayConfig::from_env().input()?;
    if let Some(bind) = args.bind {
        config = config.with_bind(bind);
    }
    if args.allow_non_loopback {
        config = config.with_allow_non_loopback(true);
    }
    if args.token.is_some() {
        config = config.with_token(args.token.clone());
    }
    if let Some(url) = &args.vlm_url {
        let mut vlm = VlmConfig::new(url.clone());
        if let Some(model) = &args.vlm_model {
            vlm = vlm.with_model(model.clone());
        }
        config = config.with_vlm(Some(vlm));
    } else if args.vlm_model.is_some() {
        return Err(bad_input("--vlm-model needs --vlm-url"));
    }
    if let Some(url) = &args.asr_url {
        let mut asr = TranscriptionConfig::new(url.clone());
        if let Some(model) = &args.asr_model {
            asr = asr.with_model(model.clone());
        }
        config = config.with_transcription(Some(asr));
    }
    if let Some(limit) = args.body_limit {
        config = config.with_body_limit_bytes(limit);
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .input()?;
    runtime.block_on(async move {
        let handle = orcestra_gateway::spawn(config).await.input()?;
        eprintln!("orcestra gateway listening on {}", handle.url());
        tokio::signal::ctrl_c().await.input()?;
        handle.shutdown().await.input()?;
        Ok(Outcome::Ok)
    })
}
