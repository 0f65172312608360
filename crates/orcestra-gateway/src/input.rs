//! Reading a `POST /v1/plan` body — `multipart/form-data` or `application/json` with base64 —
//! into one [`PlanInput`], answering every flaw with a typed 4xx.

use axum::body::Bytes;
use axum::extract::{FromRequest, Multipart, Request};
use axum::http::{HeaderMap, header};
use base64::Engine;
use orcestra_plan::io::from_json_str;
use orcestra_plan::{DocumentError, Scene};
use serde::Deserialize;
use serde_json::value::RawValue;

use crate::error::{ApiError, ErrorCode};
use crate::image_prep::ImageFormat;

/// Longest command text, characters (the interpreter's limit).
pub const MAX_COMMAND_CHARS: usize = orcestra_interpreter::MAX_COMMAND_CHARS;

/// The headset view as received.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageInput {
    /// Encoded bytes.
    pub bytes: Bytes,
    /// Format (from the bytes).
    pub format: ImageFormat,
}

/// The spoken command as received.
#[derive(Debug, Clone, PartialEq)]
pub struct AudioInput {
    /// Encoded bytes.
    pub bytes: Bytes,
    /// MIME type (`audio/wav` when none was given).
    pub mime: String,
}

/// One plan request, however it came.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanInput {
    /// The headset view.
    pub image: Option<ImageInput>,
    /// The scene snapshot.
    pub scene: Scene,
    /// The command text (trimmed, non-empty).
    pub command: Option<String>,
    /// The spoken command.
    pub audio: Option<AudioInput>,
}

/// Which body encoding a request uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// `application/json` (or `+json`).
    Json,
    /// `multipart/form-data`.
    Multipart,
}

/// The body kind of a request's `Content-Type`, or 415.
pub fn body_kind(headers: &HeaderMap) -> Result<BodyKind, ApiError> {
    let value = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    let essence = value
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    if essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
    {
        Ok(BodyKind::Json)
    } else if essence == "multipart/form-data" {
        Ok(BodyKind::Multipart)
    } else {
        Err(ApiError::new(
            ErrorCode::UnsupportedMediaType,
            format!(
                "Content-Type `{value}` is not accepted: send multipart/form-data (parts image, scene, command, audio) or application/json (image_base64, image_mime, scene, command, audio_base64, audio_mime)"
            ),
        ))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonBody<'a> {
    #[serde(default)]
    image_base64: Option<String>,
    #[serde(default)]
    image_mime: Option<String>,
    #[serde(borrow)]
    scene: Option<&'a RawValue>,
    #[serde(default)]
    command: Option<String>,
    #[serde(default)]
    audio_base64: Option<String>,
    #[serde(default)]
    audio_mime: Option<String>,
}

/// Parses a JSON body.
pub fn parse_json(body: &[u8]) -> Result<PlanInput, ApiError> {
    let text = std::str::from_utf8(body).map_err(|e| {
        ApiError::new(
            ErrorCode::InvalidJson,
            format!("the body is not UTF-8: {e}"),
        )
    })?;
    let parsed: JsonBody<'_> = serde_json::from_str(text).map_err(|e| {
        ApiError::new(
            ErrorCode::InvalidJson,
            format!("the JSON body does not parse: {}", strip_position(&e)),
        )
        .with_position(e.line(), e.column())
    })?;
    let raw = parsed.scene.ok_or_else(|| {
        missing(
            "scene",
            "the request has no `scene` (the scene snapshot JSON)",
        )
    })?;
    let scene = scene_from_raw(text, raw)?;
    let image = match parsed.image_base64 {
        Some(b64) => {
            let (declared, b64) = split_data_url(&b64, parsed.image_mime.as_deref());
            let bytes = decode_base64("image_base64", b64)?;
            Some(image_input(
                bytes.into(),
                declared.as_deref(),
                "image_base64",
            )?)
        }
        None => None,
    };
    let audio = match parsed.audio_base64 {
        Some(b64) => {
            let (declared, b64) = split_data_url(&b64, parsed.audio_mime.as_deref());
            let bytes = decode_base64("audio_base64", b64)?;
            Some(audio_input(
                bytes.into(),
                declared.as_deref(),
                "audio_base64",
            )?)
        }
        None => None,
    };
    let command = command_text(parsed.command)?;
    Ok(PlanInput {
        image,
        scene,
        command,
        audio,
    })
}

