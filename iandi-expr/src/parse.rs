//! Parser for the plain text syntax (see `print.rs`). Errors carry byte
//! positions; nothing here panics on any input.
//!
//! Grammar (`^` right-associative, binds tighter than unary minus, so
//! `-x^2 = -(x^2)` and `2^-1 = 1/2`):
//!
//! ```text
//! sum     := product (('+' | '-') product)*
//! product := unary (('*' | '/') unary)*
//! unary   := ('-' | '+') unary | power
//! power   := atom ('^' unary)?
//! atom    := number | name | name '(' args ')' | '(' sum ')'
//! ite     := 'ite' '(' sum cmp sum ',' sum ',' sum ')'   cmp: < <= > >=
//! name    := [A-Za-z_][A-Za-z0-9_]* ('[' digits ']')*
//! ```
//! Integers are exact; a number with `.` or an exponent is an `f64`; the
//! names `inf` and `nan` are the non-finite floats (so every printed float
//! reads back), not symbols.

use crate::arena::Ctx;
use crate::error::ExprError;
use crate::node::{Cmp, Func, Id};

const MAX_DEPTH: usize = 200;

struct Parser<'a> {
    src: &'a [u8],
    pos: usize,
    depth: usize,
}

impl Ctx {
    /// Parse text (see the module docs) into a canonical node.
    pub fn parse(&mut self, text: &str) -> Result<Id, ExprError> {
        let mut p = Parser {
            src: text.as_bytes(),
            pos: 0,
            depth: 0,
        };
        let e = p.sum(self)?;
        p.skip_ws();
        if p.pos < p.src.len() {
            return Err(p.err(format!("unexpected `{}`", p.peek_char())));
        }
        Ok(e)
    }
}

impl<'a> Parser<'a> {
    fn err(&self, msg: impl Into<String>) -> ExprError {
        ExprError::Parse {
            pos: self.pos,
            msg: msg.into(),
        }
    }

    fn peek_char(&self) -> String {
        let rest = &self.src[self.pos.min(self.src.len())..];
        match std::str::from_utf8(rest) {
            Ok(s) => s.chars().next().map(String::from).unwrap_or_default(),
            Err(_) => format!("\\x{:02x}", rest.first().copied().unwrap_or(0)),
        }
    }

    fn skip_ws(&mut self) {
        while self.pos < self.src.len() && self.src[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.src.get(self.pos).copied()
    }

    fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: u8) -> Result<(), ExprError> {
        if self.eat(c) {
            Ok(())
        } else if self.pos >= self.src.len() {
            Err(self.err(format!("expected `{}`, found end of input", c as char)))
        } else {
            Err(self.err(format!(
                "expected `{}`, found `{}`",
                c as char,
                self.peek_char()
            )))
        }
    }

