//! Object reduction (the paper's Sec. IV-C and the published reducers): plan first with the
//! goal's objects only, then grow the set with the objects that got in the way.

use std::collections::{BTreeMap, BTreeSet};

use world::relations::Relation;
use world::{Object, Scene};

/// Objects collided with at least this fraction of the most-hit object's count are kept.
pub const COLLIDED_FRACTION: f64 = 0.3;

/// The collided objects worth adding: hit at least 30 % as often as the most-hit one.
pub fn significant(collided: &BTreeMap<String, u32>) -> Vec<String> {
    let top = collided.values().copied().max().unwrap_or(0);
    collided
        .iter()
        .filter(|(_, n)| top > 0 && f64::from(**n) >= COLLIDED_FRACTION * f64::from(top))
        .map(|(k, _)| k.clone())
        .collect()
}

fn area(o: &Object) -> f64 {
    o.surface
        .map(|s| (s.max[0] - s.min[0]).max(0.0) * (s.max[1] - s.min[1]).max(0.0))
        .unwrap_or(0.0)
}

/// The planning objects of attempt `attempt` (1-based) for a subproblem naming `goal_objects`.
///
/// 1. The goal's objects, what the hands hold, and what those rest on (transitively).
/// 2. Plus the objects collided with so far (see [`significant`]) and, when movables joined,
///    the largest surface each of them may be put down on.
/// 3. Plus every joint of a body one of the included surfaces or spaces belongs to (the doors
///    in front of a shelf or inside a cabinet).
pub fn planning_objects(
    scene: &Scene,
    relations: &[Relation],
    goal_objects: &[String],
    attempt: u32,
    collided: &BTreeMap<String, u32>,
) -> Vec<String> {
    let known = |n: &str| scene.objects.iter().any(|o| o.name == n);
    let mut set: BTreeSet<String> = goal_objects.iter().filter(|n| known(n)).cloned().collect();
    for r in relations {
        if let Relation::Holding(_, o) = r {
            set.insert(o.clone());
        }
    }
    if attempt >= 2 {
        let mut added_movables = Vec::new();
        for c in significant(collided) {
            let movable = scene.objects.iter().any(|o| o.name == c && o.roles.movable);
            if known(&c) && set.insert(c.clone()) && movable {
                added_movables.push(c);
            }
        }
        for m in added_movables {
            let best = scene
                .objects
                .iter()
                .filter(|s| s.roles.surface && s.name != m && scene.may_place(&m, &s.name))
                .max_by(|a, b| area(a).total_cmp(&area(b)));
            if let Some(s) = best {
                set.insert(s.name.clone());
            }
        }
    }
    add_supporters(relations, &mut set);
    if attempt >= 3 {
        let bodies: BTreeSet<usize> = scene
            .objects
            .iter()
            .filter(|o| {
                set.contains(&o.name) && (o.roles.surface || o.roles.space) && !o.roles.movable
            })
            .map(|o| o.body)
            .collect();
        for j in scene
            .objects
            .iter()
            .filter(|o| o.joint.is_some() && bodies.contains(&o.body))
        {
            set.insert(j.name.clone());
        }
    }
    set.into_iter().collect()
}

/// Adds what every included object rests on or is inside of, until nothing changes.
fn add_supporters(relations: &[Relation], set: &mut BTreeSet<String>) {
    loop {
        let mut changed = false;
        for r in relations {
            if let Relation::On(o, s) | Relation::In(o, s) = r
                && set.contains(o)
                && set.insert(s.clone())
            {
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collided_objects_below_thirty_percent_are_ignored() {
        let c: BTreeMap<String, u32> = [
            ("pot-lid".to_string(), 10),
            ("pot-body".to_string(), 3),
            ("sink".to_string(), 2),
        ]
        .into_iter()
        .collect();
        assert_eq!(
            significant(&c),
            vec!["pot-body".to_string(), "pot-lid".to_string()]
        );
        assert!(significant(&BTreeMap::new()).is_empty());
    }

    #[test]
    fn supporters_are_added_transitively() {
        let rel = vec![
            Relation::On("pot-lid".into(), "pot-body".into()),
            Relation::On("pot-body".into(), "sink-bottom".into()),
        ];
        let mut set: BTreeSet<String> = ["pot-lid".to_string()].into_iter().collect();
        add_supporters(&rel, &mut set);
        assert!(set.contains("pot-body") && set.contains("sink-bottom"));
    }
}
