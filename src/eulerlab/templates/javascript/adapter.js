#!/usr/bin/env node
// eulerlab template (JavaScript): a program that speaks eulerlab's line protocol on stdin/stdout.
//
// It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
// Fill in compose and decompose in the marked region below; everything else is the protocol.
//
//   build:  nothing to build (no dependencies)
//   check:  eulerlab check exec:'node adapter.js' --seq {{SEQ}}
//
// Protocol (one request line in, one response line out, flushed):
//   compose <seq> <n> a11 a12 a13 a21 ...     n rows of 3 angles
//   decompose <seq> <n> r11 r12 ... r33 ...   n rows of 9 entries, row-major
//   -> ok <n> <row> <row> ...                 a row: its numbers, or one token "!message"
// Numbers are shortest round-trip decimals, or NaN, Infinity, -Infinity.
"use strict";

/**
 * Refuse a row (bad input: NaN, a reflection, ...): eulerlab counts a refusal as the right answer
 * to bad input (a ValueError) and as a failure on valid input. Any other exception is a bug: it
 * ends the program, which eulerlab reports as a crash on that row.
 * @param {string} message
 */
function refuse(message) {
  throw new RangeError(message);
}

// ==== eulerlab: your implementation below ====
// compose: 3 angles of {{SEQ}} in argument order (radians) -> R, 9 numbers row-major (r[3 * i + j] = R_ij).
// decompose: R, 9 numbers row-major -> 3 angles (canonical box: {{RANGES}}).
/** @param {number[]} a @returns {number[]} */
function compose(a) {
  refuse("not implemented");
}

/** @param {number[]} r @returns {number[]} */
function decompose(r) {
  refuse("not implemented");
}
// ==== eulerlab: end of your implementation ====

const SEQ = "{{SEQ}}";

function formatNumber(x) {
  if (Number.isNaN(x)) return "NaN";
  if (x === Infinity) return "Infinity";
  if (x === -Infinity) return "-Infinity";
  return Object.is(x, -0) ? "-0" : String(x); // String: the shortest text that reads back as x
}

function parseNumber(tok) {
  const x = Number(tok); // reads NaN, Infinity, -Infinity too
  return Number.isNaN(x) && tok !== "NaN" ? undefined : x;
}

function refusal(message) {
  return "!" + (String(message).replace(/\s/g, "_") || "refused");
}

/** The response to one request line ("error ..." for a malformed request). */
function answer(line) {
  const toks = line.trim().split(/\s+/);
  if (toks.length < 3 || (toks[0] !== "compose" && toks[0] !== "decompose")) {
    return "error expected 'compose|decompose <seq> <n> values...'";
  }
  const isCompose = toks[0] === "compose";
  const seq = toks[1];
  const width = isCompose ? seq.length : 9;
  const n = /^\d+$/.test(toks[2]) ? Number(toks[2]) : -1;
  if (n < 0 || toks.length !== 3 + n * width) return `error expected <n> and then n rows of ${width} numbers`;
  const out = [`ok ${n}`];
  for (let row = 0; row < n; row++) {
    const values = toks.slice(3 + row * width, 3 + (row + 1) * width).map(parseNumber);
    if (values.some((v) => v === undefined)) {
      out.push(refusal("unreadable number"));
      continue;
    }
    if (seq !== SEQ) {
      out.push(refusal(`this program implements ${SEQ}, not ${seq}`));
      continue;
    }
    try {
      const result = isCompose ? compose(values) : decompose(values);
      out.push(result.map(formatNumber).join(" "));
    } catch (e) {
      if (!(e instanceof RangeError)) throw e;
      out.push(refusal(e.message));
    }
  }
  return out.join(" ");
}

function main() {
  const write = (text) => process.stdout.write(text + "\n");
  write(`hello eulerlab-protocol 1 name=eulerlab-javascript-template version=0.1.0 conventions=${SEQ} ` +
        "ops=compose,decompose degrees=0 batch=0");
  const lines = require("readline").createInterface({ input: process.stdin, crlfDelay: Infinity });
  lines.on("line", (line) => {
    if (line.trim()) write(answer(line)); // stdout is synchronous on pipes: each line goes out at once
  });
}

main();