/// The scene inside a JSON body, with errors at their line and column in the whole body.
fn scene_from_raw(body: &str, raw: &RawValue) -> Result<Scene, ApiError> {
    let scene_text = raw.get();
    // A JSON string holding the scene is accepted too.
    if scene_text.starts_with('"') {
        let inner: String = serde_json::from_str(scene_text).map_err(|e| {
            ApiError::new(ErrorCode::InvalidScene, e.to_string()).with_field("scene")
        })?;
        return parse_scene(&inner, (1, 1));
    }
    let offset = (scene_text.as_ptr() as usize).saturating_sub(body.as_ptr() as usize);
    let before = body.get(..offset).unwrap_or("");
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |i| before.len() - i - 1)
        + 1;
    parse_scene(scene_text, (line, column))
}

/// Parses scene text whose first character sits at `start` (line, column) of the body.
fn parse_scene(text: &str, start: (usize, usize)) -> Result<Scene, ApiError> {
    let scene = parse_scene_json(text, start)?;
    scene.check().map_err(|e| {
        ApiError::new(ErrorCode::InvalidScene, e.to_string())
            .with_field(format!("scene.{}", e.field))
    })?;
    Ok(scene)
}

fn parse_scene_json(text: &str, start: (usize, usize)) -> Result<Scene, ApiError> {
    from_json_str::<Scene>(text, "scene").map_err(|e| match &e {
        DocumentError::Parse {
            line,
            column,
            field,
            message,
            ..
        } => {
            let (l, c) = if *line == 1 {
                (start.0, start.1 + column - 1)
            } else {
                (start.0 + line - 1, *column)
            };
            let mut err = ApiError::new(
                ErrorCode::InvalidScene,
                format!(
                    "the scene does not parse at line {l}, column {c}: {message}{}",
                    if field.is_empty() {
                        String::new()
                    } else {
                        format!(" (at `{field}`)")
                    }
                ),
            )
            .with_position(l, c);
            err = err.with_field(if field.is_empty() {
                "scene".to_owned()
            } else {
                format!("scene.{field}")
            });
            err
        }
        _ => {
            ApiError::new(ErrorCode::InvalidScene, e.to_string()).with_field("scene.schema_version")
        }
    })
}

