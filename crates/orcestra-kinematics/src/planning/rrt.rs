//! RRT-Connect (Kuffner & LaValle 2000) in joint space, with shortcutting and densification.
//!
//! The planner knows nothing of geometry: the caller says whether a configuration is free
//! (the pipeline asks the shared collision model of scene, other robots and self). A
//! segment is free when every configuration on it, at most [`RrtOptions::resolution_rad`]
//! apart in every joint, is free: the same resolution validation sweeps at, so a path the
//! planner returns is one validation accepts.
//!
//! Sampling is seeded ([`RrtOptions::seed`]): the same query gives the same path, and a
//! path found before the budget ends does not depend on the machine's speed.

use std::time::{Duration, Instant};

use crate::ik::SplitMix64;

/// Settings of a sampling-based search.
#[derive(Debug, Clone, PartialEq)]
pub struct RrtOptions {
    /// Largest joint-space step of one tree extension (max norm), rad (default 0.3).
    pub step_rad: f64,
    /// Largest joint change between two checked configurations on a segment, rad
    /// (default 0.01, the validation sweep's step).
    pub resolution_rad: f64,
    /// Wall-clock budget of the search, shortcutting included (default 1 s).
    pub budget: Duration,
    /// Largest number of samples drawn (default 20,000).
    pub max_samples: usize,
    /// Shortcutting attempts on the path found (default 60).
    pub shortcut_attempts: usize,
    /// Seed of the sampler.
    pub seed: u64,
}

impl Default for RrtOptions {
    fn default() -> Self {
        RrtOptions {
            step_rad: 0.3,
            resolution_rad: 0.01,
            budget: Duration::from_secs(1),
            max_samples: 20_000,
            shortcut_attempts: 60,
            seed: 0x0bc0_77a5_eed5,
        }
    }
}

/// Why no path was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RrtError {
    /// The start configuration itself is not free.
    #[error("the start configuration is in collision")]
    StartNotFree,
    /// No goal configuration is free (or none was given).
    #[error("no goal configuration is free")]
    NoFreeGoal,
    /// The budget ran out before the trees met.
    #[error("no path found within {budget_ms} ms ({samples} samples)")]
    Timeout {
        /// The budget, ms.
        budget_ms: u64,
        /// Samples drawn.
        samples: usize,
    },
    /// All samples were drawn before the trees met.
    #[error("no path found in {samples} samples")]
    Exhausted {
        /// Samples drawn.
        samples: usize,
    },
    /// Options or configurations that cannot be planned with.
    #[error("invalid planning input: {0}")]
    Invalid(&'static str),
}

/// Whether every configuration on the straight segment `a → b`, at most `resolution` apart
/// in every joint, is free (`a` itself is not checked).
pub fn segment_free(
    a: &[f64],
    b: &[f64],
    resolution: f64,
    is_free: &mut dyn FnMut(&[f64]) -> bool,
) -> bool {
    let span = max_abs_difference(a, b);
    let steps = (span / resolution).ceil().max(1.0) as usize;
    let mut q = vec![0.0; a.len()];
    // Coarse to fine (van der Corput order) finds a blocking obstacle early.
    for k in bisection_order(steps) {
        let t = k as f64 / steps as f64;
        for ((v, x), y) in q.iter_mut().zip(a).zip(b) {
            *v = x + t * (y - x);
        }
        if !is_free(&q) {
            return false;
        }
    }
    true
}

/// Indices `1..=steps` ordered coarse to fine: the end first, then halves, quarters, ...
fn bisection_order(steps: usize) -> Vec<usize> {
    let mut order = Vec::with_capacity(steps);
    let mut seen = vec![false; steps + 1];
    seen[0] = true;
    order.push(steps);
    seen[steps] = true;
    let mut stride = steps.next_power_of_two();
    while stride > 1 {
        stride /= 2;
        let mut k = stride;
        while k < steps {
            if !seen[k] {
                seen[k] = true;
                order.push(k);
            }
            k += stride;
        }
    }
    for (k, s) in seen.iter().enumerate() {
        if !s {
            order.push(k);
        }
    }
    order
}

