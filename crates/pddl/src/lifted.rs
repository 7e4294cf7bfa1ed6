//! The normalised lifted task: conditions are conjunctions of literals, types are unary
//! static predicates, quantifiers and disjunctions are compiled away (as Fast Downward's
//! translator does: disjunctive preconditions split actions, existentials become extra
//! parameters, universals become derived predicates used negatively).

/// A predicate's role, decided after normalisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PredKind {
    /// Never changed by an action: folded away when grounding.
    Static,
    /// Changed by some action effect.
    Fluent,
    /// Head of an axiom (derived predicate).
    Derived,
}

/// A predicate of the normalised task (domain predicates, type predicates, auxiliaries).
#[derive(Debug, Clone)]
pub(crate) struct PredInfo {
    pub name: String,
    pub arity: usize,
    pub kind: PredKind,
}

/// An argument: a variable of the enclosing schema or an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Arg {
    Var(u32),
    Obj(u32),
}

/// A lifted atom.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) struct LAtom {
    pub pred: u32,
    pub args: Vec<Arg>,
}

/// A literal of a normalised condition.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) enum Cond {
    /// An atom, positive or negated.
    Lit(LAtom, bool),
    /// (In)equality of two arguments.
    Eq(Arg, Arg, bool),
}

/// One normalised effect: under `cond` (over action and local variables), add or delete `atom`.
#[derive(Debug, Clone)]
pub(crate) struct LEffect {
    /// Variables `>= action.num_vars` and `< num_vars` are universally quantified locals.
    pub num_vars: u32,
    pub cond: Vec<Cond>,
    pub add: bool,
    pub atom: LAtom,
}

/// A term of an action's cost.
#[derive(Debug, Clone)]
pub(crate) enum LCost {
    Const(f64),
    Function(String, Vec<Arg>),
}

/// A normalised action (one per disjunct of its precondition's DNF).
#[derive(Debug, Clone)]
pub(crate) struct LAction {
    pub name: String,
    /// How many leading variables are the schema's own parameters (printed in plans).
    pub printed: u32,
    pub num_vars: u32,
    pub pre: Vec<Cond>,
    pub effects: Vec<LEffect>,
    pub cost: Vec<LCost>,
}

/// A normalised axiom: `head(vars 0..arity) <- body`.
#[derive(Debug, Clone)]
pub(crate) struct LAxiom {
    pub head: LAtom,
    pub num_vars: u32,
    pub body: Vec<Cond>,
}

/// The whole normalised task.
#[derive(Debug, Clone, Default)]
pub(crate) struct Lifted {
    pub preds: Vec<PredInfo>,
    pub objects: Vec<String>,
    pub actions: Vec<LAction>,
    pub axioms: Vec<LAxiom>,
    /// Ground goal literals (complex goals become an auxiliary derived atom).
    pub goal: Vec<Cond>,
    /// Initial atoms, type facts included.
    pub init: Vec<(u32, Vec<u32>)>,
    /// Numeric function values from the problem.
    pub numeric: rustc_hash::FxHashMap<(String, Vec<u32>), f64>,
    pub use_costs: bool,
}
