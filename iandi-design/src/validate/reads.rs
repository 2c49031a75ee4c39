//! Names in expressions: what each reads (transitively through `let`s and
//! manifolds, shifted by enclosing `der()`s), and whether a context may read it
//! (measurability of the laws, the plant's and β's restrictions, reference orders).

use super::suggest::closest;
use super::*;
use crate::builtin::Builtin;
use crate::naming::ref_term;

impl V<'_> {
    /// Shape of the name `n`; records what it reads.
    pub(super) fn name_shape(
        &mut self,
        n: &str,
        sp: Sp,
        ctx: Ctx,
        reads: &mut Vec<Read>,
        der_level: usize,
    ) -> Option<Shape> {
        let Some(kind) = self.kinds.get(n).cloned() else {
            self.unknown_name(n, sp);
            return None;
        };
        let mut push = |what| {
            reads.push(Read {
                what,
                name: n.to_string(),
                sp,
            })
        };
        Some(match kind {
            Kind::State { measured, len } => {
                push(ReadKind::State { measured });
                if der_level > 0 {
                    push(ReadKind::Der);
                }
                Shape::from_len(len)
            }
            Kind::Input { len } => {
                push(ReadKind::Input);
                Shape::from_len(len)
            }
            Kind::Unknown { len } => {
                push(ReadKind::Unknown);
                Shape::from_len(len)
            }
            Kind::Uncertain { nominal } => {
                push(ReadKind::Uncertain { nominal });
                Shape::Scalar
            }
            Kind::Nominal => {
                push(ReadKind::Nominal);
                Shape::Scalar
            }
            Kind::Known => Shape::Scalar,
            Kind::Gain => {
                push(ReadKind::Gain);
                Shape::Scalar
            }
            Kind::Reference { len, order } => {
                let level = der_level;
                push(ReadKind::Reference { level, order });
                Shape::from_len(len)
            }
            Kind::Target { len } => Shape::from_len(len),
            Kind::Let | Kind::Manifold => return self.def_shape(n, sp, ctx, reads, der_level),
            Kind::Output => {
                self.err(
                    sp,
                    format!(
                        "`{n}` is an output; outputs are reported, not used in other expressions"
                    ),
                );
                return None;
            }
        })
    }

    /// A name that is not declared: the error, with a suggestion.
    fn unknown_name(&mut self, n: &str, sp: Sp) {
        let cands: Vec<&str> = self.kinds.keys().map(|s| s.as_str()).collect();
        let close = closest(n, cands.into_iter());
        let hint = if Builtin::from_name(n).is_some() {
            let mean = close.map_or(String::new(), |c| format!("; did you mean `{c}`?"));
            format!("{mean}; `{n}` is a function: call it as `{n}(..)`")
        } else {
            // A new name is as likely as a misspelt one: say how to declare it.
            let declare = format!(
                "declare it, e.g. `gain {n} = 1.0;` (or as `known`, `unknown`, `state`, `input`)"
            );
            match close {
                Some(c) => format!("; did you mean `{c}`? Or {declare}"),
                None => format!("; help: {declare}"),
            }
        };
        self.err(sp, format!("cannot find `{n}` in this design{hint}"));
    }

    /// A `let` or manifold used in an expression: its shape; its reads (shifted
    /// by the enclosing `der()` level) are checked here against `ctx`, or carried
    /// on when the user is itself a `let`.
    fn def_shape(
        &mut self,
        n: &str,
        sp: Sp,
        ctx: Ctx,
        reads: &mut Vec<Read>,
        der_level: usize,
    ) -> Option<Shape> {
        let Some((shape, inner)) = self.defs.get(n).cloned() else {
            self.err(
                sp,
                format!("`{n}` is used before it is defined; move its definition up"),
            );
            return None;
        };
        let shifted = inner.into_iter().map(|mut r| {
            if let ReadKind::Reference { level, .. } = &mut r.what {
                *level += der_level;
            }
            r
        });
        if ctx == Ctx::Let {
            reads.extend(shifted);
        } else {
            let shifted: Vec<Read> = shifted.collect();
            let what = ctx.what().to_string();
            self.check_reads(&shifted, ctx, &what, Some((n, sp)));
        }
        if der_level > 0 {
            reads.push(Read {
                what: ReadKind::Der,
                name: n.to_string(),
                sp,
            });
        }
        Some(shape)
    }

    /// Reports reads not allowed in `ctx`; `via` names the let that carried them.
    pub(super) fn check_reads(
        &mut self,
        reads: &[Read],
        ctx: Ctx,
        what: &str,
        via: Option<(&str, Sp)>,
    ) {
        for r in reads {
            let (sp, through) = match via {
                Some((name, sp)) => (sp, format!(" (through `{name}`)")),
                None => (r.sp, String::new()),
            };
            if let Some(m) = read_message(r, ctx, what, &through) {
                self.err(sp, m);
            }
        }
    }
}