/// Parses a multipart request whose body was already read (bounded) into memory. The
/// router's `DefaultBodyLimit::disable()` must be in its extensions, else axum's 2 MB
/// default applies again.
pub async fn parse_multipart(request: Request) -> Result<PlanInput, ApiError> {
    let mut multipart = Multipart::from_request(request, &())
        .await
        .map_err(|e| ApiError::new(ErrorCode::InvalidMultipart, e.body_text()))?;
    let (mut image, mut scene, mut command, mut audio) = (None, None, None, None);
    loop {
        let field = multipart
            .next_field()
            .await
            .map_err(|e| ApiError::new(ErrorCode::InvalidMultipart, e.body_text()))?;
        let Some(field) = field else { break };
        let name = field.name().unwrap_or("").to_owned();
        let declared = field.content_type().map(str::to_owned);
        let slot_taken = match name.as_str() {
            "image" => image.is_some(),
            "scene" => scene.is_some(),
            "command" => command.is_some(),
            "audio" => audio.is_some(),
            _ => {
                return Err(ApiError::new(
                    ErrorCode::UnknownPart,
                    format!("unknown part `{name}`: the parts are image, scene, command and audio"),
                )
                .with_field(name));
            }
        };
        if slot_taken {
            return Err(ApiError::new(
                ErrorCode::DuplicatePart,
                format!("part `{name}` came twice"),
            )
            .with_field(name));
        }
        let bytes = field
            .bytes()
            .await
            .map_err(|e| ApiError::new(ErrorCode::InvalidMultipart, e.body_text()))?;
        match name.as_str() {
            "image" => image = Some(image_input(bytes, declared.as_deref(), "image")?),
            "audio" => audio = Some(audio_input(bytes, declared.as_deref(), "audio")?),
            "scene" => {
                let text = std::str::from_utf8(&bytes).map_err(|_| {
                    ApiError::new(ErrorCode::InvalidScene, "the scene part is not UTF-8")
                        .with_field("scene")
                })?;
                scene = Some(parse_scene(text, (1, 1))?);
            }
            _ => {
                let text = String::from_utf8(bytes.to_vec()).map_err(|_| {
                    ApiError::new(ErrorCode::InvalidCommand, "the command part is not UTF-8")
                        .with_field("command")
                })?;
                command = Some(text);
            }
        }
    }
    let scene = scene.ok_or_else(|| {
        missing(
            "scene",
            "the request has no `scene` part (the scene snapshot JSON)",
        )
    })?;
    Ok(PlanInput {
        image,
        scene,
        command: command_text(command)?,
        audio,
    })
}

fn missing(field: &str, message: &str) -> ApiError {
    ApiError::new(ErrorCode::MissingPart, message).with_field(field)
}

/// A trimmed command, `None` when empty; over-long → 400.
fn command_text(command: Option<String>) -> Result<Option<String>, ApiError> {
    let Some(text) = command else { return Ok(None) };
    let trimmed = text.trim();
    if trimmed.is_empty() {
        return Ok(None);
    }
    let chars = trimmed.chars().count();
    if chars > MAX_COMMAND_CHARS {
        return Err(ApiError::new(
            ErrorCode::InvalidCommand,
            format!("the command has {chars} characters; at most {MAX_COMMAND_CHARS} are taken"),
        )
        .with_field("command"));
    }
    Ok(Some(trimmed.to_owned()))
}

/// A `data:MIME;base64,` prefix split off (its MIME used when none was declared).
fn split_data_url<'a>(value: &'a str, declared: Option<&str>) -> (Option<String>, &'a str) {
    if let Some(rest) = value.strip_prefix("data:")
        && let Some((meta, data)) = rest.split_once(',')
    {
        let mime = meta.strip_suffix(";base64").unwrap_or(meta);
        return (
            declared
                .map(str::to_owned)
                .or_else(|| Some(mime.to_owned())),
            data,
        );
    }
    (declared.map(str::to_owned), value)
}

fn decode_base64(field: &str, text: &str) -> Result<Vec<u8>, ApiError> {
    let engine = &base64::engine::general_purpose::STANDARD;
    let result = if text.bytes().any(|b| b.is_ascii_whitespace()) {
        let compact: Vec<u8> = text.bytes().filter(|b| !b.is_ascii_whitespace()).collect();
        engine.decode(compact)
    } else {
        engine.decode(text)
    };
    result.map_err(|e| {
        ApiError::new(
            ErrorCode::InvalidBase64,
            format!("`{field}` is not standard base64: {e}"),
        )
        .with_field(field)
    })
}

