//! Any linear `:metric`: `(:metric minimize|maximize EXPR)` with EXPR a linear
//! combination of fluents (and `(total-time)`, a plan's length for actions without
//! duration) becomes a cost per action — what the action adds to the metric through its
//! numeric effects — so the planner minimises it like `total-cost`.

use skillhost_domain::{Atom, Condition, Effect, NumExpr, NumOp, Term, UpdateOp};

/// `(total-time)`: for instantaneous actions, one per action.
const TOTAL_TIME: &str = "total-time";

/// The metric as weights of ground fluents: what one unit of each adds to the cost.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Weights {
    /// (fluent, weight), e.g. `((fuel-used), 4.0)`.
    fluents: Vec<(Atom, f64)>,
    /// Weight of `(total-time)`.
    per_action: f64,
}

/// Why a metric cannot be turned into action costs.
pub(super) type MetricError = String;

/// The linear form of `e`: a constant and weighted fluents.
fn linear(e: &NumExpr, scale: f64, out: &mut Vec<(Atom, f64)>) -> Result<(), MetricError> {
    match e {
        NumExpr::Number(_) => Ok(()),
        NumExpr::Fluent(a) => {
            if let Some(t) = a.args.iter().find(|t| matches!(t, Term::Var(_))) {
                return Err(format!(
                    "the metric names a variable ({t}); it must be ground"
                ));
            }
            match out
                .iter_mut()
                .find(|(b, _)| b.name == a.name && b.args == a.args)
            {
                Some((_, w)) => *w += scale,
                None => out.push((a.clone(), scale)),
            }
            Ok(())
        }
        NumExpr::Op(NumOp::Add, x, y) => {
            linear(x, scale, out)?;
            linear(y, scale, out)
        }
        NumExpr::Op(NumOp::Sub, x, y) => {
            linear(x, scale, out)?;
            linear(y, -scale, out)
        }
        NumExpr::Op(NumOp::Mul, x, y) => match (constant(x), constant(y)) {
            (Some(c), _) => linear(y, scale * c, out),
            (_, Some(c)) => linear(x, scale * c, out),
            _ => Err(format!(
                "`{e}` multiplies two fluents: the metric must be linear"
            )),
        },
        NumExpr::Op(NumOp::Div, x, y) => match constant(y) {
            Some(c) if c != 0.0 => linear(x, scale / c, out),
            _ => Err(format!(
                "`{e}` divides by something other than a non-zero number"
            )),
        },
        NumExpr::Var(..) | NumExpr::If(..) => Err(format!("`{e}` cannot be in a metric")),
    }
}

/// The value of an expression without fluents.
fn constant(e: &NumExpr) -> Option<f64> {
    match e {
        NumExpr::Number(n) => Some(*n),
        NumExpr::Op(op, x, y) => {
            let (x, y) = (constant(x)?, constant(y)?);
            Some(match op {
                NumOp::Add => x + y,
                NumOp::Sub => x - y,
                NumOp::Mul => x * y,
                NumOp::Div => x / y,
            })
        }
        _ => None,
    }
}

impl Weights {
    /// The weights of `expr`, to minimise (or maximise: negated).
    pub(super) fn new(expr: &NumExpr, minimize: bool) -> Result<Weights, MetricError> {
        let mut fluents = Vec::new();
        linear(expr, if minimize { 1.0 } else { -1.0 }, &mut fluents)?;
        let per_action = fluents
            .iter()
            .filter(|(a, _)| a.name == TOTAL_TIME)
            .map(|(_, w)| *w)
            .sum();
        fluents.retain(|(a, w)| a.name != TOTAL_TIME && *w != 0.0);
        Ok(Weights {
            fluents,
            per_action,
        })
    }

