//! eulerlab template (Rust): a program that speaks eulerlab's line protocol on stdin/stdout.
//!
//! It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
//! Fill in `compose` and `decompose` in the marked region below; everything else is the protocol.
//!
//!   build:  cargo build --release
//!   check:  eulerlab check exec:'./target/release/eulerlab-adapter' --seq {{SEQ}}
//!
//! Protocol (one request line in, one response line out, flushed):
//!   compose <seq> <n> a11 a12 a13 a21 ...     n rows of 3 angles
//!   decompose <seq> <n> r11 r12 ... r33 ...   n rows of 9 entries, row-major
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

const SEQ: &str = "{{SEQ}}";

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
fn answer(line: &str) -> String {
    let toks: Vec<&str> = line.split_whitespace().collect();
    if toks.len() < 3 || (toks[0] != "compose" && toks[0] != "decompose") {
        return "error expected 'compose|decompose <seq> <n> values...'".to_string();
    }
    let is_compose = toks[0] == "compose";
    let seq = toks[1];
    let width = if is_compose { seq.len() } else { 9 };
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
        let result = if is_compose {
            compose(&[values[0], values[1], values[2]]).map(|m| m.to_vec())
        } else {
            let mut r = [0.0; 9];
            r.copy_from_slice(&values);
            decompose(&r).map(|a| a.to_vec())
        };
        match result {
            Ok(v) => put_row(&mut out, &v),
            Err(message) => put_refusal(&mut out, &message),
        }
    }
    out
}

fn main() {
    let stdin = io::stdin();
    let mut out = BufWriter::new(io::stdout().lock());
    let hello = "hello eulerlab-protocol 1 name=eulerlab-rust-template version=0.1.0";
    writeln!(out, "{} conventions={} ops=compose,decompose degrees=0 batch=0", hello, SEQ).unwrap();
    out.flush().unwrap();
    for line in stdin.lock().lines() {
        let line = match line {
            Ok(l) => l,
            Err(_) => break,
        };
        if line.trim().is_empty() {
            continue;
        }
        writeln!(out, "{}", answer(&line)).unwrap();
        out.flush().unwrap(); // eulerlab waits for each line
    }
}
