//! eulerlab template (Rust): a program that speaks eulerlab's line protocol on stdin/stdout.
//!
//! It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
//! Fill in `compose` and `decompose` in the first marked region below and, if you have them, the
//! quaternion functions in the second (optional); everything else is the protocol.
//!
//!   build:  cargo build --release
//!   check:  eulerlab check exec:'./target/release/eulerlab-adapter' --seq {{SEQ}}
//!
//! Protocol (one request line in, one response line out, flushed):
//!   compose <seq> <n> a11 a12 a13 a21 ...     n rows of 3 angles
//!   decompose <seq> <n> r11 r12 ... r33 ...   n rows of 9 entries, row-major
//!   from_quaternion <seq> <n> q1 q2 q3 q4 ... n rows of 4 components, in QUATERNION_LAYOUT
//!   to_quaternion <seq> <n> a11 a12 a13 ...   n rows of 3 angles
//!   -> ok <n> <row> <row> ...                 a row: its numbers, or one token "!message"
//! Numbers are shortest round-trip decimals, or NaN, Infinity, -Infinity.
//!
//! Return `Err(message)` to refuse a row (bad input: NaN, a reflection, ...): eulerlab counts a
//! refusal as the right answer to bad input (a ValueError) and as a failure on valid input. A panic
//! is a bug: it ends the program, which eulerlab reports as a crash on that row.
#![allow(clippy::many_single_char_names)]

use std::io::{self, BufRead, BufWriter, Write};

/// Three angles of the sequence, in argument order (radians).
type Angles = [f64; 3];
/// A rotation matrix, row-major: `r[3 * i + j]` is R_ij.
type Matrix = [f64; 9];
/// A quaternion's 4 components, in the order `QUATERNION_LAYOUT` names.
type Quaternion = [f64; 4];

// ==== eulerlab: your implementation below ====
// compose: 3 angles of {{SEQ}} in argument order (radians) -> R, row-major.
// decompose: R, row-major -> 3 angles (canonical box: {{RANGES}}).
fn compose(a: &Angles) -> Result<Matrix, String> {
    let _ = a;
    Err("not implemented".to_string())
}

fn decompose(r: &Matrix) -> Result<Angles, String> {
    let _ = r;
    Err("not implemented".to_string())
}
// ==== eulerlab: end of your implementation ====

// ==== eulerlab: your quaternion functions below (optional) ====
// from_quaternion: q, 4 components in QUATERNION_LAYOUT -> 3 angles (canonical box as for decompose).
// to_quaternion: 3 angles of {{SEQ}} (radians) -> q, 4 components in QUATERNION_LAYOUT (either sign).
// Hamilton quaternions (v -> q v q*); a q that is not unit stands for q / |q|.
// Offer them by naming their component order: QUATERNION_LAYOUT = "wxyz" (w first) or "xyzw" (w last);
// "" offers neither. With quaternion functions only, set MATRICES = false (compose and decompose are
// then not offered; a program with only quaternion functions is a complete target).
const QUATERNION_LAYOUT: &str = "";
const MATRICES: bool = true;

fn from_quaternion(q: &Quaternion) -> Result<Angles, String> {
    let _ = q;
    Err("not implemented".to_string())
}

fn to_quaternion(a: &Angles) -> Result<Quaternion, String> {
    let _ = a;
    Err("not implemented".to_string())
}
// ==== eulerlab: end of your quaternion functions ====

const SEQ: &str = "{{SEQ}}";

/// One request kind the program answers.
struct Op {
    name: &'static str,
    /// the number of values in a row; 0: one per axis of the request's sequence
    per_row: usize,
    call: fn(&[f64]) -> Result<Vec<f64>, String>,
}

