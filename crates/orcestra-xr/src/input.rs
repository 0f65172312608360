//! Controllers: one action set (aim pose, trigger = select, squeeze = grab, thumbstick,
//! A/B/X/Y, menu) bound for Touch (`oculus/touch_controller`), Touch Plus (with its
//! extension) and `khr/simple_controller` as the fallback; read once per frame into plain
//! [`HandInput`] values the interaction code turns into operator steps.

use nalgebra::Isometry3;
use openxr as xr;

use crate::error::{XrCall, XrError};
use crate::frames::isometry_of_pose;

/// One hand's controls this frame (poses in the reference space, y-up).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HandInput {
    /// The aim pose (ray: origin, −z forward), when tracked.
    pub aim_stage: Option<Isometry3<f64>>,
    /// Trigger (select), 0..1.
    pub trigger: f32,
    /// Squeeze (grab / move), 0..1.
    pub squeeze: f32,
    /// Thumbstick, −1..1 each.
    pub thumbstick: [f32; 2],
    /// A (right) / X (left).
    pub primary: bool,
    /// B (right) / Y (left).
    pub secondary: bool,
    /// Menu (left), or the simple controller's menu.
    pub menu: bool,
}

/// Both hands.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ControllerInput {
    /// Left hand.
    pub left: HandInput,
    /// Right hand.
    pub right: HandInput,
}

/// The action set and its spaces.
pub struct Actions {
    set: xr::ActionSet,
    aim: xr::Action<xr::Posef>,
    trigger: xr::Action<f32>,
    squeeze: xr::Action<f32>,
    thumbstick: xr::Action<xr::Vector2f>,
    primary: xr::Action<bool>,
    secondary: xr::Action<bool>,
    menu: xr::Action<bool>,
    hands: [xr::Path; 2],
    aim_spaces: Vec<xr::Space>,
    /// Right-hand tracker (XR_EXT_hand_tracking), when enabled.
    hand: Option<xr::HandTracker>,
    pinching: bool,
}

/// The interaction profiles bound, with whether each was accepted.
#[derive(Debug, Clone, Default)]
pub struct BoundProfiles {
    /// Profile paths the runtime accepted.
    pub accepted: Vec<&'static str>,
}

impl Actions {
    /// Creates the actions and suggests bindings (`touch_plus`: the Touch Plus extension is
    /// enabled). A profile the runtime refuses is skipped; none accepted is an error.
    pub fn new(
        instance: &xr::Instance,
        touch_plus: bool,
    ) -> Result<(Actions, BoundProfiles), XrError> {
        let set = instance
            .create_action_set("operator", "Operator", 0)
            .call("xrCreateActionSet")?;
        let path = |s: &str| instance.string_to_path(s).call("xrStringToPath");
        let hands = [path("/user/hand/left")?, path("/user/hand/right")?];
        let aim = set
            .create_action::<xr::Posef>("aim", "Aim", &hands)
            .call("xrCreateAction")?;
        let trigger = set
            .create_action::<f32>("select", "Select (trigger)", &hands)
            .call("xrCreateAction")?;
        let squeeze = set
            .create_action::<f32>("grab", "Grab (squeeze)", &hands)
            .call("xrCreateAction")?;
        let thumbstick = set
            .create_action::<xr::Vector2f>("thumbstick", "Push/pull, yaw", &hands)
            .call("xrCreateAction")?;
        let primary = set
            .create_action::<bool>("confirm", "Confirm (A / X)", &hands)
            .call("xrCreateAction")?;
        let secondary = set
            .create_action::<bool>("cancel", "Cancel (B / Y)", &hands)
            .call("xrCreateAction")?;
        let menu = set
            .create_action::<bool>("menu", "Menu", &hands)
            .call("xrCreateAction")?;
        let mut bound = BoundProfiles::default();
        let touch = |profile: &'static str| -> Result<Vec<xr::Binding<'_>>, XrError> {
            let _ = profile;
            let mut b = Vec::new();
            for side in ["left", "right"] {
                let p = |s: &str| path(&format!("/user/hand/{side}/input/{s}"));
                b.push(xr::Binding::new(&aim, p("aim/pose")?));
                b.push(xr::Binding::new(&trigger, p("trigger/value")?));
                b.push(xr::Binding::new(&squeeze, p("squeeze/value")?));
                b.push(xr::Binding::new(&thumbstick, p("thumbstick")?));
            }
            let p = |s: &str| path(s);
            b.push(xr::Binding::new(
                &primary,
                p("/user/hand/right/input/a/click")?,
            ));
            b.push(xr::Binding::new(
                &primary,
                p("/user/hand/left/input/x/click")?,
            ));
            b.push(xr::Binding::new(
                &secondary,
                p("/user/hand/right/input/b/click")?,
            ));
            b.push(xr::Binding::new(
                &secondary,
                p("/user/hand/left/input/y/click")?,
            ));
            b.push(xr::Binding::new(
                &menu,
                p("/user/hand/left/input/menu/click")?,
            ));
            Ok(b)
        };
        let mut profiles: Vec<(&'static str, Vec<xr::Binding<'_>>)> = vec![(
            "/interaction_profiles/oculus/touch_controller",
            touch("touch")?,
        )];
        if touch_plus {
            profiles.push((
                "/interaction_profiles/meta/touch_controller_plus",
                touch("touch_plus")?,
            ));
        }
        let mut simple = Vec::new();
        for side in ["left", "right"] {
            let p = |s: &str| path(&format!("/user/hand/{side}/input/{s}"));
            simple.push(xr::Binding::new(&aim, p("aim/pose")?));
            simple.push(xr::Binding::new(&trigger, p("select/click")?));
            simple.push(xr::Binding::new(&menu, p("menu/click")?));
        }
        profiles.push(("/interaction_profiles/khr/simple_controller", simple));
        for (profile, bindings) in &profiles {
            match instance.suggest_interaction_profile_bindings(path(profile)?, bindings) {
                Ok(()) => bound.accepted.push(profile),
                Err(result) => tracing::warn!(%profile, %result, "bindings refused"),
            }
        }
        if bound.accepted.is_empty() {
            return Err(XrError::Call {
                call: "xrSuggestInteractionProfileBindings (every profile refused)",
                result: xr::sys::Result::ERROR_PATH_UNSUPPORTED,
            });
        }
        drop(profiles);
        Ok((
            Actions {
                set,
                aim,
                trigger,
                squeeze,
                thumbstick,
                primary,
                secondary,
                menu,
                hands,
                aim_spaces: Vec::new(),
                hand: None,
                pinching: false,
            },
            bound,
        ))
    }