/// Largest absolute joint difference.
pub fn max_abs_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

struct Tree {
    nodes: Vec<Vec<f64>>,
    parents: Vec<usize>,
}

impl Tree {
    fn rooted(roots: &[Vec<f64>]) -> Tree {
        Tree {
            nodes: roots.to_vec(),
            parents: (0..roots.len()).collect(),
        }
    }

    fn nearest(&self, q: &[f64]) -> usize {
        let mut best = (0, f64::INFINITY);
        for (i, n) in self.nodes.iter().enumerate() {
            let d: f64 = n.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum();
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    /// Path from node `i` back to its root, root last.
    fn branch(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = vec![self.nodes[i].clone()];
        while self.parents[i] != i {
            i = self.parents[i];
            out.push(self.nodes[i].clone());
        }
        out
    }
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

/// Steps from the tree's nearest node towards `q` by at most `step`; the new node's index.
fn extend(
    tree: &mut Tree,
    q: &[f64],
    options: &RrtOptions,
    is_free: &mut dyn FnMut(&[f64]) -> bool,
) -> Extend {
    let near = tree.nearest(q);
    let from = tree.nodes[near].clone();
    let span = max_abs_difference(&from, q);
    let (target, reached) = if span <= options.step_rad {
        (q.to_vec(), true)
    } else {
        let t = options.step_rad / span;
        (
            from.iter().zip(q).map(|(a, b)| a + t * (b - a)).collect(),
            false,
        )
    };
    if !is_free(&target) || !segment_free(&from, &target, options.resolution_rad, is_free) {
        return Extend::Trapped;
    }
    tree.nodes.push(target);
    tree.parents.push(near);
    let i = tree.nodes.len() - 1;
    if reached {
        Extend::Reached(i)
    } else {
        Extend::Advanced(i)
    }
}

/// Extends repeatedly towards `q` until it is reached or blocked.
fn connect(
    tree: &mut Tree,
    q: &[f64],
    options: &RrtOptions,
    is_free: &mut dyn FnMut(&[f64]) -> bool,
) -> Extend {
    loop {
        match extend(tree, q, options, is_free) {
            Extend::Advanced(_) => continue,
            other => return other,
        }
    }
}

/// A collision-free joint path from `start` to one of `goals` (tried as roots of one goal
/// tree, so the planner picks whichever it reaches), sampling uniformly within
/// `[lower, upper]`. The path starts at `start`, ends at a goal, is shortcut and has free
/// straight segments between its vertices.
pub fn rrt_connect(
    start: &[f64],
    goals: &[Vec<f64>],
    lower: &[f64],
    upper: &[f64],
    options: &RrtOptions,
    is_free: &mut dyn FnMut(&[f64]) -> bool,
) -> Result<Vec<Vec<f64>>, RrtError> {
    let dof = start.len();
    if lower.len() != dof || upper.len() != dof || goals.iter().any(|g| g.len() != dof) {
        return Err(RrtError::Invalid(
            "joint vectors and bounds differ in length",
        ));
    }
    if !(options.step_rad > 0.0 && options.resolution_rad > 0.0) {
        return Err(RrtError::Invalid("step and resolution must be positive"));
    }
    if lower
        .iter()
        .zip(upper)
        .any(|(l, u)| !(l.is_finite() && u.is_finite() && l <= u))
    {
        return Err(RrtError::Invalid(
            "sampling bounds must be finite and ordered",
        ));
    }
    let started = Instant::now();
    if !is_free(start) {
        return Err(RrtError::StartNotFree);
    }
    let free_goals: Vec<Vec<f64>> = goals.iter().filter(|g| is_free(g)).cloned().collect();
    if free_goals.is_empty() {
        return Err(RrtError::NoFreeGoal);
    }
    // A straight segment to a goal needs no search.
    for g in &free_goals {
        if segment_free(start, g, options.resolution_rad, is_free) {
            return Ok(vec![start.to_vec(), g.clone()]);
        }
    }
    let mut rng = SplitMix64::new(options.seed);
    let mut start_tree = Tree::rooted(&[start.to_vec()]);
    let mut goal_tree = Tree::rooted(&free_goals);
    let mut sample = vec![0.0; dof];
    let mut swapped = false;
    for samples in 0..options.max_samples {
        if started.elapsed() > options.budget {
            return Err(RrtError::Timeout {
                budget_ms: options.budget.as_millis() as u64,
                samples,
            });
        }
        for ((s, l), u) in sample.iter_mut().zip(lower).zip(upper) {
            *s = l + rng.next_f64() * (u - l);
        }
        let (a, b) = if swapped {
            (&mut goal_tree, &mut start_tree)
        } else {
            (&mut start_tree, &mut goal_tree)
        };
        let new = match extend(a, &sample, options, is_free) {
            Extend::Trapped => None,
            Extend::Advanced(i) | Extend::Reached(i) => Some(i),
        };
        if let Some(i) = new {
            let q_new = a.nodes[i].clone();
            if let Extend::Reached(j) = connect(b, &q_new, options, is_free) {
                let (from_start, from_goal) = if swapped { (j, i) } else { (i, j) };
                let mut path = start_tree.branch(from_start);
                path.reverse();
                let mut rest = goal_tree.branch(from_goal);
                rest.remove(0); // the meeting configuration is already the path's last
                path.extend(rest);
                let remaining = options.budget.saturating_sub(started.elapsed());
                return Ok(shortcut(path, options, remaining, &mut rng, is_free));
            }
        }
        swapped = !swapped;
    }
    Err(RrtError::Exhausted {
        samples: options.max_samples,
    })
}

/// Random shortcutting: joins two random vertices by a straight segment where it is free,
/// dropping the vertices between; then drops every vertex whose neighbours see each other.
fn shortcut(
    mut path: Vec<Vec<f64>>,
    options: &RrtOptions,
    budget: Duration,
    rng: &mut SplitMix64,
    is_free: &mut dyn FnMut(&[f64]) -> bool,
) -> Vec<Vec<f64>> {
    let started = Instant::now();
    for _ in 0..options.shortcut_attempts {
        if path.len() < 3 || started.elapsed() > budget {
            break;
        }
        let n = path.len();
        let i = (rng.next_u64() % n as u64) as usize;
        let j = (rng.next_u64() % n as u64) as usize;
        let (i, j) = (i.min(j), i.max(j));
        if j < i + 2 {
            continue;
        }
        if segment_free(&path[i], &path[j], options.resolution_rad, is_free) {
            path.drain(i + 1..j);
        }
    }
    let mut i = 0;
    while i + 2 < path.len() && started.elapsed() <= budget {
        if segment_free(&path[i], &path[i + 2], options.resolution_rad, is_free) {
            path.remove(i + 1);
        } else {
            i += 1;
        }
    }
    path
}

/// The polyline through `vertices` sampled at most `resolution` apart in every joint, every
/// vertex included, no sample repeated.
pub fn densify(vertices: &[Vec<f64>], resolution: f64) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::new();
    for pair in vertices.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let span = max_abs_difference(a, b);
        if span == 0.0 {
            continue;
        }
        let steps = (span / resolution).ceil().max(1.0) as usize;
        if out.is_empty() {
            out.push(a.clone());
        }
        for k in 1..=steps {
            let t = k as f64 / steps as f64;
            out.push(if k == steps {
                b.clone()
            } else {
                a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect()
            });
        }
    }
    if out.is_empty()
        && let Some(first) = vertices.first()
    {
        out.push(first.clone());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2-D square world with a wall at x ∈ [0.4, 0.6] except for a gap at y > 0.8.
    fn wall(q: &[f64]) -> bool {
        !((0.4..=0.6).contains(&q[0]) && q[1] < 0.8)
    }

    #[test]
    fn finds_the_gap_and_every_segment_is_free() {
        let options = RrtOptions {
            step_rad: 0.1,
            resolution_rad: 0.005,
            ..RrtOptions::default()
        };
        let mut free = |q: &[f64]| wall(q);
        let path = rrt_connect(
            &[0.1, 0.1],
            &[vec![0.9, 0.1]],
            &[0.0, 0.0],
            &[1.0, 1.0],
            &options,
            &mut free,
        )
        .unwrap();
        assert_eq!(path.first().unwrap(), &vec![0.1, 0.1]);
        assert_eq!(path.last().unwrap(), &vec![0.9, 0.1]);
        assert!(path.len() >= 3, "a wall needs a detour: {path:?}");
        for pair in path.windows(2) {
            assert!(segment_free(&pair[0], &pair[1], 0.005, &mut free));
        }
        // Goes through the gap.
        assert!(path.iter().any(|q| q[1] > 0.75), "{path:?}");
    }

    #[test]
    fn a_free_straight_line_is_returned_as_is() {
        let mut free = |_: &[f64]| true;
        let path = rrt_connect(
            &[0.0, 0.0],
            &[vec![1.0, 1.0]],
            &[-2.0, -2.0],
            &[2.0, 2.0],
            &RrtOptions::default(),
            &mut free,
        )
        .unwrap();
        assert_eq!(path, vec![vec![0.0, 0.0], vec![1.0, 1.0]]);
    }

    #[test]
    fn an_enclosed_goal_ends_in_timeout_or_exhaustion_never_a_path() {
        // The goal sits in a closed box: unreachable.
        let mut free = |q: &[f64]| {
            let inside = (0.7..=0.9).contains(&q[0]) && (0.7..=0.9).contains(&q[1]);
            let shell = (0.6..=1.0).contains(&q[0]) && (0.6..=1.0).contains(&q[1]);
            inside || !shell
        };
        let options = RrtOptions {
            budget: Duration::from_millis(100),
            max_samples: 2_000,
            ..RrtOptions::default()
        };
        let started = Instant::now();
        let result = rrt_connect(
            &[0.1, 0.1],
            &[vec![0.8, 0.8]],
            &[0.0, 0.0],
            &[1.2, 1.2],
            &options,
            &mut free,
        );
        assert!(
            matches!(
                result,
                Err(RrtError::Timeout { .. } | RrtError::Exhausted { .. })
            ),
            "{result:?}"
        );
        assert!(started.elapsed() < Duration::from_secs(2));
    }

    #[test]
    fn start_and_goal_in_collision_are_named() {
        let mut blocked = |q: &[f64]| q[0] > 0.5;
        let o = RrtOptions::default();
        let r = rrt_connect(&[0.0], &[vec![1.0]], &[0.0], &[1.0], &o, &mut blocked);
        assert_eq!(r, Err(RrtError::StartNotFree));
        let mut blocked = |q: &[f64]| q[0] < 0.5;
        let r = rrt_connect(&[0.0], &[vec![1.0]], &[0.0], &[1.0], &o, &mut blocked);
        assert_eq!(r, Err(RrtError::NoFreeGoal));
    }

    #[test]
    fn the_same_query_gives_the_same_path() {
        let options = RrtOptions {
            step_rad: 0.1,
            resolution_rad: 0.005,
            ..RrtOptions::default()
        };
        let run = || {
            let mut free = |q: &[f64]| wall(q);
            rrt_connect(
                &[0.1, 0.1],
                &[vec![0.9, 0.1]],
                &[0.0, 0.0],
                &[1.0, 1.0],
                &options,
                &mut free,
            )
            .unwrap()
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn densify_keeps_vertices_and_spacing() {
        let v = vec![vec![0.0, 0.0], vec![0.1, 0.0], vec![0.1, 0.25]];
        let d = densify(&v, 0.01);
        assert_eq!(d.first(), v.first());
        assert_eq!(d.last(), v.last());
        assert!(d.contains(&v[1]));
        for pair in d.windows(2) {
            let step = max_abs_difference(&pair[0], &pair[1]);
            assert!(step > 0.0 && step <= 0.01 + 1e-12);
        }
    }

    #[test]
    fn bisection_order_visits_every_step_once() {
        for steps in [1, 2, 3, 7, 8, 100] {
            let mut o = bisection_order(steps);
            assert_eq!(o[0], steps);
            o.sort_unstable();
            assert_eq!(o, (1..=steps).collect::<Vec<_>>());
        }
    }
}