fn image_input(bytes: Bytes, declared: Option<&str>, field: &str) -> Result<ImageInput, ApiError> {
    let declared_format = match declared.map(|m| {
        m.split(';')
            .next()
            .unwrap_or("")
            .trim()
            .to_ascii_lowercase()
    }) {
        None => None,
        Some(m) if m.is_empty() || m == "application/octet-stream" => None,
        Some(m) => Some(ImageFormat::from_mime(&m).ok_or_else(|| {
            ApiError::new(
                ErrorCode::UnsupportedImageType,
                format!("image type `{m}` is not accepted: send image/jpeg or image/png"),
            )
            .with_field(field)
        })?),
    };
    if bytes.is_empty() {
        return Err(ApiError::new(ErrorCode::InvalidImage, "the image is empty").with_field(field));
    }
    match (ImageFormat::sniff(&bytes), declared_format) {
        (Some(format), _) => Ok(ImageInput { bytes, format }),
        (None, Some(format)) => Err(ApiError::new(
            ErrorCode::InvalidImage,
            format!(
                "the image was declared {} but its bytes are not one",
                format.mime()
            ),
        )
        .with_field(field)),
        (None, None) => Err(ApiError::new(
            ErrorCode::UnsupportedImageType,
            "the image is neither JPEG nor PNG",
        )
        .with_field(field)),
    }
}

fn audio_input(bytes: Bytes, declared: Option<&str>, field: &str) -> Result<AudioInput, ApiError> {
    if bytes.is_empty() {
        return Err(missing(field, "the audio is empty"));
    }
    let mime = declared
        .map(str::trim)
        .filter(|m| !m.is_empty() && m.len() <= 100 && m.is_ascii())
        .unwrap_or("audio/wav")
        .to_owned();
    Ok(AudioInput { bytes, mime })
}

/// serde_json appends " at line L column C"; the error carries them as fields.
fn strip_position(e: &serde_json::Error) -> String {
    let text = e.to_string();
    match text.rfind(" at line ") {
        Some(i) => text[..i].to_owned(),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = include_str!("../../../assets/scenes/default.json");

    #[test]
    fn scene_errors_are_placed_in_the_whole_body() {
        let body = "{\n  \"command\": \"x\",\n  \"scene\": {\"schema_version\": 1, \"name\": 5}\n}";
        let err = parse_json(body.as_bytes()).unwrap_err();
        assert_eq!(err.code(), ErrorCode::InvalidScene);
        assert_eq!(err.detail.line, Some(3));
        assert!(err.detail.column.unwrap() > 12, "{err:?}");
        assert_eq!(err.detail.field.as_deref(), Some("scene.name"));
    }

    #[test]
    fn json_bodies_decode_base64_and_data_urls() {
        let body = serde_json::json!({
            "scene": serde_json::from_str::<serde_json::Value>(SCENE).unwrap(),
            "command": "  move the gripper to the orange cube ",
            "image_base64": "data:image/png;base64,iVBORw0KGgo=",
        });
        let input = parse_json(body.to_string().as_bytes()).unwrap();
        assert_eq!(
            input.command.as_deref(),
            Some("move the gripper to the orange cube")
        );
        assert_eq!(input.image.unwrap().format, ImageFormat::Png);

        let bad = serde_json::json!({"scene": SCENE, "image_base64": "%%%"});
        let err = parse_json(bad.to_string().as_bytes()).unwrap_err();
        assert_eq!(err.code(), ErrorCode::InvalidBase64);
        assert_eq!(err.detail.field.as_deref(), Some("image_base64"));
    }

    #[test]
    fn content_types_are_checked() {
        let mut h = HeaderMap::new();
        assert_eq!(
            body_kind(&h).unwrap_err().code(),
            ErrorCode::UnsupportedMediaType
        );
        h.insert(header::CONTENT_TYPE, "text/plain".parse().unwrap());
        assert!(body_kind(&h).is_err());
        h.insert(
            header::CONTENT_TYPE,
            "application/json; charset=utf-8".parse().unwrap(),
        );
        assert_eq!(body_kind(&h).unwrap(), BodyKind::Json);
        h.insert(
            header::CONTENT_TYPE,
            "multipart/form-data; boundary=x".parse().unwrap(),
        );
        assert_eq!(body_kind(&h).unwrap(), BodyKind::Multipart);
    }
}
