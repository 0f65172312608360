//! Grasp planning from a grounding (work in progress).
