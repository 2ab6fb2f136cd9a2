//! Checks a [`ScenarioSpec`] before anything is built. The first problem found is returned,
//! naming the field and the reason.

use super::spec::*;
use crate::algorithms::{Robots, Team};
use crate::check::{Checked as R, err, finite, finite_all, non_negative, positive};
#[cfg(test)]
use crate::plant::Shape;
use crate::record::{RecordingSize, Shape as RecordShape};

/// Two attachment points closer than this are "the same point".
pub const SAME_POINT_M: f64 = 1e-9;

pub fn validate(s: &ScenarioSpec) -> R {
    validate_payload(&s.payload)?;
    validate_robots(&s.robots)?;
    let n = s.robots.len() as u32;
    s.graph.validate(n)?;
    // The algorithm's section, against the team's size, timing and channel (the general
    // checks of dt and the channel first: the section's own checks build on them).
    positive("dt_s", s.dt_s)?;
    let team = Team::of(s);
    s.algorithm.algorithm().validate(&team)?;
    s.verdict
        .validate(&s.algorithm.algorithm().judging(&team))?;
    s.noise.validate()?;
    validate_team_kind(s)?;
    validate_channel(s, n)?;
    finite_all("initial.pose", &s.initial.pose)?;
    finite_all("initial.twist", &s.initial.twist)?;
    // The load's mass is a lower bound of the total: what the friction's stability needs.
    let (load_mass_kg, _) = crate::plant::MassSpec {
        mass_kg: s.payload.mass_kg,
        inertia_kg_m2: s.payload.inertia_kg_m2,
        density_kg_m2: s.payload.density_kg_m2,
    }
    .resolve(&s.payload.shape);
    s.friction.validate(load_mass_kg, s.dt_s)?;
    for (i, o) in s.obstacles.iter().enumerate() {
        o.validate(&format!("obstacles[{i}]"))?;
    }
    validate_obstacles_clear(s)?;
    if s.execution.threads > MAX_THREADS {
        return err(
            "execution.threads",
            format!(
                "must be at most {MAX_THREADS} (0: one per core), got {}",
                s.execution.threads
            ),
        );
    }
    positive("dt_s", s.dt_s)?;
    if !(1..=1000).contains(&s.execution.physics_substeps) {
        return err(
            "execution.physics_substeps",
            format!("must be in [1, 1000], got {}", s.execution.physics_substeps),
        );
    }
    finite("duration_s", s.duration_s)?;
    if s.duration_s < s.dt_s {
        return err(
            "duration_s",
            format!("must be ≥ dt_s = {}, got {}", s.dt_s, s.duration_s),
        );
    }
    if s.duration_s / s.dt_s > 1e9 {
        return err("duration_s", "more than 10⁹ steps");
    }
    s.record.validate(&recording_shape(s))?;
    Ok(())
}

/// Obstacles exist in the payload world only, and none may touch the load where it starts: the
/// solver would push them apart at once, with a kick that becomes the recorded truth.
fn validate_obstacles_clear(s: &ScenarioSpec) -> R {
    if s.obstacles.is_empty() {
        return Ok(());
    }
    if s.robots.iter().any(|r| r.arm.is_some()) {
        return err(
            "obstacles",
            "the manipulator world has no obstacles: leave obstacles empty for robots with arms",
        );
    }
    match crate::plant::first_overlap(&s.payload.shape, s.initial.pose, &s.obstacles) {
        Some(i) => err(
            format!("obstacles[{i}]"),
            format!(
                "overlaps the payload at its initial pose {:?}: move the obstacle or initial.pose",
                s.initial.pose
            ),
        ),
        None => Ok(()),
    }
}

fn validate_payload(p: &PayloadSpec) -> R {
    p.shape.validate("payload.shape")?;
    match (p.mass_kg, p.density_kg_m2) {
        (Some(m), None) => positive("payload.mass_kg", m)?,
        (None, Some(d)) => positive("payload.density_kg_m2", d)?,
        (Some(_), Some(_)) => {
            return err(
                "payload.density_kg_m2",
                "give either mass_kg or density_kg_m2, not both",
            );
        }
        (None, None) => return err("payload.mass_kg", "give mass_kg or density_kg_m2"),
    }
    if let Some(i) = p.inertia_kg_m2 {
        positive("payload.inertia_kg_m2", i)?;
    }
    finite_all("payload.com_offset_m", &p.com_offset_m)
}