/// The request kinds, in the hello's order (a row reaches `call` with its `per_row` values).
fn offered() -> Vec<Op> {
    let mut ops = Vec::new();
    if MATRICES {
        ops.push(Op { name: "compose", per_row: 0, call: |v| compose(&[v[0], v[1], v[2]]).map(|m| m.to_vec()) });
        ops.push(Op {
            name: "decompose",
            per_row: 9,
            call: |v| {
                let mut r = [0.0; 9];
                r.copy_from_slice(v);
                decompose(&r).map(|a| a.to_vec())
            },
        });
    }
    if !QUATERNION_LAYOUT.is_empty() {
        ops.push(Op {
            name: "from_quaternion",
            per_row: 4,
            call: |v| from_quaternion(&[v[0], v[1], v[2], v[3]]).map(|a| a.to_vec()),
        });
        ops.push(Op { name: "to_quaternion", per_row: 0, call: |v| to_quaternion(&[v[0], v[1], v[2]]).map(|q| q.to_vec()) });
    }
    ops
}

fn op_names(ops: &[Op], separator: &str) -> String {
    ops.iter().map(|op| op.name).collect::<Vec<_>>().join(separator)
}

fn put_number(out: &mut String, x: f64) {
    use std::fmt::Write as _;
    if x.is_nan() {
        out.push_str("NaN");
    } else if x.is_infinite() {
        out.push_str(if x > 0.0 { "Infinity" } else { "-Infinity" });
    } else {
        let _ = write!(out, "{:?}", x); // Debug: the shortest text that reads back as x
    }
}

fn parse_number(tok: &str) -> Option<f64> {
    match tok {
        "NaN" => Some(f64::NAN),
        "Infinity" => Some(f64::INFINITY),
        "-Infinity" => Some(f64::NEG_INFINITY),
        _ => tok.parse::<f64>().ok(),
    }
}

fn put_refusal(out: &mut String, message: &str) {
    out.push('!');
    if message.is_empty() {
        out.push_str("refused");
    }
    out.extend(message.chars().map(|c| if c.is_whitespace() { '_' } else { c }));
}

fn put_row(out: &mut String, values: &[f64]) {
    for (k, &x) in values.iter().enumerate() {
        if k > 0 {
            out.push(' ');
        }
        put_number(out, x);
    }
}

/// The response to one request line ("error ..." for a malformed request).
fn answer(line: &str, ops: &[Op]) -> String {
    let toks: Vec<&str> = line.split_whitespace().collect();
    let op = match ops.iter().find(|op| toks.len() >= 3 && toks[0] == op.name) {
        Some(op) => op,
        None => return format!("error expected '{} <seq> <n> values...'", op_names(ops, "|")),
    };
    let seq = toks[1];
    let width = if op.per_row == 0 { seq.len() } else { op.per_row };
    let n: usize = match toks[2].parse::<usize>() {
        Ok(n) if n.checked_mul(width).and_then(|w| w.checked_add(3)) == Some(toks.len()) => n,
        _ => return format!("error expected <n> and then n rows of {} numbers", width),
    };
    let mut out = format!("ok {}", n);
    out.reserve(n * 24 * width);
    for row in toks[3..].chunks(width) {
        out.push(' ');
        let values: Option<Vec<f64>> = row.iter().map(|t| parse_number(t)).collect();
        let values = match values {
            Some(v) => v,
            None => {
                put_refusal(&mut out, "unreadable number");
                continue;
            }
        };
        if seq != SEQ {
            put_refusal(&mut out, &format!("this program implements {}, not {}", SEQ, seq));
            continue;
        }
        match (op.call)(&values) {
            Ok(v) => put_row(&mut out, &v),
            Err(message) => put_refusal(&mut out, &message),
        }
    }
    out
}

fn main() {
    let stdin = io::stdin();
    let mut out = BufWriter::new(io::stdout().lock());
    let ops = offered();
    let hello = "hello eulerlab-protocol 2 name=eulerlab-rust-template version=0.2.0";
    let layout =
        if QUATERNION_LAYOUT.is_empty() { String::new() } else { format!(" quaternion_layout={}", QUATERNION_LAYOUT) };
    writeln!(out, "{} conventions={} ops={}{} degrees=0 batch=0", hello, SEQ, op_names(&ops, ","), layout).unwrap();
    out.flush().unwrap();
    for line in stdin.lock().lines() {
        let line = match line {
            Ok(l) => l,
            Err(_) => break,
        };
        if line.trim().is_empty() {
            continue;
        }
        writeln!(out, "{}", answer(&line, &ops)).unwrap();
        out.flush().unwrap(); // eulerlab waits for each line
    }
}