/// Why `ctx` may not read `r` (`None`: it may). `what` names the user of the
/// read, `through` the `let` that carried it.
fn read_message(r: &Read, ctx: Ctx, what: &str, through: &str) -> Option<String> {
    use Ctx::*;
    let name = &r.name;
    Some(match (&r.what, ctx) {
        (_, Let) => return None,
        (ReadKind::State { measured: false }, Control | Manifold | Update | Output) => format!(
            "{what} reads unmeasured state `{name}`{through}; laws may use measured signals only: use `est({name})`"
        ),
        (ReadKind::Unknown, Control | Manifold | Update | Output) => format!(
            "{what} reads unknown parameter `{name}`{through}; laws cannot know it: use its estimate `est({name})`"
        ),
        (ReadKind::Uncertain { nominal }, Control | Manifold | Update | Output | Beta) => format!(
            "{what} reads the true value of uncertain constant `{name}`{through}, which the controller does not know: use its nominal `{nominal}`"
        ),
        (ReadKind::Input, Control | Manifold) => format!(
            "{what} reads input `{name}`{through}; a control law or manifold cannot depend on the inputs (use `solving` for an implicit law)"
        ),
        (ReadKind::Input, Beta) => format!(
            "{what} depends on input `{name}`{through}; β may depend on measured states and references only"
        ),
        (ReadKind::State { measured: false }, Beta) => format!(
            "{what} depends on unmeasured state `{name}`{through}; β may depend on measured states only"
        ),
        (ReadKind::Unknown, Beta) => format!(
            "{what} depends on unknown parameter `{name}`{through}; β may depend on measured states only"
        ),
        (ReadKind::Est, Beta) => format!(
            "{what} depends on the estimate `est({name})`{through}; β must not depend on θ̂"
        ),
        (ReadKind::Der, Beta) => format!("{what} uses der(){through}; β cannot depend on time derivatives"),
        (ReadKind::Est, Plant) => format!(
            "{what} uses `est({name})`{through}; the plant uses the true quantity `{name}`"
        ),
        (ReadKind::Der, Plant) => format!("{what} uses der(){through}; the plant right-hand side is written without derivatives"),
        (ReadKind::Gain, Plant) => format!(
            "{what} reads gain `{name}`{through}; controller gains are not part of the plant (declare plant constants with `known`)"
        ),
        (ReadKind::Nominal, Plant) => format!(
            "{what} reads nominal `{name}`{through}; the plant uses the true uncertain constant"
        ),
        (ReadKind::Reference { level, order }, Beta) if *level >= *order => format!(
            "{what} depends on {}{through}, whose time derivative is not declared: declare `reference {name} order {}` (I&I needs ∂β/∂r · ṙ)",
            ref_term(name, *level),
            level + 1
        ),
        (ReadKind::Reference { level, order }, _) if *level > *order => format!(
            "{what} uses {}{through}, but `{name}` is declared with order {order}: declare `reference {name} order {level}`",
            ref_term(name, *level),
        ),
        (_, Value) => format!("a default value must be a number; it cannot use `{name}`"),
        (ReadKind::State { .. } | ReadKind::Input | ReadKind::Unknown | ReadKind::Uncertain { .. } | ReadKind::Reference { .. } | ReadKind::Est | ReadKind::Der, Bound) => format!(
            "an input bound may use numbers, gains, known constants and nominals only, not `{name}`"
        ),
        _ => return None,
    })
}
