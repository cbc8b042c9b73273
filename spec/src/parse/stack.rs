//! The priority DSL: `stack = "com + 0.1*torso / posture"`.
//!
//! Grammar (whitespace is free):
//!
//! ```text
//! stack := level ("/" level)*        levels, highest priority first
//! level := term ("+" term)*          terms summed in one weighted cost
//! term  := [number "*"] name         optional weight multiplier, default 1
//! name  := [A-Za-z_][A-Za-z0-9_.-]*  a task name, or `thermal.minimax` / `thermal.weighted`
//! ```

use std::ops::Range;

/// One term of a level: a name with its weight multiplier.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    /// The task or load-term name.
    pub name: String,
    /// Byte range of the name inside the stack string.
    pub name_range: Range<usize>,
    /// The weight multiplier (1 if not written).
    pub multiplier: f64,
    /// Byte range of the multiplier inside the stack string, if written.
    pub multiplier_range: Option<Range<usize>>,
}

/// One level of the stack.
#[derive(Clone, Debug, PartialEq)]
pub struct StackLevel {
    /// The level's terms, in order.
    pub terms: Vec<Term>,
    /// Byte range of the level's text inside the stack string (trimmed).
    pub range: Range<usize>,
}

/// A syntax error inside the stack string.
#[derive(Clone, Debug, PartialEq)]
pub struct StackError {
    /// Byte range inside the stack string.
    pub range: Range<usize>,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub hint: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Name(String),
    Num(f64),
    Plus,
    Slash,
    Star,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Name(n) => format!("task name `{n}`"),
        Tok::Num(_) => "a number".into(),
        Tok::Plus => "`+`".into(),
        Tok::Slash => "`/`".into(),
        Tok::Star => "`*`".into(),
    }
}

fn lex(s: &str, errors: &mut Vec<StackError>) -> Vec<(Tok, Range<usize>)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let c = s[i..].chars().next().unwrap_or(' ');
        let start = i;
        if c.is_whitespace() {
            i += c.len_utf8();
        } else if c == '+' || c == '/' || c == '*' {
            i += 1;
            let t = match c {
                '+' => Tok::Plus,
                '/' => Tok::Slash,
                _ => Tok::Star,
            };
            out.push((t, start..i));
        } else if c.is_ascii_digit()
            || (c == '.' && b.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    i = j;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            match s[start..i].parse::<f64>() {
                Ok(x) => out.push((Tok::Num(x), start..i)),
                Err(_) => errors.push(StackError {
                    range: start..i,
                    message: format!("invalid number `{}` in stack", &s[start..i]),
                    hint: Some("write multipliers like 0.1 or 1e-3".into()),
                }),
            }
        } else if c.is_ascii_alphabetic() || c == '_' {
            while i < b.len()
                && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'_' | b'.' | b'-'))
            {
                i += 1;
            }
            out.push((Tok::Name(s[start..i].to_string()), start..i));
        } else {
            i += c.len_utf8();
            errors.push(StackError {
                range: start..i,
                message: format!("unexpected character `{c}` in stack"),
                hint: Some(
                    "the stack uses task names, `+` within a level, `/` between levels and \
                     `0.1*name` multipliers"
                        .into(),
                ),
            });
        }
    }
    out
}

