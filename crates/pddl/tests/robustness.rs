//! Hostile input never panics: truncated files, random garbage, unbalanced parentheses and
//! token-level mutations of real domains go through the whole pipeline (parse, ground,
//! search, top-k, validate) and end in a result or an error with a position.

use std::path::PathBuf;

use pddl::{SearchOptions, Task, TopKOptions};

/// Deterministic xorshift generator: every "random" choice below flows from the seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn corpus() -> Vec<(String, String, String)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/domains");
    let mut out = Vec::new();
    let mut dirs: Vec<_> = std::fs::read_dir(&root)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .collect();
    dirs.sort();
    for d in dirs {
        let domain = std::fs::read_to_string(d.join("domain.pddl")).unwrap_or_default();
        let problem = std::fs::read_to_string(d.join("p01.pddl")).unwrap_or_default();
        out.push((d.display().to_string(), domain, problem));
    }
    assert!(out.len() >= 9, "test domains missing");
    out
}

/// Runs everything that can run on the input; only panics would fail the test.
fn pipeline(domain: &str, problem: &str) {
    let _ = pddl::parse_stream_file("s", domain);
    let Ok(task) = Task::parse("d", domain, "p", problem) else {
        return;
    };
    let Ok(g) = task.ground() else { return };
    let opts = SearchOptions {
        max_expansions: Some(200),
        ..SearchOptions::default()
    };
    let r = pddl::search(&g, &opts);
    let _ = pddl::top_k(
        &g,
        &TopKOptions {
            k: 3,
            time_limit: Some(std::time::Duration::from_millis(50)),
            ..TopKOptions::default()
        },
    );
    if let pddl::Outcome::Plan(p) = r.outcome {
        let steps = pddl::parse_plan("plan", &p.steps(&g).join("\n")).unwrap_or_default();
        assert!(matches!(
            pddl::validate(&task, &steps),
            Ok(pddl::Validation::Valid { .. })
        ));
    }
}

#[test]
fn truncated_files_give_errors_with_positions() {
    for (name, domain, problem) in corpus() {
        let cuts: Vec<usize> = domain.char_indices().map(|(i, _)| i).step_by(13).collect();
        for &i in &cuts {
            let d = &domain[..i];
            if let Err(e) = pddl::parse_domain("d.pddl", d) {
                assert!(e.span.line >= 1 && e.span.col >= 1, "{name}: {e}");
                assert!(e.to_string().starts_with("d.pddl:"), "{e}");
            }
            pipeline(d, &problem);
        }
        for (i, _) in problem.char_indices().step_by(11) {
            let _ = pddl::parse_problem("p.pddl", &problem[..i]);
            pipeline(&domain, &problem[..i]);
        }
    }
}

#[test]
fn random_garbage_never_panics() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let pieces = [
        "(",
        ")",
        "(",
        ")",
        " ",
        "\n",
        "define",
        "domain",
        "problem",
        ":action",
        ":parameters",
        ":precondition",
        ":effect",
        "and",
        "or",
        "not",
        "forall",
        "exists",
        "when",
        "imply",
        "=",
        "?x",
        "?y",
        "a",
        "b",
        "-",
        "either",
        ":types",
        ":predicates",
        ":init",
        ":goal",
        ":objects",
        "increase",
        "(total-cost)",
        "1",
        "-3.5",
        ";",
        "é",
        "\u{0}",
        ":derived",
        ":stream",
        ":inputs",
        ":outputs",
        ":domain",
        ":certified",
        "?",
        "??",
        ":",
        "(p ?x)",
    ];
    for _ in 0..3000 {
        let n = rng.below(60);
        let text: String = (0..n)
            .map(|_| pieces[rng.below(pieces.len())])
            .collect::<Vec<_>>()
            .join(" ");
        let _ = pddl::parse_domain("g", &text);
        let _ = pddl::parse_problem("g", &text);
        let _ = pddl::parse_stream_file("g", &text);
        let _ = pddl::parse_plan("g", &text);
        let _ = pddl::parse_formula("g", &text);
    }
    for _ in 0..2000 {
        let bytes: Vec<u8> = (0..rng.below(200)).map(|_| rng.next() as u8).collect();
        let text = String::from_utf8_lossy(&bytes);
        let _ = pddl::parse_domain("g", &text);
        let _ = pddl::parse_problem("g", &text);
    }
}

#[test]
fn unbalanced_parentheses_are_located() {
    let e = pddl::parse_domain("d.pddl", "(define (domain d)\n  (:predicates (p ?x)\n").err();
    let e = e.map(|e| (e.span.line, e.message));
    assert!(
        matches!(&e, Some((3, m)) if m.contains("never closed")),
        "{e:?}"
    );
    let e = pddl::parse_domain("d.pddl", "(define (domain d)))\n")
        .err()
        .map(|e| (e.span.line, e.span.col));
    assert_eq!(e, Some((1, 20)));
}

#[test]
fn token_mutations_of_real_domains_never_panic() {
    let mut rng = Rng(42);
    for (_, domain, problem) in corpus() {
        let dt: Vec<&str> = domain.split_whitespace().collect();
        let pt: Vec<&str> = problem.split_whitespace().collect();
        for _ in 0..60 {
            let mut d = dt.clone();
            let mut p = pt.clone();
            for _ in 0..1 + rng.below(3) {
                let (v, other) = if rng.below(2) == 0 {
                    (&mut d, &pt)
                } else {
                    (&mut p, &dt)
                };
                if v.is_empty() {
                    continue;
                }
                let i = rng.below(v.len());
                match rng.below(4) {
                    0 => {
                        v.remove(i);
                    }
                    1 => v.insert(i, v[i]),
                    2 => v[i] = other[rng.below(other.len())],
                    _ => {
                        let j = rng.below(v.len());
                        v.swap(i, j)
                    }
                }
            }
            pipeline(&d.join(" "), &p.join(" "));
        }
    }
}

#[test]
fn semantic_errors_name_file_line_and_fix() {
    let d = "(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (q ?x) :effect (p ?x)))";
    let p = "(define (problem q) (:domain d) (:objects o) (:init) (:goal (p o)))";
    let e = Task::parse("d.pddl", d, "p.pddl", p)
        .and_then(|t| t.ground().map(|_| ()))
        .err()
        .map(|e| e.to_string());
    assert_eq!(
        e.as_deref(),
        Some("d.pddl:2:44: unknown predicate `q`; declare it in :predicates")
    );
    let p2 = "(define (problem q) (:domain d) (:objects o) (:init (p z)) (:goal (p o)))";
    let e = Task::parse(
        "d.pddl",
        d.replace("(q ?x)", "(p ?x)").as_str(),
        "p.pddl",
        p2,
    )
    .and_then(|t| t.ground().map(|_| ()))
    .err()
    .map(|e| e.to_string());
    assert!(
        e.as_deref()
            .is_some_and(|m| m.starts_with("p.pddl:1:53: unknown object `z`")),
        "{e:?}"
    );
    let p3 = "(define (problem q) (:domain other) (:objects o) (:init) (:goal (p o)))";
    let e = Task::parse("d.pddl", d, "p.pddl", p3)
        .err()
        .map(|e| e.to_string());
    assert!(e.is_some_and(|m| m.contains("domain `other`")));
}
