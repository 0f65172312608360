//! The operator's egui panels, window-free (filled in by the panels work).
