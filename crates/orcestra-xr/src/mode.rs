//! The mode manager: desktop, immersive VR or MR passthrough, switchable at run time. What a
//! mode means on this runtime is a pure function of the runtime's capabilities and the
//! operator's choice, so it is tested without a headset.

use openxr as xr;

use crate::runtime::Capabilities;

/// The operator's choice (the panels' mode row offers the same three).
pub use orcestra_panels::Mode;

/// Parses `vr` / `mr` / `desktop` (the command line's `--mode`).
pub fn parse_mode(s: &str) -> Option<Mode> {
    match s {
        "vr" => Some(Mode::Vr),
        "mr" => Some(Mode::Mr),
        "desktop" => Some(Mode::Desktop),
        _ => None,
    }
}

/// Lower-case name.
pub fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Desktop => "desktop",
        Mode::Vr => "vr",
        Mode::Mr => "mr",
    }
}

/// How MR is shown on this runtime.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MrMethod {
    /// `XR_FB_passthrough`: the passthrough layer first, the projection layer blended over
    /// it with alpha, blend mode OPAQUE.
    FbPassthrough,
    /// The `ALPHA_BLEND` environment blend mode.
    AlphaBlend,
}

/// What a frame does in the mode in effect.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeDecision {
    /// The mode in effect (MR falls back to VR where it cannot be shown).
    pub effective: Mode,
    /// How MR is shown (when `effective` is MR).
    pub mr: Option<MrMethod>,
    /// The environment blend mode for `xrEndFrame`.
    pub blend_mode: xr::EnvironmentBlendMode,
    /// Submit the passthrough layer before the projection layer.
    pub passthrough_layer: bool,
    /// Clear to transparent and skip the virtual floor (the room shows through).
    pub transparent_background: bool,
    /// Why the choice was not honoured, for a panel.
    pub note: Option<&'static str>,
}

/// Decides what `choice` means here. The FB extension wins over a real alpha blend mode
/// (it can do more: layers, pausing), as on Quest.
pub fn decide(choice: Mode, caps: &Capabilities, passthrough_created: bool) -> ModeDecision {
    let vr = |note| ModeDecision {
        effective: Mode::Vr,
        mr: None,
        blend_mode: xr::EnvironmentBlendMode::OPAQUE,
        passthrough_layer: false,
        transparent_background: false,
        note,
    };
    match choice {
        Mode::Vr => vr(None),
        Mode::Desktop => vr(Some(
            "the desktop mode is the orcestra desktop window; the headset stays in VR",
        )),
        Mode::Mr if caps.fb_passthrough && passthrough_created => ModeDecision {
            effective: Mode::Mr,
            mr: Some(MrMethod::FbPassthrough),
            blend_mode: xr::EnvironmentBlendMode::OPAQUE,
            passthrough_layer: true,
            transparent_background: true,
            note: None,
        },
        Mode::Mr if caps.alpha_blend => ModeDecision {
            effective: Mode::Mr,
            mr: Some(MrMethod::AlphaBlend),
            blend_mode: xr::EnvironmentBlendMode::ALPHA_BLEND,
            passthrough_layer: false,
            transparent_background: true,
            note: None,
        },
        Mode::Mr => vr(Some(
            "MR unavailable: the runtime offers neither XR_FB_passthrough nor ALPHA_BLEND; showing VR",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mr_prefers_fb_passthrough_then_alpha_blend_then_falls_back_to_vr_and_says_so() {
        let mut caps = Capabilities::default();
        let d = decide(Mode::Mr, &caps, false);
        assert_eq!(d.effective, Mode::Vr);
        assert!(d.note.unwrap().contains("MR unavailable"));
        caps.alpha_blend = true;
        let d = decide(Mode::Mr, &caps, false);
        assert_eq!(d.mr, Some(MrMethod::AlphaBlend));
        assert_eq!(d.blend_mode, xr::EnvironmentBlendMode::ALPHA_BLEND);
        caps.fb_passthrough = true;
        let d = decide(Mode::Mr, &caps, true);
        assert_eq!(d.mr, Some(MrMethod::FbPassthrough));
        assert!(d.passthrough_layer && d.transparent_background);
        assert_eq!(d.blend_mode, xr::EnvironmentBlendMode::OPAQUE);
        // The extension without a created layer is no passthrough.
        assert_eq!(
            decide(Mode::Mr, &caps, false).mr,
            Some(MrMethod::AlphaBlend)
        );
        let d = decide(Mode::Vr, &caps, true);
        assert!(!d.passthrough_layer && d.note.is_none());
        assert_eq!(parse_mode("ar"), None);
        assert_eq!(parse_mode("mr"), Some(Mode::Mr));
    }
}
