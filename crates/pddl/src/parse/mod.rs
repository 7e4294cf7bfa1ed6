//! Parsers from s-expressions to the syntax trees of [`crate::ast`].

mod domain;
mod problem;
mod stream;

pub use domain::parse_domain;
pub use problem::parse_problem;
pub use stream::parse_stream_file;

use crate::ast::{Atom, Formula, OBJECT, Term, Typed};
use crate::error::{ParseError, Span};
use crate::sexpr::SExpr;

/// Formula nesting accepted before giving up (guards recursion on hostile input).
const MAX_FORMULA_DEPTH: usize = 200;

/// Parses one s-expression as a condition.
pub(crate) fn formula(file: &str, e: &SExpr) -> Result<Formula, ParseError> {
    Ctx { file }.formula(e)
}

/// Shared state of one file's parse: its name, for error messages.
pub(crate) struct Ctx<'a> {
    pub file: &'a str,
}

impl Ctx<'_> {
    pub fn err(&self, span: Span, message: impl Into<String>) -> ParseError {
        ParseError {
            file: self.file.to_string(),
            span,
            message: message.into(),
        }
    }

    pub fn list<'s>(&self, e: &'s SExpr, what: &str) -> Result<&'s [SExpr], ParseError> {
        e.as_list()
            .ok_or_else(|| self.err(e.span(), format!("expected {what}, found {}", e.describe())))
    }

    pub fn symbol<'s>(&self, e: &'s SExpr, what: &str) -> Result<&'s str, ParseError> {
        match e {
            SExpr::Atom(a, _) if !a.starts_with('?') && !a.starts_with(':') => Ok(a),
            _ => Err(self.err(e.span(), format!("expected {what}, found {}", e.describe()))),
        }
    }

    pub fn variable<'s>(&self, e: &'s SExpr) -> Result<&'s str, ParseError> {
        match e {
            SExpr::Atom(a, _) if a.starts_with('?') && a.len() > 1 => Ok(a),
            _ => Err(self.err(
                e.span(),
                format!("expected a variable such as `?x`, found {}", e.describe()),
            )),
        }
    }

    /// Checks `(define (KIND NAME) ...)` and returns NAME and the remaining sections.
    pub fn define<'s>(
        &self,
        top: &'s [SExpr],
        kind: &str,
    ) -> Result<(String, &'s [SExpr], Span), ParseError> {
        let Some(first) = top.first() else {
            return Err(self.err(
                Span { line: 1, col: 1 },
                format!("empty file; expected `(define ({kind} NAME) ...)`"),
            ));
        };
        if let Some(extra) = top.get(1) {
            return Err(self.err(
                extra.span(),
                format!(
                    "unexpected {} after the `(define ...)`; expected end of file",
                    extra.describe()
                ),
            ));
        }
        let items = self.list(first, &format!("`(define ({kind} NAME) ...)`"))?;
        match items.first().and_then(SExpr::as_atom) {
            Some("define") => {}
            _ => {
                return Err(self.err(
                    first.span(),
                    format!(
                        "expected `(define ({kind} NAME) ...)`, found {}",
                        first.describe()
                    ),
                ));
            }
        }
        let header = items.get(1).ok_or_else(|| {
            self.err(
                first.span(),
                format!("expected `({kind} NAME)` after `define`"),
            )
        })?;
        let h = self.list(header, &format!("`({kind} NAME)`"))?;
        match (h.first().and_then(SExpr::as_atom), h.get(1), h.len()) {
            (Some(k), Some(name), 2) if k == kind => {
                let name = self.symbol(name, &format!("a {kind} name"))?;
                Ok((name.to_string(), &items[2..], first.span()))
            }
            _ => Err(self.err(
                header.span(),
                format!("expected `({kind} NAME)`, found {}", header.describe()),
            )),
        }
    }

    /// Parses a typed list `a b - t c - (either t1 t2) d`; `vars` requires `?` names.
    pub fn typed_list(&self, items: &[SExpr], vars: bool) -> Result<Vec<Typed>, ParseError> {
        let mut out: Vec<Typed> = Vec::new();
        let mut pending = 0usize;
        let mut i = 0;
        while i < items.len() {
            let e = &items[i];
            if e.as_atom() == Some("-") {
                let Some(t) = items.get(i + 1) else {
                    return Err(self.err(e.span(), "expected a type after `-`"));
                };
                if pending == 0 {
                    return Err(self.err(e.span(), "expected a name before `- TYPE`"));
                }
                let types = self.type_ref(t)?;
                let n = out.len();
                for item in &mut out[n - pending..] {
                    item.types = types.clone();
                }
                pending = 0;
                i += 2;
                continue;
            }
            let name = if vars {
                self.variable(e)?
            } else {
                self.symbol(e, "a name")?
            };
            out.push(Typed {
                name: name.to_string(),
                types: vec![OBJECT.to_string()],
                span: e.span(),
            });
            pending += 1;
            i += 1;
        }
        Ok(out)
    }

    fn type_ref(&self, t: &SExpr) -> Result<Vec<String>, ParseError> {
        match t {
            SExpr::Atom(..) => Ok(vec![self.symbol(t, "a type name")?.to_string()]),
            SExpr::List(l, span) => {
                if l.first().and_then(SExpr::as_atom) != Some("either") || l.len() < 2 {
                    return Err(self.err(*span, "expected a type name or `(either T1 T2 ...)`"));
                }
                l[1..]
                    .iter()
                    .map(|x| self.symbol(x, "a type name").map(str::to_string))
                    .collect()
            }
        }
    }

    pub fn term(&self, e: &SExpr) -> Result<Term, ParseError> {
        match e {
            SExpr::Atom(a, _) if a.starts_with('?') => Ok(Term::Var(self.variable(e)?.to_string())),
            SExpr::Atom(a, _) if !a.starts_with(':') => Ok(Term::Const(a.clone())),
            _ => Err(self.err(
                e.span(),
                format!("expected a variable or object name, found {}", e.describe()),
            )),
        }
    }

    /// Parses `(pred t1 ... tn)`.
    pub fn atom(&self, e: &SExpr) -> Result<Atom, ParseError> {
        let l = self.list(e, "an atom `(predicate arg ...)`")?;
        let Some(head) = l.first() else {
            return Err(self.err(
                e.span(),
                "expected an atom `(predicate arg ...)`, found `()`",
            ));
        };
        let pred = self.symbol(head, "a predicate name")?;
        let args = l[1..]
            .iter()
            .map(|a| self.term(a))
            .collect::<Result<_, _>>()?;
        Ok(Atom {
            pred: pred.to_string(),
            args,
            span: e.span(),
        })
    }

    /// Parses a goal description (precondition, goal, condition, axiom body).
    pub fn formula(&self, e: &SExpr) -> Result<Formula, ParseError> {
        self.formula_at(e, 0)
    }

    fn formula_at(&self, e: &SExpr, depth: usize) -> Result<Formula, ParseError> {
        if depth > MAX_FORMULA_DEPTH {
            return Err(self.err(e.span(), "formula nested too deeply"));
        }
        let l = self.list(e, "a condition such as `(and ...)` or `(pred ...)`")?;
        let Some(head) = l.first() else {
            return Ok(Formula::truth());
        };
        let span = e.span();
        let sub = |x: &SExpr| self.formula_at(x, depth + 1);
        let arity = |n: usize, form: &str| -> Result<(), ParseError> {
            if l.len() == n + 1 {
                Ok(())
            } else {
                Err(self.err(span, format!("expected `{form}`")))
            }
        };
        match head.as_atom() {
            Some("and") => Ok(Formula::And(
                l[1..].iter().map(sub).collect::<Result<_, _>>()?,
            )),
            Some("or") => Ok(Formula::Or(
                l[1..].iter().map(sub).collect::<Result<_, _>>()?,
            )),
            Some("not") => {
                arity(1, "(not CONDITION)")?;
                Ok(Formula::Not(Box::new(sub(&l[1])?)))
            }
            Some("imply") => {
                arity(2, "(imply CONDITION CONDITION)")?;
                Ok(Formula::Imply(Box::new(sub(&l[1])?), Box::new(sub(&l[2])?)))
            }
            Some(q @ ("exists" | "forall")) => {
                arity(2, &format!("({q} (?x - type ...) CONDITION)"))?;
                let vars =
                    self.typed_list(self.list(&l[1], "a variable list `(?x - type)`")?, true)?;
                let body = Box::new(sub(&l[2])?);
                Ok(if q == "exists" {
                    Formula::Exists(vars, body)
                } else {
                    Formula::Forall(vars, body)
                })
            }
            Some("=") => {
                arity(2, "(= TERM TERM)")?;
                Ok(Formula::Eq(self.term(&l[1])?, self.term(&l[2])?, span))
            }
            Some(op @ ("<" | ">" | "<=" | ">=")) => Err(self.err(
                span,
                format!("numeric comparison `{op}` is not supported; expected a logical condition"),
            )),
            Some(_) => Ok(Formula::Atom(self.atom(e)?)),
            None => Err(self.err(
                head.span(),
                format!(
                    "expected a predicate or connective, found {}",
                    head.describe()
                ),
            )),
        }
    }

    /// Splits `:key value :key value ...` into pairs; `allowed` lists the keys.
    pub fn keyed<'s>(
        &self,
        items: &'s [SExpr],
        allowed: &[&str],
        what: &str,
    ) -> Result<Vec<(&'s str, &'s SExpr)>, ParseError> {
        let mut out = Vec::new();
        let mut i = 0;
        while i < items.len() {
            let k = &items[i];
            let key = match k.as_atom() {
                Some(a) if allowed.contains(&a) => a,
                _ => {
                    return Err(self.err(
                        k.span(),
                        format!(
                            "expected one of {} in {what}, found {}",
                            allowed.join(" "),
                            k.describe()
                        ),
                    ));
                }
            };
            let Some(v) = items.get(i + 1) else {
                return Err(self.err(k.span(), format!("expected a value after `{key}`")));
            };
            if out.iter().any(|(seen, _)| *seen == key) {
                return Err(self.err(k.span(), format!("`{key}` given twice in {what}")));
            }
            out.push((key, v));
            i += 2;
        }
        Ok(out)
    }
}