    /// What `effect` adds to the metric: a cost expression for its action, `(total-cost)`
    /// increases (already split off into `costs`) included when the metric weighs it.
    pub(super) fn cost(
        &self,
        action: &str,
        effect: &Effect,
        costs: &[NumExpr],
    ) -> Result<NumExpr, MetricError> {
        let mut terms = Vec::new();
        if self.per_action != 0.0 {
            terms.push(NumExpr::Number(self.per_action));
        }
        if let Some((_, w)) = self
            .fluents
            .iter()
            .find(|(a, _)| a.name == skillhost_domain::TOTAL_COST)
        {
            terms.extend(costs.iter().map(|c| scaled(*w, c.clone())));
        }
        self.effect_terms(action, effect, None, &mut terms)?;
        if let Some(n) = terms.iter().filter_map(constant).find(|n| *n < 0.0) {
            return Err(format!(
                "with this metric action `{action}` has a negative cost ({n}); the planner needs costs ≥ 0"
            ));
        }
        Ok(terms
            .into_iter()
            .reduce(|a, b| NumExpr::Op(NumOp::Add, Box::new(a), Box::new(b)))
            .unwrap_or(NumExpr::Number(0.0)))
    }

    fn effect_terms(
        &self,
        action: &str,
        effect: &Effect,
        guard: Option<&Condition>,
        terms: &mut Vec<NumExpr>,
    ) -> Result<(), MetricError> {
        match effect {
            Effect::And(es) => es
                .iter()
                .try_for_each(|e| self.effect_terms(action, e, guard, terms)),
            Effect::When(c, e) => {
                let inner = match guard {
                    None => c.clone(),
                    Some(g) => Condition::And(vec![g.clone(), c.clone()]),
                };
                self.effect_terms(action, e, Some(&inner), terms)
            }
            Effect::Forall(_, e) => {
                let mut inner = Vec::new();
                self.effect_terms(action, e, guard, &mut inner)?;
                if inner.is_empty() {
                    Ok(())
                } else {
                    Err(format!(
                        "action `{action}` changes a metric fluent inside `forall`, which is not supported"
                    ))
                }
            }
            Effect::Update(op, f, value) => {
                for (m, w) in &self.fluents {
                    if m.name != f.name {
                        continue;
                    }
                    let sign = match op {
                        UpdateOp::Increase => 1.0,
                        UpdateOp::Decrease => -1.0,
                        _ => {
                            return Err(format!(
                                "action `{action}` assigns `{f}`, which the metric weighs; only `increase` and `decrease` of metric fluents are supported"
                            ));
                        }
                    };
                    // `(f ?x)` is the metric's `(f c)` where the arguments agree.
                    let same: Vec<Condition> = f
                        .args
                        .iter()
                        .zip(&m.args)
                        .filter(|(a, b)| a != b)
                        .map(|(a, b)| Condition::Same(a.clone(), b.clone()))
                        .collect();
                    if f.args
                        .iter()
                        .zip(&m.args)
                        .any(|(a, b)| matches!((a, b), (Term::Const(x), Term::Const(y)) if x != y))
                    {
                        continue;
                    }
                    // Update amounts are taken to be ≥ 0 (as PDDL domains write them): a
                    // negative weight on one would make the action cost less than nothing.
                    if sign * w < 0.0 {
                        return Err(format!(
                            "with this metric action `{action}` has a negative cost (it {} `{f}`, which the metric {}); the planner needs costs ≥ 0",
                            if sign > 0.0 { "increases" } else { "decreases" },
                            if *w > 0.0 { "minimises" } else { "maximises" },
                        ));
                    }
                    let mut conds: Vec<Condition> = guard.into_iter().cloned().collect();
                    conds.extend(same);
                    let term = scaled(sign * w, value.clone());
                    terms.push(match conds.len() {
                        0 => term,
                        1 => guarded(conds.pop().expect("one"), term),
                        _ => guarded(Condition::And(conds), term),
                    });
                }
                Ok(())
            }
            Effect::Add(_) | Effect::Delete(_) => Ok(()),
        }
    }
}

fn scaled(w: f64, e: NumExpr) -> NumExpr {
    if w == 1.0 {
        return e;
    }
    match constant(&e) {
        Some(c) => NumExpr::Number(w * c),
        None => NumExpr::Op(NumOp::Mul, Box::new(NumExpr::Number(w)), Box::new(e)),
    }
}

fn guarded(c: Condition, e: NumExpr) -> NumExpr {
    NumExpr::If(Box::new(c), Box::new(e), Box::new(NumExpr::Number(0.0)))
}
