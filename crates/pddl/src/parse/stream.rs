//! PDDLStream stream files: `(define (stream NAME) (:stream ...) (:function ...) ...)`.

use super::Ctx;
use crate::ast::{Formula, Stream, StreamFile, StreamKind};
use crate::error::ParseError;
use crate::sexpr::{SExpr, read_all};

/// Parses a PDDLStream stream file's text; `file` names it in errors.
pub fn parse_stream_file(file: &str, text: &str) -> Result<StreamFile, ParseError> {
    let cx = Ctx { file };
    let top = read_all(file, text)?;
    let (name, sections, _) = cx.define(&top, "stream")?;
    let mut out = StreamFile {
        file: file.to_string(),
        name,
        streams: Vec::new(),
    };
    for sec in sections {
        let l = cx.list(sec, "a stream entry such as `(:stream ...)`")?;
        let key = l.first().and_then(SExpr::as_atom).unwrap_or("");
        let rest = &l[1.min(l.len())..];
        let s = match key {
            ":stream" => keyed_entry(&cx, sec, rest, StreamKind::Stream)?,
            ":rule" => keyed_entry(&cx, sec, rest, StreamKind::Rule)?,
            ":function" => headed_entry(&cx, sec, rest, StreamKind::Function)?,
            ":predicate" => headed_entry(&cx, sec, rest, StreamKind::Predicate)?,
            _ => {
                return Err(cx.err(
                    sec.span(),
                    format!(
                        "unknown stream-file entry {}; expected one of :stream :rule :function :predicate",
                        sec.describe()
                    ),
                ));
            }
        };
        out.streams.push(s);
    }
    Ok(out)
}

fn var_list(cx: &Ctx, v: &SExpr) -> Result<Vec<String>, ParseError> {
    cx.list(v, "a variable list `(?x ?y)`")?
        .iter()
        .map(|x| cx.variable(x).map(str::to_string))
        .collect()
}

fn keyed_entry(
    cx: &Ctx,
    sec: &SExpr,
    rest: &[SExpr],
    kind: StreamKind,
) -> Result<Stream, ParseError> {
    let (name, body) = match (kind, rest.first()) {
        (StreamKind::Stream, Some(n)) => (cx.symbol(n, "a stream name")?.to_string(), &rest[1..]),
        (StreamKind::Stream, None) => {
            return Err(cx.err(sec.span(), "expected a stream name after `:stream`"));
        }
        _ => (format!("rule-{}-{}", sec.span().line, sec.span().col), rest),
    };
    let mut s = Stream {
        name,
        kind,
        inputs: Vec::new(),
        domain: Formula::truth(),
        outputs: Vec::new(),
        certified: Formula::truth(),
        fluents: Vec::new(),
        span: sec.span(),
    };
    let keys = [":inputs", ":domain", ":outputs", ":certified", ":fluents"];
    for (k, v) in cx.keyed(body, &keys, "a stream")? {
        match k {
            ":inputs" => s.inputs = var_list(cx, v)?,
            ":outputs" => s.outputs = var_list(cx, v)?,
            ":domain" => s.domain = cx.formula(v)?,
            ":certified" => s.certified = cx.formula(v)?,
            _ => {
                s.fluents = cx
                    .list(v, "a predicate list `(AtPose ...)`")?
                    .iter()
                    .map(|x| cx.symbol(x, "a predicate name").map(str::to_string))
                    .collect::<Result<_, _>>()?
            }
        }
    }
    if kind == StreamKind::Rule && !s.outputs.is_empty() {
        return Err(cx.err(
            sec.span(),
            "a `:rule` has no `:outputs`; use `:stream` for samplers",
        ));
    }
    Ok(s)
}

fn headed_entry(
    cx: &Ctx,
    sec: &SExpr,
    rest: &[SExpr],
    kind: StreamKind,
) -> Result<Stream, ParseError> {
    let what = if kind == StreamKind::Function {
        ":function"
    } else {
        ":predicate"
    };
    let (Some(head), 1..=2) = (rest.first(), rest.len()) else {
        return Err(cx.err(
            sec.span(),
            format!("expected `({what} (NAME ?x ...) DOMAIN)`"),
        ));
    };
    let atom = cx.atom(head)?;
    let inputs = atom
        .args
        .iter()
        .map(|t| match t {
            crate::ast::Term::Var(v) => Ok(v.clone()),
            crate::ast::Term::Const(c) => {
                Err(cx.err(head.span(), format!("expected a variable, found `{c}`")))
            }
        })
        .collect::<Result<_, _>>()?;
    let domain = match rest.get(1) {
        Some(d) => cx.formula(d)?,
        None => Formula::truth(),
    };
    Ok(Stream {
        name: atom.pred.clone(),
        kind,
        inputs,
        domain,
        outputs: Vec::new(),
        certified: Formula::Atom(atom),
        fluents: Vec::new(),
        span: sec.span(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_streams_tests_and_functions() {
        let text = "(define (stream s)
          (:stream sample-pose :inputs (?o ?r) :domain (Stackable ?o ?r)
             :outputs (?p) :certified (and (Pose ?o ?p) (Supported ?o ?p ?r)))
          (:stream test-cfree :inputs (?o ?p) :domain (Pose ?o ?p) :certified (CFree ?o ?p))
          (:stream inverse-kinematics :inputs (?a) :domain (Arm ?a) :fluents (AtPose)
             :outputs (?q) :certified (Kin ?a ?q))
          (:function (Distance ?q1 ?q2) (and (Conf ?q1) (Conf ?q2))))";
        let f = parse_stream_file("s.pddl", text);
        let Ok(f) = f else { panic!("{f:?}") };
        assert_eq!(f.streams.len(), 4);
        assert!(!f.streams[0].is_test());
        assert!(f.streams[1].is_test());
        assert_eq!(f.streams[2].fluents, vec!["atpose".to_string()]);
        assert_eq!(f.streams[3].kind, StreamKind::Function);
    }
}
