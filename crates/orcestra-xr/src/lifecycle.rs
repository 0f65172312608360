//! The OpenXR session state machine as plain data: what the front end does on each state
//! change (IDLE → READY → SYNCHRONIZED → VISIBLE → FOCUSED → … → STOPPING → IDLE → EXITING,
//! or LOSS_PENDING), tested without a runtime.

use openxr as xr;

/// What the frame loop must do after a session state change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LifecycleAction {
    /// Nothing.
    None,
    /// READY: `xrBeginSession`, start the frame loop.
    Begin,
    /// STOPPING: stop the frame loop, `xrEndSession`.
    End,
    /// EXITING: the session is over; leave (the operator's work is kept).
    Exit,
    /// LOSS_PENDING: the session is lost; destroy it and create a new one when the runtime
    /// is back (the operator's work is kept and shown again).
    Recreate,
}

/// The session's phase as the frame loop sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Lifecycle {
    /// The last state the runtime reported.
    pub state: Option<xr::SessionState>,
    /// Between `xrBeginSession` and `xrEndSession`: frames are waited, begun and ended.
    pub running: bool,
    /// FOCUSED was reached at least once (input is delivered).
    pub was_focused: bool,
}

impl Lifecycle {
    /// Applies a state change; returns what to do.
    pub fn on_state(&mut self, state: xr::SessionState) -> LifecycleAction {
        self.state = Some(state);
        match state {
            xr::SessionState::READY if !self.running => {
                self.running = true;
                LifecycleAction::Begin
            }
            xr::SessionState::STOPPING if self.running => {
                self.running = false;
                LifecycleAction::End
            }
            xr::SessionState::FOCUSED => {
                self.was_focused = true;
                LifecycleAction::None
            }
            xr::SessionState::EXITING => {
                self.running = false;
                LifecycleAction::Exit
            }
            xr::SessionState::LOSS_PENDING => {
                self.running = false;
                LifecycleAction::Recreate
            }
            _ => LifecycleAction::None,
        }
    }

    /// Input is delivered (FOCUSED).
    pub fn focused(&self) -> bool {
        self.state == Some(xr::SessionState::FOCUSED)
    }

    /// Frames should be rendered (VISIBLE or FOCUSED).
    pub fn visible(&self) -> bool {
        matches!(
            self.state,
            Some(xr::SessionState::VISIBLE | xr::SessionState::FOCUSED)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use xr::SessionState as S;

    #[test]
    fn a_normal_session_begins_once_ends_once_and_exits() {
        let mut l = Lifecycle::default();
        let actions: Vec<_> = [
            S::IDLE,
            S::READY,
            S::SYNCHRONIZED,
            S::VISIBLE,
            S::FOCUSED,
            S::VISIBLE,
            S::SYNCHRONIZED,
            S::STOPPING,
            S::IDLE,
            S::EXITING,
        ]
        .into_iter()
        .map(|s| l.on_state(s))
        .collect();
        use LifecycleAction::*;
        assert_eq!(
            actions,
            [None, Begin, None, None, None, None, None, End, None, Exit]
        );
        assert!(l.was_focused && !l.running);
    }

    #[test]
    fn loss_pending_recreates_and_a_repeated_ready_does_not_begin_twice() {
        let mut l = Lifecycle::default();
        assert_eq!(l.on_state(S::READY), LifecycleAction::Begin);
        assert_eq!(l.on_state(S::READY), LifecycleAction::None);
        assert!(l.running);
        assert_eq!(l.on_state(S::LOSS_PENDING), LifecycleAction::Recreate);
        assert!(!l.running && !l.visible());
        // A STOPPING without a running session ends nothing.
        assert_eq!(l.on_state(S::STOPPING), LifecycleAction::None);
    }
}
