//! S-expression reader with source offsets.

use crate::error::SyntaxError;

/// An s-expression node with the byte offset where it starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Sexp {
    /// A bare word: a name, a `?variable` or a number.
    Atom(String, usize),
    /// A parenthesised list.
    List(Vec<Sexp>, usize),
}

impl Sexp {
    /// The byte offset in the source where the node starts.
    pub fn offset(&self) -> usize {
        match self {
            Sexp::Atom(_, o) | Sexp::List(_, o) => *o,
        }
    }
}

/// Reads exactly one s-expression from `src` (`;` starts a comment to end of line).
pub fn read(src: &str) -> Result<Sexp, SyntaxError> {
    let tokens = tokenize(src);
    let mut pos = 0;
    let Some(first) = tokens.first() else {
        return Err(SyntaxError::at(
            src,
            0,
            "expected an expression, found nothing",
        ));
    };
    let _ = first;
    let node = read_node(src, &tokens, &mut pos)?;
    if let Some((_, off)) = tokens.get(pos) {
        return Err(SyntaxError::at(
            src,
            *off,
            "unexpected text after the expression",
        ));
    }
    Ok(node)
}

fn tokenize(src: &str) -> Vec<(&str, usize)> {
    let mut out = Vec::new();
    let mut chars = src.char_indices().peekable();
    while let Some(&(i, c)) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
        } else if c == ';' {
            while chars.peek().is_some_and(|&(_, c)| c != '\n') {
                chars.next();
            }
        } else if c == '(' || c == ')' {
            out.push((&src[i..i + 1], i));
            chars.next();
        } else {
            let start = i;
            let mut end = i;
            while let Some(&(j, c)) = chars.peek() {
                if c.is_whitespace() || c == '(' || c == ')' || c == ';' {
                    break;
                }
                end = j + c.len_utf8();
                chars.next();
            }
            out.push((&src[start..end], start));
        }
    }
    out
}

fn read_node(src: &str, tokens: &[(&str, usize)], pos: &mut usize) -> Result<Sexp, SyntaxError> {
    let (tok, off) = tokens[*pos];
    *pos += 1;
    match tok {
        "(" => {
            let mut items = Vec::new();
            loop {
                match tokens.get(*pos) {
                    None => return Err(SyntaxError::at(src, off, "unclosed `(`")),
                    Some((")", _)) => {
                        *pos += 1;
                        return Ok(Sexp::List(items, off));
                    }
                    Some(_) => items.push(read_node(src, tokens, pos)?),
                }
            }
        }
        ")" => Err(SyntaxError::at(src, off, "unexpected `)`")),
        word => Ok(Sexp::Atom(word.to_string(), off)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_nested_lists_with_offsets() {
        let s = read("(and (at ?x ?y) ; comment\n (not (hand-empty)))").unwrap();
        let Sexp::List(items, 0) = s else { panic!() };
        assert_eq!(items.len(), 3);
        assert_eq!(items[2].offset(), 27);
    }

    #[test]
    fn reports_position_of_errors() {
        let e = read("(and\n  (at ?x").unwrap_err();
        assert_eq!((e.line, e.column), (2, 3));
        let e = read("(a) b").unwrap_err();
        assert_eq!((e.line, e.column), (1, 5));
        assert!(read("  ").is_err());
        assert!(read(")").is_err());
    }
}