    /// Attaches the set to a (new) session and creates the aim spaces (and the right-hand
    /// tracker where `hand_tracking` is enabled).
    pub fn attach(
        &mut self,
        session: &xr::Session<xr::Vulkan>,
        hand_tracking: bool,
    ) -> Result<(), XrError> {
        self.hand = None;
        if hand_tracking {
            match session.create_hand_tracker(xr::Hand::RIGHT) {
                Ok(t) => self.hand = Some(t),
                Err(result) => tracing::warn!(%result, "no hand tracker"),
            }
        }
        session
            .attach_action_sets(&[&self.set])
            .call("xrAttachSessionActionSets")?;
        self.aim_spaces = self
            .hands
            .iter()
            .map(|&hand| {
                self.aim
                    .create_space(session, hand, xr::Posef::IDENTITY)
                    .call("xrCreateActionSpace")
            })
            .collect::<Result<_, _>>()?;
        Ok(())
    }

    /// Syncs and reads both hands at `time`, poses in `space`; a tracked right hand stands in
    /// for an untracked right controller (palm aim, pinch trigger).
    pub fn read(
        &mut self,
        session: &xr::Session<xr::Vulkan>,
        space: &xr::Space,
        time: xr::Time,
    ) -> Result<ControllerInput, XrError> {
        session
            .sync_actions(&[xr::ActiveActionSet::new(&self.set)])
            .call("xrSyncActions")?;
        let mut hands = [HandInput::default(); 2];
        for (i, hand) in hands.iter_mut().enumerate() {
            let path = self.hands[i];
            if let Some(aim_space) = self.aim_spaces.get(i) {
                let location = aim_space.locate(space, time).call("xrLocateSpace")?;
                let valid = location.location_flags.contains(
                    xr::SpaceLocationFlags::POSITION_VALID
                        | xr::SpaceLocationFlags::ORIENTATION_VALID,
                );
                if valid {
                    hand.aim_stage = Some(isometry_of_pose(&location.pose));
                }
            }
            hand.trigger = self
                .trigger
                .state(session, path)
                .call("xrGetActionStateFloat")?
                .current_state;
            hand.squeeze = self
                .squeeze
                .state(session, path)
                .call("xrGetActionStateFloat")?
                .current_state;
            let stick = self
                .thumbstick
                .state(session, path)
                .call("xrGetActionStateVector2f")?
                .current_state;
            hand.thumbstick = [stick.x, stick.y];
            let b = |a: &xr::Action<bool>| {
                a.state(session, path)
                    .call("xrGetActionStateBoolean")
                    .map(|s| s.current_state)
            };
            hand.primary = b(&self.primary)?;
            hand.secondary = b(&self.secondary)?;
            hand.menu = b(&self.menu)?;
        }
        if hands[1].aim_stage.is_none()
            && let Some(tracker) = &self.hand
            && let Ok(Some(joints)) = space.locate_hand_joints(tracker, time)
            && let Some((aim, pinch)) = crate::hands::hand_aim(&joints, self.pinching)
        {
            self.pinching = pinch;
            hands[1].aim_stage = Some(aim);
            hands[1].trigger = if pinch { 1.0 } else { 0.0 };
        }
        Ok(ControllerInput {
            left: hands[0],
            right: hands[1],
        })
    }
}
