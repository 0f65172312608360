//! The headset front end (OpenXR), filled in by the XR work.
