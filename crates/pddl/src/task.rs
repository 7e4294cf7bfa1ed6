//! A planning task: a domain plus objects, initial facts and a goal, from files or from code.

use std::path::Path;

use crate::ast::{Atom, Domain, Formula, Problem, Term, Typed};
use crate::error::{ParseError, Span, TaskError};
use crate::ground::GroundTask;
use crate::parse::{parse_domain, parse_problem};

/// A lifted planning task. Build it from a domain and problem file, or programmatically
/// (objects, facts and goal added by code, as the TAMP solver does for each subproblem).
#[derive(Debug, Clone)]
pub struct Task {
    /// The domain.
    pub domain: Domain,
    /// Problem objects (the domain's constants are added to these).
    pub objects: Vec<Typed>,
    /// True ground atoms of the initial state.
    pub init: Vec<Atom>,
    /// Values of static numeric functions used by action costs.
    pub numeric_init: Vec<(Atom, f64)>,
    /// The goal condition (ground: no free variables).
    pub goal: Formula,
    /// Minimise action costs (`:metric minimize (total-cost)`); otherwise every action costs 1.
    pub use_costs: bool,
    /// Name of the problem file, for error messages.
    pub problem_file: String,
}

impl Task {
    /// An empty task over `domain`: no objects, nothing true, goal `true`.
    pub fn new(domain: Domain) -> Self {
        let use_costs = domain.requirements.iter().any(|r| r == "action-costs");
        Task {
            domain,
            objects: Vec::new(),
            init: Vec::new(),
            numeric_init: Vec::new(),
            goal: Formula::truth(),
            use_costs,
            problem_file: "<problem>".to_string(),
        }
    }

    /// Combines a parsed domain and problem.
    pub fn from_problem(domain: Domain, problem: Problem) -> Result<Self, TaskError> {
        if !problem.domain_name.is_empty() && problem.domain_name != domain.name {
            return Err(TaskError::semantic(
                &problem.file,
                Span { line: 1, col: 1 },
                format!(
                    "the problem is for domain `{}` but the domain file defines `{}`; pass the matching domain",
                    problem.domain_name, domain.name
                ),
            ));
        }
        Ok(Task {
            domain,
            objects: problem.objects,
            init: problem.init,
            numeric_init: problem.numeric_init,
            goal: problem.goal.unwrap_or_else(Formula::truth),
            use_costs: problem.minimize_cost,
            problem_file: problem.file,
        })
    }

    /// Parses a domain and a problem from text; the names label errors.
    pub fn parse(
        domain_file: &str,
        domain_text: &str,
        problem_file: &str,
        problem_text: &str,
    ) -> Result<Self, TaskError> {
        let d = parse_domain(domain_file, domain_text)?;
        let p = parse_problem(problem_file, problem_text)?;
        Task::from_problem(d, p)
    }

    /// Reads and parses a domain file and a problem file.
    pub fn from_files(domain: &Path, problem: &Path) -> Result<Self, TaskError> {
        let dt = read_file(domain)?;
        let pt = read_file(problem)?;
        Task::parse(
            &domain.display().to_string(),
            &dt,
            &problem.display().to_string(),
            &pt,
        )
    }

    /// Adds an object of type `ty` (`"object"` for untyped domains).
    pub fn add_object(&mut self, name: &str, ty: &str) {
        self.objects.push(Typed {
            name: name.to_lowercase(),
            types: vec![ty.to_lowercase()],
            span: Span::default(),
        });
    }

    /// Adds a true initial fact `(pred args...)`.
    pub fn add_fact(&mut self, pred: &str, args: &[&str]) {
        self.init.push(Atom {
            pred: pred.to_lowercase(),
            args: args.iter().map(|a| Term::Const(a.to_lowercase())).collect(),
            span: Span::default(),
        });
    }

    /// Sets the goal from text such as `(and (on a b) (not (clear c)))`.
    pub fn set_goal_str(&mut self, text: &str) -> Result<(), ParseError> {
        self.goal = parse_formula("<goal>", text)?;
        Ok(())
    }

    /// Grounds the task (relaxed reachability, static folding, axiom stratification).
    pub fn ground(&self) -> Result<GroundTask, TaskError> {
        let lifted = crate::normalize::normalize(self)?;
        crate::ground::ground(self, lifted)
    }
}

/// Parses one condition (goal description) from text.
pub fn parse_formula(file: &str, text: &str) -> Result<Formula, ParseError> {
    let items = crate::sexpr::read_all(file, text)?;
    match items.as_slice() {
        [one] => crate::parse::formula(file, one),
        [] => Err(ParseError {
            file: file.to_string(),
            span: Span { line: 1, col: 1 },
            message: "expected a condition such as `(on a b)`, found nothing".into(),
        }),
        [_, second, ..] => Err(ParseError {
            file: file.to_string(),
            span: second.span(),
            message: "expected one condition; wrap several in `(and ...)`".into(),
        }),
    }
}

/// Reads a text file, mapping the error to a [`TaskError::Io`].
pub fn read_file(path: &Path) -> Result<String, TaskError> {
    std::fs::read_to_string(path).map_err(|e| TaskError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
