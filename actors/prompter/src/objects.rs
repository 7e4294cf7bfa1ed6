//! The typed planning objects a query offers the VLM.

use serde::{Deserialize, Serialize};

use crate::vocab::{ArgType, Kind, squash};

/// A planning object as the VLM sees it: its name and kinds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanningObject {
    /// Planning name, e.g. `chicken-leg`.
    pub name: String,
    /// Every kind it has (the pot body is movable, surface, space and region).
    pub kinds: Vec<Kind>,
}

/// The planning objects of a scene, looked up by any spelling of their names.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Objects {
    objects: Vec<PlanningObject>,
}

/// Two planning objects whose names are equal once spacing and case are ignored.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("planning objects `{0}` and `{1}` differ only in case or punctuation; rename one")]
pub struct AmbiguousNames(pub String, pub String);

impl Objects {
    /// Builds the set, rejecting names the parser could not tell apart.
    pub fn new(objects: Vec<PlanningObject>) -> Result<Self, AmbiguousNames> {
        for (i, a) in objects.iter().enumerate() {
            for b in &objects[i + 1..] {
                if squash(&a.name) == squash(&b.name) {
                    return Err(AmbiguousNames(a.name.clone(), b.name.clone()));
                }
            }
        }
        Ok(Objects { objects })
    }

    /// All objects in their given order.
    pub fn all(&self) -> &[PlanningObject] {
        &self.objects
    }

    /// The object `spelling` names, ignoring case, spaces, hyphens and underscores.
    pub fn find(&self, spelling: &str) -> Option<&PlanningObject> {
        let key = squash(spelling);
        if key.is_empty() {
            return None;
        }
        self.objects.iter().find(|o| squash(&o.name) == key)
    }

    /// The object name nearest to `spelling` by edit distance, if reasonably near.
    pub fn closest(&self, spelling: &str) -> Option<&str> {
        let key = squash(spelling);
        self.objects
            .iter()
            .map(|o| (edit_distance(&squash(&o.name), &key), o.name.as_str()))
            .filter(|(d, name)| *d <= (squash(name).len() / 3).max(2))
            .min_by_key(|(d, _)| *d)
            .map(|(_, n)| n)
    }

    /// Names of the objects that may fill an argument of type `ty`.
    pub fn accepted_by(&self, ty: ArgType) -> Vec<String> {
        self.objects
            .iter()
            .filter(|o| ty.accepts(&o.kinds))
            .map(|o| o.name.clone())
            .collect()
    }

    /// Names of the objects of one kind.
    pub fn of_kind(&self, kind: Kind) -> Vec<String> {
        self.objects
            .iter()
            .filter(|o| o.kinds.contains(&kind))
            .map(|o| o.name.clone())
            .collect()
    }
}

/// Levenshtein distance over bytes (names are ASCII after squashing).
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.iter().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The chicken-soup kitchen's planning objects, for tests of this crate.
#[cfg(test)]
pub(crate) fn kitchen_for_tests() -> Objects {
    use Kind::*;
    let o = |name: &str, kinds: &[Kind]| PlanningObject {
        name: name.to_string(),
        kinds: kinds.to_vec(),
    };
    Objects::new(vec![
        o("chicken-leg", &[Movable]),
        o("pot-body", &[Movable, Surface, Space, Region]),
        o("pot-lid", &[Movable]),
        o("salt-shaker", &[Movable, Condiment]),
        o("pepper-shaker", &[Movable, Condiment]),
        o("fridge-shelf", &[Surface]),
        o("left-counter", &[Surface]),
        o("right-counter", &[Surface]),
        o("left-stove", &[Surface]),
        o("right-stove", &[Surface]),
        o("sink-bottom", &[Surface]),
        o("pot-bottom", &[Surface]),
        o("cabinet", &[Space]),
        o("fridge-door", &[Door]),
        o("cabinet-left-door", &[Door]),
        o("cabinet-right-door", &[Door]),
        o("left-knob", &[Knob]),
        o("right-knob", &[Knob]),
        o("faucet-handle", &[Knob]),
    ])
    .expect("test objects are distinct")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_any_spelling_and_suggests_near_misses() {
        let k = kitchen_for_tests();
        assert_eq!(
            k.find("Chicken Leg").map(|o| o.name.as_str()),
            Some("chicken-leg")
        );
        assert_eq!(
            k.find("pot_body").map(|o| o.name.as_str()),
            Some("pot-body")
        );
        assert!(k.find("chicken").is_none());
        assert_eq!(k.closest("chiken leg"), Some("chicken-leg"));
        assert_eq!(k.closest("refrigerator"), None);
    }

    #[test]
    fn ambiguous_names_are_rejected() {
        let o = |n: &str| PlanningObject {
            name: n.into(),
            kinds: vec![Kind::Movable],
        };
        assert!(Objects::new(vec![o("pot-lid"), o("pot_lid")]).is_err());
    }
}