fn parse_level(
    toks: &[(Tok, Range<usize>)],
    at: Range<usize>,
    end: (Range<usize>, &str),
    errors: &mut Vec<StackError>,
) -> Option<StackLevel> {
    if toks.is_empty() {
        errors.push(StackError {
            range: at,
            message: "empty priority level in stack".into(),
            hint: Some("each level between `/` needs at least one task".into()),
        });
        return None;
    }
    let range = toks[0].1.start..toks[toks.len() - 1].1.end;
    let mut terms = Vec::new();
    let mut i = 0;
    let end_of = |i: usize| toks.get(i).map(|t| t.1.clone()).unwrap_or(end.0.clone());
    loop {
        // term
        let (multiplier, multiplier_range) = match toks.get(i) {
            Some((Tok::Num(x), r)) => {
                if !matches!(toks.get(i + 1), Some((Tok::Star, _))) {
                    errors.push(StackError {
                        range: end_of(i + 1),
                        message: "expected `*` after the weight multiplier".into(),
                        hint: Some("write a multiplier as `0.1*name`".into()),
                    });
                    return None;
                }
                i += 2;
                (*x, Some(r.clone()))
            }
            _ => (1.0, None),
        };
        match toks.get(i) {
            Some((Tok::Name(n), r)) => {
                terms.push(Term {
                    name: n.clone(),
                    name_range: r.clone(),
                    multiplier,
                    multiplier_range,
                });
                i += 1;
            }
            other => {
                let found = other
                    .map(|t| describe(&t.0))
                    .unwrap_or_else(|| end.1.to_string());
                errors.push(StackError {
                    range: end_of(i),
                    message: format!("expected a task name, found {found}"),
                    hint: None,
                });
                return None;
            }
        }
        // separator
        match toks.get(i) {
            None => break,
            Some((Tok::Plus, _)) => i += 1,
            Some((Tok::Star, r)) => {
                errors.push(StackError {
                    range: r.clone(),
                    message: "a weight multiplier must come before the task name".into(),
                    hint: Some(format!(
                        "write `0.1*{}` instead of `{} * 0.1`",
                        terms[terms.len() - 1].name,
                        terms[terms.len() - 1].name
                    )),
                });
                return None;
            }
            Some((t, r)) => {
                errors.push(StackError {
                    range: r.clone(),
                    message: format!("expected `+` or `/` between tasks, found {}", describe(t)),
                    hint: Some(
                        "`+` sums tasks in one level, `/` starts a lower-priority level".into(),
                    ),
                });
                return None;
            }
        }
    }
    Some(StackLevel { terms, range })
}

/// Parses a stack expression; every syntax error is returned (one per level at most, plus
/// lexical errors).
pub fn parse(s: &str) -> Result<Vec<StackLevel>, Vec<StackError>> {
    let mut errors = Vec::new();
    let toks = lex(s, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    if toks.is_empty() {
        return Err(vec![StackError {
            range: 0..s.len(),
            message: "empty stack".into(),
            hint: Some("name the tasks, e.g. \"com + 0.1*torso / posture\"".into()),
        }]);
    }
    let mut levels = Vec::new();
    let mut start = 0;
    let mut level_start_byte = 0;
    for i in 0..=toks.len() {
        let at_slash = matches!(toks.get(i), Some((Tok::Slash, _)));
        if i == toks.len() || at_slash {
            let here = toks.get(i).map(|t| t.1.clone()).unwrap_or(s.len()..s.len());
            let at = if start == i {
                here.clone()
            } else {
                level_start_byte..here.start
            };
            let what = if at_slash { "`/`" } else { "the end" };
            if let Some(l) = parse_level(&toks[start..i], at, (here.clone(), what), &mut errors) {
                levels.push(l);
            }
            start = i + 1;
            level_start_byte = here.end;
        }
    }
    if errors.is_empty() {
        Ok(levels)
    } else {
        errors.sort_by_key(|e| e.range.start);
        Err(errors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(s: &str) -> Vec<Vec<(String, f64)>> {
        parse(s)
            .unwrap()
            .into_iter()
            .map(|l| {
                l.terms
                    .into_iter()
                    .map(|t| (t.name, t.multiplier))
                    .collect()
            })
            .collect()
    }

    #[test]
    fn levels_and_multipliers() {
        assert_eq!(
            names("com + 0.1*torso / posture"),
            vec![
                vec![("com".into(), 1.0), ("torso".into(), 0.1)],
                vec![("posture".into(), 1.0)]
            ]
        );
        assert_eq!(
            names("a+1e-3*thermal.minimax/b"),
            vec![
                vec![("a".into(), 1.0), ("thermal.minimax".into(), 1e-3)],
                vec![("b".into(), 1.0)]
            ]
        );
    }

    #[test]
    fn errors_point_inside() {
        let e = parse("com + / posture").unwrap_err();
        assert_eq!(e[0].range, 6..7);
        let e = parse("com / torso * 0.1").unwrap_err();
        assert_eq!(e[0].range, 12..13);
        let e = parse("com //posture").unwrap_err();
        assert_eq!(e[0].range, 5..6);
        let e = parse("com / ").unwrap_err();
        assert_eq!(e[0].range, 6..6);
        let e = parse("  ").unwrap_err();
        assert_eq!(e[0].message, "empty stack");
        let e = parse("a $ b").unwrap_err();
        assert_eq!(e[0].range, 2..3);
        let e = parse("0.1 com").unwrap_err();
        assert_eq!(e[0].range, 4..7);
    }
}
