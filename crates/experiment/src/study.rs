//! The study's design: which cells, how many trials, what each trial gets.

use prompter::Mode;
use serde::{Deserialize, Serialize};

/// A method of the comparison: VLM output kind and reprompt budget (or pure TAMP).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Method {
    /// `None` = pure TAMP on the whole goal (no VLM decomposition).
    pub mode: Option<Mode>,
    /// N_reprompt.
    pub reprompts: u32,
}

impl Method {
    /// A short label, e.g. `subgoals r=1`.
    pub fn label(&self) -> String {
        match self.mode {
            Some(m) => format!("{} r={}", m.noun(), self.reprompts),
            None => "pure TAMP".to_string(),
        }
    }
}

/// One cell of the study: a method on a problem variant.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    /// The method.
    pub method: Method,
    /// The scene variant (`obstacles-dual` ...).
    pub variant: String,
}

/// What one trial runs with.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Trial {
    /// The cell.
    pub cell: Cell,
    /// Trial index within the cell.
    pub index: u32,
    /// Which of the VLM's plans this trial draws (0..plans_per_task).
    pub plan: u32,
    /// Seed of the TAMP calls.
    pub seed: u64,
}

/// The study.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Study {
    /// Methods compared.
    pub methods: Vec<Method>,
    /// Problem variants, in plot order.
    pub variants: Vec<String>,
    /// Trials per cell.
    pub trials: u32,
    /// VLM plans asked for per task; each trial draws one.
    pub plans_per_task: u32,
    /// Seed of the plan draws and TAMP seeds.
    pub seed: u64,
}

impl Study {
    /// The paper's study: subgoals and actions x N_reprompt in {0, 1, 2} x the four variants.
    pub fn paper(trials: u32, with_pure_tamp: bool) -> Self {
        let mut methods = Vec::new();
        for mode in [Mode::Subgoals, Mode::Actions] {
            for reprompts in 0..=2 {
                methods.push(Method {
                    mode: Some(mode),
                    reprompts,
                });
            }
        }
        if with_pure_tamp {
            methods.push(Method {
                mode: None,
                reprompts: 0,
            });
        }
        Study {
            methods,
            variants: [
                "easy-single",
                "easy-dual",
                "obstacles-single",
                "obstacles-dual",
            ]
            .map(String::from)
            .to_vec(),
            trials,
            plans_per_task: 5,
            seed: 0,
        }
    }

    /// Every trial of the study, in a fixed order. The plan a trial draws depends only on
    /// (variant, mode, trial index), so every reprompt budget sees the same draws.
    pub fn trials(&self) -> Vec<Trial> {
        let mut out = Vec::new();
        for variant in &self.variants {
            for method in &self.methods {
                for index in 0..self.trials {
                    let key = format!("{variant}/{:?}/{index}", method.mode);
                    let h = mix(self.seed, &key);
                    out.push(Trial {
                        cell: Cell {
                            method: *method,
                            variant: variant.clone(),
                        },
                        index,
                        plan: (h % u64::from(self.plans_per_task.max(1))) as u32,
                        seed: mix(self.seed ^ 0x5eed, &key),
                    });
                }
            }
        }
        out
    }
}

/// A stable 64-bit hash (FNV-1a) of a seed and a key.
fn mix(seed: u64, key: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ seed;
    for b in key.as_bytes() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_study_has_six_methods_four_variants() {
        let s = Study::paper(30, false);
        assert_eq!(s.methods.len(), 6);
        assert_eq!(s.trials().len(), 6 * 4 * 30);
        assert!(s.trials().iter().all(|t| t.plan < 5));
        let with = Study::paper(2, true);
        assert_eq!(with.methods.len(), 7);
    }

    #[test]
    fn reprompt_budgets_share_plan_draws() {
        let s = Study::paper(10, false);
        let t = s.trials();
        let draws = |r: u32| {
            t.iter()
                .filter(|x| {
                    x.cell.variant == "easy-dual"
                        && x.cell.method.reprompts == r
                        && x.cell.method.mode == Some(Mode::Subgoals)
                })
                .map(|x| (x.plan, x.seed))
                .collect::<Vec<_>>()
        };
        assert_eq!(draws(0), draws(2));
        let plans: std::collections::HashSet<u32> = draws(0).iter().map(|d| d.0).collect();
        assert!(
            plans.len() > 1,
            "ten trials draw more than one of the five plans"
        );
    }
}