fn validate_robots(robots: &[RobotSpec]) -> R {
    if robots.len() < 2 {
        return err(
            "robots",
            format!("need at least 2 robots, got {}", robots.len()),
        );
    }
    if robots.len() > u32::MAX as usize / 2 {
        return err("robots", "too many robots");
    }
    let arms = robots.iter().filter(|r| r.arm.is_some()).count();
    for (i, r) in robots.iter().enumerate() {
        // Field names are formatted only for a robot that fails (a team may be 10⁶ robots).
        if !r.attach_m.iter().all(|v| v.is_finite()) {
            finite_all(&format!("robots[{i}].attach_m"), &r.attach_m)?;
        }
        if !(r.mass_kg.is_finite() && r.mass_kg >= 0.0) {
            non_negative(&format!("robots[{i}].mass_kg"), r.mass_kg)?;
        }
        if arms > 0 && r.arm.is_none() {
            return err(
                format!("robots[{i}].arm"),
                "a team is all force robots or all manipulators: this one has no arm",
            );
        }
        if r.arm.is_some() && r.mass_kg != 0.0 {
            return err(
                format!("robots[{i}].mass_kg"),
                "a manipulator's mass is in its arm (base_mass_kg, links): leave mass_kg at 0",
            );
        }
    }
    // Sort by x so duplicate points are found in O(n log n) even for big teams.
    let mut order: Vec<usize> = (0..robots.len()).collect();
    order.sort_by(|&a, &b| robots[a].attach_m[0].total_cmp(&robots[b].attach_m[0]));
    for (w, &i) in order.iter().enumerate() {
        for &j in order[w + 1..].iter() {
            let (a, b) = (robots[i].attach_m, robots[j].attach_m);
            if b[0] - a[0] > SAME_POINT_M {
                break;
            }
            if (a[0] - b[0]).hypot(a[1] - b[1]) <= SAME_POINT_M {
                let (lo, hi) = (i.min(j), i.max(j));
                return err(
                    format!("robots[{hi}].attach_m"),
                    format!("robots {lo} and {hi} are attached at the same point {a:?}"),
                );
            }
        }
    }
    Ok(())
}

fn validate_channel(s: &ScenarioSpec, n: u32) -> R {
    s.channel.validate(n)?;
    if s.rounds_per_step > 1000 {
        return err(
            "rounds_per_step",
            format!("must be ≤ 1000, got {}", s.rounds_per_step),
        );
    }
    Ok(())
}

/// The recording a scenario asks for, as [`RecordSpec::size`] measures it.
fn recording_shape(s: &ScenarioSpec) -> RecordShape<'static> {
    let algorithm = s.algorithm.algorithm();
    let n = s.robots.len();
    RecordShape {
        steps: (s.duration_s / s.dt_s).round() as u64,
        n,
        arms: s.robots.iter().any(|r| r.arm.is_some()),
        probe_width: algorithm.probes(n).iter().map(|p| p.width).sum(),
        truth: algorithm.truth_columns(),
    }
}

/// The recording's size: samples, bytes per sample and in all.
#[must_use]
pub fn recording_size(s: &ScenarioSpec) -> RecordingSize {
    s.record.size(&recording_shape(s))
}

