//! `(define (domain ...))`.

use super::Ctx;
use crate::ast::{Action, Axiom, CostExpr, Domain, Effect, Formula, PredicateDecl};
use crate::error::ParseError;
use crate::sexpr::{SExpr, read_all};

/// Requirement flags this planner understands.
const KNOWN_REQUIREMENTS: &[&str] = &[
    "strips",
    "typing",
    "negative-preconditions",
    "equality",
    "disjunctive-preconditions",
    "existential-preconditions",
    "universal-preconditions",
    "quantified-preconditions",
    "conditional-effects",
    "derived-predicates",
    "action-costs",
    "adl",
    "constraints",
];

const MAX_EFFECT_DEPTH: usize = 100;

/// Parses a domain file's text; `file` names it in errors.
pub fn parse_domain(file: &str, text: &str) -> Result<Domain, ParseError> {
    let cx = Ctx { file };
    let top = read_all(file, text)?;
    let (name, sections, _) = cx.define(&top, "domain")?;
    let mut d = Domain {
        file: file.to_string(),
        name,
        ..Domain::default()
    };
    for sec in sections {
        let l = cx.list(sec, "a domain section such as `(:action ...)`")?;
        let key = l.first().and_then(SExpr::as_atom).unwrap_or("");
        let rest = &l[1.min(l.len())..];
        match key {
            ":requirements" => {
                for r in rest {
                    let Some(flag) = r.as_atom().and_then(|a| a.strip_prefix(':')) else {
                        return Err(cx.err(
                            r.span(),
                            format!(
                                "expected a requirement such as `:strips`, found {}",
                                r.describe()
                            ),
                        ));
                    };
                    if !KNOWN_REQUIREMENTS.contains(&flag) {
                        return Err(cx.err(
                            r.span(),
                            format!(
                                "requirement `:{flag}` is not supported; supported: {}",
                                KNOWN_REQUIREMENTS.join(" ")
                            ),
                        ));
                    }
                    d.requirements.push(flag.to_string());
                }
            }
            ":types" => d.types.extend(cx.typed_list(rest, false)?),
            ":constants" => d.constants.extend(cx.typed_list(rest, false)?),
            ":predicates" => {
                for p in rest {
                    d.predicates.push(declaration(&cx, p)?);
                }
            }
            ":functions" => d.functions.extend(functions(&cx, rest)?),
            ":action" => d.actions.push(action(&cx, sec, rest)?),
            ":derived" => d.axioms.push(derived(&cx, sec, rest)?),
            _ => {
                return Err(cx.err(
                    sec.span(),
                    format!(
                        "unknown domain section {}; expected one of :requirements :types :constants :predicates :functions :action :derived",
                        sec.describe()
                    ),
                ));
            }
        }
    }
    Ok(d)
}

fn declaration(cx: &Ctx, p: &SExpr) -> Result<PredicateDecl, ParseError> {
    let l = cx.list(p, "a predicate declaration `(name ?x - type ...)`")?;
    let Some(head) = l.first() else {
        return Err(cx.err(p.span(), "expected a predicate declaration, found `()`"));
    };
    Ok(PredicateDecl {
        name: cx.symbol(head, "a predicate name")?.to_string(),
        params: cx.typed_list(&l[1..], true)?,
        span: p.span(),
    })
}

fn functions(cx: &Ctx, rest: &[SExpr]) -> Result<Vec<PredicateDecl>, ParseError> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < rest.len() {
        if rest[i].as_atom() == Some("-") {
            match rest.get(i + 1).and_then(SExpr::as_atom) {
                Some("number") => {}
                _ => {
                    return Err(cx.err(
                        rest[i].span(),
                        "expected `- number` after a function declaration",
                    ));
                }
            }
            i += 2;
            continue;
        }
        out.push(declaration(cx, &rest[i])?);
        i += 1;
    }
    Ok(out)
}

fn action(cx: &Ctx, sec: &SExpr, rest: &[SExpr]) -> Result<Action, ParseError> {
    let Some(name) = rest.first() else {
        return Err(cx.err(sec.span(), "expected an action name after `:action`"));
    };
    let name = cx.symbol(name, "an action name")?.to_string();
    let mut a = Action {
        name,
        params: Vec::new(),
        precondition: Formula::truth(),
        effect: Effect::And(Vec::new()),
        span: sec.span(),
    };
    for (k, v) in cx.keyed(
        &rest[1..],
        &[":parameters", ":precondition", ":effect"],
        "an action",
    )? {
        match k {
            ":parameters" => {
                a.params = cx.typed_list(cx.list(v, "a parameter list `(?x - type ...)`")?, true)?
            }
            ":precondition" => a.precondition = cx.formula(v)?,
            _ => a.effect = effect(cx, v, 0)?,
        }
    }
    Ok(a)
}

