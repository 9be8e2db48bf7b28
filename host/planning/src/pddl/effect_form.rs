//! Effects in the form PDDL 2.1 allows.
//!
//! The descriptor language nests freely: `(and (and …))`, `when` around `forall`, `if`
//! anywhere inside a cost. PDDL 2.1 does not: an action's effect is one `(and c-effect*)`
//! where a c-effect is a p-effect (`(p …)`, `(not (p …))`, `(increase f e)`), a
//! `(forall (vars) effect)` or a `(when GD (and p-effect*))`, and a numeric expression has
//! no conditionals. This module rewrites an effect into that form without changing what
//! it does: nested `and`s are flattened, the guards of nested `when`s are conjoined and
//! pushed down to the p-effects (through `forall`, whose variables they do not mention),
//! and every `(if c a b)` inside an expression becomes one guarded update per case.

use skillhost_domain::{Effect, NumExpr};

/// One c-effect of the normal form.
enum CEffect {
    /// A p-effect that happens where all the guards held before the action.
    Plain { guards: Vec<String>, effect: String },
    /// `(forall (vars) (and …))`.
    Forall { vars: String, body: Vec<CEffect> },
}

/// `effect` followed by `(increase (total-cost) cost)`, as one PDDL 2.1 `(and …)`.
pub(super) fn action_effect(effect: &Effect, cost: &NumExpr) -> String {
    let mut out = Vec::new();
    collect(effect, &[], &mut out);
    for (guards, value) in cases(cost) {
        // A zero increase is a no-op; planners' parsers accept it but it is noise.
        if matches!(value, NumExpr::Number(n) if n == 0.0) {
            continue;
        }
        out.push(CEffect::Plain {
            guards,
            effect: format!("(increase (total-cost) {value})"),
        });
    }
    render(&out)
}

/// Appends the c-effects of `effect` under `guards` to `out`.
fn collect(effect: &Effect, guards: &[String], out: &mut Vec<CEffect>) {
    let plain = |effect: String, out: &mut Vec<CEffect>| {
        out.push(CEffect::Plain {
            guards: guards.to_vec(),
            effect,
        })
    };
    match effect {
        Effect::And(es) => es.iter().for_each(|e| collect(e, guards, out)),
        Effect::Add(_) | Effect::Delete(_) => plain(effect.to_string(), out),
        Effect::Update(op, fluent, value) => {
            for (more, value) in cases(value) {
                out.push(CEffect::Plain {
                    guards: guards.iter().cloned().chain(more).collect(),
                    effect: format!("({} {fluent} {value})", op.keyword()),
                });
            }
        }
        Effect::When(c, e) => {
            let mut inner = guards.to_vec();
            inner.push(c.to_string());
            collect(e, &inner, out);
        }
        Effect::Forall(vars, e) => {
            let mut body = Vec::new();
            collect(e, guards, &mut body);
            let vars = vars
                .iter()
                .map(|v| format!("?{} - {}", v.name, v.type_name))
                .collect::<Vec<_>>()
                .join(" ");
            out.push(CEffect::Forall { vars, body });
        }
    }
}

/// The if-free cases of `expr`: each is the guards under which it takes that value.
fn cases(expr: &NumExpr) -> Vec<(Vec<String>, NumExpr)> {
    match expr {
        NumExpr::If(c, a, b) => {
            let c = c.to_string();
            let not_c = format!("(not {c})");
            let mut out = Vec::new();
            for (guard, branch) in [(c, a), (not_c, b)] {
                for (mut guards, value) in cases(branch) {
                    guards.insert(0, guard.clone());
                    out.push((guards, value));
                }
            }
            out
        }
        NumExpr::Op(op, a, b) => {
            let (a, b) = (cases(a), cases(b));
            let mut out = Vec::new();
            for (ga, ea) in &a {
                for (gb, eb) in &b {
                    let guards: Vec<String> = ga.iter().chain(gb).cloned().collect();
                    if !contradictory(&guards) {
                        out.push((
                            guards,
                            NumExpr::Op(*op, Box::new(ea.clone()), Box::new(eb.clone())),
                        ));
                    }
                }
            }
            out
        }
        other => vec![(Vec::new(), other.clone())],
    }
}

/// Whether the guards hold both a condition and its negation (the same `if` met twice).
fn contradictory(guards: &[String]) -> bool {
    guards
        .iter()
        .any(|g| guards.iter().any(|h| *h == format!("(not {g})")))
}

/// The c-effects as one `(and …)`; consecutive guarded p-effects under the same guards
/// share a `when`.
fn render(effects: &[CEffect]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < effects.len() {
        match &effects[i] {
            CEffect::Forall { vars, body } => {
                parts.push(format!("(forall ({vars}) {})", render(body)));
                i += 1;
            }
            CEffect::Plain { guards, effect } if guards.is_empty() => {
                parts.push(effect.clone());
                i += 1;
            }
            CEffect::Plain { guards, .. } => {
                let mut group = Vec::new();
                while let Some(CEffect::Plain { guards: g, effect }) = effects.get(i) {
                    if g != guards {
                        break;
                    }
                    group.push(effect.as_str());
                    i += 1;
                }
                let body = match group.as_slice() {
                    [one] => one.to_string(),
                    many => format!("(and {})", many.join(" ")),
                };
                let guard = match guards.as_slice() {
                    [one] => one.clone(),
                    many => format!("(and {})", many.join(" ")),
                };
                parts.push(format!("(when {guard} {body})"));
            }
        }
    }
    format!("(and {})", parts.join(" "))
}