/// Force robots and manipulators need different algorithms; manipulators start at rest.
fn validate_team_kind(s: &ScenarioSpec) -> R {
    let arms = s.robots.iter().any(|r| r.arm.is_some());
    match (arms, s.algorithm.algorithm().robots()) {
        (true, Robots::Force) => err(
            "algorithm",
            format!(
                "`{}` drives force robots, but these robots have arms",
                s.algorithm.kind()
            ),
        ),
        (false, Robots::Arms) => err(
            "robots",
            format!(
                "`{}` drives manipulators: every robot needs an `arm`",
                s.algorithm.kind()
            ),
        ),
        _ if arms && s.initial.twist != [0.0; 3] => err(
            "initial.twist",
            "a grasped load starts at rest (the arms' initial velocities are zero)",
        ),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::from_json_str;

    /// Four force robots on a unit disc, transport_pi, with `extra` top-level keys.
    fn spec(extra: &str) -> ScenarioSpec {
        let text = format!(
            r#"{{"payload": {{"shape": {{"kind": "disc", "radius_m": 1.0}}, "mass_kg": 1.0}},
                "robots": [{{"attach_m": [1, 0]}}, {{"attach_m": [0, 1]}},
                           {{"attach_m": [-1, 0]}}, {{"attach_m": [0, -1]}}],
                "algorithm": {{"kind": "transport_pi", "k": 1.0, "k_i": 0.0, "v_des_m_s": [0.1, 0]}},
                "duration_s": 0.1, "dt_s": 0.01 {extra}}}"#
        );
        from_json_str(&text).expect("a well-formed scenario")
    }

    fn polygon(vertices: &[[f64; 2]]) -> R {
        let mut s = spec("");
        s.payload.shape = Shape::Polygon {
            vertices_m: vertices.to_vec(),
        };
        validate(&s)
    }

    fn refused(r: R, field: &str, words: &str) {
        let e = r.expect_err("refused");
        assert_eq!(e.field, field, "{e}");
        assert!(e.reason.contains(words), "{e}");
    }

    const SQUARE: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

    #[test]
    fn a_convex_counter_clockwise_polygon_is_valid() {
        assert_eq!(polygon(&SQUARE), Ok(()));
        assert_eq!(polygon(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), Ok(()));
    }

    #[test]
    fn a_pentagram_turns_left_everywhere_but_is_refused() {
        let star: Vec<[f64; 2]> = [90.0f64, 234.0, 18.0, 162.0, 306.0]
            .iter()
            .map(|a| [a.to_radians().cos(), a.to_radians().sin()])
            .collect();
        refused(polygon(&star), "payload.shape.vertices_m", "crosses itself");
    }

    #[test]
    fn clockwise_concave_degenerate_and_repeated_polygons_are_refused() {
        let f = "payload.shape.vertices_m";
        let mut cw = SQUARE;
        cw.reverse();
        refused(polygon(&cw), f, "clockwise");
        let dart = [[0.0, 0.0], [2.0, -1.0], [0.5, 0.0], [2.0, 1.0]];
        refused(polygon(&dart), f, "convex");
        refused(polygon(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), f, "no area");
        let repeated = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        refused(polygon(&repeated), f, "coincide");
        refused(polygon(&SQUARE[..2]), f, "at least 3");
    }

    #[test]
    fn threads_are_capped() {
        let ok = format!(r#", "execution": {{"threads": {MAX_THREADS}}}"#);
        assert_eq!(validate(&spec(&ok)), Ok(()));
        let many = r#", "execution": {"threads": 20000}"#;
        refused(validate(&spec(many)), "execution.threads", "at most 1024");
    }

    #[test]
    fn an_obstacle_on_the_payload_at_t0_is_refused_by_index() {
        let clear = r#", "obstacles": [{"kind": "wall", "from_m": [-3, 2], "to_m": [3, 2], "thickness_m": 0.1}]"#;
        assert_eq!(validate(&spec(clear)), Ok(()));
        let hit = r#", "obstacles": [
            {"kind": "wall", "from_m": [-3, 2], "to_m": [3, 2], "thickness_m": 0.1},
            {"kind": "box", "center_m": [0.9, 0.0], "half_extents_m": [0.2, 0.2], "angle_rad": 0.0}]"#;
        refused(validate(&spec(hit)), "obstacles[1]", "overlaps the payload");
        // Clear of the load where it starts, even though it would overlap at the origin.
        let moved = format!("{hit}, \"initial\": {{\"pose\": [0, -5, 0]}}");
        assert_eq!(validate(&spec(&moved)), Ok(()));
    }
}
