//! Tools on placed arms: mounting one (the `set_tool` step), and what a grasp plan will do
//! and did, as status lines.

use orcestra_pipeline::{ExecutionReport, Preview};
use orcestra_plan::{Embodiment, ToolModel};
use orcestra_robot_model::ModelRegistry;

use crate::apply::StepOutcome;
use crate::error::OperatorError;
use crate::state::{Level, Operator, PlanStage};

impl Operator {
    /// Mounts `tool` on arm `robot` (`None`: takes it off), in place: the scene, the
    /// pipeline session and the twin take it, so that the next plan solves for its TCP.
    /// Refused while executing, with a plan on screen, for a robot that is not an arm, a
    /// tool that does not fit it, or while it holds an object. The robot's taught waypoints
    /// are dropped (they were checked for the old tool).
    pub(crate) fn set_tool(
        &mut self,
        robot: &str,
        tool: Option<ToolModel>,
    ) -> Result<StepOutcome, OperatorError> {
        self.ensure_idle()?;
        let placed = self
            .scene
            .robot(robot)
            .ok_or_else(|| OperatorError::UnknownRobot(robot.to_owned()))?;
        if placed.model.embodiment() != Embodiment::Manipulator {
            return Err(OperatorError::NotAnArm(robot.to_owned()));
        }
        if let Some(object) = &placed.holding {
            return Err(OperatorError::HoldingObject {
                robot: robot.to_owned(),
                object: object.clone(),
            });
        }
        if matches!(self.stage, PlanStage::Validated(_) | PlanStage::Rejected(_)) {
            return Err(OperatorError::PlanOnScreen);
        }
        let mut changed = placed.clone();
        changed.tool = tool;
        ModelRegistry::shared()
            .tool_of(&changed)
            .map_err(|source| OperatorError::ToolDoesNotFit {
                robot: robot.to_owned(),
                tool: tool.map_or("none", |t| t.key()).to_owned(),
                source: Box::new(source),
            })?;
        if placed.tool == tool {
            return Ok(StepOutcome::ToolSet {
                robot: robot.to_owned(),
                tool,
            });
        }
        let before = self.scene.clone();
        if let Some(r) = self.scene.robot_mut(robot) {
            r.tool = tool;
        }
        if let Err(e) = self.scene_changed() {
            // Keep the session usable: back to the scene that worked.
            self.scene = before;
            self.scene_changed()?;
            return Err(e);
        }
        if self.selected.as_deref() == Some(robot) {
            self.waypoints.clear();
            self.waypoints_executed = false;
        }
        let name = tool.map_or("no tool", |t| t.display_name());
        self.say(Level::Info, format!("`{robot}` now carries {name}"));
        Ok(StepOutcome::ToolSet {
            robot: robot.to_owned(),
            tool,
        })
    }
}

/// What a previewed plan's grasps will do, one line each: `grasp orange cube (top_down,
/// 50 mm), put down on surface:table_b at (0.160, 0.480, 0.775)`. Empty for a plan without
/// grasps.
pub fn grasp_notes(preview: &Preview) -> Vec<String> {
    let Preview::Arm { grasps, .. } = preview else {
        return Vec::new();
    };
    grasps
        .iter()
        .map(|g| {
            let mut line = format!("grasp {} ({}", g.object, g.style);
            if g.object_width_m > 0.0 {
                line.push_str(&format!(", {:.0} mm", g.object_width_m * 1000.0));
            }
            line.push(')');
            match (&g.support, g.planned_position, g.release_target) {
                (support, Some([x, y, z]), _) => {
                    let on = support.as_deref().unwrap_or("its support");
                    line.push_str(&format!(", put down on {on} at ({x:.3}, {y:.3}, {z:.3})"));
                }
                (Some(on), None, _) => line.push_str(&format!(", put down on {on}")),
                (None, None, Some(_)) => line.push_str(", released"),
                (None, None, None) => line.push_str(", held at the end"),
            }
            line
        })
        .collect()
}

/// What an execution did to objects, one line each: where every moved object ended, and a
/// grasp still held at the end.
pub fn execution_notes(report: &ExecutionReport) -> Vec<String> {
    let mut lines: Vec<String> = report
        .objects_moved
        .iter()
        .map(|m| {
            let [x, y, z] = m.final_position;
            format!("{} ended at ({x:.3}, {y:.3}, {z:.3})", m.label)
        })
        .collect();
    lines.extend(
        report
            .grasps
            .iter()
            .filter(|g| g.released_at_s.is_none())
            .map(|g| format!("`{}` still holds {}", report.robot_id, g.object)),
    );
    lines
}

/// Why the twin stopped an execution, in words: the abort reason (a grasp abort names its
/// object and what was seen), `None` when it completed.
pub fn abort_text(report: &ExecutionReport) -> Option<String> {
    match &report.outcome {
        orcestra_pipeline::Outcome::Completed => None,
        orcestra_pipeline::Outcome::Aborted { reason } => Some(reason.to_string()),
    }
}
