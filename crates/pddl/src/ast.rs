//! Lifted PDDL and PDDLStream syntax trees, as written in the files.

use crate::error::Span;

/// The type every object has.
pub const OBJECT: &str = "object";

/// A name with a type (`?x - block`, `a - (either t1 t2)`).
#[derive(Debug, Clone, PartialEq)]
pub struct Typed {
    /// The name (variables keep their `?`).
    pub name: String,
    /// Alternatives of an `either` type; one entry for a plain type, `object` when untyped.
    pub types: Vec<String>,
    /// Where the name is written.
    pub span: Span,
}

impl Typed {
    /// An untyped (type `object`) name.
    pub fn untyped(name: impl Into<String>) -> Self {
        Typed {
            name: name.into(),
            types: vec![OBJECT.to_string()],
            span: Span::default(),
        }
    }
}

/// An argument of an atom: a variable or a constant/object.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Term {
    /// A variable, with its `?`.
    Var(String),
    /// An object or constant name.
    Const(String),
}

impl Term {
    /// The written name.
    pub fn name(&self) -> &str {
        match self {
            Term::Var(s) | Term::Const(s) => s,
        }
    }
}

/// An atom `(pred t1 ... tn)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Atom {
    /// Predicate (or function) name.
    pub pred: String,
    /// Arguments.
    pub args: Vec<Term>,
    /// Where the atom is written.
    pub span: Span,
}

/// A first-order condition.
#[derive(Debug, Clone, PartialEq)]
pub enum Formula {
    /// Conjunction; the empty conjunction is true.
    And(Vec<Formula>),
    /// Disjunction; the empty disjunction is false.
    Or(Vec<Formula>),
    /// Negation.
    Not(Box<Formula>),
    /// Implication `(imply a b)`.
    Imply(Box<Formula>, Box<Formula>),
    /// Existential quantification.
    Exists(Vec<Typed>, Box<Formula>),
    /// Universal quantification.
    Forall(Vec<Typed>, Box<Formula>),
    /// An atom.
    Atom(Atom),
    /// Equality of two terms.
    Eq(Term, Term, Span),
}

impl Formula {
    /// The formula that always holds.
    pub fn truth() -> Self {
        Formula::And(Vec::new())
    }
}

/// The amount of an `(increase (total-cost) X)` effect.
#[derive(Debug, Clone, PartialEq)]
pub enum CostExpr {
    /// A number.
    Number(f64),
    /// A function term whose value is given in the problem's `:init`.
    Function(Atom),
}

/// An action effect.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    /// Several effects.
    And(Vec<Effect>),
    /// A universally quantified effect.
    Forall(Vec<Typed>, Box<Effect>),
    /// A conditional effect.
    When(Formula, Box<Effect>),
    /// Make an atom true.
    Add(Atom),
    /// Make an atom false.
    Del(Atom),
    /// `(increase (total-cost) X)`.
    Cost(CostExpr, Span),
}

/// An action schema.
#[derive(Debug, Clone, PartialEq)]
pub struct Action {
    /// Name.
    pub name: String,
    /// Parameters.
    pub params: Vec<Typed>,
    /// Precondition (true when absent).
    pub precondition: Formula,
    /// Effect.
    pub effect: Effect,
    /// Where `(:action` is written.
    pub span: Span,
}

/// A derived-predicate rule `(:derived (p ?x ...) body)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Axiom {
    /// Derived predicate.
    pub pred: String,
    /// Head variables with their types.
    pub params: Vec<Typed>,
    /// Body.
    pub body: Formula,
    /// Where `(:derived` is written.
    pub span: Span,
}

/// A predicate or function declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct PredicateDecl {
    /// Name.
    pub name: String,
    /// Parameters.
    pub params: Vec<Typed>,
    /// Where it is declared.
    pub span: Span,
}

/// A parsed domain file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Domain {
    /// The file name used in errors.
    pub file: String,
    /// Domain name.
    pub name: String,
    /// Requirement flags, without the colon.
    pub requirements: Vec<String>,
    /// Declared types with their parent type(s).
    pub types: Vec<Typed>,
    /// Constants.
    pub constants: Vec<Typed>,
    /// Predicates.
    pub predicates: Vec<PredicateDecl>,
    /// Functions (only `total-cost` and static cost functions are used).
    pub functions: Vec<PredicateDecl>,
    /// Actions.
    pub actions: Vec<Action>,
    /// Derived-predicate rules.
    pub axioms: Vec<Axiom>,
}

/// A parsed problem file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Problem {
    /// The file name used in errors.
    pub file: String,
    /// Problem name.
    pub name: String,
    /// The `:domain` it names.
    pub domain_name: String,
    /// Objects.
    pub objects: Vec<Typed>,
    /// True atoms of the initial state (everything else is false).
    pub init: Vec<Atom>,
    /// Values of numeric functions, `(= (f a b) 3)`.
    pub numeric_init: Vec<(Atom, f64)>,
    /// Goal condition.
    pub goal: Option<Formula>,
    /// Whether the metric is `minimize (total-cost)`.
    pub minimize_cost: bool,
}

/// What kind of entry of a stream file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StreamKind {
    /// `(:stream ...)`: a sampler (or a test when it has no outputs).
    Stream,
    /// `(:rule ...)`: a logical rule with no outputs.
    Rule,
    /// `(:function (F ?x) domain)`: a cost function.
    Function,
    /// `(:predicate (P ?x) domain)`: an externally evaluated predicate.
    Predicate,
}

/// One entry of a PDDLStream stream file.
#[derive(Debug, Clone, PartialEq)]
pub struct Stream {
    /// Stream name (for functions and predicates: the function/predicate name).
    pub name: String,
    /// What kind of entry this is.
    pub kind: StreamKind,
    /// Input variables.
    pub inputs: Vec<String>,
    /// Facts the inputs must satisfy.
    pub domain: Formula,
    /// Output variables (empty for tests).
    pub outputs: Vec<String>,
    /// Facts certified about inputs and outputs.
    pub certified: Formula,
    /// Fluent predicates the sampler reads from the current state.
    pub fluents: Vec<String>,
    /// Where the entry starts.
    pub span: Span,
}

impl Stream {
    /// A test stream: a stream with no outputs.
    pub fn is_test(&self) -> bool {
        self.kind == StreamKind::Stream && self.outputs.is_empty()
    }
}

/// A parsed PDDLStream stream file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StreamFile {
    /// The file name used in errors.
    pub file: String,
    /// The name after `(define (stream NAME)`.
    pub name: String,
    /// Entries in file order.
    pub streams: Vec<Stream>,
}