    fn enter(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.err("expression nested too deeply"));
        }
        Ok(())
    }

    fn sum(&mut self, cx: &mut Ctx) -> Result<Id, ExprError> {
        self.enter()?;
        let mut acc = self.product(cx)?;
        loop {
            if self.eat(b'+') {
                let r = self.product(cx)?;
                acc = cx.add(&[acc, r]);
            } else if self.eat(b'-') {
                let r = self.product(cx)?;
                acc = cx.sub(acc, r);
            } else {
                break;
            }
        }
        self.depth -= 1;
        Ok(acc)
    }

    fn product(&mut self, cx: &mut Ctx) -> Result<Id, ExprError> {
        // n-ary: `2*(x + y)*y` is one product (a binary fold would distribute
        // `2*(x + y)` first)
        let first = self.unary(cx)?;
        let mut factors = vec![first];
        loop {
            if self.eat(b'*') {
                factors.push(self.unary(cx)?);
            } else if self.eat(b'/') {
                let r = self.unary(cx)?;
                if cx.is_zero(r) {
                    return Err(ExprError::DivisionByZero);
                }
                factors.push(cx.powi(r, -1));
            } else {
                break;
            }
        }
        if factors.len() == 1 {
            return Ok(first);
        }
        Ok(cx.mul(&factors))
    }

    fn unary(&mut self, cx: &mut Ctx) -> Result<Id, ExprError> {
        self.enter()?;
        let r = if self.eat(b'-') {
            let a = self.unary(cx)?;
            cx.neg(a)
        } else if self.eat(b'+') {
            self.unary(cx)?
        } else {
            self.power(cx)?
        };
        self.depth -= 1;
        Ok(r)
    }

    fn power(&mut self, cx: &mut Ctx) -> Result<Id, ExprError> {
        let b = self.atom(cx)?;
        if self.eat(b'^') {
            let e = self.unary(cx)?;
            if cx.is_zero(b) {
                if let Some(v) = cx.as_f64(e) {
                    if v < 0.0 {
                        return Err(ExprError::DivisionByZero);
                    }
                }
            }
            return Ok(cx.pow(b, e));
        }
        Ok(b)
    }

    fn atom(&mut self, cx: &mut Ctx) -> Result<Id, ExprError> {
        let c = match self.peek() {
            Some(c) => c,
            None => return Err(self.err("expected an expression, found end of input")),
        };
        if c == b'(' {
            self.pos += 1;
            let e = self.sum(cx)?;
            self.expect(b')')?;
            return Ok(e);
        }
        if c.is_ascii_digit() || c == b'.' {
            return self.number(cx);
        }
        if c.is_ascii_alphabetic() || c == b'_' {
            let start = self.pos;
            let name = self.name();
            if self.peek() == Some(b'(') {
                self.pos += 1;
                return self.call(cx, &name, start);
            }
            return Ok(match name.as_str() {
                "inf" => cx.float(f64::INFINITY),
                "nan" => cx.float(f64::NAN),
                _ => cx.sym(&name),
            });
        }
        Err(self.err(format!("unexpected `{}`", self.peek_char())))
    }

    fn name(&mut self) -> String {
        let start = self.pos;
        while self.pos < self.src.len()
            && (self.src[self.pos].is_ascii_alphanumeric() || self.src[self.pos] == b'_')
        {
            self.pos += 1;
        }
        // index suffixes like theta[0]
        loop {
            let save = self.pos;
            if self.src.get(self.pos) == Some(&b'[') {
                self.pos += 1;
                let d0 = self.pos;
                while self.pos < self.src.len() && self.src[self.pos].is_ascii_digit() {
                    self.pos += 1;
                }
                if self.pos > d0 && self.src.get(self.pos) == Some(&b']') {
                    self.pos += 1;
                    continue;
                }
            }
            self.pos = save;
            break;
        }
        String::from_utf8_lossy(&self.src[start..self.pos]).into_owned()
    }

    fn number(&mut self, cx: &mut Ctx) -> Result<Id, ExprError> {
        let start = self.pos;
        let mut is_float = false;
        while self.pos < self.src.len() && self.src[self.pos].is_ascii_digit() {
            self.pos += 1;
        }
        if self.src.get(self.pos) == Some(&b'.') {
            is_float = true;
            self.pos += 1;
            while self.pos < self.src.len() && self.src[self.pos].is_ascii_digit() {
                self.pos += 1;
            }
        }
        if matches!(self.src.get(self.pos), Some(b'e' | b'E')) {
            let save = self.pos;
            self.pos += 1;
            if matches!(self.src.get(self.pos), Some(b'+' | b'-')) {
                self.pos += 1;
            }
            let d0 = self.pos;
            while self.pos < self.src.len() && self.src[self.pos].is_ascii_digit() {
                self.pos += 1;
            }
            if self.pos == d0 {
                self.pos = save;
            } else {
                is_float = true;
            }
        }
        let text = std::str::from_utf8(&self.src[start..self.pos]).unwrap_or("");
        if !is_float {
            if let Ok(n) = text.parse::<i64>() {
                return Ok(cx.int(n));
            }
        }
        match text.parse::<f64>() {
            Ok(v) => Ok(cx.float(v)),
            Err(_) => Err(ExprError::Parse {
                pos: start,
                msg: format!("malformed number `{text}`"),
            }),
        }
    }

    fn cmp(&mut self) -> Option<Cmp> {
        match self.peek()? {
            b'<' => {
                self.pos += 1;
                Some(if self.src.get(self.pos) == Some(&b'=') {
                    self.pos += 1;
                    Cmp::Le
                } else {
                    Cmp::Lt
                })
            }
            b'>' => {
                self.pos += 1;
                Some(if self.src.get(self.pos) == Some(&b'=') {
                    self.pos += 1;
                    Cmp::Ge
                } else {
                    Cmp::Gt
                })
            }
            _ => None,
        }
    }

    fn call(&mut self, cx: &mut Ctx, name: &str, start: usize) -> Result<Id, ExprError> {
        if name == "ite" {
            let a = self.sum(cx)?;
            let c = match self.cmp() {
                Some(c) => c,
                None => return Err(self.err("expected a comparison (<, <=, >, >=) in ite")),
            };
            let b = self.sum(cx)?;
            self.expect(b',')?;
            let t = self.sum(cx)?;
            self.expect(b',')?;
            let e = self.sum(cx)?;
            self.expect(b')')?;
            return Ok(cx.ite(c, a, b, t, e));
        }
        if name != "pow" && Func::from_name(name).is_none() {
            return Err(ExprError::UnknownFunction {
                name: name.to_string(),
                pos: start,
            });
        }
        let mut args = Vec::new();
        if !self.eat(b')') {
            loop {
                args.push(self.sum(cx)?);
                if self.eat(b',') {
                    continue;
                }
                self.expect(b')')?;
                break;
            }
        }
        cx.call(name, &args)
    }
}
