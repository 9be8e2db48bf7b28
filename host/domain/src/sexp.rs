//! S-expression reader with source offsets.
//!
//! Reading is iterative and nesting is limited to [`MAX_DEPTH`] lists, so no input can
//! exhaust the stack here or in anything that walks the tree afterwards (the parser,
//! the checker, `Drop`): every consumer recurses at most once per level.

use crate::error::SyntaxError;

/// The deepest nesting of lists the reader accepts. Real PDDL and descriptors stay
/// far below it (the deepest shipped PDDL file nests 7 lists, IPC domains rarely 15);
/// it keeps the recursive passes over a tree well inside a 2 MiB thread stack.
pub const MAX_DEPTH: usize = 64;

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
/// Lists may nest at most [`MAX_DEPTH`] deep.
pub fn read(src: &str) -> Result<Sexp, SyntaxError> {
    let tokens = tokenize(src);
    if tokens.is_empty() {
        return Err(SyntaxError::at(
            src,
            0,
            "expected an expression, found nothing",
        ));
    }
    let mut pos = 0;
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

/// Reads the node starting at `tokens[*pos]` with an explicit stack of open lists
/// (no recursion), refusing a list nested deeper than [`MAX_DEPTH`].
fn read_node(src: &str, tokens: &[(&str, usize)], pos: &mut usize) -> Result<Sexp, SyntaxError> {
    // Open lists, outermost first: their items so far and where they start.
    let mut open: Vec<(Vec<Sexp>, usize)> = Vec::new();
    loop {
        let Some(&(tok, off)) = tokens.get(*pos) else {
            let start = open.last().map_or(src.len(), |(_, o)| *o);
            return Err(SyntaxError::at(src, start, "unclosed `(`"));
        };
        *pos += 1;
        let done = match tok {
            "(" => {
                if open.len() == MAX_DEPTH {
                    return Err(SyntaxError::at(
                        src,
                        off,
                        format!("nesting deeper than {MAX_DEPTH} levels"),
                    ));
                }
                open.push((Vec::new(), off));
                continue;
            }
            ")" => match open.pop() {
                Some((items, start)) => Sexp::List(items, start),
                None => return Err(SyntaxError::at(src, off, "unexpected `)`")),
            },
            word => Sexp::Atom(word.to_string(), off),
        };
        match open.last_mut() {
            Some((items, _)) => items.push(done),
            None => return Ok(done),
        }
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

    /// `(` nested `depth` deep around `inner`, closed again.
    fn nested(open: &str, depth: usize, inner: &str) -> String {
        open.repeat(depth) + inner + &")".repeat(depth)
    }

    #[test]
    fn nesting_is_limited_and_the_error_says_where() {
        let e = read(&nested("(and ", 100_000, "")).unwrap_err();
        assert_eq!(e.message, format!("nesting deeper than {MAX_DEPTH} levels"));
        // The 65th `(` starts at column 5 * 64 + 1.
        assert_eq!((e.line, e.column), (1, 5 * MAX_DEPTH + 1));
        // Unclosed and deep: the limit is what is reported, not a crash.
        assert!(read(&"(".repeat(1_000_000)).is_err());
        // Just at the limit: reads.
        let ok = read(&nested("(a ", MAX_DEPTH, "")).unwrap();
        let mut depth = 0;
        let mut node = &ok;
        while let Sexp::List(items, _) = node {
            depth += 1;
            match items.last() {
                Some(n @ Sexp::List(..)) => node = n,
                _ => break,
            }
        }
        assert_eq!(depth, MAX_DEPTH);
        assert!(read(&nested("(a ", MAX_DEPTH + 1, "")).is_err());
    }
}