fn derived(cx: &Ctx, sec: &SExpr, rest: &[SExpr]) -> Result<Axiom, ParseError> {
    let (Some(head), Some(body), 2) = (rest.first(), rest.get(1), rest.len()) else {
        return Err(cx.err(sec.span(), "expected `(:derived (pred ?x ...) CONDITION)`"));
    };
    let decl = declaration(cx, head)?;
    Ok(Axiom {
        pred: decl.name,
        params: decl.params,
        body: cx.formula(body)?,
        span: sec.span(),
    })
}

/// Parses an effect.
pub(crate) fn effect(cx: &Ctx, e: &SExpr, depth: usize) -> Result<Effect, ParseError> {
    if depth > MAX_EFFECT_DEPTH {
        return Err(cx.err(e.span(), "effect nested too deeply"));
    }
    let l = cx.list(e, "an effect such as `(and ...)` or `(pred ...)`")?;
    let Some(head) = l.first() else {
        return Ok(Effect::And(Vec::new()));
    };
    let span = e.span();
    match head.as_atom() {
        Some("and") => Ok(Effect::And(
            l[1..]
                .iter()
                .map(|x| effect(cx, x, depth + 1))
                .collect::<Result<_, _>>()?,
        )),
        Some("not") => {
            if l.len() != 2 {
                return Err(cx.err(span, "expected `(not (pred ...))`"));
            }
            Ok(Effect::Del(cx.atom(&l[1])?))
        }
        Some("forall") => {
            if l.len() != 3 {
                return Err(cx.err(span, "expected `(forall (?x - type ...) EFFECT)`"));
            }
            let vars = cx.typed_list(cx.list(&l[1], "a variable list")?, true)?;
            Ok(Effect::Forall(
                vars,
                Box::new(effect(cx, &l[2], depth + 1)?),
            ))
        }
        Some("when") => {
            if l.len() != 3 {
                return Err(cx.err(span, "expected `(when CONDITION EFFECT)`"));
            }
            Ok(Effect::When(
                cx.formula(&l[1])?,
                Box::new(effect(cx, &l[2], depth + 1)?),
            ))
        }
        Some("increase") => {
            let ok = l.len() == 3
                && l[1]
                    .as_list()
                    .is_some_and(|f| f.len() == 1 && f[0].as_atom() == Some("total-cost"));
            if !ok {
                return Err(cx.err(
                    span,
                    "expected `(increase (total-cost) AMOUNT)`; only total-cost may be increased",
                ));
            }
            let amount = match &l[2] {
                SExpr::Atom(a, s) => CostExpr::Number(a.parse::<f64>().map_err(|_| {
                    cx.err(
                        *s,
                        format!("expected a number or a function term as the cost, found `{a}`"),
                    )
                })?),
                other => CostExpr::Function(cx.atom(other)?),
            };
            Ok(Effect::Cost(amount, span))
        }
        Some(op @ ("decrease" | "assign" | "scale-up" | "scale-down")) => Err(cx.err(
            span,
            format!("numeric effect `{op}` is not supported; only `(increase (total-cost) N)` is"),
        )),
        _ => Ok(Effect::Add(cx.atom(e)?)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_small_domain() {
        let text = "(define (domain d) (:requirements :strips :typing)
            (:types block - object)
            (:predicates (on ?x ?y - block) (clear ?x - block))
            (:action move :parameters (?x ?y - block)
              :precondition (and (clear ?x) (not (= ?x ?y)))
              :effect (and (on ?x ?y) (not (clear ?y)) (increase (total-cost) 2))))";
        let d = parse_domain("d.pddl", text);
        let Ok(d) = d else { panic!("{d:?}") };
        assert_eq!(d.predicates.len(), 2);
        assert_eq!(d.predicates[0].params[1].types, vec!["block".to_string()]);
        assert_eq!(d.actions[0].params.len(), 2);
    }

    #[test]
    fn errors_name_the_place_and_expectation() {
        let text = "(define (domain d)\n (:action a :parameters (x)))";
        let e = parse_domain("d.pddl", text).err().map(|e| e.to_string());
        assert_eq!(
            e.as_deref(),
            Some("d.pddl:2:26: expected a variable such as `?x`, found `x`")
        );
        let e = parse_domain("d.pddl", "(define (domain d) (:foo))")
            .err()
            .map(|e| e.span.col);
        assert_eq!(e, Some(20));
    }
}
