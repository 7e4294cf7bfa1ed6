//! `(define (problem ...))`.

use super::Ctx;
use crate::ast::{Problem, Term};
use crate::error::ParseError;
use crate::sexpr::{SExpr, read_all};

/// Parses a problem file's text; `file` names it in errors.
pub fn parse_problem(file: &str, text: &str) -> Result<Problem, ParseError> {
    let cx = Ctx { file };
    let top = read_all(file, text)?;
    let (name, sections, span) = cx.define(&top, "problem")?;
    let mut p = Problem {
        file: file.to_string(),
        name,
        ..Problem::default()
    };
    for sec in sections {
        let l = cx.list(sec, "a problem section such as `(:init ...)`")?;
        let key = l.first().and_then(SExpr::as_atom).unwrap_or("");
        let rest = &l[1.min(l.len())..];
        match key {
            ":domain" => match rest {
                [n] => p.domain_name = cx.symbol(n, "a domain name")?.to_string(),
                _ => return Err(cx.err(sec.span(), "expected `(:domain NAME)`")),
            },
            ":requirements" => {}
            ":objects" => p.objects.extend(cx.typed_list(rest, false)?),
            ":init" => {
                for e in rest {
                    init_entry(&cx, e, &mut p)?;
                }
            }
            ":goal" => match rest {
                [g] => p.goal = Some(cx.formula(g)?),
                _ => return Err(cx.err(sec.span(), "expected `(:goal CONDITION)`")),
            },
            ":metric" => {
                let ok = matches!(rest, [dir, f] if dir.as_atom() == Some("minimize")
                    && f.as_list().is_some_and(|f| f.len() == 1 && f[0].as_atom() == Some("total-cost")));
                if !ok {
                    return Err(cx.err(
                        sec.span(),
                        "unsupported metric; expected `(:metric minimize (total-cost))`",
                    ));
                }
                p.minimize_cost = true;
            }
            _ => {
                return Err(cx.err(
                    sec.span(),
                    format!(
                        "unknown problem section {}; expected one of :domain :objects :init :goal :metric",
                        sec.describe()
                    ),
                ));
            }
        }
    }
    if p.goal.is_none() {
        return Err(cx.err(span, "the problem has no `(:goal ...)`; expected one"));
    }
    Ok(p)
}

fn init_entry(cx: &Ctx, e: &SExpr, p: &mut Problem) -> Result<(), ParseError> {
    let l = cx.list(e, "an initial fact `(pred obj ...)`")?;
    match l.first().and_then(SExpr::as_atom) {
        Some("=") => {
            let (Some(f), Some(v), 3) = (l.get(1), l.get(2), l.len()) else {
                return Err(cx.err(e.span(), "expected `(= (function obj ...) NUMBER)`"));
            };
            let atom = cx.atom(f)?;
            let value = v
                .as_atom()
                .and_then(|s| s.parse::<f64>().ok())
                .ok_or_else(|| {
                    cx.err(
                        v.span(),
                        format!("expected a number, found {}", v.describe()),
                    )
                })?;
            p.numeric_init.push((atom, value));
        }
        // Closed world: negative initial facts say nothing new.
        Some("not") => {}
        _ => {
            let atom = cx.atom(e)?;
            if let Some(Term::Var(v)) = atom.args.iter().find(|t| matches!(t, Term::Var(_))) {
                return Err(cx.err(
                    e.span(),
                    format!("initial facts must be ground; found variable `{v}`"),
                ));
            }
            p.init.push(atom);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_init_goal_and_metric() {
        let text = "(define (problem p) (:domain d) (:objects a b - block c)
            (:init (on a b) (= (total-cost) 0) (= (dist a b) 3))
            (:goal (and (on b a))) (:metric minimize (total-cost)))";
        let p = parse_problem("p.pddl", text);
        let Ok(p) = p else { panic!("{p:?}") };
        assert_eq!(p.objects.len(), 3);
        assert_eq!(p.init.len(), 1);
        assert_eq!(p.numeric_init.len(), 2);
        assert!(p.minimize_cost);
    }

    #[test]
    fn missing_goal_is_reported() {
        let e = parse_problem("p.pddl", "(define (problem p) (:domain d))").err();
        assert!(e.is_some_and(|e| e.message.contains("no `(:goal")));
    }
}
