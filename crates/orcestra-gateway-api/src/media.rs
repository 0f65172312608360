//! File extensions of the MIME types the API takes (multipart file names, the transcription
//! upload).

/// The essence of a MIME type, lower case, parameters dropped (`Audio/MPEG; x=1` → `audio/mpeg`).
fn essence(mime: &str) -> String {
    mime.split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase()
}

/// The file extension of an audio MIME type; `wav` for anything it does not know.
pub fn audio_extension(mime: &str) -> &'static str {
    match essence(mime).as_str() {
        "audio/mpeg" | "audio/mp3" => "mp3",
        "audio/ogg" | "audio/opus" => "ogg",
        "audio/flac" | "audio/x-flac" => "flac",
        "audio/webm" => "webm",
        "audio/mp4" | "audio/m4a" | "audio/x-m4a" => "m4a",
        _ => "wav",
    }
}

/// The file extension of an image MIME type the gateway takes (`png`, `jpg`); `None` for
/// any other type.
pub fn image_extension(mime: &str) -> Option<&'static str> {
    match essence(mime).as_str() {
        "image/png" => Some("png"),
        "image/jpeg" | "image/jpg" | "image/pjpeg" => Some("jpg"),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions_follow_the_mime_essence() {
        assert_eq!(audio_extension("Audio/MPEG; bitrate=128"), "mp3");
        assert_eq!(audio_extension("audio/x-m4a"), "m4a");
        assert_eq!(audio_extension("application/octet-stream"), "wav");
        assert_eq!(image_extension("image/PNG"), Some("png"));
        assert_eq!(image_extension("image/jpeg; q=1"), Some("jpg"));
        assert_eq!(image_extension("image/gif"), None);
    }
}
