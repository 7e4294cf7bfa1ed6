//! Lexer and s-expression reader with source spans.
//!
//! PDDL is case-insensitive, so every symbol is lower-cased here once. The reader is iterative
//! (an explicit stack), so deeply nested garbage cannot overflow the call stack.

use crate::error::{ParseError, Span};

/// Deepest list nesting accepted; real PDDL files stay far below it.
pub const MAX_DEPTH: usize = 256;

/// One s-expression: a symbol or a parenthesised list.
#[derive(Debug, Clone, PartialEq)]
pub enum SExpr {
    /// A symbol, variable (`?x`) or number, lower-cased.
    Atom(String, Span),
    /// A list; the span is that of its opening parenthesis.
    List(Vec<SExpr>, Span),
}

impl SExpr {
    /// Where this expression starts.
    pub fn span(&self) -> Span {
        match self {
            SExpr::Atom(_, s) | SExpr::List(_, s) => *s,
        }
    }

    /// The symbol text, if this is an atom.
    pub fn as_atom(&self) -> Option<&str> {
        match self {
            SExpr::Atom(a, _) => Some(a),
            SExpr::List(..) => None,
        }
    }

    /// The items, if this is a list.
    pub fn as_list(&self) -> Option<&[SExpr]> {
        match self {
            SExpr::List(items, _) => Some(items),
            SExpr::Atom(..) => None,
        }
    }

    /// A short description for error messages ("symbol `foo`", "a list").
    pub fn describe(&self) -> String {
        match self {
            SExpr::Atom(a, _) => format!("`{a}`"),
            SExpr::List(items, _) => match items.first().and_then(SExpr::as_atom) {
                Some(head) => format!("a list starting with `{head}`"),
                None => "a list".to_string(),
            },
        }
    }
}

/// Reads every top-level s-expression of `text`; `file` names the text in errors.
pub fn read_all(file: &str, text: &str) -> Result<Vec<SExpr>, ParseError> {
    let err = |span: Span, message: String| ParseError {
        file: file.to_string(),
        span,
        message,
    };
    let mut top: Vec<SExpr> = Vec::new();
    // Open lists: their span and the items read so far.
    let mut stack: Vec<(Span, Vec<SExpr>)> = Vec::new();
    let mut line = 1u32;
    let mut col = 1u32;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        let here = Span { line, col };
        match c {
            '\n' => {
                line += 1;
                col = 1;
                continue;
            }
            ';' => {
                // Comment to end of line.
                for d in chars.by_ref() {
                    if d == '\n' {
                        line += 1;
                        col = 1;
                        break;
                    }
                }
                continue;
            }
            '(' => {
                if stack.len() >= MAX_DEPTH {
                    return Err(err(
                        here,
                        format!(
                            "lists nested deeper than {MAX_DEPTH} levels; expected a shallower expression"
                        ),
                    ));
                }
                stack.push((here, Vec::new()));
            }
            ')' => match stack.pop() {
                Some((span, items)) => {
                    let list = SExpr::List(items, span);
                    match stack.last_mut() {
                        Some((_, parent)) => parent.push(list),
                        None => top.push(list),
                    }
                }
                None => {
                    return Err(err(
                        here,
                        "unexpected `)` with no matching `(`; expected `(` or end of file".into(),
                    ));
                }
            },
            c if c.is_whitespace() => {}
            _ => {
                let mut sym = String::new();
                sym.extend(c.to_lowercase());
                let mut width = 1u32;
                while let Some(&d) = chars.peek() {
                    // As in Fast Downward's reader, `?` always starts a new token: `(p?x)`.
                    if d.is_whitespace() || d == '(' || d == ')' || d == ';' || d == '?' {
                        break;
                    }
                    sym.extend(d.to_lowercase());
                    width += 1;
                    chars.next();
                }
                col += width;
                let atom = SExpr::Atom(sym, here);
                match stack.last_mut() {
                    Some((_, parent)) => parent.push(atom),
                    None => top.push(atom),
                }
                continue;
            }
        }
        col += 1;
    }
    if let Some((span, _)) = stack.last() {
        return Err(err(
            Span { line, col },
            format!(
                "unexpected end of file: the `(` opened at {span} is never closed; expected `)`"
            ),
        ));
    }
    Ok(top)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_nested_lists_with_spans() {
        let e = read_all("t", "(define (Domain x)) ; c\n(a)").unwrap_or_default();
        assert_eq!(e.len(), 2);
        let SExpr::List(items, span) = &e[0] else {
            panic!("expected list")
        };
        assert_eq!(*span, Span { line: 1, col: 1 });
        assert_eq!(
            items[1].as_list().map(|l| l[0].as_atom()),
            Some(Some("domain"))
        );
        assert_eq!(e[1].span(), Span { line: 2, col: 1 });
    }

    #[test]
    fn reports_unbalanced_parens() {
        let e = read_all("f.pddl", "(a\n (b)").err().map(|e| e.to_string());
        assert_eq!(
            e.as_deref(),
            Some(
                "f.pddl:2:5: unexpected end of file: the `(` opened at 1:1 is never closed; expected `)`"
            )
        );
        let e = read_all("f.pddl", "(a))").err().map(|e| e.span);
        assert_eq!(e, Some(Span { line: 1, col: 4 }));
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let text = "(".repeat(100_000);
        assert!(read_all("f", &text).is_err());
    }
}
