//! Typed trees of the descriptor language, printed back in PDDL syntax by `Display`.

use std::fmt;

/// An argument of a predicate or function: a `?variable` or a constant entity id.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Term {
    /// `?name`, bound by a parameter or a quantifier (stored without the `?`).
    Var(String),
    /// An entity id.
    Const(String),
}

/// A predicate or function applied to terms, e.g. `(at ?o ?l)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Atom {
    /// Predicate or function name.
    pub name: String,
    /// Arguments.
    pub args: Vec<Term>,
    /// Byte offset in the source, for error messages.
    pub offset: usize,
}

/// A typed variable of a quantifier, `?b - box`.
#[derive(Debug, Clone, PartialEq)]
pub struct TypedVar {
    /// Name without `?`.
    pub name: String,
    /// Kind.
    pub type_name: String,
}

/// Comparison operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CmpOp {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `=` between numbers
    Eq,
}

/// Arithmetic operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NumOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// Numeric effect operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpdateOp {
    /// `increase`
    Increase,
    /// `decrease`
    Decrease,
    /// `assign`
    Assign,
}

/// A condition (precondition, `when` guard, goal).
#[derive(Debug, Clone, PartialEq)]
pub enum Condition {
    /// All hold; `(and)` is true.
    And(Vec<Condition>),
    /// At least one holds; `(or)` is false.
    Or(Vec<Condition>),
    /// Does not hold.
    Not(Box<Condition>),
    /// If the first holds, so does the second.
    Imply(Box<Condition>, Box<Condition>),
    /// A predicate holds.
    Atom(Atom),
    /// Two terms denote the same entity.
    Same(Term, Term),
    /// A numeric comparison.
    Compare(CmpOp, NumExpr, NumExpr),
    /// Holds for every binding of the variables.
    Forall(Vec<TypedVar>, Box<Condition>),
    /// Holds for some binding of the variables.
    Exists(Vec<TypedVar>, Box<Condition>),
}

/// An effect.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    /// All of them.
    And(Vec<Effect>),
    /// The predicate becomes true.
    Add(Atom),
    /// The predicate becomes false.
    Delete(Atom),
    /// The effect happens only where the condition held before the action.
    When(Condition, Box<Effect>),
    /// A numeric fluent changes.
    Update(UpdateOp, Atom, NumExpr),
    /// The effect for every binding of the variables.
    Forall(Vec<TypedVar>, Box<Effect>),
}

/// A numeric expression.
#[derive(Debug, Clone, PartialEq)]
pub enum NumExpr {
    /// A literal.
    Number(f64),
    /// A numeric fluent, e.g. `(load ?l)`.
    Fluent(Atom),
    /// A `number` parameter, `?x`.
    Var(String, usize),
    /// Arithmetic.
    Op(NumOp, Box<NumExpr>, Box<NumExpr>),
    /// `(if c a b)`: `a` where `c` holds, else `b`. Only in `cost`.
    If(Box<Condition>, Box<NumExpr>, Box<NumExpr>),
}

impl fmt::Display for Term {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Term::Var(v) => write!(f, "?{v}"),
            Term::Const(c) => f.write_str(c),
        }
    }
}

impl fmt::Display for Atom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}", self.name)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        f.write_str(")")
    }
}

fn vars(f: &mut fmt::Formatter<'_>, vars: &[TypedVar]) -> fmt::Result {
    f.write_str("(")?;
    for (i, v) in vars.iter().enumerate() {
        if i > 0 {
            f.write_str(" ")?;
        }
        write!(f, "?{} - {}", v.name, v.type_name)?;
    }
    f.write_str(")")
}

fn list<T: fmt::Display>(f: &mut fmt::Formatter<'_>, head: &str, items: &[T]) -> fmt::Result {
    write!(f, "({head}")?;
    for i in items {
        write!(f, " {i}")?;
    }
    f.write_str(")")
}

impl CmpOp {
    /// The operator's symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
            CmpOp::Eq => "=",
        }
    }
}

impl NumOp {
    /// The operator's symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            NumOp::Add => "+",
            NumOp::Sub => "-",
            NumOp::Mul => "*",
            NumOp::Div => "/",
        }
    }

    /// `x op y`.
    pub fn apply(self, x: f64, y: f64) -> f64 {
        match self {
            NumOp::Add => x + y,
            NumOp::Sub => x - y,
            NumOp::Mul => x * y,
            NumOp::Div => x / y,
        }
    }
}

impl UpdateOp {
    /// The operator's keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            UpdateOp::Increase => "increase",
            UpdateOp::Decrease => "decrease",
            UpdateOp::Assign => "assign",
        }
    }
}

impl fmt::Display for Condition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Condition::And(cs) => list(f, "and", cs),
            Condition::Or(cs) => list(f, "or", cs),
            Condition::Not(c) => write!(f, "(not {c})"),
            Condition::Imply(a, b) => write!(f, "(imply {a} {b})"),
            Condition::Atom(a) => a.fmt(f),
            Condition::Same(a, b) => write!(f, "(= {a} {b})"),
            Condition::Compare(op, a, b) => write!(f, "({} {a} {b})", op.symbol()),
            Condition::Forall(vs, c) | Condition::Exists(vs, c) => {
                let q = if matches!(self, Condition::Forall(..)) {
                    "forall"
                } else {
                    "exists"
                };
                write!(f, "({q} ")?;
                vars(f, vs)?;
                write!(f, " {c})")
            }
        }
    }
}

impl fmt::Display for Effect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Effect::And(es) => list(f, "and", es),
            Effect::Add(a) => a.fmt(f),
            Effect::Delete(a) => write!(f, "(not {a})"),
            Effect::When(c, e) => write!(f, "(when {c} {e})"),
            Effect::Update(op, a, v) => write!(f, "({} {a} {v})", op.keyword()),
            Effect::Forall(vs, e) => {
                f.write_str("(forall ")?;
                vars(f, vs)?;
                write!(f, " {e})")
            }
        }
    }
}

impl fmt::Display for NumExpr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NumExpr::Number(n) => write!(f, "{n}"),
            NumExpr::Fluent(a) => a.fmt(f),
            NumExpr::Var(v, _) => write!(f, "?{v}"),
            NumExpr::Op(op, a, b) => write!(f, "({} {a} {b})", op.symbol()),
            NumExpr::If(c, a, b) => write!(f, "(if {c} {a} {b})"),
        }
    }
}
